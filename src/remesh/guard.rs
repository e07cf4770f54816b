//! What keeps every remeshing operation faithful as it is made, not only
//! checked afterwards: a split, collapse, flip or move of [`super::pure`]
//! is made only if the triangles it makes
//!
//! * meet no other triangle improperly (exact triangle–triangle tests
//!   against the triangles near them, found in a grid kept exact);
//! * stay within the tolerance of their input patch (sampled at their
//!   vertices, edge midpoints and centroid, as [`super::check`] does);
//! * sweep over no site that was inside its formation: the parity of the
//!   crossings of a segment from the site to beyond the operation's box
//!   with the surfaces of the site's formation is the same over the old
//!   and the new triangles (exact), since the rest of the surface does
//!   not change.
//! * make no fold: every hinge at their edges (with each other and with
//!   the triangles around them) stays open to at least [`FOLD_ANGLE`],
//!   or to the sharpest hinge of the triangles they replace where that
//!   was sharper: a fold of the input may stay or open, none is made.
//!
//! Starting from the input, which meets the first three, the result does
//! too; it has no fold the input did not have.
//! On a raw Voronoi boundary (steps of a site spacing, curves and corners
//! a few centimetres apart) the local normal tests alone let folds start
//! at the curves; this guard is what stops them.

use super::extract::PatchKey;
use super::grid::{Bounds, BoxGrid};
use super::pure::Work;
use super::reference::Reference;
use crate::data::FormationId;
use crate::geom::intersect::{orient2d, triangles_meet_improperly};
use crate::geom::polyhedron::{count_crossings, RayCount};
use crate::geom::predicates::Sign;
use crate::topology::{Model, RegionId};
use glam::{DVec2, DVec3};
use rstar::primitives::GeomWithData;
use rstar::{RTree, AABB};

/// The live triangles in a grid kept exact as operations are made, the
/// sites in an R*-tree, and the tolerance.
#[derive(Debug)]
pub struct Guard<'a> {
    reference: &'a Reference,
    tolerance: f64,
    /// The live triangles by their boxes (one entry each, updated with
    /// every change: a query returns no stale or repeated entry).
    grid: BoxGrid,
    sites: Vec<(DVec3, FormationId)>,
    site_tree: RTree<GeomWithData<[f64; 3], u32>>,
    /// Formations in front of and behind each patch.
    sides: Vec<[Option<FormationId>; 2]>,
    /// Regions in front of and behind each patch.
    regions: Vec<[RegionId; 2]>,
    /// Axis and value of the box plane of each box patch.
    planes: Vec<Option<(usize, f64)>>,
    /// Operations refused, by reason: radial order, crossing, distance,
    /// site, fold.
    pub refused: [usize; 5],
}

fn envelope(points: impl IntoIterator<Item = DVec3>) -> (DVec3, DVec3) {
    points
        .into_iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p), hi.max(p))
        })
}

fn aabb((lo, hi): (DVec3, DVec3)) -> AABB<[f64; 3]> {
    AABB::from_corners(lo.to_array(), hi.to_array())
}

impl<'a> Guard<'a> {
    /// A guard of tolerance `tolerance` over `reference` (the input of
    /// `model`, whose patches are `patches`), keeping `sites` (each inside
    /// its formation in the input) inside; `air` is the exterior region's
    /// formation.
    pub fn new(
        model: &Model,
        patches: &[PatchKey],
        reference: &'a Reference,
        tolerance: f64,
        sites: &[(DVec3, FormationId)],
        air: Option<FormationId>,
    ) -> Guard<'a> {
        let formation = |r: RegionId| {
            model
                .formation(r)
                .or(if r == RegionId::EXTERIOR { air } else { None })
        };
        Guard {
            reference,
            tolerance,
            grid: BoxGrid::new(1.0),
            sites: sites.to_vec(),
            site_tree: RTree::bulk_load(
                sites
                    .iter()
                    .enumerate()
                    .map(|(i, s)| GeomWithData::new(s.0.to_array(), i as u32))
                    .collect(),
            ),
            sides: patches
                .iter()
                .map(|k| [formation(k.front), formation(k.back)])
                .collect(),
            regions: patches.iter().map(|k| [k.front, k.back]).collect(),
            planes: patches
                .iter()
                .map(|k| k.plane.map(|(axis, bits)| (axis, f64::from_bits(bits))))
                .collect(),
            refused: [0; 5],
        }
    }

    fn bounds(w: &Work, t: u32) -> Bounds {
        envelope(w.tris[t as usize].map(|v| w.pos[v as usize]))
    }

    /// Registers every live triangle of `w` afresh, in cells of the mean
    /// size of their boxes (so a typical query reads a few cells).
    pub fn rebuild(&mut self, w: &Work) {
        let live: Vec<u32> = (0..w.tris.len() as u32)
            .filter(|&t| w.alive[t as usize])
            .collect();
        let mean = live
            .iter()
            .map(|&t| {
                let (lo, hi) = Self::bounds(w, t);
                (hi - lo).max_element()
            })
            .sum::<f64>()
            / live.len().max(1) as f64;
        self.grid = BoxGrid::new(mean);
        for t in live {
            self.grid.set(t, Some(Self::bounds(w, t)));
        }
    }

    /// Registers triangle `t` of `w` where it is now, or removes it if it
    /// is dead.
    pub fn update(&mut self, w: &Work, t: u32) {
        let now = w.alive[t as usize].then(|| Self::bounds(w, t));
        self.grid.set(t, now);
    }

    /// Whether triangles `new` (vertex ids of `w`, patch each) may replace
    /// the triangles `old` (positions, patch each) of `w`, the live
    /// triangles `skip` being the ones they replace (their ids, which may
    /// already hold the new ones).
    pub fn allows(
        &mut self,
        w: &Work,
        old: &[([DVec3; 3], u32)],
        new: &[([u32; 3], u32)],
        skip: &[u32],
    ) -> bool {
        self.allows_with(w, old, new, skip, None)
    }

    /// [`Guard::allows`] for the move of vertex `moved` alone: its
    /// triangles `new` keep their ids and patches, so of their samples
    /// only those that move with it (itself, the midpoints of its edges,
    /// the centroids) are tested for the tolerance; the others are
    /// samples of live triangles already, each tested when its triangle
    /// was made, and the answer is the same.
    pub fn allows_move(
        &mut self,
        w: &Work,
        old: &[([DVec3; 3], u32)],
        new: &[([u32; 3], u32)],
        moved: u32,
    ) -> bool {
        let verdict = self.move_verdict(w, old, new, moved);
        self.count(verdict)
    }

    /// [`Guard::allows`] for a fan `new` about vertex `apex` whose other
    /// samples (its other vertices and the midpoints of the edges opposite
    /// `apex`) are samples of live triangles of the same patches already,
    /// as after collapsing an edge into `apex`: those are not tested again
    /// for the tolerance (see [`Guard::allows_move`]).
    pub fn allows_fan(
        &mut self,
        w: &Work,
        old: &[([DVec3; 3], u32)],
        new: &[([u32; 3], u32)],
        skip: &[u32],
        apex: u32,
    ) -> bool {
        debug_assert!(new.iter().all(|(t, _)| t.contains(&apex)));
        self.allows_with(w, old, new, skip, Some(apex))
    }

    /// Why [`Guard::allows_move`] would refuse (the index into
    /// [`Guard::refused`]), or `None` if it allows; counts nothing, so
    /// moves that read disjoint parts of `w` may be judged in parallel.
    pub fn move_verdict(
        &self,
        w: &Work,
        old: &[([DVec3; 3], u32)],
        new: &[([u32; 3], u32)],
        moved: u32,
    ) -> Option<usize> {
        self.verdict(w, old, new, &w.vtris[moved as usize], Some(moved))
    }

    /// Counts a refusal; whether `verdict` allowed.
    pub fn count(&mut self, verdict: Option<usize>) -> bool {
        match verdict {
            Some(reason) => {
                self.refused[reason] += 1;
                false
            }
            None => true,
        }
    }

    fn allows_with(
        &mut self,
        w: &Work,
        old: &[([DVec3; 3], u32)],
        new: &[([u32; 3], u32)],
        skip: &[u32],
        moved: Option<u32>,
    ) -> bool {
        let verdict = self.verdict(w, old, new, skip, moved);
        self.count(verdict)
    }

    fn verdict(
        &self,
        w: &Work,
        old: &[([DVec3; 3], u32)],
        new: &[([u32; 3], u32)],
        skip: &[u32],
        moved: Option<u32>,
    ) -> Option<usize> {
        if self.within_box_sides(w, old, new) {
            return None;
        }
        if !self.radial_order_kept(w, new, skip) {
            Some(0)
        } else if !folds_kept_open(w, old, new, skip) {
            Some(4)
        } else if !self.clear_of_others(w, new, skip) {
            Some(1)
        } else if !match moved {
            None => self.near_input(w, new),
            Some(v) => self.moved_near_input(w, new, v),
        } {
            Some(2)
        } else if !self.sites_kept(w, old, new) {
            Some(3)
        } else {
            None
        }
    }

    /// Whether triangles `new` stay within the tolerance of their patch
    /// (the only test a split at the exact midpoint needs: it keeps the
    /// surface as it is, but its new triangles are sampled at new points).
    /// The samples tested are those at `apex` (see [`Guard::allows_fan`]):
    /// a split's new triangles all hold its new vertex, their other
    /// vertices and edges are the split triangles'.
    pub fn allows_samples(&mut self, w: &Work, new: &[([u32; 3], u32)], apex: u32) -> bool {
        let ok = self.moved_near_input(w, new, apex);
        if !ok {
            self.refused[2] += 1;
        }
        ok
    }

    /// Whether the operation stays in box sides: every old and new
    /// triangle in a box patch and exactly in its plane, the new ones of
    /// each patch turning (exact 2-D orientation in the plane) as every
    /// old one of it does. The new triangles then tile the same polygon of
    /// the side as the old ones (a star with its centre in the kernel, or
    /// a convex quad), which no other sheet enters (a sheet meeting a side
    /// does so along a curve, the border of its patches): nothing can
    /// cross, the surface and so the sites' sides do not change, and no
    /// edge of theirs is shared by three triangles. Box sides are most of
    /// a model's area, and their exactly coplanar tests the slowest.
    fn within_box_sides(
        &self,
        w: &Work,
        old: &[([DVec3; 3], u32)],
        new: &[([u32; 3], u32)],
    ) -> bool {
        let sign = |c: [DVec3; 3], p: u32| -> Option<Sign> {
            let (k, value) = self.planes[p as usize]?;
            if c.iter().any(|x| x[k] != value) {
                return None;
            }
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            let q = |x: DVec3| DVec2::new(x[i], x[j]);
            Some(orient2d(q(c[0]), q(c[1]), q(c[2]))).filter(|&s| s != Sign::Zero)
        };
        let mut of_patch: Vec<(u32, Sign)> = Vec::with_capacity(4);
        for &(c, p) in old {
            let Some(s) = sign(c, p) else {
                return false;
            };
            match of_patch.iter().find(|x| x.0 == p) {
                Some(x) if x.1 != s => return false,
                Some(_) => {}
                None => of_patch.push((p, s)),
            }
        }
        new.iter().all(|&(t, p)| {
            let s = sign(t.map(|v| w.pos[v as usize]), p);
            s.is_some() && of_patch.iter().any(|x| x.0 == p && Some(x.1) == s)
        })
    }

    /// Whether, around every edge of `new` that three or more triangles
    /// share once they replace `skip`, each wedge between two triangles
    /// next to each other is the same region seen from both (a triangle's
    /// normal points to its patch's front region).
    fn radial_order_kept(&self, w: &Work, new: &[([u32; 3], u32)], skip: &[u32]) -> bool {
        for &(t, _) in new {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let mut on: Vec<([u32; 3], u32)> = w.vtris[a as usize]
                    .iter()
                    .filter(|&&u| !skip.contains(&u) && w.tris[u as usize].contains(&b))
                    .map(|&u| (w.tris[u as usize], w.tri_patch[u as usize]))
                    .collect();
                on.extend(new.iter().filter(|(u, _)| u.contains(&a) && u.contains(&b)));
                if on.len() >= 3 && !wedges_agree(&w.pos, a, b, &on, &self.regions) {
                    return false;
                }
            }
        }
        true
    }

    fn clear_of_others(&self, w: &Work, new: &[([u32; 3], u32)], skip: &[u32]) -> bool {
        // One query for the box of all of them (an operation's triangles
        // are a fan or a pair), then a box test per pair.
        let boxes: Vec<(DVec3, DVec3)> = new
            .iter()
            .map(|&(t, _)| envelope(t.map(|v| w.pos[v as usize])))
            .collect();
        let all = envelope(boxes.iter().flat_map(|b| [b.0, b.1]));
        let mut ids = Vec::new();
        self.grid.query(all, &mut ids);
        let near: Vec<([u32; 3], (DVec3, DVec3))> = ids
            .into_iter()
            .filter(|&u| w.alive[u as usize] && !skip.contains(&u))
            .filter_map(|u| Some((w.tris[u as usize], self.grid.get(u)?)))
            .collect();
        for (i, (&(t, _), env)) in new.iter().zip(&boxes).enumerate() {
            if new[..i]
                .iter()
                .any(|&(u, _)| triangles_meet_improperly(&w.pos, t, u))
            {
                return false;
            }
            for &(u, (lo, hi)) in &near {
                if lo.cmpgt(env.1).any() || hi.cmplt(env.0).any() {
                    continue;
                }
                if triangles_meet_improperly(&w.pos, t, u) {
                    return false;
                }
            }
        }
        true
    }

    fn near_input(&self, w: &Work, new: &[([u32; 3], u32)]) -> bool {
        let mut hint = None;
        let mut hint_patch = u32::MAX;
        new.iter().all(|&(t, p)| {
            if p != hint_patch {
                (hint, hint_patch) = (None, p);
            }
            let [a, b, c] = t.map(|v| w.pos[v as usize]);
            [
                a,
                b,
                c,
                0.5 * (a + b),
                0.5 * (b + c),
                0.5 * (c + a),
                (a + b + c) / 3.0,
            ]
            .iter()
            .all(|&x| self.reference.within_from(p, x, self.tolerance, &mut hint))
        })
    }

    /// [`Guard::near_input`] of the samples of `new` that vertex `v`
    /// carries: `v` once per patch, each of its edges' midpoints once per
    /// patch, every centroid.
    fn moved_near_input(&self, w: &Work, new: &[([u32; 3], u32)], v: u32) -> bool {
        let p = w.pos[v as usize];
        let mut seen: Vec<(u32, u32)> = Vec::with_capacity(2 * new.len() + 2);
        let mut hint = None;
        let mut hint_patch = u32::MAX;
        for &(t, patch) in new {
            if patch != hint_patch {
                (hint, hint_patch) = (None, patch);
            }
            let mut near = |x: DVec3| {
                self.reference
                    .within_from(patch, x, self.tolerance, &mut hint)
            };
            let [a, b, c] = t.map(|x| w.pos[x as usize]);
            if !near((a + b + c) / 3.0) {
                return false;
            }
            for &u in &t {
                // `u == v` stands for the sample at `v` itself.
                if seen.contains(&(patch, u)) {
                    continue;
                }
                seen.push((patch, u));
                let x = if u == v {
                    p
                } else {
                    0.5 * (p + w.pos[u as usize])
                };
                if !near(x) {
                    return false;
                }
            }
        }
        true
    }

    fn sites_kept(&self, w: &Work, old: &[([DVec3; 3], u32)], new: &[([u32; 3], u32)]) -> bool {
        if self.sites.is_empty() {
            return true;
        }
        let new: Vec<([DVec3; 3], u32)> = new
            .iter()
            .map(|&(t, p)| (t.map(|v| w.pos[v as usize]), p))
            .collect();
        let (lo, hi) = envelope(old.iter().chain(&new).flat_map(|x| x.0));
        let margin = 1e-6 * (hi - lo).length();
        let (lo, hi) = (lo - DVec3::splat(margin), hi + DVec3::splat(margin));
        for item in self.site_tree.locate_in_envelope(&aabb((lo, hi))) {
            let (s, f) = self.sites[item.data as usize];
            // The triangles of these that bound formation `f`.
            let bounding = |set: &[([DVec3; 3], u32)]| -> Vec<[DVec3; 3]> {
                set.iter()
                    .filter(|(_, p)| {
                        let [a, b] = self.sides[*p as usize];
                        a != b && (a == Some(f) || b == Some(f))
                    })
                    .map(|x| x.0)
                    .collect()
            };
            let (before, after) = (bounding(old), bounding(&new));
            if before.is_empty() && after.is_empty() {
                continue;
            }
            if !self.same_parity(s, (lo, hi), &before, &after) {
                return false;
            }
        }
        true
    }

    /// Whether a segment from `s` out of box `env` crosses `before` and
    /// `after` the same number of times modulo 2 (exact; a few directions
    /// are tried when one meets an edge or vertex, and `false` when every
    /// one does or `s` is on one of them).
    fn same_parity(
        &self,
        s: DVec3,
        (lo, hi): (DVec3, DVec3),
        before: &[[DVec3; 3]],
        after: &[[DVec3; 3]],
    ) -> bool {
        let out = 2.0 * (hi - lo).length() + self.tolerance;
        // Fixed, irrational-looking tilts: deterministic, and unlikely to
        // run along a lattice of sites.
        const DIRS: [[f64; 3]; 4] = [
            [0.013_7, 0.021_3, 1.0],
            [-0.019_1, 0.011_9, -1.0],
            [1.0, 0.017_3, -0.012_9],
            [-0.014_3, -1.0, 0.022_7],
        ];
        for d in DIRS {
            let q = s + DVec3::from_array(d) * out;
            let (RayCount::Crossings { count: a, .. }, RayCount::Crossings { count: b, .. }) = (
                count_crossings(s, q, before.iter().copied()),
                count_crossings(s, q, after.iter().copied()),
            ) else {
                continue;
            };
            return a % 2 == b % 2;
        }
        false
    }
}

/// Whether the triangles `on` (with patch) around edge `ab`, in their
/// radial order, bound the same region on both sides of every wedge
/// between neighbours (`regions[patch]` = front, back; the normal points
/// to the front).
pub fn wedges_agree(
    pos: &[DVec3],
    a: u32,
    b: u32,
    on: &[([u32; 3], u32)],
    regions: &[[RegionId; 2]],
) -> bool {
    let (pa, pb) = (pos[a as usize], pos[b as usize]);
    let d = (pb - pa).normalize_or_zero();
    let e1 = d.any_orthonormal_vector();
    let e2 = d.cross(e1);
    let mut around: Vec<(f64, RegionId, RegionId)> = on
        .iter()
        .map(|&(t, p)| {
            let apex = t.into_iter().find(|&v| v != a && v != b).unwrap_or(a);
            let u = pos[apex as usize] - pa;
            let u = u - d * u.dot(d);
            let angle = u.dot(e2).atan2(u.dot(e1));
            let [c0, c1, c2] = t.map(|v| pos[v as usize]);
            let n = (c1 - c0).cross(c2 - c0);
            // Region toward increasing angle, and toward decreasing.
            let [front, back] = regions[p as usize];
            if n.dot(d.cross(u)) > 0.0 {
                (angle, front, back)
            } else {
                (angle, back, front)
            }
        })
        .collect();
    around.sort_by(|x, y| x.0.total_cmp(&y.0));
    (0..around.len()).all(|i| {
        let next = around[(i + 1) % around.len()];
        around[i].1 == next.2
    })
}

/// The sharpest hinge the remeshing may make where none was: 10°. A raw
/// Voronoi boundary smoothed has folds (two triangles at an edge a few
/// degrees or less apart, [`crate::smooth::hinge`]); the local tests let
/// the operations make more, and Delaunay refinement does not end at
/// such an input angle (TetGen reached its Steiner cap on every remeshed
/// demo with 0° hinges in it).
pub const FOLD_ANGLE: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// Whether triangles `new` (vertex ids of `w`), replacing `old`
/// (positions) and the live triangles `skip`, keep every hinge at their
/// edges, among themselves and with the triangles around them, open to at
/// least [`FOLD_ANGLE`], or to the sharpest hinge of the old triangles
/// where that was sharper already: an operation may leave a fold of the
/// input as it was or open it, never make one or close one further.
fn folds_kept_open(
    w: &Work,
    old: &[([DVec3; 3], u32)],
    new: &[([u32; 3], u32)],
    skip: &[u32],
) -> bool {
    let rim = w.rim(new.iter().flat_map(|(t, _)| *t), skip);
    let made: Vec<[DVec3; 3]> = new
        .iter()
        .map(|(t, _)| t.map(|v| w.pos[v as usize]))
        .collect();
    let bound = FOLD_ANGLE.cos();
    let now = sharpest_hinge(&made, &rim);
    if now <= bound {
        return true;
    }
    let was: Vec<[DVec3; 3]> = old.iter().map(|x| x.0).collect();
    now <= sharpest_hinge(&was, &rim)
}

/// The cosine of the sharpest hinge ([`crate::smooth::hinge::hinge_cos`])
/// at an edge of a triangle of `set` with another of `set` or one of
/// `rim` (edges matched by their corners' coordinates, which operations
/// copy exactly); -1 (flat) when there is none.
pub(crate) fn sharpest_hinge(set: &[[DVec3; 3]], rim: &[[DVec3; 3]]) -> f64 {
    let mut sharpest = -1.0f64;
    for (i, t) in set.iter().enumerate() {
        for k in 0..3 {
            let (p, q, r) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            for u in set[i + 1..].iter().chain(rim) {
                if !(u.contains(&p) && u.contains(&q)) {
                    continue;
                }
                if let Some(&s) = u.iter().find(|&&x| x != p && x != q) {
                    sharpest = sharpest.max(crate::smooth::hinge::hinge_cos(p, q, r, s));
                }
            }
        }
    }
    sharpest
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remesh::extract::{Boundary, Class};

    /// The two stacked unit boxes with formations 0 (below z = 1) and 1,
    /// extracted, and the interface's diagonal split: its midpoint, a
    /// surface vertex at (½, ½, 1), is returned.
    fn split_interface() -> (Model, Boundary, Work, Reference, u32) {
        let (mut m, [a, b]) = crate::mesh::testing::stacked_boxes();
        m.set_formation(a, Some(FormationId(0))).unwrap();
        m.set_formation(b, Some(FormationId(1))).unwrap();
        let bd = Boundary::extract(&m);
        let r = Reference::new(&bd);
        let mut w = Work::new(&bd);
        let inner = bd
            .patches
            .iter()
            .position(|k| k.front != RegionId::EXTERIOR && k.back != RegionId::EXTERIOR)
            .unwrap() as u32;
        let t = (0..w.tris.len())
            .find(|&t| w.tri_patch[t] == inner)
            .unwrap();
        let tri = w.tris[t];
        let (x, y) = (0..3)
            .map(|k| (tri[k], tri[(k + 1) % 3]))
            .find(|&(x, y)| !w.is_feature(x, y))
            .unwrap();
        let mut g = Guard::new(&m, &bd.patches, &r, 0.5, &[], None);
        g.rebuild(&w);
        let v = w.split(&r, &mut g, x, y).unwrap();
        assert_eq!(w.class[v as usize], Class::Surface(inner));
        assert!((w.pos[v as usize] - DVec3::new(0.5, 0.5, 1.0)).length() < 1e-12);
        (m, bd, w, r, v)
    }

    /// Whether the guard lets `v` move to `q` (the move is undone).
    fn moved(w: &mut Work, g: &mut Guard, v: u32, q: DVec3) -> bool {
        let p = w.pos[v as usize];
        let ok = w.guarded_move(g, v, q);
        w.pos[v as usize] = p;
        g.rebuild(w);
        ok
    }

    #[test]
    fn a_move_over_a_site_or_through_a_face_or_off_the_input_is_refused() {
        let (m, bd, mut w, r, v) = split_interface();
        // A site of the lower box just under the interface's middle.
        let site = (DVec3::new(0.5, 0.5, 0.9), FormationId(0));
        let mut g = Guard::new(&m, &bd.patches, &r, 0.5, &[site], None);
        g.rebuild(&w);
        // Down by 0.05: within the tolerance, over no site.
        assert!(moved(&mut w, &mut g, v, DVec3::new(0.5, 0.5, 0.95)));
        // Down by 0.2: over the site.
        assert!(!moved(&mut w, &mut g, v, DVec3::new(0.5, 0.5, 0.8)));
        assert_eq!(g.refused[3], 1, "{:?}", g.refused);
        // Up by 1.2: through the top face of the box.
        assert!(!moved(&mut w, &mut g, v, DVec3::new(0.5, 0.5, 2.2)));
        assert_eq!(g.refused[1], 1, "{:?}", g.refused);
        // Without the site, down by 0.2 is within the tolerance 0.5, but
        // not within 0.1.
        let mut g = Guard::new(&m, &bd.patches, &r, 0.1, &[], None);
        g.rebuild(&w);
        assert!(!moved(&mut w, &mut g, v, DVec3::new(0.5, 0.5, 0.8)));
        assert_eq!(g.refused[2], 1, "{:?}", g.refused);
    }

    #[test]
    fn a_move_that_folds_the_surface_is_refused_one_that_opens_a_fold_is_not() {
        let (m, bd, mut w, r, v) = split_interface();
        let mut g = Guard::new(&m, &bd.patches, &r, 0.5, &[], None);
        g.rebuild(&w);
        // A vertex halfway from the interface's middle to a corner; moved
        // in the plane past the middle, its fan folds over the middle's
        // triangles (hinges of 0° at edges inside the patch, where no
        // radial order is tested): the first test that fails is the fold
        // test.
        let x = w.nbrs(v)[0];
        let u = w.split(&r, &mut g, v, x).unwrap();
        let (half, past) = (
            w.pos[u as usize],
            2.0 * w.pos[v as usize] - w.pos[u as usize],
        );
        g.rebuild(&w);
        assert!(!moved(&mut w, &mut g, u, past));
        assert_eq!(g.refused, [0, 0, 0, 0, 1]);
        // Placed there by hand (a fold of the input), the move back opens
        // every hinge and is allowed.
        w.pos[u as usize] = past;
        g.rebuild(&w);
        assert!(moved(&mut w, &mut g, u, half));
        assert_eq!(g.refused, [0, 0, 0, 0, 1]);
    }

    #[test]
    fn the_sharpest_hinge_is_the_smallest_angle_at_a_shared_edge() {
        let t = 10f64.to_radians();
        let (a, b) = (DVec3::ZERO, DVec3::X);
        let p = DVec3::Y;
        let q = DVec3::new(0.3, t.cos(), t.sin());
        let flat = DVec3::new(0.7, -1.0, 0.0);
        // Within the set, with the rim, and none (two triangles sharing a
        // vertex only).
        let c = sharpest_hinge(&[[a, b, p], [b, a, q]], &[]);
        assert!((c - t.cos()).abs() < 1e-12, "{c}");
        let c = sharpest_hinge(&[[a, b, p]], &[[b, a, flat], [a, b, q]]);
        assert!((c - t.cos()).abs() < 1e-12, "{c}");
        let c = sharpest_hinge(&[[a, b, p]], &[[a, flat, DVec3::Z]]);
        assert_eq!(c, -1.0);
    }

    #[test]
    fn a_split_whose_triangles_would_leave_the_tolerance_is_not_made() {
        let (m, bd, mut w, r, v) = split_interface();
        // The interface's middle vertex 0.3 above the input (placed by
        // hand), the tolerance 0.1: every split of an edge at it, at the
        // projection or the midpoint, makes a new sample 0.15 above (the
        // midpoint of the new vertex and this one, or the new vertex).
        // Only the samples a split makes are tested: the others are its
        // triangles', tested when they were made.
        w.pos[v as usize].z = 1.3;
        let mut g = Guard::new(&m, &bd.patches, &r, 0.1, &[], None);
        g.rebuild(&w);
        let x = w.nbrs(v)[0];
        let before = w.clone();
        assert_eq!(w.split(&r, &mut g, v, x), None);
        assert_eq!(g.refused[2], 2, "{:?}", g.refused);
        // Undone exactly: the same vertices, triangles and fans.
        assert_eq!(w.pos, before.pos);
        assert_eq!(w.class, before.class);
        assert_eq!(w.live, before.live);
        assert_eq!(w.tris, before.tris);
        assert_eq!(w.tri_patch, before.tri_patch);
        assert_eq!(w.alive, before.alive);
        let fans = |w: &Work| -> Vec<Vec<u32>> {
            w.vtris
                .iter()
                .map(|f| {
                    let mut f = f.clone();
                    f.sort_unstable();
                    f
                })
                .collect()
        };
        assert_eq!(fans(&w), fans(&before));
        // Within a tolerance of 0.5 the same split is made.
        let mut g = Guard::new(&m, &bd.patches, &r, 0.5, &[], None);
        g.rebuild(&w);
        assert!(w.split(&r, &mut g, v, x).is_some());
    }

    #[test]
    fn the_wedges_around_an_edge_agree_only_in_the_right_order() {
        // Three sheets around the z axis at 0°, 120° and 240°, between
        // regions 1|2, 2|3 and 3|1: each normal (a triangle (0, 1, apex)
        // has normal d × u) points toward increasing angle.
        let r = RegionId;
        let pos = vec![
            DVec3::ZERO,
            DVec3::Z,
            DVec3::X,
            DVec3::new(-0.5, 0.75f64.sqrt(), 0.0),
            DVec3::new(-0.5, -(0.75f64.sqrt()), 0.0),
        ];
        // Patch k: front (toward increasing angle), back.
        let regions = vec![[r(2), r(1)], [r(3), r(2)], [r(1), r(3)]];
        let on = [([0, 1, 2], 0), ([0, 1, 3], 1), ([0, 1, 4], 2)];
        assert!(wedges_agree(&pos, 0, 1, &on, &regions));
        // The second sheet turned the other way round: its front faces
        // backwards, the wedges disagree.
        let turned = [([0, 1, 2], 0), ([1, 0, 3], 1), ([0, 1, 4], 2)];
        assert!(!wedges_agree(&pos, 0, 1, &turned, &regions));
        // The sheets of 2|3 and 3|1 swapped in angle.
        let swapped = [([0, 1, 2], 0), ([0, 1, 4], 1), ([0, 1, 3], 2)];
        assert!(!wedges_agree(&pos, 0, 1, &swapped, &regions));
    }
}
