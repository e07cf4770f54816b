//! Isotropic remeshing of the whole boundary complex at once (Botsch &
//! Kobbelt 2004, "A remeshing approach to multiresolution modeling"): in
//! each round, split edges longer than 4/3 of the target, collapse edges
//! shorter than 4/5 of it, flip edges toward valence 6 (4 on curves), and
//! relax vertices tangentially, each projected back on the input.
//!
//! The complex is not a manifold: a curve edge has one triangle per sheet
//! meeting there. Every operator keeps the classes of [`Class`]: a corner
//! never moves, a curve vertex moves along its input curve and is split or
//! collapsed only along it, a surface vertex moves on its input patch. So
//! the curves are resampled along themselves and every triangle keeps its
//! patch, which is what keeps the topology: the same regions on the same
//! sides of the same sheets. The exceptions are roundings of the raw
//! Voronoi boundary, below any mesh's resolution: an edge shorter than
//! [`CORNER_MERGE`] of the target collapses where it joins two corners,
//! closes a needle patch along a curve, or joins two curves across a
//! patch (they weld at a point), if no box plane is left and a patch that
//! loses its last triangle is a needle or has another patch of its key
//! (`Work::closes_rounding`); needle patches close first, at the
//! input's triangulation ([`Work::close_needles`]). A whole curve between
//! two corners shorter than [`CURVE_MERGE`] of the target merges its
//! corners the same way (every patch must survive or be such a rounding):
//! the curve network is resampled to the target like the curves are.
//!
//! Two steps remove what the four operators cannot: a *cap* (a triangle
//! whose apex lies a rounding from its longest edge: a vertex of one
//! curve on the chord of another) turns over under any collapse of its
//! short edges, so its long edge is flipped, or, on a curve, split at
//! the apex's foot with the apex welded there (`Work::remove_caps`); an
//! *obtuse cap* (an angle over [`OBTUSE`]) has its long edge
//! flipped where that opens its smallest angle, or, on a curve, the
//! same weld if its apex is a surface vertex (no curves join); and a
//! *fold* of the input (two triangles at an edge under
//! [`super::guard::FOLD_ANGLE`]) cannot open under relaxation, which
//! turns no triangle by 90°, so an apex of one moves toward its ring's
//! centroid when that opens it (`Work::open_folds`).
//!
//! Local validity: a collapse obeys the link condition (the common
//! neighbours of its ends are the apexes of the triangles on it), merges
//! no two curve edges, makes no edge longer than 4/3 of the target and
//! turns no triangle over (a normal may turn by less than 90°); a flip
//! keeps both new triangles within 90° of both old ones; a relaxation
//! move that would turn a triangle over is not made. Beyond these, every
//! operation must pass the [`Guard`] (no crossing, within the tolerance,
//! no site swept over, regions in order around shared edges, no fold
//! made).

mod relax;
mod repair;

pub use repair::OBTUSE;

use super::extract::{edge_key, Boundary, Class, PatchKey};
use super::guard::Guard;
use super::reference::{Reference, Sizing};
use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// The complex being remeshed.
#[derive(Clone, Debug)]
pub struct Work {
    /// Vertex positions.
    pub pos: Vec<DVec3>,
    /// Vertex classes.
    pub class: Vec<Class>,
    /// Live vertices.
    pub live: Vec<bool>,
    /// Triangles (dead ones are not in `vtris`).
    pub tris: Vec<[u32; 3]>,
    /// Patch of each triangle.
    pub tri_patch: Vec<u32>,
    /// Live triangles.
    pub alive: Vec<bool>,
    /// Live triangles around each vertex.
    pub vtris: Vec<Vec<u32>>,
    /// Curve of the feature edges joining two corners.
    pub corner_edges: HashMap<(u32, u32), u32>,
    /// What each patch is.
    pub keys: Vec<PatchKey>,
    /// Area of each patch in the input.
    pub input_area: Vec<f64>,
}

/// Counts of the operations of one remeshing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Edges split.
    pub splits: usize,
    /// Edges collapsed.
    pub collapses: usize,
    /// Edges flipped.
    pub flips: usize,
    /// Vertices moved by relaxation.
    pub moves: usize,
}

/// Cosine of the largest turn of a triangle's normal an operation may
/// cause (60°): more would let a fold start between neighbours that each
/// turned less than a right angle.
pub const TURN: f64 = 0.5;

/// Corners joined by a feature edge shorter than this fraction of the
/// target are merged by a collapse (see the module documentation).
pub const CORNER_MERGE: f64 = 0.01;

/// A whole curve between two corners shorter than this fraction of the
/// target merges its corners (see the module documentation): no
/// resampling can bring it into the band of the target, and a mesher
/// must resolve it with tetrahedra as small. On the 1000 m demo these are
/// the stretches of the line where a dangling fault crosses a contact
/// and its ragged Voronoi tip touches the line and leaves it again: 12 to
/// 98 m long, 31 edges under 100 m left after remeshing to 1000 m.
pub const CURVE_MERGE: f64 = 0.125;

fn normal(p: [DVec3; 3]) -> DVec3 {
    (p[1] - p[0]).cross(p[2] - p[0])
}

/// No new triangle may be flatter than this: its height over its
/// longest edge, below which a vertex lies on the inside of the opposite
/// edge for a tetrahedral mesher (a T-junction; TetGen aborts on them).
pub const FLATNESS: f64 = 1e-6;

/// Why an edge is flipped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Flip {
    /// Toward the ideal valences.
    Valence,
    /// To remove the rounding cap `t` (its own normal is a rounding's:
    /// not compared).
    Rounding(u32),
    /// To open an obtuse cap: only if the smallest angle of the two
    /// triangles grows.
    Angle,
}

/// The cosine of the smallest angle of triangle `p` (1 for a
/// degenerate one).
fn min_angle_cos(p: [DVec3; 3]) -> f64 {
    (0..3)
        .map(|k| {
            let (u, v) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            let l = u.length() * v.length();
            if l > 0.0 {
                u.dot(v) / l
            } else {
                1.0
            }
        })
        .fold(-1.0, f64::max)
}

/// Whether triangle `p` is flatter than [`FLATNESS`]: twice its area is
/// its height times its longest edge.
fn too_flat(p: [DVec3; 3]) -> bool {
    let longest = (p[0].distance_squared(p[1]))
        .max(p[1].distance_squared(p[2]))
        .max(p[2].distance_squared(p[0]));
    normal(p).length() <= FLATNESS * longest
}

impl Work {
    /// The complex of an extracted boundary.
    pub fn new(b: &Boundary) -> Work {
        let n = b.pos.len();
        Work {
            pos: b.pos.clone(),
            class: b.class.clone(),
            live: b.class.iter().map(|_| true).collect(),
            tris: b.tris.clone(),
            tri_patch: b.tri_patch.clone(),
            alive: vec![true; b.tris.len()],
            vtris: super::extract::vertex_triangles(n, &b.tris),
            corner_edges: b.corner_edges.clone(),
            keys: b.patches.clone(),
            input_area: b.patch_areas(),
        }
    }

    fn corners(&self, t: u32) -> [DVec3; 3] {
        self.tris[t as usize].map(|v| self.pos[v as usize])
    }

    /// Live triangles on edge `ab`.
    pub fn edge_tris(&self, a: u32, b: u32) -> Vec<u32> {
        self.vtris[a as usize]
            .iter()
            .copied()
            .filter(|&t| self.tris[t as usize].contains(&b))
            .collect()
    }

    /// Whether `ab` is a curve edge: not exactly two triangles of one patch.
    pub fn is_feature(&self, a: u32, b: u32) -> bool {
        let ts = self.edge_tris(a, b);
        !(ts.len() == 2 && self.tri_patch[ts[0] as usize] == self.tri_patch[ts[1] as usize])
    }

    /// Neighbours of `v`, sorted.
    pub fn nbrs(&self, v: u32) -> Vec<u32> {
        let mut out: Vec<u32> = self.vtris[v as usize]
            .iter()
            .flat_map(|&t| self.tris[t as usize])
            .filter(|&x| x != v)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Every live edge once, as sorted pairs.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut out: Vec<(u32, u32)> = self
            .tris
            .iter()
            .zip(&self.alive)
            .filter(|(_, &a)| a)
            .flat_map(|(t, _)| [0, 1, 2].map(|k| edge_key(t[k], t[(k + 1) % 3])))
            .collect();
        out.par_sort_unstable();
        out.dedup();
        out
    }

    fn curve_of(&self, a: u32, b: u32) -> Option<u32> {
        match (self.class[a as usize], self.class[b as usize]) {
            (Class::Curve(c), _) | (_, Class::Curve(c)) => Some(c),
            _ => self.corner_edges.get(&edge_key(a, b)).copied(),
        }
    }

    fn project(&self, r: &Reference, class: Class, x: DVec3) -> DVec3 {
        match class {
            Class::Corner => x,
            Class::Curve(c) => r.on_curve(c, x),
            Class::Surface(p) => r.on_patch(p, x),
        }
    }

    fn length(&self, s: &Sizing, a: u32, b: u32) -> (f64, f64) {
        let (pa, pb) = (self.pos[a as usize], self.pos[b as usize]);
        ((pa - pb).length(), s.at(0.5 * (pa + pb)))
    }

    fn add_tri(&mut self, t: [u32; 3], patch: u32) -> u32 {
        let i = self.tris.len() as u32;
        self.tris.push(t);
        self.tri_patch.push(patch);
        self.alive.push(true);
        for v in t {
            self.vtris[v as usize].push(i);
        }
        i
    }

    fn unhook(&mut self, v: u32, t: u32) {
        let l = &mut self.vtris[v as usize];
        if let Some(k) = l.iter().position(|&x| x == t) {
            l.swap_remove(k);
        }
    }

    /// Splits edge `ab` at its midpoint projected on the input, or at the
    /// midpoint itself if the projection would turn a triangle over or the
    /// guard refuses it; not at all if even the midpoint's triangles would
    /// leave the tolerance (their samples are new points). Returns the new
    /// vertex, `None` for a curve edge of unknown curve or a split not
    /// made.
    pub fn split(&mut self, r: &Reference, g: &mut Guard, a: u32, b: u32) -> Option<u32> {
        self.split_at(r, g, a, b, 0.5)
    }

    /// [`Work::split`] at the point `t` of the way from `a` to `b`
    /// (0 < `t` < 1) instead of the midpoint.
    fn split_at(&mut self, r: &Reference, g: &mut Guard, a: u32, b: u32, t: f64) -> Option<u32> {
        let ts = self.edge_tris(a, b);
        let feature =
            !(ts.len() == 2 && self.tri_patch[ts[0] as usize] == self.tri_patch[ts[1] as usize]);
        let class = if feature {
            Class::Curve(self.curve_of(a, b)?)
        } else {
            Class::Surface(self.tri_patch[ts[0] as usize])
        };
        let mid = self.pos[a as usize].lerp(self.pos[b as usize], t);
        let m = self.pos.len() as u32;
        self.pos.push(mid);
        self.class.push(class);
        self.live.push(true);
        self.vtris.push(Vec::new());
        let olds: Vec<DVec3> = ts.iter().map(|&t| normal(self.corners(t))).collect();
        let before = self.placed(&ts);
        let mut made = Vec::with_capacity(2 * ts.len());
        for &t in &ts {
            let tri = self.tris[t as usize];
            let mut first = tri;
            let mut second = tri;
            for k in 0..3 {
                if tri[k] == b {
                    first[k] = m;
                }
                if tri[k] == a {
                    second[k] = m;
                }
            }
            self.tris[t as usize] = first;
            self.unhook(b, t);
            self.vtris[m as usize].push(t);
            let patch = self.tri_patch[t as usize];
            let u = self.add_tri(second, patch);
            made.push((t, u));
        }
        let p = self.project(r, class, mid);
        self.pos[m as usize] = p;
        let flipped = made.iter().zip(&olds).any(|(&(t, u), o)| {
            [t, u].iter().any(|&x| {
                let c = self.corners(x);
                (o.length_squared() > 0.0 && normal(c).dot(*o) <= 0.0) || too_flat(c)
            })
        });
        let made_ids: Vec<u32> = made.iter().flat_map(|&(t, u)| [t, u]).collect();
        let after: Vec<([u32; 3], u32)> = made_ids
            .iter()
            .map(|&t| (self.tris[t as usize], self.tri_patch[t as usize]))
            .collect();
        // At the midpoint itself the surface does not change: nothing to
        // guard (nor where the projection is the midpoint to rounding, as
        // on every plane).
        let moved =
            (p - mid).length() > 1e-9 * (self.pos[a as usize] - self.pos[b as usize]).length();
        if flipped || !moved || !g.allows_fan(self, &before, &after, &made_ids, m) {
            self.pos[m as usize] = mid;
            if !g.allows_samples(self, &after, m) {
                self.unsplit(b, m, &made);
                return None;
            }
        }
        for t in made_ids {
            g.update(self, t);
        }
        Some(m)
    }

    /// Undoes the split of [`Work::split`] that made vertex `m` (the last
    /// one) and the triangle pairs `made` (the second of each among the
    /// last ones), `b` being the end the first triangles gave up.
    fn unsplit(&mut self, b: u32, m: u32, made: &[(u32, u32)]) {
        for &(t, u) in made.iter().rev() {
            debug_assert_eq!(u as usize + 1, self.tris.len());
            for v in self.tris[u as usize] {
                self.unhook(v, u);
            }
            self.tris.pop();
            self.tri_patch.pop();
            self.alive.pop();
            for v in self.tris[t as usize].iter_mut() {
                if *v == m {
                    *v = b;
                }
            }
            self.vtris[b as usize].push(t);
        }
        debug_assert_eq!(m as usize + 1, self.pos.len());
        self.pos.pop();
        self.class.pop();
        self.live.pop();
        self.vtris.pop();
    }

    /// Whether collapsing `a` into `b` is allowed (see the module docs).
    fn can_collapse(&self, s: &Sizing, a: u32, b: u32) -> bool {
        let (ca, cb) = (self.class[a as usize], self.class[b as usize]);
        match ca {
            Class::Corner => {
                if cb != Class::Corner || !self.closes_rounding(s, a, b, self.merge_limit(a, b)) {
                    return false;
                }
            }
            Class::Curve(c) => {
                let along = (cb == Class::Corner || cb == Class::Curve(c)) && self.is_feature(a, b);
                // Across a patch, onto another curve a rounding away: the
                // two curves weld at `b`.
                let onto_curve = matches!(cb, Class::Corner | Class::Curve(_));
                if !(along || (onto_curve && self.closes_rounding(s, a, b, CORNER_MERGE))) {
                    return false;
                }
            }
            Class::Surface(_) => {}
        }
        let on = self.edge_tris(a, b);
        let mut apex: Vec<u32> = on
            .iter()
            .flat_map(|&t| self.tris[t as usize])
            .filter(|&x| x != a && x != b)
            .collect();
        apex.sort_unstable();
        apex.dedup();
        let na = self.nbrs(a);
        let nb = self.nbrs(b);
        let common: Vec<u32> = na
            .iter()
            .copied()
            .filter(|x| nb.binary_search(x).is_ok() && *x != b)
            .collect();
        if common != apex {
            return false;
        }
        // Two curve edges would become one; unless the collapse closes a
        // rounding and the triangle between them is of a needle patch or
        // the last of its patch, so the needle's two sides close up.
        // Asked only where two curve edges meet: its scan of the patches
        // is for the rare short edge.
        let closes = || ca == Class::Corner || self.closes_rounding(s, a, b, CORNER_MERGE);
        if common.iter().any(|&x| {
            self.is_feature(a, x)
                && self.is_feature(b, x)
                && !(on.iter().any(|&t| {
                    let p = self.tri_patch[t as usize];
                    self.tris[t as usize].contains(&x)
                        && (self.patch_dies(a, b, p) || self.is_needle(s, a, b, p))
                }) && closes())
        }) {
            return false;
        }
        let pb = self.pos[b as usize];
        // A collapse that closes a rounding moves no edge end by more than
        // it: the edges it lengthens were long before (the input's, at the
        // start, are split later).
        let (l, target) = self.length(s, a, b);
        let rounding = l < CORNER_MERGE * target;
        for &x in &na {
            if x == b || rounding {
                continue;
            }
            let px = self.pos[x as usize];
            if (pb - px).length() > 4.0 / 3.0 * s.at(0.5 * (pb + px)) {
                return false;
            }
        }
        let tiny = 1e-12 * s.at(pb).powi(2);
        let mut sets: Vec<[u32; 3]> = Vec::new();
        for &t in &self.vtris[a as usize] {
            let tri = self.tris[t as usize];
            if tri.contains(&b) {
                continue;
            }
            let old = normal(self.corners(t));
            let moved = tri.map(|v| if v == a { pb } else { self.pos[v as usize] });
            let new = normal(moved);
            // A rounding's collapse may keep a triangle as flat as it was
            // (the thin sides of a needle on its neighbours).
            let kept_flat = rounding && too_flat(self.corners(t));
            // And a triangle of the rounding, already below the absolute
            // floor (a millimetre fan of a fault fragment on a kilometre
            // target), may stay below it if it is not flat: the floor is
            // for triangles the collapse would make vanish, and these
            // are collapsed further until the rounding is gone.
            let kept_small = rounding && old.length() <= tiny && !too_flat(moved);
            if (new.length() <= tiny && !kept_small) || (too_flat(moved) && !kept_flat) {
                return false;
            }
            if old.length() > tiny && new.dot(old) <= TURN * new.length() * old.length() {
                return false;
            }
            let mut key = tri.map(|v| if v == a { b } else { v });
            key.sort_unstable();
            sets.push(key);
        }
        // No triangle may be made twice.
        for &t in &self.vtris[b as usize] {
            let mut key = self.tris[t as usize];
            if key.contains(&a) {
                continue;
            }
            key.sort_unstable();
            if sets.contains(&key) {
                return false;
            }
        }
        true
    }

    /// Whether collapsing `a` into `b` closes a rounding of the input (the
    /// rest of [`Work::can_collapse`]'s conditions still apply): two
    /// corners merge, a needle patch between two curve edges closes, or two
    /// curves a rounding apart weld across a patch.
    ///
    /// A raw Voronoi boundary has corners micrometres to centimetres
    /// apart (Voronoi vertices of nearly co-spherical sites: the curve
    /// between them is a rounding, not geology). Kept, such an edge is
    /// below what a tetrahedral mesher can resolve: on the `tests/data`
    /// project remeshed, corner pairs 2e-10 to 1.3e-9 m apart got the PLC
    /// refused, and welding them after remeshing made faces cross. The
    /// same rounding leaves needle faces: a fault or contact face a
    /// kilometre long and millimetres to centimetres wide, which the
    /// remeshing turns into one or two triangles with a short curve edge
    /// (on the 4000 m demo remeshed to 1000 m, eleven of them, with curve
    /// edges from 1 mm to 8 m), and two curves of one face may run
    /// millimetres apart (on the 1000 m demo remeshed to 250 m, 0.5 to
    /// 2.7 mm over four edges). So an edge shorter than [`CORNER_MERGE`]
    /// of the target collapses here, under the guard like every collapse.
    /// `a` must stay on every box plane it lies on (a box corner never
    /// moves, a corner on a box edge moves only along it). A patch may
    /// lose its last triangle only if it is a needle (`is_needle`:
    /// the faces of the input it stands for are that small) or another
    /// patch of the same key (regions, kind, fault, box plane) remains.
    /// A needle that was the last face of its kind between its regions
    /// takes that contact with it: the remeshing reports it
    /// ([`super::RemeshReport::closed`]); every other pair of regions that
    /// met still meets, across the same kind of face.
    fn closes_rounding(&self, s: &Sizing, a: u32, b: u32, limit: f64) -> bool {
        let (l, t) = self.length(s, a, b);
        if l >= limit * t {
            return false;
        }
        let (pa, pb) = (self.pos[a as usize], self.pos[b as usize]);
        let mut on_planes = self.vtris[a as usize]
            .iter()
            .filter_map(|&t| self.keys[self.tri_patch[t as usize] as usize].plane);
        if on_planes.any(|(k, _)| pa[k] != pb[k]) {
            return false;
        }
        let mut dying: Vec<u32> = self
            .edge_tris(a, b)
            .iter()
            .map(|&t| self.tri_patch[t as usize])
            .filter(|&p| self.patch_dies(a, b, p))
            .collect();
        dying.sort_unstable();
        dying.dedup();
        // Rare (a few per model), so a scan of the live triangles.
        dying.iter().all(|&p| {
            let key = self.keys[p as usize];
            self.is_needle(s, a, b, p)
                || self.tri_patch.iter().zip(&self.alive).any(|(&q, &live)| {
                    live && q != p
                        && dying.binary_search(&q).is_err()
                        && self.keys[q as usize] == key
                })
        })
    }

    /// How short, as a fraction of the target, edge `ab` between two
    /// corners must be for them to merge: [`CURVE_MERGE`] if it is a whole
    /// curve, else [`CORNER_MERGE`].
    fn merge_limit(&self, a: u32, b: u32) -> f64 {
        if self.corner_edges.contains_key(&edge_key(a, b)) {
            CURVE_MERGE
        } else {
            CORNER_MERGE
        }
    }

    /// Whether patch `p` is a needle at edge `ab`: its input area is
    /// below the square of [`CORNER_MERGE`] of the target there (a face a
    /// target long and a ten-thousandth of it wide, or smaller).
    fn is_needle(&self, s: &Sizing, a: u32, b: u32, p: u32) -> bool {
        let (_, t) = self.length(s, a, b);
        self.input_area[p as usize] < (CORNER_MERGE * t).powi(2)
    }

    /// Whether patch `p` has no triangle left once those on edge `ab` die.
    /// A patch is connected across edges, so if it goes on beyond the
    /// triangles on `ab` it does so through a triangle at `a` or `b`.
    fn patch_dies(&self, a: u32, b: u32, p: u32) -> bool {
        !self.vtris[a as usize]
            .iter()
            .chain(&self.vtris[b as usize])
            .any(|&u| {
                let tri = self.tris[u as usize];
                self.tri_patch[u as usize] == p && !(tri.contains(&a) && tri.contains(&b))
            })
    }

    /// A curve vertex left with no curve edge (the needle patch it
    /// bounded died in a corner merge) lies inside the one patch around
    /// it: it becomes a surface vertex of that patch.
    fn settle(&mut self, x: u32) {
        if !matches!(self.class[x as usize], Class::Curve(_)) {
            return;
        }
        let ts = &self.vtris[x as usize];
        let Some(&t0) = ts.first() else { return };
        let p = self.tri_patch[t0 as usize];
        if ts.iter().any(|&t| self.tri_patch[t as usize] != p) {
            return;
        }
        if self.nbrs(x).iter().all(|&y| !self.is_feature(x, y)) {
            self.class[x as usize] = Class::Surface(p);
        }
    }

    /// Triangles `ts` as they are now, with their patches (what an
    /// operation replaces, for the guard).
    fn placed(&self, ts: &[u32]) -> Vec<([DVec3; 3], u32)> {
        ts.iter()
            .map(|&t| (self.corners(t), self.tri_patch[t as usize]))
            .collect()
    }

    /// Whether the guard allows collapsing `a` into `b`.
    fn guard_collapse(&self, g: &mut Guard, a: u32, b: u32) -> bool {
        let around = &self.vtris[a as usize];
        let old = self.placed(around);
        let new: Vec<([u32; 3], u32)> = around
            .iter()
            .map(|&t| (self.tris[t as usize], self.tri_patch[t as usize]))
            .filter(|(tri, _)| !tri.contains(&b))
            .map(|(tri, p)| (tri.map(|v| if v == a { b } else { v }), p))
            .collect();
        // Each new triangle was `a`'s, of the same patch, with `b` for
        // `a`: only its samples at `b` are new.
        g.allows_fan(self, &old, &new, around, b)
    }

    /// Collapses `a` into `b`.
    fn collapse(&mut self, a: u32, b: u32) {
        if self.class[a as usize] == Class::Corner {
            // Edges from `a` to other corners become edges from `b` (an
            // edge `b` had already keeps its curve).
            self.corner_edges.remove(&edge_key(a, b));
            for x in self.nbrs(a) {
                if let Some(c) = self.corner_edges.remove(&edge_key(a, x)) {
                    self.corner_edges.entry(edge_key(b, x)).or_insert(c);
                }
            }
        }
        if let (Class::Curve(c), Class::Curve(d)) = (self.class[a as usize], self.class[b as usize])
        {
            if c != d || !self.is_feature(a, b) {
                // Across a needle: the curves of `a` and `b` meet at `b`
                // now, which is a corner. Its edges to corners keep their
                // curves (those of `a`'s are added below).
                for x in self.nbrs(b) {
                    if x != a && self.class[x as usize] == Class::Corner && self.is_feature(b, x) {
                        self.corner_edges.insert(edge_key(b, x), d);
                    }
                }
                self.class[b as usize] = Class::Corner;
            }
        }
        // An apex may have bounded a needle patch that dies here.
        let apexes: Vec<u32> = self
            .edge_tris(a, b)
            .iter()
            .flat_map(|&t| self.tris[t as usize])
            .filter(|&x| x != a && x != b)
            .collect();
        if let (Class::Curve(c), Class::Corner) = (self.class[a as usize], self.class[b as usize]) {
            // The curve edge from `a` to a corner becomes one between two
            // corners: remember its curve.
            for x in self.nbrs(a) {
                if x != b && self.class[x as usize] == Class::Corner && self.is_feature(a, x) {
                    self.corner_edges.insert(edge_key(b, x), c);
                }
            }
        }
        let around = std::mem::take(&mut self.vtris[a as usize]);
        for t in around {
            let tri = self.tris[t as usize];
            if tri.contains(&b) {
                self.alive[t as usize] = false;
                for v in tri {
                    if v != a {
                        self.unhook(v, t);
                    }
                }
            } else {
                self.tris[t as usize] = tri.map(|v| if v == a { b } else { v });
                self.vtris[b as usize].push(t);
            }
        }
        self.live[a as usize] = false;
        for x in apexes {
            self.settle(x);
        }
    }

    fn valence_in(&self, v: u32, patch: u32) -> i64 {
        // On the stack: the flips ask this four times for every edge.
        let mut n: smallvec::SmallVec<[u32; 24]> = self.vtris[v as usize]
            .iter()
            .filter(|&&t| self.tri_patch[t as usize] == patch)
            .flat_map(|&t| self.tris[t as usize])
            .filter(|&x| x != v)
            .collect();
        n.sort_unstable();
        n.dedup();
        n.len() as i64
    }

    fn ideal(&self, v: u32) -> i64 {
        match self.class[v as usize] {
            Class::Surface(_) => 6,
            _ => 4,
        }
    }

    /// Flips edge `ab` if that brings its four vertices closer to their
    /// ideal valences (or, with `cap`, to remove a cap: a triangle on
    /// `ab` whose apex lies a rounding away from it, whatever the
    /// valences), the new triangles stay within 90° of the old ones and
    /// the guard allows it. A cap's own normal is a rounding's, so the
    /// new triangles are compared with the other triangle only.
    fn try_flip(&mut self, g: &mut Guard, a: u32, b: u32, why: Flip) -> bool {
        let cap = match why {
            Flip::Rounding(t) => Some(t),
            _ => None,
        };
        let ts = self.edge_tris(a, b);
        if ts.len() != 2 || self.tri_patch[ts[0] as usize] != self.tri_patch[ts[1] as usize] {
            return false;
        }
        let patch = self.tri_patch[ts[0] as usize];
        // Orient: t0 = (a, b, c), t1 = (b, a, d).
        let (mut t0, mut t1) = (ts[0], ts[1]);
        let apex = |t: u32, from: u32, to: u32| -> Option<u32> {
            let tr = self.tris[t as usize];
            (0..3)
                .find(|&k| tr[k] == from && tr[(k + 1) % 3] == to)
                .map(|k| tr[(k + 2) % 3])
        };
        if apex(t0, a, b).is_none() {
            std::mem::swap(&mut t0, &mut t1);
        }
        let (Some(c), Some(d)) = (apex(t0, a, b), apex(t1, b, a)) else {
            return false;
        };
        if c == d {
            return false;
        }
        let dev = |v: u32, val: i64| (val - self.ideal(v)).abs();
        let (va, vb, vc, vd) = (
            self.valence_in(a, patch),
            self.valence_in(b, patch),
            self.valence_in(c, patch),
            self.valence_in(d, patch),
        );
        let before = dev(a, va) + dev(b, vb) + dev(c, vc) + dev(d, vd);
        let after = dev(a, va - 1) + dev(b, vb - 1) + dev(c, vc + 1) + dev(d, vd + 1);
        if why == Flip::Valence && after >= before {
            return false;
        }
        if self.nbrs(c).binary_search(&d).is_ok() {
            return false;
        }
        let p = |v: u32| self.pos[v as usize];
        let (o0, o1) = (normal(self.corners(t0)), normal(self.corners(t1)));
        let (n0, n1) = (normal([p(a), p(d), p(c)]), normal([p(d), p(b), p(c)]));
        let tiny = 1e-12 * (p(a) - p(b)).length_squared();
        if n0.length() <= tiny
            || n1.length() <= tiny
            || too_flat([p(a), p(d), p(c)])
            || too_flat([p(d), p(b), p(c)])
        {
            return false;
        }
        if why == Flip::Angle {
            let worst =
                |ps: [[DVec3; 3]; 2]| ps.map(min_angle_cos).into_iter().fold(-1.0, f64::max);
            if worst([[p(a), p(d), p(c)], [p(d), p(b), p(c)]])
                >= worst([self.corners(t0), self.corners(t1)])
            {
                return false;
            }
        }
        let turned = |n: DVec3, o: DVec3| n.dot(o) <= TURN * n.length() * o.length();
        let olds: Vec<DVec3> = [(t0, o0), (t1, o1)]
            .iter()
            .filter(|&&(t, o)| Some(t) != cap && o.length() > tiny)
            .map(|x| x.1)
            .collect();
        if [n0, n1].iter().any(|&n| olds.iter().any(|&o| turned(n, o))) || turned(n0, n1) {
            return false;
        }
        let old = [t0, t1].map(|t| (self.corners(t), patch));
        if !g.allows(
            self,
            &old,
            &[([a, d, c], patch), ([d, b, c], patch)],
            &[t0, t1],
        ) {
            return false;
        }
        self.unhook(b, t0);
        self.unhook(a, t1);
        self.tris[t0 as usize] = [a, d, c];
        self.tris[t1 as usize] = [d, b, c];
        self.vtris[d as usize].push(t0);
        self.vtris[c as usize].push(t1);
        g.update(self, t0);
        g.update(self, t1);
        true
    }

    /// Moves `v` to `q` if the guard allows it.
    pub(crate) fn guarded_move(&mut self, g: &mut Guard, v: u32, q: DVec3) -> bool {
        let around = self.vtris[v as usize].clone();
        let old = self.placed(&around);
        let p = self.pos[v as usize];
        self.pos[v as usize] = q;
        let new: Vec<([u32; 3], u32)> = around
            .iter()
            .map(|&t| (self.tris[t as usize], self.tri_patch[t as usize]))
            .collect();
        if g.allows_move(self, &old, &new, v) {
            for t in around {
                g.update(self, t);
            }
            true
        } else {
            self.pos[v as usize] = p;
            false
        }
    }

    /// Closes the needle patches (see the module docs) at the
    /// input's triangulation, before the first round: their edges shorter
    /// than [`CORNER_MERGE`] of the target collapse, shortest first, as
    /// long as any does. Done later, the rounds' splits would first fill
    /// a needle with triangles that are all too flat to collapse.
    pub fn close_needles(&mut self, s: &Sizing, g: &mut Guard, counts: &mut Counts) {
        g.rebuild(self);
        loop {
            let mut short: Vec<(f64, u32, u32)> = (0..self.tris.len())
                .filter(|&t| self.alive[t])
                .filter(|&t| {
                    let [a, b, _] = self.tris[t];
                    self.is_needle(s, a, b, self.tri_patch[t])
                })
                .flat_map(|t| {
                    let tri = self.tris[t];
                    [0, 1, 2].map(|k| edge_key(tri[k], tri[(k + 1) % 3]))
                })
                .filter_map(|(a, b)| {
                    let (l, t) = self.length(s, a, b);
                    (l < CORNER_MERGE * t).then_some((l, a, b))
                })
                .collect();
            short.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
            short.dedup();
            let mut any = false;
            for (_, a, b) in short {
                if !self.live[a as usize]
                    || !self.live[b as usize]
                    || self.edge_tris(a, b).is_empty()
                {
                    continue;
                }
                any |= self.collapse_either(s, g, a, b, counts);
            }
            if !any {
                break;
            }
        }
    }

    /// Collapses edge `ab` into one of its ends if allowed, the freer end
    /// (a surface vertex before a curve one) first; whether it did.
    fn collapse_either(
        &mut self,
        s: &Sizing,
        g: &mut Guard,
        a: u32,
        b: u32,
        counts: &mut Counts,
    ) -> bool {
        let (x, y) = if self.class[a as usize] >= self.class[b as usize] {
            (a, b)
        } else {
            (b, a)
        };
        for (from, to) in [(x, y), (y, x)] {
            if self.can_collapse(s, from, to) && self.guard_collapse(g, from, to) {
                let around = self.vtris[from as usize].clone();
                self.collapse(from, to);
                // The triangles on the edge died, the others moved.
                for t in around {
                    g.update(self, t);
                }
                counts.collapses += 1;
                return true;
            }
        }
        false
    }

    /// One round of split, collapse, flip and relaxation.
    pub fn round(&mut self, r: &Reference, s: &Sizing, g: &mut Guard, counts: &mut Counts) {
        // Once a round: every operation keeps the guard's tree exact.
        g.rebuild(self);
        // Split, longest first, until none is long (a split's halves may
        // still be long: repeat).
        for _ in 0..8 {
            let mut long: Vec<(f64, u32, u32)> = self
                .edges()
                .into_iter()
                .filter_map(|(a, b)| {
                    let (l, t) = self.length(s, a, b);
                    (l > 4.0 / 3.0 * t).then_some((l / t, a, b))
                })
                .collect();
            if long.is_empty() {
                break;
            }
            long.sort_by(|x, y| y.0.total_cmp(&x.0).then((x.1, x.2).cmp(&(y.1, y.2))));
            for (_, a, b) in long {
                if self.edge_tris(a, b).is_empty() {
                    continue;
                }
                if self.split(r, g, a, b).is_some() {
                    counts.splits += 1;
                }
            }
        }
        // Collapse, shortest first.
        let mut short: Vec<(f64, u32, u32)> = self
            .edges()
            .into_iter()
            .filter_map(|(a, b)| {
                let (l, t) = self.length(s, a, b);
                (l < 0.8 * t).then_some((l / t, a, b))
            })
            .collect();
        short.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
        for (_, a, b) in short {
            if !self.live[a as usize] || !self.live[b as usize] || self.edge_tris(a, b).is_empty() {
                continue;
            }
            let (l, t) = self.length(s, a, b);
            if l >= 0.8 * t {
                continue;
            }
            self.collapse_either(s, g, a, b, counts);
        }
        // Flip toward ideal valence.
        for (a, b) in self.edges() {
            if !self.edge_tris(a, b).is_empty() && self.try_flip(g, a, b, Flip::Valence) {
                counts.flips += 1;
            }
        }
        self.remove_caps(r, s, g, counts);
        self.open_folds(r, s, g, counts);
        // Tangential relaxation: targets in parallel, then moves judged in
        // parallel, class by class (see `relax`).
        for _ in 0..2 {
            self.relax(r, s, g, counts);
        }
        // The relaxation may leave obtuse caps: the last round's would
        // stay.
        self.remove_caps(r, s, g, counts);
    }

    /// The corners of the live triangles at any of `vertices`, but for
    /// those in `skip`: the triangles around an operation, whose hinges
    /// with its own triangles the fold tests read.
    pub(crate) fn rim(
        &self,
        vertices: impl IntoIterator<Item = u32>,
        skip: &[u32],
    ) -> Vec<[DVec3; 3]> {
        let mut ids: Vec<u32> = Vec::new();
        for v in vertices {
            for &u in &self.vtris[v as usize] {
                if !skip.contains(&u) && !ids.contains(&u) {
                    ids.push(u);
                }
            }
        }
        ids.iter().map(|&u| self.corners(u)).collect()
    }

    /// The live triangles, their patches, and positions renumbered to the
    /// live vertices used.
    pub fn compacted(&self) -> (Vec<DVec3>, Vec<[u32; 3]>, Vec<u32>, Vec<Class>) {
        let mut index = vec![u32::MAX; self.pos.len()];
        let mut pos = Vec::new();
        let mut class = Vec::new();
        let mut tris = Vec::new();
        let mut patch = Vec::new();
        for (i, t) in self.tris.iter().enumerate() {
            if !self.alive[i] {
                continue;
            }
            let mapped = t.map(|v| {
                if index[v as usize] == u32::MAX {
                    index[v as usize] = pos.len() as u32;
                    pos.push(self.pos[v as usize]);
                    class.push(self.class[v as usize]);
                }
                index[v as usize]
            });
            tris.push(mapped);
            patch.push(self.tri_patch[i]);
        }
        (pos, tris, patch, class)
    }
}

/// Remeshes boundary `b` by `rounds` rounds of [`Work::round`].
pub fn remesh(
    b: &Boundary,
    r: &Reference,
    s: &Sizing,
    g: &mut Guard,
    rounds: usize,
) -> (Work, Counts) {
    let mut w = Work::new(b);
    let mut counts = Counts::default();
    w.close_needles(s, g, &mut counts);
    for _ in 0..rounds {
        w.round(r, s, g, &mut counts);
    }
    (w, counts)
}
