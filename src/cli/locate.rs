//! `terrane locate`: the formation and region at points read from a CSV.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use terrane::delaunay::Backend;
use terrane::io::atomic::write_bytes;
use terrane::io::native::{self, ModelFile};
use terrane::io::points::read_points;
use terrane::reconstruct::{reconstruct, Config, Reconstruction};

use super::build::backend;
use super::common::{CliError, Context};
use super::progress::Progress;

/// Arguments of `terrane locate`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
The points file is a CSV with columns x,y,z (world coordinates, m) and an
optional id (also: name, point, station, sample); comma, semicolon or tab
separated. The answer is the formation of the Voronoi cell containing each
point, i.e. of the nearest site: the raw reconstruction saved in the model,
found by a walk on its Delaunay triangulation (rebuilt from the model's sites).

Output columns: id,x,y,z,formation,region,distance,site
  formation  its name; `outside` for a point outside the model box
  region     the region number (0 = exterior, e.g. air above the topography)
  distance   to the nearest site (m): large values mean little data nearby
  site       the observation that site came from (file:line)

Examples:
  terrane locate run1/ wells.csv                 table on stdout
  terrane locate run1/ wells.csv -o wells-formation.csv")]
pub struct Args {
    /// The model: a model directory or a model file (.json or .bin).
    pub model: PathBuf,
    /// The points (CSV with x,y,z and an optional id).
    pub points: PathBuf,
    /// Output CSV; default: stdout.
    #[arg(short, long, value_name = "CSV")]
    pub out: Option<PathBuf>,
    /// Delaunay back end for the rebuilt triangulation.
    #[arg(long, default_value = "pure")]
    pub backend: String,
}

/// Runs `terrane locate`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let backend = backend(&args.backend)?;
    let spin = Progress::spinner(ctx, "loading");
    let file = native::load_model_dir(&args.model)?;
    let pts = read_points(&args.points)?;
    spin.finish(format!(
        "model `{}`, {} points",
        file.name,
        pts.points.len()
    ));
    let r = rebuild(&file, &args.model, backend, ctx)?;
    let spin = Progress::spinner(ctx, "locating");
    let found = r.locate_many(&pts.points);
    spin.finish(format!("{} points located", found.len()));

    let mut csv = String::from("id,x,y,z,formation,region,distance,site\n");
    let mut outside = 0usize;
    for (i, (p, l)) in pts.points.iter().zip(&found).enumerate() {
        let id = quote(&pts.ids[i]);
        let _ = write!(csv, "{id},{},{},{},", p.x, p.y, p.z);
        match l {
            Some(l) => {
                let name = file
                    .formations
                    .get(l.formation)
                    .map(|f| f.name.clone())
                    .unwrap_or_else(|| format!("{:?}", l.formation));
                // R0 is the exterior: region numbers are the handles'.
                let region = l.region.index();
                let s = &r.sites[l.site];
                let _ = writeln!(
                    csv,
                    "{},{region},{},{}",
                    quote(&name),
                    s.position.distance(*p),
                    quote(&s.observation.to_string())
                );
            }
            None => {
                outside += 1;
                let _ = writeln!(csv, "outside,,,");
            }
        }
    }
    match &args.out {
        Some(path) => {
            write_bytes(path, csv.as_bytes())
                .map_err(|e| CliError::user(format!("{}: {e}", path.display())))?;
            ctx.say(format!("wrote {}", path.display()));
        }
        None => print!("{csv}"),
    }
    if outside > 0 && !ctx.quiet {
        eprintln!(
            "note: {outside} point(s) of {} lie outside the model box",
            pts.file
        );
    }
    Ok(())
}

/// The reconstruction of a saved model, rebuilt from its sites (for
/// point location); fails when the model holds no sites or when the
/// rebuilt regions are not the saved ones.
pub fn rebuild(
    file: &ModelFile,
    path: &Path,
    backend: Backend,
    ctx: &Context,
) -> Result<Reconstruction, CliError> {
    if file.sites.is_empty() {
        return Err(CliError::user(format!(
            "{}: the model file holds no sites, so points cannot be located; rebuild it with `terrane build`",
            path.display()
        )));
    }
    let spin = Progress::spinner(ctx, &format!("triangulating {} sites", file.sites.len()));
    let r = reconstruct(
        &file.sites,
        &file.formations,
        &file.bounds,
        &Config {
            backend,
            metric: file.metric,
        },
    )
    .map_err(|e| CliError::user(format!("{}: {e}", path.display())))?;
    // The rebuilt partition must be the saved one for its region numbers
    // to mean anything (a hand-edited or smoothed model would differ).
    let same = r.model.topology.num_regions() == file.model.topology.num_regions()
        && r.model
            .topology
            .regions()
            .all(|g| r.model.formation(g) == file.model.formation(g));
    if !same {
        return Err(CliError::user(format!(
            "{}: the model's regions are not those of its sites' Voronoi reconstruction (edited model?); rebuild it with `terrane build`",
            path.display()
        )));
    }
    spin.finish("triangulated");
    Ok(r)
}

/// A CSV field, quoted when it holds a separator or a quote.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', ';']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
