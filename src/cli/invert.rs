//! `terrane invert`: a Monte-Carlo random walk through the geological
//! hypotheses the data allow, toward models whose gravity fits an
//! observed anomaly.

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use terrane::gravity::observed::read_observed;
use terrane::gravity::DEFAULT_REFERENCE_DENSITY;
use terrane::grid::GridRequest;
use terrane::invert::{self, InvertError, Likelihood, ModelSpace, Problem, Rules, Settings};
use terrane::reconstruct::Config;
use terrane::Project;

use super::common::{backend, CliError, Context};
use super::progress::Progress;

/// Iterations × chains past which a run is refused up front.
const MAX_STEPS: u64 = 100_000_000;

/// Arguments of `terrane invert`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
The model space: every contact observation with an uncertainty (the
source's `uncertainty`, or a trace's own) moves as one group by a vertical
offset with a Gaussian prior of that standard deviation (with
--deeper-than Z only its sites at or below Z: the deep part of a section);
every formation with a `density_sd` has a Gaussian density prior. A move
changes one parameter by a preconditioned Crank-Nicolson step, which
samples the prior; it is accepted by the Metropolis rule on the likelihood
of the residual at the stations (Mosegaard & Tarantola 1995). The model is
updated in place: the moved sites' Delaunay stars and Radial Edge faces,
and the gravity of the faces removed and added. A move that takes a site
out of the box, onto another, or breaks --rules is rejected.

During --burn-in the step is adapted toward --target-acceptance; after it
a sample is kept every --thin iterations. Writes into -o:
  trace.csv          chain,iteration,chi2,rms,parameter,accepted,inadmissible,step
  parameters.csv     prior, posterior mean and sd, MAP value and R-hat of each parameter
  samples.csv        the kept samples
  gravity.csv        observed, start and MAP anomalies and residuals
  residual_start.png, residual_map.png
  summary.txt        acceptance, misfits, R-hat, posterior of every parameter
  map/model.bin      the maximum a posteriori model (sites and densities included)
  posterior/         with --cells or --spacing: formation probability and entropy
                     of the kept samples (probability.vti/.vo, entropy maps)

Examples:
  terrane invert project.toml --observed obs.csv --sigma 0.5 --iterations 20000 --chains 2 --seed 1 -o inv/
  terrane invert project.toml --observed obs.csv --sigma 0.2 --student-t 4 --remove-constant --cells 60,60,30 -o inv/")]
pub struct Args {
    /// The project file (TOML).
    pub project: PathBuf,
    /// The observed anomaly (CSV `x,y,z,gz_obs`, mGal).
    #[arg(long, value_name = "CSV")]
    pub observed: PathBuf,
    /// Noise standard deviation of the observed anomaly (mGal).
    #[arg(long, value_name = "MGAL")]
    pub sigma: f64,
    /// Iterations per chain (burn-in included).
    #[arg(long, default_value_t = 2000)]
    pub iterations: usize,
    /// Burn-in iterations (default: a quarter of the iterations).
    #[arg(long)]
    pub burn_in: Option<usize>,
    /// Keep a sample every N iterations after burn-in.
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub thin: usize,
    /// Number of chains (run in parallel).
    #[arg(long, default_value_t = 2)]
    pub chains: usize,
    /// Seed (chain c uses stream c).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Student-t likelihood with NU degrees of freedom (outliers).
    #[arg(long, value_name = "NU")]
    pub student_t: Option<f64>,
    /// Remove the best-fit constant from the residual.
    #[arg(long)]
    pub remove_constant: bool,
    /// Reference density subtracted from every formation's (kg/m³).
    #[arg(long, default_value_t = DEFAULT_REFERENCE_DENSITY, value_name = "KG/M3")]
    pub reference_density: f64,
    /// Topology rule: keep-formations (no unit disappears), keep-regions
    /// (no unit splits or gains a lens) or none.
    #[arg(long, default_value = "keep-formations")]
    pub rules: String,
    /// Only sites at or below this elevation move (m).
    #[arg(long, allow_hyphen_values = true, value_name = "Z")]
    pub deeper_than: Option<f64>,
    /// Acceptance rate the burn-in adapts the step toward.
    #[arg(long, default_value_t = 0.25)]
    pub target_acceptance: f64,
    /// Initial step, as a fraction of each prior's spread (0, 1].
    #[arg(long, default_value_t = 0.3)]
    pub step: f64,
    /// The posterior grid.
    #[command(flatten)]
    pub cells: super::grid::CellArgs,
    /// Delaunay back end: `pure`, `pure-par` or `cgal` (native builds).
    #[arg(long, default_value = "pure")]
    pub backend: String,
    /// Output directory.
    #[arg(short, long, default_value = "inversion")]
    pub out: PathBuf,
}

impl From<InvertError> for CliError {
    fn from(e: InvertError) -> CliError {
        match &e {
            InvertError::Internal(_) => CliError::internal(e),
            _ => CliError::user(e),
        }
    }
}

fn rules(s: &str) -> Result<Rules, CliError> {
    match s {
        "keep-formations" => Ok(Rules::KeepFormations),
        "keep-regions" => Ok(Rules::KeepRegions),
        "none" => Ok(Rules::None),
        other => Err(CliError::user(format!(
            "--rules {other}: unknown; known: keep-formations, keep-regions, none"
        ))),
    }
}

/// Runs `terrane invert`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let settings = Settings {
        sigma: args.sigma,
        likelihood: match args.student_t {
            Some(nu) => Likelihood::StudentT { nu },
            None => Likelihood::Gaussian,
        },
        remove_constant: args.remove_constant,
        reference_density: args.reference_density,
        iterations: args.iterations,
        burn_in: args.burn_in.unwrap_or(args.iterations / 4),
        thin: args.thin,
        chains: args.chains,
        seed: args.seed,
        target_acceptance: args.target_acceptance,
        step: args.step,
        rules: rules(&args.rules)?,
    };
    settings.check()?;
    let steps = args.iterations as u64 * args.chains as u64;
    if steps > MAX_STEPS {
        return Err(CliError::user(format!(
            "{} iterations × {} chains = {steps} steps: more than {MAX_STEPS} would run for days; use fewer",
            args.iterations, args.chains
        )));
    }
    let backend = backend(&args.backend)?;
    let (size, window) = args.cells.request()?;
    let observed = read_observed(&args.observed)?;

    let spin = Progress::spinner(ctx, "reading the project");
    let project = Project::open(&args.project)?;
    let bounds = project.bounds()?;
    let metric = project
        .site_options()
        .metric()
        .map_err(|e| CliError::user(terrane::Error::from(e)))?;
    let d = project.sites()?;
    spin.finish(format!("{} sites", d.sites.len()));
    let space = ModelSpace::from_data(project.data(), &d.sites, &d.formations, args.deeper_than)?;
    let grid = match size {
        Some(size) => Some(
            GridRequest { size, window }
                .spec(&bounds)
                .map_err(CliError::user)?,
        ),
        None => None,
    };
    let problem = Problem {
        sites: &d.sites,
        formations: &d.formations,
        bounds,
        config: Config { backend, metric },
        space: &space,
        observed: &observed,
        grid,
        settings,
    };
    if !ctx.quiet {
        println!(
            "{} contact groups and {} densities move; {} stations",
            space.groups.len(),
            space.densities.len(),
            observed.stations.len()
        );
    }
    let bar = Progress::bar(ctx, "iterations", steps);
    let done = AtomicU64::new(0);
    let t0 = Instant::now();
    let inv = invert::run(&problem, &|_, _| {
        bar.set_position(done.fetch_add(1, Ordering::Relaxed) + 1);
    })?;
    let wall = t0.elapsed().as_secs_f64();
    bar.finish(format!("{steps} iterations"));
    let spin = Progress::spinner(ctx, "writing");
    let written = invert::write_outputs(&args.out, project.name(), &problem, &inv)?;
    spin.finish("written");
    if !ctx.quiet {
        print!("{}", inv.summary(&space));
        println!(
            "{:.1} iterations per second per chain ({steps} in {wall:.1} s on {} chains)",
            args.iterations as f64 / wall,
            args.chains
        );
        for p in &written {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}
