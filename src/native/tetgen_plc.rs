//! TetGen's constrained quality tetrahedralisation of a piecewise linear
//! complex (Debian's `libtet`, TetGen 1.5), through a `cxx` bridge to
//! `cpp/tetgen_plc.cc`. The safe entry point, with validation first, is
//! [`crate::mesh::mesh_plc`]; this layer only moves flat arrays.
//!
//! ```
//! use terrane::native::tetgen_plc::tetrahedralize_plc;
//! // A unit tetrahedron as four triangular facets, one region.
//! let xyz = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
//! let offsets = [0, 3, 6, 9, 12];
//! let facets = [0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2];
//! let regions = [0.1, 0.1, 0.1, 1.0, -1.0];
//! let m = tetrahedralize_plc(&xyz, &offsets, &facets, &regions, "pzQA", None).unwrap();
//! assert_eq!(m.tets.len(), 4);
//! assert_eq!(m.tet_attributes, vec![1.0]);
//! ```

use super::NativeError;
use std::time::Duration;

#[cxx::bridge(namespace = "terrane::tetgen_plc")]
mod ffi {
    /// TetGen's output as flat arrays.
    #[derive(Debug, Clone, Default)]
    struct PlcMesh {
        /// 3 coordinates per point; the input points first.
        points: Vec<f64>,
        /// 4 point indices per tetrahedron.
        tets: Vec<u32>,
        /// The region attribute of each tetrahedron (`A` switch).
        tet_attributes: Vec<f64>,
        /// 3 point indices per face on a facet.
        faces: Vec<u32>,
        /// Facet marker (facet index + 1) of each face, 0 for none.
        face_markers: Vec<i32>,
    }

    unsafe extern "C++" {
        include!("terrane/cpp/tetgen_plc.h");

        fn tetrahedralize_plc(
            xyz: &[f64],
            facet_offsets: &[u32],
            facet_vertices: &[u32],
            regions: &[f64],
            switches: &str,
            limit_ms: u64,
        ) -> Result<PlcMesh>;

        /// The child-process guard on a child that ends by `kind` (0:
        /// SIGSEGV, 1: abort, 2: TetGen's `throw 2`, 3: never, killed at
        /// `limit_ms`); tests only.
        fn crash_guarded_child_for_tests(kind: i32, limit_ms: u64) -> Result<()>;
    }
}

pub use ffi::PlcMesh;

/// Runs the shim's child-process guard on a child that ends badly on
/// purpose (`kind` 0: SIGSEGV, 1: abort, 2: TetGen's `throw 2`), to check
/// that each is an error and the caller lives on; `kind` 3 never ends and
/// is stopped at `limit`. For tests.
///
/// # Errors
/// Always: [`NativeError::Cxx`] naming the signal, TetGen's code or the
/// time limit.
#[doc(hidden)]
pub fn crash_guarded_child_for_tests(
    kind: i32,
    limit: Option<Duration>,
) -> Result<(), NativeError> {
    Ok(ffi::crash_guarded_child_for_tests(kind, millis(limit))?)
}

/// A limit in whole milliseconds for the shim, 0 for none (a limit under
/// a millisecond is one millisecond, not none).
fn millis(limit: Option<Duration>) -> u64 {
    limit.map_or(0, |d| {
        u64::try_from(d.as_millis()).unwrap_or(u64::MAX).max(1)
    })
}

/// Run TetGen on a PLC given as flat arrays (see `cpp/tetgen_plc.h`):
/// facet `f` is `facet_vertices[facet_offsets[f]..facet_offsets[f + 1]]`,
/// regions are `x, y, z, attribute, max_volume (-1 for none)`. TetGen runs
/// in a child process; with a `limit`, a child still running after it is
/// killed and the call is an error.
///
/// # Errors
/// [`NativeError::InvalidInput`] for malformed arrays (checked here) and
/// [`NativeError::Cxx`] for anything TetGen or the shim reports (a crash,
/// an abort, the time limit). The
/// geometry is **not** validated here: degenerate PLCs can make Debian's
/// TetGen abort, so call [`crate::mesh::Plc::validate`] first.
pub fn tetrahedralize_plc(
    xyz: &[f64],
    facet_offsets: &[u32],
    facet_vertices: &[u32],
    regions: &[f64],
    switches: &str,
    limit: Option<Duration>,
) -> Result<PlcMesh, NativeError> {
    let n = xyz.len() / 3;
    if xyz.len() % 3 != 0 || regions.len() % 5 != 0 || facet_offsets.is_empty() {
        return Err(NativeError::InvalidInput(
            "xyz must hold 3 values per point, regions 5 per region, offsets at least one".into(),
        ));
    }
    if facet_offsets.windows(2).any(|w| w[1] < w[0] + 3)
        || facet_offsets.last().copied() != Some(facet_vertices.len() as u32)
        || facet_vertices.iter().any(|&v| v as usize >= n)
    {
        return Err(NativeError::InvalidInput(
            "facet offsets must increase by at least 3, end at the vertex count, and name existing points".into(),
        ));
    }
    if xyz.iter().chain(regions).any(|v| !v.is_finite()) {
        return Err(NativeError::InvalidInput("non-finite coordinate".into()));
    }
    Ok(ffi::tetrahedralize_plc(
        xyz,
        facet_offsets,
        facet_vertices,
        regions,
        switches,
        millis(limit),
    )?)
}

#[cfg(test)]
mod tests {
    use super::ffi;

    #[test]
    fn a_cpp_exception_is_an_err() {
        let err = ffi::tetrahedralize_plc(&[0.0; 4], &[0], &[], &[], "pzQ", 0)
            .expect_err("4 is not a multiple of 3");
        assert!(err.what().contains("malformed"), "{}", err.what());
    }

    /// The raw bridge on a PLC that `Plc::validate` would reject: some
    /// Debian builds of TetGen abort() on it instead of throwing; either
    /// way the caller gets an error, since TetGen runs in a child process.
    #[test]
    fn an_intersecting_plc_is_a_tetgen_error_not_an_abort() {
        // Two triangles piercing each other inside a tetrahedron's hull:
        // TetGen's `p` detects the self-intersection and throws 3.
        let xyz = [
            0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 4.0, 0.0, 0.0, 0.0, 4.0, // hull
            1.0, 1.0, 0.5, 2.0, 1.0, 0.5, 1.0, 2.0, 0.5, // horizontal triangle
            1.2, 1.2, 0.2, 1.2, 1.2, 1.5, 1.5, 1.1, 1.0, // piercing triangle
        ];
        let offsets = [0, 3, 6, 9, 12, 15, 18];
        let facets = [0, 2, 1, 0, 1, 3, 1, 2, 3, 0, 3, 2, 4, 5, 6, 7, 8, 9];
        match super::tetrahedralize_plc(&xyz, &offsets, &facets, &[], "pzQ", None) {
            Err(super::NativeError::Cxx(msg)) => assert!(msg.contains("TetGen"), "{msg}"),
            other => panic!("expected a TetGen error, got {other:?}"),
        }
    }

    /// A crash, an abort or a thrown code inside the guarded child is an
    /// error naming what happened, and the test process lives on.
    #[test]
    fn a_crash_in_tetgen_is_an_error_not_the_end_of_the_process() {
        for (kind, needle) in [(0, "SIGSEGV"), (1, "SIGABRT"), (2, "TetGen error 2")] {
            match super::crash_guarded_child_for_tests(kind, None) {
                Err(super::NativeError::Cxx(msg)) => {
                    assert!(msg.contains(needle), "kind {kind}: {msg}")
                }
                other => panic!("kind {kind}: expected an error, got {other:?}"),
            }
        }
    }

    /// A child that never ends is killed at the time limit: the call
    /// returns an error naming the limit, not later than a few times it.
    #[test]
    fn a_tetgen_run_past_its_time_limit_is_stopped_with_an_error() {
        let start = std::time::Instant::now();
        let limit = super::Duration::from_millis(300);
        match super::crash_guarded_child_for_tests(3, Some(limit)) {
            Err(super::NativeError::Cxx(msg)) => {
                assert!(msg.contains("time limit of 0.3"), "{msg}")
            }
            other => panic!("expected the time-limit error, got {other:?}"),
        }
        let took = start.elapsed();
        // Killed, not waited for: the child would never end by itself.
        assert!(took >= limit, "returned after {took:?}, before the limit");
        assert!(
            took < super::Duration::from_secs(60),
            "returned after {took:?}"
        );
    }

    #[test]
    fn limits_round_up_to_whole_milliseconds_and_none_is_zero() {
        use super::{millis, Duration};
        assert_eq!(millis(None), 0);
        assert_eq!(millis(Some(Duration::from_micros(10))), 1);
        assert_eq!(millis(Some(Duration::from_secs(600))), 600_000);
    }
}
