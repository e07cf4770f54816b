//! TetGen's Delaunay tetrahedralisation of a point set (Debian's `libtet`,
//! TetGen 1.5), through a `cxx` bridge to `cpp/tetgen_mesh.cc`.
//!
//! ```
//! use terrane::native::tetgen::delaunay_tetrahedra;
//! let xyz = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
//! assert_eq!(delaunay_tetrahedra(&xyz).unwrap().len(), 1);
//! ```

use super::{points_from_xyz, NativeError};
use crate::delaunay::input::check_input;
use crate::geom::{orient3d, Sign};

#[cxx::bridge(namespace = "terrane::tetgen")]
mod ffi {
    unsafe extern "C++" {
        include!("terrane/cpp/tetgen_mesh.h");

        fn delaunay_tetrahedra(xyz: &[f64]) -> Result<Vec<u32>>;
    }
}

/// The Delaunay tetrahedralisation of the points `xyz` (x, y, z per point):
/// tetrahedra as indices into the input, positively oriented
/// (`orient3d(v0, v1, v2, v3) > 0`, as everywhere in terrane).
///
/// In general position the result is the unique Delaunay tetrahedralisation
/// and equals the CGAL and pure back ends' cell for cell; with co-spherical
/// points TetGen picks one of the valid ones.
///
/// # Errors
///
/// * [`NativeError::InvalidInput`] if the length is not a multiple of 3;
/// * [`NativeError::Points`] for non-finite coordinates, fewer than four
///   distinct points or co-planar points;
/// * [`NativeError::Degenerate`] if two points coincide (TetGen would drop
///   one of them silently; merge them first);
/// * [`NativeError::Cxx`] if TetGen itself fails.
///
/// All of the first three are decided in Rust before TetGen runs, because
/// Debian's TetGen asserts on such input and would abort the process.
pub fn delaunay_tetrahedra(xyz: &[f64]) -> Result<Vec<[u32; 4]>, NativeError> {
    let points = points_from_xyz(xyz)?;
    let checked = check_input(&points)?;
    if checked.distinct.len() != points.len() {
        let (i, &r) = checked
            .representative
            .iter()
            .enumerate()
            .find(|&(i, &r)| r as usize != i)
            .expect("fewer distinct points than points means a duplicate exists");
        return Err(NativeError::Degenerate(format!(
            "points {r} and {i} have the same coordinates {}; merge duplicates before calling TetGen",
            points[i]
        )));
    }
    let flat = ffi::delaunay_tetrahedra(xyz)?;
    let mut tets = Vec::with_capacity(flat.len() / 4);
    for c in flat.chunks_exact(4) {
        let t = [c[0], c[1], c[2], c[3]];
        let p = t.map(|v| points[v as usize]);
        // Debian's TetGen 1.5 already lists cells positively oriented in
        // our convention; one exact predicate per cell keeps a library
        // with the mirrored convention from slipping through unnoticed.
        match orient3d(p[0], p[1], p[2], p[3]) {
            Sign::Positive => tets.push(t),
            Sign::Negative => tets.push([t[1], t[0], t[2], t[3]]),
            Sign::Zero => {
                return Err(NativeError::Cxx(format!(
                    "TetGen returned the flat tetrahedron {t:?}"
                )))
            }
        }
    }
    Ok(tets)
}

#[cfg(test)]
mod tests {
    use super::ffi;

    #[test]
    fn a_cpp_exception_is_an_err() {
        let err = ffi::delaunay_tetrahedra(&[0.0; 4]).expect_err("4 is not a multiple of 3");
        assert!(err.what().contains("not a multiple of 3"), "{}", err.what());
    }
}
