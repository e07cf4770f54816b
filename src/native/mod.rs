//! Safe wrappers around the native meshing libraries of the default build:
//! [`tetgen`] (TetGen's Delaunay tetrahedralisation), [`tetgen_plc`]
//! (TetGen's constrained quality meshing of a PLC), [`openmesh`]
//! (OpenMesh's surface decimation) and [`remesh`] (CGAL's isotropic
//! remeshing of a surface patch). CGAL's triangulation lives with the
//! other Delaunay back end, in `delaunay::native`.
//!
//! Each wrapper validates its input in Rust first, because the Debian
//! builds of these libraries keep their assertions and abort the process on
//! input they consider impossible; whatever C++ still reports comes back as
//! [`NativeError::Cxx`].

pub mod openmesh;
pub mod remesh;
pub mod tetgen;
pub mod tetgen_plc;

use crate::delaunay::DelaunayError;
use thiserror::Error;

/// Why a native meshing call failed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum NativeError {
    /// The C++ library reported a failure; the message is its own.
    #[error("native library failed: {0}")]
    Cxx(String),
    /// The point set failed the checks shared with the Delaunay back ends.
    #[error(transparent)]
    Points(#[from] DelaunayError),
    /// The input is well formed but degenerate for this operation; the
    /// message names the offending items and what to change.
    #[error("degenerate input: {0}")]
    Degenerate(String),
    /// The arrays are malformed (lengths, indices, non-finite values).
    #[error("invalid input: {0}")]
    InvalidInput(String),
}

impl From<cxx::Exception> for NativeError {
    fn from(e: cxx::Exception) -> NativeError {
        NativeError::Cxx(e.what().to_string())
    }
}

/// Split a flat `xyz` array into points, rejecting a length that is not a
/// multiple of three.
pub(crate) fn points_from_xyz(xyz: &[f64]) -> Result<Vec<glam::DVec3>, NativeError> {
    if xyz.len() % 3 != 0 {
        return Err(NativeError::InvalidInput(format!(
            "the coordinate array has {} values, not a multiple of 3 (x, y, z per point)",
            xyz.len()
        )));
    }
    Ok(xyz
        .chunks_exact(3)
        .map(|c| glam::DVec3::new(c[0], c[1], c[2]))
        .collect())
}

/// The triangles as index triples, each naming three distinct vertices of
/// the `n` input vertices.
pub(crate) fn check_triangles(n: usize, triangles: &[u32]) -> Result<Vec<[u32; 3]>, NativeError> {
    if triangles.len() % 3 != 0 {
        return Err(NativeError::InvalidInput(format!(
            "the triangle array has {} indices, not a multiple of 3",
            triangles.len()
        )));
    }
    let mut faces = Vec::with_capacity(triangles.len() / 3);
    for (t, c) in triangles.chunks_exact(3).enumerate() {
        let f = [c[0], c[1], c[2]];
        if let Some(&v) = f.iter().find(|&&v| v as usize >= n) {
            return Err(NativeError::InvalidInput(format!(
                "triangle {t} {f:?} names vertex {v}, but there are only {n} vertices"
            )));
        }
        if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
            return Err(NativeError::InvalidInput(format!(
                "triangle {t} {f:?} repeats a vertex"
            )));
        }
        faces.push(f);
    }
    Ok(faces)
}

/// Indices fit `u32` and every coordinate is finite.
pub(crate) fn check_points(points: &[glam::DVec3]) -> Result<(), NativeError> {
    if u32::try_from(points.len()).is_err() {
        return Err(NativeError::InvalidInput(format!(
            "{} vertices exceed the u32 index range",
            points.len()
        )));
    }
    if let Some((i, p)) = points.iter().enumerate().find(|(_, p)| !p.is_finite()) {
        return Err(NativeError::InvalidInput(format!(
            "vertex {i} has a non-finite coordinate ({p}); remove or fix it"
        )));
    }
    Ok(())
}
