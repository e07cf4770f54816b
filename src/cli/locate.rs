//! `terrane locate`: the formation and region at points read from a CSV.

use std::fmt::Write as _;
use std::path::PathBuf;

use rstar::primitives::GeomWithData;
use rstar::RTree;
use terrane::io::atomic::write_bytes;
use terrane::io::points::read_points;
use terrane::model_file::ModelFile;
use terrane::Model;

use super::common::{CliError, Context};
use super::progress::Progress;

/// Arguments of `terrane locate`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
The points file is a CSV with columns x,y,z (world coordinates, m) and an
optional id (also: name, point, station, sample); comma, semicolon or tab
separated. The answer is the region of the saved model (raw or smoothed)
that holds each point, found exactly by vertical ray shooting on its faces;
a point exactly on a face takes the region above it.

Output columns: id,x,y,z,formation,region,distance,site
  formation  its name; `outside` for a point outside the model box
  region     the region number (0 = exterior, e.g. air above the topography)
  distance   to the nearest site (m; nearest under the model's metric):
             large values mean little data nearby
  site       the observation that site came from (file:line)
distance and site are empty when the model file holds no sites.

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
}

/// The nearest site of each point under the model's metric (the data
/// density column of the answer): its index, or `None` without sites.
fn nearest_sites(file: &ModelFile, points: &[glam::DVec3]) -> Vec<Option<usize>> {
    use rayon::prelude::*;
    if file.sites().is_empty() {
        return vec![None; points.len()];
    }
    // In the metric's transformed space, relative to the box corner so
    // UTM coordinates keep their digits.
    let o = file.bounds().min;
    let m = file.metric();
    let key = |p: glam::DVec3| m.apply(p - o).to_array();
    let tree = RTree::bulk_load(
        file.sites()
            .iter()
            .enumerate()
            .map(|(i, s)| GeomWithData::new(key(s.position), i))
            .collect(),
    );
    points
        .par_iter()
        .map(|&p| tree.nearest_neighbor(&key(p)).map(|n| n.data))
        .collect()
}

/// Runs `terrane locate`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let spin = Progress::spinner(ctx, "loading");
    let model = Model::load(&args.model)?;
    let file = model.file();
    let pts = read_points(&args.points)?;
    spin.finish(format!(
        "model `{}`, {} points",
        file.name(),
        pts.points.len()
    ));
    let spin = Progress::spinner(ctx, "locating");
    let found = model
        .locate(&pts.points)
        .map_err(|e| CliError::user(format!("{}: {e}", args.model.display())))?;
    let near = nearest_sites(file, &pts.points);
    spin.finish(format!("{} points located", found.len()));

    let mut csv = String::from("id,x,y,z,formation,region,distance,site\n");
    let mut outside = 0usize;
    for (i, ((p, l), s)) in pts.points.iter().zip(&found).zip(&near).enumerate() {
        let id = quote(&pts.ids[i]);
        let _ = write!(csv, "{id},{},{},{},", p.x, p.y, p.z);
        match l {
            Some(l) => {
                let name = match l.formation {
                    Some(f) => file
                        .formations()
                        .get(f)
                        .map(|f| f.name.clone())
                        .unwrap_or_else(|| format!("{f:?}")),
                    None => "exterior".to_string(),
                };
                // R0 is the exterior: region numbers are the handles'.
                let region = l.region.index();
                let _ = write!(csv, "{},{region},", quote(&name));
                match s.map(|s| &file.sites()[s]) {
                    Some(s) => {
                        let _ = writeln!(
                            csv,
                            "{},{}",
                            s.position.distance(*p),
                            quote(&s.observation.to_string())
                        );
                    }
                    None => csv.push_str(",\n"),
                }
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

/// A CSV field, quoted when it holds a separator or a quote.
fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', ';']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
