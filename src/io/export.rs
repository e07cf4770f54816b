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
    /// Vertex positions, user coordinates.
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

fn formation_code(m: &Model, r: RegionId) -> i32 {
    m.formation(r).map_or(-1, |f| f.0 as i32)
}

impl SurfaceExport {
    /// The faces of `model`: outer loops via `face_loops`, regions via
    /// `face_regions`, kinds from the face kinds (a face with the exterior
    /// on one side is a box face, one with the same region on both sides
    /// is dangling).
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
        for f in t.faces() {
            let loops = t.face_loops(f);
            let mut ids = Vec::with_capacity(loops.len());
            for lp in &loops {
                let mut l = Vec::with_capacity(lp.len());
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
                            let i = out.points.len() as u32;
                            out.points.push(p);
                            index.insert(v, i);
                            i
                        }
                    };
                    l.push(i);
                }
                ids.push(l);
            }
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
    /// Formation names and colours.
    pub legend: Legend,
}

impl VolumeExport {
    /// A tetrahedral mesh of `model`'s regions in user coordinates (the
    /// mesh's local points plus its origin), with each tetrahedron's
    /// region, formation, and its smallest dihedral angle (degrees) as the
    /// quality.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::data::{Formation, FormationTable};
    /// use terrane::io::export::VolumeExport;
    /// use terrane::mesh::TetMesh;
    /// use terrane::topology::Model;
    /// let mut t = FormationTable::new();
    /// let g = t.insert(Formation::new("Granite")).unwrap();
    /// let mut m = Model::new();
    /// let r = m.add_region(Some(g));
    /// let mesh = TetMesh {
    ///     origin: DVec3::new(5e5, 7e6, 0.0),
    ///     points: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
    ///     tets: vec![[0, 1, 2, 3]],
    ///     tet_region: vec![r.0],
    ///     ..TetMesh::default()
    /// };
    /// let v = VolumeExport::from_mesh(&mesh, &m, &t);
    /// assert_eq!(v.points[1], DVec3::new(5e5 + 1.0, 7e6, 0.0));
    /// assert_eq!(v.formations, vec![0]);
    /// assert!((v.quality[0] - 54.7356).abs() < 1e-3);
    /// ```
    pub fn from_mesh(
        mesh: &crate::mesh::TetMesh,
        model: &Model,
        formations: &FormationTable,
    ) -> VolumeExport {
        let corners = |t: &[u32; 4]| t.map(|i| mesh.points[i as usize]);
        VolumeExport {
            points: mesh.points.iter().map(|&p| p + mesh.origin).collect(),
            tets: mesh.tets.clone(),
            regions: mesh.tet_region.clone(),
            formations: mesh
                .tet_region
                .iter()
                .map(|&r| formation_code(model, RegionId(r)))
                .collect(),
            // Angles from the local points: no digits lost to the offset.
            quality: mesh
                .tets
                .iter()
                .map(|t| crate::mesh::quality::min_dihedral(corners(t)))
                .collect(),
            legend: Legend::from_table(formations),
        }
    }

    /// Checks array lengths and indices.
    pub fn check(&self) -> Result<(), ExportError> {
        check_lengths(
            self.tets.len(),
            "tetrahedra",
            &[
                ("regions", self.regions.len(), false),
                ("formations", self.formations.len(), false),
                ("quality", self.quality.len(), true),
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

/// Triangulates a polygon with holes (`loops[0]` the outer boundary, the
/// others holes, running the other way) by ear clipping in its Newell
/// plane, holes first bridged to the outer loop. Degenerate polygons
/// (collinear, self-touching) still give `n − 2` triangles per simple
/// loop: when no ear is found the flattest corner is cut.
///
/// ```
/// use glam::DVec3;
/// use terrane::io::export::triangulate_with_holes;
/// // An L-shaped hexagon: a fan from vertex 0 would leave the outline.
/// let p = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)]
///     .map(|(x, y)| DVec3::new(x, y, 0.0));
/// let t = triangulate_with_holes(&p, &[vec![1, 2, 3, 4, 5, 0]]);
/// assert_eq!(t.len(), 4);
/// ```
pub fn triangulate_with_holes(points: &[DVec3], loops: &[Vec<u32>]) -> Vec<[u32; 3]> {
    let Some(outer) = loops.first() else {
        return Vec::new();
    };
    if outer.len() < 3 {
        return Vec::new();
    }
    if outer.len() == 3 && loops.len() == 1 {
        return vec![[outer[0], outer[1], outer[2]]];
    }
    // Project on the plane of the outer loop (Newell normal), in a frame
    // centred on its first point so UTM coordinates keep their digits.
    let o = points[outer[0] as usize];
    let local: Vec<DVec3> = outer.iter().map(|&i| points[i as usize] - o).collect();
    let mut n = DVec3::ZERO;
    for (i, &p) in local.iter().enumerate() {
        n += p.cross(local[(i + 1) % local.len()]);
    }
    let n = n.try_normalize().unwrap_or(DVec3::Z);
    let u = n.any_orthonormal_vector();
    let w = n.cross(u);
    let flat = |i: u32| {
        let p = points[i as usize] - o;
        (p.dot(u), p.dot(w))
    };
    let mut ring: Vec<u32> = outer.clone();
    // Holes, rightmost first (the classic bridging order).
    let mut holes: Vec<&Vec<u32>> = loops[1..].iter().filter(|h| h.len() >= 3).collect();
    holes.sort_by(|a, b| {
        let mx = |h: &Vec<u32>| h.iter().map(|&i| flat(i).0).fold(f64::MIN, f64::max);
        mx(b).total_cmp(&mx(a))
    });
    for h in holes {
        bridge(&mut ring, h, &flat);
    }
    ear_clip(&ring, &flat)
}

fn cross2(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> f64 {
    (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0)
}

fn segments_cross(a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)) -> bool {
    let (d1, d2) = (cross2(a, b, c), cross2(a, b, d));
    let (d3, d4) = (cross2(c, d, a), cross2(c, d, b));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Splices hole `h` into `ring` through a bridge from the hole's
/// rightmost vertex to the nearest ring vertex it can see.
fn bridge(ring: &mut Vec<u32>, h: &[u32], flat: &impl Fn(u32) -> (f64, f64)) {
    let (hi, _) = h
        .iter()
        .enumerate()
        .max_by(|a, b| flat(*a.1).0.total_cmp(&flat(*b.1).0))
        .expect("hole has vertices");
    let m = flat(h[hi]);
    let edges: Vec<(u32, u32)> = (0..ring.len())
        .map(|i| (ring[i], ring[(i + 1) % ring.len()]))
        .chain((0..h.len()).map(|i| (h[i], h[(i + 1) % h.len()])))
        .collect();
    let mut best: Option<(f64, usize)> = None;
    for (k, &r) in ring.iter().enumerate() {
        let p = flat(r);
        let d = (p.0 - m.0).powi(2) + (p.1 - m.1).powi(2);
        if best.is_some_and(|(bd, _)| bd <= d) {
            continue;
        }
        let visible = edges.iter().all(|&(a, b)| {
            a == r || b == r || a == h[hi] || b == h[hi] || !segments_cross(m, p, flat(a), flat(b))
        });
        if visible {
            best = Some((d, k));
        }
    }
    let k = best.map_or(0, |(_, k)| k);
    let mut spliced = Vec::with_capacity(ring.len() + h.len() + 2);
    spliced.extend_from_slice(&ring[..=k]);
    for j in 0..=h.len() {
        spliced.push(h[(hi + j) % h.len()]);
    }
    spliced.push(ring[k]);
    spliced.extend_from_slice(&ring[k + 1..]);
    *ring = spliced;
}

/// Ear clipping of a simple (possibly bridged) ring, counter-clockwise in
/// the flat frame.
fn ear_clip(ring: &[u32], flat: &impl Fn(u32) -> (f64, f64)) -> Vec<[u32; 3]> {
    let mut idx: Vec<u32> = ring.to_vec();
    let mut out = Vec::with_capacity(ring.len().saturating_sub(2));
    while idx.len() > 3 {
        let n = idx.len();
        let mut cut = None;
        let mut flattest = (f64::MIN, 0);
        for i in 0..n {
            let (a, b, c) = (idx[(i + n - 1) % n], idx[i], idx[(i + 1) % n]);
            let (pa, pb, pc) = (flat(a), flat(b), flat(c));
            let turn = cross2(pa, pb, pc);
            if turn > flattest.0 {
                flattest = (turn, i);
            }
            if turn <= 0.0 {
                continue;
            }
            let inside = idx.iter().any(|&q| {
                if q == a || q == b || q == c {
                    return false;
                }
                let pq = flat(q);
                cross2(pa, pb, pq) >= 0.0 && cross2(pb, pc, pq) >= 0.0 && cross2(pc, pa, pq) >= 0.0
            });
            if !inside {
                cut = Some(i);
                break;
            }
        }
        let i = cut.unwrap_or(flattest.1);
        out.push([idx[(i + n - 1) % n], idx[i], idx[(i + 1) % n]]);
        idx.remove(i);
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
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

    fn area(points: &[DVec3], t: &[[u32; 3]]) -> f64 {
        t.iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| points[i as usize]);
                (b - a).cross(c - a).z / 2.0
            })
            .sum()
    }

    #[test]
    fn ear_clipping_covers_non_convex_polygons_with_holes() {
        // A 4 × 4 square with a 1 × 1 hole in it, at UTM coordinates.
        let o = DVec3::new(500_000.0, 7_000_000.0, 12.0);
        let sq = |x0: f64, y0: f64, s: f64| {
            [(0., 0.), (s, 0.), (s, s), (0., s)].map(|(x, y)| o + DVec3::new(x0 + x, y0 + y, 0.0))
        };
        let mut pts = sq(0.0, 0.0, 4.0).to_vec();
        pts.extend(sq(1.5, 1.5, 1.0));
        let t = triangulate_with_holes(&pts, &[vec![0, 1, 2, 3], vec![7, 6, 5, 4]]);
        // 4 + 4 vertices, one hole: 8 + 2·1 − 2 triangles.
        assert_eq!(t.len(), 8);
        assert!((area(&pts, &t) - 15.0).abs() < 1e-6);
        assert!(t.iter().all(|t| {
            let [a, b, c] = t.map(|i| pts[i as usize]);
            (b - a).cross(c - a).z > 0.0
        }));
        // A comb (non-convex): every triangle inside, total area exact.
        let comb: Vec<DVec3> = [
            (0., 0.),
            (5., 0.),
            (5., 2.),
            (4., 2.),
            (4., 1.),
            (3., 1.),
            (3., 2.),
            (0., 2.),
        ]
        .iter()
        .map(|&(x, y)| DVec3::new(x, y, 0.0))
        .collect();
        let t = triangulate_with_holes(&comb, &[(0..8).collect()]);
        assert_eq!(t.len(), 6);
        assert!((area(&comb, &t) - 9.0).abs() < 1e-12);
    }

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
