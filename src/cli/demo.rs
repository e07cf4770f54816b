//! `terrane demo`: the whole pipeline on the built-in Cadomian-style data
//! set, or (`--triangulation`) the Delaunay back ends on random sites.

use std::path::PathBuf;

use terrane::data::GeoData;
use terrane::delaunay::Backend;
use terrane::demo::cadomian;
use terrane::demo::pipeline::{self, Options, PipelineError, Remeshing};
use terrane::demo::truth::{self, TruthOptions, TruthRow, TruthTable};
use terrane::discretize::Config as DiscretizeConfig;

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
  terrane demo --edge 500                        remeshed to 500 m edges (default: the resolution)
  terrane demo --no-remesh                       the smoothed triangles as they are
  terrane demo --write-project cadomian/         the demo's data as a project folder
  terrane demo --triangulation --sites 20000     compare the Delaunay back ends
  terrane demo --truth --resolution 2000         score raw and smoothed models against the exact geology")]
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
    /// Keep the smoothed (or raw) triangles: no remeshing before gravity
    /// and the exports.
    #[arg(long, conflicts_with = "edge")]
    pub no_remesh: bool,
    /// Target edge length of the remeshing, in metres (default: the
    /// resolution, at most a fortieth of the box diagonal).
    #[arg(long, value_name = "M")]
    pub edge: Option<f64>,
    /// Score the raw and the smoothed model against the demo's exact
    /// geology (whole box and leave-one-section-out) and print the table;
    /// writes no file.
    #[arg(long, conflicts_with_all = ["triangulation", "write_project", "no_smooth"])]
    pub truth: bool,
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
        Some(name) => super::common::backend(name)?,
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
    if let Some(l) = args.edge {
        if !(l.is_finite() && l > 0.0) {
            return Err(CliError::user(format!(
                "--edge {l}: must be a positive length in metres"
            )));
        }
    }
    if args.truth {
        return truth(&args, backend, ctx);
    }
    let remesh = match (args.no_remesh, args.edge) {
        (true, _) => Remeshing::Off,
        (false, Some(l)) => Remeshing::Edge(l),
        (false, None) => Remeshing::FromResolution,
    };
    // One bar per stage: a spinner for the short ones, a bar of sweeps or
    // faces for smoothing and gravity.
    let mut current: Option<(&'static str, Progress)> = None;
    let result = pipeline::run_with_progress(
        &args.out,
        &Options {
            resolution: args.resolution,
            backend,
            smooth: (!args.no_smooth).then_some(args.sweeps),
            remesh,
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

/// `--truth`: every variant built from the demo data, scored on the
/// whole box and with each section held out in turn.
fn truth(args: &Args, backend: Backend, ctx: &Context) -> Result<(), CliError> {
    let res = args.resolution;
    // The 2001 method (observed sites only) and the interpolated sites
    // between the data (the default).
    let mut sites = cadomian::config(res);
    sites.interpolation.enabled = false;
    let mut interpolated = sites.clone();
    interpolated.interpolation.enabled = true;
    let raw = Options {
        resolution: res,
        backend,
        smooth: None,
        // The truth scores the reconstruction and its smoothing.
        remesh: Remeshing::Off,
    };
    let smoothed = Options {
        smooth: Some(args.sweeps),
        ..raw
    };
    // One line per variant: its name, discretisation and pipeline options.
    let variants: Vec<(&str, DiscretizeConfig, Options)> = vec![
        ("raw Voronoi", sites.clone(), raw),
        ("raw + smoothed", sites.clone(), smoothed),
        ("interpolated", interpolated.clone(), raw),
        ("interpolated + smoothed", interpolated, smoothed),
    ];
    let clock = std::time::Instant::now();
    let data = cadomian::data(res);
    let geology = cadomian::Geology::new(res);
    let opts = TruthOptions::default();
    let mut table = TruthTable::default();
    for (name, cfg, o) in &variants {
        let build = |d: &GeoData| pipeline::build_model(d, cfg, o);
        let p = Progress::spinner(ctx, name);
        let built = pipeline::build(&data, cfg, o).map_err(CliError::internal)?;
        // The demo's policy keeps the raw model when smoothing breaks its
        // guarantees: the row says so rather than passing it off.
        let name = if o.smooth.is_some() && !built.is_smoothed() {
            format!("{name} (refused: raw kept)")
        } else {
            name.to_string()
        };
        let score = truth::score(built.topology(), &data.formations, &geology, &opts)
            .map_err(CliError::internal)?;
        let held_out =
            truth::leave_one_section_out(res, &opts, &build).map_err(CliError::internal)?;
        p.finish("done");
        table.rows.push(TruthRow {
            name,
            score,
            held_out: Some(held_out),
        });
    }
    // The table is the output: printed even with --quiet.
    println!(
        "Cadomian demo at {res} m against its exact geology (back end {}):",
        backend.name()
    );
    print!("{table}");
    println!(
        "LOSO: each of the 9 sections held out in turn, mean misclassified fraction and median contact distance in the section, worst p90; {:.1} s",
        clock.elapsed().as_secs_f64()
    );
    Ok(())
}

fn triangulation(args: &Args) -> Result<(), CliError> {
    let name = args.backend.as_deref().unwrap_or("all");
    let backends = if name == "all" {
        Backend::all()
    } else {
        vec![super::common::backend(name)?]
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
