//! `terrane grid`: a regular or rectilinear grid of a saved model, each
//! cell labelled by ray shooting on the model's faces, written as VTK
//! ImageData / RectilinearGrid, GOCAD Voxet, CSV or NumPy.

use std::path::PathBuf;

use terrane::geom::Aabb;
use terrane::grid::{
    parse_box, parse_numbers, ExportOptions, GridRequest, GridSize, GridSpec, LabelOptions,
    MaskExpr,
};
use terrane::io::grid_export::{write_grid, GridFormat};
use terrane::Model;

use super::common::{CliError, Context};
use super::progress::Progress;

/// The most memory a grid may ask for (bytes) before it is refused.
const MEMORY_LIMIT: u64 = 16_000_000_000;

/// The size and window of a grid of cells, shared by `terrane grid` and
/// `terrane ensemble`.
#[derive(clap::Args, Debug)]
pub struct CellArgs {
    /// Number of cells along x, y, z.
    #[arg(long, value_name = "NX,NY,NZ", conflicts_with = "spacing")]
    pub cells: Option<String>,
    /// Cell size along x, y, z (m).
    #[arg(long, value_name = "DX,DY,DZ")]
    pub spacing: Option<String>,
    /// The box to grid (default: the model box).
    #[arg(
        long = "box",
        value_name = "XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX",
        allow_hyphen_values = true
    )]
    pub bounds: Option<String>,
}

impl CellArgs {
    /// The requested size (`None` when neither --cells nor --spacing is
    /// given) and window.
    pub fn request(&self) -> Result<(Option<GridSize>, Option<Aabb>), CliError> {
        let window = self
            .bounds
            .as_deref()
            .map(parse_box)
            .transpose()
            .map_err(CliError::user)?;
        let size = match (&self.cells, &self.spacing) {
            (Some(c), _) => Some(GridSize::parse_cells(c).map_err(CliError::user)?),
            (None, Some(d)) => Some(GridSize::parse_spacing(d).map_err(CliError::user)?),
            (None, None) => None,
        };
        Ok((size, window))
    }
}

/// Arguments of `terrane grid`.
#[derive(clap::Args, Debug)]
#[command(after_help = "\
Every cell gets the region and the formation at its centre, found exactly
by one vertical ray per column of cells on the saved model's faces (raw or
smoothed). Properties written: formation (codes; the names are in
<out>.legend.csv and in the file's header comment), region, and on request
fraction_<formation> (--fractions: the share of the cell's volume in each
formation; exact along z, a midpoint rule on S x S sub-columns across, error
at most m·slope·sqrt((dx²+dy²)/12)/(S·dz) for m contacts of that slope in
the cell) and density (--property density, kg/m³: the fraction-weighted
mean with --fractions, else the formation's at the centre).

The grid: --cells NX,NY,NZ or --spacing DX,DY,DZ over the model box (or
--box XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX); --x-edges/--y-edges/--z-edges give
one axis's cell edges explicitly (a rectilinear grid: write it as vtr, csv
or npy). Cells outside the model box have no data (-1, NaN).

Masks (--mask): keep only the cells an expression selects, the others
become no data. Terms formation:NAME[,NAME], region:N[,N],
layer:OLDEST..YOUNGEST (a run of the stratigraphic column) or layer:NAME,
and all; operators | (union), & (intersection), - (difference, spaces
around it), evaluated left to right; ( ) group and ! complements.

Formats (--format, default from the extension of -o):
  vti    VTK XML ImageData (regular grids)
  vtr    VTK XML RectilinearGrid
  voxet  GOCAD Voxet: <out>.vo header + <out>_<property>@@ big-endian files
  csv    i,j,k,x,y,z and one column per property
  npy    NumPy: <out>.npy (formation), <out>.<property>.npy, <out>.x/y/z.npy
         (cell edges); arrays of shape (nz, ny, nx)

Examples:
  terrane grid run1/ --cells 200,120,60 -o model.vti
  terrane grid run1/ --spacing 250,250,50 --fractions --property density -o model.vo
  terrane grid run1/ --cells 100,100,40 --mask 'layer:Granite..Schist - region:4' -o g.npy
  terrane grid run1/ --cells 100,100,1 --z-edges -3000,-1000,-300,0,800 -o g.vtr")]
pub struct Args {
    /// The model: a model directory or a model file (.json or .bin).
    pub model: PathBuf,
    #[command(flatten)]
    pub cells: CellArgs,
    /// Explicit cell edges along x (increasing).
    #[arg(long, value_name = "X0,X1,…", allow_hyphen_values = true)]
    pub x_edges: Option<String>,
    /// Explicit cell edges along y (increasing).
    #[arg(long, value_name = "Y0,Y1,…", allow_hyphen_values = true)]
    pub y_edges: Option<String>,
    /// Explicit cell edges along z (increasing).
    #[arg(long, value_name = "Z0,Z1,…", allow_hyphen_values = true)]
    pub z_edges: Option<String>,
    /// Volume fractions per formation, with S x S sub-columns per cell.
    #[arg(long, value_name = "S", num_args = 0..=1, default_missing_value = "4")]
    pub fractions: Option<usize>,
    /// An extra property: `density`.
    #[arg(long, value_name = "NAME")]
    pub property: Vec<String>,
    /// Keep only the cells this expression selects (see below).
    #[arg(long, value_name = "EXPR")]
    pub mask: Option<String>,
    /// Output format: vti, vtr, voxet, csv, npy (default: from -o).
    #[arg(short, long)]
    pub format: Option<String>,
    /// Output file.
    #[arg(short, long, default_value = "grid.vti")]
    pub out: PathBuf,
}

/// The grid the arguments describe, over the model box `model_box`.
fn spec(args: &Args, model_box: &Aabb) -> Result<GridSpec, CliError> {
    let (size, window) = args.cells.request()?;
    let explicit = [&args.x_edges, &args.y_edges, &args.z_edges];
    let size = match size {
        Some(s) => s,
        None if explicit.iter().all(|e| e.is_some()) => GridSize::Cells([1, 1, 1]),
        None => {
            return Err(CliError::user(
                "give --cells NX,NY,NZ or --spacing DX,DY,DZ (or all three --x/y/z-edges)",
            ))
        }
    };
    let base = GridRequest { size, window }
        .spec(model_box)
        .map_err(CliError::user)?;
    let mut edges = [0, 1, 2].map(|a| base.edges(a).to_vec());
    for (a, (e, flag)) in explicit
        .iter()
        .zip(["x-edges", "y-edges", "z-edges"])
        .enumerate()
    {
        if let Some(s) = e {
            edges[a] = parse_numbers(flag, s).map_err(CliError::user)?;
        }
    }
    GridSpec::rectilinear(edges).map_err(CliError::user)
}

/// Runs `terrane grid`.
pub fn run(args: Args, ctx: &Context) -> Result<(), CliError> {
    let format = match &args.format {
        Some(f) => GridFormat::from_name(f).ok_or_else(|| {
            CliError::user(format!(
                "--format {f}: unknown; known: vti, vtr, voxet, csv, npy"
            ))
        })?,
        None => GridFormat::from_path(&args.out).ok_or_else(|| {
            CliError::user(format!(
                "{}: cannot tell the format from the extension; give --format vti|vtr|voxet|csv|npy",
                args.out.display()
            ))
        })?,
    };
    let mut density = false;
    for p in &args.property {
        match p.as_str() {
            "density" => density = true,
            _ => {
                return Err(CliError::user(format!(
                    "--property {p}: unknown; known: density"
                )))
            }
        }
    }
    let mask = args
        .mask
        .as_deref()
        .map(str::parse::<MaskExpr>)
        .transpose()
        .map_err(CliError::user)?;
    let spin = Progress::spinner(ctx, "loading");
    let model = Model::load(&args.model)?;
    spin.finish(format!("model `{}`", model.file().name()));
    let spec = spec(&args, &model.bounds())?;
    if matches!(format, GridFormat::Vti | GridFormat::Voxet) && spec.spacing().is_none() {
        return Err(CliError::user(
            "a rectilinear grid (uneven edges) cannot be written as vti or voxet; use vtr, csv or npy",
        ));
    }
    let nf = model.formations().len();
    let extra = args.fractions.map_or(0, |_| nf) + usize::from(density);
    let bytes = spec.estimate_bytes(extra);
    if bytes > MEMORY_LIMIT {
        return Err(CliError::user(format!(
            "{} cells would need about {:.1} GB (limit {} GB); ask for fewer cells",
            spec.len(),
            bytes as f64 / 1e9,
            MEMORY_LIMIT / 1_000_000_000
        )));
    }
    let [nx, ny, nz] = spec.cells();
    let spin = Progress::spinner(ctx, "labelling");
    let opts = LabelOptions {
        fractions: args.fractions,
    };
    let mut grid = model.grid(&spec, &opts)?;
    if let Some(m) = &mask {
        let keep = m.eval(&grid).map_err(CliError::user)?;
        ctx.say(format!(
            "mask {m}: {} of {} cells kept",
            keep.count(),
            keep.len()
        ));
        grid = grid.restricted(&keep).map_err(CliError::user)?;
    }
    spin.finish(format!("{nx} × {ny} × {nz} = {} cells", spec.len()));
    let export = grid
        .export(
            model.file().name(),
            &ExportOptions {
                fractions: args.fractions.is_some(),
                density,
            },
        )
        .map_err(CliError::user)?;
    let files = write_grid(&args.out, &export, format).map_err(CliError::user)?;
    for f in &files {
        ctx.say(format!("wrote {}", f.display()));
    }
    Ok(())
}
