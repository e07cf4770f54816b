//! Insert a surface (MMT "Constructive Nonregularized Geometry
//! Operators"): a triangulated surface — a fault or a horizon drawn in
//! GOCAD — is cut into the model.
//!
//! 1. Every face of the model is fanned into triangles; an R*-tree of the
//!    surface's triangles gives the candidate pairs.
//! 2. Each pair is decided exactly ([`orient3d`]): an edge of one triangle
//!    crosses the other's interior, or it does not. Two crossings make a
//!    segment of the intersection curve. A point where the surface only
//!    touches the model (a vertex on a face, an edge through an edge) is
//!    refused with its position: such contacts are not generic and this
//!    operator does not perturb them.
//! 3. Each crossing point is computed once, keyed by the edge and the
//!    triangle that make it, so every triangle around an edge sees the same
//!    point. Points on axis-aligned faces (the box) keep the face's
//!    coordinate exactly.
//! 4. Each cut triangle — of the model or of the surface — is
//!    re-triangulated in its plane with its segments as constraints
//!    (`spade` constrained Delaunay, exact predicates); the model's cut
//!    faces are replaced by their pieces (same regions, kind and fault).
//! 5. The surface's pieces fall into patches between intersection curves;
//!    each patch lies in one region (exact point location of one of its
//!    points in the model before the edit). Patches outside the box or in
//!    the air are dropped — a surface larger than the box is clipped to it
//!    — and the others become dangling faces of their region, of kind
//!    fault (a new fault of the fault table) or contact.
//! 6. Radial orders are sorted from the geometry, and a region that the
//!    surface closes off is split (by the volumes pass of `ops`): a fault through a
//!    layer makes two regions, a fault that dies out stays dangling.
//!
//! ```
//! use glam::DVec3;
//! use terrane::data::TriSurface;
//! use terrane::mesh::testing::stacked_boxes;
//! use terrane::ops::insert::{insert_surface, Kind};
//! let (mut m, _) = stacked_boxes();
//! let b = terrane::geom::Aabb { min: DVec3::ZERO, max: DVec3::new(1.0, 1.0, 2.0) };
//! // The plane x = 0.3, larger than the box.
//! let q = [(-1.0, -1.0), (2.0, -1.0), (2.0, 3.0), (-1.0, 3.0)].map(|(y, z)| DVec3::new(0.3, y, z));
//! let s = TriSurface { vertices: q.to_vec(), triangles: vec![[0, 1, 2], [0, 2, 3]] };
//! let r = insert_surface(&mut m, &s, &b, Kind::Fault, "F1").unwrap();
//! m.validate().unwrap();
//! assert!((r.area - 2.0).abs() < 1e-12);
//! assert_eq!(m.topology().num_regions(), 5); // the exterior and 2 × 2
//! ```

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::path::Path;

use glam::{DVec2, DVec3};
use rstar::{RTree, RTreeObject, AABB};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation};

use super::OpsError;
use crate::data::TriSurface;
use crate::geom::intersect::{in_closed_triangle, orient2d, segments_meet_2d, Projection};
use crate::geom::polygon::triangulate_with_holes;
use crate::geom::predicates::{orient3d, Sign};
use crate::geom::Aabb;
use crate::topology::{FaceId, FaceKind, FaultId, Model, RegionId, VertexId};

/// What the inserted surface is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A fault: its faces are [`FaceKind::Fault`] of a new fault.
    Fault,
    /// A contact (a horizon): its faces are [`FaceKind::Contact`].
    Interface,
}

/// What an insertion did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Inserted {
    /// The fault made, for [`Kind::Fault`].
    pub fault: Option<FaultId>,
    /// Model faces cut and replaced by their pieces.
    pub faces_cut: usize,
    /// The pieces that replaced them.
    pub pieces: usize,
    /// Faces of the surface inside the model.
    pub surface_faces: Vec<FaceId>,
    /// Their area.
    pub area: f64,
    /// Segments of the intersection curves.
    pub curve_segments: usize,
    /// Surface triangles' pieces dropped: outside the box or in the air.
    pub dropped: usize,
    /// Regions split, with the regions made from them.
    pub split: Vec<(RegionId, Vec<RegionId>)>,
}

impl fmt::Display for Inserted {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "inserted {} face(s), {:.6e} m2 ({} piece(s) outside the rock dropped); {} model face(s) cut into {} piece(s) along {} curve segment(s)",
            self.surface_faces.len(),
            self.area,
            self.dropped,
            self.faces_cut,
            self.pieces,
            self.curve_segments
        )?;
        for (r, made) in &self.split {
            let made: Vec<String> = made.iter().map(|m| m.0.to_string()).collect();
            write!(
                f,
                "; region {} split, new region(s) {}",
                r.0,
                made.join(",")
            )?;
        }
        Ok(())
    }
}

/// Reads the first triangulated surface of a GOCAD TSurf (`.ts`) or
/// Wavefront OBJ (`.obj`) file, with its name.
pub fn read_surface(path: &Path) -> Result<(TriSurface, String), OpsError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let read = |e: crate::io::ReadError| OpsError::Option(e.to_string());
    let found = match ext.as_str() {
        "ts" | "gocad" => crate::io::gocad::read_gocad(path)
            .map_err(read)?
            .into_iter()
            .find(|o| !o.triangles.is_empty())
            .map(|o| (o.surface(), o.name)),
        "obj" => crate::io::obj::read_obj(path)
            .map_err(read)?
            .into_iter()
            .find(|o| !o.mesh.triangles.is_empty())
            .map(|o| (o.mesh, o.name)),
        _ => {
            return Err(OpsError::Option(format!(
                "{}: give a surface as GOCAD TSurf (.ts) or OBJ (.obj)",
                path.display()
            )))
        }
    };
    found.ok_or_else(|| {
        OpsError::Option(format!(
            "{}: no triangulated surface in the file",
            path.display()
        ))
    })
}

/// A point of the arrangement, named by what makes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Key {
    /// A vertex of the model.
    Model(VertexId),
    /// A vertex of the surface.
    Surf(u32),
    /// Model edge (sorted ends) × surface triangle.
    EdgeCut(VertexId, VertexId, u32),
    /// Surface edge (sorted ends) × model triangle.
    SurfCut(u32, u32, u32),
}

/// A triangle of a model face.
struct ModelTri {
    face: FaceId,
    v: [VertexId; 3],
    p: [DVec3; 3],
}

struct Envelope {
    index: u32,
    aabb: AABB<[f64; 3]>,
}

impl RTreeObject for Envelope {
    type Envelope = AABB<[f64; 3]>;
    fn envelope(&self) -> Self::Envelope {
        self.aabb
    }
}

fn aabb(p: &[DVec3; 3]) -> AABB<[f64; 3]> {
    let lo = p[0].min(p[1]).min(p[2]);
    let hi = p[0].max(p[1]).max(p[2]);
    AABB::from_corners(lo.to_array(), hi.to_array())
}

/// How a segment meets a triangle, exactly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Meet {
    Miss,
    Cross,
    Touch,
}

/// Whether segment `a b` crosses the interior of triangle `t` (exact):
/// [`Meet::Touch`] for any contact that is not a proper crossing.
fn meet(a: DVec3, b: DVec3, t: &[DVec3; 3]) -> Meet {
    let [p, q, r] = *t;
    let (oa, ob) = (orient3d(p, q, r, a), orient3d(p, q, r, b));
    if oa != Sign::Zero && oa == ob {
        return Meet::Miss;
    }
    let normal = (q - p).cross(r - p);
    if normal == DVec3::ZERO || crate::geom::polyhedron::collinear(p, q, r) {
        return Meet::Miss;
    }
    let proj = Projection::dominant(normal);
    let [p2, q2, r2, a2, b2] = [p, q, r, a, b].map(|x| proj.apply(x));
    match (oa, ob) {
        (Sign::Zero, Sign::Zero) => {
            let inside = in_closed_triangle(p2, q2, r2, a2)
                || in_closed_triangle(p2, q2, r2, b2)
                || segments_meet_2d(a2, b2, p2, q2)
                || segments_meet_2d(a2, b2, q2, r2)
                || segments_meet_2d(a2, b2, r2, p2);
            if inside {
                Meet::Touch
            } else {
                Meet::Miss
            }
        }
        (Sign::Zero, _) | (_, Sign::Zero) => {
            let on = if oa == Sign::Zero { a2 } else { b2 };
            if in_closed_triangle(p2, q2, r2, on) {
                Meet::Touch
            } else {
                Meet::Miss
            }
        }
        _ => {
            let e = [
                orient3d(a, b, p, q),
                orient3d(a, b, q, r),
                orient3d(a, b, r, p),
            ];
            if e.contains(&Sign::Positive) && e.contains(&Sign::Negative) {
                Meet::Miss
            } else if e.contains(&Sign::Zero) {
                Meet::Touch
            } else {
                Meet::Cross
            }
        }
    }
}

/// Where segment `a b` crosses the plane of `t`; on an axis-aligned
/// triangle the point keeps its plane's coordinate exactly.
fn crossing(a: DVec3, b: DVec3, t: &[DVec3; 3]) -> DVec3 {
    let n = (t[1] - t[0]).cross(t[2] - t[0]);
    let (da, db) = (n.dot(a - t[0]), n.dot(b - t[0]));
    let s = (da / (da - db)).clamp(0.0, 1.0);
    let mut p = a + (b - a) * s;
    for k in 0..3 {
        if t[0][k] == t[1][k] && t[1][k] == t[2][k] {
            p[k] = t[0][k];
        }
    }
    p
}

/// The pieces of one triangle cut by its segments.
struct Cut {
    /// Points on each edge (edge m runs from corner m to corner m + 1),
    /// with their parameter along it.
    edges: [Vec<(f64, Key)>; 3],
    /// Points inside.
    inside: Vec<Key>,
    /// Constraint segments.
    segments: Vec<(Key, Key)>,
}

impl Cut {
    fn new() -> Cut {
        Cut {
            edges: [Vec::new(), Vec::new(), Vec::new()],
            inside: Vec::new(),
            segments: Vec::new(),
        }
    }
}

fn param(a: DVec3, b: DVec3, p: DVec3) -> f64 {
    let d = b - a;
    (p - a).dot(d) / d.length_squared()
}

/// The boundary ring of a cut triangle: corners and edge points in order.
fn ring(corners: [Key; 3], cut: &Cut) -> Vec<Key> {
    let mut out = Vec::new();
    for (corner, edge) in corners.iter().zip(&cut.edges) {
        out.push(*corner);
        let mut pts = edge.clone();
        pts.sort_by(|x, y| x.0.total_cmp(&y.0));
        pts.dedup_by_key(|x| x.1);
        out.extend(pts.into_iter().map(|(_, k)| k));
    }
    out
}

/// Constrained triangulation of a cut triangle in its plane: the pieces,
/// oriented as the triangle, as keys.
fn subdivide(
    corners: [Key; 3],
    pos: [DVec3; 3],
    cut: &Cut,
    points: &HashMap<Key, DVec3>,
) -> Result<Vec<[Key; 3]>, String> {
    let proj = Projection::dominant((pos[1] - pos[0]).cross(pos[2] - pos[0]));
    let at = |k: &Key| -> DVec2 { proj.apply(points[k]) };
    let boundary = ring(corners, cut);
    let mut cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::new();
    let mut handles: HashMap<Key, _> = HashMap::new();
    let mut key_of: HashMap<usize, Key> = HashMap::new();
    for k in boundary.iter().chain(&cut.inside) {
        if handles.contains_key(k) {
            continue;
        }
        let p = at(k);
        let h = cdt
            .insert(Point2::new(p.x, p.y))
            .map_err(|e| format!("a point cannot be triangulated: {e:?}"))?;
        if let Some(other) = key_of.insert(h.index(), *k) {
            return Err(format!(
                "two intersection points coincide ({other:?}, {k:?})"
            ));
        }
        handles.insert(*k, h);
    }
    let n = boundary.len();
    let constraints = (0..n)
        .map(|i| (boundary[i], boundary[(i + 1) % n]))
        .chain(cut.segments.iter().copied());
    for (a, b) in constraints {
        let (ha, hb) = (handles[&a], handles[&b]);
        if ha == hb {
            continue;
        }
        if !cdt.can_add_constraint(ha, hb) {
            return Err("two intersection curves cross inside one triangle".into());
        }
        cdt.add_constraint(ha, hb);
    }
    // Inside: the faces not reached from the outer face without crossing
    // a constraint. The ring's points on an edge of the triangle are only
    // nearly on it, so a sliver between the edge and the ring can sit
    // inside the hull; it is reached from outside across the hull edge.
    let mut outside = std::collections::HashSet::new();
    let mut stack = Vec::new();
    for f in cdt.inner_faces() {
        let on_hull = f
            .adjacent_edges()
            .iter()
            .any(|e| e.rev().face().is_outer() && !cdt.is_constraint_edge(e.as_undirected().fix()));
        if on_hull && outside.insert(f.fix()) {
            stack.push(f.fix());
        }
    }
    while let Some(f) = stack.pop() {
        for e in cdt.face(f).adjacent_edges() {
            if cdt.is_constraint_edge(e.as_undirected().fix()) {
                continue;
            }
            if let Some(g) = e.rev().face().as_inner() {
                if outside.insert(g.fix()) {
                    stack.push(g.fix());
                }
            }
        }
    }
    let want = orient2d(at(&corners[0]), at(&corners[1]), at(&corners[2]));
    let mut out = Vec::new();
    for f in cdt.inner_faces() {
        if outside.contains(&f.fix()) {
            continue;
        }
        let t = f.vertices().map(|v| key_of[&v.fix().index()]);
        let o = orient2d(at(&t[0]), at(&t[1]), at(&t[2]));
        if o == Sign::Zero {
            continue;
        }
        out.push(if o == want { t } else { [t[0], t[2], t[1]] });
    }
    Ok(out)
}

fn touch(model: &Model, p: DVec3) -> OpsError {
    let w = p + model.geometry().origin;
    OpsError::Geometry(format!(
        "the surface touches the model without crossing it near ({:.3}, {:.3}, {:.3}) (a vertex on a face, or an edge through an edge); such contacts are not generic: move the surface by a small amount",
        w.x, w.y, w.z
    ))
}

/// Inserts `surface` (world coordinates) into `model`, whose box is
/// `bounds` (see the module docs).
pub fn insert_surface(
    model: &mut Model,
    surface: &TriSurface,
    bounds: &Aabb,
    kind: Kind,
    name: &str,
) -> Result<Inserted, OpsError> {
    let origin = model.geometry().origin;
    let sp: Vec<DVec3> = surface.vertices.iter().map(|&p| p - origin).collect();
    if let Some(p) = surface.vertices.iter().find(|p| !p.is_finite()) {
        return Err(OpsError::Option(format!(
            "surface vertex {p} is not finite"
        )));
    }
    let mut stris: Vec<[u32; 3]> = Vec::new();
    for t in &surface.triangles {
        if t.iter().any(|&i| i as usize >= sp.len()) {
            return Err(OpsError::Option(format!(
                "surface triangle {t:?} names a vertex past the {} given",
                sp.len()
            )));
        }
        let p = t.map(|i| sp[i as usize]);
        if !crate::geom::polyhedron::collinear(p[0], p[1], p[2]) {
            stris.push(*t);
        }
    }
    if stris.is_empty() {
        return Err(OpsError::Empty(
            "the surface has no triangle of positive area".into(),
        ));
    }
    let spos = |t: &[u32; 3]| t.map(|i| sp[i as usize]);

    // 1. The model's faces as triangles.
    let t = model.topology();
    let mut mtris: Vec<ModelTri> = Vec::new();
    for f in t.faces() {
        let loops = t.face_loops(f);
        let mut ids = Vec::new();
        let mut pts = Vec::new();
        let mut rings = Vec::new();
        for lp in &loops {
            let mut r = Vec::new();
            for &v in lp {
                let p = model
                    .position(v)
                    .ok_or_else(|| OpsError::Geometry(format!("vertex {v:?} has no position")))?;
                r.push(pts.len() as u32);
                pts.push(p);
                ids.push(v);
            }
            rings.push(r);
        }
        // Triangles turned like their face, so their pieces are too.
        let outer = &pts[..loops[0].len()];
        let normal = crate::geom::polygon::newell(outer);
        for mut tri in triangulate_with_holes(&pts, &rings) {
            let q = tri.map(|i| pts[i as usize]);
            if (q[1] - q[0]).cross(q[2] - q[0]).dot(normal) < 0.0 {
                tri.swap(1, 2);
            }
            mtris.push(ModelTri {
                face: f,
                v: tri.map(|i| ids[i as usize]),
                p: tri.map(|i| pts[i as usize]),
            });
        }
    }
    let tree = RTree::bulk_load(
        stris
            .iter()
            .enumerate()
            .map(|(i, t)| Envelope {
                index: i as u32,
                aabb: aabb(&spos(t)),
            })
            .collect(),
    );

    // 2–3. Exact pairs and their points.
    let mut points: HashMap<Key, DVec3> = HashMap::new();
    let mut mcut: BTreeMap<u32, Cut> = BTreeMap::new();
    // The pair (model triangle, surface triangle) of each curve segment.
    let mut curve_pair: HashMap<(Key, Key), (u32, u32)> = HashMap::new();
    let mut scut: BTreeMap<u32, Cut> = BTreeMap::new();
    let mut segments = 0usize;
    for (k, mt) in mtris.iter().enumerate() {
        let k = k as u32;
        if crate::geom::polyhedron::collinear(mt.p[0], mt.p[1], mt.p[2]) {
            continue;
        }
        for env in tree.locate_in_envelope_intersecting(&aabb(&mt.p)) {
            let s = env.index;
            let st = stris[s as usize];
            let stp = spos(&st);
            let mut ends: Vec<(Key, DVec3)> = Vec::new();
            let mut on_model_edge = Vec::new();
            let mut on_surf_edge = Vec::new();
            for m in 0..3 {
                let (a, b) = (mt.v[m], mt.v[(m + 1) % 3]);
                let (pa, pb) = (mt.p[m], mt.p[(m + 1) % 3]);
                // Sorted ends, so both triangles of an edge ask alike.
                let ((a, pa), (b, pb)) = if a < b {
                    ((a, pa), (b, pb))
                } else {
                    ((b, pb), (a, pa))
                };
                match meet(pa, pb, &stp) {
                    Meet::Miss => {}
                    Meet::Touch => return Err(touch(model, (pa + pb) / 2.0)),
                    Meet::Cross => {
                        let key = Key::EdgeCut(a, b, s);
                        let p = *points.entry(key).or_insert_with(|| crossing(pa, pb, &stp));
                        ends.push((key, p));
                        on_model_edge.push((m, key, p));
                    }
                }
            }
            for m in 0..3 {
                let (i, j) = (st[m], st[(m + 1) % 3]);
                let (i, j) = (i.min(j), i.max(j));
                let (pi, pj) = (sp[i as usize], sp[j as usize]);
                match meet(pi, pj, &mt.p) {
                    Meet::Miss => {}
                    Meet::Touch => return Err(touch(model, (pi + pj) / 2.0)),
                    Meet::Cross => {
                        let key = Key::SurfCut(i, j, k);
                        let p = *points.entry(key).or_insert_with(|| crossing(pi, pj, &mt.p));
                        ends.push((key, p));
                        on_surf_edge.push((m, key, p));
                    }
                }
            }
            match ends.len() {
                0 => continue,
                2 => {}
                _ => return Err(touch(model, ends[0].1)),
            }
            segments += 1;
            let seg = (ends[0].0, ends[1].0);
            curve_pair.insert((seg.0.min(seg.1), seg.0.max(seg.1)), (k, s));
            let c = mcut.entry(k).or_insert_with(Cut::new);
            for &(m, key, p) in &on_model_edge {
                c.edges[m].push((param(mt.p[m], mt.p[(m + 1) % 3], p), key));
            }
            for &(_, key, _) in &on_surf_edge {
                c.inside.push(key);
            }
            c.segments.push(seg);
            let c = scut.entry(s).or_insert_with(Cut::new);
            for &(m, key, p) in &on_surf_edge {
                let (a, b) = (stp[m], stp[(m + 1) % 3]);
                c.edges[m].push((param(a, b, p), key));
            }
            for &(_, key, _) in &on_model_edge {
                c.inside.push(key);
            }
            c.segments.push(seg);
        }
    }
    // The points on each model edge. A triangle that no curve crosses
    // (a sliver of a face's fan, skipped above) can still have them on its
    // edges, put there by its neighbours: its face is cut too.
    let mut edge_points: HashMap<(VertexId, VertexId), Vec<Key>> = HashMap::new();
    for key in points.keys() {
        if let Key::EdgeCut(a, b, _) = *key {
            edge_points.entry((a, b)).or_default().push(*key);
        }
    }
    let edge_keys = |mt: &ModelTri, m: usize| {
        let (a, b) = (mt.v[m], mt.v[(m + 1) % 3]);
        edge_points.get(&(a.min(b), a.max(b)))
    };
    let cut_faces: std::collections::BTreeSet<FaceId> = mtris
        .iter()
        .enumerate()
        .filter(|(k, mt)| {
            mcut.contains_key(&(*k as u32)) || (0..3).any(|m| edge_keys(mt, m).is_some())
        })
        .map(|(_, mt)| mt.face)
        .collect();
    for mt in mtris.iter().filter(|mt| cut_faces.contains(&mt.face)) {
        for (m, &v) in mt.v.iter().enumerate() {
            points.insert(Key::Model(v), mt.p[m]);
        }
    }

    // 4. Pieces of the model's cut faces.
    let mut face_pieces: BTreeMap<FaceId, Vec<Vec<Key>>> = BTreeMap::new();
    for (k, mt) in mtris.iter().enumerate() {
        if !cut_faces.contains(&mt.face) {
            continue;
        }
        let corners = mt.v.map(Key::Model);
        let mut cut = mcut.remove(&(k as u32)).unwrap_or_else(Cut::new);
        for m in 0..3 {
            for &key in edge_keys(mt, m).into_iter().flatten() {
                if !cut.edges[m].iter().any(|e| e.1 == key) {
                    let p = points[&key];
                    cut.edges[m].push((param(mt.p[m], mt.p[(m + 1) % 3], p), key));
                }
            }
        }
        let pieces = face_pieces.entry(mt.face).or_default();
        if cut.segments.is_empty() {
            // No curve through it: the triangle, with the points its
            // neighbours put on its edges.
            pieces.push(ring(corners, &cut));
        } else {
            let sub = subdivide(corners, mt.p, &cut, &points)
                .map_err(|why| touch(model, mt.p[0]).with(why))?;
            pieces.extend(sub.into_iter().map(|t| t.to_vec()));
        }
    }

    // 5. Pieces of the surface, and their patches.
    for (i, p) in sp.iter().enumerate() {
        points.insert(Key::Surf(i as u32), *p);
    }
    let mut spieces: Vec<[Key; 3]> = Vec::new();
    let mut curve: std::collections::HashSet<(Key, Key)> = std::collections::HashSet::new();
    for (s, st) in stris.iter().enumerate() {
        let corners = st.map(Key::Surf);
        match scut.get(&(s as u32)) {
            None => spieces.push(corners),
            Some(cut) => {
                for &(a, b) in &cut.segments {
                    curve.insert((a.min(b), a.max(b)));
                }
                let sub = subdivide(corners, spos(st), cut, &points)
                    .map_err(|why| touch(model, sp[st[0] as usize]).with(why))?;
                spieces.extend(sub);
            }
        }
    }
    let mut uf = crate::geom::UnionFind::new(spieces.len());
    let mut by_edge: HashMap<(Key, Key), usize> = HashMap::new();
    for (i, t) in spieces.iter().enumerate() {
        for m in 0..3 {
            let (a, b) = (t[m], t[(m + 1) % 3]);
            let e = (a.min(b), a.max(b));
            if curve.contains(&e) {
                continue;
            }
            if let Some(&j) = by_edge.get(&e) {
                uf.union(i, j);
            } else {
                by_edge.insert(e, i);
            }
        }
    }
    let mut patch_point: BTreeMap<usize, DVec3> = BTreeMap::new();
    for (i, t) in spieces.iter().enumerate() {
        let root = uf.find(i);
        patch_point
            .entry(root)
            .or_insert_with(|| (points[&t[0]] + points[&t[1]] + points[&t[2]]) / 3.0 + origin);
    }
    let locator = crate::query::columns::ColumnLocator::new(model, bounds)?;
    let roots: Vec<usize> = patch_point.keys().copied().collect();
    let at: Vec<DVec3> = patch_point.values().copied().collect();
    let patch_region: HashMap<usize, Option<RegionId>> = roots
        .into_iter()
        .zip(locator.locate(&at))
        .map(|(r, l)| (r, l.filter(|&x| x != RegionId::EXTERIOR)))
        .collect();

    if !patch_region.values().any(Option::is_some) {
        return Err(OpsError::Empty(
            "the surface lies outside the model's rock".into(),
        ));
    }

    // 6. The edit, undone when any step of it fails (an operator that
    // refuses leaves the model as it was).
    let before = model.clone();
    let mut edit = || -> Result<Inserted, OpsError> {
        let mut out = Inserted {
            faces_cut: cut_faces.len(),
            curve_segments: segments,
            ..Inserted::default()
        };
        let saved: Vec<(FaceId, RegionId, RegionId, FaceKind, Option<FaultId>)> = cut_faces
            .iter()
            .map(|&f| {
                let (front, back) = model.topology().face_regions(f);
                (
                    f,
                    front,
                    back,
                    *model.attributes().face_kind.get(f),
                    model.face_fault(f),
                )
            })
            .collect();
        let mut touched = std::collections::BTreeSet::new();
        model.bulk(|model| -> Result<(), OpsError> {
            // The radial orders of the model edges the curves split, and of
            // every other edge of a cut face, to carry over to their pieces:
            // killing a face and adding its pieces puts the piece anywhere in
            // the edge's radial cycle, which is wrong where three or more
            // sheets meet (an earlier curve, a fault's edge on a contact).
            let mut old_orders: Vec<(Key, Key, DVec3, Vec<FaceId>)> = Vec::new();
            let mut cut_edges: std::collections::BTreeSet<(VertexId, VertexId)> =
                edge_points.keys().copied().collect();
            for &f in &cut_faces {
                for lp in model.topology().face_loops(f) {
                    for (i, &a) in lp.iter().enumerate() {
                        let b = lp[(i + 1) % lp.len()];
                        cut_edges.insert((a.min(b), a.max(b)));
                    }
                }
            }
            for &(a, b) in &cut_edges {
                let t = model.topology();
                let Some(e) = t.find_edge(a, b) else { continue };
                if t.radial_sheets(e).len() < 3 {
                    continue;
                }
                let [v0, v1] = t.edge_vertices(e);
                let from = model
                    .position(v0)
                    .ok_or_else(|| OpsError::Geometry(format!("vertex {v0:?} has no position")))?;
                old_orders.push((Key::Model(v0), Key::Model(v1), from, t.edge_faces(e)));
            }
            let chain = |a: Key, b: Key| -> Vec<Key> {
                let (Key::Model(va), Key::Model(vb)) = (a, b) else {
                    return vec![a, b];
                };
                let (pa, pb) = (points[&a], points[&b]);
                let mut mid: Vec<(f64, Key)> = edge_points
                    .get(&(va.min(vb), va.max(vb)))
                    .into_iter()
                    .flatten()
                    .map(|&k| (param(pa, pb, points[&k]), k))
                    .collect();
                mid.sort_by(|x, y| x.0.total_cmp(&y.0));
                std::iter::once(a)
                    .chain(mid.into_iter().map(|(_, k)| k))
                    .chain(std::iter::once(b))
                    .collect()
            };
            let old_chains: Vec<(Vec<Key>, DVec3, Vec<FaceId>)> = old_orders
                .into_iter()
                .map(|(a, b, from, faces)| (chain(a, b), from, faces))
                .collect();
            let curve_keys: Vec<(Key, Key)> = curve.iter().copied().collect();
            let mut piece_of: HashMap<FaceId, FaceId> = HashMap::new();
            let cut_list: Vec<FaceId> = cut_faces.iter().copied().collect();
            model.kill_faces(&cut_list)?;
            let mut vertex: HashMap<Key, VertexId> = HashMap::new();
            let vid =
                |model: &mut Model, vertex: &mut HashMap<Key, VertexId>, k: Key| -> VertexId {
                    if let Some(&v) = vertex.get(&k) {
                        return v;
                    }
                    let v = match k {
                        Key::Model(v) if model.topology().has_vertex(v) => v,
                        _ => model.add_vertex(points[&k]),
                    };
                    vertex.insert(k, v);
                    v
                };
            for (f, front, back, fkind, fault) in saved {
                for piece in &face_pieces[&f] {
                    let vs: Vec<VertexId> =
                        piece.iter().map(|&k| vid(model, &mut vertex, k)).collect();
                    let g = model.add_face_of_kind(&vs, front, back, fkind)?;
                    model.set_face_fault(g, fault)?;
                    piece_of.insert(g, f);
                    out.pieces += 1;
                }
            }
            let fault = match kind {
                Kind::Fault => Some(model.add_fault(name)),
                Kind::Interface => None,
            };
            out.fault = fault;
            let face_kind = if fault.is_some() {
                FaceKind::Fault
            } else {
                FaceKind::Contact
            };
            for (i, t) in spieces.iter().enumerate() {
                let Some(r) = patch_region[&uf.find(i)] else {
                    out.dropped += 1;
                    continue;
                };
                let vs: Vec<VertexId> = t.iter().map(|&k| vid(model, &mut vertex, k)).collect();
                let g = model.add_face_of_kind(&vs, r, r, face_kind)?;
                model.set_face_fault(g, fault)?;
                out.area += model.face_area(g).unwrap_or(0.0);
                out.surface_faces.push(g);
                touched.insert(r);
            }
            // Radial orders: carried over along split model edges, decided
            // exactly along the curves (kept combinatorial where the exact one
            // is not region-consistent).
            for (keys, from, faces) in &old_chains {
                for w in keys.windows(2) {
                    let (Some(&x), Some(&y)) = (vertex.get(&w[0]), vertex.get(&w[1])) else {
                        continue;
                    };
                    let Some(e) = model.topology().find_edge(x, y) else {
                        continue;
                    };
                    if let Some(order) =
                        super::radial::carried_order(model, e, *from, faces, &piece_of)
                    {
                        model.topology.set_radial_order(e, &order)?;
                    }
                }
            }
            let surface_set: std::collections::HashSet<FaceId> =
                out.surface_faces.iter().copied().collect();
            for &(a, b) in &curve_keys {
                let (Some(&x), Some(&y)) = (vertex.get(&a), vertex.get(&b)) else {
                    continue;
                };
                let Some(e) = model.topology().find_edge(x, y) else {
                    continue;
                };
                if model.topology().radial_sheets(e).len() < 3 {
                    continue;
                }
                let (k, s) = curve_pair[&(a, b)];
                let mt = &mtris[k as usize].p;
                let st = spos(&stris[s as usize]);
                let normals = (
                    (mt[1] - mt[0]).cross(mt[2] - mt[0]),
                    (st[1] - st[0]).cross(st[2] - st[0]),
                );
                let kind_of = |f: FaceId| {
                    if surface_set.contains(&f) {
                        Some(true)
                    } else if piece_of.contains_key(&f) {
                        Some(false)
                    } else {
                        None
                    }
                };
                let order = super::radial::crossing_order(model, e, normals, &kind_of);
                if let Some(order) = order.filter(|o| super::radial::consistent(model, o)) {
                    model.topology.set_radial_order(e, &order)?;
                }
            }
            Ok(())
        })?;
        for r in touched {
            let made = super::volumes::split_volumes(model, r)?;
            if !made.is_empty() {
                out.split.push((r, made));
            }
        }
        model.validate()?;
        Ok(out)
    };
    let result = edit();
    if result.is_err() {
        *model = before;
    }
    result
}

impl OpsError {
    /// The same error with a reason appended (geometry errors only).
    fn with(self, why: String) -> OpsError {
        match self {
            OpsError::Geometry(m) => OpsError::Geometry(format!("{m} ({why})")),
            e => e,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::testing::layered_block;
    use crate::ops::Change;

    /// The plane x = `x` over [y0, y1] × [z0, z1], two triangles.
    fn plane_x(x: f64, y: [f64; 2], z: [f64; 2]) -> TriSurface {
        let q = [(y[0], z[0]), (y[1], z[0]), (y[1], z[1]), (y[0], z[1])]
            .map(|(y, z)| DVec3::new(x, y, z));
        TriSurface {
            vertices: q.to_vec(),
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        }
    }

    fn block_box() -> Aabb {
        Aabb {
            min: DVec3::ZERO,
            max: DVec3::new(4.0, 4.0, 3.0),
        }
    }

    /// The contacts of `layered_block(3)` (see there): z = 0.875 + x/16
    /// and z = 2.125 − y/16.
    fn thickness(k: usize, x: f64, y: f64) -> f64 {
        let c1 = 0.875 + x / 16.0;
        let c2 = 2.125 - y / 16.0;
        match k {
            0 => c1,
            1 => c2 - c1,
            _ => 3.0 - c2,
        }
    }

    #[test]
    fn a_planar_fault_through_a_layered_box_splits_every_layer_in_two() {
        let (mut m, r) = layered_block(3);
        let before = Change::snapshot(&m);
        let s = plane_x(1.3, [-1.0, 5.0], [-1.0, 4.0]);
        let got = insert_surface(&mut m, &s, &block_box(), Kind::Fault, "F").unwrap();
        m.validate().unwrap();
        // The plane inside the box: 4 × 3.
        assert!((got.area - 12.0).abs() < 1e-9, "{}", got.area);
        assert_eq!(got.split.len(), 3);
        let c = before.to(&m);
        assert_eq!((c.regions, c.box_characteristic), ((3, 6), 1));
        assert!(c.euler_ok);
        // Each part's volume in closed form: the thickness is linear, so
        // area × thickness at the centroid of the part's footprint.
        for (k, &layer) in r.iter().enumerate() {
            let left = 1.3 * 4.0 * thickness(k, 0.65, 2.0);
            let right = 2.7 * 4.0 * thickness(k, 1.3 + 1.35, 2.0);
            let made = got.split.iter().find(|(x, _)| *x == layer).unwrap().1[0];
            let mut v = [
                m.region_volume(layer).unwrap(),
                m.region_volume(made).unwrap(),
            ];
            v.sort_by(f64::total_cmp);
            let mut want = [left, right];
            want.sort_by(f64::total_cmp);
            assert!(
                (v[0] - want[0]).abs() < 1e-9 && (v[1] - want[1]).abs() < 1e-9,
                "{v:?} {want:?}"
            );
            assert_eq!(m.formation(made), m.formation(layer));
        }
        // Two fault blocks, both bounded by F.
        let tree = crate::ops::geologic::fault_tree(&m);
        assert_eq!(tree.blocks.len(), 2);
        assert_eq!(tree.faults[0].blocks, vec![0, 1]);
        assert!((tree.faults[0].area - 12.0).abs() < 1e-9);
    }

    #[test]
    fn a_fault_that_dies_out_inside_a_layer_stays_dangling() {
        let (mut m, _) = layered_block(3);
        let before = Change::snapshot(&m);
        let s = plane_x(1.3, [1.0, 2.0], [0.2, 0.6]);
        let got = insert_surface(&mut m, &s, &block_box(), Kind::Fault, "tip").unwrap();
        m.validate().unwrap();
        assert!((got.area - 0.4).abs() < 1e-12);
        assert!(got.split.is_empty() && got.faces_cut == 0);
        let c = before.to(&m);
        // A sheet floating inside a region is one more shell.
        assert_eq!(
            (c.regions, c.dangling, c.box_characteristic),
            ((3, 3), (0, 2), 2)
        );
        assert_eq!(m.topology().lamina_edges().len(), 4);
    }

    #[test]
    fn a_fault_through_one_contact_cuts_it_without_splitting_a_region() {
        let (mut m, r) = layered_block(3);
        let v0: Vec<f64> = r.iter().map(|&x| m.region_volume(x).unwrap()).collect();
        let before = Change::snapshot(&m);
        let s = plane_x(1.3, [1.0, 2.0], [0.5, 1.5]);
        let got = insert_surface(&mut m, &s, &block_box(), Kind::Interface, "h").unwrap();
        m.validate().unwrap();
        assert!((got.area - 1.0).abs() < 1e-12);
        assert!(got.fault.is_none() && got.split.is_empty());
        assert!(got.faces_cut >= 1 && got.curve_segments >= 1);
        assert!(got
            .surface_faces
            .iter()
            .all(|&f| *m.attributes().face_kind.get(f) == FaceKind::Contact));
        let c = before.to(&m);
        assert_eq!((c.regions, c.box_characteristic), ((3, 3), 1));
        for (k, &x) in r.iter().enumerate() {
            assert!((m.region_volume(x).unwrap() - v0[k]).abs() < 1e-9);
        }
    }

    #[test]
    fn a_surface_through_a_model_edge_is_refused_with_its_place() {
        let (mut m, _) = layered_block(3);
        let saved = m.clone();
        // The diagonal plane x = y holds the box's vertical edges at
        // (0, 0) and (4, 4).
        let s = TriSurface {
            vertices: vec![
                DVec3::new(-1.0, -1.0, -1.0),
                DVec3::new(5.0, 5.0, -1.0),
                DVec3::new(5.0, 5.0, 4.0),
                DVec3::new(-1.0, -1.0, 4.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        };
        let e = insert_surface(&mut m, &s, &block_box(), Kind::Fault, "F").unwrap_err();
        assert!(e.to_string().contains("touches the model"), "{e}");
        assert!(m == saved);
        // Outside the box: nothing to insert.
        let far = plane_x(10.0, [0.0, 1.0], [0.0, 1.0]);
        assert!(matches!(
            insert_surface(&mut m, &far, &block_box(), Kind::Fault, "F"),
            Err(OpsError::Empty(_))
        ));
        assert!(m == saved);
    }
}
