//! The boundary mesh of a reconstructed model: extraction, vertex roles
//! and allowed balls, and the final triangulation of the (no longer
//! planar) faces. The degree-4 vertex split is in [`super::split`].

use super::constraint;
use super::SmoothError;
use crate::geom::{orient3d, Sign, UnionFind};
use crate::reconstruct::Reconstruction;
use crate::topology::{FaceId, FaceKind, Model, Plane, RegionId, VertexId};
use glam::DVec3;
use rayon::prelude::*;
use smallvec::SmallVec;
use std::collections::HashMap;

/// Raw edges shorter than this fraction of the spacing join their ends
/// into a cluster that moves as one ([`BoundaryMesh::cluster`]).
pub const CLUSTER: f64 = 1e-4;

/// How a vertex may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Inside one interface (every edge has two faces of one kind): the
    /// surface rule, projected on its box plane if it lies on one.
    Surface,
    /// On a triple line, a fault tip or a box edge (exactly two feature
    /// edges): smoothed as a curve along the line.
    Line,
    /// A junction of lines or a box corner.
    Fixed,
}

/// The current fan signs of the faces around some vertices
/// ([`BoundaryMesh::orientation_guard`]).
#[derive(Clone, Debug)]
pub struct OrientationGuard {
    faces: FanSigns,
}

/// Faces with their fan signs ([`BoundaryMesh::fan_signs`]), inline for
/// the few faces around one vertex.
pub type FanSigns = SmallVec<[(usize, u128); 4]>;

/// The boundary mesh the sweeps move: one entry per model vertex.
#[derive(Clone, Debug)]
pub struct BoundaryMesh {
    /// Model vertex of each entry.
    pub vid: Vec<VertexId>,
    /// Raw (Voronoi) positions, local frame.
    pub raw: Vec<DVec3>,
    /// Current positions.
    pub pos: Vec<DVec3>,
    /// Neighbours along model edges.
    pub nbrs: Vec<Vec<usize>>,
    /// The two line neighbours of a [`Role::Line`] vertex.
    pub line: Vec<[usize; 2]>,
    /// Role of each vertex.
    pub role: Vec<Role>,
    /// Box planes `(axis, value)` the vertex stays on.
    pub planes: Vec<Vec<(usize, f64)>>,
    /// The least and greatest box plane value on each axis (infinite
    /// where the model has no box plane on that side, or where the box
    /// rule is off): no vertex may leave the box ([`constraint::apply`]).
    pub bounds: [DVec3; 2],
    /// Whether moves are guarded against folds too
    /// ([`super::guard`]); set by [`BoundaryMesh::keep_positive`].
    pub fold_guard: bool,
    /// Radius of the allowed ball around `raw` (see [`constraint`]).
    pub budget: Vec<f64>,
    /// Reference normal of a surface vertex, toward the larger region id
    /// of its interface, so that neighbours' curvatures share a sign.
    pub normal: Vec<DVec3>,
    /// Unordered region pair of a surface vertex's interface.
    pub pair: Vec<(RegionId, RegionId)>,
    /// Split halves `(v, u, neighbours of v, neighbours of u)`.
    pub splits: Vec<(usize, usize, [usize; 2], [usize; 2])>,
    /// Corners of every model face in loop order (the order whose Newell
    /// normal points into the face's front region).
    pub faces: Vec<Vec<usize>>,
    /// Unit Newell normal of each face's raw polygon.
    pub face_normal: Vec<DVec3>,
    /// Model face of each entry of `faces`.
    pub face_id: Vec<FaceId>,
    /// Raw fan point of each face (see [`BoundaryMesh::fan_point`]): the
    /// centroid of its raw polygon.
    pub anchor: Vec<DVec3>,
    /// Faces around each vertex.
    pub vert_faces: Vec<Vec<usize>>,
    /// Clusters of surface vertices (off the box) joined by raw edges
    /// shorter than [`CLUSTER`] × spacing, not split halves: near-duplicate
    /// Voronoi vertices of nearly co-spherical sites. Each cluster moves
    /// as one (the same displacement for every member), so its tiny faces
    /// are translated, not turned over. `cluster[i]` lists the members for
    /// the cluster's first (smallest) vertex, is `[i]` for a lone vertex
    /// and empty for the other members.
    pub cluster: Vec<Vec<usize>>,
    /// Positions once the split halves are apart (before the first sweep):
    /// an embedded state every vertex can be pulled back to.
    pub start: Vec<DVec3>,
    /// Mean length of the Delaunay edges dual to the faces (the site
    /// spacing across boundaries).
    pub spacing: f64,
    /// Where the faces on the other side of each face edge are listed in
    /// [`BoundaryMesh::across`]: edge `k` of face `f` (corners `k`, `k+1`)
    /// is entry `edge_base[f] + k`, its faces
    /// `across[across_start[e]..across_start[e + 1]]`.
    pub edge_base: Vec<u32>,
    /// See [`BoundaryMesh::edge_base`].
    pub across_start: Vec<u32>,
    /// The other faces on each face edge (see
    /// [`BoundaryMesh::edge_base`]): one on a surface, more on a triple
    /// line, none on an edge of the model's outside.
    pub across: Vec<u32>,
    /// For every mover (see [`BoundaryMesh::movable`]), the movers it
    /// conflicts with: one writes a position the other's move reads.
    pub conflicts: Vec<Vec<u32>>,
}

/// The Delaunay edge (pair of triangulation points) of every model face.
pub fn face_pairs(r: &Reconstruction) -> HashMap<FaceId, [u32; 2]> {
    r.state.face_of.iter().map(|(p, f)| (*f, *p)).collect()
}

pub use crate::geom::point_triangle_distance;

/// The box plane `(axis, value)` a box face lies on: the coordinate all
/// its vertices share exactly.
fn box_plane(model: &Model, f: FaceId) -> Option<(usize, f64)> {
    let vs: Vec<DVec3> = model
        .topology
        .face_vertices(f)
        .iter()
        .filter_map(|&v| model.position(v))
        .collect();
    (0..3)
        .find(|&k| vs.iter().all(|p| p[k] == vs[0][k]))
        .map(|k| (k, vs[0][k]))
}

impl BoundaryMesh {
    /// Extracts the boundary mesh of `model` (raw positions), with the
    /// Delaunay edge of each face from `pairs` and allowed balls shrunk by
    /// `shrink`.
    pub fn extract(
        model: &Model,
        r: &Reconstruction,
        pairs: &HashMap<FaceId, [u32; 2]>,
        shrink: f64,
    ) -> Result<BoundaryMesh, SmoothError> {
        let t = &model.topology;
        let vid: Vec<VertexId> = t.vertices().collect();
        let index: HashMap<VertexId, usize> =
            vid.iter().enumerate().map(|(i, &v)| (v, i)).collect();
        let n = vid.len();
        let raw: Vec<DVec3> = vid
            .iter()
            .map(|&v| model.position(v).expect("model vertices have positions"))
            .collect();
        let mut nbrs = vec![Vec::new(); n];
        let mut feature: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut planes: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        let mut face_plane = HashMap::new();
        for f in t.faces() {
            if t.face_loops(f).len() > 1 {
                return Err(SmoothError::HoledFace(f));
            }
            if *model.attributes.face_kind.get(f) == FaceKind::ModelBox {
                if let Some(pl) = box_plane(model, f) {
                    face_plane.insert(f, pl);
                    for v in t.face_vertices(f) {
                        let i = index[&v];
                        if !planes[i].contains(&pl) {
                            planes[i].push(pl);
                        }
                    }
                }
            }
        }
        for e in t.edges() {
            let [a, b] = t.edge_vertices(e);
            let (ia, ib) = (index[&a], index[&b]);
            nbrs[ia].push(ib);
            nbrs[ib].push(ia);
            let fs = t.edge_faces(e);
            let kind = |f: FaceId| *model.attributes.face_kind.get(f);
            let is_feature = fs.len() != 2
                || fs[0] == fs[1]
                || kind(fs[0]) != kind(fs[1])
                || face_plane.get(&fs[0]) != face_plane.get(&fs[1]);
            if is_feature {
                feature[ia].push(ib);
                feature[ib].push(ia);
            }
        }
        let mut role = vec![Role::Fixed; n];
        let mut line = vec![[0, 0]; n];
        for i in 0..n {
            role[i] = match (planes[i].len(), feature[i].len()) {
                (3.., _) => Role::Fixed,
                (_, 0) => Role::Surface,
                (_, 2) => {
                    line[i] = [feature[i][0], feature[i][1]];
                    Role::Line
                }
                _ => Role::Fixed,
            };
        }
        // Allowed balls (see `constraint`): the distance from each face's
        // site to its raw polygon, the least over a vertex's faces.
        let mut reach = vec![f64::INFINITY; n];
        let mut normal = vec![DVec3::ZERO; n];
        let mut pair = vec![(RegionId::EXTERIOR, RegionId::EXTERIOR); n];
        let mut spacing = (0.0, 0usize);
        for f in t.faces() {
            let vs: Vec<usize> = t.face_vertices(f).iter().map(|v| index[v]).collect();
            let d = match pairs.get(&f) {
                Some(&[a, b]) => {
                    let (pa, pb) = (point_position(r, a), point_position(r, b));
                    spacing.0 += (pa - pb).length();
                    spacing.1 += 1;
                    (1..vs.len() - 1)
                        .map(|k| {
                            point_triangle_distance(pa, raw[vs[0]], raw[vs[k]], raw[vs[k + 1]])
                        })
                        .fold(f64::INFINITY, f64::min)
                }
                // A face with no known Delaunay edge: its vertices stay.
                None => 0.0,
            };
            let (front, back) = t.face_regions(f);
            let pts: Vec<DVec3> = vs.iter().map(|&i| raw[i]).collect();
            let nf = model
                .geometry
                .planes
                .get(f)
                .or_else(|| Plane::newell(&pts))
                .map_or(DVec3::ZERO, |p| p.normal);
            let towards_larger = if front > back { nf } else { -nf };
            for &i in &vs {
                reach[i] = reach[i].min(d);
                normal[i] += towards_larger;
                pair[i] = (front.min(back), front.max(back));
            }
        }
        let balls = ball_radii(r);
        let budget = (0..n)
            .map(|i| {
                let ball = balls.get(&vid[i]).copied().unwrap_or(f64::INFINITY);
                constraint::allowed_radius(reach[i], ball, shrink)
            })
            .collect();
        let spacing = if spacing.1 > 0 {
            spacing.0 / spacing.1 as f64
        } else {
            1.0
        };
        let normal = normal
            .into_iter()
            .map(|x| x.try_normalize().unwrap_or(DVec3::Z))
            .collect();
        let mut faces = Vec::new();
        let mut face_normal = Vec::new();
        let mut face_id = Vec::new();
        let mut anchor = Vec::new();
        let mut vert_faces = vec![Vec::new(); n];
        for f in t.faces() {
            let vs: Vec<usize> = t.face_vertices(f).iter().map(|v| index[v]).collect();
            let pts: Vec<DVec3> = vs.iter().map(|&i| raw[i]).collect();
            let nf = Plane::newell(&pts).map_or(DVec3::ZERO, |p| p.normal);
            for &i in &vs {
                vert_faces[i].push(faces.len());
            }
            // The raw centroid: the fan of a convex polygon from it is valid.
            anchor.push(pts.iter().sum::<DVec3>() / pts.len().max(1) as f64);
            faces.push(vs);
            face_normal.push(nf);
            face_id.push(f);
        }
        let mut bounds = [DVec3::INFINITY, DVec3::NEG_INFINITY];
        for &(k, value) in face_plane.values() {
            bounds[0][k] = bounds[0][k].min(value);
            bounds[1][k] = bounds[1][k].max(value);
        }
        let mut bm = BoundaryMesh {
            vid,
            start: raw.clone(),
            faces,
            face_normal,
            face_id,
            anchor,
            vert_faces,
            pos: raw.clone(),
            raw,
            nbrs,
            line,
            role,
            planes,
            bounds,
            budget,
            normal,
            pair,
            splits: Vec::new(),
            spacing,
            cluster: Vec::new(),
            conflicts: Vec::new(),
            edge_base: Vec::new(),
            across_start: Vec::new(),
            across: Vec::new(),
            fold_guard: false,
        };
        bm.find_across();
        bm.find_splits();
        bm.find_clusters();
        bm.find_conflicts();
        Ok(bm)
    }

    /// Position of `i`, or its new one in `moved`.
    pub(super) fn at(&self, i: usize, moved: &[(usize, DVec3)]) -> DVec3 {
        moved.iter().find(|m| m.0 == i).map_or(self.pos[i], |m| m.1)
    }

    /// Fan point of face `f` with the vertices of `moved` at their new
    /// positions: its raw [`anchor`](BoundaryMesh::anchor) displaced by the
    /// mean displacement of the face's corners. It is a fixed affine
    /// combination of the corners' displacements, so it moves by no more
    /// than the largest of them and the ball rule ([`constraint`]) holds
    /// for every point of its fan.
    pub fn fan_point(&self, f: usize, moved: &[(usize, DVec3)]) -> DVec3 {
        self.with_corners(f, moved, |p| self.fan_point_at(f, p))
    }

    /// [`BoundaryMesh::fan_point`] of face `f` with its corners at `p`.
    pub(super) fn fan_point_at(&self, f: usize, p: &[DVec3]) -> DVec3 {
        let vs = &self.faces[f];
        let shift = vs
            .iter()
            .zip(p)
            .map(|(&i, &q)| q - self.raw[i])
            .sum::<DVec3>()
            / vs.len().max(1) as f64;
        self.anchor[f] + shift
    }

    /// The triangles face `f` becomes in [`triangulate`] (itself if it has
    /// three corners, else the fan `(centroid, v_k, v_k+1)`), with the
    /// vertices of `moved` at their new positions: a bit mask of those *not*
    /// positively oriented about the raw face normal (exact `orient3d` of
    /// the triangle and its first corner pushed along the normal; corner
    /// `k` of the fan is bit `k`, faces beyond 128 corners share bit 127)
    /// and the number of triangles.
    pub fn fan_signs(&self, f: usize, moved: &[(usize, DVec3)]) -> (u128, usize) {
        let vs = &self.faces[f];
        let n = self.face_normal[f];
        let positive = |a: DVec3, b: DVec3, c: DVec3| {
            let scale = (b - a).length().max((c - a).length());
            orient3d(a, b, c, a + n * scale) == Sign::Positive
        };
        // Each corner is looked up once, for the fan point and both its
        // triangles.
        let mask = self.with_corners(f, moved, |p| {
            if vs.len() == 3 {
                return (!positive(p[0], p[1], p[2])) as u128;
            }
            let c = self.fan_point_at(f, p);
            let mut mask = 0u128;
            for k in 0..vs.len() {
                if !positive(c, p[k], p[(k + 1) % vs.len()]) {
                    mask |= 1u128 << k.min(127);
                }
            }
            mask
        });
        (mask, if vs.len() == 3 { 1 } else { vs.len() })
    }

    /// `g` of the corners of face `f` with the vertices of `moved` at their
    /// new positions, each looked up once, in a stack buffer for faces of
    /// up to 16 corners.
    fn with_corners<R>(
        &self,
        f: usize,
        moved: &[(usize, DVec3)],
        g: impl FnOnce(&[DVec3]) -> R,
    ) -> R {
        let vs = &self.faces[f];
        if vs.len() <= 16 {
            let mut buf = [DVec3::ZERO; 16];
            for (b, &i) in buf.iter_mut().zip(vs) {
                *b = self.at(i, moved);
            }
            g(&buf[..vs.len()])
        } else {
            g(&vs.iter().map(|&i| self.at(i, moved)).collect::<Vec<_>>())
        }
    }

    /// Whether the moves `moved` keep positive every fan triangle of the
    /// moved vertices' faces that is positive now (see
    /// [`BoundaryMesh::fan_signs`]).
    pub fn keeps_orientation(&self, moved: &[(usize, DVec3)]) -> bool {
        let vertices: Vec<usize> = moved.iter().map(|m| m.0).collect();
        self.keeps_orientation_of(&self.orientation_guard(&vertices), moved)
    }

    /// The fan signs, at the current positions, of every face around
    /// `vertices`: what [`BoundaryMesh::keeps_orientation_of`] tests moves
    /// of those vertices against, so that repeated tries of one move (the
    /// halvings) evaluate the current signs once.
    pub fn orientation_guard(&self, vertices: &[usize]) -> OrientationGuard {
        OrientationGuard {
            faces: self
                .faces_around(vertices)
                .into_iter()
                .map(|f| (f, self.fan_signs(f, &[]).0))
                .collect(),
        }
    }

    /// The faces with a corner in `vertices`, sorted.
    pub(super) fn faces_around(&self, vertices: &[usize]) -> SmallVec<[usize; 4]> {
        let mut faces = SmallVec::<[usize; 4]>::new();
        for &v in vertices {
            faces.extend_from_slice(&self.vert_faces[v]);
        }
        faces.sort_unstable();
        faces.dedup();
        faces
    }

    /// [`BoundaryMesh::keeps_orientation`] against a guard of (at least)
    /// the moved vertices, made since the last change of positions.
    pub fn keeps_orientation_of(&self, guard: &OrientationGuard, moved: &[(usize, DVec3)]) -> bool {
        self.signs_after(guard, moved).is_some()
    }

    /// The fan signs of every face of a [guard](BoundaryMesh::orientation_guard)
    /// after the moves `moved`, or `None` when a move turns one of its
    /// positive triangles over.
    pub(crate) fn signs_after(
        &self,
        guard: &OrientationGuard,
        moved: &[(usize, DVec3)],
    ) -> Option<FanSigns> {
        let mut after = FanSigns::new();
        for &(f, now) in &guard.faces {
            let (then, _) = self.fan_signs(f, moved);
            if then & !now != 0 {
                return None;
            }
            after.push((f, then));
        }
        Some(after)
    }

    /// The current fan point of every face ([`BoundaryMesh::fan_point`]).
    pub(crate) fn all_fan_points(&self) -> Vec<DVec3> {
        (0..self.faces.len())
            .into_par_iter()
            .map(|f| self.fan_point(f, &[]))
            .collect()
    }

    /// The current fan signs of every face ([`BoundaryMesh::fan_signs`]),
    /// for [`BoundaryMesh::guard_from`].
    pub(crate) fn all_fan_signs(&self) -> Vec<u128> {
        (0..self.faces.len())
            .into_par_iter()
            .map(|f| self.fan_signs(f, &[]).0)
            .collect()
    }

    /// [`BoundaryMesh::orientation_guard`] with the current signs taken
    /// from `signs` (kept up to date by the caller) instead of evaluated.
    pub(crate) fn guard_from(&self, vertices: &[usize], signs: &[u128]) -> OrientationGuard {
        let mut faces = FanSigns::new();
        for f in self.faces_around(vertices) {
            faces.push((f, signs[f]));
        }
        OrientationGuard { faces }
    }

    /// The points (vertices, then one centroid per face of more than three
    /// corners) and triangles (with their face) of the triangulation
    /// [`triangulate`] will make, at the current positions.
    pub fn implied_triangles(&self) -> (Vec<DVec3>, Vec<[u32; 3]>, Vec<usize>) {
        let mut pts = self.pos.clone();
        let mut tris = Vec::new();
        let mut face = Vec::new();
        for (f, vs) in self.faces.iter().enumerate() {
            if vs.len() == 3 {
                tris.push([vs[0] as u32, vs[1] as u32, vs[2] as u32]);
                face.push(f);
                continue;
            }
            let c = pts.len() as u32;
            pts.push(self.fan_point(f, &[]));
            for k in 0..vs.len() {
                tris.push([c, vs[k] as u32, vs[(k + 1) % vs.len()] as u32]);
                face.push(f);
            }
        }
        (pts, tris, face)
    }

    /// Turns on what [`super::SmoothConfig::keep_positive`] asks of the
    /// moves: the fold guard (and the wider conflicts it reads) and the
    /// box rule of [`constraint::apply`]. Without it the box rule is off
    /// ([`BoundaryMesh::bounds`] infinite), so the default smoothing is
    /// the one every earlier model was made with.
    pub fn keep_positive(&mut self, on: bool) {
        self.fold_guard = on;
        if on {
            self.find_conflicts();
        } else {
            self.bounds = [DVec3::INFINITY, DVec3::NEG_INFINITY];
        }
    }

    /// Fills [`BoundaryMesh::across`] and its index.
    fn find_across(&mut self) {
        let mut on_edge: HashMap<(usize, usize), SmallVec<[u32; 2]>> = HashMap::new();
        for (f, vs) in self.faces.iter().enumerate() {
            for (k, &a) in vs.iter().enumerate() {
                let b = vs[(k + 1) % vs.len()];
                on_edge
                    .entry((a.min(b), a.max(b)))
                    .or_default()
                    .push(f as u32);
            }
        }
        let mut base = Vec::with_capacity(self.faces.len() + 1);
        let mut start = vec![0u32];
        let mut across = Vec::new();
        for (f, vs) in self.faces.iter().enumerate() {
            base.push(start.len() as u32 - 1);
            for (k, &a) in vs.iter().enumerate() {
                let b = vs[(k + 1) % vs.len()];
                across.extend(
                    on_edge[&(a.min(b), a.max(b))]
                        .iter()
                        .filter(|&&g| g as usize != f),
                );
                start.push(across.len() as u32);
            }
        }
        base.push(start.len() as u32 - 1);
        self.edge_base = base;
        self.across_start = start;
        self.across = across;
    }

    /// The other faces on edge `k` of face `f` (see
    /// [`BoundaryMesh::edge_base`]).
    pub fn faces_across(&self, f: usize, k: usize) -> &[u32] {
        let e = self.edge_base[f] as usize + k;
        &self.across[self.across_start[e] as usize..self.across_start[e + 1] as usize]
    }

    /// Fills [`BoundaryMesh::conflicts`]. A mover writes the positions of
    /// its cluster (itself when alone) and reads those within two edges
    /// of them (its neighbours' curvatures), every corner of their faces
    /// (the orientation guard and fan points) and of the faces across
    /// those faces' edges (the fold guard); two movers conflict
    /// when one writes what the other reads.
    fn find_conflicts(&mut self) {
        let n = self.pos.len();
        let movers = self.movable();
        let mut owner = vec![u32::MAX; n];
        for &m in &movers {
            for &w in &self.cluster[m] {
                owner[w] = m as u32;
            }
        }
        let reads = |bm: &BoundaryMesh, m: usize| -> Vec<usize> {
            let mut r: Vec<usize> = Vec::new();
            for &w in &bm.cluster[m] {
                r.push(w);
                for &a in &bm.nbrs[w] {
                    r.push(a);
                    r.extend(bm.nbrs[a].iter().copied());
                }
                for &f in &bm.vert_faces[w] {
                    let vs = &bm.faces[f];
                    r.extend(vs.iter().copied());
                    // The fold guard's hinges across f's edges read the
                    // faces on the other side (their fan points).
                    for k in 0..vs.len() * usize::from(bm.fold_guard) {
                        for &g in bm.faces_across(f, k) {
                            r.extend(bm.faces[g as usize].iter().copied());
                        }
                    }
                }
            }
            r.sort_unstable();
            r.dedup();
            r
        };
        let read: Vec<Vec<usize>> = movers.iter().map(|&m| reads(self, m)).collect();
        let mut readers: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (k, &m) in movers.iter().enumerate() {
            for &v in &read[k] {
                readers[v].push(m as u32);
            }
        }
        let mut conflicts = vec![Vec::new(); n];
        for (k, &m) in movers.iter().enumerate() {
            let mut c: Vec<u32> = self.cluster[m]
                .iter()
                .flat_map(|&w| readers[w].iter().copied())
                .chain(read[k].iter().map(|&v| owner[v]))
                .filter(|&o| o != u32::MAX && o != m as u32)
                .collect();
            c.sort_unstable();
            c.dedup();
            conflicts[m] = c;
        }
        self.conflicts = conflicts;
    }

    /// The movers of `order` in colour classes: a greedy colouring in
    /// that order (each takes the least colour none of its already
    /// coloured [`conflicts`](BoundaryMesh::conflicts) has), so members of
    /// a class read nothing another member writes; classes by colour, each
    /// in `order`. Deterministic for a given order.
    pub fn colour_classes(&self, order: &[usize]) -> Vec<Vec<usize>> {
        let mut colour = vec![u32::MAX; self.pos.len()];
        let mut taken: Vec<usize> = Vec::new();
        let mut classes: Vec<Vec<usize>> = Vec::new();
        for (stamp, &i) in order.iter().enumerate() {
            for &j in &self.conflicts[i] {
                let c = colour[j as usize];
                if c != u32::MAX {
                    taken[c as usize] = stamp;
                }
            }
            let c = (0..taken.len())
                .find(|&c| taken[c] != stamp)
                .unwrap_or(taken.len());
            if c == taken.len() {
                taken.push(usize::MAX);
                classes.push(Vec::new());
            }
            colour[i] = c as u32;
            classes[c].push(i);
        }
        classes
    }

    /// Fills [`BoundaryMesh::cluster`] (union–find over the short edges).
    fn find_clusters(&mut self) {
        let n = self.pos.len();
        let mut parent = UnionFind::new(n);
        let tiny = CLUSTER * self.spacing;
        let free = |bm: &BoundaryMesh, i: usize| {
            bm.role[i] == Role::Surface && bm.planes[i].is_empty() && bm.budget[i] > 0.0
        };
        let split: std::collections::HashSet<(usize, usize)> = self
            .splits
            .iter()
            .flat_map(|s| [(s.0, s.1), (s.1, s.0)])
            .collect();
        for i in 0..n {
            for &j in &self.nbrs[i] {
                if j > i
                    && free(self, i)
                    && free(self, j)
                    && !split.contains(&(i, j))
                    && (self.raw[i] - self.raw[j]).length() < tiny
                {
                    parent.union(i, j);
                }
            }
        }
        let mut cluster = vec![Vec::new(); n];
        for i in 0..n {
            let r = parent.find(i);
            cluster[r].push(i);
        }
        self.cluster = cluster;
    }

    /// Number of vertices of role `r`.
    pub fn count(&self, r: Role) -> usize {
        self.role.iter().filter(|&&x| x == r).count()
    }

    /// Vertices that may move (not fixed, positive allowed ball).
    pub fn movable(&self) -> Vec<usize> {
        (0..self.vid.len())
            .filter(|&i| {
                self.role[i] != Role::Fixed && self.budget[i] > 0.0 && !self.cluster[i].is_empty()
            })
            .collect()
    }

    /// Copies the current positions into `model`.
    pub fn write_positions(&self, model: &mut Model) {
        for (i, &v) in self.vid.iter().enumerate() {
            model.geometry.positions.set(v, Some(self.pos[i]));
        }
    }
}

/// Fans every face of more than three vertices from a new vertex at its
/// [`fan point`](BoundaryMesh::fan_point) (`split_face` on a diagonal,
/// `split_edge` at the fan point, then `split_face` from it to every other
/// corner), refits the planes, and returns the raw position of every
/// vertex (indexed by vertex slot), the fan point's being its face's
/// [`anchor`](BoundaryMesh::anchor).
pub fn triangulate(model: &mut Model, bm: &BoundaryMesh) -> Result<Vec<DVec3>, SmoothError> {
    let mut raw: HashMap<VertexId, DVec3> =
        bm.vid.iter().copied().zip(bm.raw.iter().copied()).collect();
    for (k, &f) in bm.face_id.iter().enumerate() {
        let vs = model.topology.face_vertices(f);
        if vs.len() <= 3 {
            continue;
        }
        let centre = bm.fan_point(k, &[]);
        let raw_centre = bm.anchor[k];
        let (diag, g) = model.split_face(f, vs[0], vs[2])?;
        let (c, _) = model.split_edge(diag, centre)?;
        raw.insert(c, raw_centre);
        let mut work = vec![f, g];
        while let Some(h) = work.pop() {
            let lp = model.topology.face_vertices(h);
            if lp.len() <= 3 {
                continue;
            }
            let at = lp.iter().position(|&x| x == c).expect("centroid on face");
            let (_, h2) = model.split_face(h, c, lp[(at + 2) % lp.len()])?;
            work.push(h);
            work.push(h2);
        }
    }
    let faces: Vec<FaceId> = model.topology.faces().collect();
    for f in faces {
        model.refit_plane(f);
    }
    let mut out = vec![DVec3::ZERO; model.topology.vertex_slots()];
    for (v, p) in raw {
        out[v.index()] = p;
    }
    Ok(out)
}

/// Position (local frame) of triangulation point `p` of `r`. Read from the
/// reconstruction's state so smoothing needs no more than what `reconstruct`
/// keeps.
pub(crate) fn point_position(r: &Reconstruction, p: u32) -> DVec3 {
    r.state.mesh.points[p as usize]
}

/// The sites among the triangulation points, with the region of their cell.
pub(crate) fn site_points(r: &Reconstruction) -> Vec<(u32, RegionId)> {
    r.state
        .points
        .iter()
        .enumerate()
        .filter(|(_, k)| matches!(k, crate::reconstruct::Point::Site(_)))
        .map(|(p, _)| (p as u32, r.state.region[p]))
        .collect()
}

/// Radius of the empty Delaunay ball dual to every model vertex (the
/// circumradius of its cluster's key cell, see `reconstruct::dual`).
pub(crate) fn ball_radii(r: &Reconstruction) -> HashMap<VertexId, f64> {
    let pts = &r.state.mesh.points;
    let mut out: HashMap<VertexId, f64> = HashMap::new();
    for (k, &v) in &r.state.vertex_of {
        let c = crate::reconstruct::dual::key_centre(pts, k);
        let d = (pts[k[0] as usize] - c).length();
        // The least, should several keys share a vertex: independent of
        // the map's iteration order.
        let e = out.entry(v).or_insert(d);
        *e = e.min(d);
    }
    out
}
