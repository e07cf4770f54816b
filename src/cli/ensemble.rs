//! `terrane ensemble`: many models from the data's uncertainties,
//! summarised as probability, entropy and gravity statistics.

use std::path::PathBuf;
use std::time::Instant;

use terrane::ensemble::{
    self, EnsembleConfig, EnsembleError, ErrorShape, OutputOptions, Perturbation,
};
use terrane::gravity::stations::StationSpec;
use terrane::gravity::DEFAULT_REFERENCE_DENSITY;
use terrane::grid::GridRequest;
use terrane::io::grid_export::GridFormat;
use terrane::{BuildOptions, Project, SmoothingPolicy};

use super::common::{backend, CliError, Context};
use super::progress::Progress;

/// An ensemble expected to run longer than this is refused (hours).
const MAX_HOURS: f64 = 24.0;

/// Height of a station grid without an elevation above the model box (m).
const GRID_CLEARANCE: f64 = 100.0;

/// Arguments of `terrane ensemble`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Each realisation moves every observation within its stated uncertainty
(the source's `uncertainty`: contact points along the contact's normal when
an orientation of it is near, trace vertices across the trace in its
section or map, surface vertices along their normal, drill-hole contacts
along the hole; a Gaussian of that standard deviation, or with --shape
uniform a draw in [x - e, x + e]), turns orientations and dips by a von
Mises-Fisher draw (the source's `kappa`, default 200: about 5.7 degrees
RMS), shifts whole sections of sources with a `shift`, and draws the
densities of formations with a `density_sd`. Realisation i depends only on
(--seed, i): the outputs do not depend on --threads or on MPI ranks.

The model of each realisation is rebuilt in the base project's box and the
formation at every cell centre of the grid is counted (no grid per
realisation is kept). Writes into -o:
  probability.vti / probability.vo   p_<formation>, p_none, entropy (bits,
                                     -sum p log2 p), cardinality, mode
                                     (+ probability.legend.csv)
  gravity.csv                        x,y,z,gz_mean,gz_sd   (with --stations)
  gravity_realisations.csv           realisation,station,gz
  gz_mean.png, gz_sd.png             maps of the gravity statistics
  entropy_map.png                    the entropy at --map-z (default: mid-height)
  entropy_section.png                the entropy at --section-y (default: middle)

With --mpi (a build with the `mpi` feature, run under mpirun or srun) the
realisations are dealt to the ranks by index and rank 0 writes the same
files, byte for byte, as a serial run.

Examples:
  terrane ensemble project.toml -n 100 --seed 1 --cells 100,100,50 -o ens/
  terrane ensemble project.toml -n 400 --cells 60,60,40 --stations grid:41,41 -o ens/
  mpirun -n 8 terrane ensemble project.toml -n 1000 --cells 100,100,50 --mpi -o ens/")]
pub struct Args {
    /// The project file (TOML; see docs/project-file.md).
    pub project: PathBuf,
    /// Number of realisations.
    #[arg(short = 'n', long, default_value_t = 100)]
    pub realisations: u64,
    /// Seed of the ensemble.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The grid the formations are counted on.
    #[command(flatten)]
    pub cells: super::grid::CellArgs,
    /// Gravity stations, as `terrane gravity --stations` (grid:NX,NY[,Z],
    /// ground:NX,NY, dem:…, csv:…).
    #[arg(short, long, value_name = "LAYOUT")]
    pub stations: Option<String>,
    /// Reference density subtracted from every formation's (kg/m³).
    #[arg(long, default_value_t = DEFAULT_REFERENCE_DENSITY, value_name = "KG/M3")]
    pub reference_density: f64,
    /// Shape of the position errors: gaussian or uniform.
    #[arg(long, default_value = "gaussian")]
    pub shape: String,
    /// Concentration of orientations whose source sets no `kappa`.
    #[arg(long, allow_hyphen_values = true, default_value_t = ensemble::DEFAULT_KAPPA)]
    pub kappa: f64,
    /// Keep orientations and dips as measured.
    #[arg(long)]
    pub no_orientations: bool,
    /// No whole-section shifts.
    #[arg(long)]
    pub no_shifts: bool,
    /// Keep the densities as given.
    #[arg(long)]
    pub no_densities: bool,
    /// Grid formats to write (comma-separated: vti, vtr, voxet, csv, npy).
    #[arg(long, default_value = "vti,voxet")]
    pub format: String,
    /// Elevation of the entropy map (m).
    #[arg(long, allow_hyphen_values = true)]
    pub map_z: Option<f64>,
    /// Northing of the entropy section (m).
    #[arg(long, allow_hyphen_values = true)]
    pub section_y: Option<f64>,
    /// Delaunay back end: `pure`, `pure-par` or `cgal` (native builds).
    #[arg(long, default_value = "pure")]
    pub backend: String,
    /// Spread the realisations over MPI ranks (needs the `mpi` feature).
    #[arg(long)]
    pub mpi: bool,
    /// Output directory.
    #[arg(short, long, default_value = "ensemble")]
    pub out: PathBuf,
}

impl From<EnsembleError> for CliError {
    fn from(e: EnsembleError) -> CliError {
        match &e {
            EnsembleError::Mismatch(_) | EnsembleError::Mpi(_) => CliError::internal(e),
            _ => CliError::user(e),
        }
    }
}

fn formats(s: &str) -> Result<Vec<GridFormat>, CliError> {
    s.split(',')
        .map(|f| {
            GridFormat::from_name(f.trim()).ok_or_else(|| {
                CliError::user(format!(
                    "--format {f}: unknown; known: vti, vtr, voxet, csv, npy"
                ))
            })
        })
        .collect()
}

/// Runs `terrane ensemble`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    if args.realisations == 0 {
        return Err(CliError::user("-n: at least one realisation is needed"));
    }
    if args.kappa.is_nan() || args.kappa <= 0.0 {
        return Err(CliError::user(format!(
            "--kappa {}: a concentration must be positive",
            args.kappa
        )));
    }
    let shape: ErrorShape = args.shape.parse().map_err(CliError::user)?;
    let formats = formats(&args.format)?;
    let backend = backend(&args.backend)?;
    let station_spec: Option<StationSpec> = args.stations.as_deref().map(str::parse).transpose()?;
    let (size, window) = args.cells.request()?;
    let size = size.ok_or_else(|| CliError::user("give --cells NX,NY,NZ or --spacing DX,DY,DZ"))?;
    let mpi_world = start_mpi(args.mpi)?;

    let spin = Progress::spinner(ctx, "reading the project");
    let project = ensemble::fixed(&Project::open(&args.project)?)?;
    spin.finish("project read");
    let bounds = project.bounds()?;
    let grid = GridRequest { size, window }
        .spec(&bounds)
        .map_err(CliError::user)?;

    // The base model: checks the data build at all, times one full
    // build, and places ground-following stations.
    let build = BuildOptions {
        backend,
        smoothing: None,
        policy: SmoothingPolicy::Refuse,
    };
    let spin = Progress::spinner(ctx, "building the base model");
    let t0 = Instant::now();
    let base = project.build(&build)?;
    let t_build = t0.elapsed().as_secs_f64();
    spin.finish(format!("base model built in {t_build:.2} s"));
    let (stations, station_grid) = match &station_spec {
        Some(s) => base.stations(s, bounds.max.z + GRID_CLEARANCE)?,
        None => (Vec::new(), None),
    };
    let cfg = EnsembleConfig {
        realisations: args.realisations,
        seed: args.seed,
        perturbation: Perturbation {
            shape,
            positions: true,
            orientations: !args.no_orientations,
            shifts: !args.no_shifts,
            densities: !args.no_densities,
            default_kappa: args.kappa,
        },
        grid,
        stations,
        station_grid,
        reference_density: args.reference_density,
        build,
    };
    ensemble::check_size(&cfg, project.data().formations.len())?;
    let workers = rayon::current_num_threads().max(1) as f64 * ranks(&mpi_world) as f64;
    let hours = t_build * args.realisations as f64 / workers / 3600.0;
    if hours > MAX_HOURS {
        return Err(CliError::user(format!(
            "{} realisations would take about {hours:.0} h ({t_build:.1} s each on {workers} workers); use fewer (-n) or more ranks",
            args.realisations
        )));
    }

    let bar = Progress::bar(ctx, "realisations", args.realisations);
    let t1 = Instant::now();
    let result = summarise(&project, &cfg, &mpi_world, &|n| bar.set_position(n))?;
    let t_all = t1.elapsed().as_secs_f64();
    let Some(result) = result else {
        // Another rank than 0: rank 0 writes and reports.
        bar.finish("done");
        return Ok(());
    };
    bar.finish(format!("{} realisations", args.realisations));
    let opts = OutputOptions {
        formats,
        map_z: args.map_z,
        section_y: args.section_y,
    };
    let spin = Progress::spinner(ctx, "writing");
    let written = ensemble::write_outputs(&args.out, &result, &opts)?;
    spin.finish("written");
    if !ctx.quiet {
        let st = result.stats();
        let per = t_all / args.realisations as f64;
        println!(
            "{} realisations (seed {}) on {} cells: mean entropy {:.3} bits (max {:.3}); {:.1}% of the volume seen as more than one formation",
            args.realisations,
            args.seed,
            cfg.grid.len(),
            st.mean_entropy,
            st.max_entropy,
            100.0 * st.uncertain_share
        );
        match &st.most_uncertain {
            Some((name, v)) => println!(
                "most uncertain formation: {name} (volume integral of p(1-p) {:.3e} m³)",
                v
            ),
            None => println!("no formation is uncertain on this grid"),
        }
        if let Some((mean, sd)) = result.summary.gravity_stats() {
            let max_sd = sd.iter().fold(0.0f64, |m, &x| m.max(x));
            let (lo, hi) = mean
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            println!(
                "gravity at {} stations: mean g_z {lo:.3} to {hi:.3} mGal, standard deviation up to {max_sd:.3} mGal",
                cfg.stations.len()
            );
        }
        println!(
            "time per realisation {per:.3} s (wall {t_all:.1} s / {}), one full build {t_build:.3} s: ratio {:.2}",
            args.realisations,
            per / t_build
        );
        for p in &written {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}

#[cfg(feature = "mpi")]
type World = Option<terrane::ensemble::mpi::Session>;
#[cfg(not(feature = "mpi"))]
type World = Option<()>;

#[cfg(feature = "mpi")]
fn start_mpi(on: bool) -> Result<World, CliError> {
    if !on {
        return Ok(None);
    }
    Ok(Some(terrane::ensemble::mpi::Session::start()?))
}

#[cfg(not(feature = "mpi"))]
fn start_mpi(on: bool) -> Result<World, CliError> {
    if on {
        return Err(CliError::user(
            "--mpi: this terrane was built without the `mpi` feature; rebuild with `cargo build --release --features mpi` (needs openmpi-bin, libopenmpi-dev, libclang-dev)",
        ));
    }
    Ok(None)
}

#[cfg(feature = "mpi")]
fn ranks(w: &World) -> usize {
    w.as_ref().map_or(1, |s| s.size())
}

#[cfg(not(feature = "mpi"))]
fn ranks(_: &World) -> usize {
    1
}

/// The whole summary on rank 0 (and serially), `None` on other ranks.
#[cfg(feature = "mpi")]
fn summarise(
    project: &Project,
    cfg: &EnsembleConfig,
    world: &World,
    done: &(dyn Fn(u64) + Sync),
) -> Result<Option<ensemble::Ensemble>, CliError> {
    match world {
        Some(s) => Ok(s.run(project, cfg, done)?),
        None => Ok(Some(ensemble::run(project, cfg, done)?)),
    }
}

/// The whole summary (serial build).
#[cfg(not(feature = "mpi"))]
fn summarise(
    project: &Project,
    cfg: &EnsembleConfig,
    _world: &World,
    done: &(dyn Fn(u64) + Sync),
) -> Result<Option<ensemble::Ensemble>, CliError> {
    Ok(Some(ensemble::run(project, cfg, done)?))
}
