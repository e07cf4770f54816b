//! Integration tests of the native wrappers: CGAL (through the
//! `Triangulation` trait), TetGen and OpenMesh.
#![cfg(all(feature = "native", not(feature = "pure-rust")))]

use terrane::delaunay::{Backend, DVec3, DelaunayError, Location, Tetrahedralization};
use terrane::geom::{orient3d, Sign};
use terrane::native::openmesh::decimate;
use terrane::native::tetgen::delaunay_tetrahedra;
use terrane::native::NativeError;

/// SplitMix64: a tiny deterministic generator, so the tests need no crate.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Random points in a box at UTM-like offsets: general position with
/// probability 1, and large coordinates exercise the exact predicates.
fn random_points(n: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = SplitMix(seed);
    let origin = DVec3::new(548_000.0, 7_820_000.0, -2_000.0);
    (0..n)
        .map(|_| origin + DVec3::new(rng.unit() * 900.0, rng.unit() * 700.0, rng.unit() * 300.0))
        .collect()
}

fn centroid(mesh: &Tetrahedralization, cell: [u32; 4]) -> DVec3 {
    let origin = mesh.points[cell[0] as usize];
    let sum: DVec3 = cell.iter().map(|&v| mesh.points[v as usize] - origin).sum();
    origin + sum / 4.0
}

// ---------------------------------------------------------------- CGAL

#[test]
fn cgal_bulk_build_is_delaunay() {
    let pts = random_points(300, 1);
    let tri = Backend::Cgal.build(&pts).unwrap();
    assert_eq!(tri.backend(), "cgal");
    assert_eq!(tri.num_points(), 300);
    let mesh = tri.snapshot().unwrap();
    assert_eq!(mesh.num_vertices(), 300);
    mesh.check_structure().unwrap();
    mesh.check_delaunay().unwrap();
    mesh.check_empty_sphere_brute_force().unwrap();
    mesh.check_hull_contains_all().unwrap();
    let rel = (mesh.volume() - mesh.hull_volume()).abs() / mesh.hull_volume().abs();
    assert!(
        rel < 1e-9,
        "cells and hull enclose different volumes ({rel})"
    );
}

#[test]
fn cgal_incremental_insertion_matches_bulk_build() {
    let pts = random_points(300, 2);
    let mut tri = Backend::Cgal.build(&pts[..200]).unwrap();
    for (k, &p) in pts[200..].iter().enumerate() {
        let added = tri.insert(p).unwrap();
        assert_eq!(added.index, 200 + k as u32);
        assert_eq!(added.vertex, added.index);
        assert!(!added.is_duplicate());
    }
    assert_eq!(tri.num_points(), 300);
    let grown = tri.snapshot().unwrap();
    grown.check_delaunay().unwrap();
    // General position: the Delaunay tetrahedralisation is unique, so the
    // incremental result equals the bulk one cell for cell.
    let bulk = Backend::Cgal.build(&pts).unwrap().snapshot().unwrap();
    assert_eq!(grown.canonical_cells(), bulk.canonical_cells());
}

#[test]
fn cgal_reports_duplicates_with_their_representative() {
    let mut pts = random_points(60, 3);
    pts.push(pts[7]);
    pts.push(pts[0]);
    pts.push(pts[7]);
    let mut tri = Backend::Cgal.build(&pts).unwrap();
    let mesh = tri.snapshot().unwrap();
    assert_eq!(&mesh.representative[60..], &[7, 0, 7]);
    assert_eq!(mesh.num_vertices(), 60);
    assert!(mesh.tetrahedra.iter().flatten().all(|&v| v < 60));
    mesh.check_delaunay().unwrap();

    let again = tri.insert(pts[7]).unwrap();
    assert_eq!((again.index, again.vertex), (63, 7));
    assert!(again.is_duplicate());
    // -0.0 and 0.0 are the same coordinate.
    let fresh = tri.insert(DVec3::new(548_100.0, 7_820_100.0, 0.0)).unwrap();
    assert_eq!(fresh.vertex, 64);
    let signed_zero = tri
        .insert(DVec3::new(548_100.0, 7_820_100.0, -0.0))
        .unwrap();
    assert_eq!((signed_zero.index, signed_zero.vertex), (65, 64));
    let mesh = tri.snapshot().unwrap();
    assert_eq!(mesh.representative.len(), 66);
    assert_eq!(&mesh.representative[63..], &[7, 64, 64]);
    mesh.check_delaunay().unwrap();
}

#[test]
fn cgal_locates_cells_vertices_and_outside_points() {
    let pts = random_points(200, 4);
    let tri = Backend::Cgal.build(&pts).unwrap();
    let mesh = tri.snapshot().unwrap();
    for &cell in mesh.tetrahedra.iter().step_by(37) {
        let mut sorted = cell;
        sorted.sort_unstable();
        assert_eq!(
            tri.locate(centroid(&mesh, cell)).unwrap().canonical(),
            Location::InCell(sorted)
        );
    }
    assert_eq!(tri.locate(pts[42]).unwrap(), Location::OnVertex(42));

    let far = DVec3::new(548_450.0, 7_820_350.0, 10_000.0);
    let Location::OutsideHull { visible_facet } = tri.locate(far).unwrap() else {
        panic!("a point 12 km above the data is outside the hull");
    };
    let mut sorted = visible_facet;
    sorted.sort_unstable();
    assert!(mesh.canonical_hull().contains(&sorted));
    let [a, b, c] = visible_facet.map(|v| pts[v as usize]);
    assert_eq!(
        orient3d(a, b, c, far),
        Sign::Positive,
        "the facet faces the query"
    );
}

#[test]
fn cgal_locates_points_on_facets_and_edges() {
    // Two cells sharing the facet (0, 1, 2) in the plane z = 0: E lies
    // outside the circumsphere of (A, B, C, D), so the facet is Delaunay.
    let pts = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(2.0, 0.0, 0.0),
        DVec3::new(0.0, 2.0, 0.0),
        DVec3::new(0.3, 0.4, 1.0),
        DVec3::new(0.4, 0.3, -1.2),
    ];
    let tri = Backend::Cgal.build(&pts).unwrap();
    assert_eq!(tri.snapshot().unwrap().num_cells(), 2);
    assert_eq!(
        tri.locate(DVec3::new(0.5, 0.5, 0.0)).unwrap().canonical(),
        Location::OnFacet([0, 1, 2])
    );
    assert_eq!(
        tri.locate(DVec3::new(1.0, 0.0, 0.0)).unwrap().canonical(),
        Location::OnEdge([0, 1])
    );
    assert_eq!(
        tri.locate(DVec3::new(2.0, 0.0, 0.0)).unwrap(),
        Location::OnVertex(1)
    );
}

#[test]
fn cgal_rejects_non_finite_input() {
    let mut pts = random_points(20, 5);
    pts[11].y = f64::NAN;
    match Backend::Cgal.build(&pts) {
        Err(DelaunayError::NonFinite {
            index: 11,
            axis: 'y',
            ..
        }) => {}
        other => panic!(
            "expected NonFinite, got {:?}",
            other.map(|t| t.num_points())
        ),
    }
    let mut tri = Backend::Cgal.build(&random_points(20, 5)).unwrap();
    match tri.insert(DVec3::new(1.0, 2.0, f64::INFINITY)) {
        Err(DelaunayError::NonFinite {
            index: 20,
            axis: 'z',
            ..
        }) => {}
        other => panic!("expected NonFinite, got {other:?}"),
    }
    assert_eq!(tri.num_points(), 20, "a rejected point is not counted");
}

#[test]
fn cgal_rejects_coplanar_input_before_calling_cgal() {
    let mut rng = SplitMix(6);
    let pts: Vec<DVec3> = (0..50)
        .map(|_| DVec3::new(rng.unit() * 10.0, rng.unit() * 10.0, 125.0))
        .collect();
    match Backend::Cgal.build(&pts) {
        Err(DelaunayError::AllCoplanar { count: 50 }) => {}
        other => panic!(
            "expected AllCoplanar, got {:?}",
            other.map(|t| t.num_points())
        ),
    }
}

// ---------------------------------------------------------------- TetGen

fn flat(points: &[DVec3]) -> Vec<f64> {
    points.iter().flat_map(|p| p.to_array()).collect()
}

#[test]
fn tetgen_agrees_with_cgal_in_general_position() {
    let pts = random_points(300, 1);
    let tets = delaunay_tetrahedra(&flat(&pts)).unwrap();
    for t in &tets {
        let [a, b, c, d] = t.map(|v| pts[v as usize]);
        assert_eq!(orient3d(a, b, c, d), Sign::Positive, "{t:?}");
    }
    let mut ours: Vec<[u32; 4]> = tets
        .iter()
        .map(|t| {
            let mut s = *t;
            s.sort_unstable();
            s
        })
        .collect();
    ours.sort_unstable();
    let cgal = Backend::Cgal.build(&pts).unwrap().snapshot().unwrap();
    assert_eq!(ours, cgal.canonical_cells());
}

#[test]
fn tetgen_rejects_degenerate_input_without_aborting() {
    let square = [
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.5, 0.25, 0.0,
    ];
    assert!(matches!(
        delaunay_tetrahedra(&square),
        Err(NativeError::Points(DelaunayError::AllCoplanar { count: 5 }))
    ));
    let mut pts = random_points(10, 7);
    pts.push(pts[3]);
    match delaunay_tetrahedra(&flat(&pts)) {
        Err(NativeError::Degenerate(msg)) => assert!(msg.contains("points 3 and 10"), "{msg}"),
        other => panic!("expected Degenerate, got {other:?}"),
    }
    assert!(matches!(
        delaunay_tetrahedra(&[0.0, 1.0]),
        Err(NativeError::InvalidInput(_))
    ));
    let mut nan = flat(&random_points(10, 8));
    nan[4] = f64::NAN;
    assert!(matches!(
        delaunay_tetrahedra(&nan),
        Err(NativeError::Points(DelaunayError::NonFinite {
            index: 1,
            ..
        }))
    ));
}

// ---------------------------------------------------------------- OpenMesh

const GRID: usize = 50;

/// A 50 x 50 DEM of a smooth hill-and-valley surface at UTM offsets, 10 m
/// spacing, triangulated with alternating diagonals.
fn dem() -> (Vec<f64>, Vec<u32>) {
    let (x0, y0) = (512_000.0, 4_310_000.0);
    let mut xyz = Vec::with_capacity(GRID * GRID * 3);
    for j in 0..GRID {
        for i in 0..GRID {
            let (u, v) = (i as f64 * 10.0, j as f64 * 10.0);
            let z = 800.0 + 40.0 * (u / 130.0).sin() * (v / 170.0).cos() + 0.02 * u;
            xyz.extend([x0 + u, y0 + v, z]);
        }
    }
    let mut tris = Vec::new();
    for j in 0..GRID as u32 - 1 {
        for i in 0..GRID as u32 - 1 {
            let v = j * GRID as u32 + i;
            let (a, b, c, d) = (v, v + 1, v + GRID as u32 + 1, v + GRID as u32);
            if (i + j) % 2 == 0 {
                tris.extend([a, b, c, a, c, d]);
            } else {
                tris.extend([a, b, d, b, c, d]);
            }
        }
    }
    (xyz, tris)
}

fn point(xyz: &[f64], v: u32) -> DVec3 {
    let k = 3 * v as usize;
    DVec3::new(xyz[k], xyz[k + 1], xyz[k + 2])
}

fn orient2d(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: c.x, y: c.y },
    )
}

/// Vertical distance from `p` to the decimated surface above or below it,
/// or `None` if no triangle covers `p` in plan view.
fn vertical_error(p: DVec3, xyz: &[f64], tris: &[u32]) -> Option<f64> {
    let mut best: Option<f64> = None;
    for t in tris.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| point(xyz, v));
        if orient2d(a, b, p) < 0.0 || orient2d(b, c, p) < 0.0 || orient2d(c, a, p) < 0.0 {
            continue;
        }
        // Barycentric interpolation relative to `a`, so that UTM offsets
        // cost no digits.
        let (ab, ac, ap) = (b - a, c - a, p - a);
        let area = ab.x * ac.y - ab.y * ac.x;
        let lb = (ap.x * ac.y - ap.y * ac.x) / area;
        let lc = (ab.x * ap.y - ab.y * ap.x) / area;
        let dz = (ap.z - lb * ab.z - lc * ac.z).abs();
        best = Some(best.map_or(dz, |e: f64| e.min(dz)));
    }
    best
}

/// Euclidean distance from `p` to the triangle (a, b, c): the distance to
/// the plane if the projection falls inside, else to the nearest edge.
fn distance_to_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let n = (b - a).cross(c - a);
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(u, v)| (v - u).cross(p - u).dot(n) >= 0.0);
    if inside {
        return (p - a).dot(n).abs() / n.length();
    }
    let segment = |u: DVec3, v: DVec3| {
        let t = ((p - u).dot(v - u) / (v - u).length_squared()).clamp(0.0, 1.0);
        (p - (u + (v - u) * t)).length()
    };
    segment(a, b).min(segment(b, c)).min(segment(c, a))
}

#[test]
fn openmesh_decimates_a_dem_within_the_vertical_tolerance() {
    let (xyz, tris) = dem();
    let tol = 0.5;
    let (out_xyz, out_tris) = decimate(&xyz, &tris, tol, true).unwrap();
    let (n_in, n_out) = (tris.len() / 3, out_tris.len() / 3);
    assert!(n_out * 5 < n_in, "only {n_in} -> {n_out} triangles");
    assert!(out_tris.iter().all(|&v| (v as usize) < out_xyz.len() / 3));
    // Still a height field with the input's (counter-clockwise) orientation.
    for t in out_tris.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| point(&out_xyz, v));
        assert!(orient2d(a, b, c) > 0.0, "triangle {t:?} folded over");
    }
    // Every node of the grid is covered and within the tolerance.
    let mut worst: f64 = 0.0;
    for v in 0..(GRID * GRID) as u32 {
        let p = point(&xyz, v);
        let e = vertical_error(p, &out_xyz, &out_tris)
            .unwrap_or_else(|| panic!("node {v} at {p} is outside the decimated footprint"));
        worst = worst.max(e);
    }
    assert!(worst <= tol, "vertical error {worst} > {tol}");
    // Kept vertices carry their input coordinates exactly, in input order.
    let input_index: Vec<usize> = out_xyz
        .chunks_exact(3)
        .map(|p| {
            xyz.chunks_exact(3)
                .position(|q| q == p)
                .expect("a kept vertex is an input vertex")
        })
        .collect();
    assert!(input_index.windows(2).all(|w| w[0] < w[1]));
}

#[test]
fn openmesh_decimates_within_the_3d_tolerance() {
    let (xyz, tris) = dem();
    let tol = 0.5;
    let (out_xyz, out_tris) = decimate(&xyz, &tris, tol, false).unwrap();
    assert!(out_tris.len() * 5 < tris.len());
    let worst = (0..(GRID * GRID) as u32)
        .map(|v| {
            let p = point(&xyz, v);
            out_tris
                .chunks_exact(3)
                .map(|t| {
                    let [a, b, c] = [t[0], t[1], t[2]].map(|w| point(&out_xyz, w) - p);
                    distance_to_triangle(DVec3::ZERO, a, b, c)
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max);
    assert!(worst <= tol, "3D error {worst} > {tol}");
}

#[test]
fn openmesh_rejects_bad_input() {
    let (xyz, mut tris) = dem();
    tris[7] = (GRID * GRID) as u32;
    match decimate(&xyz, &tris, 0.5, true) {
        Err(NativeError::InvalidInput(msg)) => assert!(msg.contains("triangle 2"), "{msg}"),
        other => panic!("expected InvalidInput, got {other:?}"),
    }
    let (mut xyz, tris) = dem();
    xyz[5] = f64::NAN;
    assert!(matches!(
        decimate(&xyz, &tris, 0.5, true),
        Err(NativeError::InvalidInput(_))
    ));
    let (xyz, tris) = dem();
    assert!(matches!(
        decimate(&xyz, &tris, -1.0, true),
        Err(NativeError::InvalidInput(_))
    ));

    // Three triangles on one edge: not a manifold surface.
    let fin = [
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.5, -1.0, 0.0, 0.5, 0.0, 1.0,
    ];
    assert!(matches!(
        decimate(&fin, &[0, 1, 2, 1, 0, 3, 0, 1, 4], 0.1, false),
        Err(NativeError::Degenerate(_))
    ));
    // A vertical wall is no height field.
    let wall = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 1.0];
    assert!(matches!(
        decimate(&wall, &[0, 1, 2], 0.1, true),
        Err(NativeError::Degenerate(_))
    ));
    assert!(decimate(&wall, &[0, 1, 2], 0.1, false).is_ok());
}
