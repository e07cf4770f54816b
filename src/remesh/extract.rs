//! The model's boundary as one triangle complex: every face triangulated
//! exactly, triangles grouped into *patches* (one kind of surface between
//! one ordered pair of regions, connected across edges that no other face
//! touches), *feature edges* (where patches meet, fault tips, lamina
//! edges, box edges) chained into *curves* between *corners*.

use crate::geom::polygon::triangulate_with_holes;
use crate::topology::{FaceId, FaceKind, FaultId, Model, RegionId};
use glam::DVec3;
use std::collections::{HashMap, HashSet};

/// What a patch is: everything one remeshed face inherits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PatchKey {
    /// Region the triangles' normals point into.
    pub front: RegionId,
    /// Region behind them.
    pub back: RegionId,
    /// Geological kind of the faces.
    pub kind: FaceKind,
    /// The fault of fault faces.
    pub fault: Option<FaultId>,
    /// `(axis, bits of the value)` of the box plane a face on the exterior
    /// lies on: two box sides are two patches, so the box edge between
    /// them is a feature.
    pub plane: Option<(usize, u64)>,
}

/// How a vertex may move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// Where curves meet or end, a box corner, or a vertex whose
    /// neighbourhood is not one disc: never moved or removed.
    Corner,
    /// Inside curve `c`: moves along it.
    Curve(u32),
    /// Inside patch `p`: moves on it.
    Surface(u32),
}

impl PartialOrd for Class {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Class {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        let rank = |c: &Class| match c {
            Class::Corner => (0, 0),
            Class::Curve(k) => (1, *k),
            Class::Surface(k) => (2, *k),
        };
        rank(self).cmp(&rank(other))
    }
}

/// The triangulated boundary of a model, classified.
#[derive(Clone, Debug)]
pub struct Boundary {
    /// Vertex positions (local frame), one per model vertex used.
    pub pos: Vec<DVec3>,
    /// Class of each vertex.
    pub class: Vec<Class>,
    /// Triangles, oriented toward their patch's front region.
    pub tris: Vec<[u32; 3]>,
    /// Patch of each triangle.
    pub tri_patch: Vec<u32>,
    /// What each patch is.
    pub patches: Vec<PatchKey>,
    /// The input polyline of each curve, as segments.
    pub curves: Vec<Vec<[DVec3; 2]>>,
    /// Curve of the feature edges joining two corners (the only feature
    /// edges whose curve their end classes do not tell).
    pub corner_edges: HashMap<(u32, u32), u32>,
}

/// An edge as its sorted end vertices.
pub fn edge_key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

fn box_plane(pos: &[DVec3], corners: &[u32]) -> Option<(usize, u64)> {
    let p0 = pos[corners[0] as usize];
    (0..3)
        .find(|&k| corners.iter().all(|&v| pos[v as usize][k] == p0[k]))
        .map(|k| (k, p0[k].to_bits()))
}

impl Boundary {
    /// Triangulates and classifies the faces of `model`. Faces without
    /// area (fewer than three distinct corners) are left out: their
    /// neighbours already meet along what is left of them.
    pub fn extract(model: &Model) -> Boundary {
        let t = model.topology();
        let slots = t.vertex_slots();
        let mut index = vec![u32::MAX; slots];
        let mut pos = Vec::new();
        for v in t.vertices() {
            if let Some(p) = model.position(v) {
                index[v.index()] = pos.len() as u32;
                pos.push(p);
            }
        }
        let mut tris = Vec::new();
        let mut keys = Vec::new();
        let faces: Vec<FaceId> = t.faces().collect();
        for f in faces {
            let loops: Vec<Vec<u32>> = t
                .face_loops(f)
                .iter()
                .map(|l| {
                    let mut out: Vec<u32> = l.iter().map(|v| index[v.index()]).collect();
                    out.dedup();
                    while out.len() > 1 && out.first() == out.last() {
                        out.pop();
                    }
                    out
                })
                .filter(|l| l.len() >= 3 && l.iter().all(|&i| i != u32::MAX))
                .collect();
            if loops.is_empty() {
                continue;
            }
            // One interface is one patch whichever way its faces are
            // stored: the key has the smaller region in front, and the
            // triangles of a face stored the other way are turned over.
            let (front, back) = t.face_regions(f);
            let turned = front > back;
            let (front, back) = if turned { (back, front) } else { (front, back) };
            let on_box = front == RegionId::EXTERIOR || back == RegionId::EXTERIOR;
            let key = PatchKey {
                front,
                back,
                kind: *model.attributes().face_kind.get(f),
                fault: *model.attributes().face_fault.get(f),
                plane: if on_box {
                    box_plane(&pos, &loops[0])
                } else {
                    None
                },
            };
            let fan = if loops.len() == 1 && loops[0].len() == 3 {
                vec![[loops[0][0], loops[0][1], loops[0][2]]]
            } else {
                triangulate_with_holes(&pos, &loops)
            };
            for tri in fan {
                if tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2] {
                    tris.push(if turned {
                        [tri[0], tri[2], tri[1]]
                    } else {
                        tri
                    });
                    keys.push(key);
                }
            }
        }
        let (tris, keys) = weld_micro_edges(&pos, tris, keys);
        classify(pos, tris, keys)
    }

    /// The area of each patch.
    pub fn patch_areas(&self) -> Vec<f64> {
        let mut area = vec![0.0; self.patches.len()];
        for (t, &p) in self.tris.iter().zip(&self.tri_patch) {
            let [a, b, c] = t.map(|v| self.pos[v as usize]);
            area[p as usize] += 0.5 * (b - a).cross(c - a).length();
        }
        area
    }
}

/// Edges shorter than this fraction of the bounding-box diagonal are
/// welded before the boundary is classified, in [`Boundary::extract`].
pub const MICRO_EDGE: f64 = 1e-9;

/// Merges the ends of triangle edges shorter than [`MICRO_EDGE`] of the
/// diagonal (the smaller index is kept) and drops the triangles that
/// become degenerate, with their keys; but no key (regions, kind, fault,
/// box plane) may vanish: the vertices of a vanishing key's triangles
/// are left as they are.
///
/// A raw Voronoi boundary has Voronoi vertices of nearly co-spherical
/// sites 1e-10 to 1e-9 m apart, joined by micro curves and needle faces
/// (on `tests/data` around a fault that runs along a contact). Kept, they
/// are corners and curves the remeshing may not touch, and they end
/// below what a tetrahedral mesher can keep apart (the PLC is refused
/// for points 1e-9 m apart, and welding them after remeshing made faces
/// cross). Welded here, before the curves and corners are found, they
/// are gone from the start and the remeshing's checks see the rest. An
/// edge whose ends lie on different box planes is not welded, so box
/// faces stay exactly on the box. What is left are the needles whose key
/// exists nowhere else (on `tests/data`, every fault face between R2 and
/// R3 is one): the PLC of the remeshed project is still refused for them.
fn weld_micro_edges(
    pos: &[DVec3],
    tris: Vec<[u32; 3]>,
    keys: Vec<PatchKey>,
) -> (Vec<[u32; 3]>, Vec<PatchKey>) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for t in &tris {
        for &v in t {
            lo = lo.min(pos[v as usize]);
            hi = hi.max(pos[v as usize]);
        }
    }
    let tol = MICRO_EDGE * (hi - lo).length();
    let planes = |p: DVec3| [0, 1, 2].map(|k| (p[k] == lo[k], p[k] == hi[k]));
    let all: HashSet<PatchKey> = keys.iter().copied().collect();
    // Vertices that may not weld: those of the triangles of a key that
    // would vanish (a fault whose only faces between two regions are
    // needles must still be there); grown until no key vanishes.
    let mut kept = vec![false; pos.len()];
    for _ in 0..8 {
        let mut uf = crate::geom::UnionFind::new(pos.len());
        let mut welded = false;
        for t in &tris {
            for k in 0..3 {
                let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
                if !kept[a]
                    && !kept[b]
                    && pos[a].distance(pos[b]) < tol
                    && planes(pos[a]) == planes(pos[b])
                {
                    uf.union(a, b);
                    welded = true;
                }
            }
        }
        if !welded {
            break;
        }
        let rep = uf.representatives();
        let mut out = (
            Vec::with_capacity(tris.len()),
            Vec::with_capacity(keys.len()),
        );
        for (t, key) in tris.iter().zip(&keys) {
            let t = t.map(|v| rep[v as usize] as u32);
            if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                out.0.push(t);
                out.1.push(*key);
            }
        }
        let left: HashSet<PatchKey> = out.1.iter().copied().collect();
        if left.len() == all.len() {
            return out;
        }
        for (t, key) in tris.iter().zip(&keys) {
            if !left.contains(key) {
                for &v in t {
                    kept[v as usize] = true;
                }
            }
        }
    }
    (tris, keys)
}

/// Triangles around every edge.
pub fn edge_triangles(tris: &[[u32; 3]]) -> HashMap<(u32, u32), Vec<u32>> {
    let mut out: HashMap<(u32, u32), Vec<u32>> = HashMap::with_capacity(tris.len() * 3 / 2);
    for (i, t) in tris.iter().enumerate() {
        for k in 0..3 {
            out.entry(edge_key(t[k], t[(k + 1) % 3]))
                .or_default()
                .push(i as u32);
        }
    }
    out
}

/// Orients the triangles of every dangling sheet (a fault ending inside a
/// region: the same region on both sides, so the faces' orientation is
/// arbitrary) consistently with their neighbours across edges of two
/// triangles of the sheet, breadth first from the smallest triangle of
/// each component: normals are what the remeshing's checks compare.
fn orient_dangling(tris: &mut [[u32; 3]], keys: &[PatchKey]) {
    let edges = edge_triangles(tris);
    let n = tris.len();
    let mut seen = vec![false; n];
    let dangling = |i: usize| keys[i].front == keys[i].back;
    for start in 0..n {
        if seen[start] || !dangling(start) {
            continue;
        }
        seen[start] = true;
        let mut queue = std::collections::VecDeque::from([start]);
        while let Some(i) = queue.pop_front() {
            let t = tris[i];
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let ts = &edges[&edge_key(a, b)];
                let [x, y] = ts[..] else { continue };
                let j = if x as usize == i { y } else { x } as usize;
                if seen[j] || keys[j] != keys[i] {
                    continue;
                }
                seen[j] = true;
                // Consistent: j runs along the edge b -> a.
                let u = tris[j];
                let forward = (0..3).any(|m| u[m] == a && u[(m + 1) % 3] == b);
                if forward {
                    tris[j] = [u[0], u[2], u[1]];
                }
                queue.push_back(j);
            }
        }
    }
}

fn classify(pos: Vec<DVec3>, mut tris: Vec<[u32; 3]>, keys: Vec<PatchKey>) -> Boundary {
    orient_dangling(&mut tris, &keys);
    let edges = edge_triangles(&tris);
    // Patches: connected components of one key across two-triangle edges.
    let mut uf = crate::geom::UnionFind::new(tris.len());
    for ts in edges.values() {
        if let [a, b] = ts[..] {
            if keys[a as usize] == keys[b as usize] {
                uf.union(a as usize, b as usize);
            }
        }
    }
    let mut patch_of_root: HashMap<usize, u32> = HashMap::new();
    let mut patches = Vec::new();
    let mut tri_patch = Vec::with_capacity(tris.len());
    for (i, key) in keys.iter().enumerate() {
        let r = uf.find(i);
        let p = *patch_of_root.entry(r).or_insert_with(|| {
            patches.push(*key);
            (patches.len() - 1) as u32
        });
        tri_patch.push(p);
    }
    let is_feature = |ts: &[u32]| -> bool {
        !(ts.len() == 2 && tri_patch[ts[0] as usize] == tri_patch[ts[1] as usize])
    };
    // The patches along a feature edge, as a signature: a curve runs
    // between the same patches all along.
    let signature = |ts: &[u32]| -> Vec<u32> {
        let mut s: Vec<u32> = ts.iter().map(|&t| tri_patch[t as usize]).collect();
        s.sort_unstable();
        s
    };
    let n = pos.len();
    let mut feature_nbrs: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut used = vec![false; n];
    let mut sorted_edges: Vec<(&(u32, u32), &Vec<u32>)> = edges.iter().collect();
    sorted_edges.sort_unstable_by_key(|(k, _)| **k);
    for (&(a, b), ts) in &sorted_edges {
        used[a as usize] = true;
        used[b as usize] = true;
        if is_feature(ts) {
            feature_nbrs[a as usize].push(b);
            feature_nbrs[b as usize].push(a);
        }
    }
    let mut class = vec![Class::Corner; n];
    let vtris = vertex_triangles(n, &tris);
    for v in 0..n {
        if !used[v] {
            continue;
        }
        class[v] = match feature_nbrs[v][..] {
            [] => {
                let p = tri_patch[vtris[v][0] as usize];
                if is_disc(v as u32, &vtris[v], &tris) {
                    Class::Surface(p)
                } else {
                    Class::Corner
                }
            }
            [x, y] => {
                let sx = signature(&edges[&edge_key(v as u32, x)]);
                let sy = signature(&edges[&edge_key(v as u32, y)]);
                if sx == sy {
                    Class::Curve(u32::MAX)
                } else {
                    Class::Corner
                }
            }
            _ => Class::Corner,
        };
    }
    // Chain curve vertices into curves; a closed loop without a corner
    // gets its smallest vertex as one.
    let mut chains = Chains {
        pos: &pos,
        feature_nbrs: &feature_nbrs,
        curves: Vec::new(),
        corner_edges: HashMap::new(),
        done: Default::default(),
    };
    for v in 0..n as u32 {
        if class[v as usize] != Class::Corner || !used[v as usize] {
            continue;
        }
        for &w in &feature_nbrs[v as usize] {
            if !chains.done.contains(&edge_key(v, w)) {
                chains.walk(v, w, &mut class);
            }
        }
    }
    for v in 0..n as u32 {
        if class[v as usize] == Class::Curve(u32::MAX) {
            // A closed loop of curve vertices: v (the smallest) is its corner.
            class[v as usize] = Class::Corner;
            let w = feature_nbrs[v as usize][0];
            chains.walk(v, w, &mut class);
        }
    }
    let (curves, corner_edges) = (chains.curves, chains.corner_edges);
    Boundary {
        pos,
        class,
        tris,
        tri_patch,
        patches,
        curves,
        corner_edges,
    }
}

/// Feature edges chained into curves.
struct Chains<'a> {
    pos: &'a [DVec3],
    feature_nbrs: &'a [Vec<u32>],
    curves: Vec<Vec<[DVec3; 2]>>,
    corner_edges: HashMap<(u32, u32), u32>,
    done: std::collections::HashSet<(u32, u32)>,
}

impl Chains<'_> {
    /// Walks from corner `start` along the feature edge to `first` until
    /// the next corner, numbering the curve vertices on the way.
    fn walk(&mut self, start: u32, first: u32, class: &mut [Class]) {
        let c = self.curves.len() as u32;
        let p = |v: u32| self.pos[v as usize];
        let mut segs = vec![[p(start), p(first)]];
        let (mut prev, mut at) = (start, first);
        self.done.insert(edge_key(prev, at));
        if class[at as usize] == Class::Corner {
            self.corner_edges.insert(edge_key(prev, at), c);
        }
        while class[at as usize] != Class::Corner {
            class[at as usize] = Class::Curve(c);
            let nb = &self.feature_nbrs[at as usize];
            let next = if nb[0] == prev { nb[1] } else { nb[0] };
            self.done.insert(edge_key(at, next));
            segs.push([p(at), p(next)]);
            prev = at;
            at = next;
        }
        self.curves.push(segs);
    }
}

/// Triangles around every vertex.
pub fn vertex_triangles(n: usize, tris: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut out = vec![Vec::new(); n];
    for (i, t) in tris.iter().enumerate() {
        for &v in t {
            out[v as usize].push(i as u32);
        }
    }
    out
}

/// Whether the triangles around `v` make one disc: their opposite edges,
/// consistently oriented, form one cycle.
pub fn is_disc(v: u32, around: &[u32], tris: &[[u32; 3]]) -> bool {
    let mut next: HashMap<u32, u32> = HashMap::with_capacity(around.len());
    for &t in around {
        let tr = tris[t as usize];
        let k = tr.iter().position(|&x| x == v).expect("v in its triangles");
        let (a, b) = (tr[(k + 1) % 3], tr[(k + 2) % 3]);
        if next.insert(a, b).is_some() {
            return false;
        }
    }
    let Some(&start) = next.keys().min() else {
        return false;
    };
    let (mut at, mut steps) = (start, 0);
    loop {
        match next.get(&at) {
            Some(&b) => {
                at = b;
                steps += 1;
                if at == start {
                    return steps == next.len();
                }
                if steps > next.len() {
                    return false;
                }
            }
            None => return false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stacked_boxes_have_box_edges_and_the_contact_rim_as_curves() {
        let (m, _) = crate::mesh::testing::stacked_boxes();
        let b = Boundary::extract(&m);
        // Two unit cubes on each other: 10 box sides (the shared side is
        // the contact) + 1 contact = 11 patches.
        assert_eq!(b.patches.len(), 11);
        // 12 corners of the two cubes, all of them where three or more
        // feature edges meet.
        let corners = b.class.iter().filter(|c| **c == Class::Corner).count();
        assert_eq!(corners, 12);
        // Edges of the stacked box: 12 + the 4 of the contact's rim
        // (where the vertical sides are split by the contact: 8 vertical
        // half-edges instead of 4) = 20 curves, each one corner to corner.
        assert_eq!(b.curves.len(), 20);
    }

    #[test]
    fn a_vertex_where_two_cones_touch_is_no_disc() {
        let tris = [
            [0, 1, 2],
            [0, 2, 3],
            [0, 3, 1],
            [0, 4, 5],
            [0, 5, 6],
            [0, 6, 4],
        ];
        assert!(!is_disc(0, &[0, 1, 2, 3, 4, 5], &tris));
        assert!(is_disc(0, &[0, 1, 2], &tris));
    }
}
