//! Local frames and floating-point constructions.
//!
//! Real coordinates are UTM metres (~10^6–10^7): a circumcentre computed
//! directly from such coordinates loses about seven digits. Constructions
//! here subtract a nearby origin first and add it back at the end.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// An axis-aligned bounding box.
///
/// ```
/// use terrane::geom::Aabb;
/// use glam::DVec3;
/// let b = Aabb::from_points(&[DVec3::ZERO, DVec3::new(2.0, 1.0, 3.0)]).unwrap();
/// assert_eq!(b.center(), DVec3::new(1.0, 0.5, 1.5));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Minimum corner.
    pub min: DVec3,
    /// Maximum corner.
    pub max: DVec3,
}

impl Aabb {
    /// The box of a set of points; `None` when the set is empty.
    pub fn from_points(points: &[DVec3]) -> Option<Aabb> {
        let first = *points.first()?;
        let mut b = Aabb {
            min: first,
            max: first,
        };
        for &p in &points[1..] {
            b.min = b.min.min(p);
            b.max = b.max.max(p);
        }
        Some(b)
    }

    /// Centre of the box.
    pub fn center(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }

    /// Edge lengths of the box.
    pub fn size(&self) -> DVec3 {
        self.max - self.min
    }

    /// Length of the diagonal.
    pub fn diagonal(&self) -> f64 {
        self.size().length()
    }
}

/// A local frame: a translation to an origin near the data.
///
/// ```
/// use terrane::geom::LocalFrame;
/// use glam::DVec3;
/// let pts = [DVec3::new(548_000.0, 7_820_000.0, -9_000.0), DVec3::new(548_010.0, 7_820_010.0, -8_990.0)];
/// let f = LocalFrame::around(&pts);
/// let local = f.to_local(pts[1]);
/// assert!(local.length() < 10.0);
/// assert_eq!(f.to_world(local), pts[1]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LocalFrame {
    /// The world position of the local origin.
    pub origin: DVec3,
}

impl LocalFrame {
    /// A frame centred on the bounding box of the points. The origin is
    /// rounded to a whole number so that world ↔ local conversions of
    /// integer-valued (lattice, survey-grid) coordinates are exact.
    pub fn around(points: &[DVec3]) -> LocalFrame {
        let origin = Aabb::from_points(points)
            .map(|b| b.center().round())
            .unwrap_or(DVec3::ZERO);
        LocalFrame { origin }
    }

    /// World → local coordinates.
    #[inline]
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        p - self.origin
    }

    /// Local → world coordinates.
    #[inline]
    pub fn to_world(&self, p: DVec3) -> DVec3 {
        p + self.origin
    }
}

/// Circumcentre of a tetrahedron, computed relative to its first vertex so
/// that large world coordinates cost no precision. `None` for a flat
/// tetrahedron.
///
/// ```
/// use terrane::geom::circumcenter;
/// use glam::DVec3;
/// let c = circumcenter(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z).unwrap();
/// assert!((c - DVec3::splat(0.5)).length() < 1e-15);
/// ```
pub fn circumcenter(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> Option<DVec3> {
    let (ab, ac, ad) = (b - a, c - a, d - a);
    let det = ab.dot(ac.cross(ad));
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    // Solve 2 [ab; ac; ad] x = [|ab|²; |ac|²; |ad|²] by Cramer's rule.
    let num = ac.cross(ad) * ab.length_squared()
        + ad.cross(ab) * ac.length_squared()
        + ab.cross(ac) * ad.length_squared();
    Some(a + num / (2.0 * det))
}

/// Signed volume of a tetrahedron (positive for positive orientation),
/// computed relative to its first vertex.
///
/// ```
/// use terrane::geom::tet_volume;
/// use glam::DVec3;
/// assert!((tet_volume(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z) - 1.0 / 6.0).abs() < 1e-15);
/// ```
#[inline]
pub fn tet_volume(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    (b - a).dot((c - a).cross(d - a)) / 6.0
}

/// Distance from `p` to triangle `abc` (Ericson, Real-Time Collision
/// Detection, §5.1.5, by the Voronoi regions of the triangle).
///
/// ```
/// use terrane::geom::point_triangle_distance;
/// use glam::DVec3;
/// let d = point_triangle_distance(DVec3::new(0.2, 0.2, 3.0), DVec3::ZERO, DVec3::X, DVec3::Y);
/// assert!((d - 3.0).abs() < 1e-12);
/// ```
pub fn point_triangle_distance(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    (p - closest_point_on_triangle(p, a, b, c)).length()
}

/// The point of triangle `abc` nearest to `p` (Ericson, Real-Time
/// Collision Detection, §5.1.5: the Voronoi region of the triangle's
/// vertices, edges or inside that holds `p`); not finite for a degenerate
/// triangle whose inside would hold it.
///
/// ```
/// use terrane::geom::closest_point_on_triangle;
/// use glam::DVec3;
/// let q = closest_point_on_triangle(DVec3::new(2.0, -1.0, 3.0), DVec3::ZERO, DVec3::X, DVec3::Y);
/// assert_eq!(q, DVec3::X);
/// ```
pub fn closest_point_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return a + ab * t;
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return a + ac * t;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return b + (c - b) * t;
    }
    // The arithmetic of the distance function this replaced, bit for bit
    // (sites are kept or left out by comparing distances): a degenerate
    // triangle that no vertex or edge region claimed gives NaN.
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    a + ab * v + ac * w
}

/// The point of segment `ab` nearest to `p`.
///
/// ```
/// use terrane::geom::closest_point_on_segment;
/// use glam::DVec3;
/// assert_eq!(closest_point_on_segment(DVec3::new(0.5, 2.0, 0.0), DVec3::ZERO, DVec3::X), DVec3::new(0.5, 0.0, 0.0));
/// ```
pub fn closest_point_on_segment(p: DVec3, a: DVec3, b: DVec3) -> DVec3 {
    let d = b - a;
    let l2 = d.length_squared();
    if l2 == 0.0 {
        return a;
    }
    a + d * ((p - a).dot(d) / l2).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circumcenter_is_equidistant_at_utm_offsets() {
        let o = DVec3::new(548_000.0, 7_820_000.0, -9_000.0);
        let (a, b, c, d) = (
            o,
            o + DVec3::new(3.0, 0.5, 0.0),
            o + DVec3::new(0.2, 2.0, 0.1),
            o + DVec3::new(0.3, 0.4, 1.7),
        );
        let cc = circumcenter(a, b, c, d).unwrap();
        let r = (cc - a).length();
        for p in [b, c, d] {
            assert!(((cc - p).length() - r).abs() < 1e-9 * r);
        }
    }

    #[test]
    fn flat_tetrahedron_has_no_circumcenter() {
        assert!(circumcenter(DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)).is_none());
    }
}
