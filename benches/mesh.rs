//! Region meshing time and tetrahedra per second, both back ends on the
//! same model (a 4 × 4 × 3 block of four layers with tilted contacts) at
//! two resolutions (volume bounds 0.05 and 0.005, radius–edge 2.0), with
//! the pure / native time ratio printed. Before timing, each back end's
//! mesh is checked for region volumes, so a fast wrong answer cannot pass.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::time::{Duration, Instant};
use terrane::mesh::testing::layered_block;
use terrane::mesh::{mesh_model, MeshBackend, MeshConfig};

fn backends() -> Vec<MeshBackend> {
    if terrane::NATIVE {
        vec![MeshBackend::Native, MeshBackend::Pure]
    } else {
        vec![MeshBackend::Pure]
    }
}

fn bench_mesh(c: &mut Criterion) {
    let (model, regions) = layered_block(4);
    let mut group = c.benchmark_group("mesh_model");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    for max_volume in [0.05, 0.005] {
        let mut seconds = Vec::new();
        for backend in backends() {
            let cfg = MeshConfig {
                quality: Some(2.0),
                max_volume: Some(max_volume),
                backend,
                preserve_boundary: false,
            };
            let t0 = Instant::now();
            let (mesh, report) = mesh_model(&model, &cfg).unwrap();
            let secs = t0.elapsed().as_secs_f64();
            for &r in &regions {
                let want = model.region_volume(r).unwrap();
                assert!((mesh.region_volume(r) - want).abs() <= 1e-9 * want);
            }
            eprintln!(
                "{:>6} a={max_volume}: {} tets, {} points, {:.0} tets/s, min dihedral {:.2}°, max radius-edge {:.2}",
                backend.name(),
                mesh.tets.len(),
                mesh.points.len(),
                mesh.tets.len() as f64 / secs,
                report.quality.min_dihedral,
                report.quality.max_radius_edge
            );
            seconds.push(secs);
            group.throughput(Throughput::Elements(mesh.tets.len() as u64));
            group.bench_with_input(
                BenchmarkId::new(backend.name(), max_volume),
                &cfg,
                |b, cfg| b.iter(|| mesh_model(&model, cfg).unwrap()),
            );
        }
        if seconds.len() == 2 {
            eprintln!(
                "a={max_volume}: pure / native time ratio {:.1}",
                seconds[1] / seconds[0]
            );
        }
    }
    group.finish();
}

criterion_group!(benches, bench_mesh);
criterion_main!(benches);
