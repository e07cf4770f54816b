//! The neutral record of a labelled grid and its writers: VTK ImageData
//! (`.vti`) and RectilinearGrid (`.vtr`) in [`super::vtk_xml`], GOCAD
//! Voxet in [`super::voxet`], NumPy `.npy` in [`super::npy`], and a CSV of
//! cells here. Every writer also writes a *legend* beside its file
//! (`<stem>.legend.csv`: `code,formation,color,density`), so the codes of
//! the `formation` property can be read back to names in any tool.
//!
//! Cells are in x-fastest order (`i + nx (j + ny k)`); `edges` are the
//! cell edges along x, y and z in world coordinates.

use std::io::Write;
use std::path::{Path, PathBuf};

use glam::DVec3;

use super::export::{write_file, ExportError, Legend};

/// The values of one cell property.
#[derive(Clone, Debug, PartialEq)]
pub enum GridValues {
    /// Whole numbers (codes): `-1` is no data.
    I32(Vec<i32>),
    /// Real numbers (fractions, densities): NaN is no data.
    F32(Vec<f32>),
}

impl GridValues {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            GridValues::I32(v) => v.len(),
            GridValues::F32(v) => v.len(),
        }
    }

    /// True without values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value of cell `c` as a float (no data: NaN).
    pub fn get(&self, c: usize) -> f64 {
        match self {
            GridValues::I32(v) if v[c] < 0 => f64::NAN,
            GridValues::I32(v) => v[c] as f64,
            GridValues::F32(v) => v[c] as f64,
        }
    }
}

/// One named cell property.
#[derive(Clone, Debug, PartialEq)]
pub struct GridArray {
    /// Its name (`formation`, `region`, `fraction_<formation>`, `density`).
    pub name: String,
    /// One value per cell.
    pub values: GridValues,
}

/// A labelled grid, ready to write.
///
/// ```
/// use terrane::io::export::Legend;
/// use terrane::io::grid_export::{GridArray, GridExport, GridValues};
/// let g = GridExport {
///     name: "demo".into(),
///     edges: [vec![0.0, 1.0, 2.0], vec![0.0, 1.0], vec![0.0, 1.0]],
///     spacing: Some(glam::DVec3::ONE),
///     arrays: vec![GridArray { name: "formation".into(), values: GridValues::I32(vec![0, 1]) }],
///     legend: Legend { names: vec!["Base".into(), "Cover".into()], colors: vec![] },
///     densities: vec![],
/// };
/// g.check().unwrap();
/// assert_eq!(g.cells(), [2, 1, 1]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct GridExport {
    /// The model's name (written in headers).
    pub name: String,
    /// Cell edges along x, y, z (world coordinates, increasing).
    pub edges: [Vec<f64>; 3],
    /// The spacing when the grid is regular (ImageData, Voxet need it).
    pub spacing: Option<DVec3>,
    /// The cell properties.
    pub arrays: Vec<GridArray>,
    /// Names and colours of the formation codes.
    pub legend: Legend,
    /// Density of each formation code (kg/m³), when known (legend only).
    pub densities: Vec<Option<f64>>,
}

impl GridExport {
    /// Cells along x, y, z.
    pub fn cells(&self) -> [usize; 3] {
        self.edges.clone().map(|e| e.len().saturating_sub(1))
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells().iter().product()
    }

    /// True for a grid without cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The grid's origin (its lowest corner).
    pub fn origin(&self) -> DVec3 {
        DVec3::new(self.edges[0][0], self.edges[1][0], self.edges[2][0])
    }

    /// The centres of the cells along `axis`.
    pub fn centres(&self, axis: usize) -> Vec<f64> {
        self.edges[axis]
            .windows(2)
            .map(|w| 0.5 * (w[0] + w[1]))
            .collect()
    }

    /// Checks that every axis has a cell and every array a value per cell.
    pub fn check(&self) -> Result<(), ExportError> {
        let invalid = |field: String, what: String| ExportError::Invalid { field, what };
        for (a, e) in self.edges.iter().enumerate() {
            if e.len() < 2
                || e.windows(2)
                    .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
            {
                return Err(invalid(
                    format!("edges[{a}]"),
                    "needs at least two strictly increasing edges".into(),
                ));
            }
        }
        let n = self.len();
        for a in &self.arrays {
            if a.values.len() != n {
                return Err(invalid(
                    a.name.clone(),
                    format!("{} values for {n} cells", a.values.len()),
                ));
            }
        }
        Ok(())
    }

    /// The spacing, or an error naming the format that needs it.
    pub fn regular(&self, format: &str) -> Result<DVec3, ExportError> {
        self.spacing.ok_or_else(|| ExportError::Invalid {
            field: "edges".into(),
            what: format!(
                "{format} needs a regular grid (equal spacing along each axis); write a rectilinear grid as .vtr, .csv or .npy"
            ),
        })
    }
}

/// A format of [`write_grid`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridFormat {
    /// VTK XML ImageData (`.vti`), regular grids.
    Vti,
    /// VTK XML RectilinearGrid (`.vtr`).
    Vtr,
    /// GOCAD Voxet (`.vo` + one big-endian property file each), regular.
    Voxet,
    /// A CSV row per cell.
    Csv,
    /// NumPy `.npy`, one file per property.
    Npy,
}

impl GridFormat {
    /// Every format, as `--format` names them.
    pub const ALL: [(GridFormat, &'static str); 5] = [
        (GridFormat::Vti, "vti"),
        (GridFormat::Vtr, "vtr"),
        (GridFormat::Voxet, "voxet"),
        (GridFormat::Csv, "csv"),
        (GridFormat::Npy, "npy"),
    ];

    /// The format named (case-insensitive; `vo` for voxet).
    pub fn from_name(name: &str) -> Option<GridFormat> {
        let n = name.to_ascii_lowercase();
        let n = if n == "vo" { "voxet".into() } else { n };
        GridFormat::ALL
            .iter()
            .find(|(_, s)| *s == n)
            .map(|(f, _)| *f)
    }

    /// The file extension of the format (`vo` for a Voxet).
    ///
    /// ```
    /// use terrane::io::grid_export::GridFormat;
    /// assert_eq!(GridFormat::Voxet.extension(), "vo");
    /// assert_eq!(GridFormat::from_name(GridFormat::Npy.extension()), Some(GridFormat::Npy));
    /// ```
    pub fn extension(self) -> &'static str {
        match self {
            GridFormat::Voxet => "vo",
            f => GridFormat::ALL
                .iter()
                .find(|(g, _)| *g == f)
                .map(|(_, s)| *s)
                .unwrap_or("grid"),
        }
    }

    /// The format of a file name's extension.
    pub fn from_path(path: &Path) -> Option<GridFormat> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(GridFormat::from_name)
    }
}

/// The file beside `path` named `<stem><suffix>`.
pub(crate) fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "grid".into());
    path.with_file_name(format!("{stem}{suffix}"))
}

/// The legend file written beside `path`: `<stem>.legend.csv`.
pub fn legend_path(path: &Path) -> PathBuf {
    sibling(path, ".legend.csv")
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Writes the legend of `g`: `code,formation,color,density`, `-1` for no
/// data.
pub fn write_legend(path: &Path, g: &GridExport) -> Result<PathBuf, ExportError> {
    let mut t = String::from("code,formation,color,density\n-1,no data,,\n");
    for (i, n) in g.legend.names.iter().enumerate() {
        let color = g
            .legend
            .colors
            .get(i)
            .map(|c| c.to_hex())
            .unwrap_or_default();
        let density = g
            .densities
            .get(i)
            .copied()
            .flatten()
            .map(|d| d.to_string())
            .unwrap_or_default();
        t.push_str(&format!("{i},{},{color},{density}\n", csv_field(n)));
    }
    write_file(path, |w| w.write_all(t.as_bytes()))
}

/// Writes the cells as CSV: `i,j,k,x,y,z` (the centre) and one column
/// per property (empty for no data).
pub fn write_grid_csv(path: &Path, g: &GridExport) -> Result<PathBuf, ExportError> {
    g.check()?;
    let [nx, ny, _] = g.cells();
    let (xs, ys, zs) = (g.centres(0), g.centres(1), g.centres(2));
    write_file(path, |w| {
        let mut head = String::from("i,j,k,x,y,z");
        for a in &g.arrays {
            head.push(',');
            head.push_str(&csv_field(&a.name));
        }
        writeln!(w, "{head}")?;
        let mut line = String::new();
        for (k, z) in zs.iter().enumerate() {
            for (j, y) in ys.iter().enumerate() {
                for (i, x) in xs.iter().enumerate() {
                    let c = i + nx * (j + ny * k);
                    line.clear();
                    line.push_str(&format!("{i},{j},{k},{x},{y},{z}"));
                    for a in &g.arrays {
                        line.push(',');
                        match &a.values {
                            GridValues::I32(v) if v[c] >= 0 => line.push_str(&v[c].to_string()),
                            GridValues::F32(v) if v[c].is_finite() => {
                                line.push_str(&v[c].to_string())
                            }
                            _ => {}
                        }
                    }
                    writeln!(w, "{line}")?;
                }
            }
        }
        Ok(())
    })
}

/// Writes `g` in `format` at `path`, with its legend beside it; returns
/// every file written (the main file last). All or nothing: when a write
/// fails, the files already written are removed.
pub fn write_grid(
    path: &Path,
    g: &GridExport,
    format: GridFormat,
) -> Result<Vec<PathBuf>, ExportError> {
    g.check()?;
    let mut written = Vec::new();
    let result = (|| {
        written.push(write_legend(&legend_path(path), g)?);
        match format {
            GridFormat::Vti => written.push(super::vtk_xml::write_vti(path, g)?),
            GridFormat::Vtr => written.push(super::vtk_xml::write_vtr(path, g)?),
            GridFormat::Csv => written.push(write_grid_csv(path, g)?),
            GridFormat::Voxet => super::voxet::write_voxet(path, g, &mut written)?,
            GridFormat::Npy => super::npy::write_npy_set(path, g, &mut written)?,
        }
        Ok(())
    })();
    if let Err(e) = result {
        for p in &written {
            let _ = std::fs::remove_file(p);
        }
        return Err(e);
    }
    Ok(written)
}
