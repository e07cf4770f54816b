//! A [`Model`] as named integer and float columns (`crate::codec`), the
//! body of the compact binary model file.
//!
//! Every store is kept slot for slot — tombstones, handles and the order
//! of every cyclic list as they are — so a loaded model equals the saved
//! one (`==`), whatever edits made it. What is left out is what the other
//! columns determine, and only when it does on this model (checked while
//! packing, stored otherwise):
//!
//! * `prev` links (edge uses in a loop, around a vertex; face uses in a
//!   shell): the inverse of `next`;
//! * an edge use's origin as *which end of its edge* (one bit) rather than
//!   a vertex id;
//! * the counts of live records (the slots minus the tombstones);
//! * face planes that are the Newell fit of the outer loop
//!   ([`Model::refit_plane`]); the others are stored as exceptions.
//!
//! The topology is validated as soon as its columns are read, before the
//! planes are refitted from it (a refit walks loops, which a corrupted
//! file could make endless).

use super::fault::Fault;
use super::handles::*;
use super::model::{Attributes, Column, FaceKind, Geometry, Model, Plane};
use super::store::*;
use super::TopologyError;
use crate::codec::{from_plus_one, some_plus_one, to_u32, Columns, Decoded, PackError};
use crate::data::FormationId;
use glam::DVec3;
use thiserror::Error;

/// Why packed columns are not a model.
#[derive(Debug, Error)]
pub(crate) enum UnpackError {
    /// A column is missing or malformed.
    #[error(transparent)]
    Column(#[from] PackError),
    /// The columns are well-formed but the links they make are not a valid
    /// Radial Edge topology.
    #[error("{0}")]
    Topology(#[from] TopologyError),
}

type R<T> = Result<T, UnpackError>;

impl Model {
    /// Writes the model's columns into `c` (the fault table is the
    /// caller's: it is not columnar).
    pub(crate) fn pack(&self, c: &mut Columns) {
        pack_topology(&self.topology, c);
        pack_geometry(self, c);
        let a = &self.attributes;
        put_column(c, "region.formation", &a.region_formation, |f| {
            some_plus_one(f.map(|f| f.0))
        });
        put_column(c, "face.kind", &a.face_kind, |k| *k as u64);
        put_column(c, "face.fault", &a.face_fault, |f| {
            some_plus_one(f.map(|f| f.0))
        });
    }

    /// The model packed into `c` by [`Model::pack`], with its topology
    /// validated.
    pub(crate) fn unpack(c: &Decoded, faults: Vec<Fault>) -> Result<Model, UnpackError> {
        let topology = unpack_topology(c)?;
        topology.validate()?;
        let region_formation = get_column(c, "region.formation", |v| {
            Ok(from_plus_one("region.formation", v)?.map(FormationId))
        })?;
        let face_kind = get_column(c, "face.kind", |v| match v {
            0 => Ok(FaceKind::Contact),
            1 => Ok(FaceKind::ModelBox),
            2 => Ok(FaceKind::Fault),
            _ => Err(PackError::bad(
                "face.kind",
                format!("unknown face kind {v}"),
            )),
        })?;
        let face_fault = get_column(c, "face.fault", |v| {
            Ok(from_plus_one("face.fault", v)?.map(super::FaultId))
        })?;
        let mut m = Model {
            topology,
            geometry: Geometry::default(),
            attributes: Attributes {
                region_formation,
                face_kind,
                face_fault,
                faults,
            },
        };
        unpack_geometry(c, &mut m)?;
        Ok(m)
    }
}

// ---- stores -------------------------------------------------------------

/// The slot count and the tombstones of a store.
fn put_slots<K, T>(c: &mut Columns, name: &str, s: &Store<K, T>) {
    c.put_ints(&format!("{name}.slots"), &[s.items.len() as u64]);
    let dead: Vec<u64> = (0..s.items.len())
        .filter(|&i| s.items[i].is_none())
        .map(|i| i as u64)
        .collect();
    c.put_ints(&format!("{name}.dead"), &dead);
}

/// One field of every live record of a store.
fn put_field<K, T>(c: &mut Columns, name: &str, s: &Store<K, T>, f: impl Fn(&T) -> u64) {
    let v: Vec<u64> = s.items.iter().flatten().map(f).collect();
    c.put_ints(name, &v);
}

/// A `Vec` field of every live record: its lengths and its items in order.
fn put_lists<K, T, H: Handle>(
    c: &mut Columns,
    name: &str,
    s: &Store<K, T>,
    f: impl Fn(&T) -> &[H],
) {
    put_field(c, &format!("{name}.len"), s, |r| f(r).len() as u64);
    let flat: Vec<u64> = s
        .items
        .iter()
        .flatten()
        .flat_map(|r| f(r).iter().map(|h| h.index() as u64))
        .collect();
    c.put_ints(name, &flat);
}

/// `next` links with their inverse `prev` dropped when it is one.
fn put_cycle<K, T>(
    c: &mut Columns,
    name: &str,
    s: &Store<K, T>,
    next: impl Fn(&T) -> u32,
    prev: impl Fn(&T) -> u32,
) {
    put_field(c, &format!("{name}.next"), s, |r| u64::from(next(r)));
    let alive: Vec<bool> = s.items.iter().map(Option::is_some).collect();
    let nexts: Vec<u32> = s.items.iter().flatten().map(&next).collect();
    let prevs: Vec<u32> = s.items.iter().flatten().map(&prev).collect();
    if inverse(&alive, &nexts).as_ref() != Ok(&prevs) {
        put_field(c, &format!("{name}.prev"), s, |r| u64::from(prev(r)));
    }
}

/// The `prev` links inverting `next` (one per live slot, in order) over
/// the live slots `alive`, or the first live slot whose `next` is dead, out
/// of range or taken twice. Packing and loading share it, so a `prev`
/// column is left out exactly when loading would derive the same links.
fn inverse(alive: &[bool], next: &[u32]) -> Result<Vec<u32>, usize> {
    let live = || (0..alive.len()).filter(|&i| alive[i]);
    let mut prev = vec![u32::MAX; alive.len()];
    for (i, &n) in live().zip(next) {
        let n = n as usize;
        if !alive.get(n).copied().unwrap_or(false) || prev[n] != u32::MAX {
            return Err(i);
        }
        prev[n] = i as u32;
    }
    Ok(live().map(|i| prev[i]).collect())
}

/// The live slots of a store read back: `alive[i]` for every slot, and
/// the live count (checked against the slot count).
struct Slots {
    alive: Vec<bool>,
    live: usize,
}

fn get_slots(c: &Decoded, name: &str, first_field: &str) -> R<Slots> {
    let slots_name = format!("{name}.slots");
    let slots = c.ints_n(&slots_name, 1)?[0];
    let dead_name = format!("{name}.dead");
    let dead = c.ints(&dead_name)?;
    // The live count is the length of a field column, which the file's
    // size bounds; so does the tombstone list: a corrupted slot count
    // cannot make the reader allocate more than that.
    let live = c.ints(first_field)?.len();
    if slots != (live + dead.len()) as u64 {
        return Err(PackError::bad(
            &slots_name,
            format!(
                "{slots} slots, but {live} live records and {} tombstones",
                dead.len()
            ),
        )
        .into());
    }
    let mut alive = vec![true; slots as usize];
    let mut last = None;
    for &d in dead {
        if d >= slots || last.is_some_and(|l| d <= l) {
            return Err(
                PackError::bad(&dead_name, "tombstones not increasing within the slots").into(),
            );
        }
        alive[d as usize] = false;
        last = Some(d);
    }
    Ok(Slots { alive, live })
}

impl Slots {
    /// A store of `records` (one per live slot, in order).
    fn store<K: Handle, T>(&self, records: Vec<T>) -> Store<K, T> {
        debug_assert_eq!(records.len(), self.live);
        let mut it = records.into_iter();
        let items = self
            .alive
            .iter()
            .map(|&a| if a { it.next() } else { None })
            .collect();
        Store {
            items,
            live: self.live,
            _k: std::marker::PhantomData,
        }
    }
}

/// A `u32` field of the live records.
fn field(c: &Decoded, name: &str, s: &Slots) -> R<Vec<u32>> {
    let v = c.ints_n(name, s.live)?;
    // One range check over the column, then a plain (vectorised) narrowing.
    if let Some(&big) = v.iter().find(|&&x| x > u64::from(u32::MAX)) {
        return Err(PackError::bad(name, format!("value {big} exceeds u32")).into());
    }
    Ok(v.iter().map(|&x| x as u32).collect())
}

/// A `Vec` field of the live records.
fn lists(c: &Decoded, name: &str, s: &Slots) -> R<Vec<Vec<u32>>> {
    let lens = field(c, &format!("{name}.len"), s)?;
    let total: u64 = lens.iter().map(|&l| u64::from(l)).sum();
    let flat = c.ints(name)?;
    if flat.len() as u64 != total {
        return Err(PackError::bad(
            name,
            format!("{} items, the lengths add up to {total}", flat.len()),
        )
        .into());
    }
    let mut it = flat.iter();
    lens.iter()
        .map(|&l| {
            (&mut it)
                .take(l as usize)
                .map(|&v| to_u32(name, v).map_err(Into::into))
                .collect()
        })
        .collect()
}

/// The `prev` links: stored, or the inverse of `next` (which must then be
/// a permutation of the live slots).
fn get_prev(c: &Decoded, name: &str, s: &Slots, next: &[u32]) -> R<Vec<u32>> {
    let prev_name = format!("{name}.prev");
    // Present: stored because it is not the inverse (and must be read as
    // it is, errors included); absent: derived.
    if c.has(&prev_name) {
        return field(c, &prev_name, s);
    }
    inverse(&s.alive, next).map_err(|i| {
        PackError::bad(
            &format!("{name}.next"),
            format!("record {i}'s next is dead or taken twice"),
        )
        .into()
    })
}

fn pack_topology(t: &Topology, c: &mut Columns) {
    put_slots(c, "vertex", &t.vertices);
    put_field(c, "vertex.first_eu", &t.vertices, |r| {
        some_plus_one(r.first_eu.map(|e| e.0))
    });

    put_slots(c, "edge", &t.edges);
    put_field(c, "edge.v0", &t.edges, |r| u64::from(r.v[0].0));
    put_field(c, "edge.v1", &t.edges, |r| u64::from(r.v[1].0));
    put_field(c, "edge.first_eu", &t.edges, |r| u64::from(r.first_eu.0));

    put_slots(c, "edge_use", &t.eus);
    put_field(c, "edge_use.edge", &t.eus, |r| u64::from(r.edge.0));
    // Which end of its edge the use starts at; 2 + id for a use whose
    // origin is neither (a broken model saved as it is).
    put_field(c, "edge_use.origin", &t.eus, |r| {
        match t.edges.get(r.edge).map(|e| e.v) {
            Some([a, _]) if a == r.origin => 0,
            Some([_, b]) if b == r.origin => 1,
            _ => 2 + u64::from(r.origin.0),
        }
    });
    put_field(c, "edge_use.loop_use", &t.eus, |r| u64::from(r.lu.0));
    put_cycle(c, "edge_use", &t.eus, |r| r.next.0, |r| r.prev.0);
    put_field(c, "edge_use.mate", &t.eus, |r| u64::from(r.mate.0));
    put_field(c, "edge_use.radial", &t.eus, |r| u64::from(r.radial.0));
    put_cycle(c, "edge_use.around", &t.eus, |r| r.vnext.0, |r| r.vprev.0);

    put_slots(c, "loop", &t.loops);
    put_field(c, "loop.face", &t.loops, |r| u64::from(r.face.0));
    put_field(c, "loop.lu0", &t.loops, |r| u64::from(r.lu[0].0));
    put_field(c, "loop.lu1", &t.loops, |r| u64::from(r.lu[1].0));

    put_slots(c, "loop_use", &t.lus);
    put_field(c, "loop_use.loop", &t.lus, |r| u64::from(r.lp.0));
    put_field(c, "loop_use.face_use", &t.lus, |r| u64::from(r.fu.0));
    put_field(c, "loop_use.mate", &t.lus, |r| u64::from(r.mate.0));
    put_field(c, "loop_use.first_eu", &t.lus, |r| u64::from(r.first_eu.0));

    put_slots(c, "face", &t.faces);
    put_field(c, "face.fu0", &t.faces, |r| u64::from(r.fu[0].0));
    put_field(c, "face.fu1", &t.faces, |r| u64::from(r.fu[1].0));
    put_lists(c, "face.loops", &t.faces, |r| &r.loops);

    put_slots(c, "face_use", &t.fus);
    put_field(c, "face_use.face", &t.fus, |r| u64::from(r.face.0));
    put_field(c, "face_use.orientation", &t.fus, |r| {
        (r.orientation == Orientation::Opposite) as u64
    });
    put_field(c, "face_use.mate", &t.fus, |r| u64::from(r.mate.0));
    put_field(c, "face_use.shell", &t.fus, |r| u64::from(r.shell.0));
    put_lists(c, "face_use.loop_uses", &t.fus, |r| &r.loop_uses);
    put_cycle(
        c,
        "face_use.shell_list",
        &t.fus,
        |r| r.snext.0,
        |r| r.sprev.0,
    );

    put_slots(c, "shell", &t.shells);
    put_field(c, "shell.region", &t.shells, |r| u64::from(r.region.0));
    put_field(c, "shell.first_fu", &t.shells, |r| u64::from(r.first_fu.0));
    put_field(c, "shell.len", &t.shells, |r| u64::from(r.len));
    put_field(c, "shell.pos", &t.shells, |r| u64::from(r.pos));

    put_slots(c, "region", &t.regions);
    put_lists(c, "region.shells", &t.regions, |r| &r.shells);
}

fn unpack_topology(c: &Decoded) -> R<Topology> {
    let s = get_slots(c, "vertex", "vertex.first_eu")?;
    let first = c.ints_n("vertex.first_eu", s.live)?;
    let recs = first
        .iter()
        .map(|&v| {
            Ok(VertexRec {
                first_eu: from_plus_one("vertex.first_eu", v)?.map(EdgeUseId),
            })
        })
        .collect::<R<Vec<_>>>()?;
    let vertices = s.store(recs);

    let s = get_slots(c, "edge", "edge.v0")?;
    let (v0, v1, fe) = (
        field(c, "edge.v0", &s)?,
        field(c, "edge.v1", &s)?,
        field(c, "edge.first_eu", &s)?,
    );
    let recs = (0..s.live)
        .map(|i| EdgeRec {
            v: [VertexId(v0[i]), VertexId(v1[i])],
            first_eu: EdgeUseId(fe[i]),
        })
        .collect();
    let edges: Store<EdgeId, EdgeRec> = s.store(recs);

    let s = get_slots(c, "edge_use", "edge_use.edge")?;
    let edge = field(c, "edge_use.edge", &s)?;
    let origin = c.ints_n("edge_use.origin", s.live)?;
    let lu = field(c, "edge_use.loop_use", &s)?;
    let next = field(c, "edge_use.next", &s)?;
    let prev = get_prev(c, "edge_use", &s, &next)?;
    let mate = field(c, "edge_use.mate", &s)?;
    let radial = field(c, "edge_use.radial", &s)?;
    let vnext = field(c, "edge_use.around.next", &s)?;
    let vprev = get_prev(c, "edge_use.around", &s, &vnext)?;
    let recs = (0..s.live)
        .map(|i| {
            let e = EdgeId(edge[i]);
            let origin = match (origin[i], edges.get(e)) {
                (0, Some(r)) => r.v[0],
                (1, Some(r)) => r.v[1],
                (o @ 2.., _) => VertexId(to_u32("edge_use.origin", o - 2)?),
                (_, None) => {
                    return Err(PackError::bad(
                        "edge_use.edge",
                        format!("edge use {i} of a dead edge {}", e.0),
                    )
                    .into())
                }
            };
            Ok(EdgeUseRec {
                edge: e,
                origin,
                lu: LoopUseId(lu[i]),
                next: EdgeUseId(next[i]),
                prev: EdgeUseId(prev[i]),
                mate: EdgeUseId(mate[i]),
                radial: EdgeUseId(radial[i]),
                vnext: EdgeUseId(vnext[i]),
                vprev: EdgeUseId(vprev[i]),
            })
        })
        .collect::<R<Vec<_>>>()?;
    let eus = s.store(recs);

    let s = get_slots(c, "loop", "loop.face")?;
    let (face, l0, l1) = (
        field(c, "loop.face", &s)?,
        field(c, "loop.lu0", &s)?,
        field(c, "loop.lu1", &s)?,
    );
    let recs = (0..s.live)
        .map(|i| LoopRec {
            face: FaceId(face[i]),
            lu: [LoopUseId(l0[i]), LoopUseId(l1[i])],
        })
        .collect();
    let loops = s.store(recs);

    let s = get_slots(c, "loop_use", "loop_use.loop")?;
    let (lp, fu) = (
        field(c, "loop_use.loop", &s)?,
        field(c, "loop_use.face_use", &s)?,
    );
    let (mate, fe) = (
        field(c, "loop_use.mate", &s)?,
        field(c, "loop_use.first_eu", &s)?,
    );
    let recs = (0..s.live)
        .map(|i| LoopUseRec {
            lp: LoopId(lp[i]),
            fu: FaceUseId(fu[i]),
            mate: LoopUseId(mate[i]),
            first_eu: EdgeUseId(fe[i]),
        })
        .collect();
    let lus = s.store(recs);

    let s = get_slots(c, "face", "face.fu0")?;
    let (f0, f1) = (field(c, "face.fu0", &s)?, field(c, "face.fu1", &s)?);
    let fl = lists(c, "face.loops", &s)?;
    let recs = fl
        .into_iter()
        .enumerate()
        .map(|(i, l)| FaceRec {
            fu: [FaceUseId(f0[i]), FaceUseId(f1[i])],
            loops: l.into_iter().map(LoopId).collect(),
        })
        .collect();
    let faces = s.store(recs);

    let s = get_slots(c, "face_use", "face_use.face")?;
    let (face, orient) = (
        field(c, "face_use.face", &s)?,
        field(c, "face_use.orientation", &s)?,
    );
    let (mate, shell) = (
        field(c, "face_use.mate", &s)?,
        field(c, "face_use.shell", &s)?,
    );
    let lul = lists(c, "face_use.loop_uses", &s)?;
    let snext = field(c, "face_use.shell_list.next", &s)?;
    let sprev = get_prev(c, "face_use.shell_list", &s, &snext)?;
    let recs = lul
        .into_iter()
        .enumerate()
        .map(|(i, l)| {
            Ok(FaceUseRec {
                face: FaceId(face[i]),
                orientation: match orient[i] {
                    0 => Orientation::Same,
                    1 => Orientation::Opposite,
                    o => {
                        return Err(PackError::bad(
                            "face_use.orientation",
                            format!("orientation {o}"),
                        )
                        .into())
                    }
                },
                mate: FaceUseId(mate[i]),
                shell: ShellId(shell[i]),
                loop_uses: l.into_iter().map(LoopUseId).collect(),
                snext: FaceUseId(snext[i]),
                sprev: FaceUseId(sprev[i]),
            })
        })
        .collect::<R<Vec<_>>>()?;
    let fus = s.store(recs);

    let s = get_slots(c, "shell", "shell.region")?;
    let (region, ff) = (
        field(c, "shell.region", &s)?,
        field(c, "shell.first_fu", &s)?,
    );
    let (len, pos) = (field(c, "shell.len", &s)?, field(c, "shell.pos", &s)?);
    let recs = (0..s.live)
        .map(|i| ShellRec {
            region: RegionId(region[i]),
            first_fu: FaceUseId(ff[i]),
            len: len[i],
            pos: pos[i],
        })
        .collect();
    let shells = s.store(recs);

    let s = get_slots(c, "region", "region.shells.len")?;
    let recs = lists(c, "region.shells", &s)?
        .into_iter()
        .map(|l| RegionRec {
            shells: l.into_iter().map(ShellId).collect(),
        })
        .collect();
    let regions = s.store(recs);

    Ok(Topology {
        vertices,
        edges,
        eus,
        loops,
        lus,
        faces,
        fus,
        shells,
        regions,
        deferred: None,
    })
}

// ---- geometry and attributes ---------------------------------------------

/// An attribute column: its default and its written slots.
fn put_column<K: Handle, T: Clone>(
    c: &mut Columns,
    name: &str,
    col: &Column<K, T>,
    f: impl Fn(&T) -> u64,
) {
    let (values, default) = col.raw();
    c.put_ints(&format!("{name}.default"), &[f(default)]);
    c.put_ints(name, &values.iter().map(f).collect::<Vec<_>>());
}

fn get_column<K: Handle, T: Clone>(
    c: &Decoded,
    name: &str,
    f: impl Fn(u64) -> Result<T, PackError>,
) -> R<Column<K, T>> {
    let default = f(c.ints_n(&format!("{name}.default"), 1)?[0])?;
    let values = c
        .ints(name)?
        .iter()
        .map(|&v| f(v))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Column::from_raw(values, default))
}

/// Optional vectors: the slot count, the slots without a value, and the
/// values' components, one float column each.
fn put_optional<const N: usize>(
    c: &mut Columns,
    name: &str,
    values: &[Option<[f64; N]>],
    default: Option<[f64; N]>,
) {
    c.put_ints(&format!("{name}.slots"), &[values.len() as u64]);
    let none: Vec<u64> = (0..values.len())
        .filter(|&i| values[i].is_none())
        .map(|i| i as u64)
        .collect();
    c.put_ints(&format!("{name}.none"), &none);
    for k in 0..N {
        let comp: Vec<f64> = values.iter().flatten().map(|v| v[k]).collect();
        c.put_f64s(&format!("{name}.{k}"), &comp);
    }
    c.put_f64s(
        &format!("{name}.default"),
        default.as_ref().map_or(&[][..], |d| &d[..]),
    );
}

fn get_optional<const N: usize>(c: &Decoded, name: &str) -> R<OptionalSlots<N>> {
    let slots_name = format!("{name}.slots");
    let slots = c.ints_n(&slots_name, 1)?[0];
    let none_name = format!("{name}.none");
    let none = c.ints(&none_name)?;
    let first = c.f64s(&format!("{name}.0"))?;
    let some = first.len();
    if slots != (some + none.len()) as u64 {
        return Err(PackError::bad(
            &slots_name,
            format!(
                "{slots} slots, but {some} values and {} empty slots",
                none.len()
            ),
        )
        .into());
    }
    let mut comps = vec![first];
    for k in 1..N {
        comps.push(c.f64s_n(&format!("{name}.{k}"), some)?);
    }
    let mut is_none = vec![false; slots as usize];
    let mut last = None;
    for &i in none {
        if i >= slots || last.is_some_and(|l| i <= l) {
            return Err(
                PackError::bad(&none_name, "empty slots not increasing within the slots").into(),
            );
        }
        is_none[i as usize] = true;
        last = Some(i);
    }
    let mut next = 0;
    let values = is_none
        .iter()
        .map(|&n| {
            (!n).then(|| {
                let v = std::array::from_fn(|k| comps[k][next]);
                next += 1;
                v
            })
        })
        .collect();
    let d = c.f64s(&format!("{name}.default"))?;
    let default = match d.len() {
        0 => None,
        n if n == N => Some(std::array::from_fn(|k| d[k])),
        n => {
            return Err(PackError::bad(
                &format!("{name}.default"),
                format!("{n} components, expected 0 or {N}"),
            )
            .into())
        }
    };
    Ok((values, default))
}

type OptionalSlots<const N: usize> = (Vec<Option<[f64; N]>>, Option<[f64; N]>);

fn vec3(p: DVec3) -> [f64; 3] {
    p.to_array()
}

fn plane4(p: Plane) -> [f64; 4] {
    [p.normal.x, p.normal.y, p.normal.z, p.offset]
}

fn same_bits<const N: usize>(a: Option<[f64; N]>, b: Option<[f64; N]>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()),
        _ => false,
    }
}

/// The plane [`Model::refit_plane`] gives face slot `i` (none for a dead
/// slot).
fn refit(m: &Model, i: usize) -> Option<[f64; 4]> {
    let pts: Option<Vec<DVec3>> = outer_loop(&m.topology, i)?
        .into_iter()
        .map(|v| m.position(v))
        .collect();
    pts.and_then(|p| Plane::newell(&p)).map(plane4)
}

/// The vertices of face slot `i`'s outer loop as [`Topology::face_vertices`]
/// lists them, or `None` when the links do not make a loop. Packing may
/// see a broken model (one saved to be inspected): every link is checked
/// and the walk is bounded, so it cannot index a dead record or run on
/// forever.
fn outer_loop(t: &Topology, i: usize) -> Option<Vec<VertexId>> {
    let f = t.faces.get(FaceId(u32::try_from(i).ok()?))?;
    let fu = t.fus.get(*f.fu.first()?)?;
    let first = t.lus.get(*fu.loop_uses.first()?)?.first_eu;
    let mut out = Vec::new();
    let mut eu = first;
    loop {
        let r = t.eus.get(eu)?;
        out.push(r.origin);
        eu = r.next;
        if eu == first {
            return Some(out);
        }
        if out.len() > t.eus.live {
            return None;
        }
    }
}

fn pack_geometry(m: &Model, c: &mut Columns) {
    let g = &m.geometry;
    c.put_f64s("geometry.origin", &vec3(g.origin));
    let (values, default) = g.positions.raw();
    let values: Vec<_> = values.iter().map(|p| p.map(vec3)).collect();
    put_optional(c, "vertex.position", &values, default.map(vec3));
    // Planes: only those that are not the refit of their face.
    let (values, default) = g.planes.raw();
    let exceptions: Vec<usize> = (0..values.len())
        .filter(|&i| !same_bits(values[i].map(plane4), refit(m, i)))
        .collect();
    c.put_ints("face.plane.slots", &[values.len() as u64]);
    c.put_ints(
        "face.plane.refit_not",
        &exceptions.iter().map(|&i| i as u64).collect::<Vec<_>>(),
    );
    let stored: Vec<_> = exceptions.iter().map(|&i| values[i].map(plane4)).collect();
    put_optional(c, "face.plane.stored", &stored, default.map(plane4));
}

fn unpack_geometry(c: &Decoded, m: &mut Model) -> R<()> {
    let o = c.f64s_n("geometry.origin", 3)?;
    m.geometry.origin = DVec3::new(o[0], o[1], o[2]);
    let (values, default) = get_optional::<3>(c, "vertex.position")?;
    m.geometry.positions = Column::from_raw(
        values
            .into_iter()
            .map(|p| p.map(DVec3::from_array))
            .collect(),
        default.map(DVec3::from_array),
    );
    let slots = c.ints_n("face.plane.slots", 1)?[0];
    let exceptions = c.ints("face.plane.refit_not")?;
    let (stored, default) = get_optional::<4>(c, "face.plane.stored")?;
    if stored.len() != exceptions.len() {
        return Err(PackError::bad("face.plane.stored", "not one plane per exception").into());
    }
    // A face slot beyond the store has no face to refit: the slot count is
    // bounded by the faces, or by the exceptions naming the slots.
    let bound = m.topology.faces.slots() as u64 + exceptions.len() as u64;
    if slots > bound {
        return Err(PackError::bad(
            "face.plane.slots",
            format!("{slots} slots for {bound} faces and exceptions"),
        )
        .into());
    }
    let mut planes: Vec<Option<[f64; 4]>> = (0..slots as usize).map(|i| refit(m, i)).collect();
    let mut last = None;
    for (&i, p) in exceptions.iter().zip(stored) {
        if i >= slots || last.is_some_and(|l| i <= l) {
            return Err(PackError::bad(
                "face.plane.refit_not",
                "exceptions not increasing within the slots",
            )
            .into());
        }
        planes[i as usize] = p;
        last = Some(i);
    }
    let to_plane = |p: [f64; 4]| Plane {
        normal: DVec3::new(p[0], p[1], p[2]),
        offset: p[3],
    };
    m.geometry.planes = Column::from_raw(
        planes.into_iter().map(|p| p.map(to_plane)).collect(),
        default.map(to_plane),
    );
    Ok(())
}
