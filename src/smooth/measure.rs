//! Measures of a smoothed model: roughness, sites honoured (exact
//! point-in-polyhedron), self-intersections (exact, `rstar` candidates),
//! volume changes.

use super::{Roughness, SmoothReport, VolumeChange};
use crate::delaunay::pure::order::SplitMix64;
use crate::geom::intersect::triangles_meet_improperly;
use crate::geom::polyhedron::{count_crossings, RayCount};
use crate::reconstruct::Reconstruction;
use crate::topology::{FaceId, FaceKind, Model, RegionId};
use glam::DVec3;
use rayon::prelude::*;
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};

pub(crate) type Boxed = GeomWithData<Rectangle<[f64; 3]>, usize>;

/// The triangles of a triangulated model: face and corner vertex indices.
pub fn triangles(model: &Model) -> Vec<(FaceId, [u32; 3])> {
    model
        .topology
        .faces()
        .filter_map(|f| {
            let v = model.topology.face_vertices(f);
            (v.len() == 3).then(|| (f, [v[0].0, v[1].0, v[2].0]))
        })
        .collect()
}

pub(crate) fn tree(pts: &[DVec3], tris: &[[u32; 3]]) -> RTree<Boxed> {
    let all: Vec<usize> = (0..tris.len()).collect();
    tree_of(pts, tris, &all)
}

/// An R*-tree of the bounding boxes of triangles `which`, each holding its
/// index.
fn tree_of(pts: &[DVec3], tris: &[[u32; 3]], which: &[usize]) -> RTree<Boxed> {
    let items = which
        .iter()
        .map(|&i| {
            let p = tris[i].map(|v| pts[v as usize]);
            let lo = p[0].min(p[1]).min(p[2]);
            let hi = p[0].max(p[1]).max(p[2]);
            GeomWithData::new(Rectangle::from_corners(lo.to_array(), hi.to_array()), i)
        })
        .collect();
    RTree::bulk_load(items)
}

/// Dihedral angles between adjacent triangles of one interface (edges with
/// two faces, neither a box face), with positions `pts` (by vertex slot).
///
/// A face between two regions is oriented toward the larger region id, so
/// both faces of an interface edge agree. A dangling face (a fault ending
/// inside one region) has the same region on both sides and no such
/// orientation; an edge with a dangling face takes the second face's
/// normal consistent with the first one's through the edge (their loops
/// run along the edge in opposite directions), as for any orientable
/// sheet, so the angle is the bend of the fault and not an artefact of
/// how its loops happen to be stored.
pub fn roughness(model: &Model, pts: &[DVec3]) -> Roughness {
    roughness_at(&hinges(model), pts)
}

/// An interface edge of [`roughness`]: the first three corners of each of
/// its two faces (by vertex slot) and whether that face's loop normal is
/// reversed to agree with the other's. It depends on the topology alone,
/// so one list serves the positions before and after smoothing.
struct Hinge {
    corners: [[usize; 3]; 2],
    reversed: [bool; 2],
}

/// The [`Hinge`]s of `model`, in edge order.
fn hinges(model: &Model) -> Vec<Hinge> {
    let t = &model.topology;
    let edges: Vec<_> = t.edges().collect();
    edges
        .par_iter()
        .filter_map(|&e| {
            let fs = t.edge_faces(e);
            if fs.len() != 2 || fs[0] == fs[1] {
                return None;
            }
            if fs
                .iter()
                .any(|&f| *model.attributes.face_kind.get(f) == FaceKind::ModelBox)
            {
                return None;
            }
            let [a, b] = t.edge_vertices(e);
            // The face's first three corners, and whether its stored loop
            // runs from `a` to `b`.
            let face = |f: FaceId| {
                let v = t.face_vertices(f);
                let k = v.iter().position(|&x| x == a);
                let forward = k.is_some_and(|k| v[(k + 1) % v.len()] == b);
                ([v[0].index(), v[1].index(), v[2].index()], forward)
            };
            let ((c0, fw0), (c1, fw1)) = (face(fs[0]), face(fs[1]));
            let regions = [t.face_regions(fs[0]), t.face_regions(fs[1])];
            let reversed = if regions.iter().any(|(front, back)| front == back) {
                [false, fw0 == fw1]
            } else {
                // Toward the larger region id.
                regions.map(|(front, back)| front <= back)
            };
            Some(Hinge {
                corners: [c0, c1],
                reversed,
            })
        })
        .collect()
}

/// [`roughness`] of the hinges `hs` at positions `pts`.
fn roughness_at(hs: &[Hinge], pts: &[DVec3]) -> Roughness {
    let normal = |h: &Hinge, s: usize| {
        let p = h.corners[s].map(|v| pts[v]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        if h.reversed[s] {
            -n
        } else {
            n
        }
    };
    let angles: Vec<Option<f64>> = hs
        .par_iter()
        .map(|h| {
            let (a, b) = (normal(h, 0).try_normalize()?, normal(h, 1).try_normalize()?);
            Some(a.dot(b).clamp(-1.0, 1.0).acos())
        })
        .collect();
    // Summed in edge order, so the mean does not depend on the threads.
    let (mut sum, mut max, mut n) = (0.0f64, 0.0f64, 0usize);
    for angle in angles.into_iter().flatten() {
        sum += angle;
        max = max.max(angle);
        n += 1;
    }
    Roughness {
        mean_dihedral: if n > 0 { sum / n as f64 } else { 0.0 },
        max_dihedral: max,
        curvature_deviation: 0.0,
    }
}

/// Triangles of every region, oriented outward (the back region of a face
/// takes it as given, the front one reversed; dangling faces cancel and are
/// left out).
pub(crate) fn region_triangles(
    model: &Model,
    tris: &[(FaceId, [u32; 3])],
) -> (Vec<[u32; 3]>, Vec<RegionId>) {
    let mut out = Vec::new();
    let mut region = Vec::new();
    for &(f, t) in tris {
        let (front, back) = model.topology.face_regions(f);
        if front == back {
            continue;
        }
        if back != RegionId::EXTERIOR {
            out.push(t);
            region.push(back);
        }
        if front != RegionId::EXTERIOR {
            out.push([t[0], t[2], t[1]]);
            region.push(front);
        }
    }
    (out, region)
}

/// Whether `s` is strictly inside the closed oriented surface made of the
/// triangles labelled `region` (a region, or any label a caller gives the
/// outward triangles of several regions, e.g. their formation): the signed count of crossings of a segment from
/// `s` to a point beyond `bounds` (the box of every triangle; exact
/// `orient3d`), retried in another direction when it meets an edge or a
/// vertex; `false` when `s` lies on the surface or every ray was
/// degenerate. The segment runs nearly along an axis (a random tilt of at
/// most 1/64) toward the nearest box side first, so its bounding box, and
/// the `rstar` candidates, stay a thin column rather than a large part of
/// the model.
#[allow(clippy::too_many_arguments)] // the surface's parts, borrowed as built
pub(crate) fn inside<L: PartialEq>(
    s: DVec3,
    region: L,
    pts: &[DVec3],
    tris: &[[u32; 3]],
    regions: &[L],
    tree: &RTree<Boxed>,
    bounds: (DVec3, DVec3),
    seed: u64,
) -> bool {
    let mut rng = SplitMix64(seed);
    let (lo, hi) = bounds;
    let margin = 0.01 * (hi - lo).length() + 1.0;
    // The six axis directions, nearest box side first.
    let mut sides: Vec<(f64, usize, f64)> = (0..3)
        .flat_map(|k| [(s[k] - lo[k], k, -1.0), (hi[k] - s[k], k, 1.0)])
        .collect();
    sides.sort_by(|a, b| a.0.total_cmp(&b.0));
    'ray: for attempt in 0..16 {
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
        let (_, axis, sign) = sides[attempt % 6];
        let mut dir = DVec3::new(u(), u(), u()) / 64.0;
        dir[axis] = sign;
        // Far enough along the axis to leave the box by the margin.
        let along = if sign > 0.0 {
            hi[axis] - s[axis]
        } else {
            s[axis] - lo[axis]
        };
        let q = s + dir * (along.max(0.0) + margin);
        let env = AABB::from_corners(s.min(q).to_array(), s.max(q).to_array());
        let candidates = tree
            .locate_in_envelope_intersecting(&env)
            .filter(|c| regions[c.data] == region)
            .map(|c| tris[c.data].map(|v| pts[v as usize]));
        match count_crossings(s, q, candidates) {
            RayCount::Crossings { winding, .. } => return winding != 0,
            RayCount::OnSurface => return false,
            RayCount::Degenerate => continue 'ray,
        }
    }
    false
}

/// Fills the measures of `report`: roughness before (raw positions `raw`,
/// by vertex slot) and after, sites honoured, self-intersections, folds,
/// volumes.
pub fn measure(r: &Reconstruction, model: &Model, raw: &[DVec3], report: &mut SmoothReport) {
    let mut pts = vec![DVec3::ZERO; model.topology.vertex_slots()];
    for v in model.topology.vertices() {
        pts[v.index()] = model.position(v).expect("positions");
    }
    let cb = report.before.curvature_deviation;
    let ca = report.after.curvature_deviation;
    let hs = hinges(model);
    report.before = roughness_at(&hs, raw);
    report.after = roughness_at(&hs, &pts);
    report.before.curvature_deviation = cb;
    report.after.curvature_deviation = ca;
    let all = triangles(model);
    report.triangles = all.len();
    let (tris, regions) = region_triangles(model, &all);
    let rt = tree(&pts, &tris);
    let bounds = tris.iter().flatten().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), &v| (lo.min(pts[v as usize]), hi.max(pts[v as usize])),
    );
    let tested: Vec<(u32, RegionId)> = super::mesh::site_points(r)
        .into_iter()
        .filter(|&(_, g)| g != RegionId::EXTERIOR)
        .collect();
    report.sites_tested = tested.len();
    report.sites_honoured = tested
        .par_iter()
        .filter(|&&(p, g)| {
            inside(
                r.frame.to_model(super::mesh::point_position(r, p)),
                g,
                &pts,
                &tris,
                &regions,
                &rt,
                bounds,
                p as u64,
            )
        })
        .count();
    let corners: Vec<[u32; 3]> = all.iter().map(|x| x.1).collect();
    report.self_intersections = self_intersections(&pts, &corners);
    report.folds = super::hinge::folds(&pts, &corners, super::hinge::FOLD_ANGLE);
    report.volumes = r
        .model
        .topology
        .regions()
        .filter(|&g| g != RegionId::EXTERIOR)
        .map(|g| VolumeChange {
            region: g,
            before: r.model.region_volume(g).unwrap_or(f64::NAN),
            after: model.region_volume(g).unwrap_or(f64::NAN),
        })
        .collect();
}

/// Pairs of triangles (corner indices into `pts`) that meet other than in
/// their shared vertices and edge (exact).
pub fn self_intersections(pts: &[DVec3], tris: &[[u32; 3]]) -> usize {
    self_intersection_pairs(pts, tris).len()
}

/// The pairs `(i, j)`, `i < j`, of [`self_intersections`], sorted.
pub fn self_intersection_pairs(pts: &[DVec3], tris: &[[u32; 3]]) -> Vec<(usize, usize)> {
    let all: Vec<usize> = (0..tris.len()).collect();
    self_intersection_pairs_of(pts, tris, &all)
}

/// The pairs `(i, j)`, `i < j`, of triangles that meet improperly with at
/// least one of them in `some`, sorted: what changes when only the
/// triangles of `some` moved (the untangling retests those alone).
///
/// ```
/// use glam::DVec3;
/// use terrane::smooth::measure::self_intersection_pairs_of;
/// // Two triangles crossing each other, and one far away.
/// let pts = [
///     DVec3::new(0.0, 0.0, 0.0), DVec3::new(2.0, 0.0, 0.0), DVec3::new(0.0, 2.0, 0.0),
///     DVec3::new(0.5, 0.5, -1.0), DVec3::new(0.5, 0.5, 1.0), DVec3::new(3.0, 3.0, 0.0),
///     DVec3::new(9.0, 9.0, 9.0), DVec3::new(9.5, 9.0, 9.0), DVec3::new(9.0, 9.5, 9.0),
/// ];
/// let tris = [[0, 1, 2], [3, 4, 5], [6, 7, 8]];
/// assert_eq!(self_intersection_pairs_of(&pts, &tris, &[1]), vec![(0, 1)]);
/// assert!(self_intersection_pairs_of(&pts, &tris, &[2]).is_empty());
/// ```
pub fn self_intersection_pairs_of(
    pts: &[DVec3],
    tris: &[[u32; 3]],
    some: &[usize],
) -> Vec<(usize, usize)> {
    ContactSearch::default().pairs_of(pts, tris, some)
}

/// The improper contacts of a triangle set whose corners move a few at a
/// time, round after round (the untangling): one R*-tree of every
/// triangle, built once, and a small tree of the triangles that moved
/// since (*stale* in the big one), rebuilt each round. A round then costs
/// lookups for the moved triangles alone, not a pass over all of them.
/// When the stale triangles pass 1/8 of all, the big tree is built again.
#[derive(Default)]
pub(crate) struct ContactSearch {
    full: Option<RTree<Boxed>>,
    stale: Vec<bool>,
    stale_list: Vec<usize>,
}

impl ContactSearch {
    /// [`self_intersection_pairs_of`] at the current `pts`; `some` must
    /// hold every triangle with a corner moved since the last call (the
    /// triangles of `tris` never change).
    pub(crate) fn pairs_of(
        &mut self,
        pts: &[DVec3],
        tris: &[[u32; 3]],
        some: &[usize],
    ) -> Vec<(usize, usize)> {
        self.stale.resize(tris.len(), false);
        for &i in some {
            if !std::mem::replace(&mut self.stale[i], true) {
                self.stale_list.push(i);
            }
        }
        if self.full.is_none() || self.stale_list.len() * 8 >= tris.len() {
            self.full = Some(tree(pts, tris));
            for &i in &self.stale_list {
                self.stale[i] = false;
            }
            self.stale_list.clear();
        }
        let (full, stale) = (self.full.as_ref().expect("built above"), &self.stale);
        let small = tree_of(pts, tris, &self.stale_list);
        let mut mine = vec![false; tris.len()];
        for &i in some {
            mine[i] = true;
        }
        let envelope = |i: usize| {
            let p = tris[i].map(|v| pts[v as usize]);
            AABB::from_corners(
                p[0].min(p[1]).min(p[2]).to_array(),
                p[0].max(p[1]).max(p[2]).to_array(),
            )
        };
        // A pair with both triangles in `some` is reported by the smaller
        // one only; the one in `some` is tested first.
        let per: Vec<Vec<(usize, usize)>> = some
            .par_iter()
            .map(|&i| {
                let env = envelope(i);
                let mut out: Vec<(usize, usize)> = full
                    .locate_in_envelope_intersecting(&env)
                    .map(|c| c.data)
                    .filter(|&c| !stale[c])
                    .chain(small.locate_in_envelope_intersecting(&env).map(|c| c.data))
                    .filter(|&c| c != i && !(mine[c] && c < i))
                    .filter(|&c| triangles_meet_improperly(pts, tris[i], tris[c]))
                    .map(|c| (i.min(c), i.max(c)))
                    .collect();
                out.sort_unstable();
                out
            })
            .collect();
        let mut out: Vec<(usize, usize)> = per.into_iter().flatten().collect();
        out.sort_unstable();
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::VertexId;

    /// The unit cube as 12 outward triangles of region 1 (`region_triangles`
    /// orientation: region on the back side).
    fn cube() -> (Vec<DVec3>, Vec<[u32; 3]>, Vec<RegionId>) {
        let pts: Vec<DVec3> = (0..8)
            .map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64))
            .collect();
        // Each side as two triangles, counter-clockwise seen from outside.
        let quads = [
            [0, 2, 3, 1], // z = 0
            [4, 5, 7, 6], // z = 1
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ];
        let mut tris = Vec::new();
        for q in quads {
            tris.push([q[0], q[1], q[2]]);
            tris.push([q[0], q[2], q[3]]);
        }
        let regions = vec![RegionId(1); tris.len()];
        (pts, tris, regions)
    }

    /// Every pair of `tris` with one triangle in `some` that meets
    /// improperly, tested directly.
    fn brute_pairs(pts: &[DVec3], tris: &[[u32; 3]], some: &[usize]) -> Vec<(usize, usize)> {
        let mut want = Vec::new();
        for i in 0..tris.len() {
            for j in i + 1..tris.len() {
                if (some.contains(&i) || some.contains(&j))
                    && triangles_meet_improperly(pts, tris[i], tris[j])
                {
                    want.push((i, j));
                }
            }
        }
        want
    }

    #[test]
    fn pairs_of_moved_triangles_equal_the_brute_force_pairs_round_after_round() {
        // 300 random triangles in a unit box: many cross. One search is
        // kept over rounds that move a few triangles (the small tree of
        // stale ones), many (the big tree rebuilt) and a few again, and
        // each round is checked against every pair tested directly.
        let mut rng = SplitMix64(11);
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let mut pts = Vec::new();
        let mut tris = Vec::new();
        for t in 0..300u32 {
            let c = DVec3::new(u(), u(), u());
            for _ in 0..3 {
                pts.push(c + DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * 0.5);
            }
            tris.push([3 * t, 3 * t + 1, 3 * t + 2]);
        }
        let mut search = ContactSearch::default();
        let all: Vec<usize> = (0..tris.len()).collect();
        assert_eq!(
            search.pairs_of(&pts, &tris, &all),
            brute_pairs(&pts, &tris, &all)
        );
        let rounds: Vec<Vec<usize>> = vec![
            vec![3, 17, 17, 150, 299, 4],
            vec![5, 17, 200],
            (0..200).map(|i| (i * 7) % 300).collect(),
            vec![3, 9],
            vec![150],
        ];
        for (r, some) in rounds.iter().enumerate() {
            // Move the triangles of this round: a shift of the first
            // corner, and a swing of the whole triangle for every other.
            for &t in some {
                let shift = DVec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * 0.3;
                for k in 0..if r % 2 == 0 { 1 } else { 3 } {
                    pts[tris[t][k] as usize] += shift;
                }
            }
            let want = brute_pairs(&pts, &tris, some);
            assert!(!want.is_empty());
            assert_eq!(search.pairs_of(&pts, &tris, some), want, "round {r}");
            assert_eq!(self_intersection_pairs_of(&pts, &tris, some), want);
        }
    }

    #[test]
    fn point_in_polyhedron_inside_outside_and_on_the_surface() {
        let (pts, tris, regions) = cube();
        let rt = tree(&pts, &tris);
        let b = (DVec3::ZERO, DVec3::ONE);
        let at = |p: DVec3, seed| inside(p, RegionId(1), &pts, &tris, &regions, &rt, b, seed);
        for seed in 0..20 {
            assert!(at(DVec3::splat(0.5), seed));
            assert!(at(DVec3::new(0.01, 0.99, 0.5), seed));
            assert!(!at(DVec3::new(1.5, 0.5, 0.5), seed));
            assert!(!at(DVec3::new(-0.2, 0.5, 0.5), seed));
            // On a side: not strictly inside.
            assert!(!at(DVec3::new(0.5, 0.5, 1.0), seed));
        }
        // Another region's triangles do not count.
        assert!(!inside(
            DVec3::splat(0.5),
            RegionId(2),
            &pts,
            &tris,
            &regions,
            &rt,
            b,
            1
        ));
    }

    /// Two triangles of a flat fault sheet dangling in one region, folded
    /// by `fold` radians about their shared edge, with the second one's
    /// loop stored either way round.
    fn dangling_pair(fold: f64, flip: bool) -> (Model, Vec<DVec3>) {
        let mut m = Model::new();
        let g = m.topology.make_region();
        let v: Vec<VertexId> = [
            DVec3::ZERO,
            DVec3::X,
            DVec3::new(0.5, 1.0, 0.0),
            DVec3::new(0.5, -fold.cos(), fold.sin()),
        ]
        .into_iter()
        .map(|p| m.add_vertex(p))
        .collect();
        m.add_face_of_kind(&[v[0], v[1], v[2]], g, g, FaceKind::Fault)
            .unwrap();
        let second = if flip {
            [v[0], v[1], v[3]]
        } else {
            [v[1], v[0], v[3]]
        };
        m.add_face_of_kind(&second, g, g, FaceKind::Fault).unwrap();
        let mut pts = vec![DVec3::ZERO; m.topology.vertex_slots()];
        for x in m.topology.vertices() {
            pts[x.index()] = m.position(x).unwrap();
        }
        (m, pts)
    }

    #[test]
    fn a_dangling_sheet_is_measured_by_its_bend_whatever_its_loops() {
        for flip in [false, true] {
            let (m, pts) = dangling_pair(0.0, flip);
            let r = roughness(&m, &pts);
            assert!(
                r.mean_dihedral.abs() < 1e-12,
                "flat sheet, flip {flip}: {r:?}"
            );
            let (m, pts) = dangling_pair(0.3, flip);
            let r = roughness(&m, &pts);
            assert!(
                (r.max_dihedral - 0.3).abs() < 1e-9,
                "folded, flip {flip}: {r:?}"
            );
        }
    }
}
