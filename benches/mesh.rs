//! Region meshing time and tetrahedra per second, both back ends on the
//! same models, with the pure / native time ratio printed:
//!
//! * `mesh_demo`: the reconstructed Cadomian demo model (built exactly as
//!   `terrane demo` does, pure Delaunay back end) at two sampling steps,
//!   16 000 m and 8 000 m. Timed as conforming Delaunay meshes of the PLC
//!   (no quality bound): refinement of the demo to a radius–edge bound
//!   ends at the pure mesher's small-feature floor and Steiner cap
//!   (`mesh::conform`, step 6), so its time measures where those rules
//!   stop rather than the mesher's speed. One run outside criterion with
//!   the bound 2.0 per back end and resolution is printed beside it
//!   (time, tets/s, cells left above the bound); the pure ones take one
//!   to two minutes each, so the whole bench takes about six minutes.
//! * `mesh_model`: a 4 × 4 × 3 block of four layers with tilted contacts
//!   at two volume bounds (0.05 and 0.005, radius–edge 2.0).
//! * issue 17's goal, printed outside criterion: the demo exactly as
//!   `terrane demo` writes it (smoothed and remeshed) at resolution
//!   `TERRANE_MESH_DEMO_RES` (m, default 1000), meshed by each back end at
//!   radius–edge 1.4 once: time, tetrahedra, minimum dihedral, cells left
//!   above the bound (pure), and the pure / native time ratio. About a
//!   minute with the demo run.
//!
//! Before timing, each back end's mesh is checked for region volumes
//! (against the PLC's, to 1e-9 relative), so a fast wrong answer cannot
//! pass. Criterion runs 10 samples of each.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::time::{Duration, Instant};
use terrane::mesh::testing::{layered_block, region_volume_mismatch};
use terrane::mesh::{mesh_model, MeshBackend, MeshConfig, Plc};
use terrane::topology::Model;

fn backends() -> Vec<MeshBackend> {
    if terrane::NATIVE {
        vec![MeshBackend::Native, MeshBackend::Pure]
    } else {
        vec![MeshBackend::Pure]
    }
}

fn cfg(backend: MeshBackend, quality: Option<f64>, max_volume: Option<f64>) -> MeshConfig {
    MeshConfig {
        quality,
        max_volume,
        backend,
        preserve_boundary: false,
        ..MeshConfig::default()
    }
}

/// The built-in demo model at sampling step `resolution` (m), built as
/// `terrane demo` built it before the interpolated sites (issue 16).
fn demo_model(resolution: f64) -> Model {
    use terrane::demo::cadomian;
    let data = cadomian::data(resolution);
    // The 2001 discretisation (observed sites only), on which these
    // meshing measures were made: the interpolated sites add a raw Voronoi
    // boundary at the default step whatever the resolution, which is the
    // remeshing operator's input (issue 17), not the mesher's.
    let mut cfg = cadomian::config(resolution);
    cfg.interpolation.enabled = false;
    let d = terrane::discretize::discretize(&data, &cfg).unwrap();
    terrane::reconstruct::reconstruct(
        &d.sites,
        &d.formations,
        &cadomian::extent().bounds,
        &terrane::reconstruct::Config::on(terrane::delaunay::Backend::Pure),
    )
    .unwrap()
    .into_model()
}

/// One meshing run, checked against the PLC's region volumes; prints a
/// row and returns the seconds and the number of tetrahedra.
fn timed_run(label: &str, model: &Model, plc: &Plc, c: &MeshConfig) -> (f64, usize) {
    let t0 = Instant::now();
    let (mesh, report) = mesh_model(model, c).unwrap();
    let secs = t0.elapsed().as_secs_f64();
    if let Some(m) = region_volume_mismatch(plc, &mesh) {
        panic!("{label}: {m}");
    }
    let left = report
        .pure
        .as_ref()
        .map(|p| format!(", {} cells above the bounds left", p.bad_cells_left))
        .unwrap_or_else(|| {
            if report.capped {
                format!(
                    ", stopped at the Steiner cap: {} above the bound",
                    report.above_bound
                )
            } else {
                ", uncapped".into()
            }
        });
    eprintln!(
        "{label} {:>6} quality {:?}: {:.3} s, {} tets, {} points, {:.0} tets/s, min dihedral {:.2}°, max radius-edge {:.2}{left}",
        c.backend.name(),
        c.quality,
        secs,
        mesh.tets.len(),
        mesh.points.len(),
        mesh.tets.len() as f64 / secs,
        report.quality.min_dihedral,
        report.quality.max_radius_edge
    );
    (secs, mesh.tets.len())
}

fn bench_demo(c: &mut Criterion) {
    let mut group = c.benchmark_group("mesh_demo");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(5));
    for resolution in [16_000.0, 8_000.0] {
        let model = demo_model(resolution);
        let plc = Plc::from_model(&model).unwrap();
        let label = format!("demo {resolution} m");
        eprintln!(
            "{label}: {} PLC points, {} facets, {} regions",
            plc.points.len(),
            plc.facets.len(),
            plc.seeds.len()
        );
        for quality in [None, Some(2.0)] {
            let mut seconds = Vec::new();
            for backend in backends() {
                let c = cfg(backend, quality, None);
                let (secs, tets) = timed_run(&label, &model, &plc, &c);
                seconds.push(secs);
                if quality.is_none() {
                    group.throughput(Throughput::Elements(tets as u64));
                    group.bench_with_input(
                        BenchmarkId::new(backend.name(), resolution),
                        &c,
                        |b, c| b.iter(|| mesh_model(&model, c).unwrap()),
                    );
                }
            }
            if seconds.len() == 2 {
                eprintln!(
                    "{label} quality {quality:?}: pure / native time ratio {:.1} (single run)",
                    seconds[1] / seconds[0]
                );
            }
        }
    }
    group.finish();
}

fn bench_block(c: &mut Criterion) {
    let (model, _) = layered_block(4);
    let plc = Plc::from_model(&model).unwrap();
    let mut group = c.benchmark_group("mesh_model");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    for max_volume in [0.05, 0.005] {
        let mut seconds = Vec::new();
        for backend in backends() {
            let c = cfg(backend, Some(2.0), Some(max_volume));
            let (secs, tets) = timed_run(&format!("block a={max_volume}"), &model, &plc, &c);
            seconds.push(secs);
            group.throughput(Throughput::Elements(tets as u64));
            group.bench_with_input(BenchmarkId::new(backend.name(), max_volume), &c, |b, c| {
                b.iter(|| mesh_model(&model, c).unwrap())
            });
        }
        if seconds.len() == 2 {
            eprintln!(
                "block a={max_volume}: pure / native time ratio {:.1} (single run)",
                seconds[1] / seconds[0]
            );
        }
    }
    group.finish();
}

/// Issue 17's case: the demo as it ships, remeshed, at quality 1.4.
fn bench_remeshed_demo(_: &mut Criterion) {
    use terrane::demo::pipeline::{run, Options};
    let resolution = std::env::var("TERRANE_MESH_DEMO_RES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000.0);
    let dir = std::env::temp_dir().join(format!(
        "terrane-bench-mesh-demo-{}-{resolution}",
        std::process::id()
    ));
    let rep = run(
        &dir,
        &Options {
            resolution,
            ..Options::default()
        },
    )
    .unwrap();
    let file = terrane::model_file::load_model_dir(&dir).unwrap();
    let model = file.model();
    let _ = std::fs::remove_dir_all(&dir);
    let plc = Plc::from_model(model).unwrap();
    let label = format!("remeshed demo {resolution} m");
    eprintln!(
        "{label}: remeshed to {:?} m edges ({}), {} PLC points, {} facets",
        rep.remesh_edge,
        rep.remeshing
            .as_ref()
            .map(|r| format!("{} triangles", r.triangles))
            .or(rep.remesh_failed.clone())
            .unwrap_or_default(),
        plc.points.len(),
        plc.facets.len()
    );
    let seconds: Vec<f64> = backends()
        .into_iter()
        .map(|b| timed_run(&label, model, &plc, &cfg(b, Some(1.4), None)).0)
        .collect();
    if seconds.len() == 2 {
        eprintln!(
            "{label} quality 1.4: pure / native time ratio {:.1} (single run)",
            seconds[1] / seconds[0]
        );
    }
}

criterion_group!(benches, bench_demo, bench_block, bench_remeshed_demo);
criterion_main!(benches);
