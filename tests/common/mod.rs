//! Point sets shared by the Delaunay test suites: general position and the
//! degenerate configurations that geological data produce (lattices,
//! co-spherical points, UTM offsets, duplicates, co-planar slabs).
#![allow(dead_code)]

use terrane::delaunay::pure::order::SplitMix64;
use terrane::delaunay::DVec3;

/// Uniform random points in the unit cube.
pub fn uniform(n: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = SplitMix64(seed);
    let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    (0..n).map(|_| DVec3::new(u(), u(), u())).collect()
}

/// An `n × n × n` integer lattice, optionally shifted.
pub fn lattice(n: usize, shift: DVec3) -> Vec<DVec3> {
    let mut v = Vec::with_capacity(n * n * n);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                v.push(DVec3::new(i as f64, j as f64, k as f64) + shift);
            }
        }
    }
    v
}

/// `count` integer points exactly on the sphere x² + y² + z² = 225²
/// (there are 2 550 such points): every in-sphere test among them is zero.
pub fn cospherical(count: usize, seed: u64) -> Vec<DVec3> {
    const N: i64 = 225 * 225;
    let mut v = Vec::new();
    for x in -225i64..=225 {
        for y in -225i64..=225 {
            let z2 = N - x * x - y * y;
            if z2 < 0 {
                continue;
            }
            let z = (z2 as f64).sqrt() as i64;
            if z * z == z2 {
                v.push(DVec3::new(x as f64, y as f64, z as f64));
                if z != 0 {
                    v.push(DVec3::new(x as f64, y as f64, -z as f64));
                }
            }
        }
    }
    assert!(v.len() >= count, "only {} co-spherical points", v.len());
    let mut rng = SplitMix64(seed);
    for i in (1..v.len()).rev() {
        v.swap(i, rng.below(i + 1));
    }
    v.truncate(count);
    v
}

/// Random points on a small grid with many exact duplicates.
pub fn with_duplicates(n: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = SplitMix64(seed);
    (0..n)
        .map(|_| {
            let mut g = || rng.below(6) as f64;
            DVec3::new(g(), g(), g())
        })
        .collect()
}

/// Co-planar slabs: three horizontal planes of random points (x, y) with z
/// exactly 0, 1 or 2, plus a few points off those planes.
pub fn coplanar_slabs(per_plane: usize, off_plane: usize, seed: u64) -> Vec<DVec3> {
    let mut rng = SplitMix64(seed);
    let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let mut v = Vec::new();
    for z in [0.0, 1.0, 2.0] {
        for _ in 0..per_plane {
            v.push(DVec3::new(u(), u(), z));
        }
    }
    for _ in 0..off_plane {
        v.push(DVec3::new(u(), u(), 2.0 * u()));
    }
    v
}

/// Number of distinct points.
pub fn distinct(points: &[DVec3]) -> usize {
    let mut v: Vec<[u64; 3]> = points
        .iter()
        .map(|p| {
            p.to_array()
                .map(|x| (if x == 0.0 { 0.0 } else { x }).to_bits())
        })
        .collect();
    v.sort_unstable();
    v.dedup();
    v.len()
}
