//! The volumes a region's shells bound, for the operators that close a
//! region off (pave hole, insert a surface).
//!
//! Each shell of a region is a closed surface of its face uses, oriented
//! out of the region. An *outer* shell encloses region material (positive
//! signed volume), a *cavity* shell is a hole in it (negative), and the two
//! sides of a floating dangling sheet make a shell of zero volume. A
//! region with one outer shell is one volume; with several, each outer
//! shell and the cavities and sheets inside it (exact ray parity against
//! the outer shell's triangles) become a region of their own, of the same
//! formation.

use glam::DVec3;

use super::OpsError;
use crate::geom::polygon::triangulate_with_holes;
use crate::geom::polyhedron::{count_crossings, RayCount};
use crate::topology::{Model, RegionId, ShellId, Topology};

/// The signed volume of shell `s` (positive: it encloses its region) and
/// its triangles (local frame; orientation irrelevant to the ray test).
fn shell_geometry(model: &Model, s: ShellId) -> Result<(f64, Vec<[DVec3; 3]>), OpsError> {
    let t: &Topology = model.topology();
    let mut tris = Vec::new();
    let mut six_v = 0.0;
    let mut origin = None;
    for fu in t.shell_face_uses(s) {
        let mut pts = Vec::new();
        let mut rings = Vec::new();
        for &lu in t.fu_loop_uses(fu) {
            let mut ring = Vec::new();
            for u in t.loop_use_edge_uses(lu) {
                let v = t.eu_origin(u);
                let p = model
                    .position(v)
                    .ok_or_else(|| OpsError::Geometry(format!("vertex {v:?} has no position")))?;
                ring.push(pts.len() as u32);
                pts.push(p);
            }
            rings.push(ring);
        }
        let o = *origin.get_or_insert(pts[0]);
        for tri in triangulate_with_holes(&pts, &rings) {
            let [a, b, c] = tri.map(|i| pts[i as usize]);
            six_v += (a - o).dot((b - o).cross(c - o));
            tris.push([a, b, c]);
        }
    }
    Ok((six_v / 6.0, tris))
}

/// Whether point `p` lies inside the closed triangulated surface `tris`
/// (exact parity along rays to far points; `None` when every ray was
/// degenerate or `p` lies on the surface).
fn inside(p: DVec3, tris: &[[DVec3; 3]], scale: f64) -> Option<bool> {
    const DIRS: [[f64; 3]; 5] = [
        [0.5431, 0.3217, 0.7759],
        [-0.6127, 0.4471, 0.6519],
        [0.2281, -0.8743, 0.4283],
        [-0.3539, -0.2917, -0.8886],
        [0.8117, 0.5711, -0.1223],
    ];
    for d in DIRS {
        let q = p + DVec3::from(d) * scale;
        match count_crossings(p, q, tris.iter().copied()) {
            RayCount::Crossings { count, .. } => return Some(count % 2 == 1),
            RayCount::OnSurface => return None,
            RayCount::Degenerate => continue,
        }
    }
    None
}

/// Splits region `r` into one region per outer shell (see the module
/// docs); the outer shell of largest volume stays `r`. Returns the new
/// regions.
pub(crate) fn split_volumes(model: &mut Model, r: RegionId) -> Result<Vec<RegionId>, OpsError> {
    let shells: Vec<ShellId> = model.topology().region_shells(r).to_vec();
    if shells.len() < 2 || r == RegionId::EXTERIOR {
        return Ok(Vec::new());
    }
    let mut geo = Vec::with_capacity(shells.len());
    for &s in &shells {
        geo.push(shell_geometry(model, s)?);
    }
    let scale: f64 = geo
        .iter()
        .flat_map(|(_, t)| t.iter().flatten())
        .map(|p| p.abs().max_element())
        .fold(1.0, f64::max)
        * 8.0;
    // Outer shells, largest first; the rest are inside one of them.
    let tiny = 1e-12 * scale.powi(3);
    let mut outer: Vec<usize> = (0..shells.len()).filter(|&i| geo[i].0 > tiny).collect();
    if outer.len() < 2 {
        return Ok(Vec::new());
    }
    outer.sort_by(|&a, &b| geo[b].0.total_cmp(&geo[a].0));
    let mut owner: Vec<usize> = vec![outer[0]; shells.len()];
    for i in (0..shells.len()).filter(|i| !outer.contains(i)) {
        // The smallest outer shell holding a point of this one; vertices
        // shared with an outer shell lie on it and say nothing.
        let points: Vec<DVec3> = geo[i].1.iter().flatten().copied().collect();
        let mut best = outer[0];
        for &o in outer.iter().rev() {
            if points
                .iter()
                .find_map(|&p| inside(p, &geo[o].1, scale))
                .unwrap_or(false)
            {
                best = o;
                break;
            }
        }
        owner[i] = best;
    }
    let mut made = Vec::new();
    for &o in &outer[1..] {
        let moved: Vec<ShellId> = (0..shells.len())
            .filter(|&i| i == o || (owner[i] == o && !outer.contains(&i)))
            .map(|i| shells[i])
            .collect();
        made.push(model.split_region(r, &moved)?);
    }
    Ok(made)
}
