//! The neutral record of an exact cross-section and its plain writers:
//! the region polygons (rings in the section's own coordinates and in the
//! world) and the contact segments, written as CSV here, as VTK PolyData
//! in [`super::vtk_xml::write_section_vtp`] and as GOCAD TSurf + PLine in
//! [`super::gocad::write_gocad_section`].

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use glam::{DVec2, DVec3};

use super::export::{write_file, ExportError, Legend, SurfaceKind};
use super::grid_export::sibling;
use crate::geom::polygon::triangulate_with_holes;

/// One region's polygon on one panel.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionPiece {
    /// Region number.
    pub region: u32,
    /// Formation code of the legend (`-1` none).
    pub formation: i32,
    /// Panel of the section path.
    pub panel: usize,
    /// Outer ring (counter-clockwise) then holes, section coordinates.
    pub rings: Vec<Vec<DVec2>>,
    /// The same rings in world coordinates.
    pub world: Vec<Vec<DVec3>>,
}

/// One cut face: a contact or fault segment.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionContact {
    /// Panel of the section path.
    pub panel: usize,
    /// Ends, section coordinates.
    pub uv: [DVec2; 2],
    /// Ends, world coordinates.
    pub world: [DVec3; 2],
    /// Regions on the left and right of the segment.
    pub regions: [u32; 2],
    /// Their formation codes.
    pub formations: [i32; 2],
    /// Interface, fault, or dangling (a fault tip).
    pub kind: SurfaceKind,
}

/// An exact cross-section, ready to write.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SectionExport {
    /// The section's name (for headers).
    pub name: String,
    /// Region polygons.
    pub pieces: Vec<SectionPiece>,
    /// Contact segments.
    pub contacts: Vec<SectionContact>,
    /// Names and colours of the formation codes.
    pub legend: Legend,
}

impl SectionExport {
    /// The polygons triangulated (ear clipping with the holes bridged):
    /// world points and triangles with the piece each comes from.
    pub fn triangles(&self) -> (Vec<DVec3>, Vec<([u32; 3], usize)>) {
        let mut points = Vec::new();
        let mut tris = Vec::new();
        for (k, p) in self.pieces.iter().enumerate() {
            let base = points.len() as u32;
            let flat: Vec<DVec3> = p.rings.iter().flatten().map(|q| q.extend(0.0)).collect();
            let mut loops = Vec::new();
            let mut i = 0u32;
            for r in &p.rings {
                loops.push((i..i + r.len() as u32).collect::<Vec<u32>>());
                i += r.len() as u32;
            }
            for t in triangulate_with_holes(&flat, &loops) {
                tris.push((t.map(|x| x + base), k));
            }
            points.extend(p.world.iter().flatten().copied());
        }
        (points, tris)
    }

    /// The contacts grouped by the pair of formations on their sides
    /// (`formationA__formationB`, names in legend order) and kind.
    pub fn contact_groups(&self) -> Vec<(String, SurfaceKind, Vec<usize>)> {
        let mut groups: Vec<(String, SurfaceKind, Vec<usize>)> = Vec::new();
        for (i, c) in self.contacts.iter().enumerate() {
            let mut f = c.formations;
            f.sort();
            let name = if c.kind == SurfaceKind::Dangling {
                format!("{}__fault_tip", self.legend.name(f[0]))
            } else {
                format!("{}__{}", self.legend.name(f[0]), self.legend.name(f[1]))
            };
            match groups.iter_mut().find(|g| g.0 == name && g.1 == c.kind) {
                Some(g) => g.2.push(i),
                None => groups.push((name, c.kind, vec![i])),
            }
        }
        groups
    }
}

/// Writes the polygon rings as CSV (`piece,ring,vertex,panel,region,
/// formation,u,v,x,y,z`; ring 0 is the outer one) at `path` and the
/// contact segments beside it (`<stem>.contacts.csv`: `panel,kind,
/// left_region,right_region,left_formation,right_formation,u1,v1,u2,v2,
/// x1,y1,z1,x2,y2,z2`). Returns both files.
pub fn write_section_csv(path: &Path, s: &SectionExport) -> Result<Vec<PathBuf>, ExportError> {
    let mut t = String::from("piece,ring,vertex,panel,region,formation,u,v,x,y,z\n");
    for (k, p) in s.pieces.iter().enumerate() {
        for (r, (ring, world)) in p.rings.iter().zip(&p.world).enumerate() {
            for (i, (q, w)) in ring.iter().zip(world).enumerate() {
                let _ = writeln!(
                    t,
                    "{k},{r},{i},{},{},{},{},{},{},{},{}",
                    p.panel, p.region, p.formation, q.x, q.y, w.x, w.y, w.z
                );
            }
        }
    }
    let mut c = String::from(
        "panel,kind,left_region,right_region,left_formation,right_formation,u1,v1,u2,v2,x1,y1,z1,x2,y2,z2\n",
    );
    for s in &s.contacts {
        let kind = match s.kind {
            SurfaceKind::Fault => "fault",
            SurfaceKind::Dangling => "fault_tip",
            _ => "contact",
        };
        let _ = writeln!(
            c,
            "{},{kind},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.panel,
            s.regions[0],
            s.regions[1],
            s.formations[0],
            s.formations[1],
            s.uv[0].x,
            s.uv[0].y,
            s.uv[1].x,
            s.uv[1].y,
            s.world[0].x,
            s.world[0].y,
            s.world[0].z,
            s.world[1].x,
            s.world[1].y,
            s.world[1].z
        );
    }
    let contacts = write_file(&sibling(path, ".contacts.csv"), |w| {
        w.write_all(c.as_bytes())
    })?;
    match write_file(path, |w| w.write_all(t.as_bytes())) {
        Ok(p) => Ok(vec![contacts, p]),
        Err(e) => {
            let _ = std::fs::remove_file(&contacts);
            Err(e)
        }
    }
}
