//! Extract interface (MMT "Processing Operators"): the surface between two
//! formations, two regions, or a fault, as one triangulated surface with
//! its boundary curves, ready for TSurf, OBJ or VTP.
//!
//! Triangles are oriented consistently: from the first formation (or
//! region) towards the second; a fault's faces are turned to agree with
//! their neighbours across shared edges (breadth first from its first
//! face). Boundary curves are the chains of edges that one extracted face
//! uses once (the rim of the surface: its line on the box, a fault's tip).
//!
//! ```
//! use terrane::data::FormationId;
//! use terrane::mesh::testing::stacked_boxes;
//! use terrane::ops::extract::{extract, Selection};
//! let (m, _) = stacked_boxes();
//! let s = extract(&m, &Selection::Formations(FormationId(0), FormationId(1))).unwrap();
//! assert!((s.surface.area() - 1.0).abs() < 1e-12);
//! assert_eq!((s.boundary.len(), s.boundary[0].closed), (1, true));
//! // Oriented from formation 0 (below) to 1: the normal points up.
//! let t = s.surface.triangles[0];
//! let p = |i: u32| s.surface.vertices[i as usize];
//! assert!((p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).z > 0.0);
//! ```

use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};

use glam::DVec3;

use super::OpsError;
use crate::data::{FormationId, TriSurface};
use crate::geom::polygon::triangulate_with_holes;
use crate::io::export::ExportError;
use crate::topology::{FaceId, FaultId, Model, RegionId, VertexId};

/// Which faces to extract.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Selection {
    /// Faces between a region of the first formation and one of the
    /// second (the same formation twice: its faults inside it).
    Formations(FormationId, FormationId),
    /// Faces between two regions.
    Regions(RegionId, RegionId),
    /// The faces of one fault.
    Fault(FaultId),
}

/// One boundary curve of an extracted surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Its points, world coordinates.
    pub points: Vec<DVec3>,
    /// Whether the last point joins the first.
    pub closed: bool,
}

/// An extracted interface.
#[derive(Clone, Debug, PartialEq)]
pub struct Extracted {
    /// The model faces it is made of, in id order.
    pub faces: Vec<FaceId>,
    /// The triangles, world coordinates, shared vertices.
    pub surface: TriSurface,
    /// The face each triangle comes from.
    pub triangle_face: Vec<FaceId>,
    /// The boundary curves.
    pub boundary: Vec<Curve>,
}

/// The faces `sel` names, or an error when there are none.
pub fn select(model: &Model, sel: &Selection) -> Result<Vec<FaceId>, OpsError> {
    let t = model.topology();
    let faces: Vec<FaceId> = match *sel {
        Selection::Formations(a, b) => t
            .faces()
            .filter(|&f| {
                let (x, y) = t.face_regions(f);
                let (fx, fy) = (model.formation(x), model.formation(y));
                x != y && ((fx, fy) == (Some(a), Some(b)) || (fx, fy) == (Some(b), Some(a)))
            })
            .collect(),
        Selection::Regions(a, b) => {
            for r in [a, b] {
                if !t.has_region(r) {
                    return Err(OpsError::NoRegion(r.0));
                }
            }
            t.interface(a, b)
        }
        Selection::Fault(id) => {
            if id.0 as usize >= model.faults().len() {
                return Err(OpsError::NoFault {
                    name: id.to_string(),
                    known: super::activation::known_faults(model),
                });
            }
            model.fault_faces(id)
        }
    };
    if faces.is_empty() {
        return Err(OpsError::Empty(format!("{sel:?}")));
    }
    Ok(faces)
}

/// Extracts the surface `sel` names (see the module docs).
pub fn extract(model: &Model, sel: &Selection) -> Result<Extracted, OpsError> {
    let faces = select(model, sel)?;
    let t = model.topology();
    let flip = orientation(model, sel, &faces);
    let mut index: HashMap<VertexId, u32> = HashMap::new();
    let mut points = Vec::new();
    let mut triangles = Vec::new();
    let mut triangle_face = Vec::new();
    let mut uses: HashMap<(VertexId, VertexId), u32> = HashMap::new();
    for (&f, &flip) in faces.iter().zip(&flip) {
        let mut rings = Vec::new();
        for lp in t.face_loops(f) {
            let mut ring = Vec::with_capacity(lp.len());
            for &v in &lp {
                let i = match index.get(&v) {
                    Some(&i) => i,
                    None => {
                        let p = model.world_position(v).ok_or_else(|| {
                            OpsError::Geometry(format!(
                                "vertex {v:?} of face {f:?} has no position"
                            ))
                        })?;
                        points.push(p);
                        index.insert(v, points.len() as u32 - 1);
                        points.len() as u32 - 1
                    }
                };
                ring.push(i);
            }
            for k in 0..lp.len() {
                let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
                *uses.entry((a.min(b), a.max(b))).or_default() += 1;
            }
            rings.push(ring);
        }
        for mut tri in triangulate_with_holes(&points, &rings) {
            if flip {
                tri.swap(1, 2);
            }
            triangles.push(tri);
            triangle_face.push(f);
        }
    }
    let rim: Vec<(VertexId, VertexId)> = uses
        .into_iter()
        .filter(|&(_, n)| n == 1)
        .map(|(e, _)| e)
        .collect();
    let boundary = super::chains(&rim)
        .into_iter()
        .map(|(vs, closed)| Curve {
            points: vs.iter().map(|v| points[index[v] as usize]).collect(),
            closed,
        })
        .collect();
    Ok(Extracted {
        faces,
        surface: TriSurface {
            vertices: points,
            triangles,
        },
        triangle_face,
        boundary,
    })
}

/// Whether each face must be reversed for a consistent orientation.
fn orientation(model: &Model, sel: &Selection, faces: &[FaceId]) -> Vec<bool> {
    let t = model.topology();
    match *sel {
        // The normal points to the front region: keep it when the front
        // is the second of the pair.
        Selection::Formations(_, b) => faces
            .iter()
            .map(|&f| model.formation(t.face_regions(f).0) != Some(b))
            .collect(),
        Selection::Regions(_, b) => faces.iter().map(|&f| t.face_regions(f).0 != b).collect(),
        Selection::Fault(_) => {
            // Breadth first over faces sharing an edge used by exactly two
            // of them: a neighbour must run the shared edge the other way.
            let mut by_edge: HashMap<(VertexId, VertexId), Vec<(usize, bool)>> = HashMap::new();
            for (i, &f) in faces.iter().enumerate() {
                for lp in t.face_loops(f) {
                    for k in 0..lp.len() {
                        let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
                        by_edge
                            .entry((a.min(b), a.max(b)))
                            .or_default()
                            .push((i, a < b));
                    }
                }
            }
            let mut flip: Vec<Option<bool>> = vec![None; faces.len()];
            for start in 0..faces.len() {
                if flip[start].is_some() {
                    continue;
                }
                flip[start] = Some(false);
                let mut queue = VecDeque::from([start]);
                while let Some(i) = queue.pop_front() {
                    let fi = flip[i].unwrap_or(false);
                    for lp in t.face_loops(faces[i]) {
                        for k in 0..lp.len() {
                            let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
                            let users = &by_edge[&(a.min(b), a.max(b))];
                            if users.len() != 2 {
                                continue;
                            }
                            let (mine, other) = if users[0].0 == i {
                                (users[0], users[1])
                            } else {
                                (users[1], users[0])
                            };
                            // Same direction as stored → one must turn.
                            let want = fi ^ (mine.1 == other.1);
                            if flip[other.0].is_none() {
                                flip[other.0] = Some(want);
                                queue.push_back(other.0);
                            }
                        }
                    }
                }
            }
            flip.into_iter().map(|f| f.unwrap_or(false)).collect()
        }
    }
}

/// The extracted surface as a [`crate::io::export::SurfaceExport`]-free
/// file: `.ts` (GOCAD TSurf, and a PLine of its boundary beside it as
/// `<stem>.boundary.pl`), `.obj` (Wavefront, boundary as `l` lines) or
/// `.vtp` (VTK PolyData: triangles and boundary lines, cell data `face`).
/// Returns the files written.
pub fn write_surface(path: &Path, name: &str, s: &Extracted) -> Result<Vec<PathBuf>, ExportError> {
    use std::io::Write as _;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let write = |p: &Path, text: String| -> Result<PathBuf, ExportError> {
        crate::io::export::write_file(p, |w| w.write_all(text.as_bytes()))
    };
    match ext.as_str() {
        "ts" => {
            let mut files = vec![write(
                path,
                crate::io::gocad::write_tsurf(name, &s.surface),
            )?];
            if !s.boundary.is_empty() {
                let mut o = crate::io::gocad::GocadObject::new(
                    crate::io::gocad::GocadKind::PLine,
                    format!("{name}_boundary"),
                );
                for c in &s.boundary {
                    let base = o.vertices.len() as u32;
                    o.vertices.extend(&c.points);
                    let mut line: Vec<u32> = (base..base + c.points.len() as u32).collect();
                    if c.closed {
                        line.push(base);
                    }
                    o.polylines.push(line);
                }
                let pl = path.with_extension("boundary.pl");
                files.push(write(&pl, crate::io::gocad::write_gocad(&[o]))?);
            }
            Ok(files)
        }
        "obj" => {
            use std::fmt::Write as _;
            let mut text = format!("# terrane extracted interface\no {name}\n");
            for p in &s.surface.vertices {
                let _ = writeln!(text, "v {} {} {}", p.x, p.y, p.z);
            }
            for t in &s.surface.triangles {
                let _ = writeln!(text, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
            }
            let mut next = s.surface.vertices.len() + 1;
            for c in &s.boundary {
                for p in &c.points {
                    let _ = writeln!(text, "v {} {} {}", p.x, p.y, p.z);
                }
                let mut ids: Vec<String> = (next..next + c.points.len())
                    .map(|i| i.to_string())
                    .collect();
                if c.closed {
                    ids.push(next.to_string());
                }
                next += c.points.len();
                let _ = writeln!(text, "l {}", ids.join(" "));
            }
            Ok(vec![write(path, text)?])
        }
        "vtp" => Ok(vec![crate::io::vtk_xml::write_triangles_vtp(
            path,
            &s.surface.vertices,
            &s.surface.triangles,
            s.triangle_face.iter().map(|f| f.0 as i32).collect(),
            vec![-1; s.surface.triangles.len()],
            vec![f64::NAN; s.surface.triangles.len()],
            &crate::io::export::Legend::default(),
        )?]),
        _ => Err(ExportError::Unsupported {
            format: format!("{} (extension {ext:?})", path.display()),
            what: "an extracted interface".into(),
            instead: ".ts, .obj, .vtp".into(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::testing::layered_block;

    #[test]
    fn a_tilted_contact_comes_out_with_its_area_and_its_rim_on_the_box() {
        let (m, r) = layered_block(3);
        // Contact 1: z = 1 - 0.125 + 0.0625 x over [0,4]²: area 16·√(1 + 1/256).
        let s = extract(&m, &Selection::Regions(r[0], r[1])).unwrap();
        let want = 16.0 * (1.0f64 + 0.0625 * 0.0625).sqrt();
        assert!(
            (s.surface.area() - want).abs() < 1e-9,
            "{}",
            s.surface.area()
        );
        assert_eq!(s.boundary.len(), 1);
        assert!(s.boundary[0].closed);
        for p in &s.boundary[0].points {
            let on_side = [p.x, p.y]
                .iter()
                .any(|&c| c.abs() < 1e-12 || (c - 4.0).abs() < 1e-12);
            assert!(on_side, "{p}");
        }
        let same = extract(&m, &Selection::Formations(FormationId(0), FormationId(1))).unwrap();
        assert_eq!(same.surface, s.surface);
        assert!(matches!(
            extract(&m, &Selection::Regions(r[0], r[2])),
            Err(OpsError::Empty(_))
        ));
    }

    #[test]
    fn a_fault_of_faces_given_both_ways_round_comes_out_consistent() {
        let (mut m, r) = crate::mesh::testing::unit_cube();
        let q = [(0.25, 0.25), (0.75, 0.25), (0.75, 0.75), (0.25, 0.75)]
            .map(|(x, y)| m.add_vertex(DVec3::new(x, y, 0.5)));
        let f = m.add_face(&[q[0], q[1], q[2]], r, r).unwrap();
        // The second triangle runs the shared diagonal the same way.
        let g = m.add_face(&[q[0], q[3], q[2]], r, r).unwrap();
        m.validate().unwrap();
        let id = m.add_fault("F");
        m.set_face_fault(f, Some(id)).unwrap();
        m.set_face_fault(g, Some(id)).unwrap();
        let s = extract(&m, &Selection::Fault(id)).unwrap();
        let p = |i: u32| s.surface.vertices[i as usize];
        let normals: Vec<f64> = s
            .surface
            .triangles
            .iter()
            .map(|t| (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).z.signum())
            .collect();
        assert_eq!(normals.len(), 2);
        assert_eq!(normals[0], normals[1]);
        assert_eq!(s.boundary.len(), 1);
        assert!(s.boundary[0].closed);
        assert_eq!(s.boundary[0].points.len(), 4);
        assert!((s.surface.area() - 0.25).abs() < 1e-12);
    }
}
