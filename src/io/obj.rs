//! Wavefront OBJ surfaces through `tobj`: one surface per group (`g`) or
//! object (`o`), polygons fan-triangulated.

use glam::DVec3;
use std::io::BufReader;
use std::path::Path;

use super::error::{ObjError, ReadError};
use crate::data::{TriSurface, ValueError};

/// One named OBJ group.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjSurface {
    /// Group or object name (`unnamed` when the file names none).
    pub name: String,
    /// Its triangles.
    pub mesh: TriSurface,
}

/// Reads an OBJ file.
pub fn read_obj(path: &Path) -> Result<Vec<ObjSurface>, ReadError> {
    let text = super::error::read_text(path)?;
    Ok(read_obj_str(&path.display().to_string(), &text)?)
}

/// Reads OBJ text; material libraries are ignored (a surface's formation
/// comes from the project, not from its material).
///
/// ```
/// use terrane::io::obj::read_obj_str;
/// let s = read_obj_str("s.obj", "o top\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
/// assert_eq!(s[0].name, "top");
/// assert_eq!(s[0].mesh.triangles.len(), 2);
/// ```
pub fn read_obj_str(file: &str, text: &str) -> Result<Vec<ObjSurface>, ObjError> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = BufReader::new(text.as_bytes());
    let (models, _) =
        tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed)).map_err(
            |e| ObjError::Parse {
                file: file.to_string(),
                message: e.to_string(),
            },
        )?;
    let mut out = Vec::new();
    for m in models {
        let mesh = &m.mesh;
        if mesh.indices.is_empty() {
            continue;
        }
        let name = if m.name.is_empty() {
            "unnamed".to_string()
        } else {
            m.name.clone()
        };
        let mut vertices = Vec::with_capacity(mesh.positions.len() / 3);
        for (index, c) in mesh.positions.chunks_exact(3).enumerate() {
            // tobj is built with `use_f64`: UTM coordinates need all 53 bits.
            let v = DVec3::new(c[0], c[1], c[2]);
            if !v.is_finite() {
                return Err(ObjError::Value {
                    file: file.to_string(),
                    object: name,
                    index,
                    source: ValueError::NotFinite,
                });
            }
            vertices.push(v);
        }
        if let Some(&bad) = mesh.indices.iter().find(|&&i| i as usize >= vertices.len()) {
            return Err(ObjError::MissingVertex {
                file: file.to_string(),
                object: name,
                index: bad,
                count: vertices.len(),
            });
        }
        let triangles = mesh
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        out.push(ObjSurface {
            name,
            mesh: TriSurface {
                vertices,
                triangles,
            },
        });
    }
    if out.is_empty() {
        return Err(ObjError::Empty {
            file: file.to_string(),
        });
    }
    Ok(out)
}

/// Writes a surface export as OBJ: one group (`g`) per object of
/// [`SurfaceExport::groups`](crate::io::export::SurfaceExport::groups) (`formationA__formationB`, …) with
/// `usemtl <formation>`, and the material library `<stem>.mtl` next to it
/// with one material per formation (`Kd` = its colour). Polygons are
/// written as they are (OBJ faces may have any number of vertices);
/// coordinates in shortest round-trip form. Returns `[obj, mtl]`.
///
/// ```
/// # use glam::DVec3;
/// use terrane::io::export::{Legend, SurfaceExport, SurfaceKind};
/// use terrane::data::Rgb;
/// let s = SurfaceExport {
///     points: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
///     polygons: vec![vec![0, 1, 2]], faces: vec![0], regions: vec![[0, 1]],
///     formations: vec![[-1, 0]], kinds: vec![SurfaceKind::Box],
///     legend: Legend { names: vec!["granite".into()], colors: vec![Rgb([255, 0, 0])] },
/// };
/// let dir = std::env::temp_dir().join(format!("terrane-obj-doc-{}", std::process::id()));
/// let files = terrane::io::obj::write_obj(&dir.join("m.obj"), &s).unwrap();
/// let back = terrane::io::obj::read_obj(&files[0]).unwrap();
/// assert_eq!(back[0].name, "granite__box");
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_obj(
    path: &Path,
    s: &super::export::SurfaceExport,
) -> Result<Vec<std::path::PathBuf>, super::export::ExportError> {
    use std::fmt::Write as _;
    use std::io::Write as _;
    s.check()?;
    let stem = path
        .file_stem()
        .map(|x| x.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    let mtl_name = format!("{}.mtl", super::export::file_safe(&stem));
    let mtl_path = path.with_file_name(&mtl_name);
    let material = |f: i32| super::export::file_safe(&s.legend.name(f));
    let groups = s.groups();
    let mut used: Vec<i32> = groups.iter().map(|g| g.formation).collect();
    used.sort_unstable();
    used.dedup();
    let mut mtl = String::from("# terrane: one material per formation\n");
    for &f in &used {
        let [r, g, b] = s.legend.color(f).0.map(|c| c as f64 / 255.0);
        let _ = writeln!(
            mtl,
            "newmtl {}\nKd {r} {g} {b}\nKa 0 0 0\nd 1\nillum 1\n",
            material(f)
        );
    }
    let mut out = String::from("# terrane model surfaces\n");
    let _ = writeln!(out, "mtllib {mtl_name}");
    for p in &s.points {
        let _ = writeln!(out, "v {} {} {}", p.x, p.y, p.z);
    }
    for g in &groups {
        let _ = writeln!(
            out,
            "g {}\nusemtl {}",
            g.name.replace(char::is_whitespace, "_"),
            material(g.formation)
        );
        for &i in &g.polygons {
            out.push('f');
            for &v in &s.polygons[i] {
                let _ = write!(out, " {}", v + 1);
            }
            out.push('\n');
        }
    }
    let a = super::export::write_file(&mtl_path, |w| w.write_all(mtl.as_bytes()))?;
    let b = super::export::write_file(path, |w| w.write_all(out.as_bytes()))?;
    Ok(vec![b, a])
}
