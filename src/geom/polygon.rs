//! Planar polygons: Newell normals and triangulation of polygons with
//! holes, shared by the PLC builder, the topology's face planes and the
//! surface exports.

use std::collections::HashMap;

use glam::DVec3;

/// Newell's vector of a polygon: twice its vector area, normal to its
/// best-fit plane (right-hand rule along the loop), robust for slightly
/// non-planar and non-convex polygons; zero for a degenerate one. The sum
/// is taken about the centroid, so UTM-sized coordinates lose no digits in
/// the products.
///
/// ```
/// use glam::DVec3;
/// use terrane::geom::polygon::newell;
/// // A unit square in the xy plane, counter-clockwise, far from the origin.
/// let o = DVec3::new(6.0e5, 5.4e6, 300.0);
/// let sq = [(0., 0.), (1., 0.), (1., 1.), (0., 1.)].map(|(x, y)| o + DVec3::new(x, y, 0.0));
/// assert_eq!(newell(&sq), DVec3::new(0.0, 0.0, 2.0));
/// ```
pub fn newell(points: &[DVec3]) -> DVec3 {
    if points.len() < 3 {
        return DVec3::ZERO;
    }
    let c = points.iter().copied().sum::<DVec3>() / points.len() as f64;
    let mut n = DVec3::ZERO;
    for (i, &p) in points.iter().enumerate() {
        let q = points[(i + 1) % points.len()];
        let (p, q) = (p - c, q - c);
        n += DVec3::new(
            (p.y - q.y) * (p.z + q.z),
            (p.z - q.z) * (p.x + q.x),
            (p.x - q.x) * (p.y + q.y),
        );
    }
    n
}

/// Triangulates a polygon with holes (`loops[0]` the outer boundary, the
/// others holes, running the other way), each triangle turned like the
/// outer loop.
///
/// Exact first ([`triangulate_exact`]): no triangle has zero area, even
/// where a Voronoi face has vertices on one line. Where the polygon's
/// projection is not simple (a warped smoothed face folding over itself,
/// two vertices on one point), ear clipping in its Newell plane, holes
/// first bridged to the outer loop: degenerate polygons still give
/// `n − 2` triangles per simple loop (when no ear is found the flattest
/// corner is cut), some of which may be flat.
///
/// ```
/// use glam::DVec3;
/// use terrane::geom::polygon::triangulate_with_holes;
/// // An L-shaped hexagon: a fan from vertex 0 would leave the outline.
/// let p = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)]
///     .map(|(x, y)| DVec3::new(x, y, 0.0));
/// let t = triangulate_with_holes(&p, &[vec![1, 2, 3, 4, 5, 0]]);
/// assert_eq!(t.len(), 4);
/// ```
pub fn triangulate_with_holes(points: &[DVec3], loops: &[Vec<u32>]) -> Vec<[u32; 3]> {
    if let Some(t) = triangulate_exact(points, loops) {
        return t;
    }
    ear_clip_with_holes(points, loops)
}

/// Exact triangulation of a polygon with holes whose projection along the
/// dominant axis of its Newell normal is simple: every triangle has
/// positive area (its projection is decided by exact `orient2d`, and
/// dropping a coordinate maps points on one line onto one line, so no
/// triangle is flat in 3-D either), uses only the polygon's vertices and
/// is turned like the outer loop. `None` when the projection is not
/// simple: two vertices project onto one point, loop edges cross or
/// touch, or the region is not what the loops bound.
///
/// A strictly star-shaped loop (every vertex seen from the first one in
/// increasing angle within a half-turn, decided exactly) is fanned from
/// its first vertex; any other polygon gets the constrained Delaunay
/// triangulation of its vertices and edges (spade, exact predicates),
/// whose triangles inside the loops (odd crossing parity) are kept.
///
/// ```
/// use glam::DVec3;
/// use terrane::geom::polygon::triangulate_exact;
/// // A square with a vertex in the middle of every side: the ear clipper
/// // may cut a flat corner; the exact triangulation never does.
/// let p = [(0., 0.), (1., 0.), (2., 0.), (2., 1.), (2., 2.), (1., 2.), (0., 2.), (0., 1.)]
///     .map(|(x, y)| DVec3::new(x, y, 5.0e6));
/// let t = triangulate_exact(&p, &[(0..8).collect()]).unwrap();
/// assert_eq!(t.len(), 6);
/// for [a, b, c] in t {
///     let [a, b, c] = [a, b, c].map(|i| p[i as usize]);
///     assert!((b - a).cross(c - a).z > 0.0);
/// }
/// ```
pub fn triangulate_exact(points: &[DVec3], loops: &[Vec<u32>]) -> Option<Vec<[u32; 3]>> {
    use super::intersect::{orient2d, Projection};
    use super::predicates::Sign;
    let outer = loops.first()?;
    if outer.len() < 3 || loops.iter().any(|l| l.len() < 3) {
        return None;
    }
    let o = points[outer[0] as usize];
    let local: Vec<DVec3> = outer.iter().map(|&i| points[i as usize] - o).collect();
    let proj = Projection::dominant(newell(&local));
    let at = |i: u32| proj.apply(points[i as usize]);
    if loops.len() == 1 {
        let n = outer.len();
        let (v0, v1) = (at(outer[0]), at(outer[1]));
        let star = (1..n - 1)
            .all(|k| orient2d(v0, at(outer[k]), at(outer[k + 1])) == Sign::Positive)
            && (2..n).all(|k| orient2d(v0, v1, at(outer[k])) == Sign::Positive);
        if star {
            return Some(
                (1..n - 1)
                    .map(|k| [outer[0], outer[k], outer[k + 1]])
                    .collect(),
            );
        }
    }
    constrained(loops, &at)
}

/// The constrained Delaunay part of [`triangulate_exact`].
fn constrained(loops: &[Vec<u32>], at: &dyn Fn(u32) -> glam::DVec2) -> Option<Vec<[u32; 3]>> {
    use super::intersect::orient2d;
    use super::predicates::Sign;
    use spade::handles::FixedFaceHandle;
    use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    let mut id_of: HashMap<usize, u32> = HashMap::new();
    let mut handle = HashMap::new();
    let total: usize = loops.iter().map(Vec::len).sum();
    for &i in loops.iter().flatten() {
        if handle.contains_key(&i) {
            // A vertex twice on the loops: the polygon touches itself.
            return None;
        }
        let p = at(i);
        let h = cdt.insert(Point2::new(p.x, p.y)).ok()?;
        if id_of.insert(h.index(), i).is_some() {
            return None;
        }
        handle.insert(i, h);
    }
    for l in loops {
        for k in 0..l.len() {
            let (a, b) = (handle[&l[k]], handle[&l[(k + 1) % l.len()]]);
            if !cdt.can_add_constraint(a, b) {
                return None;
            }
            cdt.add_constraint(a, b);
        }
    }
    // A loop edge through another vertex is split there (more
    // constraints), an edge twice is one: the polygon touches itself.
    if cdt.num_constraints() != total {
        return None;
    }
    // Crossing parity from the hull inwards: inside is odd.
    let mut parity: HashMap<FixedFaceHandle<spade::handles::InnerTag>, bool> = HashMap::new();
    let mut stack = Vec::new();
    for f in cdt.inner_faces() {
        for e in f.adjacent_edges() {
            if e.rev().face().is_outer() {
                let inside = cdt.is_constraint_edge(e.as_undirected().fix());
                match parity.insert(f.fix(), inside) {
                    Some(p) if p != inside => return None,
                    None => stack.push(f.fix()),
                    _ => {}
                }
            }
        }
    }
    while let Some(f) = stack.pop() {
        let pf = parity[&f];
        for e in cdt.face(f).adjacent_edges() {
            let Some(g) = e.rev().face().as_inner() else {
                continue;
            };
            let pg = pf ^ cdt.is_constraint_edge(e.as_undirected().fix());
            match parity.insert(g.fix(), pg) {
                Some(p) if p != pg => return None,
                None => stack.push(g.fix()),
                _ => {}
            }
        }
    }
    let mut out = Vec::with_capacity(total);
    for f in cdt.inner_faces() {
        if !parity.get(&f.fix()).copied().unwrap_or(false) {
            continue;
        }
        let t = f.vertices().map(|v| id_of[&v.fix().index()]);
        match orient2d(at(t[0]), at(t[1]), at(t[2])) {
            Sign::Positive => out.push(t),
            Sign::Negative => out.push([t[0], t[2], t[1]]),
            Sign::Zero => return None,
        }
    }
    // A polygon of n vertices and h holes has n + 2h − 2 triangles; any
    // other count means the loops do not bound one region as given.
    (out.len() + 2 == total + 2 * (loops.len() - 1)).then_some(out)
}

/// Ear clipping of [`triangulate_with_holes`]'s fallback.
fn ear_clip_with_holes(points: &[DVec3], loops: &[Vec<u32>]) -> Vec<[u32; 3]> {
    let Some(outer) = loops.first() else {
        return Vec::new();
    };
    if outer.len() < 3 {
        return Vec::new();
    }
    if outer.len() == 3 && loops.len() == 1 {
        return vec![[outer[0], outer[1], outer[2]]];
    }
    // Project on the plane of the outer loop (Newell normal), in a frame
    // centred on its first point so UTM coordinates keep their digits.
    let o = points[outer[0] as usize];
    let local: Vec<DVec3> = outer.iter().map(|&i| points[i as usize] - o).collect();
    let n = newell(&local).try_normalize().unwrap_or(DVec3::Z);
    let u = n.any_orthonormal_vector();
    let w = n.cross(u);
    let flat = |i: u32| {
        let p = points[i as usize] - o;
        (p.dot(u), p.dot(w))
    };
    let mut ring: Vec<u32> = outer.clone();
    // Holes, rightmost first (the classic bridging order).
    let mut holes: Vec<&Vec<u32>> = loops[1..].iter().filter(|h| h.len() >= 3).collect();
    holes.sort_by(|a, b| {
        let mx = |h: &Vec<u32>| h.iter().map(|&i| flat(i).0).fold(f64::MIN, f64::max);
        mx(b).total_cmp(&mx(a))
    });
    for h in holes {
        bridge(&mut ring, h, &flat);
    }
    ear_clip(&ring, &flat)
}

fn cross2(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> f64 {
    (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
}

fn segments_cross(a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)) -> bool {
    let (d1, d2) = (cross2(a, b, c), cross2(a, b, d));
    let (d3, d4) = (cross2(c, d, a), cross2(c, d, b));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Splices hole `h` into `ring` through a bridge from the hole's
/// rightmost vertex to the nearest ring vertex it can see.
fn bridge(ring: &mut Vec<u32>, h: &[u32], flat: &impl Fn(u32) -> (f64, f64)) {
    let (hi, _) = h
        .iter()
        .enumerate()
        .max_by(|a, b| flat(*a.1).0.total_cmp(&flat(*b.1).0))
        .expect("hole has vertices");
    let m = flat(h[hi]);
    let edges: Vec<(u32, u32)> = (0..ring.len())
        .map(|i| (ring[i], ring[(i + 1) % ring.len()]))
        .chain((0..h.len()).map(|i| (h[i], h[(i + 1) % h.len()])))
        .collect();
    let mut best: Option<(f64, usize)> = None;
    for (k, &r) in ring.iter().enumerate() {
        let p = flat(r);
        let d = (p.0 - m.0).powi(2) + (p.1 - m.1).powi(2);
        if best.is_some_and(|(bd, _)| bd <= d) {
            continue;
        }
        let visible = edges.iter().all(|&(a, b)| {
            a == r || b == r || a == h[hi] || b == h[hi] || !segments_cross(m, p, flat(a), flat(b))
        });
        if visible {
            best = Some((d, k));
        }
    }
    let k = best.map_or(0, |(_, k)| k);
    let mut spliced = Vec::with_capacity(ring.len() + h.len() + 2);
    spliced.extend_from_slice(&ring[..=k]);
    for j in 0..=h.len() {
        spliced.push(h[(hi + j) % h.len()]);
    }
    spliced.push(ring[k]);
    spliced.extend_from_slice(&ring[k + 1..]);
    *ring = spliced;
}

/// Ear clipping of a simple (possibly bridged) ring, counter-clockwise in
/// the flat frame.
fn ear_clip(ring: &[u32], flat: &impl Fn(u32) -> (f64, f64)) -> Vec<[u32; 3]> {
    let mut idx: Vec<u32> = ring.to_vec();
    let mut out = Vec::with_capacity(ring.len().saturating_sub(2));
    while idx.len() > 3 {
        let n = idx.len();
        let mut cut = None;
        let mut flattest = (f64::MIN, 0);
        for i in 0..n {
            let (a, b, c) = (idx[(i + n - 1) % n], idx[i], idx[(i + 1) % n]);
            let (pa, pb, pc) = (flat(a), flat(b), flat(c));
            let turn = cross2(pa, pb, pc);
            if turn > flattest.0 {
                flattest = (turn, i);
            }
            if turn <= 0.0 {
                continue;
            }
            let inside = idx.iter().any(|&q| {
                if q == a || q == b || q == c {
                    return false;
                }
                let pq = flat(q);
                cross2(pa, pb, pq) >= 0.0 && cross2(pb, pc, pq) >= 0.0 && cross2(pc, pa, pq) >= 0.0
            });
            if !inside {
                cut = Some(i);
                break;
            }
        }
        let i = cut.unwrap_or(flattest.1);
        out.push([idx[(i + n - 1) % n], idx[i], idx[(i + 1) % n]]);
        idx.remove(i);
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
}

/// Is `p` inside the rings (even–odd rule: a point inside an outer ring
/// and not inside its holes), floating point? For assigning triangles
/// and holes to polygons, not for exact decisions.
///
/// ```
/// use glam::DVec2;
/// use terrane::geom::polygon::inside_rings;
/// let sq = |a: f64, b: f64| vec![DVec2::splat(a), DVec2::new(b, a), DVec2::splat(b), DVec2::new(a, b)];
/// let rings = [sq(0.0, 4.0), sq(1.0, 2.0)];
/// assert!(inside_rings(DVec2::splat(3.0), &rings));
/// assert!(!inside_rings(DVec2::splat(1.5), &rings));
/// ```
pub fn inside_rings(p: glam::DVec2, rings: &[Vec<glam::DVec2>]) -> bool {
    let mut c = false;
    for r in rings {
        let n = r.len();
        for i in 0..n {
            let (a, b) = (r[i], r[(i + 1) % n]);
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                c = !c;
            }
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(points: &[DVec3], t: &[[u32; 3]]) -> f64 {
        t.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| points[i as usize]);
                (b - a).cross(c - a).z / 2.0
            })
            .sum()
    }

    #[test]
    fn ear_clipping_covers_non_convex_polygons_with_holes() {
        // A 4 × 4 square with a 1 × 1 hole in it, at UTM coordinates.
        let o = DVec3::new(500_000.0, 7_000_000.0, 12.0);
        let sq = |x0: f64, y0: f64, s: f64| {
            [(0., 0.), (s, 0.), (s, s), (0., s)].map(|(x, y)| o + DVec3::new(x0 + x, y0 + y, 0.0))
        };
        let mut pts = sq(0.0, 0.0, 4.0).to_vec();
        pts.extend(sq(1.5, 1.5, 1.0));
        let t = triangulate_with_holes(&pts, &[vec![0, 1, 2, 3], vec![7, 6, 5, 4]]);
        // 4 + 4 vertices, one hole: 8 + 2·1 − 2 triangles.
        assert_eq!(t.len(), 8);
        assert!((area(&pts, &t) - 15.0).abs() < 1e-6);
        assert!(t.iter().all(|t| {
            let [a, b, c] = t.map(|i| pts[i as usize]);
            (b - a).cross(c - a).z > 0.0
        }));
        // A comb (non-convex): every triangle inside, total area exact.
        let comb: Vec<DVec3> = [
            (0., 0.),
            (5., 0.),
            (5., 2.),
            (4., 2.),
            (4., 1.),
            (3., 1.),
            (3., 2.),
            (0., 2.),
        ]
        .iter()
        .map(|&(x, y)| DVec3::new(x, y, 0.0))
        .collect();
        let t = triangulate_with_holes(&comb, &[(0..8).collect()]);
        assert_eq!(t.len(), 6);
        assert!((area(&comb, &t) - 9.0).abs() < 1e-12);
    }

    #[test]
    fn newell_is_twice_the_vector_area_of_a_tilted_l_shape() {
        // An L-shaped hexagon (area 3) rotated about x by 30°: the normal
        // is the rotated z axis, its length twice the area.
        let (s, c) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
        let p: Vec<DVec3> = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)]
            .iter()
            .map(|&(x, y)| DVec3::new(x + 4e5, y * c, y * s))
            .collect();
        let n = newell(&p);
        assert!((n - DVec3::new(0.0, -s, c) * 6.0).length() < 1e-9);
        assert_eq!(newell(&p[..2]), DVec3::ZERO);
    }

    /// Exactly on one line (the three coordinate-plane projections).
    fn flat(t: [DVec3; 3]) -> bool {
        use crate::geom::intersect::orient2d;
        use crate::geom::predicates::Sign;
        use glam::DVec2;
        let on = |f: fn(DVec3) -> DVec2| orient2d(f(t[0]), f(t[1]), f(t[2])) == Sign::Zero;
        on(|p| DVec2::new(p.x, p.y)) && on(|p| DVec2::new(p.y, p.z)) && on(|p| DVec2::new(p.z, p.x))
    }

    /// A star-shaped polygon on the even points of an integer grid (one
    /// vertex per sector of at most 45°, radii 10 to 40), every other edge
    /// split at its midpoint — a grid point exactly on the edge — and, if
    /// asked, a square hole of half-width 2 around the centre (the star
    /// holds the disc of radius 10·cos 45°). Lifted onto the plane
    /// z = z0 + x/2 + y/4, which keeps every point exact, at UTM offsets.
    fn star(cells: &[(u8, u8)], hole: bool) -> Option<(Vec<DVec3>, Vec<Vec<u32>>, f64)> {
        let n = cells.len();
        let mut ring2: Vec<(i64, i64)> = Vec::new();
        for (k, &(r, a)) in cells.iter().enumerate() {
            let r = 10.0 + f64::from(r % 31);
            let theta =
                std::f64::consts::TAU * (k as f64 + 0.1 + 0.8 * f64::from(a) / 255.0) / n as f64;
            let even = |v: f64| 2 * (v / 2.0).round() as i64;
            ring2.push((even(r * theta.cos()), even(r * theta.sin())));
        }
        // Snapping can fold a narrow sector: only rings strictly star-shaped
        // about the centre (exact integer test) are simple for sure.
        let star_shaped = (0..n).all(|k| {
            let (a, b) = (ring2[k], ring2[(k + 1) % n]);
            a.0 * b.1 - a.1 * b.0 > 0
        });
        if !star_shaped {
            return None;
        }
        let mut outer: Vec<(i64, i64)> = Vec::new();
        for k in 0..n {
            let (a, b) = (ring2[k], ring2[(k + 1) % n]);
            outer.push(a);
            if k % 2 == 0 {
                outer.push(((a.0 + b.0) / 2, (a.1 + b.1) / 2));
            }
        }
        let lift = |(x, y): (i64, i64)| {
            let (x, y) = (x as f64, y as f64);
            DVec3::new(6.0e5 + x, 5.4e6 + y, 250.0 + x / 2.0 + y / 4.0)
        };
        let shoelace = |r: &[(i64, i64)]| -> f64 {
            (0..r.len())
                .map(|k| {
                    let (a, b) = (r[k], r[(k + 1) % r.len()]);
                    (a.0 * b.1 - a.1 * b.0) as f64
                })
                .sum::<f64>()
                / 2.0
        };
        let mut area = shoelace(&outer);
        let mut pts: Vec<DVec3> = outer.iter().map(|&q| lift(q)).collect();
        let mut loops = vec![(0..pts.len() as u32).collect::<Vec<u32>>()];
        if hole {
            let h = [(2, 2), (2, -2), (-2, -2), (-2, 2)];
            area += shoelace(&h);
            let base = pts.len() as u32;
            pts.extend(h.iter().map(|&q| lift(q)));
            loops.push((base..base + 4).collect());
        }
        Some((pts, loops, area))
    }

    proptest::proptest! {
        /// Exact triangulation of polygons with vertices on their edges:
        /// n + 2h − 2 triangles, none flat (exactly), each turned like the
        /// outer loop, together the polygon's area (shoelace of the grid
        /// coordinates, exact). The ear clipper gives no such guarantee.
        #[test]
        fn exact_triangulation_of_stars_with_collinear_vertices(
            cells in proptest::collection::vec((0u8..=255, 0u8..=255), 8..24),
            hole in proptest::bool::ANY,
        ) {
            let s = star(&cells, hole);
            proptest::prop_assume!(s.is_some());
            let (pts, loops, want) = s.unwrap();
            let t = triangulate_exact(&pts, &loops);
            let t = t.expect("a simple star polygon triangulates exactly");
            let total: usize = loops.iter().map(Vec::len).sum();
            proptest::prop_assert_eq!(t.len(), total + 2 * (loops.len() - 1) - 2);
            for tri in &t {
                let p = tri.map(|i| pts[i as usize]);
                proptest::prop_assert!(!flat(p), "{:?}", p);
                proptest::prop_assert!((p[1] - p[0]).cross(p[2] - p[0]).z > 0.0);
            }
            let got = area(&pts, &t);
            proptest::prop_assert!((got - want).abs() <= 1e-6 * want, "{} vs {}", got, want);
            proptest::prop_assert_eq!(triangulate_with_holes(&pts, &loops), t);
        }
    }

    #[test]
    fn exact_triangulation_refuses_a_polygon_touching_itself() {
        // A bow tie: its loop crosses itself.
        let p = [(0., 0.), (2., 2.), (2., 0.), (0., 2.)].map(|(x, y)| DVec3::new(x, y, 0.0));
        assert_eq!(triangulate_exact(&p, &[vec![0, 1, 2, 3]]), None);
        // Two vertices on one point.
        let q = [(0., 0.), (1., 0.), (1., 0.), (1., 1.)].map(|(x, y)| DVec3::new(x, y, 0.0));
        assert_eq!(triangulate_exact(&q, &[vec![0, 1, 2, 3]]), None);
        // The fallback still gives n − 2 triangles.
        assert_eq!(triangulate_with_holes(&p, &[vec![0, 1, 2, 3]]).len(), 2);
    }
}
