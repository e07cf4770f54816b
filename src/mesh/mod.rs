//! Tetrahedral meshes of model regions, as *attributes of regions* (Mello &
//! Cavalcanti, "Mesh Generation and Management"): one model can carry
//! several meshes — different resolutions, different back ends — each
//! knowing which regions and faces it realises ([`MeshSet`]).
//!
//! ```text
//! topology::Model ──Plc::from_model──► Plc (points, facets, seeds) ──validate──►
//!    ├── native: TetGen `tetrahedralize` ("pzQ" + q, a, Y, A) ──┐
//!    └── pure:   conforming Delaunay (conform) ─────────────────┴─► TetMesh
//! TetMesh ──quality──► QualityReport     ──smooth──► TetMesh (interior nodes moved)
//!         ──order────► Permutation (interior-first, reverse Cuthill–McKee)
//! ```
//!
//! All regions are meshed at once, so each interface is one set of
//! triangles shared node for node by the regions on its two sides.
//!
//! ```
//! use terrane::mesh::{mesh_model, MeshBackend, MeshConfig};
//! use terrane::mesh::testing::stacked_boxes;
//! let (model, [lower, upper]) = stacked_boxes();
//! let cfg = MeshConfig { backend: MeshBackend::Pure, quality: Some(2.0), ..MeshConfig::default() };
//! let (mesh, report) = mesh_model(&model, &cfg).unwrap();
//! assert!((mesh.region_volume(lower) - 1.0).abs() < 1e-12);
//! assert!((mesh.region_volume(upper) - 1.0).abs() < 1e-12);
//! assert!(report.quality.max_radius_edge <= 2.0);
//! ```

pub mod conform;
pub mod lattice;
pub mod order;
pub mod plc;
pub mod poly;
pub mod quality;
pub mod registry;
pub mod smooth;
pub mod stratigraphic;
pub mod testing;
mod tetgen;
pub mod validate;

pub use conform::{PureConfig, PureReport};
pub use order::{Ordering, Permutation};
pub use plc::{Facet, Plc, RegionSeed};
pub use quality::{Histogram, MeshQuality, QualityReport};
pub use registry::{MeshEntry, MeshSet};
pub use smooth::{SmoothConfig, SmoothReport};

use crate::data::FormationTable;
use crate::delaunay::DelaunayError;
use crate::geom::tet_volume;
use crate::io::export::{formation_code, Legend, VolumeExport};
use crate::topology::{FaceId, Model, RegionId, VertexId};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why a PLC could not be meshed. Every variant is decided before TetGen
/// is called, except [`MeshError::Native`].
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MeshError {
    /// The model has no faces.
    #[error("the model has no faces to mesh")]
    Empty,
    /// A vertex of a face has no position.
    #[error(
        "vertex {vertex:?} has no position; set one with Model::add_vertex or geometry.positions"
    )]
    MissingPosition {
        /// The vertex.
        vertex: VertexId,
    },
    /// A face has inner loops; facets with holes are not supported.
    #[error("face {face:?} has {loops} loops; split it into faces without holes before meshing")]
    FaceWithHoles {
        /// The face.
        face: FaceId,
        /// Its number of loops.
        loops: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("point {point} has a non-finite coordinate")]
    NonFinite {
        /// Point index.
        point: usize,
    },
    /// Two points have the same coordinates.
    #[error("points {first} and {second} coincide at {point}; merge them into one vertex")]
    DuplicateVertices {
        /// The first index.
        first: usize,
        /// The later index.
        second: usize,
        /// The shared position.
        point: DVec3,
    },
    /// Two points are closer than [`validate::POINT_SEPARATION`] times the
    /// diagonal: TetGen would merge them and then find duplicated facets.
    #[error("points {first} and {second} are {distance:e} apart, closer than the meshers can keep apart; merge them or move one")]
    ClosePoints {
        /// The first index.
        first: usize,
        /// The later index.
        second: usize,
        /// Their distance.
        distance: f64,
    },
    /// A facet names a point that does not exist.
    #[error("facet {facet} names point {index}, but there are {points} points")]
    BadIndex {
        /// Facet index.
        facet: usize,
        /// The bad index.
        index: u32,
        /// Number of points.
        points: usize,
    },
    /// A facet has fewer than three distinct vertices or zero area.
    #[error("facet {facet} is degenerate ({reason}); remove it or merge its vertices")]
    DegenerateFacet {
        /// Facet index.
        facet: usize,
        /// What is wrong.
        reason: String,
    },
    /// A facet's vertices are not in one plane.
    #[error(
        "facet {facet} is not planar (a vertex is {distance:e} from its plane); triangulate it"
    )]
    NonPlanarFacet {
        /// Facet index.
        facet: usize,
        /// Largest distance of a vertex from the Newell plane.
        distance: f64,
    },
    /// A facet's polygon crosses itself.
    #[error("facet {facet} is not a simple polygon: {reason}")]
    SelfIntersectingFacet {
        /// Facet index.
        facet: usize,
        /// Which edges meet.
        reason: String,
    },
    /// Two facets intersect other than along shared vertices and edges.
    #[error("facets {first} and {second} intersect; split them along their intersection")]
    IntersectingFacets {
        /// The smaller facet index.
        first: usize,
        /// The larger facet index.
        second: usize,
    },
    /// A region's boundary is not closed.
    #[error("region {region:?} is not closed: edge {edge:?} is used {count:+} more times forwards than backwards on its boundary; add the missing face")]
    OpenRegion {
        /// The region.
        region: RegionId,
        /// The unmatched edge (point indices, smaller first).
        edge: [u32; 2],
        /// Net count of the directed edge.
        count: i32,
    },
    /// No interior point could be found for a region.
    #[error("no point strictly inside region {region:?} was found; is it flat?")]
    NoSeed {
        /// The region.
        region: RegionId,
    },
    /// A seed is not strictly inside its region.
    #[error("the seed of region {region:?} is not strictly inside it")]
    SeedOutside {
        /// The region.
        region: RegionId,
    },
    /// Flooding from one seed reached another region.
    #[error("regions {first:?} and {second:?} are connected through a gap in their interface")]
    RegionLeak {
        /// A region.
        first: RegionId,
        /// The region whose flood reached it.
        second: RegionId,
    },
    /// The pure mesher could not recover the boundary within its cap.
    #[error("boundary recovery stopped after {rounds} rounds with {segments} segments and {facets} subfacets missing; raise PureConfig::max_recovery_rounds or use the native back end")]
    RecoveryFailed {
        /// Rounds run.
        rounds: usize,
        /// Subsegments still missing.
        segments: usize,
        /// Subfacets still missing.
        facets: usize,
    },
    /// The Delaunay back end failed.
    #[error(transparent)]
    Delaunay(#[from] DelaunayError),
    /// TetGen reported an error.
    #[error("TetGen: {0}")]
    Native(String),
    /// The requested back end is not compiled into this build.
    #[error("the {0} back end is not in this build (built with --features pure-rust?)")]
    BackendUnavailable(&'static str),
    /// A configuration value is out of range.
    #[error("invalid mesh configuration: {0}")]
    Config(String),
    /// An internal invariant failed (a bug).
    #[error("internal meshing error: {0}")]
    Internal(String),
}

/// Which mesher to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MeshBackend {
    /// TetGen (default `native` build only).
    Native,
    /// The pure-Rust conforming Delaunay mesher ([`conform`]).
    Pure,
}

impl MeshBackend {
    /// The native back end when it is compiled in, the pure one otherwise.
    pub fn best() -> MeshBackend {
        if crate::NATIVE {
            MeshBackend::Native
        } else {
            MeshBackend::Pure
        }
    }

    /// Short name (`native`, `pure`), as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            MeshBackend::Native => "native",
            MeshBackend::Pure => "pure",
        }
    }

    /// Parse `native` / `tetgen` / `pure`.
    ///
    /// ```
    /// use terrane::mesh::MeshBackend;
    /// assert_eq!(MeshBackend::from_name("pure"), Some(MeshBackend::Pure));
    /// assert_eq!(MeshBackend::from_name("tetgen"), Some(MeshBackend::Native));
    /// ```
    pub fn from_name(s: &str) -> Option<MeshBackend> {
        match s {
            "native" | "tetgen" => Some(MeshBackend::Native),
            "pure" => Some(MeshBackend::Pure),
            _ => None,
        }
    }
}

/// What `terrane mesh` asks for.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshConfig {
    /// Radius–edge ratio bound (TetGen `q`); `None` for no refinement.
    pub quality: Option<f64>,
    /// Largest tetrahedron volume (TetGen `a`), in model units³.
    pub max_volume: Option<f64>,
    /// The mesher.
    pub backend: MeshBackend,
    /// Keep the boundary as given: no Steiner points on facets (TetGen
    /// `Y`). The pure mesher is conforming and always splits the boundary
    /// where needed, so it rejects this flag.
    pub preserve_boundary: bool,
    /// Steiner-point cap of quality refinement, per input point (as in
    /// [`PureConfig::max_steiner_per_input`]): TetGen gets
    /// `S = (n + 1024) · max_steiner_per_input`. TetGen 1.5's refinement
    /// need not terminate when the input has small angles between
    /// facets and segments (a Voronoi model has many), so the cap is what
    /// makes it end; [`QualityReport::capped`] tells when it was reached.
    #[serde(default = "default_steiner_per_input")]
    pub max_steiner_per_input: usize,
    /// Grow the mesh from a lattice's points inside the regions (pure
    /// mesher only; see [`lattice`]).
    #[serde(default)]
    pub lattice: Option<lattice::LatticeSpec>,
    /// Wall-clock limit of the native mesher; `None` for none. TetGen runs
    /// in a child process, killed past the limit (the call is then a
    /// [`MeshError::Native`] naming it): its refinement need not end on
    /// some inputs, even under the Steiner cap. The pure mesher ends by
    /// its own caps and ignores this. Default [`DEFAULT_TIME_LIMIT`].
    #[serde(default = "default_time_limit")]
    pub time_limit: Option<std::time::Duration>,
}

/// The native mesher's default wall-clock limit: ten minutes, a hundred
/// times what TetGen takes on the remeshed 1000 m demo at quality 1.4.
pub const DEFAULT_TIME_LIMIT: std::time::Duration = std::time::Duration::from_secs(600);

fn default_steiner_per_input() -> usize {
    PureConfig::default().max_steiner_per_input
}

fn default_time_limit() -> Option<std::time::Duration> {
    Some(DEFAULT_TIME_LIMIT)
}

impl Default for MeshConfig {
    fn default() -> Self {
        MeshConfig {
            quality: Some(2.0),
            max_volume: None,
            backend: MeshBackend::best(),
            preserve_boundary: false,
            max_steiner_per_input: default_steiner_per_input(),
            lattice: None,
            time_limit: default_time_limit(),
        }
    }
}

/// A mesh face on a PLC facet, oriented like the facet (normal into its
/// `front` region).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BoundaryFace {
    /// Mesh vertices.
    pub vertices: [u32; 3],
    /// Index of the PLC facet it lies on.
    pub facet: u32,
}

/// A tetrahedral mesh of one or more regions, conforming to their faces.
///
/// Points are in the local frame (`origin` + point = user coordinates);
/// the first `input_points` are the PLC's points in PLC order, Steiner
/// points follow. Tetrahedra are positively oriented.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TetMesh {
    /// Local-frame offset.
    pub origin: DVec3,
    /// Vertex positions, local frame.
    pub points: Vec<DVec3>,
    /// Tetrahedra (`orient3d > 0`).
    pub tets: Vec<[u32; 4]>,
    /// Region id (`RegionId.0`) of each tetrahedron.
    pub tet_region: Vec<u32>,
    /// Mesh faces on PLC facets (interfaces, outer boundary, faults).
    pub boundary: Vec<BoundaryFace>,
    /// Number of leading points that are PLC points.
    pub input_points: usize,
    /// Model face (`FaceId.0`) realised by each PLC facet, if known.
    pub facet_faces: Vec<Option<u32>>,
}

impl TetMesh {
    /// The neutral volume export of this mesh of `model`'s regions in user coordinates (the
    /// mesh's local points plus its origin), with each tetrahedron's
    /// region, formation, and its smallest dihedral angle (degrees) as the
    /// quality.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::data::{Formation, FormationTable};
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
    ///     tet_region: vec![r.index() as u32],
    ///     ..TetMesh::default()
    /// };
    /// let v = mesh.volume_export(&m, &t);
    /// assert_eq!(v.points[1], DVec3::new(5e5 + 1.0, 7e6, 0.0));
    /// assert_eq!(v.formations, vec![0]);
    /// assert!((v.quality[0] - 54.7356).abs() < 1e-3);
    /// ```
    pub fn volume_export(&self, model: &Model, formations: &FormationTable) -> VolumeExport {
        let mesh = self;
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
                .map(|t| quality::min_dihedral(corners(t)))
                .collect(),
            relative_age: Vec::new(),
            legend: Legend::from_table(formations),
        }
    }

    /// Region of tetrahedron `t`.
    pub fn region(&self, t: usize) -> RegionId {
        RegionId(self.tet_region[t])
    }

    /// Regions present, in id order.
    pub fn regions(&self) -> Vec<RegionId> {
        let mut r: Vec<u32> = self.tet_region.clone();
        r.sort_unstable();
        r.dedup();
        r.into_iter().map(RegionId).collect()
    }

    /// Sum of the tetrahedron volumes of region `r`.
    pub fn region_volume(&self, r: RegionId) -> f64 {
        self.tets
            .iter()
            .zip(&self.tet_region)
            .filter(|&(_, &g)| g == r.0)
            .map(|(t, _)| {
                let p = t.map(|v| self.points[v as usize]);
                tet_volume(p[0], p[1], p[2], p[3])
            })
            .sum()
    }

    /// Whether each vertex lies on a PLC facet (interfaces, outer boundary,
    /// faults): the nodes smoothing keeps fixed.
    pub fn boundary_nodes(&self) -> Vec<bool> {
        let mut on = vec![false; self.points.len()];
        for f in &self.boundary {
            for v in f.vertices {
                on[v as usize] = true;
            }
        }
        on
    }

    /// Removes points used by no tetrahedron, keeping the order of the rest.
    pub fn drop_unused_points(&mut self) {
        let mut used = vec![false; self.points.len()];
        for t in &self.tets {
            for &v in t {
                used[v as usize] = true;
            }
        }
        if used.iter().all(|&u| u) {
            return;
        }
        let mut map = vec![u32::MAX; self.points.len()];
        let mut points = Vec::new();
        let mut inputs = 0;
        for (i, &u) in used.iter().enumerate() {
            if u {
                map[i] = points.len() as u32;
                points.push(self.points[i]);
                if i < self.input_points {
                    inputs += 1;
                }
            }
        }
        self.points = points;
        self.input_points = inputs;
        for t in &mut self.tets {
            *t = t.map(|v| map[v as usize]);
        }
        self.boundary
            .retain(|f| f.vertices.iter().all(|&v| map[v as usize] != u32::MAX));
        for f in &mut self.boundary {
            f.vertices = f.vertices.map(|v| map[v as usize]);
        }
    }

    /// Renumber the vertices: vertex `v` becomes `perm.new_of[v]`.
    pub fn apply(&mut self, perm: &Permutation) {
        let mut points = vec![DVec3::ZERO; self.points.len()];
        for (old, &new) in perm.new_of.iter().enumerate() {
            points[new as usize] = self.points[old];
        }
        self.points = points;
        for t in &mut self.tets {
            *t = t.map(|v| perm.new_of[v as usize]);
        }
        for f in &mut self.boundary {
            f.vertices = f.vertices.map(|v| perm.new_of[v as usize]);
        }
        // Input points are no longer the leading block.
        self.input_points = 0;
    }
}

/// Mesh a validated PLC with the configured back end.
///
/// # Errors
/// The first failed [`Plc::validate`] check, then the back end's errors.
pub fn mesh_plc(plc: &Plc, cfg: &MeshConfig) -> Result<(TetMesh, Option<PureReport>), MeshError> {
    if let Some(q) = cfg.quality {
        if !(q.is_finite() && q >= 1.0) {
            return Err(MeshError::Config(format!(
                "quality (radius-edge bound) {q} must be a number >= 1; 2.0 is safe, TetGen's default is 1.414"
            )));
        }
    }
    if let Some(v) = cfg.max_volume {
        if !(v.is_finite() && v > 0.0) {
            return Err(MeshError::Config(format!(
                "max volume {v} must be positive"
            )));
        }
    }
    plc.validate()?;
    if cfg.lattice.is_some() && cfg.backend == MeshBackend::Native {
        return Err(MeshError::Config(
            "a lattice mesh needs the pure mesher (--backend pure); TetGen is the comparison"
                .into(),
        ));
    }
    match cfg.backend {
        MeshBackend::Native => {
            // TetGen leaves them too (on the demo's PLCs): the same flip.
            let mut m = tetgen::mesh_native(plc, cfg)?;
            conform::flat::remove_facet_slivers(&mut m, &|_, _| None);
            Ok((m, None))
        }
        MeshBackend::Pure => {
            if cfg.preserve_boundary {
                return Err(MeshError::Config(
                    "the pure mesher is conforming and must split the boundary; drop preserve_boundary or use the native back end".into(),
                ));
            }
            let pc = PureConfig {
                radius_edge: cfg.quality,
                max_volume: cfg.max_volume,
                max_steiner_per_input: cfg.max_steiner_per_input,
                ..PureConfig::default()
            };
            let interior = match &cfg.lattice {
                Some(l) => lattice::interior_points(plc, l)?,
                None => Vec::new(),
            };
            conform::mesh_pure_with(plc, &pc, &interior).map(|(m, r)| (m, Some(r)))
        }
    }
}

/// Mesh every region of `model` at once (the library side of
/// `terrane mesh`): PLC, validation, meshing, quality report.
///
/// # Errors
/// See [`Plc::from_model`], [`Plc::validate`] and [`mesh_plc`].
pub fn mesh_model(model: &Model, cfg: &MeshConfig) -> Result<(TetMesh, QualityReport), MeshError> {
    mesh_plc_reported(&Plc::from_model(model)?, cfg)
}

/// [`mesh_plc`] with the quality report of [`mesh_model`], for callers
/// that keep the PLC (to write it as TetGen `.poly`, say).
///
/// # Errors
/// See [`mesh_plc`].
pub fn mesh_plc_reported(
    plc: &Plc,
    cfg: &MeshConfig,
) -> Result<(TetMesh, QualityReport), MeshError> {
    let start = std::time::Instant::now();
    let (mesh, pure) = mesh_plc(plc, cfg)?;
    let seconds = start.elapsed().as_secs_f64();
    let steiner_points = mesh.points.len().saturating_sub(mesh.input_points);
    let above_bound = cfg.quality.map_or(0, |q| {
        mesh.tets
            .iter()
            .filter(|t| quality::radius_edge(t.map(|v| mesh.points[v as usize])) > q)
            .count()
    });
    let report = QualityReport {
        backend: cfg.backend.name().to_string(),
        seconds,
        points: mesh.points.len(),
        steiner_points,
        tets: mesh.tets.len(),
        regions: mesh.regions().len(),
        quality: MeshQuality::of(&mesh),
        capped: cfg.backend == MeshBackend::Native
            && cfg.quality.is_some()
            && steiner_points >= tetgen::steiner_cap(plc, cfg),
        above_bound,
        facet_slivers: conform::flat::count_facet_slivers(&mesh),
        pure,
    };
    Ok((mesh, report))
}
