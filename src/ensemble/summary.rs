//! Online summaries of an ensemble: per-cell formation counts (never N
//! grids in memory) and per-realisation gravity, merged exactly.
//!
//! The counts are integers and the gravity rows are kept by realisation
//! index, so merging partial summaries (threads, MPI ranks) in any order
//! gives the same numbers bit for bit: the statistics are computed once,
//! at the end, in index order.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::EnsembleError;

/// Counts of the formation seen at each cell centre, and the gravity of
/// each realisation.
///
/// ```
/// use terrane::ensemble::Summary;
/// // Two cells, two formations; three realisations.
/// let mut s = Summary::new(2, 2);
/// s.add_labels(&[0, 1]).unwrap();
/// s.add_labels(&[0, 0]).unwrap();
/// s.add_labels(&[0, 1]).unwrap();
/// assert_eq!(s.probability(0), vec![1.0, 1.0 / 3.0]);
/// assert_eq!(s.cardinality(), vec![1, 2]);
/// assert_eq!(s.mode(), vec![0, 1]);
/// // H = −(1/3 log₂ 1/3 + 2/3 log₂ 2/3) = 0.918 bits.
/// assert!((s.entropy()[1] - 0.9183).abs() < 1e-4);
/// assert_eq!(s.entropy()[0], 0.0);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    cells: usize,
    formations: usize,
    realisations: u64,
    /// `counts[category · cells + cell]`; category `formations` is "no
    /// formation" (code −1: outside the model).
    counts: Vec<u32>,
    gravity: BTreeMap<u64, Vec<f64>>,
}

impl Summary {
    /// An empty summary of `cells` cells and `formations` formations.
    pub fn new(cells: usize, formations: usize) -> Summary {
        Summary {
            cells,
            formations,
            realisations: 0,
            counts: vec![0; cells * (formations + 1)],
            gravity: BTreeMap::new(),
        }
    }

    /// Bytes the summary of `cells` cells, `formations` formations and
    /// `realisations` × `stations` gravity values takes.
    pub fn estimate_bytes(
        cells: usize,
        formations: usize,
        realisations: usize,
        stations: usize,
    ) -> u64 {
        (cells as u64) * (formations as u64 + 1) * 4 + (realisations as u64) * (stations as u64) * 8
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.cells
    }

    /// Number of formations.
    pub fn formations(&self) -> usize {
        self.formations
    }

    /// Realisations counted.
    pub fn realisations(&self) -> u64 {
        self.realisations
    }

    /// Adds one realisation's formation code per cell (−1: none).
    pub fn add_labels(&mut self, codes: &[i32]) -> Result<(), EnsembleError> {
        if codes.len() != self.cells {
            return Err(EnsembleError::Mismatch(format!(
                "{} labels for a grid of {} cells",
                codes.len(),
                self.cells
            )));
        }
        for (c, &f) in codes.iter().enumerate() {
            let cat = if f >= 0 && (f as usize) < self.formations {
                f as usize
            } else {
                self.formations
            };
            self.counts[cat * self.cells + c] += 1;
        }
        self.realisations += 1;
        Ok(())
    }

    /// Records the gravity (`gz`, mGal, one per station) of realisation
    /// `index`.
    pub fn add_gravity(&mut self, index: u64, gz: Vec<f64>) {
        self.gravity.insert(index, gz);
    }

    /// Merges another partial summary of the same grid (any order gives
    /// the same result).
    pub fn merge(&mut self, other: Summary) -> Result<(), EnsembleError> {
        if other.cells != self.cells || other.formations != self.formations {
            return Err(EnsembleError::Mismatch(
                "summaries of different grids".into(),
            ));
        }
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        self.realisations += other.realisations;
        self.gravity.extend(other.gravity);
        Ok(())
    }

    /// The raw counts, category-major (for a reduction across ranks).
    pub fn counts(&self) -> &[u32] {
        &self.counts
    }

    /// Rebuilds a summary from reduced counts and gathered gravity rows.
    pub fn from_parts(
        cells: usize,
        formations: usize,
        realisations: u64,
        counts: Vec<u32>,
        gravity: BTreeMap<u64, Vec<f64>>,
    ) -> Result<Summary, EnsembleError> {
        if counts.len() != cells * (formations + 1) {
            return Err(EnsembleError::Mismatch(format!(
                "{} counts for {cells} cells × {} categories",
                counts.len(),
                formations + 1
            )));
        }
        Ok(Summary {
            cells,
            formations,
            realisations,
            counts,
            gravity,
        })
    }

    fn count(&self, cat: usize, cell: usize) -> u32 {
        self.counts[cat * self.cells + cell]
    }

    /// The probability of formation `f` at each cell.
    pub fn probability(&self, f: usize) -> Vec<f32> {
        let n = self.realisations.max(1) as f64;
        (0..self.cells)
            .map(|c| (self.count(f, c) as f64 / n) as f32)
            .collect()
    }

    /// The probability that a cell lies outside the model (no formation).
    pub fn probability_none(&self) -> Vec<f32> {
        self.probability(self.formations)
    }

    /// Information entropy `H = −Σ p log₂ p` of each cell, in bits, over
    /// the formations (and "none"): Wellmann & Regenauer-Lieb (2012).
    pub fn entropy(&self) -> Vec<f32> {
        let n = self.realisations.max(1) as f64;
        (0..self.cells)
            .map(|c| {
                let mut h = 0.0f64;
                for cat in 0..=self.formations {
                    let k = self.count(cat, c);
                    if k > 0 {
                        let p = k as f64 / n;
                        h -= p * p.log2();
                    }
                }
                // −Σ p log p of a single category is −0.0: report 0.
                (h.max(0.0)) as f32
            })
            .collect()
    }

    /// The number of distinct formations seen at each cell.
    pub fn cardinality(&self) -> Vec<i32> {
        (0..self.cells)
            .map(|c| {
                (0..=self.formations)
                    .filter(|&cat| self.count(cat, c) > 0)
                    .count() as i32
            })
            .collect()
    }

    /// The most frequent formation code of each cell (−1 when "none"
    /// wins; ties go to the smallest code).
    pub fn mode(&self) -> Vec<i32> {
        (0..self.cells)
            .map(|c| {
                let mut best = (0u32, self.formations);
                for cat in 0..=self.formations {
                    let k = self.count(cat, c);
                    if k > best.0 {
                        best = (k, cat);
                    }
                }
                if best.1 == self.formations {
                    -1
                } else {
                    best.1 as i32
                }
            })
            .collect()
    }

    /// The gravity rows by realisation index.
    pub fn gravity(&self) -> &BTreeMap<u64, Vec<f64>> {
        &self.gravity
    }

    /// Mean and sample standard deviation (`n − 1`; 0 for one
    /// realisation) of the gravity at each station, in index order.
    pub fn gravity_stats(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let first = self.gravity.values().next()?;
        let s = first.len();
        let n = self.gravity.len() as f64;
        let mut mean = vec![0.0; s];
        for row in self.gravity.values() {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += v;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        let mut var = vec![0.0; s];
        for row in self.gravity.values() {
            for ((q, v), m) in var.iter_mut().zip(row).zip(&mean) {
                *q += (v - m) * (v - m);
            }
        }
        let sd = var
            .iter()
            .map(|q| if n > 1.0 { (q / (n - 1.0)).sqrt() } else { 0.0 })
            .collect();
        Some((mean, sd))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merging_in_any_order_is_exact() {
        let rows: Vec<Vec<i32>> = (0..9)
            .map(|k| (0..5).map(|c| (k * 7 + c * 3) % 4 - 1).collect())
            .collect();
        let mut all = Summary::new(5, 3);
        for (k, r) in rows.iter().enumerate() {
            all.add_labels(r).unwrap();
            all.add_gravity(k as u64, vec![k as f64 * 0.1, 1.0 / (k + 1) as f64]);
        }
        let mut parts = [Summary::new(5, 3), Summary::new(5, 3)];
        for (k, r) in rows.iter().enumerate().rev() {
            let p = &mut parts[k % 2];
            p.add_labels(r).unwrap();
            p.add_gravity(k as u64, vec![k as f64 * 0.1, 1.0 / (k + 1) as f64]);
        }
        let [a, b] = parts;
        let mut m = b;
        m.merge(a).unwrap();
        assert_eq!(m, all);
        assert_eq!(m.gravity_stats(), all.gravity_stats());
        // Probabilities of every category sum to 1 in every cell.
        for c in 0..5 {
            let s: f32 = (0..3).map(|f| m.probability(f)[c]).sum::<f32>() + m.probability_none()[c];
            assert!((s - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn gravity_statistics_are_the_sample_mean_and_deviation() {
        let mut s = Summary::new(1, 1);
        for (k, v) in [1.0, 2.0, 4.0].into_iter().enumerate() {
            s.add_gravity(k as u64, vec![v]);
        }
        let (m, sd) = s.gravity_stats().unwrap();
        assert!((m[0] - 7.0 / 3.0).abs() < 1e-15);
        // Sample variance of 1, 2, 4: ((4/3)² + (1/3)² + (5/3)²)/2 = 7/3.
        assert!((sd[0] - (7.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!(Summary::new(1, 1).gravity_stats().is_none());
    }

    #[test]
    fn wrong_sizes_are_refused() {
        let mut s = Summary::new(3, 2);
        assert!(s.add_labels(&[0, 1]).is_err());
        assert!(s.merge(Summary::new(4, 2)).is_err());
        assert!(Summary::from_parts(3, 2, 0, vec![0; 8], BTreeMap::new()).is_err());
    }
}
