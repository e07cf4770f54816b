//! Readers and writers, one file per format.
//!
//! | format | read | write |
//! |---|---|---|
//! | TOML project ([`project`]) | [`project::read_project`] | — |
//! | GemPy CSV ([`gempy`]) | [`gempy::read_gempy`] | [`gempy::write_gempy_points`], [`gempy::write_gempy_orientations`] |
//! | LoopStructural CSV ([`loopstructural`]) | [`loopstructural::read_loopstructural`] | — |
//! | GOCAD TSurf / PLine / VSet ([`gocad`]) | [`gocad::read_gocad`] | [`gocad::write_gocad`], [`gocad::write_tsurf`] |
//! | OBJ ([`obj`]) | [`obj::read_obj`] | — |
//! | drill holes ([`drillhole`]) | [`drillhole::read_drillholes`] | — |
//! | ESRI ASCII grid ([`asc`]) | [`asc::read_asc`] | — |
//! | native model file ([`native`]) | [`native::load_model`], [`native::load_model_dir`] | [`native::save_model`], [`native::save_model_dir`] |
//!
//! Every reader has a `*_str` twin that takes the text and a file name, so
//! tests and callers holding data in memory need no file. Errors name the
//! file, the line (or object) and the field; see [`error`]. Every writer
//! writes atomically ([`atomic`]): a failed write leaves no file.

// Errors carry the file, line, object and field as owned strings so that a
// message is complete on its own; they are built once per failed read, so
// their size costs nothing that matters.
#![allow(clippy::result_large_err)]

pub mod asc;
pub mod atomic;
pub mod drillhole;
pub mod error;
pub mod gempy;
pub mod gocad;
pub mod loopstructural;
pub mod native;
pub mod obj;
pub mod project;
mod table;

pub use error::{CsvError, GocadError, GridError, ObjError, ProjectError, ReadError};
pub use project::{read_project, Project};
