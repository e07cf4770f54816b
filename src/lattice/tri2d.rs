//! The 2-D triangulation of polygons from a lattice (MMT Figs. 12 and 15):
//! one mesh for a set of polygons that partition part of a plane (the
//! region polygons of a section), conforming to every boundary.
//!
//! 1. Every boundary edge `a b` is split into `⌈|ab| / h⌉` equal parts,
//!    computed from the lexicographically smaller end, so the two
//!    polygons on either side of a contact get the same points bit for
//!    bit: the mesh is conforming across contacts.
//! 2. The lattice points farther than `h / 2` from every boundary edge
//!    (an R*-tree of the edges) and inside a polygon are added.
//! 3. A constrained Delaunay triangulation (`spade`, exact predicates)
//!    of all points with every boundary sub-edge as a constraint; two
//!    constraints that cross (a cut's boundaries cross only by rounding,
//!    where two model faces nearly touch) are split at their crossing and
//!    counted ([`TriMesh2::crossings`]).
//! 4. Each triangle belongs to the polygon holding its centroid (even–odd
//!    over its rings); triangles in no polygon (outside, or in a hole no
//!    polygon fills) are dropped.

use std::collections::HashMap;

use glam::DVec2;
use rstar::primitives::Line;
use rstar::{PointDistance, RTree};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use super::templates::{points_2d, Lattice2};
use super::LatticeError;
use crate::geom::polygon::inside_rings;

/// A triangle mesh of polygons.
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh2 {
    /// Node positions.
    pub points: Vec<DVec2>,
    /// Triangles, counter-clockwise.
    pub triangles: Vec<[u32; 3]>,
    /// The polygon of each triangle (index into the input).
    pub polygon: Vec<usize>,
    /// Nodes on a boundary (kept in place by smoothing).
    pub fixed: Vec<bool>,
    /// Boundary edges that crossed another (by rounding, where two faces
    /// of the model nearly touch) and were split at the crossing.
    pub crossings: usize,
}

impl TriMesh2 {
    /// Area of the triangles of polygon `p`.
    pub fn area(&self, p: usize) -> f64 {
        self.triangles
            .iter()
            .zip(&self.polygon)
            .filter(|(_, &q)| q == p)
            .map(|(t, _)| self.signed_area(t))
            .sum()
    }

    fn signed_area(&self, t: &[u32; 3]) -> f64 {
        let [a, b, c] = t.map(|i| self.points[i as usize]);
        0.5 * (b - a).perp_dot(c - a)
    }

    /// Is every triangle strictly counter-clockwise (exact orientation)?
    pub fn is_valid(&self) -> bool {
        self.triangles.iter().all(|t| orient(self, t) > 0.0)
    }
}

/// Exact orientation of a triangle of `m`.
pub(super) fn orient(m: &TriMesh2, t: &[u32; 3]) -> f64 {
    let c = |i: u32| {
        let p = m.points[i as usize];
        robust::Coord { x: p.x, y: p.y }
    };
    robust::orient2d(c(t[0]), c(t[1]), c(t[2]))
}

/// Triangulates `polygons` (each: outer ring then holes, any
/// orientation) from a `lattice` of spacing `h` (see the
/// [module docs](self)).
pub fn triangulate(
    polygons: &[Vec<Vec<DVec2>>],
    lattice: Lattice2,
    h: f64,
) -> Result<TriMesh2, LatticeError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(LatticeError::Spacing(h));
    }
    // Work relative to the lower left corner: UTM digits stay.
    let all = polygons.iter().flatten().flatten();
    let (lo, hi) = all.fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(a, b), &p| (a.min(p), b.max(p)),
    );
    if !lo.is_finite() {
        return Ok(TriMesh2 {
            points: vec![],
            triangles: vec![],
            polygon: vec![],
            fixed: vec![],
            crossings: 0,
        });
    }
    let local: Vec<Vec<Vec<DVec2>>> = polygons
        .iter()
        .map(|p| {
            p.iter()
                .map(|r| r.iter().map(|&q| q - lo).collect())
                .collect()
        })
        .collect();
    // 1. Boundary points, shared across contacts.
    let mut points: Vec<DVec2> = Vec::new();
    let mut fixed: Vec<bool> = Vec::new();
    let mut index: HashMap<[u64; 2], u32> = HashMap::new();
    let mut id = |p: DVec2, fx: bool, points: &mut Vec<DVec2>, fixed: &mut Vec<bool>| -> u32 {
        *index
            .entry([p.x.to_bits(), p.y.to_bits()])
            .or_insert_with(|| {
                points.push(p);
                fixed.push(fx);
                points.len() as u32 - 1
            })
    };
    let mut constraints: Vec<[u32; 2]> = Vec::new();
    let mut edges: Vec<Line<[f64; 2]>> = Vec::new();
    for poly in &local {
        for ring in poly {
            let n = ring.len();
            for i in 0..n {
                let (a, b) = (ring[i], ring[(i + 1) % n]);
                if a == b {
                    continue;
                }
                let (s, e) = if (a.x, a.y) < (b.x, b.y) {
                    (a, b)
                } else {
                    (b, a)
                };
                let k = ((e - s).length() / h).ceil().max(1.0) as usize;
                let mut prev = id(s, true, &mut points, &mut fixed);
                for j in 1..=k {
                    let p = if j == k {
                        e
                    } else {
                        s + (e - s) * (j as f64 / k as f64)
                    };
                    let q = id(p, true, &mut points, &mut fixed);
                    constraints.push([prev.min(q), prev.max(q)]);
                    prev = q;
                }
                edges.push(Line::new(s.to_array(), e.to_array()));
            }
        }
    }
    constraints.sort();
    constraints.dedup();
    // 2. Lattice points clear of the boundaries, inside a polygon.
    let tree = RTree::bulk_load(edges);
    let extent = hi - lo;
    for p in points_2d(lattice, [[0.0, extent.x], [0.0, extent.y]], h)? {
        let clear = tree
            .nearest_neighbor(&p.to_array())
            .is_none_or(|l| l.distance_2(&p.to_array()) > 0.25 * h * h);
        if clear && local.iter().any(|poly| inside_rings(p, poly)) {
            id(p, false, &mut points, &mut fixed);
        }
    }
    // 3. Constrained Delaunay triangulation.
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    let mut handle_to_point: HashMap<usize, u32> = HashMap::new();
    let mut handles = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let hd = cdt
            .insert(Point2::new(p.x, p.y))
            .map_err(|e| LatticeError::Insert {
                x: p.x + lo.x,
                y: p.y + lo.y,
                why: format!("{e:?}"),
            })?;
        handle_to_point.entry(hd.index()).or_insert(i as u32);
        handles.push(hd);
    }
    let mut crossings = 0usize;
    for [a, b] in constraints {
        let (ha, hb) = (handles[a as usize], handles[b as usize]);
        if ha == hb {
            continue;
        }
        if cdt.can_add_constraint(ha, hb) {
            cdt.add_constraint(ha, hb);
        } else {
            // Boundaries of a cut cross only by rounding, where two faces
            // nearly touch: both are kept, split at their crossing.
            cdt.add_constraint_and_split(ha, hb, |p| p);
            crossings += 1;
        }
    }
    // Vertices the splits made lie on boundaries.
    for v in cdt.vertices() {
        let i = v.fix().index();
        if let std::collections::hash_map::Entry::Vacant(e) = handle_to_point.entry(i) {
            let p = v.position();
            e.insert(points.len() as u32);
            points.push(DVec2::new(p.x, p.y));
            fixed.push(true);
        }
    }
    // 4. Triangles by the polygon holding their centroid.
    let mut triangles = Vec::new();
    let mut polygon = Vec::new();
    for f in cdt.inner_faces() {
        let t = f.vertices().map(|v| handle_to_point[&v.fix().index()]);
        let c = (points[t[0] as usize] + points[t[1] as usize] + points[t[2] as usize]) / 3.0;
        if let Some(k) = local.iter().position(|poly| inside_rings(c, poly)) {
            triangles.push(t);
            polygon.push(k);
        }
    }
    Ok(TriMesh2 {
        points: points.into_iter().map(|p| p + lo).collect(),
        triangles,
        polygon,
        fixed,
        crossings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<DVec2> {
        vec![
            DVec2::new(x0, y0),
            DVec2::new(x1, y0),
            DVec2::new(x1, y1),
            DVec2::new(x0, y1),
        ]
    }

    #[test]
    fn two_polygons_share_their_contact_nodes() {
        // Two rectangles sharing the edge x = 4 (one with a hole).
        let left = vec![rect(0.0, 0.0, 4.0, 3.0), rect(1.0, 1.0, 2.0, 2.0)];
        let right = vec![rect(4.0, 0.0, 9.0, 3.0)];
        let m = triangulate(&[left, right], Lattice2::Square, 0.5).unwrap();
        assert!(m.is_valid());
        assert!((m.area(0) - 11.0).abs() < 1e-9, "{}", m.area(0));
        assert!((m.area(1) - 15.0).abs() < 1e-9, "{}", m.area(1));
        // Every node on x = 4 is a node of triangles on both sides.
        for (i, p) in m.points.iter().enumerate() {
            if p.x == 4.0 {
                let sides: std::collections::HashSet<usize> = m
                    .triangles
                    .iter()
                    .zip(&m.polygon)
                    .filter(|(t, _)| t.contains(&(i as u32)))
                    .map(|(_, &k)| k)
                    .collect();
                assert!(
                    sides.len() == 2 || p.y == 0.0 || p.y == 3.0,
                    "{p}: {sides:?}"
                );
            }
        }
        // The hole is empty.
        assert!(m.triangles.iter().all(|t| {
            let c =
                (m.points[t[0] as usize] + m.points[t[1] as usize] + m.points[t[2] as usize]) / 3.0;
            !(c.x > 1.0 && c.x < 2.0 && c.y > 1.0 && c.y < 2.0)
        }));
    }

    #[test]
    fn boundaries_crossing_by_rounding_are_split_not_refused() {
        // B's left side wiggles across A's right side (x = 2) at y = 1.
        let a = vec![rect(0.0, 0.0, 2.0, 2.0)];
        let b = vec![vec![
            DVec2::new(2.0, 0.0),
            DVec2::new(4.0, 0.0),
            DVec2::new(4.0, 2.0),
            DVec2::new(2.0, 2.0),
            DVec2::new(2.000001, 1.5),
            DVec2::new(1.999997, 0.5),
        ]];
        // Spacing 0.4: the wiggle's pieces end at y = 7/6 and 5/6, both
        // left of x = 2, so a piece crosses A's side.
        let m = triangulate(&[a, b], Lattice2::Hexagonal, 0.4).unwrap();
        assert!(m.crossings >= 1);
        assert!(m.is_valid());
        assert!((m.area(0) + m.area(1) - 8.0).abs() < 1e-5);
    }
}
