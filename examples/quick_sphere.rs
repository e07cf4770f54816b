#[path = "../tests/common/mod.rs"]
mod common;
use std::time::Instant;
use terrane::delaunay::Backend;
fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(2000);
    let pts = common::cospherical(n, 9);
    for b in Backend::all() {
        let t = Instant::now();
        let tri = b.build(&pts).unwrap();
        let m = tri.snapshot();
        println!("{} build {:?} cells {}", b.name(), t.elapsed(), m.num_cells());
        let t = Instant::now();
        m.check_delaunay().unwrap();
        println!("check {:?}", t.elapsed());
    }
}
