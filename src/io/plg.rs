//! PLG, the polygon format of REND386 that the MMT exported: a header
//! line `name vertices polygons`, one `x y z` line per vertex, then one
//! `colour count v0 v1 …` line per polygon (0-based vertex indices).
//!
//! The colour is REND386's 16-bit code `0xTHBB`: surface type `T` (1,
//! cosine-lit flat shading), hue `H` (0 grey, 1–15 round the colour
//! wheel) and brightness `BB`, approximated from the formation's RGB; the
//! exact colours are listed in `#` comments. Coordinates are written in
//! full precision (REND386 itself rounded them to integers).

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::export::{write_file, ExportError, SurfaceExport};
use crate::data::Rgb;

/// REND386's `0xTHBB` colour of an RGB colour (type 1, cosine-lit).
///
/// ```
/// use terrane::data::Rgb;
/// use terrane::io::plg::rend386_color;
/// assert_eq!(rend386_color(Rgb([128, 128, 128])), 0x1080);
/// assert_eq!(rend386_color(Rgb([255, 0, 0])) & 0x0F00, 0x0100);
/// ```
pub fn rend386_color(c: Rgb) -> u16 {
    let [r, g, b] = c.0.map(|x| x as f64 / 255.0);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let brightness = (max * 255.0).round() as u16;
    let hue_index = if max - min < 0.1 {
        0
    } else {
        let d = max - min;
        let h = if max == r {
            ((g - b) / d).rem_euclid(6.0)
        } else if max == g {
            (b - r) / d + 2.0
        } else {
            (r - g) / d + 4.0
        } / 6.0;
        1 + ((h * 15.0).floor() as u16).min(14)
    };
    0x1000 | (hue_index << 8) | brightness
}

/// The PLG text of a surface export: one object named `name`, each
/// polygon coloured by its group's formation (see
/// [`SurfaceExport::groups`]).
///
/// ```
/// # use glam::DVec3;
/// use terrane::io::export::{Legend, SurfaceExport, SurfaceKind};
/// let s = SurfaceExport {
///     points: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
///     polygons: vec![vec![0, 1, 2]], faces: vec![0], regions: vec![[0, 1]],
///     formations: vec![[-1, 0]], kinds: vec![SurfaceKind::Box], legend: Legend::default(),
/// };
/// let text = terrane::io::plg::plg_text("model", &s);
/// assert!(text.lines().any(|l| l == "model 3 1"));
/// ```
pub fn plg_text(name: &str, s: &SurfaceExport) -> String {
    let mut colour = vec![0u16; s.len()];
    let mut out = String::from("# PLG written by terrane\n");
    for g in s.groups() {
        let c = s.legend.color(g.formation);
        let code = rend386_color(c);
        let _ = writeln!(out, "# 0x{code:04X} {} ({})", g.name, c.to_hex());
        for &i in &g.polygons {
            colour[i] = code;
        }
    }
    let name: String = name
        .chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect();
    let name = if name.is_empty() {
        "model".to_string()
    } else {
        name
    };
    let _ = writeln!(out, "{name} {} {}", s.points.len(), s.len());
    for p in &s.points {
        let _ = writeln!(out, "{} {} {}", p.x, p.y, p.z);
    }
    for (poly, c) in s.polygons.iter().zip(&colour) {
        let _ = write!(out, "0x{c:04X} {}", poly.len());
        for v in poly {
            let _ = write!(out, " {v}");
        }
        out.push('\n');
    }
    out
}

/// Writes [`plg_text`] to `path` atomically.
pub fn write_plg(path: &Path, name: &str, s: &SurfaceExport) -> Result<PathBuf, ExportError> {
    s.check()?;
    let text = plg_text(name, s);
    write_file(path, |w| w.write_all(text.as_bytes()))
}
