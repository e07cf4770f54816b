//! terrane — 3D geological modelling from sparse field data.
//!
//! The crate follows the data flow of `ARCHITECTURE.md`: observations are
//! discretised into coloured *sites*, the Delaunay tetrahedralisation of the
//! sites and its Voronoi dual partition space into formations, and the model
//! is then smoothed, meshed, sectioned and forward-modelled.
//!
//! The whole job is a few calls on [`Project`] and [`Model`]; every
//! stage's failure is one [`Error`]:
//!
//! ```
//! use terrane::{BuildOptions, Model, Project};
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/project.toml");
//! let model = Project::open(&path)?.build(&BuildOptions::default())?;
//! let c = model.bounds().center();
//! let at = model.locate(&[c])?[0].expect("the centre is inside the box");
//! assert!(at.formation.is_some());
//! # Ok::<(), terrane::Error>(())
//! ```
//!
//! Underneath, one module per capability (see `ARCHITECTURE.md`):
//! readers ([`io`]), discretisation into sites ([`discretize`]), exact
//! predicates in a local frame ([`geom`]), the Delaunay tetrahedralisation
//! with a pure-Rust back end always compiled and a CGAL one in the default
//! `native` build ([`delaunay`]), the Voronoi reconstruction
//! ([`reconstruct`]) into a Radial Edge model ([`topology`]), smoothing
//! ([`smooth`]), queries on the boundary ([`query`]), pictures
//! ([`section`]), meshes ([`mesh`]), gravity ([`gravity`]) and the demo.
//!
//! ```
//! use terrane::delaunay::{Backend, DVec3};
//! let pts = vec![
//!     DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0),
//!     DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 0.0, 1.0),
//!     DVec3::new(1.0, 1.0, 1.0),
//! ];
//! let tri = Backend::Pure.build(&pts).unwrap();
//! let mesh = tri.snapshot().unwrap();
//! assert_eq!(mesh.num_vertices(), 5);
//! assert!(!mesh.tetrahedra.is_empty());
//! ```

/// The README's example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;

pub mod atomic;
mod codec;
pub mod data;
pub mod decimate;
pub mod delaunay;
pub mod demo;
pub mod discretize;
pub mod ensemble;
pub mod geom;
pub mod gravity;
pub mod grid;
pub mod invert;
pub mod io;
pub mod lattice;
pub mod mesh;
pub mod model_file;
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
pub mod native;
pub mod ops;
pub mod picture;
pub mod query;
pub mod reconstruct;
pub mod remesh;
pub mod section;
pub mod smooth;
pub mod terrain;
pub mod topology;
pub mod workflow;

pub use workflow::{BuildOptions, Error, Model, Project, SmoothingPolicy};

/// True when this build carries the native (CGAL/TetGen/OpenMesh) back ends.
///
/// ```
/// println!("native back ends: {}", terrane::NATIVE);
/// ```
pub const NATIVE: bool = cfg!(all(feature = "native", not(feature = "pure-rust")));
