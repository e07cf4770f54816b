//! Geometry helpers shared by every module: exact predicates and local frames.
//!
//! Every geometric *decision* in terrane goes through [`predicates`] (exact,
//! adaptive, on the user's own doubles); every *construction* (circumcentres,
//! volumes) is computed relative to a nearby origin ([`frame`]) so that
//! UTM-size coordinates (~10^6–10^7 m) lose no significant digits.

pub mod frame;
pub mod intersect;
pub mod metric;
pub mod polygon;
pub mod polyhedron;
pub mod predicates;
pub mod sparse;
pub mod union_find;

pub use frame::{
    circumcenter, closest_point_on_segment, closest_point_on_triangle, point_triangle_distance,
    tet_volume, Aabb, LocalFrame,
};
pub use metric::{Anisotropy, Metric, MetricError};
pub use predicates::{insphere, orient3d, Sign};
pub use union_find::UnionFind;
