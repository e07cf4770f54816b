//! Pictures of a model: vertical cross-sections, horizontal slices and the
//! geological map at the top surface, coloured by formation, with contacts
//! drawn, a legend, axes in world coordinates and a title.
//!
//! Every pixel is the formation at its centre by point location on the
//! model's faces ([`ModelLocator::locate`], exact ray shooting, parallel);
//! the map's pixels are the formation just below the exact top of the
//! rock in their column ([`ModelLocator::top_of_rock`]). A picture shows
//! exactly the model given — raw or smoothed — with no interpolation.
//!
//! ```
//! use glam::DVec3;
//! use terrane::data::{Formation, FormationTable, Provenance, Rgb};
//! use terrane::discretize::{Rule, Site};
//! use terrane::geom::Aabb;
//! use terrane::query::ModelLocator;
//! use terrane::reconstruct::{reconstruct, Config};
//! use terrane::section::{render, SectionOptions, SectionSpec};
//! let mut t = FormationTable::new();
//! let base = t.insert(Formation::new("Base").with_color(Rgb([200, 60, 40]))).unwrap();
//! let top = t.insert(Formation::new("Top").with_color(Rgb([40, 90, 200]))).unwrap();
//! let mut sites = Vec::new();
//! for i in 0..4 {
//!     for j in 0..4 {
//!         for k in 0..4 {
//!             let p = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * 25.0;
//!             let f = if k < 2 { base } else { top };
//!             sites.push(Site { position: p, formation: f, rule: Rule::Point,
//!                               observation: Provenance::line("s.csv", 1), side: None });
//!         }
//!     }
//! }
//! let b = Aabb { min: DVec3::ZERO, max: DVec3::splat(100.0) };
//! let r = reconstruct(&sites, &t, &b, &Config::default()).unwrap();
//! let loc = ModelLocator::new(r.model(), r.formations(), &b).unwrap();
//! let plane = "x=50".parse::<SectionSpec>().unwrap().plane(&b).unwrap();
//! let img = render(&loc, r.model(), &plane, &SectionOptions::default()).unwrap();
//! assert!(img.width > 400 && img.height > 100);
//! ```

use glam::DVec2;
use std::path::Path;
use thiserror::Error;

pub mod cut;
mod draw;
pub mod spec;

pub use cut::{ContactSegment, Panel, PanelFrame, Section, SectionPolygon};
pub use spec::{SectionPlane, SectionSpec};

use crate::data::{FormationId, FormationKind};
use crate::geom::Aabb;
use crate::picture::{label, text_width, tick_step, ticks, Image, TEXT_HEIGHT};
use crate::query::{Location, ModelLocator};
use crate::topology::Model;

/// Why a picture could not be made.
#[derive(Debug, Error)]
pub enum SectionError {
    /// A bad plane or option.
    #[error("{0}")]
    Parameter(String),
    /// The file could not be written (nothing is left behind).
    #[error("{file}: cannot write: {source}")]
    Io {
        /// The file.
        file: String,
        /// Why.
        source: std::io::Error,
    },
}

/// Options of [`render`].
#[derive(Clone, Debug, PartialEq)]
pub struct SectionOptions {
    /// Width of the plot area, pixels.
    pub width: u32,
    /// Vertical exaggeration of vertical sections; `None`: the smallest of
    /// 1, 2, 5, 10, … that makes the plot at least a quarter as high as wide.
    pub exaggeration: Option<f64>,
    /// Title; `None`: one naming the plane.
    pub title: Option<String>,
}

impl Default for SectionOptions {
    fn default() -> SectionOptions {
        SectionOptions {
            width: 720,
            exaggeration: None,
            title: None,
        }
    }
}

// Layout, pixels.
const LEFT: u32 = 120;
const TOP: u32 = 44;
/// Title row; the vertical axis name sits below it, above the plot, so a
/// long title does not run over it.
const TITLE_Y: u32 = 6;
const BOTTOM: u32 = 64;
const LEGEND: u32 = 24;
const SWATCH: u32 = 18;
const CONTACT: [u8; 3] = [20, 20, 20];
const AIR: [u8; 3] = [236, 244, 252];
const OUTSIDE: [u8; 3] = [210, 210, 210];

/// Picture colour of a location: the formation's colour, pale blue for
/// the exterior (air), grey outside the box.
fn colour(r: &ModelLocator, l: Option<Location>) -> [u8; 3] {
    match l {
        None => OUTSIDE,
        Some(l) => match l.formation.and_then(|f| r.formations().get(f)) {
            Some(f) if f.kind == FormationKind::Exterior => AIR,
            Some(f) => f.color.0,
            None => OUTSIDE,
        },
    }
}

/// A region key per pixel for contact drawing (u32::MAX outside).
fn key(l: Option<Location>) -> u32 {
    l.map_or(u32::MAX, |l| l.region.0)
}

/// Draws the raster of `cells` at the plot origin with black pixels where
/// the region changes (contacts and faults between blocks).
fn raster(img: &mut Image, r: &ModelLocator, cells: &[Option<Location>], pw: u32, ph: u32) {
    for py in 0..ph {
        for px in 0..pw {
            let i = (py * pw + px) as usize;
            let here = key(cells[i]);
            let right = px + 1 < pw && key(cells[i + 1]) != here;
            let below = py + 1 < ph && key(cells[i + pw as usize]) != here;
            let c = if right || below {
                CONTACT
            } else {
                colour(r, cells[i])
            };
            img.put(LEFT + px, TOP + py, c);
        }
    }
    img.frame(LEFT, TOP, pw, ph);
}

/// Formations present in `cells`, in table order.
fn present(r: &ModelLocator, cells: &[Option<Location>]) -> Vec<FormationId> {
    in_table_order(r, cells.iter().flatten().filter_map(|l| l.formation))
}

/// The formations of `seen` (repeats allowed), once each, in table order.
fn in_table_order(r: &ModelLocator, seen: impl Iterator<Item = FormationId>) -> Vec<FormationId> {
    let mut mark = vec![false; r.formations().len()];
    for f in seen {
        if let Some(s) = mark.get_mut(f.0 as usize) {
            *s = true;
        }
    }
    r.formations()
        .iter()
        .filter(|(id, _)| mark[id.0 as usize])
        .map(|(id, _)| id)
        .collect()
}

fn legend_width(r: &ModelLocator, ids: &[FormationId]) -> u32 {
    let w = ids
        .iter()
        .filter_map(|&id| r.formations().get(id))
        .map(|f| text_width(&f.name))
        .max()
        .unwrap_or(0);
    LEGEND + SWATCH + 8 + w.max(text_width("FORMATIONS")) + 16
}

fn legend(img: &mut Image, r: &ModelLocator, ids: &[FormationId], x: u32) {
    let black = [0, 0, 0];
    img.text(x, TOP, "FORMATIONS", black);
    for (k, &id) in ids.iter().enumerate() {
        let Some(f) = r.formations().get(id) else {
            continue;
        };
        let y = TOP + 28 + k as u32 * (SWATCH + 8);
        let c = if f.kind == FormationKind::Exterior {
            AIR
        } else {
            f.color.0
        };
        img.rect(x, y, SWATCH, SWATCH, c);
        img.frame(x, y, SWATCH, SWATCH);
        img.text(
            x + SWATCH + 8,
            y + (SWATCH - TEXT_HEIGHT) / 2,
            &f.name,
            black,
        );
    }
}

/// Axis ticks and labels along the bottom (`lo..hi` over `pw` pixels) and
/// the left side (`vlo..vhi` over `ph` pixels, upwards).
fn axes(img: &mut Image, pw: u32, ph: u32, h: [f64; 2], v: [f64; 2], names: [&str; 2]) {
    let black = [0, 0, 0];
    let step = tick_step(h[0], h[1]);
    for t in ticks(h[0], h[1]) {
        let px = LEFT + ((t - h[0]) / (h[1] - h[0]) * pw as f64).round() as u32;
        img.rect(px, TOP + ph, 1, 6, black);
        img.text_centered(px, TOP + ph + 10, &label(t, step), black);
    }
    img.text_centered(LEFT + pw / 2, TOP + ph + 36, names[0], black);
    let step = tick_step(v[0], v[1]);
    for t in ticks(v[0], v[1]) {
        let py = TOP + ph
            - ((t - v[0]) / (v[1] - v[0]) * ph as f64)
                .round()
                .min(ph as f64) as u32;
        img.rect(LEFT - 7, py, 6, 1, black);
        let s = label(t, step);
        img.text(
            LEFT.saturating_sub(10 + text_width(&s)),
            py.saturating_sub(TEXT_HEIGHT / 2),
            &s,
            black,
        );
    }
    img.text(4, TOP - TEXT_HEIGHT - 3, names[1], black);
}

/// The smallest of 1, 2, 5, 10, 20, … making `height · ve ≥ length / 4`.
fn auto_exaggeration(length: f64, height: f64) -> f64 {
    let mut ve = 1.0;
    for k in 0..12 {
        ve = [1.0, 2.0, 5.0][k % 3] * 10f64.powi((k / 3) as i32);
        if height * ve >= length / 4.0 {
            break;
        }
    }
    ve
}

/// Renders a section or slice of the model behind `r` (see the
/// [module docs](self)): the exact section of `model`'s faces, drawn.
pub fn render(
    r: &ModelLocator,
    model: &Model,
    plane: &SectionPlane,
    opts: &SectionOptions,
) -> Result<Image, SectionError> {
    let section = plane.cut(model, r)?;
    render_section(r, &section, plane, opts)
}

/// Draws an exact section (made by [`SectionPlane::cut`]) of `plane`.
pub fn render_section(
    r: &ModelLocator,
    section: &Section,
    plane: &SectionPlane,
    opts: &SectionOptions,
) -> Result<Image, SectionError> {
    let pw = opts.width.clamp(64, 4000);
    match plane {
        SectionPlane::Vertical { z, name, .. } => {
            let length = plane.length();
            let height = z[1] - z[0];
            if !(length > 0.0 && height > 0.0) {
                return Err(SectionError::Parameter(format!(
                    "section {name}: empty extent ({length} m long, {height} m high)"
                )));
            }
            let ve = match opts.exaggeration {
                Some(v) if v > 0.0 && v.is_finite() => v,
                Some(v) => {
                    return Err(SectionError::Parameter(format!(
                        "vertical exaggeration {v} must be a positive number"
                    )))
                }
                None => auto_exaggeration(length, height),
            };
            let ph = ((pw as f64 * height * ve / length).round() as u32).clamp(32, 4000);
            let mut img = section_picture(
                r,
                section,
                (pw, ph),
                [[0.0, length], *z],
                ["DISTANCE ALONG SECTION (M)", "ELEVATION (M)"],
            );
            let ve_text = if ve == 1.0 {
                String::new()
            } else {
                format!(" (V.E. X{ve})")
            };
            let title = opts
                .title
                .clone()
                .unwrap_or_else(|| format!("SECTION {name}{ve_text}"));
            img.text_centered(LEFT + pw / 2, TITLE_Y, &title, [0, 0, 0]);
            Ok(img)
        }
        SectionPlane::Horizontal { bounds, z } => {
            let size = bounds.size();
            if !(size.x > 0.0 && size.y > 0.0) {
                return Err(SectionError::Parameter(
                    "the model box has no plan extent".into(),
                ));
            }
            let title = opts
                .title
                .clone()
                .unwrap_or_else(|| format!("SLICE AT Z = {z} M"));
            let dims = level_dims(bounds, pw);
            let mut img = section_picture(
                r,
                section,
                dims,
                [[bounds.min.x, bounds.max.x], [bounds.min.y, bounds.max.y]],
                ["X EASTING (M)", "Y NORTHING (M)"],
            );
            img.text_centered(LEFT + dims.0 / 2, TITLE_Y, &title, [0, 0, 0]);
            Ok(img)
        }
    }
}

/// A section's polygons with axes and the legend of its formations.
fn section_picture(
    r: &ModelLocator,
    s: &Section,
    (pw, ph): (u32, u32),
    extent: [[f64; 2]; 2],
    names: [&str; 2],
) -> Image {
    let ids = draw::present(r, s);
    let lw = legend_width(r, &ids);
    let mut img = Image::new(LEFT + pw + lw, TOP + ph.max(legend_height(&ids)) + BOTTOM);
    draw::draw(&mut img, r, s, (pw, ph), extent);
    axes(&mut img, pw, ph, extent[0], extent[1], names);
    legend(&mut img, r, &ids, LEFT + pw + LEGEND);
    img
}

/// The raster of `cells` with its axes (`extent`: horizontal then vertical
/// world range) and the legend of the formations it shows.
fn picture(
    r: &ModelLocator,
    cells: &[Option<Location>],
    (pw, ph): (u32, u32),
    extent: [[f64; 2]; 2],
    names: [&str; 2],
) -> Image {
    let ids = present(r, cells);
    let lw = legend_width(r, &ids);
    let mut img = Image::new(LEFT + pw + lw, TOP + ph.max(legend_height(&ids)) + BOTTOM);
    raster(&mut img, r, cells, pw, ph);
    axes(&mut img, pw, ph, extent[0], extent[1], names);
    legend(&mut img, r, &ids, LEFT + pw + LEGEND);
    img
}

fn legend_height(ids: &[FormationId]) -> u32 {
    28 + ids.len() as u32 * (SWATCH + 8)
}

/// A plan view of `bounds`: `cells` gives the location drawn at each
/// plan pixel centre (world x, y; rows from the north).
fn plan_view(
    r: &ModelLocator,
    bounds: &Aabb,
    width: u32,
    title: &str,
    cells: impl FnOnce(&[DVec2]) -> Vec<Option<Location>>,
) -> Result<Image, SectionError> {
    let size = bounds.size();
    if !(size.x > 0.0 && size.y > 0.0) {
        return Err(SectionError::Parameter(
            "the model box has no plan extent".into(),
        ));
    }
    let (pw, ph) = level_dims(bounds, width);
    let centres: Vec<DVec2> = (0..ph)
        .flat_map(|py| (0..pw).map(move |px| (px, py)))
        .map(|(px, py)| {
            DVec2::new(
                bounds.min.x + (px as f64 + 0.5) / pw as f64 * size.x,
                bounds.max.y - (py as f64 + 0.5) / ph as f64 * size.y,
            )
        })
        .collect();
    let cells = cells(&centres);
    let mut img = picture(
        r,
        &cells,
        (pw, ph),
        [[bounds.min.x, bounds.max.x], [bounds.min.y, bounds.max.y]],
        ["X EASTING (M)", "Y NORTHING (M)"],
    );
    img.text_centered(LEFT + pw / 2, TITLE_Y, title, [0, 0, 0]);
    Ok(img)
}

/// The geological map: the formation at the top of the rock, exactly:
/// each pixel's column is cut by the model's faces
/// ([`ModelLocator::top_of_rock`]) and the formation just below its
/// highest air–rock crossing (or the box top) is drawn.
pub fn geological_map(r: &ModelLocator, opts: &SectionOptions) -> Result<Image, SectionError> {
    let b = r.bounds();
    let title = opts
        .title
        .clone()
        .unwrap_or_else(|| "GEOLOGICAL MAP (TOP OF ROCK)".into());
    plan_view(r, &b, opts.width.clamp(64, 4000), &title, |columns| {
        r.top_of_rock(columns)
            .into_iter()
            .map(|t| t.map(|(_, l)| l))
            .collect()
    })
}

/// Plot size of a plan view of `b` at `width` (as [`plan_view`] lays it out).
fn level_dims(b: &Aabb, width: u32) -> (u32, u32) {
    let size = b.size();
    let scale = width as f64 / size.x.max(size.y);
    (
        ((size.x * scale).round() as u32).max(16),
        ((size.y * scale).round() as u32).max(16),
    )
}

/// The overview picture `terrane build` writes: the geological map above
/// a vertical section through the centre of the box along its longer plan
/// axis.
pub fn overview(r: &ModelLocator, model: &Model, width: u32) -> Result<Image, SectionError> {
    let b = r.bounds();
    let opts = SectionOptions {
        width,
        ..SectionOptions::default()
    };
    let map = geological_map(r, &opts)?;
    let c = b.center();
    let spec = if b.size().x >= b.size().y {
        SectionSpec::Y(c.y)
    } else {
        SectionSpec::X(c.x)
    };
    let section = render(r, model, &spec.plane(&b)?, &opts)?;
    let mut img = Image::new(map.width.max(section.width), map.height + section.height);
    img.blit(&map, 0, 0);
    img.blit(&section, 0, map.height);
    Ok(img)
}

/// Writes `img` as a PNG file, atomically.
pub fn write_png(path: &Path, img: &Image) -> Result<(), SectionError> {
    let io = |source| SectionError::Io {
        file: path.display().to_string(),
        source,
    };
    let bytes = img
        .png()
        .map_err(|e| io(std::io::Error::other(e.to_string())))?;
    crate::io::atomic::write_bytes(path, &bytes).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    use glam::DVec3;

    #[test]
    fn specs_parse_and_resolve_against_the_box() {
        let b = Aabb {
            min: DVec3::new(0.0, 10.0, -5.0),
            max: DVec3::new(100.0, 60.0, 5.0),
        };
        let p = "x=50".parse::<SectionSpec>().unwrap().plane(&b).unwrap();
        match p {
            SectionPlane::Vertical { path, z, .. } => {
                assert_eq!(
                    (path, z),
                    (
                        vec![DVec2::new(50.0, 10.0), DVec2::new(50.0, 60.0)],
                        [-5.0, 5.0]
                    )
                );
            }
            _ => panic!("{p:?}"),
        }
        assert!(matches!(
            "z=0".parse::<SectionSpec>().unwrap().plane(&b).unwrap(),
            SectionPlane::Horizontal { z, .. } if z == 0.0
        ));
        let e = "x=500"
            .parse::<SectionSpec>()
            .unwrap()
            .plane(&b)
            .unwrap_err();
        assert!(e.to_string().contains("misses the model box"), "{e}");
        for bad in [
            "x",
            "x=abc",
            "q=1",
            "line:1,2,3",
            "line:1,2,1,2",
            "polyline:1,2,3,4,5",
            "polyline:1,2",
            "polyline:0,0,1,1,1,1",
        ] {
            let e = bad.parse::<SectionSpec>().unwrap_err().to_string();
            assert!(e.starts_with(&format!("--plane `{bad}`")), "{e}");
        }
    }

    #[test]
    fn exaggeration_is_a_nice_number() {
        assert_eq!(auto_exaggeration(100.0, 50.0), 1.0);
        assert_eq!(auto_exaggeration(40_000.0, 3_000.0), 5.0);
        assert_eq!(auto_exaggeration(40_000.0, 900.0), 20.0);
    }

    /// A section of a model whose Top/Base contact was moved 30 m above
    /// its sites' bisector draws it where the faces are: each pixel of
    /// the centre column has the colour of the closed-form answer.
    #[test]
    fn a_section_shows_the_faces_not_the_nearest_sites() {
        use crate::query::locate::tests::{layered, lift_contact};
        let (mut r, [_, top, base], z0) = layered(true);
        lift_contact(&mut r, z0, 30.0);
        let loc = ModelLocator::new(&r.model, &r.formations, &r.bounds).unwrap();
        let b = r.bounds;
        let opts = SectionOptions {
            width: 400,
            exaggeration: Some(1.0),
            title: None,
        };
        let plane = SectionSpec::Y(b.center().y).plane(&b).unwrap();
        let img = render(&loc, &r.model, &plane, &opts).unwrap();
        let (pw, ph) = (400u32, 400u32);
        let colour_of = |f| r.formations.get(f).unwrap().color.0;
        assert!(colour_of(top) != colour_of(base) && colour_of(top) != AIR);
        let mut checked = 0;
        for py in 1..ph - 1 {
            let z = b.max.z - (py as f64 + 0.5) / ph as f64 * b.size().z;
            let pixel = b.size().z / ph as f64;
            let want = if z > z0 + 100.0 + pixel {
                AIR
            } else if z > z0 + 30.0 + pixel && z < z0 + 100.0 - pixel {
                colour_of(top)
            } else if z < z0 + 30.0 - pixel {
                colour_of(base)
            } else {
                continue;
            };
            assert_eq!(img.pixel(LEFT + pw / 2, TOP + py), want, "row {py}, z {z}");
            checked += 1;
        }
        assert!(checked > 380, "{checked}");
        // The map is the Top everywhere (the air contact is flat).
        let map = geological_map(&loc, &opts).unwrap();
        assert_eq!(map.pixel(LEFT + 200, TOP + 200), colour_of(top));
    }
}
