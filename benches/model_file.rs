//! The model file: size and load time of the smoothed demo (issue 21).
//!
//! For each resolution in `TERRANE_BENCH_RESOLUTIONS` (metres, comma
//! separated; default `2000,1000`) the demo pipeline writes its
//! `model.bin` as `terrane demo --no-remesh` does (smoothed, the demo's
//! sweep limit: the largest boundary the demo writes);
//! the table gives the boundary triangles, the binary and JSON sizes, bytes
//! per triangle, the five largest columns and the save times. Criterion
//! times `load_model` (decode + every check, `Topology::validate`
//! included) of each binary file and, for the coarsest resolution, of its
//! JSON twin.

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Instant;
use terrane::demo::pipeline::{run, Options, Remeshing};
use terrane::model_file::{binary_columns, load_model, save_model, NativeFormat};

fn resolutions() -> Vec<f64> {
    std::env::var("TERRANE_BENCH_RESOLUTIONS")
        .unwrap_or_else(|_| "2000,1000".into())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect()
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("terrane-bench-model-file-{}", std::process::id()));
    let mut files = Vec::new();
    println!("resolution  triangles  model.bin (B)  B/triangle  model.json (B)  B/triangle  save bin (s)  save json (s)");
    for res in resolutions() {
        let out = dir.join(format!("{res}"));
        let _ = std::fs::remove_dir_all(&out);
        run(
            &out,
            &Options {
                resolution: res,
                remesh: Remeshing::Off,
                ..Options::default()
            },
        )
        .unwrap();
        let bin = out.join("model.bin");
        let file = load_model(&bin).unwrap();
        let faces = file.model().topology().num_faces() as f64;
        let t = Instant::now();
        save_model(&out.join("again.bin"), &file, NativeFormat::Binary).unwrap();
        let save_bin = t.elapsed().as_secs_f64();
        let json = out.join("model.json");
        let t = Instant::now();
        save_model(&json, &file, NativeFormat::Json).unwrap();
        let save_json = t.elapsed().as_secs_f64();
        let (b, j) = (
            std::fs::metadata(&bin).unwrap().len() as f64,
            std::fs::metadata(&json).unwrap().len() as f64,
        );
        println!(
            "{res:>10}  {faces:>9}  {b:>13}  {:>10.1}  {j:>14}  {:>10.1}  {save_bin:>12.3}  {save_json:>13.3}",
            b / faces,
            j / faces
        );
        let columns = binary_columns("model.bin", &std::fs::read(&bin).unwrap()).unwrap();
        let top: Vec<String> = columns
            .iter()
            .take(5)
            .map(|(n, s)| format!("{n} {:.1}", *s as f64 / faces))
            .collect();
        println!(
            "            largest columns (B/triangle): {}",
            top.join(", ")
        );
        files.push((res, bin, json));
    }
    let mut g = c.benchmark_group("load");
    g.sample_size(10);
    for (k, (res, bin, json)) in files.iter().enumerate() {
        g.bench_function(format!("bin_{res}"), |b| {
            b.iter(|| load_model(bin).unwrap())
        });
        if k == 0 {
            g.bench_function(format!("json_{res}"), |b| {
                b.iter(|| load_model(json).unwrap())
            });
        }
    }
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
