//! Orientation measurements and their conversions to a unit normal.
//!
//! Conventions (x east, y north, z up; angles in degrees):
//!
//! * *dip* δ ∈ [0°, 90°] down from horizontal, *dip direction* (azimuth) α ∈
//!   [0°, 360°) clockwise from north. The upward pole of the plane is
//!   `n = (sin δ sin α, sin δ cos α, cos δ)` — the same formula GemPy uses
//!   for its gradient `G = polarity · n`.
//! * *strike* σ by the right-hand rule: the plane dips to the right of the
//!   strike direction, so α = σ + 90°.
//! * a *gradient* is any non-zero vector pointing toward younger rock (the
//!   scalar-field gradient of GemPy and LoopStructural).
//!
//! Internally every orientation is a unit normal in the upper hemisphere
//! (`n.z ≥ 0`) plus a polarity: +1 when younger rock lies along `n`
//! (normal bedding), -1 when the beds are overturned. The younging
//! direction is `polarity · n`, which is what interpolators consume.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::error::{finite, ValueError};

/// +1 (normal) or -1 (overturned).
///
/// ```
/// use terrane::data::Polarity;
/// assert_eq!(Polarity::from_f64(-1.0).unwrap(), Polarity::Overturned);
/// assert!(Polarity::from_f64(0.5).is_err());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Polarity {
    /// Younger rock along the upward normal.
    #[default]
    Normal,
    /// Younger rock against the upward normal.
    Overturned,
}

impl Polarity {
    /// Reads ±1 (exactly; GemPy writes `1` / `-1` or `1.0` / `-1.0`).
    pub fn from_f64(v: f64) -> Result<Polarity, ValueError> {
        if v == 1.0 {
            Ok(Polarity::Normal)
        } else if v == -1.0 {
            Ok(Polarity::Overturned)
        } else {
            Err(ValueError::PolarityNotUnit(v))
        }
    }

    /// +1.0 or -1.0.
    pub fn sign(self) -> f64 {
        match self {
            Polarity::Normal => 1.0,
            Polarity::Overturned => -1.0,
        }
    }
}

/// A plane orientation: a unit normal in the upper hemisphere + polarity.
///
/// ```
/// use terrane::data::{Attitude, Polarity};
/// // A bed dipping 30° to the east.
/// let a = Attitude::from_dip_direction(30.0, 90.0, Polarity::Normal).unwrap();
/// assert!((a.normal.x - 0.5).abs() < 1e-12);
/// assert!((a.normal.z - 0.75f64.sqrt()).abs() < 1e-12);
/// // The same bed given by its strike (right-hand rule): 0° strike, dips east.
/// let b = Attitude::from_strike_rhr(30.0, 0.0, Polarity::Normal).unwrap();
/// assert!((a.normal - b.normal).length() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Attitude {
    /// Unit pole of the plane, `normal.z >= 0`.
    pub normal: DVec3,
    /// Which side of the plane is younger.
    pub polarity: Polarity,
}

fn check_dip(dip: f64) -> Result<f64, ValueError> {
    let dip = finite(dip)?;
    if (0.0..=90.0).contains(&dip) {
        Ok(dip)
    } else {
        Err(ValueError::DipOutOfRange(dip))
    }
}

/// Checks an azimuth lies in [0°, 360°] and returns it in [0°, 360°):
/// 360° is read as 0° (north), since many exports (map2loop among them)
/// write due north as 360.
///
/// ```
/// use terrane::data::check_azimuth;
/// assert_eq!(check_azimuth(360.0), Ok(0.0));
/// assert_eq!(check_azimuth(359.5), Ok(359.5));
/// assert!(check_azimuth(360.5).is_err());
/// assert!(check_azimuth(-10.0).is_err());
/// ```
pub fn check_azimuth(az: f64) -> Result<f64, ValueError> {
    let az = finite(az)?;
    if (0.0..360.0).contains(&az) {
        Ok(az)
    } else if az == 360.0 {
        Ok(0.0)
    } else {
        Err(ValueError::AzimuthOutOfRange(az))
    }
}

impl Attitude {
    /// From dip and dip direction (azimuth of the steepest descent).
    pub fn from_dip_direction(
        dip: f64,
        dip_direction: f64,
        polarity: Polarity,
    ) -> Result<Attitude, ValueError> {
        let d = check_dip(dip)?.to_radians();
        let a = check_azimuth(dip_direction)?.to_radians();
        let normal = DVec3::new(d.sin() * a.sin(), d.sin() * a.cos(), d.cos());
        Ok(Attitude { normal, polarity })
    }

    /// From dip and strike by the right-hand rule (dip direction = strike + 90°).
    pub fn from_strike_rhr(
        dip: f64,
        strike: f64,
        polarity: Polarity,
    ) -> Result<Attitude, ValueError> {
        let s = check_azimuth(strike)?;
        Attitude::from_dip_direction(dip, (s + 90.0) % 360.0, polarity)
    }

    /// From a gradient pointing toward younger rock. A downward gradient
    /// means overturned beds: the normal is flipped to the upper hemisphere
    /// and the polarity becomes -1. A horizontal gradient (vertical plane)
    /// keeps its direction with polarity +1.
    ///
    /// ```
    /// use terrane::data::{Attitude, Polarity};
    /// use glam::DVec3;
    /// let a = Attitude::from_gradient(DVec3::new(0.0, 0.0, -2.0)).unwrap();
    /// assert_eq!(a.normal, DVec3::Z);
    /// assert_eq!(a.polarity, Polarity::Overturned);
    /// assert_eq!(a.younging(), DVec3::NEG_Z);
    /// ```
    pub fn from_gradient(g: DVec3) -> Result<Attitude, ValueError> {
        if !g.is_finite() {
            return Err(ValueError::NotFinite);
        }
        let len = g.length();
        if len == 0.0 || !len.is_finite() {
            return Err(ValueError::ZeroVector);
        }
        let n = g / len;
        if n.z < 0.0 {
            Ok(Attitude {
                normal: -n,
                polarity: Polarity::Overturned,
            })
        } else {
            Ok(Attitude {
                normal: n,
                polarity: Polarity::Normal,
            })
        }
    }

    /// From a gradient and an explicit polarity (LoopStructural rows may give
    /// both): the polarity multiplies the gradient before conversion.
    pub fn from_gradient_polarity(g: DVec3, polarity: Polarity) -> Result<Attitude, ValueError> {
        Attitude::from_gradient(g * polarity.sign())
    }

    /// Unit vector toward younger rock: `polarity · normal`.
    pub fn younging(&self) -> DVec3 {
        self.normal * self.polarity.sign()
    }

    /// Dip in degrees, [0°, 90°].
    pub fn dip(&self) -> f64 {
        self.normal.z.clamp(-1.0, 1.0).acos().to_degrees()
    }

    /// Dip direction in degrees, [0°, 360°); 0 for a horizontal plane.
    pub fn dip_direction(&self) -> f64 {
        if self.normal.x == 0.0 && self.normal.y == 0.0 {
            return 0.0;
        }
        let a = self.normal.x.atan2(self.normal.y).to_degrees();
        let a = if a < 0.0 { a + 360.0 } else { a };
        // atan2 can return exactly 360 after the shift for tiny negatives.
        if a >= 360.0 {
            0.0
        } else {
            a
        }
    }
}
