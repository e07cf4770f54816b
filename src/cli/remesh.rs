//! `terrane remesh` and `terrane build --remesh`: isotropic remeshing of
//! every face of a model, topology kept (see `terrane::remesh`).

use std::fmt::Write as _;
use std::path::PathBuf;

use terrane::remesh::{RemeshBackend, RemeshConfig, RemeshReport};
use terrane::Model;

use super::common::{CliError, Context};
use super::progress::Progress;

/// The remeshing options shared by `terrane remesh` and `terrane build`.
#[derive(clap::Args, Debug, Clone)]
pub struct RemeshArgs {
    /// Rounds of split, collapse, flip and relaxation.
    #[arg(long, default_value_t = 10, value_name = "N")]
    pub rounds: usize,
    /// Largest distance of the new boundary to the input (model units;
    /// default a quarter of the edge).
    #[arg(long, value_name = "D")]
    pub tolerance: Option<f64>,
    /// Back end: `pure` (Rust) or `native` (CGAL's isotropic_remeshing
    /// inside the patches; default builds only).
    #[arg(long = "remesh-backend", default_value = "pure", value_name = "NAME")]
    pub remesh_backend: String,
}

impl RemeshArgs {
    /// The library configuration for edges of `edge`.
    pub fn config(&self, edge: f64) -> Result<RemeshConfig, CliError> {
        if !(edge.is_finite() && edge > 0.0) {
            return Err(CliError::user(format!(
                "--edge: must be a positive length, not {edge}"
            )));
        }
        let mut cfg = RemeshConfig::new(edge);
        cfg.rounds = self.rounds;
        if let Some(t) = self.tolerance {
            if !(t.is_finite() && t > 0.0) {
                return Err(CliError::user(format!(
                    "--tolerance: must be a positive length, not {t}"
                )));
            }
            cfg.tolerance = t;
        }
        cfg.backend = match self.remesh_backend.as_str() {
            "pure" => RemeshBackend::Pure,
            "native" => RemeshBackend::Native,
            other => {
                return Err(CliError::user(format!(
                    "--remesh-backend: unknown back end `{other}`; use pure or native"
                )))
            }
        };
        Ok(cfg)
    }
}

/// Arguments of `terrane remesh`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Remeshes every face of the model (contacts, faults with their dangling
parts, box faces) to about the given edge length: curves where faces meet
are resampled along themselves, corners kept, surface vertices projected
on the input. Every face stays between the same two regions. The result
is checked: its distance to the input (at most the tolerance), every site
inside its formation, no self-intersection; where a check fails edges are
made shorter there, and a remeshing that still fails is refused.

Writes into -o: model.bin (or .json like the input) and boundary.vtu.

Examples:
  terrane remesh run1-smooth/ --edge 250 -o run1-remeshed/
  terrane remesh run1/ --edge 100 --tolerance 10 -o fine/")]
pub struct Args {
    /// The model: a model directory or a model file (.json or .bin).
    pub model: PathBuf,
    /// Target edge length (model units; default 1/40 of the box diagonal).
    #[arg(long, value_name = "L")]
    pub edge: Option<f64>,
    #[command(flatten)]
    pub remesh: RemeshArgs,
    /// Output directory.
    #[arg(short, long, default_value = "remeshed")]
    pub out: PathBuf,
}

/// The default edge for a model: 1/40 of its box diagonal.
pub fn default_edge(model: &Model) -> f64 {
    let b = model.bounds();
    (b.max - b.min).length() / 40.0
}

/// Runs `terrane remesh`: a thin client of [`Model::remesh`].
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let spin = Progress::spinner(ctx, "loading");
    let model = Model::load(&args.model)?;
    spin.finish(format!("model `{}`", model.file().name()));
    let edge = args.edge.unwrap_or_else(|| default_edge(&model));
    let cfg = args.remesh.config(edge)?;
    let format = super::common::input_format(&args.model);
    let spin = Progress::spinner(ctx, &format!("remeshing to {edge:.4} edges"));
    let (out, rep) = model.remesh(&cfg)?;
    spin.finish(format!("{} triangles", rep.triangles));
    super::common::create_out_dir(&args.out)?;
    let written = [
        out.save(&args.out, format)?,
        out.write_vtu(&args.out.join("boundary.vtu"))?,
    ];
    ctx.say(report_text(&rep));
    for p in &written {
        ctx.say(format!("wrote {}", p.display()));
    }
    Ok(())
}

/// The remeshing report as printed.
pub fn report_text(r: &RemeshReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "remeshing: {} -> {} triangles ({} vertices), {} patches, {} curves, {} corners; {} splits, {} collapses, {} flips, {} moves",
        r.input_triangles,
        r.triangles,
        r.vertices,
        r.patches,
        r.curves,
        r.corners,
        r.counts.splits,
        r.counts.collapses,
        r.counts.flips,
        r.counts.moves
    );
    let _ = writeln!(
        s,
        "edges: shortest {:.4}, mean {:.4}, longest {:.4}, {:.1}% within [4/5, 4/3] of the target; {} refinement balls",
        r.edge_lengths[0],
        r.edge_lengths[1],
        r.edge_lengths[2],
        100.0 * r.in_band,
        r.refinement_balls
    );
    let change = |v: &terrane::smooth::VolumeChange| ((v.after - v.before) / v.before).abs();
    // The largest relative change is usually that of the smallest region
    // (a fragment a few edges across): say which, and its volume.
    let worst = r
        .volumes
        .iter()
        .max_by(|x, y| change(x).total_cmp(&change(y)));
    let (worst, of) = match worst {
        Some(v) => (
            change(v),
            format!(
                " ({:?}, volume {:.4e} -> {:.4e})",
                v.region, v.before, v.after
            ),
        ),
        None => (0.0, String::new()),
    };
    let _ = writeln!(
        s,
        "distance to the input {:.4} (tolerance {:.4}); sites inside: {} of {}; self-intersections: {}; largest region volume change {:.3}%{of}",
        r.hausdorff,
        r.tolerance,
        r.sites_tested - r.sites_outside,
        r.sites_tested,
        r.self_intersections,
        100.0 * worst
    );
    if !r.closed.is_empty() {
        let area: f64 = r.closed.iter().map(|c| c.input_area).sum();
        let _ = write!(
            s,
            "patches closed up as roundings of the input: {} (input area {:.4} in all)",
            r.closed.len(),
            area
        );
        // The region pairs that no longer meet across a kind of face, with
        // the input area of their closed needles.
        let mut gone: Vec<(String, f64)> = Vec::new();
        for c in r.closed.iter().filter(|c| c.last_of_key) {
            let fault = c.key.fault.map(|f| format!(" {f:?}")).unwrap_or_default();
            let (a, b) = (c.key.front.min(c.key.back), c.key.front.max(c.key.back));
            let what = format!("{:?}{fault} between {a:?} and {b:?}", c.key.kind);
            match gone.iter_mut().find(|g| g.0 == what) {
                Some(g) => g.1 += c.input_area,
                None => gone.push((what, c.input_area)),
            }
        }
        for (what, area) in gone {
            let _ = write!(s, "; no {what} left ({area:.4})");
        }
        s.push('\n');
    }
    s.trim_end().to_string()
}
