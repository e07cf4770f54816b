//! Pave hole (MMT "Processing Operators"): find the closed loops of lamina
//! edges — the rims of holes in dangling sheets, or of an open sheet that
//! would close a volume off — and fill each with triangles, so a fault or
//! a horizon becomes a closed partition where the user asks.
//!
//! Each loop is triangulated in its best-fit plane (ear clipping with
//! holes' rule, [`triangulate_with_holes`]); the new faces take the kind
//! and fault of the sheet they close and run the rim opposite to it, so
//! the sheet stays consistently oriented. A patch that would cut through
//! a face of its region (exact triangle–triangle test, shared vertices
//! and edges allowed), or that covers its own sheet (the rim of a flat
//! floating sheet), is not made and is reported. When the new faces close
//! a volume off, the region is split (by the volumes pass of `ops`).
//!
//! ```
//! use terrane::ops::pave::{pave, Options};
//! let (mut m, r) = terrane::mesh::testing::unit_cube();
//! // No lamina edge: nothing to pave.
//! let p = pave(&mut m, &Options::default()).unwrap();
//! assert!(p.paved.is_empty() && p.new_regions.is_empty());
//! # let _ = r;
//! ```

use std::collections::{BTreeSet, HashMap};

use glam::DVec3;

use super::OpsError;
use crate::geom::intersect::triangles_meet_improperly;
use crate::geom::polygon::triangulate_with_holes;
use crate::topology::{FaceId, Model, RegionId, VertexId};

/// Which holes to pave.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Only holes inside this region (every region when `None`).
    pub region: Option<RegionId>,
}

/// One paved hole.
#[derive(Clone, Debug, PartialEq)]
pub struct Hole {
    /// The region it lies in.
    pub region: RegionId,
    /// Its rim, in order.
    pub rim: Vec<VertexId>,
    /// The faces made.
    pub faces: Vec<FaceId>,
    /// Their area.
    pub area: f64,
}

/// What paving did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Paved {
    /// The holes filled.
    pub paved: Vec<Hole>,
    /// Closed rims left open, with the reason.
    pub refused: Vec<(Vec<VertexId>, String)>,
    /// Open chains of lamina edges (a fault's tip line): not holes.
    pub open_chains: usize,
    /// Regions split off because a patch closed a volume.
    pub new_regions: Vec<RegionId>,
}

/// Paves the holes `opts` selects (see the module docs).
pub fn pave(model: &mut Model, opts: &Options) -> Result<Paved, OpsError> {
    if let Some(r) = opts.region {
        if !model.topology().has_region(r) {
            return Err(OpsError::NoRegion(r.0));
        }
    }
    // Rims are chained region by region: a sheet that crosses a contact
    // has a closed rim made of open tip lines in two regions, which is no
    // hole of either (paving it would cut through the contact).
    let t = model.topology();
    let mut rim_edges: std::collections::BTreeMap<RegionId, Vec<(VertexId, VertexId)>> =
        std::collections::BTreeMap::new();
    for e in t.lamina_edges() {
        let [a, b] = t.edge_vertices(e);
        let (front, _) = t.face_regions(t.edge_faces(e)[0]);
        rim_edges
            .entry(front)
            .or_default()
            .push((a.min(b), a.max(b)));
    }
    let rims: Vec<(Vec<VertexId>, bool)> = rim_edges
        .values()
        .flat_map(|edges| super::chains(edges))
        .collect();
    let mut out = Paved::default();
    let mut touched = BTreeSet::new();
    for (rim, closed) in rims {
        if !closed || rim.len() < 3 {
            out.open_chains += 1;
            continue;
        }
        let t = model.topology();
        let e0 = t
            .find_edge(rim[0], rim[1])
            .ok_or_else(|| OpsError::Geometry("a rim edge vanished".into()))?;
        let sheet = t.edge_faces(e0)[0];
        let (region, back) = t.face_regions(sheet);
        if region != back || opts.region.is_some_and(|r| r != region) {
            continue;
        }
        // Run the rim opposite to the sheet along its first edge.
        let along = face_runs(model, sheet, rim[0], rim[1]);
        let rim: Vec<VertexId> = if along {
            rim.iter().rev().copied().collect()
        } else {
            rim
        };
        let made = patch(model, region, &rim)?
            .and_then(|tris| match lens_volume(model, sheet, &rim, &tris) {
                Some((v, a)) if v.abs() <= FLAT_LENS * a.powf(1.5) => Err(format!(
                    "the patch would cover its own sheet (sheet and patch enclose {v:.3e} m³ under {a:.3e} m² of sheet)"
                )),
                _ => Ok(tris),
            });
        match made {
            Err(why) => out.refused.push((rim, why)),
            Ok(tris) => {
                let kind = *model.attributes().face_kind.get(sheet);
                let fault = model.face_fault(sheet);
                let mut faces = Vec::new();
                let mut area = 0.0;
                for tri in tris {
                    let f = model.add_face_of_kind(&tri, region, region, kind)?;
                    model.set_face_fault(f, fault)?;
                    area += model.face_area(f).unwrap_or(0.0);
                    faces.push(f);
                }
                touched.insert(region);
                out.paved.push(Hole {
                    region,
                    rim,
                    faces,
                    area,
                });
            }
        }
    }
    for r in touched {
        out.new_regions
            .extend(super::volumes::split_volumes(model, r)?);
    }
    Ok(out)
}

/// A patch and the sheet whose whole boundary it closes enclose less
/// than this times the sheet's area to the power 3/2: a lens thinner than
/// 10⁻⁹ of its width is the sheet covered by itself. The exact triangle
/// tests of [`patch`] catch that only when the sheet is exactly planar,
/// but a sheet cut by contacts has vertices rounded off its plane.
const FLAT_LENS: f64 = 1e-9;

/// When the dangling sheet through `sheet` is bounded by `rim` alone (its
/// faces joined by edges of two dangling faces, every lamina edge on the
/// rim), the signed volume that the sheet and the patch `tris` enclose
/// (the patch runs the rim opposite to the sheet, so together they are
/// one oriented closed surface) and the sheet's area; `None` when the
/// sheet branches (an edge of three or more faces, or one shared with a
/// face that is not dangling) or has lamina edges off the rim.
fn lens_volume(
    model: &Model,
    sheet: FaceId,
    rim: &[VertexId],
    tris: &[[VertexId; 3]],
) -> Option<(f64, f64)> {
    let t = model.topology();
    let rim_edges: BTreeSet<(VertexId, VertexId)> = (0..rim.len())
        .map(|k| {
            let (a, b) = (rim[k], rim[(k + 1) % rim.len()]);
            (a.min(b), a.max(b))
        })
        .collect();
    // Faces with their orientation against `sheet` (+1 runs alike).
    let mut sign: HashMap<FaceId, f64> = HashMap::from([(sheet, 1.0)]);
    let mut stack = vec![sheet];
    while let Some(f) = stack.pop() {
        for lp in t.face_loops(f) {
            for k in 0..lp.len() {
                let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
                let faces = t.edge_faces(t.find_edge(a, b)?);
                match faces.as_slice() {
                    [_] => {
                        if !rim_edges.contains(&(a.min(b), a.max(b))) {
                            return None;
                        }
                    }
                    [x, y] => {
                        let g = if *x == f { *y } else { *x };
                        if !t.is_dangling(g) {
                            return None;
                        }
                        // Consistent neighbours run a shared edge oppositely.
                        let s = if face_runs(model, g, a, b) {
                            -sign[&f]
                        } else {
                            sign[&f]
                        };
                        if let Some(&old) = sign.get(&g) {
                            if old != s {
                                return None;
                            }
                        } else {
                            sign.insert(g, s);
                            stack.push(g);
                        }
                    }
                    _ => return None,
                }
            }
        }
    }
    let o = model.position(rim[0])?;
    let det = |p: [VertexId; 3]| -> Option<f64> {
        let [a, b, c] = [p[0], p[1], p[2]].map(|v| model.position(v).map(|x| x - o));
        Some(a?.dot(b?.cross(c?)) / 6.0)
    };
    let mut volume = 0.0;
    let mut area = 0.0;
    for (&f, &s) in &sign {
        area += model.face_area(f)?;
        for lp in t.face_loops(f) {
            for k in 1..lp.len().saturating_sub(1) {
                volume += s * det([lp[0], lp[k], lp[k + 1]])?;
            }
        }
    }
    for &tri in tris {
        volume += det(tri)?;
    }
    Some((volume, area))
}

/// Whether face `f`'s loop runs `a → b`.
fn face_runs(model: &Model, f: FaceId, a: VertexId, b: VertexId) -> bool {
    model
        .topology()
        .face_loops(f)
        .iter()
        .any(|lp| (0..lp.len()).any(|k| lp[k] == a && lp[(k + 1) % lp.len()] == b))
}

/// The triangles filling `rim` inside `region`, or why none can.
#[allow(clippy::type_complexity)]
fn patch(
    model: &Model,
    region: RegionId,
    rim: &[VertexId],
) -> Result<Result<Vec<[VertexId; 3]>, String>, OpsError> {
    let t = model.topology();
    let mut index: HashMap<VertexId, u32> = HashMap::new();
    let mut pts: Vec<DVec3> = Vec::new();
    let mut id = |v: VertexId, pts: &mut Vec<DVec3>| -> Result<u32, OpsError> {
        if let Some(&i) = index.get(&v) {
            return Ok(i);
        }
        let p = model
            .position(v)
            .ok_or_else(|| OpsError::Geometry(format!("vertex {v:?} has no position")))?;
        pts.push(p);
        index.insert(v, pts.len() as u32 - 1);
        Ok(pts.len() as u32 - 1)
    };
    let ring: Vec<u32> = rim
        .iter()
        .map(|&v| id(v, &mut pts))
        .collect::<Result<_, _>>()?;
    let tris = triangulate_with_holes(&pts, std::slice::from_ref(&ring));
    if tris.len() != rim.len() - 2 {
        return Ok(Err(format!(
            "its rim of {} vertices does not triangulate in its plane",
            rim.len()
        )));
    }
    // Every face of the region, triangulated, against every new triangle.
    let mut existing = Vec::new();
    for f in t.region_faces(region) {
        let loops: Vec<Vec<u32>> = t
            .face_loops(f)
            .iter()
            .map(|lp| lp.iter().map(|&v| id(v, &mut pts)).collect())
            .collect::<Result<_, _>>()?;
        existing.extend(triangulate_with_holes(&pts, &loops));
    }
    for &n in &tris {
        if existing
            .iter()
            .any(|&e| triangles_meet_improperly(&pts, n, e))
        {
            return Ok(Err(
                "the patch would cut or cover a face of its region (a flat sheet's own rim, or a face in the way)".into(),
            ));
        }
    }
    let vid: Vec<VertexId> = rim.to_vec();
    Ok(Ok(tris
        .into_iter()
        .map(|tri| tri.map(|i| vid[i as usize]))
        .collect()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::Change;

    /// The unit cube holding an open box [0.25, 0.75]³ without its top, a
    /// dangling sheet (a fault) of five squares.
    fn open_box() -> (Model, RegionId) {
        let (mut m, r) = crate::mesh::testing::unit_cube();
        let c = |x: usize, y: usize, z: usize| {
            DVec3::new(
                0.25 + 0.5 * x as f64,
                0.25 + 0.5 * y as f64,
                0.25 + 0.5 * z as f64,
            )
        };
        let mut v = HashMap::new();
        for x in 0..2 {
            for y in 0..2 {
                for z in 0..2 {
                    v.insert((x, y, z), m.add_vertex(c(x, y, z)));
                }
            }
        }
        let q = |a: (usize, usize, usize), b, cc, d| [v[&a], v[&b], v[&cc], v[&d]];
        let fault = m.add_fault("box");
        for face in [
            q((0, 0, 0), (0, 1, 0), (1, 1, 0), (1, 0, 0)),
            q((0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1)),
            q((1, 0, 0), (1, 1, 0), (1, 1, 1), (1, 0, 1)),
            q((1, 1, 0), (0, 1, 0), (0, 1, 1), (1, 1, 1)),
            q((0, 1, 0), (0, 0, 0), (0, 0, 1), (0, 1, 1)),
        ] {
            let f = m.add_face(&face, r, r).unwrap();
            m.set_face_fault(f, Some(fault)).unwrap();
        }
        m.sort_radial_all().unwrap();
        m.validate().unwrap();
        (m, r)
    }

    #[test]
    fn paving_the_top_of_an_open_box_closes_a_region_off() {
        let (mut m, r) = open_box();
        let before = Change::snapshot(&m);
        let p = pave(&mut m, &Options::default()).unwrap();
        m.validate().unwrap();
        assert_eq!(p.paved.len(), 1);
        assert_eq!(p.paved[0].faces.len(), 2);
        assert!((p.paved[0].area - 0.25).abs() < 1e-12);
        assert_eq!(p.new_regions.len(), 1);
        let inner = p.new_regions[0];
        assert!((m.region_volume(inner).unwrap() - 0.125).abs() < 1e-12);
        assert!((m.region_volume(r).unwrap() - 0.875).abs() < 1e-12);
        assert_eq!(m.formation(inner), m.formation(r));
        // The closed-off box floats inside r: r gains a cavity shell,
        // one more than a box of balls.
        let c = before.to(&m);
        assert_eq!(
            (c.regions, c.dangling, c.box_characteristic),
            ((1, 2), (5, 0), 2)
        );
        assert!(c.euler_ok);
        // Nothing is left to pave.
        let again = pave(&mut m, &Options::default()).unwrap();
        assert!(again.paved.is_empty());
    }

    #[test]
    fn the_rim_of_a_flat_floating_sheet_is_not_paved() {
        let (mut m, r) = crate::mesh::testing::unit_cube();
        let v: Vec<_> = [(0.25, 0.25), (0.75, 0.25), (0.5, 0.75)]
            .iter()
            .map(|&(x, y)| m.add_vertex(DVec3::new(x, y, 0.5)))
            .collect();
        m.add_face(&v, r, r).unwrap();
        let p = pave(&mut m, &Options::default()).unwrap();
        assert!(p.paved.is_empty());
        assert_eq!(p.refused.len(), 1);
        m.validate().unwrap();
        assert!(pave(
            &mut m,
            &Options {
                region: Some(RegionId(7))
            }
        )
        .is_err());
    }

    /// A small fault disc across the upper contact of a layered block:
    /// its rim is one closed curve, but in each layer it is an open tip
    /// line ending on the contact, so there is no hole to pave.
    #[test]
    fn the_rim_of_a_fault_across_a_contact_is_two_tip_lines() {
        let (mut m, _) = crate::mesh::testing::layered_block(3);
        // Contact z = 2.125 - y/16 is at 1.9375 for y = 3; the square
        // spans z 1.8 to 2.1 there.
        let q = [
            (1.5, 2.6, 1.8),
            (2.5, 2.6, 1.8),
            (2.5, 3.4, 2.1),
            (1.5, 3.4, 2.1),
        ]
        .map(|(x, y, z)| DVec3::new(x, y, z));
        let s = crate::data::TriSurface {
            vertices: q.to_vec(),
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        };
        let bounds = crate::geom::Aabb {
            min: DVec3::ZERO,
            max: DVec3::new(4.0, 4.0, 3.0),
        };
        let kind = crate::ops::insert::Kind::Fault;
        crate::ops::insert::insert_surface(&mut m, &s, &bounds, kind, "F").unwrap();
        m.validate().unwrap();
        let before = m.clone();
        let p = pave(&mut m, &Options::default()).unwrap();
        m.validate().unwrap();
        assert!(p.paved.is_empty() && p.refused.is_empty());
        assert_eq!(p.open_chains, 2);
        assert!(m == before);
    }

    /// A floating square sheet of four triangles whose centre is rounded
    /// off the plane of its rim by 10⁻¹³: the patch of its rim would be
    /// the sheet again, a lens 10⁻¹³ thick, and is refused. (An exactly
    /// planar sheet is refused by the triangle tests already.)
    #[test]
    fn the_rim_of_a_nearly_flat_sheet_is_not_paved() {
        let (mut m, r) = crate::mesh::testing::unit_cube();
        let v: Vec<_> = [(0.25, 0.25), (0.75, 0.25), (0.75, 0.75), (0.25, 0.75)]
            .iter()
            .map(|&(x, y)| m.add_vertex(DVec3::new(x, y, 0.5)))
            .collect();
        let c = m.add_vertex(DVec3::new(0.5, 0.5, 0.5 + 1e-13));
        for k in 0..4 {
            m.add_face(&[v[k], v[(k + 1) % 4], c], r, r).unwrap();
        }
        m.validate().unwrap();
        let p = pave(&mut m, &Options::default()).unwrap();
        assert!(p.paved.is_empty());
        assert_eq!(p.refused.len(), 1);
        assert!(
            p.refused[0].1.contains("cover its own sheet"),
            "{}",
            p.refused[0].1
        );
        m.validate().unwrap();
        // Lifted by a tenth instead, the sheet is a shallow pyramid, and
        // the patch closes it off (volume ¼ · 0.1 / 3).
        m.set_position(c, DVec3::new(0.5, 0.5, 0.6)).unwrap();
        let p = pave(&mut m, &Options::default()).unwrap();
        m.validate().unwrap();
        assert_eq!(p.new_regions.len(), 1);
        let v = m.region_volume(p.new_regions[0]).unwrap();
        assert!((v - 0.25 * 0.1 / 3.0).abs() < 1e-12, "{v}");
    }
}
