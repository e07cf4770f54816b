//! The Radial Edge Data Structure (REDS, Weiler 1988): the non-manifold
//! boundary representation of a partition of space into regions.
//!
//! The model is the topological framework of Mello & Cavalcanti (MMT):
//! topology kept apart from geometry, attributes in tables the topology
//! points into. A fault that ends inside a formation is a *dangling face*
//! (one region on both sides, a lamina edge at its tip), and three or more
//! faces meet at the edges where formations and faults join: neither fits
//! a 2-manifold (half-edge) structure, which is why this is radial-edge.
//!
//! # Hierarchy
//!
//! ```text
//! Topology ─ regions ─ shells ─ face uses ─ loop uses ─ edge uses ─ (vertex use = origin)
//!                                  │mate        │mate       │mate, radial
//!                                 face ─────── loop        edge ─── vertex
//! ```
//!
//! * A **face** has exactly two face uses, its sides, which are *mates*.
//!   The `Same` use runs the face's loops as given (normal by the
//!   right-hand rule), the `Opposite` use runs them backwards. A face use
//!   belongs to the shell of the region its normal points *out of*, so
//!   the `Same` use bounds the face's `back` region and the `Opposite` use
//!   its `front` region ([`Topology::face_regions`]). A box face given
//!   counter-clockwise seen from outside has `front = EXTERIOR`.
//! * A **loop** (outer boundary or hole) has two loop uses, one per face
//!   use, running the same edges in opposite directions.
//! * Each occurrence of an edge in a loop gives a **sheet**: two mated
//!   edge uses, one in each face use, running opposite ways. An edge use's
//!   origin is its vertex use; the uses starting at a vertex are linked
//!   around it.
//! * **Radial cycle.** Around an edge, `radial` links the edge use of one
//!   sheet to the edge use of the next sheet that faces it across the
//!   wedge of space between them, so both bound the same region and run in
//!   opposite directions (Weiler's orientation rule). Walking
//!   `mate, radial, mate, radial, …` visits every use of the edge; edge
//!   use directions alternate along the walk. A lamina edge (one face) has
//!   `radial == mate`.
//! * A **shell** is a connected component of a region's face uses under
//!   radial adjacency; operators make, merge, split and kill shells as
//!   faces come and go. The exterior [`RegionId::EXTERIOR`] always exists.
//!
//! # Radial order
//!
//! The topology has no coordinates, so it cannot sort faces by angle
//! around an edge; it keeps the order *consistent* instead. Geometrically,
//! [`Topology::radial_sheets`] lists sheets counter-clockwise about the
//! edge's reference direction `v[0] → v[1]`; each sheet has a lower region
//! (the region of its forward edge use) and an upper one, and the order
//! is consistent when the upper region of each sheet is the lower region
//! of the next (every wedge is one region). The rule, applied by
//! [`Topology::add_face`] to every edge of the new face:
//!
//! 1. The new sheet goes into the gap that gains the most matching
//!    wedges; among equal gains a mismatched gap is preferred, then the
//!    first in radial order — so faces inserted in any order settle into
//!    a consistent cycle.
//! 2. If a wedge is still mismatched but a consistent order exists (the
//!    sheets form an Eulerian circuit of arcs *lower → upper region*), the
//!    edge is reordered to it, keeping the current order where there is a
//!    choice.
//!
//! When each region occupies one wedge around the edge (the generic case)
//! the consistent order is unique, hence the geometric one. When a region
//! owns several wedges (lattice-degenerate Voronoi edges, a fault tip on a
//! face) several consistent orders exist and the rule picks one; callers
//! that know the angles impose theirs with [`Topology::set_radial_order`],
//! or let [`Model::sort_radial`] compute them from the geometry. After a
//! bulk build from geometry (merged Voronoi cells), call
//! [`Model::sort_radial_all`] once: it sorts every edge with three or more
//! faces and rebuilds the affected shells in one pass. A wrong choice does
//! not go unnoticed: [`Topology::validate`] reports it as
//! [`TopologyError::VertexLink`] or [`TopologyError::EulerModel`].
//! While a partition is being built some wedges are mismatched: those
//! shells are *open*, [`Topology::validate_links`] passes and
//! [`Topology::validate`] reports [`TopologyError::ShellNotClosed`].
//!
//! # Euler–Poincaré
//!
//! *Per shell*, on the closed surface made of the shell's face uses glued
//! along radial pairs (a dangling face contributes both sides, glued at
//! its lamina edges): `V − E + F − H = 2 − 2G` with `V` the vertex cones,
//! `E` the radial pairs, `F` the face uses, `H` the holes and `G ≥ 0` the
//! genus ([`Topology::shell_euler`]).
//!
//! *For the partition*, counting entities once:
//! `V − E + F − H = Σ (1 − G) − P` over all shells, the exterior's
//! included. Each region, cut open along its faces, is a 3-manifold whose
//! Euler characteristic is half that of its boundary surface; `P` corrects
//! for vertices where a region is *pinched* (its neighbourhood of the
//! vertex is bounded by several cones of the surface:
//! [`Topology::vertex_link`]). For a box cut into `C` regions — `C` does
//! *not* count the exterior — each a ball with one shell, no holes and no
//! pinch, this is `V − E + F − C = 1`. Dangling faces are counted apart
//! ([`EulerSummary::dangling_faces`]): a fault that slits a region from its
//! boundary leaves the count at 1, a fault sheet floating inside a region
//! adds a shell and 1 ([`EulerSummary::extra_shells`]).
//!
//! # Example: a box cut into two layers
//!
//! ```
//! use terrane::topology::{RegionId, Topology};
//! let mut t = Topology::new();
//! let (top, bottom) = (t.make_region(), t.make_region());
//! let ext = RegionId::EXTERIOR;
//! // 4 corners at z = 0, 1, 2.
//! let v: Vec<_> = (0..12).map(|_| t.make_vertex()).collect();
//! let ring = |z: usize| [v[4 * z], v[4 * z + 1], v[4 * z + 2], v[4 * z + 3]];
//! let (z0, z1, z2) = (ring(0), ring(1), ring(2));
//! t.add_face(&[z0[0], z0[3], z0[2], z0[1]], ext, bottom).unwrap(); // base
//! t.add_face(&z2, ext, top).unwrap(); // top
//! t.add_face(&z1, top, bottom).unwrap(); // interface
//! for i in 0..4 {
//!     let j = (i + 1) % 4;
//!     t.add_face(&[z0[i], z0[j], z1[j], z1[i]], ext, bottom).unwrap();
//!     t.add_face(&[z1[i], z1[j], z2[j], z2[i]], ext, top).unwrap();
//! }
//! t.validate().unwrap();
//! let s = t.euler_summary();
//! assert_eq!((s.vertices, s.edges, s.faces, s.regions), (12, 20, 11, 2));
//! assert_eq!(s.box_characteristic(), 1);
//! assert_eq!(t.interface(top, bottom).len(), 1);
//! ```

mod bulk;
mod compact;
mod error;
mod euler;
mod fault;
mod handles;
mod model;
mod pack;
mod query;
mod raw;
mod split;
mod store;
mod validate;

pub use compact::{IdMap, Remap};
pub use error::{EditError, Entity, TopologyError};
pub use fault::{Fault, FaultId};
pub use handles::{
    EdgeId, EdgeUseId, FaceId, FaceUseId, Handle, LoopId, LoopUseId, Orientation, RegionId,
    ShellId, VertexId,
};
pub use model::{Attributes, Column, FaceKind, Geometry, Model, Plane};
pub(crate) use pack::UnpackError;
pub use query::{Adjacency, EulerSummary};
#[doc(hidden)]
pub use raw::RawLinks;
pub use store::Topology;
pub use validate::{ShellEuler, VertexLink};

#[cfg(test)]
mod tests;
