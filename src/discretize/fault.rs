//! Faults, by the second method of §3.2 of Courrioux et al. (2001): "a
//! fault is modelled as a surface defined by a set of discrete points so
//! that it becomes an inherent part of the Voronoi diagram", and since
//! which formation lies on either side of a fault is generally unknown,
//! the sites around it take the *undetermined* colour; reconstruction later
//! reassigns them from their neighbours (maximum common surface).
//!
//! Fault traces and fault surfaces are sampled like contacts (rules (b)
//! and (c), with the fault's own orientations for rule (d)), both sides
//! undetermined. A fault point gives a pair along a measured orientation
//! of its fault within [`Config::orientation_radius`], else one site.
//!
//! ```
//! use terrane::data::{GeoData, PointKind, PointObservation, Provenance};
//! use terrane::discretize::{discretize, Config, Rule};
//! use glam::DVec3;
//! let mut data = GeoData::default();
//! data.points.push(PointObservation {
//!     position: DVec3::ZERO,
//!     kind: PointKind::Fault("F1".into()),
//!     provenance: Provenance::line("f.csv", 2),
//! });
//! let d = discretize(&data, &Config { exterior: false, ..Config::default() }).unwrap();
//! assert_eq!(d.sites[0].rule, Rule::Fault);
//! assert_eq!(d.formations.get(d.sites[0].formation).unwrap().name, "undetermined");
//! ```

use super::orientation::nearest;
use super::surface::{Minus, SurfaceElement};
use super::trace::{check_lines, TraceElement};
use super::{Ctx, DiscretizeError, Element, FixedElement, PairSample, Rule, Side, Site};
use crate::data::{OrientationTarget, PointKind, SurfaceKind, TraceKind};

/// Parameters of the fault rules.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Config {
    /// Radius within which a fault orientation turns a fault point into a
    /// pair; `None` takes the point's step.
    pub orientation_radius: Option<f64>,
}

/// Elements of every fault trace, fault surface and fault point.
pub(crate) fn elements(ctx: &Ctx, out: &mut Vec<Box<dyn Element>>) -> Result<(), DiscretizeError> {
    let u = ctx.undetermined;
    for t in &ctx.data.traces {
        if t.kind != TraceKind::Fault {
            continue;
        }
        check_lines(t)?;
        for k in 0..t.polylines.len() {
            out.push(Box::new(TraceElement::new(ctx, t, k, u, u)?));
        }
    }
    for s in &ctx.data.surfaces {
        if s.kind == SurfaceKind::Fault {
            out.push(Box::new(SurfaceElement::new(
                ctx,
                s,
                u,
                Minus::Fixed(u),
                Rule::Fault,
            )?));
        }
    }
    for p in &ctx.data.points {
        let PointKind::Fault(name) = &p.kind else {
            continue;
        };
        if !p.position.is_finite() {
            return Err(DiscretizeError::NotFinite {
                provenance: p.provenance.clone(),
                field: "position",
            });
        }
        let sampling = ctx.sampling(&p.provenance, 0.0)?;
        let radius = ctx.cfg.fault.orientation_radius.unwrap_or(sampling.step);
        let site = |position, side| Site {
            position,
            formation: u,
            rule: Rule::Fault,
            observation: p.provenance.clone(),
            side,
        };
        let o = nearest(
            &ctx.data.orientations,
            p.position,
            radius,
            |t| matches!(t, OrientationTarget::Fault(f) if f == name),
        );
        let (sites, links) = match o {
            Some(o) => {
                let s = PairSample {
                    base: p.position,
                    dir: o.attitude.normal,
                    delta: sampling.delta,
                };
                (
                    vec![
                        site(s.plus(), Some(Side::Plus)),
                        site(s.minus(), Some(Side::Minus)),
                    ],
                    vec![[0, 1]],
                )
            }
            None => (vec![site(p.position, None)], vec![]),
        };
        out.push(Box::new(FixedElement {
            name: format!("fault point {name}"),
            provenance: p.provenance.clone(),
            sites,
            links,
        }));
    }
    Ok(())
}
