//! Moving a vertex: removal by re-triangulating its star, then insertion.
//!
//! Removal of a vertex `w` (Devillers 2002 fills the hole by flips; here it
//! is filled from a small triangulation of the hole's vertices, which needs
//! only the insertion kernel):
//!
//! 1. the star of `w` (every cell holding it, ghosts included) is the hole;
//!    its boundary facets are the facets opposite `w`, each glued to a cell
//!    that stays;
//! 2. the Delaunay tetrahedralisation of the link vertices (the finite
//!    vertices of the boundary) is built with the same exact, symbolically
//!    perturbed predicates. Every cell of the new triangulation inside the
//!    hole has its vertices in the link and an empty (perturbed) sphere with
//!    respect to all remaining points, hence with respect to the link: it is
//!    a cell of the link's triangulation. The perturbation depends on the
//!    coordinates only (the lexicographically largest point carries the
//!    largest perturbation), so both triangulations break ties alike;
//! 3. the cells of the link's triangulation inside the hole are found
//!    combinatorially: each boundary facet, oriented as seen from the star,
//!    names one cell of the link's triangulation; a flood fill from those
//!    cells that never crosses a boundary facet collects the rest (ghost
//!    cells included, so a vertex on the hull is removed the same way);
//! 4. the collected cells replace the star, glued to the cells outside
//!    across the boundary facets.
//!
//! Every step is checked (each boundary facet met exactly once, from the
//! inside); when a check fails, or the link spans no volume (a hull vertex
//! above a flat hull), the whole triangulation is rebuilt from the
//! remaining points instead: slower, never wrong.

use super::store::{link, link_cell, link_facet, Cell, INFINITE};
use super::{PureTriangulation, Walk};
use crate::delaunay::{DelaunayError, Location};
use glam::DVec3;
use std::collections::HashMap;

/// Parity of the permutation that sorts three distinct values.
fn parity3(t: [u32; 3]) -> bool {
    let mut odd = false;
    let [a, b, c] = t;
    if a > b {
        odd = !odd;
    }
    if a > c {
        odd = !odd;
    }
    if b > c {
        odd = !odd;
    }
    odd
}

/// Facet `i` of `v` as its sorted vertex triple and an orientation bit:
/// two cells sharing a facet give it opposite bits, two cells on the same
/// side of it the same bit.
fn oriented_facet(v: [u32; 4], i: usize) -> ([u32; 3], bool) {
    let mut t = [0u32; 3];
    let mut m = 0;
    for (k, &x) in v.iter().enumerate() {
        if k != i {
            t[m] = x;
            m += 1;
        }
    }
    let bit = parity3(t) ^ (i % 2 == 1);
    t.sort_unstable();
    (t, bit)
}

/// A facet of the hole: the cell outside it (link) and the facet's
/// orientation as seen from inside.
#[derive(Clone, Copy)]
struct HoleFacet {
    outside: u32,
    bit: bool,
    matched: bool,
}

impl PureTriangulation {
    /// Move the vertex of input point `index` to `p`, keeping its index:
    /// the triangulation afterwards is the Delaunay tetrahedralisation of
    /// the moved point set (the same as a fresh build).
    pub(super) fn move_vertex(&mut self, index: u32, p: DVec3) -> Result<(), DelaunayError> {
        let cannot = |reason: &'static str| DelaunayError::CannotMove { index, reason };
        crate::delaunay::input::check_movable(&self.representative, index, p)?;
        let i = index as usize;
        let q = p.to_array();
        if q == self.points[i] {
            return Ok(());
        }
        if let Location::OnVertex(_) = self.locate_point(&q) {
            return Err(cannot("another point lies at the new position"));
        }
        let w = self
            .input_of
            .iter()
            .position(|&x| x == index)
            .expect("every vertex has an internal id") as u32;
        if !self.remove_local(w) {
            return self.rebuild_moved(i, q);
        }
        self.coords[w as usize] = q;
        self.points[i] = q;
        let v = self.insert_vertex(w);
        debug_assert_eq!(v, w);
        Ok(())
    }

    /// Remove internal vertex `w` by filling its star from the link's
    /// triangulation. `false` (nothing changed) when that cannot be done.
    fn remove_local(&mut self, w: u32) -> bool {
        let q = *self.pt(w);
        let Walk::Finite(start) = self.walk(&q) else {
            return false;
        };
        if !self.cell(start).v.contains(&w) {
            return false;
        }
        // 1. The star and its boundary.
        let mut star = vec![start];
        let mut seen = std::collections::HashSet::from([start]);
        let mut hole: HashMap<[u32; 3], HoleFacet> = HashMap::new();
        let mut k = 0;
        while k < star.len() {
            let c = star[k];
            k += 1;
            let cell = *self.cell(c);
            let iw = cell.v.iter().position(|&x| x == w).expect("star cell");
            let (key, bit) = oriented_facet(cell.v, iw);
            hole.insert(
                key,
                HoleFacet {
                    outside: cell.n[iw],
                    bit,
                    matched: false,
                },
            );
            for f in 0..4 {
                if f != iw {
                    let d = link_cell(cell.n[f]);
                    if seen.insert(d) {
                        star.push(d);
                    }
                }
            }
        }
        let mut link_vertices: Vec<u32> = hole
            .keys()
            .flatten()
            .copied()
            .filter(|&x| x != INFINITE)
            .collect();
        link_vertices.sort_unstable();
        link_vertices.dedup();
        if link_vertices.len() < 4 {
            return false;
        }
        // 2. The link's triangulation.
        let pts: Vec<DVec3> = link_vertices
            .iter()
            .map(|&x| DVec3::from_array(*self.pt(x)))
            .collect();
        let Ok(small) = PureTriangulation::new(&pts) else {
            return false;
        };
        let to_big = |x: u32| {
            if x == INFINITE {
                INFINITE
            } else {
                link_vertices[small.input_of[x as usize] as usize]
            }
        };
        // 3. Cells inside the hole: seeds from the boundary facets, then a
        // flood fill that stops at them.
        let live: Vec<u32> = (0..small.store.cells.len() as u32)
            .filter(|&c| small.store.is_live(c))
            .collect();
        let mut boundary_of: HashMap<(u32, usize), [u32; 3]> = HashMap::new();
        let mut inside: Vec<u32> = Vec::new();
        let mut chosen: HashMap<u32, usize> = HashMap::new();
        for &c in &live {
            let v = small.cell(c).v.map(to_big);
            for f in 0..4 {
                let (key, bit) = oriented_facet(v, f);
                if let Some(h) = hole.get_mut(&key) {
                    if h.bit == bit {
                        if h.matched {
                            return false;
                        }
                        h.matched = true;
                        boundary_of.insert((c, f), key);
                        if let std::collections::hash_map::Entry::Vacant(e) = chosen.entry(c) {
                            e.insert(inside.len());
                            inside.push(c);
                        }
                    }
                }
            }
        }
        if hole.values().any(|h| !h.matched) {
            return false;
        }
        let mut k = 0;
        while k < inside.len() {
            let c = inside[k];
            k += 1;
            for f in 0..4 {
                if boundary_of.contains_key(&(c, f)) {
                    continue;
                }
                let d = link_cell(small.cell(c).n[f]);
                // Crossing a hole facet from the inside cannot happen
                // unless the fill leaked; refuse rather than guess.
                let (key, _) = oriented_facet(small.cell(c).v.map(to_big), f);
                if hole.contains_key(&key) {
                    return false;
                }
                if let std::collections::hash_map::Entry::Vacant(e) = chosen.entry(d) {
                    e.insert(inside.len());
                    inside.push(d);
                }
            }
        }
        // 4. Replace the star.
        let mut slot = Vec::with_capacity(inside.len());
        for k in 0..inside.len() {
            let s = if k < star.len() {
                star[k]
            } else {
                self.store.alloc()
            };
            slot.push(s);
        }
        for (k, &c) in inside.iter().enumerate() {
            self.store.cells[slot[k] as usize] = Cell {
                v: small.cell(c).v.map(to_big),
                n: [0; 4],
                mark: 0,
            };
        }
        for (k, &c) in inside.iter().enumerate() {
            for f in 0..4 {
                if let Some(key) = boundary_of.get(&(c, f)) {
                    let out = hole[key].outside;
                    self.store.glue(slot[k], f, link_cell(out), link_facet(out));
                } else {
                    let l = small.cell(c).n[f];
                    let d = chosen[&link_cell(l)];
                    self.store.cells[slot[k] as usize].n[f] = link(slot[d], link_facet(l));
                }
            }
        }
        for &c in star.iter().skip(inside.len()) {
            self.store.release(c);
        }
        self.hint.set(slot[0]);
        true
    }

    /// The fallback: rebuild from every vertex with point `i` at `q`.
    fn rebuild_moved(&mut self, i: usize, q: [f64; 3]) -> Result<(), DelaunayError> {
        let live: Vec<u32> = (0..self.points.len() as u32)
            .filter(|&k| self.representative[k as usize] == k)
            .collect();
        let pts: Vec<DVec3> = live
            .iter()
            .map(|&k| {
                if k as usize == i {
                    DVec3::from_array(q)
                } else {
                    DVec3::from_array(self.points[k as usize])
                }
            })
            .collect();
        let mut fresh = PureTriangulation::new(&pts)?;
        for x in &mut fresh.input_of {
            *x = live[*x as usize];
        }
        fresh.points = std::mem::take(&mut self.points);
        fresh.points[i] = q;
        fresh.representative = std::mem::take(&mut self.representative);
        *self = fresh;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::order::SplitMix64;
    use crate::delaunay::{pure::PureTriangulation, DVec3, Tetrahedralization, Triangulation};

    fn sorted_cells(m: &Tetrahedralization) -> Vec<[u32; 4]> {
        let mut c: Vec<[u32; 4]> = m
            .tetrahedra
            .iter()
            .map(|t| {
                let mut t = *t;
                t.sort_unstable();
                t
            })
            .collect();
        c.sort_unstable();
        c
    }

    /// After each move the triangulation equals a fresh build of the moved
    /// points (the independent answer), cell for cell, and passes the exact
    /// checks.
    fn check_moves(mut pts: Vec<DVec3>, moves: &[(u32, DVec3)]) {
        let mut tri = PureTriangulation::new(&pts).unwrap();
        for &(i, p) in moves {
            tri.move_vertex(i, p).unwrap();
            pts[i as usize] = p;
            let got = tri.snapshot().unwrap();
            got.check_delaunay().unwrap();
            let want = PureTriangulation::new(&pts).unwrap().snapshot().unwrap();
            assert_eq!(sorted_cells(&got), sorted_cells(&want), "after moving {i}");
            assert_eq!(got.points, want.points);
        }
    }

    #[test]
    fn moves_in_random_points_equal_a_rebuild() {
        let mut rng = SplitMix64(9);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let pts: Vec<DVec3> = (0..300).map(|_| DVec3::new(u(), u(), u())).collect();
        let moves: Vec<(u32, DVec3)> = (0..60)
            .map(|_| {
                let i = (u() * 300.0) as u32;
                // Some moves go outside the hull, some come back in.
                (i, DVec3::new(u() * 1.4 - 0.2, u(), u() * 1.2 - 0.1))
            })
            .collect();
        check_moves(pts, &moves);
    }

    #[test]
    fn removal_is_local_for_interior_and_hull_vertices() {
        // The fallback rebuild would also pass the move tests: check that
        // the star fill itself works, against a build without the point.
        let mut rng = SplitMix64(3);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let pts: Vec<DVec3> = (0..200).map(|_| DVec3::new(u(), u(), u())).collect();
        let mut tri = PureTriangulation::new(&pts).unwrap();
        let hull: Vec<u32> = tri
            .snapshot()
            .unwrap()
            .hull_facets()
            .iter()
            .flat_map(|f| f.to_vec())
            .collect();
        let interior: Vec<u32> = (0..200).filter(|i| !hull.contains(i)).collect();
        let gone = [interior[0], interior[40], hull[0], hull[7]];
        assert_ne!(hull[0], hull[7]);
        for input in gone {
            let w = tri.input_of.iter().position(|&x| x == input).unwrap() as u32;
            assert!(tri.remove_local(w), "local removal of {input}");
        }
        let kept: Vec<u32> = (0..200).filter(|i| !gone.contains(i)).collect();
        let rest: Vec<DVec3> = kept.iter().map(|&i| pts[i as usize]).collect();
        let want = PureTriangulation::new(&rest).unwrap().snapshot().unwrap();
        let mut want: Vec<[u32; 4]> = want
            .tetrahedra
            .iter()
            .map(|t| {
                let mut t = t.map(|v| kept[v as usize]);
                t.sort_unstable();
                t
            })
            .collect();
        want.sort_unstable();
        assert_eq!(sorted_cells(&tri.snapshot().unwrap()), want);
    }

    #[test]
    fn moves_on_a_lattice_equal_a_rebuild() {
        // Co-spherical and co-planar everywhere: the perturbation decides.
        let mut pts = Vec::new();
        for i in 0..5 {
            for j in 0..5 {
                for k in 0..4 {
                    pts.push(DVec3::new(i as f64, j as f64, k as f64));
                }
            }
        }
        let moves = [
            // Point i·20 + j·4 + k sits at (i, j, k).
            (31, DVec3::new(1.5, 2.5, 1.5)), // a top-face vertex into a cube centre
            (0, DVec3::new(-1.0, 0.0, 0.0)), // a hull corner further out
            (45, DVec3::new(2.0, 2.0, 4.0)), // an interior vertex above the top face
            (45, DVec3::new(2.0, 1.0, 1.0)), // and back to its lattice place
            (10, DVec3::new(0.5, 0.5, 3.0)), // a side-face vertex into the top face
            (99, DVec3::new(4.0, 4.0, 3.0)), // its own position: nothing to do
        ];
        check_moves(pts, &moves);
    }

    #[test]
    fn a_move_onto_another_point_is_refused_and_changes_nothing() {
        let pts: Vec<DVec3> = (0..20)
            .map(|i| {
                DVec3::new(
                    (i * 7 % 5) as f64,
                    (i * 3 % 4) as f64,
                    (i % 3) as f64 + 0.1 * i as f64,
                )
            })
            .collect();
        let mut tri = PureTriangulation::new(&pts).unwrap();
        let before = tri.snapshot().unwrap();
        let err = tri.move_vertex(3, pts[5]).unwrap_err();
        assert!(err.to_string().contains("another point"), "{err}");
        assert_eq!(
            sorted_cells(&tri.snapshot().unwrap()),
            sorted_cells(&before)
        );
        assert!(tri.move_vertex(99, DVec3::ZERO).is_err());
    }
}
