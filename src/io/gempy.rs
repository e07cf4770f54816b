//! GemPy CSV: surface points and orientations.
//!
//! Surface points: `X,Y,Z,formation`. Orientations:
//! `X,Y,Z,azimuth,dip,polarity,formation` or `X,Y,Z,G_x,G_y,G_z,formation`.
//! Column names are matched case-insensitively with GemPy's aliases
//! (`surface`/`formation`, `G_x`/`gradient_x`); `,`, `;` and tab separators
//! are sniffed from the header, and `;` files may use decimal commas.
//!
//! GemPy's surface points mark the *base* of their formation ("interface
//! points mark the bottom of a layer", GemPy docs), so a point of formation
//! F becomes a contact between F (above) and the next older formation in
//! the project's stratigraphic order.

use glam::DVec3;
use std::fmt::Write as _;
use std::path::Path;

use super::error::{CsvError, ReadError};
use super::table::{Col, Row, Table};
use crate::data::{
    Attitude, Contact, FormationTable, GeoData, Orientation, OrientationTarget, PointKind,
    PointObservation, Polarity, Provenance,
};

const X: &[&str] = &["X", "x"];
const Y: &[&str] = &["Y", "y"];
const Z: &[&str] = &["Z", "z"];
const FORMATION: &[&str] = &["formation", "surface", "formations", "surfaces"];
const AZIMUTH: &[&str] = &["azimuth", "azimuths", "dip_direction", "dipdir"];
const DIP: &[&str] = &["dip", "dips"];
const POLARITY: &[&str] = &["polarity"];
const GX: &[&str] = &["G_x", "gradient_x", "gx"];
const GY: &[&str] = &["G_y", "gradient_y", "gy"];
const GZ: &[&str] = &["G_z", "gradient_z", "gz"];

/// What a GemPy CSV holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GempyKind {
    /// Surface points.
    SurfacePoints,
    /// Orientations.
    Orientations,
}

/// Reads a GemPy CSV file, detecting from its header whether it holds
/// surface points or orientations.
pub fn read_gempy(path: &Path, formations: &FormationTable) -> Result<GeoData, ReadError> {
    let text = super::error::read_text(path)?;
    Ok(read_gempy_str(
        &path.display().to_string(),
        &text,
        formations,
    )?)
}

/// Reads GemPy CSV text; `file` names it in provenance and errors.
///
/// ```
/// use terrane::data::{Formation, FormationTable, PointKind};
/// use terrane::io::gempy::read_gempy_str;
/// let mut t = FormationTable::new();
/// let top = t.insert(Formation::new("Sand").with_age(1)).unwrap();
/// let base = t.insert(Formation::new("Basement").with_age(2)).unwrap();
/// let d = read_gempy_str("p.csv", "X;Y;Z;surface\n1,5;2;3;Sand\n", &t).unwrap();
/// assert_eq!(d.points[0].position.x, 1.5);
/// assert!(matches!(d.points[0].kind, PointKind::Contact(c) if c.above == top && c.below == base));
/// ```
pub fn read_gempy_str(
    file: &str,
    text: &str,
    formations: &FormationTable,
) -> Result<GeoData, CsvError> {
    let table = Table::parse(file, text, "X,Y,Z,formation")?;
    let orientation = table.optional("azimuth", AZIMUTH).is_some()
        || table.optional("dip", DIP).is_some()
        || table.optional("G_x", GX).is_some();
    let mut data = GeoData {
        formations: formations.clone(),
        ..GeoData::default()
    };
    let (x, y, z) = (
        table.required("X", X)?,
        table.required("Y", Y)?,
        table.required("Z", Z)?,
    );
    let fcol = table.required("formation", FORMATION)?;
    if orientation {
        let gradient = table.optional("G_x", GX).is_some();
        let cols = if gradient {
            OrientationCols::Gradient(
                table.required("G_x", GX)?,
                table.required("G_y", GY)?,
                table.required("G_z", GZ)?,
            )
        } else {
            OrientationCols::Angles(
                table.required("azimuth", AZIMUTH)?,
                table.required("dip", DIP)?,
            )
        };
        let pcol = table.optional("polarity", POLARITY);
        for row in &table.rows {
            let position = point(&table, row, x, y, z)?;
            let formation = resolve(&table, row, fcol, formations)?;
            let polarity = match table.opt_num(row, pcol, false)? {
                // GemPy defaults a missing polarity to 1.
                None => Polarity::Normal,
                Some(v) => Polarity::from_f64(v)
                    .map_err(|e| table.value_err(row, pcol.expect("present"), e))?,
            };
            let attitude = match cols {
                OrientationCols::Angles(az, dip) => {
                    let (a, d) = (table.num(row, az)?, table.num(row, dip)?);
                    crate::data::check_azimuth(a).map_err(|e| table.value_err(row, az, e))?;
                    Attitude::from_dip_direction(d, a, polarity)
                        .map_err(|e| table.value_err(row, dip, e))?
                }
                OrientationCols::Gradient(gx, gy, gz) => {
                    let g = DVec3::new(
                        table.num(row, gx)?,
                        table.num(row, gy)?,
                        table.num(row, gz)?,
                    );
                    // A GemPy gradient already includes the polarity
                    // (G = polarity · n); the polarity column GemPy writes
                    // beside it is checked above but not applied again.
                    Attitude::from_gradient(g).map_err(|e| table.value_err(row, gx, e))?
                }
            };
            data.orientations.push(Orientation {
                position,
                attitude,
                target: OrientationTarget::Formation(formation),
                provenance: Provenance::line(file, row.line),
            });
        }
    } else {
        for row in &table.rows {
            let position = point(&table, row, x, y, z)?;
            let above = resolve(&table, row, fcol, formations)?;
            let below =
                formations
                    .older_neighbour(above)
                    .ok_or_else(|| CsvError::NoFormationBelow {
                        file: file.to_string(),
                        line: row.line,
                        field: fcol.name.to_string(),
                        formation: table.cell(row, fcol).to_string(),
                    })?;
            let contact = Contact::checked(above, below, table.cell(row, fcol))
                .map_err(|e| table.value_err(row, fcol, e))?;
            data.points.push(PointObservation {
                position,
                kind: PointKind::Contact(contact),
                provenance: Provenance::line(file, row.line),
            });
        }
    }
    Ok(data)
}

#[derive(Clone, Copy)]
enum OrientationCols {
    Angles(Col, Col),
    Gradient(Col, Col, Col),
}

pub(crate) fn point(t: &Table, row: &Row, x: Col, y: Col, z: Col) -> Result<DVec3, CsvError> {
    Ok(DVec3::new(t.num(row, x)?, t.num(row, y)?, t.num(row, z)?))
}

pub(crate) fn resolve(
    t: &Table,
    row: &Row,
    col: Col,
    formations: &FormationTable,
) -> Result<crate::data::FormationId, CsvError> {
    let name = t.text(row, col)?;
    formations
        .resolve(name)
        .map_err(|e| t.value_err(row, col, e))
}

/// Which orientation columns the writer emits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OrientationColumns {
    /// `G_x,G_y,G_z` (the younging vector): exact up to one rounding.
    #[default]
    Gradient,
    /// `azimuth,dip,polarity`, as field geologists read them.
    Angles,
}

/// Errors of the GemPy writer.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GempyWriteError {
    /// GemPy surface points can only express the contact of a formation with
    /// the next older one.
    #[error("point {index} ({provenance}) lies on a contact between formations that are not stratigraphic neighbours; GemPy surface points cannot express it")]
    NotNeighbours {
        /// Index in `GeoData::points`.
        index: usize,
        /// Where the point came from.
        provenance: String,
    },
    /// An orientation of a fault plane: GemPy names faults as surfaces but
    /// terrane keeps them apart from formations.
    #[error("orientation {index} ({provenance}) is of a fault; write faults as GOCAD surfaces")]
    FaultOrientation {
        /// Index in `GeoData::orientations`.
        index: usize,
        /// Where it came from.
        provenance: String,
    },
}

/// Writes the contact points of `data` as a GemPy surface-points CSV.
/// Points inside a formation or on a fault are not GemPy surface points and
/// are skipped. Coordinates are printed in Rust's shortest round-trip
/// form, so reading the file back gives the same doubles.
///
/// ```
/// use terrane::data::{Contact, Formation, FormationTable, GeoData, PointKind, PointObservation, Provenance};
/// use terrane::io::gempy::{read_gempy_str, write_gempy_points};
/// let mut t = FormationTable::new();
/// let a = t.insert(Formation::new("A").with_age(1)).unwrap();
/// let b = t.insert(Formation::new("B").with_age(2)).unwrap();
/// let mut d = GeoData { formations: t.clone(), ..GeoData::default() };
/// d.points.push(PointObservation { position: glam::DVec3::new(0.1, 0.2, 0.3),
///     kind: PointKind::Contact(Contact::new(a, b).unwrap()), provenance: Provenance::line("x", 1) });
/// let csv = write_gempy_points(&d).unwrap();
/// let back = read_gempy_str("back.csv", &csv, &t).unwrap();
/// assert_eq!(back.points[0].position, d.points[0].position);
/// ```
pub fn write_gempy_points(data: &GeoData) -> Result<String, GempyWriteError> {
    let mut out = String::from("X,Y,Z,formation\n");
    for (index, p) in data.points.iter().enumerate() {
        let PointKind::Contact(c) = &p.kind else {
            continue;
        };
        let name = if data.formations.older_neighbour(c.above) == Some(c.below) {
            c.above
        } else if data.formations.older_neighbour(c.below) == Some(c.above) {
            // The contact was recorded with its sides swapped (a trace seen
            // from the other side): GemPy still names it by the upper unit.
            c.below
        } else {
            return Err(GempyWriteError::NotNeighbours {
                index,
                provenance: p.provenance.to_string(),
            });
        };
        let f = &data.formations.get(name).expect("id from table").name;
        let _ = writeln!(
            out,
            "{},{},{},{}",
            p.position.x,
            p.position.y,
            p.position.z,
            csv_field(f)
        );
    }
    Ok(out)
}

/// Writes the formation orientations of `data` as a GemPy orientations CSV.
pub fn write_gempy_orientations(
    data: &GeoData,
    columns: OrientationColumns,
) -> Result<String, GempyWriteError> {
    let mut out = String::from(match columns {
        OrientationColumns::Gradient => "X,Y,Z,G_x,G_y,G_z,formation\n",
        OrientationColumns::Angles => "X,Y,Z,azimuth,dip,polarity,formation\n",
    });
    for (index, o) in data.orientations.iter().enumerate() {
        let OrientationTarget::Formation(f) = o.target else {
            return Err(GempyWriteError::FaultOrientation {
                index,
                provenance: o.provenance.to_string(),
            });
        };
        let name = &data.formations.get(f).expect("id from table").name;
        let p = o.position;
        let _ = match columns {
            OrientationColumns::Gradient => {
                let g = o.attitude.younging();
                writeln!(
                    out,
                    "{},{},{},{},{},{},{}",
                    p.x,
                    p.y,
                    p.z,
                    g.x,
                    g.y,
                    g.z,
                    csv_field(name)
                )
            }
            OrientationColumns::Angles => writeln!(
                out,
                "{},{},{},{},{},{},{}",
                p.x,
                p.y,
                p.z,
                o.attitude.dip_direction(),
                o.attitude.dip(),
                o.attitude.polarity.sign(),
                csv_field(name)
            ),
        };
    }
    Ok(out)
}

/// Quotes a field when it holds a separator or a quote.
pub(crate) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', ';', '\n', '\r']) || s.trim() != s {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
