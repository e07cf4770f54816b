//! Topology of the model's regions and of the truth: shells and genus of
//! each region from its boundary surface; connected components and the
//! Euler characteristic of each formation on a lattice of the truth.

use super::Truth;
use crate::data::FormationId;
use crate::geom::UnionFind;
use crate::topology::{EdgeUseId, RegionId, Topology};
use rayon::prelude::*;
use std::collections::{BTreeMap, HashMap};

/// The genus of each closed shell of region `r`'s boundary, from
/// `χ = V − E + F − H` of its face uses glued along radial pairs, with the
/// faces that have `r` on both sides (dangling faults) left out: a slit
/// does not change the shape of the region. `None` for a shell whose count
/// is not that of a closed orientable surface.
///
/// ```
/// use terrane::demo::truth::region_genus;
/// use terrane::topology::{RegionId, Topology};
/// let mut t = Topology::new();
/// let r = t.make_region();
/// let v: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
/// for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
///     t.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r).unwrap();
/// }
/// assert_eq!(region_genus(&t, r), vec![Some(0)]);
/// ```
pub fn region_genus(t: &Topology, r: RegionId) -> Vec<Option<u32>> {
    let fus: Vec<_> = t
        .region_shells(r)
        .iter()
        .flat_map(|&s| t.shell_face_uses(s))
        .filter(|&fu| !t.is_dangling(t.fu_face(fu)))
        .collect();
    let mut eus: Vec<EdgeUseId> = Vec::new();
    let mut eu_fu: Vec<usize> = Vec::new();
    let mut holes = vec![0usize; fus.len()];
    for (i, &fu) in fus.iter().enumerate() {
        holes[i] = t.fu_loop_uses(fu).len() - 1;
        for &lu in t.fu_loop_uses(fu) {
            for u in t.loop_use_edge_uses(lu) {
                eus.push(u);
                eu_fu.push(i);
            }
        }
    }
    let index: HashMap<EdgeUseId, usize> = eus.iter().enumerate().map(|(i, &u)| (u, i)).collect();
    // The partner of an edge use across its wedge, stepping over the
    // sheets of dangling faces (both of their uses bound `r`).
    let partner = |u: EdgeUseId| -> Option<usize> {
        let mut w = t.eu_radial(u);
        for _ in 0..1024 {
            if let Some(&j) = index.get(&w) {
                return Some(j);
            }
            if !t.is_dangling(t.eu_face(w)) {
                return None;
            }
            w = t.eu_radial(t.eu_mate(w));
        }
        None
    };
    let mut shells = UnionFind::new(fus.len());
    let mut corners = UnionFind::new(eus.len());
    for (i, &u) in eus.iter().enumerate() {
        let Some(j) = partner(u) else { continue };
        shells.union(eu_fu[i], eu_fu[j]);
        // The corner at the origin of u is the corner at the end of its
        // partner, which is the origin of the partner's successor.
        if let Some(&k) = index.get(&t.eu_next(eus[j])) {
            corners.union(i, k);
        }
    }
    // Per shell: V, 2E, F, H.
    let mut count: BTreeMap<usize, [i64; 4]> = BTreeMap::new();
    for (i, &h) in holes.iter().enumerate() {
        let s = shells.find(i);
        let c = count.entry(s).or_default();
        c[2] += 1;
        c[3] += h as i64;
    }
    for (i, &fu) in eu_fu.iter().enumerate() {
        let s = shells.find(fu);
        let c = count.entry(s).or_default();
        c[1] += 1;
        if corners.find(i) == i {
            c[0] += 1;
        }
    }
    count
        .values()
        .map(|c| {
            let chi = c[0] - c[1] / 2 + c[2] - c[3];
            (chi <= 2 && chi % 2 == 0 && c[1] % 2 == 0).then(|| ((2 - chi) / 2) as u32)
        })
        .collect()
}

/// A formation's shape in the truth, from a lattice of its points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LatticeShape {
    /// Connected components (6-connected lattice points).
    pub components: usize,
    /// Euler characteristic of the cubical complex the points span
    /// (points, lattice edges, squares and cubes with every corner in it).
    pub chi: i64,
}

impl LatticeShape {
    /// The genus implied, `components − χ`, for a body without cavities.
    pub fn genus(&self) -> i64 {
        self.components as i64 - self.chi
    }
}

/// The shape of every formation of the truth on a lattice `step` apart
/// (nodes of the truth's box, its faces included).
pub fn lattice_shapes(truth: &dyn Truth, step: f64) -> BTreeMap<FormationId, LatticeShape> {
    let b = truth.bounds();
    let size = b.size();
    // Nodes from face to face of the box, both included: a unit that is a
    // thin wedge against a box face (the Ordovician along the southern
    // side) keeps its whole footprint on the face layer, so its wedge edge
    // does not break up into separate lattice components.
    let n = (size / step).ceil().as_uvec3().max(glam::UVec3::ONE) + glam::UVec3::ONE;
    let (nx, ny, nz) = (n.x as usize, n.y as usize, n.z as usize);
    let idx = |i: usize, j: usize, k: usize| (k * ny + j) * nx + i;
    let labels: Vec<Option<FormationId>> = (0..nx * ny * nz)
        .into_par_iter()
        .map(|l| {
            let (i, j, k) = (l % nx, (l / nx) % ny, l / (nx * ny));
            let t = |i: usize, n: usize| i as f64 / (n - 1) as f64;
            let p = b.min + size * glam::DVec3::new(t(i, nx), t(j, ny), t(k, nz));
            truth.formation_at(p)
        })
        .collect();
    let mut parent = UnionFind::new(labels.len());
    let mut out: BTreeMap<FormationId, LatticeShape> = BTreeMap::new();
    let mut chi: BTreeMap<FormationId, i64> = BTreeMap::new();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let Some(f) = labels[idx(i, j, k)] else {
                    continue;
                };
                let same = |di: usize, dj: usize, dk: usize| {
                    i + di < nx
                        && j + dj < ny
                        && k + dk < nz
                        && labels[idx(i + di, j + dj, k + dk)] == Some(f)
                };
                let mut c = 1i64;
                for (di, dj, dk) in [(1, 0, 0), (0, 1, 0), (0, 0, 1)] {
                    if same(di, dj, dk) {
                        c -= 1;
                        parent.union(idx(i, j, k), idx(i + di, j + dj, k + dk));
                    }
                }
                for (a, bb) in [
                    ((1, 0, 0), (0, 1, 0)),
                    ((1, 0, 0), (0, 0, 1)),
                    ((0, 1, 0), (0, 0, 1)),
                ] {
                    let d = (a.0 + bb.0, a.1 + bb.1, a.2 + bb.2);
                    if same(a.0, a.1, a.2) && same(bb.0, bb.1, bb.2) && same(d.0, d.1, d.2) {
                        c += 1;
                    }
                }
                let cube = (0..8).all(|m| same(m & 1, (m >> 1) & 1, (m >> 2) & 1));
                if cube {
                    c -= 1;
                }
                *chi.entry(f).or_default() += c;
            }
        }
    }
    for (l, label) in labels.iter().enumerate() {
        if let Some(f) = *label {
            let e = out.entry(f).or_default();
            if parent.find(l) == l {
                e.components += 1;
            }
        }
    }
    for (f, c) in chi {
        out.entry(f).or_default().chi = c;
    }
    out
}
