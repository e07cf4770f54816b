//! Errors of the gravity forward model, one enum for the module.
//!
//! As in [`crate::io`], every CSV variant names the file, the 1-based line
//! and the column, so that a message can be acted on without a debugger:
//! `obs.csv:14: column `gz_obs`: cannot parse `1O.5` as a number`.

use thiserror::Error;

/// Everything that can go wrong in [`crate::gravity`].
#[derive(Debug, Error, PartialEq)]
pub enum GravityError {
    /// A triangle refers to a vertex its body does not have.
    #[error("body {body}: triangle {triangle} refers to vertex {vertex}, but the body has {count} vertices; fix the triangle indices")]
    BadIndex {
        /// Body index in the input slice.
        body: usize,
        /// Triangle index within the body.
        triangle: usize,
        /// The offending vertex index.
        vertex: u32,
        /// Number of vertices of the body.
        count: usize,
    },
    /// A vertex coordinate or a density contrast is NaN or infinite.
    #[error(
        "body {body}: {what} is not finite; check the model geometry and the formation densities"
    )]
    NotFinite {
        /// Body index.
        body: usize,
        /// What (`vertex 3`, `density contrast`).
        what: String,
    },
    /// The boundary is not closed: a directed edge has no opposite twin.
    /// Gauss's theorem, on which the polyhedral formula rests, needs a
    /// closed surface.
    #[error("body {body}: edge {a}→{b} is not matched by an edge {b}→{a}; the boundary must be closed and consistently oriented (every edge shared by two triangles traversing it in opposite directions)")]
    OpenBoundary {
        /// Body index.
        body: usize,
        /// Edge start vertex.
        a: u32,
        /// Edge end vertex.
        b: u32,
    },
    /// The enclosed volume is negative: triangles point inward.
    #[error("body {body}: enclosed volume {volume} m³ is negative, so the triangles are oriented inward; reverse every triangle (swap two indices)")]
    InwardOrientation {
        /// Body index.
        body: usize,
        /// Signed volume, m³.
        volume: f64,
    },
    /// A formation without a density in the formation table.
    #[error("formation `{formation}` has no density; set `density` (kg/m³) for it in the formation table")]
    NoDensity {
        /// Formation name (or id when unknown).
        formation: String,
    },
    /// A vertex of a model face has no position.
    #[error("model face {face}: vertex {vertex} has no position; the model geometry is incomplete (run `Model::validate`)")]
    MissingPosition {
        /// The face (`F12`).
        face: String,
        /// The vertex (`V3`).
        vertex: String,
    },
    /// A model region (other than the exterior) has no formation, so it
    /// has no density.
    #[error("model region {region} has no formation, so its density contrast is unknown; assign every region a formation of the formation table")]
    NoFormation {
        /// The region (`R4`).
        region: String,
    },
    /// Invalid parameters of a station layout or a map.
    #[error("{what}")]
    Parameter {
        /// What is wrong and how to fix it.
        what: String,
    },
    /// A station that falls outside the DEM it should be draped on.
    #[error(
        "station ({x}, {y}) lies outside the DEM; shrink the station grid to the DEM's extent"
    )]
    OutsideDem {
        /// Easting.
        x: f64,
        /// Northing.
        y: f64,
    },
    /// Number of values and number of stations differ.
    #[error("{what}: {got} values for {expected} stations")]
    LengthMismatch {
        /// Which input.
        what: String,
        /// Values given.
        got: usize,
        /// Stations.
        expected: usize,
    },
    /// A file could not be read or written.
    #[error("{file}: {message}")]
    Io {
        /// File name.
        file: String,
        /// The operating system's message.
        message: String,
    },
    /// A file with no header line or no data row.
    #[error("{file}: file is empty; expected a header line `{expected}` and at least one row")]
    Empty {
        /// File name.
        file: String,
        /// The expected header.
        expected: String,
    },
    /// A CSV-level syntax error (wrong number of fields, invalid UTF-8).
    #[error("{file}:{line}: {message}")]
    Malformed {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// What the CSV parser said.
        message: String,
    },
    /// A required column is absent from the header.
    #[error(
        "{file}:{line}: missing column `{field}`; the header must name the columns `{expected}`"
    )]
    MissingColumn {
        /// File name.
        file: String,
        /// Header line (1).
        line: u64,
        /// Column name.
        field: String,
        /// The expected header.
        expected: String,
    },
    /// A cell that is not a finite number.
    #[error("{file}:{line}: column `{field}`: cannot parse `{text}` as a finite number")]
    BadNumber {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Column.
        field: String,
        /// Cell text.
        text: String,
    },
}

impl GravityError {
    /// An I/O error on `file`.
    pub(crate) fn io(file: &std::path::Path, e: impl std::fmt::Display) -> GravityError {
        GravityError::Io {
            file: file.display().to_string(),
            message: e.to_string(),
        }
    }
}
