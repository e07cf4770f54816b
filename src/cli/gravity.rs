//! `terrane gravity`: the gravity anomaly of a saved model at stations,
//! its misfit against an observed anomaly, and maps.

use std::path::{Path, PathBuf};

use glam::DVec3;
use terrane::gravity::map::{write_png, MapGrid, Palette};
use terrane::gravity::model::model_field;
use terrane::gravity::observed::{read_observed, write_table, Misfit};
use terrane::gravity::stations::StationSpec;
use terrane::gravity::{Field, DEFAULT_REFERENCE_DENSITY};
use terrane::Model;

use super::common::{CliError, Context};
use super::progress::Progress;

/// Height of a grid without an elevation above the top of the model box
/// (m): clear of the topography, close enough to see the shallow bodies.
const GRID_CLEARANCE: f64 = 100.0;

/// Arguments of `terrane gravity`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Stations (--stations):
  grid:NX,NY                          NX x NY nodes over the model box, 100 m above its top
  grid:NX,NY,Z                        the same at elevation Z (m)
  grid:XMIN,YMIN,XMAX,YMAX,NX,NY,Z    an explicit window
  dem:FILE.asc,NX,NY[,CLEARANCE]      the grid over the box draped on an ESRI ASCII DEM,
                                      CLEARANCE m above it (default 1)
  ground:NX,NY[,CLEARANCE]            the grid over the box on the model's own ground (the
                                      exact top of its rock), CLEARANCE m above it (default 1)
  cells:NX,NY,NZ[,XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX]
  spacing:DX,DY,DZ[,XMIN,…]           the centres of a 3-D grid of cells (as `terrane grid
                                      --cells/--spacing --box`): also writes gravity.vti
                                      (gz, gx, gy per cell); the map shows its top layer
  csv:FILE                            a list with columns x,y,z
With --observed and no --stations, the anomaly is computed at the observed
stations only.

Units: coordinates in metres, densities in kg/m3 (the formation table's
`density`, minus --reference-density); anomalies in mGal, positive downward
(an excess mass gives a positive anomaly).

Writes into the directory -o:
  gravity.csv    x,y,z,gz (+ gz_obs,residual at observed stations)
  gz.png         map of the computed anomaly
  gravity.vti    the field on a grid of cells    (with --stations cells:/spacing:)
  observed.png   map of the observed anomaly   (with --observed)
  residual.png   map of observed - computed    (with --observed)

Examples:
  terrane gravity run1/ --stations grid:81,51 -o run1/gravity/
  terrane gravity run1/ --observed bouguer.csv --remove-constant -o fit/
  terrane gravity run1/ --stations dem:dem.asc,60,40,2 -o drape/")]
pub struct Args {
    /// The model: a model directory (holding model.json or model.bin) or
    /// a model file.
    pub model: PathBuf,
    /// Station layout (see below).
    #[arg(short, long, value_name = "LAYOUT")]
    pub stations: Option<String>,
    /// Observed anomaly: CSV with columns x,y,z,gz_obs (mGal).
    #[arg(long, value_name = "CSV")]
    pub observed: Option<PathBuf>,
    /// Remove the best-fit constant from the residual (the regional level
    /// of a Bouguer anomaly is rarely known).
    #[arg(long)]
    pub remove_constant: bool,
    /// Reference density subtracted from every formation's (kg/m³).
    #[arg(long, default_value_t = DEFAULT_REFERENCE_DENSITY, value_name = "KG/M3")]
    pub reference_density: f64,
    /// Output directory.
    #[arg(short, long, default_value = "gravity")]
    pub out: PathBuf,
}

/// Runs `terrane gravity`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let spec: Option<StationSpec> = args.stations.as_deref().map(str::parse).transpose()?;
    if spec.is_none() && args.observed.is_none() {
        return Err(CliError::user(
            "no stations: give --stations (e.g. grid:41,25) or --observed obs.csv",
        ));
    }
    let spin = Progress::spinner(ctx, "loading");
    let model = Model::load(&args.model)?;
    let file = model.file();
    spin.finish(format!("model `{}`", file.name()));
    let observed = args.observed.as_deref().map(read_observed).transpose()?;
    let b = &file.bounds();
    let (layout, grid) = match &spec {
        Some(s) => model.stations(s, b.max.z + GRID_CLEARANCE)?,
        None => (Vec::new(), None),
    };
    // One evaluation for the layout and the observed stations together:
    // the face data are set up once.
    let mut stations = layout.clone();
    if let Some(o) = &observed {
        stations.extend_from_slice(&o.stations);
    }
    // A switched-off fault no longer separates regions (`terrane op
    // deactivate`): gravity is of the model the queries see.
    let active = model.active()?;
    let faces = active.topology().num_faces();
    let bar = Progress::bar(ctx, "gravity", stations.len() as u64);
    bar.set_message(format!("stations, {faces} faces"));
    let fields = model_field(
        active,
        file.formations(),
        args.reference_density,
        &stations,
        &mut |done, _| bar.set_position(done as u64),
    )?;
    let gz: Vec<f64> = fields.iter().map(Field::gz).collect();
    bar.finish(format!("{faces} faces × {} stations", stations.len()));
    let (gz_layout, gz_obs_at) = gz.split_at(layout.len());

    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::user(format!(
            "{}: cannot create the output directory: {e}",
            args.out.display()
        ))
    })?;
    let mut written = Vec::new();
    let csv = args.out.join("gravity.csv");
    let misfit = match &observed {
        Some(o) => {
            let m = Misfit::new(&o.gz, gz_obs_at, args.remove_constant)?;
            // The layout's rows carry no observation: the observed rows
            // go in the table, the layout has its own map.
            write_table(&csv, &o.stations, gz_obs_at, Some((&o.gz, &m)))?;
            if !layout.is_empty() {
                let lay = args.out.join("gravity-stations.csv");
                write_table(&lay, &layout, gz_layout, None)?;
                written.push(lay);
            }
            Some(m)
        }
        None => {
            write_table(&csv, &layout, gz_layout, None)?;
            None
        }
    };
    written.push(csv);

    let mut title = format!("Computed anomaly, {}", file.name());
    let cells = match &spec {
        Some(s) => s.cells(b)?,
        None => None,
    };
    // A grid of cells: its field as a .vti, its top layer as the map.
    let map_values = match &cells {
        Some(c) => {
            written.push(cell_field(
                &args.out,
                c,
                &fields[..layout.len()],
                file.name(),
            )?);
            let [nx, ny, nz] = c.cells();
            if nz > 1 {
                title = format!("{title}, top layer z = {:.0} m", c.centres(2)[nz - 1]);
            }
            gz_layout[(nz - 1) * nx * ny..].to_vec()
        }
        None => gz_layout.to_vec(),
    };
    let computed_map = match grid {
        Some(grid) => MapGrid::new(grid, map_values)?,
        None if !layout.is_empty() => scattered(&layout, gz_layout)?,
        None => scattered(&stations, &gz)?,
    };
    written.push(map(
        &args.out,
        "gz.png",
        &computed_map,
        &title,
        Palette::Sequential,
    )?);
    if let (Some(o), Some(m)) = (&observed, &misfit) {
        let om = scattered(&o.stations, &o.gz)?;
        written.push(map(
            &args.out,
            "observed.png",
            &om,
            "Observed anomaly",
            Palette::Sequential,
        )?);
        let rm = scattered(&o.stations, &m.residual)?;
        let t = if args.remove_constant {
            format!("Residual (observed - computed - {:.3})", m.offset)
        } else {
            "Residual (observed - computed)".to_string()
        };
        written.push(map(&args.out, "residual.png", &rm, &t, Palette::Diverging)?);
    }

    let (lo, hi) = range(&gz);
    ctx.say(format!(
        "g_z from {lo:.3} to {hi:.3} mGal at {} stations (reference density {} kg/m³)",
        stations.len(),
        args.reference_density
    ));
    if let Some(m) = &misfit {
        ctx.say(format!(
            "misfit at {} observed stations: RMS {:.3} mGal, mean {:.3}, mean |r| {:.3}, max |r| {:.3}{}",
            m.residual.len(),
            m.rms,
            m.mean,
            m.mean_abs,
            m.max_abs,
            if args.remove_constant {
                format!(" (constant {:.3} mGal removed)", m.offset)
            } else {
                String::new()
            }
        ));
    }
    for p in &written {
        ctx.say(format!("wrote {}", p.display()));
    }
    Ok(())
}

/// Writes the field at the centres of a grid of cells as `gravity.vti`
/// (cell data gz, gx, gy in mGal; gz positive down).
fn cell_field(
    dir: &Path,
    cells: &terrane::grid::GridSpec,
    fields: &[Field],
    name: &str,
) -> Result<PathBuf, CliError> {
    use terrane::io::grid_export::{GridArray, GridExport, GridValues};
    let array = |n: &str, f: &dyn Fn(&Field) -> f64| GridArray {
        name: n.into(),
        values: GridValues::F32(fields.iter().map(|x| f(x) as f32).collect()),
    };
    let export = GridExport {
        name: name.to_string(),
        edges: [0, 1, 2].map(|a| cells.edges(a).to_vec()),
        spacing: cells.spacing(),
        arrays: vec![
            array("gz", &|f| f.gz()),
            array("gx", &|f| f.g.x),
            array("gy", &|f| f.g.y),
        ],
        legend: Default::default(),
        densities: Vec::new(),
    };
    let path = dir.join("gravity.vti");
    terrane::io::vtk_xml::write_vti(&path, &export).map_err(CliError::user)
}

/// Writes one map PNG into `dir`.
fn map(
    dir: &Path,
    name: &str,
    m: &MapGrid,
    title: &str,
    palette: Palette,
) -> Result<PathBuf, CliError> {
    let p = dir.join(name);
    write_png(&p, m, title, "mGal", palette)?;
    Ok(p)
}

/// A map of scattered stations: about one cell per station, in the
/// aspect ratio of their extent.
fn scattered(stations: &[DVec3], values: &[f64]) -> Result<MapGrid, CliError> {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in stations {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let w = (hi.x - lo.x).max(1.0);
    let h = (hi.y - lo.y).max(1.0);
    let n = stations.len().max(1) as f64;
    let nx = (n * w / h).sqrt().ceil().clamp(2.0, 200.0) as usize;
    let ny = (n * h / w).sqrt().ceil().clamp(2.0, 200.0) as usize;
    Ok(MapGrid::from_scattered(stations, values, [nx, ny])?)
}

/// Smallest and largest value.
fn range(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}
