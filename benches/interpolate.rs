//! The interpolated field of `discretize::interpolate` (issue 16): 2 000
//! and 20 000 contact points of three folded horizons with 200
//! orientations, solved on the default 12 000-node grid (the goal:
//! 20 000 contact points in < 2 s on 2 cores). Before timing, each size is
//! solved once and its misfit printed, so a wrong field shows up next to
//! its time.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use glam::DVec3;
use terrane::delaunay::pure::order::SplitMix64;
use terrane::discretize::interpolate::field::{
    solve, GradientConstraint, Grid, GridSpec, ValueConstraint, Weights,
};
use terrane::geom::Aabb;

const SIZE: DVec3 = DVec3::new(40_000.0, 24_000.0, 7_000.0);

/// Horizon k at z = 1500 k + fold(x, y), in a box centred on 0.
fn fold(p: DVec3) -> f64 {
    400.0 * (p.x / 6_000.0).sin() * (p.y / 9_000.0).cos()
}

fn constraints(n: usize) -> (Vec<ValueConstraint>, Vec<GradientConstraint>) {
    let mut rng = SplitMix64(n as u64);
    let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    let values = (0..n)
        .map(|i| {
            let k = i % 3;
            let mut p = DVec3::new(u() * SIZE.x, u() * SIZE.y, 0.0);
            p.z = -1_500.0 + 1_500.0 * k as f64 + fold(p);
            ValueConstraint {
                position: p,
                horizon: k,
                weight: 1.0,
            }
        })
        .collect();
    let gradients = (0..200)
        .map(|_| {
            let mut p = DVec3::new(u() * SIZE.x, u() * SIZE.y, u() * SIZE.z);
            p.z = p.z.clamp(-3_000.0, 3_000.0);
            let e = 1.0;
            let dx = (fold(p + DVec3::X * e) - fold(p - DVec3::X * e)) / (2.0 * e);
            let dy = (fold(p + DVec3::Y * e) - fold(p - DVec3::Y * e)) / (2.0 * e);
            GradientConstraint {
                position: p,
                younging: DVec3::new(-dx, -dy, 1.0).normalize(),
                weight: 1.0,
            }
        })
        .collect();
    (values, gradients)
}

fn grid() -> Grid {
    let b = Aabb {
        min: -SIZE / 2.0,
        max: SIZE / 2.0,
    };
    Grid::covering(
        &b,
        GridSpec {
            spacing: 500.0,
            max_nodes: 12_000,
        },
    )
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("interpolate");
    g.sample_size(10);
    for n in [2_000usize, 20_000] {
        let (values, gradients) = constraints(n);
        let f = solve(
            grid(),
            3,
            &values,
            &gradients,
            Weights::default(),
            &|_, _| false,
        )
        .unwrap();
        let rms = (values
            .iter()
            .map(|v| (f.value(v.position) - f.levels[v.horizon]).powi(2))
            .sum::<f64>()
            / n as f64)
            .sqrt();
        println!(
            "{n} contacts: grid {:?}, levels {:.0?}, misfit rms {rms:.1} m",
            f.grid.n, f.levels
        );
        g.bench_with_input(BenchmarkId::new("solve", n), &n, |b, _| {
            b.iter(|| {
                solve(
                    grid(),
                    3,
                    &values,
                    &gradients,
                    Weights::default(),
                    &|_, _| false,
                )
                .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
