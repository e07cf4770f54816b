//! The geological operators of the MMT framework (Mello & Cavalcanti,
//! "Processing Operators", "Geologic Operators", "Fault Tree Operators",
//! "Constructive Nonregularized Geometry Operators") on the Radial Edge
//! model, one operator a module.
//!
//! | operator | module | what it does |
//! |---|---|---|
//! | insert a surface | [`insert`] | cuts the model's faces along a triangulated surface, splits the regions it closes off, keeps dangling parts |
//! | pave hole | [`pave`] | fills closed loops of lamina edges with faces, splitting the region where the sheet closes it off |
//! | regularize region | [`regularize`] | removes dangling faces that separate nothing |
//! | extract interface | [`extract`] | the surface between two formations, two regions, or a fault, with its boundary curves |
//! | merge regions | [`merge`] | removes the faces between two adjacent regions, keeping faults as dangling faces |
//! | small-region aggregation | [`aggregate`] | absorbs regions below a volume or thickness into the neighbour sharing the largest area, and faces below an area into the neighbouring face of their interface |
//! | layer, block, fault tree | [`geologic`] | regions between two horizons, fault blocks, which fault bounds which block and which ends on which |
//! | fault activation | [`activation`] | switches a fault off for queries, grids, meshing and gravity, and back on bit for bit |
//!
//! Every operator edits a [`Model`] in place through its Euler operators
//! and returns a report of what changed; the model validates afterwards
//! ([`Model::validate`]), which the tests check after every operator.
//!
//! ```
//! use terrane::mesh::testing::layered_block;
//! use terrane::ops::{merge, Change};
//! let (mut m, r) = layered_block(3);
//! let before = Change::snapshot(&m);
//! merge::merge_regions(&mut m, r[0], r[1], merge::Rule::Force).unwrap();
//! let c = before.to(&m);
//! assert_eq!((c.regions, c.euler_ok), ((3, 2), true));
//! m.validate().unwrap();
//! ```

pub mod activation;
pub mod aggregate;
pub mod extract;
pub mod geologic;
pub mod insert;
pub mod merge;
pub mod pave;
pub(crate) mod radial;
pub mod regularize;
pub(crate) mod volumes;

use std::collections::HashMap;

use crate::topology::{EditError, EulerSummary, Model, RegionId, TopologyError, VertexId};
use thiserror::Error;

/// Why an operator could not run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum OpsError {
    /// A region id that is not a live region of the model.
    #[error("region {0} is not a region of the model")]
    NoRegion(u32),
    /// The exterior cannot be merged, aggregated or split.
    #[error("the exterior (region 0) cannot be {0}")]
    Exterior(&'static str),
    /// Two regions that share no face.
    #[error("regions {a} and {b} share no face: only neighbours can be merged")]
    NotAdjacent {
        /// First region.
        a: u32,
        /// Second region.
        b: u32,
    },
    /// Two regions of different formations, merged without force.
    #[error("regions {a} ({fa}) and {b} ({fb}) are different formations; force the merge to give both {fa}")]
    DifferentFormations {
        /// First region.
        a: u32,
        /// Its formation.
        fa: String,
        /// Second region.
        b: u32,
        /// Its formation.
        fb: String,
    },
    /// A formation name that is not in the table.
    #[error("no formation named {0:?} in the model")]
    NoFormation(String),
    /// A fault name that is not in the fault table.
    #[error("no fault named {name:?} in the model (faults: {known})")]
    NoFault {
        /// The name asked for.
        name: String,
        /// The names there are.
        known: String,
    },
    /// A selection that holds no face.
    #[error("{0}: no face of the model")]
    Empty(String),
    /// A threshold or option out of range.
    #[error("{0}")]
    Option(String),
    /// A geometric step failed (a missing position, a degenerate face).
    #[error("{0}")]
    Geometry(String),
    /// The model's faces cannot be prepared for point location.
    #[error(transparent)]
    Query(#[from] crate::query::QueryError),
    /// An Euler operator refused an edit (a bug in the operator).
    #[error("topology edit failed: {0}")]
    Edit(#[from] EditError),
    /// The edited model does not validate (a bug in the operator).
    #[error("the edited model is invalid: {0}")]
    Invalid(#[from] TopologyError),
}

/// The live region numbered `r` in `model` (as printed and saved), or
/// an error naming it.
///
/// ```
/// let (m, r) = terrane::mesh::testing::unit_cube();
/// assert_eq!(terrane::ops::region(&m, r.index() as u32).unwrap(), r);
/// assert!(terrane::ops::region(&m, 99).is_err());
/// ```
pub fn region(model: &Model, r: u32) -> Result<RegionId, OpsError> {
    model
        .topology()
        .region_at(r as usize)
        .ok_or(OpsError::NoRegion(r))
}

/// Chains undirected edges into polylines: closed loops where every
/// vertex has two of them, open chains from the vertices that do not.
pub(crate) fn chains(edges: &[(VertexId, VertexId)]) -> Vec<(Vec<VertexId>, bool)> {
    let mut around: HashMap<VertexId, Vec<usize>> = HashMap::new();
    for (i, &(a, b)) in edges.iter().enumerate() {
        around.entry(a).or_default().push(i);
        around.entry(b).or_default().push(i);
    }
    let mut used = vec![false; edges.len()];
    let mut out = Vec::new();
    // Open chains first (from ends and branch points), then loops.
    let mut starts: Vec<VertexId> = around
        .iter()
        .filter(|(_, es)| es.len() != 2)
        .map(|(&v, _)| v)
        .collect();
    starts.sort_unstable();
    let mut loops: Vec<VertexId> = edges.iter().map(|e| e.0).collect();
    loops.sort_unstable();
    for (v0, open) in starts
        .into_iter()
        .map(|v| (v, true))
        .chain(loops.into_iter().map(|v| (v, false)))
    {
        while let Some(&e) = around[&v0].iter().find(|&&e| !used[e]) {
            let mut chain = vec![v0];
            let mut v = v0;
            let mut e = e;
            loop {
                used[e] = true;
                let (a, b) = edges[e];
                v = if a == v { b } else { a };
                if v == v0 {
                    break;
                }
                chain.push(v);
                let es = &around[&v];
                if es.len() != 2 {
                    break;
                }
                match es.iter().find(|&&x| !used[x]) {
                    Some(&x) => e = x,
                    None => break,
                }
            }
            let closed = !open && v == v0;
            out.push((chain, closed || v == v0));
            if !open {
                break;
            }
        }
    }
    out
}

/// The counts of a model before an operator, to compare after it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Change {
    before: EulerSummary,
}

/// What an operator changed: the counts before and after, and whether
/// the Euler–Poincaré formula `V − E + F − H = Σ(1 − G) − P` holds after
/// (see [`crate::topology`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Changed {
    /// Regions (the exterior not counted), before and after.
    pub regions: (usize, usize),
    /// Faces, before and after.
    pub faces: (usize, usize),
    /// Edges, before and after.
    pub edges: (usize, usize),
    /// Vertices, before and after.
    pub vertices: (usize, usize),
    /// Shells (the exterior's included), before and after.
    pub shells: (usize, usize),
    /// Dangling faces, before and after.
    pub dangling: (usize, usize),
    /// `V − E + F − H − C` after (1 for a box of balls).
    pub box_characteristic: i64,
    /// The Euler–Poincaré formula holds after.
    pub euler_ok: bool,
}

impl Change {
    /// The counts of `model` now.
    pub fn snapshot(model: &Model) -> Change {
        Change {
            before: model.topology().euler_summary(),
        }
    }

    /// What changed between the snapshot and `model`.
    pub fn to(&self, model: &Model) -> Changed {
        let (b, a) = (self.before, model.topology().euler_summary());
        let lhs = a.vertices as i64 - a.edges as i64 + a.faces as i64 - a.holes as i64;
        Changed {
            regions: (b.regions, a.regions),
            faces: (b.faces, a.faces),
            edges: (b.edges, a.edges),
            vertices: (b.vertices, a.vertices),
            shells: (b.shells, a.shells),
            dangling: (b.dangling_faces, a.dangling_faces),
            box_characteristic: a.box_characteristic(),
            euler_ok: lhs == a.shell_sum - a.vertex_pinches,
        }
    }
}

impl std::fmt::Display for Changed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let pair = |(x, y): (usize, usize)| {
            if x == y {
                format!("{x}")
            } else {
                format!("{x} -> {y}")
            }
        };
        write!(
            f,
            "regions {}, faces {}, edges {}, vertices {}, shells {}, dangling faces {}; V - E + F - H - C = {}, Euler-Poincare {}",
            pair(self.regions),
            pair(self.faces),
            pair(self.edges),
            pair(self.vertices),
            pair(self.shells),
            pair(self.dangling),
            self.box_characteristic,
            if self.euler_ok { "holds" } else { "FAILS" }
        )
    }
}
