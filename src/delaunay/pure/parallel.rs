//! Parallel bulk insertion for the pure back end (rayon).
//!
//! Why this scheme (batched insertion with reservations, after Blelloch et
//! al., "Parallelism in randomized incremental algorithms", 2016): the
//! expensive part of an insertion — walking to the point and finding its
//! conflict region with in-sphere tests — only *reads* the triangulation,
//! so it runs for many points at once; the cheap part — replacing the
//! region by the star of the point — is applied afterwards, one point at a
//! time, for the points whose regions do not interfere.
//!
//! Correctness: two points interfere when the region or the ring (the
//! outside cells across the region's boundary) of one meets the region or
//! ring of the other. If they do not, inserting one leaves the other's
//! conflict region unchanged: the new cells of the first fill the volume of
//! its region, which touches no cell of the second's region, so none of them
//! can join the second's (connected) region, and the second's ring cells keep
//! their links towards it. After the parallel planning, lanes reserve their
//! cells greedily in lane order; a lane that finds a cell taken retries its
//! point in the next batch. The Delaunay tetrahedralisation with symbolic perturbation is
//! unique, so the result is identical to the sequential build.
//!
//! Measured on the 2-core development machine this path is *slower* than the
//! sequential one (planning far-apart points defeats the cache locality that
//! the Hilbert order gives the sequential build, and the star building stays
//! sequential), so it is not the default; it is kept for machines with more
//! cores and compared in `benches/delaunay.rs`.
//!
//! Lanes: each BRIO round is cut into contiguous pieces of its Hilbert order,
//! one per lane, so a batch takes points far apart (few conflicts) while
//! each lane walks a short distance from its previous insertion.

use super::store::{link_cell, Cell, FREE};
use super::{Boundary, PureTriangulation, Scratch, View, Walk};
use rayon::prelude::*;

/// Points inserted sequentially before batches start: below this the
/// triangulation is too small for far-apart points to be independent.
const SEQUENTIAL_PREFIX: usize = 8_192;

/// Lanes per worker thread: enough to balance the threads; more lanes
/// mean more scattered memory access.
const LANES_PER_THREAD: usize = 8;

/// A set of cell ids local to one planning lane (open addressing, cleared
/// by the slots it used), so planning needs no shared marks.
#[derive(Debug, Default)]
struct CellSet {
    keys: Vec<u32>,
    used: Vec<usize>,
}

impl CellSet {
    const EMPTY: u32 = u32::MAX;

    fn clear(&mut self) {
        for &i in &self.used {
            self.keys[i] = Self::EMPTY;
        }
        self.used.clear();
    }

    fn contains(&self, c: u32) -> bool {
        if self.keys.is_empty() {
            return false;
        }
        let mask = self.keys.len() - 1;
        let mut h = (c.wrapping_mul(0x9E37_79B9) >> 7) as usize & mask;
        loop {
            match self.keys[h] {
                k if k == c => return true,
                Self::EMPTY => return false,
                _ => h = (h + 1) & mask,
            }
        }
    }

    /// Insert `c`; false if it was already there.
    fn insert(&mut self, c: u32) -> bool {
        if self.keys.is_empty() || 2 * (self.used.len() + 1) > self.keys.len() {
            self.grow();
        }
        let mask = self.keys.len() - 1;
        let mut h = (c.wrapping_mul(0x9E37_79B9) >> 7) as usize & mask;
        loop {
            let k = self.keys[h];
            if k == c {
                return false;
            }
            if k == Self::EMPTY {
                self.keys[h] = c;
                self.used.push(h);
                return true;
            }
            h = (h + 1) & mask;
        }
    }

    fn grow(&mut self) {
        let old: Vec<u32> = self.used.iter().map(|&i| self.keys[i]).collect();
        let size = (self.keys.len() * 2).max(256);
        self.keys = vec![Self::EMPTY; size];
        self.used.clear();
        for c in old {
            self.insert(c);
        }
    }
}

/// One lane: a slice of a round's points, its walk state and its plan.
#[derive(Debug, Default)]
struct Lane {
    /// Next internal point id of this lane, and the end of its slice.
    next: u32,
    end: u32,
    hint: u32,
    rng: u64,
    /// Region, boundary and star-building buffers of the planned point.
    scratch: Scratch,
    /// The ring: outside cells across the region's boundary.
    ring: Vec<u32>,
    seen: CellSet,
    outside: CellSet,
    /// Plan state for the current batch.
    planned: bool,
    duplicate: bool,
    won: bool,
}

impl View<'_> {
    /// Plan the insertion of internal point `p` from `hint`: fills the
    /// lane's region, boundary and ring; returns false when `p` equals an
    /// existing vertex.
    fn plan(&self, lane: &mut Lane, p: u32) -> bool {
        let q = *self.pt(p);
        let mut rng = super::SplitMix64(lane.rng);
        let walk = self.walk(lane.hint, &q, &mut rng);
        lane.rng = rng.0;
        let start = match walk {
            Walk::Ghost(c) => c,
            Walk::Finite(c) => {
                if self.cell(c).v.iter().any(|&v| self.pt(v) == &q) {
                    return false;
                }
                c
            }
        };
        let sc = &mut lane.scratch;
        sc.stack.clear();
        sc.region.clear();
        sc.boundary.clear();
        lane.ring.clear();
        lane.seen.clear();
        lane.outside.clear();
        lane.seen.insert(start);
        sc.stack.push(start);
        while let Some(c) = sc.stack.pop() {
            sc.region.push(c);
            let cell: Cell = *self.cell(c);
            for i in 0..4 {
                let l = cell.n[i];
                let d = link_cell(l);
                if lane.seen.contains(d) {
                    // In the region: an interior facet.
                    continue;
                }
                if !lane.outside.contains(d) {
                    if self.in_conflict(d, &q) {
                        lane.seen.insert(d);
                        sc.stack.push(d);
                        continue;
                    }
                    lane.outside.insert(d);
                    lane.ring.push(d);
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
        true
    }
}

impl PureTriangulation {
    /// Build with rayon: the first points sequentially, the rest in batches
    /// of far-apart points whose conflict regions are found in parallel.
    /// The result is identical to [`PureTriangulation::new`].
    ///
    /// ```
    /// use terrane::delaunay::{pure::PureTriangulation, DVec3, Triangulation};
    /// let pts: Vec<DVec3> = (0..20_000)
    ///     .map(|i| DVec3::new((i % 97) as f64 * 1.01, (i % 89) as f64 * 0.97, (i % 83) as f64 + (i as f64) * 1e-4))
    ///     .collect();
    /// let par = PureTriangulation::new_parallel(&pts).unwrap().snapshot().unwrap();
    /// let seq = PureTriangulation::new(&pts).unwrap().snapshot().unwrap();
    /// assert_eq!(par.canonical_cells(), seq.canonical_cells());
    /// ```
    pub fn new_parallel(points: &[glam::DVec3]) -> Result<PureTriangulation, super::DelaunayError> {
        let (mut tri, rounds) = PureTriangulation::prepare(points)?;
        let n = tri.coords.len();
        let prefix = SEQUENTIAL_PREFIX.min(n);
        for p in 0..prefix as u32 {
            tri.insert_vertex(p);
        }
        let threads = rayon::current_num_threads();
        if prefix == n || threads < 2 {
            for p in prefix as u32..n as u32 {
                tri.insert_vertex(p);
            }
            return Ok(tri);
        }
        let lanes_n = threads * LANES_PER_THREAD;
        let mut lanes: Vec<Lane> = (0..lanes_n)
            .map(|k| Lane {
                rng: super::SEED ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15),
                ..Lane::default()
            })
            .collect();
        let mut reserve: Vec<u32> = Vec::new();
        let mut batch = 0u32;
        let mut round_start = prefix;
        for &round_end in &rounds {
            if round_end <= round_start {
                continue;
            }
            let len = round_end - round_start;
            for (k, lane) in lanes.iter_mut().enumerate() {
                lane.next = (round_start + len * k / lanes_n) as u32;
                lane.end = (round_start + len * (k + 1) / lanes_n) as u32;
                lane.hint = tri.hint.get();
            }
            round_start = round_end;
            tri.insert_batches(&mut lanes, &mut reserve, &mut batch);
        }
        Ok(tri)
    }

    /// Insert every lane's remaining points, batch after batch.
    fn insert_batches(&mut self, lanes: &mut [Lane], reserve: &mut Vec<u32>, batch: &mut u32) {
        loop {
            if reserve.len() < self.store.cells.len() {
                reserve.resize(self.store.cells.len(), 0);
            }
            let fallback = self.hint.get();
            let view = self.view();
            // Plan every lane's point in parallel (read-only).
            let any = lanes
                .par_iter_mut()
                .map(|lane| {
                    lane.planned = lane.next < lane.end;
                    if lane.planned {
                        if view.cells[lane.hint as usize].mark == FREE {
                            lane.hint = fallback;
                        }
                        lane.duplicate = !view.plan(lane, lane.next);
                    }
                    lane.planned
                })
                .reduce(|| false, |a, b| a || b);
            if !any {
                return;
            }
            // Reserve greedily in lane order: a lane wins when none of its
            // cells is taken by an earlier winner of this batch. Stamps with
            // the batch number mean nothing has to be released.
            *batch += 1;
            for lane in lanes.iter_mut() {
                lane.won = lane.planned
                    && (lane.duplicate
                        || lane
                            .scratch
                            .region
                            .iter()
                            .chain(&lane.ring)
                            .all(|&c| reserve[c as usize] != *batch));
                if lane.won && !lane.duplicate {
                    for &c in lane.scratch.region.iter().chain(&lane.ring) {
                        reserve[c as usize] = *batch;
                    }
                }
            }
            // Apply the winners; their regions and rings are disjoint.
            for lane in lanes.iter_mut().filter(|l| l.won) {
                if !lane.duplicate {
                    self.build_star(&mut lane.scratch);
                    lane.hint = self.hint.get();
                }
                lane.next += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delaunay::pure::order::SplitMix64;
    use crate::delaunay::Triangulation;
    use glam::DVec3;

    #[test]
    fn cell_set_inserts_once_and_clears() {
        let mut s = CellSet::default();
        for c in 0..1_000 {
            assert!(s.insert(c * 7));
        }
        for c in 0..1_000 {
            assert!(!s.insert(c * 7));
        }
        s.clear();
        assert!(s.insert(0));
    }

    #[test]
    fn parallel_build_equals_sequential() {
        let mut rng = SplitMix64(77);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let pts: Vec<DVec3> = (0..60_000).map(|_| DVec3::new(u(), u(), u())).collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        let par = pool.install(|| PureTriangulation::new_parallel(&pts).unwrap());
        let seq = PureTriangulation::new(&pts).unwrap();
        let (a, b) = (par.snapshot().unwrap(), seq.snapshot().unwrap());
        a.check_delaunay().unwrap();
        assert_eq!(a.canonical_cells(), b.canonical_cells());
        assert_eq!(a.canonical_hull(), b.canonical_hull());
    }
}
