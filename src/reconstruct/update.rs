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
use std::collections::{HashMap, HashSet};

/// What an insertion did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct UpdateReport {
    /// Sites inserted into the model.
    pub inserted: usize,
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
    let n = r.state.points.len();
    let is_new = |v: u32| v >= first_new;

    // Affected points: the new ones and their neighbours.
    let mesh = &r.state.mesh;
    let mut affected = vec![false; n];
    for t in &mesh.tetrahedra {
        if t.iter().any(|&v| is_new(v)) {
            for &v in t {
                affected[v as usize] = true;
            }
        }
    }
    rep.affected = affected.iter().filter(|&&a| a).count();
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
        rep.faces_removed = r.model.topology.num_faces();
        r.assemble()?;
        rep.faces_added = r.model.topology.num_faces();
        return Ok(rep);
    };
    r.state.region = r.state.region.iter().map(|x| map[x]).collect();

    // Local edit of the model.
    let frame = r.frame;
    let st = &mut r.state;
    let kill: Vec<FaceId> = old_pairs
        .iter()
        .filter_map(|p| st.face_of.remove(p))
        .collect();
    rep.faces_removed = kill.len();
    r.model.kill_faces(&kill)?;
    st.vertex_of.retain(|_, v| r.model.topology.has_vertex(*v));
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
                    .or_insert_with(|| r.model.add_vertex(frame.to_model(st.centres[k])))
            })
            .collect();
        let f = r.model.add_face_of_kind(&vs, front, back, kind)?;
        st.name_fault(&mut r.model, f, p[0], p[1])?;
        st.face_of.insert(p, f);
        added.push(f);
    }
    rep.faces_added = added.len();
    let mut around: HashSet<crate::topology::EdgeId> = HashSet::new();
    for &f in &added {
        for lp in r.model.topology.face_loops(f) {
            for i in 0..lp.len() {
                if let Some(e) = r.model.topology.find_edge(lp[i], lp[(i + 1) % lp.len()]) {
                    around.insert(e);
                }
            }
        }
    }
    let mut around: Vec<_> = around.into_iter().collect();
    around.sort_unstable();
    for e in around {
        if r.model.topology.edge_faces(e).len() >= 3 {
            r.model.sort_radial(e)?;
        }
    }
    r.finish_report();
    Ok(rep)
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
