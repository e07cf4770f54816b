//! Uncertainty: ensembles of models from the data's uncertainties,
//! summarised on a grid (probability, entropy, cardinality and mode per
//! cell) and at gravity stations (mean and standard deviation).
//!
//! Courrioux et al. (2001, rule (e)) carry an uncertainty with every
//! observation but build one model. An ensemble draws `n` realisations
//! of the data within those uncertainties ([`perturb`], reproducibly
//! from `(seed, index)`: [`Draws`]), rebuilds each model and counts the
//! formation at every cell centre of a [`crate::grid::GridSpec`]
//! ([`Summary`]: integer counts, never `n` grids in memory). The
//! entropy is Wellmann & Regenauer-Lieb's (2012) `H = −Σ p log₂ p`.
//!
//! The result does not depend on the number of threads or processes:
//! counts are integers, gravity rows are kept by realisation index and
//! reduced in index order. With the `mpi` feature, `ensemble::mpi` deals the
//! realisations to ranks and reduces to rank 0.
//!
//! ```
//! use terrane::ensemble::{run, EnsembleConfig, Perturbation};
//! use terrane::grid::GridSpec;
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/project.toml");
//! let project = terrane::Project::open(&path).unwrap();
//! let cfg = EnsembleConfig {
//!     realisations: 3,
//!     seed: 42,
//!     perturbation: Perturbation::default(),
//!     grid: GridSpec::regular(&project.bounds().unwrap(), [6, 5, 4]).unwrap(),
//!     stations: vec![],
//!     station_grid: None,
//!     reference_density: 2670.0,
//!     build: terrane::BuildOptions::default(),
//! };
//! let e = run(&project, &cfg, &|_| {}).unwrap();
//! let h = e.summary.entropy();
//! assert_eq!(h.len(), 6 * 5 * 4);
//! assert!(h.iter().all(|&x| x >= 0.0 && x <= 3.0));
//! ```

mod draw;
#[cfg(feature = "mpi")]
pub mod mpi;
mod output;
mod perturb;
mod run;
mod summary;

pub use draw::{Draws, ErrorShape};
pub use output::{write_outputs, OutputOptions, Stats};
pub use perturb::{perturb, Perturbation, DEFAULT_KAPPA};
pub use run::{
    check_size, finish, fixed, realise, run, summarise, Ensemble, EnsembleConfig, Realisation,
    MAX_ENSEMBLE_BYTES,
};
pub use summary::Summary;

use thiserror::Error;

/// Errors of an ensemble.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum EnsembleError {
    /// The base project could not be set up.
    #[error("the base project: {0}")]
    Base(Box<crate::workflow::Error>),
    /// One realisation failed (it can be remade alone from its index
    /// and the seed).
    #[error("realisation {index} (seed {seed}): {source}")]
    Realisation {
        /// Realisation index.
        index: u64,
        /// The ensemble's seed.
        seed: u64,
        /// What failed.
        source: Box<crate::workflow::Error>,
    },
    /// The summary would need more memory than allowed.
    #[error("the ensemble needs about {:.1} GB for its summary and grids in flight (limit {:.0} GB); use fewer cells, formations or stations", *.bytes as f64 / 1e9, *.limit as f64 / 1e9)]
    TooLarge {
        /// Estimated bytes.
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// Parts of a summary that do not fit together.
    #[error("inconsistent ensemble summary: {0}")]
    Mismatch(String),
    /// A grid could not be exported.
    #[error(transparent)]
    Grid(#[from] crate::grid::GridError),
    /// An output could not be written.
    #[error(transparent)]
    Export(#[from] crate::io::export::ExportError),
    /// A map could not be drawn or written.
    #[error(transparent)]
    Gravity(#[from] crate::gravity::GravityError),
    /// The message-passing layer failed.
    #[error("MPI: {0}")]
    Mpi(String),
}
