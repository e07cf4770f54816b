//! Grids of the demo model (issue 19, item 2): labelling 10^7 cells by
//! one vertical ray per column (`grid::label`) side by side with exact
//! point location of every cell centre (`ModelLocator::locate`, which
//! groups the points by column itself), and the volume fractions with
//! 2 × 2 sub-columns.
//!
//! Before criterion's runs it prints cells per second of each and their
//! ratio. `TERRANE_BENCH_RESOLUTION` (m, default 1000: the demo's model)
//! and `TERRANE_BENCH_CELLS` (default 10^7) change the sizes;
//! `TERRANE_BENCH_SMOOTH=1` grids the smoothed model (the demo's
//! `DEMO_SWEEPS` sweeps; its faces are triangles) instead of the raw one.

#[path = "support/demo.rs"]
mod demo;
use demo::{env, raw_demo};

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use std::time::Instant;
use terrane::grid::{label, GridSpec, LabelOptions};
use terrane::query::ModelLocator;

fn bench(c: &mut Criterion) {
    let res = env("TERRANE_BENCH_RESOLUTION", 1000.0);
    let cells = env("TERRANE_BENCH_CELLS", 1e7);
    let (r, b) = raw_demo(res);
    let smoothed = (env("TERRANE_BENCH_SMOOTH", 0.0) != 0.0).then(|| {
        let cfg = terrane::smooth::SmoothConfig {
            max_sweeps: terrane::demo::pipeline::DEMO_SWEEPS,
            ..terrane::smooth::SmoothConfig::default()
        };
        terrane::smooth::smooth(&r, &cfg).unwrap().0
    });
    let model = smoothed.as_ref().unwrap_or(r.model());
    let t = Instant::now();
    let loc = ModelLocator::new(model, r.formations(), &b).unwrap();
    println!(
        "demo at {res} m ({}): {} faces, {} triangles indexed in {:.2} s",
        if smoothed.is_some() {
            "smoothed"
        } else {
            "raw"
        },
        model.topology().num_faces(),
        loc.columns().triangles(),
        t.elapsed().as_secs_f64()
    );
    // Columns as square as the box's plan allows, 100 cells deep.
    let nz = 100usize;
    let s = b.size();
    let per_layer = cells / nz as f64;
    let nx = (per_layer * s.x / s.y).sqrt().round().max(1.0) as usize;
    let ny = (per_layer / nx as f64).round().max(1.0) as usize;
    let spec = GridSpec::regular(&b, [nx, ny, nz]).unwrap();
    let n = spec.len();
    let centres: Vec<DVec3> = (0..n)
        .map(|c| spec.centre(c % nx, (c / nx) % ny, c / (nx * ny)))
        .collect();
    let time = |f: &dyn Fn()| {
        let t = Instant::now();
        f();
        t.elapsed().as_secs_f64()
    };
    let rays = time(&|| {
        label(&loc, &spec, &LabelOptions::default()).unwrap();
    });
    let points = time(&|| {
        loc.locate(&centres);
    });
    let fractions = time(&|| {
        label(&loc, &spec, &LabelOptions { fractions: Some(2) }).unwrap();
    });
    println!(
        "{nx} × {ny} × {nz} = {n} cells: ray per column {rays:.2} s ({:.3e} cells/s), point location of the centres {points:.2} s ({:.3e} cells/s), ratio {:.2}; with 2 × 2 sub-column fractions {fractions:.2} s",
        n as f64 / rays,
        n as f64 / points,
        points / rays
    );
    let mut g = c.benchmark_group("grid");
    g.sample_size(10);
    g.bench_function("label/rays", |bch| {
        bch.iter(|| label(&loc, &spec, &LabelOptions::default()).unwrap())
    });
    g.bench_function("label/points", |bch| bch.iter(|| loc.locate(&centres)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
