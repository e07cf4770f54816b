//! The link store: plain `Vec`s of entity records with tombstones.
//!
//! Records hold links only — never a coordinate (the CGAL TDS_3 rule:
//! the combinatorial structure is "responsible for combinatorial
//! integrity", geometry lives elsewhere). Every list is a *cyclic* doubly
//! linked list threaded through the children, with the parent holding one
//! entry point, as in Weiler (1988) and the MMT framework ("topological
//! elements are doubly linked lists that are also linked to their parent
//! elements", Mello & Cavalcanti).
//!
//! Fields are private to `topology`: outside code edits through the Euler
//! operators of [`super::euler`] and reads through the queries here.

use super::handles::*;
use serde::{Deserialize, Serialize};
use std::marker::PhantomData;

/// A `Vec` of records where a killed record leaves a tombstone (`None`),
/// so that handles of the live ones stay valid until compaction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Store<K, T> {
    pub(crate) items: Vec<Option<T>>,
    pub(crate) live: usize,
    #[serde(skip)]
    pub(crate) _k: PhantomData<K>,
}

impl<K: Handle, T> Default for Store<K, T> {
    fn default() -> Self {
        Store {
            items: Vec::new(),
            live: 0,
            _k: PhantomData,
        }
    }
}

impl<K: Handle, T> Store<K, T> {
    pub(crate) fn push(&mut self, t: T) -> K {
        let k = K::from_index(self.items.len());
        self.items.push(Some(t));
        self.live += 1;
        k
    }

    pub(crate) fn get(&self, k: K) -> Option<&T> {
        self.items.get(k.index()).and_then(Option::as_ref)
    }

    pub(crate) fn alive(&self, k: K) -> bool {
        self.get(k).is_some()
    }

    pub(crate) fn kill(&mut self, k: K) -> T {
        let t = self.items[k.index()]
            .take()
            .unwrap_or_else(|| panic!("{k:?} killed twice"));
        self.live -= 1;
        t
    }

    pub(crate) fn ids(&self) -> impl Iterator<Item = K> + '_ {
        self.items
            .iter()
            .enumerate()
            .filter(|(_, t)| t.is_some())
            .map(|(i, _)| K::from_index(i))
    }

    pub(crate) fn slots(&self) -> usize {
        self.items.len()
    }
}

impl<K: Handle, T> std::ops::Index<K> for Store<K, T> {
    type Output = T;
    fn index(&self, k: K) -> &T {
        self.items[k.index()]
            .as_ref()
            .unwrap_or_else(|| panic!("{k:?} is dead"))
    }
}

impl<K: Handle, T> std::ops::IndexMut<K> for Store<K, T> {
    fn index_mut(&mut self, k: K) -> &mut T {
        self.items[k.index()]
            .as_mut()
            .unwrap_or_else(|| panic!("{k:?} is dead"))
    }
}

/// A vertex: the entry point of the cyclic list of the edge uses that
/// start at it (their origins are the vertex uses of Weiler's hierarchy).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct VertexRec {
    pub(crate) first_eu: Option<EdgeUseId>,
}

/// An edge between `v[0]` and `v[1]`; `v[0] → v[1]` is its reference
/// direction, around which the radial cycle turns counter-clockwise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct EdgeRec {
    pub(crate) v: [VertexId; 2],
    pub(crate) first_eu: EdgeUseId,
}

/// An edge use. `origin` is its vertex use; `next`/`prev` thread its loop
/// use; `mate` is the use on the other side of the same face, `radial` the
/// use on the radially adjacent face use (same region, same shell);
/// `vnext`/`vprev` thread the uses starting at `origin`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct EdgeUseRec {
    pub(crate) edge: EdgeId,
    pub(crate) origin: VertexId,
    pub(crate) lu: LoopUseId,
    pub(crate) next: EdgeUseId,
    pub(crate) prev: EdgeUseId,
    pub(crate) mate: EdgeUseId,
    pub(crate) radial: EdgeUseId,
    pub(crate) vnext: EdgeUseId,
    pub(crate) vprev: EdgeUseId,
}

/// A loop of a face; `lu[0]` is in the face's `Same` use.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct LoopRec {
    pub(crate) face: FaceId,
    pub(crate) lu: [LoopUseId; 2],
}

/// A loop use: entry point of its cyclic list of edge uses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct LoopUseRec {
    pub(crate) lp: LoopId,
    pub(crate) fu: FaceUseId,
    pub(crate) mate: LoopUseId,
    pub(crate) first_eu: EdgeUseId,
}

/// A face: its two uses (`Same` first) and its loops (outer loop first).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct FaceRec {
    pub(crate) fu: [FaceUseId; 2],
    pub(crate) loops: Vec<LoopId>,
}

/// A face use, threaded in its shell by `snext`/`sprev`; `loop_uses` is
/// parallel to the face's `loops`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct FaceUseRec {
    pub(crate) face: FaceId,
    pub(crate) orientation: Orientation,
    pub(crate) mate: FaceUseId,
    pub(crate) shell: ShellId,
    pub(crate) loop_uses: Vec<LoopUseId>,
    pub(crate) snext: FaceUseId,
    pub(crate) sprev: FaceUseId,
}

/// A shell: entry point of its cyclic list of face uses, its length, and
/// its position in its region's list (for O(1) removal).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct ShellRec {
    pub(crate) region: RegionId,
    pub(crate) first_fu: FaceUseId,
    pub(crate) len: u32,
    pub(crate) pos: u32,
}

/// A region and its shells.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct RegionRec {
    pub(crate) shells: Vec<ShellId>,
}

/// The Radial Edge topology of a model: regions, shells, face uses, loop
/// uses, edge uses (with their vertex uses) and the shared faces, loops,
/// edges and vertices — links only, no coordinates.
///
/// Edit it through the Euler operators ([`Topology::add_face`],
/// [`Topology::split_edge`], [`Topology::split_face`], …), check it with
/// [`Topology::validate`]. See the [module docs](super) for the radial
/// order rule and the Euler–Poincaré counts.
///
/// ```
/// use terrane::topology::{RegionId, Topology};
/// let mut t = Topology::new();
/// let rock = t.make_region();
/// let v: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
/// // A tetrahedron, faces counter-clockwise seen from outside.
/// for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
///     t.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, rock).unwrap();
/// }
/// t.validate().unwrap();
/// assert_eq!((t.num_vertices(), t.num_edges(), t.num_faces()), (4, 6, 4));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Topology {
    pub(crate) vertices: Store<VertexId, VertexRec>,
    pub(crate) edges: Store<EdgeId, EdgeRec>,
    pub(crate) eus: Store<EdgeUseId, EdgeUseRec>,
    pub(crate) loops: Store<LoopId, LoopRec>,
    pub(crate) lus: Store<LoopUseId, LoopUseRec>,
    pub(crate) faces: Store<FaceId, FaceRec>,
    pub(crate) fus: Store<FaceUseId, FaceUseRec>,
    pub(crate) shells: Store<ShellId, ShellRec>,
    pub(crate) regions: Store<RegionId, RegionRec>,
    /// Inside [`Topology::bulk`]: the regions whose shells are rebuilt at
    /// its end instead of after each operator.
    #[serde(skip)]
    pub(crate) deferred: Option<std::collections::BTreeSet<RegionId>>,
}

impl Default for Topology {
    fn default() -> Self {
        Topology::new()
    }
}

impl Topology {
    /// An empty model: only the exterior region [`RegionId::EXTERIOR`].
    ///
    /// ```
    /// let t = terrane::topology::Topology::new();
    /// assert_eq!(t.num_regions(), 1);
    /// t.validate().unwrap();
    /// ```
    pub fn new() -> Topology {
        let mut t = Topology {
            vertices: Store::default(),
            edges: Store::default(),
            eus: Store::default(),
            loops: Store::default(),
            lus: Store::default(),
            faces: Store::default(),
            fus: Store::default(),
            shells: Store::default(),
            regions: Store::default(),
            deferred: None,
        };
        let ext = t.regions.push(RegionRec::default());
        debug_assert_eq!(ext, RegionId::EXTERIOR);
        t
    }

    // ---- counts -------------------------------------------------------

    /// Live vertices.
    pub fn num_vertices(&self) -> usize {
        self.vertices.live
    }
    /// Live edges.
    pub fn num_edges(&self) -> usize {
        self.edges.live
    }
    /// Live edge uses.
    pub fn num_edge_uses(&self) -> usize {
        self.eus.live
    }
    /// Live loops (outer loops and holes).
    pub fn num_loops(&self) -> usize {
        self.loops.live
    }
    /// Live faces.
    pub fn num_faces(&self) -> usize {
        self.faces.live
    }
    /// Live shells.
    pub fn num_shells(&self) -> usize {
        self.shells.live
    }
    /// Live regions, the exterior included.
    pub fn num_regions(&self) -> usize {
        self.regions.live
    }

    /// Slots of the vertex store, tombstones included: the length an
    /// attribute column keyed by [`VertexId`] needs.
    pub fn vertex_slots(&self) -> usize {
        self.vertices.slots()
    }
    /// Slots of the face store, tombstones included.
    pub fn face_slots(&self) -> usize {
        self.faces.slots()
    }
    /// Slots of the region store, tombstones included.
    pub fn region_slots(&self) -> usize {
        self.regions.slots()
    }

    // ---- liveness and iteration ---------------------------------------

    /// Is `v` a live vertex?
    pub fn has_vertex(&self, v: VertexId) -> bool {
        self.vertices.alive(v)
    }
    /// Is `e` a live edge?
    pub fn has_edge(&self, e: EdgeId) -> bool {
        self.edges.alive(e)
    }
    /// Is `f` a live face?
    pub fn has_face(&self, f: FaceId) -> bool {
        self.faces.alive(f)
    }
    /// Is `s` a live shell?
    pub fn has_shell(&self, s: ShellId) -> bool {
        self.shells.alive(s)
    }
    /// Is `r` a live region?
    pub fn has_region(&self, r: RegionId) -> bool {
        self.regions.alive(r)
    }

    /// The live region numbered `index` (`RegionId::index`), as written
    /// in exports and mesh registries; `None` if there is none. The only
    /// way from a number back to a handle: handles are never forged.
    ///
    /// ```
    /// use terrane::topology::{Handle, RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// assert_eq!(t.region_at(r.index()), Some(r));
    /// assert_eq!(t.region_at(0), Some(RegionId::EXTERIOR));
    /// assert_eq!(t.region_at(7), None);
    /// ```
    pub fn region_at(&self, index: usize) -> Option<RegionId> {
        let r = RegionId(u32::try_from(index).ok()?);
        (index < self.region_slots() && self.has_region(r)).then_some(r)
    }
    /// The live face numbered `index` (`FaceId::index`); `None` if there
    /// is none.
    pub fn face_at(&self, index: usize) -> Option<FaceId> {
        let f = FaceId(u32::try_from(index).ok()?);
        (index < self.face_slots() && self.has_face(f)).then_some(f)
    }

    /// Live vertices in id order.
    pub fn vertices(&self) -> impl Iterator<Item = VertexId> + '_ {
        self.vertices.ids()
    }
    /// Live edges in id order.
    pub fn edges(&self) -> impl Iterator<Item = EdgeId> + '_ {
        self.edges.ids()
    }
    /// Live faces in id order.
    pub fn faces(&self) -> impl Iterator<Item = FaceId> + '_ {
        self.faces.ids()
    }
    /// Live shells in id order.
    pub fn shells(&self) -> impl Iterator<Item = ShellId> + '_ {
        self.shells.ids()
    }
    /// Live regions in id order, the exterior first.
    pub fn regions(&self) -> impl Iterator<Item = RegionId> + '_ {
        self.regions.ids()
    }

    // ---- navigation ---------------------------------------------------

    /// The two vertices of `e`, in its reference direction.
    pub fn edge_vertices(&self, e: EdgeId) -> [VertexId; 2] {
        self.edges[e].v
    }

    /// The edge of an edge use.
    pub fn eu_edge(&self, eu: EdgeUseId) -> EdgeId {
        self.eus[eu].edge
    }
    /// Where an edge use starts (its vertex use's vertex).
    pub fn eu_origin(&self, eu: EdgeUseId) -> VertexId {
        self.eus[eu].origin
    }
    /// Where an edge use ends (the origin of its mate).
    pub fn eu_end(&self, eu: EdgeUseId) -> VertexId {
        let e = &self.edges[self.eus[eu].edge];
        if e.v[0] == self.eus[eu].origin {
            e.v[1]
        } else {
            e.v[0]
        }
    }
    /// The mate of an edge use (same face, other side, opposite direction).
    pub fn eu_mate(&self, eu: EdgeUseId) -> EdgeUseId {
        self.eus[eu].mate
    }
    /// The radial neighbour of an edge use (adjacent face use around the
    /// edge, bounding the same region).
    pub fn eu_radial(&self, eu: EdgeUseId) -> EdgeUseId {
        self.eus[eu].radial
    }
    /// The next edge use in its loop use.
    pub fn eu_next(&self, eu: EdgeUseId) -> EdgeUseId {
        self.eus[eu].next
    }
    /// The face use an edge use bounds.
    pub fn eu_face_use(&self, eu: EdgeUseId) -> FaceUseId {
        self.lus[self.eus[eu].lu].fu
    }
    /// The face of an edge use.
    pub fn eu_face(&self, eu: EdgeUseId) -> FaceId {
        self.fus[self.eu_face_use(eu)].face
    }
    /// The region on the side of an edge use's face use.
    pub fn eu_region(&self, eu: EdgeUseId) -> RegionId {
        self.fu_region(self.eu_face_use(eu))
    }
    /// Does `eu` run along its edge's reference direction?
    pub fn eu_is_forward(&self, eu: EdgeUseId) -> bool {
        self.edges[self.eus[eu].edge].v[0] == self.eus[eu].origin
    }

    /// The two face uses of `f`: `[Same, Opposite]`.
    pub fn face_uses(&self, f: FaceId) -> [FaceUseId; 2] {
        self.faces[f].fu
    }
    /// The face of a face use.
    pub fn fu_face(&self, fu: FaceUseId) -> FaceId {
        self.fus[fu].face
    }
    /// The orientation of a face use.
    pub fn fu_orientation(&self, fu: FaceUseId) -> Orientation {
        self.fus[fu].orientation
    }
    /// The mate of a face use (the other side of the face).
    pub fn fu_mate(&self, fu: FaceUseId) -> FaceUseId {
        self.fus[fu].mate
    }
    /// The shell of a face use.
    pub fn fu_shell(&self, fu: FaceUseId) -> ShellId {
        self.fus[fu].shell
    }
    /// The region a face use bounds (its normal points out of it).
    pub fn fu_region(&self, fu: FaceUseId) -> RegionId {
        self.shells[self.fus[fu].shell].region
    }
    /// The loop uses of a face use (outer first).
    pub fn fu_loop_uses(&self, fu: FaceUseId) -> &[LoopUseId] {
        &self.fus[fu].loop_uses
    }

    /// The region of a shell.
    pub fn shell_region(&self, s: ShellId) -> RegionId {
        self.shells[s].region
    }
    /// The shells of a region.
    pub fn region_shells(&self, r: RegionId) -> &[ShellId] {
        &self.regions[r].shells
    }

    /// The face uses of a shell, in list order.
    pub fn shell_face_uses(&self, s: ShellId) -> Vec<FaceUseId> {
        let sh = &self.shells[s];
        let mut out = Vec::with_capacity(sh.len as usize);
        let mut fu = sh.first_fu;
        for _ in 0..sh.len {
            out.push(fu);
            fu = self.fus[fu].snext;
        }
        out
    }

    /// The edge uses of a loop use, in loop order.
    pub fn loop_use_edge_uses(&self, lu: LoopUseId) -> Vec<EdgeUseId> {
        let first = self.lus[lu].first_eu;
        let mut out = vec![first];
        let mut eu = self.eus[first].next;
        while eu != first {
            out.push(eu);
            eu = self.eus[eu].next;
        }
        out
    }

    /// The loops of `f` as vertex cycles in the face's own (`Same`) order,
    /// the outer loop first.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v: Vec<_> = (0..3).map(|_| t.make_vertex()).collect();
    /// let f = t.add_face(&v, RegionId::EXTERIOR, r).unwrap();
    /// assert_eq!(t.face_loops(f), vec![v.clone()]);
    /// ```
    pub fn face_loops(&self, f: FaceId) -> Vec<Vec<VertexId>> {
        let fu = self.faces[f].fu[0];
        self.fus[fu]
            .loop_uses
            .iter()
            .map(|&lu| {
                self.loop_use_edge_uses(lu)
                    .into_iter()
                    .map(|eu| self.eus[eu].origin)
                    .collect()
            })
            .collect()
    }

    /// The outer loop of `f` as a vertex cycle, in the face's own order.
    pub fn face_vertices(&self, f: FaceId) -> Vec<VertexId> {
        let fu = self.faces[f].fu[0];
        let lu = self.fus[fu].loop_uses[0];
        self.loop_use_edge_uses(lu)
            .into_iter()
            .map(|eu| self.eus[eu].origin)
            .collect()
    }

    /// `(front, back)`: the region the face normal points into and the one
    /// behind it. The `Same` use bounds `back`, the `Opposite` use `front`.
    pub fn face_regions(&self, f: FaceId) -> (RegionId, RegionId) {
        let [s, o] = self.faces[f].fu;
        (self.fu_region(o), self.fu_region(s))
    }

    /// The *sheets* of `e` in radial order: one forward edge use (running
    /// `v[0] → v[1]`) per occurrence of the edge in a face, counter-clockwise
    /// about the reference direction. The sheet's other edge use is its
    /// mate. A lamina edge has one sheet.
    pub fn radial_sheets(&self, e: EdgeId) -> Vec<EdgeUseId> {
        let first = self.edges[e].first_eu;
        let start = if self.eu_is_forward(first) {
            first
        } else {
            self.eus[first].mate
        };
        let mut out = vec![start];
        // mate then radial: from the sheet's lower side to its upper side,
        // then across the wedge to the next sheet's lower side.
        let mut eu = self.eus[self.eus[start].mate].radial;
        while eu != start && out.len() <= self.eus.slots() {
            out.push(eu);
            eu = self.eus[self.eus[eu].mate].radial;
        }
        out
    }

    /// The faces around `e` in radial order (a face using the edge twice
    /// appears twice).
    pub fn edge_faces(&self, e: EdgeId) -> Vec<FaceId> {
        self.radial_sheets(e)
            .into_iter()
            .map(|eu| self.eu_face(eu))
            .collect()
    }

    /// The edge uses starting at `v` (its vertex uses).
    pub fn vertex_edge_uses(&self, v: VertexId) -> Vec<EdgeUseId> {
        let mut out = Vec::new();
        if let Some(first) = self.vertices[v].first_eu {
            out.push(first);
            let mut eu = self.eus[first].vnext;
            while eu != first {
                out.push(eu);
                eu = self.eus[eu].vnext;
            }
        }
        out
    }

    /// The distinct edges at `v`, in id order.
    pub fn vertex_edges(&self, v: VertexId) -> Vec<EdgeId> {
        let mut es: Vec<EdgeId> = self
            .vertex_edge_uses(v)
            .into_iter()
            .map(|eu| self.eus[eu].edge)
            .collect();
        es.sort_unstable();
        es.dedup();
        es
    }

    /// An edge joining `a` and `b` (either direction), if any.
    pub fn find_edge(&self, a: VertexId, b: VertexId) -> Option<EdgeId> {
        let first = self.vertices.get(a)?.first_eu?;
        let mut eu = first;
        loop {
            let e = self.eus[eu].edge;
            let ev = self.edges[e].v;
            if (ev[0] == a && ev[1] == b) || (ev[0] == b && ev[1] == a) {
                return Some(e);
            }
            eu = self.eus[eu].vnext;
            if eu == first {
                return None;
            }
        }
    }

    // ---- list plumbing (crate-private) --------------------------------

    pub(crate) fn vlist_insert(&mut self, v: VertexId, eu: EdgeUseId) {
        match self.vertices[v].first_eu {
            None => {
                self.eus[eu].vnext = eu;
                self.eus[eu].vprev = eu;
                self.vertices[v].first_eu = Some(eu);
            }
            Some(first) => {
                let last = self.eus[first].vprev;
                self.eus[eu].vnext = first;
                self.eus[eu].vprev = last;
                self.eus[last].vnext = eu;
                self.eus[first].vprev = eu;
            }
        }
    }

    pub(crate) fn vlist_remove(&mut self, v: VertexId, eu: EdgeUseId) {
        let (n, p) = (self.eus[eu].vnext, self.eus[eu].vprev);
        if n == eu {
            self.vertices[v].first_eu = None;
        } else {
            self.eus[p].vnext = n;
            self.eus[n].vprev = p;
            if self.vertices[v].first_eu == Some(eu) {
                self.vertices[v].first_eu = Some(n);
            }
        }
    }

    pub(crate) fn slist_insert(&mut self, s: ShellId, fu: FaceUseId) {
        self.fus[fu].shell = s;
        if self.shells[s].len == 0 {
            self.fus[fu].snext = fu;
            self.fus[fu].sprev = fu;
            self.shells[s].first_fu = fu;
        } else {
            let first = self.shells[s].first_fu;
            let last = self.fus[first].sprev;
            self.fus[fu].snext = first;
            self.fus[fu].sprev = last;
            self.fus[last].snext = fu;
            self.fus[first].sprev = fu;
        }
        self.shells[s].len += 1;
    }

    pub(crate) fn slist_remove(&mut self, fu: FaceUseId) {
        let s = self.fus[fu].shell;
        let (n, p) = (self.fus[fu].snext, self.fus[fu].sprev);
        self.fus[p].snext = n;
        self.fus[n].sprev = p;
        if self.shells[s].first_fu == fu {
            self.shells[s].first_fu = n;
        }
        self.shells[s].len -= 1;
    }

    /// A new empty shell of `r` (crate-private: a public shell is never
    /// empty; operators fill it at once).
    pub(crate) fn new_shell(&mut self, r: RegionId) -> ShellId {
        let s = self.shells.push(ShellRec {
            region: r,
            first_fu: FaceUseId(u32::MAX),
            len: 0,
            pos: 0,
        });
        self.attach_shell(r, s);
        s
    }

    /// Appends shell `s` to region `r`'s list.
    pub(crate) fn attach_shell(&mut self, r: RegionId, s: ShellId) {
        self.shells[s].region = r;
        self.shells[s].pos = self.regions[r].shells.len() as u32;
        self.regions[r].shells.push(s);
    }

    /// Removes shell `s` from its region's list (swapping the last in).
    pub(crate) fn detach_shell(&mut self, s: ShellId) {
        let r = self.shells[s].region;
        let pos = self.shells[s].pos as usize;
        let list = &mut self.regions[r].shells;
        list.swap_remove(pos);
        if let Some(&moved) = list.get(pos) {
            self.shells[moved].pos = pos as u32;
        }
    }

    pub(crate) fn kill_empty_shell(&mut self, s: ShellId) {
        debug_assert_eq!(self.shells[s].len, 0);
        self.detach_shell(s);
        self.shells.kill(s);
    }
}
