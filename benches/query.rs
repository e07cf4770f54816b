//! Point location on the demo model (issue 18, item 2): exact ray
//! shooting on the model's faces (`query::ModelLocator`, the answer for
//! the saved model, smoothed or not) side by side with the nearest-site
//! walk on the Delaunay triangulation (`Reconstruction::locate_many`, the
//! raw cells only), on 10^6 random points and on a 10^6-point grid
//! (100 × 100 columns of 100 points, the layout of sections and voxets).
//!
//! Before criterion's runs it prints points per second of each and their
//! ratio. `TERRANE_BENCH_RESOLUTION` (m, default 1000: the demo's model)
//! and `TERRANE_BENCH_POINTS` (default 10^6) change the sizes.

#[path = "support/demo.rs"]
mod demo;
use demo::{env, raw_demo};

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use std::time::Instant;
use terrane::demo::truth::Rng;
use terrane::query::ModelLocator;

fn bench(c: &mut Criterion) {
    let res = env("TERRANE_BENCH_RESOLUTION", 1000.0);
    let n = env("TERRANE_BENCH_POINTS", 1e6) as usize;
    let (r, b) = raw_demo(res);
    let t = Instant::now();
    let loc = ModelLocator::new(r.model(), r.formations(), &b).unwrap();
    println!(
        "demo at {res} m: {} sites, {} faces, {} triangles indexed in {:.2} s",
        r.sites().len(),
        r.model().topology().num_faces(),
        loc.columns().triangles(),
        t.elapsed().as_secs_f64()
    );
    let mut rng = Rng::new(21, 0);
    let random: Vec<DVec3> = (0..n)
        .map(|_| b.min + b.size() * DVec3::new(rng.unit(), rng.unit(), rng.unit()))
        .collect();
    let side = (n as f64).cbrt().round().max(1.0) as usize;
    let mut grid = Vec::with_capacity(side * side * side);
    for i in 0..side {
        for j in 0..side {
            for k in 0..side {
                let q = (DVec3::new(i as f64, j as f64, k as f64) + 0.5) / side as f64;
                grid.push(b.min + b.size() * q);
            }
        }
    }
    let rate = |f: &dyn Fn() -> usize, count: usize| {
        let t = Instant::now();
        let got = f();
        assert_eq!(got, count);
        count as f64 / t.elapsed().as_secs_f64()
    };
    for (name, pts) in [("random", &random), ("grid", &grid)] {
        let faces = rate(&|| loc.locate(pts).len(), pts.len());
        let sites = rate(&|| r.locate_many(pts).len(), pts.len());
        println!(
            "{name} points ({}): faces {:.3e} points/s, nearest site {:.3e} points/s, ratio faces/sites {:.2}",
            pts.len(),
            faces,
            sites,
            faces / sites
        );
    }
    let mut g = c.benchmark_group("locate");
    g.sample_size(10);
    g.bench_function("faces/random", |bch| bch.iter(|| loc.locate(&random)));
    g.bench_function("sites/random", |bch| bch.iter(|| r.locate_many(&random)));
    g.bench_function("faces/grid", |bch| bch.iter(|| loc.locate(&grid)));
    g.bench_function("sites/grid", |bch| bch.iter(|| r.locate_many(&grid)));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
