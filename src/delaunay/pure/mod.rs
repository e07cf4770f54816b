//! The pure-Rust Delaunay back end: incremental Bowyer–Watson insertion with
//! exact predicates and symbolic perturbation.
//!
//! * Order: BRIO rounds, each sorted along a Hilbert curve ([`order`]).
//! * Location: remembering stochastic visibility walk from the last cell
//!   created (Devillers, Pion & Teillaud 2002).
//! * Update: the conflict region (cells whose circumsphere strictly contains
//!   the new point, ties broken by [`insphere_sos`]) is found by a
//!   depth-first search from the located cell and replaced by the star of
//!   the new point over the region's boundary.
//! * Hull: ghost cells with the vertex at infinity ([`store::INFINITE`]); a
//!   ghost is in conflict when the point sees its hull facet from outside, or
//!   lies in the facet's plane inside its circumcircle.
//!
//! ```
//! use terrane::delaunay::{pure::PureTriangulation, DVec3, Triangulation};
//! let pts: Vec<DVec3> = (0..50)
//!     .map(|i| DVec3::new((i * 37 % 11) as f64, (i * 13 % 7) as f64, (i % 5) as f64 + 0.5 * (i % 3) as f64))
//!     .collect();
//! let tri = PureTriangulation::new(&pts).unwrap();
//! let mesh = tri.snapshot().unwrap();
//! mesh.check_delaunay().unwrap();
//! assert_eq!(mesh.num_vertices(), 50);
//! ```

pub mod incidence;
pub mod order;
mod parallel;
mod remove;
pub mod store;

use super::input::{check_finite, check_input, check_query, find_initial_tetrahedron, MAX_POINTS};
use super::mesh::NO_NEIGHBOR;
use super::{DelaunayError, Inserted, Location, Tetrahedralization, Triangulation};
use crate::geom::predicates::{insphere_sos, orient3d_raw, Sign};
use glam::DVec3;
use order::{brio_rounds, SplitMix64};
use std::cell::Cell as StdCell;
use store::{link, link_cell, link_facet, Cell, CellStore, INFINITE};

/// Seed of the BRIO shuffle and of the stochastic walk: fixed, so a build is
/// reproducible bit for bit.
const SEED: u64 = 0x7E77_A1E5_EED5_0001;

/// `EDGE_OF_FACET[i][f]`: the two vertex positions of a cell other than `i`
/// and `f` (for `i ≠ f`): in a new cell whose new point sits at `i`, the
/// facet opposite `f` holds the new point and the cavity boundary edge
/// between these two.
const EDGE_OF_FACET: [[[usize; 2]; 4]; 4] = {
    let mut t = [[[0usize; 2]; 4]; 4];
    let mut i = 0;
    while i < 4 {
        let mut f = 0;
        while f < 4 {
            let mut k = 0;
            let mut x = 0;
            while x < 4 {
                if x != i && x != f && k < 2 {
                    t[i][f][k] = x;
                    k += 1;
                }
                x += 1;
            }
            f += 1;
        }
        i += 1;
    }
    t
};

/// A boundary facet of a conflict region, recorded before the region's
/// slots are reused.
#[derive(Clone, Copy, Debug)]
struct Boundary {
    /// The new cell: the conflict cell's vertices with `v[facet]` = new point.
    v: [u32; 4],
    /// Facet index (the position of the new point).
    facet: u8,
    /// Link to the cell outside the region across this facet.
    outside: u32,
}

/// Scratch buffers reused by every insertion, so an insertion allocates
/// nothing in the steady state.
#[derive(Clone, Debug, Default)]
struct Scratch {
    stack: Vec<u32>,
    region: Vec<u32>,
    boundary: Vec<Boundary>,
    new_cells: Vec<u32>,
    /// Open-addressing table from a cavity boundary edge to the first new
    /// cell facet seen across it.
    edge_keys: Vec<u64>,
    edge_vals: Vec<u32>,
}

/// The pure-Rust Delaunay tetrahedralisation.
#[derive(Clone, Debug)]
pub struct PureTriangulation {
    /// Input points in input order (duplicates included).
    points: Vec<[f64; 3]>,
    /// Input index → input index of its representative vertex.
    representative: Vec<u32>,
    /// Vertex coordinates in *insertion* order: cells refer to these
    /// internal ids, so consecutive insertions touch neighbouring memory
    /// (input order is arbitrary and made every point fetch a cache miss).
    coords: Vec<[f64; 3]>,
    /// Internal vertex id → input index.
    input_of: Vec<u32>,
    store: CellStore,
    /// A live cell near the last insertion: where the next walk starts.
    hint: StdCell<u32>,
    /// Stamp of the current insertion; marks `2·stamp` (in conflict) and
    /// `2·stamp + 1` (tested, not in conflict) are valid for it only.
    stamp: u32,
    rng: StdCell<u64>,
    scratch: Scratch,
}

/// Where a walk ended.
pub(crate) enum Walk {
    /// In (or on the boundary of) this finite cell.
    Finite(u32),
    /// In this ghost cell: strictly outside its hull facet.
    Ghost(u32),
}

impl PureTriangulation {
    /// Build the Delaunay tetrahedralisation of `points`.
    pub fn new(points: &[DVec3]) -> Result<PureTriangulation, DelaunayError> {
        let (mut tri, _) = PureTriangulation::prepare(points)?;
        for p in 0..tri.coords.len() as u32 {
            tri.insert_vertex(p);
        }
        Ok(tri)
    }

    /// Checked input in BRIO order with the first tetrahedron built (its
    /// four vertices are then found again as duplicates of themselves by
    /// the insertion, which returns at once). Also returns the end of each
    /// BRIO round in internal ids.
    fn prepare(points: &[DVec3]) -> Result<(PureTriangulation, Vec<usize>), DelaunayError> {
        let input = check_input(points)?;
        let (order, rounds) = brio_rounds(&input.points, &input.distinct, SEED);
        let coords: Vec<[f64; 3]> = order.iter().map(|&i| input.points[i as usize]).collect();
        let internal: Vec<u32> = (0..coords.len() as u32).collect();
        let first =
            find_initial_tetrahedron(&coords, &internal).ok_or(DelaunayError::AllCoplanar {
                count: input.distinct.len(),
            })?;
        let mut tri = PureTriangulation {
            points: input.points,
            representative: input.representative,
            coords,
            input_of: order,
            // ~6.7 cells per point in random position, plus ghosts.
            store: CellStore::with_capacity(internal.len() * 7 + 16),
            hint: StdCell::new(0),
            stamp: 0,
            rng: StdCell::new(SEED),
            scratch: Scratch::default(),
        };
        tri.init_tetrahedron(first);
        Ok((tri, rounds))
    }

    /// Bytes of cell storage per live cell (the issue's memory target is
    /// ≤ 48).
    pub fn bytes_per_cell(&self) -> f64 {
        self.store.bytes_per_cell()
    }

    /// Number of finite cells.
    pub fn num_finite_cells(&self) -> usize {
        (0..self.store.cells.len() as u32)
            .filter(|&c| self.store.is_live(c) && !self.store.cells[c as usize].is_ghost())
            .count()
    }

    /// A read-only view of the cells and coordinates, shareable between
    /// threads.
    #[inline]
    pub(crate) fn view(&self) -> View<'_> {
        View {
            cells: &self.store.cells,
            coords: &self.coords,
        }
    }

    #[inline]
    fn pt(&self, v: u32) -> &[f64; 3] {
        &self.coords[v as usize]
    }

    #[inline]
    fn cell(&self, c: u32) -> &Cell {
        &self.store.cells[c as usize]
    }

    /// The first cell: a positive tetrahedron and its four ghosts, glued by
    /// matching facets.
    fn init_tetrahedron(&mut self, t: [u32; 4]) {
        let mut ids = [0u32; 5];
        ids[0] = self.store.alloc();
        self.store.cells[ids[0] as usize].v = t;
        for i in 0..4 {
            // Ghost `i`: vertex `i` replaced by infinity and two others
            // swapped, so that replacing infinity by a point beyond facet `i`
            // gives a positive cell.
            let mut g = t;
            g[i] = INFINITE;
            let (a, b) = match i {
                0 => (1, 2),
                _ => (0, if i == 1 { 2 } else { 1 }),
            };
            g.swap(a, b);
            let id = self.store.alloc();
            self.store.cells[id as usize].v = g;
            ids[i + 1] = id;
        }
        for (x, &a) in ids.iter().enumerate() {
            for &b in &ids[x + 1..] {
                let (ca, cb) = (*self.cell(a), *self.cell(b));
                for fa in 0..4 {
                    let mut sa: Vec<u32> = (0..4).filter(|&k| k != fa).map(|k| ca.v[k]).collect();
                    sa.sort_unstable();
                    for fb in 0..4 {
                        let mut sb: Vec<u32> =
                            (0..4).filter(|&k| k != fb).map(|k| cb.v[k]).collect();
                        sb.sort_unstable();
                        if sa == sb {
                            self.store.glue(a, fa, b, fb);
                        }
                    }
                }
            }
        }
        self.hint.set(ids[0]);
    }

    /// Walk from the hint towards `q`.
    fn walk(&self, q: &[f64; 3]) -> Walk {
        let mut rng = SplitMix64(self.rng.get());
        let w = self.view().walk(self.hint.get(), q, &mut rng);
        self.rng.set(rng.0);
        w
    }

    /// Insert distinct point `p` (an index into `points`) and return the
    /// vertex that represents it (itself, or an equal vertex).
    fn insert_vertex(&mut self, p: u32) -> u32 {
        let q = *self.pt(p);
        let start = match self.walk(&q) {
            Walk::Ghost(c) => c,
            Walk::Finite(c) => {
                if let Some(&v) = self.cell(c).v.iter().find(|&&v| *self.pt(v) == q) {
                    return v;
                }
                c
            }
        };
        self.stamp += 1;
        if self.stamp >= (u32::MAX >> 1) - 1 {
            // Stamps wrapped: clear marks of live cells and restart.
            for cell in &mut self.store.cells {
                if cell.mark != store::FREE {
                    cell.mark = 0;
                }
            }
            self.stamp = 1;
        }
        let in_region = 2 * self.stamp;
        let outside = in_region + 1;
        let mut sc = std::mem::take(&mut self.scratch);
        sc.stack.clear();
        sc.region.clear();
        sc.boundary.clear();
        self.store.cells[start as usize].mark = in_region;
        sc.stack.push(start);
        while let Some(c) = sc.stack.pop() {
            sc.region.push(c);
            let cell = *self.cell(c);
            for i in 0..4 {
                let l = cell.n[i];
                let d = link_cell(l);
                let m = self.store.cells[d as usize].mark;
                if m == in_region {
                    continue;
                }
                if m != outside {
                    if self.view().in_conflict(d, &q) {
                        self.store.cells[d as usize].mark = in_region;
                        sc.stack.push(d);
                        continue;
                    }
                    self.store.cells[d as usize].mark = outside;
                }
                let mut v = cell.v;
                v[i] = p;
                sc.boundary.push(Boundary {
                    v,
                    facet: i as u8,
                    outside: l,
                });
            }
        }
        self.build_star(&mut sc);
        self.scratch = sc;
        p
    }

    /// Replace the conflict region by the star of the new point over its
    /// boundary, reusing the region's slots.
    fn build_star(&mut self, sc: &mut Scratch) {
        sc.new_cells.clear();
        let nb = sc.boundary.len();
        for (k, b) in sc.boundary.iter().enumerate() {
            let c = if k < sc.region.len() {
                let c = sc.region[k];
                self.store.cells[c as usize].mark = 0;
                c
            } else {
                self.store.alloc()
            };
            let i = b.facet as usize;
            self.store.cells[c as usize] = Cell {
                v: b.v,
                n: [0; 4],
                mark: 0,
            };
            let (d, j) = (link_cell(b.outside), link_facet(b.outside));
            self.store.glue(c, i, d, j);
            sc.new_cells.push(c);
        }
        for &c in sc.region.iter().skip(nb) {
            self.store.release(c);
        }
        // Glue new cells to each other: the facet of new cell `c` opposite
        // its vertex `k` (k ≠ the new point) holds the new point and the
        // cavity boundary edge {the other two}; the other new cell on that
        // edge is its neighbour. Each edge is met exactly twice.
        let size = (3 * nb * 2).next_power_of_two().max(64);
        if sc.edge_keys.len() < size {
            sc.edge_keys.resize(size, u64::MAX);
            sc.edge_vals.resize(size, 0);
        }
        let mask = size - 1;
        for (k, b) in sc.boundary.iter().enumerate() {
            let c = sc.new_cells[k];
            let i = b.facet as usize;
            for (f, &[x, y]) in EDGE_OF_FACET[i].iter().enumerate() {
                if f == i {
                    continue;
                }
                // The two vertices of the facet other than the new point.
                let (a, e) = (b.v[x], b.v[y]);
                let key = (u64::from(a.min(e)) << 32) | u64::from(a.max(e));
                let mut h = (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 40) as usize & mask;
                loop {
                    let slot_key = sc.edge_keys[h];
                    if slot_key == u64::MAX {
                        sc.edge_keys[h] = key;
                        sc.edge_vals[h] = link(c, f);
                        break;
                    }
                    if slot_key == key {
                        let other = sc.edge_vals[h];
                        self.store.glue(c, f, link_cell(other), link_facet(other));
                        // Tombstone: keeps probe chains intact.
                        sc.edge_keys[h] = u64::MAX - 1;
                        break;
                    }
                    h = (h + 1) & mask;
                }
            }
        }
        // Reset the used part of the table for the next insertion.
        for slot in sc.edge_keys.iter_mut().take(size) {
            *slot = u64::MAX;
        }
        if let Some(&last) = sc.new_cells.last() {
            self.hint.set(last);
        }
    }

    fn locate_point(&self, q: &[f64; 3]) -> Location {
        match self.walk(q) {
            Walk::Ghost(c) => {
                let cell = self.cell(c);
                let k = cell.infinite_index().expect("ghost");
                let mut f = [0u32; 3];
                let mut m = 0;
                for (x, &v) in cell.v.iter().enumerate() {
                    if x != k {
                        f[m] = v;
                        m += 1;
                    }
                }
                Location::OutsideHull {
                    visible_facet: f.map(|v| self.input_of[v as usize]),
                }
            }
            Walk::Finite(c) => {
                let cell = self.cell(c);
                let zero: Vec<usize> = (0..4)
                    .filter(|&i| self.view().orient_replaced(cell, i, q) == Sign::Zero)
                    .collect();
                let others = |skip: &[usize]| -> Vec<u32> {
                    (0..4)
                        .filter(|i| !skip.contains(i))
                        .map(|i| self.input_of[cell.v[i] as usize])
                        .collect()
                };
                match zero.len() {
                    0 => Location::InCell(cell.v.map(|v| self.input_of[v as usize])),
                    1 => {
                        let f = others(&zero);
                        Location::OnFacet([f[0], f[1], f[2]])
                    }
                    2 => {
                        let e = others(&zero);
                        Location::OnEdge([e[0], e[1]])
                    }
                    _ => Location::OnVertex(others(&zero)[0]),
                }
            }
        }
    }
}

/// Read-only access to a triangulation's cells and vertex coordinates: the
/// geometric queries (walk, conflict tests), shareable between threads.
#[derive(Clone, Copy)]
pub(crate) struct View<'a> {
    cells: &'a [Cell],
    coords: &'a [[f64; 3]],
}

impl View<'_> {
    #[inline]
    pub(crate) fn pt(&self, v: u32) -> &[f64; 3] {
        &self.coords[v as usize]
    }

    #[inline]
    pub(crate) fn cell(&self, c: u32) -> &Cell {
        &self.cells[c as usize]
    }

    /// Orientation of cell `c` with vertex `i` replaced by `q`: positive when
    /// `q` is on the same side of facet `i` as the cell (for a ghost and `i`
    /// its infinite vertex: when `q` is outside the hull facet).
    #[inline]
    pub(crate) fn orient_replaced(&self, c: &Cell, i: usize, q: &[f64; 3]) -> Sign {
        let p = |k: usize| if k == i { q } else { self.pt(c.v[k]) };
        orient3d_raw(p(0), p(1), p(2), p(3))
    }

    /// Remembering stochastic visibility walk towards `q`.
    pub(crate) fn walk(&self, hint: u32, q: &[f64; 3], rng: &mut SplitMix64) -> Walk {
        let mut c = hint;
        if self
            .cells
            .get(c as usize)
            .is_none_or(|x| x.mark == store::FREE)
        {
            c = (0..self.cells.len() as u32)
                .find(|&x| self.cells[x as usize].mark != store::FREE)
                .expect("a triangulation has cells");
        }
        if let Some(k) = self.cell(c).infinite_index() {
            c = link_cell(self.cell(c).n[k]);
        }
        let mut previous = u32::MAX;
        let mut r = rng.next_u64();
        loop {
            let cell = *self.cell(c);
            if cell.is_ghost() {
                return Walk::Ghost(c);
            }
            let start = (r & 3) as usize;
            r = r.rotate_right(2);
            if r == 0 {
                r = rng.next_u64();
            }
            let mut moved = false;
            for k in 0..4 {
                let i = (start + k) & 3;
                let next = link_cell(cell.n[i]);
                if next == previous {
                    continue;
                }
                if self.orient_replaced(&cell, i, q) == Sign::Negative {
                    previous = c;
                    c = next;
                    moved = true;
                    break;
                }
            }
            if !moved {
                return Walk::Finite(c);
            }
        }
    }

    /// Is finite cell `c` in conflict with `q` (perturbed in-sphere)?
    #[inline]
    pub(crate) fn finite_conflict(&self, cell: &Cell, q: &[f64; 3]) -> bool {
        let v = cell.v.map(|x| self.pt(x));
        insphere_sos(v, q) == Sign::Positive
    }

    /// Is cell `c` (finite or ghost) in conflict with `q`?
    pub(crate) fn in_conflict(&self, c: u32, q: &[f64; 3]) -> bool {
        let cell = self.cell(c);
        match cell.infinite_index() {
            None => self.finite_conflict(cell, q),
            Some(k) => match self.orient_replaced(cell, k, q) {
                Sign::Positive => true,
                Sign::Negative => false,
                // In the hull facet's plane: the sphere of the ghost is the
                // limit of spheres through the facet, whose trace on the
                // plane is the facet's circumcircle, i.e. the trace of the
                // finite neighbour's sphere. The neighbour's perturbed test
                // restricted to the plane is the 2D perturbed test, so the
                // ghost and its neighbour are classified consistently.
                Sign::Zero => {
                    let inner = link_cell(cell.n[k]);
                    self.finite_conflict(self.cell(inner), q)
                }
            },
        }
    }
}

impl Triangulation for PureTriangulation {
    fn backend(&self) -> &'static str {
        "pure"
    }

    fn num_points(&self) -> usize {
        self.points.len()
    }

    fn insert(&mut self, p: DVec3) -> Result<Inserted, DelaunayError> {
        let index = self.points.len();
        if index >= MAX_POINTS {
            return Err(DelaunayError::TooManyPoints {
                count: index + 1,
                limit: MAX_POINTS,
            });
        }
        check_finite(&[p]).map_err(|e| match e {
            DelaunayError::NonFinite { axis, value, .. } => {
                DelaunayError::NonFinite { index, axis, value }
            }
            other => other,
        })?;
        let index = index as u32;
        self.points.push(p.to_array());
        let internal = self.coords.len() as u32;
        self.coords.push(p.to_array());
        self.input_of.push(index);
        let v = self.insert_vertex(internal);
        if v != internal {
            // A duplicate: the new internal id is in no cell, drop it.
            self.coords.pop();
            self.input_of.pop();
        }
        let vertex = self.input_of[v as usize];
        self.representative.push(vertex);
        Ok(Inserted { index, vertex })
    }

    fn locate(&self, q: DVec3) -> Result<Location, DelaunayError> {
        check_query(q)?;
        Ok(self.locate_point(&q.to_array()))
    }

    fn move_point(&mut self, index: u32, p: DVec3) -> Result<(), DelaunayError> {
        self.move_vertex(index, p)
    }

    fn snapshot(&self) -> Result<Tetrahedralization, DelaunayError> {
        Ok(self.snapshot_now())
    }
}

impl PureTriangulation {
    /// The snapshot (the pure back end cannot fail).
    fn snapshot_now(&self) -> Tetrahedralization {
        let n = self.store.cells.len();
        let mut index = vec![NO_NEIGHBOR; n];
        let mut tetrahedra = Vec::with_capacity(n);
        for c in 0..n as u32 {
            if self.store.is_live(c) && !self.cell(c).is_ghost() {
                index[c as usize] = tetrahedra.len() as u32;
                tetrahedra.push(self.cell(c).v.map(|v| self.input_of[v as usize]));
            }
        }
        let mut neighbors = Vec::with_capacity(tetrahedra.len());
        for c in 0..n as u32 {
            if index[c as usize] != NO_NEIGHBOR {
                neighbors.push(self.cell(c).n.map(|l| index[link_cell(l) as usize]));
            }
        }
        Tetrahedralization {
            points: self.points.iter().map(|p| DVec3::from_array(*p)).collect(),
            representative: self.representative.clone(),
            tetrahedra,
            neighbors,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(n: usize) -> Vec<DVec3> {
        let mut rng = SplitMix64(5);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        (0..n).map(|_| DVec3::new(u(), u(), u())).collect()
    }

    #[test]
    fn store_stays_within_48_bytes_per_tetrahedron() {
        let tri = PureTriangulation::new(&uniform(20_000)).unwrap();
        let bytes = tri.bytes_per_cell();
        assert!(bytes <= 48.0, "{bytes} bytes per cell");
        // Random points give about 6.7 tetrahedra per point.
        let per_point = tri.num_finite_cells() as f64 / 20_000.0;
        assert!((6.0..7.5).contains(&per_point), "{per_point}");
    }

    #[test]
    fn ghost_cells_close_the_hull() {
        let tri = PureTriangulation::new(&uniform(500)).unwrap();
        let mesh = tri.snapshot().unwrap();
        let ghosts = tri.store.live() - tri.num_finite_cells();
        assert_eq!(ghosts, mesh.hull_facets().len());
        // Every link is mutual.
        for c in 0..tri.store.cells.len() as u32 {
            if !tri.store.is_live(c) {
                continue;
            }
            for (i, &l) in tri.cell(c).n.iter().enumerate() {
                let back = tri.cell(link_cell(l)).n[link_facet(l)];
                assert_eq!(back, link(c, i));
            }
        }
    }

    #[test]
    fn build_is_reproducible() {
        let pts = uniform(2_000);
        let a = PureTriangulation::new(&pts).unwrap().snapshot().unwrap();
        let b = PureTriangulation::new(&pts).unwrap().snapshot().unwrap();
        assert_eq!(a.tetrahedra, b.tetrahedra);
        assert_eq!(a.neighbors, b.neighbors);
    }
}
