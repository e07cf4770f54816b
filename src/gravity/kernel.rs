//! The evaluation kernel behind every polyhedral sum of this module:
//! weighted planar triangles whose edge terms are grouped by edge, stored
//! in cache-sized tiles.
//!
//! # What is shared
//!
//! Each triangle t of contrast ρ_t contributes (see [`super::polyhedron`])
//!
//! ```text
//! ρ_t n_t [ Σ_{e ∈ t} (ν_te · r_e) L_e − (n_t · r_t) ω_t ]
//! ```
//!
//! The line integral `L_e` depends on the edge and the station only, so
//! the edge terms of every triangle that uses an edge are summed into one
//! dyad `E_e = Σ_{t ∋ e} ρ_t n_t ν_te^T` (Werner & Scheeres 1997) and `L_e`
//! is evaluated once per edge and station, whichever faces, regions or
//! bodies meet there; each vertex distance `R` is evaluated once per
//! vertex and station. On a closed triangulated surface this is about one
//! `atan` (an `atan2` where its argument's denominator is not positive),
//! 1.5 `ln` and 0.5 `sqrt` per triangle and station, against one
//! `atan2`, three `ln` and three `sqrt` when each triangle is evaluated on
//! its own (`model::fan_field`, kept as the reference).
//!
//! Grouping only re-orders a sum, except for one deliberate omission: an
//! edge whose dyad cancels to rounding (the inner edges of a fan over a
//! planar polygon, where `n` is the same on both sides and `ν` opposite)
//! is dropped. Such a dyad is below `PRUNE · Σ|ρ_t|`; its term, at most
//! that times `|r| L`, is far below the rounding of the sum it leaves.
//!
//! # Tiles
//!
//! Triangles are cut, in the order given, into tiles of at most
//! [`TILE_TRIANGLES`], each with its own vertices and edges (an edge on a
//! tile boundary is evaluated in both tiles, each with its part of the
//! dyad, which is the same sum). A tile is a few hundred kilobytes, so it
//! stays in a core's cache while a block of stations is evaluated against
//! it, instead of streaming the whole model from memory once per station.
//! Stations are evaluated in parallel blocks; every station sums the tiles
//! in the same order, so the result does not depend on the thread count.

use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// Triangles per tile (about 0.6 MB of tile data: vertices, edges, faces).
pub(crate) const TILE_TRIANGLES: usize = 4096;

/// Most stations one parallel task evaluates against each tile.
const STATION_BLOCK: usize = 32;

/// A dyad is dropped when all its entries are below this fraction of the
/// summed `|ρ|` of the triangles that made it (module docs).
const PRUNE: f64 = 1e-13;

/// One tile: structure of arrays, indices local to the tile.
#[derive(Clone, Debug, Default)]
struct Tile {
    vx: Vec<f64>,
    vy: Vec<f64>,
    vz: Vec<f64>,
    // Edges: end points, length, weighted dyad E_e (row-major 3×3).
    ea: Vec<u32>,
    eb: Vec<u32>,
    el: Vec<f64>,
    ed: [Vec<f64>; 9],
    // Triangles: vertices, unit normal, twice the area, contrast.
    f0: Vec<u32>,
    f1: Vec<u32>,
    f2: Vec<u32>,
    nx: Vec<f64>,
    ny: Vec<f64>,
    nz: Vec<f64>,
    area2: Vec<f64>,
    rho: Vec<f64>,
}

/// The sums at one station before the physical constants: `g` and the
/// tensor `T` of the module docs of [`super::polyhedron`] (m · kg/m³ and
/// kg/m³).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Sums {
    pub g: [f64; 3],
    pub t: [f64; 9],
}

/// Weighted triangles ready to be evaluated (module docs).
#[derive(Clone, Debug, Default)]
pub(crate) struct Kernel {
    tiles: Vec<Tile>,
}

/// Builds a [`Kernel`] triangle by triangle.
#[derive(Debug)]
pub(crate) struct KernelBuilder {
    tiles: Vec<Tile>,
    tile_triangles: usize,
    // Of the open tile: vertex key → index, (min, max) → edge, and the
    // summed |ρ| of each edge's triangles (for pruning).
    vertex: HashMap<u64, u32>,
    edge: HashMap<(u32, u32), u32>,
    scale: Vec<f64>,
}

impl KernelBuilder {
    /// A builder cutting tiles of `tile_triangles` (at least 1).
    pub fn new(tile_triangles: usize) -> KernelBuilder {
        KernelBuilder {
            tiles: vec![Tile::default()],
            tile_triangles: tile_triangles.max(1),
            vertex: HashMap::new(),
            edge: HashMap::new(),
            scale: Vec::new(),
        }
    }

    /// Adds the triangle `p` (positions in the evaluation frame, wound by
    /// the right-hand rule around its normal) of contrast `rho`. Equal
    /// `keys` must mean equal positions: they are how edges are found
    /// shared. A zero-area triangle contributes nothing (its face and edge
    /// terms sum to its zero integral) and is dropped: returns false.
    pub fn triangle(&mut self, keys: [u64; 3], p: [DVec3; 3], rho: f64) -> bool {
        let cross = (p[1] - p[0]).cross(p[2] - p[0]);
        let a2 = cross.length();
        if a2 == 0.0 || !a2.is_finite() || rho == 0.0 {
            return false;
        }
        if self.open().f0.len() >= self.tile_triangles {
            self.close_tile();
            self.tiles.push(Tile::default());
        }
        let n = cross / a2;
        let idx = [0, 1, 2].map(|k| self.vertex_index(keys[k], p[k]));
        let tile = self.tiles.last_mut().expect("a tile is open");
        tile.f0.push(idx[0]);
        tile.f1.push(idx[1]);
        tile.f2.push(idx[2]);
        tile.nx.push(n.x);
        tile.ny.push(n.y);
        tile.nz.push(n.z);
        tile.area2.push(a2);
        tile.rho.push(rho);
        for k in 0..3 {
            let (a, b) = (idx[k], idx[(k + 1) % 3]);
            let d = p[(k + 1) % 3] - p[k];
            let l = d.length();
            // Outward edge normal in the plane: for a counter-clockwise
            // triangle seen along −n, d × n points out.
            let nu = d.cross(n) / l;
            let key = (a.min(b), a.max(b));
            let e = *self.edge.entry(key).or_insert_with(|| {
                tile.ea.push(key.0);
                tile.eb.push(key.1);
                tile.el.push(l);
                for c in &mut tile.ed {
                    c.push(0.0);
                }
                self.scale.push(0.0);
                tile.el.len() as u32 - 1
            }) as usize;
            self.scale[e] += rho.abs();
            let (nn, vv) = (n.to_array(), nu.to_array());
            for (i, ni) in nn.iter().enumerate() {
                for (j, vj) in vv.iter().enumerate() {
                    tile.ed[3 * i + j][e] += rho * ni * vj;
                }
            }
        }
        true
    }

    /// The finished kernel.
    pub fn finish(mut self) -> Kernel {
        self.close_tile();
        self.tiles.retain(|t| !t.f0.is_empty());
        Kernel { tiles: self.tiles }
    }

    fn open(&self) -> &Tile {
        self.tiles.last().expect("a tile is open")
    }

    fn vertex_index(&mut self, key: u64, p: DVec3) -> u32 {
        let tile = self.tiles.last_mut().expect("a tile is open");
        *self.vertex.entry(key).or_insert_with(|| {
            tile.vx.push(p.x);
            tile.vy.push(p.y);
            tile.vz.push(p.z);
            tile.vx.len() as u32 - 1
        })
    }

    /// Drops the open tile's cancelled dyads and forgets its maps.
    fn close_tile(&mut self) {
        let tile = self.tiles.last_mut().expect("a tile is open");
        let keep: Vec<bool> = (0..tile.el.len())
            .map(|e| {
                let s = PRUNE * self.scale[e];
                tile.ed.iter().any(|c| c[e].abs() > s)
            })
            .collect();
        retain_by(&mut tile.ea, &keep);
        retain_by(&mut tile.eb, &keep);
        retain_by(&mut tile.el, &keep);
        for c in &mut tile.ed {
            retain_by(c, &keep);
        }
        self.vertex.clear();
        self.edge.clear();
        self.scale.clear();
    }
}

/// Keeps the entries of `v` whose flag is set.
fn retain_by<T>(v: &mut Vec<T>, keep: &[bool]) {
    let mut flags = keep.iter();
    v.retain(|_| *flags.next().expect("one flag per entry"));
}

impl Kernel {
    /// Number of triangles kept.
    pub fn num_triangles(&self) -> usize {
        self.tiles.iter().map(|t| t.f0.len()).sum()
    }

    /// Number of edges evaluated (shared edges once per tile, cancelled
    /// dyads dropped).
    pub fn num_edges(&self) -> usize {
        self.tiles.iter().map(|t| t.el.len()).sum()
    }

    /// The largest vertex count of a tile: the scratch [`Kernel::add_at`]
    /// needs.
    pub fn scratch_len(&self) -> usize {
        self.tiles.iter().map(|t| t.vx.len()).max().unwrap_or(0)
    }

    /// Adds the sums of every tile at station `p` (evaluation frame) to
    /// `s`. `scratch` must hold [`Kernel::scratch_len`] entries.
    pub fn add_at<const TENSOR: bool>(&self, p: DVec3, scratch: &mut [[f64; 4]], s: &mut Sums) {
        for tile in &self.tiles {
            tile.add_at::<TENSOR>(p, scratch, s);
        }
    }

    /// The sums at every station (evaluation frame), in parallel blocks of
    /// stations, each block against one tile after the other (module
    /// docs). `progress(done, total)` is called with the stations done
    /// after each round of blocks.
    pub fn evaluate<const TENSOR: bool>(
        &self,
        stations: &[DVec3],
        progress: &mut dyn FnMut(usize, usize),
    ) -> Vec<Sums> {
        let n = stations.len();
        let mut out = vec![Sums::default(); n];
        let scratch = self.scratch_len();
        // Enough blocks per round to keep every thread busy, few enough
        // rounds to report progress.
        let block = (n / (4 * rayon::current_num_threads()).max(1)).clamp(1, STATION_BLOCK);
        let round = block * 8 * rayon::current_num_threads();
        let mut done = 0;
        for (o, p) in out.chunks_mut(round).zip(stations.chunks(round)) {
            o.par_chunks_mut(block)
                .zip(p.par_chunks(block))
                .for_each_init(
                    || vec![[0.0f64; 4]; scratch],
                    |r, (o, p)| {
                        for tile in &self.tiles {
                            for (s, &q) in o.iter_mut().zip(p) {
                                tile.add_at::<TENSOR>(q, r, s);
                            }
                        }
                    },
                );
            done += p.len();
            progress(done, n);
        }
        out
    }
}

impl Tile {
    /// Adds this tile's sums at `p`; `r` is scratch for the vertex vectors
    /// `q − P` and their lengths.
    #[inline]
    fn add_at<const TENSOR: bool>(&self, p: DVec3, r: &mut [[f64; 4]], s: &mut Sums) {
        let r = &mut r[..self.vx.len()];
        for (i, ri) in r.iter_mut().enumerate() {
            let (x, y, z) = (self.vx[i] - p.x, self.vy[i] - p.y, self.vz[i] - p.z);
            *ri = [x, y, z, (x * x + y * y + z * z).sqrt()];
        }
        let (g, t) = (&mut s.g, &mut s.t);
        for e in 0..self.el.len() {
            let a = r[self.ea[e] as usize];
            let b = r[self.eb[e] as usize];
            let l = self.el[e];
            // 2l/(R_a + R_b − l) = l (R_a + R_b + l)/(R_a R_b + r_a·r_b): one
            // division, and no cancellation off the edge (polyhedron.rs
            // module docs).
            let q = a[3] * b[3] + a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            let x = l * (a[3] + b[3] + l) / q;
            if q <= 0.0 || !x.is_finite() {
                // The station is on the edge: ν·r = 0 there, and x ln x → 0.
                continue;
            }
            let le = x.ln_1p();
            let d = |k: usize| self.ed[k][e];
            for (i, gi) in g.iter_mut().enumerate() {
                *gi += le * (d(3 * i) * a[0] + d(3 * i + 1) * a[1] + d(3 * i + 2) * a[2]);
            }
            if TENSOR {
                for (k, tk) in t.iter_mut().enumerate() {
                    *tk += le * d(k);
                }
            }
        }
        for f in 0..self.f0.len() {
            let a = r[self.f0[f] as usize];
            let b = r[self.f1[f] as usize];
            let c = r[self.f2[f] as usize];
            let n = [self.nx[f], self.ny[f], self.nz[f]];
            let dot = |u: &[f64; 4], v: &[f64; 4]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
            // Signed distance of the plane, averaged over the three
            // vertices so that rounding does not favour one of them.
            let h = (n[0] * (a[0] + b[0] + c[0])
                + n[1] * (a[1] + b[1] + c[1])
                + n[2] * (a[2] + b[2] + c[2]))
                * (1.0 / 3.0);
            // r_1·(r_2×r_3) = 2·area·h exactly; this form has the sign of h
            // by construction, which keeps h·ω ≥ 0 (Van Oosterom & Strackee).
            let triple = self.area2[f] * h;
            let denom =
                a[3] * b[3] * c[3] + a[3] * dot(&b, &c) + b[3] * dot(&c, &a) + c[3] * dot(&a, &b);
            // ω/2 = atan2(triple, denom); with denom > 0 (the station
            // off the triangle's vicinity: nearly every pair) that is
            // atan(triple/denom), which costs about 60% of atan2 and
            // differs from it by an ulp or two, far below the 1e-12 the
            // sums are checked to.
            let half = if denom > 0.0 {
                (triple / denom).atan()
            } else {
                triple.atan2(denom)
            };
            let w = self.rho[f] * 2.0 * half;
            for i in 0..3 {
                g[i] -= w * h * n[i];
            }
            if TENSOR {
                for i in 0..3 {
                    for j in 0..3 {
                        t[3 * i + j] -= w * n[i] * n[j];
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit square z = 0 as two triangles, and a point above.
    fn square(b: &mut KernelBuilder, rho: f64) {
        let p = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        assert!(b.triangle([0, 1, 2], [p[0], p[1], p[2]], rho));
        assert!(b.triangle([0, 2, 3], [p[0], p[2], p[3]], rho));
    }

    #[test]
    fn a_planar_fan_keeps_its_outer_edges_only() {
        let mut b = KernelBuilder::new(TILE_TRIANGLES);
        square(&mut b, 1.0);
        let k = b.finish();
        assert_eq!((k.num_triangles(), k.num_edges()), (2, 4));
    }

    #[test]
    fn tiles_give_the_sum_of_one_tile() {
        // The same triangles cut into tiles of one: every edge is
        // evaluated in each tile with its part of the dyad.
        let (mut one, mut many) = (KernelBuilder::new(100), KernelBuilder::new(1));
        square(&mut one, 2.0);
        square(&mut many, 2.0);
        let (one, many) = (one.finish(), many.finish());
        assert_eq!(many.num_edges(), 6);
        let st = [DVec3::new(0.3, 0.4, 0.7), DVec3::new(-2.0, 0.5, -0.1)];
        let (a, b) = (
            one.evaluate::<true>(&st, &mut |_, _| {}),
            many.evaluate::<true>(&st, &mut |_, _| {}),
        );
        for (a, b) in a.iter().zip(&b) {
            for k in 0..3 {
                assert!((a.g[k] - b.g[k]).abs() <= 1e-14 * (1.0 + a.g[k].abs()));
            }
            for k in 0..9 {
                assert!((a.t[k] - b.t[k]).abs() <= 1e-14 * (1.0 + a.t[k].abs()));
            }
        }
    }

    #[test]
    fn the_square_has_the_closed_form_of_a_point_above_its_corner() {
        // ∫ 1/R over the unit square seen from height h above a corner:
        // c = n ∫∫ dx dy / sqrt(x² + y² + h²), here by a fine midpoint rule.
        let mut b = KernelBuilder::new(TILE_TRIANGLES);
        square(&mut b, 1.0);
        let k = b.finish();
        let h = 0.5;
        let s = k.evaluate::<false>(&[DVec3::new(0.0, 0.0, h)], &mut |_, _| {})[0];
        let m = 2000;
        let mut q = 0.0;
        for i in 0..m {
            for j in 0..m {
                let (x, y) = ((i as f64 + 0.5) / m as f64, (j as f64 + 0.5) / m as f64);
                q += 1.0 / (x * x + y * y + h * h).sqrt();
            }
        }
        q /= (m * m) as f64;
        assert!(s.g[0].abs() < 1e-15 && s.g[1].abs() < 1e-15);
        assert!((s.g[2] - q).abs() < 1e-6, "{} vs {q}", s.g[2]);
    }
}
