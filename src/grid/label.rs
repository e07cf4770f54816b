//! Labelling a grid by ray shooting: one vertical ray per column of
//! cells through the R*-tree of the model's faces
//! ([`ColumnLocator`](crate::query::ColumnLocator)), its crossings sorted
//! along the ray, each interval between two crossings labelled by the
//! region the Radial Edge structure puts on that side of the face. Every
//! cell centre of the column is then a binary search among the crossings,
//! so a column of `nz` cells costs one tree query, not `nz`.
//!
//! # Volume fractions
//!
//! With `fractions = Some(s)` each cell also gets the fraction of its
//! volume in each formation. Along z the answer is exact: the intervals
//! of a vertical ray are clipped to the cell. Across x and y it is a
//! midpoint rule on `s × s` sub-columns. For a contact sheet
//! `z = h(x, y)` crossing a cell of size `dx × dy × dz`, the fraction
//! along a sub-column varies with `(x, y)` at most as fast as
//! `|∇h| / dz`, and the mean distance of a point of a sub-square from its
//! centre is at most `√((dx² + dy²) / 12) / s`; so each fraction is within
//!
//! `m · σ · √((dx² + dy²) / 12) / (s · dz)`
//!
//! of the exact one, `m` the number of sheets crossing the cell and `σ`
//! their largest slope (vertical faces are the limit `σ → ∞`: there the
//! error is bounded by the share of sub-columns whose footprint the face
//! crosses, `≤ 2/s` per face). Fractions of a cell inside the box sum to 1;
//! a cell partly outside the box sums to the share inside.

use rayon::prelude::*;

use super::spec::GridSpec;
use super::GridError;
use crate::data::FormationTable;
use crate::query::{Crossing, ModelLocator};
use crate::topology::RegionId;

/// How to label a grid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LabelOptions {
    /// Compute each cell's volume fraction per formation with `s × s`
    /// sub-columns (see the [module docs](self)); `None`: labels only.
    pub fractions: Option<usize>,
}

/// Volume fractions per formation of every cell.
#[derive(Clone, Debug, PartialEq)]
pub struct Fractions {
    /// Sub-columns per side of a cell.
    pub samples: usize,
    /// `values[f][cell]`: the share of the cell in formation id `f`.
    pub values: Vec<Vec<f32>>,
}

/// A grid labelled from a model: region and formation codes of each cell
/// centre (`-1` outside the model box or without a formation), optionally
/// the volume fractions per formation.
///
/// ```
/// use glam::{DVec2, DVec3};
/// use terrane::data::{Formation, FormationTable};
/// use terrane::grid::{label, GridSpec, LabelOptions};
/// use terrane::mesh::testing::{prism_stack, Surface};
/// use terrane::query::ModelLocator;
/// // Two layers split by z = 40 + 0.2 x in a 100 m cube.
/// let foot = [(0.0, 0.0), (100.0, 0.0), (100.0, 100.0), (0.0, 100.0)].map(|(x, y)| DVec2::new(x, y));
/// let cut = Surface { a: 40.0, b: 0.2, c: 0.0 };
/// let (m, _) = prism_stack(&foot, &[Surface::flat(0.0), cut, Surface::flat(100.0)]);
/// let mut t = FormationTable::new();
/// let lower = t.insert(Formation::new("Lower")).unwrap();
/// let upper = t.insert(Formation::new("Upper")).unwrap();
/// let b = terrane::geom::Aabb { min: DVec3::ZERO, max: DVec3::splat(100.0) };
/// let loc = ModelLocator::new(&m, &t, &b).unwrap();
/// let spec = GridSpec::regular(&b, [10, 1, 10]).unwrap();
/// let g = label(&loc, &spec, &LabelOptions { fractions: Some(4) }).unwrap();
/// // The centre (5, 50, 45) is above the contact (z = 41 there).
/// assert_eq!(g.formation()[spec.index(0, 0, 4)], upper.0 as i32);
/// assert_eq!(g.formation()[spec.index(0, 0, 3)], lower.0 as i32);
/// let f = g.fractions().unwrap();
/// let c = spec.index(0, 0, 4);
/// assert!((f.values[0][c] + f.values[1][c] - 1.0).abs() < 1e-6);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    spec: GridSpec,
    formations: FormationTable,
    region: Vec<i32>,
    formation: Vec<i32>,
    fractions: Option<Fractions>,
}

impl Grid {
    /// The grid's geometry.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// The formation table the codes refer to.
    pub fn formations(&self) -> &FormationTable {
        &self.formations
    }

    /// The region index of each cell centre (0 the exterior, `-1` outside
    /// the model box), x fastest.
    pub fn region(&self) -> &[i32] {
        &self.region
    }

    /// The formation id of each cell centre (`-1` outside the box or
    /// where the model names no formation), x fastest.
    pub fn formation(&self) -> &[i32] {
        &self.formation
    }

    /// The volume fractions, when asked for.
    pub fn fractions(&self) -> Option<&Fractions> {
        self.fractions.as_ref()
    }

    /// This grid with the cells outside `keep` set to no data (`-1`
    /// codes, zero fractions): the MMT mask operation.
    pub fn restricted(&self, keep: &super::Mask) -> Result<Grid, GridError> {
        if keep.len() != self.region.len() {
            return Err(GridError::Spec(format!(
                "a mask of {} cells on a grid of {}",
                keep.len(),
                self.region.len()
            )));
        }
        let mut g = self.clone();
        for (c, inside) in keep.cells().iter().enumerate() {
            if !inside {
                g.region[c] = -1;
                g.formation[c] = -1;
                if let Some(f) = &mut g.fractions {
                    for v in &mut f.values {
                        v[c] = 0.0;
                    }
                }
            }
        }
        Ok(g)
    }

    /// The density of each cell (kg/m³): the volume-weighted mean of the
    /// formations' densities when fractions were computed, else the
    /// density of the formation at the centre; air and cells outside the
    /// box are 0 (NaN outside the box). A rock formation in the grid
    /// without a density is an error naming it.
    pub fn density(&self) -> Result<Vec<f32>, GridError> {
        let t = &self.formations;
        let rho = |f: usize| -> Result<f64, GridError> {
            let fm = &t.formations()[f];
            match (fm.density, fm.kind) {
                (Some(d), _) => Ok(d),
                (None, crate::data::FormationKind::Exterior) => Ok(0.0),
                (None, _) => Err(GridError::NoDensity {
                    formation: fm.name.clone(),
                }),
            }
        };
        if let Some(fr) = &self.fractions {
            let mut out = vec![0.0f64; self.region.len()];
            for (f, v) in fr.values.iter().enumerate() {
                if v.iter().all(|&x| x == 0.0) {
                    continue;
                }
                let d = rho(f)?;
                for (o, &x) in out.iter_mut().zip(v) {
                    *o += d * x as f64;
                }
            }
            return Ok(self
                .region
                .iter()
                .zip(out)
                .map(|(&r, d)| if r < 0 { f32::NAN } else { d as f32 })
                .collect());
        }
        let mut per = vec![None; t.len()];
        self.formation
            .iter()
            .map(|&f| {
                if f < 0 {
                    return Ok(f32::NAN);
                }
                let f = f as usize;
                if per[f].is_none() {
                    per[f] = Some(rho(f)? as f32);
                }
                Ok(per[f].unwrap_or(f32::NAN))
            })
            .collect()
    }
}

/// The intervals of a vertical ray between its crossings, clipped to
/// `[lo, hi]`: `(bottom, top, region)`, lowest first.
fn intervals(hits: &[Crossing], lo: f64, hi: f64) -> Vec<(f64, f64, RegionId)> {
    let mut out = Vec::with_capacity(hits.len() + 1);
    let mut z = lo;
    let mut region = hits.first().map_or(RegionId::EXTERIOR, |h| h.below);
    for h in hits {
        if h.z > z {
            out.push((z, h.z.min(hi), region));
            z = h.z;
        }
        region = h.above;
        if z >= hi {
            return out;
        }
    }
    if hi > z {
        out.push((z, hi, region));
    }
    out
}

/// Labels `spec`'s cells from the model behind `loc` (see the
/// [module docs](self)).
pub fn label(loc: &ModelLocator, spec: &GridSpec, opts: &LabelOptions) -> Result<Grid, GridError> {
    if let Some(s) = opts.fractions {
        if !(1..=64).contains(&s) {
            return Err(GridError::Spec(format!(
                "fractions with {s} sub-columns per side: give 1 to 64"
            )));
        }
    }
    let [nx, ny, nz] = spec.cells();
    let ncol = nx * ny;
    let nf = loc.formations().len();
    let (xs, ys, zs) = (spec.centres(0), spec.centres(1), spec.centres(2));
    let code = |r: Option<RegionId>| -> (i32, i32) {
        match r {
            None => (-1, -1),
            Some(r) => {
                let l = loc.location(r);
                (r.index() as i32, l.formation.map_or(-1, |f| f.0 as i32))
            }
        }
    };
    // Column-major first (each column's cells together), then turned to
    // x-fastest order.
    let mut by_column = vec![(-1i32, -1i32); ncol * nz];
    by_column
        .par_chunks_mut(nz)
        .enumerate()
        .for_each(|(c, out)| {
            let (i, j) = (c % nx, c / nx);
            let r = loc.columns().locate_column(xs[i], ys[j], &zs);
            for (o, r) in out.iter_mut().zip(r) {
                *o = code(r);
            }
        });
    let mut region = vec![-1i32; ncol * nz];
    let mut formation = vec![-1i32; ncol * nz];
    region
        .par_chunks_mut(ncol)
        .zip(formation.par_chunks_mut(ncol))
        .enumerate()
        .for_each(|(k, (r, f))| {
            for c in 0..ncol {
                (r[c], f[c]) = by_column[c * nz + k];
            }
        });
    drop(by_column);
    let fractions = opts.fractions.map(|s| Fractions {
        samples: s,
        values: fractions(loc, spec, s, nf),
    });
    Ok(Grid {
        spec: spec.clone(),
        formations: loc.formations().clone(),
        region,
        formation,
        fractions,
    })
}

/// The volume fractions per formation (see the [module docs](self)).
fn fractions(loc: &ModelLocator, spec: &GridSpec, s: usize, nf: usize) -> Vec<Vec<f32>> {
    let [nx, ny, nz] = spec.cells();
    let ncol = nx * ny;
    let b = loc.bounds();
    let (ex, ey, ez) = (spec.edges(0), spec.edges(1), spec.edges(2));
    let (zlo, zhi) = (ez[0].max(b.min.z), ez[nz].min(b.max.z));
    // Per column: nz × nf fractions.
    let mut by_column = vec![0f32; ncol * nz * nf];
    by_column
        .par_chunks_mut(nz * nf)
        .enumerate()
        .for_each(|(c, out)| {
            let (i, j) = (c % nx, c / nx);
            let mut acc = vec![0f64; nz * nf];
            let w = 1.0 / (s * s) as f64;
            for a in 0..s {
                let x = ex[i] + (ex[i + 1] - ex[i]) * (a as f64 + 0.5) / s as f64;
                if !(x >= b.min.x && x <= b.max.x) {
                    continue;
                }
                for bb in 0..s {
                    let y = ey[j] + (ey[j + 1] - ey[j]) * (bb as f64 + 0.5) / s as f64;
                    if !(y >= b.min.y && y <= b.max.y) || zhi <= zlo {
                        continue;
                    }
                    let hits = loc.columns().crossings(x, y);
                    for (z0, z1, r) in intervals(&hits, zlo, zhi) {
                        let Some(f) = loc.location(r).formation else {
                            continue;
                        };
                        // The cells this interval overlaps.
                        let k0 = ez.partition_point(|&e| e <= z0).saturating_sub(1);
                        for k in k0..nz {
                            if ez[k] >= z1 {
                                break;
                            }
                            let len = z1.min(ez[k + 1]) - z0.max(ez[k]);
                            if len > 0.0 {
                                acc[k * nf + f.index()] += w * len;
                            }
                        }
                    }
                }
            }
            for k in 0..nz {
                let dz = ez[k + 1] - ez[k];
                for f in 0..nf {
                    out[k * nf + f] = (acc[k * nf + f] / dz) as f32;
                }
            }
        });
    (0..nf)
        .map(|f| {
            let mut v = vec![0f32; ncol * nz];
            v.par_chunks_mut(ncol).enumerate().for_each(|(k, row)| {
                for (c, x) in row.iter_mut().enumerate() {
                    *x = by_column[(c * nz + k) * nf + f];
                }
            });
            v
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::FaceId;

    fn hit(z: f64, below: u32, above: u32) -> Crossing {
        Crossing::new(
            z,
            FaceId::from_index(0),
            RegionId::from_index(below as usize),
            RegionId::from_index(above as usize),
        )
    }

    #[test]
    fn intervals_are_clipped_to_the_range() {
        let hits = [hit(-5.0, 0, 1), hit(2.0, 1, 2), hit(8.0, 2, 0)];
        let r = |i: usize| RegionId::from_index(i);
        assert_eq!(
            intervals(&hits, 0.0, 10.0),
            vec![(0.0, 2.0, r(1)), (2.0, 8.0, r(2)), (8.0, 10.0, r(0))]
        );
        assert_eq!(intervals(&hits, 3.0, 5.0), vec![(3.0, 5.0, r(2))]);
        assert_eq!(intervals(&[], 0.0, 1.0), vec![(0.0, 1.0, r(0))]);
        // Two crossings at one height leave no empty interval.
        let twice = [hit(1.0, 0, 1), hit(1.0, 1, 2)];
        assert_eq!(
            intervals(&twice, 0.0, 2.0),
            vec![(0.0, 1.0, r(0)), (1.0, 2.0, r(2))]
        );
    }
}
