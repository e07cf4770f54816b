//! The generalised winding number of a model's regions: an answer to
//! "which region holds this point" that uses no ray and no tie rule (a
//! sum of solid angles over the faces), to check the ray-shooting queries
//! against.
#![allow(dead_code)]

use glam::DVec3;
use terrane::topology::{Model, RegionId};

/// A fan triangle of a face with the regions in front of (the side its
/// loop's normal points to) and behind it.
pub type Oriented = ([DVec3; 3], RegionId, RegionId);

/// Every face as fan triangles, world coordinates.
pub fn oriented_triangles(m: &Model) -> Vec<Oriented> {
    let mut out = Vec::new();
    for f in m.topology().faces() {
        let ring: Vec<DVec3> = m.topology().face_loops(f)[0]
            .iter()
            .map(|&v| m.world_position(v).unwrap())
            .collect();
        let (front, back) = m.topology().face_regions(f);
        for i in 1..ring.len() - 1 {
            out.push(([ring[0], ring[i], ring[i + 1]], front, back));
        }
    }
    out
}

/// Solid angle of triangle `t` seen from `p` (Van Oosterom & Strackee
/// 1983), positive when its normal points away from `p`.
pub fn solid_angle(t: &[DVec3; 3], p: DVec3) -> f64 {
    let (a, b, c) = (t[0] - p, t[1] - p, t[2] - p);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let det = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * det.atan2(den)
}

/// The winding number of each region's boundary around `p`: 1 inside
/// the region, 0 outside (regions indexed by handle).
pub fn winding(tris: &[Oriented], regions: usize, p: DVec3) -> Vec<f64> {
    let mut w = vec![0.0; regions];
    for (t, front, back) in tris {
        let o = solid_angle(t, p) / (4.0 * std::f64::consts::PI);
        // The normal points out of `back` and into `front`.
        w[back.index()] += o;
        w[front.index()] -= o;
    }
    w
}

/// The rock region whose boundary winds once around `p`, else the
/// exterior; `None` for a point within reach of a face (a winding number
/// not near 0 or 1), which is not judged.
pub fn judged_region(m: &Model, tris: &[Oriented], p: DVec3) -> Option<RegionId> {
    let n = m.topology().regions().map(|g| g.index() + 1).max().unwrap();
    let w = winding(tris, n, p);
    let rock: Vec<_> = m
        .topology()
        .regions()
        .filter(|&g| g != RegionId::EXTERIOR)
        .collect();
    if rock
        .iter()
        .any(|g| w[g.index()] > 0.02 && w[g.index()] < 0.98)
    {
        return None;
    }
    Some(
        rock.into_iter()
            .find(|g| w[g.index()] >= 0.98)
            .unwrap_or(RegionId::EXTERIOR),
    )
}
