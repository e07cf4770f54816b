//! ASCII STL, one closed solid per region: the region's face uses,
//! triangulated and oriented outward (normals out of the region). ASCII
//! because binary STL holds `f32`, which cannot keep UTM coordinates to
//! the metre; coordinates are printed in shortest round-trip form.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::export::{file_safe, write_file, ExportError, SurfaceExport};
use crate::geom::polygon::triangulate_with_holes;

/// The solid of region `r` as STL text (`solid <name>` … `endsolid`).
/// Facet normals are unit right-hand normals of each outward triangle.
pub fn stl_solid(s: &SurfaceExport, r: u32, name: &str) -> String {
    let mut out = String::new();
    let name: String = name
        .chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect();
    let _ = writeln!(out, "solid {name}");
    for poly in s.region_shell(r) {
        for t in triangulate_with_holes(&s.points, &[poly]) {
            let [a, b, c] = t.map(|i| s.points[i as usize]);
            // Normal from a frame at `a`: UTM-sized values cancel first.
            let n = (b - a).cross(c - a).normalize_or_zero();
            let _ = writeln!(out, "  facet normal {} {} {}", n.x, n.y, n.z);
            out.push_str("    outer loop\n");
            for p in [a, b, c] {
                let _ = writeln!(out, "      vertex {} {} {}", p.x, p.y, p.z);
            }
            out.push_str("    endloop\n  endfacet\n");
        }
    }
    let _ = writeln!(out, "endsolid {name}");
    out
}

/// The file name stem of region `r`: `region<r>_<formation>`.
fn region_name(s: &SurfaceExport, r: u32, f: i32) -> String {
    format!("region{r}_{}", file_safe(&s.legend.name(f)))
}

/// Writes every region as its own solid in one file (`solid … endsolid`
/// repeated; most readers take several solids).
pub fn write_stl(path: &Path, s: &SurfaceExport) -> Result<PathBuf, ExportError> {
    s.check()?;
    let mut out = String::new();
    for (r, f) in s.regions_with_formation() {
        out.push_str(&stl_solid(s, r, &region_name(s, r, f)));
    }
    write_file(path, |w| w.write_all(out.as_bytes()))
}

/// Writes one file per region, `region<r>_<formation>.stl`, into `dir`.
/// Returns the files written.
///
/// ```
/// # use glam::DVec3;
/// use terrane::io::export::{Legend, SurfaceExport, SurfaceKind};
/// // A tetrahedron: region 1 inside, the exterior outside.
/// let s = SurfaceExport {
///     points: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
///     polygons: vec![vec![0, 2, 1], vec![0, 1, 3], vec![1, 2, 3], vec![0, 3, 2]],
///     faces: vec![0, 1, 2, 3], regions: vec![[0, 1]; 4], formations: vec![[-1, 0]; 4],
///     kinds: vec![SurfaceKind::Box; 4],
///     legend: Legend { names: vec!["granite".into()], colors: vec![] },
/// };
/// let dir = std::env::temp_dir().join(format!("terrane-stl-doc-{}", std::process::id()));
/// let files = terrane::io::stl::write_stl_per_region(&dir, &s).unwrap();
/// assert_eq!(files, vec![dir.join("region1_granite.stl")]);
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_stl_per_region(dir: &Path, s: &SurfaceExport) -> Result<Vec<PathBuf>, ExportError> {
    s.check()?;
    let mut written = Vec::new();
    for (r, f) in s.regions_with_formation() {
        let name = region_name(s, r, f);
        let text = stl_solid(s, r, &name);
        written.push(write_file(&dir.join(format!("{name}.stl")), |w| {
            w.write_all(text.as_bytes())
        })?);
    }
    Ok(written)
}
