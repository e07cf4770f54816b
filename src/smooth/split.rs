//! The saddle split of the paper's Fig. 4: a vertex where four faces of
//! one interface meet is split into two vertices of degree three
//! ([`split_degree_four`]), and the two halves, which start at one point,
//! are then put apart ([`BoundaryMesh::separate_split_pairs`]), if asked
//! so that every triangle of the final triangulation around them is
//! positively oriented where a tried placement allows it.

use super::constraint;
use super::mesh::BoundaryMesh;
use super::SmoothError;
use crate::topology::{EdgeId, FaceId, FaceKind, Model, VertexId};
use glam::DVec3;
use std::collections::HashMap;

/// Splits every degree-4 vertex whose four edges each bound exactly two
/// faces of one kind (not box faces) between the same two regions — the
/// saddle of Fig. 4 — into two vertices of degree 3 joined by a new edge.
///
/// With edges `e1..e4` around `v` (faces `F12, F23, F34, F41` between
/// them) and `n3` the far end of `e3`: split `e4` at `u`, cut the triangle
/// `v u n3` off `F34` (new edge `u n3`), and merge it into `F23` across
/// `e3` (`join_edges` is not needed, so no operator iterates a hash map). Then `v` keeps
/// `n1, n2, u` and `u` has `v, n3, n4`; `F23` and `F41` gain `u`. `u`
/// starts at `v`'s position, so no raw face changes shape (which the ball
/// rule relies on). Returns the number of splits.
pub fn split_degree_four(
    model: &mut Model,
    pairs: &mut HashMap<FaceId, [u32; 2]>,
) -> Result<usize, SmoothError> {
    let candidates: Vec<VertexId> = model.topology.vertices().collect();
    let mut n = 0;
    for v in candidates {
        let Some(cycle) = saddle_cycle(model, v) else {
            continue;
        };
        let ([_, _, e3, e4], [_, f23, f34, _]) = cycle;
        let p = model.position(v).expect("model vertices have positions");
        let n3 = other_end(model, e3, v);
        let (u, _) = model.split_edge(e4, p)?;
        let (_, g) = model.split_face(f34, u, n3)?;
        if let Some(q) = pairs.get(&f34).copied() {
            pairs.insert(g, q);
        }
        let pair23 = pairs.get(&f23).copied();
        let kept = model.merge_faces(e3)?;
        // The triangle v u n3 is degenerate (u is at v), so the merged face
        // is F23 in shape: it keeps F23's Delaunay edge.
        if let Some(q) = pair23 {
            pairs.insert(kept, q);
        }
        model.geometry.positions.set(u, Some(p));
        n += 1;
    }
    Ok(n)
}

/// The end of `e` other than `v`.
fn other_end(model: &Model, e: EdgeId, v: VertexId) -> VertexId {
    let [a, b] = model.topology.edge_vertices(e);
    if a == v {
        b
    } else {
        a
    }
}

/// The edges and faces around a saddle vertex in cyclic order, if `v` is
/// one (see [`split_degree_four`]).
fn saddle_cycle(model: &Model, v: VertexId) -> Option<([EdgeId; 4], [FaceId; 4])> {
    let t = &model.topology;
    let edges = t.vertex_edges(v);
    if edges.len() != 4 {
        return None;
    }
    let mut at_face: HashMap<FaceId, Vec<EdgeId>> = HashMap::new();
    for &e in &edges {
        let fs = t.edge_faces(e);
        if fs.len() != 2 || fs[0] == fs[1] {
            return None;
        }
        for f in fs {
            at_face.entry(f).or_default().push(e);
        }
    }
    if at_face.len() != 4 || at_face.values().any(|es| es.len() != 2) {
        return None;
    }
    let kinds: Vec<FaceKind> = at_face
        .keys()
        .map(|&f| *model.attributes.face_kind.get(f))
        .collect();
    if kinds
        .iter()
        .any(|&k| k == FaceKind::ModelBox || k != kinds[0])
    {
        return None;
    }
    let regions = |f: FaceId| {
        let (a, b) = t.face_regions(f);
        (a.min(b), a.max(b))
    };
    // The smallest face id, not the hash map's first key: the split
    // direction must not depend on the hasher's random state.
    let first = *at_face.keys().min()?;
    if at_face.keys().any(|&f| regions(f) != regions(first)) {
        return None;
    }
    // Walk e → face → other edge of that face → …
    let mut es = [edges[0]; 4];
    let mut fs = [first; 4];
    let mut e = edges[0];
    let mut prev_face: Option<FaceId> = None;
    for k in 0..4 {
        es[k] = e;
        let f = *t
            .edge_faces(e)
            .iter()
            .find(|&&f| Some(f) != prev_face)
            .expect("two faces");
        fs[k] = f;
        let pair = &at_face[&f];
        e = if pair[0] == e { pair[1] } else { pair[0] };
        prev_face = Some(f);
    }
    (e == es[0]).then_some((es, fs))
}

impl BoundaryMesh {
    /// Pairs of coincident raw vertices joined by an edge (the halves of a
    /// split): each takes the smaller allowed ball of the two.
    pub(super) fn find_splits(&mut self) {
        for i in 0..self.vid.len() {
            for &j in &self.nbrs[i] {
                if j > i && self.raw[i] == self.raw[j] && self.nbrs[i].len() == 3 {
                    let b = self.budget[i].min(self.budget[j]);
                    self.budget[i] = b;
                    self.budget[j] = b;
                    let others = |k: usize, o: usize| {
                        let v: Vec<usize> =
                            self.nbrs[k].iter().copied().filter(|&x| x != o).collect();
                        [v[0], *v.get(1).unwrap_or(&v[0])]
                    };
                    let (a, c) = (others(i, j), others(j, i));
                    self.splits.push((i, j, a, c));
                }
            }
        }
    }

    /// Puts the two halves of each split apart (they start at one point,
    /// a zero-length edge, so the two triangles on it are degenerate).
    /// Without `positive`, each half moves a quarter of the way toward
    /// the centroid of the face only it has (`F12` for `v`, `F34` for `u`
    /// in [`split_degree_four`]; they lie on opposite sides of the
    /// saddle). With `positive`, three separations are tried, all at full
    /// length, then all at half, quarter and eighth length, and the first
    /// that leaves every triangle of the final triangulation of the
    /// halves' faces positively oriented about its raw face normal
    /// ([`BoundaryMesh::fan_signs`]) is kept, else the one with the fewest
    /// that are not:
    ///
    /// 1. the rule above;
    /// 2. each half a quarter of the way toward the midpoint of its two
    ///    other neighbours;
    /// 3. the halves apart, each by an eighth of its shortest other edge,
    ///    along the sum of the directions that make the two degenerate
    ///    triangles positive.
    ///
    /// At one saddle in four of the 1000 m demo the first rule turns a
    /// triangle over (the centroid of a staircase face can lie on either
    /// side of the new edge), and the sweeps, which keep positive
    /// triangles positive but cannot right one that starts inverted,
    /// leave a fold there. Every move is at most half the allowed radius
    /// and goes through [`constraint::apply`]. Records the result as
    /// [`BoundaryMesh::start`].
    pub fn separate_split_pairs(&mut self, positive: bool) {
        for k in 0..self.splits.len() {
            let (i, j, ni, nj) = self.splits[k];
            let faces = self.faces_around(&[i, j]);
            let mut best: Option<(u32, [(usize, DVec3); 2])> = None;
            let separations = self.separations(i, j, ni, nj);
            'search: for scale in [1.0, 0.5, 0.25, 0.125] {
                for &[di, dj] in &separations {
                    let moved = [
                        (i, self.nudged(i, di * scale)),
                        (j, self.nudged(j, dj * scale)),
                    ];
                    let wrong: u32 = faces
                        .iter()
                        .map(|&f| self.fan_signs(f, &moved).0.count_ones())
                        .sum();
                    if best.is_none_or(|b| wrong < b.0) {
                        best = Some((wrong, moved));
                    }
                    if wrong == 0 || !positive {
                        break 'search;
                    }
                }
            }
            if let Some((_, moved)) = best {
                for (v, p) in moved {
                    self.pos[v] = p;
                }
            }
        }
        self.start = self.pos.clone();
    }

    /// `v` moved by `d`, shortened to half its allowed radius, then
    /// through [`constraint::apply`].
    fn nudged(&self, v: usize, d: DVec3) -> DVec3 {
        let (len, cap) = (d.length(), 0.5 * self.budget[v]);
        let d = if len > cap && len > 0.0 {
            d * (cap / len)
        } else {
            d
        };
        constraint::apply(self, v, self.pos[v] + d).0
    }

    /// The displacements of the halves `v`, `u` (other neighbours `nv`,
    /// `nu`) that [`BoundaryMesh::separate_split_pairs`] tries, in order.
    fn separations(&self, v: usize, u: usize, nv: [usize; 2], nu: [usize; 2]) -> Vec<[DVec3; 2]> {
        let p = self.pos[v];
        let own = |a: usize, other: usize| {
            self.vert_faces[a]
                .iter()
                .copied()
                .find(|&f| !self.faces[f].contains(&other))
                .map_or(DVec3::ZERO, |f| (self.fan_point(f, &[]) - p) * 0.25)
        };
        let mid = |n: [usize; 2]| ((self.pos[n[0]] + self.pos[n[1]]) * 0.5 - p) * 0.25;
        // The triangle (c, v, u) of a face with the loop running v → u is
        // positive about its normal n when d = u − v has d · (n × (v − c))
        // > 0; the sign flips when the loop runs u → v.
        let mut dir = DVec3::ZERO;
        for &f in &self.vert_faces[v] {
            let vs = &self.faces[f];
            let m = vs.len();
            let Some(k) = vs.iter().position(|&x| x == v) else {
                continue;
            };
            let sign = if vs[(k + 1) % m] == u {
                1.0
            } else if vs[(k + m - 1) % m] == u {
                -1.0
            } else {
                continue;
            };
            let c = if m == 3 {
                self.pos[vs[(k + if sign > 0.0 { 2 } else { 1 }) % 3]]
            } else {
                self.fan_point(f, &[])
            };
            let t = self.face_normal[f].cross(p - c) * sign;
            dir += t.try_normalize().unwrap_or(DVec3::ZERO);
        }
        let shortest = nv
            .iter()
            .chain(&nu)
            .map(|&n| (self.pos[n] - p).length())
            .fold(f64::INFINITY, f64::min);
        let (ov, ou) = (own(v, u), own(u, v));
        let apart = dir.try_normalize().unwrap_or(DVec3::ZERO) * (0.125 * shortest);
        vec![[ov, ou], [mid(nv), mid(nu)], [-apart, apart]]
    }
}
