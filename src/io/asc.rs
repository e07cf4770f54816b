//! ESRI ASCII grids (`.asc`): a DEM or a horizon given on a regular grid.
//!
//! The header gives `ncols`, `nrows`, `xllcorner`/`xllcenter`,
//! `yllcorner`/`yllcenter`, `cellsize` (or `dx`, `dy`) and optionally
//! `NODATA_value`; values follow row by row from the north. Nodes sit at
//! cell centres. [`Grid::triangulate`] turns the valid nodes into a
//! height-field surface, which [`crate::decimate`] then thins to a vertical
//! tolerance.

use glam::DVec3;
use std::path::Path;

use super::error::{GridError, ReadError};
use crate::data::{TriSurface, ValueError};

/// A regular grid of elevations.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Columns (x).
    pub ncols: usize,
    /// Rows (y).
    pub nrows: usize,
    /// Position of the south-west node (a cell centre).
    pub origin: [f64; 2],
    /// Node spacing in x and y.
    pub spacing: [f64; 2],
    /// Values row-major from the *south* row; `None` for NODATA.
    pub values: Vec<Option<f64>>,
}

/// Reads an ESRI ASCII grid file.
pub fn read_asc(path: &Path) -> Result<Grid, ReadError> {
    let text = super::error::read_text(path)?;
    Ok(read_asc_str(&path.display().to_string(), &text)?)
}

/// Reads ESRI ASCII grid text.
///
/// ```
/// use terrane::io::asc::read_asc_str;
/// let g = read_asc_str("g.asc", "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n1 2\n3 4\n").unwrap();
/// assert_eq!(g.node(0, 0).unwrap().z, 3.0); // south-west node: last row of the file
/// assert_eq!(g.node(0, 0).unwrap().x, 5.0); // cell centre
/// assert_eq!(g.triangulate().unwrap().triangles.len(), 2);
/// ```
pub fn read_asc_str(file: &str, text: &str) -> Result<Grid, GridError> {
    let mut header: Vec<(String, f64, u64)> = Vec::new();
    let mut values: Vec<(f64, u64)> = Vec::new();
    let mut in_data = false;
    let mut last_line = 0;
    let bad = |line: u64, field: &str, text: &str| GridError::BadNumber {
        file: file.to_string(),
        line,
        field: field.to_string(),
        text: text.chars().take(40).collect(),
    };
    for (i, raw) in text.lines().enumerate() {
        let line = i as u64 + 1;
        let l = raw.trim();
        if l.is_empty() {
            continue;
        }
        last_line = line;
        let mut toks = l.split_whitespace();
        let first = toks.next().unwrap_or("");
        let starts_alpha = first
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() && !first.eq_ignore_ascii_case("nan"));
        if !in_data && starts_alpha {
            let key = first.to_ascii_lowercase();
            let v = toks.next().ok_or_else(|| bad(line, &key, ""))?;
            let n: f64 = v.parse().map_err(|_| bad(line, &key, v))?;
            if !n.is_finite() {
                return Err(GridError::Value {
                    file: file.to_string(),
                    line,
                    field: key,
                    source: ValueError::NotFinite,
                });
            }
            header.push((key, n, line));
            continue;
        }
        in_data = true;
        for (k, t) in l.split_whitespace().enumerate() {
            let v: f64 = t
                .parse()
                .map_err(|_| bad(line, &format!("value {}", k + 1), t))?;
            values.push((v, line));
        }
    }
    if header.is_empty() && values.is_empty() {
        return Err(GridError::Empty {
            file: file.to_string(),
        });
    }
    let data_line = values.first().map(|v| v.1).unwrap_or(last_line + 1);
    let get = |keys: &[&str]| header.iter().find(|h| keys.contains(&h.0.as_str()));
    let need = |keys: &[&str]| {
        get(keys).ok_or_else(|| GridError::MissingHeader {
            file: file.to_string(),
            line: data_line,
            field: keys[0].to_string(),
        })
    };
    let count = |keys: &[&str]| -> Result<usize, GridError> {
        let h = need(keys)?;
        if h.1 >= 1.0 && h.1.fract() == 0.0 && h.1 <= 1e8 {
            Ok(h.1 as usize)
        } else {
            Err(GridError::Value {
                file: file.to_string(),
                line: h.2,
                field: h.0.clone(),
                source: ValueError::NotPositive(h.1),
            })
        }
    };
    let ncols = count(&["ncols"])?;
    let nrows = count(&["nrows"])?;
    let positive = |h: &(String, f64, u64)| -> Result<f64, GridError> {
        if h.1 > 0.0 {
            Ok(h.1)
        } else {
            Err(GridError::Value {
                file: file.to_string(),
                line: h.2,
                field: h.0.clone(),
                source: ValueError::NotPositive(h.1),
            })
        }
    };
    let spacing = match get(&["cellsize"]) {
        Some(c) => {
            let c = positive(c)?;
            [c, c]
        }
        None => {
            let dx = positive(need(&["cellsize", "dx"])?)?;
            let dy = positive(need(&["cellsize", "dy"])?)?;
            [dx, dy]
        }
    };
    // Corner registration puts nodes half a cell in from the corner.
    let origin_of = |corner: &str, center: &str, d: f64| -> Result<f64, GridError> {
        if let Some(h) = get(&[center]) {
            Ok(h.1)
        } else {
            Ok(need(&[corner, center])?.1 + d / 2.0)
        }
    };
    let origin = [
        origin_of("xllcorner", "xllcenter", spacing[0])?,
        origin_of("yllcorner", "yllcenter", spacing[1])?,
    ];
    let nodata = get(&["nodata_value"]).map(|h| h.1);
    let expected = ncols * nrows;
    if values.len() != expected {
        return Err(GridError::WrongCount {
            file: file.to_string(),
            line: values.last().map(|v| v.1).unwrap_or(data_line),
            field: "ncols × nrows".to_string(),
            expected,
            found: values.len(),
        });
    }
    let mut grid_values = vec![None; expected];
    for (k, &(v, line)) in values.iter().enumerate() {
        let (row_from_north, col) = (k / ncols, k % ncols);
        let row = nrows - 1 - row_from_north;
        if nodata == Some(v) {
            continue;
        }
        if !v.is_finite() {
            return Err(GridError::Value {
                file: file.to_string(),
                line,
                field: format!("row {} col {}", row_from_north + 1, col + 1),
                source: ValueError::NotFinite,
            });
        }
        grid_values[row * ncols + col] = Some(v);
    }
    Ok(Grid {
        ncols,
        nrows,
        origin,
        spacing,
        values: grid_values,
    })
}

impl Grid {
    /// The node in column `i` (from the west) and row `j` (from the south);
    /// `None` for NODATA or out of range.
    pub fn node(&self, i: usize, j: usize) -> Option<DVec3> {
        if i >= self.ncols || j >= self.nrows {
            return None;
        }
        let z = self.values[j * self.ncols + i]?;
        Some(DVec3::new(
            self.origin[0] + i as f64 * self.spacing[0],
            self.origin[1] + j as f64 * self.spacing[1],
            z,
        ))
    }

    /// Every valid node.
    pub fn nodes(&self) -> Vec<DVec3> {
        (0..self.nrows)
            .flat_map(|j| (0..self.ncols).filter_map(move |i| self.node(i, j)))
            .collect()
    }

    /// Triangulates the valid nodes: each cell of four valid nodes gives two
    /// triangles, a cell with one NODATA corner gives the one triangle of
    /// the other three. Triangles are counter-clockwise seen from above, so
    /// the surface is a height field with upward normals. `None` when no
    /// triangle can be formed.
    pub fn triangulate(&self) -> Option<TriSurface> {
        let mut index = vec![u32::MAX; self.values.len()];
        let mut vertices = Vec::new();
        for j in 0..self.nrows {
            for i in 0..self.ncols {
                if let Some(p) = self.node(i, j) {
                    index[j * self.ncols + i] = vertices.len() as u32;
                    vertices.push(p);
                }
            }
        }
        let mut triangles = Vec::new();
        for j in 0..self.nrows.saturating_sub(1) {
            for i in 0..self.ncols.saturating_sub(1) {
                // Counter-clockwise corners: SW, SE, NE, NW.
                let q = [
                    index[j * self.ncols + i],
                    index[j * self.ncols + i + 1],
                    index[(j + 1) * self.ncols + i + 1],
                    index[(j + 1) * self.ncols + i],
                ];
                let valid: Vec<u32> = q.iter().copied().filter(|&v| v != u32::MAX).collect();
                match valid.len() {
                    4 => {
                        triangles.push([q[0], q[1], q[2]]);
                        triangles.push([q[0], q[2], q[3]]);
                    }
                    3 => triangles.push([valid[0], valid[1], valid[2]]),
                    _ => {}
                }
            }
        }
        if triangles.is_empty() {
            return None;
        }
        // Drop nodes no triangle uses (isolated valid nodes amid NODATA).
        let mut used = vec![false; vertices.len()];
        for t in &triangles {
            for &v in t {
                used[v as usize] = true;
            }
        }
        let mut remap = vec![u32::MAX; vertices.len()];
        let mut kept = Vec::new();
        for (k, v) in vertices.iter().enumerate() {
            if used[k] {
                remap[k] = kept.len() as u32;
                kept.push(*v);
            }
        }
        for t in &mut triangles {
            for v in t.iter_mut() {
                *v = remap[*v as usize];
            }
        }
        Some(TriSurface {
            vertices: kept,
            triangles,
        })
    }
}
