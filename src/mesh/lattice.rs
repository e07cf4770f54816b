//! Tetrahedral meshes grown from a lattice (MMT's automatic point
//! creation in 3-D): the points of a cubic, body-centred cubic or
//! close-packed lattice that lie inside a region and farther than half a
//! spacing from every boundary facet are inserted into the pure mesher
//! before boundary recovery ([`super::conform::mesh_pure_with`]), so the
//! mesh is the lattice's Delaunay tetrahedra inside (for the
//! body-centred cubic lattice: congruent tetrahedra with dihedral angles
//! of 60° and 90°), conformed to the region's boundary near it. The
//! clearance keeps the lattice from encroaching upon the boundary's
//! segments and facets, so recovery does not split them because of it.
//!
//! Cost: one exact ray-parity test per kept point and region against the
//! region's boundary triangles (`Plc::contains`), and an R*-tree query
//! per lattice point.

use glam::DVec3;
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};

use super::plc::Plc;
use super::MeshError;
use crate::geom::point_triangle_distance;
use crate::lattice::{points_3d, Lattice3};

/// A lattice for [`super::MeshConfig::lattice`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LatticeSpec {
    /// Its kind.
    pub kind: Lattice3,
    /// Its spacing (model units).
    pub spacing: f64,
}

impl std::str::FromStr for LatticeSpec {
    type Err = String;

    /// `bcc:SPACING`, `cubic:SPACING` or `hcp:SPACING`.
    fn from_str(s: &str) -> Result<LatticeSpec, String> {
        let bad =
            || format!("lattice `{s}`: expected bcc:SPACING, cubic:SPACING or hcp:SPACING (m)");
        let (k, h) = s.split_once(':').ok_or_else(bad)?;
        let kind: Lattice3 = k.parse().map_err(|_| bad())?;
        let spacing: f64 = h.parse().map_err(|_| bad())?;
        if !(spacing.is_finite() && spacing > 0.0) {
            return Err(bad());
        }
        Ok(LatticeSpec { kind, spacing })
    }
}

type Entry = GeomWithData<Rectangle<[f64; 3]>, [DVec3; 3]>;

/// The lattice points (local frame) strictly inside one of `plc`'s seeded
/// regions and farther than half a spacing from every facet.
///
/// ```
/// use terrane::mesh::lattice::{interior_points, LatticeSpec};
/// use terrane::mesh::testing::unit_cube;
/// use terrane::mesh::Plc;
/// let (m, _) = unit_cube();
/// let plc = Plc::from_model(&m).unwrap();
/// let spec: LatticeSpec = "cubic:0.25".parse().unwrap();
/// // The 3 × 3 × 3 inner points; those on the faces are too close.
/// assert_eq!(interior_points(&plc, &spec).unwrap().len(), 27);
/// ```
pub fn interior_points(plc: &Plc, spec: &LatticeSpec) -> Result<Vec<DVec3>, MeshError> {
    let h = spec.spacing;
    let Some(bounds) = crate::geom::Aabb::from_points(&plc.points) else {
        return Ok(Vec::new());
    };
    let lattice = points_3d(spec.kind, &bounds, h).map_err(|e| MeshError::Config(e.to_string()))?;
    let tris = plc.triangulate_facets()?;
    let entries: Vec<Entry> = tris
        .iter()
        .flatten()
        .map(|t| {
            let p = t.map(|v| plc.points[v as usize]);
            let lo = p[0].min(p[1]).min(p[2]);
            let hi = p[0].max(p[1]).max(p[2]);
            GeomWithData::new(Rectangle::from_corners(lo.to_array(), hi.to_array()), p)
        })
        .collect();
    let tree = RTree::bulk_load(entries);
    let clear = 0.5 * h;
    let mut out = Vec::new();
    for p in lattice {
        let env = AABB::from_corners((p - clear).to_array(), (p + clear).to_array());
        let near = tree
            .locate_in_envelope_intersecting(&env)
            .any(|e| point_triangle_distance(p, e.data[0], e.data[1], e.data[2]) <= clear);
        if near {
            continue;
        }
        if plc
            .seeds
            .iter()
            .any(|s| plc.contains(s.region, p, &tris) == Some(true))
        {
            out.push(p);
        }
    }
    Ok(out)
}
