//! Geometry and attribute tables keyed by handle, and [`Model`], which
//! keeps them in step with the topology.
//!
//! The MMT framework keeps topology and geometry apart so that geometry
//! can change "as long as the topology is kept constant", and geologic
//! attributes in tables that "each topological entity points to"
//! (Mello & Cavalcanti). Here a table is a [`Column`] indexed by handle
//! (OpenMesh properties); [`Model`]'s operators apply one rule per column
//! when entities split or merge, and compaction applies the id remap to
//! every column.

use super::compact::{IdMap, Remap};
use super::error::{EditError, TopologyError};
use super::fault::{Fault, FaultId};
use super::handles::*;
use super::store::Topology;
use crate::data::FormationId;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::marker::PhantomData;

/// A table of values keyed by a handle: slot `i` holds the value of the
/// entity of index `i`; slots never written read as the default.
///
/// ```
/// use terrane::topology::{Column, RegionId, Topology};
/// let mut t = Topology::new();
/// let (a, b) = (t.make_region(), t.make_region());
/// let mut c = Column::<RegionId, u8>::new(0);
/// c.set(b, 7);
/// assert_eq!((*c.get(b), *c.get(a)), (7, 0));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Column<K, T> {
    values: Vec<T>,
    default: T,
    #[serde(skip)]
    _k: PhantomData<K>,
}

impl<K: Handle, T: Clone> Column<K, T> {
    /// An empty column whose unset slots read as `default`.
    pub fn new(default: T) -> Self {
        Column {
            values: Vec::new(),
            default,
            _k: PhantomData,
        }
    }

    /// The value of `k`.
    pub fn get(&self, k: K) -> &T {
        self.values.get(k.index()).unwrap_or(&self.default)
    }

    /// Sets the value of `k`, growing the column with defaults.
    pub fn set(&mut self, k: K, v: T) {
        if k.index() >= self.values.len() {
            self.values.resize(k.index() + 1, self.default.clone());
        }
        self.values[k.index()] = v;
    }

    /// Slots written so far.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// No slot written yet?
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The slots written and the default (the packed model file's view).
    pub(crate) fn raw(&self) -> (&[T], &T) {
        (&self.values, &self.default)
    }

    /// A column of these slots and this default (the packed model file's
    /// loader).
    pub(crate) fn from_raw(values: Vec<T>, default: T) -> Self {
        Column {
            values,
            default,
            _k: PhantomData,
        }
    }

    /// Applies a compaction remap: the value of old id `i` moves to its new
    /// id; values of dead ids are dropped.
    pub fn apply(&mut self, map: &IdMap<K>) {
        let mut out = vec![self.default.clone(); map.new_len()];
        for (i, v) in std::mem::take(&mut self.values).into_iter().enumerate() {
            if let Some(n) = map.get(K::from_index(i)) {
                out[n.index()] = v;
            }
        }
        self.values = out;
    }
}

/// The plane `normal · x = offset` of a planar face.
///
/// ```
/// use terrane::topology::Plane;
/// use glam::DVec3;
/// let p = Plane::newell(&[DVec3::ZERO, DVec3::X, DVec3::Y]).unwrap();
/// assert_eq!(p.normal, DVec3::Z);
/// assert_eq!(p.offset, 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plane {
    /// Unit normal, the right-hand normal of the face's loop.
    pub normal: DVec3,
    /// `normal · x` for a point `x` of the plane.
    pub offset: f64,
}

impl Plane {
    /// The best-fit plane of a polygon by Newell's method (robust for
    /// slightly non-planar and non-convex polygons), through its
    /// centroid; `None` for a degenerate polygon. Coordinates should be
    /// in a local frame (see `geom::frame`) for UTM-sized values.
    pub fn newell(points: &[DVec3]) -> Option<Plane> {
        if points.len() < 3 {
            return None;
        }
        let c = points.iter().copied().sum::<DVec3>() / points.len() as f64;
        let n = crate::geom::polygon::newell(points);
        let n = n.try_normalize()?;
        Some(Plane {
            normal: n,
            offset: n.dot(c),
        })
    }
}

/// Geometry tables: vertex positions and face planes.
///
/// Positions are stored in a local frame, relative to [`Geometry::origin`]
/// (a point near the model, e.g. the centre of the model box), so that
/// planes, areas and volumes of UTM-sized models keep their digits; add
/// the origin to get user coordinates ([`Model::world_position`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// User coordinates of the local frame's origin.
    pub origin: DVec3,
    /// Position of each vertex, relative to `origin`.
    pub positions: Column<VertexId, Option<DVec3>>,
    /// Plane of each face (`None` when degenerate or unknown).
    pub planes: Column<FaceId, Option<Plane>>,
}

impl Default for Geometry {
    fn default() -> Self {
        Geometry {
            origin: DVec3::ZERO,
            positions: Column::new(None),
            planes: Column::new(None),
        }
    }
}

/// What a face stands for geologically.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum FaceKind {
    /// A contact between formations (or with the air above the
    /// topography).
    #[default]
    Contact,
    /// A face of the model box (the exterior on one side).
    ModelBox,
    /// A fault surface (an interface where it separates formations, a
    /// dangling face where it ends inside one).
    Fault,
}

/// Geologic attribute tables keyed by handle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Attributes {
    /// The formation of each region (`None` for the exterior and for
    /// regions not yet classified), an index into the
    /// [`FormationTable`](crate::data::FormationTable).
    pub region_formation: Column<RegionId, Option<FormationId>>,
    /// The kind of each face.
    pub face_kind: Column<FaceId, FaceKind>,
    /// The fault each fault face belongs to (`None` for other faces and
    /// for fault faces of models saved before faults were named).
    #[serde(default = "no_faults")]
    pub face_fault: Column<FaceId, Option<FaultId>>,
    /// The fault table: names and activation, indexed by [`FaultId`].
    #[serde(default)]
    pub faults: Vec<Fault>,
}

fn no_faults() -> Column<FaceId, Option<FaultId>> {
    Column::new(None)
}

impl Default for Attributes {
    fn default() -> Self {
        Attributes {
            region_formation: Column::new(None),
            face_kind: Column::new(FaceKind::Contact),
            face_fault: no_faults(),
            faults: Vec::new(),
        }
    }
}

/// A geological model: the Radial Edge topology, its geometry and its
/// attributes, edited together so the tables follow the topology.
///
/// Split rule: a face made by [`Model::split_face`] copies the plane and
/// kind of the face it comes from; a vertex made by [`Model::split_edge`]
/// gets the position given. Merge rule: the surviving entity keeps its own
/// values.
///
/// ```
/// use glam::DVec3;
/// use terrane::data::FormationId;
/// use terrane::topology::{Model, RegionId};
/// let mut m = Model::new();
/// let r = m.add_region(Some(FormationId(0)));
/// let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
/// let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x)).collect();
/// for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
///     m.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r).unwrap();
/// }
/// m.validate().unwrap();
/// assert_eq!(m.regions_of_formation(FormationId(0)), vec![r]);
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Model {
    // Private: the three tables are keyed by the same handles, and the
    // operators below keep them in step (a face added to the topology alone
    // would have no plane and no kind). Read them through the accessors;
    // edit through the operators, or `raw_parts_mut` and `validate`.
    pub(crate) topology: Topology,
    pub(crate) geometry: Geometry,
    pub(crate) attributes: Attributes,
}

impl Model {
    /// An empty model (the exterior region only).
    pub fn new() -> Model {
        Model::default()
    }

    /// An empty model whose local frame has its origin at `origin` (user
    /// coordinates): positions are given and read relative to it.
    pub fn with_origin(origin: DVec3) -> Model {
        let mut m = Model::default();
        m.geometry.origin = origin;
        m
    }

    /// The links: the Radial Edge topology.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Positions, face planes and the local frame's origin.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// Formations of the regions and kinds of the faces.
    pub fn attributes(&self) -> &Attributes {
        &self.attributes
    }

    /// The three tables, mutable, for repair tools and for tests that break
    /// a model on purpose: nothing keeps them in step, so call
    /// [`Model::validate`] afterwards.
    pub fn raw_parts_mut(&mut self) -> (&mut Topology, &mut Geometry, &mut Attributes) {
        (&mut self.topology, &mut self.geometry, &mut self.attributes)
    }

    /// Moves vertex `v` to `p` (local frame) and refits the planes of the
    /// faces around it.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::topology::{Model, RegionId};
    /// let mut m = Model::new();
    /// let r = m.add_region(None);
    /// let v: Vec<_> = [DVec3::ZERO, DVec3::X, DVec3::Y].iter().map(|&p| m.add_vertex(p)).collect();
    /// let f = m.add_face(&v, RegionId::EXTERIOR, r).unwrap();
    /// m.set_position(v[2], DVec3::Z).unwrap();
    /// assert_eq!(m.geometry().planes.get(f).unwrap().normal, -DVec3::Y);
    /// ```
    pub fn set_position(&mut self, v: VertexId, p: DVec3) -> Result<(), EditError> {
        if !self.topology.has_vertex(v) {
            return Err(EditError::Dead(super::error::Entity::Vertex(v)));
        }
        self.geometry.positions.set(v, Some(p));
        let mut faces: Vec<FaceId> = self
            .topology
            .vertex_edge_uses(v)
            .into_iter()
            .map(|eu| self.topology.eu_face(eu))
            .collect();
        faces.sort_unstable();
        faces.dedup();
        for f in faces {
            self.refit_plane(f);
        }
        Ok(())
    }

    /// Sets the formation of region `r` (`None`: unclassified).
    pub fn set_formation(&mut self, r: RegionId, f: Option<FormationId>) -> Result<(), EditError> {
        if !self.topology.has_region(r) {
            return Err(EditError::Dead(super::error::Entity::Region(r)));
        }
        self.attributes.region_formation.set(r, f);
        Ok(())
    }

    /// Sets the kind of face `f`.
    pub fn set_face_kind(&mut self, f: FaceId, kind: FaceKind) -> Result<(), EditError> {
        if !self.topology.has_face(f) {
            return Err(EditError::Dead(super::error::Entity::Face(f)));
        }
        self.attributes.face_kind.set(f, kind);
        Ok(())
    }

    /// A new vertex at `p`.
    pub fn add_vertex(&mut self, p: DVec3) -> VertexId {
        let v = self.topology.make_vertex();
        self.geometry.positions.set(v, Some(p));
        v
    }

    /// The position of `v` in the local frame, if set.
    pub fn position(&self, v: VertexId) -> Option<DVec3> {
        *self.geometry.positions.get(v)
    }

    /// The position of `v` in user coordinates (origin added), if set.
    ///
    /// ```
    /// # use glam::DVec3;
    /// let mut m = terrane::topology::Model::with_origin(DVec3::new(500_000.0, 6_000_000.0, 0.0));
    /// let v = m.add_vertex(DVec3::new(1.5, -2.0, 3.0));
    /// assert_eq!(m.world_position(v), Some(DVec3::new(500_001.5, 5_999_998.0, 3.0)));
    /// ```
    pub fn world_position(&self, v: VertexId) -> Option<DVec3> {
        self.position(v).map(|p| p + self.geometry.origin)
    }

    /// A new region of formation `formation`.
    pub fn add_region(&mut self, formation: Option<FormationId>) -> RegionId {
        let r = self.topology.make_region();
        self.attributes.region_formation.set(r, formation);
        r
    }

    /// The formation of region `r`.
    pub fn formation(&self, r: RegionId) -> Option<FormationId> {
        *self.attributes.region_formation.get(r)
    }

    /// Live regions of formation `f`, in id order.
    pub fn regions_of_formation(&self, f: FormationId) -> Vec<RegionId> {
        self.topology
            .regions()
            .filter(|&r| self.formation(r) == Some(f))
            .collect()
    }

    /// [`Topology::add_face`], with the face plane fitted to its vertices.
    pub fn add_face(
        &mut self,
        vertices: &[VertexId],
        front: RegionId,
        back: RegionId,
    ) -> Result<FaceId, EditError> {
        let f = self.topology.add_face(vertices, front, back)?;
        self.refit_plane(f);
        Ok(f)
    }

    /// [`Model::add_face`] with a kind (e.g. [`FaceKind::Fault`]).
    pub fn add_face_of_kind(
        &mut self,
        vertices: &[VertexId],
        front: RegionId,
        back: RegionId,
        kind: FaceKind,
    ) -> Result<FaceId, EditError> {
        let f = self.add_face(vertices, front, back)?;
        self.attributes.face_kind.set(f, kind);
        Ok(f)
    }

    /// Refits the plane of `f` to the positions of its outer loop.
    pub fn refit_plane(&mut self, f: FaceId) {
        let pts: Option<Vec<DVec3>> = self
            .topology
            .face_vertices(f)
            .into_iter()
            .map(|v| self.position(v))
            .collect();
        self.geometry
            .planes
            .set(f, pts.and_then(|p| Plane::newell(&p)));
    }

    /// [`Topology::split_edge`] with the new vertex at `p`.
    pub fn split_edge(&mut self, e: EdgeId, p: DVec3) -> Result<(VertexId, EdgeId), EditError> {
        let (v, e2) = self.topology.split_edge(e)?;
        self.geometry.positions.set(v, Some(p));
        Ok((v, e2))
    }

    /// [`Topology::split_face`]; the new face copies plane and kind.
    pub fn split_face(
        &mut self,
        f: FaceId,
        a: VertexId,
        b: VertexId,
    ) -> Result<(EdgeId, FaceId), EditError> {
        let (e, g) = self.topology.split_face(f, a, b)?;
        self.geometry.planes.set(g, *self.geometry.planes.get(f));
        self.attributes
            .face_kind
            .set(g, *self.attributes.face_kind.get(f));
        self.attributes
            .face_fault
            .set(g, *self.attributes.face_fault.get(f));
        Ok((e, g))
    }

    /// [`Topology::merge_faces`]; the surviving face keeps its values.
    pub fn merge_faces(&mut self, e: EdgeId) -> Result<FaceId, EditError> {
        self.topology.merge_faces(e)
    }

    /// [`Topology::join_edges`].
    pub fn join_edges(&mut self, v: VertexId) -> Result<EdgeId, EditError> {
        self.topology.join_edges(v)
    }

    /// [`Topology::kill_faces`].
    pub fn kill_faces(&mut self, faces: &[FaceId]) -> Result<(), EditError> {
        self.topology.kill_faces(faces)
    }

    /// [`Topology::bulk`] on the model: `edit` runs with shell upkeep
    /// deferred to its end.
    pub fn bulk<T>(&mut self, edit: impl FnOnce(&mut Model) -> T) -> T {
        let nested = self.topology.begin_bulk();
        let out = edit(self);
        self.topology.end_bulk(nested);
        out
    }

    /// [`Topology::merge_regions`]; `keep` keeps its formation.
    pub fn merge_regions(&mut self, keep: RegionId, gone: RegionId) -> Result<(), EditError> {
        self.topology.merge_regions(keep, gone)
    }

    /// Sorts the faces around `e` by angle and imposes that radial order
    /// ([`Topology::set_radial_order`]). Needed only where a region owns
    /// several wedges around the edge (see the module docs, *Radial
    /// order*); elsewhere the combinatorial order already is the angular
    /// one.
    ///
    /// Each sheet's direction into its face is `n × t`, with `t` the edge
    /// direction and `n` the normal of the sheet's forward face use (the
    /// face plane, or the turn to the next vertex when the plane is
    /// unknown); sheets are sorted counter-clockwise about `t`. Angles are
    /// floating point: faces meeting at angles below ~1e-12 rad are not
    /// told apart.
    ///
    /// ```
    /// # use glam::DVec3;
    /// # use terrane::topology::{Model, RegionId};
    /// let mut m = Model::new();
    /// let r = m.add_region(None);
    /// let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
    /// let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x)).collect();
    /// for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
    ///     m.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r).unwrap();
    /// }
    /// let e = m.topology().find_edge(v[0], v[1]).unwrap();
    /// m.sort_radial(e).unwrap();
    /// m.validate().unwrap();
    /// ```
    pub fn sort_radial(&mut self, e: EdgeId) -> Result<(), EditError> {
        let order = self.angular_order(e)?;
        self.topology.set_radial_order(e, &order)
    }

    /// [`Model::sort_radial`] for every edge with three or more faces, with
    /// the shells rebuilt once at the end
    /// ([`Topology::set_radial_orders`]): the step that makes a partition
    /// built face by face from geometry (merged Voronoi cells) match its
    /// embedding. Returns the number of edges whose order changed.
    pub fn sort_radial_all(&mut self) -> Result<usize, EditError> {
        let t = &self.topology;
        let edges: Vec<EdgeId> = t
            .edges()
            .filter(|&e| t.radial_sheets(e).len() >= 3)
            .collect();
        let mut orders = Vec::with_capacity(edges.len());
        for e in edges {
            orders.push((e, self.angular_order(e)?));
        }
        self.topology.set_radial_orders(&orders)
    }

    /// The sheets of `e` (see [`Topology::radial_sheets`]) sorted by angle.
    pub fn angular_order(&self, e: EdgeId) -> Result<Vec<EdgeUseId>, EditError> {
        let t = &self.topology;
        if !t.has_edge(e) {
            return Err(EditError::Dead(e.into()));
        }
        let no = || EditError::NoGeometry(e);
        let [a, b] = t.edge_vertices(e);
        let (pa, pb) = (
            self.position(a).ok_or_else(no)?,
            self.position(b).ok_or_else(no)?,
        );
        let dir = (pb - pa).try_normalize().ok_or_else(no)?;
        let b1 = dir.any_orthonormal_vector();
        let b2 = dir.cross(b1);
        let mut keyed = Vec::new();
        for s in t.radial_sheets(e) {
            let fu = t.eu_face_use(s);
            let sign = match t.fu_orientation(fu) {
                Orientation::Same => 1.0,
                Orientation::Opposite => -1.0,
            };
            let into = match self.geometry.planes.get(t.fu_face(fu)) {
                Some(p) => (p.normal * sign).cross(dir),
                None => {
                    // The next vertex after the edge, seen from the edge.
                    let c = self.position(t.eu_end(t.eu_next(s))).ok_or_else(no)?;
                    let w = c - pb;
                    w - dir * w.dot(dir)
                }
            };
            if into.length_squared() == 0.0 || !into.is_finite() {
                return Err(no());
            }
            keyed.push((into.dot(b2).atan2(into.dot(b1)), s));
        }
        keyed.sort_by(|x, y| x.0.total_cmp(&y.0));
        Ok(keyed.into_iter().map(|(_, s)| s).collect())
    }

    /// The area of face `f` (holes subtracted), from the vector area of
    /// its loops; `None` when a position is missing.
    ///
    /// ```
    /// # use glam::DVec3;
    /// # use terrane::topology::{Model, RegionId};
    /// let mut m = Model::new();
    /// let r = m.add_region(None);
    /// let p = [DVec3::ZERO, DVec3::X * 2.0, DVec3::new(2.0, 3.0, 0.0), DVec3::Y * 3.0];
    /// let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x)).collect();
    /// let f = m.add_face(&v, r, r).unwrap();
    /// assert_eq!(m.face_area(f), Some(6.0));
    /// ```
    pub fn face_area(&self, f: FaceId) -> Option<f64> {
        let mut a = DVec3::ZERO;
        for lp in self.topology.face_loops(f) {
            let p: Option<Vec<DVec3>> = lp.iter().map(|&v| self.position(v)).collect();
            let p = p?;
            for i in 1..p.len().saturating_sub(1) {
                a += (p[i] - p[0]).cross(p[i + 1] - p[0]);
            }
        }
        Some(a.length() / 2.0)
    }

    /// The volume of region `r` by the divergence theorem over its face
    /// uses (outward normals), in a frame centred on one of its vertices so
    /// that UTM-sized coordinates keep their digits. Dangling faces cancel
    /// out. For the exterior it is minus the volume of the model. `None`
    /// when a position is missing.
    ///
    /// ```
    /// # use glam::DVec3;
    /// # use terrane::topology::{Model, RegionId};
    /// let mut m = Model::new();
    /// let r = m.add_region(None);
    /// let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
    /// let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x * 6.0)).collect();
    /// for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
    ///     m.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r).unwrap();
    /// }
    /// assert!((m.region_volume(r).unwrap() - 36.0).abs() < 1e-12);
    /// ```
    pub fn region_volume(&self, r: RegionId) -> Option<f64> {
        let t = &self.topology;
        let mut origin = None;
        let mut six_v = 0.0;
        for &s in t.region_shells(r) {
            for fu in t.shell_face_uses(s) {
                for &lu in t.fu_loop_uses(fu) {
                    let eus = t.loop_use_edge_uses(lu);
                    let p: Option<Vec<DVec3>> =
                        eus.iter().map(|&u| self.position(t.eu_origin(u))).collect();
                    let p = p?;
                    let o = *origin.get_or_insert(p[0]);
                    let q0 = p[0] - o;
                    for i in 1..p.len().saturating_sub(1) {
                        six_v += q0.dot((p[i] - o).cross(p[i + 1] - o));
                    }
                }
            }
        }
        Some(six_v / 6.0)
    }

    /// Compacts the topology and applies the remap to every table.
    pub fn compact(&mut self) -> Remap {
        let m = self.topology.compact();
        self.geometry.positions.apply(&m.vertices);
        self.geometry.planes.apply(&m.faces);
        self.attributes.region_formation.apply(&m.regions);
        self.attributes.face_kind.apply(&m.faces);
        self.attributes.face_fault.apply(&m.faces);
        m
    }

    /// [`Topology::validate`], then every live vertex has a position.
    pub fn validate(&self) -> Result<(), TopologyError> {
        self.topology.validate()?;
        for v in self.topology.vertices() {
            if self.position(v).is_none() {
                return Err(TopologyError::MissingPosition(v));
            }
        }
        Ok(())
    }
}
