//! The remeshed triangles back into the model: the same regions (same
//! handles and formations) and fault table, every old face replaced by the
//! triangles of its patch, each triangle a face of its patch's kind.

use super::extract::PatchKey;
use crate::topology::{EditError, Model, VertexId};
use glam::DVec3;

/// `model` with its faces replaced by `tris` (positions `pos`, local
/// frame; patch of each triangle `tri_patch` into `patches`).
///
/// # Errors
/// The first [`EditError`] of the topology (a triangle the Radial Edge
/// store refuses); the result is then not a model.
pub fn rebuild(
    model: &Model,
    pos: &[DVec3],
    tris: &[[u32; 3]],
    tri_patch: &[u32],
    patches: &[PatchKey],
) -> Result<Model, EditError> {
    let mut out = model.clone();
    out.bulk(|m| -> Result<(), EditError> {
        let old: Vec<_> = m.topology().faces().collect();
        m.kill_faces(&old)?;
        let vs: Vec<VertexId> = pos.iter().map(|&p| m.add_vertex(p)).collect();
        for (t, &p) in tris.iter().zip(tri_patch) {
            let key = patches[p as usize];
            let f =
                m.add_face_of_kind(&t.map(|v| vs[v as usize]), key.front, key.back, key.kind)?;
            m.attributes.face_fault.set(f, key.fault);
        }
        Ok(())
    })?;
    out.sort_radial_all()?;
    Ok(out)
}
