//! `terrane export`: write a saved model in the formats geoscientists open.

use std::path::{Path, PathBuf};

use terrane::io::export::{ExportFormat, SurfaceExport};
use terrane::io::{gocad, obj, plg, stl, vrml, vtk_legacy, vtk_xml};
use terrane::model_file::{self, NativeFormat};

use super::common::{CliError, Context};
use super::progress::Progress;

/// Arguments of `terrane export`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Formats:
  vtu     VTK XML unstructured grid (ParaView, PyVista): polygons with cell data
          face, region_front/back, formation_front/back, formation, kind
  vtp     VTK XML poly data, same cell data
  vtm     one .vtp per kind (interfaces, faults, dangling, box) + a .vtm multiblock
  pvd     the same .vtp files + a .pvd collection
  vtk     legacy VTK ASCII
  gocad   GOCAD TSurf per interface (formationA__formationB), GEOLOGICAL_TYPE
          boundary|fault, and PLines of their traces on the box (<stem>_traces.pl);
          --per-object: one .ts / .pl per interface in the directory -o
  obj     Wavefront OBJ, a group per interface, + .mtl with formation colours
  vrml    VRML 2.0 .wrl coloured by formation
  plg     REND386 / MMT polygon file
  stl     ASCII STL, a closed solid per region (outward normals); one file with
          every solid, or with --per-object (or -o without .stl) one file per region
  native  the model file itself (.json or .bin, from the -o extension)

Examples:
  terrane export run1/ --format vtu -o run1.vtu
  terrane export run1/model.bin --format vtm -o view/model.vtm
  terrane export run1/ --format gocad --per-object -o gocad/
  terrane export run1/ --format stl -o solids/")]
pub struct Args {
    /// The model: a model directory (holding model.json or model.bin) or
    /// a model file.
    pub model: PathBuf,
    /// Output format (see below).
    #[arg(short, long, value_name = "FORMAT")]
    pub format: String,
    /// Output file (or directory for per-object outputs). Default: the
    /// model's name with the format's extension, in the current directory.
    #[arg(short, long, value_name = "PATH")]
    pub out: Option<PathBuf>,
    /// One file per object (GOCAD: per interface; STL: per region) in the
    /// directory given by -o.
    #[arg(long)]
    pub per_object: bool,
}

/// Runs `terrane export`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let format = ExportFormat::from_name(&args.format)?;
    let spin = Progress::spinner(ctx, "loading");
    let file = model_file::load_model_dir(&args.model)?;
    spin.finish(format!("model `{}`", file.name()));
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.model, format));
    let spin = Progress::spinner(ctx, "exporting");
    let written = if format == ExportFormat::Native {
        let nf = NativeFormat::from_path(&out).unwrap_or(NativeFormat::Json);
        vec![model_file::save_model_dir(&out, &file, nf)?]
    } else {
        let s = SurfaceExport::from_model(file.model(), file.formations())?;
        if ctx.verbose > 0 && !ctx.quiet {
            for g in s.groups() {
                eprintln!(
                    "{:>8} polygons  {} ({})",
                    g.polygons.len(),
                    g.name,
                    g.kind.name()
                );
            }
        }
        write_surfaces(format, &out, &s, file.name(), args.per_object)?
    };
    spin.finish(format!("{} file(s)", written.len()));
    for p in &written {
        ctx.say(format!("wrote {}", p.display()));
    }
    Ok(())
}

/// `<model name>.<ext>` in the current directory.
fn default_out(model: &Path, format: ExportFormat) -> PathBuf {
    let base = if model.is_dir() {
        model.file_name()
    } else {
        model.file_stem()
    };
    let stem = base
        .map(|s| s.to_string_lossy().into_owned())
        .filter(|s| !s.is_empty() && s != "." && s != "..")
        .unwrap_or_else(|| "model".into());
    let stem = if stem == model_file::MODEL_STEM && format == ExportFormat::Native {
        format!("{stem}-copy")
    } else {
        stem
    };
    PathBuf::from(format!("{stem}.{}", format.extension()))
}

/// Writes a surface export in `format` at `out`; returns the files.
pub fn write_surfaces(
    format: ExportFormat,
    out: &Path,
    s: &SurfaceExport,
    name: &str,
    per_object: bool,
) -> Result<Vec<PathBuf>, CliError> {
    let one = |r: Result<PathBuf, terrane::io::export::ExportError>| r.map(|p| vec![p]);
    let written = match format {
        ExportFormat::Vtu => one(vtk_xml::write_vtu_surfaces(out, s)),
        ExportFormat::Vtp => one(vtk_xml::write_vtp(out, s)),
        ExportFormat::Vtm => vtk_xml::write_grouped(out, s, vtk_xml::Grouping::Multiblock),
        ExportFormat::Pvd => vtk_xml::write_grouped(out, s, vtk_xml::Grouping::Collection),
        ExportFormat::Vtk => one(vtk_legacy::write_vtk_surfaces(out, name, s)),
        ExportFormat::Gocad => {
            let mut files = gocad::write_gocad_surfaces(out, s, per_object)?;
            // The contact and fault traces on the box, as PLines beside
            // the surfaces (`<stem>_traces.pl`, or one `.pl` per trace).
            let traces = if per_object {
                out.to_path_buf()
            } else {
                let stem = out.file_stem().map(|x| x.to_string_lossy().into_owned());
                out.with_file_name(format!(
                    "{}_traces.pl",
                    stem.unwrap_or_else(|| "model".into())
                ))
            };
            files.extend(gocad::write_gocad_traces(&traces, s, per_object)?);
            Ok(files)
        }
        ExportFormat::Obj => obj::write_obj(out, s),
        ExportFormat::Vrml => one(vrml::write_vrml(out, s)),
        ExportFormat::Plg => one(plg::write_plg(out, name, s)),
        ExportFormat::Stl => {
            let is_file = out
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
            if per_object || !is_file {
                stl::write_stl_per_region(out, s)
            } else {
                one(stl::write_stl(out, s))
            }
        }
        ExportFormat::Native => {
            return Err(CliError::internal(
                "the native format is not a surface export",
            ))
        }
    }?;
    Ok(written)
}
