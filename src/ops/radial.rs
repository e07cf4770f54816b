//! Radial order of the sheets around an edge after an edit, for the
//! operators that cut faces (insert a surface).
//!
//! [`Model::sort_radial`](crate::topology::Model::sort_radial) sorts by
//! floating-point angles, which tiny edges (Voronoi models have edges of a
//! few nanometres) and sliver pieces along a curve make meaningless. Here
//! the order is carried over from the edge a piece of edge comes from, or,
//! along an intersection curve, derived from the orientation of the pieces
//! and one sign ([`crossing_order`]).

use std::collections::HashMap;

use crate::topology::{EdgeId, EdgeUseId, FaceId, Model};

/// The sheets of a curve edge `e` where a surface crosses a model face,
/// counter-clockwise about the edge's reference direction `d`: with `n_T`
/// the model triangle's normal and `n_S` the surface triangle's
/// (`normals`), the model piece left of `d` (its face runs the edge
/// forward), the surface piece on the `+n_T` side, the model piece on the
/// right, the surface piece on the `−n_T` side. A surface piece that runs
/// the edge forward lies left of `d` in its own plane, which is the `+n_T`
/// side when `d · (n_T × n_S) > 0`. Only that one sign is geometric (the
/// edge's direction against the line the two planes meet in); the rest is
/// the pieces' orientation, so slivers along the curve do not matter.
/// `is_surface` tells a surface piece (`true`) from a model piece
/// (`false`); `None` when a sheet is neither or the pieces are not two
/// model pieces and at most two surface pieces, one per side.
pub(crate) fn crossing_order(
    model: &Model,
    e: EdgeId,
    normals: (glam::DVec3, glam::DVec3),
    is_surface: &dyn Fn(FaceId) -> Option<bool>,
) -> Option<Vec<EdgeUseId>> {
    let t = model.topology();
    let [a, b] = t.edge_vertices(e);
    let d = model.position(b)? - model.position(a)?;
    let plus_is_forward = d.dot(normals.0.cross(normals.1)) > 0.0;
    let (mut left, mut right, mut up, mut down) = (None, None, None, None);
    for s in t.radial_sheets(e) {
        let f = t.eu_face(s);
        let forward = t.fu_orientation(t.eu_face_use(s)) == crate::topology::Orientation::Same;
        let slot = match (is_surface(f)?, forward) {
            (false, true) => &mut left,
            (false, false) => &mut right,
            (true, fw) if fw == plus_is_forward => &mut up,
            (true, _) => &mut down,
        };
        if slot.replace(s).is_some() {
            return None;
        }
    }
    let (left, right) = (left?, right?);
    Some(
        [Some(left), up, Some(right), down]
            .into_iter()
            .flatten()
            .collect(),
    )
}

/// Whether `order` (sheets of one edge) has every wedge inside one region.
pub(crate) fn consistent(model: &Model, order: &[EdgeUseId]) -> bool {
    let t = model.topology();
    let n = order.len();
    (0..n).all(|i| {
        let upper = t.eu_region(t.eu_mate(order[i]));
        let lower = t.eu_region(order[(i + 1) % n]);
        upper == lower
    })
}

/// The sheets of `e` ordered like the faces `faces` were around the old
/// edge `e` is a piece of (counter-clockwise about its reference
/// direction, which started at `from`); `piece_of` maps each new face to
/// the face it was cut from. `None` when the sheets do not match the old
/// faces one to one.
pub(crate) fn carried_order(
    model: &Model,
    e: EdgeId,
    from: glam::DVec3,
    faces: &[FaceId],
    piece_of: &HashMap<FaceId, FaceId>,
) -> Option<Vec<EdgeUseId>> {
    let t = model.topology();
    let sheets = t.radial_sheets(e);
    if sheets.len() != faces.len() {
        return None;
    }
    let mut by_face: HashMap<FaceId, EdgeUseId> = HashMap::new();
    for &s in &sheets {
        let f = t.eu_face(s);
        let old = *piece_of.get(&f).unwrap_or(&f);
        if by_face.insert(old, s).is_some() {
            return None;
        }
    }
    let mut order: Vec<EdgeUseId> = faces
        .iter()
        .map(|f| by_face.get(f).copied())
        .collect::<Option<_>>()?;
    // The piece runs the old edge's way when its first vertex is the
    // nearer to the old edge's start.
    let [a, b] = t.edge_vertices(e);
    let (pa, pb) = (model.position(a)?, model.position(b)?);
    if pa.distance_squared(from) > pb.distance_squared(from) {
        order.reverse();
    }
    Some(order)
}
