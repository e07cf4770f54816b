//! The outside of the model box is the `exterior` formation (§3.1: "a
//! particular formation which represents the exterior of the concerned
//! zone"): sites on a regular lattice over the six faces of the box, so
//! that every Voronoi cell of a datum is bounded and the model stops at
//! the box.
//!
//! ```
//! use terrane::data::ModelExtent;
//! use terrane::geom::Aabb;
//! use terrane::discretize::exterior::box_lattice;
//! use glam::DVec3;
//! let b = Aabb { min: DVec3::ZERO, max: DVec3::new(2.0, 1.0, 1.0) };
//! // 3 × 2 × 2 lattice nodes, all of them on the surface.
//! assert_eq!(box_lattice(&b, 1.0).len(), 12);
//! ```

use glam::DVec3;

use super::{Ctx, DiscretizeError, FixedElement, Rule, Site};
use crate::data::{ModelExtent, Provenance};
use crate::geom::Aabb;

/// Parameters of the box rule.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Config {
    /// Lattice spacing on the faces; `None` takes 1/20 of the box's
    /// largest side.
    pub step: Option<f64>,
}

/// The lattice nodes on the surface of `b`, no face more than `step`
/// between nodes, each node once (edges and corners are shared).
pub fn box_lattice(b: &Aabb, step: f64) -> Vec<DVec3> {
    let size = b.size();
    let n = |s: f64| ((s / step).ceil() as usize).max(1);
    let (nx, ny, nz) = (n(size.x), n(size.y), n(size.z));
    let at = |lo: f64, s: f64, k: usize, i: usize| {
        if i == k {
            lo + s
        } else {
            lo + s * i as f64 / k as f64
        }
    };
    let mut out = Vec::new();
    for i in 0..=nx {
        for j in 0..=ny {
            for k in 0..=nz {
                let surface = i == 0 || i == nx || j == 0 || j == ny || k == 0 || k == nz;
                if surface {
                    out.push(DVec3::new(
                        at(b.min.x, size.x, nx, i),
                        at(b.min.y, size.y, ny, j),
                        at(b.min.z, size.z, nz, k),
                    ));
                }
            }
        }
    }
    out
}

/// The exterior sites of the model box.
pub(crate) fn element(ctx: &Ctx, e: &ModelExtent) -> Result<FixedElement, DiscretizeError> {
    let step = ctx
        .cfg
        .box_exterior
        .step
        .unwrap_or(e.bounds.size().max_element() / 20.0);
    super::check_positive(Some(step), "exterior_step", "[discretize]")?;
    let provenance = Provenance {
        file: "(model box)".into(),
        line: None,
        object: None,
        source: None,
    };
    let sites = box_lattice(&e.bounds, step)
        .into_iter()
        .map(|position| Site {
            position,
            formation: ctx.exterior,
            rule: Rule::Exterior,
            observation: provenance.clone(),
            side: None,
        })
        .collect();
    Ok(FixedElement {
        name: "model box".into(),
        provenance,
        sites,
        links: vec![],
    })
}
