//! Incremental update (§4.4: "adding or correcting data is easily done by
//! simply inserting new sites").
//!
//! A new site changes exactly the cells of its Delaunay neighbours: a
//! Voronoi face `(a, b)` changes only if a cell around the edge `a–b` was
//! destroyed, and every destroyed cell is replaced by cells holding the new
//! site, so `a` and `b` are neighbours of the new site afterwards. The
//! update therefore
//!
//! 1. inserts the sites into the triangulation (Bowyer–Watson, local) and
//!    the mirrors their own cells need (older sites' cells only shrink);
//! 2. recomputes the Voronoi faces of the *affected* points (the new ones
//!    and their neighbours) and replaces their records;
//! 3. recolours fault sites and recomputes the region partition from the
//!    records (a union–find over the stored pairs, no geometry);
//! 4. if no colour changed and the partition of the old sites into regions
//!    is the same (no regions merged, split or created), edits the Radial
//!    Edge model locally: kills the faces of the affected pairs and adds
//!    their new faces, sorting the radial order of their edges; otherwise
//!    rebuilds the model's faces from the records (the geometry is not
//!    recomputed).
//!
//! Either way the model equals a reconstruction from all the sites: the
//! same regions, the same faces, the same volumes (the Voronoi vertices
//! are keyed and placed independently of the insertion history, see
//! [`dual`](super::dual)). The snapshot and the scan for the cells of the
//! affected points are linear in the size of the triangulation, but cheap
//! next to the geometry.

use super::labels::Label;
use super::{dual, Point, ReconstructError, Reconstruction};
use crate::discretize::Site;
use crate::topology::{FaceId, RegionId};
use glam::DVec3;
use std::collections::{HashMap, HashSet};

/// What an insertion did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct UpdateReport {
    /// Sites inserted into the model.
    pub inserted: usize,
    /// Sites moved.
    pub moved: usize,
    /// Sites on or outside the box, not used.
    pub outside: usize,
    /// Mirrors added.
    pub mirrors: usize,
    /// Points whose cells changed.
    pub affected: usize,
    /// Model faces removed and added.
    pub faces_removed: usize,
    /// Model faces added.
    pub faces_added: usize,
    /// The faces removed (ids of the model before the update): with
    /// [`UpdateReport::added_faces`], what an incremental consumer such as
    /// [`crate::gravity::model::ModelGravity::update`] must redo. Every
    /// other face kept its geometry and its regions.
    pub removed_faces: Vec<FaceId>,
    /// The faces added (ids of the model after the update).
    pub added_faces: Vec<FaceId>,
    /// Whether the model's faces had to be rebuilt (regions merged, split
    /// or created, or a fault site changed colour).
    pub rebuilt: bool,
}

pub(crate) fn insert_sites(
    r: &mut Reconstruction,
    sites: &[Site],
) -> Result<UpdateReport, ReconstructError> {
    for (i, s) in sites.iter().enumerate() {
        if r.formations.get(s.formation).is_none() {
            return Err(ReconstructError::UnknownFormation {
                site: r.sites.len() + i,
                formation: s.formation,
                provenance: s.observation.clone(),
            });
        }
        if !s.position.is_finite() {
            return Err(ReconstructError::NotFinite {
                site: r.sites.len() + i,
                provenance: s.observation.clone(),
            });
        }
    }
    let mut rep = UpdateReport::default();
    let first_new = r.state.points.len() as u32;
    let mirrors_before = r.report.mirrors;
    for s in sites {
        let idx = r.sites.len();
        r.sites.push(s.clone());
        r.state.site_point.push(None);
        let p = match super::admit(&r.frame, s) {
            super::Admitted::Inside(p) => p,
            super::Admitted::OnBox(p) => {
                r.report.sites_on_box += 1;
                p
            }
            super::Admitted::Outside => {
                rep.outside += 1;
                r.report.sites_outside += 1;
                continue;
            }
        };
        let ins = r.tri_mut().insert(p)?;
        debug_assert_eq!(ins.index as usize, r.state.points.len());
        r.state.site_point[idx] = Some(ins.index);
        r.state
            .push_point(Point::Site(idx as u32), &r.sites, &r.formations);
        rep.inserted += 1;
    }
    let new_sites: Vec<u32> = (first_new..r.state.points.len() as u32).collect();
    r.add_mirrors(&new_sites)?;
    rep.mirrors = r.report.mirrors - mirrors_before;
    r.state.mesh = r.tri_mut().snapshot()?;
    r.state.adjacency = Default::default();
    let is_new = |v: u32| v >= first_new;

    // Affected points: the new ones and their neighbours.
    let mut affected = vec![false; r.state.points.len()];
    mark_stars(&r.state.mesh, is_new, &mut affected);
    refresh(r, affected, first_new, &HashSet::new(), rep)
}

/// Marks every vertex of a cell that holds a point `changed` says, and of
/// every cell co-spherical with one (its Voronoi vertex is one cluster:
/// its key, and so the rings of all faces through it, may change).
fn mark_stars(
    mesh: &crate::delaunay::Tetrahedralization,
    changed: impl Fn(u32) -> bool,
    affected: &mut [bool],
) {
    for (c, t) in mesh.tetrahedra.iter().enumerate() {
        if t.iter().any(|&v| changed(v)) {
            for d in dual::cluster_cells(mesh, c as u32) {
                for &v in &mesh.tetrahedra[d as usize] {
                    affected[v as usize] = true;
                }
            }
        }
    }
}

/// Re-derives the records of the `affected` points from the current
/// snapshot and edits the model (or rebuilds its faces). Points at or
/// above `first_new` are new; Voronoi vertices whose key holds a `moved`
/// point have moved with it and are forgotten first.
fn refresh(
    r: &mut Reconstruction,
    affected: Vec<bool>,
    first_new: u32,
    moved: &HashSet<u32>,
    mut rep: UpdateReport,
) -> Result<UpdateReport, ReconstructError> {
    if !moved.is_empty() {
        let stale = |k: &dual::VertexKey| k.iter().any(|v| moved.contains(v));
        r.state.centres.retain(|k, _| !stale(k));
    }
    rep.affected = affected.iter().filter(|&&a| a).count();
    let mesh = &r.state.mesh;
    let cells: Vec<u32> = (0..mesh.tetrahedra.len() as u32)
        .filter(|&c| {
            mesh.tetrahedra[c as usize]
                .iter()
                .any(|&v| affected[v as usize])
        })
        .collect();
    let mut keys: HashMap<u32, dual::VertexKey> = HashMap::with_capacity(cells.len());
    for &c in &cells {
        if mesh.tetrahedra[c as usize]
            .iter()
            .any(|&v| r.state.labels[v as usize] != Label::Box)
        {
            keys.insert(c, dual::cluster_key(mesh, c));
        }
    }
    let mut edges = Vec::new();
    for &c in &cells {
        let t = mesh.tetrahedra[c as usize];
        for i in 0..4 {
            for j in i + 1..4 {
                let (a, b) = (t[i].min(t[j]), t[i].max(t[j]));
                if !(affected[a as usize] || affected[b as usize])
                    || r.state.edge_class(a, b) == super::EdgeClass::Skip
                    || !dual::is_first_cell(mesh, a, b, c)
                {
                    continue;
                }
                edges.push(r.state.edge(mesh, |x| keys[&x], a, b, c));
            }
        }
    }

    // Replace the records of the affected pairs.
    let touched = |p: &[u32; 2]| affected[p[0] as usize] || affected[p[1] as usize];
    let old_pairs: Vec<[u32; 2]> = r
        .state
        .records
        .keys()
        .filter(|p| touched(p))
        .copied()
        .collect();
    for p in &old_pairs {
        r.state.records.remove(p);
    }
    r.state.connect.retain(|p| !touched(p));
    let mut new_pairs = Vec::new();
    for e in edges {
        if let super::Edge::Record(p, _) = &e {
            new_pairs.push(*p);
        }
        r.state.apply_edge(e)?;
    }
    for p in &new_pairs {
        for k in &r.state.records[p] {
            if !r.state.centres.contains_key(k) {
                let c = dual::key_centre(&r.state.mesh.points, k);
                r.state.centres.insert(*k, c);
            }
        }
    }
    r.state.snap_box_vertices(&r.frame);

    // Colours and regions.
    let old_colour = std::mem::take(&mut r.state.colour);
    let old_region = std::mem::take(&mut r.state.region);
    let (recoloured, waves) = r.state.recolour()?;
    r.report.recoloured = recoloured;
    r.report.recolour_waves = waves;
    let same_colours = old_colour.iter().zip(&r.state.colour).all(|(a, b)| a == b);
    let mut scratch = crate::topology::Model::new();
    r.state.regions(&mut scratch);
    let partition = same_colours
        .then(|| same_partition(&old_region, &r.state.region, first_new as usize))
        .flatten();
    let Some(map) = partition else {
        rep.rebuilt = true;
        rep.removed_faces = r.model.topology.faces().collect();
        rep.faces_removed = rep.removed_faces.len();
        r.assemble()?;
        rep.added_faces = r.model.topology.faces().collect();
        rep.faces_added = rep.added_faces.len();
        return Ok(rep);
    };
    r.state.region = r.state.region.iter().map(|x| map[x]).collect();

    // Local edit of the model, as one bulk edit: the shells of the
    // regions it touches are rebuilt once at the end, not after every
    // face (that made a local edit as slow as a rebuild).
    let frame = r.frame;
    let st = &mut r.state;
    let kill: Vec<FaceId> = old_pairs
        .iter()
        .filter_map(|p| st.face_of.remove(p))
        .collect();
    rep.faces_removed = kill.len();
    rep.removed_faces = kill.clone();
    let added = r
        .model
        .bulk(|model| -> Result<Vec<FaceId>, ReconstructError> {
            model.kill_faces(&kill)?;
            // A moved point's Voronoi vertices lie elsewhere now, even under
            // the same key: every face through them was killed, drop the keys.
            st.vertex_of.retain(|k, v| {
                model.topology.has_vertex(*v) && !k.iter().any(|x| moved.contains(x))
            });
            let mut added = Vec::new();
            new_pairs.sort_unstable();
            for p in new_pairs {
                let Some((back, front, kind)) = st.face_kind(p[0], p[1]) else {
                    continue;
                };
                let ring = &st.records[&p];
                let vs: Vec<_> = ring
                    .iter()
                    .map(|k| {
                        *st.vertex_of
                            .entry(*k)
                            .or_insert_with(|| model.add_vertex(frame.to_model(st.centres[k])))
                    })
                    .collect();
                let f = model.add_face_of_kind(&vs, front, back, kind)?;
                st.name_fault(model, f, p[0], p[1])?;
                st.face_of.insert(p, f);
                added.push(f);
            }
            let mut around: HashSet<crate::topology::EdgeId> = HashSet::new();
            for &f in &added {
                for lp in model.topology.face_loops(f) {
                    for i in 0..lp.len() {
                        if let Some(e) = model.topology.find_edge(lp[i], lp[(i + 1) % lp.len()]) {
                            around.insert(e);
                        }
                    }
                }
            }
            let mut around: Vec<_> = around.into_iter().collect();
            around.sort_unstable();
            for e in around {
                if model.topology.edge_faces(e).len() >= 3 {
                    model.sort_radial(e)?;
                }
            }
            Ok(added)
        })?;
    rep.faces_added = added.len();
    rep.added_faces = added;
    r.finish_report();
    Ok(rep)
}

/// Moves sites to new positions (each `(site index, position)`, world
/// coordinates): their points and mirrors move in the triangulation under
/// the same indices, the records of every point whose cell changed (the
/// moved points and their neighbours before and after) are re-derived and
/// the model is edited as for an insertion. A site's formation, rule and
/// provenance stay. Refused, before anything changes, for an unknown site,
/// one that is not in the model (outside the box), a position that is not
/// finite or leaves the box, and two moves of one site.
pub(crate) fn move_sites(
    r: &mut Reconstruction,
    moves: &[(usize, DVec3)],
) -> Result<UpdateReport, ReconstructError> {
    let mut seen = HashSet::new();
    let mut plan = Vec::with_capacity(moves.len());
    for &(i, p) in moves {
        let refuse = |why: &str| ReconstructError::BadMove {
            site: i,
            reason: why.to_string(),
        };
        let s = r
            .sites
            .get(i)
            .ok_or_else(|| refuse("there is no such site"))?;
        if !seen.insert(i) {
            return Err(refuse("it is moved twice in one update"));
        }
        let Some(point) = r.state.site_point.get(i).copied().flatten() else {
            return Err(refuse("it lies outside the box and is not in the model"));
        };
        if !p.is_finite() {
            return Err(refuse("the new position is not finite"));
        }
        let mut moved = s.clone();
        moved.position = p;
        let local = match super::admit(&r.frame, &moved) {
            super::Admitted::Inside(q) | super::Admitted::OnBox(q) => q,
            super::Admitted::Outside => return Err(refuse("the new position is outside the box")),
        };
        plan.push((i, point, local, p));
    }
    // Every refusal the triangulation could make, checked first, so that
    // a refused update changes nothing.
    let mut targets = HashSet::new();
    for &(i, point, local, _) in &plan {
        let refuse = |why: &str| ReconstructError::BadMove {
            site: i,
            reason: why.to_string(),
        };
        let rep = &r.state.mesh.representative;
        if rep[point as usize] != point
            || rep
                .iter()
                .enumerate()
                .any(|(k, &x)| x == point && k as u32 != point)
        {
            return Err(refuse("another site lies at its position (a duplicate)"));
        }
        if !targets.insert(local.to_array().map(f64::to_bits)) {
            return Err(refuse("two sites would move to one position"));
        }
        if let crate::delaunay::Location::OnVertex(v) = r.tri_mut().locate(local)? {
            if v != point && !plan.iter().any(|x| x.1 == v) {
                return Err(refuse("another site lies at the new position"));
            }
        }
    }
    let old_mesh = std::mem::take(&mut r.state.mesh);
    let mut moved_points = HashSet::new();
    for &(i, point, local, p) in &plan {
        r.tri_mut().move_point(point, local)?;
        r.sites[i].position = p;
        moved_points.insert(point);
    }
    // Mirrors follow their sites.
    let frame = r.frame;
    for (of, mirror) in moved_mirrors(&r.state, &moved_points) {
        let Point::Mirror { plane, .. } = r.state.points[mirror as usize] else {
            unreachable!("moved_mirrors lists mirrors")
        };
        let site_at = plan
            .iter()
            .find(|x| x.1 == of)
            .map(|x| x.2)
            .expect("a moved point");
        r.tri_mut()
            .move_point(mirror, frame.mirror(site_at, plane as usize))?;
        moved_points.insert(mirror);
    }
    let first_new = r.state.points.len() as u32;
    let mirrors_before = r.report.mirrors;
    // Cells grow where a site left: the moved sites and their old and new
    // neighbours may need mirrors they did not have.
    let mut affected = vec![false; r.state.points.len()];
    mark_stars(&old_mesh, |v| moved_points.contains(&v), &mut affected);
    let snapshot = r.tri_mut().snapshot()?;
    mark_stars(&snapshot, |v| moved_points.contains(&v), &mut affected);
    let candidates: Vec<u32> = (0..affected.len() as u32)
        .filter(|&v| affected[v as usize])
        .collect();
    r.add_mirrors(&candidates)?;
    r.state.mesh = r.tri_mut().snapshot()?;
    r.state.adjacency = Default::default();
    affected.resize(r.state.points.len(), false);
    let is_new = |v: u32| v >= first_new;
    mark_stars(
        &r.state.mesh,
        |v| is_new(v) || moved_points.contains(&v),
        &mut affected,
    );
    let rep = UpdateReport {
        moved: plan.len(),
        mirrors: r.report.mirrors - mirrors_before,
        ..UpdateReport::default()
    };
    refresh(r, affected, first_new, &moved_points, rep)
}

/// The mirrors of the `moved` points, as `(point, mirror)`.
fn moved_mirrors(st: &super::State, moved: &HashSet<u32>) -> Vec<(u32, u32)> {
    st.points
        .iter()
        .enumerate()
        .filter_map(|(m, p)| match *p {
            Point::Mirror { of, .. } if moved.contains(&of) => Some((of, m as u32)),
            _ => None,
        })
        .collect()
}

/// The map from new region ids to old ones when the new partition of the
/// old points (those below `old_len`) is the old one and every new point
/// joins an old region; `None` otherwise.
fn same_partition(
    old: &[RegionId],
    new: &[RegionId],
    old_len: usize,
) -> Option<HashMap<RegionId, RegionId>> {
    let mut fwd: HashMap<RegionId, RegionId> = HashMap::new();
    let mut back: HashMap<RegionId, RegionId> = HashMap::new();
    for (v, &n) in new.iter().enumerate().take(old_len) {
        let o = old[v];
        if *fwd.entry(n).or_insert(o) != o || *back.entry(o).or_insert(n) != n {
            return None;
        }
    }
    for &n in &new[old_len..] {
        if !fwd.contains_key(&n) {
            return None;
        }
    }
    fwd.insert(RegionId::EXTERIOR, RegionId::EXTERIOR);
    (fwd.get(&RegionId::EXTERIOR) == Some(&RegionId::EXTERIOR)).then_some(fwd)
}
