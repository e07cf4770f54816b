//! An anisotropic distance for the Voronoi reconstruction (Courrioux et
//! al. 2001, §5: "an anisotropic rule").
//!
//! Geological contacts run much farther along the layering than across
//! it, so a site should own more space along strike and dip than across
//! the beds. An [`Anisotropy`] gives the ranges along three directions
//! of a plane (its strike, its dip, its normal); the distance it defines is
//! `d(x, y)² = Σᵢ ((x − y)·uᵢ / aᵢ)²` with `uᵢ` the three unit directions
//! and `aᵢ` their ranges, i.e. `|L(x − y)|` for a linear map `L`.
//!
//! For a constant metric the Voronoi diagram is exact and keeps planar
//! faces: the diagram of the transformed sites `L·p`, mapped back by
//! `L⁻¹`, *is* the anisotropic diagram (a bisector `|L(x − a)| = |L(x − b)|`
//! is the plane `L⁻¹` of the Euclidean bisector of `La` and `Lb`). The
//! reconstruction does exactly that (`reconstruct`).
//!
//! # Which metrics
//!
//! The reconstruction clips the diagram to the model box by exact mirror
//! sites (`reconstruct::frame`): a site and its mirror in a box plane have
//! that plane as bisector, with no rounding. In the transformed space the
//! box planes are the images `L·{x_k = c}`; they are coordinate planes
//! again, and the mirrors exact, exactly when the metric's principal axes
//! are the box axes (`LᵀL` diagonal). [`Metric`] is therefore a per-axis
//! scale. An anisotropy whose axes are rotated against the box (a dipping
//! layering, or a strike not along x or y with different strike and dip
//! ranges) is refused with [`MetricError::Rotated`]: its mirrors would be
//! rounded, their faces would no longer meet on the box planes, and the
//! reconstruction's exact checks (a mirror of another site owns no area)
//! would fail. Axes within 1e-9 of the box axes count as the box axes
//! (`cos 90°` is 6e-17 in floating point).
//!
//! ```
//! use terrane::geom::{Anisotropy, Metric};
//! use glam::DVec3;
//! // Flat-lying beds: contacts run 10 times farther sideways than up.
//! let a = Anisotropy { azimuth: 0.0, dip: 0.0, ratio: [10.0, 10.0, 1.0] };
//! let m = Metric::from_anisotropy(&a).unwrap();
//! assert_eq!(m.scale, DVec3::new(1.0, 1.0, 10.0));
//! // 100 m up counts as far as 1 km sideways.
//! assert_eq!(m.distance(DVec3::ZERO, DVec3::new(0.0, 0.0, 100.0)),
//!            m.distance(DVec3::ZERO, DVec3::new(1000.0, 0.0, 0.0)));
//! ```

use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Largest ratio between the longest and the shortest range.
pub const MAX_RATIO: f64 = 1000.0;

/// Relative size of off-diagonal terms of `LᵀL` still taken as zero.
const AXIS_TOLERANCE: f64 = 1e-9;

/// Ranges of continuity along the strike, the dip and the normal of a
/// plane (`[discretize] anisotropy` in the project file).
///
/// ```
/// use terrane::geom::Anisotropy;
/// let a = Anisotropy { azimuth: 90.0, dip: 0.0, ratio: [5.0, 1.0, 1.0] };
/// // Strike of a plane dipping east is north–south: y is the long axis.
/// assert_eq!(terrane::geom::Metric::from_anisotropy(&a).unwrap().scale.y, 1.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Anisotropy {
    /// Dip direction of the plane, degrees clockwise from north, in
    /// [0°, 360°] (360 is read as 0).
    pub azimuth: f64,
    /// Dip of the plane, degrees down from horizontal, in [0°, 90°].
    pub dip: f64,
    /// Relative ranges along strike, down dip and along the normal
    /// (positive; only their ratios matter).
    pub ratio: [f64; 3],
}

/// What is wrong with an anisotropy.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum MetricError {
    /// An angle outside its range or not a number.
    #[error("{field} = {value}° is outside [0°, {max}°]")]
    Angle {
        /// `azimuth` or `dip`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The largest allowed.
        max: f64,
    },
    /// A range that is not a positive number.
    #[error("ratio = {ratio:?}: every range must be a positive number")]
    NotPositive {
        /// The ranges given.
        ratio: [f64; 3],
    },
    /// Ranges too unequal.
    #[error("ratio = {ratio:?}: the longest range is more than {MAX_RATIO} times the shortest")]
    TooStrong {
        /// The ranges given.
        ratio: [f64; 3],
    },
    /// Principal axes not along the box axes.
    #[error(
        "anisotropy azimuth = {azimuth}°, dip = {dip}°, ratio = {ratio:?} has axes rotated against the model box; \
         the exact reconstruction supports anisotropy along the box axes only (dip 0° or 90°, azimuth a multiple of 90°, \
         or equal strike and dip ranges on flat beds): the box is clipped by exact mirror sites, which a rotated metric would round"
    )]
    Rotated {
        /// Dip direction given.
        azimuth: f64,
        /// Dip given.
        dip: f64,
        /// Ranges given.
        ratio: [f64; 3],
    },
}

/// A constant metric along the box axes: distances are Euclidean after
/// multiplying each coordinate by `scale` (the map `L` of the module docs,
/// diagonal).
///
/// ```
/// use terrane::geom::Metric;
/// use glam::DVec3;
/// let m = Metric::ISOTROPIC;
/// assert!(m.is_isotropic());
/// assert_eq!(m.apply(DVec3::new(1.0, 2.0, 3.0)), DVec3::new(1.0, 2.0, 3.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metric {
    /// Factor of each coordinate (positive; the longest range's axis has
    /// factor 1).
    pub scale: DVec3,
}

impl Default for Metric {
    fn default() -> Metric {
        Metric::ISOTROPIC
    }
}

impl Metric {
    /// The Euclidean distance.
    pub const ISOTROPIC: Metric = Metric { scale: DVec3::ONE };

    /// Whether this is the Euclidean distance.
    pub fn is_isotropic(&self) -> bool {
        self.scale == DVec3::ONE
    }

    /// The metric of an anisotropy, if its axes are the box axes (see
    /// the module docs).
    pub fn from_anisotropy(a: &Anisotropy) -> Result<Metric, MetricError> {
        if !(0.0..=360.0).contains(&a.azimuth) {
            return Err(MetricError::Angle {
                field: "azimuth",
                value: a.azimuth,
                max: 360.0,
            });
        }
        if !(0.0..=90.0).contains(&a.dip) {
            return Err(MetricError::Angle {
                field: "dip",
                value: a.dip,
                max: 90.0,
            });
        }
        if !a.ratio.iter().all(|r| r.is_finite() && *r > 0.0) {
            return Err(MetricError::NotPositive { ratio: a.ratio });
        }
        let longest = a.ratio.iter().copied().fold(0.0, f64::max);
        let shortest = a.ratio.iter().copied().fold(f64::INFINITY, f64::min);
        if longest > MAX_RATIO * shortest {
            return Err(MetricError::TooStrong { ratio: a.ratio });
        }
        let (dd, dip) = (a.azimuth.to_radians(), a.dip.to_radians());
        let strike_az = dd - std::f64::consts::FRAC_PI_2;
        let strike = DVec3::new(strike_az.sin(), strike_az.cos(), 0.0);
        let down = DVec3::new(dip.cos() * dd.sin(), dip.cos() * dd.cos(), -dip.sin());
        let normal = DVec3::new(dip.sin() * dd.sin(), dip.sin() * dd.cos(), dip.cos());
        // LᵀL = Σ uᵢuᵢᵀ / aᵢ², in units of the longest range.
        let mut m = DMat3::ZERO;
        for (u, r) in [strike, down, normal].into_iter().zip(a.ratio) {
            let w = (longest / r).powi(2);
            m += DMat3::from_cols(u * u.x, u * u.y, u * u.z) * w;
        }
        let diag = DVec3::new(m.x_axis.x, m.y_axis.y, m.z_axis.z);
        let off = m.x_axis.y.abs().max(m.x_axis.z.abs()).max(m.y_axis.z.abs());
        if off > AXIS_TOLERANCE * diag.max_element() {
            return Err(MetricError::Rotated {
                azimuth: a.azimuth,
                dip: a.dip,
                ratio: a.ratio,
            });
        }
        // Rounded so that a factor meant to be 1 is exactly 1.
        let scale = DVec3::new(diag.x.sqrt(), diag.y.sqrt(), diag.z.sqrt());
        let tidy = |s: f64| {
            let r = s.round();
            if (s - r).abs() <= AXIS_TOLERANCE * s {
                r
            } else {
                s
            }
        };
        Ok(Metric {
            scale: DVec3::new(tidy(scale.x), tidy(scale.y), tidy(scale.z)),
        })
    }

    /// `L·v` (a vector or a point relative to an origin).
    pub fn apply(&self, v: DVec3) -> DVec3 {
        v * self.scale
    }

    /// `L⁻¹·v`.
    pub fn unapply(&self, v: DVec3) -> DVec3 {
        v / self.scale
    }

    /// The distance between two points in this metric.
    pub fn distance(&self, a: DVec3, b: DVec3) -> f64 {
        self.apply(a - b).length()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metric(azimuth: f64, dip: f64, ratio: [f64; 3]) -> Result<Metric, MetricError> {
        Metric::from_anisotropy(&Anisotropy {
            azimuth,
            dip,
            ratio,
        })
    }

    #[test]
    fn axes_follow_strike_dip_and_normal() {
        // Flat beds: the normal is z.
        assert_eq!(
            metric(0.0, 0.0, [4.0, 2.0, 1.0]).unwrap().scale,
            // Dip direction north: strike is west–east (x), down dip is y.
            DVec3::new(1.0, 2.0, 4.0)
        );
        // A vertical plane dipping east: strike y, down dip z, normal x.
        assert_eq!(
            metric(90.0, 90.0, [4.0, 2.0, 1.0]).unwrap().scale,
            DVec3::new(4.0, 1.0, 2.0)
        );
        // 360° is north.
        assert_eq!(
            metric(360.0, 0.0, [4.0, 2.0, 1.0]).unwrap(),
            metric(0.0, 0.0, [4.0, 2.0, 1.0]).unwrap()
        );
        // Equal strike and dip ranges on flat beds: any azimuth.
        assert_eq!(
            metric(37.0, 0.0, [3.0, 3.0, 1.0]).unwrap().scale,
            DVec3::new(1.0, 1.0, 3.0)
        );
        assert!(metric(0.0, 0.0, [1.0; 3]).unwrap().is_isotropic());
    }

    #[test]
    fn the_distance_is_the_ranges() {
        let m = metric(0.0, 0.0, [10.0, 5.0, 1.0]).unwrap();
        let o = DVec3::new(3.0, -2.0, 7.0);
        let d = |v: DVec3| m.distance(o, o + v);
        assert!((d(DVec3::new(10.0, 0.0, 0.0)) - d(DVec3::new(0.0, 5.0, 0.0))).abs() < 1e-12);
        assert!((d(DVec3::new(0.0, 0.0, 1.0)) - d(DVec3::new(0.0, 5.0, 0.0))).abs() < 1e-12);
    }

    #[test]
    fn rotated_and_bad_anisotropies_are_refused() {
        assert!(matches!(
            metric(0.0, 30.0, [10.0, 10.0, 1.0]),
            Err(MetricError::Rotated { .. })
        ));
        assert!(matches!(
            metric(45.0, 0.0, [10.0, 1.0, 1.0]),
            Err(MetricError::Rotated { .. })
        ));
        assert!(matches!(
            metric(400.0, 0.0, [1.0; 3]),
            Err(MetricError::Angle { .. })
        ));
        assert!(matches!(
            metric(0.0, f64::NAN, [1.0; 3]),
            Err(MetricError::Angle { .. })
        ));
        assert!(matches!(
            metric(0.0, 0.0, [1.0, 0.0, 1.0]),
            Err(MetricError::NotPositive { .. })
        ));
        assert!(matches!(
            metric(0.0, 0.0, [1e4, 1.0, 1.0]),
            Err(MetricError::TooStrong { .. })
        ));
        // A rotated but isotropic "anisotropy" is the Euclidean distance.
        assert!(metric(33.0, 41.0, [2.0; 3]).unwrap().is_isotropic());
    }
}
