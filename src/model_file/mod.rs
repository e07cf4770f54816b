//! The native model file: the whole model — Radial Edge topology, geometry,
//! attribute tables, formations, the sites and their provenance — saved and
//! loaded losslessly.
//!
//! Two encodings of one serde schema ([`ModelFile`]):
//!
//! * **JSON** (`.json`), human-readable; every `f64` is printed in its
//!   shortest round-trip form, so positions come back bit for bit.
//! * **Binary** (`.bin`), the default of `terrane build`, `demo` and
//!   `invert`: the 8-byte magic `TERRANE\0`, the format version as a
//!   little-endian `u32`, then one MessagePack map with named fields. Since
//!   version 2 the bulk of the model — every Radial Edge store slot for
//!   slot, positions, planes, attribute columns, the sites — is a map from
//!   column name to bytes (integers as predicted, zigzagged varints; floats
//!   bit for bit; deflated), and what the other columns determine (`prev`
//!   links, live counts, planes that are the Newell fit of their face) is
//!   left out: about 50 bytes per boundary triangle on the smoothed demo,
//!   against 3 KB in JSON, loaded and validated in under a second at
//!   150 000 triangles. Still self-describing: new fields and columns can
//!   be added with defaults. Version-1 files (the serde schema of
//!   [`ModelFile`] in MessagePack) still load. [`binary_columns`] lists
//!   what each column takes.
//!
//! [`load_model`] recognises the encoding from the content, not the name,
//! checks the format version, then the topology ([`Model::validate`]) and
//! the cross-references (region and site formations, live-entity counts);
//! every error names the file and what is wrong. A model directory holds
//! `model.json` or `model.bin`: [`save_model_dir`] and [`load_model_dir`]
//! accept either the directory or the file.
//!
//! # Adding a field
//!
//! Add it to [`ModelFile`] with `#[serde(default)]` (and
//! `skip_serializing_if` when empty is the common case): files written
//! before still load. Bump [`FORMAT_VERSION`] only for a change old readers
//! would misread (a field changing meaning); loading rejects newer versions.

use serde::{Deserialize, Serialize};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use thiserror::Error;

use crate::data::Site;
use crate::data::{FormationTable, LengthUnit};
use crate::geom::Aabb;
use crate::topology::{Model, TopologyError};

mod packed;

/// The format version this build writes, and the newest it reads.
pub const FORMAT_VERSION: u32 = 2;

/// The first bytes of a binary model file; the format version follows as
/// a little-endian `u32`.
pub const BINARY_MAGIC: &[u8; 8] = b"TERRANE\0";

/// Name of the model file inside a model directory, without extension.
pub const MODEL_STEM: &str = "model";

/// Everything a saved model holds.
///
/// ```
/// use terrane::data::{Formation, FormationTable};
/// use terrane::geom::Aabb;
/// use terrane::model_file::{decode, encode, ModelFile, NativeFormat};
/// use terrane::topology::Model;
/// use glam::DVec3;
/// let mut formations = FormationTable::new();
/// formations.insert(Formation::new("granite")).unwrap();
/// let bounds = Aabb { min: DVec3::ZERO, max: DVec3::ONE };
/// let file = ModelFile::new("empty", bounds, formations, Model::new());
/// for format in [NativeFormat::Json, NativeFormat::Binary] {
///     let bytes = encode(&file, format).unwrap();
///     assert_eq!(decode("m", &bytes).unwrap(), file);
/// }
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    // Fields are private: the model, its sites, formations, metric and
    // meshes refer to one another, and `decode` checks them together. A
    // file is read through the accessors and made by `new` + `with_*`.
    /// Format version ([`FORMAT_VERSION`] when written by this build).
    pub(crate) version: u32,
    /// Model name (the project's).
    #[serde(default)]
    pub(crate) name: String,
    /// Coordinate reference system of the user coordinates, if known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) crs: Option<String>,
    /// Length unit of the coordinates.
    #[serde(default)]
    pub(crate) units: LengthUnit,
    /// The model box, in user coordinates.
    pub(crate) bounds: Aabb,
    /// The formation table the regions' formation ids point into.
    pub(crate) formations: FormationTable,
    /// The Voronoi sites the model was built from, with their provenance.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) sites: Vec<Site>,
    /// Topology, geometry (local frame + origin) and attributes.
    pub(crate) model: Model,
    /// Meshes of the model's regions, attributes of the regions they
    /// realise (`crate::mesh::MeshSet`); absent in files without meshes.
    #[serde(default, skip_serializing_if = "crate::mesh::MeshSet::is_empty")]
    pub(crate) meshes: crate::mesh::MeshSet,
    /// The metric the cells were made with (`[discretize] anisotropy`;
    /// absent: Euclidean), so that a rebuild from the sites is this model.
    #[serde(default, skip_serializing_if = "crate::geom::Metric::is_isotropic")]
    pub(crate) metric: crate::geom::Metric,
    /// The geological operators applied since the model was built
    /// (`terrane op`), oldest first: an edited model is no longer its
    /// sites' reconstruction, so it is not rebuilt from them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) edits: Vec<String>,
}

impl ModelFile {
    /// A file of the current version with no sites, no CRS, metres.
    pub fn new(
        name: impl Into<String>,
        bounds: Aabb,
        formations: FormationTable,
        model: Model,
    ) -> ModelFile {
        ModelFile {
            version: FORMAT_VERSION,
            name: name.into(),
            crs: None,
            units: LengthUnit::default(),
            bounds,
            formations,
            sites: Vec::new(),
            model,
            meshes: crate::mesh::MeshSet::default(),
            metric: crate::geom::Metric::ISOTROPIC,
            edits: Vec::new(),
        }
    }

    /// The same file with its model replaced by `model`, an edit of it by
    /// the operator described by `what` (recorded in [`ModelFile::edits`]).
    /// Meshes are dropped: they fill the regions of the old model.
    ///
    /// # Errors
    /// [`NativeError::Inconsistent`] when `model` does not validate or a
    /// region's formation is not in the table; the file is then unchanged.
    ///
    /// ```
    /// use terrane::model_file::ModelFile;
    /// let (m, [a, b]) = terrane::mesh::testing::stacked_boxes();
    /// let mut t = terrane::data::FormationTable::new();
    /// for n in ["A", "B"] {
    ///     t.insert(terrane::data::Formation::new(n)).unwrap();
    /// }
    /// let file = ModelFile::new("two", terrane::geom::Aabb { min: glam::DVec3::ZERO, max: glam::DVec3::new(1.0, 1.0, 2.0) }, t, m.clone());
    /// let mut edited = m;
    /// terrane::ops::merge::merge_regions(&mut edited, a, b, terrane::ops::merge::Rule::Force).unwrap();
    /// let file = file.edited(edited, "merge 1,2").unwrap();
    /// assert_eq!(file.edits(), ["merge 1,2"]);
    /// ```
    pub fn edited(
        mut self,
        model: Model,
        what: impl Into<String>,
    ) -> Result<ModelFile, NativeError> {
        let bad = |what: String| NativeError::Inconsistent {
            file: "(memory)".into(),
            field: "model".into(),
            what,
        };
        model
            .validate()
            .map_err(|e| bad(format!("the edited model is invalid: {e}")))?;
        for r in model.topology().regions() {
            if let Some(f) = model.formation(r) {
                if self.formations.get(f).is_none() {
                    return Err(bad(format!(
                        "region {} has formation id {} not in the table",
                        r.0, f.0
                    )));
                }
            }
        }
        self.model = model;
        self.meshes = crate::mesh::MeshSet::default();
        self.edits.push(what.into());
        Ok(self)
    }

    /// The operators applied since the model was built, oldest first.
    pub fn edits(&self) -> &[String] {
        &self.edits
    }

    /// The same file with the coordinate reference system `crs`.
    pub fn with_crs(mut self, crs: Option<String>) -> ModelFile {
        self.crs = crs;
        self
    }

    /// The same file with length unit `units`.
    pub fn with_units(mut self, units: LengthUnit) -> ModelFile {
        self.units = units;
        self
    }

    /// The same file with the Voronoi sites the model was built from.
    pub fn with_sites(mut self, sites: Vec<Site>) -> ModelFile {
        self.sites = sites;
        self
    }

    /// The same file with the metric the cells were made with.
    pub fn with_metric(mut self, metric: crate::geom::Metric) -> ModelFile {
        self.metric = metric;
        self
    }

    /// Registers `mesh` under `name` (replacing a mesh of that name) as an
    /// attribute of the regions it fills; returns its index.
    ///
    /// # Errors
    /// [`NativeError::Inconsistent`] when the mesh fills a region or
    /// conforms to a face the model does not have, or names a point it
    /// does not have; the file is then unchanged.
    pub fn insert_mesh(
        &mut self,
        name: &str,
        config: crate::mesh::MeshConfig,
        mesh: crate::mesh::TetMesh,
    ) -> Result<usize, NativeError> {
        let entry = crate::mesh::MeshEntry::new(name, config, mesh);
        check_mesh(&self.model, "(memory)", 0, &entry)?;
        Ok(self.meshes.insert_entry(entry))
    }

    /// Format version ([`FORMAT_VERSION`] when written by this build).
    pub fn version(&self) -> u32 {
        self.version
    }

    /// Model name (the project's).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Coordinate reference system of the user coordinates, if known.
    pub fn crs(&self) -> Option<&str> {
        self.crs.as_deref()
    }

    /// Length unit of the coordinates.
    pub fn units(&self) -> LengthUnit {
        self.units
    }

    /// The model box, in user coordinates.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The formation table the regions' formation ids point into.
    pub fn formations(&self) -> &FormationTable {
        &self.formations
    }

    /// The Voronoi sites the model was built from, with their provenance.
    pub fn sites(&self) -> &[Site] {
        &self.sites
    }

    /// Topology, geometry (local frame + origin) and attributes.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Meshes of the model's regions.
    pub fn meshes(&self) -> &crate::mesh::MeshSet {
        &self.meshes
    }

    /// The metric the cells were made with.
    pub fn metric(&self) -> &crate::geom::Metric {
        &self.metric
    }
}

/// The two encodings of a model file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NativeFormat {
    /// Pretty-printed JSON (`.json`).
    Json,
    /// Magic, version, MessagePack (`.bin`).
    Binary,
}

impl NativeFormat {
    /// The file extension (`json`, `bin`).
    pub fn extension(self) -> &'static str {
        match self {
            NativeFormat::Json => "json",
            NativeFormat::Binary => "bin",
        }
    }

    /// The encoding a file name asks for: `.json` or `.bin`.
    ///
    /// ```
    /// use terrane::model_file::NativeFormat;
    /// use std::path::Path;
    /// assert_eq!(NativeFormat::from_path(Path::new("a/model.bin")), Some(NativeFormat::Binary));
    /// assert_eq!(NativeFormat::from_path(Path::new("a/model")), None);
    /// ```
    pub fn from_path(path: &Path) -> Option<NativeFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "json" => Some(NativeFormat::Json),
            "bin" => Some(NativeFormat::Binary),
            _ => None,
        }
    }
}

/// Errors of saving and loading model files; each names the file.
#[derive(Debug, Error)]
pub enum NativeError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// File name.
        file: String,
        /// OS error.
        source: std::io::Error,
    },
    /// The file could not be written (nothing is left behind).
    #[error("{file}: cannot write: {source}")]
    Write {
        /// File name.
        file: String,
        /// OS error.
        source: std::io::Error,
    },
    /// Neither JSON nor the binary header.
    #[error("{file}: not a terrane model file (expected JSON starting with `{{` or a binary file starting with `TERRANE`)")]
    NotAModel {
        /// File name.
        file: String,
    },
    /// Malformed JSON, or JSON that is not a model.
    #[error("{file}:{line}:{column}: invalid model file: {message}")]
    Json {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What serde_json said (names the field).
        message: String,
    },
    /// Malformed binary content.
    #[error("{file}: invalid binary model file: {message}")]
    Binary {
        /// File name.
        file: String,
        /// What the decoder said.
        message: String,
    },
    /// A format version this build cannot read.
    #[error("{file}: model file format version {found} is not supported; this build of terrane reads versions 1 to {supported} (a newer file needs a newer terrane)")]
    Version {
        /// File name.
        file: String,
        /// The version in the file.
        found: u32,
        /// [`FORMAT_VERSION`].
        supported: u32,
    },
    /// The topology of the loaded model breaks a Radial Edge invariant.
    #[error("{file}: field `model.topology`: invalid topology: {source}")]
    Topology {
        /// File name.
        file: String,
        /// The first broken invariant.
        source: TopologyError,
    },
    /// A cross-reference of the file is wrong (a formation id out of the
    /// table, a count that disagrees with the records).
    #[error("{file}: field `{field}`: {what}")]
    Inconsistent {
        /// File name.
        file: String,
        /// The field (`sites[3].formation`, …).
        field: String,
        /// What is wrong.
        what: String,
    },
    /// A model directory without a model file.
    #[error("{dir}: no model file in this directory; expected `model.json` or `model.bin`")]
    NoModel {
        /// The directory.
        dir: String,
    },
    /// The model could not be encoded (a non-finite coordinate in JSON).
    #[error("{file}: cannot encode the model: {message}")]
    Encode {
        /// File name.
        file: String,
        /// What the encoder said.
        message: String,
    },
}

/// Encodes a model file in memory (refused when a coordinate is not
/// finite: it could not be read back).
pub fn encode(file: &ModelFile, format: NativeFormat) -> Result<Vec<u8>, NativeError> {
    check_finite("(memory)", file)?;
    let mut out = Vec::new();
    write_to(&mut out, "(memory)", file, format)?;
    Ok(out)
}

fn write_to(
    w: &mut impl std::io::Write,
    name: &str,
    file: &ModelFile,
    format: NativeFormat,
) -> Result<(), NativeError> {
    let enc = |message: String| NativeError::Encode {
        file: name.to_string(),
        message,
    };
    let io = |source| NativeError::Write {
        file: name.to_string(),
        source,
    };
    match format {
        NativeFormat::Json => {
            serde_json::to_writer_pretty(&mut *w, file).map_err(|e| {
                if e.is_io() {
                    io(std::io::Error::other(e.to_string()))
                } else {
                    enc(e.to_string())
                }
            })?;
            w.write_all(b"\n").map_err(io)
        }
        NativeFormat::Binary => {
            w.write_all(BINARY_MAGIC).map_err(io)?;
            // Whatever version the file was read as, this writes the
            // current layout.
            w.write_all(&FORMAT_VERSION.to_le_bytes()).map_err(io)?;
            let packed = packed::PackedFile::pack(file);
            rmp_serde::encode::write_named(w, &packed).map_err(|e| match e {
                rmp_serde::encode::Error::InvalidValueWrite(v) => {
                    io(std::io::Error::other(v.to_string()))
                }
                e => enc(e.to_string()),
            })
        }
    }
}

/// The bytes each column of a binary model file takes, largest first
/// (format version 2; older files have no columns and give an empty list).
/// For inspecting where a file's size goes; nothing is validated.
///
/// ```
/// use terrane::model_file::{binary_columns, encode, ModelFile, NativeFormat};
/// let (m, _) = terrane::mesh::testing::stacked_boxes();
/// let b = terrane::geom::Aabb { min: glam::DVec3::ZERO, max: glam::DVec3::ONE };
/// let file = ModelFile::new("two", b, terrane::data::FormationTable::new(), m);
/// let bytes = encode(&file, NativeFormat::Binary).unwrap();
/// let columns = binary_columns("m.bin", &bytes).unwrap();
/// assert!(columns.iter().any(|(name, _)| name == "vertex.position.0"));
/// ```
pub fn binary_columns(name: &str, bytes: &[u8]) -> Result<Vec<(String, usize)>, NativeError> {
    let bad = |message: String| NativeError::Binary {
        file: name.to_string(),
        message,
    };
    let rest =
        bytes
            .strip_prefix(BINARY_MAGIC.as_slice())
            .ok_or_else(|| NativeError::NotAModel {
                file: name.to_string(),
            })?;
    let (v, body) = rest
        .split_first_chunk::<4>()
        .ok_or_else(|| bad("truncated header (no format version after the magic)".into()))?;
    let version = u32::from_le_bytes(*v);
    check_version(name, version)?;
    if version < 2 {
        return Ok(Vec::new());
    }
    let packed: packed::PackedFile = rmp_serde::from_slice(body).map_err(|e| bad(e.to_string()))?;
    Ok(packed.column_sizes())
}

/// Decodes and checks a model file held in memory; `name` labels errors.
/// The encoding is recognised from the content.
pub fn decode(name: &str, bytes: &[u8]) -> Result<ModelFile, NativeError> {
    let (file, validated) = if let Some(rest) = bytes.strip_prefix(BINARY_MAGIC.as_slice()) {
        decode_binary(name, rest)?
    } else if bytes
        .iter()
        .find(|b| !b.is_ascii_whitespace())
        .is_some_and(|&b| b == b'{')
    {
        (decode_json(name, bytes)?, false)
    } else {
        return Err(NativeError::NotAModel {
            file: name.to_string(),
        });
    };
    check(name, &file, validated)?;
    Ok(file)
}

fn check_version(name: &str, found: u32) -> Result<(), NativeError> {
    if found == 0 || found > FORMAT_VERSION {
        return Err(NativeError::Version {
            file: name.to_string(),
            found,
            supported: FORMAT_VERSION,
        });
    }
    Ok(())
}

/// The file and whether its topology was validated while unpacking.
fn decode_binary(name: &str, rest: &[u8]) -> Result<(ModelFile, bool), NativeError> {
    let bad = |message: String| NativeError::Binary {
        file: name.to_string(),
        message,
    };
    let (v, body) = rest
        .split_first_chunk::<4>()
        .ok_or_else(|| bad("truncated header (no format version after the magic)".into()))?;
    let header = u32::from_le_bytes(*v);
    check_version(name, header)?;
    let version_mismatch = |body: u32| {
        bad(format!(
            "header says format version {header}, body says {body}"
        ))
    };
    if header == 1 {
        // Version 1: the serde schema of `ModelFile` itself.
        let file: ModelFile = rmp_serde::from_slice(body).map_err(|e| bad(e.to_string()))?;
        if file.version != header {
            return Err(version_mismatch(file.version));
        }
        return Ok((file, false));
    }
    let packed: packed::PackedFile = rmp_serde::from_slice(body).map_err(|e| bad(e.to_string()))?;
    if packed.version() != header {
        return Err(version_mismatch(packed.version()));
    }
    let file = packed.unpack().map_err(|e| match e {
        crate::topology::UnpackError::Topology(source) => NativeError::Topology {
            file: name.to_string(),
            source,
        },
        crate::topology::UnpackError::Column(e) => bad(e.to_string()),
    })?;
    Ok((file, true))
}

fn decode_json(name: &str, bytes: &[u8]) -> Result<ModelFile, NativeError> {
    #[derive(Deserialize)]
    struct Header {
        version: Option<u32>,
    }
    match serde_json::from_slice::<ModelFile>(bytes) {
        Ok(f) => {
            check_version(name, f.version)?;
            Ok(f)
        }
        Err(e) => {
            // A file of another version may fail on a field that changed:
            // report the version, which says what to do, rather than the
            // field.
            if let Ok(Header { version: Some(v) }) = serde_json::from_slice::<Header>(bytes) {
                check_version(name, v)?;
            }
            Err(NativeError::Json {
                file: name.to_string(),
                line: e.line(),
                column: e.column(),
                message: e.to_string(),
            })
        }
    }
}

/// The checks made after decoding: topology, live counts, formation ids,
/// finite positions.
fn check(name: &str, file: &ModelFile, validated: bool) -> Result<(), NativeError> {
    let bad = |field: String, what: String| NativeError::Inconsistent {
        file: name.to_string(),
        field,
        what,
    };
    let m = &file.model;
    let t = &m.topology;
    // Counts are stored next to the records in JSON and version-1 files; a
    // hand-edited file could make them disagree, and every `num_*` query
    // would then lie. Unpacked files count their records (`validated`).
    let counts = [
        ("vertices", t.num_vertices(), t.vertices().count()),
        ("edges", t.num_edges(), t.edges().count()),
        ("faces", t.num_faces(), t.faces().count()),
        ("shells", t.num_shells(), t.shells().count()),
        ("regions", t.num_regions(), t.regions().count()),
    ];
    for (what, stored, actual) in counts {
        if !validated && stored != actual {
            return Err(bad(
                format!("model.topology.{what}.live"),
                format!("says {stored} live {what} but {actual} records are live"),
            ));
        }
    }
    if !validated {
        m.validate().map_err(|source| NativeError::Topology {
            file: name.to_string(),
            source,
        })?;
    }
    let (loops, uses) = if validated {
        (t.num_loops(), t.num_edge_uses())
    } else {
        let loops: usize = t.faces().map(|f| t.face_loops(f).len()).sum();
        let uses = t.faces().flat_map(|f| t.face_loops(f)).map(|l| 2 * l.len());
        (loops, uses.sum())
    };
    for (what, stored, actual) in [
        ("loops", t.num_loops(), loops),
        ("eus", t.num_edge_uses(), uses),
    ] {
        if stored != actual {
            return Err(bad(
                format!("model.topology.{what}.live"),
                format!("says {stored} live records but the faces use {actual}"),
            ));
        }
    }
    check_finite(name, file)?;
    let n = file.formations.len();
    for r in t.regions() {
        if let Some(f) = m.formation(r) {
            if f.index() >= n {
                return Err(bad(
                    format!("model.attributes.region_formation[{}]", r.0),
                    format!(
                        "region {r:?} has formation id {} but the table has {n} formations",
                        f.0
                    ),
                ));
            }
        }
    }
    for (i, e) in file.meshes.meshes.iter().enumerate() {
        check_mesh(m, name, i, e)?;
    }
    for (i, s) in file.sites.iter().enumerate() {
        if s.formation.index() >= n {
            return Err(bad(
                format!("sites[{i}].formation"),
                format!(
                    "formation id {} but the table has {n} formations",
                    s.formation.0
                ),
            ));
        }
    }
    Ok(())
}

/// A registered mesh fills live regions of `m`, conforms to live faces,
/// and its tetrahedra name its own points and registered regions.
fn check_mesh(
    m: &Model,
    name: &str,
    i: usize,
    e: &crate::mesh::MeshEntry,
) -> Result<(), NativeError> {
    let bad = |field: String, what: String| NativeError::Inconsistent {
        file: name.to_string(),
        field: format!("meshes[{i}].{field}"),
        what,
    };
    let t = &m.topology;
    for &r in &e.regions {
        if t.region_at(r as usize).is_none() {
            return Err(bad(
                "regions".into(),
                format!(
                    "mesh `{}` fills region {r}, which the model does not have",
                    e.name
                ),
            ));
        }
    }
    for &f in &e.faces {
        if t.face_at(f as usize).is_none() {
            return Err(bad(
                "faces".into(),
                format!(
                    "mesh `{}` conforms to face {f}, which the model does not have",
                    e.name
                ),
            ));
        }
    }
    let mesh = &e.mesh;
    if mesh.tet_region.len() != mesh.tets.len() {
        return Err(bad(
            "mesh.tet_region".into(),
            format!(
                "{} regions for {} tetrahedra",
                mesh.tet_region.len(),
                mesh.tets.len()
            ),
        ));
    }
    let n = mesh.points.len();
    for (k, (tet, r)) in mesh.tets.iter().zip(&mesh.tet_region).enumerate() {
        if let Some(v) = tet.iter().find(|&&v| v as usize >= n) {
            return Err(bad(
                format!("mesh.tets[{k}]"),
                format!("point {v} but the mesh has {n} points"),
            ));
        }
        if e.regions.binary_search(r).is_err() {
            return Err(bad(
                format!("mesh.tet_region[{k}]"),
                format!("region {r} is not among the mesh's regions {:?}", e.regions),
            ));
        }
    }
    Ok(())
}

/// Every coordinate of the file is finite (JSON cannot hold NaN, and a
/// model with one cannot be exported).
fn check_finite(name: &str, file: &ModelFile) -> Result<(), NativeError> {
    let bad = |field: String, what: String| NativeError::Inconsistent {
        file: name.to_string(),
        field,
        what,
    };
    let m = &file.model;
    for v in m.topology.vertices() {
        if let Some(p) = m.position(v) {
            if !p.is_finite() {
                return Err(bad(
                    format!("model.geometry.positions[{}]", v.0),
                    format!("position of {v:?} is not finite ({p})"),
                ));
            }
        }
    }
    let fixed = [
        ("model.geometry.origin", m.geometry.origin),
        ("bounds.min", file.bounds.min),
        ("bounds.max", file.bounds.max),
    ];
    for (field, p) in fixed {
        if !p.is_finite() {
            return Err(bad(field.into(), format!("{p} is not finite")));
        }
    }
    let scale = file.metric.scale;
    if !(scale.is_finite() && scale.min_element() > 0.0) {
        return Err(bad(
            "metric.scale".into(),
            format!("{scale} is not a positive factor on every axis"),
        ));
    }
    for (i, s) in file.sites.iter().enumerate() {
        if !s.position.is_finite() {
            return Err(bad(
                format!("sites[{i}].position"),
                format!("{} is not finite", s.position),
            ));
        }
    }
    Ok(())
}

/// Saves a model file at exactly `path`, atomically, in `format`.
///
/// ```
/// # use terrane::data::FormationTable;
/// # use terrane::geom::Aabb;
/// # use terrane::topology::Model;
/// # use glam::DVec3;
/// use terrane::model_file::{load_model, save_model, ModelFile, NativeFormat};
/// let dir = std::env::temp_dir().join(format!("terrane-native-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let file = ModelFile::new("m", Aabb { min: DVec3::ZERO, max: DVec3::ONE }, FormationTable::new(), Model::new());
/// let path = dir.join("m.bin");
/// save_model(&path, &file, NativeFormat::Binary).unwrap();
/// assert_eq!(load_model(&path).unwrap(), file);
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn save_model(path: &Path, file: &ModelFile, format: NativeFormat) -> Result<(), NativeError> {
    /// The atomic writer's error: its own I/O, or the encoder's.
    enum Failure {
        Io(std::io::Error),
        Native(NativeError),
    }
    impl From<std::io::Error> for Failure {
        fn from(e: std::io::Error) -> Self {
            Failure::Io(e)
        }
    }
    let name = path.display().to_string();
    check_finite(&name, file)?;
    crate::atomic::write_with(path, |w| {
        write_to(w, &name, file, format).map_err(Failure::Native)?;
        Ok(w.flush()?)
    })
    .map_err(|e| match e {
        Failure::Io(source) => NativeError::Write { file: name, source },
        Failure::Native(e) => e,
    })
}

/// Loads and checks the model file at exactly `path` (JSON or binary,
/// recognised from the content).
pub fn load_model(path: &Path) -> Result<ModelFile, NativeError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| NativeError::Read {
        file: name.clone(),
        source,
    })?;
    decode(&name, &bytes)
}

/// The model file `path` stands for: `path` itself when it names a file
/// (an existing one, or one ending in `.json`/`.bin`), else
/// `path/model.<ext>` of a model directory.
///
/// ```
/// use terrane::model_file::{model_path, NativeFormat};
/// use std::path::Path;
/// assert_eq!(model_path(Path::new("out/m.json"), NativeFormat::Binary), Path::new("out/m.json"));
/// assert_eq!(model_path(Path::new("no-such-dir/run1"), NativeFormat::Binary), Path::new("no-such-dir/run1/model.bin"));
/// ```
pub fn model_path(path: &Path, format: NativeFormat) -> PathBuf {
    if path.is_file() || (!path.is_dir() && NativeFormat::from_path(path).is_some()) {
        path.to_path_buf()
    } else {
        path.join(format!("{MODEL_STEM}.{}", format.extension()))
    }
}

/// Saves into a model directory (created if needed) as
/// `model.json`/`model.bin`, or at `path` itself when it names a file
/// (see [`model_path`]). When `path` names a file its extension decides
/// the encoding. Returns the file written.
///
/// ```
/// # use terrane::data::FormationTable;
/// # use terrane::geom::Aabb;
/// # use terrane::topology::Model;
/// # use glam::DVec3;
/// use terrane::model_file::{load_model_dir, save_model_dir, ModelFile, NativeFormat};
/// let dir = std::env::temp_dir().join(format!("terrane-native-dir-doc-{}", std::process::id()));
/// let file = ModelFile::new("m", Aabb { min: DVec3::ZERO, max: DVec3::ONE }, FormationTable::new(), Model::new());
/// let written = save_model_dir(&dir, &file, NativeFormat::Json).unwrap();
/// assert_eq!(written, dir.join("model.json"));
/// assert_eq!(load_model_dir(&dir).unwrap(), file);
/// assert_eq!(load_model_dir(&written).unwrap(), file);
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn save_model_dir(
    path: &Path,
    file: &ModelFile,
    format: NativeFormat,
) -> Result<PathBuf, NativeError> {
    let target = model_path(path, format);
    let format = NativeFormat::from_path(&target).unwrap_or(format);
    if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| NativeError::Write {
            file: dir.display().to_string(),
            source,
        })?;
    }
    save_model(&target, file, format)?;
    Ok(target)
}

/// Loads from a model directory (`model.bin`, else `model.json`) or from a
/// model file.
pub fn load_model_dir(path: &Path) -> Result<ModelFile, NativeError> {
    if path.is_dir() {
        for format in [NativeFormat::Binary, NativeFormat::Json] {
            let p = path.join(format!("{MODEL_STEM}.{}", format.extension()));
            if p.is_file() {
                return load_model(&p);
            }
        }
        return Err(NativeError::NoModel {
            dir: path.display().to_string(),
        });
    }
    load_model(path)
}
