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

Lattice meshes (--mesh hex:SPACING | square:SPACING, MMT's triangulation
from a lattice): the polygons' boundaries are resampled at the spacing (the
same nodes on both sides of a contact), lattice points kept at least half a
spacing from them, and a constrained Delaunay triangulation conforms to
every boundary; --smooth laplacian:N or smart:N moves the inner nodes (no
triangle turns over; smart only where the smallest angle grows). Written as
VTK PolyData with cell data region, formation and min_angle; the minimum
angle histogram is printed.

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
    /// Mesh the section's polygons from a lattice instead: `hex:SPACING`
    /// or `square:SPACING` (m); written as VTK PolyData (.vtp).
    #[arg(long, value_name = "LATTICE:SPACING")]
    pub mesh: Option<String>,
    /// Smoothing of the lattice mesh: `laplacian:SWEEPS` or `smart:SWEEPS`.
    #[arg(long, value_name = "RULE:SWEEPS", requires = "mesh")]
    pub smooth: Option<String>,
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
    if args.mesh.is_some() && format != Format::Vtp {
        return Err(CliError::user(format!(
            "{}: a lattice mesh is written as .vtp",
            args.out.display()
        )));
    }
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
    if let Some(mesh) = &args.mesh {
        let plane = plane.ok_or_else(|| CliError::internal("a section without a plane"))?;
        return lattice_mesh(&args, &model, &plane, mesh, ctx);
    }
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

/// `--mesh`: the section's polygons meshed from a lattice, smoothed if
/// asked, written as VTK PolyData.
fn lattice_mesh(
    args: &Args,
    model: &Model,
    plane: &terrane::section::SectionPlane,
    mesh: &str,
    ctx: &Context,
) -> Result<(), CliError> {
    use terrane::lattice::{smooth2d, triangulate, Lattice2};
    let bad = |what: &str, s: &str| {
        CliError::user(format!(
            "--{what} {s}: expected {}",
            if what == "mesh" {
                "hex:SPACING or square:SPACING"
            } else {
                "laplacian:SWEEPS or smart:SWEEPS"
            }
        ))
    };
    let (kind, h) = mesh.split_once(':').ok_or_else(|| bad("mesh", mesh))?;
    let lattice: Lattice2 = kind.parse().map_err(|_| bad("mesh", mesh))?;
    let h: f64 = h
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite() && *v > 0.0)
        .ok_or_else(|| bad("mesh", mesh))?;
    let smoothing = match &args.smooth {
        None => None,
        Some(s) => {
            let (rule, n) = s.split_once(':').ok_or_else(|| bad("smooth", s))?;
            let n: usize = n.parse().map_err(|_| bad("smooth", s))?;
            match rule {
                "laplacian" | "smart" => Some((rule.to_string(), n)),
                _ => return Err(bad("smooth", s)),
            }
        }
    };
    let spin = Progress::spinner(ctx, "meshing");
    let section = model.cut(plane)?;
    // Panel by panel: a curtain's panels meet at a vertical line where
    // each has its own cut points.
    let mut m = terrane::lattice::TriMesh2 {
        points: vec![],
        triangles: vec![],
        polygon: vec![],
        fixed: vec![],
        crossings: 0,
    };
    let mut world = Vec::new();
    for (k, panel) in section.panels.iter().enumerate() {
        let ids: Vec<usize> = (0..section.polygons.len())
            .filter(|&i| section.polygons[i].panel == k)
            .collect();
        let polys: Vec<_> = ids
            .iter()
            .map(|&i| section.polygons[i].rings.clone())
            .collect();
        let part = triangulate(&polys, lattice, h).map_err(CliError::user)?;
        let base = m.points.len() as u32;
        world.extend(part.points.iter().map(|&p| panel.world(p)));
        m.points.extend(part.points);
        m.fixed.extend(part.fixed);
        m.triangles
            .extend(part.triangles.iter().map(|t| t.map(|v| v + base)));
        m.polygon.extend(part.polygon.iter().map(|&q| ids[q]));
        m.crossings += part.crossings;
    }
    let before = smooth2d::min_angles(&m);
    if let Some((rule, n)) = &smoothing {
        let st = if rule == "smart" {
            smooth2d::smart(&mut m, *n)
        } else {
            smooth2d::laplacian(&mut m, *n)
        };
        ctx.say(format!(
            "{rule} smoothing, {n} sweeps: {} moves ({} refused); smallest angle {:.1}° → {:.1}°, mean smallest angle {:.1}° → {:.1}°",
            st.moved, st.refused, st.min_angle[0], st.min_angle[1], st.mean_min_angle[0], st.mean_min_angle[1]
        ));
        // Smoothing moved inner nodes in section coordinates.
        let mut panel_of = vec![0usize; m.points.len()];
        for (t, &q) in m.triangles.iter().zip(&m.polygon) {
            for &v in t {
                panel_of[v as usize] = section.polygons[q].panel;
            }
        }
        for (v, w) in world.iter_mut().enumerate() {
            *w = section.panels[panel_of[v]].world(m.points[v]);
        }
    }
    let after = smooth2d::min_angles(&m);
    spin.finish(format!(
        "{} triangles, {} nodes",
        m.triangles.len(),
        m.points.len()
    ));
    if m.crossings > 0 {
        ctx.say(format!(
            "{} boundary edges crossed another by rounding (faces that nearly touch) and were split there",
            m.crossings
        ));
    }
    let fmt = |h: Vec<usize>| {
        h.iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    ctx.say(format!(
        "min-angle histogram, 5° bins 0–60°: {}",
        fmt(smooth2d::histogram(&before, 5.0))
    ));
    if smoothing.is_some() {
        ctx.say(format!(
            "after smoothing:                     {}",
            fmt(smooth2d::histogram(&after, 5.0))
        ));
    }
    let loc = model.locator()?;
    let region = m
        .polygon
        .iter()
        .map(|&k| section.polygons[k].region.index() as i32)
        .collect();
    let formation = m
        .polygon
        .iter()
        .map(|&k| section.polygons[k].formation.map_or(-1, |f| f.0 as i32))
        .collect();
    let path = terrane::io::vtk_xml::write_triangles_vtp(
        &args.out,
        &world,
        &m.triangles,
        region,
        formation,
        after,
        &terrane::io::export::Legend::from_table(loc.formations()),
    )
    .map_err(CliError::user)?;
    ctx.say(format!("wrote {}", path.display()));
    Ok(())
}
