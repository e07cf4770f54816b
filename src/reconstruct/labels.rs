//! Colours, regions and the Radial Edge model of a reconstruction:
//! recolouring of fault sites (§3.2 method 2), merging of touching cells
//! of one formation into regions (§3.3.3), and the faces between regions.

use super::{dual, Point, ReconstructError, Reconstruction, RegionReport, State};
use crate::data::FormationId;
use crate::geom::UnionFind;
use crate::topology::{FaceKind, Model, RegionId};
use glam::DVec3;
use std::collections::{BTreeMap, HashMap};

/// The colour of a triangulation point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) enum Label {
    /// A site of this formation.
    Formation(FormationId),
    /// A site of the `exterior` formation (air above the topography).
    Exterior,
    /// A fault site, to be recoloured.
    Undetermined,
    /// A mirror or far point: outside the box.
    Box,
}

impl State {
    /// Recolours undetermined points in waves: in each wave every
    /// undetermined cell with coloured neighbours takes the formation with
    /// which it shares the largest face area (ties: the smallest formation
    /// id), all from the colours of the previous wave, so the result does
    /// not depend on any visiting order. Returns (recoloured, waves).
    pub(crate) fn recolour(&mut self) -> Result<(usize, usize), ReconstructError> {
        let mut colour = self.labels.clone();
        // Areas between each undetermined point and its neighbours.
        let mut around: BTreeMap<u32, Vec<(u32, f64)>> = BTreeMap::new();
        for (&[a, b], ring) in &self.records {
            let ua = self.labels[a as usize] == Label::Undetermined;
            let ub = self.labels[b as usize] == Label::Undetermined;
            if !(ua || ub) {
                continue;
            }
            let poly: Vec<DVec3> = ring.iter().map(|k| self.centres[k]).collect();
            let area = dual::polygon_area(&poly);
            if ua {
                around.entry(a).or_default().push((b, area));
            }
            if ub {
                around.entry(b).or_default().push((a, area));
            }
        }
        let total = around.len();
        let mut waves = 0;
        let mut left: Vec<u32> = around.keys().copied().collect();
        while !left.is_empty() {
            let mut decided = Vec::new();
            for &u in &left {
                let mut by: BTreeMap<FormationId, f64> = BTreeMap::new();
                for &(n, area) in &around[&u] {
                    if let Label::Formation(f) = colour[n as usize] {
                        *by.entry(f).or_default() += area;
                    }
                }
                let best = by
                    .iter()
                    .fold(None::<(FormationId, f64)>, |b, (&f, &a)| match b {
                        Some((_, ba)) if ba >= a => b,
                        _ => Some((f, a)),
                    });
                if let Some((f, _)) = best {
                    decided.push((u, f));
                }
            }
            if decided.is_empty() {
                let u = left[0];
                return Err(ReconstructError::IsolatedFaultSites {
                    count: left.len(),
                    example: match self.points[u as usize] {
                        Point::Site(i) => i as usize,
                        _ => usize::MAX,
                    },
                });
            }
            waves += 1;
            for &(u, f) in &decided {
                colour[u as usize] = Label::Formation(f);
            }
            left.retain(|u| colour[*u as usize] == Label::Undetermined);
        }
        self.colour = colour;
        Ok((total, waves))
    }

    /// Regions: connected components of same-formation sites across faces
    /// of positive area that are not fault faces. Returns the region of
    /// each point (exterior for exterior sites and box points) after
    /// making the regions in `model`, in order of their smallest site.
    pub(crate) fn regions(&mut self, model: &mut Model) {
        let n = self.points.len() as u32;
        let mut parent = UnionFind::new(n as usize);
        for &[a, b] in &self.connect {
            parent.union(a as usize, b as usize);
        }
        for &[a, b] in self.records.keys() {
            let (ca, cb) = (self.colour[a as usize], self.colour[b as usize]);
            if matches!(ca, Label::Formation(_)) && ca == cb && !self.is_fault_face(a, b) {
                parent.union(a as usize, b as usize);
            }
        }
        // Duplicates join the cell of the point they repeat (the
        // representative), which the triangulation uses.
        let mut region = vec![RegionId::EXTERIOR; n as usize];
        let mut of_root: HashMap<u32, RegionId> = HashMap::new();
        for v in 0..n {
            let Label::Formation(f) = self.colour[v as usize] else {
                continue;
            };
            if self
                .mesh
                .representative
                .get(v as usize)
                .copied()
                .unwrap_or(v)
                != v
            {
                continue;
            }
            let r = parent.find(v as usize) as u32;
            let id = *of_root
                .entry(r)
                .or_insert_with(|| model.add_region(Some(f)));
            region[v as usize] = id;
        }
        for v in 0..n {
            let rep = self
                .mesh
                .representative
                .get(v as usize)
                .copied()
                .unwrap_or(v);
            if rep != v {
                region[v as usize] = region[rep as usize];
            }
        }
        self.region = region;
    }

    /// The kind of face a record gives, or `None` when it gives none.
    pub(crate) fn face_kind(&self, a: u32, b: u32) -> Option<(RegionId, RegionId, FaceKind)> {
        let (ra, rb) = (self.region[a as usize], self.region[b as usize]);
        let mirror = matches!(self.points[b as usize], Point::Mirror { .. })
            || matches!(self.points[a as usize], Point::Mirror { .. });
        if mirror {
            return (ra != rb).then_some((ra, rb, FaceKind::ModelBox));
        }
        if self.is_fault_face(a, b) {
            return Some((ra, rb, FaceKind::Fault));
        }
        (ra != rb).then_some((ra, rb, FaceKind::Contact))
    }

    /// Puts the vertices of box faces exactly on their box plane (they
    /// are there in exact arithmetic: the plane bisects a site and its
    /// mirror).
    pub(crate) fn snap_box_vertices(&mut self, frame: &super::QuantisedFrame) {
        for (&[a, b], ring) in &self.records {
            let plane = match (self.points[a as usize], self.points[b as usize]) {
                (_, Point::Mirror { plane, .. }) | (Point::Mirror { plane, .. }, _) => plane,
                _ => continue,
            };
            let (axis, v) = frame.plane(plane as usize);
            for k in ring {
                if let Some(c) = self.centres.get_mut(k) {
                    c[axis] = v;
                }
            }
        }
    }
}

impl Reconstruction {
    /// Recolours, makes the regions and builds the model from the records.
    pub(crate) fn assemble(&mut self) -> Result<(), ReconstructError> {
        let (recoloured, waves) = self.state.recolour()?;
        self.report.recoloured = recoloured;
        self.report.recolour_waves = waves;
        self.state.snap_box_vertices(&self.frame);
        let mut model = Model::new();
        model.geometry.origin = self.frame.origin;
        self.state.regions(&mut model);
        let frame = self.frame;
        let st = &mut self.state;
        st.vertex_of.clear();
        st.face_of.clear();
        // The fault table in fault-id order, so it does not depend on the
        // order the faces come in.
        for name in &st.fault_names {
            model.add_fault(name);
        }
        for (&[a, b], ring) in &st.records {
            let Some((back, front, kind)) = st.face_kind(a, b) else {
                continue;
            };
            let vs: Vec<_> = ring
                .iter()
                .map(|k| {
                    *st.vertex_of
                        .entry(*k)
                        .or_insert_with(|| model.add_vertex(frame.to_model(st.centres[k])))
                })
                .collect();
            let f = model.add_face_of_kind(&vs, front, back, kind)?;
            st.name_fault(&mut model, f, a, b)?;
            st.face_of.insert([a, b], f);
        }
        model.sort_radial_all()?;
        self.model = model;
        self.finish_report();
        Ok(())
    }

    /// Per-site formations and regions, region volumes, face counts.
    pub(crate) fn finish_report(&mut self) {
        let st = &self.state;
        self.site_formation = vec![None; self.sites.len()];
        self.site_region = vec![None; self.sites.len()];
        let mut count: HashMap<RegionId, usize> = HashMap::new();
        let mut used = 0;
        for (i, p) in st.site_point.iter().enumerate() {
            let Some(p) = *p else { continue };
            used += 1;
            let r = st.region[p as usize];
            self.site_region[i] = Some(r);
            // A duplicate has no cell: it takes the one of the site it
            // repeats (counted in `duplicate_conflicts` when they differ).
            let rep = st.mesh.representative[p as usize];
            self.site_formation[i] = match st.colour[rep as usize] {
                super::Label::Formation(f) => Some(f),
                _ => match st.points[rep as usize] {
                    Point::Site(j) => Some(self.sites[j as usize].formation),
                    _ => Some(self.sites[i].formation),
                },
            };
            *count.entry(r).or_default() += 1;
        }
        self.report.sites_used = used;
        self.report.duplicates = 0;
        self.report.duplicate_conflicts = 0;
        for (v, &rep) in st.mesh.representative.iter().enumerate() {
            if rep as usize != v {
                self.report.duplicates += 1;
                if st.labels[v] != st.labels[rep as usize] {
                    self.report.duplicate_conflicts += 1;
                }
            }
        }
        let m = &self.model;
        self.report.regions = m
            .topology
            .regions()
            .filter(|&r| r != RegionId::EXTERIOR)
            .map(|r| RegionReport {
                region: r,
                formation: m.formation(r).expect("regions have a formation"),
                volume: m.region_volume(r).unwrap_or(f64::NAN),
                sites: count.get(&r).copied().unwrap_or(0),
            })
            .collect();
        let (mut contact, mut fault, mut boxf) = (0, 0, 0);
        for f in m.topology.faces() {
            match m.attributes.face_kind.get(f) {
                FaceKind::Contact => contact += 1,
                FaceKind::Fault => fault += 1,
                FaceKind::ModelBox => boxf += 1,
            }
        }
        self.report.contact_faces = contact;
        self.report.fault_faces = fault;
        self.report.box_faces = boxf;
        self.report.dangling_faces = m.topology.dangling_faces().len();
        self.report.euler = m.topology.euler_summary();
        let s = self.bounds.size();
        self.report.box_volume = s.x * s.y * s.z;
    }
}
