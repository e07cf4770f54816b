//! The split and merge operators of [`super`]: an edge split at a new
//! vertex and its inverse (ESPLIT = MEV / KEV), a face split by a new edge
//! and its inverse (MEF / KEF).

use super::*;

impl Topology {
    // ---- edge split / join ----------------------------------------------

    /// Splits edge `e = (a, b)` at a new vertex `v` into `(a, v)` (keeping
    /// the id `e`) and a new edge `(v, b)` (ESPLIT, a make-vertex-edge).
    /// Every face around `e` gains the vertex; radial order and shells are
    /// unchanged. Returns `(v, new edge)`.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v: Vec<_> = (0..3).map(|_| t.make_vertex()).collect();
    /// let f = t.add_face(&v, r, r).unwrap();
    /// let e = t.find_edge(v[0], v[1]).unwrap();
    /// let (m, _) = t.split_edge(e).unwrap();
    /// assert_eq!(t.face_vertices(f), vec![v[0], m, v[1], v[2]]);
    /// t.validate().unwrap();
    /// ```
    pub fn split_edge(&mut self, e: EdgeId) -> Result<(VertexId, EdgeId), EditError> {
        self.check_edge(e)?;
        let [a, b] = self.edges[e].v;
        let mut all = Vec::new();
        for s in self.radial_sheets(e) {
            all.extend([s, self.eus[s].mate]);
        }
        let v = self.make_vertex();
        let e2 = self.edges.push(EdgeRec {
            v: [v, b],
            first_eu: NIL_EU,
        });
        self.edges[e].v = [a, v];
        // u keeps its origin; its second half u2 starts at v.
        let mut half = HashMap::with_capacity(all.len());
        for &u in &all {
            let lu = self.eus[u].lu;
            let from_a = self.eus[u].origin == a;
            let u2 = self.new_eu(if from_a { e2 } else { e }, v, lu);
            if !from_a {
                self.eus[u].edge = e2;
            }
            let nx = self.eus[u].next;
            self.eus[u2].next = nx;
            self.eus[u2].prev = u;
            self.eus[nx].prev = u2;
            self.eus[u].next = u2;
            half.insert(u, u2);
        }
        // A link u ↔ w (w runs from b to a when u runs from a to b) becomes
        // u ↔ w2 and u2 ↔ w: the halves on the same new edge.
        let old: Vec<(EdgeUseId, EdgeUseId, EdgeUseId)> = all
            .iter()
            .map(|&u| (u, self.eus[u].mate, self.eus[u].radial))
            .collect();
        for (u, m, r) in old {
            let u2 = half[&u];
            self.eus[u].mate = half[&m];
            self.eus[u2].mate = m;
            self.eus[u].radial = half[&r];
            self.eus[u2].radial = r;
        }
        let fwd_e = all
            .iter()
            .copied()
            .find(|&u| self.eus[u].origin == a)
            .expect("an edge has a use in each direction");
        self.edges[e].first_eu = fwd_e;
        self.edges[e2].first_eu = half[&fwd_e];
        Ok((v, e2))
    }

    /// Joins the two edges at a vertex `v` of degree two into one and kills
    /// `v` (KEV, the inverse of [`Topology::split_edge`]). The edge with the
    /// smaller id survives and is returned. Every face passing through `v`
    /// must go straight from one edge to the other, and the two radial
    /// cycles must match.
    pub fn join_edges(&mut self, v: VertexId) -> Result<EdgeId, EditError> {
        self.check_vertex(v)?;
        let no = |reason| EditError::NotJoinable { vertex: v, reason };
        let es = self.vertex_edges(v);
        if es.len() != 2 {
            return Err(no("it is not on exactly two edges"));
        }
        let (keep, gone) = (es[0], es[1]);
        let other = |t: &Topology, e: EdgeId| {
            let ev = t.edges[e].v;
            if ev[0] == v {
                ev[1]
            } else {
                ev[0]
            }
        };
        let far = other(self, gone);
        if other(self, keep) == far {
            return Err(no("both edges join the same two vertices"));
        }
        // Each use d leaving v is deleted; k = prev(d), arriving at v on the
        // other edge, is extended over d and takes d's links.
        let ds = self.vertex_edge_uses(v);
        let mut ks = HashMap::with_capacity(ds.len());
        for &d in &ds {
            let k = self.eus[d].prev;
            if self.eus[k].edge == self.eus[d].edge {
                return Err(no("a face turns back at it"));
            }
            ks.insert(k, d);
        }
        let link = |t: &Topology, k: EdgeUseId, radial: bool| {
            let d = ks[&k];
            if radial {
                t.eus[d].radial
            } else {
                t.eus[d].mate
            }
        };
        for &k in ks.keys() {
            for radial in [false, true] {
                let w = link(self, k, radial);
                if !ks.contains_key(&w) || link(self, w, radial) != k {
                    return Err(no("the radial cycles of its two edges differ"));
                }
            }
        }
        let new: Vec<(EdgeUseId, EdgeUseId, EdgeUseId, EdgeUseId)> = ks
            .iter()
            .map(|(&k, &d)| (k, d, self.eus[d].mate, self.eus[d].radial))
            .collect();
        for &(k, d, m, r) in &new {
            let nx = self.eus[d].next;
            self.eus[k].next = nx;
            self.eus[nx].prev = k;
            self.eus[k].edge = keep;
            self.eus[k].mate = m;
            self.eus[k].radial = r;
            let lu = self.eus[d].lu;
            if self.lus[lu].first_eu == d {
                self.lus[lu].first_eu = k;
            }
        }
        for &(_, d, _, _) in &new {
            self.vlist_remove(v, d);
            self.eus.kill(d);
        }
        let ev = &mut self.edges[keep].v;
        if ev[0] == v {
            ev[0] = far;
        } else {
            ev[1] = far;
        }
        self.edges[keep].first_eu = new[0].0;
        self.edges.kill(gone);
        self.vertices.kill(v);
        Ok(keep)
    }

    // ---- face split / merge ---------------------------------------------

    /// Splits face `f` by a new edge between vertices `a` and `b` of one of
    /// its loops (MEF). `f` keeps the part of the loop from `a` to `b` and
    /// its holes; the new face, returned with the new edge, gets the part
    /// from `b` to `a`. Both sides of the face are split, so both new face
    /// uses join the shells of the old ones.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
    /// let f = t.add_face(&v, RegionId::EXTERIOR, r).unwrap();
    /// let (_, g) = t.split_face(f, v[0], v[2]).unwrap();
    /// assert_eq!(t.face_vertices(f), vec![v[0], v[1], v[2]]);
    /// assert_eq!(t.face_vertices(g), vec![v[2], v[3], v[0]]);
    /// assert_eq!(t.face_regions(g), (RegionId::EXTERIOR, r));
    /// ```
    pub fn split_face(
        &mut self,
        f: FaceId,
        a: VertexId,
        b: VertexId,
    ) -> Result<(EdgeId, FaceId), EditError> {
        self.check_face(f)?;
        self.check_vertex(a)?;
        self.check_vertex(b)?;
        if a == b {
            return Err(EditError::NotOnLoop { face: f, vertex: b });
        }
        let [fu_s, fu_o] = self.faces[f].fu;
        let mut found = None;
        for &lu in &self.fus[fu_s].loop_uses {
            let eus = self.loop_use_edge_uses(lu);
            let at = |v| {
                let hits: Vec<EdgeUseId> = eus
                    .iter()
                    .copied()
                    .filter(|&u| self.eus[u].origin == v)
                    .collect();
                hits
            };
            let (ha, hb) = (at(a), at(b));
            if ha.len() == 1 && hb.len() == 1 {
                found = Some((ha[0], hb[0]));
                break;
            }
        }
        let (ea, eb) = found.ok_or(EditError::NotOnLoop { face: f, vertex: a })?;
        if self.eu_end(ea) == b || self.eu_end(eb) == a {
            return Err(EditError::AdjacentVertices { face: f, a, b });
        }
        let lu_s = self.eus[ea].lu;
        let lu_o = self.lus[lu_s].mate;
        let (pa, pb) = (self.eus[ea].prev, self.eus[eb].prev);
        let (ma, mpa, meb, mpb) = (
            self.eus[ea].mate,
            self.eus[pa].mate,
            self.eus[eb].mate,
            self.eus[pb].mate,
        );

        let g = self.faces.push(FaceRec {
            fu: [NIL_FU; 2],
            loops: Vec::new(),
        });
        let gu = |t: &mut Topology, o, mate_of: FaceUseId| {
            let fu = t.fus.push(FaceUseRec {
                face: g,
                orientation: o,
                mate: NIL_FU,
                shell: t.fus[mate_of].shell,
                loop_uses: Vec::new(),
                snext: NIL_FU,
                sprev: NIL_FU,
            });
            let s = t.fus[mate_of].shell;
            t.slist_insert(s, fu);
            fu
        };
        let gs = gu(self, Orientation::Same, fu_s);
        let go = gu(self, Orientation::Opposite, fu_o);
        self.fus[gs].mate = go;
        self.fus[go].mate = gs;
        self.faces[g].fu = [gs, go];
        let (gl_s, gl_o) = self.new_loop(g, gs, go);

        let ne = self.edges.push(EdgeRec {
            v: [a, b],
            first_eu: NIL_EU,
        });
        let n1 = self.new_eu(ne, b, lu_s); // f, Same:  b → a
        let n2 = self.new_eu(ne, a, gl_s); // g, Same:  a → b
        let n3 = self.new_eu(ne, a, lu_o); // f, Opp.:  a → b
        let n4 = self.new_eu(ne, b, gl_o); // g, Opp.:  b → a
        self.eus[n1].mate = n3;
        self.eus[n3].mate = n1;
        self.eus[n2].mate = n4;
        self.eus[n4].mate = n2;
        // Coplanar halves of one face: the Same uses face each other across
        // the new edge, and so do the Opposite uses.
        self.eus[n1].radial = n2;
        self.eus[n2].radial = n1;
        self.eus[n3].radial = n4;
        self.eus[n4].radial = n3;
        self.edges[ne].first_eu = n3;

        // Move b → … → a (Same side) and its mates to g.
        let mut u = eb;
        while u != ea {
            self.eus[u].lu = gl_s;
            let m = self.eus[u].mate;
            self.eus[m].lu = gl_o;
            u = self.eus[u].next;
        }
        let link = |t: &mut Topology, x: EdgeUseId, y: EdgeUseId| {
            t.eus[x].next = y;
            t.eus[y].prev = x;
        };
        link(self, pb, n1);
        link(self, n1, ea);
        link(self, pa, n2);
        link(self, n2, eb);
        link(self, ma, n3);
        link(self, n3, mpb);
        link(self, meb, n4);
        link(self, n4, mpa);
        self.lus[lu_s].first_eu = ea;
        self.lus[gl_s].first_eu = eb;
        self.lus[lu_o].first_eu = n3;
        self.lus[gl_o].first_eu = n4;
        Ok((ne, g))
    }

    /// Removes edge `e` and merges the two faces on either side of it into
    /// the one with the smaller id (KEF, the inverse of
    /// [`Topology::split_face`]). `e` must have exactly two sheets, from two
    /// different faces bounding the same regions. Returns the surviving face.
    pub fn merge_faces(&mut self, e: EdgeId) -> Result<FaceId, EditError> {
        self.check_edge(e)?;
        let no = |reason| EditError::NotMergeable { edge: e, reason };
        let sheets = self.radial_sheets(e);
        if sheets.len() != 2 {
            return Err(no("it does not have exactly two faces"));
        }
        let (f0, f1) = (self.eu_face(sheets[0]), self.eu_face(sheets[1]));
        if f0 == f1 {
            return Err(no("the same face lies on both sides"));
        }
        let (f, g) = if f0 < f1 { (f0, f1) } else { (f1, f0) };
        let [fs, fo] = self.faces[f].fu;
        let s = if self.eu_face(sheets[0]) == f {
            sheets[0]
        } else {
            sheets[1]
        };
        let u = if self.eu_face_use(s) == fs {
            s
        } else {
            self.eus[s].mate
        };
        let x = self.eus[u].radial;
        let gx = self.eu_face_use(x);
        if self.fu_region(gx) != self.fu_region(fs)
            || self.fu_region(self.fus[gx].mate) != self.fu_region(fo)
        {
            return Err(no("the two faces bound different regions"));
        }
        let gy = self.fus[gx].mate;
        // Splice the loops of g into f, side by side.
        for (ff, eu_f, gg, eu_g) in [(fs, u, gx, x), (fo, self.eus[u].mate, gy, self.eus[x].mate)] {
            let (lu_a, lu_b) = (self.eus[eu_f].lu, self.eus[eu_g].lu);
            let (p1, n1) = (self.eus[eu_f].prev, self.eus[eu_f].next);
            let (p2, n2) = (self.eus[eu_g].prev, self.eus[eu_g].next);
            for w in self.loop_use_edge_uses(lu_b) {
                self.eus[w].lu = lu_a;
            }
            self.eus[p1].next = n2;
            self.eus[n2].prev = p1;
            self.eus[p2].next = n1;
            self.eus[n1].prev = p2;
            self.lus[lu_a].first_eu = n1;
            // g's other loops (holes) move over to f's matching side.
            for lu in self.fus[gg].loop_uses.clone() {
                if lu != lu_b {
                    self.lus[lu].fu = ff;
                    self.fus[ff].loop_uses.push(lu);
                }
            }
            for w in [eu_f, eu_g] {
                let o = self.eus[w].origin;
                self.vlist_remove(o, w);
                self.eus.kill(w);
            }
        }
        // Loops of g: the spliced one dies, the others now belong to f.
        let g_loops = std::mem::take(&mut self.faces[g].loops);
        for l in g_loops {
            let [l0, l1] = self.loops[l].lu;
            let spliced = self.lus[l0].fu == gx
                || self.lus[l0].fu == gy
                || self.lus[l1].fu == gx
                || self.lus[l1].fu == gy;
            if spliced {
                self.lus.kill(l0);
                self.lus.kill(l1);
                self.loops.kill(l);
            } else {
                self.loops[l].face = f;
                self.loops[l].lu = if self.lus[l0].fu == fs {
                    [l0, l1]
                } else {
                    [l1, l0]
                };
                self.faces[f].loops.push(l);
            }
        }
        self.faces.kill(g);
        for fu in [gx, gy] {
            self.slist_remove(fu);
            self.fus.kill(fu);
        }
        self.edges.kill(e);
        Ok(f)
    }
}
