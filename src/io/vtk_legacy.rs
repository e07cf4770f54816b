//! Legacy VTK (`.vtk`, `# vtk DataFile Version 4.2`, ASCII
//! `UNSTRUCTURED_GRID`): for tools that predate the XML formats. Cell data
//! as in [`super::vtk_xml`]; coordinates in shortest round-trip form.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::export::{write_file, ExportError, SurfaceExport, VolumeExport};

fn header(out: &mut String, title: &str, points: &[glam::DVec3]) {
    out.push_str("# vtk DataFile Version 4.2\n");
    // The title line is at most 256 characters and has no newline.
    let t: String = title.chars().filter(|c| *c != '\n').take(200).collect();
    let _ = writeln!(out, "{t}\nASCII\nDATASET UNSTRUCTURED_GRID");
    let _ = writeln!(out, "POINTS {} double", points.len());
    for p in points {
        let _ = writeln!(out, "{} {} {}", p.x, p.y, p.z);
    }
}

fn cells<'a>(out: &mut String, cells: impl Iterator<Item = &'a [u32]> + Clone, types: &[u8]) {
    let n = types.len();
    let size: usize = cells.clone().map(|c| c.len() + 1).sum();
    let _ = writeln!(out, "CELLS {n} {size}");
    for c in cells {
        let _ = write!(out, "{}", c.len());
        for i in c {
            let _ = write!(out, " {i}");
        }
        out.push('\n');
    }
    let _ = writeln!(out, "CELL_TYPES {n}");
    for t in types {
        let _ = writeln!(out, "{t}");
    }
    let _ = writeln!(out, "CELL_DATA {n}");
}

/// Cell arrays as one `FIELD` block: unlike several `SCALARS`, which
/// VTK's reader skips after the first unless told otherwise, every array
/// of a field is read by default.
struct Field(Vec<(&'static str, &'static str, Vec<String>)>);

impl Field {
    fn add<T: std::fmt::Display>(&mut self, name: &'static str, ty: &'static str, values: &[T]) {
        self.0
            .push((name, ty, values.iter().map(|v| v.to_string()).collect()));
    }

    fn write(&self, out: &mut String) {
        let _ = writeln!(out, "FIELD FieldData {}", self.0.len());
        for (name, ty, values) in &self.0 {
            let _ = writeln!(out, "{name} 1 {} {ty}", values.len());
            for v in values {
                out.push_str(v);
                out.push('\n');
            }
        }
    }
}

/// Writes a surface export as legacy VTK polygons (type 5 or 7) with
/// `face`, `region_front`, `region_back`, `formation_front`,
/// `formation_back` and `kind` cell arrays (one `FIELD`).
///
/// ```
/// # use glam::DVec3;
/// use terrane::io::export::{Legend, SurfaceExport, SurfaceKind};
/// let s = SurfaceExport {
///     points: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
///     polygons: vec![vec![0, 1, 2]], faces: vec![0], regions: vec![[0, 1]],
///     formations: vec![[-1, 0]], kinds: vec![SurfaceKind::Box], legend: Legend::default(),
/// };
/// let path = std::env::temp_dir().join(format!("terrane-vtk-doc-{}.vtk", std::process::id()));
/// terrane::io::vtk_legacy::write_vtk_surfaces(&path, "doc", &s).unwrap();
/// assert!(std::fs::read_to_string(&path).unwrap().contains("CELLS 1 4"));
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_vtk_surfaces(
    path: &Path,
    title: &str,
    s: &SurfaceExport,
) -> Result<PathBuf, ExportError> {
    s.check()?;
    let mut out = String::new();
    header(&mut out, title, &s.points);
    let types: Vec<u8> = s
        .polygons
        .iter()
        .map(|p| if p.len() == 3 { 5 } else { 7 })
        .collect();
    cells(&mut out, s.polygons.iter().map(|p| p.as_slice()), &types);
    let mut f = Field(Vec::new());
    f.add("face", "int", &s.faces);
    let front: Vec<u32> = s.regions.iter().map(|r| r[0]).collect();
    f.add("region_front", "int", &front);
    let back: Vec<u32> = s.regions.iter().map(|r| r[1]).collect();
    f.add("region_back", "int", &back);
    let ff: Vec<i32> = s.formations.iter().map(|f| f[0]).collect();
    f.add("formation_front", "int", &ff);
    let fb: Vec<i32> = s.formations.iter().map(|f| f[1]).collect();
    f.add("formation_back", "int", &fb);
    let kinds: Vec<u8> = s.kinds.iter().map(|k| k.code()).collect();
    f.add("kind", "int", &kinds);
    f.write(&mut out);
    write_file(path, |w| w.write_all(out.as_bytes()))
}

/// Writes a tetrahedral mesh as legacy VTK (type 10) with `region`,
/// `formation` and `quality` cell arrays.
pub fn write_vtk_volume(
    path: &Path,
    title: &str,
    v: &VolumeExport,
) -> Result<PathBuf, ExportError> {
    v.check()?;
    let mut out = String::new();
    header(&mut out, title, &v.points);
    let types = vec![10u8; v.tets.len()];
    cells(&mut out, v.tets.iter().map(|t| t.as_slice()), &types);
    let mut f = Field(Vec::new());
    f.add("region", "int", &v.regions);
    f.add("formation", "int", &v.formations);
    if !v.quality.is_empty() {
        f.add("quality", "double", &v.quality);
    }
    f.write(&mut out);
    write_file(path, |w| w.write_all(out.as_bytes()))
}
