//! Facet slivers: tetrahedra of the pure mesh with two faces on one PLC
//! facet (or on two facets of one plane, exactly flat). Their four vertices lie in the facet's plane (to the rounding of
//! Steiner points on a slanted facet), so they are flat: zero volume, a
//! dihedral angle of 0° and one of 180°, a singular element for any solver.
//!
//! They come from co-circular points of a facet: the facet's triangulation
//! takes one diagonal of the quadrilateral `pqrs`, the tetrahedralisation
//! the other (its in-sphere test sees points lifted off the plane by
//! rounding, or breaks the tie by its perturbation), and the sliver
//! `pqrs` joins the two, so the facet's triangles are faces of the mesh and
//! recovery sees nothing missing. Sliver removal (step 7) cannot move them:
//! all four vertices are on the boundary. On the remeshed 1000 m demo at
//! radius–edge 1.4 there were 61 of them.
//!
//! The repair is a 3–2 flip about the sliver's other diagonal `qs`: when
//! the two cells across its off-facet faces `pqs` and `qrs` share their
//! fourth vertex `a` (so `qs` has exactly these three cells around it) and
//! lie in the sliver's region, the three cells are the pyramid over `pqrs`
//! with apex `a`, and they become the two cells `pqr·a` and `prs·a` on the
//! facet's own triangles. The pyramid's outer faces, the facet's triangles
//! and every other cell are unchanged, so the mesh stays conforming with the
//! same regions and volumes; both new cells must be positively oriented
//! (exact `orient3d`), else the sliver is left and counted.

use super::TetMesh;
use crate::delaunay::mesh::FACET_VERTICES;
use crate::geom::orient3d;
use crate::geom::predicates::Sign;
use glam::DVec3;
use std::collections::HashMap;

/// What [`remove_facet_slivers`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FacetSlivers {
    /// Slivers removed by a 3–2 flip.
    pub removed: usize,
    /// Slivers left (their neighbours are not a pyramid over them).
    pub left: usize,
    /// Change in the number of cells the caller's test calls bad, and in
    /// those of them it calls kept (see [`remove_facet_slivers`]).
    pub bad_change: [isize; 2],
}

fn key(mut f: [u32; 3]) -> [u32; 3] {
    f.sort_unstable();
    f
}

/// The four faces of cell `t`.
fn faces(t: [u32; 4]) -> [[u32; 3]; 4] {
    FACET_VERTICES.map(|f| f.map(|k| t[k]))
}

/// Cell `f + a`, ordered to be positively oriented, if it is.
fn cell(mesh: &TetMesh, f: [u32; 3], a: u32) -> Option<[u32; 4]> {
    let p = |v: u32| mesh.points[v as usize];
    match orient3d(p(f[0]), p(f[1]), p(f[2]), p(a)) {
        Sign::Positive => Some([f[0], f[1], f[2], a]),
        Sign::Negative => Some([f[0], f[2], f[1], a]),
        Sign::Zero => None,
    }
}

/// The faces of `mesh` on facets, with their facets.
fn facet_faces(mesh: &TetMesh) -> HashMap<[u32; 3], u32> {
    mesh.boundary
        .iter()
        .map(|f| (key(f.vertices), f.facet))
        .collect()
}

/// The positions in `faces(t)` of the two faces of cell `t` on one facet,
/// or on two facets with `t` exactly flat (two facets of one plane: box
/// sides are several facets), if `t` is such a sliver.
fn sliver_faces(
    mesh: &TetMesh,
    on_facet: &HashMap<[u32; 3], u32>,
    t: [u32; 4],
) -> Option<[usize; 2]> {
    let fs = faces(t);
    let on: Vec<usize> = (0..4)
        .filter(|&k| on_facet.contains_key(&key(fs[k])))
        .collect();
    let [k1, k2] = on[..] else { return None };
    let p = |v: u32| mesh.points[v as usize];
    let flat = on_facet[&key(fs[k1])] == on_facet[&key(fs[k2])]
        || orient3d(p(t[0]), p(t[1]), p(t[2]), p(t[3])) == Sign::Zero;
    flat.then_some([k1, k2])
}

/// The number of facet slivers in `mesh` (see the module docs): a check
/// of any mesher's output.
pub fn count_facet_slivers(mesh: &TetMesh) -> usize {
    let on_facet = facet_faces(mesh);
    mesh.tets
        .iter()
        .filter(|&&t| sliver_faces(mesh, &on_facet, t).is_some())
        .count()
}

/// Removes the facet slivers of `mesh` that a 3–2 flip removes (see the
/// module docs), repeating until none does; the cells keep their regions.
/// `bad` judges a cell (corners, region) as a refinement does: `None`
/// fine, `Some(kept)` above a bound (`kept` when the small-feature rule
/// keeps it); the report gives the change of both counts, so a mesher's
/// count of the cells left above its bounds stays its output's.
pub fn remove_facet_slivers(
    mesh: &mut TetMesh,
    bad: &dyn Fn([DVec3; 4], u32) -> Option<bool>,
) -> FacetSlivers {
    let on_facet = facet_faces(mesh);
    let mut out = FacetSlivers::default();
    let mut judge = |m: &TetMesh, t: [u32; 4], r: u32, sign: isize| {
        if let Some(kept) = bad(t.map(|v| m.points[v as usize]), r) {
            out.bad_change[0] += sign;
            out.bad_change[1] += sign * isize::from(kept);
        }
    };
    loop {
        let mut across: HashMap<[u32; 3], Vec<usize>> = HashMap::new();
        for (i, &t) in mesh.tets.iter().enumerate() {
            for f in faces(t) {
                across.entry(key(f)).or_default().push(i);
            }
        }
        let n = mesh.tets.len();
        let (mut dead, mut touched) = (vec![false; n], vec![false; n]);
        let (mut left, mut flipped) = (0, 0);
        for i in 0..n {
            let t = mesh.tets[i];
            let fs = faces(t);
            let Some(on) = sliver_faces(mesh, &on_facet, t) else {
                continue;
            };
            if touched[i] {
                continue;
            }
            // The off-facet faces, the cells across them and their apexes.
            let off: Vec<[u32; 3]> = (0..4).filter(|k| !on.contains(k)).map(|k| fs[k]).collect();
            let nbr = |f: [u32; 3]| across[&key(f)].iter().copied().find(|&j| j != i);
            let apex = |j: usize, f: [u32; 3]| mesh.tets[j].into_iter().find(|v| !f.contains(v));
            let region = mesh.tet_region[i];
            let pyramid = match (nbr(off[0]), nbr(off[1])) {
                (Some(u1), Some(u2))
                    if !touched[u1]
                        && !touched[u2]
                        && mesh.tet_region[u1] == region
                        && mesh.tet_region[u2] == region =>
                {
                    match (apex(u1, off[0]), apex(u2, off[1])) {
                        (Some(a1), Some(a2)) if a1 == a2 => Some((u1, u2, a1)),
                        _ => None,
                    }
                }
                _ => None,
            };
            let Some((u1, u2, a)) = pyramid else {
                left += 1;
                continue;
            };
            let (Some(n1), Some(n2)) = (cell(mesh, fs[on[0]], a), cell(mesh, fs[on[1]], a)) else {
                left += 1;
                continue;
            };
            for j in [i, u1, u2] {
                judge(mesh, mesh.tets[j], region, -1);
                touched[j] = true;
            }
            judge(mesh, n1, region, 1);
            judge(mesh, n2, region, 1);
            mesh.tets[i] = n1;
            mesh.tets[u1] = n2;
            dead[u2] = true;
            flipped += 1;
        }
        if flipped == 0 {
            out.left = left;
            return out;
        }
        out.removed += flipped;
        let mut k = 0;
        mesh.tets.retain(|_| {
            k += 1;
            !dead[k - 1]
        });
        let mut k = 0;
        mesh.tet_region.retain(|_| {
            k += 1;
            !dead[k - 1]
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::BoundaryFace;
    use glam::DVec3;

    fn volume(m: &TetMesh, t: [u32; 4]) -> f64 {
        let p = t.map(|v| m.points[v as usize]);
        (p[1] - p[0]).cross(p[2] - p[0]).dot(p[3] - p[0]) / 6.0
    }

    /// The unit square `pqrs` on facet 0 (z = 0, triangles `pqr`, `prs`)
    /// between region 1 above (apex `a`) and region 2 below (apex `b`);
    /// above, the flat cell `pqrs` and the two cells over the other
    /// diagonal `qs`, `above` giving their apexes.
    fn square(above: [DVec3; 2]) -> TetMesh {
        let points = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            above[0],
            DVec3::new(0.5, 0.5, -1.0),
            above[1],
        ];
        let (p, q, r, s, a, b, c) = (0, 1, 2, 3, 4, 5, 6);
        let mut m = TetMesh {
            points,
            boundary: vec![
                BoundaryFace {
                    vertices: [p, q, r],
                    facet: 0,
                },
                BoundaryFace {
                    vertices: [p, r, s],
                    facet: 0,
                },
            ],
            ..TetMesh::default()
        };
        let apex2 = if above[0] == above[1] { a } else { c };
        for (f, x, region) in [
            ([p, q, s], a, 1),
            ([q, r, s], apex2, 1),
            ([p, q, r], b, 2),
            ([p, r, s], b, 2),
        ] {
            m.tets.push(cell(&m, f, x).unwrap());
            m.tet_region.push(region);
        }
        m.tets.push([p, q, r, s]);
        m.tet_region.push(1);
        m
    }

    /// The flat cell goes by a 3–2 flip: two cells above on the facet's
    /// own triangles, positively oriented, the volumes of both regions
    /// unchanged (the pyramids' 1/3), and every face of region 1 on the
    /// plane one of the facet's triangles.
    #[test]
    fn a_flat_cell_on_a_facet_is_flipped_away() {
        let apex = DVec3::new(0.5, 0.5, 1.0);
        let mut m = square([apex, apex]);
        let r = remove_facet_slivers(&mut m, &|_, _| None);
        assert_eq!((r.removed, r.left), (1, 0));
        assert_eq!(count_facet_slivers(&m), 0);
        assert_eq!(m.tets.len(), 4);
        for (&t, &r) in m.tets.iter().zip(&m.tet_region) {
            let p = t.map(|v| m.points[v as usize]);
            assert_eq!(orient3d(p[0], p[1], p[2], p[3]), Sign::Positive, "{t:?}");
            assert!(volume(&m, t) > 1e-3, "{t:?} of region {r}");
        }
        for region in [1, 2] {
            let v: f64 = m
                .tets
                .iter()
                .zip(&m.tet_region)
                .filter(|(_, &r)| r == region)
                .map(|(&t, _)| volume(&m, t))
                .sum();
            assert!((v - 1.0 / 3.0).abs() < 1e-12, "region {region}: {v}");
        }
        let mut on_plane: Vec<[u32; 3]> = m
            .tets
            .iter()
            .zip(&m.tet_region)
            .filter(|(_, &r)| r == 1)
            .flat_map(|(&t, _)| faces(t))
            .filter(|f| f.iter().all(|&v| m.points[v as usize].z == 0.0))
            .map(key)
            .collect();
        on_plane.sort_unstable();
        assert_eq!(on_plane, vec![[0, 1, 2], [0, 2, 3]]);
    }

    /// When the cells over the other diagonal have different apexes, the
    /// diagonal has more than three cells around it: no 3–2 flip, the
    /// mesh is left as it was and the sliver counted.
    #[test]
    fn a_flat_cell_without_a_pyramid_over_it_is_left() {
        let mut m = square([DVec3::new(0.5, 0.4, 1.0), DVec3::new(0.6, 0.5, 1.2)]);
        let before = m.clone();
        let r = remove_facet_slivers(&mut m, &|_, _| Some(false));
        assert_eq!((r.removed, r.left, r.bad_change), (0, 1, [0, 0]));
        assert_eq!(count_facet_slivers(&m), 1);
        assert_eq!(m, before);
    }
}
