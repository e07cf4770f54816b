//! Exact intersection tests of the geometric kernel: 2-D orientation,
//! closed point-in-triangle and segment–segment tests, segment–triangle
//! and triangle–triangle tests in 3-D (used by the PLC checks of `mesh`
//! and the self-intersection measure of `smooth`), all decided by exact
//! predicates on the given doubles, never by rounded constructions.

use glam::{DVec2, DVec3};

use super::predicates::{orient3d_raw, Sign};

/// A projection that drops the dominant axis of a normal, flipping one
/// axis when needed so that polygons counter-clockwise about the normal
/// stay counter-clockwise. Coordinates are copied, never rounded.
#[derive(Clone, Copy, Debug)]
pub struct Projection {
    u: usize,
    v: usize,
}

impl Projection {
    /// The projection dropping the dominant axis of `n`.
    pub fn dominant(n: DVec3) -> Projection {
        let a = n.abs();
        let k = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let (u, v) = ((k + 1) % 3, (k + 2) % 3);
        // (u, v, k) is a cyclic permutation of (x, y, z): a positive k
        // component means counter-clockwise in (u, v).
        if n[k] >= 0.0 {
            Projection { u, v }
        } else {
            Projection { u: v, v: u }
        }
    }

    /// The projected point.
    pub fn apply(&self, p: DVec3) -> DVec2 {
        DVec2::new(p[self.u], p[self.v])
    }
}

/// Exact 2D orientation (positive: counter-clockwise).
///
/// ```
/// use glam::DVec2;
/// use terrane::geom::intersect::orient2d;
/// use terrane::geom::predicates::Sign;
/// assert_eq!(orient2d(DVec2::ZERO, DVec2::X, DVec2::Y), Sign::Positive);
/// ```
pub fn orient2d(a: DVec2, b: DVec2, c: DVec2) -> Sign {
    let c2 = |p: DVec2| robust::Coord { x: p.x, y: p.y };
    Sign::of(robust::orient2d(c2(a), c2(b), c2(c)))
}

/// Exact closed point-in-triangle test for a counter-clockwise or
/// clockwise, non-degenerate triangle.
pub fn in_closed_triangle(a: DVec2, b: DVec2, c: DVec2, p: DVec2) -> bool {
    let s = [orient2d(a, b, p), orient2d(b, c, p), orient2d(c, a, p)];
    !(s.contains(&Sign::Positive) && s.contains(&Sign::Negative))
}

/// The first two edges of the closed polygon `q` that meet improperly (non-
/// adjacent edges touching, or adjacent ones folding back), exact.
pub fn first_meeting_edges(q: &[DVec2]) -> Option<(usize, usize)> {
    let m = q.len();
    for a in 0..m {
        let (a0, a1) = (q[a], q[(a + 1) % m]);
        for b in a + 1..m {
            let (b0, b1) = (q[b], q[(b + 1) % m]);
            let adjacent = b == a + 1 || (a == 0 && b == m - 1);
            let hit = if adjacent {
                // Adjacent edges share one endpoint; they overlap only
                // when collinear and folding back.
                let (shared, pa, pb) = if b == a + 1 {
                    (a1, a0, b1)
                } else {
                    (a0, a1, b0)
                };
                orient2d(pa, shared, pb) == Sign::Zero && (pa - shared).dot(pb - shared) > 0.0
            } else {
                segments_meet_2d(a0, a1, b0, b1)
            };
            if hit {
                return Some((a, b));
            }
        }
    }
    None
}

/// Do the closed segments `ab` and `cd` of the plane meet? Exact.
///
/// ```
/// use glam::DVec2;
/// use terrane::geom::intersect::segments_meet_2d;
/// // Touching at an endpoint counts.
/// assert!(segments_meet_2d(DVec2::ZERO, DVec2::X, DVec2::X, DVec2::ONE));
/// assert!(!segments_meet_2d(DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::ONE));
/// ```
pub fn segments_meet_2d(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let o1 = orient2d(a, b, c);
    let o2 = orient2d(a, b, d);
    let o3 = orient2d(c, d, a);
    let o4 = orient2d(c, d, b);
    let opposite = |x: Sign, y: Sign| x != Sign::Zero && x.flip() == y;
    if opposite(o1, o2) && opposite(o3, o4) {
        return true;
    }
    let on = |p: DVec2, q: DVec2, r: DVec2| {
        // r on the closed segment pq, given collinearity.
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    (o1 == Sign::Zero && on(a, b, c))
        || (o2 == Sign::Zero && on(a, b, d))
        || (o3 == Sign::Zero && on(c, d, a))
        || (o4 == Sign::Zero && on(c, d, b))
}

/// Does the closed segment `pq` meet the closed triangle `abc` (3D, exact)?
fn segment_meets_triangle(p: DVec3, q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> bool {
    let [pa, qa, aa, ba, ca] = [p, q, a, b, c].map(|x| x.to_array());
    let o1 = orient3d_raw(&aa, &ba, &ca, &pa);
    let o2 = orient3d_raw(&aa, &ba, &ca, &qa);
    if o1 == o2 && o1 != Sign::Zero {
        return false;
    }
    if o1 == Sign::Zero && o2 == Sign::Zero {
        // Coplanar: decide in the projection along the dominant axis.
        let proj = Projection::dominant((b - a).cross(c - a));
        let [p2, q2, a2, b2, c2] = [p, q, a, b, c].map(|x| proj.apply(x));
        return in_closed_triangle(a2, b2, c2, p2)
            || in_closed_triangle(a2, b2, c2, q2)
            || segments_meet_2d(p2, q2, a2, b2)
            || segments_meet_2d(p2, q2, b2, c2)
            || segments_meet_2d(p2, q2, c2, a2);
    }
    // The segment reaches the plane; it meets the triangle iff the line
    // pq passes through the closed triangle.
    let s = [
        orient3d_raw(&pa, &qa, &aa, &ba),
        orient3d_raw(&pa, &qa, &ba, &ca),
        orient3d_raw(&pa, &qa, &ca, &aa),
    ];
    !(s.contains(&Sign::Positive) && s.contains(&Sign::Negative))
}

/// Do triangles `t` and `u` (indices into `pts`) intersect anywhere but in
/// the vertices and edge they share? Exact.
///
/// * No shared vertex: any contact is an intersection.
/// * One shared vertex `v`: the triangles meet beyond `v` iff the edge of
///   one opposite `v` meets the other (the intersection is convex and
///   contains `v`, so its farthest vertex lies on an opposite edge or is a
///   vertex of one triangle inside the other).
/// * A shared edge: they overlap iff they are coplanar with the third
///   vertices on the same side of the edge.
/// * Three shared vertices: the same triangle twice.
///
/// ```
/// use glam::DVec3;
/// use terrane::geom::intersect::triangles_meet_improperly;
/// let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z, DVec3::new(0.2, 0.2, -1.0), DVec3::new(0.2, 0.2, 1.0)];
/// // Two faces of a tetrahedron share an edge properly.
/// assert!(!triangles_meet_improperly(&p, [0, 1, 2], [0, 1, 3]));
/// // A triangle through the other's interior.
/// assert!(triangles_meet_improperly(&p, [0, 1, 2], [3, 4, 5]));
/// ```
pub fn triangles_meet_improperly(pts: &[DVec3], t: [u32; 3], u: [u32; 3]) -> bool {
    let mut shared = [0u32; 3];
    let mut n = 0;
    for v in t {
        if u.contains(&v) {
            shared[n] = v;
            n += 1;
        }
    }
    let shared = &shared[..n];
    let p = |v: u32| pts[v as usize];
    // Both in one axis plane (box faces: every vertex has exactly the same
    // coordinate): exact 2-D tests in it, not the exactly-zero orient3d,
    // the slowest case of the adaptive predicate.
    if let Some(k) = (0..3).find(|&k| {
        let c = p(t[0])[k];
        t.iter().chain(&u).all(|&v| p(v)[k] == c)
    }) {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let q = |v: u32| DVec2::new(p(v)[i], p(v)[j]);
        if n == 2 {
            let third = |x: [u32; 3]| x.into_iter().find(|v| !shared.contains(v));
            let (Some(a), Some(b)) = (third(t), third(u)) else {
                return true;
            };
            let (e0, e1) = (q(shared[0]), q(shared[1]));
            return orient2d(e0, e1, q(a)) == orient2d(e0, e1, q(b));
        }
        // Separated by the line of an edge of one: they meet in shared
        // vertices on that line at most.
        let separates = |x: [u32; 3], y: [u32; 3]| {
            (0..3).any(|e| {
                let (a, b, c) = (x[e], x[(e + 1) % 3], x[(e + 2) % 3]);
                let side = orient2d(q(a), q(b), q(c));
                side != Sign::Zero
                    && y.iter().all(|&w| {
                        if shared.contains(&w) {
                            w == a || w == b
                        } else {
                            let o = orient2d(q(a), q(b), q(w));
                            o != Sign::Zero && o != side
                        }
                    })
            })
        };
        if separates(t, u) || separates(u, t) {
            return false;
        }
    }
    // Early out, exact: when the vertices of one triangle not shared with
    // the other are strictly on one side of the other's plane, they meet
    // in their shared vertices at most (most pairs a grid or tree query
    // gives are decided here, before six segment tests).
    if n < 2 {
        let one_side = |x: [u32; 3], y: [u32; 3]| {
            let (a, b, c) = (p(y[0]).to_array(), p(y[1]).to_array(), p(y[2]).to_array());
            let mut side = Sign::Zero;
            for v in x {
                if shared.contains(&v) {
                    continue;
                }
                let o = orient3d_raw(&a, &b, &c, &p(v).to_array());
                if o == Sign::Zero || (side != Sign::Zero && o != side) {
                    return false;
                }
                side = o;
            }
            true
        };
        if one_side(u, t) || one_side(t, u) {
            return false;
        }
    }
    match n {
        0 => {
            (0..3).any(|k| {
                segment_meets_triangle(p(t[k]), p(t[(k + 1) % 3]), p(u[0]), p(u[1]), p(u[2]))
            }) || (0..3).any(|k| {
                segment_meets_triangle(p(u[k]), p(u[(k + 1) % 3]), p(t[0]), p(t[1]), p(t[2]))
            })
        }
        1 => {
            let v = shared[0];
            let opp = |x: [u32; 3]| {
                let k = x.iter().position(|&w| w == v).expect("shared vertex");
                (x[(k + 1) % 3], x[(k + 2) % 3])
            };
            let (a, b) = opp(t);
            let (c, d) = opp(u);
            segment_meets_triangle(p(a), p(b), p(u[0]), p(u[1]), p(u[2]))
                || segment_meets_triangle(p(c), p(d), p(t[0]), p(t[1]), p(t[2]))
        }
        2 => {
            let a = *t
                .iter()
                .find(|v| !shared.contains(v))
                .expect("third vertex");
            let b = *u
                .iter()
                .find(|v| !shared.contains(v))
                .expect("third vertex");
            let (e0, e1) = (p(shared[0]), p(shared[1]));
            if orient3d_raw(
                &e0.to_array(),
                &e1.to_array(),
                &p(a).to_array(),
                &p(b).to_array(),
            ) != Sign::Zero
            {
                return false;
            }
            let proj = Projection::dominant((e1 - e0).cross(p(a) - e0));
            let (e0, e1) = (proj.apply(e0), proj.apply(e1));
            orient2d(e0, e1, proj.apply(p(a))) == orient2d(e0, e1, proj.apply(p(b)))
        }
        _ => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Triangles in one axis plane take the 2-D path; the same triangles
    /// on the plane z = 5 − x − y (exact for these integers) take the 3-D
    /// one: both give the answer worked out by hand.
    #[test]
    fn coplanar_pairs_are_decided_alike_in_and_off_an_axis_plane() {
        let xy = [
            (0.0, 0.0),
            (2.0, 0.0),
            (0.0, 2.0),
            (1.0, 1.0),
            (3.0, 1.0),
            (1.0, 3.0),
            (2.0, 2.0),
            (-1.0, -1.0),
        ];
        let flat: Vec<DVec3> = xy.iter().map(|&(x, y)| DVec3::new(x, y, 5.0)).collect();
        let sloped: Vec<DVec3> = xy
            .iter()
            .map(|&(x, y)| DVec3::new(x, y, 5.0 - x - y))
            .collect();
        let cases = [
            // A vertex of one on an edge of the other: improper.
            ([0, 1, 2], [3, 4, 5], true),
            // Sharing vertex 1 and nothing else.
            ([0, 1, 2], [1, 4, 6], false),
            // Sharing vertex 0 and overlapping.
            ([0, 1, 2], [0, 3, 4], true),
            // Sharing edge 0-1, on either side of it.
            ([0, 1, 2], [0, 7, 1], false),
            // Sharing edge 1-2, on either side of it.
            ([0, 1, 2], [1, 6, 2], false),
            // Sharing vertex 0, an edge of one along an edge of the other.
            ([0, 1, 6], [0, 3, 5], true),
            // Far apart.
            ([0, 1, 7], [4, 5, 6], false),
        ];
        for (t, u, expected) in cases {
            assert_eq!(
                triangles_meet_improperly(&flat, t, u),
                expected,
                "{t:?} {u:?}"
            );
            assert_eq!(
                triangles_meet_improperly(&sloped, t, u),
                expected,
                "{t:?} {u:?}"
            );
        }
    }
}
