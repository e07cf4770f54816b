//! Input checks shared by every back end: finite coordinates, exact
//! duplicates merged (with the mapping reported), at least four distinct
//! points that are not all co-planar.

use super::DelaunayError;
use crate::geom::polyhedron::collinear;
use crate::geom::predicates::{orient3d_raw, Sign};
use glam::DVec3;

/// Largest number of points a tetrahedralisation accepts: handles are `u32`
/// and tetrahedron links pack a facet index into the low two bits.
pub const MAX_POINTS: usize = (u32::MAX >> 4) as usize;

/// Checked input: the points, and for every input index the index of the
/// first point with exactly the same coordinates (itself when unique).
#[derive(Clone, Debug)]
pub struct CheckedInput {
    /// Input points, as given.
    pub points: Vec<[f64; 3]>,
    /// `representative[i]` is the smallest index of a point equal to point `i`.
    pub representative: Vec<u32>,
    /// Indices of the distinct points (the representatives), ascending.
    pub distinct: Vec<u32>,
}

/// Check that every coordinate is finite.
pub fn check_finite(points: &[DVec3]) -> Result<(), DelaunayError> {
    for (index, p) in points.iter().enumerate() {
        for (axis, value) in ['x', 'y', 'z'].into_iter().zip(p.to_array()) {
            if !value.is_finite() {
                return Err(DelaunayError::NonFinite { index, axis, value });
            }
        }
    }
    Ok(())
}

/// The refusals shared by both back ends' `move_point`, checked before
/// anything changes: `index` must name a point that duplicates no other
/// and that no other duplicates, and `p` must be finite.
///
/// ```
/// use terrane::delaunay::{input::check_movable, DVec3};
/// let rep = [0, 1, 1]; // point 2 repeats point 1
/// assert!(check_movable(&rep, 0, DVec3::ONE).is_ok());
/// assert!(check_movable(&rep, 1, DVec3::ONE).is_err()); // duplicated
/// assert!(check_movable(&rep, 2, DVec3::ONE).is_err()); // a duplicate
/// assert!(check_movable(&rep, 3, DVec3::ONE).is_err()); // no such point
/// ```
pub fn check_movable(representative: &[u32], index: u32, p: DVec3) -> Result<(), DelaunayError> {
    let cannot = |reason: &'static str| DelaunayError::CannotMove { index, reason };
    let i = index as usize;
    if i >= representative.len() {
        return Err(cannot("there is no such point"));
    }
    check_query(p)?;
    if representative[i] != index {
        return Err(cannot("it duplicates another point"));
    }
    if representative
        .iter()
        .enumerate()
        .any(|(k, &r)| r == index && k != i)
    {
        return Err(cannot("other points duplicate it"));
    }
    Ok(())
}

/// A query point must be finite: no location exists otherwise.
///
/// ```
/// use terrane::delaunay::{input::check_query, DVec3};
/// assert!(check_query(DVec3::ONE).is_ok());
/// assert!(check_query(DVec3::new(f64::NAN, 0.0, 0.0)).is_err());
/// ```
pub fn check_query(q: DVec3) -> Result<(), DelaunayError> {
    if q.is_finite() {
        Ok(())
    } else {
        Err(DelaunayError::NonFiniteQuery {
            x: q.x,
            y: q.y,
            z: q.z,
        })
    }
}

/// Find four distinct, non-co-planar points among `candidates` (indices into
/// `points`), in a positively oriented order.
pub fn find_initial_tetrahedron(points: &[[f64; 3]], candidates: &[u32]) -> Option<[u32; 4]> {
    let p = |i: u32| &points[i as usize];
    let v = |i: u32| DVec3::from_array(points[i as usize]);
    let &a = candidates.first()?;
    let &b = candidates.iter().find(|&&i| p(i) != p(a))?;
    // Non-collinear: the cross product is exactly zero iff collinear only up
    // to rounding, so decide with exact orientations against helper axes.
    let c = candidates
        .iter()
        .copied()
        .find(|&i| !collinear(v(a), v(b), v(i)))?;
    let d = candidates
        .iter()
        .copied()
        .find(|&i| orient3d_raw(p(a), p(b), p(c), p(i)) != Sign::Zero)?;
    if orient3d_raw(p(a), p(b), p(c), p(d)) == Sign::Positive {
        Some([a, b, c, d])
    } else {
        Some([b, a, c, d])
    }
}

/// Validate the input and merge exact duplicates.
///
/// ```
/// use terrane::delaunay::input::check_input;
/// use glam::DVec3;
/// let pts = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z, DVec3::X];
/// let c = check_input(&pts).unwrap();
/// assert_eq!(c.representative, vec![0, 1, 2, 3, 1]);
/// assert_eq!(c.distinct, vec![0, 1, 2, 3]);
/// ```
pub fn check_input(points: &[DVec3]) -> Result<CheckedInput, DelaunayError> {
    if points.len() > MAX_POINTS {
        return Err(DelaunayError::TooManyPoints {
            count: points.len(),
            limit: MAX_POINTS,
        });
    }
    check_finite(points)?;
    let raw: Vec<[f64; 3]> = points.iter().map(|p| p.to_array()).collect();
    let (representative, distinct) = merge_duplicates(&raw);
    if distinct.len() < 4 {
        return Err(DelaunayError::TooFewPoints {
            given: points.len(),
            distinct: distinct.len(),
        });
    }
    if find_initial_tetrahedron(&raw, &distinct).is_none() {
        return Err(DelaunayError::AllCoplanar {
            count: distinct.len(),
        });
    }
    Ok(CheckedInput {
        points: raw,
        representative,
        distinct,
    })
}

/// Map each point to the smallest index with identical coordinates
/// (`-0.0 == 0.0`). Any total order brings equal points together, so the
/// sort is on the coordinates' bit patterns (cheap, parallel); ties by index
/// make the mapping deterministic, so every back end reports the same one.
fn merge_duplicates(raw: &[[f64; 3]]) -> (Vec<u32>, Vec<u32>) {
    use rayon::prelude::*;
    let key = |p: &[f64; 3]| p.map(|v| if v == 0.0 { 0u64 } else { v.to_bits() });
    let mut order: Vec<([u64; 3], u32)> = raw
        .par_iter()
        .enumerate()
        .map(|(i, p)| (key(p), i as u32))
        .collect();
    order.par_sort_unstable();
    let mut representative: Vec<u32> = (0..raw.len() as u32).collect();
    for run in order.chunk_by(|a, b| a.0 == b.0) {
        let head = run[0].1;
        for &(_, i) in &run[1..] {
            representative[i as usize] = head;
        }
    }
    let distinct = (0..raw.len() as u32)
        .filter(|&i| representative[i as usize] == i)
        .collect();
    (representative, distinct)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_is_reported_with_index_and_axis() {
        let pts = [DVec3::ZERO, DVec3::new(1.0, f64::NAN, 0.0)];
        match check_input(&pts) {
            Err(DelaunayError::NonFinite {
                index: 1,
                axis: 'y',
                ..
            }) => {}
            other => panic!("unexpected {other:?}"),
        }
    }

    #[test]
    fn too_few_distinct_points() {
        let pts = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::X, DVec3::ZERO];
        assert_eq!(
            check_input(&pts).unwrap_err(),
            DelaunayError::TooFewPoints {
                given: 5,
                distinct: 3
            }
        );
    }

    #[test]
    fn coplanar_points_are_rejected() {
        let pts: Vec<DVec3> = (0..20)
            .map(|i| DVec3::new(i as f64, (i * i % 7) as f64, 3.0))
            .collect();
        assert_eq!(
            check_input(&pts).unwrap_err(),
            DelaunayError::AllCoplanar { count: 20 }
        );
    }

    #[test]
    fn collinear_points_are_rejected_as_coplanar() {
        let pts: Vec<DVec3> = (0..6).map(|i| DVec3::splat(i as f64)).collect();
        assert!(matches!(
            check_input(&pts),
            Err(DelaunayError::AllCoplanar { .. })
        ));
    }

    #[test]
    fn negative_zero_is_a_duplicate_of_zero() {
        let pts = [
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            DVec3::Z,
            DVec3::new(-0.0, 0.0, -0.0),
        ];
        assert_eq!(check_input(&pts).unwrap().representative[4], 0);
    }
}
