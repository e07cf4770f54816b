//! Insertion order: BRIO (biased randomised insertion order, Amenta, Choi &
//! Rote 2003) with every round sorted along a 3D Hilbert curve.
//!
//! Why: random order gives the expected O(n log n) bound of incremental
//! Delaunay; sorting each round along a space-filling curve makes consecutive
//! points neighbours, so the locate walk from the previous insertion is a
//! few steps and the touched cells stay in cache.

use rayon::prelude::*;

/// Bits per axis of the Hilbert key (3 × 21 = 63 bits).
const BITS: u32 = 21;

/// A small deterministic generator (splitmix64): reproducible orders from a
/// seed, no dependency.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform index in `0..n` (n > 0).
    #[inline]
    pub fn below(&mut self, n: usize) -> usize {
        (((self.next_u64() >> 32) * n as u64) >> 32) as usize
    }
}

/// Hilbert index of a point with integer coordinates in `0..2^BITS`
/// (Skilling, "Programming the Hilbert curve", AIP Conf. Proc. 707, 2004):
/// undo the excess work of the transposed representation, Gray-encode, then
/// interleave the bits of the transposed axes.
pub fn hilbert_key(mut x: [u32; 3]) -> u64 {
    let m: u32 = 1 << (BITS - 1);
    // Inverse undo.
    let mut q = m;
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            if x[i] & q != 0 {
                x[0] ^= p;
            } else {
                let t = (x[0] ^ x[i]) & p;
                x[0] ^= t;
                x[i] ^= t;
            }
        }
        q >>= 1;
    }
    // Gray encode.
    x[1] ^= x[0];
    x[2] ^= x[1];
    let mut t = 0;
    let mut q = m;
    while q > 1 {
        if x[2] & q != 0 {
            t ^= q - 1;
        }
        q >>= 1;
    }
    for v in &mut x {
        *v ^= t;
    }
    // Interleave: the most significant bit of axis 0 first.
    let mut key = 0u64;
    for b in (0..BITS).rev() {
        for v in &x {
            key = (key << 1) | u64::from((v >> b) & 1);
        }
    }
    key
}

/// Hilbert keys of the given points, quantised over their bounding box.
fn hilbert_keys(points: &[[f64; 3]], ids: &[u32]) -> Vec<(u64, u32)> {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in ids {
        let p = &points[i as usize];
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    // One scale for all axes keeps the curve's locality isotropic.
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let scale = if extent > 0.0 {
        ((1u64 << BITS) - 1) as f64 / extent
    } else {
        0.0
    };
    ids.par_iter()
        .map(|&i| {
            let p = &points[i as usize];
            let q = [0, 1, 2].map(|k| ((p[k] - lo[k]) * scale) as u32);
            (hilbert_key(q), i)
        })
        .collect()
}

/// Sort point ids along the Hilbert curve (ties by id, so deterministic).
pub fn hilbert_sort(points: &[[f64; 3]], ids: &mut [u32]) {
    let mut keyed = hilbert_keys(points, ids);
    keyed.par_sort_unstable();
    for (slot, (_, i)) in ids.iter_mut().zip(keyed) {
        *slot = i;
    }
}

/// The BRIO order of `ids`: a seeded shuffle split into rounds of doubling
/// size (the last round holds half the points), each round Hilbert-sorted.
pub fn brio_order(points: &[[f64; 3]], ids: &[u32], seed: u64) -> Vec<u32> {
    brio_rounds(points, ids, seed).0
}

/// The BRIO order and the end index of each round in it.
pub fn brio_rounds(points: &[[f64; 3]], ids: &[u32], seed: u64) -> (Vec<u32>, Vec<usize>) {
    let mut order = ids.to_vec();
    let mut rng = SplitMix64(seed);
    for i in (1..order.len()).rev() {
        let j = rng.below(i + 1);
        order.swap(i, j);
    }
    // Rounds smaller than this are merged into the first one: below it the
    // randomisation buys nothing and the sort costs more than it saves.
    const FIRST_ROUND: usize = 64;
    let mut ends = Vec::new();
    let mut end = order.len();
    while end > FIRST_ROUND {
        ends.push(end);
        end /= 2;
    }
    ends.push(end);
    ends.reverse();
    let mut start = 0;
    for &end in &ends {
        hilbert_sort(points, &mut order[start..end]);
        start = end;
    }
    (order, ends)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hilbert_keys_of_a_small_grid_are_a_bijection_and_adjacent() {
        // On a 4×4×4 sub-grid at the origin, scaled to the full key range,
        // consecutive cells along the curve must be face neighbours.
        let shift = BITS - 2;
        let mut cells: Vec<(u64, [u32; 3])> = Vec::new();
        for x in 0..4u32 {
            for y in 0..4u32 {
                for z in 0..4u32 {
                    let p = [x << shift, y << shift, z << shift];
                    cells.push((hilbert_key(p), [x, y, z]));
                }
            }
        }
        cells.sort_unstable();
        cells.dedup_by_key(|c| c.0);
        assert_eq!(cells.len(), 64);
        for w in cells.windows(2) {
            let d: u32 = (0..3).map(|k| w[0].1[k].abs_diff(w[1].1[k])).sum();
            assert_eq!(d, 1, "{:?} -> {:?} not adjacent", w[0].1, w[1].1);
        }
    }

    #[test]
    fn brio_is_a_permutation_and_reproducible() {
        let points: Vec<[f64; 3]> = (0..1000)
            .map(|i| [(i * 7 % 13) as f64, (i % 17) as f64, i as f64])
            .collect();
        let ids: Vec<u32> = (0..1000).collect();
        let a = brio_order(&points, &ids, 42);
        let b = brio_order(&points, &ids, 42);
        assert_eq!(a, b);
        let mut s = a.clone();
        s.sort_unstable();
        assert_eq!(s, ids);
    }
}
