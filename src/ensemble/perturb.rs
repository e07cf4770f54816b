//! One realisation of the data: every observation moved within its
//! stated uncertainty (rule (e) of Courrioux et al. 2001 gives each
//! source an `uncertainty`; the ensemble turns it into draws).
//!
//! What moves, and how (`e` is the observation's uncertainty: its
//! source's `uncertainty`, or a trace's own when larger):
//!
//! * **contact and fault points**: by `e` along the contact normal when
//!   it is known (the nearest orientation of one of the contact's
//!   formations, or of the same fault, among the 32 nearest
//!   orientations), else by an isotropic error of `e` per axis; points
//!   inside a formation and tangents: isotropic;
//! * **trace vertices**: by `e` along the trace's normal in its support:
//!   in the section plane across the polyline for section traces,
//!   horizontally across it for map traces (then draped again on the
//!   perturbed topography when the data hold one); per-vertex dips turn
//!   like orientations;
//! * **interpreted surfaces** (interfaces, faults, topography): each
//!   vertex by `e` along its area-weighted vertex normal;
//! * **drill holes**: each interval end below the first (the contacts
//!   down the hole) by `e` along the hole, kept in order (each end at
//!   least `1e-6` of the log's length past the previous one);
//! * **orientations**: the position isotropically, the pole by a von
//!   Mises–Fisher draw of the source's concentration `kappa` (default
//!   [`DEFAULT_KAPPA`]), polarity kept;
//! * **whole-trace shifts** (`shift` of a source, off unless set): all
//!   the traces of one section of a source move together horizontally
//!   across the section plane (with the plane itself), a map trace moves
//!   by a horizontal error of `shift` per axis, a surface along its mean
//!   normal;
//! * **densities**: a formation with `density` and `density_sd` gets a
//!   normal draw.
//!
//! Every observation takes its draws whether or not its uncertainty is
//! zero, so the stream of one realisation does not depend on which data
//! are exact.

use glam::{DVec2, DVec3};
use rstar::primitives::GeomWithData;
use rstar::RTree;

use super::draw::{Draws, ErrorShape};
use crate::data::{
    Attitude, FormationId, GeoData, OrientationTarget, PointKind, Provenance, Support, SurfaceKind,
    TraceDip, TriSurface,
};
use crate::terrain::Drape;

/// Concentration of an orientation's von Mises–Fisher error when its
/// source sets no `kappa`: κ = 200 is an RMS angle of √(2/κ) ≈ 5.7°
/// about the measured pole, the usual spread of compass readings on a
/// rough outcrop.
pub const DEFAULT_KAPPA: f64 = 200.0;

/// Which uncertainties a realisation draws.
///
/// ```
/// let p = terrane::ensemble::Perturbation::default();
/// assert!(p.positions && p.orientations && p.shifts && p.densities);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perturbation {
    /// Shape of the position errors.
    pub shape: ErrorShape,
    /// Move positions by their uncertainties.
    pub positions: bool,
    /// Turn orientations and trace dips by their concentrations.
    pub orientations: bool,
    /// Shift whole traces and surfaces of sources with a `shift`.
    pub shifts: bool,
    /// Draw densities of formations with a `density_sd`.
    pub densities: bool,
    /// Concentration of sources without a `kappa`.
    pub default_kappa: f64,
}

impl Default for Perturbation {
    fn default() -> Perturbation {
        Perturbation {
            shape: ErrorShape::Gaussian,
            positions: true,
            orientations: true,
            shifts: true,
            densities: true,
            default_kappa: DEFAULT_KAPPA,
        }
    }
}

/// The per-source parameters of one observation.
#[derive(Clone, Copy)]
struct Spread {
    e: f64,
    kappa: f64,
    shift: f64,
}

struct Perturber<'a> {
    data: &'a GeoData,
    p: &'a Perturbation,
    d: &'a mut Draws,
}

impl Perturber<'_> {
    fn spread(&self, prov: &Provenance, own: f64) -> Spread {
        let src = prov
            .source
            .and_then(|s| self.data.sources.get(s.0 as usize));
        let e = if self.p.positions {
            own.max(src.map_or(0.0, |s| s.uncertainty))
        } else {
            0.0
        };
        let kappa = if self.p.orientations {
            src.and_then(|s| s.kappa).unwrap_or(self.p.default_kappa)
        } else {
            f64::INFINITY
        };
        let shift = if self.p.shifts {
            src.and_then(|s| s.shift).unwrap_or(0.0)
        } else {
            0.0
        };
        Spread { e, kappa, shift }
    }

    fn along(&mut self, n: DVec3, e: f64) -> DVec3 {
        n * self.d.error(self.p.shape, e)
    }
}

/// What an orientation is the pole of, to find the normal of a contact
/// or fault point.
#[derive(Clone, Debug, PartialEq)]
enum Pole {
    Formation(u32),
    Fault(String),
}

type PoleTree = RTree<GeomWithData<[f64; 3], (Pole, DVec3)>>;

fn pole_tree(data: &GeoData) -> PoleTree {
    RTree::bulk_load(
        data.orientations
            .iter()
            .filter_map(|o| {
                let pole = match &o.target {
                    OrientationTarget::Formation(f) => Pole::Formation(f.0),
                    OrientationTarget::Fault(n) => Pole::Fault(n.clone()),
                    OrientationTarget::Series(_) => return None,
                };
                Some(GeomWithData::new(
                    o.position.to_array(),
                    (pole, o.attitude.normal),
                ))
            })
            .collect(),
    )
}

fn known_normal(tree: &PoleTree, at: DVec3, kind: &PointKind) -> Option<DVec3> {
    tree.nearest_neighbor_iter(&at.to_array())
        .take(32)
        .find(|c| match (&c.data.0, kind) {
            (Pole::Formation(f), PointKind::Contact(k)) => k.above.0 == *f || k.below.0 == *f,
            (Pole::Fault(a), PointKind::Fault(b)) => a == b,
            _ => false,
        })
        .map(|c| c.data.1)
}

/// Area-weighted vertex normals of a surface (zero for a vertex of no
/// triangle or of degenerate ones only).
fn vertex_normals(s: &TriSurface) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; s.vertices.len()];
    for t in &s.triangles {
        let [a, b, c] = t.map(|i| s.vertices[i as usize]);
        let w = (b - a).cross(c - a);
        for &i in t {
            n[i as usize] += w;
        }
    }
    n.iter().map(|v| v.normalize_or_zero()).collect()
}

fn dip_pole(d: &TraceDip) -> DVec3 {
    let (dip, az) = (d.dip.to_radians(), d.dip_direction.to_radians());
    DVec3::new(dip.sin() * az.sin(), dip.sin() * az.cos(), dip.cos())
}

fn pole_dip(n: DVec3) -> TraceDip {
    let n = if n.z < 0.0 { -n } else { n };
    let a = Attitude {
        normal: n,
        polarity: crate::data::Polarity::Normal,
    };
    TraceDip {
        dip: a.dip().clamp(0.0, 90.0),
        dip_direction: a.dip_direction(),
    }
}

/// The unit tangent of a polyline at vertex `i` (the mean direction of
/// its two segments).
fn tangent(line: &[DVec3], i: usize) -> DVec3 {
    let prev = line[i.saturating_sub(1)];
    let next = line[(i + 1).min(line.len() - 1)];
    (next - prev).normalize_or_zero()
}

/// One realisation of `data`, drawn from `draws` (see the module
/// docs of `ensemble::perturb`). The formation table, extent and sources are kept;
/// formation densities are drawn when asked.
///
/// ```
/// use glam::DVec3;
/// use terrane::data::{Contact, FormationId, GeoData, PointKind, PointObservation, Provenance, SourceId, SourceInfo};
/// use terrane::ensemble::{perturb, Draws, Perturbation};
/// let mut data = GeoData::default();
/// data.sources.push(SourceInfo {
///     path: "p.csv".into(), format: "gempy".into(), step: None, uncertainty: 5.0,
///     delta: None, adaptive: None, k: None, kappa: None, shift: None,
/// });
/// let mut prov = Provenance::line("p.csv", 2);
/// prov.source = Some(SourceId(0));
/// let c = Contact::new(FormationId(0), FormationId(1)).unwrap();
/// data.points.push(PointObservation { position: DVec3::ZERO, kind: PointKind::Contact(c), provenance: prov });
/// let a = perturb(&data, &Perturbation::default(), &mut Draws::new(1, 0));
/// let b = perturb(&data, &Perturbation::default(), &mut Draws::new(1, 0));
/// assert_eq!(a, b);
/// assert_ne!(a.points[0].position, DVec3::ZERO);
/// ```
pub fn perturb(data: &GeoData, p: &Perturbation, draws: &mut Draws) -> GeoData {
    let mut out = data.clone();
    let mut w = Perturber { data, p, d: draws };
    perturb_densities(&mut out, &mut w);
    perturb_surfaces(&mut out, &mut w);
    let tree = pole_tree(data);
    for pt in &mut out.points {
        let s = w.spread(&pt.provenance, 0.0);
        let delta = match known_normal(&tree, pt.position, &pt.kind) {
            Some(n) => w.along(n, s.e),
            None => w.d.error_vec(w.p.shape, s.e),
        };
        pt.position += delta;
    }
    for o in &mut out.orientations {
        let s = w.spread(&o.provenance, 0.0);
        o.position += w.d.error_vec(w.p.shape, s.e);
        let n = w.d.von_mises_fisher(o.attitude.normal, s.kappa);
        // Back to the upper hemisphere by the data model's own rule (a
        // pole drawn below the horizontal flips, and so does the
        // younging side); an exact pole is kept as given.
        if s.kappa.is_finite() {
            if let Ok(a) = Attitude::from_gradient_polarity(n, o.attitude.polarity) {
                o.attitude = a;
            }
        }
    }
    for t in &mut out.tangents {
        let s = w.spread(&t.provenance, 0.0);
        t.position += w.d.error_vec(w.p.shape, s.e);
    }
    for h in &mut out.drill_holes {
        let s = w.spread(&h.provenance, 0.0);
        let (Some(first), Some(last)) = (h.intervals.first(), h.intervals.last()) else {
            continue;
        };
        let gap = 1e-6 * (last.to - first.from).abs().max(1.0);
        let orig = h.intervals.clone();
        let mut floor = first.from;
        let n = h.intervals.len();
        for k in 0..n {
            // `from` of every interval but the first, `to` of every one
            // but the last: the contacts down the hole. A contact shared
            // by two intervals moves as one.
            if k > 0 {
                h.intervals[k].from = if orig[k].from == orig[k - 1].to {
                    h.intervals[k - 1].to
                } else {
                    (orig[k].from + w.d.error(w.p.shape, s.e)).max(floor)
                };
                floor = h.intervals[k].from;
            }
            let to = if k + 1 < n {
                orig[k].to + w.d.error(w.p.shape, s.e)
            } else {
                orig[k].to
            };
            h.intervals[k].to = if to > floor + gap || to == orig[k].to && to > floor {
                to
            } else {
                floor + gap
            };
            floor = h.intervals[k].to;
        }
    }
    perturb_traces(&mut out, &mut w);
    out
}

fn perturb_densities(out: &mut GeoData, w: &mut Perturber<'_>) {
    let draws: Vec<(FormationId, f64)> = out
        .formations
        .iter()
        .map(|(id, f)| {
            let z = w.d.normal();
            match (w.p.densities, f.density, f.density_sd) {
                // Truncated at a thousandth of the mean: a density stays
                // positive whatever the spread.
                (true, Some(rho), Some(sd)) => (id, (rho + z * sd).max(rho * 1e-3)),
                _ => (id, f.density.unwrap_or(0.0)),
            }
        })
        .collect();
    for (id, rho) in draws {
        if rho > 0.0 {
            // Ids come from the table itself and the value is positive.
            let _ = out.formations.set_density(id, rho);
        }
    }
}

fn perturb_surfaces(out: &mut GeoData, w: &mut Perturber<'_>) {
    for s in &mut out.surfaces {
        let sp = w.spread(&s.provenance, 0.0);
        let normals = vertex_normals(&s.mesh);
        let mean = normals.iter().copied().sum::<DVec3>().normalize_or_zero();
        let whole = mean * w.d.error(w.p.shape, sp.shift);
        for (v, n) in s.mesh.vertices.iter_mut().zip(&normals) {
            *v += w.along(*n, sp.e) + whole;
        }
    }
}

fn perturb_traces(out: &mut GeoData, w: &mut Perturber<'_>) {
    let topo = out
        .surfaces
        .iter()
        .find(|s| s.kind == SurfaceKind::Topography)
        .map(|s| s.mesh.clone());
    let drape = topo.as_ref().and_then(|m| Drape::new(m).ok());
    // One shift per section of a source: the traces drawn on it move
    // together.
    let mut section_shifts: Vec<(Option<u32>, [u64; 4], f64)> = Vec::new();
    for t in &mut out.traces {
        let sp = w.spread(&t.provenance, t.uncertainty);
        let source = t.provenance.source.map(|s| s.0);
        match &mut t.support {
            Support::Section { start, end } => {
                let u2 = (*end - *start).normalize_or_zero();
                let u = DVec3::new(u2.x, u2.y, 0.0);
                let across = DVec3::new(-u2.y, u2.x, 0.0);
                let key = [start.x, start.y, end.x, end.y].map(f64::to_bits);
                let shift = match section_shifts
                    .iter()
                    .find(|(s, k, _)| *s == source && *k == key)
                {
                    Some(&(_, _, v)) => v,
                    None => {
                        let v = w.d.error(w.p.shape, sp.shift);
                        section_shifts.push((source, key, v));
                        v
                    }
                };
                for line in &mut t.polylines {
                    let orig = line.clone();
                    for (i, v) in line.iter_mut().enumerate() {
                        let tg = tangent(&orig, i);
                        let t2 = DVec2::new(tg.dot(u), tg.z);
                        let n = (u * -t2.y + DVec3::Z * t2.x).normalize_or_zero();
                        *v += w.along(n, sp.e) + across * shift;
                    }
                }
                *start += across.truncate() * shift;
                *end += across.truncate() * shift;
            }
            Support::Map => {
                let shift = DVec3::new(
                    w.d.error(w.p.shape, sp.shift),
                    w.d.error(w.p.shape, sp.shift),
                    0.0,
                );
                for line in &mut t.polylines {
                    let orig = line.clone();
                    for (i, v) in line.iter_mut().enumerate() {
                        let tg = tangent(&orig, i);
                        let n = DVec3::new(-tg.y, tg.x, 0.0).normalize_or_zero();
                        let delta = if n == DVec3::ZERO {
                            let e = w.d.error_vec(w.p.shape, sp.e);
                            DVec3::new(e.x, e.y, 0.0)
                        } else {
                            w.along(n, sp.e)
                        };
                        *v += delta + shift;
                        if let Some(z) = drape.as_ref().and_then(|d| d.elevation(v.truncate())) {
                            v.z = z;
                        }
                    }
                }
            }
        }
        for dips in &mut t.dips {
            for d in dips.iter_mut().flatten() {
                let n = w.d.von_mises_fisher(dip_pole(d), sp.kappa);
                // An exact dip is kept as given, not round-tripped.
                if sp.kappa.is_finite() {
                    *d = pole_dip(n);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::{
        Contact, DrillHole, FormationId, Interval, SourceId, SourceInfo, Trace, TraceKind,
    };

    fn source(unc: f64, shift: Option<f64>) -> SourceInfo {
        SourceInfo {
            path: "s".into(),
            format: "gocad".into(),
            step: None,
            uncertainty: unc,
            delta: None,
            adaptive: None,
            k: None,
            kappa: None,
            shift,
        }
    }

    fn prov(src: u32) -> Provenance {
        let mut p = Provenance::line("s", 1);
        p.source = Some(SourceId(src));
        p
    }

    fn section_trace(y: f64, src: u32) -> Trace {
        Trace {
            name: "t".into(),
            kind: TraceKind::Contact(Contact::new(FormationId(0), FormationId(1)).unwrap()),
            support: Support::Section {
                start: DVec2::new(0.0, y),
                end: DVec2::new(100.0, y),
            },
            polylines: vec![vec![
                DVec3::new(0.0, y, -10.0),
                DVec3::new(50.0, y, -10.0),
                DVec3::new(100.0, y, -10.0),
            ]],
            dips: vec![vec![
                None,
                Some(TraceDip {
                    dip: 10.0,
                    dip_direction: 90.0,
                }),
                None,
            ]],
            uncertainty: 0.0,
            provenance: prov(src),
        }
    }

    #[test]
    fn section_traces_stay_in_their_plane_and_move_across_the_line() {
        let mut data = GeoData::default();
        data.sources.push(source(4.0, None));
        data.traces.push(section_trace(20.0, 0));
        let out = perturb(&data, &Perturbation::default(), &mut Draws::new(3, 1));
        let line = &out.traces[0].polylines[0];
        for (a, b) in line.iter().zip(&data.traces[0].polylines[0]) {
            // A horizontal trace moves vertically, in the plane y = 20.
            assert_eq!(a.y, 20.0);
            assert_eq!(a.x, b.x);
            assert_ne!(a.z, b.z);
        }
        let d = out.traces[0].dips[0][1].unwrap();
        assert!(d.dip != 10.0 && (0.0..=90.0).contains(&d.dip));
    }

    #[test]
    fn one_shift_per_section_moves_its_traces_and_its_plane_together() {
        let mut data = GeoData::default();
        data.sources.push(source(0.0, Some(300.0)));
        data.traces.push(section_trace(20.0, 0));
        data.traces.push(section_trace(20.0, 0));
        data.traces.push(section_trace(500.0, 0));
        let out = perturb(&data, &Perturbation::default(), &mut Draws::new(9, 2));
        let dy = |k: usize| out.traces[k].polylines[0][0].y - data.traces[k].polylines[0][0].y;
        assert_ne!(dy(0), 0.0);
        assert_eq!(dy(0), dy(1));
        assert_ne!(dy(0), dy(2));
        let Support::Section { start, .. } = out.traces[0].support else {
            unreachable!()
        };
        assert_eq!(start.y - 20.0, dy(0));
        // The shift is across the plane only: no vertical move (e = 0).
        assert_eq!(out.traces[0].polylines[0][0].z, -10.0);
    }

    #[test]
    fn drill_hole_contacts_move_along_the_hole_and_keep_their_order() {
        let mut data = GeoData::default();
        data.sources.push(source(30.0, None));
        let iv = |from, to, f| Interval {
            from,
            to,
            formation: FormationId(f),
            provenance: prov(0),
        };
        data.drill_holes.push(DrillHole {
            id: "h".into(),
            collar: DVec3::ZERO,
            survey: vec![],
            intervals: vec![iv(0.0, 10.0, 0), iv(10.0, 12.0, 1), iv(12.0, 100.0, 2)],
            provenance: prov(0),
        });
        for k in 0..50 {
            let out = perturb(&data, &Perturbation::default(), &mut Draws::new(1, k));
            let ivs = &out.drill_holes[0].intervals;
            assert_eq!(ivs[0].from, 0.0, "the top of the log is no contact");
            for w in ivs.windows(2) {
                assert!(w[0].from < w[0].to && w[0].to <= w[1].from);
            }
            assert!(ivs[2].from < ivs[2].to);
        }
    }

    #[test]
    fn exact_data_and_switched_off_draws_stay_put() {
        let mut data = GeoData::default();
        data.sources.push(source(0.0, None));
        data.traces.push(section_trace(20.0, 0));
        let p = Perturbation {
            orientations: false,
            ..Perturbation::default()
        };
        let out = perturb(&data, &p, &mut Draws::new(3, 1));
        assert_eq!(out, data);
    }
}
