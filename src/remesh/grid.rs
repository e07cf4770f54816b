//! A uniform hash grid of axis-aligned boxes with exact insertion and
//! removal, for the remeshing guard's live triangles.
//!
//! The guard changes the boxes of a few triangles with every operation
//! (millions of changes per remeshing) and asks for the triangles near a
//! small box as often. An R*-tree answers the queries well but removes an
//! entry slowly (a drain with a selection walks the tree); a grid of cells
//! about the size of a triangle removes one in a few `swap_remove`s. Boxes
//! covering more than [`BoxGrid::MAX_CELLS`] cells (the large raw triangles
//! of a box side before they are split) are kept in one list that every
//! query scans instead of in thousands of cells.

use glam::DVec3;
use rustc_hash::FxHashMap;

/// An axis-aligned box: its lower and upper corners.
pub type Bounds = (DVec3, DVec3);

/// Boxes by id, found by the cells of a uniform grid they overlap.
///
/// ```
/// use glam::DVec3;
/// use terrane::remesh::grid::BoxGrid;
/// let mut g = BoxGrid::new(1.0);
/// g.set(7, Some((DVec3::ZERO, DVec3::splat(0.5))));
/// g.set(8, Some((DVec3::splat(3.0), DVec3::splat(3.5))));
/// let mut near = Vec::new();
/// g.query((DVec3::splat(0.4), DVec3::splat(0.6)), &mut near);
/// assert_eq!(near, [7]);
/// g.set(7, None);
/// g.query((DVec3::splat(0.4), DVec3::splat(0.6)), &mut near);
/// assert!(near.is_empty());
/// ```
#[derive(Clone, Debug, Default)]
pub struct BoxGrid {
    cell: f64,
    cells: FxHashMap<[i64; 3], Vec<u32>>,
    /// Ids of the boxes too large for the cells.
    large: Vec<u32>,
    boxes: Vec<Option<Bounds>>,
}

impl BoxGrid {
    /// Cells a box may cover before it goes to the list of large ones.
    pub const MAX_CELLS: i64 = 512;

    /// An empty grid of cubic cells of side `cell` (a positive length;
    /// anything else is taken as 1).
    pub fn new(cell: f64) -> BoxGrid {
        BoxGrid {
            cell: if cell.is_finite() && cell > 0.0 {
                cell
            } else {
                1.0
            },
            ..BoxGrid::default()
        }
    }

    /// The side of the cells.
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// The box of `id`, if it has one.
    pub fn get(&self, id: u32) -> Option<Bounds> {
        self.boxes.get(id as usize).copied().flatten()
    }

    fn range(&self, (lo, hi): Bounds) -> ([i64; 3], [i64; 3]) {
        let c = |x: f64| (x / self.cell).floor() as i64;
        ([c(lo.x), c(lo.y), c(lo.z)], [c(hi.x), c(hi.y), c(hi.z)])
    }

    fn cells_of(&self, b: Bounds) -> Option<impl Iterator<Item = [i64; 3]>> {
        let (l, h) = self.range(b);
        // Saturating: a box far larger than the cells (or unbounded, whose
        // cell indices saturate) must count as large, not overflow.
        let n = (0..3).fold(1i64, |n, k| {
            n.saturating_mul(h[k].saturating_sub(l[k]).saturating_add(1).max(1))
        });
        (n <= Self::MAX_CELLS).then(move || {
            (l[0]..=h[0]).flat_map(move |i| {
                (l[1]..=h[1]).flat_map(move |j| (l[2]..=h[2]).map(move |k| [i, j, k]))
            })
        })
    }

    /// Sets the box of `id` (`None` removes it).
    pub fn set(&mut self, id: u32, b: Option<Bounds>) {
        let i = id as usize;
        if self.boxes.len() <= i {
            self.boxes.resize(i + 1, None);
        }
        if self.boxes[i] == b {
            return;
        }
        if let Some(old) = self.boxes[i] {
            match self.cells_of(old) {
                Some(cells) => {
                    let cells: Vec<[i64; 3]> = cells.collect();
                    for c in cells {
                        if let Some(list) = self.cells.get_mut(&c) {
                            if let Some(k) = list.iter().position(|&x| x == id) {
                                list.swap_remove(k);
                            }
                            if list.is_empty() {
                                self.cells.remove(&c);
                            }
                        }
                    }
                }
                None => {
                    if let Some(k) = self.large.iter().position(|&x| x == id) {
                        self.large.swap_remove(k);
                    }
                }
            }
        }
        if let Some(new) = b {
            match self.cells_of(new) {
                Some(cells) => {
                    let cells: Vec<[i64; 3]> = cells.collect();
                    for c in cells {
                        self.cells.entry(c).or_default().push(id);
                    }
                }
                None => self.large.push(id),
            }
        }
        self.boxes[i] = b;
    }

    /// Ids of the boxes overlapping `b` (closed boxes: touching counts),
    /// each once, in increasing order, into `out` (cleared first).
    pub fn query(&self, b: Bounds, out: &mut Vec<u32>) {
        out.clear();
        let overlaps = |id: u32| {
            self.boxes[id as usize]
                .is_some_and(|(lo, hi)| !(lo.cmpgt(b.1).any() || hi.cmplt(b.0).any()))
        };
        match self.cells_of(b) {
            Some(cells) => {
                for c in cells {
                    if let Some(list) = self.cells.get(&c) {
                        out.extend(list.iter().copied().filter(|&id| overlaps(id)));
                    }
                }
            }
            // A query this large (rare: the guard asks about one
            // operation's triangles) scans every box.
            None => out.extend(
                (0..self.boxes.len() as u32)
                    .filter(|&id| overlaps(id) && !self.large.contains(&id)),
            ),
        }
        out.extend(self.large.iter().copied().filter(|&id| overlaps(id)));
        out.sort_unstable();
        out.dedup();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Queries agree with a scan of every box, through inserts, moves and
    /// removals of small and large boxes.
    #[test]
    fn queries_find_exactly_the_overlapping_boxes() {
        let mut g = BoxGrid::new(1.0);
        let mut truth: Vec<Option<Bounds>> = vec![None; 60];
        // A reproducible sequence of boxes: small ones, and a few covering
        // far more than MAX_CELLS cells.
        let mut x = 12345u64;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut saw_large = false;
        for step in 0..2000 {
            let id = (next() * 60.0) as u32;
            let b = if step % 7 == 0 {
                None
            } else {
                let lo = DVec3::new(next(), next(), next()) * 20.0 - 10.0;
                let size = if step % 13 == 0 { 12.0 } else { 1.5 };
                Some((lo, lo + DVec3::new(next(), next(), next()) * size))
            };
            g.set(id, b);
            truth[id as usize] = b;
            let q0 = DVec3::new(next(), next(), next()) * 20.0 - 10.0;
            let q = (q0, q0 + DVec3::splat(next() * 2.0));
            let mut got = Vec::new();
            g.query(q, &mut got);
            let want: Vec<u32> = (0..60)
                .filter(|&i| {
                    truth[i as usize]
                        .is_some_and(|(lo, hi)| !(lo.cmpgt(q.1).any() || hi.cmplt(q.0).any()))
                })
                .collect();
            assert_eq!(got, want, "step {step}");
            saw_large |= !g.large.is_empty();
        }
        assert!(saw_large, "no large box was exercised");
    }

    /// Boxes and queries spanning more cells than an `i64` counts (tiny
    /// cells, unbounded sides) are large, not an overflow.
    #[test]
    fn boxes_beyond_the_cell_count_are_large() {
        let mut g = BoxGrid::new(1e-300);
        let big = (DVec3::splat(-1e10), DVec3::splat(1e10));
        g.set(1, Some(big));
        g.set(2, Some((DVec3::splat(f64::NEG_INFINITY), DVec3::ZERO)));
        assert_eq!(g.large, [1, 2]);
        let mut out = Vec::new();
        g.query((DVec3::splat(5.0), DVec3::splat(f64::INFINITY)), &mut out);
        assert_eq!(out, [1]);
        g.set(1, None);
        g.query(big, &mut out);
        assert_eq!(out, [2]);
    }
}
