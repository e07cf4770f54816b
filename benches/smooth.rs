//! Smoothing (issue 6) at ~10⁴ boundary vertices: a ball of one formation
//! in another, its surface sampled by site pairs. Before timing, one full
//! run is checked (every site honoured, no self-intersection, converged or
//! at the sweep limit) and prints the sweeps to convergence; criterion then
//! times one sweep (extraction, split, one sweep, triangulation and
//! measures) and a full run.

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use std::time::Instant;
use terrane::data::{Formation, FormationTable, Provenance};
use terrane::discretize::{Rule, Site};
use terrane::geom::Aabb;
use terrane::reconstruct::{reconstruct, Config, Reconstruction};
use terrane::smooth::{smooth, SmoothConfig};

fn model() -> Reconstruction {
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
    let (c, r) = (DVec3::splat(30.0), 24.0);
    let mut sites = Vec::new();
    let h = 4.0;
    for i in 0..15 {
        for j in 0..15 {
            for k in 0..15 {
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
        max: DVec3::splat(60.0),
    };
    reconstruct(&sites, &t, &bounds, &Config::default()).unwrap()
}

fn bench(c: &mut Criterion) {
    let r = model();
    let vertices = r.model.topology.num_vertices();
    let t0 = Instant::now();
    let (_, rep) = smooth(&r, &SmoothConfig::default()).unwrap();
    let full = t0.elapsed();
    assert_eq!(rep.sites_honoured, rep.sites_tested);
    assert_eq!(rep.self_intersections, 0);
    println!(
        "smooth: {vertices} boundary vertices, {} sweeps to convergence (converged: {}), full run {:.2?}, {} triangles",
        rep.sweeps, rep.converged, full, rep.triangles
    );
    let one = SmoothConfig {
        max_sweeps: 1,
        ..SmoothConfig::default()
    };
    let mut g = c.benchmark_group("smooth");
    g.sample_size(10);
    g.bench_function("one_sweep_with_measures", |b| {
        b.iter(|| smooth(&r, &one).unwrap())
    });
    let ten = SmoothConfig {
        max_sweeps: 11,
        tolerance: Some(0.0),
        ..SmoothConfig::default()
    };
    g.bench_function("eleven_sweeps_with_measures", |b| {
        b.iter(|| smooth(&r, &ten).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
