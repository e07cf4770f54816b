//! The gravity of a [`Model`]: a partition of space into regions, each of
//! the density contrast of its formation, evaluated **per face** so that a
//! face shared by two regions is computed once and an edit of the model
//! recomputes only the faces it touched (Courrioux et al. 2001, §5: "there
//! is no need to recompute the whole anomaly for each incremental
//! modification").
//!
//! # Per-face decomposition
//!
//! For one homogeneous region R of contrast ρ_R, Gauss's theorem gives
//! `g = −G ρ_R ∮_{∂R} n_out / |q − P| dS` ([`super::polyhedron`]). Summed
//! over the regions of a partition, every face f appears once per side:
//! in its `back` region with its own normal n_f (the face normal points
//! out of `back`, [`crate::topology::Topology::face_regions`]) and in its
//! `front` region with −n_f. Hence
//!
//! ```text
//! g(P) = −G Σ_f (ρ_back(f) − ρ_front(f)) · c_f(P),     c_f(P) = ∫_f n_f / |q − P| dS
//! ```
//!
//! with the exterior's contrast 0. `c_f` depends on the face alone. On a
//! planar triangle t it has the closed form of the line-integral
//! (Okabe 1979; Werner & Scheeres 1997; Tsoulis 2012) formula:
//!
//! ```text
//! c_t = n_t [ Σ_{e ∈ t} (ν_te · r_e) L_e − (n_t · r_t) ω_t ]
//! ```
//!
//! (`ν_te` the outward normal of edge e in the plane of t, `L_e` the line
//! integral of 1/R along e, `ω_t` the signed solid angle of t).
//!
//! # What is shared
//!
//! `L_e` and the vertex distances depend on the edge or vertex and the
//! station only, so the crate-private `gravity::kernel` groups the edge terms of all the
//! triangles at an edge into one dyad and evaluates each `L_e` once:
//!
//! * [`model_field`] puts every face, weighted by its contrast, into one
//!   kernel: an edge where several faces meet (a contact's edge on a fault,
//!   a triple line) and the inner edges of each fan are evaluated once per
//!   station, and the inner edges of a planar fan, whose dyads cancel, not
//!   at all;
//! * [`ModelGravity`] keeps one kernel per face (shared inner edges
//!   only), so that any subset of faces can be removed or added and the
//!   total stays a sum of independent terms.
//!
//! [`fan_field`] evaluates every triangle on its own, the simple sum both
//! are tested against; the superposition tests check all of them against
//! closed bodies.
//!
//! # Polygons
//!
//! A face's loops (outer boundary and holes, as stored) are cut into fans
//! of triangles `(p_0, p_i, p_{i+1})`, each evaluated with its own normal.
//! For a planar face (Voronoi faces are planar and convex) this is exact
//! whatever the fan: a triangle wound backwards has the opposite normal and
//! subtracts, so the signed triangles add up to the polygon, holes included
//! (they run the other way). A face that is not planar (after smoothing)
//! is *defined* by its fan; both regions see the same fan because the face
//! is evaluated once, so the partition stays watertight. Zero-area
//! triangles contribute nothing and are dropped.
//!
//! # Singular stations
//!
//! As in [`super::polyhedron`]: on a face plane the ω term vanishes, on an
//! edge or vertex the edge term (`x ln x → 0`) is dropped.
//!
//! # Cache and incremental update
//!
//! [`ModelGravity`] keeps `c_f` at every station for every face of
//! non-zero weight `ρ_back − ρ_front`, face-major in three `Vec<f64>`
//! (x, y, z), plus the weighted running total per station. Its memory is
//! 24 bytes per face and station ([`ModelGravity::cache_bytes`]).
//! [`ModelGravity::update`] takes the ids of removed faces and of added
//! (or changed) faces: it subtracts the cached columns of the first,
//! evaluates only the second, and adds them. Evaluation is parallel over
//! stations (rayon). Positions are the model's local frame; stations are
//! moved into it (`station − model.geometry().origin`) before any
//! difference, so UTM coordinates keep their digits.
//!
//! ```
//! use glam::DVec3;
//! use terrane::data::{Formation, FormationTable};
//! use terrane::gravity::model::ModelGravity;
//! use terrane::topology::{Model, RegionId};
//! let mut table = FormationTable::new();
//! let granite = table.insert(Formation::new("Granite").with_density(2770.0)).unwrap();
//! // A 100 m cube of granite, 100 m below the station.
//! let mut m = Model::new();
//! let r = m.add_region(Some(granite));
//! let v: Vec<_> = (0..8)
//!     .map(|i| m.add_vertex(DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64 - 2.0) * 100.0))
//!     .collect();
//! for q in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
//!     m.add_face(&q.map(|i| v[i]), RegionId::EXTERIOR, r).unwrap();
//! }
//! let station = DVec3::new(50.0, 50.0, 0.0);
//! let g = ModelGravity::new(&m, &table, 2670.0, &[station]).unwrap();
//! // Same as the closed-body formula on the cube with contrast +100 kg/m³.
//! let cube = terrane::gravity::Body::cuboid(DVec3::new(0.0, 0.0, -200.0), DVec3::new(100.0, 100.0, -100.0), 100.0);
//! let reference = terrane::gravity::PolyhedralModel::new(&[cube]).unwrap().gz(&[station])[0];
//! assert!((g.gz()[0] - reference).abs() < 1e-12 * reference.abs());
//! ```

use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

use super::error::GravityError;
use super::kernel::{Kernel, KernelBuilder, Sums, TILE_TRIANGLES};
use super::{density_contrast, Body, Field, G, MGAL};
use crate::data::{FormationKind, FormationTable};
use crate::delaunay::pure::order::hilbert_sort;
use crate::topology::{FaceId, Model, RegionId, VertexId};

/// Stations per rayon task when one face is evaluated at every station.
const CHUNK: usize = 512;

/// Faces of one batch of [`fan_field`].
const FACE_BATCH: usize = 256;

/// One planar triangle of a face, precomputed in the model's local frame.
#[derive(Clone, Debug, PartialEq)]
struct Tri {
    v: [DVec3; 3],
    /// Unit normal (right-hand rule).
    n: DVec3,
    /// Twice the area.
    area2: f64,
    /// Outward edge normals in the plane, edge k from v[k] to v[k+1].
    nu: [DVec3; 3],
    /// Edge lengths.
    l: [f64; 3],
}

impl Tri {
    fn new(v: [DVec3; 3]) -> Option<Tri> {
        let cross = (v[1] - v[0]).cross(v[2] - v[0]);
        let area2 = cross.length();
        if area2 == 0.0 || !area2.is_finite() {
            return None;
        }
        let n = cross / area2;
        let mut nu = [DVec3::ZERO; 3];
        let mut l = [0.0; 3];
        for k in 0..3 {
            let d = v[(k + 1) % 3] - v[k];
            l[k] = d.length();
            nu[k] = d.cross(n) / l[k];
        }
        Some(Tri { v, n, area2, nu, l })
    }

    /// `n_t ∫_t 1/|q − p| dS` at `p` (local frame), m.
    #[inline]
    fn contribution(&self, p: DVec3) -> DVec3 {
        let r = self.v.map(|v| v - p);
        let len = r.map(|x| x.length());
        let mut integral = 0.0;
        for k in 0..3 {
            let j = (k + 1) % 3;
            let (a, b, l) = (r[k], r[j], self.l[k]);
            // R_a + R_b − l without cancellation (see polyhedron.rs).
            let den = 2.0 * (len[k] * len[j] + a.dot(b)) / (len[k] + len[j] + l);
            if den <= 0.0 || !den.is_finite() {
                // On the edge: ν·r = 0 there and x ln x → 0.
                continue;
            }
            integral += self.nu[k].dot(a) * (2.0 * l / den).ln_1p();
        }
        let h = self.n.dot(r[0] + r[1] + r[2]) / 3.0;
        let denom = len[0] * len[1] * len[2]
            + len[0] * r[1].dot(r[2])
            + len[1] * r[2].dot(r[0])
            + len[2] * r[0].dot(r[1]);
        let omega = 2.0 * (self.area2 * h).atan2(denom);
        integral -= h * omega;
        self.n * integral
    }
}

/// The fan triangles of face `f` in the model's local frame, outer loop
/// and holes, wound as the face (normals by the right-hand rule point into
/// its `front` region). Zero-area triangles are dropped.
///
/// ```
/// # use glam::DVec3;
/// # use terrane::topology::{Model, RegionId};
/// let mut m = Model::new();
/// let r = m.add_region(None);
/// let v: Vec<_> = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y].iter().map(|&p| m.add_vertex(p)).collect();
/// let f = m.add_face(&v, RegionId::EXTERIOR, r).unwrap();
/// let t = terrane::gravity::model::face_triangles(&m, f).unwrap();
/// assert_eq!(t.len(), 2);
/// ```
pub fn face_triangles(model: &Model, f: FaceId) -> Result<Vec<[DVec3; 3]>, GravityError> {
    Ok(face_fan(model, f)?.into_iter().map(|(_, p)| p).collect())
}

/// One fan triangle: its vertices and their positions.
type FanTriangle = ([VertexId; 3], [DVec3; 3]);

/// [`face_triangles`] with the vertices of each triangle.
fn face_fan(model: &Model, f: FaceId) -> Result<Vec<FanTriangle>, GravityError> {
    let mut out = Vec::new();
    for lp in model.topology.face_loops(f) {
        let mut p = Vec::with_capacity(lp.len());
        for &v in &lp {
            p.push(
                model
                    .position(v)
                    .ok_or_else(|| GravityError::MissingPosition {
                        face: format!("{f:?}"),
                        vertex: format!("{v:?}"),
                    })?,
            );
        }
        for i in 1..p.len().saturating_sub(1) {
            let t = [p[0], p[i], p[i + 1]];
            if (t[1] - t[0]).cross(t[2] - t[0]).length() > 0.0 {
                out.push(([lp[0], lp[i], lp[i + 1]], t));
            }
        }
    }
    Ok(out)
}

/// Adds the fan of face `f` to `kernel` with contrast `weight`; vertices
/// are keyed by their handle, so faces meeting at an edge share its `L_e`.
fn add_face(
    kernel: &mut KernelBuilder,
    model: &Model,
    f: FaceId,
    weight: f64,
) -> Result<(), GravityError> {
    for (v, p) in face_fan(model, f)? {
        kernel.triangle(v.map(|v| v.index() as u64), p, weight);
    }
    Ok(())
}

/// The density contrast of a region: 0 for the exterior region and for
/// regions of an `exterior` formation (air), else the formation's density
/// minus `reference` (kg/m³).
///
/// ```
/// # use terrane::data::{Formation, FormationTable};
/// # use terrane::topology::{Model, RegionId};
/// let mut t = FormationTable::new();
/// let g = t.insert(Formation::new("Granite").with_density(2650.0)).unwrap();
/// let mut m = Model::new();
/// let r = m.add_region(Some(g));
/// assert_eq!(terrane::gravity::model::region_contrast(&m, &t, 2670.0, r).unwrap(), -20.0);
/// assert_eq!(terrane::gravity::model::region_contrast(&m, &t, 2670.0, RegionId::EXTERIOR).unwrap(), 0.0);
/// ```
pub fn region_contrast(
    model: &Model,
    table: &FormationTable,
    reference: f64,
    r: RegionId,
) -> Result<f64, GravityError> {
    if r == RegionId::EXTERIOR {
        return Ok(0.0);
    }
    let f = model
        .formation(r)
        .ok_or_else(|| GravityError::NoFormation {
            region: format!("{r:?}"),
        })?;
    if table.get(f).map(|x| x.kind) == Some(FormationKind::Exterior) {
        return Ok(0.0);
    }
    density_contrast(table, f, reference)
}

/// Closed [`Body`]s, one per live region other than the exterior, in world
/// coordinates, built from the same fan triangles as [`ModelGravity`]
/// (reversed for the `front` side, so every body is oriented outward).
/// Summing [`super::PolyhedralModel`] over them is the region-by-region
/// evaluation the per-face sum must equal.
pub fn region_bodies(
    model: &Model,
    table: &FormationTable,
    reference: f64,
) -> Result<Vec<(RegionId, Body)>, GravityError> {
    let mut bodies: HashMap<RegionId, Body> = HashMap::new();
    let mut order = Vec::new();
    for f in model.topology.faces() {
        let (front, back) = model.topology.face_regions(f);
        let tris = face_triangles(model, f)?;
        for (r, flip) in [(back, false), (front, true)] {
            if r == RegionId::EXTERIOR {
                continue;
            }
            let rho = region_contrast(model, table, reference, r)?;
            let b = bodies.entry(r).or_insert_with(|| {
                order.push(r);
                Body::new(Vec::new(), Vec::new(), rho)
            });
            for t in &tris {
                let base = b.vertices.len() as u32;
                b.vertices
                    .extend(t.iter().map(|&p| p + model.geometry.origin));
                b.triangles.push(if flip {
                    [base, base + 2, base + 1]
                } else {
                    [base, base + 1, base + 2]
                });
            }
        }
    }
    order.sort();
    Ok(order
        .into_iter()
        .map(|r| {
            let mut b = bodies.remove(&r).expect("listed");
            weld(&mut b);
            (r, b)
        })
        .collect())
}

/// Merges bitwise-equal vertices so that the body's edges match up (its
/// closedness check works on vertex indices).
fn weld(b: &mut Body) {
    let mut index: HashMap<[u64; 3], u32> = HashMap::new();
    let mut vertices = Vec::new();
    let remap: Vec<u32> = b
        .vertices
        .iter()
        .map(|p| {
            *index
                .entry([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
                .or_insert_with(|| {
                    vertices.push(*p);
                    vertices.len() as u32 - 1
                })
        })
        .collect();
    for t in &mut b.triangles {
        *t = t.map(|i| remap[i as usize]);
    }
    b.vertices = vertices;
}

/// A cached face: its id, weight `ρ_back − ρ_front` and its fan at unit
/// contrast, inner edges shared (the crate-private `gravity::kernel`).
#[derive(Clone, Debug)]
struct Slot {
    face: FaceId,
    weight: f64,
    kernel: Kernel,
}

impl Slot {
    /// Face `f`'s contrast (back minus front) and fan triangles.
    fn of(
        model: &Model,
        table: &FormationTable,
        reference: f64,
        f: FaceId,
    ) -> Result<Slot, GravityError> {
        let weight = face_weight(model, table, reference, f)?;
        let mut kernel = KernelBuilder::new(usize::MAX);
        add_face(&mut kernel, model, f, 1.0)?;
        Ok(Slot {
            face: f,
            weight,
            kernel: kernel.finish(),
        })
    }
}

/// What an [`ModelGravity::update`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UpdateStats {
    /// Cached faces whose contribution was subtracted.
    pub removed: usize,
    /// Faces evaluated and added (zero-weight faces are not counted).
    pub evaluated: usize,
}

/// The gravity of a model at a fixed set of stations, with per-face
/// contributions cached for incremental updates (module docs).
#[derive(Clone, Debug)]
pub struct ModelGravity {
    table: FormationTable,
    reference: f64,
    stations: Vec<DVec3>,
    /// Stations in the model's local frame.
    local: Vec<DVec3>,
    origin: DVec3,
    slots: Vec<Slot>,
    slot_of: HashMap<FaceId, usize>,
    // c_f at every station, face-major: slot k owns [k·n, (k+1)·n).
    cx: Vec<f64>,
    cy: Vec<f64>,
    cz: Vec<f64>,
    /// Σ_f weight_f · c_f per station (m · kg/m³).
    total: Vec<DVec3>,
}

impl ModelGravity {
    /// Evaluates every live face of `model` at `stations` (world
    /// coordinates, m), with region contrasts from `table` minus
    /// `reference` (kg/m³; [`region_contrast`]).
    pub fn new(
        model: &Model,
        table: &FormationTable,
        reference: f64,
        stations: &[DVec3],
    ) -> Result<ModelGravity, GravityError> {
        check_parameters(reference, stations)?;
        let origin = model.geometry.origin;
        let mut g = ModelGravity {
            table: table.clone(),
            reference,
            stations: stations.to_vec(),
            local: stations.iter().map(|&p| p - origin).collect(),
            origin,
            slots: Vec::new(),
            slot_of: HashMap::new(),
            cx: Vec::new(),
            cy: Vec::new(),
            cz: Vec::new(),
            total: vec![DVec3::ZERO; stations.len()],
        };
        let faces: Vec<FaceId> = model.topology.faces().collect();
        g.update(model, &[], &faces)?;
        Ok(g)
    }

    /// Applies an edit of the model: subtracts the cached contribution of
    /// every face in `removed` (ids not cached are ignored: zero-weight
    /// faces are never cached), then evaluates every face in `added` from
    /// the current `model` and adds it. A face whose geometry or regions
    /// changed goes in both lists (or only in `added`: an added id that is
    /// cached is replaced). The model's origin must not have changed.
    ///
    /// Only the faces listed are evaluated; the result equals
    /// [`ModelGravity::new`] on the edited model up to rounding.
    pub fn update(
        &mut self,
        model: &Model,
        removed: &[FaceId],
        added: &[FaceId],
    ) -> Result<UpdateStats, GravityError> {
        if model.geometry.origin != self.origin {
            return Err(GravityError::Parameter {
                what: format!(
                    "the model's origin moved from {} to {}; build a new ModelGravity",
                    self.origin, model.geometry.origin
                ),
            });
        }
        // Read everything first so that an error leaves the cache as it was.
        let mut fresh = Vec::with_capacity(added.len());
        for &f in added {
            fresh.push(Slot::of(model, &self.table, self.reference, f)?);
        }
        let mut stats = UpdateStats::default();
        for &f in removed.iter().chain(added) {
            if self.remove(f) {
                stats.removed += 1;
            }
        }
        for s in fresh {
            if s.weight == 0.0 || s.kernel.num_triangles() == 0 {
                continue;
            }
            self.add(s);
            stats.evaluated += 1;
        }
        Ok(stats)
    }

    /// Subtracts and drops the column of `f`; false when not cached.
    fn remove(&mut self, f: FaceId) -> bool {
        let Some(k) = self.slot_of.remove(&f) else {
            return false;
        };
        let n = self.local.len();
        let w = self.slots[k].weight;
        let col = k * n..(k + 1) * n;
        self.total
            .par_iter_mut()
            .zip(self.cx[col.clone()].par_iter())
            .zip(self.cy[col.clone()].par_iter())
            .zip(self.cz[col].par_iter())
            .for_each(|(((t, &x), &y), &z)| *t -= DVec3::new(x, y, z) * w);
        // Move the last column into the hole.
        let last = self.slots.len() - 1;
        if k != last {
            for c in [&mut self.cx, &mut self.cy, &mut self.cz] {
                c.copy_within(last * n..(last + 1) * n, k * n);
            }
            self.slot_of.insert(self.slots[last].face, k);
        }
        self.slots.swap_remove(k);
        for c in [&mut self.cx, &mut self.cy, &mut self.cz] {
            c.truncate(last * n);
        }
        true
    }

    /// Evaluates a face at every station (parallel over stations), stores
    /// its column and adds it to the total.
    fn add(&mut self, s: Slot) {
        let n = self.local.len();
        let k = self.slots.len();
        for c in [&mut self.cx, &mut self.cy, &mut self.cz] {
            c.resize((k + 1) * n, 0.0);
        }
        let (kernel, w) = (&s.kernel, s.weight);
        let scratch = kernel.scratch_len();
        let col = k * n..(k + 1) * n;
        self.cx[col.clone()]
            .par_chunks_mut(CHUNK)
            .zip(self.cy[col.clone()].par_chunks_mut(CHUNK))
            .zip(self.cz[col].par_chunks_mut(CHUNK))
            .zip(self.local.par_chunks(CHUNK))
            .zip(self.total.par_chunks_mut(CHUNK))
            .for_each(|((((x, y), z), p), t)| {
                let mut r = vec![[0.0f64; 4]; scratch];
                for i in 0..p.len() {
                    let mut sums = Sums::default();
                    kernel.add_at::<false>(p[i], &mut r, &mut sums);
                    let c = DVec3::from_array(sums.g);
                    x[i] = c.x;
                    y[i] = c.y;
                    z[i] = c.z;
                    t[i] += c * w;
                }
            });
        self.slot_of.insert(s.face, k);
        self.slots.push(s);
    }

    /// The stations (world coordinates).
    pub fn stations(&self) -> &[DVec3] {
        &self.stations
    }

    /// Number of cached faces (faces of non-zero weight).
    pub fn num_faces(&self) -> usize {
        self.slots.len()
    }

    /// Bytes held by the per-face, per-station cache.
    pub fn cache_bytes(&self) -> usize {
        (self.cx.capacity() + self.cy.capacity() + self.cz.capacity()) * std::mem::size_of::<f64>()
    }

    /// The attraction at every station (mGal; [`Field`] conventions).
    pub fn field(&self) -> Vec<Field> {
        let s = -G / MGAL;
        self.total.iter().map(|&t| Field { g: t * s }).collect()
    }

    /// The vertical anomaly at every station (mGal, positive downward).
    pub fn gz(&self) -> Vec<f64> {
        self.field().iter().map(Field::gz).collect()
    }

    /// The contribution of one cached face to the field at every station
    /// (mGal), or `None` when the face is not cached.
    pub fn face_field(&self, f: FaceId) -> Option<Vec<Field>> {
        let &k = self.slot_of.get(&f)?;
        let n = self.local.len();
        let s = -G / MGAL * self.slots[k].weight;
        Some(
            (0..n)
                .map(|i| Field {
                    g: DVec3::new(self.cx[k * n + i], self.cy[k * n + i], self.cz[k * n + i]) * s,
                })
                .collect(),
        )
    }
}

/// A finite reference density and finite stations.
fn check_parameters(reference: f64, stations: &[DVec3]) -> Result<(), GravityError> {
    if !reference.is_finite() {
        return Err(GravityError::Parameter {
            what: format!("reference density {reference} is not a finite number of kg/m³"),
        });
    }
    if let Some(p) = stations.iter().find(|p| !p.is_finite()) {
        return Err(GravityError::Parameter {
            what: format!("station {p} is not finite"),
        });
    }
    Ok(())
}

/// The attraction of `model` at `stations` (world coordinates, m; mGal,
/// [`Field`] conventions), the same sum as [`ModelGravity::new`] but
/// without its per-face cache: memory is one vector per station plus the
/// model's triangles, instead of one vector per face and station (3.4 GB
/// for 1.4·10⁵ faces at 10³ stations). Use it when the model will not be
/// edited. Every face's fan goes into one kernel (the crate-private
/// `gravity::kernel`) weighted by the face's contrast, faces in Hilbert
/// order of their centroids so that neighbours share a tile, and an edge
/// where faces meet (inside a fan, or between faces) has its line integral
/// evaluated once per station, every vertex its distance once.
/// `progress(done, total)` is called with the stations done so far.
///
/// ```
/// use glam::DVec3;
/// use terrane::data::{Formation, FormationTable};
/// use terrane::gravity::model::{model_field, ModelGravity};
/// use terrane::topology::{Model, RegionId};
/// let mut table = FormationTable::new();
/// let rock = table
///     .insert(Formation { density: Some(3670.0), ..Formation::new("Rock") })
///     .unwrap();
/// // A unit tetrahedron of the rock.
/// let mut m = Model::new();
/// let r = m.add_region(Some(rock));
/// let v: Vec<_> = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z]
///     .into_iter()
///     .map(|p| m.add_vertex(p))
///     .collect();
/// for f in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
///     m.add_face(&f.map(|k| v[k]), RegionId::EXTERIOR, r).unwrap();
/// }
/// let st = [DVec3::new(0.2, 0.2, 2.0)];
/// let mut calls = 0;
/// let direct = model_field(&m, &table, 2670.0, &st, &mut |_, _| calls += 1).unwrap();
/// let cached = ModelGravity::new(&m, &table, 2670.0, &st).unwrap().field();
/// assert!((direct[0].gz() - cached[0].gz()).abs() <= 1e-12 * cached[0].gz().abs());
/// assert!(calls >= 1);
/// ```
pub fn model_field(
    model: &Model,
    table: &FormationTable,
    reference: f64,
    stations: &[DVec3],
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Vec<Field>, GravityError> {
    check_parameters(reference, stations)?;
    let origin = model.geometry.origin;
    let local: Vec<DVec3> = stations.iter().map(|&p| p - origin).collect();
    // Faces along a Hilbert curve through their centroids, so that the
    // faces of a tile are neighbours and share their edges (in face-id
    // order a smoothed model's tiles shared few: 2.1 edges per triangle
    // instead of about 1.5).
    let mut weighted = Vec::new();
    let mut centroids = Vec::new();
    for f in model.topology.faces() {
        let weight = face_weight(model, table, reference, f)?;
        if weight != 0.0 {
            let vs = model.topology.face_vertices(f);
            let c = vs.iter().filter_map(|&v| model.position(v)).sum::<DVec3>()
                / vs.len().max(1) as f64;
            weighted.push((f, weight));
            centroids.push(c.to_array());
        }
    }
    let mut order: Vec<u32> = (0..weighted.len() as u32).collect();
    hilbert_sort(&centroids, &mut order);
    let mut kernel = KernelBuilder::new(TILE_TRIANGLES);
    for i in order {
        let (f, weight) = weighted[i as usize];
        add_face(&mut kernel, model, f, weight)?;
    }
    let s = -G / MGAL;
    Ok(kernel
        .finish()
        .evaluate::<false>(&local, progress)
        .into_iter()
        .map(|t| Field {
            g: DVec3::from_array(t.g) * s,
        })
        .collect())
}

/// `ρ_back − ρ_front` of face `f` ([`region_contrast`]).
fn face_weight(
    model: &Model,
    table: &FormationTable,
    reference: f64,
    f: FaceId,
) -> Result<f64, GravityError> {
    let (front, back) = model.topology.face_regions(f);
    Ok(region_contrast(model, table, reference, back)?
        - region_contrast(model, table, reference, front)?)
}

/// The field of `model` evaluated the simple way, each fan triangle of
/// each face on its own (three `ln`, three `sqrt` and one `atan2` per
/// triangle and station, nothing shared): the reference that
/// [`model_field`] and [`ModelGravity`], which share edges and vertices,
/// are tested and benchmarked against. Same arguments and units as
/// [`model_field`], without progress.
///
/// ```
/// # use glam::DVec3;
/// # use terrane::data::{Formation, FormationTable};
/// # use terrane::gravity::model::{fan_field, model_field};
/// # use terrane::topology::{Model, RegionId};
/// # let mut table = FormationTable::new();
/// # let rock = table.insert(Formation::new("Rock").with_density(3000.0)).unwrap();
/// # let mut m = Model::new();
/// # let r = m.add_region(Some(rock));
/// # let v: Vec<_> = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z].into_iter().map(|p| m.add_vertex(p)).collect();
/// # for f in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
/// #     m.add_face(&f.map(|k| v[k]), RegionId::EXTERIOR, r).unwrap();
/// # }
/// let st = [DVec3::new(0.3, 0.1, 1.5)];
/// let a = fan_field(&m, &table, 2670.0, &st).unwrap()[0].gz();
/// let b = model_field(&m, &table, 2670.0, &st, &mut |_, _| {}).unwrap()[0].gz();
/// assert!((a - b).abs() <= 1e-12 * a.abs());
/// ```
pub fn fan_field(
    model: &Model,
    table: &FormationTable,
    reference: f64,
    stations: &[DVec3],
) -> Result<Vec<Field>, GravityError> {
    check_parameters(reference, stations)?;
    let origin = model.geometry.origin;
    let local: Vec<DVec3> = stations.iter().map(|&p| p - origin).collect();
    let mut faces = Vec::new();
    for f in model.topology.faces() {
        let weight = face_weight(model, table, reference, f)?;
        let tris: Vec<Tri> = face_triangles(model, f)?
            .into_iter()
            .filter_map(Tri::new)
            .collect();
        if weight != 0.0 && !tris.is_empty() {
            faces.push((weight, tris));
        }
    }
    // Faces in batches, each batch at every station in parallel: a batch's
    // triangles stay in cache while the stations go by.
    let mut total = vec![DVec3::ZERO; local.len()];
    for batch in faces.chunks(FACE_BATCH) {
        total
            .par_chunks_mut(CHUNK)
            .zip(local.par_chunks(CHUNK))
            .for_each(|(t, p)| {
                for i in 0..p.len() {
                    for (w, tris) in batch {
                        let c: DVec3 = tris.iter().map(|tr| tr.contribution(p[i])).sum();
                        t[i] += c * *w;
                    }
                }
            });
    }
    let s = -G / MGAL;
    Ok(total.into_iter().map(|t| Field { g: t * s }).collect())
}
