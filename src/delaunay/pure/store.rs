//! Compact cell store: four vertex ids and four neighbour links per
//! tetrahedron (32 bytes), a 4-byte mark, and a free list.
//!
//! A neighbour link packs the neighbour cell and the index of the shared
//! facet *in the neighbour* (`cell << 2 | facet`), so crossing a facet and
//! coming back costs no search. The convex hull is closed by *ghost* cells
//! holding the [`INFINITE`] vertex, so every finite facet has two cells and
//! insertion outside the hull is the same cavity algorithm as inside.

/// The vertex at infinity shared by all ghost cells.
pub const INFINITE: u32 = u32::MAX;

/// Mark of a cell on the free list.
pub const FREE: u32 = u32::MAX;

/// Pack a neighbour link.
#[inline]
pub fn link(cell: u32, facet: usize) -> u32 {
    (cell << 2) | facet as u32
}

/// The cell of a link.
#[inline]
pub fn link_cell(l: u32) -> u32 {
    l >> 2
}

/// The facet (in the linked cell) of a link.
#[inline]
pub fn link_facet(l: u32) -> usize {
    (l & 3) as usize
}

/// One tetrahedron: vertices, neighbour links (facet `i` opposite `v[i]`)
/// and its mark, 36 bytes.
///
/// Why the mark lives in the cell: the conflict search reads a neighbour's
/// mark and then its vertices; in one struct that is one cache line, not
/// two, which matters once the store outgrows the caches (10^6 points).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(C)]
pub struct Cell {
    /// Vertex ids (internal ids, or [`INFINITE`]).
    pub v: [u32; 4],
    /// Neighbour links.
    pub n: [u32; 4],
    /// [`FREE`], or a stamp of the last insertion that classified the cell.
    pub mark: u32,
}

impl Cell {
    /// Index of the infinite vertex, if this is a ghost cell.
    #[inline]
    pub fn infinite_index(&self) -> Option<usize> {
        self.v.iter().position(|&x| x == INFINITE)
    }

    /// True for a ghost cell.
    #[inline]
    pub fn is_ghost(&self) -> bool {
        self.v.contains(&INFINITE)
    }
}

/// The cells and the free list.
#[derive(Clone, Debug, Default)]
pub struct CellStore {
    /// All cell slots, live or free.
    pub cells: Vec<Cell>,
    /// Free slots.
    pub free: Vec<u32>,
}

impl CellStore {
    /// A store with room for `n` cells.
    pub fn with_capacity(n: usize) -> CellStore {
        CellStore {
            cells: Vec::with_capacity(n),
            free: Vec::new(),
        }
    }

    /// A slot for a new cell (reusing a free one first).
    #[inline]
    pub fn alloc(&mut self) -> u32 {
        if let Some(c) = self.free.pop() {
            self.cells[c as usize].mark = 0;
            c
        } else {
            self.cells.push(Cell::default());
            (self.cells.len() - 1) as u32
        }
    }

    /// Return a slot to the free list.
    #[inline]
    pub fn release(&mut self, c: u32) {
        self.cells[c as usize].mark = FREE;
        self.free.push(c);
    }

    /// Number of live cells (finite and ghost).
    pub fn live(&self) -> usize {
        self.cells.len() - self.free.len()
    }

    /// True when slot `c` holds a live cell.
    #[inline]
    pub fn is_live(&self, c: u32) -> bool {
        self.cells[c as usize].mark != FREE
    }

    /// Set both sides of an adjacency.
    #[inline]
    pub fn glue(&mut self, a: u32, fa: usize, b: u32, fb: usize) {
        self.cells[a as usize].n[fa] = link(b, fb);
        self.cells[b as usize].n[fb] = link(a, fa);
    }

    /// Bytes used per live cell (cells and free list; excludes the
    /// point coordinates).
    pub fn bytes_per_cell(&self) -> f64 {
        let bytes = self.cells.capacity() * std::mem::size_of::<Cell>() + self.free.capacity() * 4;
        bytes as f64 / self.live().max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_round_trip_and_cells_are_36_bytes() {
        let l = link(123_456, 3);
        assert_eq!(link_cell(l), 123_456);
        assert_eq!(link_facet(l), 3);
        assert_eq!(std::mem::size_of::<Cell>(), 36);
    }

    #[test]
    fn released_slots_are_reused() {
        let mut s = CellStore::with_capacity(4);
        let a = s.alloc();
        let b = s.alloc();
        s.release(a);
        assert!(!s.is_live(a));
        assert_eq!(s.alloc(), a);
        assert!(s.is_live(b));
        assert_eq!(s.live(), 2);
    }
}
