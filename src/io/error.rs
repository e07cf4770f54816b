//! Reader errors, one enum per family of formats.
//!
//! Every variant names the file, and the line (or object) and field where
//! the problem is, so that a message can be acted on without opening a
//! debugger: `surface_points.csv:14: column `Z`: cannot parse `1O2.5` as a number`.

use thiserror::Error;

use crate::data::ValueError;

/// Errors of the CSV readers (GemPy, LoopStructural, drill holes).
#[derive(Debug, Error, PartialEq)]
pub enum CsvError {
    /// No header line.
    #[error("{file}: file is empty; expected a header line such as `{expected}`")]
    Empty {
        /// File name.
        file: String,
        /// An example header.
        expected: String,
    },
    /// A CSV-level syntax error (row of the wrong length, invalid UTF-8).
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
    #[error("{file}:{line}: missing column `{field}` (accepted names: {accepted}); add it to the header")]
    MissingColumn {
        /// File name.
        file: String,
        /// Header line.
        line: u64,
        /// Canonical column name.
        field: String,
        /// Accepted aliases.
        accepted: String,
    },
    /// A required cell is empty.
    #[error("{file}:{line}: column `{field}` is empty")]
    MissingValue {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Column.
        field: String,
    },
    /// A cell that is not a number.
    #[error("{file}:{line}: column `{field}`: cannot parse `{text}` as a number")]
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
    /// A cell whose value is invalid.
    #[error("{file}:{line}: column `{field}`: {source}")]
    Value {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Column.
        field: String,
        /// What is wrong.
        source: ValueError,
    },
    /// A GemPy surface point of the oldest formation: its base has no
    /// formation below.
    #[error("{file}:{line}: column `{field}`: `{formation}` is the oldest formation, so a point on its base has no formation below; declare the underlying unit (e.g. a basement) in [[formations]]")]
    NoFormationBelow {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Column.
        field: String,
        /// Formation name.
        formation: String,
    },
    /// A LoopStructural scalar value that no declared horizon range covers.
    #[error("{file}:{line}: column `{field}`: value {value} of feature `{feature}` lies outside the horizons declared for it ({declared}); extend `horizons` in the project")]
    UnmappedValue {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Column.
        field: String,
        /// Feature name.
        feature: String,
        /// The value.
        value: f64,
        /// The declared horizons.
        declared: String,
    },
    /// A LoopStructural row whose feature is neither the stratigraphy nor a
    /// declared fault.
    #[error("{file}:{line}: column `{field}`: feature `{feature}` is not declared; list it as `feature` or in `faults` of this source")]
    UnknownFeature {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Column.
        field: String,
        /// Feature name.
        feature: String,
    },
    /// A row with none of the columns that would make it an observation.
    #[error("{file}:{line}: row has no `val`, `interface`, normal, gradient, tangent or strike/dip value; fill one of them")]
    EmptyRow {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
    },
    /// A drill-hole id that the collar file does not list.
    #[error(
        "{file}:{line}: column `{field}`: hole `{hole}` has no collar; add it to the collar file"
    )]
    UnknownHole {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Column.
        field: String,
        /// Hole id.
        hole: String,
    },
    /// A hole listed twice in the collar file.
    #[error("{file}:{line}: column `{field}`: hole `{hole}` is listed twice")]
    DuplicateHole {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Column.
        field: String,
        /// Hole id.
        hole: String,
    },
    /// Two intervals of one hole overlap, or two survey stations share a depth.
    #[error("{file}:{line}: column `{field}`: hole `{hole}`: {what}")]
    Overlap {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Column.
        field: String,
        /// Hole id.
        hole: String,
        /// Description.
        what: String,
    },
}

/// Errors of the GOCAD ASCII reader.
#[derive(Debug, Error, PartialEq)]
pub enum GocadError {
    /// No object in the file.
    #[error("{file}: no GOCAD object found; a file starts with a line such as `GOCAD TSurf 1`")]
    Empty {
        /// File name.
        file: String,
    },
    /// Data before any `GOCAD` header line.
    #[error(
        "{file}:{line}: `{keyword}` outside a GOCAD object; objects start with `GOCAD <type> 1`"
    )]
    OutsideObject {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// The keyword found.
        keyword: String,
    },
    /// An object type this reader does not handle.
    #[error(
        "{file}:{line}: unsupported GOCAD object type `{kind}`; supported: TSurf, PLine, VSet"
    )]
    Unsupported {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// The type.
        kind: String,
    },
    /// A record with too few fields.
    #[error(
        "{file}:{line} (object `{object}`): `{keyword}` needs {expected} fields, found {found}"
    )]
    TooFewFields {
        /// File name.
        file: String,
        /// Object name.
        object: String,
        /// 1-based line.
        line: u64,
        /// The keyword.
        keyword: String,
        /// Expected count.
        expected: usize,
        /// Found count.
        found: usize,
    },
    /// A field that is not a number.
    #[error(
        "{file}:{line} (object `{object}`): field `{field}`: cannot parse `{text}` as a number"
    )]
    BadNumber {
        /// File name.
        file: String,
        /// Object name.
        object: String,
        /// 1-based line.
        line: u64,
        /// Field.
        field: String,
        /// Text.
        text: String,
    },
    /// A field whose value is invalid.
    #[error("{file}:{line} (object `{object}`): field `{field}`: {source}")]
    Value {
        /// File name.
        file: String,
        /// Object name.
        object: String,
        /// 1-based line.
        line: u64,
        /// Field.
        field: String,
        /// What is wrong.
        source: ValueError,
    },
    /// A TRGL/SEG/ATOM that points to a vertex not defined before it.
    #[error("{file}:{line} (object `{object}`): field `{field}`: vertex {id} is not defined; define it with VRTX before use")]
    MissingVertex {
        /// File name.
        file: String,
        /// Object name.
        object: String,
        /// 1-based line.
        line: u64,
        /// Field.
        field: String,
        /// The vertex id.
        id: i64,
    },
    /// A vertex id used twice.
    #[error("{file}:{line} (object `{object}`): vertex {id} is defined twice")]
    DuplicateVertex {
        /// File name.
        file: String,
        /// Object name.
        object: String,
        /// 1-based line.
        line: u64,
        /// The vertex id.
        id: i64,
    },
    /// An object with no geometry.
    #[error("{file}:{line} (object `{object}`): object has no {what}")]
    NoGeometry {
        /// File name.
        file: String,
        /// Object name.
        object: String,
        /// Line of its `GOCAD` header.
        line: u64,
        /// What is missing (`triangles`, `segments`, `vertices`).
        what: String,
    },
}

/// Errors of the OBJ reader.
#[derive(Debug, Error, PartialEq)]
pub enum ObjError {
    /// `tobj` could not parse the file.
    #[error("{file}: cannot parse OBJ: {message}")]
    Parse {
        /// File name.
        file: String,
        /// What tobj said.
        message: String,
    },
    /// No triangle in any group.
    #[error("{file}: no faces found; an OBJ surface needs `f` records")]
    Empty {
        /// File name.
        file: String,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("{file} (object `{object}`): field `v[{index}]`: {source}")]
    Value {
        /// File name.
        file: String,
        /// Group name.
        object: String,
        /// Vertex index (0-based, within the group).
        index: usize,
        /// What is wrong.
        source: ValueError,
    },
    /// A face index out of range.
    #[error("{file} (object `{object}`): field `f`: vertex index {index} is out of range ({count} vertices)")]
    MissingVertex {
        /// File name.
        file: String,
        /// Group name.
        object: String,
        /// The index.
        index: u32,
        /// Number of vertices.
        count: usize,
    },
}

/// Errors of the ESRI ASCII grid reader.
#[derive(Debug, Error, PartialEq)]
pub enum GridError {
    /// Nothing in the file.
    #[error("{file}: file is empty; an ESRI ASCII grid starts with `ncols`, `nrows`, `xllcorner`, `yllcorner`, `cellsize`")]
    Empty {
        /// File name.
        file: String,
    },
    /// A required header key is absent.
    #[error("{file}:{line}: missing header `{field}`")]
    MissingHeader {
        /// File name.
        file: String,
        /// Line where the data starts.
        line: u64,
        /// The key.
        field: String,
    },
    /// A header or cell that is not a number.
    #[error("{file}:{line}: field `{field}`: cannot parse `{text}` as a number")]
    BadNumber {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Field.
        field: String,
        /// Text.
        text: String,
    },
    /// A header or cell whose value is invalid.
    #[error("{file}:{line}: field `{field}`: {source}")]
    Value {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Field.
        field: String,
        /// What is wrong.
        source: ValueError,
    },
    /// Too few or too many cells.
    #[error("{file}:{line}: field `{field}`: expected {expected} values, found {found}")]
    WrongCount {
        /// File name.
        file: String,
        /// Line of the last value read.
        line: u64,
        /// `ncols`×`nrows`.
        field: String,
        /// Expected.
        expected: usize,
        /// Found.
        found: usize,
    },
    /// Every cell is NODATA or the grid is a single row or column.
    #[error("{file}: the grid has no 2×2 block of valid nodes, so it gives no triangle")]
    NoTriangles {
        /// File name.
        file: String,
    },
}

/// Errors of the TOML project reader.
#[derive(Debug, Error, PartialEq)]
pub enum ProjectError {
    /// Nothing but whitespace and comments.
    #[error("{file}: the project file is empty; declare at least one [[formations]] entry (see docs/project-file.md)")]
    Empty {
        /// File name.
        file: String,
    },
    /// TOML syntax or schema error (unknown key, wrong type).
    #[error("{file}:{line}: {message}")]
    Toml {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// What the TOML parser said (it names the key).
        message: String,
    },
    /// A key whose value is invalid.
    #[error("{file}:{line}: key `{field}`: {source}")]
    Value {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Key.
        field: String,
        /// What is wrong.
        source: ValueError,
    },
    /// A key that is wrong for other reasons (a malformed colour, a key that
    /// does not apply to a format, two exclusive keys both set).
    #[error("{file}:{line}: key `{field}`: {message}")]
    Invalid {
        /// File name.
        file: String,
        /// 1-based line.
        line: u64,
        /// Key.
        field: String,
        /// What to fix.
        message: String,
    },
    /// A required key is absent.
    #[error("{file}:{line}: key `{field}` is required {context}")]
    Missing {
        /// File name.
        file: String,
        /// Line of the table that lacks it.
        line: u64,
        /// Key.
        field: String,
        /// Which table.
        context: String,
    },
}

/// Any reader's error.
#[derive(Debug, Error)]
pub enum ReadError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// File name.
        file: String,
        /// OS error.
        source: std::io::Error,
    },
    /// A CSV reader failed.
    #[error(transparent)]
    Csv(#[from] CsvError),
    /// The GOCAD reader failed.
    #[error(transparent)]
    Gocad(#[from] GocadError),
    /// The OBJ reader failed.
    #[error(transparent)]
    Obj(#[from] ObjError),
    /// The grid reader failed.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// The project file is invalid.
    #[error(transparent)]
    Project(#[from] ProjectError),
    /// Simplifying a gridded surface (DEM) failed.
    #[error("{file}: {source}")]
    Decimate {
        /// File name.
        file: String,
        /// Why.
        source: crate::terrain::TerrainError,
    },
}

/// Reads a whole file as text, naming it in the error.
pub(crate) fn read_text(path: &std::path::Path) -> Result<String, ReadError> {
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        file: path.display().to_string(),
        source,
    })?;
    // Lossy: exports from Windows tools often carry Latin-1 formation
    // names, and a replacement character names the cell better than a
    // refusal to read the file.
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}
