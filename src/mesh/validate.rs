//! Checks a PLC must pass before it is meshed. Debian's TetGen keeps its
//! assertions and aborts the process on some degenerate input, so every
//! condition it cannot handle is decided here, in Rust, with exact
//! predicates, and reported as a [`MeshError`].
//!
//! Order: indices and finiteness, duplicate vertices (equal coordinates)
//! and points closer than [`POINT_SEPARATION`] (one `rstar` search),
//! facets (at least three distinct vertices, non-zero area, planarity to a relative tolerance, a simple polygon), watertight
//! regions (every edge of a region's outward boundary matched by the
//! reverse edge), then pairs of facets that intersect other than along
//! shared vertices and edges (candidate pairs of triangles from an
//! `rstar` R-tree of their bounding boxes, exact triangle–triangle tests).

use super::plc::Plc;
use super::MeshError;
use crate::geom::intersect::{first_meeting_edges, triangles_meet_improperly, Projection};
use crate::topology::RegionId;
use glam::{DVec2, DVec3};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};
use std::collections::HashMap;

/// Largest distance of a facet vertex from the facet's Newell plane,
/// relative to the PLC's bounding-box diagonal. Reconstructed faces have
/// rounded circumcentres as vertices, so exact planarity is not required;
/// TetGen's own coplanarity tolerance is 1e-8.
pub const PLANARITY_TOLERANCE: f64 = 1e-9;

/// Smallest distance between two points, relative to the diagonal, and the
/// tolerance `T` the native back end gives TetGen. TetGen's default
/// (1e-8: 0.47 mm on the 47 km demo) merges points that are that close
/// without an edge between them — on the smoothed demo model, the split
/// halves of fault faces 0.27 mm apart — and then aborts on "two
/// duplicated facets". 1e-12 is 4.7e-8 m there, far below any feature a
/// reconstruction keeps and far above the rounding of coordinates.
pub const POINT_SEPARATION: f64 = 1e-12;

impl Plc {
    /// Validate the PLC (see the module documentation for the checks).
    ///
    /// ```
    /// use terrane::mesh::{MeshError, Plc};
    /// use terrane::mesh::testing::unit_cube;
    /// let (model, _) = unit_cube();
    /// let mut plc = Plc::from_model(&model).unwrap();
    /// plc.facets.pop(); // open the cube
    /// assert!(matches!(plc.validate(), Err(MeshError::OpenRegion { .. })));
    /// ```
    ///
    /// # Errors
    /// The first failed check, as a typed [`MeshError`].
    pub fn validate(&self) -> Result<(), MeshError> {
        self.check_points()?;
        let tris = self.check_facets()?;
        self.check_watertight()?;
        self.check_intersections(&tris)?;
        for s in &self.seeds {
            if self.contains(s.region, s.point, &tris) != Some(true) {
                return Err(MeshError::SeedOutside { region: s.region });
            }
        }
        Ok(())
    }

    fn check_points(&self) -> Result<(), MeshError> {
        if let Some(i) = self.points.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NonFinite { point: i });
        }
        // One search finds both bitwise duplicates (distance 0; +0.0 and
        // -0.0 are the same point) and points closer than TetGen's merge
        // distance (its `T`, which the native back end sets to
        // POINT_SEPARATION): TetGen would replace one by the other and
        // then find two facets on the same vertices.
        let tol = POINT_SEPARATION * self.diagonal();
        let tree: RTree<GeomWithData<[f64; 3], usize>> = RTree::bulk_load(
            self.points
                .iter()
                .enumerate()
                .map(|(i, p)| GeomWithData::new(p.to_array(), i))
                .collect(),
        );
        for (i, p) in self.points.iter().enumerate() {
            let partner = tree
                .locate_within_distance(p.to_array(), tol * tol)
                .map(|q| q.data)
                .filter(|&j| j > i)
                .min();
            if let Some(j) = partner {
                let distance = p.distance(self.points[j]);
                return Err(if distance == 0.0 {
                    MeshError::DuplicateVertices {
                        first: i,
                        second: j,
                        point: *p,
                    }
                } else {
                    MeshError::ClosePoints {
                        first: i,
                        second: j,
                        distance,
                    }
                });
            }
        }
        Ok(())
    }

    fn check_facets(&self) -> Result<Vec<Vec<[u32; 3]>>, MeshError> {
        let diag = self.diagonal();
        let mut tris = Vec::with_capacity(self.facets.len());
        for (i, f) in self.facets.iter().enumerate() {
            if f.polygon.len() < 3 {
                return Err(MeshError::DegenerateFacet {
                    facet: i,
                    reason: format!("{} vertices", f.polygon.len()),
                });
            }
            if let Some(&v) = f.polygon.iter().find(|&&v| v as usize >= self.points.len()) {
                return Err(MeshError::BadIndex {
                    facet: i,
                    index: v,
                    points: self.points.len(),
                });
            }
            let mut sorted = f.polygon.clone();
            sorted.sort_unstable();
            if sorted.windows(2).any(|w| w[0] == w[1]) {
                return Err(MeshError::DegenerateFacet {
                    facet: i,
                    reason: "a vertex repeats in the polygon".into(),
                });
            }
            let n = self.facet_normal(i);
            let area = n.length() / 2.0;
            if area.is_nan() || area <= 1e-14 * diag * diag {
                return Err(MeshError::DegenerateFacet {
                    facet: i,
                    reason: format!("zero area ({area:e})"),
                });
            }
            let off = self.facet_off_plane(i);
            if off > PLANARITY_TOLERANCE * diag {
                return Err(MeshError::NonPlanarFacet {
                    facet: i,
                    distance: off,
                });
            }
            self.check_simple(i)?;
            tris.push(self.triangulate_facet(i)?);
        }
        Ok(tris)
    }

    /// A polygon is simple when no two non-adjacent edges meet and no two
    /// adjacent edges overlap, decided exactly in the projection along the
    /// dominant normal axis.
    pub(crate) fn check_simple(&self, i: usize) -> Result<(), MeshError> {
        let poly = &self.facets[i].polygon;
        let proj = Projection::dominant(self.facet_normal(i));
        let q: Vec<DVec2> = poly
            .iter()
            .map(|&v| proj.apply(self.points[v as usize]))
            .collect();
        match first_meeting_edges(&q) {
            Some((a, b)) => Err(MeshError::SelfIntersectingFacet {
                facet: i,
                reason: format!("edges {a} and {b} of the polygon meet"),
            }),
            None => Ok(()),
        }
    }

    fn check_watertight(&self) -> Result<(), MeshError> {
        // Net count of each directed edge over a region's outward boundary:
        // a closed surface uses every edge as often forwards as backwards.
        let mut net: HashMap<(RegionId, u32, u32), i32> = HashMap::new();
        for f in &self.facets {
            if f.is_dangling() {
                continue;
            }
            for (r, s) in [(f.back, 1), (f.front, -1)] {
                let m = f.polygon.len();
                for k in 0..m {
                    let (a, b) = (f.polygon[k], f.polygon[(k + 1) % m]);
                    let (key, d) = if a < b {
                        ((r, a, b), s)
                    } else {
                        ((r, b, a), -s)
                    };
                    *net.entry(key).or_insert(0) += d;
                }
            }
        }
        let mut open: Vec<_> = net.into_iter().filter(|&(_, c)| c != 0).collect();
        open.sort();
        if let Some(&((region, a, b), count)) = open.first() {
            return Err(MeshError::OpenRegion {
                region,
                edge: [a, b],
                count,
            });
        }
        Ok(())
    }

    fn check_intersections(&self, tris: &[Vec<[u32; 3]>]) -> Result<(), MeshError> {
        match self.intersecting_pairs(tris, None, true).first() {
            Some(&(first, second)) => Err(MeshError::IntersectingFacets { first, second }),
            None => Ok(()),
        }
    }

    /// Every pair of facets `(a, b)`, `a < b`, whose triangles `tris`
    /// (one list per facet, e.g. [`Plc::triangulate_facets`]) meet other
    /// than in shared vertices and edges (exact; see
    /// [`Plc::validate`]), sorted. With `only`, just the pairs with at
    /// least one facet in it; with `first_only`, at most one pair.
    pub fn intersecting_pairs(
        &self,
        tris: &[Vec<[u32; 3]>],
        only: Option<&[usize]>,
        first_only: bool,
    ) -> Vec<(usize, usize)> {
        let mut all: Vec<(usize, [u32; 3])> = Vec::new();
        for (f, ts) in tris.iter().enumerate() {
            all.extend(ts.iter().map(|&t| (f, t)));
        }
        let boxes: Vec<GeomWithData<Rectangle<[f64; 3]>, usize>> = all
            .iter()
            .enumerate()
            .map(|(k, (_, t))| {
                let [a, b, c] = t.map(|v| self.points[v as usize]);
                let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
                GeomWithData::new(Rectangle::from_corners(lo.to_array(), hi.to_array()), k)
            })
            .collect();
        let wanted = only.map(|o| {
            let mut w = vec![false; tris.len()];
            for &f in o {
                w[f] = true;
            }
            w
        });
        let tree = RTree::bulk_load(boxes.clone());
        let mut out = Vec::new();
        for g in &boxes {
            let k = g.data;
            if wanted.as_ref().is_some_and(|w| !w[all[k].0]) {
                continue;
            }
            let env = AABB::from_corners(g.geom().lower(), g.geom().upper());
            for h in tree.locate_in_envelope_intersecting(&env) {
                let j = h.data;
                // Triangles of one facet tile a simple polygon and cannot
                // overlap. Each pair once (both directions when only one
                // side is wanted).
                if all[j].0 == all[k].0 {
                    continue;
                }
                let both = wanted.as_ref().is_none_or(|w| w[all[j].0]);
                if both && j <= k {
                    continue;
                }
                if triangles_meet_improperly(&self.points, all[k].1, all[j].1) {
                    out.push((all[k].0.min(all[j].0), all[k].0.max(all[j].0)));
                    if first_only {
                        break;
                    }
                }
            }
            if first_only && !out.is_empty() {
                break;
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Length of the diagonal of the points' bounding box (at least the smallest positive normal float).
    pub fn diagonal(&self) -> f64 {
        let (lo, hi) = self.points.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &q| (lo.min(q), hi.max(q)),
        );
        (hi - lo).length().max(f64::MIN_POSITIVE)
    }
}
