//! The observed anomaly: reading it, the misfit of a computed field, and
//! the station table written next to the maps.
//!
//! Gravity data are relative: a survey is tied to a base station, and a
//! forward model of density *contrasts* leaves the regional level unknown.
//! That is why the misfit may be taken after removing the best-fit constant
//! (the mean of `observed − computed`, the least-squares offset).

use glam::DVec3;
use std::fmt::Write as _;
use std::path::Path;

use super::table::{read_columns, read_text, write_atomic};
use super::GravityError;

/// The header of an observed-anomaly file.
pub const OBSERVED_HEADER: &str = "x,y,z,gz_obs";

/// Observed vertical anomalies (mGal, positive downward) at stations (m).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Observed {
    /// Station positions.
    pub stations: Vec<DVec3>,
    /// Observed anomaly at each station, mGal.
    pub gz: Vec<f64>,
}

/// Reads a CSV file with columns `x,y,z,gz_obs` (other columns ignored).
pub fn read_observed(path: &Path) -> Result<Observed, GravityError> {
    read_observed_str(&path.display().to_string(), &read_text(path)?)
}

/// [`read_observed`] on text already in memory; `file` names it in errors.
///
/// ```
/// use terrane::gravity::observed::read_observed_str;
/// let o = read_observed_str("obs.csv", "x,y,z,gz_obs\n0,0,10,1.5\n").unwrap();
/// assert_eq!(o.gz, vec![1.5]);
/// let e = read_observed_str("obs.csv", "x,y,z\n0,0,10\n").unwrap_err();
/// assert!(e.to_string().starts_with("obs.csv:1: missing column `gz_obs`"));
/// ```
pub fn read_observed_str(file: &str, text: &str) -> Result<Observed, GravityError> {
    let rows = read_columns(file, text, &["x", "y", "z", "gz_obs"])?;
    let mut o = Observed::default();
    for (_, v) in rows {
        o.stations.push(DVec3::new(v[0], v[1], v[2]));
        o.gz.push(v[3]);
    }
    Ok(o)
}

/// Residual and misfit statistics of a computed anomaly against an
/// observed one (mGal).
///
/// ```
/// use terrane::gravity::observed::Misfit;
/// let m = Misfit::new(&[3.0, 5.0], &[1.0, 2.0], true).unwrap();
/// assert_eq!(m.offset, 2.5);                 // best-fit constant
/// assert_eq!(m.residual, vec![-0.5, 0.5]);   // observed − computed − offset
/// assert_eq!(m.rms, 0.5);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Misfit {
    /// `observed − computed − offset` at each station.
    pub residual: Vec<f64>,
    /// The constant removed (0 unless asked for).
    pub offset: f64,
    /// Root mean square of the residual.
    pub rms: f64,
    /// Mean of the residual (0 after removing the best-fit constant).
    pub mean: f64,
    /// Mean absolute residual.
    pub mean_abs: f64,
    /// Largest absolute residual.
    pub max_abs: f64,
}

impl Misfit {
    /// The misfit of `computed` against `observed`; with `remove_constant`,
    /// after subtracting the least-squares offset `mean(observed − computed)`.
    pub fn new(
        observed: &[f64],
        computed: &[f64],
        remove_constant: bool,
    ) -> Result<Misfit, GravityError> {
        if observed.len() != computed.len() || observed.is_empty() {
            return Err(GravityError::LengthMismatch {
                what: "computed anomaly".into(),
                got: computed.len(),
                expected: observed.len(),
            });
        }
        let n = observed.len() as f64;
        let raw: Vec<f64> = observed.iter().zip(computed).map(|(o, c)| o - c).collect();
        let offset = if remove_constant {
            raw.iter().sum::<f64>() / n
        } else {
            0.0
        };
        let residual: Vec<f64> = raw.iter().map(|r| r - offset).collect();
        let mean = residual.iter().sum::<f64>() / n;
        Ok(Misfit {
            rms: (residual.iter().map(|r| r * r).sum::<f64>() / n).sqrt(),
            mean,
            mean_abs: residual.iter().map(|r| r.abs()).sum::<f64>() / n,
            max_abs: residual.iter().fold(0.0, |m, r| m.max(r.abs())),
            residual,
            offset,
        })
    }
}

/// Writes the station table `x,y,z,gz` (+ `gz_obs,residual` when an
/// observed anomaly and its misfit are given) atomically. Values in mGal.
///
/// ```
/// use glam::DVec3;
/// use terrane::gravity::observed::write_table;
/// let dir = std::env::temp_dir().join(format!("terrane-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("gz.csv");
/// write_table(&path, &[DVec3::new(1.0, 2.0, 3.0)], &[0.25], None).unwrap();
/// assert_eq!(std::fs::read_to_string(&path).unwrap(), "x,y,z,gz\n1,2,3,0.25\n");
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_table(
    path: &Path,
    stations: &[DVec3],
    computed: &[f64],
    observed: Option<(&[f64], &Misfit)>,
) -> Result<(), GravityError> {
    let mismatch = |what: &str, got: usize| GravityError::LengthMismatch {
        what: what.into(),
        got,
        expected: stations.len(),
    };
    if computed.len() != stations.len() {
        return Err(mismatch("computed anomaly", computed.len()));
    }
    if let Some((o, m)) = observed {
        if o.len() != stations.len() {
            return Err(mismatch("observed anomaly", o.len()));
        }
        if m.residual.len() != stations.len() {
            return Err(mismatch("residual", m.residual.len()));
        }
    }
    let mut s = String::from("x,y,z,gz");
    if observed.is_some() {
        s.push_str(",gz_obs,residual");
    }
    s.push('\n');
    for (i, p) in stations.iter().enumerate() {
        // `{}` prints the shortest representation that reads back exactly.
        let _ = write!(s, "{},{},{},{}", p.x, p.y, p.z, computed[i]);
        if let Some((o, m)) = observed {
            let _ = write!(s, ",{},{}", o[i], m.residual[i]);
        }
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}
