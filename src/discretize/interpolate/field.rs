//! A finite-difference implicit scalar field on a regular grid: the
//! stratigraphic "potential" of one conformable series.
//!
//! The unknowns are the field's values at the nodes of a regular grid over
//! the model box (trilinear inside each cell) and one level per horizon.
//! The field minimises, in the least-squares sense,
//!
//! * **smoothness**: every second difference of the grid along x, y, z and
//!   every mixed difference (xy, xz, yz), i.e. the discrete Hessian, which
//!   is zero for a plane, so the field extrapolates planar far from data;
//! * **value constraints**: at a contact point of horizon *k*,
//!   `φ(p) − level_k = 0` (the levels are unknowns: thicknesses are not
//!   given, the data decide them);
//! * **gradient constraints**: at an orientation with younging unit vector
//!   `n`, `∇φ(p)·n = 1` and `∇φ(p)·t = 0` for two tangents `t` (the scale
//!   of the field is thus metres of stratigraphic thickness);
//!
//! every row scaled to be dimensionless (value misfits and the Hessian's
//! integral measured in one length, the discretisation step: see
//! [`Weights::length`]) and weighted. The rows discretise one continuous
//! functional, so a finer grid converges to one field rather than a
//! stiffer one (with the smoothness rows scaled by the cell size instead,
//! the 1000 m demo's held-out median contact distance went from 120 m at
//! 12 000 nodes to 131 m at 60 000). The held-out distance still grows
//! with the node count (at smoothness 0.03: 100 m at 6 000 nodes, 104 m at
//! 12 000, 116 m at 50 000): a coarse trilinear grid regularises on its
//! own, which the default node count keeps. This is the discrete interpolator of LoopStructural
//! (Grose et al. 2021, "FDI"), chosen over GemPy's dense cokriging because
//! its cost is linear in the data: one row per constraint, and a sparse
//! normal matrix whose size is the grid's, not the data's. A few thousand
//! contacts or twenty thousand make no difference to the solve.
//!
//! **Faults** are discontinuities: a smoothness row whose stencil crosses a
//! fault triangle is dropped, so the field may jump across the fault and
//! is not smoothed through it; where a fault dies out the stencils around
//! its tip still tie both sides together.
//!
//! **Cost**: the normal matrix `AᵀA` couples each node with its 2-ring, and
//! is factorised by `faer`'s sparse Cholesky (AMD ordering, supernodal).
//! The factorisation dominates and grows faster than the node count, so the
//! grid is capped ([`GridSpec::max_nodes`], about 0.3 s for 10⁴ nodes on
//! two cores); the data only add rows.

use glam::DVec3;

use faer::sparse::{SparseColMat, Triplet};

use crate::geom::sparse::cholesky_solve;
use crate::geom::Aabb;

/// A regular grid over a box: `n` nodes per axis, spacing `h`.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Position of node (0, 0, 0) (in the caller's frame).
    pub origin: DVec3,
    /// Node spacing per axis.
    pub h: DVec3,
    /// Node counts per axis (each ≥ 2).
    pub n: [usize; 3],
}

/// How fine the grid is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridSpec {
    /// Largest wanted node spacing (user units).
    pub spacing: f64,
    /// Upper bound on the node count: the spacing grows until it fits.
    pub max_nodes: usize,
}

impl Grid {
    /// A grid covering `b` with nearly cubic cells no larger than
    /// `spec.spacing`, coarsened until it has at most `spec.max_nodes` nodes.
    ///
    /// ```
    /// use terrane::discretize::interpolate::field::{Grid, GridSpec};
    /// use terrane::geom::Aabb;
    /// use glam::DVec3;
    /// let b = Aabb { min: DVec3::ZERO, max: DVec3::new(10.0, 5.0, 2.0) };
    /// let g = Grid::covering(&b, GridSpec { spacing: 1.0, max_nodes: 1_000_000 });
    /// assert_eq!(g.n, [11, 6, 3]);
    /// let g = Grid::covering(&b, GridSpec { spacing: 1.0, max_nodes: 60 });
    /// assert!(g.len() <= 60);
    /// ```
    pub fn covering(b: &Aabb, spec: GridSpec) -> Grid {
        let size = b.size().max(DVec3::splat(1e-9));
        let mut h = spec.spacing.max(size.max_element() * 1e-6);
        loop {
            let n = [0, 1, 2].map(|a| ((size[a] / h).ceil() as usize).max(1) + 1);
            if n[0] * n[1] * n[2] <= spec.max_nodes.max(8) {
                let hv = DVec3::new(
                    size.x / (n[0] - 1) as f64,
                    size.y / (n[1] - 1) as f64,
                    size.z / (n[2] - 1) as f64,
                );
                return Grid {
                    origin: b.min,
                    h: hv,
                    n,
                };
            }
            h *= 1.1;
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Whether the grid has no node (never, for a grid from [`Grid::covering`]).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Linear index of node (i, j, k).
    #[inline]
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (k * self.n[1] + j) * self.n[0] + i
    }

    /// Position of node (i, j, k).
    #[inline]
    pub fn node(&self, i: usize, j: usize, k: usize) -> DVec3 {
        self.origin + self.h * DVec3::new(i as f64, j as f64, k as f64)
    }

    /// The eight corner nodes of the cell holding `p` (clamped to the
    /// grid) with their trilinear weights and the weights' gradients.
    pub fn stencil(&self, p: DVec3) -> [(usize, f64, DVec3); 8] {
        let f = (p - self.origin) / self.h;
        let mut c = [0usize; 3];
        let mut u = [0.0f64; 3];
        for a in 0..3 {
            let fa = f[a].clamp(0.0, (self.n[a] - 1) as f64);
            c[a] = (fa.floor() as usize).min(self.n[a] - 2);
            u[a] = fa - c[a] as f64;
        }
        let mut out = [(0usize, 0.0f64, DVec3::ZERO); 8];
        for (corner, slot) in out.iter_mut().enumerate() {
            let bit = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let w = |a: usize| if bit[a] == 1 { u[a] } else { 1.0 - u[a] };
            let dw = |a: usize| {
                (if bit[a] == 1 { 1.0 } else { -1.0 }) / [self.h.x, self.h.y, self.h.z][a]
            };
            let (wx, wy, wz) = (w(0), w(1), w(2));
            *slot = (
                self.index(c[0] + bit[0], c[1] + bit[1], c[2] + bit[2]),
                wx * wy * wz,
                DVec3::new(dw(0) * wy * wz, wx * dw(1) * wz, wx * wy * dw(2)),
            );
        }
        out
    }
}

/// A value constraint: `φ(position) = level[horizon]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValueConstraint {
    /// Where (caller's frame).
    pub position: DVec3,
    /// Index of the horizon's level unknown.
    pub horizon: usize,
    /// Weight (1 for a precise contact).
    pub weight: f64,
}

/// A gradient constraint: `∇φ(position)` = the unit `younging` vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GradientConstraint {
    /// Where (caller's frame).
    pub position: DVec3,
    /// Unit vector toward younger rock.
    pub younging: DVec3,
    /// Weight.
    pub weight: f64,
}

/// Weights of the three kinds of rows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// Smoothness (second differences).
    pub smoothness: f64,
    /// Value constraints (times each constraint's own weight).
    pub value: f64,
    /// Gradient constraints (times each constraint's own weight).
    pub gradient: f64,
    /// The length that value misfits are measured in and the smoothness
    /// is made dimensionless with (the discretisation step); `None`: the
    /// grid's smallest spacing. With a fixed length the rows discretise one
    /// continuous functional, so refining the grid converges to one field
    /// instead of stiffening it.
    pub length: Option<f64>,
}

impl Default for Weights {
    fn default() -> Weights {
        Weights {
            smoothness: 0.1,
            value: 1.0,
            gradient: 1.0,
            length: None,
        }
    }
}

/// A solved field: node values and horizon levels.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarField {
    /// The grid.
    pub grid: Grid,
    /// φ at every node.
    pub values: Vec<f64>,
    /// The level of each horizon.
    pub levels: Vec<f64>,
}

impl ScalarField {
    /// φ at `p` (trilinear; constant extension outside the grid).
    pub fn value(&self, p: DVec3) -> f64 {
        self.grid
            .stencil(p)
            .iter()
            .map(|&(i, w, _)| w * self.values[i])
            .sum()
    }

    /// ∇φ at `p` (of the trilinear cell holding `p`).
    pub fn gradient(&self, p: DVec3) -> DVec3 {
        self.grid
            .stencil(p)
            .iter()
            .map(|&(i, _, g)| g * self.values[i])
            .sum()
    }
}

/// Why a field could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FieldError {
    /// The normal matrix is not positive definite (no data tie the field).
    #[error("the interpolation's normal equations are singular ({0}); the series needs contact points and at least one orientation")]
    Singular(String),
}

/// One sparse row of the least-squares system.
struct Row {
    cols: Vec<(usize, f64)>,
    rhs: f64,
}

/// Solves the field on `grid` with `levels` horizon unknowns. `cut(a, b)`
/// says whether the segment a–b crosses a fault (smoothness rows across it
/// are dropped).
///
/// ```
/// use terrane::discretize::interpolate::field::*;
/// use terrane::geom::Aabb;
/// use glam::DVec3;
/// // A plane z = 2x/10 sampled at a few points, younging up.
/// let b = Aabb { min: DVec3::ZERO, max: DVec3::splat(10.0) };
/// let grid = Grid::covering(&b, GridSpec { spacing: 1.0, max_nodes: 2000 });
/// let n = DVec3::new(-0.2, 0.0, 1.0).normalize();
/// let values: Vec<ValueConstraint> = [(1.0, 1.0), (8.0, 2.0), (5.0, 9.0)]
///     .iter()
///     .map(|&(x, y)| ValueConstraint { position: DVec3::new(x, y, 3.0 + 0.2 * x), horizon: 0, weight: 1.0 })
///     .collect();
/// let grads = vec![GradientConstraint { position: DVec3::new(5.0, 5.0, 4.0), younging: n, weight: 1.0 }];
/// let f = solve(grid, 1, &values, &grads, Weights::default(), &|_, _| false).unwrap();
/// let p = DVec3::new(9.0, 9.0, 3.0 + 0.2 * 9.0); // far from the data, on the plane
/// assert!((f.value(p) - f.levels[0]).abs() < 1e-3);
/// assert!((f.gradient(p).normalize() - n).length() < 1e-3);
/// ```
pub fn solve(
    grid: Grid,
    levels: usize,
    values: &[ValueConstraint],
    gradients: &[GradientConstraint],
    weights: Weights,
    cut: &(dyn Fn(DVec3, DVec3) -> bool + Sync),
) -> Result<ScalarField, FieldError> {
    let nodes = grid.len();
    let unknowns = nodes + levels;
    let hmin = grid.h.min_element();
    let length = weights
        .length
        .filter(|l| l.is_finite() && *l > 0.0)
        .unwrap_or(hmin);
    let mut rows: Vec<Row> = Vec::with_capacity(nodes * 6 + values.len() + 3 * gradients.len());
    smoothness_rows(&grid, weights.smoothness, length, cut, &mut rows);
    // A datum whose trilinear stencil reaches across a fault would tie the
    // far block to this one's level and, through the smoothness, tilt it:
    // within a cell of a fault the observed sites speak for themselves.
    let straddles = |p: DVec3| {
        grid.stencil(p).iter().any(|&(i, _, _)| {
            let n = grid.n;
            let (x, y, z) = (i % n[0], (i / n[0]) % n[1], i / (n[0] * n[1]));
            cut(p, grid.node(x, y, z))
        })
    };
    for v in values {
        if straddles(v.position) {
            continue;
        }
        let w = weights.value * v.weight / length;
        let mut cols: Vec<(usize, f64)> = grid
            .stencil(v.position)
            .iter()
            .map(|&(i, c, _)| (i, w * c))
            .collect();
        cols.push((nodes + v.horizon, -w));
        rows.push(Row { cols, rhs: 0.0 });
    }
    for g in gradients {
        if straddles(g.position) {
            continue;
        }
        let n = g.younging.normalize();
        let t1 = n.any_orthonormal_vector();
        let t2 = n.cross(t1);
        let st = grid.stencil(g.position);
        let w = weights.gradient * g.weight;
        for (dir, target) in [(n, 1.0), (t1, 0.0), (t2, 0.0)] {
            let cols = st.iter().map(|&(i, _, d)| (i, w * d.dot(dir))).collect();
            rows.push(Row {
                cols,
                rhs: w * target,
            });
        }
    }
    // The field is defined up to a constant: anchor the first level at 0.
    if levels > 0 {
        rows.push(Row {
            cols: vec![(nodes, 1.0 / hmin)],
            rhs: 0.0,
        });
    }
    let (matrix, rhs) = normal_equations(unknowns, &rows);
    // Sequential Cholesky (geom::sparse): the field must not depend on the
    // thread count.
    let sol = cholesky_solve(&matrix, &rhs).map_err(FieldError::Singular)?;
    if sol.iter().any(|v| !v.is_finite()) {
        return Err(FieldError::Singular("non-finite solution".into()));
    }
    Ok(ScalarField {
        grid,
        values: sol[..nodes].to_vec(),
        levels: sol[nodes..].to_vec(),
    })
}

/// Second and mixed differences of every node: the squared rows sum to
/// `weight² / length · ∫ ‖H φ‖²_F dV` (the Frobenius norm of the Hessian,
/// so the smoothness does not prefer an axis, made dimensionless by
/// `length` like the gradient rows). A second difference Δ²φ along axis
/// `a` is φ_aa·h_a², hence its row weight `weight · √(V_cell / length) /
/// h_a²`, and a mixed one counts twice (φ_ab = φ_ba). Stencils across a
/// fault are left out.
fn smoothness_rows(
    grid: &Grid,
    weight: f64,
    length: f64,
    cut: &(dyn Fn(DVec3, DVec3) -> bool + Sync),
    rows: &mut Vec<Row>,
) {
    let [nx, ny, nz] = grid.n;
    let h = [grid.h.x, grid.h.y, grid.h.z];
    let scale = weight * (h[0] * h[1] * h[2] / length).sqrt();
    let step = |a: usize| match a {
        0 => [1usize, 0, 0],
        1 => [0, 1, 0],
        _ => [0, 0, 1],
    };
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let at = [i, j, k];
                for a in 0..3 {
                    let d = step(a);
                    if at[a] == 0 || at[a] + 1 >= grid.n[a] {
                        continue;
                    }
                    let lo = grid.index(i - d[0], j - d[1], k - d[2]);
                    let hi = grid.index(i + d[0], j + d[1], k + d[2]);
                    let p_lo = grid.node(i - d[0], j - d[1], k - d[2]);
                    let p_hi = grid.node(i + d[0], j + d[1], k + d[2]);
                    if cut(p_lo, p_hi) {
                        continue;
                    }
                    let w = scale / (h[a] * h[a]);
                    rows.push(Row {
                        cols: vec![(lo, w), (grid.index(i, j, k), -2.0 * w), (hi, w)],
                        rhs: 0.0,
                    });
                }
                for (a, b) in [(0, 1), (0, 2), (1, 2)] {
                    if at[a] + 1 >= grid.n[a] || at[b] + 1 >= grid.n[b] {
                        continue;
                    }
                    let (da, db) = (step(a), step(b));
                    let n00 = [i, j, k];
                    let n10 = [i + da[0], j + da[1], k + da[2]];
                    let n01 = [i + db[0], j + db[1], k + db[2]];
                    let n11 = [n10[0] + db[0], n10[1] + db[1], n10[2] + db[2]];
                    let pos = |n: [usize; 3]| grid.node(n[0], n[1], n[2]);
                    if cut(pos(n00), pos(n11)) || cut(pos(n10), pos(n01)) {
                        continue;
                    }
                    let id = |n: [usize; 3]| grid.index(n[0], n[1], n[2]);
                    // (φ11 − φ10 − φ01 + φ00) = φ_ab·ha·hb, counted for
                    // φ_ab and φ_ba.
                    let w = std::f64::consts::SQRT_2 * scale / (h[a] * h[b]);
                    rows.push(Row {
                        cols: vec![(id(n00), w), (id(n10), -w), (id(n01), -w), (id(n11), w)],
                        rhs: 0.0,
                    });
                }
            }
        }
    }
}

/// `AᵀA` (lower triangle) and `Aᵀb`, with a relative ridge of 1e-10 on the
/// diagonal so that a block of the grid that no datum reaches (cut off by
/// faults) keeps the matrix definite without moving the solution elsewhere.
fn normal_equations(unknowns: usize, rows: &[Row]) -> (SparseColMat<usize, f64>, Vec<f64>) {
    let mut trip: Vec<Triplet<usize, usize, f64>> = Vec::with_capacity(rows.len() * 12);
    let mut rhs = vec![0.0; unknowns];
    let mut diag = vec![0.0; unknowns];
    for r in rows {
        for &(a, va) in &r.cols {
            rhs[a] += va * r.rhs;
            diag[a] += va * va;
            for &(b, vb) in &r.cols {
                if a > b {
                    trip.push(Triplet::new(a, b, va * vb));
                }
            }
        }
    }
    let scale = diag.iter().copied().fold(0.0, f64::max).max(1e-300);
    for (i, d) in diag.iter().enumerate() {
        trip.push(Triplet::new(i, i, d + 1e-10 * scale));
    }
    let m = SparseColMat::<usize, f64>::try_new_from_triplets(unknowns, unknowns, &trip)
        .expect("indices are below the unknown count");
    (m, rhs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fault_lets_the_field_jump() {
        // Two blocks x < 5 and x > 5 with horizon z = 3 and z = 6 (a 3 m
        // throw): with the fault plane x = 5 cutting the smoothness rows the
        // field honours both with a flat field in each block; without it,
        // it must ramp steeply between them.
        let b = Aabb {
            min: DVec3::ZERO,
            max: DVec3::splat(10.0),
        };
        let grid = Grid::covering(
            &b,
            GridSpec {
                spacing: 0.5,
                max_nodes: 20_000,
            },
        );
        let mut values = Vec::new();
        for x in [0.5, 1.5, 2.5, 3.5, 4.2] {
            for y in [1.0, 5.0, 9.0] {
                values.push(ValueConstraint {
                    position: DVec3::new(x, y, 3.0),
                    horizon: 0,
                    weight: 1.0,
                });
                values.push(ValueConstraint {
                    position: DVec3::new(10.0 - x, y, 6.0),
                    horizon: 0,
                    weight: 1.0,
                });
            }
        }
        // Bedding measured flat in both blocks, on and between the horizons.
        let mut grads = Vec::new();
        for x in [1.0, 3.0, 7.0, 9.0] {
            for y in [2.0, 8.0] {
                for z in [3.0, 6.0] {
                    grads.push(GradientConstraint {
                        position: DVec3::new(x, y, z),
                        younging: DVec3::Z,
                        weight: 1.0,
                    });
                }
            }
        }
        // Touching counts as crossing, as for fault triangles
        // (`sample::segment_crosses_triangle`): nodes on the plane belong
        // to neither block's smoothness.
        let fault = |a: DVec3, b: DVec3| (a.x - 5.0) * (b.x - 5.0) <= 0.0;
        let f = solve(grid.clone(), 1, &values, &grads, Weights::default(), &fault).unwrap();
        for v in &values {
            assert!((f.value(v.position) - f.levels[0]).abs() < 0.05, "{v:?}");
        }
        // Away from the fault each block's field is the flat one: ∂φ/∂x = 0.
        for x in [3.6, 6.4] {
            let g = f.gradient(DVec3::new(x, 5.0, 3.0));
            assert!(g.x.abs() < 0.05 && (g.z - 1.0).abs() < 0.05, "{x}: {g}");
        }
        // Without the cut no field honours both: going from a contact of
        // the left block (4.2, 5, 3) to one of the right (5.8, 5, 6), φ must
        // come back to its level while the flat bedding would raise it by 3
        // over a path of length 3.4, so if both contacts are fitted to 0.25
        // the gradient departs from Z by at least 2.5/3.4 somewhere on it.
        let g = solve(grid, 1, &values, &grads, Weights::default(), &|_, _| false).unwrap();
        let (a, b) = (DVec3::new(4.2, 5.0, 3.0), DVec3::new(5.8, 5.0, 6.0));
        let misfit = [a, b]
            .map(|p| (g.value(p) - g.levels[0]).abs())
            .into_iter()
            .fold(0.0, f64::max);
        let departure = (0..=100)
            .map(|i| (g.gradient(a + (b - a) * (i as f64 / 100.0)) - DVec3::Z).length())
            .fold(0.0, f64::max);
        assert!(
            misfit > 0.25 || departure > 0.5,
            "a continuous field cannot honour a 3 m throw: misfit {misfit}, departure {departure}"
        );
    }
}
