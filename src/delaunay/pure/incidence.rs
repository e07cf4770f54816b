//! Local incidence queries on the pure triangulation: the cell holding a
//! point, and whether two or three vertices span an edge or a face of
//! the current tetrahedralisation.
//!
//! A conforming mesher asks "is this subsegment an edge, this subfacet a
//! face?" for every piece of the boundary after every round of
//! insertions. Answering from a snapshot means copying every cell and
//! hashing its six edges and four faces each round (on the remeshed
//! 4000 m demo at `--quality 1.4` that was about 70% of the pure
//! mesher's time). Here a query finds a cell at the first vertex and
//! searches that vertex's star, so its cost is the star's size, not the
//! mesh's. The cell comes from the caller's cache of one cell per vertex
//! (filled from every star searched, and checked before use: the slot
//! must be live and hold the vertex), else from a walk.
//!
//! ```
//! use terrane::delaunay::pure::{incidence::Incidence, PureTriangulation};
//! use terrane::delaunay::{DVec3, Triangulation};
//! let pts = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z, DVec3::ONE];
//! let tri = PureTriangulation::new(&pts).unwrap();
//! let mut inc = Incidence::default();
//! let mesh = tri.snapshot().unwrap();
//! for t in &mesh.tetrahedra {
//!     assert!(tri.has_face([t[0], t[1], t[2]], &mut inc));
//!     assert!(tri.has_edge(t[0], t[3], &mut inc));
//! }
//! ```

use super::order::SplitMix64;
use super::store::{link_cell, INFINITE};
use super::{PureTriangulation, Walk};
use crate::delaunay::{Tetrahedralization, NO_NEIGHBOR};
use glam::DVec3;
use rustc_hash::FxHashSet;

/// Largest visited-cell table kept between queries (entries).
const SEEN_KEEP: usize = 512;

/// Scratch and the walk's hint of a sequence of incidence queries (keep
/// one per caller and reuse it: it is what makes consecutive queries
/// cheap).
#[derive(Clone, Debug)]
pub struct Incidence {
    hint: u32,
    /// Input point → a cell slot that held its vertex when last seen.
    vertex_cell: Vec<u32>,
    rng: SplitMix64,
    seen: FxHashSet<u32>,
    stack: Vec<u32>,
    star: Vec<u32>,
}

impl Default for Incidence {
    fn default() -> Incidence {
        Incidence {
            hint: 0,
            vertex_cell: Vec::new(),
            rng: SplitMix64(0x1D5E_4C1D),
            seen: FxHashSet::default(),
            stack: Vec::new(),
            star: Vec::new(),
        }
    }
}

impl PureTriangulation {
    /// Whether input points `a` and `b` are joined by an edge of the
    /// tetrahedralisation (false for a duplicate point, which is no
    /// vertex).
    pub fn has_edge(&self, a: u32, b: u32, inc: &mut Incidence) -> bool {
        self.search_star(a, inc, |c| self.holds(c, b))
    }

    /// Whether input points `t` span a face of the tetrahedralisation.
    pub fn has_face(&self, t: [u32; 3], inc: &mut Incidence) -> bool {
        self.search_star(t[0], inc, |c| self.holds(c, t[1]) && self.holds(c, t[2]))
    }

    /// Calls `visit` with the slot of every cell (ghosts included)
    /// incident to the vertex of input point `p` (none when `p` is no
    /// vertex).
    pub fn for_star(&self, p: u32, inc: &mut Incidence, mut visit: impl FnMut(u32)) {
        self.search_star(p, inc, |_| false);
        for &c in &inc.star {
            visit(c);
        }
    }

    /// Makes the next walk (of an insertion or a location) start at a cell
    /// of input point `p`'s vertex, when `inc` has seen one that is still
    /// live: a point inserted near `p` (a split of an edge at `p`) then
    /// walks a few cells instead of from wherever the last insertion was.
    /// Only where walks start changes, never their result.
    pub fn start_walks_at(&self, p: u32, inc: &Incidence) {
        if let Some(c) = self.cached_cell(p, inc) {
            self.hint.set(c);
        }
    }

    /// Makes the next walk start in cell slot `c` when it is live (a slot
    /// of [`PureTriangulation::snapshot_with_slots`] may have been reused
    /// since, which only makes that walk longer).
    pub fn start_walks_in(&self, c: u32) {
        if self.live_slot(c) {
            self.hint.set(c);
        }
    }

    /// The slot of a finite cell whose closure holds `q`, found by walking
    /// from slot `from` (when live; else from the last insertion); `None`
    /// outside the convex hull. Slots index
    /// [`PureTriangulation::snapshot_with_slots`]'s map.
    pub fn finite_cell_at(&self, q: DVec3, from: Option<u32>) -> Option<u32> {
        let hint = from
            .filter(|&c| self.live_slot(c))
            .unwrap_or(self.hint.get());
        let mut rng = SplitMix64(self.rng.get());
        let w = self.view().walk(hint, &q.to_array(), &mut rng);
        self.rng.set(rng.0);
        match w {
            Walk::Finite(c) => Some(c),
            Walk::Ghost(_) => None,
        }
    }

    /// The snapshot, the slot of each of its cells, and for every slot
    /// its index among the snapshot's cells ([`NO_NEIGHBOR`] for ghost
    /// and free slots).
    pub fn snapshot_with_slots(&self) -> (Tetrahedralization, Vec<u32>, Vec<u32>) {
        let mesh = self.snapshot_now();
        let mut index = vec![NO_NEIGHBOR; self.store.cells.len()];
        let mut slot = Vec::with_capacity(mesh.tetrahedra.len());
        for (c, s) in index.iter_mut().enumerate() {
            if self.store.is_live(c as u32) && !self.cell(c as u32).is_ghost() {
                *s = slot.len() as u32;
                slot.push(c as u32);
            }
        }
        debug_assert_eq!(slot.len(), mesh.tetrahedra.len());
        (mesh, slot, index)
    }

    /// `inc`'s cell of input point `p`'s vertex, if it is still live and
    /// holds the vertex.
    fn cached_cell(&self, p: u32, inc: &Incidence) -> Option<u32> {
        let c = *inc.vertex_cell.get(p as usize)?;
        (self.live_slot(c) && self.holds(c, p)).then_some(c)
    }

    /// Is `c` the slot of a live cell (any value is accepted)?
    fn live_slot(&self, c: u32) -> bool {
        (c as usize) < self.store.cells.len() && self.store.is_live(c)
    }

    /// Does cell `c` have input point `p` as a vertex?
    fn holds(&self, c: u32, p: u32) -> bool {
        self.cell(c)
            .v
            .iter()
            .any(|&v| v != INFINITE && self.input_of[v as usize] == p)
    }

    /// Searches the cells (ghosts included) incident to the vertex of input
    /// point `p` for one that is `wanted`, and stops at the first; false
    /// when there is none or `p` is no vertex. The cells searched are left
    /// in `inc.star`.
    fn search_star(&self, p: u32, inc: &mut Incidence, wanted: impl Fn(u32) -> bool) -> bool {
        inc.star.clear();
        let Some(&q) = self.points.get(p as usize) else {
            return false;
        };
        let start = match self.cached_cell(p, inc) {
            Some(c) => c,
            None => {
                let hint = if self.live_slot(inc.hint) {
                    inc.hint
                } else {
                    self.hint.get()
                };
                match self.view().walk(hint, &q, &mut inc.rng) {
                    Walk::Finite(c) => c,
                    // A vertex is never strictly outside the hull.
                    Walk::Ghost(_) => return false,
                }
            }
        };
        let Some(v) = self
            .cell(start)
            .v
            .iter()
            .copied()
            .find(|&v| v != INFINITE && self.input_of[v as usize] == p && *self.pt(v) == q)
        else {
            // A duplicate point: its coordinates are another vertex's.
            return false;
        };
        inc.hint = start;
        // Clearing a hash set writes its whole table: after one huge star
        // (thousands of cells at a vertex of a planar box face) that would
        // be paid on every later query, so a large table is dropped.
        if inc.seen.capacity() > SEEN_KEEP {
            inc.seen = FxHashSet::default();
        } else {
            inc.seen.clear();
        }
        inc.stack.clear();
        inc.seen.insert(start);
        inc.stack.push(start);
        while let Some(c) = inc.stack.pop() {
            inc.star.push(c);
            if wanted(c) {
                return true;
            }
            let cell = self.cell(c);
            for &w in &cell.v {
                if w != INFINITE {
                    let k = self.input_of[w as usize] as usize;
                    if k >= inc.vertex_cell.len() {
                        inc.vertex_cell
                            .resize(self.points.len().max(k + 1), u32::MAX);
                    }
                    inc.vertex_cell[k] = c;
                }
            }
            for i in 0..4 {
                // The facets holding v are those opposite its other vertices.
                if cell.v[i] == v {
                    continue;
                }
                let n = link_cell(cell.n[i]);
                if inc.seen.insert(n) {
                    inc.stack.push(n);
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delaunay::Triangulation;
    use std::collections::HashSet;

    fn check(pts: &[DVec3], extra: &[DVec3]) {
        let mut tri = PureTriangulation::new(pts).unwrap();
        for &p in extra {
            tri.insert(p).unwrap();
        }
        let mesh = tri.snapshot().unwrap();
        let mut edges = HashSet::new();
        let mut faces = HashSet::new();
        for t in &mesh.tetrahedra {
            for i in 0..4 {
                for j in i + 1..4 {
                    edges.insert((t[i].min(t[j]), t[i].max(t[j])));
                    for k in j + 1..4 {
                        let mut f = [t[i], t[j], t[k]];
                        f.sort_unstable();
                        faces.insert(f);
                    }
                }
            }
        }
        let n = mesh.points.len() as u32;
        let mut inc = Incidence::default();
        // Every pair and triple of a small neighbourhood of indices, in
        // both answers (the brute-force sets are the snapshot's).
        for a in 0..n {
            for b in (a + 1..n).take(12) {
                assert_eq!(
                    tri.has_edge(a, b, &mut inc),
                    edges.contains(&(a, b)),
                    "edge {a}-{b}"
                );
                for c in (b + 1..n).take(6) {
                    assert_eq!(
                        tri.has_face([c, a, b], &mut inc),
                        faces.contains(&[a, b, c]),
                        "face {a}-{b}-{c}"
                    );
                }
            }
        }
        for e in edges.iter().take(500) {
            assert!(tri.has_edge(e.1, e.0, &mut inc));
        }
        for f in faces.iter().take(500) {
            assert!(tri.has_face([f[2], f[0], f[1]], &mut inc));
        }
        let (_, slot, index) = tri.snapshot_with_slots();
        for (k, t) in mesh.tetrahedra.iter().enumerate().take(50) {
            assert_eq!(index[slot[k] as usize] as usize, k);
            let q = t.iter().map(|&v| mesh.points[v as usize]).sum::<DVec3>() / 4.0;
            for from in [None, Some(slot[0]), Some(u32::MAX)] {
                let c = tri.finite_cell_at(q, from).unwrap();
                assert_eq!(mesh.tetrahedra[index[c as usize] as usize], *t);
            }
        }
        assert!(tri.finite_cell_at(DVec3::splat(1e9), None).is_none());
    }

    #[test]
    fn queries_agree_with_the_snapshot_on_random_points() {
        let mut rng = SplitMix64(9);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let pts: Vec<DVec3> = (0..300).map(|_| DVec3::new(u(), u(), u())).collect();
        let extra: Vec<DVec3> = (0..100).map(|_| DVec3::new(u(), u(), u())).collect();
        check(&pts, &extra);
    }

    #[test]
    fn queries_agree_with_the_snapshot_on_a_utm_lattice() {
        // Co-spherical and co-planar everywhere, far from the origin; a
        // duplicate point is no vertex and spans nothing.
        let o = DVec3::new(3.5e5, 5.4e6, 120.0);
        let mut pts = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                for k in 0..5 {
                    pts.push(o + DVec3::new(i as f64, j as f64, k as f64) * 10.0);
                }
            }
        }
        let dup = pts[7];
        check(&pts, &[o + DVec3::splat(25.0), dup]);
        let mut tri = PureTriangulation::new(&pts).unwrap();
        let d = tri.insert(dup).unwrap().index;
        let mut inc = Incidence::default();
        assert!(!(0..d).any(|a| tri.has_edge(d, a, &mut inc)));
    }
}
