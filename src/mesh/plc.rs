//! The piecewise linear complex (PLC) a tetrahedral mesh must conform to:
//! points, planar polygonal facets that each realise one model face and
//! separate two regions, and one seed point strictly inside every region.
//!
//! Orientation follows the topology: a facet's polygon is listed so that
//! its right-hand normal points into `front`; `back` lies behind it
//! ([`crate::topology::Topology::face_regions`]).

use super::MeshError;
use crate::geom::predicates::{orient3d_raw, Sign};
use crate::topology::{FaceId, Model, RegionId, VertexId};
use glam::{DVec2, DVec3};
use std::collections::HashMap;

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

    /// Ear clipping of facet `i` (see [`Plc::triangulate_facets`]).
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
        let mut ring: Vec<usize> = (0..poly.len()).collect();
        let mut out = Vec::with_capacity(poly.len().saturating_sub(2));
        while ring.len() > 3 {
            let m = ring.len();
            let ear = (0..m).find(|&k| {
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
            });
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
        let pa = p.to_array();
        'dirs: for d in RAY_DIRECTIONS {
            let far = (p + DVec3::from_array(d) * reach).to_array();
            let mut inside = false;
            for t in &boundary {
                let [a, b, c] = t.map(|v| self.points[v as usize].to_array());
                let o1 = orient3d_raw(&a, &b, &c, &pa);
                let o2 = orient3d_raw(&a, &b, &c, &far);
                if o1 == Sign::Zero {
                    let proj = Projection::dominant(newell(&[
                        DVec3::from_array(a),
                        DVec3::from_array(b),
                        DVec3::from_array(c),
                    ]));
                    let (a2, b2, c2, p2) = (
                        proj.apply(DVec3::from_array(a)),
                        proj.apply(DVec3::from_array(b)),
                        proj.apply(DVec3::from_array(c)),
                        proj.apply(p),
                    );
                    if in_closed_triangle(a2, b2, c2, p2) {
                        return None;
                    }
                    // The segment meets the plane only at p, outside the
                    // triangle (the far point is off the plane or below).
                    if o2 == Sign::Zero {
                        continue 'dirs;
                    }
                    continue;
                }
                if o2 == Sign::Zero {
                    continue 'dirs;
                }
                if o1 == o2 {
                    continue;
                }
                let s1 = orient3d_raw(&pa, &far, &a, &b);
                let s2 = orient3d_raw(&pa, &far, &b, &c);
                let s3 = orient3d_raw(&pa, &far, &c, &a);
                if s1 == Sign::Zero || s2 == Sign::Zero || s3 == Sign::Zero {
                    if (s1 == s2 || s1 == Sign::Zero || s2 == Sign::Zero)
                        && (s2 == s3 || s2 == Sign::Zero || s3 == Sign::Zero)
                        && (s1 == s3 || s1 == Sign::Zero || s3 == Sign::Zero)
                    {
                        // Through an edge or vertex of this triangle.
                        continue 'dirs;
                    }
                    continue;
                }
                if s1 == s2 && s2 == s3 {
                    inside = !inside;
                }
            }
            return Some(inside);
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

/// Newell normal of a polygon, relative to its first vertex.
pub(crate) fn newell(p: &[DVec3]) -> DVec3 {
    let mut n = DVec3::ZERO;
    for i in 1..p.len().saturating_sub(1) {
        n += (p[i] - p[0]).cross(p[i + 1] - p[0]);
    }
    n
}

/// A projection that drops the dominant axis of a normal, flipping one
/// axis when needed so that polygons counter-clockwise about the normal
/// stay counter-clockwise. Coordinates are copied, never rounded.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Projection {
    u: usize,
    v: usize,
}

impl Projection {
    pub(crate) fn dominant(n: DVec3) -> Projection {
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

    pub(crate) fn apply(&self, p: DVec3) -> DVec2 {
        DVec2::new(p[self.u], p[self.v])
    }
}

/// Exact 2D orientation (positive: counter-clockwise).
pub(crate) fn orient2d(a: DVec2, b: DVec2, c: DVec2) -> Sign {
    let c2 = |p: DVec2| robust::Coord { x: p.x, y: p.y };
    Sign::of(robust::orient2d(c2(a), c2(b), c2(c)))
}

/// Exact closed point-in-triangle test for a counter-clockwise or
/// clockwise, non-degenerate triangle.
pub(crate) fn in_closed_triangle(a: DVec2, b: DVec2, c: DVec2, p: DVec2) -> bool {
    let s = [orient2d(a, b, p), orient2d(b, c, p), orient2d(c, a, p)];
    !(s.contains(&Sign::Positive) && s.contains(&Sign::Negative))
}
