//! Folds: two triangles meeting at an edge at a small angle, where the
//! surface doubles back on itself.
//!
//! A *hinge* is a pair of triangles sharing an edge: inside one face's
//! fan, or across an edge of two (or, on a triple line, more) faces. Its
//! angle is the angle between the two half-planes at the edge, 180° for
//! a flat surface, 0° for a fold; it does not depend on orientation, so
//! it applies as it is to dangling faults and triple lines.
//!
//! The smoothing's orientation guard keeps every fan triangle positive
//! about its *raw* face's normal, but neighbouring raw faces of a Voronoi
//! staircase have normals up to 90° apart, so two triangles can each stay
//! positive about their own face's normal while the surface folds at the
//! edge between them. Such folds are below any tolerance of the geology,
//! the remeshing keeps them (they lie within its distance bound) and
//! Delaunay refinement does not terminate at such an input angle. This
//! module measures them ([`folds`], [`super::SmoothReport::folds`]);
//! [`super::guard`] keeps the moves from making them.

use glam::DVec3;
use rayon::prelude::*;

/// The hinge angle under which a pair of triangles counts as a fold (20°,
/// in radians). The raw 1000 m demo's boundary (each face triangulated in
/// its plane) has 5 pairs under it.
pub const FOLD_ANGLE: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// The cosine of the angle at the edge `ab` between the half-planes
/// through `p` and `q`; 1 (a fold) when either is degenerate.
///
/// ```
/// use glam::DVec3;
/// use terrane::smooth::hinge::hinge_cos;
/// // Two half-planes about the x axis at right angles.
/// let c = hinge_cos(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(0.5, 0.0, 2.0));
/// assert!(c.abs() < 1e-15);
/// ```
pub fn hinge_cos(a: DVec3, b: DVec3, p: DVec3, q: DVec3) -> f64 {
    let Some(d) = (b - a).try_normalize() else {
        return 1.0;
    };
    let u = p - a;
    let u = u - d * u.dot(d);
    let v = q - a;
    let v = v - d * v.dot(d);
    let l = (u.length_squared() * v.length_squared()).sqrt();
    if l > 0.0 {
        (u.dot(v) / l).clamp(-1.0, 1.0)
    } else {
        1.0
    }
}

/// Pairs of triangles (corner indices into `pts`) sharing an edge whose
/// hinge angle (see the [module docs](self)) is below `angle` radians:
/// folds of the surface.
///
/// ```
/// use glam::DVec3;
/// use terrane::smooth::hinge::{folds, FOLD_ANGLE};
/// // Two triangles on the edge (0, 1), 10° apart: one fold.
/// let t = 10f64.to_radians();
/// let pts = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(0.3, t.cos(), t.sin())];
/// assert_eq!(folds(&pts, &[[0, 1, 2], [1, 0, 3]], FOLD_ANGLE), 1);
/// ```
pub fn folds(pts: &[DVec3], tris: &[[u32; 3]], angle: f64) -> usize {
    // (edge, third corner), grouped by edge.
    let mut sides: Vec<((u32, u32), u32)> = tris
        .iter()
        .flat_map(|t| {
            (0..3).map(move |k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                ((a.min(b), a.max(b)), t[(k + 2) % 3])
            })
        })
        .collect();
    sides.par_sort_unstable();
    let bound = angle.cos();
    sides
        .par_chunk_by(|x, y| x.0 == y.0)
        .map(|group| {
            let ((a, b), _) = group[0];
            let p = |i: u32| pts[i as usize];
            let mut n = 0;
            for i in 0..group.len() {
                for j in i + 1..group.len() {
                    if hinge_cos(p(a), p(b), p(group[i].1), p(group[j].1)) > bound {
                        n += 1;
                    }
                }
            }
            n
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hinge_angle_is_the_angle_between_the_half_planes() {
        let (a, b) = (DVec3::ZERO, DVec3::X);
        let flat = hinge_cos(a, b, DVec3::new(0.3, 1.0, 0.0), DVec3::new(0.7, -2.0, 0.0));
        assert!((flat + 1.0).abs() < 1e-15);
        let right = hinge_cos(a, b, DVec3::new(0.3, 1.0, 0.0), DVec3::new(5.0, 0.0, 3.0));
        assert!(right.abs() < 1e-15);
        let t = 10f64.to_radians();
        let fold = hinge_cos(a, b, DVec3::Y, DVec3::new(2.0, t.cos(), t.sin()));
        assert!((fold - t.cos()).abs() < 1e-15);
        // Degenerate: a triangle with its apex on the edge's line.
        assert_eq!(hinge_cos(a, b, DVec3::new(3.0, 0.0, 0.0), DVec3::Y), 1.0);
    }

    #[test]
    fn folds_counts_the_pairs_below_the_angle() {
        // Four triangles on the edge (0,1): at 0°, 90°, 175° and 180°
        // about the x axis from the first, as pairs (i, j) with angle
        // |θi − θj| folded into [0, 180°].
        let deg = [0.0f64, 90.0, 175.0, 180.0];
        let mut pts = vec![DVec3::ZERO, DVec3::X];
        let mut tris = Vec::new();
        for (k, d) in deg.iter().enumerate() {
            let r = d.to_radians();
            pts.push(DVec3::new(0.5, r.cos(), r.sin()));
            tris.push([0, 1, 2 + k as u32]);
        }
        // Angles: 90, 175, 180, 85, 90, 5 degrees.
        assert_eq!(folds(&pts, &tris, 4f64.to_radians()), 0);
        assert_eq!(folds(&pts, &tris, 6f64.to_radians()), 1);
        assert_eq!(folds(&pts, &tris, 86f64.to_radians()), 2);
        assert_eq!(folds(&pts, &tris, 91f64.to_radians()), 4);
    }
}
