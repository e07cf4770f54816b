//! Point observations.
//!
//! * A point inside a formation is one site ("each point is then assigned
//!   to its geological formation", §3.1).
//! * A point on a contact becomes a pair at ±δ along the local normal when
//!   one is known: a measured orientation of either formation (or of the
//!   series) within [`Config::orientation_radius`] (rule (d), Fig. 2d).
//!   Contact points with no such orientation are grouped per contact and
//!   source into clouds and given PCA normals ([`super::pointcloud`]); a
//!   group too small for that is reported and skipped, never guessed.
//! * Fault points are handled by [`super::fault`].
//!
//! ```
//! use terrane::data::{Attitude, Contact, Formation, GeoData, Orientation, OrientationTarget,
//!     PointKind, PointObservation, Polarity, Provenance};
//! use terrane::discretize::{discretize, Config, Rule};
//! use glam::DVec3;
//! let mut data = GeoData::default();
//! let a = data.formations.insert(Formation::new("A")).unwrap();
//! let b = data.formations.insert(Formation::new("B")).unwrap();
//! data.points.push(PointObservation {
//!     position: DVec3::ZERO,
//!     kind: PointKind::Contact(Contact::new(a, b).unwrap()),
//!     provenance: Provenance::line("p.csv", 2),
//! });
//! data.orientations.push(Orientation {
//!     position: DVec3::new(1.0, 0.0, 0.0),
//!     attitude: Attitude::from_dip_direction(0.0, 0.0, Polarity::Normal).unwrap(),
//!     target: OrientationTarget::Formation(a),
//!     provenance: Provenance::line("o.csv", 2),
//! });
//! let cfg = Config { step: Some(10.0), delta: Some(0.5), exterior: false, ..Config::default() };
//! let d = discretize(&data, &cfg).unwrap();
//! assert_eq!(d.sites[0].rule, Rule::Oriented);
//! assert_eq!((d.sites[0].position, d.sites[0].formation), (DVec3::new(0.0, 0.0, 0.5), a));
//! ```

use std::collections::BTreeMap;

use super::orientation::{describes, nearest, younging_toward};
use super::pointcloud::{self, Cloud};
use super::{Ctx, DiscretizeError, Element, FixedElement, PairSample, Rule, Side, Site, Skipped};
use crate::data::PointKind;

/// Parameters of the point rule.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Radius within which a measured orientation controls a contact
    /// point; `None` takes the point's step.
    pub orientation_radius: Option<f64>,
    /// Use measured orientations for contact points at all (else every
    /// contact point goes to the PCA cloud rule).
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

/// Elements of every inside and contact point.
pub(crate) fn elements(
    ctx: &Ctx,
    out: &mut Vec<Box<dyn Element>>,
    skipped: &mut Vec<Skipped>,
) -> Result<(), DiscretizeError> {
    let mut inside = Vec::new();
    let mut clouds: BTreeMap<(u32, u32, Option<u32>), Cloud> = BTreeMap::new();
    for p in &ctx.data.points {
        if !p.position.is_finite() {
            return Err(DiscretizeError::NotFinite {
                provenance: p.provenance.clone(),
                field: "position",
            });
        }
        match &p.kind {
            PointKind::Inside(f) => {
                ctx.check_formation(*f, &p.provenance)?;
                inside.push(Site {
                    position: p.position,
                    formation: *f,
                    rule: Rule::Point,
                    observation: p.provenance.clone(),
                    side: None,
                });
            }
            PointKind::Contact(c) => {
                ctx.check_formation(c.above, &p.provenance)?;
                ctx.check_formation(c.below, &p.provenance)?;
                let sampling = ctx.sampling(&p.provenance, 0.0)?;
                let radius = ctx.cfg.point.orientation_radius.unwrap_or(sampling.step);
                let o = if ctx.cfg.point.use_orientations {
                    nearest(&ctx.data.orientations, p.position, radius, |t| {
                        describes(t, c)
                    })
                } else {
                    None
                };
                match o {
                    Some(o) => {
                        let dir = younging_toward(o, c, true, ctx.formations);
                        let s = PairSample {
                            base: p.position,
                            dir,
                            delta: sampling.delta,
                        };
                        let site = |position, formation, side: Side| Site {
                            position,
                            formation,
                            rule: Rule::Oriented,
                            observation: p.provenance.clone(),
                            side: Some(side),
                        };
                        out.push(Box::new(FixedElement {
                            name: "contact point".into(),
                            provenance: p.provenance.clone(),
                            sites: vec![
                                site(s.plus(), c.above, Side::Plus),
                                site(s.minus(), c.below, Side::Minus),
                            ],
                            links: vec![[0, 1]],
                        }));
                    }
                    None => {
                        let key = (c.above.0, c.below.0, p.provenance.source.map(|s| s.0));
                        clouds
                            .entry(key)
                            .or_insert_with(|| Cloud {
                                contact: *c,
                                points: Vec::new(),
                            })
                            .points
                            .push(p);
                    }
                }
            }
            PointKind::Fault(_) => {}
        }
    }
    if !inside.is_empty() {
        out.push(Box::new(FixedElement {
            name: "points".into(),
            provenance: inside[0].observation.clone(),
            sites: inside,
            links: vec![],
        }));
    }
    let clouds: Vec<Cloud> = clouds.into_values().collect();
    pointcloud::elements(ctx, &clouds, out, skipped)
}
