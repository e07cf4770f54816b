//! Writing an ensemble: probability, entropy, cardinality and mode on
//! the grid (VTK ImageData / RectilinearGrid, GOCAD Voxet), the gravity
//! statistics (CSV, PNG maps) and entropy pictures (a map and a
//! section).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::run::Ensemble;
use super::EnsembleError;
use crate::gravity::map::{write_png, write_png_with_axes, MapGrid, Palette};
use crate::gravity::stations::StationGrid;
use crate::io::export::{ExportError, Legend};
use crate::io::grid_export::{write_grid, GridArray, GridExport, GridFormat, GridValues};

/// What [`write_outputs`] writes.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputOptions {
    /// Grid formats (`probability.<ext>` each).
    pub formats: Vec<GridFormat>,
    /// Elevation of the entropy map (default: the middle of the grid).
    pub map_z: Option<f64>,
    /// Northing of the entropy section (default: the middle of the grid).
    pub section_y: Option<f64>,
}

impl Default for OutputOptions {
    fn default() -> OutputOptions {
        OutputOptions {
            formats: vec![GridFormat::Vti, GridFormat::Voxet],
            map_z: None,
            section_y: None,
        }
    }
}

/// Figures of an ensemble, for its report.
#[derive(Clone, Debug, PartialEq)]
pub struct Stats {
    /// Volume-weighted mean entropy of the grid's cells (bits).
    pub mean_entropy: f64,
    /// Largest cell entropy (bits).
    pub max_entropy: f64,
    /// Share of the grid's volume seen as more than one formation.
    pub uncertain_share: f64,
    /// The formation whose extent is least certain — the largest
    /// volume integral of `p (1 − p)`, the variance of its indicator —
    /// with that integral (m³).
    pub most_uncertain: Option<(String, f64)>,
}

/// A property name safe in every format (VTK, Voxet, NumPy files).
fn safe(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect()
}

fn cell_volumes(e: &Ensemble) -> Vec<f64> {
    let d = |a: usize| -> Vec<f64> { e.grid.edges(a).windows(2).map(|w| w[1] - w[0]).collect() };
    let (dx, dy, dz) = (d(0), d(1), d(2));
    let mut v = Vec::with_capacity(e.grid.len());
    for hz in &dz {
        for hy in &dy {
            v.extend(dx.iter().map(|hx| hx * hy * hz));
        }
    }
    v
}

impl Ensemble {
    /// The grid record: `p_<formation>` per formation (and `p_none`,
    /// outside the model), `entropy` (bits), `cardinality`, `mode`
    /// (formation codes of the legend, −1 none).
    ///
    /// ```
    /// # use terrane::ensemble::{Ensemble, Summary};
    /// # use terrane::data::{Formation, FormationTable};
    /// # use terrane::grid::GridSpec;
    /// # let mut t = FormationTable::new();
    /// # t.insert(Formation::new("Upper unit")).unwrap();
    /// # let b = terrane::geom::Aabb { min: glam::DVec3::ZERO, max: glam::DVec3::ONE };
    /// let mut s = Summary::new(1, 1);
    /// s.add_labels(&[0]).unwrap();
    /// let e = Ensemble { name: "e".into(), formations: t, summary: s,
    ///     grid: GridSpec::regular(&b, [1, 1, 1]).unwrap(), stations: vec![], station_grid: None };
    /// let names: Vec<_> = e.export().arrays.into_iter().map(|a| a.name).collect();
    /// assert_eq!(names, ["p_Upper_unit", "p_none", "entropy", "cardinality", "mode"]);
    /// ```
    pub fn export(&self) -> GridExport {
        let s = &self.summary;
        let mut arrays: Vec<GridArray> = self
            .formations
            .formations()
            .iter()
            .enumerate()
            .map(|(f, fm)| GridArray {
                name: format!("p_{}", safe(&fm.name)),
                values: GridValues::F32(s.probability(f)),
            })
            .collect();
        arrays.push(GridArray {
            name: "p_none".into(),
            values: GridValues::F32(s.probability_none()),
        });
        arrays.push(GridArray {
            name: "entropy".into(),
            values: GridValues::F32(s.entropy()),
        });
        arrays.push(GridArray {
            name: "cardinality".into(),
            values: GridValues::I32(s.cardinality()),
        });
        arrays.push(GridArray {
            name: "mode".into(),
            values: GridValues::I32(s.mode()),
        });
        GridExport {
            name: self.name.clone(),
            edges: [0, 1, 2].map(|a| self.grid.edges(a).to_vec()),
            spacing: self.grid.spacing(),
            arrays,
            legend: Legend::from_table(&self.formations),
            densities: self
                .formations
                .formations()
                .iter()
                .map(|f| f.density)
                .collect(),
        }
    }

    /// The ensemble's figures (see [`Stats`]).
    pub fn stats(&self) -> Stats {
        let s = &self.summary;
        let vol = cell_volumes(self);
        let total: f64 = vol.iter().sum();
        let h = s.entropy();
        let card = s.cardinality();
        let mean_entropy = h.iter().zip(&vol).map(|(h, v)| *h as f64 * v).sum::<f64>() / total;
        let max_entropy = h.iter().fold(0.0f64, |m, &x| m.max(x as f64));
        let uncertain_share = card
            .iter()
            .zip(&vol)
            .filter(|(c, _)| **c > 1)
            .map(|(_, v)| v)
            .sum::<f64>()
            / total;
        let most_uncertain = self
            .formations
            .formations()
            .iter()
            .enumerate()
            .map(|(f, fm)| {
                let p = s.probability(f);
                let var: f64 = p
                    .iter()
                    .zip(&vol)
                    .map(|(&p, v)| p as f64 * (1.0 - p as f64) * v)
                    .sum();
                (fm.name.clone(), var)
            })
            .filter(|(_, v)| *v > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        Stats {
            mean_entropy,
            max_entropy,
            uncertain_share,
            most_uncertain,
        }
    }
}

/// The layer (or row) whose centres are nearest `at`, else the middle.
fn nearest(centres: &[f64], at: Option<f64>) -> usize {
    match at {
        None => centres.len() / 2,
        Some(z) => (0..centres.len())
            .min_by(|&a, &b| (centres[a] - z).abs().total_cmp(&(centres[b] - z).abs()))
            .unwrap_or(0),
    }
}

/// A horizontal slice (`axis` 2) or a vertical x–z slice (`axis` 1) of
/// a cell array as a map on a regular plan grid; `None` for a
/// rectilinear grid (its pictures would need uneven pixels).
fn slice(e: &Ensemble, values: &[f32], axis: usize, at: Option<f64>) -> Option<(MapGrid, f64)> {
    let sp = e.grid.spacing()?;
    let [nx, ny, nz] = e.grid.cells();
    let cx = e.grid.centres(0);
    let other = e.grid.centres(if axis == 2 { 1 } else { 2 });
    let cut = e.grid.centres(axis);
    let k = nearest(&cut, at);
    let (rows, dv) = if axis == 2 { (ny, sp.y) } else { (nz, sp.z) };
    let grid = StationGrid::new([cx[0], other[0]], [sp.x, dv], [nx, rows]).ok()?;
    let mut v = Vec::with_capacity(nx * rows);
    for r in 0..rows {
        for i in 0..nx {
            let c = if axis == 2 {
                e.grid.index(i, r, k)
            } else {
                e.grid.index(i, k, r)
            };
            v.push(values[c] as f64);
        }
    }
    MapGrid::new(grid, v).ok().map(|m| (m, cut[k]))
}

fn gravity_tables(
    dir: &Path,
    e: &Ensemble,
    written: &mut Vec<PathBuf>,
) -> Result<(), EnsembleError> {
    let Some((mean, sd)) = e.summary.gravity_stats() else {
        return Ok(());
    };
    let csv = dir.join("gravity.csv");
    let mut s = String::from("x,y,z,gz_mean,gz_sd\n");
    for (i, p) in e.stations.iter().enumerate() {
        // `{}` prints the shortest representation that reads back exactly.
        let _ = writeln!(s, "{},{},{},{},{}", p.x, p.y, p.z, mean[i], sd[i]);
    }
    crate::atomic::write_bytes(&csv, s.as_bytes()).map_err(|x| ExportError::io(&csv, x))?;
    written.push(csv);
    let all = dir.join("gravity_realisations.csv");
    let mut s = String::from("realisation,station,gz\n");
    for (r, row) in e.summary.gravity() {
        for (i, g) in row.iter().enumerate() {
            let _ = writeln!(s, "{r},{i},{g}");
        }
    }
    crate::atomic::write_bytes(&all, s.as_bytes()).map_err(|x| ExportError::io(&all, x))?;
    written.push(all);
    let map = |values: &[f64]| match e.station_grid {
        Some(g) if g.len() == values.len() => MapGrid::new(g, values.to_vec()),
        _ => MapGrid::from_scattered(&e.stations, values, [64, 64]),
    };
    let n = e.summary.realisations();
    for (name, values, title) in [
        (
            "gz_mean.png",
            &mean,
            format!("Mean anomaly of {n} realisations"),
        ),
        (
            "gz_sd.png",
            &sd,
            format!("Standard deviation of {n} realisations"),
        ),
    ] {
        let path = dir.join(name);
        write_png(&path, &map(values)?, &title, "mGal", Palette::Sequential)?;
        written.push(path);
    }
    Ok(())
}

/// Writes every output of `e` into `dir` (created if needed) and returns
/// the files written: `probability.<ext>` per format (+ the legend),
/// `gravity.csv` (`x,y,z,gz_mean,gz_sd`), `gravity_realisations.csv`
/// (`realisation,station,gz`), `gz_mean.png`, `gz_sd.png`,
/// `entropy_map.png`, `entropy_section.png`. All or nothing: on failure
/// the files already written are removed. Nothing written depends on
/// timing, threads or ranks.
pub fn write_outputs(
    dir: &Path,
    e: &Ensemble,
    opts: &OutputOptions,
) -> Result<Vec<PathBuf>, EnsembleError> {
    std::fs::create_dir_all(dir).map_err(|x| ExportError::io(dir, x))?;
    let mut written = Vec::new();
    let result = (|| {
        let g = e.export();
        for f in &opts.formats {
            let path = dir.join(format!("probability.{}", f.extension()));
            for p in write_grid(&path, &g, *f)? {
                if !written.contains(&p) {
                    written.push(p);
                }
            }
        }
        gravity_tables(dir, e, &mut written)?;
        let h = e.summary.entropy();
        let pictures = [
            ("entropy_map.png", 2, opts.map_z, "z", "Y NORTHING (M)"),
            (
                "entropy_section.png",
                1,
                opts.section_y,
                "y",
                "Z ELEVATION (M)",
            ),
        ];
        for (name, axis, at, coord, vertical) in pictures {
            if let Some((m, c)) = slice(e, &h, axis, at) {
                let path = dir.join(name);
                let title = format!("Entropy, {coord} = {c:.0} m");
                let axes = ["X EASTING (M)", vertical];
                write_png_with_axes(&path, &m, &title, "bits", Palette::Sequential, axes)?;
                written.push(path);
            }
        }
        Ok::<(), EnsembleError>(())
    })();
    if let Err(err) = result {
        for p in &written {
            let _ = std::fs::remove_file(p);
        }
        return Err(err);
    }
    Ok(written)
}
