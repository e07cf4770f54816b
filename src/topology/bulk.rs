//! Bulk edits: shell upkeep deferred to the end of an edit of many faces.
//!
//! Shells are the connected components of a region's face uses; each
//! operator keeps them by searching what it may have split. Adding many
//! faces to one large shell (an inserted surface, a region merge of a
//! Voronoi model) would pay that search per face, so a bulk edit notes
//! the regions its operators touch and rebuilds their shells once.

use std::collections::{BTreeSet, HashSet};

use super::handles::{FaceUseId, RegionId};

use super::store::Topology;

impl Topology {
    /// Runs `edit` with shell upkeep deferred: the operators inside note
    /// the regions they touch, and those regions' shells are rebuilt once
    /// at the end (connected components of their face uses). An operator
    /// that adds a face to a large shell otherwise searches the shell to
    /// see whether it split; a bulk edit of many faces (an inserted
    /// surface) would pay that per face.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
    /// t.bulk(|t| {
    ///     for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
    ///         t.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r).unwrap();
    ///     }
    /// });
    /// t.validate().unwrap();
    /// assert_eq!(t.region_shells(r).len(), 1);
    /// ```
    pub fn bulk<T>(&mut self, edit: impl FnOnce(&mut Topology) -> T) -> T {
        let nested = self.begin_bulk();
        let out = edit(self);
        self.end_bulk(nested);
        out
    }

    /// Starts deferring shell upkeep; `true` when already deferring (a
    /// nested bulk edit, which the outer one finishes).
    pub(crate) fn begin_bulk(&mut self) -> bool {
        let nested = self.deferred.is_some();
        if !nested {
            self.deferred = Some(BTreeSet::new());
        }
        nested
    }

    /// Ends a bulk edit begun by [`Topology::begin_bulk`]: rebuilds the
    /// shells of the regions noted, unless `nested`.
    pub(crate) fn end_bulk(&mut self, nested: bool) {
        if nested {
            return;
        }
        for r in self.deferred.take().unwrap_or_default() {
            if self.regions.alive(r) {
                self.rebuild_region_shells(r);
            }
        }
    }

    /// Recomputes the shells of region `r` as the connected components of
    /// its face uses under radial adjacency.
    pub(crate) fn rebuild_region_shells(&mut self, r: RegionId) {
        let old = std::mem::take(&mut self.regions[r].shells);
        let mut fus = Vec::new();
        for s in old {
            fus.extend(self.shell_face_uses(s));
            self.shells.kill(s);
        }
        let members: HashSet<FaceUseId> = fus.iter().copied().collect();
        let mut done: HashSet<FaceUseId> = HashSet::with_capacity(fus.len());
        let mut queue = Vec::new();
        for &start in &fus {
            if !done.insert(start) {
                continue;
            }
            let ns = self.new_shell(r);
            queue.push(start);
            while let Some(fu) = queue.pop() {
                self.fus[fu].shell = ns;
                self.slist_insert(ns, fu);
                for &lu in &self.fus[fu].loop_uses {
                    for eu in self.loop_use_edge_uses(lu) {
                        let n = self.eu_face_use(self.eus[eu].radial);
                        if members.contains(&n) && done.insert(n) {
                            queue.push(n);
                        }
                    }
                }
            }
        }
    }
}
