//! Errors about observation *values*, independent of where they were read.
//!
//! Readers wrap a [`ValueError`] with the file, line (or object) and field
//! it came from, so every check is written once and every message still
//! points at the offending cell.

use thiserror::Error;

/// A value that cannot be a valid observation.
///
/// ```
/// use terrane::data::ValueError;
/// let e = ValueError::DipOutOfRange(95.0);
/// assert!(e.to_string().contains("[0°, 90°]"));
/// ```
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ValueError {
    /// NaN or infinity where a coordinate or angle is required.
    #[error("value is not a finite number; replace NaN/inf by a measured value or drop the row")]
    NotFinite,
    /// Dip of a plane outside [0°, 90°].
    #[error("dip {0}° is outside [0°, 90°]; a dip is measured down from horizontal (overturned beds use polarity -1)")]
    DipOutOfRange(f64),
    /// Azimuth (dip direction, strike, drill-hole azimuth) outside [0°, 360°].
    #[error("azimuth {0}° is outside [0°, 360°]; give it clockwise from north, e.g. 350 rather than -10")]
    AzimuthOutOfRange(f64),
    /// Drill-hole survey dip outside [-90°, 90°].
    #[error("survey dip {0}° is outside [-90°, 90°]")]
    SurveyDipOutOfRange(f64),
    /// Polarity other than +1 or -1.
    #[error("polarity {0} is not +1 or -1 (1 = normal, -1 = overturned)")]
    PolarityNotUnit(f64),
    /// A gradient or normal vector of zero length.
    #[error("gradient vector has zero length, so it gives no orientation")]
    ZeroVector,
    /// A formation name that the formation table does not declare.
    #[error("unknown formation `{name}`; declared formations: {known}. Add it to [[formations]] or fix the spelling")]
    UnknownFormation {
        /// The name as read.
        name: String,
        /// The declared names.
        known: String,
    },
    /// A contact whose two sides are the same formation.
    #[error("contact has `{0}` on both sides; a contact separates two different formations")]
    SameFormationContact(String),
    /// A drill-hole interval whose top is below its base.
    #[error("interval from {from} is deeper than to {to}; swap the columns or fix the depths")]
    IntervalFromAfterTo {
        /// `from` depth.
        from: f64,
        /// `to` depth.
        to: f64,
    },
    /// A negative depth along a drill hole.
    #[error("depth {0} is negative; depths are measured down the hole from the collar")]
    NegativeDepth(f64),
    /// A formation or object with an empty name.
    #[error("name is empty")]
    EmptyName,
    /// A series that is not one run of the stratigraphic column.
    #[error("series `{series}` comes back at formation `{formation}` after another series; a series is a run of consecutive formations in the stratigraphic order (check `age` and `series`)")]
    SplitSeries {
        /// The series.
        series: String,
        /// Its first formation after the other series.
        formation: String,
    },
    /// A formation declared twice.
    #[error("formation `{0}` is declared twice")]
    DuplicateFormation(String),
    /// A density that is not a positive number.
    #[error("density {0} is not a positive number of kg/m³")]
    BadDensity(f64),
    /// A strictly positive length (step, cell size, uncertainty) is required.
    #[error("{0} must be a positive number")]
    NotPositive(f64),
}

/// Checks that a value is finite.
pub(crate) fn finite(v: f64) -> Result<f64, ValueError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ValueError::NotFinite)
    }
}
