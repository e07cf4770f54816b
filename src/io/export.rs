//! The neutral structures every writer reads: [`SurfaceExport`] (the faces
//! of a model's boundary representation) and [`VolumeExport`] (a
//! tetrahedral mesh), in user coordinates, with region, formation and kind
//! per cell.
//!
//! A writer never looks at the topology: a new output of the model (a
//! smoothed one, a decimated one, a mesh) only has to fill one of these.
//! Formats and their files: see [`ExportFormat`].

use glam::DVec3;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

use crate::data::{FormationTable, Rgb};
use crate::geom::polygon::triangulate_with_holes;
use crate::topology::{FaceKind, Model, RegionId, VertexId};

/// What a face of the model stands for, as written in the `kind` arrays
/// and used to group faces into objects.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SurfaceKind {
    /// A contact between two regions (two formations, or two regions of
    /// one formation).
    Interface,
    /// A fault face between two regions.
    Fault,
    /// A face of the model box (the exterior on one side).
    Box,
    /// A face with one region on both sides (a fault ending inside a
    /// formation).
    Dangling,
}

impl SurfaceKind {
    /// The code written to `kind` cell arrays: 0 interface, 1 fault,
    /// 2 box, 3 dangling.
    ///
    /// ```
    /// use terrane::io::export::SurfaceKind;
    /// assert_eq!(SurfaceKind::Box.code(), 2);
    /// assert_eq!(SurfaceKind::from_code(3), Some(SurfaceKind::Dangling));
    /// ```
    pub fn code(self) -> u8 {
        match self {
            SurfaceKind::Interface => 0,
            SurfaceKind::Fault => 1,
            SurfaceKind::Box => 2,
            SurfaceKind::Dangling => 3,
        }
    }

    /// The kind of a code, if valid.
    pub fn from_code(c: u8) -> Option<SurfaceKind> {
        Some(match c {
            0 => SurfaceKind::Interface,
            1 => SurfaceKind::Fault,
            2 => SurfaceKind::Box,
            3 => SurfaceKind::Dangling,
            _ => return None,
        })
    }

    /// Lower-case name (`interface`, `fault`, `box`, `dangling`).
    pub fn name(self) -> &'static str {
        match self {
            SurfaceKind::Interface => "interface",
            SurfaceKind::Fault => "fault",
            SurfaceKind::Box => "box",
            SurfaceKind::Dangling => "dangling",
        }
    }

    /// Is it a fault (between regions or dangling)?
    pub fn is_fault(self) -> bool {
        matches!(self, SurfaceKind::Fault | SurfaceKind::Dangling)
    }
}

/// Errors of the writers; each names the file or the array at fault.
#[derive(Debug, Error)]
pub enum ExportError {
    /// The file could not be written (nothing is left behind).
    #[error("{file}: cannot write: {source}")]
    Io {
        /// File name.
        file: String,
        /// OS error.
        source: std::io::Error,
    },
    /// A vertex of an exported face has no position.
    #[error("cannot export face F{face}: vertex V{vertex} has no position; set it with Model::add_vertex or geometry.positions")]
    MissingPosition {
        /// Face id.
        face: u32,
        /// Vertex id.
        vertex: u32,
    },
    /// The arrays of an export structure disagree.
    #[error("invalid export data: field `{field}`: {what}")]
    Invalid {
        /// The array (`tets[4]`, `quality`, …).
        field: String,
        /// What is wrong.
        what: String,
    },
    /// A format name that is not known.
    #[error("unknown export format `{name}`; known formats: {known}")]
    UnknownFormat {
        /// The name given.
        name: String,
        /// The names accepted.
        known: String,
    },
    /// The format cannot hold what was asked (a volume mesh in PLG).
    #[error("the {format} writer does not write {what}; use one of: {instead}")]
    Unsupported {
        /// Format name.
        format: String,
        /// What was asked.
        what: String,
        /// Formats that can.
        instead: String,
    },
}

impl ExportError {
    /// An I/O error on `path`.
    pub fn io(path: &Path, source: std::io::Error) -> ExportError {
        ExportError::Io {
            file: path.display().to_string(),
            source,
        }
    }
}

/// Writes `path` atomically with `fill`, naming `path` in any I/O error.
pub(crate) fn write_file(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<PathBuf, ExportError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| ExportError::io(dir, e))?;
    }
    super::atomic::write_with(path, fill).map_err(|e| ExportError::io(path, e))?;
    Ok(path.to_path_buf())
}

/// `name` with every character that is not ASCII alphanumeric, `_`, `-`
/// or `.` replaced by `_`: safe as a file name on every system.
///
/// ```
/// assert_eq!(terrane::io::export::file_safe("Brioverian/upper unit"), "Brioverian_upper_unit");
/// ```
pub fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Formation names and colours as the writers need them: formation id
/// `i` (≥ 0) is entry `i`; `-1` (no formation) has its own name and grey.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Legend {
    /// Name of each formation id.
    pub names: Vec<String>,
    /// Colour of each formation id.
    pub colors: Vec<Rgb>,
}

impl Legend {
    /// The names and colours of a formation table.
    pub fn from_table(t: &FormationTable) -> Legend {
        Legend {
            names: t.formations().iter().map(|f| f.name.clone()).collect(),
            colors: t.formations().iter().map(|f| f.color).collect(),
        }
    }

    /// The name of formation id `f` (`exterior` for -1, `formation_<f>`
    /// past the table).
    ///
    /// ```
    /// use terrane::io::export::Legend;
    /// let l = Legend { names: vec!["granite".into()], colors: vec![] };
    /// assert_eq!((l.name(0), l.name(-1).as_str()), ("granite".to_string(), "exterior"));
    /// ```
    pub fn name(&self, f: i32) -> String {
        if f < 0 {
            return "exterior".into();
        }
        self.names
            .get(f as usize)
            .cloned()
            .unwrap_or_else(|| format!("formation_{f}"))
    }

    /// The colour of formation id `f` (grey for -1 or unknown ids).
    pub fn color(&self, f: i32) -> Rgb {
        usize::try_from(f)
            .ok()
            .and_then(|i| self.colors.get(i).copied())
            .unwrap_or(Rgb([160, 160, 160]))
    }
}

/// The faces of a model as polygons in user coordinates.
///
/// Each polygon runs counter-clockwise about its face's normal, which
/// points from `regions[i][1]` (back) into `regions[i][0]` (front). A
/// face with holes is exported as its triangulation (one polygon per
/// triangle, same `face`), because VTK, OBJ, VRML and PLG polygons have no
/// holes.
///
/// ```
/// # use glam::DVec3;
/// use terrane::data::{Formation, FormationId, FormationTable};
/// use terrane::io::export::{SurfaceExport, SurfaceKind};
/// use terrane::topology::{Model, RegionId};
/// let mut formations = FormationTable::new();
/// formations.insert(Formation::new("granite")).unwrap();
/// let mut m = Model::new();
/// let r = m.add_region(Some(FormationId(0)));
/// let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
/// let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x)).collect();
/// for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
///     m.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r).unwrap();
/// }
/// let s = SurfaceExport::from_model(&m, &formations).unwrap();
/// assert_eq!((s.points.len(), s.polygons.len()), (4, 4));
/// assert!(s.kinds.iter().all(|&k| k == SurfaceKind::Box));
/// assert_eq!(s.formations[0], [-1, 0]);
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceExport {
    /// Vertex positions, user coordinates; model vertices at one point
    /// in these coordinates share it ([`SurfaceExport::from_model`]).
    pub points: Vec<DVec3>,
    /// Polygons: indices into `points`.
    pub polygons: Vec<Vec<u32>>,
    /// The model face of each polygon.
    pub faces: Vec<u32>,
    /// `[front, back]` region ids of each polygon.
    pub regions: Vec<[u32; 2]>,
    /// `[front, back]` formation ids (`-1` for none: the exterior).
    pub formations: Vec<[i32; 2]>,
    /// Kind of each polygon.
    pub kinds: Vec<SurfaceKind>,
    /// Formation names and colours.
    pub legend: Legend,
}

/// The formation code of region `r` in the exports: its formation id,
/// `-1` for none (the exterior).
pub fn formation_code(m: &Model, r: RegionId) -> i32 {
    m.formation(r).map_or(-1, |f| f.0 as i32)
}

impl SurfaceExport {
    /// The faces of `model`: outer loops via `face_loops`, regions via
    /// `face_regions`, kinds from the face kinds (a face with the exterior
    /// on one side is a box face, one with the same region on both sides
    /// is dangling). Vertices that are one point in world coordinates are
    /// welded and faces left without area by that are skipped; faces with
    /// holes are triangulated exactly ([`triangulate_with_holes`]).
    pub fn from_model(
        model: &Model,
        formations: &FormationTable,
    ) -> Result<SurfaceExport, ExportError> {
        let t = &model.topology;
        let mut out = SurfaceExport {
            legend: Legend::from_table(formations),
            ..SurfaceExport::default()
        };
        let mut index: HashMap<VertexId, u32> = HashMap::new();
        let mut at_point: HashMap<[u64; 3], u32> = HashMap::new();
        for f in t.faces() {
            let loops = t.face_loops(f);
            let mut ids = Vec::with_capacity(loops.len());
            for lp in &loops {
                let mut l: Vec<u32> = Vec::with_capacity(lp.len());
                for &v in lp {
                    let i = match index.get(&v) {
                        Some(&i) => i,
                        None => {
                            let p =
                                model
                                    .world_position(v)
                                    .ok_or(ExportError::MissingPosition {
                                        face: f.0,
                                        vertex: v.0,
                                    })?;
                            let n = out.points.len() as u32;
                            let i = *at_point.entry(p.to_array().map(f64::to_bits)).or_insert(n);
                            if i == n {
                                out.points.push(p);
                            }
                            index.insert(v, i);
                            i
                        }
                    };
                    if l.last() != Some(&i) {
                        l.push(i);
                    }
                }
                while l.len() > 1 && l.first() == l.last() {
                    l.pop();
                }
                ids.push(l);
            }
            // Vertices nanometres apart (Voronoi models have such edges)
            // are one point in world coordinates, where a metre-sized
            // UTM value keeps only ~1e-9 m: they are welded, like an edge
            // collapse, and a face left with fewer than three corners is
            // not written (its neighbours now share its remaining edge, so
            // shells stay closed); a hole that collapsed is dropped.
            if ids[0].len() < 3 {
                continue;
            }
            ids.retain(|l| l.len() >= 3);
            let (front, back) = t.face_regions(f);
            let kind = if front == back {
                SurfaceKind::Dangling
            } else if front == RegionId::EXTERIOR
                || back == RegionId::EXTERIOR
                || *model.attributes.face_kind.get(f) == FaceKind::ModelBox
            {
                SurfaceKind::Box
            } else if *model.attributes.face_kind.get(f) == FaceKind::Fault {
                SurfaceKind::Fault
            } else {
                SurfaceKind::Interface
            };
            let polys = if ids.len() == 1 {
                ids
            } else {
                triangulate_with_holes(&out.points, &ids)
                    .into_iter()
                    .map(|t| t.to_vec())
                    .collect()
            };
            for p in polys {
                out.polygons.push(p);
                out.faces.push(f.0);
                out.regions.push([front.0, back.0]);
                out.formations
                    .push([formation_code(model, front), formation_code(model, back)]);
                out.kinds.push(kind);
            }
        }
        Ok(out)
    }

    /// The number of polygons.
    pub fn len(&self) -> usize {
        self.polygons.len()
    }

    /// No polygon?
    pub fn is_empty(&self) -> bool {
        self.polygons.is_empty()
    }

    /// Checks that every per-polygon array has one entry per polygon and
    /// every index is a point.
    pub fn check(&self) -> Result<(), ExportError> {
        check_lengths(
            self.polygons.len(),
            "polygons",
            &[
                ("faces", self.faces.len(), false),
                ("regions", self.regions.len(), false),
                ("formations", self.formations.len(), false),
                ("kinds", self.kinds.len(), false),
            ],
        )?;
        check_indices(
            self.polygons.iter().map(|p| p.as_slice()),
            "polygons",
            3,
            self.points.len(),
        )?;
        check_points(&self.points)
    }

    /// The polygons `keep` (indices, in that order) with only the points
    /// they use, renumbered in order of first use.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::io::export::{Legend, SurfaceExport, SurfaceKind};
    /// let s = SurfaceExport {
    ///     points: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
    ///     polygons: vec![vec![0, 1, 2], vec![1, 3, 2]], faces: vec![4, 5],
    ///     regions: vec![[0, 1]; 2], formations: vec![[-1, 0]; 2],
    ///     kinds: vec![SurfaceKind::Box; 2], legend: Legend::default(),
    /// };
    /// let t = s.subset(&[1]);
    /// assert_eq!((t.points, t.polygons, t.faces), (vec![DVec3::X, DVec3::Z, DVec3::Y], vec![vec![0, 1, 2]], vec![5]));
    /// ```
    pub fn subset(&self, keep: &[usize]) -> SurfaceExport {
        let mut map: HashMap<u32, u32> = HashMap::new();
        let mut out = SurfaceExport {
            legend: self.legend.clone(),
            ..SurfaceExport::default()
        };
        for &i in keep {
            let poly = self.polygons[i]
                .iter()
                .map(|&p| {
                    *map.entry(p).or_insert_with(|| {
                        out.points.push(self.points[p as usize]);
                        out.points.len() as u32 - 1
                    })
                })
                .collect();
            out.polygons.push(poly);
            out.faces.push(self.faces[i]);
            out.regions.push(self.regions[i]);
            out.formations.push(self.formations[i]);
            out.kinds.push(self.kinds[i]);
        }
        out
    }

    /// Fan-free triangulation of every polygon (ear clipping in the plane
    /// of the polygon, so smoothed non-convex faces stay inside their
    /// outline), with the polygon each triangle comes from.
    pub fn triangles(&self) -> Vec<([u32; 3], usize)> {
        let mut out = Vec::new();
        for (i, p) in self.polygons.iter().enumerate() {
            for t in triangulate_with_holes(&self.points, std::slice::from_ref(p)) {
                out.push((t, i));
            }
        }
        out
    }

    /// The polygons bounding region `r`, each oriented outward (reversed
    /// where `r` is the front region). A dangling face inside `r` comes
    /// twice, once per side, so the shell stays closed.
    pub fn region_shell(&self, r: u32) -> Vec<Vec<u32>> {
        let mut out = Vec::new();
        for (i, p) in self.polygons.iter().enumerate() {
            let [front, back] = self.regions[i];
            if back == r {
                out.push(p.clone());
            }
            if front == r {
                out.push(p.iter().rev().copied().collect());
            }
        }
        out
    }

    /// Region ids that bound at least one polygon, the exterior excluded,
    /// with their formation id, in id order.
    pub fn regions_with_formation(&self) -> Vec<(u32, i32)> {
        let mut m = std::collections::BTreeMap::new();
        for (r, f) in self.regions.iter().zip(&self.formations) {
            for k in 0..2 {
                if r[k] != RegionId::EXTERIOR.0 {
                    m.insert(r[k], f[k]);
                }
            }
        }
        m.into_iter().collect()
    }

    /// The objects of the model as GOCAD, OBJ and VRML name them: one per
    /// kind and pair of formations, named `formationA__formationB` (box
    /// faces `formation__box`, faults with `__fault` appended, dangling
    /// faults `formation__fault`), with the polygons of each.
    ///
    /// ```
    /// use terrane::io::export::{SurfaceExport, SurfaceKind, Legend};
    /// let s = SurfaceExport {
    ///     points: vec![], polygons: vec![vec![], vec![]], faces: vec![0, 1],
    ///     regions: vec![[2, 1], [1, 0]], formations: vec![[1, 0], [-1, 0]],
    ///     kinds: vec![SurfaceKind::Interface, SurfaceKind::Box],
    ///     legend: Legend { names: vec!["lower".into(), "upper".into()], colors: vec![] },
    /// };
    /// let g = s.groups();
    /// assert_eq!(g[0].name, "lower__upper");
    /// assert_eq!(g[1].name, "lower__box");
    /// ```
    pub fn groups(&self) -> Vec<SurfaceGroup> {
        let mut by_key: std::collections::BTreeMap<(SurfaceKind, i32, i32), Vec<usize>> =
            Default::default();
        for (i, (&k, f)) in self.kinds.iter().zip(&self.formations).enumerate() {
            let (a, b) = (f[0].min(f[1]), f[0].max(f[1]));
            by_key.entry((k, a, b)).or_default().push(i);
        }
        by_key
            .into_iter()
            .map(|((kind, a, b), polygons)| {
                let (na, nb) = (self.legend.name(a), self.legend.name(b));
                let name = match kind {
                    SurfaceKind::Interface => format!("{na}__{nb}"),
                    SurfaceKind::Fault => format!("{na}__{nb}__fault"),
                    SurfaceKind::Box => format!("{nb}__box"),
                    SurfaceKind::Dangling => format!("{na}__fault"),
                };
                // The formation that colours the group: the one inside the
                // model for box faces, the older (lower id) otherwise.
                let formation = if a < 0 { b } else { a };
                SurfaceGroup {
                    name,
                    kind,
                    formations: [a, b],
                    formation,
                    polygons,
                }
            })
            .collect()
    }
}

impl SurfaceExport {
    /// The traces of the model's surfaces on its box: for every group of
    /// [`SurfaceExport::groups`] that is not a box group, the polygon
    /// edges it shares with a box polygon — where a contact or a fault
    /// outcrops on the map and on the box's sections. Segments are point
    /// index pairs, each once, in the order found.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::io::export::{Legend, SurfaceExport, SurfaceKind};
    /// // An interface quad whose edge 0–1 lies on a box face.
    /// let s = SurfaceExport {
    ///     points: vec![DVec3::ZERO, DVec3::X, DVec3::ONE, DVec3::Y, DVec3::NEG_Z],
    ///     polygons: vec![vec![0, 1, 2, 3], vec![1, 0, 4]], faces: vec![0, 1],
    ///     regions: vec![[2, 1], [0, 1]], formations: vec![[1, 0], [-1, 0]],
    ///     kinds: vec![SurfaceKind::Interface, SurfaceKind::Box],
    ///     legend: Legend { names: vec!["lower".into(), "upper".into()], colors: vec![] },
    /// };
    /// let t = s.traces();
    /// assert_eq!((t[0].name.as_str(), t[0].segments.clone()), ("lower__upper", vec![[0, 1]]));
    /// ```
    pub fn traces(&self) -> Vec<Trace> {
        let mut on_box: std::collections::HashSet<(u32, u32)> = Default::default();
        let edges = |p: &Vec<u32>| {
            let n = p.len();
            (0..n)
                .map(move |i| (p[i], p[(i + 1) % n]))
                .map(|(a, b)| (a.min(b), a.max(b)))
                .collect::<Vec<_>>()
        };
        for (p, k) in self.polygons.iter().zip(&self.kinds) {
            if *k == SurfaceKind::Box {
                on_box.extend(edges(p));
            }
        }
        let mut out = Vec::new();
        for g in self.groups() {
            if g.kind == SurfaceKind::Box {
                continue;
            }
            let mut seen = std::collections::HashSet::new();
            let mut segments = Vec::new();
            for &i in &g.polygons {
                for e in edges(&self.polygons[i]) {
                    if on_box.contains(&e) && seen.insert(e) {
                        segments.push([e.0, e.1]);
                    }
                }
            }
            if !segments.is_empty() {
                out.push(Trace {
                    name: g.name,
                    kind: g.kind,
                    formations: g.formations,
                    segments,
                });
            }
        }
        out
    }
}

/// The trace of one surface group on the model box
/// ([`SurfaceExport::traces`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// The group's name (`formationA__formationB`, …).
    pub name: String,
    /// The group's kind.
    pub kind: SurfaceKind,
    /// The group's formation ids.
    pub formations: [i32; 2],
    /// Segments as pairs of indices into the export's points.
    pub segments: Vec<[u32; 2]>,
}

/// One named object of a [`SurfaceExport`] ([`SurfaceExport::groups`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceGroup {
    /// `formationA__formationB`, …
    pub name: String,
    /// Kind of all its polygons.
    pub kind: SurfaceKind,
    /// The two formation ids, smaller first (`-1` for the exterior).
    pub formations: [i32; 2],
    /// The formation whose colour the object takes.
    pub formation: i32,
    /// Indices into the export's polygons.
    pub polygons: Vec<usize>,
}

/// A tetrahedral mesh in user coordinates, with region, formation and a
/// quality measure per tetrahedron.
///
/// ```
/// use glam::DVec3;
/// use terrane::io::export::VolumeExport;
/// let v = VolumeExport {
///     points: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
///     tets: vec![[0, 1, 2, 3]],
///     regions: vec![1],
///     formations: vec![0],
///     quality: vec![0.8],
///     relative_age: vec![],
///     legend: Default::default(),
/// };
/// v.check().unwrap();
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VolumeExport {
    /// Vertex positions, user coordinates.
    pub points: Vec<DVec3>,
    /// Tetrahedra, positively oriented (indices into `points`).
    pub tets: Vec<[u32; 4]>,
    /// Region of each tetrahedron.
    pub regions: Vec<u32>,
    /// Formation of each tetrahedron (`-1` for none).
    pub formations: Vec<i32>,
    /// A quality measure per tetrahedron (e.g. radius ratio); empty when
    /// not computed.
    pub quality: Vec<f64>,
    /// Relative geological age per tetrahedron (a stratigraphic mesh,
    /// [`crate::mesh::stratigraphic`]); empty when not computed.
    pub relative_age: Vec<f64>,
    /// Formation names and colours.
    pub legend: Legend,
}

impl VolumeExport {
    /// Checks array lengths and indices.
    pub fn check(&self) -> Result<(), ExportError> {
        check_lengths(
            self.tets.len(),
            "tetrahedra",
            &[
                ("regions", self.regions.len(), false),
                ("formations", self.formations.len(), false),
                ("quality", self.quality.len(), true),
                ("relative_age", self.relative_age.len(), true),
            ],
        )?;
        check_indices(
            self.tets.iter().map(|t| t.as_slice()),
            "tets",
            4,
            self.points.len(),
        )?;
        check_points(&self.points)
    }
}

/// Every per-cell array has `n` entries (an optional one may be empty).
fn check_lengths(n: usize, cells: &str, arrays: &[(&str, usize, bool)]) -> Result<(), ExportError> {
    for &(field, len, optional) in arrays {
        if len != n && !(optional && len == 0) {
            return Err(ExportError::Invalid {
                field: field.into(),
                what: format!("{len} entries for {n} {cells}"),
            });
        }
    }
    Ok(())
}

fn check_indices<'a>(
    cells: impl Iterator<Item = &'a [u32]>,
    field: &str,
    min_len: usize,
    points: usize,
) -> Result<(), ExportError> {
    for (i, c) in cells.enumerate() {
        if c.len() < min_len {
            return Err(ExportError::Invalid {
                field: format!("{field}[{i}]"),
                what: format!("{} vertices, at least {min_len} needed", c.len()),
            });
        }
        if let Some(&bad) = c.iter().find(|&&k| k as usize >= points) {
            return Err(ExportError::Invalid {
                field: format!("{field}[{i}]"),
                what: format!("point index {bad} out of range ({points} points)"),
            });
        }
    }
    Ok(())
}

fn check_points(points: &[DVec3]) -> Result<(), ExportError> {
    match points.iter().position(|p| !p.is_finite()) {
        Some(i) => Err(ExportError::Invalid {
            field: format!("points[{i}]"),
            what: format!("{} is not finite", points[i]),
        }),
        None => Ok(()),
    }
}

/// The output formats of `terrane export`, with the files each writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ExportFormat {
    /// VTK XML unstructured grid (`.vtu`).
    Vtu,
    /// VTK XML poly data (`.vtp`).
    Vtp,
    /// VTK XML multiblock (`.vtm`) with one `.vtp` per kind of surface.
    Vtm,
    /// ParaView collection (`.pvd`) with one `.vtp` per kind of surface.
    Pvd,
    /// Legacy VTK ASCII (`.vtk`).
    Vtk,
    /// GOCAD ASCII: TSurf per interface, TSolid for meshes (`.ts`, `.so`).
    Gocad,
    /// Wavefront OBJ with a `.mtl` of formation colours.
    Obj,
    /// VRML 2.0 (`.wrl`).
    Vrml,
    /// REND386 / MMT polygon file (`.plg`).
    Plg,
    /// ASCII STL, one closed solid per region (`.stl`).
    Stl,
    /// The native model file (`.json` or `.bin`).
    Native,
}

impl ExportFormat {
    /// Every format, in the order `--help` lists them.
    pub const ALL: [ExportFormat; 11] = [
        ExportFormat::Vtu,
        ExportFormat::Vtp,
        ExportFormat::Vtm,
        ExportFormat::Pvd,
        ExportFormat::Vtk,
        ExportFormat::Gocad,
        ExportFormat::Obj,
        ExportFormat::Vrml,
        ExportFormat::Plg,
        ExportFormat::Stl,
        ExportFormat::Native,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ExportFormat::Vtu => "vtu",
            ExportFormat::Vtp => "vtp",
            ExportFormat::Vtm => "vtm",
            ExportFormat::Pvd => "pvd",
            ExportFormat::Vtk => "vtk",
            ExportFormat::Gocad => "gocad",
            ExportFormat::Obj => "obj",
            ExportFormat::Vrml => "vrml",
            ExportFormat::Plg => "plg",
            ExportFormat::Stl => "stl",
            ExportFormat::Native => "native",
        }
    }

    /// The file extension of its main file.
    pub fn extension(self) -> &'static str {
        match self {
            ExportFormat::Gocad => "ts",
            ExportFormat::Vrml => "wrl",
            ExportFormat::Native => "json",
            f => f.name(),
        }
    }

    /// The format of a command-line name (case-insensitive; `ts`, `wrl`,
    /// `json`, `bin` are accepted too).
    ///
    /// ```
    /// use terrane::io::export::ExportFormat;
    /// assert_eq!(ExportFormat::from_name("VTU").unwrap(), ExportFormat::Vtu);
    /// let e = ExportFormat::from_name("dxf").unwrap_err();
    /// assert!(e.to_string().contains("vtu, vtp"));
    /// ```
    pub fn from_name(name: &str) -> Result<ExportFormat, ExportError> {
        let n = name.to_ascii_lowercase();
        let alias = match n.as_str() {
            "ts" | "tsurf" => Some(ExportFormat::Gocad),
            "wrl" => Some(ExportFormat::Vrml),
            "json" | "bin" => Some(ExportFormat::Native),
            _ => None,
        };
        alias
            .or_else(|| ExportFormat::ALL.into_iter().find(|f| f.name() == n))
            .ok_or_else(|| ExportError::UnknownFormat {
                name: name.to_string(),
                known: ExportFormat::names(),
            })
    }

    /// `vtu, vtp, …`: the accepted names.
    pub fn names() -> String {
        ExportFormat::ALL.map(|f| f.name()).join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_name_interfaces_by_formation_pair() {
        let s = SurfaceExport {
            points: vec![],
            polygons: vec![vec![]; 4],
            faces: vec![0, 1, 2, 3],
            regions: vec![[2, 1], [1, 2], [2, 2], [0, 1]],
            formations: vec![[1, 0], [0, 1], [1, 1], [-1, 0]],
            kinds: vec![
                SurfaceKind::Interface,
                SurfaceKind::Interface,
                SurfaceKind::Dangling,
                SurfaceKind::Box,
            ],
            legend: Legend {
                names: vec!["lower".into(), "upper".into()],
                colors: vec![],
            },
        };
        let g = s.groups();
        let names: Vec<_> = g.iter().map(|g| g.name.as_str()).collect();
        assert_eq!(names, ["lower__upper", "lower__box", "upper__fault"]);
        assert_eq!(g[0].polygons, vec![0, 1]);
        assert_eq!(g[1].formation, 0);
    }

    #[test]
    fn check_names_the_bad_array() {
        let v = VolumeExport {
            points: vec![DVec3::ZERO; 4],
            tets: vec![[0, 1, 2, 4]],
            regions: vec![1],
            formations: vec![0],
            quality: vec![],
            relative_age: vec![],
            legend: Legend::default(),
        };
        let e = v.check().unwrap_err().to_string();
        assert!(e.contains("tets[0]") && e.contains("index 4"), "{e}");
        let v = VolumeExport {
            tets: vec![[0, 1, 2, 3]],
            regions: vec![],
            ..v
        };
        assert!(v.check().unwrap_err().to_string().contains("`regions`"));
    }
}
