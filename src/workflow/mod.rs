//! The whole job in a few calls: a [`Project`] (a project file, or data
//! in memory) builds a [`Model`] — the saved model, which answers every
//! query (point location, sections and the map, gravity) from its own
//! boundary, smoothed or not — and one [`Error`] carries every stage's
//! failure.
//!
//! ```
//! use terrane::{BuildOptions, Model, Project};
//! let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/project.toml");
//! let model: Model = Project::open(&path)?.build(&BuildOptions::default())?;
//! let b = model.bounds();
//! let here = model.locate(&[b.center()])?[0].expect("inside the box");
//! let name = &model.formations().get(here.formation.unwrap()).unwrap().name;
//! println!("the centre of the box is in {name}");
//! # Ok::<(), terrane::Error>(())
//! ```

pub mod error;
pub mod model;
pub mod project;

pub use error::Error;
pub use model::Model;
pub use project::{BuildOptions, Project, SmoothingPolicy, Stage};
