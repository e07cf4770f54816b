//! Tangential relaxation of the complex, judged in parallel.
//!
//! A pass computes every vertex's relaxed position from the positions at
//! its start (in parallel, as before), then makes the moves in *classes*:
//! the moves of one class have pairwise disjoint *reaches* (the box of the
//! vertex's triangles at their old and new positions, each neighbour
//! counted at its own target too), so none reads what another writes. Each
//! guard test reads the positions of its vertex's second ring and the
//! triangles whose boxes meet its new triangles', all inside its reach;
//! two moves with disjoint reaches share no second-ring vertex (a shared
//! neighbour lies in both reaches). So a class's moves are applied
//! together, judged in parallel against that state, and the refused ones
//! undone: the pass equals the sequential pass that makes the classes'
//! moves one after another (first fit in vertex order), whatever the
//! number of threads.

use super::{normal, too_flat, Counts, Work, TURN};
use crate::remesh::extract::Class;
use crate::remesh::grid::{Bounds, BoxGrid};
use crate::remesh::guard::Guard;
use crate::remesh::reference::{Reference, Sizing};
use glam::DVec3;
use rayon::prelude::*;

/// How far beyond the step a projection looks first (a vertex is on its
/// input up to rounding).
const NEAR: f64 = 1.0 + 1e-9;

impl Work {
    /// One relaxation pass (see the module docs): every vertex whose
    /// relaxed position is more than a hundredth of an edge away moves
    /// there if that turns no triangle by 90° or more, makes none flat and
    /// the guard allows it.
    pub(super) fn relax(&mut self, r: &Reference, s: &Sizing, g: &mut Guard, counts: &mut Counts) {
        let targets: Vec<(u32, DVec3)> = (0..self.pos.len() as u32)
            .into_par_iter()
            .filter(|&v| self.live[v as usize] && !self.vtris[v as usize].is_empty())
            .filter_map(|v| self.relaxed(r, v).map(|q| (v, q)))
            // Moves of a hundredth of an edge improve nothing worth
            // their guard's tests.
            .filter(|&(v, q)| {
                let p = self.pos[v as usize];
                (q - p).length() > 0.01 * s.at(p)
            })
            .collect();
        let mut target = vec![None; self.pos.len()];
        for &(v, q) in &targets {
            target[v as usize] = Some(q);
        }
        let reach: Vec<Bounds> = targets
            .par_iter()
            .map(|&(v, _)| self.reach(v, &target))
            .collect();
        for class in first_fit(&reach) {
            let from: Vec<DVec3> = class
                .iter()
                .map(|&i| {
                    let (v, q) = targets[i];
                    std::mem::replace(&mut self.pos[v as usize], q)
                })
                .collect();
            let verdicts: Vec<Option<Option<usize>>> = class
                .par_iter()
                .zip(&from)
                .map(|(&i, &p)| self.judge(g, targets[i].0, p))
                .collect();
            for ((&i, &p), verdict) in class.iter().zip(&from).zip(verdicts) {
                let v = targets[i].0;
                // `None`: a triangle would turn over or go flat (not the
                // guard's refusal, not counted there).
                if verdict.is_some_and(|v| g.count(v)) {
                    for &t in &self.vtris[v as usize] {
                        g.update(self, t);
                    }
                    counts.moves += 1;
                } else {
                    self.pos[v as usize] = p;
                }
            }
        }
    }

    /// The box of `v`'s triangles with every vertex both where it is and
    /// at its target: all that the move of `v` reads or writes.
    fn reach(&self, v: u32, target: &[Option<DVec3>]) -> Bounds {
        let mut lo = DVec3::INFINITY;
        let mut hi = DVec3::NEG_INFINITY;
        for &t in &self.vtris[v as usize] {
            for x in self.tris[t as usize] {
                for p in [Some(self.pos[x as usize]), target[x as usize]]
                    .into_iter()
                    .flatten()
                {
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
            }
        }
        (lo, hi)
    }

    /// The verdict on `v`, already at its new position, having come from
    /// `from`: `None` if a triangle turns by 90° or more or goes flat,
    /// else the guard's verdict ([`Guard::move_verdict`]).
    fn judge(&self, g: &Guard, v: u32, from: DVec3) -> Option<Option<usize>> {
        let around = &self.vtris[v as usize];
        let old: Vec<([DVec3; 3], u32)> = around
            .iter()
            .map(|&t| {
                let c =
                    self.tris[t as usize].map(|x| if x == v { from } else { self.pos[x as usize] });
                (c, self.tri_patch[t as usize])
            })
            .collect();
        let keeps = old.iter().zip(around).all(|(&(c, _), &t)| {
            let moved = self.corners(t);
            let (o, n) = (normal(c), normal(moved));
            let tiny = 1e-14 * o.length().max(n.length());
            n.length() > tiny
                && !too_flat(moved)
                && (o.length() <= tiny || n.dot(o) > TURN * n.length() * o.length())
        });
        if !keeps {
            return None;
        }
        let new: Vec<([u32; 3], u32)> = around
            .iter()
            .map(|&t| (self.tris[t as usize], self.tri_patch[t as usize]))
            .collect();
        Some(g.move_verdict(self, &old, &new, v))
    }

    /// The relaxed position of `v`: the area-weighted centroid of its
    /// ring moved in its tangent plane and projected on its patch, or the
    /// midpoint of its two curve neighbours projected on its curve.
    fn relaxed(&self, r: &Reference, v: u32) -> Option<DVec3> {
        let p = self.pos[v as usize];
        match self.class[v as usize] {
            Class::Corner => None,
            Class::Curve(c) => {
                let along: Vec<u32> = self
                    .nbrs(v)
                    .into_iter()
                    .filter(|&x| self.is_feature(v, x))
                    .collect();
                let [x, y] = along[..] else {
                    return None;
                };
                // Curve edges `vx`, `vy` and `xy` close a loop: the midpoint
                // of `xy` lies on the curve's own input (on `xy`), so the
                // move would put `v` on the inside of that edge, a T-junction
                // (on `tests/data`, where a dangling fault's rim runs beside
                // a curve and a collapse joined them).
                if !self.edge_tris(x, y).is_empty() && self.is_feature(x, y) {
                    return None;
                }
                let q = 0.5 * (self.pos[x as usize] + self.pos[y as usize]);
                // `v` is on its curve: the curve is within |q - p| of q.
                Some(r.on_curve_near(c, q, NEAR * (q - p).length()))
            }
            Class::Surface(patch) => {
                let (mut sum, mut area, mut n) = (DVec3::ZERO, 0.0, DVec3::ZERO);
                for &t in &self.vtris[v as usize] {
                    let c = self.corners(t);
                    let nt = normal(c);
                    let a = 0.5 * nt.length();
                    sum += a * (c[0] + c[1] + c[2]) / 3.0;
                    area += a;
                    n += nt;
                }
                if area <= 0.0 || n.length_squared() == 0.0 {
                    return None;
                }
                let n = n.normalize();
                let d = sum / area - p;
                let x = p + d - n * d.dot(n);
                Some(r.on_patch_near(patch, x, NEAR * (x - p).length()))
            }
        }
    }
}

/// Classes of the moves by first fit in their order: each goes to the
/// first class none of whose moves' reaches meets its own (closed boxes,
/// so touching counts as meeting).
fn first_fit(reach: &[Bounds]) -> Vec<Vec<usize>> {
    let mean = reach
        .iter()
        .map(|(lo, hi)| (*hi - *lo).max_element())
        .sum::<f64>()
        / reach.len().max(1) as f64;
    let mut grid = BoxGrid::new(mean);
    let mut colour = vec![0usize; reach.len()];
    let mut classes: Vec<Vec<usize>> = Vec::new();
    let mut near = Vec::new();
    let mut used = Vec::new();
    for (i, &b) in reach.iter().enumerate() {
        grid.query(b, &mut near);
        used.clear();
        used.resize(classes.len() + 1, false);
        for &j in &near {
            used[colour[j as usize]] = true;
        }
        let c = used.iter().position(|&u| !u).unwrap_or(classes.len());
        if c == classes.len() {
            classes.push(Vec::new());
        }
        classes[c].push(i);
        colour[i] = c;
        grid.set(i as u32, Some(b));
    }
    classes
}

#[cfg(test)]
mod tests {
    use super::first_fit;
    use glam::DVec3;

    fn meet(a: (DVec3, DVec3), b: (DVec3, DVec3)) -> bool {
        !(a.0.cmpgt(b.1).any() || a.1.cmplt(b.0).any())
    }

    /// Classes hold every move once, no two moves of a class have reaches
    /// that meet (touching included), and each move's class is the first
    /// free one: it meets an earlier move of every class before its own.
    #[test]
    fn first_fit_classes_are_disjoint_and_first_free() {
        // A seeded jumble of boxes of mixed sizes, some touching exactly.
        let mut x = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut reach = Vec::new();
        for i in 0..400 {
            let lo = DVec3::new(next(), next(), next()) * 20.0;
            let size = if i % 50 == 0 { 8.0 } else { 0.5 + next() };
            reach.push((lo, lo + DVec3::splat(size)));
        }
        reach.push((reach[3].1, reach[3].1 + DVec3::ONE)); // touches 3 at a corner
        let classes = first_fit(&reach);
        let mut class_of = vec![usize::MAX; reach.len()];
        for (c, members) in classes.iter().enumerate() {
            assert!(members.windows(2).all(|w| w[0] < w[1]), "in order");
            for &i in members {
                assert_eq!(class_of[i], usize::MAX, "{i} twice");
                class_of[i] = c;
            }
            for (k, &i) in members.iter().enumerate() {
                for &j in &members[k + 1..] {
                    assert!(!meet(reach[i], reach[j]), "{i} and {j} meet in class {c}");
                }
            }
        }
        assert!(class_of.iter().all(|&c| c != usize::MAX));
        let last = reach.len() - 1;
        assert_ne!(class_of[3], class_of[last], "touching boxes are apart");
        for i in 0..reach.len() {
            for (c, earlier) in classes.iter().enumerate().take(class_of[i]) {
                assert!(
                    earlier.iter().any(|&j| j < i && meet(reach[i], reach[j])),
                    "{i} could have gone to class {c}"
                );
            }
        }
        assert!(classes.len() > 1 && classes.len() < 60, "{}", classes.len());
    }
}
