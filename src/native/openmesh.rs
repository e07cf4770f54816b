//! Surface decimation with OpenMesh's `DecimaterT`, through a `cxx` bridge
//! to `cpp/openmesh_decimate.cc`.
//!
//! The decimater performs halfedge collapses in the order of the
//! Garland–Heckbert quadric error (`ModQuadricT`, unbounded) and a module of
//! ours vetoes any collapse that would break the error bound. Collapses
//! never move a vertex, so the decimated surface's vertices are a subset of
//! the input's, returned with their exact input coordinates.
//!
//! # The error bound
//!
//! Every input vertex ends within `max_error` of the decimated surface:
//!
//! * `vertical_only = true` (DEMs, horizons as height fields): the surface
//!   must be a height field, every triangle with the same non-zero plan-view
//!   orientation. Each collapse must keep that orientation for every face
//!   (exact predicate), so the result is again a height field over a subset
//!   of the same footprint, and every removed vertex must lie, in plan
//!   view, in a face whose plane is within `max_error` *vertically* of it.
//!   This is the tolerance a DEM user gives ("± 2 m in elevation"); a 3D
//!   distance bound would allow vertical errors of `max_error / cos(slope)`
//!   on steep slopes.
//! * `vertical_only = false`: every removed vertex stays within `max_error`
//!   (Euclidean) of some face of the result, and no face's normal flips.
//!
//! The bound is on the input *vertices* (a one-sided Hausdorff distance
//! sampled at the vertices), the usual measure for gridded data whose
//! values live at the nodes.
//!
//! ```
//! use terrane::native::openmesh::decimate;
//! // A flat 3 x 3 grid decimates to two triangles.
//! let mut xyz = Vec::new();
//! for j in 0..3 { for i in 0..3 { xyz.extend([i as f64, j as f64, 5.0]); } }
//! let mut tris = Vec::new();
//! for j in 0..2u32 { for i in 0..2u32 {
//!     let v = j * 3 + i;
//!     tris.extend([v, v + 1, v + 4, v, v + 4, v + 3]);
//! }}
//! let (v, t) = decimate(&xyz, &tris, 0.01, true).unwrap();
//! assert_eq!((v.len() / 3, t.len() / 3), (4, 2));
//! ```

use super::{points_from_xyz, NativeError};
use crate::geom::LocalFrame;
use glam::DVec3;
use std::collections::HashMap;

#[cxx::bridge(namespace = "terrane::openmesh")]
mod ffi {
    /// The decimated surface: the input indices of the surviving vertices,
    /// and three indices into `kept` per triangle.
    struct Decimated {
        kept: Vec<u32>,
        triangles: Vec<u32>,
    }

    unsafe extern "C++" {
        include!("terrane/cpp/openmesh_decimate.h");

        fn decimate(
            xyz: &[f64],
            triangles: &[u32],
            max_error: f64,
            vertical_only: bool,
            plan_orientation: i32,
        ) -> Result<Decimated>;
    }
}

/// Decimate the triangle surface `vertices` (x, y, z per vertex) /
/// `triangles` (three vertex indices per face) as far as the error bound
/// `max_error` permits (see the [module docs](self) for what the bound
/// means with and without `vertical_only`).
///
/// Returns the decimated surface as compact arrays in the same layout: the
/// kept vertices in input order with their input coordinates, and the
/// triangles as indices into them, with the input's orientation. Vertices
/// used by no triangle are dropped.
///
/// # Errors
///
/// * [`NativeError::InvalidInput`]: a length not a multiple of 3, a
///   non-finite coordinate, a negative or non-finite `max_error`, a vertex
///   index out of range or repeated within a triangle;
/// * [`NativeError::Degenerate`]: the triangles do not form an oriented
///   manifold surface (an edge used twice in the same direction), or, with
///   `vertical_only`, a triangle is vertical or folded over in plan view;
/// * [`NativeError::Cxx`]: OpenMesh failed (e.g. a non-manifold vertex it
///   cannot link).
pub fn decimate(
    vertices: &[f64],
    triangles: &[u32],
    max_error: f64,
    vertical_only: bool,
) -> Result<(Vec<f64>, Vec<u32>), NativeError> {
    let points = points_from_xyz(vertices)?;
    let faces = check_faces(&points, triangles)?;
    if !(max_error.is_finite() && max_error >= 0.0) {
        return Err(NativeError::InvalidInput(format!(
            "the error bound must be finite and non-negative, got {max_error}"
        )));
    }
    if faces.is_empty() {
        return Ok((Vec::new(), Vec::new()));
    }
    let orientation = if vertical_only {
        plan_orientation(&points, &faces)?
    } else {
        1
    };
    // Quadrics square coordinates: UTM-size values would lose most digits,
    // so OpenMesh works in a frame centred on the data. Plan-view
    // orientations are re-decided there (exactly, on the shifted values).
    let frame = LocalFrame::around(&points);
    let local: Vec<f64> = points
        .iter()
        .flat_map(|&p| frame.to_local(p).to_array())
        .collect();
    let out = ffi::decimate(&local, triangles, max_error, vertical_only, orientation)?;
    let xyz = out
        .kept
        .iter()
        .flat_map(|&k| points[k as usize].to_array())
        .collect();
    Ok((xyz, out.triangles))
}

/// Check indices and coordinates, and that every directed edge bounds at
/// most one triangle: OpenMesh's halfedge structure cannot hold a surface
/// that is non-manifold at an edge or inconsistently oriented.
fn check_faces(points: &[DVec3], triangles: &[u32]) -> Result<Vec<[u32; 3]>, NativeError> {
    super::check_points(points)?;
    let faces = super::check_triangles(points.len(), triangles)?;
    let mut edges: HashMap<(u32, u32), usize> = HashMap::with_capacity(triangles.len());
    for (t, f) in faces.iter().enumerate() {
        for k in 0..3 {
            let e = (f[k], f[(k + 1) % 3]);
            if let Some(other) = edges.insert(e, t) {
                return Err(NativeError::Degenerate(format!(
                    "triangles {other} and {t} both use the edge {} -> {}: the surface is \
                     non-manifold there or inconsistently oriented; fix the orientation or \
                     split the surface",
                    e.0, e.1
                )));
            }
        }
    }
    Ok(faces)
}

/// The common plan-view orientation of all faces (+1 counter-clockwise, -1
/// clockwise seen from above), exactly, or why the surface is not a height
/// field.
fn plan_orientation(points: &[DVec3], faces: &[[u32; 3]]) -> Result<i32, NativeError> {
    let sign = |f: &[u32; 3]| {
        let c = |v: u32| robust::Coord {
            x: points[v as usize].x,
            y: points[v as usize].y,
        };
        let o = robust::orient2d(c(f[0]), c(f[1]), c(f[2]));
        // robust's orient2d is positive for a counter-clockwise triple.
        if o > 0.0 {
            1
        } else if o < 0.0 {
            -1
        } else {
            0
        }
    };
    let first = sign(&faces[0]);
    for (t, f) in faces.iter().enumerate() {
        let s = sign(f);
        if s == 0 || s != first {
            return Err(NativeError::Degenerate(format!(
                "triangle {t} {f:?} is {} in plan view, so the surface is not a height field; \
                 decimate with vertical_only = false",
                if s == 0 { "vertical" } else { "folded over" }
            )));
        }
    }
    Ok(first)
}

#[cfg(test)]
mod tests {
    use super::ffi;

    #[test]
    fn a_cpp_exception_is_an_err() {
        let xyz = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let err = ffi::decimate(&xyz, &[0, 1, 9], 0.1, false, 1)
            .err()
            .expect("index 9 of 3");
        assert!(err.what().contains("names vertex 9"), "{}", err.what());
    }
}
