//! Small-region aggregation (MMT "Processing Operators"): regions below a
//! volume or a thickness are absorbed into the neighbour they share the
//! largest area with, which keeps its formation; faults between them stay
//! as dangling faces ([`super::merge`]).
//!
//! The thickness of a region is estimated as `2V / A` (volume over half
//! its boundary area): exact for a slab whose sides are small next to its
//! faces, and smaller than the true thickness otherwise, so a threshold
//! on it removes thin slivers and small blobs alike. Regions are taken
//! smallest first; a region that grew by absorbing is measured again.
//! The exterior never absorbs (a region touching only the box and
//! exterior stays), and neighbours across fault faces only are skipped.
//!
//! Face patches below an area go the same way one level down
//! ([`merge_small_faces`]): into the neighbouring face of the same
//! interface they share the longest edge with, where the merged face stays
//! convex and planar within a tolerance (the most the surface may move).
//!
//! ```
//! use terrane::mesh::testing::layered_block;
//! use terrane::ops::aggregate::{aggregate, Threshold};
//! let (mut m, r) = layered_block(3);
//! // Every layer holds 16 m³; ask for 20: two of them go.
//! let a = aggregate(&mut m, &Threshold { volume: 20.0, thickness: 0.0 }).unwrap();
//! assert_eq!(a.absorbed.len(), 2);
//! assert_eq!(m.topology().num_regions(), 2);
//! m.validate().unwrap();
//! ```

use std::collections::BTreeMap;

use super::OpsError;
use crate::data::FormationId;
use crate::topology::{FaceKind, Model, RegionId};
use glam::DVec3;

/// What is small.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Threshold {
    /// Regions of a smaller volume (m³) are absorbed.
    pub volume: f64,
    /// Regions of a smaller thickness estimate `2V/A` (m) are absorbed.
    pub thickness: f64,
}

/// One absorbed region.
#[derive(Clone, Debug, PartialEq)]
pub struct Absorbed {
    /// The region that went.
    pub region: RegionId,
    /// Its formation.
    pub formation: Option<FormationId>,
    /// Its volume.
    pub volume: f64,
    /// Its thickness estimate.
    pub thickness: f64,
    /// The region that took it in.
    pub into: RegionId,
    /// That region's formation, now the formation of the volume.
    pub into_formation: Option<FormationId>,
    /// The area they shared.
    pub shared_area: f64,
}

/// What aggregation did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Aggregated {
    /// The absorbed regions, in the order they went.
    pub absorbed: Vec<Absorbed>,
    /// Regions below the threshold that could not go (no neighbour but
    /// the exterior, or only across faults).
    pub kept: Vec<RegionId>,
    /// Volume gained (positive) or lost per formation.
    pub volume_change: BTreeMap<Option<FormationId>, f64>,
}

impl Aggregated {
    /// The region a region of the input model is part of now (itself
    /// when it was not absorbed).
    pub fn now(&self, r: RegionId) -> RegionId {
        let mut r = r;
        // Absorptions are in order: follow each once.
        for a in &self.absorbed {
            if a.region == r {
                r = a.into;
            }
        }
        r
    }
}

/// What merging small faces did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FacesMerged {
    /// Faces absorbed into a neighbour.
    pub merged: usize,
    /// Faces below the area left as they are (no neighbour of the same
    /// two regions, kind and fault that stays planar and convex with them).
    pub kept: usize,
    /// The largest distance of a vertex from its merged face's plane.
    pub max_offset: f64,
}

/// Face patches below `min_area` (m²) are absorbed into the neighbouring
/// face of the same interface (same regions on the same sides, same kind
/// and fault) they share the longest edge with, by the Euler operator
/// KEF ([`Model::merge_faces`]). A merge is made only where the merged
/// face stays convex in its plane and every vertex lies within
/// `tolerance` (m) of that plane, so point location on the model, which
/// fans faces, sees the surface move by at most `tolerance`; a face with
/// holes, or sharing more than one edge with the neighbour, is left.
/// Smallest faces first, until none can go.
///
/// ```
/// use terrane::ops::aggregate::merge_small_faces;
/// let (mut m, _) = terrane::mesh::testing::stacked_boxes();
/// let f = m.topology().faces().next().unwrap();
/// let v = m.topology().face_vertices(f);
/// m.split_face(f, v[0], v[2]).unwrap(); // two coplanar triangles
/// let n = m.topology().num_faces();
/// let r = merge_small_faces(&mut m, 1.0, 1e-9).unwrap();
/// assert_eq!((r.merged, m.topology().num_faces()), (1, n - 1));
/// m.validate().unwrap();
/// ```
pub fn merge_small_faces(
    model: &mut Model,
    min_area: f64,
    tolerance: f64,
) -> Result<FacesMerged, OpsError> {
    if !(min_area >= 0.0 && min_area.is_finite() && tolerance >= 0.0 && tolerance.is_finite()) {
        return Err(OpsError::Option(format!(
            "face merging needs a finite area >= 0 and tolerance >= 0 (area {min_area}, tolerance {tolerance})"
        )));
    }
    let mut out = FacesMerged::default();
    let mut stuck = std::collections::BTreeSet::new();
    loop {
        let t = model.topology();
        let mut small: Vec<(f64, crate::topology::FaceId)> = t
            .faces()
            .filter(|f| !stuck.contains(f))
            .filter_map(|f| model.face_area(f).map(|a| (a, f)))
            .filter(|&(a, _)| a < min_area)
            .collect();
        small.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let Some(&(_, f)) = small.first() else { break };
        match best_merge(model, f, tolerance) {
            Some((e, offset)) => {
                let g = model.merge_faces(e)?;
                model.refit_plane(g);
                out.merged += 1;
                out.max_offset = out.max_offset.max(offset);
            }
            None => {
                stuck.insert(f);
            }
        }
    }
    out.kept = stuck.len();
    Ok(out)
}

/// The edge to merge `f` across and the merged face's planarity offset,
/// or `None` (see [`merge_small_faces`]).
fn best_merge(
    model: &Model,
    f: crate::topology::FaceId,
    tol: f64,
) -> Option<(crate::topology::EdgeId, f64)> {
    use crate::geom::intersect::{orient2d, Projection};
    use crate::geom::predicates::Sign;
    let t = model.topology();
    let loops = t.face_loops(f);
    if loops.len() != 1 {
        return None;
    }
    let fv = &loops[0];
    let key = |x| {
        (
            t.face_regions(x),
            *model.attributes().face_kind.get(x),
            model.face_fault(x),
        )
    };
    let mut best: Option<(f64, crate::topology::EdgeId, f64)> = None;
    for i in 0..fv.len() {
        let (a, b) = (fv[i], fv[(i + 1) % fv.len()]);
        let e = t.find_edge(a, b)?;
        let faces = t.edge_faces(e);
        if faces.len() != 2 {
            continue;
        }
        let g = if faces[0] == f { faces[1] } else { faces[0] };
        if g == f || key(g) != key(f) {
            continue;
        }
        let gl = t.face_loops(g);
        if gl.len() != 1 {
            continue;
        }
        let gv = &gl[0];
        // Exactly one shared edge.
        let shared = (0..gv.len())
            .filter(|&j| {
                let (c, d) = (gv[j], gv[(j + 1) % gv.len()]);
                (0..fv.len()).any(|k| {
                    let (p, q) = (fv[k], fv[(k + 1) % fv.len()]);
                    (p, q) == (c, d) || (p, q) == (d, c)
                })
            })
            .count();
        if shared != 1 {
            continue;
        }
        // The merged loop: g's loop with f's other vertices spliced in
        // across the shared edge, in g's direction.
        let j = (0..gv.len()).find(|&j| {
            let (c, d) = (gv[j], gv[(j + 1) % gv.len()]);
            (c, d) == (a, b) || (c, d) == (b, a)
        })?;
        let (c, d) = (gv[j], gv[(j + 1) % gv.len()]);
        // f runs the shared edge the other way (same regions, same sides).
        let k = (0..fv.len()).find(|&k| fv[k] == d && fv[(k + 1) % fv.len()] == c)?;
        let mut merged: Vec<_> = Vec::new();
        for m in 0..gv.len() {
            merged.push(gv[(j + 1 + m) % gv.len()]);
        }
        // merged runs d … c; append f's vertices after c up to before d.
        for m in 2..fv.len() {
            merged.push(fv[(k + m) % fv.len()]);
        }
        let pts: Option<Vec<DVec3>> = merged.iter().map(|&v| model.position(v)).collect();
        let pts = pts?;
        let n = crate::geom::polygon::newell(&pts);
        if n.length_squared() == 0.0 {
            continue;
        }
        let nn = n.normalize();
        let c0 = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
        let offset = pts
            .iter()
            .map(|p| (*p - c0).dot(nn).abs())
            .fold(0.0, f64::max);
        if offset > tol {
            continue;
        }
        let proj = Projection::dominant(n);
        let p2: Vec<_> = pts.iter().map(|&p| proj.apply(p)).collect();
        let turns: Vec<Sign> = (0..p2.len())
            .map(|i| orient2d(p2[i], p2[(i + 1) % p2.len()], p2[(i + 2) % p2.len()]))
            .collect();
        let convex = !(turns.contains(&Sign::Positive) && turns.contains(&Sign::Negative));
        if !convex {
            continue;
        }
        let len = model.position(a)?.distance(model.position(b)?);
        if best.is_none_or(|(l, _, _)| len > l) {
            best = Some((len, e, offset));
        }
    }
    best.map(|(_, e, o)| (e, o))
}

/// An observed site whose formation changed by aggregation.
#[derive(Clone, Debug, PartialEq)]
pub struct SiteChange {
    /// Index of the site in the site list.
    pub site: usize,
    /// The region it was in.
    pub region: RegionId,
    /// Its formation before.
    pub from: Option<FormationId>,
    /// Its formation after.
    pub to: Option<FormationId>,
}

/// The sites (world coordinates) whose formation `report` changed, found
/// by exact point location in `before`, the model as it was before the
/// aggregation: each site's region, followed to the region that absorbed
/// it (aggregation moves no face, so that is exact).
pub fn changed_sites(
    before: &Model,
    formations: &crate::data::FormationTable,
    bounds: &crate::geom::Aabb,
    sites: &[glam::DVec3],
    report: &Aggregated,
) -> Result<Vec<SiteChange>, OpsError> {
    if report.absorbed.is_empty() {
        return Ok(Vec::new());
    }
    let loc = crate::query::ModelLocator::new(before, formations, bounds)?;
    let formation_now: BTreeMap<RegionId, Option<FormationId>> = report
        .absorbed
        .iter()
        .map(|a| (a.region, before.formation(report.now(a.region))))
        .collect();
    let mut out = Vec::new();
    for (i, l) in loc.locate(sites).into_iter().enumerate() {
        let Some(l) = l else { continue };
        if let Some(&to) = formation_now.get(&l.region) {
            if to != l.formation {
                out.push(SiteChange {
                    site: i,
                    region: l.region,
                    from: l.formation,
                    to,
                });
            }
        }
    }
    Ok(out)
}

/// Volume and boundary area of `r`.
fn measure(model: &Model, r: RegionId) -> (f64, f64) {
    let t = model.topology();
    let area: f64 = t
        .region_faces(r)
        .into_iter()
        .map(|f| {
            let a = model.face_area(f).unwrap_or(0.0);
            // A dangling face is boundary on both sides.
            if t.is_dangling(f) {
                2.0 * a
            } else {
                a
            }
        })
        .sum();
    (model.region_volume(r).unwrap_or(0.0), area)
}

fn small(th: &Threshold, v: f64, a: f64) -> bool {
    v < th.volume || (a > 0.0 && 2.0 * v / a < th.thickness)
}

/// Absorbs every small region (see the module docs).
pub fn aggregate(model: &mut Model, th: &Threshold) -> Result<Aggregated, OpsError> {
    if !(th.volume >= 0.0
        && th.thickness >= 0.0
        && th.volume.is_finite()
        && th.thickness.is_finite())
    {
        return Err(OpsError::Option(format!(
            "aggregation thresholds must be finite and >= 0 (volume {}, thickness {})",
            th.volume, th.thickness
        )));
    }
    let mut out = Aggregated::default();
    let mut stuck = std::collections::BTreeSet::new();
    loop {
        let t = model.topology();
        // The smallest small region not known to be stuck.
        let mut cand: Option<(f64, f64, RegionId)> = None;
        for r in t
            .regions()
            .filter(|&r| r != RegionId::EXTERIOR && !stuck.contains(&r))
        {
            let (v, a) = measure(model, r);
            if small(th, v, a) && cand.is_none_or(|c| (v, r) < (c.0, c.2)) {
                cand = Some((v, a, r));
            }
        }
        let Some((v, a, r)) = cand else { break };
        // The neighbour sharing the largest area through non-fault faces.
        let mut shared: BTreeMap<RegionId, f64> = BTreeMap::new();
        for f in t.region_faces(r) {
            let (x, y) = t.face_regions(f);
            let other = if x == r { y } else { x };
            if other == r
                || other == RegionId::EXTERIOR
                || *model.attributes().face_kind.get(f) == FaceKind::Fault
            {
                continue;
            }
            *shared.entry(other).or_default() += model.face_area(f).unwrap_or(0.0);
        }
        let Some((&into, &area)) = shared
            .iter()
            .max_by(|x, y| x.1.total_cmp(y.1).then(y.0.cmp(x.0)))
        else {
            stuck.insert(r);
            continue;
        };
        let (fr, fi) = (model.formation(r), model.formation(into));
        super::merge::absorb(model, into, r)?;
        if fr != fi {
            *out.volume_change.entry(fr).or_default() -= v;
            *out.volume_change.entry(fi).or_default() += v;
        }
        out.absorbed.push(Absorbed {
            region: r,
            formation: fr,
            volume: v,
            thickness: if a > 0.0 { 2.0 * v / a } else { 0.0 },
            into,
            into_formation: fi,
            shared_area: area,
        });
        // The grown region may have become large enough, or a region
        // stuck before may now have a neighbour: look again.
        stuck.clear();
    }
    out.kept = stuck.into_iter().collect();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::testing::{prism_stack, square, Surface};
    use crate::ops::Change;

    /// Layers 0..3 of thickness 1, 0.01, 1 over a 4 × 4 footprint.
    fn thin_middle() -> (Model, Vec<RegionId>) {
        prism_stack(
            &square(4.0),
            &[
                Surface::flat(0.0),
                Surface::flat(1.0),
                Surface::flat(1.01),
                Surface::flat(2.01),
            ],
        )
    }

    #[test]
    fn a_thin_layer_goes_into_a_neighbour_and_the_volumes_move_with_it() {
        let (mut m, r) = thin_middle();
        let before = Change::snapshot(&m);
        let a = aggregate(
            &mut m,
            &Threshold {
                volume: 0.0,
                thickness: 0.05,
            },
        )
        .unwrap();
        m.validate().unwrap();
        assert_eq!(a.absorbed.len(), 1);
        let x = &a.absorbed[0];
        assert_eq!(x.region, r[1]);
        // 2V/A = 2·0.16 / (2·16 + 4·4·0.01) = 0.00998.
        assert!(
            (x.thickness - 0.32 / 32.16).abs() < 1e-12,
            "{}",
            x.thickness
        );
        // Both neighbours share 16 m²: the lower id wins the tie.
        assert_eq!(x.into, r[0]);
        assert!((a.volume_change[&Some(FormationId(1))] + 0.16).abs() < 1e-12);
        assert!((a.volume_change[&Some(FormationId(0))] - 0.16).abs() < 1e-12);
        assert!((m.region_volume(r[0]).unwrap() - 16.16).abs() < 1e-9);
        assert_eq!(a.now(r[1]), r[0]);
        let c = before.to(&m);
        assert_eq!((c.regions, c.box_characteristic), ((3, 2), 1));
        assert!(c.euler_ok);
        // No region is below the threshold any more.
        for r in m.topology().regions().filter(|&r| r != RegionId::EXTERIOR) {
            let (v, ar) = measure(&m, r);
            assert!(!small(
                &Threshold {
                    volume: 0.0,
                    thickness: 0.05
                },
                v,
                ar
            ));
        }
        assert!(aggregate(
            &mut m,
            &Threshold {
                volume: -1.0,
                thickness: 0.0
            }
        )
        .is_err());
    }

    #[test]
    fn a_region_alone_in_the_box_stays() {
        let (mut m, r) = crate::mesh::testing::unit_cube();
        let a = aggregate(
            &mut m,
            &Threshold {
                volume: 10.0,
                thickness: 0.0,
            },
        )
        .unwrap();
        assert!(a.absorbed.is_empty());
        assert_eq!(a.kept, vec![r]);
    }
}
