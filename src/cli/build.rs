//! `terrane build`: project → sites → Voronoi reconstruction → model
//! directory (native model file + boundary faces as VTU).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use terrane::model_file::NativeFormat;
use terrane::reconstruct::Reconstruction;
use terrane::workflow::Stage;
use terrane::{BuildOptions, Model, Project, SmoothingPolicy};

use super::common::{backend, CliError, Context};
use super::progress::Progress;

/// Arguments of `terrane build`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Writes <out>/model.bin (or model.json with --format json: the whole model,
loadable by `terrane validate`, `terrane export`, ...), <out>/boundary.vtu (every face
with cell data region, formation and kind; open it in ParaView) and
<out>/overview.png (the geological map above a section through the box).

Examples:
  terrane build project.toml -o model/
  terrane build project.toml -o model/ --smooth
  terrane build project.toml -o model/ --backend cgal --format json")]
pub struct Args {
    /// The project file (TOML; see docs/project-file.md).
    pub project: PathBuf,
    /// The model directory to write.
    #[arg(short, long, default_value = "model")]
    pub out: PathBuf,
    /// Delaunay back end: `pure`, `pure-par` or `cgal` (native builds).
    #[arg(long, default_value = "pure")]
    pub backend: String,
    /// Encoding of the model file: `bin` (compact, the default) or
    /// `json` (readable, about three times larger).
    #[arg(long, default_value = "bin", value_parser = ["bin", "json"])]
    pub format: String,
    /// The binary model file (the default; kept for older scripts).
    #[arg(long, hide = true)]
    pub binary: bool,
    /// Do not draw overview.png (the geological map above a section).
    #[arg(long)]
    pub no_overview: bool,
    /// Smooth the formation boundaries (Courrioux et al. 2001, §3.3;
    /// see `terrane smooth --help`): the model file holds the smoothed model.
    #[arg(long)]
    pub smooth: bool,
    #[command(flatten)]
    pub smoothing: super::smooth::SmoothArgs,
    /// Remesh every face to edges of about L after building (and
    /// smoothing): see `terrane remesh --help`.
    #[arg(long, value_name = "L")]
    pub remesh: Option<f64>,
    #[command(flatten)]
    pub remeshing: super::remesh::RemeshArgs,
}

/// Runs `terrane build`: a thin client of [`Project::build`] (a smoothing
/// that breaks the ball rule's guarantees is refused, exit 2).
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let backend = backend(&args.backend)?;
    let t0 = Instant::now();
    let spin = Progress::spinner(ctx, "reading the project");
    let project = Project::open(&args.project)?;
    spin.finish("project read");
    let opts = BuildOptions {
        backend,
        smoothing: args.smooth.then(|| args.smoothing.config()).transpose()?,
        policy: SmoothingPolicy::Refuse,
    };
    let mut stages = Stages::new(ctx, opts.smoothing.as_ref().map_or(0, |c| c.max_sweeps));
    let built = project.build_with_progress(&opts, &mut |s| stages.at(s));
    let (t_sites, t_model) = stages.finish(built.as_ref().ok());
    let model = built?;
    let r = model
        .reconstruction()
        .ok_or_else(|| CliError::internal("a built model keeps its reconstruction"))?;
    let head = summary(r, "valid");
    let smoothing = model.smoothing().cloned();
    let (model, remeshing) = match args.remesh {
        Some(edge) => {
            let cfg = args.remeshing.config(edge)?;
            let spin = Progress::spinner(ctx, &format!("remeshing to {edge} edges"));
            let (m, rep) = model.remesh(&cfg)?;
            spin.finish(format!("remeshed: {} triangles", rep.triangles));
            (m, Some(rep))
        }
        None => (model, None),
    };
    let spin = Progress::spinner(ctx, "writing the model");
    let format = if args.format == "json" && !args.binary {
        NativeFormat::Json
    } else {
        NativeFormat::Binary
    };
    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::user(format!(
            "{}: cannot create the directory: {e}",
            args.out.display()
        ))
    })?;
    let written = model.save(&args.out, format)?;
    let vtu = model.write_vtu(&args.out.join("boundary.vtu"))?;
    let t_write = spin.finish("written");
    let overview = if args.no_overview {
        None
    } else {
        let spin = Progress::spinner(ctx, "drawing the overview (map and section)");
        // The saved model's picture: smoothed when it was smoothed.
        let img = model.overview(640)?;
        let p = args.out.join("overview.png");
        terrane::section::write_png(&p, &img).map_err(CliError::user)?;
        spin.finish("overview drawn");
        Some(p)
    };
    if !ctx.quiet {
        print!("{head}");
        if let Some(rep) = &smoothing {
            println!("{}", super::smooth::report_text(rep));
        }
        if let Some(rep) = &remeshing {
            println!("{}", super::remesh::report_text(rep));
        }
        println!(
            "timings: sites {:.2} s, model {:.2} s, write {:.2} s, total {:.2} s",
            t_sites.as_secs_f64(),
            t_model.as_secs_f64(),
            t_write.as_secs_f64(),
            t0.elapsed().as_secs_f64()
        );
        println!("wrote {} and {}", written.display(), vtu.display());
        if let Some(p) = &overview {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// The progress display of a build: a spinner per stage, a bar of sweeps
/// while smoothing; the times of the sites and model stages.
struct Stages<'a> {
    ctx: &'a Context,
    sweeps: usize,
    now: Option<Progress>,
    bar: Option<Progress>,
    t_sites: Duration,
    t_model: Duration,
}

impl<'a> Stages<'a> {
    fn new(ctx: &'a Context, sweeps: usize) -> Stages<'a> {
        Stages {
            ctx,
            sweeps,
            now: None,
            bar: None,
            t_sites: Duration::ZERO,
            t_model: Duration::ZERO,
        }
    }

    fn at(&mut self, stage: Stage) {
        match stage {
            Stage::Sites => {
                self.now = Some(Progress::spinner(
                    self.ctx,
                    "discretising observations into sites",
                ))
            }
            Stage::Reconstruct { sites } => {
                if let Some(p) = self.now.take() {
                    self.t_sites = p.finish(format!("{sites} sites"));
                }
                self.now = Some(Progress::spinner(self.ctx, "reconstructing formations"));
            }
            Stage::Smooth(step) => {
                if let Some(p) = self.now.take() {
                    self.t_model = p.finish("reconstructed");
                }
                let (ctx, sweeps) = (self.ctx, self.sweeps as u64);
                let bar = self
                    .bar
                    .get_or_insert_with(|| Progress::bar(ctx, "smoothing", sweeps));
                super::smooth::show(bar, step);
            }
        }
    }

    /// Ends the displays; returns the sites and model times.
    fn finish(mut self, model: Option<&Model>) -> (Duration, Duration) {
        if let Some(p) = self.now.take() {
            let msg = match model.and_then(Model::reconstruction) {
                Some(r) => format!("{} regions", r.report().regions.len()),
                None => "failed".into(),
            };
            self.t_model = p.finish(msg);
        }
        if let Some(bar) = self.bar.take() {
            let n = model.and_then(Model::smoothing).map_or(0, |r| r.sweeps);
            bar.finish(format!("{n} sweeps"));
        }
        (self.t_sites, self.t_model)
    }
}

/// The table printed after a build: sites, regions with volumes, faces,
/// Euler–Poincaré, validation status.
pub fn summary(r: &Reconstruction, status: &str) -> String {
    let rep = &r.report();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "sites: {} used ({} on the box moved inside), {} outside the box, {} duplicates ({} with another formation), {} mirrors, {} fault sites recoloured in {} waves",
        rep.sites_used,
        rep.sites_on_box,
        rep.sites_outside,
        rep.duplicates,
        rep.duplicate_conflicts,
        rep.mirrors,
        rep.recoloured,
        rep.recolour_waves
    );
    let m = r.frame().metric;
    if !m.is_isotropic() {
        let _ = writeln!(
            s,
            "metric: anisotropic, distances along x, y, z weighted {}, {}, {}",
            m.scale.x, m.scale.y, m.scale.z
        );
    }
    let _ = writeln!(
        s,
        "{:>8}  {:<24} {:>8} {:>16} {:>7}",
        "region", "formation", "sites", "volume", "%"
    );
    for x in &rep.regions {
        let name = r
            .formations()
            .get(x.formation)
            .map(|f| f.name.as_str())
            .unwrap_or("?");
        let _ = writeln!(
            s,
            "{:>8}  {:<24} {:>8} {:>16.6e} {:>6.2}%",
            x.region.index(),
            name,
            x.sites,
            x.volume,
            100.0 * x.volume / rep.box_volume
        );
    }
    let e = &rep.euler;
    let _ = writeln!(
        s,
        "faces: {} contacts, {} fault ({} dangling), {} box; V − E + F − C = {} − {} + {} − {} = {}",
        rep.contact_faces,
        rep.fault_faces,
        rep.dangling_faces,
        rep.box_faces,
        e.vertices,
        e.edges,
        e.faces,
        e.regions,
        e.box_characteristic()
    );
    let _ = writeln!(s, "topology: {status}");
    s
}
