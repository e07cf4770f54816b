//! Face·station throughput of the polyhedral gravity forward model.
//!
//! A closed icosphere of 20·4^k triangles evaluated on a station grid; the
//! result is first checked against GM/r² (the sphere's mass, within the
//! polyhedral discretisation error) so the timing is of a correct answer.
//! Prints face·station evaluations per second; criterion times the runs.
//!
//! `model_update`: the per-face field of a voxel partition (a topological
//! model, `gravity::model`), after moving one lattice vertex: the
//! incremental update of the 12 faces around it against a full recompute,
//! checked equal (1e-9 relative) before timing.
//!
//! `demo_model`: the smoothed demo (`TERRANE_BENCH_RESOLUTION`, default
//! 1 000 m, smoothed with the demo's sweep limit; `TERRANE_BENCH_SMOOTH=0`
//! keeps it raw) at the demo's 41 × 25 stations, the shared-edge
//! evaluation (`model_field`) beside every fan triangle on its own
//! (`fan_field`, the evaluation before it) in one run, checked equal to
//! 1e-12 of the largest field before timing, with the ratio.

use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use std::collections::HashMap;
use std::time::Instant;
use terrane::data::{Formation, FormationTable};
use terrane::gravity::model::ModelGravity;
use terrane::gravity::stations::StationGrid;
use terrane::gravity::{Body, PolyhedralModel, G, MGAL};

#[path = "support/demo.rs"]
mod demo;
#[path = "../tests/support/voxels.rs"]
mod voxels;

fn icosphere(a: f64, level: u32, centre: DVec3, rho: f64) -> Body {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<DVec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid = HashMap::new();
        let mut next = Vec::with_capacity(f.len() * 4);
        let mut m = |a: u32, b: u32, v: &mut Vec<DVec3>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a as usize] + v[b as usize]) * 0.5).normalize());
                v.len() as u32 - 1
            })
        };
        for [a, b, c] in f {
            let (ab, bc, ca) = (m(a, b, &mut v), m(b, c, &mut v), m(c, a, &mut v));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    Body::new(v.iter().map(|&p| centre + p * a).collect(), f, rho)
}

fn bench(c: &mut Criterion) {
    let centre = DVec3::new(500_000.0, 6_000_000.0, -2_000.0);
    let (a, rho) = (1_000.0, 300.0);
    let mut group = c.benchmark_group("gravity");
    group.sample_size(10);
    // (subdivision level, stations per side): 20 480 faces × 1 024 stations
    // and 81 920 faces × 1 024 stations (2·10^7 and 8·10^7 evaluations: a
    // few seconds per run on 2 cores).
    for (level, side) in [(5u32, 32usize), (6, 32)] {
        let body = icosphere(a, level, centre, rho);
        let model = PolyhedralModel::new(&[body]).unwrap();
        let grid = StationGrid::spanning(
            [centre.x - 5e3, centre.y - 5e3],
            [centre.x + 5e3, centre.y + 5e3],
            [side, side],
        )
        .unwrap();
        let stations = grid.at_height(0.0);
        // Agreement before timing: GM/r² of the sphere above its centre.
        let top = DVec3::new(centre.x, centre.y, 0.0);
        let gz = model.gz(&[top])[0];
        let point = G * rho * 4.0 / 3.0 * std::f64::consts::PI * a.powi(3) / 4e6 / MGAL;
        assert!((gz - point).abs() < 1e-3 * point, "{gz} vs {point}");

        let evals = (model.num_faces() * stations.len()) as f64;
        let t = Instant::now();
        let out = model.gz(&stations);
        let secs = t.elapsed().as_secs_f64();
        assert_eq!(out.len(), stations.len());
        println!(
            "gravity: {} faces x {} stations in {:.3} s: {:.1} M face·station/s on {} threads",
            model.num_faces(),
            stations.len(),
            secs,
            evals / secs / 1e6,
            rayon::current_num_threads()
        );
        group.bench_function(
            format!("{}faces_x_{}stations", model.num_faces(), stations.len()),
            |b| b.iter(|| model.gz(&stations)),
        );
    }
    group.finish();
}

fn model_update(c: &mut Criterion) {
    let origin = DVec3::new(500_000.0, 6_000_000.0, 0.0);
    let mut table = FormationTable::new();
    let fm = [2_400.0, 2_700.0, 2_950.0].map(|d| {
        table
            .insert(Formation::new(format!("F{d}")).with_density(d))
            .unwrap()
    });
    // 10^3 voxels of 200 m, three formations: ~3 300 faces × 1 024 stations.
    let n = 10;
    let mut model = voxels::voxel_model(n, 200.0, origin, |i, j, k| fm[(i + 2 * j + k) % 3]);
    let grid = StationGrid::spanning(
        [origin.x - 500.0, origin.y - 500.0],
        [origin.x + 2_500.0, origin.y + 2_500.0],
        [32, 32],
    )
    .unwrap();
    let stations = grid.at_height(origin.z + 100.0);
    let mut g = ModelGravity::new(&model, &table, 2_670.0, &stations).unwrap();
    let target = DVec3::new(1_000.0, 1_000.0, 1_000.0 - (n as f64 + 0.5) * 200.0);
    let v = model
        .topology()
        .vertices()
        .find(|&v| model.position(v) == Some(target))
        .unwrap();
    let around: Vec<_> = model
        .topology()
        .faces()
        .filter(|&f| {
            model
                .topology()
                .face_loops(f)
                .iter()
                .flatten()
                .any(|&x| x == v)
        })
        .collect();
    let moved = [target + DVec3::new(20.0, -15.0, 30.0), target];
    model.set_position(v, moved[0]).unwrap();
    g.update(&model, &around, &around).unwrap();
    let full = ModelGravity::new(&model, &table, 2_670.0, &stations).unwrap();
    let scale = full.gz().iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (a, b) in g.gz().iter().zip(full.gz()) {
        assert!((a - b).abs() <= 1e-9 * scale, "{a} vs {b}");
    }
    println!(
        "gravity model: {} weighted faces x {} stations, cache {:.0} MB; update of {} faces",
        full.num_faces(),
        stations.len(),
        full.cache_bytes() as f64 / 1e6,
        around.len()
    );
    let mut group = c.benchmark_group("gravity_model");
    group.sample_size(10);
    let mut k = 0;
    group.bench_function("incremental_update_12_faces", |b| {
        b.iter(|| {
            // Alternate between the two positions so each run is an edit.
            k += 1;
            model.set_position(v, moved[k % 2]).unwrap();
            g.update(&model, &around, &around).unwrap()
        })
    });
    group.bench_function("full_recompute", |b| {
        b.iter(|| ModelGravity::new(&model, &table, 2_670.0, &stations).unwrap())
    });
    group.finish();
}

fn demo_model(c: &mut Criterion) {
    use terrane::gravity::model::{fan_field, model_field};
    let res = demo::env("TERRANE_BENCH_RESOLUTION", 1000.0);
    let (r, b) = demo::raw_demo(res);
    let smoothed = (demo::env("TERRANE_BENCH_SMOOTH", 1.0) != 0.0).then(|| {
        let cfg = terrane::smooth::SmoothConfig {
            max_sweeps: terrane::demo::pipeline::DEMO_SWEEPS,
            ..terrane::smooth::SmoothConfig::default()
        };
        terrane::smooth::smooth(&r, &cfg).unwrap().0
    });
    let model = smoothed.as_ref().unwrap_or(r.model());
    let table = r.formations();
    let stations = StationGrid::spanning([b.min.x, b.min.y], [b.max.x, b.max.y], [41, 25])
        .unwrap()
        .at_height(b.max.z + 100.0);
    let triangles: usize = model
        .topology()
        .faces()
        .map(|f| {
            terrane::gravity::model::face_triangles(model, f)
                .unwrap()
                .len()
        })
        .sum();
    let time = |f: &dyn Fn() -> Vec<terrane::gravity::Field>| {
        let t = Instant::now();
        let out = f();
        (t.elapsed().as_secs_f64(), out)
    };
    let (shared_s, shared) =
        time(&|| model_field(model, table, 2_670.0, &stations, &mut |_, _| {}).unwrap());
    let (fan_s, fan) = time(&|| fan_field(model, table, 2_670.0, &stations).unwrap());
    let scale = fan.iter().map(|f| f.g.length()).fold(0.0, f64::max);
    let worst = shared
        .iter()
        .zip(&fan)
        .map(|(a, b)| (a.g - b.g).length())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-12 * scale, "{worst} vs scale {scale}");
    println!(
        "gravity of the {} demo at {res} m: {} faces, {triangles} triangles x {} stations on {} threads: \
         shared edges {shared_s:.2} s, fan triangles {fan_s:.2} s, ratio {:.2}; largest difference {:.1e} of the largest field",
        if smoothed.is_some() { "smoothed" } else { "raw" },
        model.topology().num_faces(),
        stations.len(),
        rayon::current_num_threads(),
        shared_s / fan_s,
        worst / scale
    );
    let mut group = c.benchmark_group("gravity_demo");
    group.sample_size(10);
    group.bench_function("model_field_shared_edges", |b| {
        b.iter(|| model_field(model, table, 2_670.0, &stations, &mut |_, _| {}).unwrap())
    });
    group.bench_function("fan_field_each_triangle", |b| {
        b.iter(|| fan_field(model, table, 2_670.0, &stations).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench, model_update, demo_model);
criterion_main!(benches);
