//! `terrane mesh`: conforming tetrahedral meshes of every region of a
//! saved model, written as VTU and GOCAD TSolid and attached to the model.

use std::path::PathBuf;

use terrane::io::{gocad, vtk_xml};
use terrane::mesh::order::{renumber, Ordering};
use terrane::mesh::poly::write_poly;
use terrane::mesh::smooth::{smooth, SmoothConfig};
use terrane::mesh::stratigraphic::{stratigraphic, StratigraphicConfig};
use terrane::mesh::{mesh_plc_reported, MeshBackend, MeshConfig, MeshError, Plc};
use terrane::model_file::{self, save_model_dir};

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
  isochrons.vtp  with --stratigraphic N: the time lines (cell data
              relative_age, region); mesh.vtu then has relative_age too
  model.bin   (or .json, like the input) the model with the mesh attached to
              its regions under --name; `terrane validate` reads it

Examples:
  terrane mesh run1/ --quality 1.4 -o run1-mesh/
  terrane mesh run1/ --quality 2 --max-volume 1e9 --backend pure -o coarse/
  terrane mesh run1/ --smooth 5 --order rcm -o sim/
  terrane mesh run1/ --stratigraphic 4 -o strat/
  terrane mesh run1/ --poly run1.poly -o m/ && tetgen -pq1.4A run1.poly")]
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
    /// Steiner-point cap of quality refinement, per PLC point (both back
    /// ends; TetGen's `S` is (points + 1024) times this). TetGen's
    /// refinement need not end on inputs with small angles without it.
    #[arg(long, default_value_t = 10, value_name = "PER_POINT")]
    pub max_steiner: usize,
    /// Wall-clock limit of TetGen, in seconds (0 for none): past it TetGen
    /// is stopped and the command fails with that reason, instead of
    /// running on (its refinement need not end on some inputs).
    #[arg(long, default_value_t = terrane::mesh::DEFAULT_TIME_LIMIT.as_secs_f64(), value_name = "SECONDS")]
    pub time_limit: f64,
    /// Also write the validated PLC that is meshed as TetGen `.poly`
    /// (model coordinates), even when the mesher then fails on it:
    /// `tetgen -pq1.4A FILE` meshes it.
    #[arg(long, value_name = "FILE")]
    pub poly: Option<PathBuf>,
    /// Grow the mesh from a lattice's points inside the regions:
    /// `bcc:SPACING` (body-centred cubic), `cubic:SPACING` or
    /// `hcp:SPACING` (m); the pure mesher conforms it to the boundary.
    /// In builds with TetGen, TetGen's mesh of the same PLC is reported
    /// beside it.
    #[arg(long, value_name = "KIND:SPACING")]
    pub lattice: Option<String>,
    /// Make a stratigraphic mesh with N time lines per layer: the relative
    /// age is solved (Laplace) on the mesh of each region between its
    /// bounding horizons, and every tetrahedron is cut along the isochrons,
    /// so the elements follow the time lines (cell data `relative_age`;
    /// the isochrons are written to isochrons.vtp).
    #[arg(long, value_name = "N")]
    pub stratigraphic: Option<usize>,
    /// With --stratigraphic: a node whose age is within this fraction of
    /// a time-line spacing of a line is put on it (no slab thinner than
    /// that, at the cost of moving the line by up to that much near
    /// nodes); 0 for none.
    #[arg(
        long,
        default_value_t = 0.25,
        value_name = "FRACTION",
        requires = "stratigraphic"
    )]
    pub snap: f64,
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
    let lattice = args
        .lattice
        .as_deref()
        .map(str::parse::<terrane::mesh::lattice::LatticeSpec>)
        .transpose()
        .map_err(CliError::user)?;
    // A lattice mesh is the pure mesher's, unless asked otherwise (which
    // the library refuses with the reason).
    let backend = match (&lattice, &args.backend) {
        (Some(_), None) => MeshBackend::Pure,
        _ => backend,
    };
    let cfg = MeshConfig {
        quality: (args.quality > 0.0).then_some(args.quality),
        max_volume: args.max_volume,
        backend,
        preserve_boundary: args.preserve_boundary,
        max_steiner_per_input: args.max_steiner,
        lattice,
        time_limit: time_limit(args.time_limit)?,
    };
    let spin = Progress::spinner(ctx, "loading");
    let mut file = model_file::load_model_dir(&args.model)?;
    spin.finish(format!("model `{}`", file.name()));
    let format = super::common::input_format(&args.model);

    let spin = Progress::spinner(ctx, &format!("meshing with {}", backend.name()));
    let mesh_error = |e| mesh_error(&args.model, e);
    // A switched-off fault no longer separates regions (`terrane op
    // deactivate`): the mesh is of the model the queries see.
    let active = terrane::ops::activation::active_view(file.model())
        .map_err(CliError::internal)?
        .into_owned();
    let plc = Plc::from_model(&active).map_err(mesh_error)?;
    let meshed = mesh_plc_reported(&plc, &cfg);
    // The PLC is written once it has passed validation (meshing validates
    // it first): after a mesh, or after a mesher failed on it, when the
    // file is most wanted, for the `tetgen` command or a bug report.
    if let Some(path) = &args.poly {
        if matches!(
            meshed,
            Ok(_) | Err(MeshError::Native(_) | MeshError::Internal(_))
        ) {
            ctx.say(format!("wrote {}", write_poly(path, &plc, true)?.display()));
        }
    }
    let (mut mesh, report) = meshed.map_err(mesh_error)?;
    spin.finish(format!("{} tetrahedra", mesh.tets.len()));
    ctx.say(&report);
    if cfg.lattice.is_some() && terrane::NATIVE {
        let spin = Progress::spinner(ctx, "meshing with TetGen for comparison");
        // Of a like size: TetGen's volume bound is the lattice mesh's
        // mean tetrahedron volume, unless one was given.
        let mean = plc
            .seeds
            .iter()
            .map(|s| plc.region_volume(s.region))
            .sum::<f64>()
            / mesh.tets.len().max(1) as f64;
        let tg = MeshConfig {
            backend: MeshBackend::Native,
            lattice: None,
            max_volume: cfg.max_volume.or(Some(mean)),
            ..cfg
        };
        match mesh_plc_reported(&plc, &tg) {
            Ok((m, r)) => {
                spin.finish(format!("{} tetrahedra", m.tets.len()));
                ctx.say(format!(
                    "TetGen on the same PLC, quality bound and a volume bound of {:.4e} (the lattice mesh's mean), for comparison:",
                    tg.max_volume.unwrap_or(0.0)
                ));
                ctx.say(&r);
            }
            Err(e) => {
                spin.finish("failed");
                ctx.say(format!("TetGen on the same PLC failed: {e}"));
            }
        }
    }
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
    // The background is smoothed first: the cut keeps every isochron
    // point where the P1 field puts it.
    let mut relative_age = Vec::new();
    let mut isochrons = None;
    if let Some(lines) = args.stratigraphic {
        let spin = Progress::spinner(ctx, "solving relative ages and cutting along the isochrons");
        let s = stratigraphic(
            &mesh,
            &active,
            file.formations(),
            &StratigraphicConfig {
                lines,
                snap: args.snap,
            },
        )
        .map_err(mesh_error)?;
        spin.finish(format!("{} tetrahedra", s.mesh.tets.len()));
        ctx.say(&s.report);
        mesh = s.mesh;
        relative_age = s.relative_age;
        isochrons = Some(s.isochrons);
    }
    if let Some(o) = ordering {
        let old_tets = isochrons.as_ref().map(|_| mesh.tets.clone());
        let r = renumber(&mut mesh, o);
        // Renumbering permutes the points and keeps the tetrahedra in
        // order: the corners give each isochron point its new index.
        if let (Some(iso), Some(old)) = (isochrons.as_mut(), old_tets) {
            let mut new_of = vec![0u32; mesh.points.len()];
            for (o, n) in old.iter().zip(&mesh.tets) {
                for c in 0..4 {
                    new_of[o[c] as usize] = n[c];
                }
            }
            for t in &mut iso.triangles {
                *t = t.map(|v| new_of[v as usize]);
            }
        }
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
    let mut v = mesh.volume_export(&active, file.formations());
    v.relative_age = relative_age;
    let mut written = vec![vtk_xml::write_vtu_volume(&args.out.join("mesh.vtu"), &v)?];
    if let Some(iso) = isochrons {
        written.push(vtk_xml::write_triangle_arrays_vtp(
            &args.out.join("isochrons.vtp"),
            &v.points,
            &iso.triangles,
            vec![("region", iso.region.iter().map(|&r| r as i32).collect())],
            vec![("relative_age", iso.age)],
            &v.legend,
        )?);
    }
    written.extend(gocad::write_gocad_volume(
        &args.out.join("mesh.so"),
        &v,
        false,
    )?);
    // The mesh is a realisation of the regions: saved with the model.
    file.insert_mesh(&args.name, cfg, mesh)?;
    written.push(save_model_dir(&args.out, &file, format)?);
    for p in &written {
        ctx.say(format!("wrote {}", p.display()));
    }
    Ok(())
}

/// Meshing errors, naming the model: a model the mesher cannot take is the
/// user's to fix; an internal invariant, or TetGen failing on a PLC that
/// passed every check (it runs in a child process, so a crash is an error
/// too), is ours.
fn mesh_error(model: &std::path::Path, e: MeshError) -> CliError {
    let m = model.display();
    match e {
        MeshError::Internal(_) => CliError::internal(format!("{m}: {e}")),
        MeshError::Native(_) => CliError::internal(format!(
            "{m}: {e}; no mesh was written (the pure mesher, --backend pure, may succeed)"
        )),
        e => CliError::user(format!("{m}: {e}")),
    }
}

/// `--time-limit` in seconds as the mesher's limit: 0 for none; negative,
/// non-finite or absurd values are refused.
fn time_limit(seconds: f64) -> Result<Option<std::time::Duration>, CliError> {
    if seconds == 0.0 {
        return Ok(None);
    }
    std::time::Duration::try_from_secs_f64(seconds)
        .ok()
        .filter(|d| !d.is_zero() && d.as_secs() < 1 << 40)
        .map(Some)
        .ok_or_else(|| {
            CliError::user(format!(
                "--time-limit: {seconds} is not a number of seconds (0 for no limit)"
            ))
        })
}

#[cfg(test)]
mod tests {
    use super::time_limit;
    use std::time::Duration;

    #[test]
    fn time_limits_parse_and_bad_ones_are_refused() {
        assert_eq!(time_limit(0.0).unwrap(), None);
        assert_eq!(time_limit(2.5).unwrap(), Some(Duration::from_millis(2500)));
        for bad in [-1.0, f64::NAN, f64::INFINITY, 1e300] {
            assert!(time_limit(bad).is_err(), "{bad}");
        }
    }
}
