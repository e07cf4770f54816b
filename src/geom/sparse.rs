//! Sparse symmetric positive-definite solves: `faer`'s sparse Cholesky
//! (AMD ordering, supernodal), shared by the implicit field of the
//! interpolation and the Laplace solve of the stratigraphic mesh.
//!
//! The factorisation runs sequentially on purpose: faer's parallel kernels
//! split their sums by the thread count, so a parallel solve would make the
//! result depend on `--threads` in the last bits, and models and meshes
//! must not (ensembles promise outputs independent of it).
//!
//! ```
//! use faer::sparse::{SparseColMat, Triplet};
//! use terrane::geom::sparse::cholesky_solve;
//! // [[4, 1], [1, 3]] x = [1, 2]: x = [1/11, 7/11]. Lower triangle only.
//! let t = [Triplet::new(0, 0, 4.0), Triplet::new(1, 0, 1.0), Triplet::new(1, 1, 3.0)];
//! let m = SparseColMat::<usize, f64>::try_new_from_triplets(2, 2, &t).unwrap();
//! let x = cholesky_solve(&m, &[1.0, 2.0]).unwrap();
//! assert!((x[0] - 1.0 / 11.0).abs() < 1e-15 && (x[1] - 7.0 / 11.0).abs() < 1e-15);
//! ```

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::factorize_symbolic_cholesky;
use faer::sparse::SparseColMat;
use faer::{Conj, Mat, Par, Side};

/// Solves `m x = rhs` for a symmetric positive-definite `m` given by its
/// lower triangle. `Err` carries faer's description when `m` is not
/// positive definite (or memory runs out).
pub fn cholesky_solve(m: &SparseColMat<usize, f64>, rhs: &[f64]) -> Result<Vec<f64>, String> {
    let failed = |e: &dyn std::fmt::Debug| format!("{e:?}");
    let sym = factorize_symbolic_cholesky(
        m.symbolic(),
        Side::Lower,
        Default::default(),
        Default::default(),
    )
    .map_err(|e| failed(&e))?;
    let mut values = vec![0.0f64; sym.len_val()];
    let mut mem =
        MemBuffer::try_new(sym.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()))
            .map_err(|e| failed(&e))?;
    let llt = sym
        .factorize_numeric_llt(
            &mut values,
            m.as_ref(),
            Side::Lower,
            Default::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(|e| failed(&e))?;
    let mut x = Mat::<f64>::from_fn(rhs.len(), 1, |i, _| rhs[i]);
    let mut mem = MemBuffer::try_new(sym.solve_in_place_scratch::<f64>(1, Par::Seq))
        .map_err(|e| failed(&e))?;
    llt.solve_in_place_with_conj(Conj::No, x.as_mut(), Par::Seq, MemStack::new(&mut mem));
    Ok((0..rhs.len()).map(|i| x[(i, 0)]).collect())
}
