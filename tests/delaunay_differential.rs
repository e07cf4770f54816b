//! Differential tests between the CGAL and the pure-Rust back ends.
//!
//! In general position the Delaunay tetrahedralisation is unique, so the two
//! back ends must return identical sets of tetrahedra and hull facets. On
//! degenerate input (lattices, co-spherical points, UTM offsets, duplicates,
//! co-planar slabs) both must pass the exact checks and agree on vertex
//! count, hull and volume; since both implement the same symbolic
//! perturbation (the lexicographically largest point is perturbed most),
//! they are also expected to agree cell for cell, which is asserted too.
#![cfg(all(feature = "native", not(feature = "pure-rust")))]

mod common;

use common::*;
use terrane::delaunay::{Backend, DVec3, Tetrahedralization};

fn both(points: &[DVec3]) -> (Tetrahedralization, Tetrahedralization) {
    let pure = Backend::Pure.build(points).unwrap().snapshot().unwrap();
    let cgal = Backend::Cgal.build(points).unwrap().snapshot().unwrap();
    (pure, cgal)
}

fn assert_exact_invariants(m: &Tetrahedralization, points: &[DVec3], who: &str) {
    m.check_delaunay().unwrap_or_else(|e| panic!("{who}: {e}"));
    m.check_hull_contains_all()
        .unwrap_or_else(|e| panic!("{who}: {e}"));
    if m.num_vertices() * m.num_cells() <= 15_000_000 {
        m.check_empty_sphere_brute_force()
            .unwrap_or_else(|e| panic!("{who}: {e}"));
    }
    assert_eq!(m.num_vertices(), distinct(points), "{who}: vertex count");
    let (v, h) = (m.volume(), m.hull_volume());
    assert!(
        (v - h).abs() <= 1e-9 * h.abs(),
        "{who}: volume {v} vs hull {h}"
    );
}

#[test]
fn general_position_identical_for_many_seeds_and_sizes() {
    let sizes = [10, 17, 50, 100, 250, 500, 1_000, 2_000, 5_000, 20_000];
    let mut runs = 0;
    for seed in 0..24u64 {
        let n = sizes[seed as usize % sizes.len()];
        let pts = uniform(n, 1_000 + seed);
        let (p, c) = both(&pts);
        assert_eq!(
            p.canonical_cells(),
            c.canonical_cells(),
            "seed {seed}, n {n}"
        );
        assert_eq!(p.canonical_hull(), c.canonical_hull(), "seed {seed}, n {n}");
        runs += 1;
    }
    assert_eq!(runs, 24);
}

#[test]
fn general_position_at_utm_offsets_identical() {
    let shift = DVec3::new(548_000.0, 7_820_000.0, -9_000.0);
    let pts: Vec<DVec3> = uniform(3_000, 77)
        .into_iter()
        .map(|p| p * 1_000.0 + shift)
        .collect();
    let (p, c) = both(&pts);
    assert_eq!(p.canonical_cells(), c.canonical_cells());
}

fn degenerate_case(points: Vec<DVec3>) {
    let (p, c) = both(&points);
    assert_exact_invariants(&p, &points, "pure");
    assert_exact_invariants(&c, &points, "cgal");
    assert_eq!(p.num_vertices(), c.num_vertices());
    assert_eq!(p.representative, c.representative, "duplicate mapping");
    let hull_vertices = |m: &Tetrahedralization| {
        let mut v: Vec<u32> = m.hull_facets().into_iter().flatten().collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    assert_eq!(hull_vertices(&p), hull_vertices(&c));
    assert!((p.volume() - c.volume()).abs() <= 1e-9 * c.volume());
    // Same perturbation scheme ⇒ the same triangulation, even here.
    assert_eq!(p.canonical_cells(), c.canonical_cells());
    assert_eq!(p.canonical_hull(), c.canonical_hull());
}

#[test]
fn lattice_12() {
    degenerate_case(lattice(12, DVec3::ZERO));
}

#[test]
fn cospherical_2000() {
    degenerate_case(cospherical(2_000, 5));
}

#[test]
fn utm_shifted_lattice() {
    degenerate_case(lattice(12, DVec3::new(548_000.0, 7_820_000.0, -9_000.0)));
}

#[test]
fn many_exact_duplicates() {
    degenerate_case(with_duplicates(4_000, 3));
}

#[test]
fn coplanar_slabs_with_off_plane_points() {
    degenerate_case(coplanar_slabs(500, 7, 8));
}

#[test]
fn incremental_insertion_agrees() {
    let pts = uniform(2_000, 99);
    let mut p = Backend::Pure.build(&pts[..500]).unwrap();
    let mut c = Backend::Cgal.build(&pts[..500]).unwrap();
    for &q in &pts[500..] {
        assert_eq!(p.insert(q).unwrap(), c.insert(q).unwrap());
    }
    let (sp, sc) = (p.snapshot().unwrap(), c.snapshot().unwrap());
    assert_eq!(sp.canonical_cells(), sc.canonical_cells());
    for q in uniform(300, 100) {
        let q = q * 1.4 - DVec3::splat(0.2);
        let (lp, lc) = (
            p.locate(q).unwrap().canonical(),
            c.locate(q).unwrap().canonical(),
        );
        match (lp, lc) {
            (
                terrane::delaunay::Location::OutsideHull { .. },
                terrane::delaunay::Location::OutsideHull { .. },
            ) => {}
            _ => assert_eq!(lp, lc, "query {q}"),
        }
    }
}
