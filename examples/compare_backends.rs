//! Build the same random points with every back end and print the times:
//! a quick look; the real numbers come from `cargo bench`.
use std::time::Instant;
use terrane::delaunay::pure::order::SplitMix64;
use terrane::delaunay::{Backend, DVec3};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let mut rng = SplitMix64(7);
    let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let pts: Vec<DVec3> = (0..n).map(|_| DVec3::new(u(), u(), u())).collect();
    let only = std::env::args().nth(2);
    for b in Backend::all()
        .into_iter()
        .filter(|b| only.as_deref().is_none_or(|o| o == b.name()))
    {
        let t = Instant::now();
        let tri = b.build(&pts).unwrap();
        let dt = t.elapsed();
        let cells = tri.snapshot().unwrap().num_cells();
        println!("{:>5} n={n}: {:?} ({} cells)", b.name(), dt, cells);
    }
}
