//! LoopStructural CSV: `X,Y,Z,feature_name,val,nx,ny,nz` with the optional
//! `gx,gy,gz` (gradient direction), `tx,ty,tz` (tangent), `strike,dip`
//! (right-hand rule), `polarity`, `interface` columns and the leading index
//! column pandas writes. Missing values are empty cells or `NaN`, as pandas
//! writes them.
//!
//! A row's `val` is a value of the feature's scalar field. LoopStructural
//! draws formation boundaries as isovalues of that field; the project maps
//! them back with [`LoopConfig::horizons`]: the value on the *base* of each
//! formation (the convention GemPy uses for its surface points too). A `val`
//! equal to a horizon is a contact point; a `val` between two consecutive
//! horizons is a point inside the formation between them.

use glam::DVec3;
use std::path::Path;

use super::error::{CsvError, ReadError};
use super::gempy::point;
use super::table::{Col, Row, Table};
use crate::data::{
    Attitude, Contact, FormationId, FormationTable, GeoData, Orientation, OrientationTarget,
    PointKind, PointObservation, Polarity, Provenance, Tangent, ValueError,
};

/// How LoopStructural features and values map to the formation table.
///
/// ```
/// use terrane::data::{Formation, FormationTable};
/// use terrane::io::loopstructural::LoopConfig;
/// let mut t = FormationTable::new();
/// let a = t.insert(Formation::new("A").with_age(1)).unwrap();
/// let b = t.insert(Formation::new("B").with_age(2)).unwrap();
/// let cfg = LoopConfig { horizons: vec![(a, 10.0)], ..LoopConfig::default() };
/// assert!(cfg.validate(&t).is_ok());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct LoopConfig {
    /// The stratigraphic feature; `None` takes every feature that is not a
    /// fault as stratigraphy.
    pub feature: Option<String>,
    /// Scalar value on the base of each listed formation.
    pub horizons: Vec<(FormationId, f64)>,
    /// Features that are faults.
    pub faults: Vec<String>,
    /// `interface` ids, each naming the formation whose base it is.
    pub interfaces: Vec<(i64, FormationId)>,
    /// True when the scalar field grows toward younger rock (LoopStructural's
    /// default stratigraphic column).
    pub increasing_up: bool,
}

impl Default for LoopConfig {
    fn default() -> LoopConfig {
        LoopConfig {
            feature: None,
            horizons: Vec::new(),
            faults: Vec::new(),
            interfaces: Vec::new(),
            increasing_up: true,
        }
    }
}

/// One horizon: the contact at scalar value `value` (already negated when
/// the field grows downward, so larger is always younger).
#[derive(Clone, Copy, Debug)]
struct Horizon {
    value: f64,
    contact: Contact,
}

impl LoopConfig {
    /// Checks that every horizon's formation has an older neighbour and that
    /// values are strictly monotonic in stratigraphic order. Returns a
    /// message naming the offending formation.
    pub fn validate(&self, formations: &FormationTable) -> Result<(), String> {
        self.sorted_horizons(formations).map(|_| ())
    }

    fn sorted_horizons(&self, formations: &FormationTable) -> Result<Vec<Horizon>, String> {
        let order = formations.stratigraphic_order();
        let mut hs = Vec::new();
        for &(f, v) in &self.horizons {
            let name = formations
                .get(f)
                .map(|x| x.name.clone())
                .unwrap_or_default();
            if !v.is_finite() {
                return Err(format!("horizon of `{name}` is not a finite number"));
            }
            let below = formations.older_neighbour(f).ok_or_else(|| {
                format!("`{name}` is the oldest formation: its base has no formation below")
            })?;
            let rank = order.iter().position(|&o| o == f).unwrap_or(usize::MAX);
            let value = if self.increasing_up { v } else { -v };
            hs.push((
                rank,
                Horizon {
                    value,
                    contact: Contact { above: f, below },
                },
                name,
            ));
        }
        hs.sort_by_key(|h| h.0);
        for w in hs.windows(2) {
            if w[0].1.value <= w[1].1.value {
                return Err(format!(
                    "horizon values must {} with age, but `{}` (younger) and `{}` (older) do not; check `increasing`",
                    if self.increasing_up { "decrease" } else { "increase" },
                    w[0].2,
                    w[1].2
                ));
            }
        }
        Ok(hs.into_iter().map(|h| h.1).collect())
    }
}

/// Maps a scalar value to a point kind. Horizons are sorted youngest first
/// with strictly decreasing values.
fn classify(value: f64, hs: &[Horizon], formations: &FormationTable) -> Option<PointKind> {
    // Values written by LoopStructural are round-tripped through text;
    // a relative tolerance avoids missing `10.000000000000002`.
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
    for h in hs {
        if near(value, h.value) {
            return Some(PointKind::Contact(h.contact));
        }
    }
    let first = hs.first()?;
    if value > first.value {
        // Above the youngest declared base: inside that formation only if
        // nothing younger could hold the value.
        let f = first.contact.above;
        return match formations.younger_neighbour(f) {
            Some(y)
                if formations.get(y).map(|x| x.kind)
                    == Some(crate::data::FormationKind::Formation) =>
            {
                None
            }
            _ => Some(PointKind::Inside(f)),
        };
    }
    for w in hs.windows(2) {
        if value < w[0].value && value > w[1].value {
            // Between two bases: the unit directly below the upper one,
            // provided it is the one whose base is the lower horizon.
            return (w[0].contact.below == w[1].contact.above)
                .then_some(PointKind::Inside(w[0].contact.below));
        }
    }
    let last = hs.last()?;
    let below = last.contact.below;
    formations
        .older_neighbour(below)
        .is_none()
        .then_some(PointKind::Inside(below))
}

/// Reads a LoopStructural CSV file.
pub fn read_loopstructural(
    path: &Path,
    formations: &FormationTable,
    config: &LoopConfig,
) -> Result<GeoData, ReadError> {
    let text = super::error::read_text(path)?;
    Ok(read_loopstructural_str(
        &path.display().to_string(),
        &text,
        formations,
        config,
    )?)
}

struct Vec3Cols(Option<(Col, Col, Col)>);

impl Vec3Cols {
    fn find(
        t: &Table,
        names: [&'static str; 3],
        aliases: [&[&str]; 3],
    ) -> Result<Vec3Cols, CsvError> {
        if t.optional(names[0], aliases[0]).is_none() {
            return Ok(Vec3Cols(None));
        }
        Ok(Vec3Cols(Some((
            t.required(names[0], aliases[0])?,
            t.required(names[1], aliases[1])?,
            t.required(names[2], aliases[2])?,
        ))))
    }

    /// The vector of a row: `None` when all three cells are empty/NaN.
    fn get(&self, t: &Table, row: &Row) -> Result<Option<(DVec3, Col)>, CsvError> {
        let Some((a, b, c)) = self.0 else {
            return Ok(None);
        };
        let v = [
            t.opt_num(row, Some(a), true)?,
            t.opt_num(row, Some(b), true)?,
            t.opt_num(row, Some(c), true)?,
        ];
        match v {
            [None, None, None] => Ok(None),
            [Some(x), Some(y), Some(z)] => Ok(Some((DVec3::new(x, y, z), a))),
            _ => {
                let missing = [a, b, c][v.iter().position(Option::is_none).expect("one is none")];
                Err(CsvError::MissingValue {
                    file: t.file.clone(),
                    line: row.line,
                    field: missing.name.to_string(),
                })
            }
        }
    }
}

/// Reads LoopStructural CSV text.
///
/// ```
/// use terrane::data::{Formation, FormationTable, PointKind};
/// use terrane::io::loopstructural::{read_loopstructural_str, LoopConfig};
/// let mut t = FormationTable::new();
/// let a = t.insert(Formation::new("A").with_age(1)).unwrap();
/// let b = t.insert(Formation::new("B").with_age(2)).unwrap();
/// let cfg = LoopConfig { horizons: vec![(a, 0.0)], ..LoopConfig::default() };
/// let csv = ",X,Y,Z,feature_name,val,nx,ny,nz\n0,1,2,3,strati,0,,,\n1,1,2,3,strati,-5,,,\n";
/// let d = read_loopstructural_str("l.csv", csv, &t, &cfg).unwrap();
/// assert!(matches!(d.points[0].kind, PointKind::Contact(_)));
/// assert_eq!(d.points[1].kind, PointKind::Inside(b));
/// ```
pub fn read_loopstructural_str(
    file: &str,
    text: &str,
    formations: &FormationTable,
    config: &LoopConfig,
) -> Result<GeoData, CsvError> {
    let table = Table::parse(file, text, "X,Y,Z,feature_name,val,nx,ny,nz")?;
    let horizons = config
        .sorted_horizons(formations)
        .map_err(|m| CsvError::Malformed {
            file: file.to_string(),
            line: table.header_line,
            message: format!("LoopStructural horizons: {m}"),
        })?;
    let (x, y, z) = (
        table.required("X", &["X", "x"])?,
        table.required("Y", &["Y", "y"])?,
        table.required("Z", &["Z", "z"])?,
    );
    let feature = table.required("feature_name", &["feature_name", "feature"])?;
    let val = table.optional("val", &["val", "value"]);
    let interface = table.optional("interface", &["interface"]);
    let normal = Vec3Cols::find(&table, ["nx", "ny", "nz"], [&["nx"], &["ny"], &["nz"]])?;
    let gradient = Vec3Cols::find(&table, ["gx", "gy", "gz"], [&["gx"], &["gy"], &["gz"]])?;
    let tangent = Vec3Cols::find(&table, ["tx", "ty", "tz"], [&["tx"], &["ty"], &["tz"]])?;
    let strike = table.optional("strike", &["strike"]);
    let dip = match strike {
        Some(_) => Some(table.required("dip", &["dip"])?),
        None => None,
    };
    let polarity = table.optional("polarity", &["polarity"]);
    if val.is_none()
        && interface.is_none()
        && normal.0.is_none()
        && gradient.0.is_none()
        && tangent.0.is_none()
        && strike.is_none()
    {
        return Err(CsvError::MissingColumn {
            file: file.to_string(),
            line: table.header_line,
            field: "val".to_string(),
            accepted: "val, interface, nx/ny/nz, gx/gy/gz, tx/ty/tz or strike/dip".to_string(),
        });
    }

    let mut data = GeoData {
        formations: formations.clone(),
        ..GeoData::default()
    };
    let declared = || {
        let parts: Vec<String> = horizons
            .iter()
            .map(|h| {
                let v = if config.increasing_up {
                    h.value
                } else {
                    -h.value
                };
                format!(
                    "base of {} = {v}",
                    formations
                        .get(h.contact.above)
                        .map(|f| f.name.as_str())
                        .unwrap_or("?")
                )
            })
            .collect();
        if parts.is_empty() {
            "none".to_string()
        } else {
            parts.join(", ")
        }
    };
    for row in &table.rows {
        let position = point(&table, row, x, y, z)?;
        let name = table.text(row, feature)?.to_string();
        let is_fault = config.faults.contains(&name);
        if !is_fault && config.feature.as_ref().is_some_and(|f| *f != name) {
            return Err(CsvError::UnknownFeature {
                file: file.to_string(),
                line: row.line,
                field: feature.name.to_string(),
                feature: name,
            });
        }
        let prov = Provenance {
            object: Some(name.clone()),
            ..Provenance::line(file, row.line)
        };
        let pol = match table.opt_num(row, polarity, true)? {
            None => Polarity::Normal,
            Some(v) => Polarity::from_f64(v)
                .map_err(|e| table.value_err(row, polarity.expect("present"), e))?,
        };
        let mut used = false;

        if let Some(v) = table.opt_num(row, val, true)? {
            used = true;
            let kind = if is_fault {
                PointKind::Fault(name.clone())
            } else {
                let key = if config.increasing_up { v } else { -v };
                classify(key, &horizons, formations).ok_or_else(|| CsvError::UnmappedValue {
                    file: file.to_string(),
                    line: row.line,
                    field: "val".to_string(),
                    feature: name.clone(),
                    value: v,
                    declared: declared(),
                })?
            };
            data.points.push(PointObservation {
                position,
                kind,
                provenance: prov.clone(),
            });
        } else if let Some(i) = table.opt_num(row, interface, true)? {
            used = true;
            let icol = interface.expect("present");
            let kind = if is_fault {
                PointKind::Fault(name.clone())
            } else {
                let f = config
                    .interfaces
                    .iter()
                    .find(|(id, _)| *id as f64 == i)
                    .map(|&(_, f)| f)
                    .ok_or_else(|| CsvError::UnmappedValue {
                        file: file.to_string(),
                        line: row.line,
                        field: icol.name.to_string(),
                        feature: name.clone(),
                        value: i,
                        declared: "no `interfaces` entry for this id".to_string(),
                    })?;
                let below =
                    formations
                        .older_neighbour(f)
                        .ok_or_else(|| CsvError::NoFormationBelow {
                            file: file.to_string(),
                            line: row.line,
                            field: icol.name.to_string(),
                            formation: formations
                                .get(f)
                                .map(|x| x.name.clone())
                                .unwrap_or_default(),
                        })?;
                PointKind::Contact(Contact { above: f, below })
            };
            data.points.push(PointObservation {
                position,
                kind,
                provenance: prov.clone(),
            });
        }

        let target = if is_fault {
            OrientationTarget::Fault(name.clone())
        } else {
            OrientationTarget::Series(name.clone())
        };
        let mut attitudes: Vec<Attitude> = Vec::new();
        for cols in [&normal, &gradient] {
            if let Some((g, col)) = cols.get(&table, row)? {
                attitudes.push(
                    Attitude::from_gradient_polarity(g, pol)
                        .map_err(|e| table.value_err(row, col, e))?,
                );
            }
        }
        if let (Some(sc), Some(dc)) = (strike, dip) {
            match (
                table.opt_num(row, Some(sc), true)?,
                table.opt_num(row, Some(dc), true)?,
            ) {
                (None, None) => {}
                (Some(s), Some(d)) => {
                    attitudes.push(Attitude::from_strike_rhr(d, s, pol).map_err(|e| {
                        let col = if matches!(e, ValueError::AzimuthOutOfRange(_)) {
                            sc
                        } else {
                            dc
                        };
                        table.value_err(row, col, e)
                    })?)
                }
                (None, Some(_)) => {
                    return Err(CsvError::MissingValue {
                        file: file.to_string(),
                        line: row.line,
                        field: sc.name.to_string(),
                    })
                }
                (Some(_), None) => {
                    return Err(CsvError::MissingValue {
                        file: file.to_string(),
                        line: row.line,
                        field: dc.name.to_string(),
                    })
                }
            }
        }
        // A row that gives both a normal and a gradient describes one
        // measurement twice; keep the first so counts reflect field data.
        if let Some(attitude) = attitudes.first() {
            used = true;
            data.orientations.push(Orientation {
                position,
                attitude: *attitude,
                target: target.clone(),
                provenance: prov.clone(),
            });
        }
        if let Some((t, col)) = tangent.get(&table, row)? {
            used = true;
            let len = t.length();
            if len == 0.0 {
                return Err(table.value_err(row, col, ValueError::ZeroVector));
            }
            data.tangents.push(Tangent {
                position,
                direction: t / len,
                target,
                provenance: prov,
            });
        }
        if !used {
            return Err(CsvError::EmptyRow {
                file: file.to_string(),
                line: row.line,
            });
        }
    }
    Ok(data)
}
