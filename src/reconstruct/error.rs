//! Why a reconstruction failed.

use crate::data::{FormationId, Provenance};
use crate::delaunay::DelaunayError;
use crate::geom::Aabb;
use crate::topology::{EditError, TopologyError};
use thiserror::Error;

/// Errors of [`reconstruct`](super::reconstruct) and
/// [`insert_sites`](super::Reconstruction::insert_sites). Site numbers are
/// indices into the sites given, with the observation they came from.
#[derive(Debug, Error)]
pub enum ReconstructError {
    /// The model box is empty, flat or not finite.
    #[error("the model box {bounds:?} is empty, flat or not finite; give [extent] min < max on every axis")]
    EmptyBox {
        /// The box.
        bounds: Aabb,
    },
    /// No site lies strictly inside the box.
    #[error("none of the {given} sites lies strictly inside the model box; check [extent] and the data's coordinates")]
    NoSites {
        /// Sites given.
        given: usize,
    },
    /// A site names a formation the table does not have.
    #[error("site {site} (from {provenance}) has formation id {} which is not in the formation table", formation.0)]
    UnknownFormation {
        /// Site index.
        site: usize,
        /// Its formation.
        formation: FormationId,
        /// Where it came from.
        provenance: Provenance,
    },
    /// A site position is NaN or infinite.
    #[error("site {site} (from {provenance}) has a coordinate that is not a finite number")]
    NotFinite {
        /// Site index.
        site: usize,
        /// Where it came from.
        provenance: Provenance,
    },
    /// Fault sites none of which touches a site of a known formation, so
    /// no colour can reach them.
    #[error("{count} fault (undetermined) sites, e.g. site {example}, touch no site of a known formation; add data on either side of the fault")]
    IsolatedFaultSites {
        /// How many.
        count: usize,
        /// One of them.
        example: usize,
    },
    /// The triangulation failed.
    #[error(transparent)]
    Delaunay(#[from] DelaunayError),
    /// A topology operator refused the faces (an internal error).
    #[error("building the Radial Edge model failed: {0}")]
    Edit(#[from] EditError),
    /// The model does not validate (an internal error).
    #[error("the reconstructed model is invalid: {0}")]
    Invalid(#[from] TopologyError),
    /// A site cannot be moved as asked.
    #[error("cannot move site {site}: {reason}")]
    BadMove {
        /// Index of the site.
        site: usize,
        /// Why.
        reason: String,
    },
    /// An invariant of the reconstruction does not hold (a bug).
    #[error("internal error in reconstruction: {0}")]
    Internal(String),
}
