//! Euler-style operators: the only code that writes links.
//!
//! Each operator takes the store from one consistent state to another and
//! changes only what it touches (O(change)), as Weiler's (1988) Euler
//! operators and the MMT low-level operators do (Mello & Cavalcanti:
//! "high-level operators … implemented on top of the low-level topological
//! (Euler) operators described by Weiler"). Every operator checks its
//! arguments first and returns an [`EditError`] without editing anything
//! when it cannot apply.
//!
//! | operator | Weiler / Mäntylä name | change in (V, E, F) |
//! |---|---|---|
//! | [`Topology::make_vertex`] / [`Topology::kill_vertex`] | MV / KV (isolated vertex) | (+1, 0, 0) |
//! | [`Topology::split_edge`] / [`Topology::join_edges`] | ESPLIT = MEV / KEV | (+1, +1, 0) |
//! | [`Topology::split_face`] / [`Topology::merge_faces`] | MEF / KEF | (0, +1, +1) |
//! | [`Topology::add_face`] / [`Topology::kill_face`] | MF + MEs sharing existing edges / KF | (0, +new, +1) |
//! | [`Topology::make_region`] / [`Topology::kill_region`] | MR / KR | regions ±1 |
//! | [`Topology::kill_shell`], [`Topology::merge_regions`] | KS, region merge | |
//!
//! Shells are not made by hand: they are the connected components of a
//! region's face uses under radial adjacency (Weiler's definition of a
//! shell), and the face operators make, merge, split and kill them.

use super::error::{EditError, Entity};
use super::handles::*;
use super::store::*;
use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet, VecDeque};

mod split;

const NIL_EU: EdgeUseId = EdgeUseId(u32::MAX);

/// What an operator did to radial adjacency, for [`Topology::fix_shells`]:
/// face uses at the ends of radial links it removed (every piece a shell
/// may have broken into holds one), edge uses with a new radial neighbour,
/// shells that lost face uses.
#[derive(Default)]
pub(crate) struct ShellFix {
    ends: Vec<FaceUseId>,
    touched: Vec<EdgeUseId>,
    emptied: Vec<ShellId>,
}
const NIL_LU: LoopUseId = LoopUseId(u32::MAX);
const NIL_FU: FaceUseId = FaceUseId(u32::MAX);

impl Topology {
    fn check_vertex(&self, v: VertexId) -> Result<(), EditError> {
        if self.vertices.alive(v) {
            Ok(())
        } else {
            Err(EditError::Dead(Entity::Vertex(v)))
        }
    }
    fn check_region(&self, r: RegionId) -> Result<(), EditError> {
        if self.regions.alive(r) {
            Ok(())
        } else {
            Err(EditError::Dead(Entity::Region(r)))
        }
    }
    fn check_face(&self, f: FaceId) -> Result<(), EditError> {
        if self.faces.alive(f) {
            Ok(())
        } else {
            Err(EditError::Dead(Entity::Face(f)))
        }
    }
    fn check_edge(&self, e: EdgeId) -> Result<(), EditError> {
        if self.edges.alive(e) {
            Ok(())
        } else {
            Err(EditError::Dead(Entity::Edge(e)))
        }
    }

    // ---- vertices and regions -------------------------------------------

    /// Makes an isolated vertex (its position goes in the geometry table).
    /// It must be used by a face before [`Topology::validate`] is called.
    ///
    /// ```
    /// let mut t = terrane::topology::Topology::new();
    /// let v = t.make_vertex();
    /// assert!(t.has_vertex(v));
    /// ```
    pub fn make_vertex(&mut self) -> VertexId {
        self.vertices.push(VertexRec::default())
    }

    /// Kills an isolated vertex.
    ///
    /// ```
    /// let mut t = terrane::topology::Topology::new();
    /// let v = t.make_vertex();
    /// t.kill_vertex(v).unwrap();
    /// assert_eq!(t.num_vertices(), 0);
    /// ```
    pub fn kill_vertex(&mut self, v: VertexId) -> Result<(), EditError> {
        self.check_vertex(v)?;
        if self.vertices[v].first_eu.is_some() {
            return Err(EditError::VertexInUse(v));
        }
        self.vertices.kill(v);
        Ok(())
    }

    /// Makes a new region without shells (MR).
    ///
    /// ```
    /// let mut t = terrane::topology::Topology::new();
    /// let r = t.make_region();
    /// assert_eq!(format!("{r:?}"), "R1");
    /// ```
    pub fn make_region(&mut self) -> RegionId {
        self.regions.push(RegionRec::default())
    }

    /// Kills a region that no face bounds any more (KR).
    ///
    /// ```
    /// let mut t = terrane::topology::Topology::new();
    /// let r = t.make_region();
    /// t.kill_region(r).unwrap();
    /// assert!(t.kill_region(terrane::topology::RegionId::EXTERIOR).is_err());
    /// ```
    pub fn kill_region(&mut self, r: RegionId) -> Result<(), EditError> {
        self.check_region(r)?;
        if r == RegionId::EXTERIOR {
            return Err(EditError::Exterior);
        }
        let n: u32 = self.regions[r]
            .shells
            .iter()
            .map(|&s| self.shells[s].len)
            .sum();
        if n > 0 {
            return Err(EditError::RegionNotEmpty {
                region: r,
                face_uses: n as usize,
            });
        }
        for s in self.regions[r].shells.clone() {
            self.kill_empty_shell(s);
        }
        self.regions.kill(r);
        Ok(())
    }

    /// Merges region `gone` into `keep`: every shell of `gone` moves to
    /// `keep`, shells that now touch radially are merged, and `gone` dies.
    /// The faces that separated the two become dangling faces of `keep`
    /// (the MMT *merge region* operator then removes them with
    /// [`Topology::kill_faces`]).
    ///
    /// ```
    /// # use terrane::topology::*;
    /// let mut t = Topology::new();
    /// let (a, b) = (t.make_region(), t.make_region());
    /// t.merge_regions(a, b).unwrap();
    /// assert!(!t.has_region(b));
    /// ```
    pub fn merge_regions(&mut self, keep: RegionId, gone: RegionId) -> Result<(), EditError> {
        self.check_region(keep)?;
        self.check_region(gone)?;
        if gone == RegionId::EXTERIOR {
            return Err(EditError::Exterior);
        }
        if keep == gone {
            return Ok(());
        }
        let moved = std::mem::take(&mut self.regions[gone].shells);
        let mut touched = Vec::new();
        for &s in &moved {
            self.attach_shell(keep, s);
            for fu in self.shell_face_uses(s) {
                for &lu in &self.fus[fu].loop_uses {
                    touched.extend(self.loop_use_edge_uses(lu));
                }
            }
        }
        self.regions.kill(gone);
        self.fix_shells(ShellFix {
            touched,
            ..ShellFix::default()
        });
        Ok(())
    }

    // ---- faces --------------------------------------------------------

    /// Adds a polygonal face bounded by the vertex cycle `vertices`, with
    /// region `front` on the side its right-hand normal points to and
    /// `back` behind. Existing edges between consecutive vertices are
    /// shared; missing ones are made. Use `front == back` for a dangling
    /// face (a fault ending inside a formation).
    ///
    /// The new sheet is hooked into each edge's radial cycle by the rule of
    /// the [module docs](super#radial-order): into the gap where it matches
    /// the regions of its neighbours best; when that leaves a mismatch and
    /// a consistent cyclic order of the sheets exists, the edge is
    /// reordered to it.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
    /// let f = t.add_face(&[v[0], v[2], v[1]], RegionId::EXTERIOR, r).unwrap();
    /// assert_eq!(t.face_regions(f), (RegionId::EXTERIOR, r));
    /// assert!(t.add_face(&[v[0], v[0], v[1]], r, r).is_err());
    /// ```
    pub fn add_face(
        &mut self,
        vertices: &[VertexId],
        front: RegionId,
        back: RegionId,
    ) -> Result<FaceId, EditError> {
        self.add_face_with_holes(vertices, &[], front, back)
    }

    /// [`Topology::add_face`] with inner loops (holes). Holes are vertex
    /// cycles running the other way round (clockwise seen from `front`),
    /// so that the face stays on the left of every loop.
    pub fn add_face_with_holes(
        &mut self,
        outer: &[VertexId],
        holes: &[&[VertexId]],
        front: RegionId,
        back: RegionId,
    ) -> Result<FaceId, EditError> {
        self.check_region(front)?;
        self.check_region(back)?;
        for lp in std::iter::once(outer).chain(holes.iter().copied()) {
            if lp.len() < 3 {
                return Err(EditError::LoopTooShort(lp.len()));
            }
            for (i, &v) in lp.iter().enumerate() {
                self.check_vertex(v)?;
                if lp[(i + 1) % lp.len()] == v {
                    return Err(EditError::RepeatedVertex(v));
                }
            }
        }

        let f = self.faces.push(FaceRec {
            fu: [NIL_FU; 2],
            loops: Vec::new(),
        });
        let s_back = self.new_shell(back);
        let s_front = self.new_shell(front);
        let fu_rec = |o, s| FaceUseRec {
            face: f,
            orientation: o,
            mate: NIL_FU,
            shell: s,
            loop_uses: Vec::new(),
            snext: NIL_FU,
            sprev: NIL_FU,
        };
        let fu_s = self.fus.push(fu_rec(Orientation::Same, s_back));
        let fu_o = self.fus.push(fu_rec(Orientation::Opposite, s_front));
        self.fus[fu_s].mate = fu_o;
        self.fus[fu_o].mate = fu_s;
        self.faces[f].fu = [fu_s, fu_o];
        self.slist_insert(s_back, fu_s);
        self.slist_insert(s_front, fu_o);

        let mut fix = ShellFix::default();
        let mut edges = Vec::new();
        for lp in std::iter::once(outer).chain(holes.iter().copied()) {
            let (lu_s, lu_o) = self.new_loop(f, fu_s, fu_o);
            let n = lp.len();
            let mut es = Vec::with_capacity(n);
            let mut eo = Vec::with_capacity(n);
            for i in 0..n {
                let (a, b) = (lp[i], lp[(i + 1) % n]);
                let (e, fresh) = match self.find_edge(a, b) {
                    Some(e) => (e, false),
                    None => (
                        self.edges.push(EdgeRec {
                            v: [a, b],
                            first_eu: NIL_EU,
                        }),
                        true,
                    ),
                };
                let u = self.new_eu(e, a, lu_s);
                let w = self.new_eu(e, b, lu_o);
                self.eus[u].mate = w;
                self.eus[w].mate = u;
                let plus = if self.eu_is_forward(u) { u } else { w };
                if fresh {
                    self.edges[e].first_eu = plus;
                    self.eus[u].radial = w;
                    self.eus[w].radial = u;
                } else {
                    if let Some((x, y)) = self.insert_sheet(e, plus) {
                        fix.ends.extend([x, y]);
                    }
                }
                es.push(u);
                eo.push(w);
                fix.touched.extend([u, w]);
                edges.push(e);
            }
            for i in 0..n {
                let (nx, pv) = ((i + 1) % n, (i + n - 1) % n);
                self.eus[es[i]].next = es[nx];
                self.eus[es[i]].prev = es[pv];
                // The mate loop use runs the same edges backwards.
                self.eus[eo[i]].next = eo[pv];
                self.eus[eo[i]].prev = eo[nx];
            }
            self.lus[lu_s].first_eu = es[0];
            self.lus[lu_o].first_eu = eo[0];
        }
        edges.sort_unstable();
        edges.dedup();
        for e in edges {
            if let Some(order) = self.consistent_order(e) {
                self.relink(e, &order, &mut fix);
            }
        }
        self.fix_shells(fix);
        Ok(f)
    }

    /// Kills a face with its uses, loops and edge uses (KF). Edges and
    /// vertices it leaves unused die with it; shells it disconnects are
    /// split, shells it empties die.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v: Vec<_> = (0..3).map(|_| t.make_vertex()).collect();
    /// let f = t.add_face(&v, r, r).unwrap();
    /// t.kill_face(f).unwrap();
    /// assert_eq!((t.num_faces(), t.num_edges(), t.num_vertices()), (0, 0, 0));
    /// ```
    pub fn kill_face(&mut self, f: FaceId) -> Result<(), EditError> {
        self.kill_faces(&[f])
    }

    /// Kills several faces, splitting the shells they disconnect once at
    /// the end (cheaper than one [`Topology::kill_face`] each, as
    /// re-checking a shell's connectivity walks the whole shell).
    pub fn kill_faces(&mut self, faces: &[FaceId]) -> Result<(), EditError> {
        for &f in faces {
            self.check_face(f)?;
        }
        let mut fix = ShellFix::default();
        let mut seen = HashSet::new();
        for &f in faces {
            if seen.insert(f) {
                self.kill_one_face(f, &mut fix);
            }
        }
        self.fix_shells(fix);
        Ok(())
    }

    /// Kills every face with a use in shell `s`, and so the shell (KS).
    /// Returns the faces killed.
    pub fn kill_shell(&mut self, s: ShellId) -> Result<Vec<FaceId>, EditError> {
        if !self.shells.alive(s) {
            return Err(EditError::Dead(Entity::Shell(s)));
        }
        let mut faces: Vec<FaceId> = self
            .shell_face_uses(s)
            .into_iter()
            .map(|fu| self.fus[fu].face)
            .collect();
        faces.sort_unstable();
        faces.dedup();
        self.kill_faces(&faces)?;
        Ok(faces)
    }

    fn kill_one_face(&mut self, f: FaceId, fix: &mut ShellFix) {
        let face = self.faces.kill(f);
        // The radial neighbours of each side were connected through it:
        // chain them so the connections can be re-checked.
        for &fu in &face.fu {
            fix.emptied.push(self.fus[fu].shell);
            let mut around = Vec::new();
            for &lu in &self.fus[fu].loop_uses {
                for eu in self.loop_use_edge_uses(lu) {
                    let n = self.eu_face_use(self.eus[eu].radial);
                    if self.fus[n].face != f {
                        around.push(n);
                    }
                }
            }
            fix.ends.extend(around);
        }
        let mut dead_edges = Vec::new();
        for &l in &face.loops {
            let lu_s = self.loops[l].lu[0];
            for u in self.loop_use_edge_uses(lu_s) {
                let w = self.eus[u].mate;
                let plus = if self.eu_is_forward(u) { u } else { w };
                let e = self.eus[u].edge;
                match self.unhook_sheet(e, plus) {
                    Some((x, y)) => fix.touched.extend([x, y]),
                    None => dead_edges.push(e),
                }
                for eu in [u, w] {
                    let o = self.eus[eu].origin;
                    self.vlist_remove(o, eu);
                    self.eus.kill(eu);
                    if self.vertices[o].first_eu.is_none() {
                        self.vertices.kill(o);
                    }
                }
            }
            for lu in self.loops[l].lu {
                self.lus.kill(lu);
            }
            self.loops.kill(l);
        }
        for e in dead_edges {
            self.edges.kill(e);
        }
        for fu in face.fu {
            self.slist_remove(fu);
            self.fus.kill(fu);
        }
    }

    // ---- radial order -----------------------------------------------------

    /// Imposes the radial order of `e`'s sheets: `sheets` is a permutation
    /// of [`Topology::radial_sheets`], counter-clockwise about the edge's
    /// reference direction. Callers that know the geometry use it where a
    /// region owns several wedges around one edge and the combinatorial
    /// rule cannot tell which is which. Shells are re-derived.
    pub fn set_radial_order(&mut self, e: EdgeId, sheets: &[EdgeUseId]) -> Result<(), EditError> {
        self.check_edge(e)?;
        let mut have = self.radial_sheets(e);
        let mut want = sheets.to_vec();
        have.sort_unstable();
        want.sort_unstable();
        if have != want {
            return Err(EditError::NotASheetPermutation(e));
        }
        let mut fix = ShellFix::default();
        self.relink(e, sheets, &mut fix);
        self.fix_shells(fix);
        Ok(())
    }

    /// Imposes the radial orders of many edges at once (see
    /// [`Topology::set_radial_order`]). Edges whose cyclic order is already
    /// the one given are left alone; the shells of the regions around the
    /// others are rebuilt once, from scratch, which costs the size of those
    /// regions instead of one repair per edge — the call to make after a
    /// bulk build ([`Model::sort_radial_all`](super::Model::sort_radial_all)).
    /// Returns the number of edges relinked.
    pub fn set_radial_orders(
        &mut self,
        orders: &[(EdgeId, Vec<EdgeUseId>)],
    ) -> Result<usize, EditError> {
        let mut current = Vec::with_capacity(orders.len());
        for (e, sheets) in orders {
            self.check_edge(*e)?;
            let have = self.radial_sheets(*e);
            let (mut a, mut b) = (have.clone(), sheets.clone());
            a.sort_unstable();
            b.sort_unstable();
            if a != b {
                return Err(EditError::NotASheetPermutation(*e));
            }
            current.push(have);
        }
        let mut regions = BTreeSet::new();
        let mut relinked = 0;
        for ((e, sheets), have) in orders.iter().zip(current) {
            let start = have.iter().position(|&x| x == sheets[0]).unwrap_or(0);
            let same = (0..have.len()).all(|i| have[(start + i) % have.len()] == sheets[i]);
            if same {
                continue;
            }
            for &x in sheets {
                regions.insert(self.eu_region(x));
                regions.insert(self.eu_region(self.eus[x].mate));
            }
            self.relink(*e, sheets, &mut ShellFix::default());
            relinked += 1;
        }
        for r in regions {
            self.rebuild_region_shells(r);
        }
        Ok(relinked)
    }

    // ---- internals ------------------------------------------------------

    fn new_loop(&mut self, f: FaceId, fu_s: FaceUseId, fu_o: FaceUseId) -> (LoopUseId, LoopUseId) {
        let l = self.loops.push(LoopRec {
            face: f,
            lu: [NIL_LU; 2],
        });
        let lu_rec = |fu| LoopUseRec {
            lp: l,
            fu,
            mate: NIL_LU,
            first_eu: NIL_EU,
        };
        let lu_s = self.lus.push(lu_rec(fu_s));
        let lu_o = self.lus.push(lu_rec(fu_o));
        self.lus[lu_s].mate = lu_o;
        self.lus[lu_o].mate = lu_s;
        self.loops[l].lu = [lu_s, lu_o];
        self.fus[fu_s].loop_uses.push(lu_s);
        self.fus[fu_o].loop_uses.push(lu_o);
        self.faces[f].loops.push(l);
        (lu_s, lu_o)
    }

    fn new_eu(&mut self, e: EdgeId, origin: VertexId, lu: LoopUseId) -> EdgeUseId {
        let eu = self.eus.push(EdgeUseRec {
            edge: e,
            origin,
            lu,
            next: NIL_EU,
            prev: NIL_EU,
            mate: NIL_EU,
            radial: NIL_EU,
            vnext: NIL_EU,
            vprev: NIL_EU,
        });
        self.vlist_insert(origin, eu);
        eu
    }

    /// Hooks the sheet whose forward use is `plus` into the radial cycle of
    /// `e`, in the gap that best matches regions (see the module docs).
    /// Returns the face uses that lost their radial link inside one region.
    fn insert_sheet(&mut self, e: EdgeId, plus: EdgeUseId) -> Option<(FaceUseId, FaceUseId)> {
        let minus = self.eus[plus].mate;
        let (lo, hi) = (self.eu_region(plus), self.eu_region(minus));
        let mut best: Option<((i32, bool), EdgeUseId)> = None;
        for s in self.radial_sheets(e) {
            let x = self.eus[s].mate;
            let y = self.eus[x].radial;
            let (rx, ry) = (self.eu_region(x), self.eu_region(y));
            let before = rx == ry;
            let gain = (rx == lo) as i32 + (hi == ry) as i32 - before as i32;
            let key = (gain, !before);
            if best.is_none_or(|(k, _)| key > k) {
                best = Some((key, x));
            }
        }
        let x = best.expect("a live edge has a sheet").1;
        let y = self.eus[x].radial;
        let broken = (self.eu_region(x) == self.eu_region(y))
            .then(|| (self.eu_face_use(x), self.eu_face_use(y)));
        self.eus[x].radial = plus;
        self.eus[plus].radial = x;
        self.eus[minus].radial = y;
        self.eus[y].radial = minus;
        broken
    }

    /// Unhooks the sheet whose forward use is `plus` from the radial cycle
    /// of `e`; returns the two uses now facing each other, or `None` when it
    /// was the last sheet.
    fn unhook_sheet(&mut self, e: EdgeId, plus: EdgeUseId) -> Option<(EdgeUseId, EdgeUseId)> {
        let minus = self.eus[plus].mate;
        let x = self.eus[plus].radial;
        if x == minus {
            return None;
        }
        let y = self.eus[minus].radial;
        self.eus[x].radial = y;
        self.eus[y].radial = x;
        if self.edges[e].first_eu == plus || self.edges[e].first_eu == minus {
            self.edges[e].first_eu = y;
        }
        Some((x, y))
    }

    /// When some wedge around `e` has different regions on its two sides
    /// and the sheets admit an order where none does, that order: an
    /// Eulerian circuit of the sheets seen as arcs `lower region → upper
    /// region`, taken in the current order where there is a choice.
    pub(crate) fn consistent_order(&self, e: EdgeId) -> Option<Vec<EdgeUseId>> {
        let sheets = self.radial_sheets(e);
        let lo: Vec<RegionId> = sheets.iter().map(|&s| self.eu_region(s)).collect();
        let hi: Vec<RegionId> = sheets
            .iter()
            .map(|&s| self.eu_region(self.eus[s].mate))
            .collect();
        let k = sheets.len();
        if (0..k).all(|i| hi[i] == lo[(i + 1) % k]) {
            return None;
        }
        let mut out: BTreeMap<RegionId, VecDeque<usize>> = BTreeMap::new();
        let mut balance: BTreeMap<RegionId, i64> = BTreeMap::new();
        for i in 0..k {
            out.entry(lo[i]).or_default().push_back(i);
            *balance.entry(lo[i]).or_default() += 1;
            *balance.entry(hi[i]).or_default() -= 1;
        }
        if balance.values().any(|&b| b != 0) {
            return None;
        }
        // Hierholzer on arcs.
        let mut stack: Vec<(RegionId, Option<usize>)> = vec![(lo[0], None)];
        let mut circuit = Vec::with_capacity(k);
        while let Some(&(r, arc)) = stack.last() {
            match out.get_mut(&r).and_then(VecDeque::pop_front) {
                Some(i) => stack.push((hi[i], Some(i))),
                None => {
                    stack.pop();
                    circuit.extend(arc);
                }
            }
        }
        if circuit.len() != k {
            return None;
        }
        circuit.reverse();
        Some(circuit.into_iter().map(|i| sheets[i]).collect())
    }

    /// Relinks the radial cycle of `e` to the sheet order `order`.
    fn relink(&mut self, e: EdgeId, order: &[EdgeUseId], fix: &mut ShellFix) {
        let k = order.len();
        let old: Vec<(EdgeUseId, EdgeUseId)> = order
            .iter()
            .map(|&s| {
                let m = self.eus[s].mate;
                (m, self.eus[m].radial)
            })
            .collect();
        for i in 0..k {
            let minus = self.eus[order[i]].mate;
            let next = order[(i + 1) % k];
            self.eus[minus].radial = next;
            self.eus[next].radial = minus;
        }
        self.edges[e].first_eu = order[0];
        for (m, r) in old {
            if self.eus[m].radial != r {
                fix.touched.extend([m, r]);
                if self.eu_region(m) == self.eu_region(r) {
                    fix.ends.extend([self.eu_face_use(m), self.eu_face_use(r)]);
                }
            }
        }
    }

    /// Restores the shell invariant — a shell is a connected component of
    /// its region's face uses under radial adjacency — after an operator:
    /// kills the shells it emptied, merges the shells of radially adjacent
    /// uses of one region among `touched`, then checks that any two `ends`
    /// still in one shell are connected, splitting the shell where they are
    /// not. Each check searches from both ends at once and stops when the
    /// searches meet or one runs out, so it costs about the size of the
    /// smaller side, not of the shell. Once every pair in a shell is
    /// connected the shell is, since each piece holds an end.
    pub(crate) fn fix_shells(&mut self, fix: ShellFix) {
        for s in fix.emptied {
            if self.shells.alive(s) && self.shells[s].len == 0 {
                self.kill_empty_shell(s);
            }
        }
        if let Some(mut regions) = self.deferred.take() {
            // In a bulk edit: note the regions, rebuild them at its end.
            for &eu in &fix.touched {
                if self.eus.alive(eu) {
                    regions.insert(self.eu_region(eu));
                    regions.insert(self.eu_region(self.eus[eu].radial));
                }
            }
            for &fu in &fix.ends {
                if self.fus.alive(fu) {
                    regions.insert(self.fu_region(fu));
                }
            }
            self.deferred = Some(regions);
            return;
        }
        for &eu in &fix.touched {
            if !self.eus.alive(eu) {
                continue;
            }
            let r = self.eus[eu].radial;
            let (a, b) = (
                self.fus[self.eu_face_use(eu)].shell,
                self.fus[self.eu_face_use(r)].shell,
            );
            if a != b && self.shells[a].region == self.shells[b].region {
                self.merge_shells(a, b);
            }
        }
        let mut ends = fix.ends;
        ends.retain(|&fu| self.fus.alive(fu));
        ends.sort_unstable();
        ends.dedup();
        let pairs = ends
            .iter()
            .enumerate()
            .flat_map(|(i, &a)| ends[i + 1..].iter().map(move |&b| (a, b)));
        for (a, b) in pairs {
            if self.fus[a].shell == self.fus[b].shell {
                if let Some(part) = self.separated(a, b) {
                    let region = self.shells[self.fus[a].shell].region;
                    let ns = self.new_shell(region);
                    for fu in part {
                        self.slist_remove(fu);
                        self.slist_insert(ns, fu);
                    }
                }
            }
        }
    }

    /// The radial neighbours of `fu` in its own shell.
    pub(crate) fn shell_neighbours(&self, fu: FaceUseId, out: &mut Vec<FaceUseId>) {
        out.clear();
        let s = self.fus[fu].shell;
        for &lu in &self.fus[fu].loop_uses {
            let first = self.lus[lu].first_eu;
            let mut eu = first;
            loop {
                let n = self.eu_face_use(self.eus[eu].radial);
                if self.fus[n].shell == s {
                    out.push(n);
                }
                eu = self.eus[eu].next;
                if eu == first {
                    break;
                }
            }
        }
    }

    /// Searches from `a` and `b` (same shell) in alternation. `None` when
    /// they are connected; otherwise the component of the side whose search
    /// ran out first.
    fn separated(&self, a: FaceUseId, b: FaceUseId) -> Option<Vec<FaceUseId>> {
        let mut side: HashMap<FaceUseId, bool> = HashMap::from([(a, false), (b, true)]);
        let mut queues = [vec![a], vec![b]];
        let mut heads = [0usize, 0];
        let mut nb = Vec::new();
        loop {
            for k in 0..2 {
                if heads[k] == queues[k].len() {
                    return Some(std::mem::take(&mut queues[k]));
                }
                let fu = queues[k][heads[k]];
                heads[k] += 1;
                self.shell_neighbours(fu, &mut nb);
                for &n in &nb {
                    match side.get(&n) {
                        Some(&s) if s != (k == 1) => return None,
                        Some(_) => {}
                        None => {
                            side.insert(n, k == 1);
                            queues[k].push(n);
                        }
                    }
                }
            }
        }
    }

    fn merge_shells(&mut self, a: ShellId, b: ShellId) {
        let (big, small) = if self.shells[a].len >= self.shells[b].len {
            (a, b)
        } else {
            (b, a)
        };
        for fu in self.shell_face_uses(small) {
            self.slist_remove(fu);
            self.slist_insert(big, fu);
        }
        self.kill_empty_shell(small);
    }
}
