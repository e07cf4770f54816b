//! Measures of a smoothed model: roughness, sites honoured (exact
//! point-in-polyhedron), self-intersections (exact, `rstar` candidates),
//! volume changes.

use super::{Roughness, SmoothReport, VolumeChange};
use crate::delaunay::pure::order::SplitMix64;
use crate::geom::intersect::triangles_meet_improperly;
use crate::geom::polyhedron::{count_crossings, RayCount};
use crate::reconstruct::Reconstruction;
use crate::topology::{FaceId, FaceKind, Model, RegionId, VertexId};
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
    let t = &model.topology;
    // Normal along the face's stored loop, and whether that loop runs
    // from `a` to `b`.
    let loop_normal = |f: FaceId, a: VertexId, b: VertexId| {
        let v = t.face_vertices(f);
        let p = |k: usize| pts[v[k].index()];
        let n = (p(1) - p(0)).cross(p(2) - p(0));
        let k = v.iter().position(|&x| x == a);
        let forward = k.is_some_and(|k| v[(k + 1) % v.len()] == b);
        (n, forward)
    };
    let (mut sum, mut max, mut n) = (0.0f64, 0.0f64, 0usize);
    for e in t.edges() {
        let fs = t.edge_faces(e);
        if fs.len() != 2 || fs[0] == fs[1] {
            continue;
        }
        if fs
            .iter()
            .any(|&f| *model.attributes.face_kind.get(f) == FaceKind::ModelBox)
        {
            continue;
        }
        let [a, b] = t.edge_vertices(e);
        let regions = [t.face_regions(fs[0]), t.face_regions(fs[1])];
        let dangling = regions.iter().any(|(front, back)| front == back);
        let (n0, fw0) = loop_normal(fs[0], a, b);
        let (n1, fw1) = loop_normal(fs[1], a, b);
        let (n0, n1) = if dangling {
            (n0, if fw0 == fw1 { -n1 } else { n1 })
        } else {
            let toward_larger = |n: DVec3, (front, back): (RegionId, RegionId)| {
                if front > back {
                    n
                } else {
                    -n
                }
            };
            (toward_larger(n0, regions[0]), toward_larger(n1, regions[1]))
        };
        if let (Some(a), Some(b)) = (n0.try_normalize(), n1.try_normalize()) {
            let angle = a.dot(b).clamp(-1.0, 1.0).acos();
            sum += angle;
            max = max.max(angle);
            n += 1;
        }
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
/// by vertex slot) and after, sites honoured, self-intersections, volumes.
pub fn measure(r: &Reconstruction, model: &Model, raw: &[DVec3], report: &mut SmoothReport) {
    let mut pts = vec![DVec3::ZERO; model.topology.vertex_slots()];
    for v in model.topology.vertices() {
        pts[v.index()] = model.position(v).expect("positions");
    }
    let cb = report.before.curvature_deviation;
    let ca = report.after.curvature_deviation;
    report.before = roughness(model, raw);
    report.after = roughness(model, &pts);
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
    report.self_intersections =
        self_intersections(&pts, &all.iter().map(|x| x.1).collect::<Vec<_>>());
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
    // A pair with both triangles in `some` is reported by the smaller one
    // only, and tested in the order (smaller, larger) as the other pairs
    // are tested (the one in `some` first): both strategies below see the
    // same pairs in the same order.
    let test = |i: usize, c: usize| triangles_meet_improperly(pts, tris[i], tris[c]);
    let per: Vec<Vec<(usize, usize)>> = if some.len() * 8 < tris.len() {
        // Few triangles moved (the untangling's later rounds): a tree of
        // those alone, and every triangle looked up in it, instead of a
        // tree of every triangle built again for each round.
        let mut unique: Vec<usize> = some.to_vec();
        unique.sort_unstable();
        unique.dedup();
        let rt = tree_of(pts, tris, &unique);
        (0..tris.len())
            .into_par_iter()
            .map(|t| {
                let mut out: Vec<(usize, usize)> = rt
                    .locate_in_envelope_intersecting(&envelope(t))
                    .map(|c| c.data)
                    .filter(|&i| i != t && !(mine[t] && t < i))
                    .filter(|&i| test(i, t))
                    .map(|i| (i.min(t), i.max(t)))
                    .collect();
                out.sort_unstable();
                out
            })
            .collect()
    } else {
        let rt = tree(pts, tris);
        some.par_iter()
            .map(|&i| {
                let mut out: Vec<(usize, usize)> = rt
                    .locate_in_envelope_intersecting(&envelope(i))
                    .filter(|c| c.data != i && !(mine[c.data] && c.data < i))
                    .filter(|c| test(i, c.data))
                    .map(|c| (i.min(c.data), i.max(c.data)))
                    .collect();
                out.sort_unstable();
                out
            })
            .collect()
    };
    let mut out: Vec<(usize, usize)> = per.into_iter().flatten().collect();
    out.sort_unstable();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn pairs_of_a_few_moved_triangles_equal_the_brute_force_pairs() {
        // 300 random triangles in a unit box: many cross. Subsets of 5
        // (the small-tree path) and of 200 (the whole tree) against every
        // pair tested directly.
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
        for some in [
            vec![3, 17, 17, 150, 299, 4],
            (0..200).map(|i| (i * 7) % 300).collect(),
        ] {
            assert_eq!(some.len() * 8 < tris.len(), some.len() == 6);
            let mut want = Vec::new();
            for i in 0..tris.len() {
                for j in i + 1..tris.len() {
                    if (some.contains(&i) || some.contains(&j))
                        && triangles_meet_improperly(&pts, tris[i], tris[j])
                    {
                        want.push((i, j));
                    }
                }
            }
            assert!(!want.is_empty());
            assert_eq!(self_intersection_pairs_of(&pts, &tris, &some), want);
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
