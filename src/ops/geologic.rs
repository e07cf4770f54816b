//! Geologic operators (MMT "Geologic Operators", "Fault Tree
//! Operators"): a layer (the regions of a run of the stratigraphic
//! column), fault blocks (regions joined across contacts, bounded by
//! faults or the box), and the fault tree (which fault bounds which block,
//! which fault ends on which).
//!
//! Relations between faults are read from the radial cycles: at an edge
//! where fault `A` has one face and fault `B` two or more, `A` ends on
//! `B` (`B` bounds `A`); where both have two or more they cross. A fault
//! with lamina edges dies out inside a formation there. Only active
//! faults separate blocks.
//!
//! ```
//! use terrane::mesh::testing::layered_block;
//! use terrane::ops::geologic::{blocks, layer};
//! let (m, r) = layered_block(3);
//! let mut t = terrane::data::FormationTable::new();
//! for n in ["A", "B", "C"] {
//!     t.insert(terrane::data::Formation::new(n).with_age(0)).unwrap();
//! }
//! let l = layer(&m, &t, "A", "B").unwrap();
//! assert_eq!(l.regions, vec![r[0], r[1]]);
//! // No fault: the whole box is one block.
//! assert_eq!(blocks(&m).len(), 1);
//! ```

use std::collections::{BTreeMap, BTreeSet};

use super::OpsError;
use crate::data::{FormationId, FormationTable};
use crate::geom::UnionFind;
use crate::topology::{FaceKind, FaultId, Model, RegionId};

/// The regions of a run of the stratigraphic column.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// The formations, in stratigraphic order (youngest first).
    pub formations: Vec<FormationId>,
    /// Their regions, in id order.
    pub regions: Vec<RegionId>,
    /// Their total volume.
    pub volume: f64,
}

/// The layer from the base of `oldest` to the top of `youngest` (either
/// order): every region of the formations between them in the
/// stratigraphic column, both included.
pub fn layer(
    model: &Model,
    formations: &FormationTable,
    oldest: &str,
    youngest: &str,
) -> Result<Layer, OpsError> {
    let id = |n: &str| {
        formations
            .id(n)
            .ok_or_else(|| OpsError::NoFormation(n.to_string()))
    };
    let (a, b) = (id(oldest)?, id(youngest)?);
    let run = formations.column_run(a, b).map_err(|bad| {
        let n = if bad == a { oldest } else { youngest };
        OpsError::Option(format!(
            "{n} is not a rock formation of the stratigraphic column"
        ))
    })?;
    let regions: Vec<RegionId> = model
        .topology()
        .regions()
        .filter(|&r| model.formation(r).is_some_and(|f| run.contains(&f)))
        .collect();
    let volume = regions
        .iter()
        .map(|&r| model.region_volume(r).unwrap_or(0.0))
        .sum();
    Ok(Layer {
        formations: run,
        regions,
        volume,
    })
}

/// A fault block.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    /// Its regions, in id order.
    pub regions: Vec<RegionId>,
    /// Its volume.
    pub volume: f64,
    /// The active faults on its boundary.
    pub faults: Vec<FaultId>,
    /// Whether it touches the model box.
    pub on_box: bool,
}

/// Whether face `f` separates blocks: a face of an active fault (named or
/// not).
fn separates_blocks(model: &Model, f: crate::topology::FaceId) -> bool {
    *model.attributes().face_kind.get(f) == FaceKind::Fault && model.is_active_fault_face(f)
}

/// The fault blocks: regions other than the exterior joined across every
/// face that is not a face of an active fault, in order of their first
/// region.
pub fn blocks(model: &Model) -> Vec<Block> {
    let t = model.topology();
    let mut uf = UnionFind::new(t.region_slots());
    for f in t.faces() {
        let (a, b) = t.face_regions(f);
        if a != RegionId::EXTERIOR && b != RegionId::EXTERIOR && !separates_blocks(model, f) {
            uf.union(a.index(), b.index());
        }
    }
    let mut by_root: BTreeMap<usize, Block> = BTreeMap::new();
    for r in t.regions().filter(|&r| r != RegionId::EXTERIOR) {
        let b = by_root.entry(uf.find(r.index())).or_insert_with(|| Block {
            regions: Vec::new(),
            volume: 0.0,
            faults: Vec::new(),
            on_box: false,
        });
        b.regions.push(r);
        b.volume += model.region_volume(r).unwrap_or(0.0);
    }
    for f in t.faces() {
        let (a, b) = t.face_regions(f);
        for (r, other) in [(a, b), (b, a)] {
            if r == RegionId::EXTERIOR {
                continue;
            }
            let block = by_root
                .get_mut(&uf.find(r.index()))
                .expect("every live region has a block");
            if other == RegionId::EXTERIOR {
                block.on_box = true;
            } else if separates_blocks(model, f) {
                if let Some(id) = model.face_fault(f) {
                    if !block.faults.contains(&id) {
                        block.faults.push(id);
                    }
                }
            }
        }
    }
    let mut out: Vec<Block> = by_root.into_values().collect();
    for b in &mut out {
        b.faults.sort_unstable();
    }
    out
}

/// One fault of the fault tree.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultNode {
    /// The fault.
    pub fault: FaultId,
    /// Its name.
    pub name: String,
    /// Active?
    pub active: bool,
    /// Its faces.
    pub faces: usize,
    /// Its area.
    pub area: f64,
    /// The blocks (indices into [`FaultTree::blocks`]) it bounds.
    pub blocks: Vec<usize>,
    /// Faults it ends on (they bound it), with the number of edges.
    pub ends_on: Vec<(FaultId, usize)>,
    /// Faults it crosses, with the number of edges.
    pub crosses: Vec<(FaultId, usize)>,
    /// Its lamina edges: where it dies out inside a formation.
    pub tip_edges: usize,
}

/// The fault tree (a DAG in general): blocks, and per fault the blocks it
/// bounds and the faults it ends on.
#[derive(Clone, Debug, PartialEq)]
pub struct FaultTree {
    /// The fault blocks ([`blocks`]).
    pub blocks: Vec<Block>,
    /// One node per fault of the fault table.
    pub faults: Vec<FaultNode>,
}

/// The fault tree of `model` (see the module docs).
pub fn fault_tree(model: &Model) -> FaultTree {
    let t = model.topology();
    let blocks = blocks(model);
    let block_of: BTreeMap<RegionId, usize> = blocks
        .iter()
        .enumerate()
        .flat_map(|(i, b)| b.regions.iter().map(move |&r| (r, i)))
        .collect();
    let mut faults: Vec<FaultNode> = model
        .faults()
        .iter()
        .enumerate()
        .map(|(i, f)| FaultNode {
            fault: FaultId(i as u32),
            name: f.name.clone(),
            active: f.active,
            faces: 0,
            area: 0.0,
            blocks: Vec::new(),
            ends_on: Vec::new(),
            crosses: Vec::new(),
            tip_edges: 0,
        })
        .collect();
    let mut bounds: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); faults.len()];
    for f in t.faces() {
        let Some(id) = model.face_fault(f) else {
            continue;
        };
        let node = &mut faults[id.0 as usize];
        node.faces += 1;
        node.area += model.face_area(f).unwrap_or(0.0);
        let (a, b) = t.face_regions(f);
        if a != b {
            for r in [a, b] {
                if let Some(&k) = block_of.get(&r) {
                    bounds[id.0 as usize].insert(k);
                }
            }
        }
    }
    let mut ends: BTreeMap<(FaultId, FaultId), usize> = BTreeMap::new();
    let mut cross: BTreeMap<(FaultId, FaultId), usize> = BTreeMap::new();
    for e in t.edges() {
        let mut per: BTreeMap<FaultId, usize> = BTreeMap::new();
        let faces = t.edge_faces(e);
        for &f in &faces {
            if let Some(id) = model.face_fault(f) {
                *per.entry(id).or_default() += 1;
            }
        }
        if faces.len() == 1 {
            if let Some(id) = model.face_fault(faces[0]) {
                faults[id.0 as usize].tip_edges += 1;
            }
        }
        for (&a, &na) in &per {
            for (&b, &nb) in &per {
                if a == b {
                    continue;
                }
                if na == 1 && nb >= 2 {
                    *ends.entry((a, b)).or_default() += 1;
                } else if na >= 2 && nb >= 2 && a < b {
                    *cross.entry((a, b)).or_default() += 1;
                }
            }
        }
    }
    for ((a, b), n) in ends {
        faults[a.0 as usize].ends_on.push((b, n));
    }
    for ((a, b), n) in cross {
        faults[a.0 as usize].crosses.push((b, n));
        faults[b.0 as usize].crosses.push((a, n));
    }
    for (node, b) in faults.iter_mut().zip(bounds) {
        node.blocks = b.into_iter().collect();
    }
    FaultTree { blocks, faults }
}

impl std::fmt::Display for FaultTree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "{} fault block(s):", self.blocks.len())?;
        for (i, b) in self.blocks.iter().enumerate() {
            let regions: Vec<String> = b.regions.iter().map(|r| r.0.to_string()).collect();
            writeln!(
                f,
                "  block {i}: regions {}, volume {:.6e} m3, bounded by {} fault(s){}",
                regions.join(","),
                b.volume,
                b.faults.len(),
                if b.on_box { " and the box" } else { "" }
            )?;
        }
        writeln!(f, "{} fault(s):", self.faults.len())?;
        let name = |id: FaultId| self.faults[id.0 as usize].name.clone();
        for n in &self.faults {
            let blocks: Vec<String> = n.blocks.iter().map(|b| b.to_string()).collect();
            write!(
                f,
                "  {} ({}): {} faces, {:.6e} m2, {}, blocks [{}]",
                n.name,
                n.fault.0,
                n.faces,
                n.area,
                if n.active { "active" } else { "inactive" },
                blocks.join(",")
            )?;
            for &(b, k) in &n.ends_on {
                write!(f, "; ends on {} ({k} edges)", name(b))?;
            }
            for &(b, k) in &n.crosses {
                write!(f, "; crosses {} ({k} edges)", name(b))?;
            }
            if n.tip_edges > 0 {
                write!(f, "; dies out ({} tip edges)", n.tip_edges)?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Formation;
    use glam::DVec3;

    /// Two columns side by side (x < 1 and x > 1) of two layers each
    /// (formations 0 below z = 1, 1 above); the wall x = 1 is fault F (a
    /// lower and an upper face), and a fault G hangs from F's middle edge
    /// into the upper right region, ending at a tip. Regions: lower left,
    /// upper left, lower right, upper right.
    pub(crate) fn faulted() -> (Model, Vec<RegionId>) {
        let mut m = Model::new();
        let ext = RegionId::EXTERIOR;
        let r: Vec<RegionId> = [0, 1, 0, 1]
            .iter()
            .map(|&f| m.add_region(Some(FormationId(f))))
            .collect();
        let mut grid = BTreeMap::new();
        for x in 0..3 {
            for y in 0..2 {
                for z in 0..3 {
                    let p = DVec3::new(x as f64, y as f64, z as f64);
                    grid.insert((x, y, z), m.add_vertex(p));
                }
            }
        }
        let cell = |x: i32, z: i32| -> RegionId {
            if !(0..2).contains(&x) || !(0..2).contains(&z) {
                ext
            } else {
                r[(2 * x + z) as usize]
            }
        };
        // A unit square face normal to `axis` at integer offset `at`, with
        // lower corner (i, j) in the other two axes; regions on its minus
        // and plus sides.
        let face = |m: &mut Model, axis: usize, at: i32, i: i32, j: i32, minus, plus| {
            let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |di: i32, dj: i32| {
                let mut c = [0i32; 3];
                c[axis] = at;
                c[u] = i + di;
                c[w] = j + dj;
                grid[&(c[0], c[1], c[2])]
            };
            // (u, w) counter-clockwise: the normal is +axis.
            let vs = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
            m.add_face(&vs, plus, minus).unwrap()
        };
        let id = m.add_fault("F");
        for x in 0..=2 {
            for z in 0..2 {
                let f = face(&mut m, 0, x, 0, z, cell(x - 1, z), cell(x, z));
                if x == 1 {
                    m.set_face_fault(f, Some(id)).unwrap();
                }
            }
        }
        for x in 0..2 {
            for z in 0..=2 {
                face(&mut m, 2, z, x, 0, cell(x, z - 1), cell(x, z));
            }
            for y in 0..=1 {
                for z in 0..2 {
                    // Normal +y: corners in (z, x).
                    let (minus, plus) = if y == 0 {
                        (ext, cell(x, z))
                    } else {
                        (cell(x, z), ext)
                    };
                    face(&mut m, 1, y, z, x, minus, plus);
                }
            }
        }
        let g = m.add_fault("G");
        let w = m.add_vertex(DVec3::new(1.5, 0.5, 1.5));
        let flap = m
            .add_face(&[grid[&(1, 0, 1)], grid[&(1, 1, 1)], w], r[3], r[3])
            .unwrap();
        m.set_face_fault(flap, Some(g)).unwrap();
        m.sort_radial_all().unwrap();
        (m, r)
    }

    #[test]
    fn two_columns_across_a_fault_are_two_blocks_and_the_fault_bounds_both() {
        let (m, r) = faulted();
        m.validate().unwrap();
        let b = blocks(&m);
        assert_eq!(b.len(), 2);
        assert_eq!(b[0].regions, vec![r[0], r[1]]);
        assert_eq!(b[1].regions, vec![r[2], r[3]]);
        assert!((b[0].volume - 2.0).abs() < 1e-12 && (b[1].volume - 2.0).abs() < 1e-12);
        assert_eq!(b[0].faults, vec![FaultId(0)]);
        let tree = fault_tree(&m);
        assert_eq!(tree.faults[0].blocks, vec![0, 1]);
        assert_eq!(tree.faults[0].faces, 2);
        assert!((tree.faults[0].area - 2.0).abs() < 1e-12);
        assert!(tree.to_string().contains("F (0): 2 faces"), "{tree}");
        // G ends on F at one edge and dies out along its two others.
        let g = &tree.faults[1];
        assert_eq!((g.ends_on.clone(), g.tip_edges), (vec![(FaultId(0), 1)], 2));
        assert!(g.blocks.is_empty() && tree.faults[0].ends_on.is_empty());
        // Switched off, F no longer separates blocks.
        let mut off = m.clone();
        off.set_fault_active(FaultId(0), false).unwrap();
        assert_eq!(blocks(&off).len(), 1);
        let mut t = FormationTable::new();
        for n in ["A", "B"] {
            t.insert(Formation::new(n).with_age(0)).unwrap();
        }
        let l = layer(&m, &t, "B", "B").unwrap();
        assert_eq!(l.regions, vec![r[1], r[3]]);
        assert!((l.volume - 2.0).abs() < 1e-12);
        assert!(matches!(
            layer(&m, &t, "A", "Z"),
            Err(OpsError::NoFormation(_))
        ));
    }
}
