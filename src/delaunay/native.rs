//! CGAL back end: `CGAL::Delaunay_triangulation_3` with the
//! `Exact_predicates_inexact_constructions_kernel`, through a `cxx` bridge
//! to `cpp/cgal_delaunay.cc`.
//!
//! Exact duplicates are merged on the Rust side by [`check_input`] before
//! CGAL sees the points, so that both back ends report the same
//! representative for every input point. Each CGAL vertex carries the input
//! index of its point; cells are numbered at export time. Nothing outside
//! this file sees a `cxx` type.
//!
//! ```
//! use terrane::delaunay::{Backend, DVec3};
//! let pts = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z, DVec3::splat(0.2)];
//! let tri = Backend::Cgal.build(&pts).unwrap();
//! assert_eq!(tri.backend(), "cgal");
//! assert_eq!(tri.snapshot().unwrap().num_cells(), 4);
//! ```

use super::input::{check_finite, check_input, check_movable, check_query, MAX_POINTS};
use super::mesh::{Tetrahedralization, NO_NEIGHBOR};
use super::{DelaunayError, Inserted, Location, Triangulation};
use cxx::UniquePtr;
use glam::DVec3;

#[cxx::bridge(namespace = "terrane::cgal")]
mod ffi {
    /// What kind of simplex contains a located point.
    #[derive(Debug)]
    enum LocateKind {
        Cell,
        Facet,
        Edge,
        Vertex,
        OutsideHull,
    }

    /// A location: `kind` and its vertices as input indices (unused slots
    /// are `u32::MAX`). For `OutsideHull` the three vertices are the hull
    /// facet seen by the query.
    struct LocateAnswer {
        kind: LocateKind,
        vertices: [u32; 4],
    }

    /// Finite cells, four vertex ids each, and for each facet the index of
    /// the finite cell across it or `u32::MAX`.
    struct CellArrays {
        tetrahedra: Vec<u32>,
        neighbors: Vec<u32>,
    }

    unsafe extern "C++" {
        include!("terrane/cpp/cgal_delaunay.h");

        type Delaunay;

        fn build(xyz: &[f64], ids: &[u32]) -> Result<UniquePtr<Delaunay>>;
        fn insert(tri: Pin<&mut Delaunay>, x: f64, y: f64, z: f64, id: u32) -> Result<u32>;
        fn move_vertex(
            tri: Pin<&mut Delaunay>,
            ox: f64,
            oy: f64,
            oz: f64,
            x: f64,
            y: f64,
            z: f64,
        ) -> Result<()>;
        fn locate(tri: &Delaunay, x: f64, y: f64, z: f64) -> Result<LocateAnswer>;
        fn cells(tri: &Delaunay) -> Result<CellArrays>;
    }
}

// SAFETY: the C++ object is a plain CGAL triangulation owned through this
// pointer alone: it holds no thread-local state and no reference to other
// objects, so moving it to another thread is sound. It is not `Sync`: the
// export writes scratch cell numbers.
unsafe impl Send for ffi::Delaunay {}

/// CGAL's `Delaunay_triangulation_3` (Epick kernel, vertex info = input
/// index), implementing [`Triangulation`].
pub struct CgalTriangulation {
    inner: UniquePtr<ffi::Delaunay>,
    points: Vec<DVec3>,
    representative: Vec<u32>,
}

impl std::fmt::Debug for CgalTriangulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CgalTriangulation")
            .field("points", &self.points.len())
            .finish_non_exhaustive()
    }
}

fn native_error(e: cxx::Exception) -> DelaunayError {
    DelaunayError::Native(e.what().to_string())
}

impl CgalTriangulation {
    /// Bulk-build the Delaunay tetrahedralisation of `points`.
    ///
    /// # Errors
    ///
    /// The errors of [`check_input`] (non-finite coordinates, fewer than
    /// four distinct points, all points co-planar), checked before CGAL is
    /// called, and [`DelaunayError::Native`] if CGAL fails.
    pub fn new(points: &[DVec3]) -> Result<CgalTriangulation, DelaunayError> {
        let checked = check_input(points)?;
        let mut xyz = Vec::with_capacity(3 * checked.distinct.len());
        for &i in &checked.distinct {
            xyz.extend_from_slice(&checked.points[i as usize]);
        }
        let inner = ffi::build(&xyz, &checked.distinct).map_err(native_error)?;
        Ok(CgalTriangulation {
            inner,
            points: points.to_vec(),
            representative: checked.representative,
        })
    }

    fn answer_to_location(answer: ffi::LocateAnswer) -> Result<Location, DelaunayError> {
        let [a, b, c, d] = answer.vertices;
        Ok(match answer.kind {
            ffi::LocateKind::Cell => Location::InCell([a, b, c, d]),
            ffi::LocateKind::Facet => Location::OnFacet([a, b, c]),
            ffi::LocateKind::Edge => Location::OnEdge([a, b]),
            ffi::LocateKind::Vertex => Location::OnVertex(a),
            ffi::LocateKind::OutsideHull => Location::OutsideHull {
                visible_facet: [a, b, c],
            },
            // A shared enum may hold any value of its repr in C++.
            other => {
                return Err(DelaunayError::Native(format!(
                    "the CGAL shim returned an unknown location kind {other:?}"
                )))
            }
        })
    }
}

impl Triangulation for CgalTriangulation {
    fn backend(&self) -> &'static str {
        "cgal"
    }

    fn num_points(&self) -> usize {
        self.points.len()
    }

    fn insert(&mut self, p: DVec3) -> Result<Inserted, DelaunayError> {
        let index = self.points.len();
        if index >= MAX_POINTS {
            return Err(DelaunayError::TooManyPoints {
                count: index + 1,
                limit: MAX_POINTS,
            });
        }
        // Report the error with the index the point would have had.
        check_finite(&[p]).map_err(|e| match e {
            DelaunayError::NonFinite { axis, value, .. } => {
                DelaunayError::NonFinite { index, axis, value }
            }
            other => other,
        })?;
        let index = index as u32;
        // CGAL only fails here by running out of memory, possibly half-way
        // through re-triangulating the cavity: the error is returned, and
        // the triangulation should not be used further.
        let vertex =
            ffi::insert(self.inner.pin_mut(), p.x, p.y, p.z, index).map_err(native_error)?;
        self.points.push(p);
        self.representative.push(vertex);
        Ok(Inserted { index, vertex })
    }

    fn locate(&self, q: DVec3) -> Result<Location, DelaunayError> {
        check_query(q)?;
        let answer = ffi::locate(&self.inner, q.x, q.y, q.z).map_err(native_error)?;
        Self::answer_to_location(answer)
    }

    fn move_point(&mut self, index: u32, p: DVec3) -> Result<(), DelaunayError> {
        let cannot = |reason: &'static str| DelaunayError::CannotMove { index, reason };
        // The same refusals as the pure back end, checked before CGAL is
        // touched so that a refused move changes nothing.
        check_movable(&self.representative, index, p)?;
        let i = index as usize;
        let o = self.points[i];
        if o == p {
            return Ok(());
        }
        if let Location::OnVertex(_) = self.locate(p)? {
            return Err(cannot("another point lies at the new position"));
        }
        ffi::move_vertex(self.inner.pin_mut(), o.x, o.y, o.z, p.x, p.y, p.z)
            .map_err(native_error)?;
        self.points[i] = p;
        Ok(())
    }

    fn snapshot(&self) -> Result<Tetrahedralization, DelaunayError> {
        let arrays = ffi::cells(&self.inner).map_err(native_error)?;
        let quads = |flat: &[u32]| -> Vec<[u32; 4]> {
            flat.chunks_exact(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect()
        };
        let neighbors = quads(&arrays.neighbors);
        debug_assert!(neighbors
            .iter()
            .flatten()
            .all(|&n| n == NO_NEIGHBOR || (n as usize) < arrays.tetrahedra.len() / 4));
        Ok(Tetrahedralization {
            points: self.points.clone(),
            representative: self.representative.clone(),
            tetrahedra: quads(&arrays.tetrahedra),
            neighbors,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::ffi;

    #[test]
    fn a_cpp_exception_is_an_err() {
        // Two ids for five coordinates: the shim throws, cxx returns Err.
        let err = ffi::build(&[0.0; 5], &[0, 1])
            .err()
            .expect("mismatched lengths");
        assert!(
            err.what().starts_with("CGAL bulk insertion:"),
            "{}",
            err.what()
        );
    }
}
