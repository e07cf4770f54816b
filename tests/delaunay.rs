//! The same Delaunay suite instantiated for every back end of this build:
//! exact empty-sphere property, hull coverage, incremental = bulk, location,
//! Voronoi dual, input errors, and proptest properties.

mod common;

use common::*;
use proptest::prelude::*;
use terrane::delaunay::{
    Backend, DVec3, DelaunayError, Location, Tetrahedralization, VoronoiDiagram,
};
use terrane::geom::predicates::{orient3d_raw, Sign};

/// Every invariant of a Delaunay tetrahedralisation of `points`.
pub fn assert_valid_delaunay(mesh: &Tetrahedralization, points: &[DVec3]) {
    mesh.check_delaunay().unwrap();
    // The brute-force check is O(V·T) and every test on co-spherical points
    // takes the exact slow path: keep it for moderate sizes, where it
    // cross-checks the local criterion of `check_delaunay`.
    if mesh.num_vertices() * mesh.num_cells() <= 15_000_000 {
        mesh.check_empty_sphere_brute_force().unwrap();
    }
    mesh.check_hull_contains_all().unwrap();
    assert_eq!(mesh.num_vertices(), distinct(points));
    let (v, h) = (mesh.volume(), mesh.hull_volume());
    assert!(v > 0.0);
    assert!((v - h).abs() <= 1e-9 * h, "cells {v} vs hull {h}");
}

fn cell_contains(mesh: &Tetrahedralization, cell: [u32; 4], q: DVec3) -> bool {
    let p = cell.map(|v| mesh.points[v as usize].to_array());
    let q = q.to_array();
    (0..4).all(|i| {
        let mut r = p;
        r[i] = q;
        orient3d_raw(&r[0], &r[1], &r[2], &r[3]) != Sign::Negative
    })
}

macro_rules! backend_suite {
    ($module:ident, $backend:expr) => {
        mod $module {
            use super::*;

            fn build(points: &[DVec3]) -> Tetrahedralization {
                $backend.build(points).unwrap().snapshot().unwrap()
            }

            #[test]
            fn random_sets_are_delaunay() {
                for (seed, n) in [(1, 10), (2, 57), (3, 500), (4, 2_000), (5, 20_000)] {
                    let pts = uniform(n, seed);
                    assert_valid_delaunay(&build(&pts), &pts);
                }
            }

            #[test]
            fn lattice_is_delaunay() {
                let pts = lattice(12, DVec3::ZERO);
                let mesh = build(&pts);
                assert_valid_delaunay(&mesh, &pts);
                // 11³ unit cubes, each cut into tetrahedra of volume ≥ 1/6.
                assert!((mesh.volume() - 1331.0).abs() < 1e-9);
            }

            #[test]
            fn utm_shifted_lattice_is_delaunay() {
                let shift = DVec3::new(548_000.0, 7_820_000.0, -9_000.0);
                let pts = lattice(12, shift);
                let mesh = build(&pts);
                assert_valid_delaunay(&mesh, &pts);
                // Same combinatorics as the unshifted lattice: the shift is
                // exact and predicates are translation invariant.
                assert_eq!(mesh.canonical_cells(), build(&lattice(12, DVec3::ZERO)).canonical_cells());
            }

            #[test]
            fn cospherical_points_are_delaunay() {
                let pts = cospherical(2_000, 9);
                assert_valid_delaunay(&build(&pts), &pts);
            }

            #[test]
            fn duplicates_are_merged_and_reported() {
                let pts = with_duplicates(3_000, 11);
                let mesh = build(&pts);
                assert_valid_delaunay(&mesh, &pts);
                for (i, &r) in mesh.representative.iter().enumerate() {
                    assert!(r as usize <= i);
                    assert_eq!(pts[r as usize], pts[i]);
                    assert_eq!(mesh.representative[r as usize], r);
                }
                let used: std::collections::HashSet<u32> = mesh.tetrahedra.iter().flatten().copied().collect();
                assert!(used.iter().all(|&v| mesh.representative[v as usize] == v));
            }

            #[test]
            fn coplanar_slabs_are_delaunay() {
                let pts = coplanar_slabs(400, 5, 13);
                assert_valid_delaunay(&build(&pts), &pts);
            }

            #[test]
            fn incremental_equals_bulk() {
                let pts = uniform(3_000, 21);
                let bulk = build(&pts);
                let mut tri = $backend.build(&pts[..1_000]).unwrap();
                for (k, &p) in pts[1_000..].iter().enumerate() {
                    let ins = tri.insert(p).unwrap();
                    assert_eq!(ins.index as usize, 1_000 + k);
                    assert!(!ins.is_duplicate());
                }
                let inc = tri.snapshot().unwrap();
                inc.check_delaunay().unwrap();
                assert_eq!(inc.canonical_cells(), bulk.canonical_cells());
                assert_eq!(inc.canonical_hull(), bulk.canonical_hull());
            }

            #[test]
            fn incremental_duplicate_and_bad_point() {
                let pts = uniform(100, 23);
                let mut tri = $backend.build(&pts).unwrap();
                let dup = tri.insert(pts[17]).unwrap();
                assert_eq!((dup.index, dup.vertex), (100, 17));
                assert!(dup.is_duplicate());
                let err = tri.insert(DVec3::new(0.5, f64::INFINITY, 0.5)).unwrap_err();
                assert!(matches!(err, DelaunayError::NonFinite { index: 101, axis: 'y', .. }));
                let outside = tri.insert(DVec3::new(3.0, 3.0, 3.0)).unwrap();
                assert_eq!(outside.vertex, 101);
                let mesh = tri.snapshot().unwrap();
                mesh.check_delaunay().unwrap();
                assert_eq!(mesh.representative[100], 17);
                assert_eq!(mesh.num_vertices(), 101);
            }

            #[test]
            fn moves_equal_a_fresh_build() {
                // Random points, then a UTM-shifted lattice (co-spherical
                // and co-planar everywhere, hull vertices moved too).
                let mut sets = vec![uniform(400, 41)];
                sets.push(lattice(5, DVec3::new(500_000.0, 5_400_000.0, 0.0)));
                for mut pts in sets {
                    let mut tri = $backend.build(&pts).unwrap();
                    let n = pts.len();
                    let lo = pts.iter().fold(DVec3::INFINITY, |a, &b| a.min(b));
                    let hi = pts.iter().fold(DVec3::NEG_INFINITY, |a, &b| a.max(b));
                    for k in 0..40usize {
                        let i = (k * 37 + 11) % n;
                        // Half-integer steps on the lattice (still degenerate),
                        // some of them out of the hull.
                        let t = DVec3::new(
                            ((k * 7) % 11) as f64 / 10.0 * 1.2 - 0.1,
                            ((k * 3) % 7) as f64 / 6.0,
                            ((k * 5) % 9) as f64 / 8.0 * 1.1,
                        );
                        let p = lo + (hi - lo) * t;
                        if pts.contains(&p) {
                            continue;
                        }
                        tri.move_point(i as u32, p).unwrap();
                        pts[i] = p;
                    }
                    let moved = tri.snapshot().unwrap();
                    moved.check_delaunay().unwrap();
                    let fresh = build(&pts);
                    assert_eq!(moved.canonical_cells(), fresh.canonical_cells());
                    assert_eq!(moved.canonical_hull(), fresh.canonical_hull());
                    // Refused moves change nothing.
                    let err = tri.move_point(0, pts[1]).unwrap_err();
                    assert!(matches!(err, DelaunayError::CannotMove { index: 0, .. }), "{err}");
                    let err = tri.move_point(n as u32, DVec3::ZERO).unwrap_err();
                    assert!(matches!(err, DelaunayError::CannotMove { .. }), "{err}");
                    assert_eq!(tri.snapshot().unwrap().canonical_cells(), fresh.canonical_cells());
                }
            }

            #[test]
            fn locate_agrees_with_brute_force() {
                let pts = uniform(500, 31);
                let tri = $backend.build(&pts).unwrap();
                let mesh = tri.snapshot().unwrap();
                for q in uniform(200, 32) {
                    match tri.locate(q * 1.2 - DVec3::splat(0.1)).unwrap() {
                        Location::InCell(c) => assert!(cell_contains(&mesh, c, q * 1.2 - DVec3::splat(0.1))),
                        Location::OutsideHull { visible_facet } => {
                            let f = visible_facet.map(|v| mesh.points[v as usize].to_array());
                            // The query is strictly outside the facet's plane,
                            // on the side away from every vertex.
                            let qq = (q * 1.2 - DVec3::splat(0.1)).to_array();
                            let s = orient3d_raw(&f[0], &f[1], &f[2], &qq);
                            assert_ne!(s, Sign::Zero);
                            for p in &mesh.points {
                                assert_ne!(orient3d_raw(&f[0], &f[1], &f[2], &p.to_array()), s);
                            }
                        }
                        other => panic!("random query on a boundary: {other:?}"),
                    }
                }
                assert_eq!(tri.locate(pts[42]).unwrap(), Location::OnVertex(42));
            }

            #[test]
            fn locate_reports_facets_and_edges_of_a_lattice() {
                let pts = lattice(4, DVec3::ZERO);
                let tri = $backend.build(&pts).unwrap();
                let mesh = tri.snapshot().unwrap();
                // Midpoint of a lattice edge between vertices 0 (0,0,0) and 1 (0,0,1).
                assert_eq!(tri.locate(DVec3::new(0.0, 0.0, 0.5)).unwrap().canonical(), Location::OnEdge([0, 1]));
                // A point on the face z = 0 of the lattice is on a facet or an
                // edge of some cell, never strictly inside one.
                match tri.locate(DVec3::new(0.3, 0.6, 0.0)).unwrap() {
                    Location::OnFacet(f) => {
                        for v in f {
                            assert_eq!(mesh.points[v as usize].z, 0.0);
                        }
                    }
                    Location::OnEdge(_) => {}
                    other => panic!("{other:?}"),
                }
                assert!(matches!(tri.locate(DVec3::splat(-1.0)).unwrap(), Location::OutsideHull { .. }));
            }

            #[test]
            fn voronoi_dual_is_consistent() {
                let pts = uniform(1_500, 41);
                let mesh = build(&pts);
                let vd = VoronoiDiagram::from_tetrahedralization(&mesh);
                assert_eq!(vd.vertices.len(), mesh.num_cells());
                assert_eq!(vd.faces.len(), mesh.edges().len());
                let hull: std::collections::HashSet<u32> = mesh.hull_facets().into_iter().flatten().collect();
                let frame = mesh.frame();
                let scale = terrane::geom::Aabb::from_points(&pts).unwrap().diagonal();
                let mut bounded = 0;
                for (s, cell) in vd.cells.iter().enumerate() {
                    assert_eq!(cell.bounded, !hull.contains(&(s as u32)), "site {s}");
                    if !cell.bounded {
                        continue;
                    }
                    bounded += 1;
                    let site = frame.to_local(pts[s]);
                    for &f in &cell.faces {
                        let face = &vd.faces[f as usize];
                        assert!(face.bounded);
                        assert!(face.vertices.len() >= 3);
                        let other = if face.sites[0] as usize == s { face.sites[1] } else { face.sites[0] };
                        let o = frame.to_local(pts[other as usize]);
                        // Equidistance of every face vertex from the two sites.
                        for v in vd.face_polygon(f) {
                            let v = frame.to_local(v);
                            let (da, db) = ((v - site).length(), (v - o).length());
                            assert!((da - db).abs() <= 1e-9 * scale, "face {f}: {da} vs {db}");
                        }
                        // Convexity and containment: the site is strictly on
                        // its side of every face plane, and so is (up to
                        // rounding) every vertex of its cell.
                        let mid = (site + o) * 0.5;
                        let n = o - site;
                        assert!((site - mid).dot(n) < 0.0);
                        for &g in &cell.faces {
                            for v in vd.face_polygon(g) {
                                assert!((frame.to_local(v) - mid).dot(n) <= 1e-9 * scale * n.length());
                            }
                        }
                        // Orientation: the face normal points from sites[0] to sites[1].
                        let poly: Vec<DVec3> = vd.face_polygon(f).into_iter().map(|v| frame.to_local(v)).collect();
                        let mut newell = DVec3::ZERO;
                        for k in 0..poly.len() {
                            newell += poly[k].cross(poly[(k + 1) % poly.len()]);
                        }
                        let dir = frame.to_local(pts[face.sites[1] as usize]) - frame.to_local(pts[face.sites[0] as usize]);
                        assert!(newell.dot(dir) > 0.0, "face {f} misoriented");
                    }
                }
                assert!(bounded > 100);
                for f in vd.faces.iter().filter(|f| !f.bounded) {
                    let rays = f.rays.unwrap();
                    assert!(rays.iter().all(|r| (r.length() - 1.0).abs() < 1e-12));
                }
            }

            #[test]
            fn bad_input_is_a_typed_error() {
                let mut pts = uniform(20, 51);
                pts[7].z = f64::NAN;
                assert!(matches!($backend.build(&pts).err(), Some(DelaunayError::NonFinite { index: 7, axis: 'z', .. })));
                let three = [DVec3::ZERO, DVec3::X, DVec3::Y];
                assert!(matches!($backend.build(&three).err(), Some(DelaunayError::TooFewPoints { given: 3, distinct: 3 })));
                let flat: Vec<DVec3> = uniform(30, 52).into_iter().map(|p| DVec3::new(p.x, p.y, 5.0)).collect();
                assert!(matches!($backend.build(&flat).err(), Some(DelaunayError::AllCoplanar { count: 30 })));
            }

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(64))]
                #[test]
                fn small_random_sets(pts in prop::collection::vec(prop::array::uniform3(-100.0..100.0f64), 4..60)) {
                    let pts: Vec<DVec3> = pts.into_iter().map(DVec3::from_array).collect();
                    if let Ok(tri) = $backend.build(&pts) {
                        let mesh = tri.snapshot().unwrap();
                        prop_assert!(mesh.check_delaunay().is_ok());
                        prop_assert!(mesh.check_empty_sphere_brute_force().is_ok());
                        prop_assert_eq!(mesh.num_vertices(), distinct(&pts));
                    }
                }

                #[test]
                fn moves_on_small_grids(pts in prop::collection::vec(prop::array::uniform3(0i8..4), 8..50),
                                        moves in prop::collection::vec((0usize..50, prop::array::uniform3(-1i8..5)), 1..12)) {
                    // Degenerate everywhere; every move is checked against a
                    // fresh build of the moved points.
                    let mut pts: Vec<DVec3> = pts.into_iter().map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)).collect();
                    pts.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
                    pts.dedup();
                    let Ok(mut tri) = $backend.build(&pts) else { return Ok(()); };
                    for (i, p) in moves {
                        let i = i % pts.len();
                        let p = DVec3::new(p[0] as f64 * 0.5, p[1] as f64, p[2] as f64);
                        if pts.contains(&p) {
                            continue;
                        }
                        let mut next = pts.clone();
                        next[i] = p;
                        let Ok(fresh) = $backend.build(&next) else { continue; };
                        tri.move_point(i as u32, p).unwrap();
                        pts = next;
                        let fresh = fresh.snapshot().unwrap();
                        let moved = tri.snapshot().unwrap();
                        prop_assert!(moved.check_delaunay().is_ok(), "{:?}", moved.check_delaunay());
                        prop_assert_eq!(moved.canonical_cells(), fresh.canonical_cells());
                    }
                }

                #[test]
                fn small_integer_grids(pts in prop::collection::vec(prop::array::uniform3(0i8..4), 4..80)) {
                    // Tiny grids: co-planar, co-spherical and duplicate points everywhere.
                    let pts: Vec<DVec3> = pts.into_iter().map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)).collect();
                    match $backend.build(&pts) {
                        Ok(tri) => {
                            let mesh = tri.snapshot().unwrap();
                            prop_assert!(mesh.check_delaunay().is_ok(), "{:?}", mesh.check_delaunay());
                            prop_assert!(mesh.check_empty_sphere_brute_force().is_ok());
                            prop_assert!(mesh.check_hull_contains_all().is_ok());
                            prop_assert_eq!(mesh.num_vertices(), distinct(&pts));
                        }
                        Err(e) => {
                            let expected = matches!(e, DelaunayError::TooFewPoints { .. } | DelaunayError::AllCoplanar { .. });
                            prop_assert!(expected, "unexpected error {:?}", e);
                        }
                    }
                }
            }
        }
    };
}

backend_suite!(pure, Backend::Pure);
backend_suite!(pure_parallel, Backend::PureParallel);
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
backend_suite!(cgal, Backend::Cgal);

/// Locating a non-finite point is an error on every back end, not a
/// panic (the trait's fallible methods, issue 18 item 4).
#[test]
fn a_non_finite_query_is_an_error_on_every_back_end() {
    let pts = lattice(3, DVec3::ZERO);
    for b in terrane::delaunay::Backend::all() {
        let tri = b.build(&pts).unwrap();
        for q in [
            DVec3::new(f64::NAN, 0.0, 0.0),
            DVec3::new(0.0, f64::INFINITY, 0.0),
        ] {
            let e = tri.locate(q).unwrap_err();
            assert!(
                matches!(e, terrane::delaunay::DelaunayError::NonFiniteQuery { .. }),
                "{}: {e:?}",
                b.name()
            );
            assert!(e.to_string().contains("finite"), "{e}");
        }
        assert!(tri.snapshot().is_ok());
    }
}
