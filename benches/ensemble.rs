//! Ensembles of the demo (issue 22): 100 realisations of the 2000 m demo
//! summarised on a 100 × 100 × 50 grid, without and with gravity
//! stations, and the time per realisation beside one full build (ratio).
//!
//! Before criterion's runs it prints the one-shot timings.
//! `TERRANE_BENCH_RESOLUTION` (m, default 2000), `TERRANE_BENCH_REALISATIONS`
//! (default 100) and `TERRANE_BENCH_STATIONS` (nodes per side of the
//! station grid, default 11) change the sizes.

#[path = "support/demo.rs"]
mod demo;
use demo::env;

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Instant;
use terrane::demo::cadomian;
use terrane::ensemble::{run, EnsembleConfig, Perturbation};
use terrane::gravity::stations::StationSpec;
use terrane::grid::GridSpec;
use terrane::{BuildOptions, Project};

fn bench(c: &mut Criterion) {
    let res = env("TERRANE_BENCH_RESOLUTION", 2000.0);
    let n = env("TERRANE_BENCH_REALISATIONS", 100.0) as u64;
    let side = env("TERRANE_BENCH_STATIONS", 11.0) as usize;
    let b = cadomian::extent().bounds;
    let project =
        Project::from_data("demo", cadomian::data(res), cadomian::config(res)).with_bounds(b);
    let build = BuildOptions::default();
    let mut builds: Vec<f64> = (0..3)
        .map(|_| {
            let t = Instant::now();
            project.build(&build).unwrap();
            t.elapsed().as_secs_f64()
        })
        .collect();
    builds.sort_by(f64::total_cmp);
    let one = builds[1];
    let base = project.build(&build).unwrap();
    let spec: StationSpec = format!("grid:{side},{side}").parse().unwrap();
    let (stations, station_grid) = base.stations(&spec, b.max.z + 100.0).unwrap();
    let mut cfg = EnsembleConfig {
        realisations: n,
        seed: 1,
        perturbation: Perturbation::default(),
        grid: GridSpec::regular(&b, [100, 100, 50]).unwrap(),
        stations: vec![],
        station_grid: None,
        reference_density: terrane::gravity::DEFAULT_REFERENCE_DENSITY,
        build,
    };
    println!(
        "demo at {res} m: one full build {one:.3} s (median of 3), {} threads",
        rayon::current_num_threads()
    );
    for with_stations in [false, true] {
        if with_stations {
            cfg.stations = stations.clone();
            cfg.station_grid = station_grid;
        }
        let t = Instant::now();
        let e = run(&project, &cfg, &|_| {}).unwrap();
        let wall = t.elapsed().as_secs_f64();
        let st = e.stats();
        println!(
            "{n} realisations on 100 × 100 × 50 cells, {} stations: {wall:.1} s, {:.3} s per realisation (ratio to one build {:.2}); mean entropy {:.4} bits, most uncertain {:?}",
            cfg.stations.len(),
            wall / n as f64,
            wall / n as f64 / one,
            st.mean_entropy,
            st.most_uncertain.map(|m| m.0)
        );
    }
    let mut g = c.benchmark_group("ensemble");
    g.sample_size(10);
    cfg.realisations = 4;
    cfg.stations.clear();
    cfg.station_grid = None;
    g.bench_function("demo/4-realisations", |bch| {
        bch.iter(|| run(&project, &cfg, &|_| {}).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
