//! Errors of [`smooth`](super::smooth).

use crate::topology::{EditError, FaceId, TopologyError};

/// Why smoothing failed.
#[derive(Debug, thiserror::Error)]
pub enum SmoothError {
    /// A configuration value is out of range.
    #[error("invalid smoothing configuration: {0}")]
    Config(String),
    /// A topology operator refused an edit (a vertex split or the
    /// triangulation of a face): an internal error, the reconstruction's
    /// model should have validated.
    #[error("topology edit failed while smoothing: {0}; check that the reconstruction's model validates (Model::validate)")]
    Edit(#[from] EditError),
    /// The smoothed model does not validate.
    #[error("the smoothed model is invalid: {0}")]
    Invalid(TopologyError),
    /// A face has a hole (Voronoi faces are convex polygons without holes).
    #[error(
        "face {0:?} has a hole; smoothing expects the convex faces of a Voronoi reconstruction"
    )]
    HoledFace(FaceId),
}
