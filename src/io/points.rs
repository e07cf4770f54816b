//! Query points: a CSV with columns `x,y,z` and an optional `id` (`name`,
//! `point`, `station`, `sample`), for point location and other queries.
//! Other columns are kept as text so a result table can carry them along.

use glam::DVec3;
use std::path::Path;

use super::error::{read_text, CsvError, ReadError};
use super::table::Table;

/// Points read from a CSV file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointTable {
    /// The file, as named in messages.
    pub file: String,
    /// Positions (m, world coordinates).
    pub points: Vec<DVec3>,
    /// The 1-based line of each point in the file.
    pub lines: Vec<u64>,
    /// The id of each point (the `id` column, else the line number).
    pub ids: Vec<String>,
}

/// Reads a point CSV file (comma, semicolon or tab separated; `#` starts a
/// comment line).
pub fn read_points(path: &Path) -> Result<PointTable, ReadError> {
    let text = read_text(path)?;
    Ok(read_points_str(&path.display().to_string(), &text)?)
}

/// [`read_points`] on text already in memory; `file` names it in errors.
///
/// ```
/// use terrane::io::points::read_points_str;
/// let t = read_points_str("q.csv", "id,x,y,z\nA,1,2,3\nB,4,5,6\n").unwrap();
/// assert_eq!(t.ids, ["A", "B"]);
/// assert_eq!(t.points[1].to_array(), [4.0, 5.0, 6.0]);
/// let e = read_points_str("q.csv", "x,y,z\n1,2,x\n").unwrap_err();
/// assert!(e.to_string().starts_with("q.csv:2: "), "{e}");
/// ```
pub fn read_points_str(file: &str, text: &str) -> Result<PointTable, CsvError> {
    let t = Table::parse(file, text, "id,x,y,z")?;
    let x = t.required("x", &["x", "east", "easting", "xcoord"])?;
    let y = t.required("y", &["y", "north", "northing", "ycoord"])?;
    let z = t.required("z", &["z", "elevation", "elev", "zcoord", "depth_z"])?;
    let id = t.optional("id", &["id", "name", "point", "station", "sample"]);
    let mut out = PointTable {
        file: file.to_string(),
        ..PointTable::default()
    };
    for row in &t.rows {
        out.points
            .push(DVec3::new(t.num(row, x)?, t.num(row, y)?, t.num(row, z)?));
        out.lines.push(row.line);
        out.ids.push(match id {
            Some(c) => t.cell(row, c).to_string(),
            None => row.line.to_string(),
        });
    }
    Ok(out)
}
