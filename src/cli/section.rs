//! `terrane section`: PNG pictures of a saved model — a vertical
//! cross-section, a horizontal slice or the geological map — coloured by
//! formation, with contacts, legend and axes.

use std::path::PathBuf;

use terrane::section::{self, SectionOptions, SectionSpec};
use terrane::Model;

use super::common::{CliError, Context};
use super::progress::Progress;

/// Arguments of `terrane section`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Planes (--plane):
  x=VALUE               vertical section at constant easting, across the box
  y=VALUE               vertical section at constant northing
  line:X1,Y1,X2,Y2      vertical section along a line in plan
  z=VALUE               horizontal slice at an elevation
  map                   the geological map: the formation at the top of the rock
Each pixel is the formation at its centre, located exactly on the saved
model's faces (raw or smoothed); the map shows the formation just below
the exact top of the rock in each pixel's column;
black lines are contacts and faults; air is pale blue. Vertical sections
are exaggerated vertically so they are at least a quarter as high as wide
(--exaggeration to choose).

Examples:
  terrane section run1/ --plane y=5410000 -o section-y.png
  terrane section run1/ --plane line:352000,5400000,388000,5424000 --exaggeration 5 -o s.png
  terrane section run1/ --plane map -o map.png")]
pub struct Args {
    /// The model: a model directory or a model file (.json or .bin).
    pub model: PathBuf,
    /// The section (see below).
    #[arg(short, long, value_name = "PLANE")]
    pub plane: String,
    /// Vertical exaggeration of vertical sections (default: automatic).
    #[arg(long, value_name = "FACTOR")]
    pub exaggeration: Option<f64>,
    /// Width of the picture's plot area, pixels.
    #[arg(long, default_value_t = 720, value_name = "PX")]
    pub width: u32,
    /// Title (default: names the plane).
    #[arg(long)]
    pub title: Option<String>,
    /// Output PNG file.
    #[arg(short, long, default_value = "section.png")]
    pub out: PathBuf,
}

/// Runs `terrane section`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let spec = if args.plane == "map" {
        None
    } else {
        Some(args.plane.parse::<SectionSpec>().map_err(CliError::user)?)
    };
    if !(16..=4000).contains(&args.width) {
        return Err(CliError::user(format!(
            "--width {}: must be between 16 and 4000 pixels",
            args.width
        )));
    }
    let spin = Progress::spinner(ctx, "loading");
    let model = Model::load(&args.model)?;
    let file = model.file();
    spin.finish(format!("model `{}`", file.name()));
    let plane = spec
        .map(|s| s.plane(&file.bounds()))
        .transpose()
        .map_err(CliError::user)?;
    let opts = SectionOptions {
        width: args.width,
        exaggeration: args.exaggeration,
        title: args.title.clone(),
    };
    let spin = Progress::spinner(ctx, "drawing");
    let img = match &plane {
        Some(p) => model.section(p, &opts),
        None => model.map(&opts),
    }
    .map_err(|e| CliError::user(format!("{}: {e}", args.model.display())))?;
    section::write_png(&args.out, &img).map_err(CliError::user)?;
    spin.finish(format!("{} × {} px", img.width, img.height));
    ctx.say(format!("wrote {}", args.out.display()));
    Ok(())
}
