use std::time::Instant;
use terrane::delaunay::pure::order::SplitMix64;
use terrane::delaunay::pure::PureTriangulation;
use terrane::delaunay::{DVec3, Triangulation};
fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(100000);
    let mut rng = SplitMix64(7);
    let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let pts: Vec<DVec3> = (0..n).map(|_| DVec3::new(u(), u(), u())).collect();
    let t = Instant::now();
    let tri = PureTriangulation::new(&pts).unwrap();
    let dt = t.elapsed();
    let m = tri.snapshot();
    println!("n={n} {:?} cells={} per pt {:.2} bytes/cell {:.1}", dt, m.num_cells(), m.num_cells() as f64 / n as f64, tri.bytes_per_cell());
    if n <= 200000 { m.check_delaunay().unwrap(); println!("delaunay ok vol {} hull {}", m.volume(), m.hull_volume()); }
}
