//! Where a section lies: the command line's plane (`x=`, `y=`, `z=`,
//! `line:`, `polyline:`), resolved against the model box into a
//! [`SectionPlane`] and its planar [`Panel`]s.

use glam::DVec2;

use super::cut::{Panel, PanelFrame, Section};
use super::SectionError;
use crate::geom::Aabb;
use crate::query::ModelLocator;
use crate::topology::Model;

/// A section as written on the command line (`terrane section --plane`):
/// `x=VALUE` or `y=VALUE` (a vertical section at constant easting or
/// northing across the box), `z=VALUE` (a horizontal slice at an
/// elevation), `line:X1,Y1,X2,Y2` (a vertical section along a line in
/// plan) or `polyline:X1,Y1,X2,Y2,X3,Y3,…` (a vertical curtain along a
/// path of straight panels: a 2.5-D section).
///
/// ```
/// use terrane::section::SectionSpec;
/// assert_eq!("y=5410000".parse::<SectionSpec>().unwrap(), SectionSpec::Y(5_410_000.0));
/// assert!("w=3".parse::<SectionSpec>().is_err());
/// ```
#[derive(Clone, Debug, PartialEq)]
pub enum SectionSpec {
    /// Vertical, constant easting.
    X(f64),
    /// Vertical, constant northing.
    Y(f64),
    /// Horizontal, at an elevation.
    Z(f64),
    /// Vertical, along `[x1, y1, x2, y2]`.
    Line([f64; 4]),
    /// Vertical, along a path of at least two points (x, y).
    Polyline(Vec<[f64; 2]>),
}

const FORMS: &str = "x=VALUE | y=VALUE | z=VALUE | line:X1,Y1,X2,Y2 | polyline:X1,Y1,X2,Y2,X3,Y3,…";

impl std::str::FromStr for SectionSpec {
    type Err = SectionError;

    fn from_str(s: &str) -> Result<SectionSpec, SectionError> {
        let bad = |why: String| {
            SectionError::Parameter(format!("--plane `{s}`: {why}; expected {FORMS}"))
        };
        let num = |t: &str| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("`{t}` is not a finite number")))
        };
        if let Some(rest) = s.strip_prefix("polyline:") {
            let v = rest.split(',').map(num).collect::<Result<Vec<f64>, _>>()?;
            if v.len() < 4 || v.len() % 2 != 0 {
                return Err(bad(format!(
                    "a polyline takes an even number (at least 4) of numbers, not {}",
                    v.len()
                )));
            }
            let pts: Vec<[f64; 2]> = v.chunks(2).map(|c| [c[0], c[1]]).collect();
            if pts.windows(2).any(|w| w[0] == w[1]) {
                return Err(bad("two consecutive points coincide".into()));
            }
            return Ok(SectionSpec::Polyline(pts));
        }
        if let Some(rest) = s.strip_prefix("line:") {
            let v: Vec<&str> = rest.split(',').collect();
            if v.len() != 4 {
                return Err(bad(format!("a line takes 4 numbers, not {}", v.len())));
            }
            let l = [num(v[0])?, num(v[1])?, num(v[2])?, num(v[3])?];
            if l[0] == l[2] && l[1] == l[3] {
                return Err(bad("the line's ends coincide".into()));
            }
            return Ok(SectionSpec::Line(l));
        }
        match s.split_once('=') {
            Some((axis, v)) => match axis.trim().to_ascii_lowercase().as_str() {
                "x" => Ok(SectionSpec::X(num(v)?)),
                "y" => Ok(SectionSpec::Y(num(v)?)),
                "z" => Ok(SectionSpec::Z(num(v)?)),
                other => Err(bad(format!("unknown axis `{other}`"))),
            },
            None => Err(bad("no `=` or `line:`".into())),
        }
    }
}

impl SectionSpec {
    /// The section plane over the model box `b`; fails when the plane
    /// misses the box.
    pub fn plane(&self, b: &Aabb) -> Result<SectionPlane, SectionError> {
        let outside = |axis: &str, v: f64, lo: f64, hi: f64| {
            SectionError::Parameter(format!(
                "--plane {axis}={v} misses the model box ({axis} from {lo} to {hi})"
            ))
        };
        match *self {
            SectionSpec::X(x) if x < b.min.x || x > b.max.x => {
                Err(outside("x", x, b.min.x, b.max.x))
            }
            SectionSpec::Y(y) if y < b.min.y || y > b.max.y => {
                Err(outside("y", y, b.min.y, b.max.y))
            }
            SectionSpec::Z(z) if z < b.min.z || z > b.max.z => {
                Err(outside("z", z, b.min.z, b.max.z))
            }
            SectionSpec::X(x) => Ok(SectionPlane::Vertical {
                path: vec![DVec2::new(x, b.min.y), DVec2::new(x, b.max.y)],
                z: [b.min.z, b.max.z],
                name: format!("X = {}", trim(x)),
            }),
            SectionSpec::Y(y) => Ok(SectionPlane::Vertical {
                path: vec![DVec2::new(b.min.x, y), DVec2::new(b.max.x, y)],
                z: [b.min.z, b.max.z],
                name: format!("Y = {}", trim(y)),
            }),
            SectionSpec::Z(z) => Ok(SectionPlane::Horizontal { bounds: *b, z }),
            SectionSpec::Line(l) => {
                SectionSpec::Polyline(vec![[l[0], l[1]], [l[2], l[3]]]).plane(b)
            }
            SectionSpec::Polyline(ref pts) => {
                let path: Vec<DVec2> = pts.iter().map(|p| DVec2::new(p[0], p[1])).collect();
                let corners: Vec<String> = pts
                    .iter()
                    .map(|p| format!("({}, {})", trim(p[0]), trim(p[1])))
                    .collect();
                let plane = SectionPlane::Vertical {
                    path,
                    z: [b.min.z, b.max.z],
                    name: corners.join(" TO "),
                };
                if plane.panels(b).is_empty() {
                    return Err(SectionError::Parameter(format!(
                        "--plane {}: the path misses the model box's plan",
                        corners.join(", ")
                    )));
                }
                Ok(plane)
            }
        }
    }
}

fn trim(v: f64) -> String {
    format!("{v}")
}

/// Where a picture samples the model.
#[derive(Clone, Debug, PartialEq)]
pub enum SectionPlane {
    /// A vertical section along `path` (plan, two points or more: the
    /// panels), elevations `z`.
    Vertical {
        /// The section path (x, y).
        path: Vec<DVec2>,
        /// Lowest and highest elevation shown.
        z: [f64; 2],
        /// For the title.
        name: String,
    },
    /// A horizontal slice of the box at elevation `z`.
    Horizontal {
        /// The box (its plan extent is shown).
        bounds: Aabb,
        /// The elevation.
        z: f64,
    },
}

/// The parameters `[t0, t1]` ⊂ [0, 1] of the part of `a → b` inside the
/// box's plan (Liang–Barsky), `None` when it misses.
fn inside_plan(a: DVec2, b: DVec2, bx: &Aabb) -> Option<[f64; 2]> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let d = b - a;
    for (p, q) in [
        (-d.x, a.x - bx.min.x),
        (d.x, bx.max.x - a.x),
        (-d.y, a.y - bx.min.y),
        (d.y, bx.max.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    (t0 < t1).then_some([t0, t1])
}

impl SectionPlane {
    /// The planar pieces of the section over box `b`: for a vertical
    /// section one panel per straight piece of its path that meets the
    /// box (distance along the path as `u`, its part inside the box as
    /// the domain), for a slice the box's plan.
    pub fn panels(&self, b: &Aabb) -> Vec<Panel> {
        match self {
            SectionPlane::Vertical { path, z, .. } => {
                let mut out = Vec::new();
                let mut offset = 0.0;
                for w in path.windows(2) {
                    let len = w[0].distance(w[1]);
                    if let Some([t0, t1]) = inside_plan(w[0], w[1], b) {
                        let u = |t: f64| {
                            if t == 1.0 {
                                offset + len
                            } else {
                                offset + t * len
                            }
                        };
                        out.push(Panel {
                            frame: PanelFrame::Vertical {
                                from: w[0],
                                to: w[1],
                                offset,
                            },
                            domain: [[u(t0), u(t1)], *z],
                        });
                    }
                    offset += len;
                }
                out
            }
            SectionPlane::Horizontal { bounds, z } => vec![Panel {
                frame: PanelFrame::Horizontal { z: *z },
                domain: [[bounds.min.x, bounds.max.x], [bounds.min.y, bounds.max.y]],
            }],
        }
    }

    /// Total length along a vertical section's path (0 for a slice).
    pub fn length(&self) -> f64 {
        match self {
            SectionPlane::Vertical { path, .. } => {
                path.windows(2).map(|w| w[0].distance(w[1])).sum()
            }
            SectionPlane::Horizontal { .. } => 0.0,
        }
    }

    /// The title name of the plane.
    pub fn name(&self) -> String {
        match self {
            SectionPlane::Vertical { name, .. } => name.clone(),
            SectionPlane::Horizontal { z, .. } => format!("Z = {}", trim(*z)),
        }
    }

    /// The exact section of `model` (formations from `loc`) by this plane.
    pub fn cut(&self, model: &Model, loc: &ModelLocator) -> Result<Section, SectionError> {
        super::cut::cut(model, loc, &self.name(), self.panels(&loc.bounds()))
    }
}
