//! Exact point-in-polyhedron by ray crossings: the classification of one
//! ray segment against one boundary triangle, shared by the PLC seeds of
//! `mesh` (parity over a region's boundary) and the site test of `smooth`
//! (signed winding over a region's oriented surface). Callers choose the
//! rays and their candidate triangles; a [`Crossing::Degenerate`] answer
//! tells them to try another ray, [`Crossing::OnSurface`] that the point
//! lies on the boundary.

use glam::DVec3;

use super::intersect::{in_closed_triangle, Projection};
use super::predicates::{orient3d, Sign};

/// How the segment from a query point `s` to a far point `q` meets one
/// triangle, decided by exact `orient3d`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crossing {
    /// No common point (or the triangle has no area: a ray through it
    /// passes through an edge of a proper neighbour, reported there).
    Miss,
    /// Through the triangle's interior: `+1` when `q` lies on the positive
    /// side of `(a, b, c)` (counter-clockwise seen from `q`), else `−1`.
    Cross(i8),
    /// `s` lies on the closed triangle.
    OnSurface,
    /// Through an edge or a vertex, or `q` or the whole segment in the
    /// triangle's plane: the count along this ray is not decided.
    Degenerate,
}

/// Whether three points are exactly collinear (or coincide): the three
/// coordinate projections of the triangle all have zero exact area.
///
/// ```
/// use glam::DVec3;
/// use terrane::geom::polyhedron::collinear;
/// assert!(collinear(DVec3::ZERO, DVec3::splat(1.0), DVec3::splat(3.0)));
/// assert!(!collinear(DVec3::ZERO, DVec3::X, DVec3::Y));
/// ```
pub fn collinear(a: DVec3, b: DVec3, c: DVec3) -> bool {
    let p = |x: DVec3, i: usize, j: usize| robust::Coord { x: x[i], y: x[j] };
    [(0, 1), (1, 2), (2, 0)]
        .iter()
        .all(|&(i, j)| robust::orient2d(p(a, i, j), p(b, i, j), p(c, i, j)) == 0.0)
}

/// The crossing of segment `s → q` with triangle `t` (exact).
///
/// ```
/// use glam::DVec3;
/// use terrane::geom::polyhedron::{segment_crossing, Crossing};
/// let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
/// let up = DVec3::new(0.25, 0.25, 1.0);
/// assert_eq!(segment_crossing(DVec3::new(0.25, 0.25, -1.0), up, t), Crossing::Cross(1));
/// assert_eq!(segment_crossing(DVec3::new(0.25, 0.25, 0.0), up, t), Crossing::OnSurface);
/// // Through the edge x = y: undecided, try another ray.
/// assert_eq!(
///     segment_crossing(DVec3::new(0.5, 0.0, -1.0), DVec3::new(0.5, 0.0, 1.0), t),
///     Crossing::Degenerate
/// );
/// ```
pub fn segment_crossing(s: DVec3, q: DVec3, t: [DVec3; 3]) -> Crossing {
    let [a, b, c] = t;
    if collinear(a, b, c) {
        return Crossing::Miss;
    }
    let (os, oq) = (orient3d(a, b, c, s), orient3d(a, b, c, q));
    if os == Sign::Zero {
        // The segment meets the plane at s (and only there unless q is
        // in it too): on the surface iff s is in the closed triangle.
        let proj = Projection::dominant((b - a).cross(c - a));
        let [a2, b2, c2, s2] = [a, b, c, s].map(|x| proj.apply(x));
        if in_closed_triangle(a2, b2, c2, s2) {
            return Crossing::OnSurface;
        }
        return if oq == Sign::Zero {
            Crossing::Degenerate
        } else {
            Crossing::Miss
        };
    }
    if oq == Sign::Zero {
        return Crossing::Degenerate;
    }
    if os == oq {
        return Crossing::Miss;
    }
    let e = [
        orient3d(s, q, a, b),
        orient3d(s, q, b, c),
        orient3d(s, q, c, a),
    ];
    if e.contains(&Sign::Positive) && e.contains(&Sign::Negative) {
        return Crossing::Miss;
    }
    if e.contains(&Sign::Zero) {
        return Crossing::Degenerate;
    }
    Crossing::Cross(if oq == Sign::Positive { 1 } else { -1 })
}

/// What one ray says about a point: the crossings it counted, or why it
/// decided nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayCount {
    /// Every candidate decided: the signed sum (winding number of an
    /// oriented closed surface) and the number of crossings (its parity is
    /// the answer for an unoriented one).
    Crossings {
        /// Sum of the signs of the crossings.
        winding: i64,
        /// Number of crossings.
        count: usize,
    },
    /// The point lies on one of the triangles.
    OnSurface,
    /// The ray met an edge, a vertex or a plane: try another.
    Degenerate,
}

/// Counts the crossings of `s → q` with `triangles` (every triangle the
/// segment can meet must be among them; others are harmless).
///
/// ```
/// use glam::DVec3;
/// use terrane::geom::polyhedron::{count_crossings, RayCount};
/// // The unit cube's boundary, outward, two triangles per side.
/// let v = |i: usize| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, (i >> 2) as f64);
/// let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
/// let tris: Vec<[DVec3; 3]> = quads
///     .iter()
///     .flat_map(|q| [[v(q[0]), v(q[1]), v(q[2])], [v(q[0]), v(q[2]), v(q[3])]])
///     .collect();
/// let far = DVec3::new(3.1, 2.3, 1.7);
/// let inside = count_crossings(DVec3::splat(0.4), far, tris.iter().copied());
/// assert_eq!(inside, RayCount::Crossings { winding: 1, count: 1 });
/// let outside = count_crossings(DVec3::splat(1.4), far, tris.iter().copied());
/// assert_eq!(outside, RayCount::Crossings { winding: 0, count: 0 });
/// ```
pub fn count_crossings(
    s: DVec3,
    q: DVec3,
    triangles: impl IntoIterator<Item = [DVec3; 3]>,
) -> RayCount {
    let (mut winding, mut count) = (0i64, 0usize);
    for t in triangles {
        match segment_crossing(s, q, t) {
            Crossing::Miss => {}
            Crossing::Cross(k) => {
                winding += i64::from(k);
                count += 1;
            }
            Crossing::OnSurface => return RayCount::OnSurface,
            Crossing::Degenerate => return RayCount::Degenerate,
        }
    }
    RayCount::Crossings { winding, count }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed-form body: the regular octahedron |x| + |y| + |z| ≤ 1
    /// (outward triangles), far from the origin as UTM data are. Points on
    /// a lattice that hits its vertices, edges and faces exactly are
    /// classified by the closed form whenever a ray decides; rays from a
    /// fixed set of directions leave no lattice point undecided.
    #[test]
    fn octahedron_against_its_closed_form() {
        let o = DVec3::new(4.2e5, 6.1e6, 250.0);
        let mut tris = Vec::new();
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                for sz in [-1.0, 1.0] {
                    let (a, b, c) = (DVec3::X * sx, DVec3::Y * sy, DVec3::Z * sz);
                    // Outward: counter-clockwise seen from outside.
                    let t = if sx * sy * sz > 0.0 {
                        [a, b, c]
                    } else {
                        [a, c, b]
                    };
                    tris.push(t.map(|p| o + p));
                }
            }
        }
        let dirs = [
            DVec3::new(0.577, 0.377, 0.723),
            DVec3::new(-0.309, 0.866, 0.393),
            DVec3::new(0.707, -0.587, 0.394),
        ];
        let mut decided = [0usize; 3];
        for i in -6..=6 {
            for j in -6..=6 {
                for k in -6..=6 {
                    let p = DVec3::new(i as f64, j as f64, k as f64) / 4.0;
                    let l1 = p.x.abs() + p.y.abs() + p.z.abs();
                    let answer = dirs
                        .iter()
                        .map(|&d| count_crossings(o + p, o + p + d * 10.0, tris.iter().copied()))
                        .find(|r| *r != RayCount::Degenerate)
                        .expect("some ray decides");
                    match answer {
                        RayCount::OnSurface => {
                            assert_eq!(l1, 1.0, "{p}");
                            decided[0] += 1;
                        }
                        RayCount::Crossings { winding, count } => {
                            assert_ne!(l1, 1.0, "{p}");
                            assert_eq!(winding, i64::from(l1 < 1.0), "{p}");
                            assert_eq!(count % 2, usize::from(l1 < 1.0), "{p}");
                            decided[1 + usize::from(l1 < 1.0)] += 1;
                        }
                        RayCount::Degenerate => unreachable!(),
                    }
                }
            }
        }
        // Every kind of answer occurs: the test reaches each branch.
        assert!(decided.iter().all(|&n| n > 0), "{decided:?}");
    }
}
