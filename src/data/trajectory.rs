//! Drill-hole trajectories: the position at a measured depth from the
//! collar and survey stations, by minimum curvature (the data model's own
//! geometry, so that `data` needs no reader).

use glam::DVec3;

use super::SurveyStation;

/// Position at measured depth `md` along a hole from `collar` through the
/// survey `stations` (sorted by depth), by the minimum-curvature method.
///
/// Between stations i and i+1 with unit directions t₁, t₂ and dogleg
/// β = ∠(t₁, t₂) the hole is the circular arc tangent to both; its chord is
/// `Δmd/2 · (t₁ + t₂) · RF(β)` with the ratio factor `RF = tan(β/2)/(β/2)`.
/// A point part-way along the arc is the same construction on the sub-arc
/// whose end direction is the spherical interpolation of t₁ and t₂.
///
/// ```
/// use terrane::data::SurveyStation;
/// use terrane::data::trajectory::min_curvature_position;
/// use glam::DVec3;
/// // A hole that turns from vertical to horizontal (east) over 100 m of
/// // depth is a quarter circle of radius 200/π.
/// let s = [SurveyStation { depth: 0.0, azimuth: 90.0, dip: -90.0 },
///          SurveyStation { depth: 100.0, azimuth: 90.0, dip: 0.0 }];
/// let p = min_curvature_position(DVec3::ZERO, &s, 100.0);
/// let r = 200.0 / std::f64::consts::PI;
/// assert!((p - DVec3::new(r, 0.0, -r)).length() < 1e-9);
/// ```
pub fn min_curvature_position(collar: DVec3, stations: &[SurveyStation], md: f64) -> DVec3 {
    let md = md.max(0.0);
    let Some(first) = stations.first() else {
        return collar - DVec3::Z * md;
    };
    // Above the first station the hole runs straight with its direction.
    let t0 = first.direction();
    if md <= first.depth {
        return collar + t0 * md;
    }
    let mut p = collar + t0 * first.depth;
    for w in stations.windows(2) {
        let (s1, s2) = (&w[0], &w[1]);
        let (t1, t2) = (s1.direction(), s2.direction());
        let len = s2.depth - s1.depth;
        if len <= 0.0 {
            continue;
        }
        let f = ((md - s1.depth) / len).min(1.0);
        p += arc_chord(t1, t2, len, f);
        if md <= s2.depth {
            return p;
        }
    }
    let last = stations.last().expect("non-empty");
    p + last.direction() * (md - last.depth)
}

/// Chord from the start of a minimum-curvature arc of length `len` to the
/// point at fraction `f` of it.
fn arc_chord(t1: DVec3, t2: DVec3, len: f64, f: f64) -> DVec3 {
    let beta = t1.dot(t2).clamp(-1.0, 1.0).acos();
    let sub = beta * f;
    let dmd = len * f;
    if beta < 1e-9 {
        // Straight segment: RF → 1 and the direction is constant.
        return (t1 + t2) * 0.5 * dmd;
    }
    // End direction of the sub-arc: slerp(t1, t2, f).
    let tf = (t1 * ((1.0 - f) * beta).sin() + t2 * sub.sin()) / beta.sin();
    let rf = if sub < 1e-9 {
        1.0
    } else {
        (sub / 2.0).tan() / (sub / 2.0)
    };
    (t1 + tf) * 0.5 * dmd * rf
}
