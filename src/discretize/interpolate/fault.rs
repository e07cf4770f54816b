//! Fault surfaces from fault points, fault traces and orientations: each
//! named fault gets its own implicit field, and its zero level, as far as the fault's
//! data reach, is discretised along the whole surface.
//!
//! The 2001 rule turns a fault point into one pair (along a measured
//! orientation nearby) or one undetermined site: 78 map points of six
//! faults then make a few small fault faces, and the model is the same
//! with or without them. Here the points are value constraints φ = 0 and
//! the orientations gradient constraints of a field solved like the
//! series' ([`super::field`], no fault cuts, one level). The orientations'
//! signs are made to agree with one reference normal (the mean measured
//! normal, else the plane of the points, else — for points on one line,
//! such as a map trace without dips — the vertical plane through it), so
//! the two sides of the fault are the two signs of φ.
//!
//! **Extent.** A fault stops where its data stop. In the reference plane
//! (along strike, down dip) it spans its data plus half a step at each
//! end; down dip it reaches at least as deep as it is long (a trace seen
//! on the map only is taken to reach as deep as it is long, the usual
//! convention of fault-extent models such as LoopStructural's). An end
//! whose data come within a step of the box (data clipped to the box) or,
//! up dip, of the ground, runs on through the box. The same extent
//! decides where the fault cuts the series' field.
//!
//! Every site of one fault, observed or generated, carries the fault's
//! provenance object, so the reconstruction treats them as one fault and
//! the faces between their two sides as fault faces.

use glam::{DMat3, DVec3};
use rstar::primitives::GeomWithData;
use rstar::RTree;

use super::field::{self, GradientConstraint, Grid, ScalarField, ValueConstraint, Weights};
use super::sample::Terrain;
use crate::data::{
    Attitude, FormationId, GeoData, OrientationTarget, PointKind, Polarity, Provenance, TraceKind,
};
use crate::discretize::pointcloud::symmetric_eigen;
use crate::discretize::{Rule, Side, Site};
use crate::geom::{Aabb, LocalFrame};

/// One named fault's interpolated surface (local frame).
#[derive(Clone, Debug)]
pub struct FaultSurface {
    /// The fault's name.
    pub name: String,
    /// Provenance of every site of the fault (the first point's file and
    /// source, the fault's name as object).
    pub provenance: Provenance,
    /// Its field: the fault is φ = 0, the plus side φ > 0.
    pub field: ScalarField,
    /// Points and orientations it was fitted to.
    pub data: (usize, usize),
    /// Provenances of the observations it was read from.
    pub sources: Vec<Provenance>,
    origin: DVec3,
    strike: DVec3,
    dip: DVec3,
    /// Along strike and down dip from `origin`.
    range: [[f64; 2]; 2],
}

impl FaultSurface {
    /// Whether `p` (on or near the surface) lies within the fault's extent.
    pub fn reaches(&self, p: DVec3) -> bool {
        let d = p - self.origin;
        let (s, t) = (d.dot(self.strike), d.dot(self.dip));
        let [rs, rt] = self.range;
        s >= rs[0] && s <= rs[1] && t >= rt[0] && t <= rt[1]
    }

    /// Whether the segment a–b crosses the fault within its extent.
    pub fn crosses(&self, a: DVec3, b: DVec3) -> bool {
        let (fa, fb) = (self.field.value(a), self.field.value(b));
        if (fa < 0.0) == (fb < 0.0) {
            return false;
        }
        let t = fa / (fa - fb);
        self.reaches(a + (b - a) * t)
    }

    /// Whether `p` lies within `r` of the fault (first-order distance
    /// |φ| / |∇φ|), within its extent.
    pub fn within(&self, p: DVec3, r: f64) -> bool {
        let g = self.field.gradient(p);
        let len = g.length();
        if len.is_nan() || len <= 0.0 {
            return false;
        }
        let phi = self.field.value(p);
        phi.abs() < r * len && self.reaches(p - g * (phi / (len * len)))
    }
}

/// What went into one fault's field.
struct FaultData {
    name: String,
    provenance: Provenance,
    points: Vec<DVec3>,
    orientations: Vec<(DVec3, DVec3)>,
    /// Provenances of the observations (points, traces) it was read from.
    sources: Vec<Provenance>,
}

/// The faults named by fault points and fault traces, in order of first
/// appearance. A trace that `on_surface` says lies on an interpreted
/// fault surface is that surface's outcrop, already a fault: left out.
fn fault_data(
    data: &GeoData,
    frame: &LocalFrame,
    on_surface: &dyn Fn(&[DVec3]) -> bool,
) -> Vec<FaultData> {
    let mut out: Vec<FaultData> = Vec::new();
    let mut entry = |name: &str, prov: &Provenance| -> usize {
        match out.iter().position(|f| f.name == name) {
            Some(i) => {
                if !out[i].sources.contains(prov) {
                    out[i].sources.push(prov.clone());
                }
                i
            }
            None => {
                out.push(FaultData {
                    name: name.to_string(),
                    provenance: fault_provenance(prov, name),
                    points: Vec::new(),
                    orientations: Vec::new(),
                    sources: vec![prov.clone()],
                });
                out.len() - 1
            }
        }
    };
    let mut points: Vec<(usize, DVec3)> = Vec::new();
    let mut dips: Vec<(usize, DVec3, DVec3)> = Vec::new();
    for p in &data.points {
        let PointKind::Fault(name) = &p.kind else {
            continue;
        };
        if p.position.is_finite() {
            points.push((entry(name, &p.provenance), frame.to_local(p.position)));
        }
    }
    for t in &data.traces {
        if t.kind != TraceKind::Fault {
            continue;
        }
        let local: Vec<DVec3> = t
            .polylines
            .iter()
            .flatten()
            .filter(|p| p.is_finite())
            .map(|&p| frame.to_local(p))
            .collect();
        if local.is_empty() || on_surface(&local) {
            continue;
        }
        let i = entry(&t.name, &t.provenance);
        for (line, row) in t.polylines.iter().zip(&t.dips) {
            for (p, d) in line.iter().zip(row) {
                let a = d.and_then(|d| {
                    Attitude::from_dip_direction(d.dip, d.dip_direction, Polarity::Normal).ok()
                });
                if let (Some(a), true) = (a, p.is_finite()) {
                    dips.push((i, frame.to_local(*p), a.normal));
                }
            }
        }
        points.extend(local.into_iter().map(|q| (i, q)));
    }
    for (i, q) in points {
        out[i].points.push(q);
    }
    for (i, q, n) in dips {
        out[i].orientations.push((q, n));
    }
    for o in &data.orientations {
        if let OrientationTarget::Fault(name) = &o.target {
            if let Some(f) = out.iter_mut().find(|f| &f.name == name) {
                if o.position.is_finite() {
                    f.orientations
                        .push((frame.to_local(o.position), o.attitude.normal));
                }
            }
        }
    }
    out
}

/// The provenance every site of fault `name` carries: the file and source
/// of `first`, the fault's name as object, no line.
pub fn fault_provenance(first: &Provenance, name: &str) -> Provenance {
    Provenance {
        file: first.file.clone(),
        line: None,
        object: Some(name.to_string()),
        source: first.source,
    }
}

/// The reference normal of a fault's data: the mean measured normal, else
/// the plane of the points, else the vertical plane through their line.
fn reference_normal(f: &FaultData) -> Option<DVec3> {
    if let Some(&(_, first)) = f.orientations.first() {
        let sum: DVec3 = f
            .orientations
            .iter()
            .map(|&(_, n)| if n.dot(first) < 0.0 { -n } else { n })
            .sum();
        return sum.try_normalize();
    }
    if f.points.len() < 2 {
        return None;
    }
    let c = f.points.iter().sum::<DVec3>() / f.points.len() as f64;
    let mut cov = DMat3::ZERO;
    for &p in &f.points {
        let d = p - c;
        cov += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
    }
    let (vals, vecs) = symmetric_eigen(cov);
    if vals[2].is_nan() || vals[2] <= 0.0 {
        return None;
    }
    if vals[1] > 1e-4 * vals[2] {
        return Some(vecs[0]);
    }
    // Collinear: the vertical plane through the line.
    DVec3::Z.cross(vecs[2]).try_normalize()
}

/// How far `p` can go along `dir` before it leaves the box `b` (0 when it
/// is outside).
fn exit_distance(b: &Aabb, p: DVec3, dir: DVec3) -> f64 {
    let mut t = f64::INFINITY;
    for a in 0..3 {
        if dir[a] > 0.0 {
            t = t.min((b.max[a] - p[a]) / dir[a]);
        } else if dir[a] < 0.0 {
            t = t.min((b.min[a] - p[a]) / dir[a]);
        }
    }
    t.max(0.0)
}

/// Fits every fault named by fault points or fault traces (but for traces
/// that `on_surface` says lie on an interpreted fault surface) on `grid` (the series' grid
/// over the box `b`, local frame): the surfaces, and a note for each
/// fault that could not be fitted.
pub fn fault_surfaces(
    data: &GeoData,
    frame: &LocalFrame,
    (grid, b): (&Grid, &Aabb),
    terrain: Option<&Terrain>,
    on_surface: &dyn Fn(&[DVec3]) -> bool,
    step: f64,
    weights: Weights,
) -> (Vec<FaultSurface>, Vec<String>) {
    let mut surfaces = Vec::new();
    let mut notes = Vec::new();
    for f in fault_data(data, frame, on_surface) {
        let Some(n0) = reference_normal(&f) else {
            notes.push(format!(
                "fault {}: {} point(s) and no orientation do not define a surface",
                f.name,
                f.points.len()
            ));
            continue;
        };
        let values: Vec<ValueConstraint> = f
            .points
            .iter()
            .map(|&position| ValueConstraint {
                position,
                horizon: 0,
                weight: 1.0,
            })
            .collect();
        let centroid = f.points.iter().sum::<DVec3>() / f.points.len() as f64;
        let mut gradients: Vec<GradientConstraint> = f
            .orientations
            .iter()
            .map(|&(position, n)| GradientConstraint {
                position,
                younging: if n.dot(n0) < 0.0 { -n } else { n },
                weight: 1.0,
            })
            .collect();
        if gradients.is_empty() {
            gradients.push(GradientConstraint {
                position: centroid,
                younging: n0,
                weight: 1.0,
            });
        }
        let solved = field::solve(grid.clone(), 1, &values, &gradients, weights, &|_, _| false);
        let field = match solved {
            Ok(x) => x,
            Err(e) => {
                notes.push(format!("fault {}: {e}", f.name));
                continue;
            }
        };
        // The extent: a rectangle in the reference plane (strike, down dip).
        let strike = DVec3::Z.cross(n0).try_normalize().unwrap_or(DVec3::X);
        let dip = n0.cross(strike);
        let dip = if dip.z > 0.0 { -dip } else { dip };
        let all: Vec<DVec3> = f
            .points
            .iter()
            .copied()
            .chain(f.orientations.iter().map(|o| o.0))
            .collect();
        let coords = |p: DVec3| ((p - centroid).dot(strike), (p - centroid).dot(dip));
        let (mut s_lo, mut s_hi, mut t_lo, mut t_hi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        let mut shallowest = centroid;
        for &p in &all {
            let (s, t) = coords(p);
            (s_lo, s_hi) = (s_lo.min(s), s_hi.max(s));
            if t < t_lo {
                shallowest = p;
            }
            (t_lo, t_hi) = (t_lo.min(t), t_hi.max(t));
        }
        let m = 0.5 * step;
        let t_mid = 0.5 * (t_lo + t_hi);
        let at = |s: f64, t: f64| centroid + strike * s + dip * t;
        let mut s_range = [s_lo - m, s_hi + m];
        if exit_distance(b, at(s_lo, t_mid), -strike) <= step {
            s_range[0] = f64::NEG_INFINITY;
        }
        if exit_distance(b, at(s_hi, t_mid), strike) <= step {
            s_range[1] = f64::INFINITY;
        }
        let mut t_range = [t_lo - m, (t_hi + m).max(t_lo + (s_hi - s_lo))];
        let below_ground = terrain
            .and_then(|g| g.elevation(shallowest.x, shallowest.y))
            .map_or(f64::INFINITY, |z| z - shallowest.z);
        if exit_distance(b, shallowest, -dip) <= step || below_ground <= step {
            t_range[0] = f64::NEG_INFINITY;
        }
        surfaces.push(FaultSurface {
            name: f.name,
            provenance: f.provenance,
            data: (f.points.len(), f.orientations.len()),
            sources: f.sources,
            origin: centroid,
            strike,
            dip,
            range: [s_range, t_range],
            // The level is anchored near 0 by least squares: shift it to
            // exactly 0 so that the sign of φ is the side.
            field: ScalarField {
                values: field.values.iter().map(|v| v - field.levels[0]).collect(),
                levels: vec![0.0],
                grid: field.grid,
            },
        });
    }
    (surfaces, notes)
}

/// One fault's generated pairs and the observed fault sites it adopted.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct FaultReport {
    /// The fault.
    pub name: String,
    /// Fault points and orientations fitted.
    pub points: usize,
    /// Orientations fitted.
    pub orientations: usize,
    /// Pairs generated along its surface.
    pub pairs: usize,
}

/// Site pairs along every fault surface, at lattice crossings `step`
/// apart, within the fault's extent, δ from it (`delta(distance to the
/// nearest observed site of the fault)`), both sides undetermined; none
/// where `inside(site, δ)` is false (outside the box, above the ground)
/// or within `exclusion` of an observed site of the fault. The observed
/// fault-point sites of each fault take its provenance and the side its
/// field gives them, so that they and the generated sites make one fault.
pub(crate) fn fault_pairs(
    surfaces: &[FaultSurface],
    sites: &mut [Site],
    ctx: (&LocalFrame, &Aabb, FormationId),
    spacing: (f64, f64),
    delta: &dyn Fn(f64) -> f64,
    inside: &dyn Fn(DVec3, f64) -> bool,
) -> (Vec<Site>, Vec<FaultReport>) {
    let (frame, b, undetermined) = ctx;
    let (step, exclusion) = spacing;
    let mut out = Vec::new();
    let mut reports = Vec::new();
    for f in surfaces {
        let own: std::collections::HashSet<&Provenance> = f.sources.iter().collect();
        let mut observed = Vec::new();
        for s in sites.iter_mut() {
            if s.rule != Rule::Fault || !own.contains(&s.observation) {
                continue;
            }
            let q = frame.to_local(s.position);
            if s.side.is_some() {
                s.side = Some(if f.field.value(q) > 0.0 {
                    Side::Plus
                } else {
                    Side::Minus
                });
            }
            s.observation = f.provenance.clone();
            observed.push(GeomWithData::new(q.to_array(), ()));
        }
        let tree: RTree<GeomWithData<[f64; 3], ()>> = RTree::bulk_load(observed);
        let mut pairs = 0;
        for hp in super::sample::horizon_points(&f.field, b, step) {
            let p = hp.position;
            if !f.reaches(p) {
                continue;
            }
            let d_obs = tree
                .nearest_neighbor(&p.to_array())
                .map_or(f64::INFINITY, |n| {
                    (DVec3::from_array(*n.geom()) - p).length()
                });
            if d_obs < exclusion {
                continue;
            }
            let d = delta(d_obs);
            let (plus, minus) = (p + hp.younging * d, p - hp.younging * d);
            if !inside(plus, d) || !inside(minus, d) {
                continue;
            }
            pairs += 1;
            for (q, side) in [(plus, Side::Plus), (minus, Side::Minus)] {
                out.push(Site {
                    position: frame.to_world(q),
                    formation: undetermined,
                    rule: Rule::Fault,
                    observation: f.provenance.clone(),
                    side: Some(side),
                });
            }
        }
        reports.push(FaultReport {
            name: f.name.clone(),
            points: f.data.0,
            orientations: f.data.1,
            pairs,
        });
    }
    (out, reports)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{Attitude, Orientation, PointObservation, Polarity};
    use crate::discretize::interpolate::field::GridSpec;

    /// A fault plane x = 0.3 z + 500 dipping east (local frame), seen at
    /// nine points on a 600 m square patch and one orientation.
    #[test]
    fn a_fault_from_points_is_its_plane_within_its_data() {
        let mut d = GeoData::default();
        let n = DVec3::new(1.0, 0.0, -0.3).normalize();
        let on = |y: f64, z: f64| DVec3::new(0.3 * z + 500.0, y, z);
        for (i, (y, z)) in [-300.0, 0.0, 300.0]
            .iter()
            .flat_map(|&y| [-900.0, -600.0, -300.0].map(move |z| (y, z)))
            .enumerate()
        {
            d.points.push(PointObservation {
                position: on(y, z),
                kind: PointKind::Fault("F".into()),
                provenance: Provenance::line("f.csv", i as u64 + 2),
            });
        }
        d.orientations.push(Orientation {
            position: on(0.0, -600.0),
            attitude: Attitude {
                normal: -n,
                polarity: Polarity::Normal,
            },
            target: OrientationTarget::Fault("F".into()),
            provenance: Provenance::line("o.csv", 2),
        });
        let frame = LocalFrame {
            origin: DVec3::ZERO,
        };
        let b = Aabb {
            min: DVec3::new(-1000.0, -1000.0, -1500.0),
            max: DVec3::new(1500.0, 1000.0, 0.0),
        };
        let grid = Grid::covering(
            &b,
            GridSpec {
                spacing: 100.0,
                max_nodes: 20_000,
            },
        );
        let (s, notes) = fault_surfaces(
            &d,
            &frame,
            (&grid, &b),
            None,
            &|_| false,
            200.0,
            Weights::default(),
        );
        assert!(notes.is_empty(), "{notes:?}");
        let f = &s[0];
        assert_eq!(f.data, (9, 1));
        assert_eq!(f.provenance.object.as_deref(), Some("F"));
        // On the plane within the data φ ≈ 0; either side, opposite signs.
        let p = on(150.0, -450.0);
        let g = f.field.gradient(p);
        assert!(
            f.field.value(p).abs() < 1.0 * g.length(),
            "{}",
            f.field.value(p)
        );
        assert!(g.normalize().dot(n).abs() > 0.99, "{g}");
        assert!(f.crosses(p - n * 50.0, p + n * 50.0));
        assert!(f.within(p + n * 20.0, 50.0) && !f.within(p + n * 80.0, 50.0));
        // The extent: the data (y within ±300, z within −900..−300) and
        // half a step (100 m in the plane, 95.8 m in z) more. Beyond, the
        // plane is not the fault. (The data are 600 m long and 626 m deep:
        // no extra depth; no end within a step of the box.)
        assert!(f.reaches(on(390.0, -600.0)) && f.reaches(on(-390.0, -600.0)));
        assert!(!f.reaches(on(420.0, -600.0)) && !f.reaches(on(-420.0, -600.0)));
        assert!(!f.crosses(on(700.0, -600.0) - n * 50.0, on(700.0, -600.0) + n * 50.0));
        assert!(f.reaches(on(0.0, -990.0)) && !f.reaches(on(0.0, -1000.0)));
        assert!(f.reaches(on(0.0, -210.0)) && !f.reaches(on(0.0, -200.0)));
    }
}
