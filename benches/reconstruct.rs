//! End-to-end sites → model (issue 5): 2 000, 10^5 and 10^6 coloured
//! sites (three folded layers and a lens, in a UTM-sized box), every back
//! end side by side, and one incremental insertion at 10^5 sites against a
//! rebuild.
//!
//! Before timing, each size is built once per back end and the model is
//! validated; the benchmark prints regions, faces and the peak resident
//! memory. `TERRANE_BENCH_SIZES=2000,100000` restricts the sizes.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use glam::DVec3;
use std::time::Instant;
use terrane::data::{Formation, FormationId, FormationTable, Provenance};
use terrane::delaunay::pure::order::SplitMix64;
use terrane::delaunay::Backend;
use terrane::discretize::{Rule, Site};
use terrane::geom::Aabb;
use terrane::reconstruct::{reconstruct, Config};

const ORIGIN: DVec3 = DVec3::new(350_000.0, 5_400_000.0, -3000.0);
const SIZE: DVec3 = DVec3::new(10_000.0, 10_000.0, 3000.0);

fn bounds() -> Aabb {
    Aabb {
        min: ORIGIN,
        max: ORIGIN + SIZE,
    }
}

fn data(n: usize, seed: u64) -> (Vec<Site>, FormationTable) {
    let mut t = FormationTable::new();
    let ids: Vec<FormationId> = ["Base", "Middle", "Top", "Lens"]
        .iter()
        .map(|n| t.insert(Formation::new(*n)).unwrap())
        .collect();
    let mut rng = SplitMix64(seed);
    let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let sites = (0..n)
        .map(|_| {
            let q = DVec3::new(u(), u(), u());
            let p = ORIGIN + q * SIZE;
            let fold = 300.0 * (q.x * 6.0).sin() * (q.y * 4.0).cos();
            let z = p.z - ORIGIN.z - fold;
            let lens = ((q - DVec3::new(0.6, 0.4, 0.5)) * SIZE).length() < 1500.0;
            let f = if lens {
                ids[3]
            } else if z < 1000.0 {
                ids[0]
            } else if z < 2000.0 {
                ids[1]
            } else {
                ids[2]
            };
            Site {
                position: p,
                formation: f,
                rule: Rule::Point,
                observation: Provenance::line("bench", 1),
                side: None,
            }
        })
        .collect();
    (sites, t)
}

fn sizes() -> Vec<usize> {
    std::env::var("TERRANE_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![2_000, 100_000, 1_000_000])
}

/// Peak resident set of this process (Linux), in MiB.
fn peak_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn bench_build(c: &mut Criterion) {
    let mut group = c.benchmark_group("reconstruct");
    group.sample_size(10);
    let backends: Vec<Backend> = Backend::all()
        .into_iter()
        .filter(|&b| b != Backend::PureParallel)
        .collect();
    for n in sizes() {
        let (sites, t) = data(n, 1);
        let mut secs = Vec::new();
        for &b in &backends {
            let t0 = Instant::now();
            let r = reconstruct(&sites, &t, &bounds(), &Config::on(b)).unwrap();
            let dt = t0.elapsed().as_secs_f64();
            r.model().validate().unwrap();
            secs.push(dt);
            eprintln!(
                "n = {n} {}: {:.3} s once, {} regions, {} faces, peak RSS {:.0} MiB",
                b.name(),
                dt,
                r.report().regions.len(),
                r.model().topology().num_faces(),
                peak_mib().unwrap_or(f64::NAN)
            );
        }
        if secs.len() == 2 {
            eprintln!("n = {n}: pure / cgal time ratio {:.2}", secs[0] / secs[1]);
        }
        if n > 100_000 {
            // One timed build per back end above; criterion's ten samples
            // of a 10^6 build would take minutes.
            continue;
        }
        for &b in &backends {
            group.bench_with_input(BenchmarkId::new(b.name(), n), &n, |bench, _| {
                bench.iter(|| reconstruct(&sites, &t, &bounds(), &Config::on(b)).unwrap())
            });
        }
    }
    group.finish();
}

fn bench_incremental(c: &mut Criterion) {
    let n = 100_000;
    let (sites, t) = data(n + 1, 2);
    let (old, new) = sites.split_at(n);
    let base = reconstruct(old, &t, &bounds(), &Config::default()).unwrap();
    let mut group = c.benchmark_group("reconstruct_update");
    group.sample_size(10);
    group.bench_function("insert_one_site_1e5", |bench| {
        bench.iter_batched(
            || reconstruct(old, &t, &bounds(), &Config::default()).unwrap(),
            |mut r| r.insert_sites(new).unwrap(),
            criterion::BatchSize::PerIteration,
        )
    });
    group.bench_function("rebuild_1e5", |bench| {
        bench.iter(|| reconstruct(&sites, &t, &bounds(), &Config::default()).unwrap())
    });
    group.finish();
    drop(base);
}

criterion_group!(benches, bench_build, bench_incremental);
criterion_main!(benches);
