//! Caps and folds, which the four operators of [`super`] cannot undo
//! (see the module docs there): a cap is flipped or welded onto the
//! curve it lies on, a fold of the input opened by moving an apex.

use super::{normal, too_flat, Counts, Flip, Work, CORNER_MERGE};
use crate::remesh::extract::Class;
use crate::remesh::guard::Guard;
use crate::remesh::reference::{Reference, Sizing};
use glam::DVec3;

/// Apex angle above which a triangle is an obtuse cap (150°).
pub const OBTUSE: f64 = 150.0 * std::f64::consts::PI / 180.0;

impl Work {
    /// Removes the caps of the complex, one pass over its triangles.
    pub(super) fn remove_caps(
        &mut self,
        r: &Reference,
        s: &Sizing,
        g: &mut Guard,
        counts: &mut Counts,
    ) {
        // Caps the collapses could not undo: a triangle whose apex lies a
        // rounding from its longest edge (a vertex of one curve of a raw
        // Voronoi boundary on the chord of another, or a collapse's
        // leftover) turns over under any collapse of its short edges and
        // is a sliver to a tetrahedral mesher; flipping its long edge, or
        // welding its apex onto a curve edge, removes it.
        for t in 0..self.tris.len() as u32 {
            if !self.alive[t as usize] {
                continue;
            }
            if let Some((a, b)) = self.cap_edge(s, t) {
                if self.try_flip(g, a, b, Flip::Rounding(t)) {
                    counts.flips += 1;
                } else {
                    self.weld_cap(r, s, g, t, (a, b), counts);
                }
            } else if let Some((a, b, c)) = self.obtuse(t) {
                // On a curve, only a surface apex may weld: else two
                // curves would join.
                let inner = !self.is_feature(a, b);
                if inner && self.try_flip(g, a, b, Flip::Angle) {
                    counts.flips += 1;
                } else if inner || matches!(self.class[c as usize], Class::Surface(_)) {
                    self.weld_cap(r, s, g, t, (a, b), counts);
                }
            }
        }
    }

    /// The longest edge of triangle `t` if `t` is a cap: its apex lies
    /// less than [`CORNER_MERGE`] of the target from that edge, with its
    /// foot inside the edge.
    fn cap_edge(&self, s: &Sizing, t: u32) -> Option<(u32, u32)> {
        let tri = self.tris[t as usize];
        let p = tri.map(|v| self.pos[v as usize]);
        let k = (0..3).max_by(|&i, &j| {
            let li = p[i].distance_squared(p[(i + 1) % 3]);
            let lj = p[j].distance_squared(p[(j + 1) % 3]);
            li.total_cmp(&lj)
        })?;
        let (a, b) = (tri[k], tri[(k + 1) % 3]);
        let (l, target) = self.length(s, a, b);
        let height = normal(p).length() / l.max(f64::MIN_POSITIVE);
        (height < CORNER_MERGE * target).then_some((a, b))
    }

    /// The longest edge and the apex of triangle `t` if its apex angle is
    /// over [`OBTUSE`]: to a tetrahedral mesher the apex is a vertex that
    /// close to a segment, which it resolves with tetrahedra that small.
    fn obtuse(&self, t: u32) -> Option<(u32, u32, u32)> {
        let tri = self.tris[t as usize];
        let p = tri.map(|v| self.pos[v as usize]);
        (0..3).find_map(|k| {
            let (u, v) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            (u.dot(v) < OBTUSE.cos() * u.length() * v.length()).then_some((
                tri[(k + 1) % 3],
                tri[(k + 2) % 3],
                tri[k],
            ))
        })
    }

    /// Removes cap `t` on its edge `ab` (a surface or curve vertex a
    /// rounding from a curve's chord, which no flip may touch; a curve
    /// between two corners beside another's chord; an obtuse cap whose
    /// flip was refused): the edge is split at
    /// the apex's foot and the apex collapses onto the new curve vertex,
    /// under every test of a split and a collapse (so two curves weld
    /// only where the strip between them closes as a rounding). A foot
    /// within a rounding of an end is left to the collapses (the apex is
    /// then that close to the end); a corner apex never moves.
    fn weld_cap(
        &mut self,
        r: &Reference,
        s: &Sizing,
        g: &mut Guard,
        t: u32,
        (a, b): (u32, u32),
        counts: &mut Counts,
    ) {
        let Some(c) = self.tris[t as usize]
            .into_iter()
            .find(|&x| x != a && x != b)
        else {
            return;
        };
        if self.class[c as usize] == Class::Corner {
            return;
        }
        let (pa, pb, pc) = (
            self.pos[a as usize],
            self.pos[b as usize],
            self.pos[c as usize],
        );
        let (l, target) = self.length(s, a, b);
        let along = (pc - pa).dot(pb - pa) / (l * l);
        let margin = CORNER_MERGE * target / l;
        if !(margin..1.0 - margin).contains(&along) {
            return;
        }
        if let Some(m) = self.split_at(r, g, a, b, along) {
            counts.splits += 1;
            self.collapse_either(s, g, c, m, counts);
        }
    }

    /// Opens the folds ([`crate::remesh::guard::FOLD_ANGLE`]) left from the
    /// input: the relaxation cannot, since it turns no triangle by 90° or
    /// more and a fold's triangle must turn by nearly 180° to open. A
    /// surface vertex at the apex of a fold moves toward the centroid of
    /// its ring (projected on its patch; the whole way, else half of it)
    /// if that makes the sharpest hinge around it (its own triangles and
    /// those at their edges) more open, no triangle flat, and the guard
    /// allows it.
    pub(super) fn open_folds(
        &mut self,
        r: &Reference,
        s: &Sizing,
        g: &mut Guard,
        counts: &mut Counts,
    ) {
        let bound = crate::remesh::guard::FOLD_ANGLE.cos();
        let mut apexes: Vec<u32> = Vec::new();
        for (a, b) in self.edges() {
            let on = self.edge_tris(a, b);
            let third = |t: u32| {
                let tri = self.tris[t as usize];
                tri.into_iter().find(|&x| x != a && x != b)
            };
            for (i, &t) in on.iter().enumerate() {
                for &u in &on[i + 1..] {
                    let (Some(c), Some(d)) = (third(t), third(u)) else {
                        continue;
                    };
                    let p = |v: u32| self.pos[v as usize];
                    if crate::smooth::hinge::hinge_cos(p(a), p(b), p(c), p(d)) > bound {
                        apexes.extend([c, d]);
                    }
                }
            }
        }
        apexes.sort_unstable();
        apexes.dedup();
        for v in apexes {
            let Class::Surface(patch) = self.class[v as usize] else {
                continue;
            };
            let ring = self.nbrs(v);
            if ring.is_empty() {
                continue;
            }
            let p = self.pos[v as usize];
            let centroid =
                ring.iter().map(|&x| self.pos[x as usize]).sum::<DVec3>() / ring.len() as f64;
            let fan = self.vtris[v as usize].clone();
            let rim = self.rim(ring.iter().copied(), &fan);
            let placed = |w: &Work, at: DVec3| -> Vec<[DVec3; 3]> {
                fan.iter()
                    .map(|&t| {
                        w.tris[t as usize].map(|x| if x == v { at } else { w.pos[x as usize] })
                    })
                    .collect()
            };
            let was = crate::remesh::guard::sharpest_hinge(&placed(self, p), &rim);
            let tiny = 1e-12 * s.at(p).powi(2);
            for q in [
                r.on_patch(patch, centroid),
                r.on_patch(patch, 0.5 * (p + centroid)),
            ] {
                let now = placed(self, q);
                if now
                    .iter()
                    .any(|&c| normal(c).length() <= tiny || too_flat(c))
                {
                    continue;
                }
                if crate::remesh::guard::sharpest_hinge(&now, &rim) >= was {
                    continue;
                }
                if self.guarded_move(g, v, q) {
                    counts.moves += 1;
                    break;
                }
            }
        }
    }
}
