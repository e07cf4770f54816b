//! Gravity inversion over the geological model: a Monte-Carlo random walk
//! through geological hypotheses (Courrioux et al. 2001, §4.4–§6;
//! Mosegaard & Tarantola 1995).
//!
//! * [`space`]: what may move — contact groups (vertical offsets with a
//!   Gaussian prior from the data's uncertainty) and formation densities.
//! * [`chain`]: one chain — a [`Reconstruction`](crate::reconstruct::Reconstruction)
//!   moved in place by [`move_sites`](crate::reconstruct::Reconstruction::move_sites)
//!   (local Delaunay and Radial Edge edits) and the gravity of the faces
//!   the edit removed and added; Metropolis acceptance on the likelihood,
//!   proposals that sample the prior.
//! * [`run()`]: parallel chains with their own seeds, step-size adaptation
//!   during burn-in toward a target acceptance rate, samples after it,
//!   the maximum a posteriori model, Gelman–Rubin R̂ across chains.
//! * [`output`]: the misfit trace, parameter table, MAP model, posterior
//!   formation probability and entropy grids (the ensemble accumulators)
//!   and residual maps.
//!
//! ```no_run
//! use terrane::invert::{run, Problem, Settings, ModelSpace};
//! use terrane::gravity::observed::read_observed;
//! let p = terrane::Project::open(std::path::Path::new("project.toml")).unwrap();
//! let d = p.sites().unwrap();
//! let space = ModelSpace::from_data(p.data(), &d.sites, &d.formations, None).unwrap();
//! let observed = read_observed(std::path::Path::new("obs.csv")).unwrap();
//! let problem = Problem {
//!     sites: &d.sites,
//!     formations: &d.formations,
//!     bounds: p.bounds().unwrap(),
//!     config: Default::default(),
//!     space: &space,
//!     observed: &observed,
//!     grid: None,
//!     settings: Settings { sigma: 0.5, ..Settings::default() },
//! };
//! let inv = run(&problem, &|_, _| {}).unwrap();
//! println!("{}", inv.summary(&space));
//! ```

pub mod chain;
pub mod output;
pub mod run;
pub mod space;

pub use chain::{Chain, Fit};
pub use output::write_outputs;
pub use run::{gelman_rubin, run, ChainResult, Inversion};
pub use space::{DensityParam, Group, ModelSpace};

use thiserror::Error;

use crate::data::FormationTable;
use crate::discretize::Site;
use crate::geom::Aabb;
use crate::gravity::observed::Observed;
use crate::grid::GridSpec;
use crate::reconstruct::Config;

/// The likelihood of the residual at the stations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Likelihood {
    /// Independent Gaussian errors of standard deviation σ.
    #[default]
    Gaussian,
    /// Student-t errors of scale σ and `nu` degrees of freedom: heavy
    /// tails, so a few outlying stations do not dominate.
    StudentT {
        /// Degrees of freedom (> 0).
        nu: f64,
    },
}

/// The topology rules a move must keep.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Rules {
    /// No formation present at the start disappears (default).
    #[default]
    KeepFormations,
    /// Every formation keeps its number of regions (no unit pinches out
    /// into pieces, no new lens).
    KeepRegions,
    /// Anything the data allow.
    None,
}

/// How the chains run.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Noise standard deviation (or Student-t scale) of the observed
    /// anomaly (mGal).
    pub sigma: f64,
    /// The likelihood.
    pub likelihood: Likelihood,
    /// Remove the best-fit constant from the residual (relative data).
    pub remove_constant: bool,
    /// Reference density subtracted from every formation's (kg/m³).
    pub reference_density: f64,
    /// Iterations per chain, burn-in included.
    pub iterations: usize,
    /// Burn-in iterations (step adaptation; no samples kept).
    pub burn_in: usize,
    /// Keep a sample every `thin` iterations after burn-in.
    pub thin: usize,
    /// Number of chains (run in parallel, chain `c` on stream `c` of the seed).
    pub chains: usize,
    /// Seed.
    pub seed: u64,
    /// Acceptance rate the burn-in adapts the step toward.
    pub target_acceptance: f64,
    /// Initial step β (fraction of the prior's spread, 0 < β ≤ 1).
    pub step: f64,
    /// Topology rules.
    pub rules: Rules,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            sigma: 0.5,
            likelihood: Likelihood::Gaussian,
            remove_constant: false,
            reference_density: 2670.0,
            iterations: 2000,
            burn_in: 500,
            thin: 10,
            chains: 2,
            seed: 1,
            target_acceptance: 0.25,
            step: 0.3,
            rules: Rules::KeepFormations,
        }
    }
}

impl Settings {
    /// Checks the settings, naming the first bad one.
    pub fn check(&self) -> Result<(), InvertError> {
        let bad = |what: &str| Err(InvertError::Setting(what.to_string()));
        if !(self.sigma > 0.0 && self.sigma.is_finite()) {
            return bad("sigma must be a positive number of mGal");
        }
        if let Likelihood::StudentT { nu } = self.likelihood {
            if !(nu > 0.0 && nu.is_finite()) {
                return bad("the Student-t degrees of freedom must be positive");
            }
        }
        if self.iterations == 0 || self.chains == 0 || self.thin == 0 {
            return bad("iterations, chains and thin must be at least 1");
        }
        if self.burn_in >= self.iterations {
            return bad("the burn-in must be shorter than the iterations");
        }
        if !(self.step > 0.0 && self.step <= 1.0) {
            return bad("the step must be in (0, 1]");
        }
        if !(self.target_acceptance > 0.0 && self.target_acceptance < 1.0) {
            return bad("the target acceptance must be in (0, 1)");
        }
        Ok(())
    }
}

/// An inversion problem: the starting sites, the model space, the data.
#[derive(Clone, Debug)]
pub struct Problem<'a> {
    /// Sites of the starting model.
    pub sites: &'a [Site],
    /// Formations (densities: the prior means, or fixed values).
    pub formations: &'a FormationTable,
    /// The model box.
    pub bounds: Aabb,
    /// How the model is reconstructed.
    pub config: Config,
    /// What moves.
    pub space: &'a ModelSpace,
    /// The observed anomaly.
    pub observed: &'a Observed,
    /// Grid of the posterior formation probability (none: not computed).
    pub grid: Option<GridSpec>,
    /// How the chains run.
    pub settings: Settings,
}

/// Why an inversion failed.
#[derive(Debug, Error)]
pub enum InvertError {
    /// A setting is out of range.
    #[error("invalid inversion setting: {0}")]
    Setting(String),
    /// Nothing carries an uncertainty.
    #[error("nothing can move: no contact observation has an uncertainty and no formation a density_sd; set `uncertainty` on a source or `density_sd` on a formation")]
    EmptySpace,
    /// A formation of the model has no density.
    #[error(
        "formation `{0}` has no density: the gravity of the model needs one for every formation"
    )]
    NoDensity(String),
    /// The observed anomaly has no station.
    #[error("the observed anomaly has no station")]
    NoStations,
    /// A reconstruction failed.
    #[error(transparent)]
    Reconstruct(#[from] crate::reconstruct::ReconstructError),
    /// The gravity failed.
    #[error(transparent)]
    Gravity(#[from] crate::gravity::GravityError),
    /// The posterior grid failed.
    #[error(transparent)]
    Grid(#[from] crate::grid::GridError),
    /// Point location for the grid failed.
    #[error(transparent)]
    Query(#[from] crate::query::QueryError),
    /// The ensemble accumulators or writers failed.
    #[error(transparent)]
    Ensemble(#[from] crate::ensemble::EnsembleError),
    /// Writing an output failed.
    #[error(transparent)]
    Output(#[from] crate::io::export::ExportError),
    /// Saving the MAP model failed.
    #[error(transparent)]
    ModelFile(#[from] crate::model_file::NativeError),
    /// An invariant broke (a bug).
    #[error("internal error in the inversion: {0}")]
    Internal(String),
}
