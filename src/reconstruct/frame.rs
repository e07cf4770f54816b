//! The quantised local frame of a reconstruction and the points that clip
//! the Voronoi diagram to the model box.
//!
//! # Clipping by reflection
//!
//! The cell of a site `s` strictly inside the box, clipped to the box, is
//! exactly its cell in the Voronoi diagram of the sites *plus the mirror
//! image `s'` of `s` in every box plane its cell crosses*: the bisector of
//! `s` and `s'` is the box plane itself, and inside the box a mirror is
//! never closer than the site it reflects (`|x − t'| ≥ |x − t|` for `x` on
//! `t`'s side of the plane), so the mirrors change nothing inside the box
//! and cut every crossing cell at the box. The clipped diagram is then a
//! genuine Voronoi diagram: its vertices are circumcentres and its faces
//! are shared by construction, so the boundary is watertight with no
//! polygon clipping and no tolerance.
//!
//! For this to be exact the mirror `2·X − s` must be computed without
//! rounding: coordinates are rounded to multiples of a power of two
//! `quantum` (2⁻⁴⁰ of the box size, far below any survey precision) in a
//! frame centred on the box, and so are the box planes, so every mirror
//! is an exact multiple of the quantum too. A mirror in a plane and a
//! site's neighbour then meet exactly on the plane, the co-spherical
//! configurations this creates are detected by exact predicates, and the
//! box faces come out exactly planar.
//!
//! Eight far points (corners of a cube several box sizes wide) enclose
//! everything, so every site's cell is bounded and the crossing test is a
//! test on its Voronoi vertices.
//!
//! # Anisotropy
//!
//! Under a [`Metric`] (a positive factor per axis) the frame is the
//! transformed space: local coordinates are `scale ⊙ (p − origin)`,
//! rounded to the quantum, and the box is the transformed box, still
//! axis-aligned, so everything above holds there unchanged. Positions of
//! the model (a linear image of the transformed diagram, so faces stay
//! planar) are [`QuantisedFrame::to_model`] of the transformed ones.

use crate::geom::{Aabb, Metric};
use glam::DVec3;

/// Bits of the box size resolved by the quantum.
const QUANTUM_BITS: i32 = 40;

/// The local frame of a reconstruction: user coordinates minus `origin`,
/// rounded to multiples of `quantum`.
///
/// ```
/// use terrane::geom::Aabb;
/// use terrane::reconstruct::QuantisedFrame;
/// use glam::DVec3;
/// let b = Aabb { min: DVec3::new(350_000.0, 5_400_000.0, -2000.0),
///                max: DVec3::new(360_000.0, 5_410_000.0, 500.0) };
/// let f = QuantisedFrame::new(&b);
/// let p = f.to_local(DVec3::new(355_123.25, 5_401_000.5, -12.0));
/// // Mirrors are exact: reflecting twice gives the point back bitwise.
/// assert_eq!(f.mirror(f.mirror(p, 1), 1), p);
/// assert!((f.to_world(p) - DVec3::new(355_123.25, 5_401_000.5, -12.0)).length() < 1e-6);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuantisedFrame {
    /// User coordinates of the local origin (the box centre).
    pub origin: DVec3,
    /// The grid step coordinates are rounded to (a power of two).
    pub quantum: f64,
    /// The box in local coordinates (multiples of `quantum`).
    pub bounds: Aabb,
    /// The metric: local coordinates are `metric.scale ⊙ (p − origin)`.
    pub metric: Metric,
}

impl QuantisedFrame {
    /// The frame of the model box `b` (Euclidean distance).
    pub fn new(b: &Aabb) -> QuantisedFrame {
        QuantisedFrame::with_metric(b, Metric::ISOTROPIC)
    }

    /// The frame of the model box `b` in the space where `metric` is the
    /// Euclidean distance.
    ///
    /// ```
    /// use terrane::geom::{Aabb, Metric};
    /// use terrane::reconstruct::QuantisedFrame;
    /// use glam::DVec3;
    /// let b = Aabb { min: DVec3::ZERO, max: DVec3::new(1000.0, 1000.0, 100.0) };
    /// let m = Metric { scale: DVec3::new(1.0, 1.0, 10.0) };
    /// let f = QuantisedFrame::with_metric(&b, m);
    /// assert_eq!(f.bounds.size(), DVec3::splat(1000.0));
    /// let q = f.to_local(DVec3::new(500.0, 500.0, 60.0));
    /// assert_eq!(q, DVec3::new(0.0, 0.0, 100.0));
    /// assert_eq!(f.to_model(q), DVec3::new(0.0, 0.0, 10.0));
    /// ```
    pub fn with_metric(b: &Aabb, metric: Metric) -> QuantisedFrame {
        let origin = b.center();
        let size = metric.apply(b.size()).max_element().max(f64::MIN_POSITIVE);
        let quantum = 2f64.powi(size.log2().ceil() as i32 - QUANTUM_BITS);
        let mut f = QuantisedFrame {
            origin,
            quantum,
            bounds: Aabb {
                min: DVec3::ZERO,
                max: DVec3::ZERO,
            },
            metric,
        };
        f.bounds = Aabb {
            min: f.to_local(b.min),
            max: f.to_local(b.max),
        };
        f
    }

    /// Rounds a local-frame point to the quantum grid.
    pub fn snap(&self, p: DVec3) -> DVec3 {
        // Division and multiplication by a power of two are exact.
        (p / self.quantum).round() * self.quantum
    }

    /// User coordinates to the quantised local frame.
    pub fn to_local(&self, p: DVec3) -> DVec3 {
        self.snap(self.unrounded(p))
    }

    /// User coordinates to the local frame without rounding (for point
    /// location).
    pub fn unrounded(&self, p: DVec3) -> DVec3 {
        self.metric.apply(p - self.origin)
    }

    /// Local frame to user coordinates.
    pub fn to_world(&self, p: DVec3) -> DVec3 {
        self.to_model(p) + self.origin
    }

    /// Local frame to the model's frame (user coordinates minus
    /// `origin`, no metric): where the model's vertices live.
    pub fn to_model(&self, p: DVec3) -> DVec3 {
        self.metric.unapply(p)
    }

    /// The coordinate of box plane `plane` (0, 1: x min, max; 2, 3: y; 4,
    /// 5: z) and its axis.
    pub fn plane(&self, plane: usize) -> (usize, f64) {
        let axis = plane / 2;
        let v = if plane % 2 == 0 {
            self.bounds.min[axis]
        } else {
            self.bounds.max[axis]
        };
        (axis, v)
    }

    /// The mirror image of `p` in box plane `plane` (exact for quantised
    /// points).
    pub fn mirror(&self, p: DVec3, plane: usize) -> DVec3 {
        let (axis, v) = self.plane(plane);
        let mut q = p;
        q[axis] = 2.0 * v - p[axis];
        q
    }

    /// Whether a local point is strictly inside the box.
    pub fn strictly_inside(&self, p: DVec3) -> bool {
        (0..3).all(|k| p[k] > self.bounds.min[k] && p[k] < self.bounds.max[k])
    }

    /// `p` (local) if it is strictly inside the box; a point a hair
    /// inside if `p` lies on a box face, edge or corner (or beyond it by
    /// less than a relative 1e-9 of the box size, the rounding of data
    /// clipped to the box); `None` if it is outside.
    ///
    /// A site on a box plane is its own mirror, so its cell would be
    /// empty: the observation would be lost and its neighbours' cells
    /// would take its place (data clipped to the box, e.g. a map export or
    /// a section drawn on the box face, all meet this). Moved inside by
    /// `2⁻²⁰` of the box size along the plane's normal only, a pair of
    /// sites straddling a contact that meets the face moves as one, so
    /// their bisector, the contact, does not move at all.
    pub fn admit(&self, p: DVec3) -> Option<DVec3> {
        if self.strictly_inside(p) {
            return Some(p);
        }
        let size = self.bounds.size().max_element();
        let tol = 1e-9 * size;
        let inset = self.snap(DVec3::splat(size * 2f64.powi(-20))).x;
        let mut q = p;
        for k in 0..3 {
            let (lo, hi) = (self.bounds.min[k], self.bounds.max[k]);
            if p[k] < lo - tol || p[k] > hi + tol {
                return None;
            }
            if p[k] < lo + inset {
                q[k] = lo + inset;
            } else if p[k] > hi - inset {
                q[k] = hi - inset;
            }
        }
        Some(q)
    }

    /// Box planes that `c` lies beyond, or nearly (within a relative
    /// 1e-9 of the box size): a cell with such a vertex may cross the
    /// plane. Erring towards "beyond" only adds a harmless mirror.
    pub fn planes_beyond(&self, c: DVec3) -> impl Iterator<Item = usize> + '_ {
        let eps = 1e-9 * self.bounds.size().max_element();
        (0..6).filter(move |&k| {
            let (axis, v) = self.plane(k);
            if k % 2 == 0 {
                c[axis] < v + eps
            } else {
                c[axis] > v - eps
            }
        })
    }

    /// Eight points far enough out that no point of the box is nearer to
    /// them than to any site among `points` (local frame): the corners of
    /// a cube of half-width four times the largest extent of the points
    /// and the box.
    pub fn far_points(&self, points: &[DVec3]) -> [DVec3; 8] {
        let mut r = self
            .bounds
            .min
            .abs()
            .max(self.bounds.max.abs())
            .max_element();
        for p in points {
            r = r.max(p.abs().max_element());
        }
        // A point x of the box is within 2r of every site; a corner is at
        // least 8r − r away.
        let l = self.snap(DVec3::splat(8.0 * r.max(self.quantum))).x;
        let mut out = [DVec3::ZERO; 8];
        for (i, o) in out.iter_mut().enumerate() {
            *o = DVec3::new(
                if i & 1 == 0 { -l } else { l },
                if i & 2 == 0 { -l } else { l },
                if i & 4 == 0 { -l } else { l },
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirrors_are_exact_in_utm_frames() {
        let b = Aabb {
            min: DVec3::new(351_234.5, 5_400_001.25, -3001.0),
            max: DVec3::new(362_000.0, 5_411_234.0, 812.5),
        };
        let f = QuantisedFrame::new(&b);
        let mut s = 1u64;
        for _ in 0..1000 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = DVec3::new(
                (s >> 11) as f64 / (1u64 << 53) as f64,
                (s >> 12) as f64 / (1u64 << 52) as f64,
                (s >> 13) as f64 / (1u64 << 51) as f64,
            );
            let p = f.to_local(b.min + u * b.size());
            for k in 0..6 {
                let m = f.mirror(p, k);
                let (axis, v) = f.plane(k);
                // The plane is exactly halfway.
                assert_eq!((m[axis] + p[axis]) / 2.0, v);
                assert_eq!(f.snap(m), m);
            }
        }
    }

    #[test]
    fn sites_on_the_box_are_moved_a_hair_inside() {
        let b = Aabb {
            min: DVec3::new(350_000.0, 5_400_000.0, -2000.0),
            max: DVec3::new(360_000.0, 5_410_000.0, 500.0),
        };
        let f = QuantisedFrame::new(&b);
        let inside = f.to_local(DVec3::new(355_000.0, 5_405_000.0, 0.0));
        assert_eq!(f.admit(inside), Some(inside));
        // On the west face, and a rounding error beyond it.
        for x in [350_000.0, 350_000.0 - 1e-6] {
            let p = f.to_local(DVec3::new(x, 5_405_000.0, 0.0));
            let q = f.admit(p).unwrap();
            assert!(f.strictly_inside(q));
            assert_eq!(f.snap(q), q);
            assert_eq!((q.y, q.z), (p.y, p.z), "moved along the normal only");
            assert!(q.x - f.bounds.min.x < 0.01 && q.x > f.bounds.min.x);
        }
        // A corner moves along all three normals.
        let c = f.admit(f.bounds.max).unwrap();
        assert!(f.strictly_inside(c));
        // Really outside: refused.
        assert_eq!(
            f.admit(f.to_local(DVec3::new(349_999.0, 5_405_000.0, 0.0))),
            None
        );
    }

    #[test]
    fn far_points_enclose_the_box() {
        let b = Aabb {
            min: DVec3::ZERO,
            max: DVec3::new(10.0, 20.0, 5.0),
        };
        let f = QuantisedFrame::new(&b);
        let far = f.far_points(&[DVec3::new(100.0, 0.0, 0.0)]);
        for p in far {
            assert!(p.abs().min_element() >= 800.0);
        }
    }
}
