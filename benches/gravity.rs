//! Face·station throughput of the polyhedral gravity forward model.
use criterion::{criterion_group, criterion_main, Criterion};
use glam::DVec3;
use terrane::gravity::{Body, PolyhedralModel};

fn bench(c: &mut Criterion) {
    let b = Body::cuboid(DVec3::ZERO, DVec3::ONE, 1.0);
    let m = PolyhedralModel::new(&[b]).unwrap();
    let st = vec![DVec3::new(0.5, 0.5, 2.0); 1000];
    c.bench_function("cube", |bch| bch.iter(|| m.gz(&st)));
}
criterion_group!(benches, bench);
criterion_main!(benches);
