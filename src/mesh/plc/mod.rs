//! The piecewise linear complex (PLC) a tetrahedral mesh must conform to:
//! points, planar polygonal facets that each realise one model face and
//! separate two regions, and one seed point strictly inside every region.
//!
//! Orientation follows the topology: a facet's polygon is listed so that
//! its right-hand normal points into `front`; `back` lies behind it
//! ([`crate::topology::Topology::face_regions`]).
//!
//! # Clean-up of reconstructed models
//!
//! A Voronoi reconstruction's faces have rounded circumcentres as
//! vertices, and nearly co-spherical sites (regular sections and maps)
//! give faces that are non-planar by ~1e-4 m, needles, millimetre faces,
//! and pairs of faces closer than the rounding. [`Plc::from_model`] runs,
//! in this order (δ_w = [`WELD_TOLERANCE`]·d, δ_n = [`NEEDLE_TOLERANCE`]·d,
//! d the bounding-box diagonal):
//!
//! 1. [`Plc::weld`]: the endpoints of facet edges shorter than δ_w
//!    merged, into clusters whose every point is within δ_w of the
//!    cluster's kept point (a point moves < δ_w). Points that are merely
//!    close without an edge between them are *not* merged: that removes
//!    no small feature, it pinches two sheets of faces together, and on
//!    the smoothed demo model (whose triangles are exactly free of
//!    self-intersections) it made 94 pairs of triangles cross.
//! 2. [`Plc::collapse_needles`]: a facet within δ_n of a line is dropped
//!    and its vertices inserted into the neighbours' edges between two of
//!    them — *only if* every changed neighbour stays a simple polygon with
//!    no repeated vertex that triangulates (exact `orient2d` in its
//!    projection); otherwise the needle is kept as it is (it is a valid
//!    facet of positive area). No point moves.
//! 3. [`Plc::split_non_planar_facets`]: facets off their plane by more
//!    than the planarity tolerance become triangles; then
//!    [`Plc::split_covered_corners`]: a corner of a facet that a
//!    triangular facet lies on becomes its own triangle. No point moves.
//! 4. [`Plc::cancel_coincident_facets`], then
//!    [`Plc::cancel_coincident_triangles`]: two facets (or two triangles
//!    of facets) on the same vertices are summed as oriented chains; a
//!    zero sum (a pocket of zero thickness) removes both, a sum `+X −Y`
//!    (a region of zero thickness between them) leaves one triangle
//!    between X and Y. Combinatorial; no point moves.
//! 5. Refused edits ([`Plc::cleaned`]): the result is tested exactly for
//!    facets that intersect other than in shared vertices and edges (the
//!    test of [`Plc::validate`]). The raw model's faces do not intersect,
//!    so such a pair was made by an edit: on the raw demo model at
//!    1000 m, collapsing needles inserted vertices ~0.6 m apart into a
//!    neighbour, whose new triangles crossed an adjacent non-planar face
//!    (153 pairs after step 2). Each face of such a pair gets one level
//!    more of refusal and the clean-up runs again from the raw PLC —
//!    level 1: no needle collapse changes its facets (the needle stays);
//!    level 2: its points are not welded either; level 3: its neighbours
//!    (faces sharing a point) get level 2 — until no pair is left, no
//!    level can rise, or after 8 rounds (then [`Plc::validate`] reports
//!    the pair). Refusing an edit only keeps a part of the model as it
//!    was, so the error bound below still holds.
//!
//! Error bound: only step 1 moves points (each by < δ_w), and step 2
//! replaces a needle by a chain of its own vertices, all within δ_n of its
//! axis; steps 3–4 leave every region's boundary chain unchanged, and
//! step 5 only leaves edits out. So every point of a region's cleaned
//! boundary is within δ = δ_w + δ_n of its model boundary and conversely,
//! and the region's volume changes by at most about δ·A (A its boundary
//! area; the tests assert 2δ·A). On the demo model (47 km diagonal:
//! δ_w = δ_n = 47 cm) the measured change at 8000 m is ≤ 4e-8 relative, far
//! below the bound. (Before the weld kept clusters within δ_w of their
//! point, a chain of close points could move a point by more than δ_w.)
//!
//! Every decision that matters (simplicity, triangulation, intersection,
//! ray parity) stays on exact predicates; the tolerances only choose
//! *which* edits to try, and [`Plc::validate`] decides, exactly, whether
//! the result can be meshed.

use super::MeshError;
use crate::geom::intersect::{in_closed_triangle, orient2d, Projection};
use crate::geom::polygon::newell;
use crate::geom::polyhedron::{count_crossings, RayCount};
use crate::geom::predicates::Sign;
use crate::topology::{FaceId, Model, RegionId, VertexId};
use glam::{DVec2, DVec3};
use std::collections::HashMap;

mod repair;

/// One planar polygon of the PLC.
#[derive(Clone, Debug, PartialEq)]
pub struct Facet {
    /// Indices into [`Plc::points`], one boundary cycle without holes.
    pub polygon: Vec<u32>,
    /// The model face this facet realises (`None` for hand-made PLCs).
    pub face: Option<FaceId>,
    /// The region the right-hand normal of `polygon` points into.
    pub front: RegionId,
    /// The region behind the facet.
    pub back: RegionId,
}

impl Facet {
    /// True when both sides are the same region: a dangling face (a fault
    /// ending inside a formation) that the mesh must respect internally.
    pub fn is_dangling(&self) -> bool {
        self.front == self.back
    }
}

/// A point strictly inside one region, with the region's volume bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RegionSeed {
    /// The region.
    pub region: RegionId,
    /// A point strictly inside it (local frame).
    pub point: DVec3,
    /// Largest tetrahedron volume allowed in this region, if any.
    pub max_volume: Option<f64>,
}

/// A multi-region PLC in a local frame (`origin` + point = user coordinates).
///
/// ```
/// use terrane::mesh::Plc;
/// use terrane::mesh::testing::unit_cube;
/// let (model, r) = unit_cube();
/// let plc = Plc::from_model(&model).unwrap();
/// assert_eq!((plc.points.len(), plc.facets.len(), plc.seeds.len()), (8, 6, 1));
/// assert_eq!(plc.seeds[0].region, r);
/// plc.validate().unwrap();
/// assert!((plc.region_volume(r) - 1.0).abs() < 1e-15);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plc {
    /// Offset of the local frame (the model's `geometry.origin`).
    pub origin: DVec3,
    /// Vertex positions, local frame.
    pub points: Vec<DVec3>,
    /// Facets.
    pub facets: Vec<Facet>,
    /// One seed per region to mesh.
    pub seeds: Vec<RegionSeed>,
}

/// Ends of facet edges shorter than this fraction of the PLC's
/// bounding-box diagonal are merged before meshing ([`Plc::weld`]): 47 cm
/// on the 47 km demo, far below any geological resolution, far above the
/// rounding of Voronoi vertices. The same as [`NEEDLE_TOLERANCE`]: with
/// 1e-6 (4.7 cm), a non-planar face of the raw 1000 m demo with two
/// corners 24 cm apart was split into triangles, one of them a needle
/// 500 m long at 0.02°, and TetGen 1.5's segment recovery, splitting the
/// two long sides again and again, failed ("Insert point" on an existing
/// vertex, then a crash in its memory pools).
pub const WELD_TOLERANCE: f64 = 1e-5;

/// Facets narrower than this fraction of the diagonal are needles and
/// collapsed ([`Plc::collapse_needles`]): 50 cm on a 50 km model. Larger
/// than [`WELD_TOLERANCE`] because collapsing moves no point; it only
/// lets the needle's two sides meet.
pub const NEEDLE_TOLERANCE: f64 = 1e-5;

/// Directions tried by the ray-parity test; irrational-looking ratios make
/// a ray through a PLC edge or vertex unlikely, and the test moves to the
/// next one when the exact predicates report such a degenerate ray.
const RAY_DIRECTIONS: [[f64; 3]; 6] = [
    [0.577_350_3, 0.377_964_5, 0.723_606_8],
    [-0.309_017, 0.866_025_4, 0.393_319_9],
    [0.707_106_9, -0.587_785_3, 0.394_105_9],
    [-0.618_034, -0.414_213_6, -0.667_261_2],
    [0.123_456_8, 0.987_654_3, -0.097_531],
    [0.841_470_9, 0.540_302_3, -0.070_737_2],
];

impl Plc {
    /// The PLC of every face of `model`: one facet per face (its outer
    /// loop; faces with holes are rejected), points in the model's local
    /// frame, and a seed for every region other than the exterior that
    /// has at least one boundary face.
    ///
    /// Seeds: for each region, its boundary triangles (facets triangulated
    /// by ear clipping) are tried largest first; from the centroid of one
    /// the seed steps inward along the region's inner normal by the
    /// triangle's inradius, halving the step up to 30 times, until the
    /// exact ray-parity test ([`Plc::contains`]) puts it strictly inside.
    ///
    /// # Errors
    /// [`MeshError::MissingPosition`], [`MeshError::FaceWithHoles`],
    /// [`MeshError::Empty`], [`MeshError::NoSeed`]; the facets themselves
    /// are checked by [`Plc::validate`], which callers run next.
    pub fn from_model(model: &Model) -> Result<Plc, MeshError> {
        let t = &model.topology;
        let mut index: HashMap<VertexId, u32> = HashMap::new();
        let mut plc = Plc {
            origin: model.geometry.origin,
            ..Plc::default()
        };
        for f in t.faces() {
            let loops = t.face_loops(f);
            if loops.len() != 1 {
                return Err(MeshError::FaceWithHoles {
                    face: f,
                    loops: loops.len(),
                });
            }
            let mut polygon = Vec::with_capacity(loops[0].len());
            for &v in &loops[0] {
                let i = match index.get(&v) {
                    Some(&i) => i,
                    None => {
                        let p = model
                            .position(v)
                            .ok_or(MeshError::MissingPosition { vertex: v })?;
                        let i = plc.points.len() as u32;
                        plc.points.push(p);
                        index.insert(v, i);
                        i
                    }
                };
                polygon.push(i);
            }
            let (front, back) = t.face_regions(f);
            plc.facets.push(Facet {
                polygon,
                face: Some(f),
                front,
                back,
            });
        }
        if plc.facets.is_empty() {
            return Err(MeshError::Empty);
        }
        let mut plc = plc.cleaned();
        if plc.facets.is_empty() {
            return Err(MeshError::Empty);
        }
        let regions = plc.regions();
        let tris = plc.triangulate_facets()?;
        for r in regions {
            let point = plc.find_seed(r, &tris)?;
            plc.seeds.push(RegionSeed {
                region: r,
                point,
                max_volume: None,
            });
        }
        Ok(plc)
    }

    /// Regions of the PLC other than the exterior, in id order.
    pub fn regions(&self) -> Vec<RegionId> {
        let mut r: Vec<RegionId> = self
            .facets
            .iter()
            .flat_map(|f| [f.front, f.back])
            .filter(|&r| r != RegionId::EXTERIOR)
            .collect();
        r.sort();
        r.dedup();
        r
    }

    /// Newell normal of facet `i` (length = twice its area), computed
    /// relative to its first vertex.
    pub fn facet_normal(&self, i: usize) -> DVec3 {
        let p: Vec<DVec3> = self.facets[i]
            .polygon
            .iter()
            .map(|&v| self.points[v as usize])
            .collect();
        newell(&p)
    }

    /// Every facet cut into triangles by ear clipping, in the facet's own
    /// orientation. Ears are chosen with exact `orient2d` on the polygon
    /// projected along its dominant normal axis (a projection keeps the
    /// exact coordinates, so the decisions are exact for planar facets).
    ///
    /// # Errors
    /// [`MeshError::DegenerateFacet`] for a facet of zero area and
    /// [`MeshError::SelfIntersectingFacet`] when no ear can be found (the
    /// polygon is not simple).
    pub fn triangulate_facets(&self) -> Result<Vec<Vec<[u32; 3]>>, MeshError> {
        (0..self.facets.len())
            .map(|i| self.triangulate_facet(i))
            .collect()
    }

    /// The triangles of facet `i`: for polygons of up to 64 vertices the
    /// triangulation maximising the worst triangle shape (dynamic
    /// programming over the polygon's diagonals, every triangle exactly
    /// counter-clockwise in the facet's projection, which for a simple
    /// polygon makes the triangles tile it), else — or when no such
    /// triangulation exists — ear clipping, fattest ear first.
    ///
    /// Maximising the worst shape matters for Voronoi faces: their
    /// vertices include points at nearly straight angles (where the edges
    /// of other faces end on theirs), and a triangle of three such points
    /// is a needle that overlaps its neighbour's.
    pub fn triangulate_facet(&self, i: usize) -> Result<Vec<[u32; 3]>, MeshError> {
        let poly = &self.facets[i].polygon;
        let n = self.facet_normal(i);
        if n.length().is_nan() || n.length() <= 0.0 {
            return Err(MeshError::DegenerateFacet {
                facet: i,
                reason: "zero area".into(),
            });
        }
        let proj = Projection::dominant(n);
        let q: Vec<DVec2> = poly
            .iter()
            .map(|&v| proj.apply(self.points[v as usize]))
            .collect();
        if poly.len() <= MAXMIN_VERTICES {
            let p: Vec<DVec3> = poly.iter().map(|&v| self.points[v as usize]).collect();
            if let Some(t) = maxmin_triangulation(&q, &p) {
                return Ok(t.into_iter().map(|t| t.map(|k| poly[k])).collect());
            }
        }
        let mut ring: Vec<usize> = (0..poly.len()).collect();
        let mut out = Vec::with_capacity(poly.len().saturating_sub(2));
        while ring.len() > 3 {
            let m = ring.len();
            let is_ear = |k: usize| {
                let (a, b, c) = (ring[(k + m - 1) % m], ring[k], ring[(k + 1) % m]);
                if orient2d(q[a], q[b], q[c]) != Sign::Positive {
                    return false;
                }
                // No other vertex of the ring in the closed triangle: a
                // vertex on its boundary would make the diagonal cut it.
                ring.iter().all(|&o| {
                    o == a
                        || o == b
                        || o == c
                        || q[o] == q[a]
                        || q[o] == q[c]
                        || !in_closed_triangle(q[a], q[b], q[c], q[o])
                })
            };
            // The fattest ear, not the first: Voronoi faces have vertices
            // at (nearly) straight angles where other faces meet their
            // edges, and cutting such a vertex off first leaves a needle
            // triangle that the neighbouring face's needle then overlaps.
            let shape = |k: usize| {
                let [a, b, c] = [ring[(k + m - 1) % m], ring[k], ring[(k + 1) % m]]
                    .map(|j| self.points[poly[j] as usize]);
                triangle_shape(a, b, c)
            };
            let ear = (0..m)
                .filter(|&k| is_ear(k))
                .map(|k| (k, shape(k)))
                .max_by(|x, y| x.1.total_cmp(&y.1))
                .map(|(k, _)| k);
            let Some(k) = ear else {
                return Err(MeshError::SelfIntersectingFacet {
                    facet: i,
                    reason: "no ear found: the polygon is not simple".into(),
                });
            };
            let (a, b, c) = (ring[(k + m - 1) % m], ring[k], ring[(k + 1) % m]);
            out.push([poly[a], poly[b], poly[c]]);
            ring.remove(k);
        }
        let (a, b, c) = (ring[0], ring[1], ring[2]);
        if orient2d(q[a], q[b], q[c]) != Sign::Positive {
            return Err(MeshError::SelfIntersectingFacet {
                facet: i,
                reason: "the last ear is flat or inverted".into(),
            });
        }
        out.push([poly[a], poly[b], poly[c]]);
        Ok(out)
    }

    /// The boundary triangles of region `r`, oriented with outward
    /// normals; dangling facets (same region on both sides) are left out.
    pub fn region_boundary(&self, r: RegionId, tris: &[Vec<[u32; 3]>]) -> Vec<[u32; 3]> {
        let mut out = Vec::new();
        for (f, ts) in self.facets.iter().zip(tris) {
            if f.is_dangling() {
                continue;
            }
            if f.back == r {
                out.extend(ts.iter().copied());
            } else if f.front == r {
                out.extend(ts.iter().map(|t| [t[0], t[2], t[1]]));
            }
        }
        out
    }

    /// The volume of region `r` by the divergence theorem over its outward
    /// boundary polygons, relative to one of its vertices.
    pub fn region_volume(&self, r: RegionId) -> f64 {
        let mut origin = None;
        let mut six_v = 0.0;
        for f in &self.facets {
            if f.is_dangling() || (f.back != r && f.front != r) {
                continue;
            }
            let sign = if f.back == r { 1.0 } else { -1.0 };
            let p: Vec<DVec3> = f.polygon.iter().map(|&v| self.points[v as usize]).collect();
            let o = *origin.get_or_insert(p[0]);
            let q0 = p[0] - o;
            for i in 1..p.len() - 1 {
                six_v += sign * q0.dot((p[i] - o).cross(p[i + 1] - o));
            }
        }
        six_v / 6.0
    }

    /// Exact point-in-region test by ray parity: `Some(true)` strictly
    /// inside, `Some(false)` strictly outside, `None` on the boundary (or
    /// if every ray direction tried is degenerate).
    ///
    /// The ray is the segment from `p` to a point beyond the PLC's bounding
    /// box; a crossing counts when the segment and a boundary triangle meet
    /// in one interior point, decided by exact `orient3d`. A ray through a
    /// triangle's edge or vertex is discarded for the next direction.
    pub fn contains(&self, r: RegionId, p: DVec3, tris: &[Vec<[u32; 3]>]) -> Option<bool> {
        let boundary = self.region_boundary(r, tris);
        let (lo, hi) = self.points.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &q| (lo.min(q), hi.max(q)),
        );
        let reach = 2.0 * (hi - lo).length() + (p - lo).length() + 1.0;
        for d in RAY_DIRECTIONS {
            let far = p + DVec3::from_array(d) * reach;
            let triangles = boundary.iter().map(|t| t.map(|v| self.points[v as usize]));
            match count_crossings(p, far, triangles) {
                RayCount::Crossings { count, .. } => return Some(count % 2 == 1),
                RayCount::OnSurface => return None,
                RayCount::Degenerate => continue,
            }
        }
        None
    }

    fn find_seed(&self, r: RegionId, tris: &[Vec<[u32; 3]>]) -> Result<DVec3, MeshError> {
        let mut boundary = self.region_boundary(r, tris);
        let area = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|v| self.points[v as usize]);
            (b - a).cross(c - a).length()
        };
        boundary.sort_by(|x, y| area(y).total_cmp(&area(x)));
        for t in boundary.iter().take(16) {
            let [a, b, c] = t.map(|v| self.points[v as usize]);
            let n = (b - a).cross(c - a);
            let len = n.length();
            if len.is_nan() || len <= 0.0 {
                continue;
            }
            let perimeter = (b - a).length() + (c - b).length() + (a - c).length();
            let mut step = len / perimeter; // the inradius: 2·area / perimeter
            let centroid = (a + b + c) / 3.0;
            let inward = -n / len;
            for _ in 0..30 {
                let p = centroid + inward * step;
                if self.contains(r, p, tris) == Some(true) {
                    return Ok(p);
                }
                step *= 0.5;
            }
        }
        Err(MeshError::NoSeed { region: r })
    }
}

/// Shape quality of a triangle in 3D: `4√3 · area / Σ edge²`, 1 for an
/// equilateral triangle, 0 for a degenerate one (vertices relative to the
/// first, so large offsets cancel first).
fn triangle_shape(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (u, v) = (b - a, c - a);
    let sum = u.length_squared() + v.length_squared() + (c - b).length_squared();
    if sum > 0.0 {
        2.0 * 3f64.sqrt() * u.cross(v).length() / sum
    } else {
        0.0
    }
}

/// Facets up to this size are triangulated by [`maxmin_triangulation`]
/// (O(n³)); larger ones by ear clipping.
const MAXMIN_VERTICES: usize = 64;

/// The triangulation of the simple polygon `q` (projected, counter-
/// clockwise; `p` the same vertices in 3D) that maximises the smallest
/// [`triangle_shape`], with every triangle exactly counter-clockwise in
/// `q`; `None` when no triangulation has only such triangles. Indices are
/// positions in the polygon.
///
/// Why positive triangles suffice: every point of the plane is covered by
/// as many positive triangles as the boundary winds around it (the
/// triangles' boundaries sum to the polygon's), which is 1 inside a simple
/// counter-clockwise polygon and 0 outside, so the triangles tile it.
fn maxmin_triangulation(q: &[DVec2], p: &[DVec3]) -> Option<Vec<[usize; 3]>> {
    let n = q.len();
    if n < 3 {
        return None;
    }
    // best[i][j]: the best worst shape of the sub-polygon i..=j, and the
    // apex k of the triangle on the chord i–j.
    let mut best = vec![vec![(f64::INFINITY, usize::MAX); n]; n];
    for len in 2..n {
        for i in 0..n - len {
            let j = i + len;
            let mut cell = (f64::NEG_INFINITY, usize::MAX);
            for k in i + 1..j {
                let (l, r) = (best[i][k].0, best[k][j].0);
                if l == f64::NEG_INFINITY || r == f64::NEG_INFINITY {
                    continue;
                }
                if orient2d(q[i], q[k], q[j]) != Sign::Positive {
                    continue;
                }
                let worst = triangle_shape(p[i], p[k], p[j]).min(l).min(r);
                if worst > cell.0 || cell.1 == usize::MAX {
                    cell = (worst, k);
                }
            }
            best[i][j] = cell;
        }
    }
    if best[0][n - 1].1 == usize::MAX {
        return None;
    }
    let mut out = Vec::with_capacity(n - 2);
    let mut stack = vec![(0, n - 1)];
    while let Some((i, j)) = stack.pop() {
        if j - i < 2 {
            continue;
        }
        let k = best[i][j].1;
        out.push([i, k, j]);
        stack.push((i, k));
        stack.push((k, j));
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(r: RegionId) -> Plc {
        Plc {
            points: vec![
                DVec3::ZERO,
                DVec3::new(1.0, 0.0, 0.0),
                DVec3::new(1.0, 1.0, 0.0),
                DVec3::new(0.0, 1.0, 0.0),
            ],
            facets: vec![Facet {
                polygon: vec![0, 1, 2, 3],
                face: None,
                front: r,
                back: RegionId::EXTERIOR,
            }],
            ..Plc::default()
        }
    }

    #[test]
    fn coincident_triangles_cancel_or_merge() {
        let (x, y, z) = (RegionId(1), RegionId(2), RegionId(3));
        // A triangle on the square's ear, reversed, same regions: cancels.
        let mut plc = square(x);
        let ear = plc.triangulate_facet(0).unwrap()[0];
        plc.facets.push(Facet {
            polygon: vec![ear[0], ear[2], ear[1]],
            face: None,
            front: x,
            back: RegionId::EXTERIOR,
        });
        assert_eq!(plc.cancel_coincident_triangles(), 2);
        assert_eq!(plc.facets.len(), 1);
        assert_eq!(plc.facets[0].polygon.len(), 3);
        // The same triangle between (X|Z) and (Z|Y): one facet (X|Y) left.
        let mut plc = square(x);
        plc.facets[0].back = z;
        plc.facets.push(Facet {
            polygon: ear.to_vec(),
            face: None,
            front: z,
            back: y,
        });
        assert_eq!(plc.cancel_coincident_triangles(), 2);
        assert_eq!(plc.facets.len(), 2);
        let merged = plc.facets.last().unwrap();
        assert_eq!((merged.front, merged.back), (x, y));
        // Same regions, same orientation: nothing cancels.
        let mut plc = square(x);
        plc.facets.push(Facet {
            polygon: ear.to_vec(),
            face: None,
            front: x,
            back: RegionId::EXTERIOR,
        });
        assert_eq!(plc.cancel_coincident_triangles(), 0);
        assert_eq!(plc.facets.len(), 2);
    }

    #[test]
    fn coincident_facets_cancel_only_with_opposite_contributions() {
        let r = RegionId(1);
        let mut plc = square(r);
        let mut twin = plc.facets[0].clone();
        std::mem::swap(&mut twin.front, &mut twin.back);
        plc.facets.push(twin);
        assert_eq!(plc.cancel_coincident_facets(), 2);
        assert!(plc.facets.is_empty());
        let mut plc = square(r);
        plc.facets.push(plc.facets[0].clone());
        assert_eq!(plc.cancel_coincident_facets(), 0);
    }

    #[test]
    fn needle_is_kept_when_collapsing_it_would_fold_a_neighbour() {
        let r = RegionId(1);
        let p = |x: f64, y: f64| DVec3::new(x, y, 0.0);
        // Needle 0–2–1 (1 just below the line 0–2); its neighbour on edge
        // 2–0 is a W whose middle spike 4 reaches above vertex 1, so
        // inserting 1 into the neighbour's edge would cross the spike.
        let facet = |polygon: Vec<u32>| Facet {
            polygon,
            face: None,
            front: r,
            back: RegionId::EXTERIOR,
        };
        let mut plc = Plc {
            points: vec![
                p(0.0, 0.0),
                p(1.0, -1e-7),
                p(2.0, 0.0),
                p(0.5, -1.0),
                p(1.0, -5e-8),
                p(1.5, -1.0),
            ],
            facets: vec![facet(vec![0, 2, 1]), facet(vec![2, 0, 3, 4, 5])],
            ..Plc::default()
        };
        plc.check_simple(1).unwrap();
        let before = plc.clone();
        assert_eq!(plc.collapse_needles(1e-3), 0);
        assert_eq!(plc, before);
        // Without the spike the same needle goes, and the neighbour takes
        // its vertex.
        plc.points[4] = p(1.0, -0.5);
        assert_eq!(plc.collapse_needles(1e-3), 1);
        assert_eq!(plc.facets.len(), 1);
        assert_eq!(plc.facets[0].polygon, vec![2, 1, 0, 3, 4, 5]);
        plc.check_simple(0).unwrap();
    }
}
