//! The validator: every invariant of the Radial Edge structure, checked in
//! order from the most local (a dead link) to the most global (the
//! Euler–Poincaré count of the whole partition), reporting the first one
//! broken by name — as CGAL's `is_valid()` and BRL-CAD NMG's `ck.c` do.

use super::error::{Entity, TopologyError as Err};
use super::handles::*;
use super::store::*;
use crate::geom::UnionFind;

type R = Result<(), Err>;

/// Euler–Poincaré counts of one shell's surface (see [`Topology::shell_euler`]).
///
/// ```
/// use terrane::topology::ShellEuler;
/// let s = ShellEuler { vertices: 8, edges: 12, faces: 6, holes: 0 };
/// assert_eq!((s.characteristic(), s.genus()), (2, Some(0)));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShellEuler {
    /// Vertex cones: vertices of the surface, a vertex counted once per
    /// fan of face-use corners around it (a non-manifold vertex counts once
    /// per sheet of the shell through it).
    pub vertices: usize,
    /// Radial pairs of edge uses: the edges of the surface.
    pub edges: usize,
    /// Face uses.
    pub faces: usize,
    /// Inner loops (holes) of the face uses.
    pub holes: usize,
}

impl ShellEuler {
    /// `V − E + F − H`.
    pub fn characteristic(&self) -> i64 {
        self.vertices as i64 - self.edges as i64 + self.faces as i64 - self.holes as i64
    }

    /// The genus `G` of `V − E + F − H = 2 − 2G`, or `None` when the count
    /// is odd or above 2 (not a closed orientable surface).
    pub fn genus(&self) -> Option<u32> {
        let chi = self.characteristic();
        (chi <= 2 && chi % 2 == 0).then(|| ((2 - chi) / 2) as u32)
    }
}

/// What a small sphere around a vertex meets (see [`Topology::vertex_link`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VertexLink {
    /// Distinct edges at the vertex: nodes of the link graph.
    pub edges: usize,
    /// Face corners at the vertex: arcs of the link graph.
    pub corners: usize,
    /// Connected components of the link graph.
    pub components: usize,
    /// Vertex cones of the shell surfaces at the vertex: boundary cycles
    /// of the domains.
    pub cones: usize,
}

impl VertexLink {
    /// Domains of the link sphere, by Euler's formula for a graph with
    /// `components` components on a sphere: `nodes − arcs + domains = 1 + components`.
    pub fn domains(&self) -> i64 {
        1 + self.components as i64 - self.edges as i64 + self.corners as i64
    }

    /// `cones − domains`: how many boundary cycles beyond one per domain,
    /// i.e. how often a region is pinched at the vertex. Negative only when
    /// the radial order around an edge at the vertex is not geometric.
    pub fn pinches(&self) -> i64 {
        self.cones as i64 - self.domains()
    }
}

fn alive<K: Handle, T>(
    store: &Store<K, T>,
    k: K,
    from: impl Into<Entity>,
    link: &'static str,
    to: impl Fn(K) -> Entity,
) -> R {
    if store.alive(k) {
        Ok(())
    } else {
        Err(Err::DeadLink {
            from: from.into(),
            link,
            to: to(k),
        })
    }
}

impl Topology {
    /// Checks every invariant and reports the first one broken.
    ///
    /// In order: the exterior exists; no link points at a dead entity;
    /// parent/child consistency and `next`/`prev` of every cyclic list
    /// (region → shells → face uses → loop uses → edge uses, and the edge
    /// uses around each vertex); mate involutions of edge, loop and face
    /// uses (mates on opposite sides of one face, opposite orientations,
    /// mate loops running the same edges backwards); loop continuity;
    /// radial involution, every use around an edge joining its two
    /// vertices, orientation parity (radial neighbours run opposite ways),
    /// each radial cycle reaching every use of its edge; closed shells
    /// (radial neighbours in the same shell) that are connected;
    /// Euler–Poincaré per shell; the link of every vertex (at least one
    /// cone per domain); Euler–Poincaré of the partition.
    ///
    /// ```
    /// let t = terrane::topology::Topology::new();
    /// assert!(t.validate().is_ok());
    /// ```
    pub fn validate(&self) -> R {
        self.validate_links()?;
        // The vertex links need sound lists only, the shell counts closed
        // shells: the links are computed beside the shell checks.
        let (shells, links) = rayon::join(|| self.validate_shells(), || self.vertex_links());
        shells?;
        self.validate_euler(&links)
    }

    /// The link of every live vertex, in id order (in parallel).
    pub(super) fn vertex_links(&self) -> Vec<(VertexId, VertexLink)> {
        use rayon::prelude::*;
        let ids: Vec<VertexId> = self.vertices.ids().collect();
        ids.into_par_iter()
            .map(|v| (v, self.vertex_link(v)))
            .collect()
    }

    /// The link invariants only (everything up to the radial cycles), which
    /// also hold in the middle of building a partition, when some shells
    /// are still open.
    pub fn validate_links(&self) -> R {
        if !self.regions.alive(RegionId::EXTERIOR) {
            return Err(Err::MissingExterior);
        }
        self.check_dead_links()?;
        // Every link now names a live record, so none of the checks below
        // can index out of bounds, and each bounds its own walks: they run
        // side by side, and the first failing in this order is reported.
        let (lists, (mates, radial)) = rayon::join(
            || self.check_lists(),
            || rayon::join(|| self.check_mates(), || self.check_radial()),
        );
        lists?;
        mates?;
        radial
    }

    fn check_dead_links(&self) -> R {
        use Entity as N;
        for v in self.vertices.ids() {
            if let Some(eu) = self.vertices[v].first_eu {
                alive(&self.eus, eu, v, "first_eu", N::EdgeUse)?;
            }
        }
        for e in self.edges.ids() {
            let r = &self.edges[e];
            alive(&self.vertices, r.v[0], e, "v[0]", N::Vertex)?;
            alive(&self.vertices, r.v[1], e, "v[1]", N::Vertex)?;
            alive(&self.eus, r.first_eu, e, "first_eu", N::EdgeUse)?;
        }
        for u in self.eus.ids() {
            let r = &self.eus[u];
            alive(&self.edges, r.edge, u, "edge", N::Edge)?;
            alive(&self.vertices, r.origin, u, "origin", N::Vertex)?;
            alive(&self.lus, r.lu, u, "loop_use", N::LoopUse)?;
            for (k, link) in [
                (r.next, "next"),
                (r.prev, "prev"),
                (r.mate, "mate"),
                (r.radial, "radial"),
                (r.vnext, "vnext"),
                (r.vprev, "vprev"),
            ] {
                alive(&self.eus, k, u, link, N::EdgeUse)?;
            }
        }
        for l in self.loops.ids() {
            let r = &self.loops[l];
            alive(&self.faces, r.face, l, "face", N::Face)?;
            for lu in r.lu {
                alive(&self.lus, lu, l, "loop_use", N::LoopUse)?;
            }
        }
        for lu in self.lus.ids() {
            let r = &self.lus[lu];
            alive(&self.loops, r.lp, lu, "loop", N::Loop)?;
            alive(&self.fus, r.fu, lu, "face_use", N::FaceUse)?;
            alive(&self.lus, r.mate, lu, "mate", N::LoopUse)?;
            alive(&self.eus, r.first_eu, lu, "first_eu", N::EdgeUse)?;
        }
        for f in self.faces.ids() {
            let r = &self.faces[f];
            for fu in r.fu {
                alive(&self.fus, fu, f, "face_use", N::FaceUse)?;
            }
            for &l in &r.loops {
                alive(&self.loops, l, f, "loop", N::Loop)?;
            }
        }
        for fu in self.fus.ids() {
            let r = &self.fus[fu];
            alive(&self.faces, r.face, fu, "face", N::Face)?;
            alive(&self.fus, r.mate, fu, "mate", N::FaceUse)?;
            alive(&self.shells, r.shell, fu, "shell", N::Shell)?;
            alive(&self.fus, r.snext, fu, "snext", N::FaceUse)?;
            alive(&self.fus, r.sprev, fu, "sprev", N::FaceUse)?;
            for &lu in &r.loop_uses {
                alive(&self.lus, lu, fu, "loop_use", N::LoopUse)?;
            }
        }
        for s in self.shells.ids() {
            let r = &self.shells[s];
            alive(&self.regions, r.region, s, "region", N::Region)?;
            if r.len == 0 {
                return Err(Err::Empty(s.into()));
            }
            alive(&self.fus, r.first_fu, s, "first_fu", N::FaceUse)?;
        }
        for g in self.regions.ids() {
            for &s in &self.regions[g].shells {
                alive(&self.shells, s, g, "shell", N::Shell)?;
            }
        }
        Ok(())
    }

    fn check_lists(&self) -> R {
        let pc = |child: Entity, parent: Entity| Err(Err::ParentChild { child, parent });
        // Regions → shells.
        let mut listed = vec![false; self.shells.slots()];
        for g in self.regions.ids() {
            for (i, &s) in self.regions[g].shells.iter().enumerate() {
                if self.shells[s].region != g
                    || listed[s.index()]
                    || self.shells[s].pos as usize != i
                {
                    return pc(s.into(), g.into());
                }
                listed[s.index()] = true;
            }
        }
        for s in self.shells.ids() {
            if !listed[s.index()] {
                return pc(s.into(), self.shells[s].region.into());
            }
        }
        // Shells → face uses.
        let mut listed = vec![false; self.fus.slots()];
        for s in self.shells.ids() {
            let first = self.shells[s].first_fu;
            let mut fu = first;
            for i in 0..self.shells[s].len {
                if self.fus[fu].shell != s || listed[fu.index()] {
                    return pc(fu.into(), s.into());
                }
                listed[fu.index()] = true;
                let n = self.fus[fu].snext;
                if self.fus[n].sprev != fu || (n == first) != (i + 1 == self.shells[s].len) {
                    return Err(Err::NextPrev {
                        owner: s.into(),
                        at: fu.into(),
                    });
                }
                fu = n;
            }
        }
        for fu in self.fus.ids() {
            if !listed[fu.index()] {
                return pc(fu.into(), self.fus[fu].shell.into());
            }
        }
        // Faces → face uses and loops; face uses → loop uses.
        for f in self.faces.ids() {
            let face = &self.faces[f];
            for (i, &fu) in face.fu.iter().enumerate() {
                let want = if i == 0 {
                    Orientation::Same
                } else {
                    Orientation::Opposite
                };
                if self.fus[fu].face != f || self.fus[fu].orientation != want {
                    return pc(fu.into(), f.into());
                }
                if self.fus[fu].loop_uses.len() != face.loops.len() {
                    return pc(fu.into(), f.into());
                }
            }
            if face.loops.is_empty() {
                return Err(Err::Empty(f.into()));
            }
            for (i, &l) in face.loops.iter().enumerate() {
                let lp = &self.loops[l];
                if lp.face != f {
                    return pc(l.into(), f.into());
                }
                for side in 0..2 {
                    let lu = lp.lu[side];
                    if self.lus[lu].lp != l {
                        return pc(lu.into(), l.into());
                    }
                    if self.lus[lu].fu != face.fu[side]
                        || self.fus[face.fu[side]].loop_uses[i] != lu
                    {
                        return pc(lu.into(), face.fu[side].into());
                    }
                }
            }
        }
        for l in self.loops.ids() {
            let f = self.loops[l].face;
            if !self.faces[f].loops.contains(&l) {
                return pc(l.into(), f.into());
            }
        }
        for lu in self.lus.ids() {
            let l = self.lus[lu].lp;
            if !self.loops[l].lu.contains(&lu) {
                return pc(lu.into(), l.into());
            }
        }
        // Loop uses → edge uses.
        let mut listed = vec![false; self.eus.slots()];
        for lu in self.lus.ids() {
            let first = self.lus[lu].first_eu;
            let mut eu = first;
            loop {
                if self.eus[eu].lu != lu || listed[eu.index()] {
                    return pc(eu.into(), lu.into());
                }
                listed[eu.index()] = true;
                let n = self.eus[eu].next;
                if self.eus[n].prev != eu {
                    return Err(Err::NextPrev {
                        owner: lu.into(),
                        at: eu.into(),
                    });
                }
                eu = n;
                if eu == first {
                    break;
                }
            }
        }
        for eu in self.eus.ids() {
            if !listed[eu.index()] {
                return pc(eu.into(), self.eus[eu].lu.into());
            }
        }
        // Vertices → edge uses (vertex uses).
        let mut listed = vec![false; self.eus.slots()];
        for v in self.vertices.ids() {
            let Some(first) = self.vertices[v].first_eu else {
                return Err(Err::IsolatedVertex(v));
            };
            let mut eu = first;
            loop {
                if self.eus[eu].origin != v || listed[eu.index()] {
                    return pc(eu.into(), v.into());
                }
                listed[eu.index()] = true;
                let n = self.eus[eu].vnext;
                if self.eus[n].vprev != eu {
                    return Err(Err::NextPrev {
                        owner: v.into(),
                        at: eu.into(),
                    });
                }
                eu = n;
                if eu == first {
                    break;
                }
            }
        }
        for eu in self.eus.ids() {
            if !listed[eu.index()] {
                return pc(eu.into(), self.eus[eu].origin.into());
            }
        }
        // Edges → their entry use.
        for e in self.edges.ids() {
            let first = self.edges[e].first_eu;
            if self.eus[first].edge != e {
                return pc(first.into(), e.into());
            }
        }
        Ok(())
    }

    fn check_mates(&self) -> R {
        for fu in self.fus.ids() {
            let m = self.fus[fu].mate;
            if m == fu || self.fus[m].mate != fu {
                return Err(Err::MateInvolution(fu.into()));
            }
            if self.fus[m].face != self.fus[fu].face
                || self.fus[m].orientation == self.fus[fu].orientation
            {
                return Err(Err::MateParent(fu.into()));
            }
        }
        for lu in self.lus.ids() {
            let m = self.lus[lu].mate;
            if m == lu || self.lus[m].mate != lu {
                return Err(Err::MateInvolution(lu.into()));
            }
            if self.lus[m].lp != self.lus[lu].lp || self.lus[m].fu != self.fus[self.lus[lu].fu].mate
            {
                return Err(Err::MateParent(lu.into()));
            }
        }
        for eu in self.eus.ids() {
            let r = &self.eus[eu];
            let ev = self.edges[r.edge].v;
            if ev[0] != r.origin && ev[1] != r.origin {
                return Err(Err::EdgeEnds {
                    eu,
                    origin: r.origin,
                    edge: r.edge,
                });
            }
            let m = r.mate;
            if m == eu || self.eus[m].mate != eu {
                return Err(Err::MateInvolution(eu.into()));
            }
            if self.eus[m].lu != self.lus[r.lu].mate {
                return Err(Err::MateParent(eu.into()));
            }
            if self.eus[m].edge != r.edge || self.eus[m].origin != self.eu_end(eu) || ev[0] == ev[1]
            {
                return Err(Err::MateVertices { eu, mate: m });
            }
        }
        for eu in self.eus.ids() {
            let r = &self.eus[eu];
            if self.eu_end(eu) != self.eus[r.next].origin {
                return Err(Err::LoopContinuity { lu: r.lu, eu });
            }
        }
        for eu in self.eus.ids() {
            let r = &self.eus[eu];
            if self.eus[r.mate].next != self.eus[r.prev].mate {
                return Err(Err::MateLoopOrder { lu: r.lu, eu });
            }
        }
        Ok(())
    }

    fn check_radial(&self) -> R {
        for eu in self.eus.ids() {
            let x = self.eus[eu].radial;
            if self.eus[x].radial != eu {
                return Err(Err::RadialInvolution(eu));
            }
            if self.eus[x].edge != self.eus[eu].edge {
                return Err(Err::RadialVertices { eu, radial: x });
            }
            if self.eus[x].origin != self.eu_end(eu) {
                return Err(Err::OrientationParity { eu, radial: x });
            }
        }
        let mut total = vec![0usize; self.edges.slots()];
        for eu in self.eus.ids() {
            total[self.eus[eu].edge.index()] += 1;
        }
        for e in self.edges.ids() {
            let start = self.edges[e].first_eu;
            let n = total[e.index()];
            let mut cur = start;
            let mut visited = 0;
            loop {
                cur = self.eus[cur].mate;
                cur = self.eus[cur].radial;
                visited += 2;
                if cur == start || visited > n {
                    break;
                }
            }
            if cur != start || visited != n {
                return Err(Err::RadialCycle {
                    edge: e,
                    visited: visited.min(n),
                    total: n,
                });
            }
        }
        Ok(())
    }

    fn validate_shells(&self) -> R {
        for eu in self.eus.ids() {
            let x = self.eus[eu].radial;
            let (s, o) = (
                self.fus[self.eu_face_use(eu)].shell,
                self.fus[self.eu_face_use(x)].shell,
            );
            if s != o {
                return Err(Err::ShellNotClosed {
                    eu,
                    edge: self.eus[eu].edge,
                    shell: s,
                    other: o,
                    other_region: self.shells[o].region,
                });
            }
        }
        // One mark per face-use slot for every shell: the components of
        // different shells are disjoint (the neighbours of a use are in its
        // shell), so no mark needs clearing, and the search costs the shell's
        // size, not a hash per use.
        let mut seen = vec![false; self.fus.slots()];
        let (mut queue, mut nb) = (Vec::new(), Vec::new());
        for s in self.shells.ids() {
            let total = self.shells[s].len as usize;
            let first = self.shells[s].first_fu;
            queue.clear();
            queue.push(first);
            seen[first.index()] = true;
            let mut i = 0;
            while i < queue.len() {
                self.shell_neighbours(queue[i], &mut nb);
                i += 1;
                for &n in &nb {
                    if !std::mem::replace(&mut seen[n.index()], true) {
                        queue.push(n);
                    }
                }
            }
            let reached = queue.len();
            if reached != total {
                return Err(Err::ShellDisconnected {
                    shell: s,
                    reached,
                    total,
                });
            }
        }
        Ok(())
    }

    fn validate_euler(&self, links: &[(VertexId, VertexLink)]) -> R {
        let mut expected = 0i64;
        let mut corners = self.corner_classes();
        let mut stamp = vec![u32::MAX; self.eus.slots()];
        for s in self.shells.ids() {
            let c = self.shell_euler_with(s, &mut corners, &mut stamp);
            if c.genus().is_none() {
                return Err(Err::EulerShell {
                    shell: s,
                    v: c.vertices,
                    e: c.edges,
                    f: c.faces,
                    h: c.holes,
                    chi: c.characteristic(),
                });
            }
            expected += c.characteristic() / 2;
        }
        let mut pinches = 0i64;
        for &(v, l) in links {
            if l.pinches() < 0 {
                return Err(Err::VertexLink {
                    vertex: v,
                    cones: l.cones,
                    domains: l.domains(),
                });
            }
            pinches += l.pinches();
        }
        expected -= pinches;
        let (v, e, f) = (self.num_vertices(), self.num_edges(), self.num_faces());
        let h = self.num_loops() - f;
        let found = v as i64 - e as i64 + f as i64 - h as i64;
        if found != expected {
            return Err(Err::EulerModel {
                v,
                e,
                f,
                h,
                found,
                expected,
                pinches,
            });
        }
        Ok(())
    }

    /// The link of vertex `v`: what a small sphere around `v` meets.
    ///
    /// The sphere is cut by a graph — a node where each edge at `v`
    /// crosses it, an arc for each face corner at `v` — into *domains*,
    /// each inside one region. A domain's boundary cycles are the vertex
    /// cones of the shell surfaces at `v`. A domain bounded by several
    /// cycles is a region *pinched* at `v` (two blocks of one region
    /// touching at a point, the region between them winding around it):
    /// there the surface counts `v` once per cycle while the region has a
    /// single neighbourhood, which is the correction in the partition's
    /// Euler–Poincaré count.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
    /// for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
    ///     t.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r).unwrap();
    /// }
    /// let l = t.vertex_link(v[0]);
    /// assert_eq!((l.edges, l.corners, l.domains(), l.cones, l.pinches()), (3, 3, 2, 2, 0));
    /// ```
    pub fn vertex_link(&self, v: VertexId) -> VertexLink {
        let uses = self.vertex_edge_uses(v);
        // Sorted indexes, searched by bisection: a vertex has a few dozen
        // uses at most, where hashing costs more than it saves.
        let mut index: Vec<(EdgeUseId, usize)> =
            uses.iter().enumerate().map(|(i, &u)| (u, i)).collect();
        index.sort_unstable();
        let position = |u: EdgeUseId| {
            index
                .binary_search_by_key(&u, |&(x, _)| x)
                .ok()
                .map(|k| index[k].1)
        };
        let mut edges: Vec<EdgeId> = uses.iter().map(|&u| self.eus[u].edge).collect();
        edges.sort_unstable();
        edges.dedup();
        let edge_index = |e: EdgeId| edges.binary_search(&e).expect("an edge of a use at v");
        let mut edges_uf = UnionFind::new(edges.len());
        let mut cones_uf = UnionFind::new(uses.len());
        for (i, &u) in uses.iter().enumerate() {
            // A corner joins the edge it leaves by and the edge it came in by.
            let a = edge_index(self.eus[u].edge);
            let b = edge_index(self.eus[self.eus[u].prev].edge);
            edges_uf.union(a, b);
            if let Some(j) = position(self.eus[self.eus[u].radial].next) {
                cones_uf.union(i, j);
            }
        }
        VertexLink {
            edges: edges.len(),
            // Each corner has one use on either side of its face.
            corners: uses.len() / 2,
            components: edges_uf.sets(),
            cones: cones_uf.sets(),
        }
    }

    /// Surface vertices of every shell at once: the corners (edge-use
    /// origins) glued across each radial pair inside one shell, as in
    /// [`Topology::shell_euler`], by one union–find over the edge-use slots;
    /// so each class lies in one shell.
    pub(super) fn corner_classes(&self) -> UnionFind {
        let mut uf = UnionFind::new(self.eus.slots());
        let shell = |u: EdgeUseId| self.fus[self.eu_face_use(u)].shell;
        for u in self.eus.ids() {
            let other = self.eus[self.eus[u].radial].next;
            if shell(u) == shell(other) {
                uf.union(u.index(), other.index());
            }
        }
        uf
    }

    /// [`Topology::shell_euler`] with the corner classes of
    /// [`Topology::corner_classes`]; `stamp` (one entry per edge-use slot)
    /// marks the classes met, by shell.
    pub(super) fn shell_euler_with(
        &self,
        s: ShellId,
        corners: &mut UnionFind,
        stamp: &mut [u32],
    ) -> ShellEuler {
        let (mut faces, mut holes, mut uses, mut vertices) = (0, 0, 0, 0);
        for fu in self.shell_face_uses(s) {
            faces += 1;
            holes += self.fus[fu].loop_uses.len() - 1;
            for &lu in &self.fus[fu].loop_uses {
                let first = self.lus[lu].first_eu;
                let mut eu = first;
                loop {
                    uses += 1;
                    let root = corners.find(eu.index());
                    if std::mem::replace(&mut stamp[root], s.0) != s.0 {
                        vertices += 1;
                    }
                    eu = self.eus[eu].next;
                    if eu == first {
                        break;
                    }
                }
            }
        }
        ShellEuler {
            vertices,
            edges: uses / 2,
            faces,
            holes,
        }
    }

    /// Euler–Poincaré counts of the closed surface shell `s` bounds: its
    /// face uses glued along radial pairs of edge uses. A dangling face
    /// contributes both of its uses, glued along its lamina edges, so a
    /// fault sheet floating inside a formation is a flattened sphere
    /// (`V − E + F = 2`). Meaningful on a shell that passes the closure
    /// check of [`Topology::validate`].
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v: Vec<_> = (0..3).map(|_| t.make_vertex()).collect();
    /// t.add_face(&v, r, r).unwrap();
    /// let s = t.region_shells(r)[0];
    /// assert_eq!(t.shell_euler(s).genus(), Some(0));
    /// ```
    pub fn shell_euler(&self, s: ShellId) -> ShellEuler {
        let fus = self.shell_face_uses(s);
        let mut eus = Vec::new();
        let mut holes = 0;
        for &fu in &fus {
            holes += self.fus[fu].loop_uses.len() - 1;
            for &lu in &self.fus[fu].loop_uses {
                eus.extend(self.loop_use_edge_uses(lu));
            }
        }
        // Corners (origins of edge uses) around one vertex of the surface
        // are glued across each radial pair: the corner of u and the corner
        // at the end of radial(u) are the same surface vertex.
        let index: std::collections::HashMap<EdgeUseId, usize> =
            eus.iter().enumerate().map(|(i, &u)| (u, i)).collect();
        let mut corners = UnionFind::new(eus.len());
        for (i, &u) in eus.iter().enumerate() {
            let other = self.eus[self.eus[u].radial].next;
            if let Some(&j) = index.get(&other) {
                corners.union(i, j);
            }
        }
        let vertices = corners.sets();
        ShellEuler {
            vertices,
            edges: eus.len() / 2,
            faces: fus.len(),
            holes,
        }
    }
}
