//! The map surface: a geological map draped on a DEM.
//!
//! "When a surface is at the boundary of the model (geological map), a
//! particular formation which represents the exterior of the concerned
//! zone needs to be introduced" (§3.1). The topography is sampled like an
//! interface (rule (c)): every sample gives an `exterior` site at δ above
//! the DEM and a site at δ below it in the formation the map shows there.
//!
//! The map is known through its contact traces (`support = "map"`): the
//! formation at a point is the side, `above` (left) or `below` (right), of
//! the nearest map contact trace in plan view — the 2D Voronoi partition of
//! the traces, which is what the paper's method would itself give on the
//! map. Where the project has no map contact trace, only the exterior
//! sites are made, and the report says so.
//!
//! ```
//! use terrane::discretize::map::MapColouring;
//! use terrane::data::FormationId;
//! use glam::DVec3;
//! // A N–S trace along x = 0: A on the left (west), B on the right.
//! let m = MapColouring::new(vec![(vec![DVec3::ZERO, DVec3::new(0.0, 10.0, 0.0)], FormationId(0), FormationId(1))]);
//! assert_eq!(m.formation_at(-3.0, 5.0), Some(FormationId(0)));
//! assert_eq!(m.formation_at(2.0, 12.0), Some(FormationId(1)));
//! ```

use glam::{DVec2, DVec3};
use std::sync::Arc;

use super::surface::{Minus, SurfaceElement};
use super::{Ctx, DiscretizeError, Element, Rule, Skipped};
use crate::data::{FormationId, Support, SurfaceKind, TraceKind};

/// Parameters of the map rule.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Colour the ground below the DEM from the map traces.
    pub colour_from_traces: bool,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            colour_from_traces: true,
        }
    }
}

/// The formation a geological map shows at a point, from its contact
/// traces (nearest trace in plan view, side by its pseudo-normal).
#[derive(Clone, Debug, PartialEq)]
pub struct MapColouring {
    lines: Vec<(Vec<DVec2>, FormationId, FormationId)>,
}

fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

impl MapColouring {
    /// From polylines with their left (`above`) and right (`below`)
    /// formations; polylines with fewer than two distinct vertices are
    /// ignored.
    pub fn new(lines: Vec<(Vec<DVec3>, FormationId, FormationId)>) -> MapColouring {
        let lines = lines
            .into_iter()
            .filter_map(|(l, a, b)| {
                let mut v: Vec<DVec2> = Vec::new();
                for p in l {
                    let q = p.truncate();
                    if v.last() != Some(&q) {
                        v.push(q);
                    }
                }
                (v.len() >= 2).then_some((v, a, b))
            })
            .collect();
        MapColouring { lines }
    }

    /// True when no trace colours the map.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// The formation at (x, y): the side of the nearest trace. At a shared
    /// vertex the side is taken against the mean of the two segments' left
    /// normals, so that points near a convex or reflex corner are coloured
    /// consistently.
    pub fn formation_at(&self, x: f64, y: f64) -> Option<FormationId> {
        let q = DVec2::new(x, y);
        let mut best: Option<(f64, usize, usize, f64)> = None;
        for (li, (v, _, _)) in self.lines.iter().enumerate() {
            for s in 0..v.len() - 1 {
                let (a, b) = (v[s], v[s + 1]);
                let ab = b - a;
                let f = ((q - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                let d = (a + ab * f - q).length_squared();
                if best.is_none_or(|(bd, ..)| d < bd) {
                    best = Some((d, li, s, f));
                }
            }
        }
        let (_, li, s, f) = best?;
        let (v, above, below) = &self.lines[li];
        let left = |k: usize| {
            let d = (v[k + 1] - v[k]).normalize();
            DVec2::new(-d.y, d.x)
        };
        let side = if f == 0.0 && s > 0 {
            (q - v[s]).dot(left(s - 1) + left(s))
        } else if f == 1.0 && s + 2 < v.len() {
            (q - v[s + 1]).dot(left(s) + left(s + 1))
        } else {
            cross(v[s + 1] - v[s], q - v[s])
        };
        Some(if side >= 0.0 { *above } else { *below })
    }
}

/// Elements of the topography surfaces.
pub(crate) fn elements(
    ctx: &Ctx,
    out: &mut Vec<Box<dyn Element>>,
    skipped: &mut Vec<Skipped>,
) -> Result<(), DiscretizeError> {
    let lines = ctx
        .data
        .traces
        .iter()
        .filter(|t| t.support == Support::Map && ctx.cfg.map.colour_from_traces)
        .filter_map(|t| match t.kind {
            TraceKind::Contact(c) => Some((t, c)),
            TraceKind::Fault => None,
        })
        .flat_map(|(t, c)| {
            t.polylines
                .iter()
                .map(move |l| (l.clone(), c.above, c.below))
        })
        .collect();
    let colouring = Arc::new(MapColouring::new(lines));
    for s in &ctx.data.surfaces {
        if s.kind != SurfaceKind::Topography {
            continue;
        }
        if colouring.is_empty() {
            skipped.push(Skipped {
                observation: s.provenance.clone(),
                reason: "topography: no map contact trace tells which formation crops out, so only exterior sites were made above it; add contact traces with support = \"map\"".into(),
            });
        }
        out.push(Box::new(SurfaceElement::new(
            ctx,
            s,
            ctx.exterior,
            Minus::Map(colouring.clone()),
            Rule::Map,
        )?));
    }
    Ok(())
}
