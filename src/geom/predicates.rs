//! Exact orientation and in-sphere predicates (Shewchuk's adaptive
//! arithmetic from the `robust` crate), wrapped in CGAL's sign convention so
//! that both Delaunay back ends read the same way.
//!
//! Convention: `orient3d(a, b, c, d)` is positive when `d` lies on the
//! positive side of the plane `(a, b, c)`, i.e. `det(b-a, c-a, d-a) > 0`
//! (a tetrahedron with positive orientation). `robust::orient3d` uses the
//! opposite sign, hence the negation below.

use glam::DVec3;
use robust::Coord3D;

/// The sign of an exact predicate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sign {
    /// Strictly negative.
    Negative,
    /// Exactly zero: a degenerate configuration.
    Zero,
    /// Strictly positive.
    Positive,
}

impl Sign {
    /// Sign of a float computed by an exact predicate.
    #[inline]
    pub fn of(v: f64) -> Sign {
        if v > 0.0 {
            Sign::Positive
        } else if v < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    /// The opposite sign.
    #[inline]
    pub fn flip(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }
}

#[inline]
fn c3(p: &[f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Exact orientation of four points as arrays (hot path of the
/// triangulator and of the smoothing's fan guard).
///
/// The same semi-static filter as [`insphere_raw`]: Shewchuk's stage-A
/// determinant, certified by a bound from the largest coordinate
/// differences per axis (his permanent is at most `6·mx·my·mz`) instead of
/// the per-call permanent; whenever the bound cannot certify the sign, the
/// exact adaptive predicate of `robust` decides.
#[inline]
pub fn orient3d_raw(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> Sign {
    let (adx, ady, adz) = (a[0] - d[0], a[1] - d[1], a[2] - d[2]);
    let (bdx, bdy, bdz) = (b[0] - d[0], b[1] - d[1], b[2] - d[2]);
    let (cdx, cdy, cdz) = (c[0] - d[0], c[1] - d[1], c[2] - d[2]);
    // Shewchuk's stage-A expression, term for term: his error theorem is
    // about this evaluation.
    let det = adz * (bdx * cdy - cdx * bdy)
        + bdz * (cdx * ady - adx * cdy)
        + cdz * (adx * bdy - bdx * ady);
    #[inline(always)]
    fn max3(a: f64, b: f64, c: f64) -> f64 {
        let m = if a > b { a } else { b };
        if m > c {
            m
        } else {
            c
        }
    }
    let mx = max3(adx.abs(), bdx.abs(), cdx.abs());
    let my = max3(ady.abs(), bdy.abs(), cdy.abs());
    let mz = max3(adz.abs(), bdz.abs(), cdz.abs());
    const EPS: f64 = f64::EPSILON / 2.0;
    const BOUND: f64 = (7.0 + 56.0 * EPS) * EPS * 6.0 * (1.0 + 1e-12);
    let bound = BOUND * (mx * my * mz);
    // `is_normal` rejects underflow (a zero bound) and overflow (infinity).
    if bound.is_normal() && det.abs() > bound {
        // robust's positive orientation (d below a, b, c seen
        // counter-clockwise) is CGAL's negative: det(b-a, c-a, d-a) < 0.
        return if det > 0.0 {
            Sign::Negative
        } else {
            Sign::Positive
        };
    }
    let v = robust::orient3d(c3(a), c3(b), c3(c), c3(d));
    Sign::of(-v)
}

/// Exact in-sphere test as arrays: positive when `e` is strictly inside the
/// sphere through `a, b, c, d`, assuming `orient3d(a, b, c, d)` is positive.
/// If the tetrahedron is negatively oriented the sign is reversed.
///
/// Why a filter of our own: this test dominates Delaunay construction. A
/// semi-static bound (from the largest coordinate differences) replaces the
/// per-call permanent of Shewchuk's stage-A filter, saving about 40 % of the
/// floating-point work; whenever the bound cannot certify the sign, the
/// exact adaptive predicate of `robust` decides.
#[inline]
pub fn insphere_raw(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> Sign {
    let (aex, aey, aez) = (a[0] - e[0], a[1] - e[1], a[2] - e[2]);
    let (bex, bey, bez) = (b[0] - e[0], b[1] - e[1], b[2] - e[2]);
    let (cex, cey, cez) = (c[0] - e[0], c[1] - e[1], c[2] - e[2]);
    let (dex, dey, dez) = (d[0] - e[0], d[1] - e[1], d[2] - e[2]);
    let det = lifted_determinant([
        [aex, aey, aez],
        [bex, bey, bez],
        [cex, cey, cez],
        [dex, dey, dez],
    ]);
    // Every product in Shewchuk's permanent is bounded by the largest
    // differences per axis: permanent ≤ 24·mx·my·mz·(mx² + my² + mz²).
    // His stage-A theorem (|det| > (16 + 224ε)ε · permanent ⇒ the sign is
    // right) then holds with this larger bound; the factor 1 + 1e-12 covers
    // the rounding of the bound itself.
    // Plain comparisons compile to `maxsd`; `f64::max` adds NaN handling we
    // do not need (inputs are finite, differences at worst infinite).
    #[inline(always)]
    fn max4(a: f64, b: f64, c: f64, d: f64) -> f64 {
        let m1 = if a > b { a } else { b };
        let m2 = if c > d { c } else { d };
        if m1 > m2 {
            m1
        } else {
            m2
        }
    }
    let mx = max4(aex.abs(), bex.abs(), cex.abs(), dex.abs());
    let my = max4(aey.abs(), bey.abs(), cey.abs(), dey.abs());
    let mz = max4(aez.abs(), bez.abs(), cez.abs(), dez.abs());
    const EPS: f64 = f64::EPSILON / 2.0;
    const BOUND: f64 = (16.0 + 224.0 * EPS) * EPS * 24.0 * (1.0 + 1e-12);
    let bound = BOUND * (mx * my * mz) * (mx * mx + my * my + mz * mz);
    // `is_normal` rejects underflow (a zero bound) and overflow (infinity).
    if bound.is_normal() && det.abs() > bound {
        // robust's positive orientation is our negative one.
        return if det > 0.0 {
            Sign::Negative
        } else {
            Sign::Positive
        };
    }
    if let Some(s) = insphere_integer(a, b, c, d, e) {
        return s;
    }
    Sign::of(-robust::insphere(c3(a), c3(b), c3(c), c3(d), c3(e)))
}

/// The in-sphere determinant of four points relative to the query (rows
/// `p − e`), in Shewchuk's sign convention, for any exact or floating
/// arithmetic: cofactor expansion of the 4×4 lifted determinant along the
/// lift column, with the 2×2 minors of the (x, y) columns shared.
#[inline(always)]
fn lifted_determinant<T>(m: [[T; 3]; 4]) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Sub<Output = T> + std::ops::Mul<Output = T>,
{
    let [[aex, aey, aez], [bex, bey, bez], [cex, cey, cez], [dex, dey, dez]] = m;
    let ab = aex * bey - bex * aey;
    let bc = bex * cey - cex * bey;
    let cd = cex * dey - dex * cey;
    let da = dex * aey - aex * dey;
    let ac = aex * cey - cex * aey;
    let bd = bex * dey - dex * bey;
    let abc = aez * bc - bez * ac + cez * ab;
    let bcd = bez * cd - cez * bd + dez * bc;
    let cda = cez * da + dez * ac + aez * cd;
    let dab = dez * ab + aez * bd + bez * da;
    let lift = |x: T, y: T, z: T| x * x + y * y + z * z;
    (lift(dex, dey, dez) * abc - lift(cex, cey, cez) * dab)
        + (lift(bex, bey, bez) * cda - lift(aex, aey, aez) * bcd)
}

/// Largest coordinate difference for which the integer in-sphere path is
/// exact in `i128`: the determinant's terms are below 2^(5·20 + 6).
const INTEGER_SPAN: f64 = (1u64 << 20) as f64;

/// The difference `a - b` as an exact small integer, when both inputs are
/// integers: a difference of integers below 2^53 is computed exactly by
/// IEEE subtraction whenever it is below 2^53, hence when below 2^20.
#[inline]
fn small_integer_difference(a: f64, b: f64) -> Option<i64> {
    let d = a - b;
    let integral = a == a.trunc() && b == b.trunc() && a.abs() < 9.0e15 && b.abs() < 9.0e15;
    (integral && d.abs() <= INTEGER_SPAN).then_some(d as i64)
}

/// Exact in-sphere in integer arithmetic for points with integer
/// coordinates close together (survey grids, lattices, rounded metres).
///
/// Why: such inputs are where the floating filter fails, because the test
/// is *exactly* zero (rectangles of a grid are co-circular); the expansion
/// arithmetic of the adaptive predicate then costs hundreds of operations,
/// while `i128` gives the exact sign in a few dozen.
fn insphere_integer(
    a: &[f64; 3],
    b: &[f64; 3],
    c: &[f64; 3],
    d: &[f64; 3],
    e: &[f64; 3],
) -> Option<Sign> {
    let mut m = [[0i128; 3]; 4];
    for (row, p) in m.iter_mut().zip([a, b, c, d]) {
        for k in 0..3 {
            row[k] = i128::from(small_integer_difference(p[k], e[k])?);
        }
    }
    let det = lifted_determinant(m);
    Some(match det.signum() {
        1 => Sign::Negative,
        -1 => Sign::Positive,
        _ => Sign::Zero,
    })
}

/// Exact orientation: positive when `d` is on the positive side of the
/// oriented plane `(a, b, c)` (`det(b-a, c-a, d-a) > 0`).
///
/// ```
/// use terrane::geom::{orient3d, Sign};
/// use glam::DVec3;
/// let (o, x, y, z) = (DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z);
/// assert_eq!(orient3d(o, x, y, z), Sign::Positive);
/// assert_eq!(orient3d(o, y, x, z), Sign::Negative);
/// assert_eq!(orient3d(o, x, y, x + y), Sign::Zero);
/// ```
#[inline]
pub fn orient3d(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> Sign {
    orient3d_raw(&a.to_array(), &b.to_array(), &c.to_array(), &d.to_array())
}

/// Exact in-sphere test: positive when `e` is strictly inside the sphere
/// through the positively oriented tetrahedron `(a, b, c, d)`.
///
/// ```
/// use terrane::geom::{insphere, Sign};
/// use glam::DVec3;
/// let (o, x, y, z) = (DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z);
/// assert_eq!(insphere(o, x, y, z, DVec3::splat(0.25)), Sign::Positive);
/// assert_eq!(insphere(o, x, y, z, DVec3::splat(2.0)), Sign::Negative);
/// assert_eq!(insphere(o, x, y, z, DVec3::ONE), Sign::Zero);
/// ```
#[inline]
pub fn insphere(a: DVec3, b: DVec3, c: DVec3, d: DVec3, e: DVec3) -> Sign {
    insphere_raw(
        &a.to_array(),
        &b.to_array(),
        &c.to_array(),
        &d.to_array(),
        &e.to_array(),
    )
}

/// Lexicographic (x, then y, then z) comparison: the order that ranks the
/// symbolic perturbations of co-spherical points (the lexicographically
/// largest point is perturbed most).
#[inline]
pub fn lex_cmp(a: &[f64; 3], b: &[f64; 3]) -> std::cmp::Ordering {
    a[0].total_cmp(&b[0])
        .then(a[1].total_cmp(&b[1]))
        .then(a[2].total_cmp(&b[2]))
}

/// In-sphere test with symbolic perturbation: never returns [`Sign::Zero`]
/// for a positively oriented tetrahedron `t` and a query `q` distinct from
/// its vertices.
///
/// Why this rule: lift every point `p` to `|p|² + ε^rank(p)` where the
/// lexicographically largest point gets the largest perturbation. When the
/// exact test is zero, the sign is decided by the most perturbed point: if it
/// is `q` itself, lifting `q` moves it outside (no conflict); if it is vertex
/// `i` of `t`, lifting it moves the sphere's lifted hyperplane up by `ε·λᵢ(q)`
/// at `q`, where `λᵢ(q)` is the barycentric coordinate of `q`, so the sign is
/// the orientation of `t` with vertex `i` replaced by `q`; if that is zero the
/// next point decides. This yields one well-defined Delaunay triangulation of
/// any point set (lattices, co-spherical points) and is the perturbation of
/// CGAL's `Delaunay_triangulation_3`, so both back ends agree.
pub fn insphere_sos(t: [&[f64; 3]; 4], q: &[f64; 3]) -> Sign {
    let s = insphere_raw(t[0], t[1], t[2], t[3], q);
    if s != Sign::Zero {
        return s;
    }
    // Rank the five points, most perturbed (lexicographically largest) first.
    let mut order: [usize; 5] = [0, 1, 2, 3, 4];
    let pts = [t[0], t[1], t[2], t[3], q];
    order.sort_unstable_by(|&i, &j| lex_cmp(pts[j], pts[i]));
    for &i in &order {
        if i == 4 {
            return Sign::Negative;
        }
        let mut r = t;
        r[i] = q;
        let o = orient3d_raw(r[0], r[1], r[2], r[3]);
        if o != Sign::Zero {
            return o;
        }
    }
    // Unreachable: `q` is one of the five and returns above.
    Sign::Negative
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn arb_point() -> impl Strategy<Value = [f64; 3]> {
        prop::array::uniform3(-1.0e3..1.0e3f64)
    }

    proptest! {
        #[test]
        fn orient_is_antisymmetric(a in arb_point(), b in arb_point(), c in arb_point(), d in arb_point()) {
            let s = orient3d_raw(&a, &b, &c, &d);
            prop_assert_eq!(orient3d_raw(&b, &a, &c, &d), s.flip());
            prop_assert_eq!(orient3d_raw(&a, &b, &d, &c), s.flip());
            // An even permutation keeps the sign.
            prop_assert_eq!(orient3d_raw(&b, &c, &a, &d), s);
        }

        #[test]
        fn orient_of_coplanar_lattice_points_is_zero(x in -100i32..100, y in -100i32..100, k in 1i32..50) {
            // Integer points on the plane z = 7 are exactly co-planar.
            let a = [x as f64, y as f64, 7.0];
            let b = [(x + k) as f64, y as f64, 7.0];
            let c = [x as f64, (y + k) as f64, 7.0];
            let d = [(x - 3 * k) as f64, (y + 2 * k) as f64, 7.0];
            prop_assert_eq!(orient3d_raw(&a, &b, &c, &d), Sign::Zero);
        }

        #[test]
        fn filtered_orient_agrees_with_robust(a in arb_point(), b in arb_point(), c in arb_point(), d in arb_point(), grid in any::<bool>(), coplanar in any::<bool>(), offset in -1e7f64..1e7) {
            // On a grid of half metres at a UTM-like offset, and with d
            // often exactly in the plane of a, b, c (b + c − a is exact
            // there), the test is zero or nearly so: the filter must then
            // defer to the exact predicate.
            let snap = |p: [f64; 3]| if grid { p.map(|x| (x * 2.0).round() / 2.0 + offset.round()) } else { p };
            let (a, b, c) = (snap(a), snap(b), snap(c));
            let d = if grid && coplanar {
                [0, 1, 2].map(|k| b[k] + c[k] - a[k])
            } else {
                snap(d)
            };
            let exact = Sign::of(-robust::orient3d(c3(&a), c3(&b), c3(&c), c3(&d)));
            prop_assert_eq!(orient3d_raw(&a, &b, &c, &d), exact);
        }

        #[test]
        fn filtered_insphere_agrees_with_robust(a in arb_point(), b in arb_point(), c in arb_point(), d in arb_point(), e in arb_point(), grid in any::<bool>()) {
            // On a coarse grid the test is often exactly zero or nearly so:
            // the filter must defer to the exact predicate there.
            let g = |p: [f64; 3]| if grid { p.map(|x| (x / 250.0).round()) } else { p };
            let (a, b, c, d, e) = (g(a), g(b), g(c), g(d), g(e));
            let exact = Sign::of(-robust::insphere(c3(&a), c3(&b), c3(&c), c3(&d), c3(&e)));
            prop_assert_eq!(insphere_raw(&a, &b, &c, &d, &e), exact);
        }

        #[test]
        fn integer_insphere_agrees_with_robust(p in prop::array::uniform5(prop::array::uniform3(-40i32..40)), offset in prop::array::uniform3(-1_000_000i32..1_000_000)) {
            // Small integer configurations at UTM-like offsets: often exactly
            // co-spherical or co-planar.
            let q: Vec<[f64; 3]> = p.iter().map(|x| [0, 1, 2].map(|k| (x[k] + offset[k]) as f64)).collect();
            let exact = Sign::of(-robust::insphere(c3(&q[0]), c3(&q[1]), c3(&q[2]), c3(&q[3]), c3(&q[4])));
            prop_assert_eq!(insphere_integer(&q[0], &q[1], &q[2], &q[3], &q[4]), Some(exact));
            prop_assert_eq!(insphere_raw(&q[0], &q[1], &q[2], &q[3], &q[4]), exact);
        }

        #[test]
        fn insphere_sign_flips_with_orientation(a in arb_point(), b in arb_point(), c in arb_point(), d in arb_point(), e in arb_point()) {
            let s = insphere_raw(&a, &b, &c, &d, &e);
            prop_assert_eq!(insphere_raw(&b, &a, &c, &d, &e), s.flip());
        }

        #[test]
        fn perturbed_insphere_never_zero(ix in 0usize..8) {
            // The eight corners of a cube are co-spherical: every exact test
            // is zero and the perturbation must decide, consistently with
            // the sign of a tiny lift of the dominant point.
            let corners: Vec<[f64; 3]> = (0..8)
                .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
                .collect();
            let (a, b, c, d) = (&corners[0], &corners[1], &corners[2], &corners[4]);
            prop_assume!(orient3d_raw(a, b, c, d) == Sign::Positive);
            let q = &corners[ix];
            prop_assume!(![0usize, 1, 2, 4].contains(&ix));
            prop_assert_eq!(insphere_raw(a, b, c, d, q), Sign::Zero);
            prop_assert_ne!(insphere_sos([a, b, c, d], q), Sign::Zero);
        }
    }

    #[test]
    fn perturbation_matches_a_real_lift() {
        // Cube corners (0,0,0),(1,0,0),(0,1,0),(0,0,1) and query (1,1,1):
        // exactly co-spherical. The lexicographically largest point is the
        // query (1,1,1), so the perturbation puts it outside.
        let t = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let q = [1.0, 1.0, 1.0];
        assert_eq!(orient3d_raw(&t[0], &t[1], &t[2], &t[3]), Sign::Positive);
        assert_eq!(
            insphere_sos([&t[0], &t[1], &t[2], &t[3]], &q),
            Sign::Negative
        );
        // Query (0,1,1): the dominant point is vertex (1,0,0); replacing it
        // by the query gives a flat tetrahedron (all x = 0), so the next
        // point, the query itself, decides: outside.
        let q2 = [0.0, 1.0, 1.0];
        assert_eq!(insphere_raw(&t[0], &t[1], &t[2], &t[3], &q2), Sign::Zero);
        assert_eq!(
            insphere_sos([&t[0], &t[1], &t[2], &t[3]], &q2),
            Sign::Negative
        );
        // Tetrahedron (0,0,0),(0,1,0),(0,0,1),(1,1,1) (positively ordered)
        // and query (1,0,0): (1,1,1) dominates, and replacing it by the query
        // gives a non-flat tetrahedron whose sign decides.
        let mut u = [
            [0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
        ];
        if orient3d_raw(&u[0], &u[1], &u[2], &u[3]) == Sign::Negative {
            u.swap(0, 1);
        }
        assert_eq!(orient3d_raw(&u[0], &u[1], &u[2], &u[3]), Sign::Positive);
        let q3 = [1.0, 0.0, 0.0];
        assert_eq!(insphere_raw(&u[0], &u[1], &u[2], &u[3], &q3), Sign::Zero);
        let expected = orient3d_raw(&u[0], &u[1], &u[2], &q3);
        assert_ne!(expected, Sign::Zero);
        assert_eq!(insphere_sos([&u[0], &u[1], &u[2], &u[3]], &q3), expected);
    }
}
