//! `terrane smooth` and `terrane build --smooth`: topology-preserving
//! smoothing of the formation boundaries inside the Delaunay balls
//! (Courrioux et al. 2001, §3.3), with its report.

use std::fmt::Write as _;
use std::path::PathBuf;

use terrane::smooth::{Method, SmoothConfig, SmoothReport, SmoothStep};
use terrane::{Model, SmoothingPolicy};

use super::common::{backend, CliError, Context};
use super::progress::Progress;

/// The smoothing options shared by `terrane smooth` and `terrane build`.
#[derive(clap::Args, Debug, Clone)]
pub struct SmoothArgs {
    /// Move rule: `curvature` (the paper's §3.3.1), `taubin` or
    /// `laplacian` (for comparison; all within the same ball constraint).
    #[arg(long, default_value = "curvature", value_name = "METHOD")]
    pub method: String,
    /// Largest number of sweeps.
    #[arg(long, default_value_t = 200, value_name = "N")]
    pub sweeps: usize,
    /// Seed of the random visiting order.
    #[arg(long, default_value_t = 0x5EED)]
    pub seed: u64,
    /// Start and end with no triangle turned over and make no fold: place
    /// the halves of each saddle split so every triangle around them is
    /// positive, and guard the final untangling like the sweeps. For
    /// models that go on to `terrane remesh` and `terrane mesh` (the demo
    /// does this); it smooths less where saddles are dense.
    #[arg(long)]
    pub keep_positive: bool,
}

impl SmoothArgs {
    /// The library configuration.
    pub fn config(&self) -> Result<SmoothConfig, CliError> {
        let method = match self.method.as_str() {
            "curvature" => Method::Curvature,
            "laplacian" => Method::Laplacian,
            "taubin" => Method::Taubin { mu: -0.53 },
            other => {
                return Err(CliError::user(format!(
                    "--method: unknown smoothing `{other}`; use curvature, taubin or laplacian"
                )))
            }
        };
        if self.sweeps == 0 {
            return Err(CliError::user("--sweeps: must be at least 1"));
        }
        Ok(SmoothConfig {
            method,
            max_sweeps: self.sweeps,
            seed: self.seed,
            keep_positive: self.keep_positive,
            ..SmoothConfig::default()
        })
    }
}

/// Arguments of `terrane smooth`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Moves the vertices of every contact and fault face, each within a shrunk
copy of its own empty Delaunay ball, so that every site stays strictly on its
own formation's side and the topology does not change; the faces become
triangles. Prints roughness before and after, the sites honoured (exact
point-in-polyhedron), self-intersections and volume changes.

Writes into -o: model.bin (or .json like the input; the smoothed model) and
boundary.vtu.

Examples:
  terrane smooth run1/ -o run1-smooth/
  terrane smooth run1/ --method taubin --sweeps 50 -o taubin/")]
pub struct Args {
    /// The model: a model directory or a model file (.json or .bin), as
    /// written by `terrane build` (raw, with its sites).
    pub model: PathBuf,
    #[command(flatten)]
    pub smooth: SmoothArgs,
    /// Output directory.
    #[arg(short, long, default_value = "smoothed")]
    pub out: PathBuf,
    /// Delaunay back end for the rebuilt triangulation.
    #[arg(long, default_value = "pure")]
    pub backend: String,
}

/// Runs `terrane smooth`: a thin client of [`Model::smooth`] (a smoothing
/// that breaks the ball rule's guarantees is refused, exit 2).
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let backend = backend(&args.backend)?;
    let cfg = args.smooth.config()?;
    let spin = Progress::spinner(ctx, "loading");
    let model = Model::load(&args.model)?;
    spin.finish(format!("model `{}`", model.file().name()));
    let format = super::common::input_format(&args.model);
    let spin = Progress::spinner(
        ctx,
        &format!("triangulating {} sites", model.file().sites().len()),
    );
    let model = model.rebuilt(backend)?;
    spin.finish("triangulated");
    let bar = Progress::bar(ctx, "smoothing", cfg.max_sweeps as u64);
    let smoothed =
        model.smooth_with_progress(&cfg, SmoothingPolicy::Refuse, &mut |s| show(&bar, s));
    let sweeps = smoothed
        .as_ref()
        .ok()
        .and_then(Model::smoothing)
        .map_or(0, |r| r.sweeps);
    bar.finish(format!("{sweeps} sweeps"));
    let smoothed = smoothed?;
    super::common::create_out_dir(&args.out)?;
    let written = [
        smoothed.save(&args.out, format)?,
        smoothed.write_vtu(&args.out.join("boundary.vtu"))?,
    ];
    if let Some(rep) = smoothed.smoothing() {
        ctx.say(report_text(rep));
    }
    for p in &written {
        ctx.say(format!("wrote {}", p.display()));
    }
    Ok(())
}

/// Shows a smoothing step on `bar`.
pub fn show(bar: &Progress, step: SmoothStep) {
    match step {
        SmoothStep::Sweep { done, moved, .. } => {
            bar.set_position(done as u64);
            bar.set_message(format!("sweep moved {moved:.3e}"));
        }
        SmoothStep::Untangling => bar.set_message("untangling"),
        SmoothStep::Measuring => bar.set_message("checking sites and self-intersections"),
    }
}

/// The smoothing report as printed.
pub fn report_text(r: &SmoothReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "smoothing: {} sweeps ({}), {} vertices split, {} surface / {} line / {} fixed vertices, {} moves clamped to their ball",
        r.sweeps,
        if r.converged { "converged" } else { "sweep limit" },
        r.split_vertices,
        r.surface_vertices,
        r.line_vertices,
        r.fixed_vertices,
        r.clamped
    );
    if r.replaced {
        let _ = writeln!(
            s,
            "smoothing: made again from split halves placed positive (the simple placement left contacts the untangling could not clear)"
        );
    }
    let deg = |x: f64| x.to_degrees();
    let _ = writeln!(
        s,
        "roughness: mean dihedral {:.2}° -> {:.2}°, max {:.2}° -> {:.2}°, curvature deviation {:.3e} -> {:.3e}",
        deg(r.before.mean_dihedral),
        deg(r.after.mean_dihedral),
        deg(r.before.max_dihedral),
        deg(r.after.max_dihedral),
        r.before.curvature_deviation,
        r.after.curvature_deviation
    );
    let _ = writeln!(
        s,
        "sites honoured: {} of {} ({:.2}%), self-intersections: {}, folds under {:.0}°: {}, {} triangles, largest region volume change {:.3}%",
        r.sites_honoured,
        r.sites_tested,
        100.0 * r.honoured_fraction(),
        r.self_intersections,
        terrane::smooth::hinge::FOLD_ANGLE.to_degrees(),
        r.folds,
        r.triangles,
        100.0 * r.max_volume_change()
    );
    s.trim_end().to_string()
}
