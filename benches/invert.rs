//! Gravity inversion (issue 23): iterations per second of a chain on the
//! 2000 m demo with 1 000 stations, beside one full rebuild + full gravity
//! (what a step would cost without the incremental updates), both back
//! ends, ratio reported.
//!
//! The observed anomaly is the starting model's own gravity (the cost of a
//! step does not depend on the data). Before criterion's runs it prints
//! the one-shot timings. `TERRANE_BENCH_RESOLUTION` (m, default 2000),
//! `TERRANE_BENCH_STATIONS` (nodes per side, default 32: 1 024 stations)
//! and `TERRANE_BENCH_STEPS` (default 200) change the sizes.

#[path = "support/demo.rs"]
mod demo;
use demo::env;

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Instant;
use terrane::delaunay::Backend;
use terrane::demo::cadomian;
use terrane::ensemble::Draws;
use terrane::gravity::model::ModelGravity;
use terrane::gravity::observed::Observed;
use terrane::gravity::stations::StationGrid;
use terrane::invert::{Chain, ModelSpace, Problem, Settings};
use terrane::reconstruct::{reconstruct, Config};
use terrane::Project;

fn bench(c: &mut Criterion) {
    let res = env("TERRANE_BENCH_RESOLUTION", 2000.0);
    let side = env("TERRANE_BENCH_STATIONS", 32.0) as usize;
    let steps = env("TERRANE_BENCH_STEPS", 200.0) as usize;
    let b = cadomian::extent().bounds;
    let project =
        Project::from_data("demo", cadomian::data(res), cadomian::config(res)).with_bounds(b);
    let d = project.sites().unwrap();
    let space = ModelSpace::from_data(project.data(), &d.sites, &d.formations, None).unwrap();
    let grid = StationGrid::spanning([b.min.x, b.min.y], [b.max.x, b.max.y], [side, side]).unwrap();
    let stations = grid.at_height(b.max.z + 100.0);
    // PureParallel differs from Pure only in bulk insertion.
    let backends: Vec<Backend> = Backend::all()
        .into_iter()
        .filter(|&b| b != Backend::PureParallel)
        .collect();
    println!(
        "demo at {res} m: {} sites, {} contact groups, {} densities, {} stations, {} threads",
        d.sites.len(),
        space.groups.len(),
        space.densities.len(),
        stations.len(),
        rayon::current_num_threads()
    );
    let mut group = c.benchmark_group("invert");
    group.sample_size(10);
    for backend in backends {
        let config = Config {
            backend,
            metric: project.site_options().metric().unwrap(),
        };
        let t = Instant::now();
        let r = reconstruct(&d.sites, &d.formations, &b, &config).unwrap();
        let g = ModelGravity::new(r.model(), &d.formations, 2670.0, &stations).unwrap();
        let full = t.elapsed().as_secs_f64();
        let observed = Observed {
            stations: stations.clone(),
            gz: g.gz(),
        };
        let p = Problem {
            sites: &d.sites,
            formations: &d.formations,
            bounds: b,
            config,
            space: &space,
            observed: &observed,
            grid: None,
            settings: Settings {
                sigma: 0.5,
                ..Settings::default()
            },
        };
        let mut chain = Chain::new(&p).unwrap();
        let mut draws = Draws::new(1, 0);
        let t = Instant::now();
        let mut accepted = 0;
        for _ in 0..steps {
            accepted += usize::from(chain.step(&p, &mut draws, 0.3).unwrap().accepted);
        }
        let per = t.elapsed().as_secs_f64() / steps as f64;
        println!(
            "{}: one full rebuild + full gravity {full:.3} s; a step {:.1} ms ({:.1} iterations/s, {accepted} of {steps} accepted): ratio {:.3}",
            backend.name(),
            per * 1e3,
            1.0 / per,
            per / full
        );
        group.bench_function(format!("step/{}", backend.name()), |bch| {
            bch.iter(|| chain.step(&p, &mut draws, 0.3).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
