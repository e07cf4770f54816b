//! Regularize region (MMT "Processing Operators"): remove what separates
//! nothing — dangling faces (the same region on both sides) that are no
//! fault, left over by merges, insertions or hand edits.
//!
//! Dangling fault faces are geology (a fault that dies out inside a
//! formation) and stay unless asked. Wire edges and isolated vertices
//! cannot outlive their faces in this store: [`Topology::kill_faces`]
//! removes an edge with its last face and a vertex with its last edge, so
//! the report counts what the faces took with them.
//!
//! [`Topology::kill_faces`]: crate::topology::Topology::kill_faces
//!
//! ```
//! use terrane::mesh::testing::stacked_boxes;
//! use terrane::ops::regularize::{regularize, Options};
//! let (mut m, [a, b]) = stacked_boxes();
//! // A merge that leaves the contact as a dangling face.
//! m.merge_regions(a, b).unwrap();
//! let r = regularize(&mut m, None, &Options::default()).unwrap();
//! assert_eq!((r.faces, r.edges, r.vertices), (1, 0, 0));
//! m.validate().unwrap();
//! ```

use super::OpsError;
use crate::topology::{FaceKind, Model, RegionId};

/// What to remove.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Remove dangling fault faces too (a fault ending inside a region).
    pub faults: bool,
}

/// What regularisation removed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Regularized {
    /// Dangling faces removed.
    pub faces: usize,
    /// Edges that went with them (no face left on them).
    pub edges: usize,
    /// Vertices that went with them.
    pub vertices: usize,
}

/// Removes the dangling faces of region `region` (every region when
/// `None`) that separate nothing; see the module docs.
pub fn regularize(
    model: &mut Model,
    region: Option<RegionId>,
    opts: &Options,
) -> Result<Regularized, OpsError> {
    let t = model.topology();
    if let Some(r) = region {
        if !t.has_region(r) {
            return Err(OpsError::NoRegion(r.0));
        }
    }
    let kinds = &model.attributes().face_kind;
    let gone: Vec<_> = t
        .dangling_faces()
        .into_iter()
        .filter(|&f| region.is_none_or(|r| t.face_regions(f).0 == r))
        .filter(|&f| opts.faults || *kinds.get(f) != FaceKind::Fault)
        .collect();
    let (e0, v0) = (t.num_edges(), t.num_vertices());
    model.kill_faces(&gone)?;
    let t = model.topology();
    Ok(Regularized {
        faces: gone.len(),
        edges: e0 - t.num_edges(),
        vertices: v0 - t.num_vertices(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::Change;

    #[test]
    fn a_dangling_flap_goes_with_its_own_edges_and_vertices_a_fault_stays() {
        let (mut m, [a, _]) = crate::mesh::testing::stacked_boxes();
        // A flap hanging from the bottom face's edge into region a, and a
        // fault flap beside it.
        let t = m.topology();
        let bottom = t
            .region_faces(a)
            .into_iter()
            .find(|&f| m.geometry().planes.get(f).unwrap().normal.z.abs() > 0.9)
            .unwrap();
        let vs = t.face_vertices(bottom);
        let p = |v| m.position(v).unwrap();
        let up = glam::DVec3::new(0.0, 0.0, 0.5);
        let (p0, p1, p2) = (p(vs[0]), p(vs[1]), p(vs[2]));
        let c = (p0 + p1) / 2.0 + up;
        let w = m.add_vertex(c);
        let flap = m.add_face(&[vs[0], vs[1], w], a, a).unwrap();
        let w2 = m.add_vertex((p1 + p2) / 2.0 + up);
        let fault = m.add_face(&[vs[1], vs[2], w2], a, a).unwrap();
        let id = m.add_fault("F");
        m.set_face_fault(fault, Some(id)).unwrap();
        m.validate().unwrap();
        let before = Change::snapshot(&m);
        let r = regularize(&mut m, Some(a), &Options::default()).unwrap();
        m.validate().unwrap();
        assert_eq!((r.faces, r.edges, r.vertices), (1, 2, 1));
        assert!(!m.topology().has_face(flap));
        assert!(m.topology().has_face(fault));
        let c = before.to(&m);
        assert_eq!((c.dangling, c.box_characteristic), ((2, 1), 1));
        assert!(c.euler_ok);
        let r = regularize(&mut m, None, &Options { faults: true }).unwrap();
        assert_eq!(r.faces, 1);
        m.validate().unwrap();
        assert!(regularize(&mut m, Some(RegionId::EXTERIOR), &Options::default()).is_ok());
    }
}
