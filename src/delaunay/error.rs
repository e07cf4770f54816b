//! Errors of the Delaunay back ends.

use thiserror::Error;

/// Why a tetrahedralisation could not be built or updated.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DelaunayError {
    /// A coordinate is NaN or infinite.
    #[error(
        "point {index} has a non-finite {axis} coordinate ({value}); remove or fix that point"
    )]
    NonFinite {
        /// Index of the offending input point.
        index: usize,
        /// `x`, `y` or `z`.
        axis: char,
        /// The value found.
        value: f64,
    },
    /// Fewer than four distinct points: no tetrahedron exists.
    #[error("a 3D tetrahedralisation needs at least 4 distinct points, got {distinct} (of {given} given)")]
    TooFewPoints {
        /// Number of points given.
        given: usize,
        /// Number of distinct points among them.
        distinct: usize,
    },
    /// All points lie in one plane (or on one line): the input is 2D.
    #[error("all {count} distinct points are co-planar: the input spans no volume; add points off the plane")]
    AllCoplanar {
        /// Number of distinct points.
        count: usize,
    },
    /// More points than the `u32` handles of the store can address.
    #[error("{count} points exceed the limit of {limit} points per tetrahedralisation")]
    TooManyPoints {
        /// Number of points given.
        count: usize,
        /// The maximum supported.
        limit: usize,
    },
    /// A query point with a non-finite coordinate (no location exists).
    #[error("cannot locate the point ({x}, {y}, {z}): its coordinates must be finite")]
    NonFiniteQuery {
        /// x.
        x: f64,
        /// y.
        y: f64,
        /// z.
        z: f64,
    },
    /// A vertex cannot be moved (see [`crate::delaunay::Triangulation::move_point`]).
    #[error("cannot move point {index}: {reason}")]
    CannotMove {
        /// Input index of the point.
        index: u32,
        /// Why.
        reason: &'static str,
    },
    /// The native (C++) back end reported an error; the message is its own.
    #[error("native back end failed: {0}")]
    Native(String),
}
