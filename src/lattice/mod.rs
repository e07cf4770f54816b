//! Lattice point creation and triangulation operators (MMT "Creation
//! Operators", Figs. 12–16): regular point templates for background
//! meshes, the 2-D triangulation of section polygons from a lattice with
//! their boundaries conformed, and Laplacian and smart smoothing of
//! those 2-D meshes.
//!
//! * [`templates`]: square and hexagonal (equilateral) lattices in 2-D;
//!   cubic, body-centred cubic and hexagonal close-packed in 3-D.
//! * [`tri2d`]: [`triangulate`] polygons (rings with holes, e.g. the
//!   cut of a section) into one conforming [`TriMesh2`]: boundaries
//!   resampled at the lattice spacing (the same points on both sides of a
//!   contact), lattice points kept clear of them, a constrained Delaunay
//!   triangulation (`spade`, exact predicates), each triangle tagged with
//!   its polygon.
//! * [`smooth2d`]: [`laplacian`] and [`smart`] smoothing (boundary
//!   nodes fixed; no triangle may turn over; smart moves only when the
//!   smallest angle around the node grows) and the minimum-angle
//!   histogram of Fig. 14.
//!
//! ```
//! use glam::DVec2;
//! use terrane::lattice::{smooth2d, triangulate, Lattice2};
//! // A 10 × 6 rectangle meshed from a hexagonal lattice of spacing 1.
//! let rect = vec![vec![DVec2::ZERO, DVec2::new(10.0, 0.0), DVec2::new(10.0, 6.0), DVec2::new(0.0, 6.0)]];
//! let mut m = triangulate(&[rect], Lattice2::Hexagonal, 1.0).unwrap();
//! assert!((m.area(0) - 60.0).abs() < 1e-9);
//! let before = smooth2d::min_angles(&m);
//! smooth2d::laplacian(&mut m, 5);
//! assert!(m.is_valid());
//! # let _ = before;
//! ```

pub mod smooth2d;
pub mod templates;
pub mod tri2d;

pub use smooth2d::{laplacian, smart, SmoothStats};
pub use templates::{points_2d, points_3d, Lattice2, Lattice3};
pub use tri2d::{triangulate, TriMesh2};

use thiserror::Error;

/// Why a lattice or its mesh cannot be made.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LatticeError {
    /// A spacing that is not a positive number.
    #[error("lattice spacing {0}: must be a positive number of metres")]
    Spacing(f64),
    /// More points than a mesh may hold.
    #[error("a lattice of spacing {spacing} m over this extent has about {points} points (limit {limit}); give a larger spacing")]
    TooMany {
        /// The spacing.
        spacing: f64,
        /// Points it would make.
        points: u64,
        /// The limit.
        limit: u64,
    },
    /// The triangulator refused a point (not finite, or too large).
    #[error("the triangulation refused point ({x}, {y}): {why}")]
    Insert {
        /// Coordinates.
        x: f64,
        /// Coordinates.
        y: f64,
        /// Why.
        why: String,
    },
}

/// The most points a lattice may make (memory and time stay in seconds).
pub const MAX_POINTS: u64 = 20_000_000;
