//! Smoothing (issue 6) at ~10⁴ and ~10⁵ boundary vertices: a ball of one
//! formation in another, its surface sampled by site pairs. For each size
//! one full run is checked (every site honoured, no self-intersection,
//! converged or at the sweep limit) and prints the sweeps to convergence;
//! the time per sweep (10 sweeps alone, after extraction) is measured on
//! one thread and on all (the parallel colour-class sweep), with the
//! speed-up;
//! criterion times one sweep with extraction and measures at ~10⁴.
//!
//! `smooth_demo`: the whole smoothing of the raw demo model
//! (`TERRANE_BENCH_RESOLUTION`, default 1 000 m) with the demo's sweep
//! limit, as `terrane demo` runs it (issue 21's row: < 4 s at 1 000 m).

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use std::time::Instant;
use terrane::data::{Formation, FormationTable, Provenance};
use terrane::discretize::{Rule, Site};
use terrane::geom::Aabb;
use terrane::reconstruct::{reconstruct, Config, Reconstruction};
use terrane::smooth::{curvature, mesh, smooth, split, SmoothConfig};

#[path = "support/demo.rs"]
mod demo;

/// A ball of radius `r` (centre at `r + 6` on every axis) of B in A: a
/// grid of spacing 4 away from the surface, pairs ±0.5 on a Fibonacci
/// lattice of 2.2 area units per pair on it.
fn model(r: f64) -> Reconstruction {
    let mut t = FormationTable::new();
    let a = t.insert(Formation::new("A")).unwrap();
    let b = t.insert(Formation::new("B")).unwrap();
    let s = |p: DVec3, f| Site {
        position: p,
        formation: f,
        rule: Rule::Point,
        observation: Provenance::line("bench.csv", 1),
        side: None,
    };
    let side = 2.0 * r + 12.0;
    let c = DVec3::splat(side / 2.0);
    let mut sites = Vec::new();
    let h = 4.0;
    let n = (side / h) as usize;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let p = DVec3::new(i as f64, j as f64, k as f64) * h + 2.0;
                if ((p - c).length() - r).abs() > 2.0 {
                    sites.push(s(p, if (p - c).length() < r { b } else { a }));
                }
            }
        }
    }
    let n = (4.0 * std::f64::consts::PI * r * r / 2.2) as usize;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    for i in 0..n {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let rxy = (1.0 - z * z).sqrt();
        let u = DVec3::new(
            rxy * (golden * i as f64).cos(),
            rxy * (golden * i as f64).sin(),
            z,
        );
        sites.push(s(c + u * (r - 0.5), b));
        sites.push(s(c + u * (r + 0.5), a));
    }
    let bounds = Aabb {
        min: DVec3::ZERO,
        max: DVec3::splat(side),
    };
    reconstruct(&sites, &t, &bounds, &Config::default()).unwrap()
}

/// Mean seconds per sweep of `sweeps` curvature sweeps on `threads`
/// threads, the boundary mesh extracted and its split halves placed
/// apart as `smooth` does, so only the sweeps are timed.
fn per_sweep(r: &Reconstruction, sweeps: usize, threads: usize) -> f64 {
    let cfg = SmoothConfig::default();
    let mut model = r.model().clone();
    let mut pairs = mesh::face_pairs(r);
    split::split_degree_four(&mut model, &mut pairs).unwrap();
    let mut bm = mesh::BoundaryMesh::extract(&model, r, &pairs, cfg.shrink).unwrap();
    bm.separate_split_pairs(false);
    let order = bm.movable();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut stats = curvature::MoveStats::default();
    pool.install(|| {
        let t0 = Instant::now();
        for _ in 0..sweeps {
            curvature::sweep(&mut bm, &order, &cfg, &mut stats);
        }
        t0.elapsed().as_secs_f64() / sweeps as f64
    })
}

fn bench(c: &mut Criterion) {
    // Ball radii for ~10^4 and ~10^5 boundary vertices; override with
    // TERRANE_BENCH_SMOOTH_RADII=15,48.
    let radii: Vec<f64> = std::env::var("TERRANE_BENCH_SMOOTH_RADII")
        .ok()
        .map(|v| v.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![15.0, 48.0]);
    let threads = rayon::current_num_threads();
    let mut g = c.benchmark_group("smooth");
    g.sample_size(10);
    for r_ball in radii {
        let r = model(r_ball);
        let vertices = r.model().topology().num_vertices();
        let t0 = Instant::now();
        let (_, rep) = smooth(&r, &SmoothConfig::default()).unwrap();
        let full = t0.elapsed();
        assert_eq!(rep.sites_honoured, rep.sites_tested);
        assert_eq!(rep.self_intersections, 0);
        println!(
            "smooth: {vertices} boundary vertices, {} sweeps to convergence (converged: {}), full run {:.2?}, {} triangles, {} untangle rounds",
            rep.sweeps, rep.converged, full, rep.triangles, rep.untangle_rounds
        );
        // Time per sweep alone, on one thread and on all.
        let (serial, parallel) = (per_sweep(&r, 10, 1), per_sweep(&r, 10, threads));
        println!(
            "smooth: {vertices} boundary vertices, {:.1} ms per sweep on 1 thread, {:.1} ms on {threads} (speed-up {:.2})",
            serial * 1e3,
            parallel * 1e3,
            serial / parallel
        );
        if vertices < 50_000 {
            let one = SmoothConfig {
                max_sweeps: 1,
                ..SmoothConfig::default()
            };
            g.bench_function(format!("one_sweep_with_measures/{vertices}"), |b| {
                b.iter(|| smooth(&r, &one).unwrap())
            });
        }
    }
    g.finish();
}

fn demo_smoothing(c: &mut Criterion) {
    let res = demo::env("TERRANE_BENCH_RESOLUTION", 1000.0);
    let (r, _) = demo::raw_demo(res);
    let cfg = SmoothConfig {
        max_sweeps: terrane::demo::pipeline::DEMO_SWEEPS,
        ..SmoothConfig::default()
    };
    let t0 = Instant::now();
    let (_, rep) = smooth(&r, &cfg).unwrap();
    let full = t0.elapsed();
    assert_eq!(rep.sites_honoured, rep.sites_tested);
    assert_eq!(rep.self_intersections, 0);
    println!(
        "smooth: the {res} m demo on {} threads, {} sweeps, {} triangles, {} untangle rounds, {full:.2?}",
        rayon::current_num_threads(),
        rep.sweeps,
        rep.triangles,
        rep.untangle_rounds
    );
    let mut g = c.benchmark_group("smooth_demo");
    g.sample_size(10);
    g.bench_function(format!("demo_{res}m_{}_sweeps", cfg.max_sweeps), |b| {
        b.iter(|| smooth(&r, &cfg).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench, demo_smoothing);
criterion_main!(benches);
