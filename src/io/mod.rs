//! Readers and writers, one file per format.
//!
//! | format | read | write |
//! |---|---|---|
//! | TOML project ([`project`]) | [`project::read_project`] | — |
//! | GemPy CSV ([`gempy`]) | [`gempy::read_gempy`] | [`gempy::write_gempy_points`], [`gempy::write_gempy_orientations`] |
//! | LoopStructural CSV ([`loopstructural`]) | [`loopstructural::read_loopstructural`] | — |
//! | GOCAD TSurf / PLine / VSet ([`gocad`]) | [`gocad::read_gocad`] | [`gocad::write_gocad`], [`gocad::write_tsurf`], [`gocad::write_gocad_surfaces`], [`gocad::write_gocad_volume`] (TSolid) |
//! | OBJ ([`obj`]) | [`obj::read_obj`] | [`obj::write_obj`] (+ `.mtl`) |
//! | VTK XML `.vtu`/`.vtp`/`.vtm`/`.pvd` ([`vtk_xml`]) | — | [`vtk_xml::write_vtu_surfaces`], [`vtk_xml::write_vtu_volume`], [`vtk_xml::write_vtp`], [`vtk_xml::write_grouped`] |
//! | legacy VTK ([`vtk_legacy`]) | — | [`vtk_legacy::write_vtk_surfaces`], [`vtk_legacy::write_vtk_volume`] |
//! | VRML 2.0 ([`vrml`]) | — | [`vrml::write_vrml`] |
//! | PLG / REND386 ([`plg`]) | — | [`plg::write_plg`] |
//! | STL ([`stl`]) | — | [`stl::write_stl`], [`stl::write_stl_per_region`] |
//! | drill holes ([`drillhole`]) | [`drillhole::read_drillholes`] | — |
//! | ESRI ASCII grid ([`asc`]) | [`asc::read_asc`] | — |
//! | labelled grids ([`grid_export`]) | — | [`grid_export::write_grid`]: [`vtk_xml::write_vti`], [`vtk_xml::write_vtr`], [`voxet::write_voxet`], [`npy::write_npy_set`], [`grid_export::write_grid_csv`] (+ legend) |
//! | exact sections ([`section_export`]) | — | [`section_export::write_section_csv`], [`vtk_xml::write_section_vtp`], [`gocad::write_gocad_section`] |
//! | query points `id,x,y,z` ([`points`]) | [`points::read_points`] | — |
//!
//! Writers of model outputs read the neutral structures of [`export`]
//! ([`export::SurfaceExport`], [`export::VolumeExport`]), never the
//! topology. Every reader has a `*_str` twin that takes the text and a file name, so
//! tests and callers holding data in memory need no file. Errors name the
//! file, the line (or object) and the field; see [`error`]. Every writer
//! writes atomically ([`atomic`]): a failed write leaves no file. The
//! crate's own model file is [`crate::model_file`], not a format of this
//! module: it stores the topology and the meshes, which no reader of
//! outside data needs to know.

// Errors carry the file, line, object and field as owned strings so that a
// message is complete on its own; they are built once per failed read, so
// their size costs nothing that matters.
#![allow(clippy::result_large_err)]

pub mod asc;
/// The crate's atomic writes ([`crate::atomic`]), under their old path.
pub use crate::atomic;
pub mod drillhole;
pub mod error;
pub mod export;
pub mod gempy;
pub mod gocad;
pub mod grid_export;
pub mod loopstructural;
pub mod npy;
pub mod obj;
pub mod plg;
pub mod points;

pub mod project;
pub mod section_export;
pub mod stl;
mod table;
pub mod voxet;
pub mod vrml;
pub mod vtk_legacy;
pub mod vtk_xml;

pub use error::{CsvError, GocadError, GridError, ObjError, ProjectError, ReadError};
pub use project::{read_project, Project};
