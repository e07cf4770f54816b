//! VRML 2.0 (`.wrl`, the scene format the MMT exported): one `Shape` per
//! object of [`SurfaceExport::groups`], an `IndexedFaceSet` sharing one
//! `Coordinate` node (`DEF`/`USE`), coloured by formation.
//!
//! VRML stores `SFFloat` (single precision): points are written relative
//! to the centre of the model inside a `Transform` whose `translation`
//! puts them back, so that UTM coordinates keep sub-metre detail.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::export::{write_file, ExportError, SurfaceExport};

/// The VRML text of a surface export.
///
/// ```
/// # use glam::DVec3;
/// use terrane::io::export::{Legend, SurfaceExport, SurfaceKind};
/// let s = SurfaceExport {
///     points: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
///     polygons: vec![vec![0, 1, 2]], faces: vec![0], regions: vec![[0, 1]],
///     formations: vec![[-1, 0]], kinds: vec![SurfaceKind::Box], legend: Legend::default(),
/// };
/// let text = terrane::io::vrml::vrml_text(&s);
/// assert!(text.starts_with("#VRML V2.0 utf8"));
/// assert!(text.contains("coordIndex [ 0 1 2 -1"));
/// ```
pub fn vrml_text(s: &SurfaceExport) -> String {
    let centre = match crate::geom::Aabb::from_points(&s.points) {
        Some(b) => b.center(),
        None => glam::DVec3::ZERO,
    };
    let mut out = String::from(
        "#VRML V2.0 utf8\n# written by terrane: one Shape per interface, coloured by formation\n",
    );
    let _ = writeln!(
        out,
        "Transform {{\n  translation {} {} {}\n  children [",
        centre.x, centre.y, centre.z
    );
    for (k, g) in s.groups().iter().enumerate() {
        let [r, gr, b] = s.legend.color(g.formation).0.map(|c| c as f64 / 255.0);
        let _ = writeln!(out, "    # {}", g.name);
        let _ = writeln!(out, "    Shape {{\n      appearance Appearance {{ material Material {{ diffuseColor {r} {gr} {b} }} }}");
        out.push_str(
            "      geometry IndexedFaceSet {\n        solid FALSE\n        convex FALSE\n",
        );
        if k == 0 {
            out.push_str("        coord DEF points Coordinate { point [\n");
            for p in &s.points {
                let q = *p - centre;
                let _ = writeln!(out, "          {} {} {},", q.x, q.y, q.z);
            }
            out.push_str("        ] }\n");
        } else {
            out.push_str("        coord USE points\n");
        }
        out.push_str("        coordIndex [");
        for &i in &g.polygons {
            for &v in &s.polygons[i] {
                let _ = write!(out, " {v}");
            }
            out.push_str(" -1");
        }
        out.push_str(" ]\n      }\n    }\n");
    }
    out.push_str("  ]\n}\n");
    out
}

/// Writes [`vrml_text`] to `path` atomically.
pub fn write_vrml(path: &Path, s: &SurfaceExport) -> Result<PathBuf, ExportError> {
    s.check()?;
    let text = vrml_text(s);
    write_file(path, |w| w.write_all(text.as_bytes()))
}
