//! Delaunay build time, both back ends in the same run, on uniform random
//! points in a cube (n = 10^5 and 10^6).
//!
//! Before timing, the benchmark checks that the back ends return the same
//! tetrahedralisation (general position ⇒ unique) and prints points per
//! second, tetrahedra per point and the pure store's bytes per tetrahedron.
//! Set `TERRANE_BENCH_SIZES=100000` to restrict the sizes.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::time::{Duration, Instant};
use terrane::delaunay::pure::order::SplitMix64;
use terrane::delaunay::pure::PureTriangulation;
use terrane::delaunay::{Backend, DVec3};

fn uniform_points(n: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = SplitMix64(seed);
    let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    (0..n).map(|_| DVec3::new(u(), u(), u())).collect()
}

fn sizes() -> Vec<usize> {
    std::env::var("TERRANE_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![100_000, 1_000_000])
}

fn bench_build(c: &mut Criterion) {
    let mut group = c.benchmark_group("delaunay_build");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    for n in sizes() {
        let points = uniform_points(n, 0xBE7C_0000 + n as u64);
        // Agreement first: a benchmark of a wrong answer is worthless.
        let reference = Backend::Pure.build(&points).unwrap().snapshot().unwrap();
        for backend in Backend::all() {
            let t0 = Instant::now();
            let mesh = backend.build(&points).unwrap().snapshot().unwrap();
            let secs = t0.elapsed().as_secs_f64();
            assert_eq!(
                mesh.canonical_cells(),
                reference.canonical_cells(),
                "{} disagrees",
                backend.name()
            );
            eprintln!(
                "{:>5} n={n}: {} tetrahedra ({:.2} per point), {:.0} points/s (single run incl. snapshot)",
                backend.name(),
                mesh.num_cells(),
                mesh.num_cells() as f64 / n as f64,
                n as f64 / secs
            );
        }
        let pure = PureTriangulation::new(&points).unwrap();
        eprintln!(
            " pure n={n}: {:.1} bytes per tetrahedron (cell store)",
            pure.bytes_per_cell()
        );
        drop(pure);
        group.throughput(Throughput::Elements(n as u64));
        for backend in Backend::all() {
            group.bench_with_input(BenchmarkId::new(backend.name(), n), &points, |b, pts| {
                b.iter(|| backend.build(pts).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_build);
criterion_main!(benches);
