//! `terrane section`: PNG pictures of a saved model — a vertical
//! cross-section, a horizontal slice or the geological map — coloured by
//! formation, with contacts, legend and axes.

use std::path::PathBuf;

use terrane::io::gocad::write_gocad_section;
use terrane::io::section_export::write_section_csv;
use terrane::io::vtk_xml::write_section_vtp;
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
  polyline:X1,Y1,X2,Y2,X3,Y3,...
                        vertical curtain along a path of straight panels (2.5-D)
  z=VALUE               horizontal slice at an elevation
  map                   the geological map: the formation at the top of the rock
A section is the exact cut of the saved model's faces (raw or smoothed) by
the plane: one polygon per region and panel (with holes), and the contact
segments. The picture fills those polygons and draws the contacts and
faults as black lines; air is pale blue. The map shows the formation just
below the exact top of the rock in each pixel's column. Vertical sections
are exaggerated vertically so they are at least a quarter as high as wide
(--exaggeration to choose).

Formats (--format, default from the extension of -o):
  png    the picture
  vtp    VTK PolyData: contact lines, then the polygons triangulated, in
         world coordinates (cell data region, formation, kind)
  gocad  <out>.ts: a TSurf per formation; <out>.pl: a PLine per contact
  csv    <out>.csv: polygon rings (u,v section coordinates and x,y,z);
         <out>.contacts.csv: the contact segments

Examples:
  terrane section run1/ --plane y=5410000 -o section-y.png
  terrane section run1/ --plane line:352000,5400000,388000,5424000 --exaggeration 5 -o s.png
  terrane section run1/ --plane map -o map.png
  terrane section run1/ --plane polyline:352000,5400000,370000,5412000,388000,5410000 -o curtain.vtp
  terrane section run1/ --plane x=370000 --format gocad -o section.ts")]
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
    /// Output format: png, vtp, gocad, csv (default: from -o).
    #[arg(short, long)]
    pub format: Option<String>,
    /// Output file.
    #[arg(short, long, default_value = "section.png")]
    pub out: PathBuf,
}

/// What `terrane section` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Png,
    Vtp,
    Gocad,
    Csv,
}

fn format(args: &Args) -> Result<Format, CliError> {
    let name = match &args.format {
        Some(f) => f.to_ascii_lowercase(),
        None => args
            .out
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("png")
            .to_ascii_lowercase(),
    };
    match name.as_str() {
        "png" => Ok(Format::Png),
        "vtp" => Ok(Format::Vtp),
        "gocad" | "ts" => Ok(Format::Gocad),
        "csv" => Ok(Format::Csv),
        other => Err(CliError::user(format!(
            "{}: unknown section format `{other}`; known: png, vtp, gocad, csv",
            args.out.display()
        ))),
    }
}

/// Runs `terrane section`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let format = format(&args)?;
    if format != Format::Png && args.plane == "map" {
        return Err(CliError::user(
            "--plane map is a picture only: write it as png (the map is not a plane section)",
        ));
    }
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
    if format != Format::Png {
        let plane = plane.ok_or_else(|| CliError::internal("a section without a plane"))?;
        let spin = Progress::spinner(ctx, "cutting");
        let section = model.cut(&plane)?;
        let export = section.export(model.locator()?);
        spin.finish(format!(
            "{} polygons, {} contact segments",
            section.polygons.len(),
            section.contacts.len()
        ));
        let files = match format {
            Format::Vtp => vec![write_section_vtp(&args.out, &export).map_err(CliError::user)?],
            Format::Gocad => write_gocad_section(&args.out, &export).map_err(CliError::user)?,
            _ => write_section_csv(&args.out, &export).map_err(CliError::user)?,
        };
        for f in files {
            ctx.say(format!("wrote {}", f.display()));
        }
        return Ok(());
    }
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
