//! `terrane mesh`: conforming tetrahedral meshes of every region of a
//! saved model, written as VTU and GOCAD TSolid and attached to the model.

use std::path::PathBuf;

use terrane::io::export::VolumeExport;
use terrane::io::native::{self, save_model_dir};
use terrane::io::{gocad, vtk_xml};
use terrane::mesh::order::{renumber, Ordering};
use terrane::mesh::smooth::{smooth, SmoothConfig};
use terrane::mesh::{mesh_model, MeshBackend, MeshConfig, MeshError};

use super::common::{CliError, Context};
use super::progress::Progress;

/// Arguments of `terrane mesh`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
All regions are meshed at once, so the meshes of neighbouring regions share
their interface nodes and triangles. Writes into the directory -o:
  mesh.vtu    tetrahedra with cell data region, formation, quality (the
              smallest dihedral angle, degrees): open in ParaView / PyVista
  mesh.so     GOCAD TSolid, one per region
  model.json  (or .bin, like the input) the model with the mesh attached to
              its regions under --name; `terrane validate` reads it

Examples:
  terrane mesh run1/ --quality 1.4 -o run1-mesh/
  terrane mesh run1/ --quality 2 --max-volume 1e9 --backend pure -o coarse/
  terrane mesh run1/ --smooth 5 --order rcm -o sim/")]
pub struct Args {
    /// The model: a model directory or a model file (.json or .bin).
    pub model: PathBuf,
    /// Radius-edge ratio bound of the refinement (TetGen `q`); 0 for none.
    #[arg(long, default_value_t = 2.0, value_name = "RATIO")]
    pub quality: f64,
    /// Largest tetrahedron volume (m³; TetGen `a`).
    #[arg(long, value_name = "M3")]
    pub max_volume: Option<f64>,
    /// Mesher: `native` (TetGen; default where compiled in) or `pure`.
    #[arg(long)]
    pub backend: Option<String>,
    /// Keep the boundary triangles as given (no Steiner points on faces;
    /// TetGen `Y`, native only).
    #[arg(long)]
    pub preserve_boundary: bool,
    /// Sweeps of smart smoothing of interior nodes (a node moves only when
    /// the smallest dihedral angle around it grows); 0 for none.
    #[arg(long, default_value_t = 3, value_name = "SWEEPS")]
    pub smooth: usize,
    /// Node numbering: `interior-first` (each region's interior nodes,
    /// then interface nodes), `rcm` (reverse Cuthill-McKee) or `none`.
    #[arg(long, default_value = "interior-first")]
    pub order: String,
    /// Name of the mesh in the model's mesh registry.
    #[arg(long, default_value = "mesh")]
    pub name: String,
    /// Output directory.
    #[arg(short, long, default_value = "mesh")]
    pub out: PathBuf,
}

/// Set in the environment of the child `terrane mesh` that runs TetGen.
const TETGEN_CHILD: &str = "TERRANE_MESH_TETGEN_CHILD";

/// Runs this same command in a child process and passes its exit code on.
/// Debian's TetGen can crash inside the library on a PLC that passes every
/// check made before it is called (a segmentation fault in its memory
/// pools was seen on the raw demo model): a crash kills only the child,
/// and the parent reports it as an internal error. The child writes its
/// outputs atomically, so a crash leaves no half-written file.
fn run_in_child(model: &std::path::Path) -> Result<(), CliError> {
    let exe = std::env::current_exe()
        .map_err(|e| CliError::internal(format!("cannot find the terrane executable: {e}")))?;
    let status = std::process::Command::new(exe)
        .args(std::env::args_os().skip(1))
        .env(TETGEN_CHILD, "1")
        .status()
        .map_err(|e| CliError::internal(format!("cannot start the TetGen process: {e}")))?;
    if status.success() {
        return Ok(());
    }
    if let Some(code) = status.code() {
        // The child printed its own one-line message.
        std::process::exit(code);
    }
    #[cfg(unix)]
    let how = {
        use std::os::unix::process::ExitStatusExt;
        status
            .signal()
            .map_or_else(|| "abnormally".to_string(), |s| format!("with signal {s}"))
    };
    #[cfg(not(unix))]
    let how = "abnormally".to_string();
    Err(CliError::internal(format!(
        "{}: TetGen crashed {how} while meshing this model; nothing was written (the pure mesher, --backend pure, may succeed)",
        model.display()
    )))
}

/// Runs `terrane mesh`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let backend = match args.backend.as_deref() {
        None => MeshBackend::best(),
        Some(name) => MeshBackend::from_name(name).ok_or_else(|| {
            CliError::user(format!(
                "--backend: unknown mesher `{name}`; use `native` (TetGen) or `pure`"
            ))
        })?,
    };
    if backend == MeshBackend::Native && !terrane::NATIVE {
        return Err(CliError::user(
            "--backend native: this build has no TetGen (built with the pure-rust feature); use --backend pure",
        ));
    }
    if backend == MeshBackend::Native && std::env::var_os(TETGEN_CHILD).is_none() {
        return run_in_child(&args.model);
    }
    let ordering = match args.order.as_str() {
        "interior-first" => Some(Ordering::InteriorFirst),
        "rcm" => Some(Ordering::ReverseCuthillMcKee),
        "none" => None,
        other => {
            return Err(CliError::user(format!(
                "--order: unknown numbering `{other}`; use interior-first, rcm or none"
            )))
        }
    };
    let cfg = MeshConfig {
        quality: (args.quality > 0.0).then_some(args.quality),
        max_volume: args.max_volume,
        backend,
        preserve_boundary: args.preserve_boundary,
    };
    let spin = Progress::spinner(ctx, "loading");
    let mut file = native::load_model_dir(&args.model)?;
    spin.finish(format!("model `{}`", file.name));
    let format = super::common::input_format(&args.model);

    let spin = Progress::spinner(ctx, &format!("meshing with {}", backend.name()));
    let (mut mesh, report) = mesh_model(&file.model, &cfg).map_err(mesh_error)?;
    spin.finish(format!("{} tetrahedra", mesh.tets.len()));
    ctx.say(&report);
    if args.smooth > 0 {
        let spin = Progress::spinner(ctx, "smoothing interior nodes");
        let s = smooth(
            &mut mesh,
            &SmoothConfig {
                iterations: args.smooth,
                smart: true,
            },
        );
        spin.finish(format!("{} nodes moved", s.moved));
        ctx.say(format!(
            "smart smoothing ({} sweeps): {} nodes moved, {} moves rejected; minimum dihedral {:.2}° -> {:.2}°",
            args.smooth, s.moved, s.rejected, s.min_dihedral_before, s.min_dihedral_after
        ));
        if ctx.verbose > 0 {
            ctx.say(&s.histogram_before);
            ctx.say(&s.histogram_after);
        }
    }
    if let Some(o) = ordering {
        let r = renumber(&mut mesh, o);
        ctx.say(format!(
            "node order {}: bandwidth {} -> {}, profile {} -> {}",
            args.order, r.bandwidth_before, r.bandwidth_after, r.profile_before, r.profile_after
        ));
    }

    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::user(format!(
            "{}: cannot create the output directory: {e}",
            args.out.display()
        ))
    })?;
    let v = VolumeExport::from_mesh(&mesh, &file.model, &file.formations);
    let mut written = vec![vtk_xml::write_vtu_volume(&args.out.join("mesh.vtu"), &v)?];
    written.extend(gocad::write_gocad_volume(
        &args.out.join("mesh.so"),
        &v,
        false,
    )?);
    // The mesh is a realisation of the regions: saved with the model.
    file.meshes.insert(&args.name, cfg, mesh);
    written.push(save_model_dir(&args.out, &file, format)?);
    for p in &written {
        ctx.say(format!("wrote {}", p.display()));
    }
    Ok(())
}

/// Meshing errors: a model the mesher cannot take is the user's to fix;
/// an internal invariant is ours.
fn mesh_error(e: MeshError) -> CliError {
    match e {
        MeshError::Internal(_) => CliError::internal(e),
        e => CliError::user(e),
    }
}
