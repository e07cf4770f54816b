//! Rules (b), (d) and (e): contact traces on maps and sections.
//!
//! Along each polyline, at the step (every vertex kept, each segment cut
//! into equal pieces no longer than the step), two sites are generated,
//! one on each side at distance δ from the contact, so that the pair is
//! 2δ apart (§3.1, Fig. 2b, 2e). δ is the trace's position uncertainty,
//! or a small fraction of the step for a precisely known contact. The
//! pair's direction is the normal of the measured plane where the dip is
//! known (per-vertex dips of the trace, else a measured orientation of
//! either formation within [`Config::orientation_radius`]; Fig. 2d);
//! otherwise the pair lies in the support, normal to the trace: horizontal
//! on a map, in the vertical plane of a section (§4.3: "these points are
//! generated within the section normal to the contact trace").
//!
//! The formation `above` is on the left looking along the polyline: on a
//! map seen from above, on a section seen with its start on the left
//! (the viewer looks along `(end − start) × z`).
//!
//! ```
//! use terrane::data::{Contact, Formation, GeoData, Provenance, Support, Trace, TraceKind};
//! use terrane::discretize::{discretize, Config};
//! use glam::{DVec2, DVec3};
//! let mut data = GeoData::default();
//! let a = data.formations.insert(Formation::new("A")).unwrap();
//! let b = data.formations.insert(Formation::new("B")).unwrap();
//! data.traces.push(Trace {
//!     name: "c".into(),
//!     kind: TraceKind::Contact(Contact::new(a, b).unwrap()),
//!     support: Support::Section { start: DVec2::ZERO, end: DVec2::X },
//!     polylines: vec![vec![DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0)]],
//!     dips: vec![],
//!     uncertainty: 0.5,
//!     provenance: Provenance::object("s.pl", "c", 1),
//! });
//! let cfg = Config { step: Some(5.0), exterior: false, ..Config::default() };
//! let d = discretize(&data, &cfg).unwrap();
//! // 3 samples (0, 5, 10), a pair each; A is above (z = +0.5).
//! assert_eq!(d.sites.len(), 6);
//! assert_eq!(d.sites[0].position, DVec3::new(0.0, 0.0, 0.5));
//! assert_eq!(d.sites[0].formation, a);
//! ```

use glam::DVec3;

use super::chain::{pieces, Chain};
use super::orientation::{describes, nearest, pair_direction, rank, trace_pole};
use super::{Ctx, DiscretizeError, Element, Link, PairSample, Rule, Sampling, Side, Site, Token};
use crate::data::{Contact, FormationId, OrientationTarget, Provenance, Support, Trace, TraceKind};

/// Parameters of the trace rules.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Radius within which a measured orientation controls a sample that
    /// has no per-vertex dip; `None` takes the trace's step.
    pub orientation_radius: Option<f64>,
    /// Use measured orientations at all (per-vertex dips always apply).
    pub use_orientations: bool,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            orientation_radius: None,
            use_orientations: true,
        }
    }
}

/// How "in the support, normal to the trace" is computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Plane {
    /// Horizontal, left of the trace seen from above.
    Map,
    /// In the vertical section plane; `toward_viewer = û × z`.
    Section { toward_viewer: DVec3 },
}

impl Plane {
    /// The support of a trace, checked.
    pub fn of(t: &Trace) -> Result<Plane, DiscretizeError> {
        match t.support {
            Support::Map => Ok(Plane::Map),
            Support::Section { start, end } => {
                let d = end - start;
                if !d.is_finite() || d.length() == 0.0 {
                    return Err(DiscretizeError::SectionDegenerate {
                        name: t.name.clone(),
                        provenance: t.provenance.clone(),
                        x: start.x,
                        y: start.y,
                    });
                }
                let u = DVec3::new(d.x, d.y, 0.0).normalize();
                Ok(Plane::Section {
                    toward_viewer: u.cross(DVec3::Z),
                })
            }
        }
    }

    /// The unit vector in the support, normal to `tangent`, on its left.
    pub fn left(&self, tangent: DVec3) -> DVec3 {
        match *self {
            Plane::Map => {
                let h = DVec3::new(tangent.x, tangent.y, 0.0);
                let l = DVec3::Z.cross(h);
                if l.length() > 0.0 {
                    l.normalize()
                } else {
                    // A vertical stretch of a map trace: any horizontal.
                    DVec3::X
                }
            }
            Plane::Section { toward_viewer: k } => {
                let d = tangent - k * tangent.dot(k);
                let l = k.cross(d);
                if l.length() > 0.0 {
                    l.normalize()
                } else {
                    DVec3::Z
                }
            }
        }
    }
}

/// One polyline of a trace, sampled.
pub(crate) struct TraceElement {
    pub name: String,
    pub provenance: Provenance,
    pub plus: FormationId,
    pub minus: FormationId,
    pub contact: Option<Contact>,
    pub fault: bool,
    pub vertices: Vec<DVec3>,
    pub cum: Vec<f64>,
    pub poles: Vec<Option<DVec3>>,
    pub plane: Plane,
    pub sampling: Sampling,
    pub radius: f64,
    pub use_orientations: bool,
    pub chain: Chain,
}

impl TraceElement {
    /// Builds the element of polyline `k` of trace `t`.
    pub fn new(
        ctx: &Ctx,
        t: &Trace,
        k: usize,
        plus: FormationId,
        minus: FormationId,
    ) -> Result<TraceElement, DiscretizeError> {
        let plane = Plane::of(t)?;
        let line = &t.polylines[k];
        let dips = t.dips.get(k);
        let mut vertices: Vec<DVec3> = Vec::new();
        let mut poles = Vec::new();
        for (i, &v) in line.iter().enumerate() {
            if !v.is_finite() {
                return Err(DiscretizeError::NotFinite {
                    provenance: t.provenance.clone(),
                    field: "vertex",
                });
            }
            let pole = dips
                .and_then(|d| d.get(i).copied().flatten())
                .map(|d| trace_pole(&d));
            if vertices.last() == Some(&v) {
                // A repeated vertex makes a zero-length segment with no
                // direction; keep the first one's dip.
                continue;
            }
            vertices.push(v);
            poles.push(pole);
        }
        if vertices.len() < 2 {
            return Err(DiscretizeError::TraceTooShort {
                name: t.name.clone(),
                provenance: t.provenance.clone(),
                polyline: k,
                vertices: vertices.len(),
            });
        }
        let sampling = ctx.sampling(&t.provenance, t.uncertainty)?;
        let mut cum = vec![0.0];
        for w in vertices.windows(2) {
            let l = cum.last().copied().unwrap_or(0.0) + (w[1] - w[0]).length();
            cum.push(l);
        }
        let mut ts = Vec::new();
        for w in cum.windows(2) {
            let p = pieces(w[0], w[1], sampling.step);
            if !ts.is_empty() {
                ts.pop();
            }
            ts.extend(p);
        }
        let min_dt = sampling.min_spacing(ctx.cfg.max_refinements);
        let (contact, fault) = match t.kind {
            TraceKind::Contact(c) => (Some(c), false),
            TraceKind::Fault => (None, true),
        };
        Ok(TraceElement {
            name: t.name.clone(),
            provenance: t.provenance.clone(),
            plus,
            minus,
            contact,
            fault,
            vertices,
            cum,
            poles,
            plane,
            sampling,
            radius: ctx.cfg.trace.orientation_radius.unwrap_or(sampling.step),
            use_orientations: ctx.cfg.trace.use_orientations,
            chain: Chain::new(ts, min_dt),
        })
    }

    /// The pair at arc length `t`, and the rule that placed it.
    pub fn eval(&self, ctx: &Ctx, t: f64) -> (PairSample, Rule) {
        let n = self.vertices.len();
        let j = match self.cum.iter().rposition(|&c| c <= t) {
            Some(j) => j.min(n - 2),
            None => 0,
        };
        let seg = self.vertices[j + 1] - self.vertices[j];
        let len = self.cum[j + 1] - self.cum[j];
        let f = ((t - self.cum[j]) / len).clamp(0.0, 1.0);
        let at_vertex = if f == 0.0 {
            Some(j)
        } else if f == 1.0 {
            Some(j + 1)
        } else {
            None
        };
        let base = match at_vertex {
            Some(v) => self.vertices[v],
            None => self.vertices[j] + seg * f,
        };
        // At an interior vertex the offset follows the bisector, so the
        // pairs of two segments meeting at a corner do not cross.
        let tangent = match at_vertex {
            Some(v) if v > 0 && v + 1 < n => {
                let a = (self.vertices[v] - self.vertices[v - 1]).normalize();
                let b = (self.vertices[v + 1] - self.vertices[v]).normalize();
                let s = a + b;
                if s.length() > 1e-9 {
                    s.normalize()
                } else {
                    b
                }
            }
            _ => seg / len,
        };
        let left = self.plane.left(tangent);
        let pole = match at_vertex {
            Some(v) => self.poles[v],
            None => match (self.poles[j], self.poles[j + 1]) {
                (Some(a), Some(b)) => {
                    let b = if a.dot(b) < 0.0 { -b } else { b };
                    Some((a * (1.0 - f) + b * f).normalize())
                }
                (a, b) => a.or(b),
            },
        };
        let pole = pole.or_else(|| {
            if !self.use_orientations {
                return None;
            }
            let name = &self.name;
            let contact = self.contact;
            nearest(
                &ctx.data.orientations,
                base,
                self.radius,
                |tg| match contact {
                    Some(c) => describes(tg, &c),
                    None => matches!(tg, OrientationTarget::Fault(f) if f == name),
                },
            )
            .map(|o| o.attitude.younging())
        });
        let base_rule = if self.fault { Rule::Fault } else { Rule::Trace };
        let (dir, rule) = match pole {
            Some(p) => {
                let younger_plus =
                    rank(ctx.formations, self.plus) <= rank(ctx.formations, self.minus);
                let young = if younger_plus { p } else { -p };
                let r = if self.fault {
                    Rule::Fault
                } else {
                    Rule::Oriented
                };
                (pair_direction(p, Some(left), young), r)
            }
            None => (left, base_rule),
        };
        (
            PairSample {
                base,
                dir,
                delta: self.sampling.delta,
            },
            rule,
        )
    }
}

impl Element for TraceElement {
    fn emit(&self, ctx: &Ctx) -> (Vec<Site>, Vec<Link>) {
        let mut sites = Vec::with_capacity(self.chain.t.len() * 2);
        let mut links = Vec::with_capacity(self.chain.t.len() * 3);
        for (i, &t) in self.chain.t.iter().enumerate() {
            let (p, rule) = self.eval(ctx, t);
            sites.push(Site {
                position: p.plus(),
                formation: self.plus,
                rule,
                observation: self.provenance.clone(),
                side: Some(Side::Plus),
            });
            sites.push(Site {
                position: p.minus(),
                formation: self.minus,
                rule,
                observation: self.provenance.clone(),
                side: Some(Side::Minus),
            });
            links.push(Link {
                a: 2 * i,
                b: 2 * i + 1,
                token: Token::Sample(i),
                across: true,
                alt: None,
            });
            if i > 0 {
                for s in 0..2 {
                    links.push(Link {
                        a: 2 * (i - 1) + s,
                        b: 2 * i + s,
                        token: Token::Segment(i - 1),
                        across: false,
                        alt: None,
                    });
                }
            }
        }
        (sites, links)
    }

    fn refine(&mut self, _ctx: &Ctx, failing: &[Token]) -> bool {
        self.chain.refine(failing)
    }

    fn adaptive(&self) -> bool {
        self.sampling.adaptive
    }

    fn label(&self) -> (String, Provenance) {
        (self.name.clone(), self.provenance.clone())
    }
}

/// Elements of every contact trace (fault traces are in [`super::fault`]).
pub(crate) fn elements(ctx: &Ctx, out: &mut Vec<Box<dyn Element>>) -> Result<(), DiscretizeError> {
    for t in &ctx.data.traces {
        let TraceKind::Contact(c) = t.kind else {
            continue;
        };
        ctx.check_formation(c.above, &t.provenance)?;
        ctx.check_formation(c.below, &t.provenance)?;
        check_lines(t)?;
        for k in 0..t.polylines.len() {
            out.push(Box::new(TraceElement::new(ctx, t, k, c.above, c.below)?));
        }
    }
    Ok(())
}

/// A trace with no polyline at all is as short as one with a single vertex.
pub(crate) fn check_lines(t: &Trace) -> Result<(), DiscretizeError> {
    Plane::of(t)?;
    if t.polylines.is_empty() {
        return Err(DiscretizeError::TraceTooShort {
            name: t.name.clone(),
            provenance: t.provenance.clone(),
            polyline: 0,
            vertices: 0,
        });
    }
    Ok(())
}
