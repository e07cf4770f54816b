//! The default δ from the data: the thickness of the thinnest unit.
//!
//! A contact pair puts a site δ inside each of its two formations. A unit
//! thinner than about 2δ cannot hold the pairs of its top and its base:
//! the base pair's upper site lies beyond the top contact and the unit
//! vanishes or breaks into pieces (the quality report flags those as thin
//! units). A tenth of the step is right for thick units but not for a
//! 55 m bed under a 850 m step, so when no δ is given the default is also
//! held under a quarter of the thinnest unit's thickness (its two pairs'
//! inner sites then stay half the thickness apart).
//!
//! The thickness of a formation F is measured between its top (the
//! contact with the formation directly above it in the stratigraphic
//! order) and its base (the contact with the one directly below): from
//! each observed point of one, the distance to the nearest observed point
//! of the other, and along drill holes the length of every interval of F
//! between two other formations (apparent thicknesses, never less than
//! the true one). F's thickness is the 10th percentile of those, so a
//! pinch-out where the two contacts meet, or one odd pick, does not drive
//! δ to zero; and δ is never made smaller than a tenth of its step-based
//! value.
//!
//! ```
//! use glam::{DVec2, DVec3};
//! use terrane::data::{Contact, Formation, GeoData, Provenance, Support, Trace, TraceKind};
//! use terrane::discretize::thickness::thinnest_unit;
//! let mut d = GeoData::default();
//! let a = d.formations.insert(Formation::new("A")).unwrap();
//! let b = d.formations.insert(Formation::new("B")).unwrap();
//! let c = d.formations.insert(Formation::new("C")).unwrap();
//! for (z, above, below) in [(0.0, a, b), (-40.0, b, c)] {
//!     d.traces.push(Trace {
//!         name: "t".into(),
//!         kind: TraceKind::Contact(Contact::new(above, below).unwrap()),
//!         support: Support::Section { start: DVec2::ZERO, end: DVec2::X },
//!         polylines: vec![(0..10).map(|i| DVec3::new(i as f64 * 10.0, 0.0, z)).collect()],
//!         dips: vec![],
//!         uncertainty: 0.0,
//!         provenance: Provenance::object("s.pl", "t", 1),
//!     });
//! }
//! let t = thinnest_unit(&d.formations, &d).unwrap();
//! assert_eq!(t.formation, b);
//! assert_eq!(t.thickness, 40.0);
//! ```

use glam::DVec3;
use rstar::primitives::GeomWithData;
use rstar::RTree;

use crate::data::{
    Contact, FormationId, FormationTable, GeoData, PointKind, SurfaceKind, TraceKind,
};
use crate::geom::LocalFrame;

/// The thinnest unit the data show.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitThickness {
    /// The formation.
    pub formation: FormationId,
    /// Its thickness (the 10th percentile of its measurements).
    pub thickness: f64,
    /// How many measurements it rests on.
    pub measurements: usize,
}

/// Fraction of the thinnest thickness the default δ may reach.
pub const DELTA_PER_THICKNESS: f64 = 0.25;

/// The thinnest unit of `formations` (the discretisation's table) in
/// `data`, or `None` when no formation has both its top and its base
/// observed.
pub fn thinnest_unit(formations: &FormationTable, data: &GeoData) -> Option<UnitThickness> {
    let order = formations.stratigraphic_order();
    if order.len() < 3 {
        return None;
    }
    let pos = |f: FormationId| order.iter().position(|&o| o == f);
    // The horizon index of a contact between consecutive formations: k is
    // the base of order[k] and the top of order[k + 1].
    let horizon = |c: &Contact| -> Option<usize> {
        let (i, j) = (pos(c.above)?, pos(c.below)?);
        match j.checked_sub(i) {
            Some(1) => Some(i),
            _ if i == j + 1 => Some(j),
            _ => None,
        }
    };
    let mut points: Vec<Vec<DVec3>> = vec![Vec::new(); order.len() - 1];
    for t in &data.traces {
        if let TraceKind::Contact(c) = &t.kind {
            if let Some(h) = horizon(c) {
                points[h].extend(t.polylines.iter().flatten());
            }
        }
    }
    for p in &data.points {
        if let PointKind::Contact(c) = &p.kind {
            if let Some(h) = horizon(c) {
                points[h].push(p.position);
            }
        }
    }
    for s in &data.surfaces {
        if let SurfaceKind::Interface(c) = &s.kind {
            if let Some(h) = horizon(c) {
                points[h].extend(s.mesh.vertices.iter());
            }
        }
    }
    let mut lengths: Vec<Vec<f64>> = vec![Vec::new(); order.len()];
    for hole in &data.drill_holes {
        for w in hole.intervals.windows(3) {
            let f = w[1].formation;
            if w[0].formation != f && w[2].formation != f {
                if let Some(k) = pos(f) {
                    lengths[k].push((w[1].to - w[1].from).abs());
                }
            }
        }
    }
    let all: Vec<DVec3> = points.iter().flatten().copied().collect();
    let frame = LocalFrame::around(&all);
    let mut best: Option<UnitThickness> = None;
    for k in 1..order.len() - 1 {
        let mut m = std::mem::take(&mut lengths[k]);
        let (top, base) = (&points[k - 1], &points[k]);
        if !top.is_empty() && !base.is_empty() {
            nearest_distances(&frame, top, base, &mut m);
            nearest_distances(&frame, base, top, &mut m);
        }
        m.retain(|d| d.is_finite());
        if m.is_empty() {
            continue;
        }
        m.sort_by(f64::total_cmp);
        let thickness = m[m.len() / 10];
        if thickness > 0.0 && best.is_none_or(|b| thickness < b.thickness) {
            best = Some(UnitThickness {
                formation: order[k],
                thickness,
                measurements: m.len(),
            });
        }
    }
    best
}

/// The default δ of a precise contact sampled at `step`: `fraction ×
/// step`, held under [`DELTA_PER_THICKNESS`] of the thinnest unit, but
/// never below a tenth of `fraction × step`.
///
/// ```
/// use terrane::discretize::thickness::default_delta;
/// assert_eq!(default_delta(100.0, 0.1, None), 10.0);
/// assert_eq!(default_delta(100.0, 0.1, Some(20.0)), 5.0);
/// assert_eq!(default_delta(100.0, 0.1, Some(0.5)), 1.0);
/// ```
pub fn default_delta(step: f64, fraction: f64, thinnest: Option<f64>) -> f64 {
    let d = fraction * step;
    match thinnest {
        Some(t) => d.min(DELTA_PER_THICKNESS * t).max(0.1 * d),
        None => d,
    }
}

/// Appends to `out` the distance from every point of `from` to the
/// nearest point of `to`.
fn nearest_distances(frame: &LocalFrame, from: &[DVec3], to: &[DVec3], out: &mut Vec<f64>) {
    let tree: RTree<GeomWithData<[f64; 3], ()>> = RTree::bulk_load(
        to.iter()
            .map(|&p| GeomWithData::new(frame.to_local(p).to_array(), ()))
            .collect(),
    );
    for &p in from {
        let q = frame.to_local(p);
        if let Some(n) = tree.nearest_neighbor(&q.to_array()) {
            out.push((DVec3::from_array(*n.geom()) - q).length());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{DrillHole, Formation, Interval, Provenance};

    #[test]
    fn drill_hole_intervals_and_pinch_outs() {
        let mut d = GeoData::default();
        let a = d.formations.insert(Formation::new("A")).unwrap();
        let b = d.formations.insert(Formation::new("B")).unwrap();
        let c = d.formations.insert(Formation::new("C")).unwrap();
        let iv = |from, to, formation| Interval {
            from,
            to,
            formation,
            provenance: Provenance::line("i.csv", 1),
        };
        // Ten holes cross B 30 m thick, one where it has thinned to 1 m:
        // the 10th percentile ignores the one.
        for (i, t) in [
            1.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0, 30.0,
        ]
        .into_iter()
        .enumerate()
        {
            d.drill_holes.push(DrillHole {
                id: format!("H{i}"),
                collar: DVec3::new(i as f64 * 100.0, 0.0, 0.0),
                survey: vec![],
                intervals: vec![
                    iv(0.0, 10.0, a),
                    iv(10.0, 10.0 + t, b),
                    iv(10.0 + t, 100.0, c),
                ],
                provenance: Provenance::line("h.csv", 1),
            });
        }
        let u = thinnest_unit(&d.formations, &d).unwrap();
        assert_eq!((u.formation, u.thickness, u.measurements), (b, 30.0, 11));
        // A hole that only enters B, or two formations: no thickness.
        let mut e = GeoData {
            formations: d.formations.clone(),
            ..GeoData::default()
        };
        e.drill_holes.push(DrillHole {
            intervals: vec![iv(0.0, 10.0, a), iv(10.0, 20.0, b)],
            ..d.drill_holes[0].clone()
        });
        assert_eq!(thinnest_unit(&e.formations, &e), None);
    }
}
