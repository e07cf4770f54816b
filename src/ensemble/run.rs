//! Making and summarising realisations: perturb the data, rebuild the
//! model from scratch, label the grid, compute the gravity.
//!
//! Each realisation is rebuilt from scratch: the reconstruction's
//! incremental update only inserts sites, and a realisation moves most
//! of them, so a rebuild is both the exact answer and the fastest one.

use std::sync::atomic::{AtomicU64, Ordering};

use glam::DVec3;
use rayon::prelude::*;

use super::draw::Draws;
use super::perturb::{perturb, Perturbation};
use super::summary::Summary;
use super::EnsembleError;
use crate::data::FormationTable;
use crate::gravity::stations::StationGrid;
use crate::gravity::Field;
use crate::grid::{GridSpec, LabelOptions};
use crate::workflow::{BuildOptions, Project};

/// Memory an ensemble may plan for before it is refused (bytes).
pub const MAX_ENSEMBLE_BYTES: u64 = 16 << 30;

/// What an ensemble draws and where it summarises.
#[derive(Clone, Debug)]
pub struct EnsembleConfig {
    /// Number of realisations.
    pub realisations: u64,
    /// Seed of the ensemble; realisation `i` uses stream `i` of it.
    pub seed: u64,
    /// Which uncertainties are drawn.
    pub perturbation: Perturbation,
    /// The grid the formations are counted on.
    pub grid: GridSpec,
    /// Gravity stations (world coordinates); empty: no gravity.
    pub stations: Vec<DVec3>,
    /// Their plan grid, when they form one (for maps).
    pub station_grid: Option<StationGrid>,
    /// Reference density subtracted from every formation's (kg/m³).
    pub reference_density: f64,
    /// How each realisation is built.
    pub build: BuildOptions,
}

/// One realisation's results.
#[derive(Clone, Debug, PartialEq)]
pub struct Realisation {
    /// Formation code of every cell centre (−1: outside the model).
    pub formation: Vec<i32>,
    /// `gz` at the stations (mGal), when there are stations.
    pub gz: Option<Vec<f64>>,
}

/// An ensemble's summary with what is needed to write it.
#[derive(Clone, Debug)]
pub struct Ensemble {
    /// Project name.
    pub name: String,
    /// The base project's formation table (names and colours; densities
    /// as given).
    pub formations: FormationTable,
    /// The counts and gravity rows.
    pub summary: Summary,
    /// The grid.
    pub grid: GridSpec,
    /// The stations.
    pub stations: Vec<DVec3>,
    /// Their plan grid, when they form one.
    pub station_grid: Option<StationGrid>,
}

/// Refuses an ensemble whose summary and in-flight grids would not fit.
pub fn check_size(cfg: &EnsembleConfig, formations: usize) -> Result<u64, EnsembleError> {
    let threads = rayon::current_num_threads() as u64;
    let bytes = Summary::estimate_bytes(
        cfg.grid.len(),
        formations,
        cfg.realisations as usize,
        cfg.stations.len(),
    ) + threads * (cfg.grid.len() as u64) * 12;
    if bytes > MAX_ENSEMBLE_BYTES {
        return Err(EnsembleError::TooLarge {
            bytes,
            limit: MAX_ENSEMBLE_BYTES,
        });
    }
    Ok(bytes)
}

/// Builds realisation `index` of `project` (whose box must be fixed:
/// [`Project::with_bounds`]) and labels it.
///
/// ```
/// use terrane::ensemble::{fixed, realise, EnsembleConfig, Perturbation};
/// use terrane::grid::GridSpec;
/// // One drill hole: Upper above a contact at z = 50 (± 5 m), Lower below.
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ensemble/project.toml");
/// let p = fixed(&terrane::Project::open(&path).unwrap()).unwrap();
/// let cfg = EnsembleConfig {
///     realisations: 1,
///     seed: 3,
///     perturbation: Perturbation::default(),
///     grid: GridSpec::regular(&p.bounds().unwrap(), [1, 1, 10]).unwrap(),
///     stations: vec![],
///     station_grid: None,
///     reference_density: 2670.0,
///     build: terrane::BuildOptions::default(),
/// };
/// let r = realise(&p, &cfg, 0).unwrap();
/// assert_eq!(r.formation.len(), 10);
/// // Far from the contact every draw agrees: Lower at the bottom, Upper on top.
/// assert_eq!((r.formation[0], r.formation[9]), (1, 0));
/// assert!(r.gz.is_none());
/// ```
pub fn realise(
    project: &Project,
    cfg: &EnsembleConfig,
    index: u64,
) -> Result<Realisation, EnsembleError> {
    let fail = |e: crate::workflow::Error| EnsembleError::Realisation {
        index,
        seed: cfg.seed,
        source: Box::new(e),
    };
    let mut draws = Draws::new(cfg.seed, index);
    let data = perturb(project.data(), &cfg.perturbation, &mut draws);
    let model = project.with_data(data).build(&cfg.build).map_err(fail)?;
    let grid = model
        .grid(&cfg.grid, &LabelOptions::default())
        .map_err(fail)?;
    let gz = if cfg.stations.is_empty() {
        None
    } else {
        let f = model
            .gravity(cfg.reference_density, &cfg.stations)
            .map_err(fail)?;
        Some(f.iter().map(Field::gz).collect())
    };
    Ok(Realisation {
        formation: grid.formation().to_vec(),
        gz,
    })
}

/// Summarises the realisations `indices` of `project` (in parallel;
/// the result does not depend on the thread count), calling `done` with
/// the number finished after each one.
pub fn summarise(
    project: &Project,
    cfg: &EnsembleConfig,
    indices: &[u64],
    done: &(dyn Fn(u64) + Sync),
) -> Result<Summary, EnsembleError> {
    let cells = cfg.grid.len();
    let nf = project.data().formations.len();
    let finished = AtomicU64::new(0);
    indices
        .par_iter()
        .try_fold(
            || Summary::new(cells, nf),
            |mut s, &i| {
                let r = realise(project, cfg, i)?;
                s.add_labels(&r.formation)?;
                if let Some(g) = r.gz {
                    s.add_gravity(i, g);
                }
                done(finished.fetch_add(1, Ordering::Relaxed) + 1);
                Ok(s)
            },
        )
        .try_reduce(
            || Summary::new(cells, nf),
            |mut a, b| {
                a.merge(b)?;
                Ok(a)
            },
        )
}

/// Runs the whole ensemble on this process: every realisation
/// `0..cfg.realisations`.
///
/// ```
/// use terrane::ensemble::{run, EnsembleConfig, Perturbation};
/// use terrane::grid::GridSpec;
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/project.toml");
/// let p = terrane::Project::open(&path).unwrap();
/// let cfg = EnsembleConfig {
///     realisations: 2,
///     seed: 1,
///     perturbation: Perturbation::default(),
///     grid: GridSpec::regular(&p.bounds().unwrap(), [4, 4, 4]).unwrap(),
///     stations: vec![],
///     station_grid: None,
///     reference_density: 2670.0,
///     build: terrane::BuildOptions::default(),
/// };
/// let e = run(&p, &cfg, &|_| {}).unwrap();
/// assert_eq!(e.summary.realisations(), 2);
/// ```
pub fn run(
    project: &Project,
    cfg: &EnsembleConfig,
    done: &(dyn Fn(u64) + Sync),
) -> Result<Ensemble, EnsembleError> {
    let project = fixed(project)?;
    check_size(cfg, project.data().formations.len())?;
    let indices: Vec<u64> = (0..cfg.realisations).collect();
    let summary = summarise(&project, cfg, &indices, done)?;
    Ok(finish(&project, cfg, summary))
}

/// The project with its box fixed, so that every realisation is built
/// in the same box whatever its data's extent.
pub fn fixed(project: &Project) -> Result<Project, EnsembleError> {
    let b = project
        .bounds()
        .map_err(|e| EnsembleError::Base(Box::new(e)))?;
    Ok(project.clone().with_bounds(b))
}

/// The ensemble record of a complete summary.
pub fn finish(project: &Project, cfg: &EnsembleConfig, summary: Summary) -> Ensemble {
    Ensemble {
        name: project.name().to_string(),
        formations: project.data().formations.clone(),
        summary,
        grid: cfg.grid.clone(),
        stations: cfg.stations.clone(),
        station_grid: cfg.station_grid,
    }
}
