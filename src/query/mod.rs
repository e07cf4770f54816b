//! Queries on a model's boundary representation, answered from the faces
//! themselves (raw Voronoi polygons or smoothed triangles), not from the
//! sites the model was built from.
//!
//! * [`columns`]: exact point location by vertical ray shooting
//!   ([`ColumnLocator`]): the region of any point, many points of one
//!   vertical column at once, or a batch grouped by column.
//! * [`locate`]: the region *and formation* of points of a saved model
//!   and the top of its rock ([`ModelLocator`]); sections, the map and
//!   `terrane locate` answer through it.
//!
//! ```
//! use glam::DVec3;
//! use terrane::data::FormationId;
//! use terrane::geom::Aabb;
//! use terrane::query::ColumnLocator;
//! use terrane::topology::{Model, RegionId};
//! // A unit tetrahedron as the only region.
//! let mut m = Model::new();
//! let r = m.add_region(Some(FormationId(0)));
//! let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
//! let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x)).collect();
//! for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
//!     m.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r).unwrap();
//! }
//! let box_ = Aabb { min: DVec3::ZERO, max: DVec3::ONE };
//! let loc = ColumnLocator::new(&m, &box_).unwrap();
//! assert_eq!(
//!     loc.locate_column(0.2, 0.2, &[0.1, 0.9]),
//!     vec![Some(r), Some(RegionId::EXTERIOR)]
//! );
//! ```

pub mod columns;
pub mod locate;

pub use columns::{ColumnLocator, Crossing, QueryError};
pub use locate::{Location, ModelLocator};
