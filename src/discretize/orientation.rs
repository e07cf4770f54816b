//! Orientation-controlled pairs (rule (d), Fig. 2d of Courrioux et al.
//! 2001): where the dip and dip direction of a contact are known, the two
//! sites of a pair lie along the normal of that plane; where they are not,
//! within the support (the map or the section), normal to the trace.
//!
//! ```
//! use terrane::data::{Attitude, Polarity};
//! use terrane::discretize::orientation::pair_direction;
//! use glam::DVec3;
//! // A bed dipping 30° east, seen on a N–S trace whose left is west.
//! let a = Attitude::from_dip_direction(30.0, 90.0, Polarity::Normal).unwrap();
//! let d = pair_direction(a.normal, Some(DVec3::NEG_X), DVec3::Z);
//! assert!((d + a.normal).length() < 1e-12); // points to the left (west) side
//! ```

use glam::DVec3;

use crate::data::{Contact, FormationTable, Orientation, OrientationTarget, TraceDip};

/// The unit pole of a plane from dip and dip direction (degrees), the
/// same formula as [`crate::data::Attitude::from_dip_direction`]:
/// `(sin δ sin α, sin δ cos α, cos δ)`.
///
/// ```
/// use terrane::discretize::orientation::pole;
/// let n = pole(90.0, 0.0);
/// assert!((n - glam::DVec3::Y).length() < 1e-15);
/// ```
pub fn pole(dip: f64, dip_direction: f64) -> DVec3 {
    let (d, a) = (dip.to_radians(), dip_direction.to_radians());
    DVec3::new(d.sin() * a.sin(), d.sin() * a.cos(), d.cos())
}

/// The pole of a trace vertex's dip.
pub fn trace_pole(t: &TraceDip) -> DVec3 {
    pole(t.dip, t.dip_direction)
}

/// The unit direction from the `minus` to the `plus` site of a pair
/// controlled by the plane of pole `normal`: `±normal`, with the sign that
/// puts the plus site on the `side` of the contact (the left of a trace)
/// when the plane and the side are not perpendicular, else on the
/// `younging` side.
pub fn pair_direction(normal: DVec3, side: Option<DVec3>, younging: DVec3) -> DVec3 {
    let n = normal.normalize();
    let s = match side {
        Some(l) if n.dot(l).abs() > 1e-9 * l.length() => n.dot(l),
        _ => n.dot(younging),
    };
    if s < 0.0 {
        -n
    } else {
        n
    }
}

/// The younging (younger-side) direction of a measured orientation, made
/// to point to `plus` of a contact: +younging when `plus` is the younger
/// formation of the contact (by the stratigraphic order), else −younging.
pub fn younging_toward(
    o: &Orientation,
    contact: &Contact,
    plus_is_above: bool,
    t: &FormationTable,
) -> DVec3 {
    let y = o.attitude.younging();
    let plus = if plus_is_above {
        contact.above
    } else {
        contact.below
    };
    let other = if plus_is_above {
        contact.below
    } else {
        contact.above
    };
    if rank(t, plus) <= rank(t, other) {
        y
    } else {
        -y
    }
}

/// Position in the stratigraphic order (0 = youngest); the exterior is
/// younger than every formation, anything else older.
pub(crate) fn rank(t: &FormationTable, f: crate::data::FormationId) -> i64 {
    match t.stratigraphic_order().iter().position(|&o| o == f) {
        Some(i) => i as i64,
        None if Some(f) == t.exterior() => -1,
        None => i64::MAX,
    }
}

/// Nearest measured orientation within `radius` of `p` accepted by
/// `accept`; ties go to the earlier measurement.
pub fn nearest(
    orientations: &[Orientation],
    p: DVec3,
    radius: f64,
    accept: impl Fn(&OrientationTarget) -> bool,
) -> Option<&Orientation> {
    let mut best: Option<(f64, &Orientation)> = None;
    for o in orientations {
        if !accept(&o.target) {
            continue;
        }
        let d = (o.position - p).length_squared();
        if d <= radius * radius && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, o));
        }
    }
    best.map(|(_, o)| o)
}

/// Whether an orientation describes one side of a contact: the bedding of
/// either formation, or a stratigraphic series (LoopStructural).
pub fn describes(target: &OrientationTarget, contact: &Contact) -> bool {
    match target {
        OrientationTarget::Formation(f) => contact.separates(*f),
        OrientationTarget::Series(_) => true,
        OrientationTarget::Fault(_) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{Attitude, Polarity};

    #[test]
    fn pole_matches_attitude() {
        for (dip, az) in [(0.0, 0.0), (30.0, 90.0), (75.0, 213.0), (90.0, 359.0)] {
            let a = Attitude::from_dip_direction(dip, az, Polarity::Normal).unwrap();
            assert!((pole(dip, az) - a.normal).length() < 1e-15);
        }
    }

    #[test]
    fn pair_direction_falls_back_to_younging() {
        let d = pair_direction(DVec3::Z, Some(DVec3::X), DVec3::NEG_Z);
        assert_eq!(d, DVec3::NEG_Z);
    }
}
