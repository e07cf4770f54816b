//! The one error of the pipeline API: every domain's error inside, so a
//! caller matches on the stage that failed or prints the message.

use thiserror::Error;

use crate::discretize::DiscretizeError;
use crate::gravity::GravityError;
use crate::io::export::ExportError;
use crate::io::ReadError;
use crate::model_file::NativeError;
use crate::query::QueryError;
use crate::reconstruct::ReconstructError;
use crate::section::SectionError;
use crate::smooth::SmoothError;
use crate::topology::TopologyError;

/// Why a step of the pipeline failed ([`crate::Project`],
/// [`crate::Model`]).
///
/// ```
/// let e = terrane::Project::open(std::path::Path::new("no/such/project.toml")).err().unwrap();
/// assert!(matches!(e, terrane::Error::Read(_)));
/// assert!(e.to_string().contains("no/such/project.toml"));
/// ```
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum Error {
    /// The project file or a data file it names (boxed: it is large).
    #[error(transparent)]
    Read(Box<ReadError>),
    /// Discretisation into sites (boxed: it is large next to the others).
    #[error(transparent)]
    Sites(Box<DiscretizeError>),
    /// Neither an `[extent]` nor data to derive the model box from.
    #[error("{project}: no [extent] and no data to derive the model box from")]
    NoBox {
        /// The project.
        project: String,
    },
    /// The Voronoi reconstruction.
    #[error(transparent)]
    Reconstruct(#[from] ReconstructError),
    /// A model that does not validate (a broken invariant: a bug).
    #[error("the model is invalid: {0}")]
    Invalid(#[from] TopologyError),
    /// Smoothing could not run (bad options, or a native failure).
    #[error(transparent)]
    Smooth(#[from] SmoothError),
    /// Smoothing ran but its result breaks the ball rule's guarantees,
    /// and [`crate::SmoothingPolicy::Refuse`] asked not to keep the raw
    /// model instead.
    #[error("smoothing refused: it honoured {honoured} of {tested} sites and left {self_intersections} self-intersections (the ball rule guarantees all and none; ask for SmoothingPolicy::KeepRaw to keep the raw model)")]
    SmoothingRefused {
        /// Sites inside their own smoothed region.
        honoured: usize,
        /// Sites tested.
        tested: usize,
        /// Intersecting triangle pairs.
        self_intersections: usize,
    },
    /// The saved model cannot be rebuilt from its sites (for smoothing).
    #[error("{model}: {why}; rebuild it with `terrane build`")]
    NotRebuildable {
        /// The model's name.
        model: String,
        /// Why.
        why: String,
    },
    /// The model's faces cannot be prepared for point location.
    #[error(transparent)]
    Query(#[from] QueryError),
    /// A grid of the model (its geometry, a mask, a missing density).
    #[error(transparent)]
    Grid(#[from] crate::grid::GridError),
    /// A picture.
    #[error(transparent)]
    Section(#[from] SectionError),
    /// Gravity.
    #[error(transparent)]
    Gravity(#[from] GravityError),
    /// A geological operator (`crate::ops`).
    #[error(transparent)]
    Ops(#[from] crate::ops::OpsError),
    /// Reading or writing the native model file.
    #[error(transparent)]
    Native(#[from] NativeError),
    /// Exports.
    #[error(transparent)]
    Export(#[from] ExportError),
    /// Remeshing (`crate::remesh`).
    #[error(transparent)]
    Remesh(#[from] crate::remesh::RemeshError),
}

impl From<ReadError> for Error {
    fn from(e: ReadError) -> Error {
        Error::Read(Box::new(e))
    }
}

impl From<DiscretizeError> for Error {
    fn from(e: DiscretizeError) -> Error {
        Error::Sites(Box::new(e))
    }
}
