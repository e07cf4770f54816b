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

fn scalars<T: std::fmt::Display>(out: &mut String, name: &str, ty: &str, values: &[T]) {
    let _ = writeln!(out, "SCALARS {name} {ty} 1\nLOOKUP_TABLE default");
    for v in values {
        let _ = writeln!(out, "{v}");
    }
}

/// Writes a surface export as legacy VTK polygons (type 5 or 7) with
/// `face`, `region_front`, `region_back`, `formation_front`,
/// `formation_back` and `kind` cell scalars.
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
    scalars(&mut out, "face", "int", &s.faces);
    scalars(
        &mut out,
        "region_front",
        "int",
        &s.regions.iter().map(|r| r[0]).collect::<Vec<_>>(),
    );
    scalars(
        &mut out,
        "region_back",
        "int",
        &s.regions.iter().map(|r| r[1]).collect::<Vec<_>>(),
    );
    scalars(
        &mut out,
        "formation_front",
        "int",
        &s.formations.iter().map(|f| f[0]).collect::<Vec<_>>(),
    );
    scalars(
        &mut out,
        "formation_back",
        "int",
        &s.formations.iter().map(|f| f[1]).collect::<Vec<_>>(),
    );
    scalars(
        &mut out,
        "kind",
        "int",
        &s.kinds.iter().map(|k| k.code()).collect::<Vec<_>>(),
    );
    write_file(path, |w| w.write_all(out.as_bytes()))
}

/// Writes a tetrahedral mesh as legacy VTK (type 10) with `region`,
/// `formation` and `quality` cell scalars.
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
    scalars(&mut out, "region", "int", &v.regions);
    scalars(&mut out, "formation", "int", &v.formations);
    if !v.quality.is_empty() {
        scalars(&mut out, "quality", "double", &v.quality);
    }
    write_file(path, |w| w.write_all(out.as_bytes()))
}
