//! The native back end: the validated PLC goes to TetGen in one call, all
//! regions at once (`A` with one seed per region), so interfaces conform.

use super::{MeshConfig, MeshError, Plc, TetMesh};

/// The Steiner-point cap TetGen gets with a quality bound (its `S`):
/// `(n + 1024) · cfg.max_steiner_per_input` for `n` PLC points.
pub(crate) fn steiner_cap(plc: &Plc, cfg: &MeshConfig) -> usize {
    (plc.points.len() + 1024).saturating_mul(cfg.max_steiner_per_input.max(1))
}

/// TetGen's switches for `cfg`: `p` (PLC), `z` (number from 0), `Q`
/// (quiet), `A` (region attributes), `T` (the point separation of
/// [`super::validate::POINT_SEPARATION`]), `q<ratio>` with the Steiner cap
/// `S` of [`steiner_cap`], `a<volume>` (global) and
/// `a` (per-region bounds from the seeds), `Y` (no Steiner points on the
/// boundary).
#[cfg_attr(
    not(all(feature = "native", not(feature = "pure-rust"))),
    allow(dead_code)
)]
pub(crate) fn switches(plc: &Plc, cfg: &MeshConfig) -> String {
    let mut s = format!("pzQAT{:e}", super::validate::POINT_SEPARATION);
    if let Some(q) = cfg.quality {
        s.push_str(&format!("q{q}S{}", steiner_cap(plc, cfg)));
    }
    if let Some(v) = cfg.max_volume {
        s.push_str(&format!("a{v:e}"));
    }
    if plc.seeds.iter().any(|r| r.max_volume.is_some()) {
        s.push('a');
    }
    if cfg.preserve_boundary {
        s.push('Y');
    }
    s
}

#[cfg(all(feature = "native", not(feature = "pure-rust")))]
pub(crate) fn mesh_native(plc: &Plc, cfg: &MeshConfig) -> Result<TetMesh, MeshError> {
    use super::BoundaryFace;
    use crate::geom::{orient3d, Sign};
    use crate::native::tetgen_plc::tetrahedralize_plc;
    use crate::native::NativeError;
    use glam::DVec3;

    let xyz: Vec<f64> = plc.points.iter().flat_map(|p| p.to_array()).collect();
    let mut offsets = vec![0u32];
    let mut verts = Vec::new();
    for f in &plc.facets {
        verts.extend_from_slice(&f.polygon);
        offsets.push(verts.len() as u32);
    }
    let regions: Vec<f64> = plc
        .seeds
        .iter()
        .flat_map(|s| {
            [
                s.point.x,
                s.point.y,
                s.point.z,
                f64::from(s.region.0),
                s.max_volume.unwrap_or(-1.0),
            ]
        })
        .collect();
    let out = tetrahedralize_plc(
        &xyz,
        &offsets,
        &verts,
        &regions,
        &switches(plc, cfg),
        cfg.time_limit,
    )
    .map_err(|e| match e {
        NativeError::Cxx(m) => MeshError::Native(m),
        other => MeshError::Native(other.to_string()),
    })?;
    let points: Vec<DVec3> = out
        .points
        .chunks_exact(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]))
        .collect();
    if points.len() < plc.points.len() || points[..plc.points.len()] != plc.points[..] {
        return Err(MeshError::Native(
            "TetGen did not keep the input points first and in order".into(),
        ));
    }
    if out.tet_attributes.len() * 4 != out.tets.len() {
        return Err(MeshError::Native(
            "TetGen returned no region attributes".into(),
        ));
    }
    let mut tets = Vec::with_capacity(out.tets.len() / 4);
    let mut tet_region = Vec::with_capacity(out.tets.len() / 4);
    for (c, &attr) in out.tets.chunks_exact(4).zip(&out.tet_attributes) {
        let t = [c[0], c[1], c[2], c[3]];
        let p = t.map(|v| points[v as usize]);
        // TetGen's orientation convention is checked cell by cell with the
        // exact predicate rather than trusted.
        let t = match orient3d(p[0], p[1], p[2], p[3]) {
            Sign::Positive => t,
            Sign::Negative => [t[1], t[0], t[2], t[3]],
            Sign::Zero => return Err(MeshError::Native(format!("flat tetrahedron {t:?}"))),
        };
        let r = attr.round();
        let named = (1.0..=f64::from(u32::MAX)).contains(&r)
            && plc.seeds.iter().any(|s| f64::from(s.region.0) == r);
        if !named {
            return Err(MeshError::Native(format!(
                "a tetrahedron has region attribute {attr}, which names no seed"
            )));
        }
        tets.push(t);
        tet_region.push(r as u32);
    }
    let normals: Vec<DVec3> = (0..plc.facets.len()).map(|i| plc.facet_normal(i)).collect();
    let mut boundary = Vec::with_capacity(out.face_markers.len());
    for (c, &marker) in out.faces.chunks_exact(3).zip(&out.face_markers) {
        if marker < 1 || marker as usize > plc.facets.len() {
            continue;
        }
        let facet = (marker - 1) as u32;
        let mut v = [c[0], c[1], c[2]];
        let p = v.map(|i| points[i as usize]);
        if (p[1] - p[0])
            .cross(p[2] - p[0])
            .dot(normals[facet as usize])
            < 0.0
        {
            v.swap(1, 2);
        }
        boundary.push(BoundaryFace { vertices: v, facet });
    }
    let mut mesh = TetMesh {
        origin: plc.origin,
        points,
        tets,
        tet_region,
        boundary,
        input_points: plc.points.len(),
        facet_faces: plc.facets.iter().map(|f| f.face.map(|x| x.0)).collect(),
    };
    mesh.drop_unused_points();
    Ok(mesh)
}

#[cfg(not(all(feature = "native", not(feature = "pure-rust"))))]
pub(crate) fn mesh_native(_plc: &Plc, _cfg: &MeshConfig) -> Result<TetMesh, MeshError> {
    Err(MeshError::BackendUnavailable("native (TetGen)"))
}
