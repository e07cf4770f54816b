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
