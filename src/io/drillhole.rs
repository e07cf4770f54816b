//! Drill holes from three CSV files — collars `hole_id,x,y,z`, surveys
//! `hole_id,depth,azimuth,dip` and lithology intervals
//! `hole_id,from,to,formation` — desurveyed by minimum curvature.
//!
//! Survey dips follow the core-logging convention: degrees from horizontal,
//! negative downward (-90 is a vertical hole). A hole without survey rows is
//! vertical.

use glam::DVec3;
use std::collections::HashMap;
use std::path::Path;

use super::error::{CsvError, ReadError};
use super::gempy::resolve;
use super::table::Table;
use crate::data::{
    check_azimuth, DrillHole, FormationTable, GeoData, Interval, Provenance, SurveyStation,
    ValueError,
};

const HOLE: &[&str] = &["hole_id", "holeid", "hole", "bhid", "id"];

pub use crate::data::trajectory::min_curvature_position;

/// Reads the three drill-hole files.
pub fn read_drillholes(
    collars: &Path,
    surveys: Option<&Path>,
    intervals: &Path,
    formations: &FormationTable,
) -> Result<GeoData, ReadError> {
    let c = super::error::read_text(collars)?;
    let s = match surveys {
        Some(p) => Some(super::error::read_text(p)?),
        None => None,
    };
    let i = super::error::read_text(intervals)?;
    let sname = surveys.map(|p| p.display().to_string());
    Ok(read_drillholes_str(
        (&collars.display().to_string(), &c),
        sname.as_deref().zip(s.as_deref()),
        (&intervals.display().to_string(), &i),
        formations,
    )?)
}

/// Reads drill holes from CSV texts, each given as `(file name, text)`.
///
/// ```
/// use terrane::data::{Formation, FormationTable};
/// use terrane::io::drillhole::read_drillholes_str;
/// let mut t = FormationTable::new();
/// t.insert(Formation::new("Cover").with_age(1)).unwrap();
/// t.insert(Formation::new("Granite").with_age(2)).unwrap();
/// let d = read_drillholes_str(
///     ("c.csv", "hole_id,x,y,z\nH1,0,0,100\n"),
///     None,
///     ("i.csv", "hole_id,from,to,formation\nH1,0,10,Cover\nH1,10,50,Granite\n"),
///     &t,
/// ).unwrap();
/// let (pos, _) = d.drill_holes[0].contacts()[0];
/// assert_eq!(pos.z, 90.0);
/// ```
pub fn read_drillholes_str(
    collars: (&str, &str),
    surveys: Option<(&str, &str)>,
    intervals: (&str, &str),
    formations: &FormationTable,
) -> Result<GeoData, CsvError> {
    let mut holes: Vec<DrillHole> = Vec::new();
    let mut index: HashMap<String, usize> = HashMap::new();

    let t = Table::parse(collars.0, collars.1, "hole_id,x,y,z")?;
    let hole = t.required("hole_id", HOLE)?;
    let x = t.required("x", &["x", "east", "easting", "xcollar"])?;
    let y = t.required("y", &["y", "north", "northing", "ycollar"])?;
    let z = t.required("z", &["z", "elevation", "elev", "rl", "zcollar"])?;
    for row in &t.rows {
        let id = t.text(row, hole)?.to_string();
        let collar = DVec3::new(t.num(row, x)?, t.num(row, y)?, t.num(row, z)?);
        if index.contains_key(&id) {
            return Err(CsvError::DuplicateHole {
                file: t.file.clone(),
                line: row.line,
                field: hole.name.to_string(),
                hole: id,
            });
        }
        index.insert(id.clone(), holes.len());
        holes.push(DrillHole {
            provenance: Provenance {
                object: Some(id.clone()),
                ..Provenance::line(collars.0, row.line)
            },
            id,
            collar,
            survey: Vec::new(),
            intervals: Vec::new(),
        });
    }

    let find = |t: &Table, row: &super::table::Row, col| -> Result<usize, CsvError> {
        let id = t.text(row, col)?;
        index.get(id).copied().ok_or_else(|| CsvError::UnknownHole {
            file: t.file.clone(),
            line: row.line,
            field: col.name.to_string(),
            hole: id.to_string(),
        })
    };

    if let Some((file, text)) = surveys {
        let t = Table::parse(file, text, "hole_id,depth,azimuth,dip")?;
        let hole = t.required("hole_id", HOLE)?;
        let depth = t.required("depth", &["depth", "at", "md", "distance"])?;
        let az = t.required("azimuth", &["azimuth", "az", "bearing", "brg"])?;
        let dip = t.required("dip", &["dip", "inclination", "incl"])?;
        let mut lines: Vec<Vec<u64>> = vec![Vec::new(); holes.len()];
        for row in &t.rows {
            let h = find(&t, row, hole)?;
            let d = t.num(row, depth)?;
            if d < 0.0 {
                return Err(t.value_err(row, depth, ValueError::NegativeDepth(d)));
            }
            let a = check_azimuth(t.num(row, az)?).map_err(|e| t.value_err(row, az, e))?;
            let dp = t.num(row, dip)?;
            if !(-90.0..=90.0).contains(&dp) {
                return Err(t.value_err(row, dip, ValueError::SurveyDipOutOfRange(dp)));
            }
            holes[h].survey.push(SurveyStation {
                depth: d,
                azimuth: a,
                dip: dp,
            });
            lines[h].push(row.line);
        }
        for (h, hole_data) in holes.iter_mut().enumerate() {
            let mut order: Vec<usize> = (0..hole_data.survey.len()).collect();
            order.sort_by(|&a, &b| {
                hole_data.survey[a]
                    .depth
                    .total_cmp(&hole_data.survey[b].depth)
            });
            for w in order.windows(2) {
                if hole_data.survey[w[0]].depth == hole_data.survey[w[1]].depth {
                    return Err(CsvError::Overlap {
                        file: t.file.clone(),
                        line: lines[h][w[1].max(w[0])],
                        field: depth.name.to_string(),
                        hole: hole_data.id.clone(),
                        what: format!(
                            "two survey stations at depth {}",
                            hole_data.survey[w[0]].depth
                        ),
                    });
                }
            }
            hole_data.survey = order.iter().map(|&k| hole_data.survey[k]).collect();
        }
    }

    let (file, text) = intervals;
    let t = Table::parse(file, text, "hole_id,from,to,formation")?;
    let hole = t.required("hole_id", HOLE)?;
    let from = t.required("from", &["from", "depth_from", "top"])?;
    let to = t.required("to", &["to", "depth_to", "bottom", "base"])?;
    let fcol = t.required(
        "formation",
        &["formation", "lithology", "lith", "unit", "surface"],
    )?;
    for row in &t.rows {
        let h = find(&t, row, hole)?;
        let (a, b) = (t.num(row, from)?, t.num(row, to)?);
        if a < 0.0 {
            return Err(t.value_err(row, from, ValueError::NegativeDepth(a)));
        }
        if a > b {
            return Err(t.value_err(
                row,
                from,
                ValueError::IntervalFromAfterTo { from: a, to: b },
            ));
        }
        let formation = resolve(&t, row, fcol, formations)?;
        let object = Some(holes[h].id.clone());
        holes[h].intervals.push(Interval {
            from: a,
            to: b,
            formation,
            provenance: Provenance {
                object,
                ..Provenance::line(file, row.line)
            },
        });
    }
    for h in &mut holes {
        h.intervals.sort_by(|a, b| a.from.total_cmp(&b.from));
        for w in h.intervals.windows(2) {
            if w[1].from < w[0].to {
                return Err(CsvError::Overlap {
                    file: file.to_string(),
                    line: w[1]
                        .provenance
                        .line
                        .unwrap_or(0)
                        .max(w[0].provenance.line.unwrap_or(0)),
                    field: from.name.to_string(),
                    hole: h.id.clone(),
                    what: format!(
                        "interval {}–{} overlaps interval {}–{}",
                        w[1].from, w[1].to, w[0].from, w[0].to
                    ),
                });
            }
        }
    }
    Ok(GeoData {
        formations: formations.clone(),
        drill_holes: holes,
        ..GeoData::default()
    })
}
