//! `terrane build`: project → sites → Voronoi reconstruction → model
//! directory (native model file + boundary faces as VTU).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use terrane::discretize::{discretize, model_box, Config as SitesConfig};
use terrane::io::export::SurfaceExport;
use terrane::io::native::{save_model_dir, ModelFile, NativeFormat};
use terrane::query::ModelLocator;
use terrane::reconstruct::{reconstruct, Config, ReconstructError, Reconstruction};

use super::common::{backend, CliError, Context};
use super::progress::Progress;

/// Arguments of `terrane build`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Writes <out>/model.json (or model.bin with --binary: the whole model, loadable
by `terrane validate`, `terrane export`, ...), <out>/boundary.vtu (every face
with cell data region, formation and kind; open it in ParaView) and
<out>/overview.png (the geological map above a section through the box).

Examples:
  terrane build project.toml -o model/
  terrane build project.toml -o model/ --smooth
  terrane build project.toml -o model/ --backend cgal --binary")]
pub struct Args {
    /// The project file (TOML; see docs/project-file.md).
    pub project: PathBuf,
    /// The model directory to write.
    #[arg(short, long, default_value = "model")]
    pub out: PathBuf,
    /// Delaunay back end: `pure`, `pure-par` or `cgal` (native builds).
    #[arg(long, default_value = "pure")]
    pub backend: String,
    /// Write the compact binary model file instead of JSON.
    #[arg(long)]
    pub binary: bool,
    /// Do not draw overview.png (the geological map above a section).
    #[arg(long)]
    pub no_overview: bool,
    /// Smooth the formation boundaries (Courrioux et al. 2001, §3.3;
    /// see `terrane smooth --help`): model.json holds the smoothed model.
    #[arg(long)]
    pub smooth: bool,
    #[command(flatten)]
    pub smoothing: super::smooth::SmoothArgs,
}

/// Runs `terrane build`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let backend = backend(&args.backend)?;
    let t0 = Instant::now();
    let spin = Progress::spinner(ctx, "reading the project");
    let project = terrane::io::read_project(&args.project)?;
    spin.finish("project read");
    let spin = Progress::spinner(ctx, "discretising observations into sites");
    let cfg = SitesConfig::from_options(&project.discretize);
    let d = discretize(&project.data, &cfg).map_err(CliError::user)?;
    let t_sites = spin.finish(format!("{} sites", d.sites.len()));
    let bounds = model_box(&project.data)
        .ok_or_else(|| {
            CliError::user(format!(
                "{}: no [extent] and no data to derive the model box from",
                args.project.display()
            ))
        })?
        .bounds;
    let spin = Progress::spinner(ctx, "reconstructing formations");
    let metric = cfg.metric().map_err(CliError::user)?;
    let r = reconstruct(
        &d.sites,
        &d.formations,
        &bounds,
        &Config { backend, metric },
    )
    .map_err(reconstruct_error)?;
    let t_model = spin.finish(format!("{} regions", r.report.regions.len()));
    let status = match r.model.validate() {
        Ok(()) => "valid".to_string(),
        Err(e) => return Err(CliError::internal(format!("the model is invalid: {e}"))),
    };
    let smoothed = if args.smooth {
        let cfg = args.smoothing.config()?;
        Some(super::smooth::apply(&r, &cfg, ctx)?)
    } else {
        None
    };
    let spin = Progress::spinner(ctx, "writing the model");
    let model = match &smoothed {
        Some((m, _)) => m.clone(),
        None => r.model.clone(),
    };
    let mut file = ModelFile::new(project.name.clone(), bounds, r.formations.clone(), model);
    file.crs = project.crs.clone();
    file.units = project.units;
    file.sites = r.sites.clone();
    file.metric = metric;
    let format = if args.binary {
        NativeFormat::Binary
    } else {
        NativeFormat::Json
    };
    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::user(format!(
            "{}: cannot create the directory: {e}",
            args.out.display()
        ))
    })?;
    let written = save_model_dir(&args.out, &file, format)?;
    let surfaces = SurfaceExport::from_model(&file.model, &r.formations)?;
    let vtu = terrane::io::vtk_xml::write_vtu_surfaces(&args.out.join("boundary.vtu"), &surfaces)?;
    let t_write = spin.finish("written");
    let overview = if args.no_overview {
        None
    } else {
        let spin = Progress::spinner(ctx, "drawing the overview (map and section)");
        // The saved model's picture: smoothed when it was smoothed.
        let loc = ModelLocator::new(&file.model, &file.formations, &file.bounds)
            .map_err(|e| CliError::internal(format!("the model cannot be located in: {e}")))?;
        let img = terrane::section::overview(&loc, 640).map_err(CliError::user)?;
        let p = args.out.join("overview.png");
        terrane::section::write_png(&p, &img).map_err(CliError::user)?;
        spin.finish("overview drawn");
        Some(p)
    };
    if !ctx.quiet {
        print!("{}", summary(&r, status.as_str()));
        if let Some((_, rep)) = &smoothed {
            println!("{}", super::smooth::report_text(rep));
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

/// Errors of the reconstruction: the user's data unless it is a broken
/// invariant.
pub fn reconstruct_error(e: ReconstructError) -> CliError {
    match e {
        ReconstructError::Edit(_)
        | ReconstructError::Invalid(_)
        | ReconstructError::Internal(_) => CliError::internal(e),
        other => CliError::user(other),
    }
}

/// The table printed after a build: sites, regions with volumes, faces,
/// Euler–Poincaré, validation status.
pub fn summary(r: &Reconstruction, status: &str) -> String {
    let rep = &r.report;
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
    let m = r.frame.metric;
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
            .formations
            .get(x.formation)
            .map(|f| f.name.as_str())
            .unwrap_or("?");
        let _ = writeln!(
            s,
            "{:>8}  {:<24} {:>8} {:>16.6e} {:>6.2}%",
            x.region.0,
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
