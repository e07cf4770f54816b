//! Boundary remeshing time, both back ends on the same model, with the
//! pure / native time ratio printed (issue 17's goal: the 1000 m demo
//! boundary to 250 m edges in < 10 s, pure ≤ 2× native).
//!
//! * One run per back end outside criterion on the demo project built as
//!   `terrane demo --write-project d; terrane build d/project.toml` builds
//!   it, at resolution `TERRANE_REMESH_RES` (m, default 1000) to edges of
//!   a quarter of it: time, triangles, share of edges in the band, distance
//!   to the input against its tolerance, sites outside, self-intersections.
//!   A run whose result is not faithful is reported as such (the error),
//!   not timed as a success. About a minute and a half per back end at
//!   1000 m.
//! * `remesh_demo`: criterion, 10 samples per back end, of the 4000 m demo
//!   to 1000 m edges (4–7 s each; about three minutes with both).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::time::{Duration, Instant};
use terrane::remesh::{RemeshBackend, RemeshConfig};
use terrane::{BuildOptions, Model, Project};

#[path = "support/demo.rs"]
mod support;

fn backends() -> Vec<RemeshBackend> {
    if terrane::NATIVE {
        vec![RemeshBackend::Native, RemeshBackend::Pure]
    } else {
        vec![RemeshBackend::Pure]
    }
}

/// The demo model at `resolution` (m), built from its written project.
fn demo(resolution: f64) -> Model {
    let dir = std::env::temp_dir().join(format!(
        "terrane-bench-remesh-{}-{resolution}",
        std::process::id()
    ));
    let path = terrane::demo::cadomian::write_project(&dir, resolution).unwrap();
    let model = Project::open(&path)
        .unwrap()
        .build(&BuildOptions::default())
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    model
}

fn config(edge: f64, backend: RemeshBackend) -> RemeshConfig {
    RemeshConfig {
        backend,
        ..RemeshConfig::new(edge)
    }
}

/// One remeshing run with its row printed; the seconds if it succeeded.
fn timed_run(label: &str, model: &Model, c: &RemeshConfig) -> Option<f64> {
    let t0 = Instant::now();
    let result = model.remesh(c);
    let secs = t0.elapsed().as_secs_f64();
    match result {
        Ok((_, r)) => {
            eprintln!(
                "{label} {:?}: {secs:.2} s, {} -> {} triangles, {:.1}% of edges in [4/5, 4/3] of {}, distance {:.3} (tolerance {:.3}), {} of {} sites outside, {} self-intersections",
                c.backend,
                r.input_triangles,
                r.triangles,
                100.0 * r.in_band,
                c.edge,
                r.hausdorff,
                r.tolerance,
                r.sites_outside,
                r.sites_tested,
                r.self_intersections
            );
            Some(secs)
        }
        Err(e) => {
            eprintln!("{label} {:?}: {secs:.2} s, refused: {e}", c.backend);
            None
        }
    }
}

fn bench_remesh(c: &mut Criterion) {
    let resolution = support::env("TERRANE_REMESH_RES", 1000.0);
    let model = demo(resolution);
    let label = format!("demo {resolution} m to {} m edges", resolution / 4.0);
    let seconds: Vec<Option<f64>> = backends()
        .into_iter()
        .map(|b| timed_run(&label, &model, &config(resolution / 4.0, b)))
        .collect();
    if let [Some(native), Some(pure)] = seconds[..] {
        eprintln!(
            "{label}: pure / native time ratio {:.2} (single run)",
            pure / native
        );
    }

    let mut group = c.benchmark_group("remesh_demo");
    group.sample_size(10);
    // Each sample is seconds: ten of them need about a minute.
    group.measurement_time(Duration::from_secs(70));
    let small = demo(4000.0);
    for backend in backends() {
        let cfg = config(1000.0, backend);
        if timed_run("demo 4000 m to 1000 m edges", &small, &cfg).is_none() {
            continue;
        }
        group.bench_with_input(
            BenchmarkId::new(format!("{backend:?}"), 4000),
            &cfg,
            |b, cfg| b.iter(|| small.remesh(cfg).unwrap()),
        );
    }
    group.finish();
}

criterion_group!(benches, bench_remesh);
criterion_main!(benches);
