//! `terrane demo`: the whole pipeline on the built-in Cadomian-style data
//! set, or (`--triangulation`) the Delaunay back ends on random sites.

use std::path::PathBuf;

use terrane::delaunay::Backend;
use terrane::demo::cadomian;
use terrane::demo::pipeline::{self, Options, PipelineError};

use super::common::{CliError, Context};
use super::progress::Progress;

/// Arguments of `terrane demo`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Examples:
  terrane demo                                   the pipeline, outputs in demo-out/
  terrane demo -o run1/ --resolution 2000 --backend cgal
  terrane demo --no-smooth                       raw Voronoi boundaries (faster)
  terrane demo --sweeps 200                      smoother boundaries (slower)
  terrane demo --write-project cadomian/         the demo's data as a project folder
  terrane demo --triangulation --sites 20000     compare the Delaunay back ends")]
pub struct Args {
    /// Output directory of the pipeline.
    #[arg(short, long, default_value = "demo-out")]
    pub out: PathBuf,
    /// Sampling step of the synthetic observations, in metres (100 to
    /// 20 000; smaller is finer and slower).
    #[arg(long, default_value_t = cadomian::DEFAULT_RESOLUTION)]
    pub resolution: f64,
    /// Back end: `pure`, `pure-par` or `cgal` (native builds); with
    /// `--triangulation` also `all`.
    #[arg(long)]
    pub backend: Option<String>,
    /// Write the demo's data as a project folder (project.toml and data
    /// files) instead of running the pipeline.
    #[arg(long, value_name = "DIR")]
    pub write_project: Option<PathBuf>,
    /// Triangulate random sites with every back end, check the results
    /// exactly and print their statistics.
    #[arg(long)]
    pub triangulation: bool,
    /// Keep the raw Voronoi boundaries: no smoothing.
    #[arg(long)]
    pub no_smooth: bool,
    /// Sweep limit of the smoothing (200 takes a minute or more at the
    /// default resolution).
    #[arg(long, value_name = "N", default_value_t = pipeline::DEMO_SWEEPS)]
    pub sweeps: usize,
    /// Number of random sites for `--triangulation`.
    #[arg(long, default_value_t = 200_000)]
    pub sites: usize,
}

/// Runs `terrane demo`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    if args.triangulation {
        return triangulation(&args);
    }
    if let Some(dir) = &args.write_project {
        let path = cadomian::write_project(dir, args.resolution).map_err(CliError::user)?;
        ctx.say(format!("wrote the demo project {}", path.display()));
        return Ok(());
    }
    let backend = match &args.backend {
        None => Backend::Pure,
        Some(name) => super::build::backend(name)?,
    };
    if !(100.0..=20_000.0).contains(&args.resolution) {
        return Err(CliError::user(format!(
            "--resolution {} is outside 100 to 20000 m",
            args.resolution
        )));
    }
    if args.sweeps == 0 {
        return Err(CliError::user(
            "--sweeps: must be at least 1 (use --no-smooth for the raw boundaries)",
        ));
    }
    // One bar per stage: a spinner for the short ones, a bar of sweeps or
    // faces for smoothing and gravity.
    let mut current: Option<(&'static str, Progress)> = None;
    let result = pipeline::run_with_progress(
        &args.out,
        &Options {
            resolution: args.resolution,
            backend,
            smooth: (!args.no_smooth).then_some(args.sweeps),
        },
        &mut |step| {
            if current.as_ref().map(|c| c.0) != Some(step.stage) {
                if let Some((_, p)) = current.take() {
                    p.finish("done");
                }
                let p = if step.total > 0 {
                    Progress::bar(ctx, step.stage, step.total)
                } else {
                    Progress::spinner(ctx, step.stage)
                };
                current = Some((step.stage, p));
            }
            if let Some((_, p)) = &current {
                p.set_position(step.done);
            }
        },
    );
    if let Some((_, p)) = current.take() {
        p.finish("done");
    }
    let report = result.map_err(|e| match e {
        PipelineError::Dir { .. } | PipelineError::Save(_) | PipelineError::Export(_) => {
            CliError::user(e)
        }
        other => CliError::internal(other),
    })?;
    if !ctx.quiet {
        print!("{report}");
    }
    if report.sites_honoured < 1.0 {
        return Err(CliError::internal(
            "some demo sites are not located in their own formation",
        ));
    }
    Ok(())
}

fn triangulation(args: &Args) -> Result<(), CliError> {
    let name = args.backend.as_deref().unwrap_or("all");
    let backends = if name == "all" {
        Backend::all()
    } else {
        vec![super::build::backend(name)?]
    };
    let report = terrane::demo::run(&terrane::demo::demo_sites(args.sites), &backends)
        .map_err(CliError::user)?;
    // The report is the demo's output: printed even with --quiet, which
    // only hides progress.
    print!("{report}");
    if report.agree {
        Ok(())
    } else {
        Err(CliError::internal("the back ends disagree"))
    }
}
