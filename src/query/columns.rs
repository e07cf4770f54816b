//! Point location by vertical ray shooting on the boundary representation.
//!
//! Every face is triangulated (a fan: raw Voronoi faces are planar convex
//! polygons, smoothed faces are triangles already) and the triangles' map
//! (xy) boxes go into an R*-tree. A vertical column at (x, y) crosses the
//! triangles whose map projection holds (x, y); sorted by height, the
//! crossings cut the column into intervals, each inside the region on
//! that side of the face below it. Because the answer comes from the
//! faces, it is the region of the model actually given (smoothed or raw),
//! not that of the nearest site.
//!
//! # Ties
//!
//! A column through an edge or vertex of the projected triangles would be
//! counted by several triangles of one sheet, or by none. The query point
//! is perturbed symbolically to `(x + ε, y + ε²)`: a perturbed point lies
//! on no line through two vertices, so it is strictly inside exactly one
//! triangle of each sheet of surface above it. With exact
//! `robust::orient2d`, a zero orientation is resolved by the sign of the
//! perturbation's first non-vanishing term: `−(b_y − a_y)`, then
//! `b_x − a_x` (edges are half-open by this lexicographic rule). Heights
//! at the perturbed point are `z + ε ∂z/∂x + ε² ∂z/∂y`, so crossings at one
//! height (a column through an edge where sheets meet) are ordered by
//! their slopes. Triangles whose projection has zero area (vertical faces)
//! hold no perturbed point and are left out.
//!
//! Positions are those of the model's local frame; world queries are
//! moved into it first, so UTM coordinates keep their digits.

use crate::geom::Aabb;
use crate::topology::{FaceId, Model, RegionId, VertexId};
use glam::DVec3;
use rayon::prelude::*;
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};
use thiserror::Error;

/// Why a model cannot be prepared for ray shooting.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum QueryError {
    /// A face has inner loops: a fan triangulation would cover its holes.
    #[error("face {face:?} has holes; point location needs faces without inner loops (split the face, or smooth the model, which triangulates it)")]
    FaceWithHoles {
        /// The face.
        face: FaceId,
    },
    /// A vertex of a face has no position.
    #[error("vertex {vertex:?} of face {face:?} has no position; the model's geometry is incomplete (load it again or rebuild it)")]
    MissingPosition {
        /// The face.
        face: FaceId,
        /// The vertex.
        vertex: VertexId,
    },
}

/// One crossing of a vertical column with a face of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// Height of the crossing (world coordinates).
    pub z: f64,
    /// The face crossed.
    pub face: FaceId,
    /// The region just below the crossing.
    pub below: RegionId,
    /// The region just above it.
    pub above: RegionId,
    /// Slopes of the face at the crossing (symbolic tie break).
    slope: [f64; 2],
}

impl Crossing {
    /// A crossing with no slope (tests of code that walks crossings).
    #[cfg(test)]
    pub(crate) fn new(z: f64, face: FaceId, below: RegionId, above: RegionId) -> Crossing {
        Crossing {
            z,
            face,
            below,
            above,
            slope: [0.0; 2],
        }
    }
}

/// A triangle with its projection counter-clockwise seen from above.
#[derive(Clone, Copy, Debug)]
struct Tri {
    p: [DVec3; 3],
    face: FaceId,
    below: RegionId,
    above: RegionId,
}

type Entry = GeomWithData<Rectangle<[f64; 2]>, u32>;

/// Exact point location in a model's regions by vertical ray shooting
/// (see the [module docs](self)).
///
/// ```
/// use glam::DVec3;
/// use terrane::data::FormationId;
/// use terrane::geom::Aabb;
/// use terrane::query::ColumnLocator;
/// use terrane::topology::{Model, RegionId};
/// let mut m = Model::new();
/// let r = m.add_region(Some(FormationId(0)));
/// let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
/// let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x)).collect();
/// for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
///     m.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r).unwrap();
/// }
/// let loc = ColumnLocator::new(&m, &Aabb { min: DVec3::ZERO, max: DVec3::ONE }).unwrap();
/// // The column through the vertex (0, 0) meets each sheet once.
/// assert_eq!(loc.crossings(0.0, 0.0).len(), 2);
/// assert_eq!(loc.locate(&[DVec3::new(0.1, 0.1, 0.1), DVec3::splat(2.0)]), vec![Some(r), None]);
/// ```
pub struct ColumnLocator {
    origin: DVec3,
    /// The model box in the local frame.
    bounds: Aabb,
    tris: Vec<Tri>,
    tree: RTree<Entry>,
}

/// The largest double below `v` (`f64::next_down`, stable only since
/// Rust 1.86).
fn next_down(v: f64) -> f64 {
    if v.is_nan() || v == f64::NEG_INFINITY {
        v
    } else if v == 0.0 {
        -f64::from_bits(1)
    } else if v > 0.0 {
        f64::from_bits(v.to_bits() - 1)
    } else {
        f64::from_bits(v.to_bits() + 1)
    }
}

/// Is the perturbed query `q + (ε, ε²)` strictly left of `a → b`?
fn left_of(a: [f64; 2], b: [f64; 2], q: [f64; 2]) -> bool {
    let c = |p: [f64; 2]| robust::Coord { x: p[0], y: p[1] };
    let o = robust::orient2d(c(a), c(b), c(q));
    if o != 0.0 {
        return o > 0.0;
    }
    // orient(a, b, q + δ) = orient(a, b, q) + (b_x − a_x) δ_y − (b_y − a_y) δ_x.
    if b[1] != a[1] {
        b[1] < a[1]
    } else {
        b[0] > a[0]
    }
}

impl ColumnLocator {
    /// Prepares `model` for point location inside `bounds` (the model box,
    /// world coordinates): fans its faces and indexes the triangles.
    pub fn new(model: &Model, bounds: &Aabb) -> Result<ColumnLocator, QueryError> {
        let origin = model.geometry.origin;
        let topo = &model.topology;
        let faces: Vec<FaceId> = topo.faces().collect();
        let per_face: Vec<Result<Vec<Tri>, QueryError>> = faces
            .par_iter()
            .map(|&f| {
                let loops = topo.face_loops(f);
                if loops.len() > 1 {
                    return Err(QueryError::FaceWithHoles { face: f });
                }
                let ring = loops.into_iter().next().unwrap_or_default();
                let pos: Vec<DVec3> = ring
                    .iter()
                    .map(|&v| {
                        model
                            .position(v)
                            .ok_or(QueryError::MissingPosition { face: f, vertex: v })
                    })
                    .collect::<Result<_, _>>()?;
                // The face normal (right-hand rule of its loop) points
                // into `front`.
                let (front, back) = topo.face_regions(f);
                let mut out = Vec::with_capacity(pos.len().saturating_sub(2));
                for i in 1..pos.len().saturating_sub(1) {
                    let (a, b, c) = (pos[0], pos[i], pos[i + 1]);
                    let o = robust::orient2d(
                        robust::Coord { x: a.x, y: a.y },
                        robust::Coord { x: b.x, y: b.y },
                        robust::Coord { x: c.x, y: c.y },
                    );
                    if o > 0.0 {
                        out.push(Tri {
                            p: [a, b, c],
                            face: f,
                            below: back,
                            above: front,
                        });
                    } else if o < 0.0 {
                        out.push(Tri {
                            p: [a, c, b],
                            face: f,
                            below: front,
                            above: back,
                        });
                    }
                }
                Ok(out)
            })
            .collect();
        let mut tris = Vec::new();
        for t in per_face {
            tris.extend(t?);
        }
        let entries: Vec<Entry> = tris
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let lo = [
                    t.p[0].x.min(t.p[1].x).min(t.p[2].x),
                    t.p[0].y.min(t.p[1].y).min(t.p[2].y),
                ];
                let hi = [
                    t.p[0].x.max(t.p[1].x).max(t.p[2].x),
                    t.p[0].y.max(t.p[1].y).max(t.p[2].y),
                ];
                GeomWithData::new(Rectangle::from_corners(lo, hi), i as u32)
            })
            .collect();
        Ok(ColumnLocator {
            origin,
            bounds: Aabb {
                min: bounds.min - origin,
                max: bounds.max - origin,
            },
            tris,
            tree: RTree::bulk_load(entries),
        })
    }

    /// Number of triangles indexed.
    pub fn triangles(&self) -> usize {
        self.tris.len()
    }

    /// The crossings of the column at world (x, y), lowest first. A
    /// column on the box's east or north side is taken one float inside
    /// (the perturbation `+ε` would move it out of the box, where it
    /// meets no face): points on the box answer as from inside it.
    pub fn crossings(&self, x: f64, y: f64) -> Vec<Crossing> {
        let inward = |v: f64, max: f64| if v == max { next_down(v) } else { v };
        let q = [
            inward(x - self.origin.x, self.bounds.max.x),
            inward(y - self.origin.y, self.bounds.max.y),
        ];
        let mut out: Vec<Crossing> = self
            .tree
            .locate_in_envelope_intersecting(&AABB::from_point(q))
            .filter_map(|e| {
                let t = &self.tris[e.data as usize];
                let v = |i: usize| [t.p[i].x, t.p[i].y];
                let inside =
                    left_of(v(0), v(1), q) && left_of(v(1), v(2), q) && left_of(v(2), v(0), q);
                if !inside {
                    return None;
                }
                let n = (t.p[1] - t.p[0]).cross(t.p[2] - t.p[0]);
                // The exact projection is counter-clockwise; a sliver whose
                // rounded n.z vanishes is crossed at its mean height.
                let (z, slope) = if n.z > 0.0 {
                    let s = [-n.x / n.z, -n.y / n.z];
                    let z = t.p[0].z + s[0] * (q[0] - t.p[0].x) + s[1] * (q[1] - t.p[0].y);
                    (z, s)
                } else {
                    ((t.p[0].z + t.p[1].z + t.p[2].z) / 3.0, [0.0, 0.0])
                };
                Some(Crossing {
                    z: z + self.origin.z,
                    face: t.face,
                    below: t.below,
                    above: t.above,
                    slope,
                })
            })
            .collect();
        // Heights at the perturbed point: z, then ε ∂z/∂x, then ε² ∂z/∂y.
        out.sort_by(|a, b| {
            (a.z, a.slope[0], a.slope[1])
                .partial_cmp(&(b.z, b.slope[0], b.slope[1]))
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        out
    }

    /// The regions at heights `zs` of the column at world (x, y): `None`
    /// outside the model box; [`RegionId::EXTERIOR`] for the air inside it.
    /// A point exactly on a face takes the region above it.
    pub fn locate_column(&self, x: f64, y: f64, zs: &[f64]) -> Vec<Option<RegionId>> {
        let (lx, ly) = (x - self.origin.x, y - self.origin.y);
        let b = &self.bounds;
        if !(lx >= b.min.x && lx <= b.max.x && ly >= b.min.y && ly <= b.max.y) {
            return vec![None; zs.len()];
        }
        let hits = self.crossings(x, y);
        zs.iter()
            .map(|&z| {
                let lz = z - self.origin.z;
                if !(lz >= b.min.z && lz <= b.max.z) {
                    return None;
                }
                let k = hits.partition_point(|h| h.z <= z);
                // A column of the box that meets no face is all exterior.
                match k {
                    0 => Some(hits.first().map_or(RegionId::EXTERIOR, |h| h.below)),
                    _ => Some(hits[k - 1].above),
                }
            })
            .collect()
    }

    /// [`ColumnLocator::locate_column`] for any points (world
    /// coordinates): grouped by column, columns in parallel; answers in
    /// the order given.
    pub fn locate(&self, points: &[DVec3]) -> Vec<Option<RegionId>> {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let key = |i: &u32| {
            let p = points[*i as usize];
            (p.x.to_bits(), p.y.to_bits())
        };
        order.par_sort_unstable_by_key(key);
        let mut groups: Vec<&[u32]> = Vec::new();
        let mut rest = &order[..];
        while let Some(first) = rest.first() {
            let k = key(first);
            let n = rest.iter().take_while(|i| key(i) == k).count();
            groups.push(&rest[..n]);
            rest = &rest[n..];
        }
        let answers: Vec<(u32, Option<RegionId>)> = groups
            .par_iter()
            .flat_map_iter(|g| {
                let p0 = points[g[0] as usize];
                let zs: Vec<f64> = g.iter().map(|&i| points[i as usize].z).collect();
                let r = self.locate_column(p0.x, p0.y, &zs);
                g.iter().copied().zip(r).collect::<Vec<_>>()
            })
            .collect();
        let mut out = vec![None; points.len()];
        for (i, r) in answers {
            out[i as usize] = r;
        }
        out
    }
}
