//! Explicit compaction: drop tombstones, renumber live entities in id
//! order, and return the id remap every attribute table applies (the
//! redges/lox habit: operators stay O(change), compaction is O(model) and
//! happens when the caller decides).

use super::handles::*;
use super::store::*;
use std::marker::PhantomData;

/// Old id → new id for one kind of entity, `None` for a dead one.
///
/// ```
/// use terrane::topology::{IdMap, Topology, VertexId};
/// let mut t = Topology::new();
/// let v = [t.make_vertex(), t.make_vertex(), t.make_vertex()];
/// let m = IdMap::<VertexId>::from_live(&[true, false, true]);
/// assert_eq!(m.get(v[2]), Some(v[1]));
/// assert_eq!(m.get(v[1]), None);
/// ```
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IdMap<K> {
    new: Vec<Option<u32>>,
    live: usize,
    _k: PhantomData<K>,
}

impl<K: Handle> IdMap<K> {
    /// The map that keeps the slots marked live, in order.
    pub fn from_live(live: &[bool]) -> IdMap<K> {
        let mut n = 0u32;
        let new = live
            .iter()
            .map(|&l| {
                l.then(|| {
                    n += 1;
                    n - 1
                })
            })
            .collect();
        IdMap {
            new,
            live: n as usize,
            _k: PhantomData,
        }
    }

    /// The new id of `old`, or `None` when it was dead.
    pub fn get(&self, old: K) -> Option<K> {
        self.new
            .get(old.index())
            .copied()
            .flatten()
            .map(|i| K::from_index(i as usize))
    }

    /// Number of old slots.
    pub fn old_len(&self) -> usize {
        self.new.len()
    }

    /// Number of live entities (new slots).
    pub fn new_len(&self) -> usize {
        self.live
    }

    fn at(&self, old: K) -> K {
        self.get(old)
            .unwrap_or_else(|| panic!("compaction: live link to dead {old:?}"))
    }
}

/// The remap returned by [`Topology::compact`]: one [`IdMap`] per entity kind.
#[derive(Clone, Debug, PartialEq, Eq)]
#[allow(missing_docs)]
pub struct Remap {
    pub vertices: IdMap<VertexId>,
    pub edges: IdMap<EdgeId>,
    pub edge_uses: IdMap<EdgeUseId>,
    pub loops: IdMap<LoopId>,
    pub loop_uses: IdMap<LoopUseId>,
    pub faces: IdMap<FaceId>,
    pub face_uses: IdMap<FaceUseId>,
    pub shells: IdMap<ShellId>,
    pub regions: IdMap<RegionId>,
}

fn map_of<K: Handle, T>(s: &Store<K, T>) -> IdMap<K> {
    let live: Vec<bool> = s.items.iter().map(Option::is_some).collect();
    IdMap::from_live(&live)
}

fn rebuild<K: Handle, T>(s: &mut Store<K, T>, f: impl Fn(&mut T)) {
    let items: Vec<Option<T>> = std::mem::take(&mut s.items)
        .into_iter()
        .flatten()
        .map(|mut t| {
            f(&mut t);
            Some(t)
        })
        .collect();
    s.live = items.len();
    s.items = items;
}

impl Topology {
    /// Drops every tombstone and renumbers the live entities, keeping their
    /// relative order (so the exterior stays `R0`). Returns the remap to
    /// apply to every table keyed by a handle
    /// ([`Column::apply`](super::Column::apply)).
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
    /// let f = t.add_face(&v[..3], r, r).unwrap();
    /// t.kill_face(f).unwrap();
    /// let (a, b) = (t.make_vertex(), t.make_vertex());
    /// let g = t.add_face(&[v[3], a, b], r, r).unwrap();
    /// let m = t.compact();
    /// // Every handle is renumbered; the vertex and the face come first.
    /// assert_eq!(m.faces.get(g).map(|g| g.index()), Some(0));
    /// assert_eq!(m.vertices.get(v[3]).map(|v| v.index()), Some(0));
    /// t.validate().unwrap();
    /// ```
    pub fn compact(&mut self) -> Remap {
        let m = Remap {
            vertices: map_of(&self.vertices),
            edges: map_of(&self.edges),
            edge_uses: map_of(&self.eus),
            loops: map_of(&self.loops),
            loop_uses: map_of(&self.lus),
            faces: map_of(&self.faces),
            face_uses: map_of(&self.fus),
            shells: map_of(&self.shells),
            regions: map_of(&self.regions),
        };
        rebuild(&mut self.vertices, |r| {
            r.first_eu = r.first_eu.map(|u| m.edge_uses.at(u))
        });
        rebuild(&mut self.edges, |r| {
            r.v = r.v.map(|v| m.vertices.at(v));
            r.first_eu = m.edge_uses.at(r.first_eu);
        });
        rebuild(&mut self.eus, |r| {
            let u = |x| m.edge_uses.at(x);
            r.edge = m.edges.at(r.edge);
            r.origin = m.vertices.at(r.origin);
            r.lu = m.loop_uses.at(r.lu);
            r.next = u(r.next);
            r.prev = u(r.prev);
            r.mate = u(r.mate);
            r.radial = u(r.radial);
            r.vnext = u(r.vnext);
            r.vprev = u(r.vprev);
        });
        rebuild(&mut self.loops, |r| {
            r.face = m.faces.at(r.face);
            r.lu = r.lu.map(|x| m.loop_uses.at(x));
        });
        rebuild(&mut self.lus, |r| {
            r.lp = m.loops.at(r.lp);
            r.fu = m.face_uses.at(r.fu);
            r.mate = m.loop_uses.at(r.mate);
            r.first_eu = m.edge_uses.at(r.first_eu);
        });
        rebuild(&mut self.faces, |r| {
            r.fu = r.fu.map(|x| m.face_uses.at(x));
            for l in &mut r.loops {
                *l = m.loops.at(*l);
            }
        });
        rebuild(&mut self.fus, |r| {
            r.face = m.faces.at(r.face);
            r.mate = m.face_uses.at(r.mate);
            r.shell = m.shells.at(r.shell);
            r.snext = m.face_uses.at(r.snext);
            r.sprev = m.face_uses.at(r.sprev);
            for lu in &mut r.loop_uses {
                *lu = m.loop_uses.at(*lu);
            }
        });
        rebuild(&mut self.shells, |r| {
            r.region = m.regions.at(r.region);
            r.first_fu = m.face_uses.at(r.first_fu);
        });
        rebuild(&mut self.regions, |r| {
            for s in &mut r.shells {
                *s = m.shells.at(*s);
            }
        });
        m
    }
}
