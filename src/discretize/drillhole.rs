//! Rule (a): drill holes (Fig. 2a of Courrioux et al. 2001).
//!
//! Consecutive intervals of one formation are merged into a *run*. Inside
//! each run `[from, to]` sites are placed along the desurveyed path (minimum
//! curvature, [`crate::data::DrillHole::position_at`]) at measured depths
//! `from + δ ..= to − δ`, equally spaced no more than the step apart, so
//! that at each contact between two runs the hole carries a pair of sites,
//! one on each side, 2δ apart. A run no thicker than 2δ gets one site at
//! its middle, and is reported as a thin unit when it lies between two
//! contacts (§5, the Yffiniac problem).
//!
//! ```
//! use terrane::data::{DrillHole, Formation, GeoData, Interval, Provenance};
//! use terrane::discretize::{discretize, Config};
//! use glam::DVec3;
//! let mut data = GeoData::default();
//! let a = data.formations.insert(Formation::new("A")).unwrap();
//! let b = data.formations.insert(Formation::new("B")).unwrap();
//! let iv = |from, to, formation| Interval { from, to, formation, provenance: Provenance::line("i.csv", 2) };
//! data.drill_holes.push(DrillHole {
//!     id: "H1".into(), collar: DVec3::new(0.0, 0.0, 100.0), survey: vec![],
//!     intervals: vec![iv(0.0, 10.0, a), iv(10.0, 30.0, b)],
//!     provenance: Provenance::line("c.csv", 2),
//! });
//! let cfg = Config { step: Some(5.0), delta: Some(1.0), exterior: false, ..Config::default() };
//! let d = discretize(&data, &cfg).unwrap();
//! let z: Vec<f64> = d.sites.iter().map(|s| s.position.z).collect();
//! assert_eq!(z, vec![99.0, 95.0, 91.0, 89.0, 84.5, 80.0, 75.5, 71.0]);
//! ```

use super::chain::{pieces, Chain};
use super::{Ctx, DiscretizeError, Element, Link, Rule, Sampling, Site, ThinUnit, Token};
use crate::data::{DrillHole, FormationId, Provenance};

/// Parameters of the drill-hole rule.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Config {
    /// Skip holes entirely (when they are already honoured by other data).
    pub skip: bool,
}

/// A run of touching intervals of one formation.
#[derive(Clone, Debug, PartialEq)]
struct Run {
    from: f64,
    to: f64,
    formation: FormationId,
    provenance: Provenance,
}

pub(crate) struct HoleElement {
    hole: DrillHole,
    runs: Vec<Run>,
    /// Run of each sample of the chain.
    run_of: Vec<usize>,
    chain: Chain,
    sampling: Sampling,
}

impl HoleElement {
    fn rebuild_runs(&mut self) {
        // A refinement only inserts midpoints inside a run: the run of a new
        // sample is the run of its neighbours.
        let mut run_of = Vec::with_capacity(self.chain.t.len());
        for &t in &self.chain.t {
            let r = self
                .runs
                .iter()
                .position(|r| t >= r.from && t <= r.to)
                .unwrap_or(0);
            run_of.push(r);
        }
        self.run_of = run_of;
    }
}

impl Element for HoleElement {
    fn emit(&self, _ctx: &Ctx) -> (Vec<Site>, Vec<Link>) {
        let sites: Vec<Site> = self
            .chain
            .t
            .iter()
            .zip(&self.run_of)
            .map(|(&t, &r)| Site {
                position: self.hole.position_at(t),
                formation: self.runs[r].formation,
                rule: Rule::DrillHole,
                observation: self.runs[r].provenance.clone(),
                side: None,
            })
            .collect();
        let links = (1..sites.len())
            .map(|i| Link {
                a: i - 1,
                b: i,
                token: Token::Segment(i - 1),
                across: self.run_of[i - 1] != self.run_of[i],
                alt: None,
            })
            .collect();
        (sites, links)
    }

    fn refine(&mut self, _ctx: &Ctx, failing: &[Token]) -> bool {
        let changed = self.chain.refine(failing);
        if changed {
            self.rebuild_runs();
        }
        changed
    }

    fn adaptive(&self) -> bool {
        self.sampling.adaptive
    }

    fn label(&self) -> (String, Provenance) {
        (
            format!("hole {}", self.hole.id),
            self.hole.provenance.clone(),
        )
    }
}

/// Elements of every drill hole; thin runs go to `thin`.
pub(crate) fn elements(
    ctx: &Ctx,
    out: &mut Vec<Box<dyn Element>>,
    thin: &mut Vec<ThinUnit>,
) -> Result<(), DiscretizeError> {
    if ctx.cfg.drillhole.skip {
        return Ok(());
    }
    for h in &ctx.data.drill_holes {
        if !h.collar.is_finite() {
            return Err(DiscretizeError::NotFinite {
                provenance: h.provenance.clone(),
                field: "collar",
            });
        }
        let sampling = ctx.sampling(&h.provenance, 0.0)?;
        let mut runs: Vec<Run> = Vec::new();
        for iv in &h.intervals {
            ctx.check_formation(iv.formation, &iv.provenance)?;
            if !(iv.from.is_finite() && iv.to.is_finite()) {
                return Err(DiscretizeError::NotFinite {
                    provenance: iv.provenance.clone(),
                    field: "from/to",
                });
            }
            match runs.last_mut() {
                Some(r) if r.formation == iv.formation && r.to == iv.from => r.to = iv.to,
                _ => runs.push(Run {
                    from: iv.from,
                    to: iv.to,
                    formation: iv.formation,
                    provenance: iv.provenance.clone(),
                }),
            }
        }
        if runs.is_empty() {
            continue;
        }
        let d = sampling.delta;
        let mut t = Vec::new();
        let mut run_of = Vec::new();
        let mut splittable = Vec::new();
        for (k, r) in runs.iter().enumerate() {
            let touches = |o: Option<&Run>, at: f64| {
                o.is_some_and(|o| o.formation != r.formation && (o.to == at || o.from == at))
            };
            let top = k > 0 && touches(runs.get(k - 1), r.from);
            let base = touches(runs.get(k + 1), r.to);
            let samples = if r.to - r.from > 2.0 * d {
                pieces(r.from + d, r.to - d, sampling.step)
            } else {
                if top && base && r.to - r.from < 2.0 * d {
                    thin.push(ThinUnit {
                        formation: r.formation,
                        thickness: r.to - r.from,
                        delta: d,
                        first: r.provenance.clone(),
                        second: r.provenance.clone(),
                    });
                }
                vec![(r.from + r.to) * 0.5]
            };
            if !t.is_empty() {
                splittable.push(false);
            }
            for (i, s) in samples.iter().enumerate() {
                if i > 0 {
                    splittable.push(true);
                }
                t.push(*s);
                run_of.push(k);
            }
        }
        let min_dt = sampling.min_spacing(ctx.cfg.max_refinements);
        let chain = Chain {
            t,
            splittable,
            min_dt,
        };
        out.push(Box::new(HoleElement {
            hole: h.clone(),
            runs,
            run_of,
            chain,
            sampling,
        }));
    }
    Ok(())
}
