//! Voronoi reconstruction of formations (Courrioux et al. 2001, §3 and
//! §3.2–3.3.3) into the Radial Edge model.
//!
//! 1. Sites strictly inside the model box go into a quantised local frame
//!    ([`QuantisedFrame`]) with eight far points and, for every site whose
//!    cell crosses a box plane, its mirror image in that plane: the
//!    Voronoi diagram of that set, restricted to the sites, *is* the
//!    diagram clipped to the box ([`frame`] explains why it is exact).
//! 2. Voronoi vertices are clusters of exactly co-spherical Delaunay cells
//!    and zero-area faces vanish ([`dual`]), so lattices and mirrored
//!    sites give clean polygons.
//! 3. Each cell takes its site's formation. Cells of `undetermined` (fault)
//!    sites are recoloured in waves from the cells already coloured, each
//!    with the formation it shares the largest face area with (§3.2,
//!    method 2), neighbours of coloured cells first.
//! 4. Cells of one formation sharing a face (of positive area, not a
//!    fault face) merge into one region (§3.3.3); `exterior` cells (the
//!    air above the topography) join the model's exterior.
//! 5. A Voronoi face between two regions becomes a Radial Edge face, a face
//!    between a site and its own mirror a box face, and the faces between
//!    the two sides of a fault observation are kept as fault faces: an
//!    interface where they separate regions, a dangling face where one
//!    region lies on both sides. Faces are oriented from their back to
//!    their front region, the radial order around non-manifold edges is
//!    sorted from the geometry, and the result is validated.
//!
//! ```
//! use glam::DVec3;
//! use terrane::data::{Formation, FormationTable, Provenance};
//! use terrane::discretize::{Rule, Site};
//! use terrane::geom::Aabb;
//! use terrane::reconstruct::{reconstruct, Config};
//! let mut formations = FormationTable::new();
//! let top = formations.insert(Formation::new("Top")).unwrap();
//! let base = formations.insert(Formation::new("Base")).unwrap();
//! let mut sites = Vec::new();
//! for i in 0..4 {
//!     for j in 0..4 {
//!         for k in 0..4 {
//!             let p = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5);
//!             let f = if k >= 2 { top } else { base };
//!             sites.push(Site { position: p, formation: f, rule: Rule::Point,
//!                               observation: Provenance::line("s.csv", 1), side: None });
//!         }
//!     }
//! }
//! let bounds = Aabb { min: DVec3::ZERO, max: DVec3::splat(4.0) };
//! let r = reconstruct(&sites, &formations, &bounds, &Config::default()).unwrap();
//! r.model().validate().unwrap();
//! assert_eq!(r.report().regions.len(), 2);
//! assert!((r.report().regions[0].volume - 32.0).abs() < 1e-9);
//! assert_eq!(r.locate(DVec3::new(1.0, 1.0, 3.9)).map(|l| l.formation), Some(top));
//! ```

pub mod dual;
mod error;
pub mod frame;
mod labels;
mod locate;
mod update;

pub use error::ReconstructError;
pub use frame::QuantisedFrame;
pub use locate::Located;

use crate::data::{FormationId, FormationKind, FormationTable};
use crate::delaunay::{Backend, Tetrahedralization, Triangulation};
use crate::discretize::{Side, Site};
use crate::geom::{Aabb, Metric};
use crate::topology::{EulerSummary, FaceId, Model, RegionId, VertexId};
use dual::VertexKey;
use glam::DVec3;
use labels::Label;
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap};

/// Options of a reconstruction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// The Delaunay back end.
    pub backend: Backend,
    /// The distance the cells are made with ([`Metric`]; Euclidean by
    /// default): the diagram of the transformed sites, mapped back.
    pub metric: Metric,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            backend: Backend::Pure,
            metric: Metric::ISOTROPIC,
        }
    }
}

impl Config {
    /// The default configuration on back end `backend`.
    pub fn on(backend: Backend) -> Config {
        Config {
            backend,
            ..Config::default()
        }
    }
}

/// What a triangulation point stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Point {
    /// The site of this input index.
    Site(u32),
    /// One of the eight far points.
    Far,
    /// The mirror of triangulation point `of` in box plane `plane`.
    Mirror { of: u32, plane: u8 },
}

/// One region of the model.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionReport {
    /// The region.
    pub region: RegionId,
    /// Its formation.
    pub formation: FormationId,
    /// Its volume (user units cubed).
    pub volume: f64,
    /// Number of sites whose cells make it.
    pub sites: usize,
}

/// What a reconstruction did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// Sites used.
    pub sites_used: usize,
    /// Sites on or outside the model box, not used (the box lattice of the
    /// `exterior` rule among them: exact clipping replaces it).
    pub sites_outside: usize,
    /// Observed sites on a face of the box (or a rounding error beyond
    /// it), moved a hair inside so that they are honoured
    /// ([`QuantisedFrame::admit`]).
    pub sites_on_box: usize,
    /// Sites at the position of an earlier site (the earlier one is used);
    /// how many of those had another formation.
    pub duplicates: usize,
    /// Duplicates whose formation differs from the site they repeat.
    pub duplicate_conflicts: usize,
    /// Mirror points added to clip the diagram to the box.
    pub mirrors: usize,
    /// Fault (undetermined) sites recoloured, and in how many waves.
    pub recoloured: usize,
    /// Waves of the recolouring.
    pub recolour_waves: usize,
    /// Regions, in id order, with their formation and volume.
    pub regions: Vec<RegionReport>,
    /// Faces by kind.
    pub contact_faces: usize,
    /// Fault faces (interfaces and dangling).
    pub fault_faces: usize,
    /// Box faces.
    pub box_faces: usize,
    /// Faces with one region on both sides.
    pub dangling_faces: usize,
    /// Euler counts of the partition.
    pub euler: EulerSummary,
    /// Volume of the box.
    pub box_volume: f64,
}

/// A reconstructed model: the Radial Edge model with its formations, the
/// sites it came from and what is needed to locate points and insert more
/// sites.
pub struct Reconstruction {
    // Private: the model, the sites and the triangulation are derived from
    // one another (`update` keeps them in step), so a caller must not edit
    // one without the others. Read them through the accessors below.
    pub(crate) model: Model,
    pub(crate) formations: FormationTable,
    pub(crate) sites: Vec<Site>,
    pub(crate) site_formation: Vec<Option<FormationId>>,
    pub(crate) site_region: Vec<Option<RegionId>>,
    pub(crate) frame: QuantisedFrame,
    pub(crate) bounds: Aabb,
    pub(crate) report: Report,
    pub(crate) backend: Backend,
    /// Behind a mutex so that a reconstruction can be shared between
    /// threads (a native triangulation is not `Sync`).
    pub(crate) tri: std::sync::Mutex<Box<dyn Triangulation>>,
    pub(crate) state: State,
}

/// Everything the model is derived from, kept for point location and
/// incremental updates.
pub(crate) struct State {
    /// Kind of each triangulation point.
    pub points: Vec<Point>,
    /// Triangulation index of each input site (`None`: not used).
    pub site_point: Vec<Option<u32>>,
    /// Label of each triangulation point before recolouring.
    pub labels: Vec<Label>,
    /// Fault observation and side of each undetermined point.
    pub fault: Vec<Option<(u32, Side)>>,
    /// Fault observation ids by provenance.
    pub fault_ids: HashMap<String, u32>,
    /// A readable name of each fault id (the observation's object, else
    /// its file), for the model's fault table: ids of one name are one
    /// fault there.
    pub fault_names: Vec<String>,
    /// Faces of every pair that may bound a region (different labels, an
    /// undetermined or an exterior site, a site and its mirror): their
    /// rings of Voronoi vertices, normal from the first to the second.
    pub records: BTreeMap<[u32; 2], Vec<VertexKey>>,
    /// Pairs of sites of one formation sharing a face of positive area.
    pub connect: std::collections::BTreeSet<[u32; 2]>,
    /// Voronoi vertex positions (local frame) by key.
    pub centres: HashMap<VertexKey, DVec3>,
    /// Model vertex of each Voronoi vertex used.
    pub vertex_of: HashMap<VertexKey, VertexId>,
    /// Model face of each pair with a face.
    pub face_of: HashMap<[u32; 2], FaceId>,
    /// Final label of each triangulation point.
    pub colour: Vec<Label>,
    /// Region of each triangulation point.
    pub region: Vec<RegionId>,
    /// The last snapshot.
    pub mesh: Tetrahedralization,
    /// Delaunay neighbours in `mesh`, built on the first point location.
    pub adjacency: std::sync::OnceLock<locate::Adjacency>,
}

/// Reconstructs the model of `sites` in the box `bounds`.
pub fn reconstruct(
    sites: &[Site],
    formations: &FormationTable,
    bounds: &Aabb,
    cfg: &Config,
) -> Result<Reconstruction, ReconstructError> {
    let solid = bounds.size().min_element() > 0.0;
    if !solid || !bounds.min.is_finite() || !bounds.max.is_finite() {
        return Err(ReconstructError::EmptyBox { bounds: *bounds });
    }
    for (i, s) in sites.iter().enumerate() {
        if formations.get(s.formation).is_none() {
            return Err(ReconstructError::UnknownFormation {
                site: i,
                formation: s.formation,
                provenance: s.observation.clone(),
            });
        }
        if !s.position.is_finite() {
            return Err(ReconstructError::NotFinite {
                site: i,
                provenance: s.observation.clone(),
            });
        }
    }
    let frame = QuantisedFrame::with_metric(bounds, cfg.metric);
    let mut report = Report::default();
    let mut local = Vec::new();
    let mut points = Vec::new();
    let mut site_point = vec![None; sites.len()];
    for (i, s) in sites.iter().enumerate() {
        let p = match admit(&frame, s) {
            Admitted::Inside(p) => p,
            Admitted::OnBox(p) => {
                report.sites_on_box += 1;
                p
            }
            Admitted::Outside => {
                report.sites_outside += 1;
                continue;
            }
        };
        site_point[i] = Some(local.len() as u32);
        local.push(p);
        points.push(Point::Site(i as u32));
    }
    if local.is_empty() {
        return Err(ReconstructError::NoSites { given: sites.len() });
    }
    let far = frame.far_points(&local);
    local.extend_from_slice(&far);
    points.extend([Point::Far; 8]);
    let tri = cfg.backend.build(&local)?;
    let state = State::new(points, site_point, sites, formations);
    let mut r = Reconstruction {
        model: Model::new(),
        formations: formations.clone(),
        sites: sites.to_vec(),
        site_formation: vec![None; sites.len()],
        site_region: vec![None; sites.len()],
        frame,
        bounds: *bounds,
        report,
        backend: cfg.backend,
        tri: std::sync::Mutex::new(tri),
        state,
    };
    let all: Vec<u32> = (0..r.state.points.len() as u32).collect();
    r.add_mirrors(&all)?;
    r.state.mesh = r.tri_mut().snapshot()?;
    r.derive_all()?;
    r.assemble()?;
    Ok(r)
}

/// Where a site goes in the local frame.
pub(crate) enum Admitted {
    Inside(DVec3),
    OnBox(DVec3),
    Outside,
}

/// The local point of site `s`: strictly inside, on the box and moved
/// inside, or outside. The `exterior` rule's lattice on the box faces is
/// outside: exact clipping replaces it.
pub(crate) fn admit(frame: &QuantisedFrame, s: &Site) -> Admitted {
    let p = frame.to_local(s.position);
    if frame.strictly_inside(p) {
        return Admitted::Inside(p);
    }
    if s.rule == crate::discretize::Rule::Exterior {
        return Admitted::Outside;
    }
    match frame.admit(p) {
        Some(q) => Admitted::OnBox(q),
        None => Admitted::Outside,
    }
}

impl State {
    fn new(
        points: Vec<Point>,
        site_point: Vec<Option<u32>>,
        sites: &[Site],
        formations: &FormationTable,
    ) -> State {
        let mut s = State {
            points: Vec::new(),
            site_point,
            labels: Vec::new(),
            fault: Vec::new(),
            fault_ids: HashMap::new(),
            fault_names: Vec::new(),
            records: BTreeMap::new(),
            connect: Default::default(),
            centres: HashMap::new(),
            vertex_of: HashMap::new(),
            face_of: HashMap::new(),
            colour: Vec::new(),
            region: Vec::new(),
            mesh: Tetrahedralization {
                points: Vec::new(),
                representative: Vec::new(),
                tetrahedra: Vec::new(),
                neighbors: Vec::new(),
            },
            adjacency: Default::default(),
        };
        for p in points {
            s.push_point(p, sites, formations);
        }
        s
    }

    /// Appends a triangulation point with its label and fault identity.
    pub(crate) fn push_point(&mut self, p: Point, sites: &[Site], formations: &FormationTable) {
        let (label, fault) = match p {
            Point::Site(i) => {
                let s = &sites[i as usize];
                let kind = formations.get(s.formation).map(|f| f.kind);
                match kind {
                    Some(FormationKind::Exterior) => (Label::Exterior, None),
                    Some(FormationKind::Undetermined) => {
                        let key = format!("{:?}", s.observation);
                        let n = self.fault_ids.len() as u32;
                        let id = *self.fault_ids.entry(key).or_insert(n);
                        if id == n {
                            // Observations of one named fault (its
                            // points, its interpolated pairs) are one
                            // fault of the model's table.
                            let o = &s.observation;
                            self.fault_names
                                .push(o.object.clone().unwrap_or_else(|| o.file.clone()));
                        }
                        (Label::Undetermined, s.side.map(|side| (id, side)))
                    }
                    _ => (Label::Formation(s.formation), None),
                }
            }
            Point::Far | Point::Mirror { .. } => (Label::Box, None),
        };
        self.points.push(p);
        self.labels.push(label);
        self.fault.push(fault);
    }

    /// Whether the face between points `a` and `b` is on a fault surface:
    /// both undetermined, from one fault observation, on opposite sides.
    pub(crate) fn is_fault_face(&self, a: u32, b: u32) -> bool {
        self.fault_of(a, b).is_some()
    }

    /// The fault id of the face between points `a` and `b`, when it is on
    /// a fault surface.
    pub(crate) fn fault_of(&self, a: u32, b: u32) -> Option<u32> {
        match (self.fault[a as usize], self.fault[b as usize]) {
            (Some((fa, sa)), Some((fb, sb))) if fa == fb && sa == sb.opposite() => Some(fa),
            _ => None,
        }
    }

    /// Adds face `f` (between points `a` and `b`) to its fault in the
    /// model's fault table, when it is a fault face.
    pub(crate) fn name_fault(
        &self,
        model: &mut crate::topology::Model,
        f: crate::topology::FaceId,
        a: u32,
        b: u32,
    ) -> Result<(), crate::topology::EditError> {
        if let Some(id) = self.fault_of(a, b) {
            let fault = model.add_fault(&self.fault_names[id as usize]);
            model.set_face_fault(f, Some(fault))?;
        }
        Ok(())
    }
}

impl std::fmt::Debug for Reconstruction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Reconstruction")
            .field("backend", &self.backend.name())
            .field("sites", &self.sites.len())
            .field("report", &self.report)
            .finish_non_exhaustive()
    }
}

impl Reconstruction {
    /// The triangulation, for edits.
    pub(crate) fn tri_mut(&mut self) -> &mut Box<dyn Triangulation> {
        // A panic while holding the lock cannot leave the triangulation
        // half-edited in a way later calls would see: edits take `&mut`.
        match self.tri.get_mut() {
            Ok(t) => t,
            Err(poisoned) => poisoned.into_inner(),
        }
    }

    /// Inserts the mirrors that the cells of `candidates` need (those of
    /// sites whose cell has a Voronoi vertex beyond or near a box plane).
    fn add_mirrors(&mut self, candidates: &[u32]) -> Result<(), ReconstructError> {
        let mesh = self.tri_mut().snapshot()?;
        let is_candidate = {
            let mut v = vec![false; self.state.points.len()];
            for &c in candidates {
                if matches!(self.state.points[c as usize], Point::Site(_)) {
                    v[c as usize] = true;
                }
            }
            v
        };
        let frame = self.frame;
        let mut need: Vec<(u32, u8)> = mesh
            .tetrahedra
            .par_iter()
            .flat_map_iter(|t| {
                let mut out = Vec::new();
                if t.iter().any(|&v| is_candidate[v as usize]) {
                    let c = dual::key_centre(&mesh.points, t);
                    for k in frame.planes_beyond(c) {
                        for &v in t {
                            if is_candidate[v as usize] {
                                out.push((v, k as u8));
                            }
                        }
                    }
                }
                out
            })
            .collect();
        need.par_sort_unstable();
        need.dedup();
        let have: std::collections::HashSet<(u32, u8)> = self
            .state
            .points
            .iter()
            .filter_map(|p| match *p {
                Point::Mirror { of, plane } => Some((of, plane)),
                _ => None,
            })
            .collect();
        for (v, k) in need {
            if have.contains(&(v, k)) {
                continue;
            }
            let m = frame.mirror(mesh.points[v as usize], k as usize);
            let ins = self.tri_mut().insert(m)?;
            debug_assert!(!ins.is_duplicate(), "mirrors lie outside the box");
            self.state.push_point(
                Point::Mirror { of: v, plane: k },
                &self.sites,
                &self.formations,
            );
            self.report.mirrors += 1;
        }
        Ok(())
    }

    /// Face records of every edge of the current snapshot.
    fn derive_all(&mut self) -> Result<(), ReconstructError> {
        let st = &self.state;
        let mesh = &st.mesh;
        let labels = &st.labels;
        let keys = dual::cluster_keys(mesh, |t| {
            t.iter().any(|&v| labels[v as usize] != Label::Box)
        });
        let out: Vec<Edge> = (0..mesh.tetrahedra.len() as u32)
            .into_par_iter()
            .flat_map_iter(|c| {
                let t = mesh.tetrahedra[c as usize];
                let mut out = Vec::new();
                for i in 0..4 {
                    for j in i + 1..4 {
                        let (a, b) = (t[i].min(t[j]), t[i].max(t[j]));
                        if st.edge_class(a, b) == EdgeClass::Skip
                            || !dual::is_first_cell(mesh, a, b, c)
                        {
                            continue;
                        }
                        out.push(st.edge(mesh, |x| keys[x as usize], a, b, c));
                    }
                }
                out
            })
            .collect();
        let st = &mut self.state;
        st.records.clear();
        st.connect.clear();
        for e in out {
            st.apply_edge(e)?;
        }
        st.refresh_centres();
        Ok(())
    }

    /// The model (local frame: `model().geometry().origin` is the frame's
    /// origin).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The model, taking it out of the reconstruction (the owner of a
    /// finished build that needs no more point location or insertion).
    pub fn into_model(self) -> Model {
        self.model
    }

    /// The formation table the regions point into.
    pub fn formations(&self) -> &FormationTable {
        &self.formations
    }

    /// The sites, as given (inserted ones appended).
    pub fn sites(&self) -> &[Site] {
        &self.sites
    }

    /// Formation of each site after recolouring (`None`: not used).
    pub fn site_formation(&self) -> &[Option<FormationId>] {
        &self.site_formation
    }

    /// Region of each site's cell (`None`: not used).
    pub fn site_region(&self) -> &[Option<RegionId>] {
        &self.site_region
    }

    /// The quantised local frame of the reconstruction.
    pub fn frame(&self) -> &QuantisedFrame {
        &self.frame
    }

    /// The box in user coordinates.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Summary of the build (and of the last update).
    pub fn report(&self) -> &Report {
        &self.report
    }

    /// The Delaunay back end used.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// The formation and region at `p` (user coordinates): those of the
    /// nearest site; `None` outside the box.
    pub fn locate(&self, p: DVec3) -> Option<Located> {
        locate::locate(self, p)
    }

    /// [`Reconstruction::locate`] for many points, in parallel.
    pub fn locate_many(&self, points: &[DVec3]) -> Vec<Option<Located>> {
        locate::locate_many(self, points)
    }

    /// Inserts more sites and updates the model locally; the
    /// result equals a reconstruction from all sites.
    pub fn insert_sites(
        &mut self,
        sites: &[Site],
    ) -> Result<update::UpdateReport, ReconstructError> {
        update::insert_sites(self, sites)
    }

    /// Moves sites (`(site index, new position)`, world coordinates) and
    /// updates the model locally; the result equals a
    /// reconstruction from the moved sites. Refused, with nothing changed,
    /// for unknown sites, sites outside the box, duplicates, positions
    /// outside the box or on another site.
    ///
    /// ```
    /// # use glam::DVec3;
    /// # use terrane::data::{Formation, FormationTable, Provenance};
    /// # use terrane::discretize::{Rule, Site};
    /// # use terrane::geom::Aabb;
    /// # use terrane::reconstruct::{reconstruct, Config};
    /// let mut table = FormationTable::new();
    /// let top = table.insert(Formation::new("Top")).unwrap();
    /// let base = table.insert(Formation::new("Base")).unwrap();
    /// let mut sites = Vec::new();
    /// for i in 0..64 {
    ///     let p = DVec3::new((i % 4) as f64 + 0.5, (i / 4 % 4) as f64 + 0.5, (i / 16) as f64 + 0.5);
    ///     let f = if p.z > 2.0 { top } else { base };
    ///     sites.push(Site { position: p, formation: f, rule: Rule::Point,
    ///                       observation: Provenance::line("s.csv", 1), side: None });
    /// }
    /// let bounds = Aabb { min: DVec3::ZERO, max: DVec3::splat(4.0) };
    /// let mut r = reconstruct(&sites, &table, &bounds, &Config::default()).unwrap();
    /// // Lift a base site by 0.8: the contact bulges up over its column.
    /// let rep = r.move_sites(&[(21, DVec3::new(1.5, 1.5, 2.3))]).unwrap();
    /// assert_eq!(rep.moved, 1);
    /// r.model().validate().unwrap();
    /// let base_volume: f64 = r.report().regions.iter()
    ///     .filter(|g| g.formation == base).map(|g| g.volume).sum();
    /// assert!(base_volume > 32.0);
    /// assert!(r.move_sites(&[(21, DVec3::new(1.5, 1.5, 5.0))]).is_err()); // outside
    /// ```
    pub fn move_sites(
        &mut self,
        moves: &[(usize, DVec3)],
    ) -> Result<update::UpdateReport, ReconstructError> {
        update::move_sites(self, moves)
    }
}

/// What an edge of the triangulation means for the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum EdgeClass {
    /// Nothing: box points only, or two exterior sites.
    Skip,
    /// Two sites of one formation: only whether they share a face.
    Connect,
    /// A face that may bound a region (kept with its ring).
    Record,
    /// A site and a mirror of another site or a far point: the face must
    /// have zero area (checked).
    Foreign,
}

/// The outcome of one edge.
pub(crate) enum Edge {
    Connect([u32; 2]),
    Record([u32; 2], Vec<VertexKey>),
    Foreign([u32; 2]),
    Nothing,
}

impl State {
    pub(crate) fn edge_class(&self, a: u32, b: u32) -> EdgeClass {
        let (la, lb) = (self.labels[a as usize], self.labels[b as usize]);
        match (la, lb) {
            (Label::Box, Label::Box) => EdgeClass::Skip,
            (Label::Box, _) | (_, Label::Box) => {
                let (site, other) = if la == Label::Box { (b, a) } else { (a, b) };
                match self.points[other as usize] {
                    Point::Mirror { of, .. } if of == site => {
                        if self.labels[site as usize] == Label::Exterior {
                            EdgeClass::Skip
                        } else {
                            EdgeClass::Record
                        }
                    }
                    _ => EdgeClass::Foreign,
                }
            }
            (Label::Exterior, Label::Exterior) => EdgeClass::Skip,
            (Label::Formation(x), Label::Formation(y)) if x == y => EdgeClass::Connect,
            _ => EdgeClass::Record,
        }
    }

    pub(crate) fn edge(
        &self,
        mesh: &Tetrahedralization,
        key: impl Fn(u32) -> VertexKey,
        a: u32,
        b: u32,
        start: u32,
    ) -> Edge {
        let class = self.edge_class(a, b);
        if class == EdgeClass::Skip {
            return Edge::Nothing;
        }
        match dual::face_ring(mesh, key, a, b, start) {
            None => Edge::Nothing,
            Some(ring) => match class {
                EdgeClass::Connect => Edge::Connect([a, b]),
                EdgeClass::Record => Edge::Record([a, b], ring),
                EdgeClass::Foreign => Edge::Foreign([a, b]),
                EdgeClass::Skip => Edge::Nothing,
            },
        }
    }

    pub(crate) fn apply_edge(&mut self, e: Edge) -> Result<(), ReconstructError> {
        match e {
            Edge::Connect(p) => {
                self.connect.insert(p);
            }
            Edge::Record(p, ring) => {
                self.records.insert(p, ring);
            }
            Edge::Foreign([a, b]) => {
                return Err(ReconstructError::Internal(format!(
                    "points {a} and {b} (a site and a foreign mirror or far point) share a face of positive area"
                )))
            }
            Edge::Nothing => {}
        }
        Ok(())
    }

    /// Positions of the Voronoi vertices the records use, with vertices of
    /// box faces put exactly on their plane.
    pub(crate) fn refresh_centres(&mut self) {
        let points = &self.mesh.points;
        let mut centres = HashMap::with_capacity(self.records.len() * 4);
        for ring in self.records.values() {
            for k in ring {
                centres
                    .entry(*k)
                    .or_insert_with(|| dual::key_centre(points, k));
            }
        }
        self.centres = centres;
    }
}

/// The empty Delaunay ball dual to a Voronoi vertex of the model
/// (§3.3.2: each boundary vertex is the circumcentre of a Delaunay
/// tetrahedron whose ball holds no site).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualBall {
    /// Centre, local frame (the vertex's position before any smoothing).
    pub centre: DVec3,
    /// Radius.
    pub radius: f64,
    /// The four triangulation points on its sphere (see
    /// [`Reconstruction::point_position`]); more may lie on it in
    /// degenerate (co-spherical) data.
    pub points: [u32; 4],
}

impl Reconstruction {
    /// The dual ball of every model vertex.
    pub fn dual_balls(&self) -> Vec<(VertexId, DualBall)> {
        let pts = &self.state.mesh.points;
        let mut out: Vec<(VertexId, DualBall)> = self
            .state
            .vertex_of
            .iter()
            .filter(|(_, v)| self.model.topology.has_vertex(**v))
            .map(|(k, &v)| {
                let centre = dual::key_centre(pts, k);
                let radius = (pts[k[0] as usize] - centre).length();
                (
                    v,
                    DualBall {
                        centre,
                        radius,
                        points: *k,
                    },
                )
            })
            .collect();
        out.sort_unstable_by_key(|x| x.0);
        out
    }

    /// Number of triangulation points (sites used, far points, mirrors).
    pub fn num_points(&self) -> usize {
        self.state.points.len()
    }

    /// Position of triangulation point `p` in the local frame.
    pub fn point_position(&self, p: u32) -> DVec3 {
        self.state.mesh.points[p as usize]
    }

    /// The region whose cell triangulation point `p` owns
    /// ([`RegionId::EXTERIOR`] for mirrors, far points and air).
    pub fn point_region(&self, p: u32) -> RegionId {
        self.state.region[p as usize]
    }

    /// The input site of triangulation point `p`, if it is a site.
    pub fn point_site(&self, p: u32) -> Option<usize> {
        match self.state.points[p as usize] {
            Point::Site(i) => Some(i as usize),
            _ => None,
        }
    }

    /// Delaunay neighbours of triangulation point `p` (the sites whose
    /// cells share a Voronoi face or edge with its cell).
    pub fn point_neighbours(&self, p: u32) -> Vec<u32> {
        self.state
            .adjacency
            .get_or_init(|| locate::Adjacency::of(&self.state.mesh))
            .neighbours(p)
            .to_vec()
    }
}
