//! Regular and rectilinear grids of a model (MMT "Regular/Rectilinear
//! Mesh Operator"): every cell labelled with the region and formation at
//! its centre by ray shooting on the model's faces, optionally with its
//! volume fraction per formation and its density, restricted by masks,
//! and written as VTK ImageData / RectilinearGrid, GOCAD Voxet, CSV or
//! NumPy (`io::grid_export`).
//!
//! * [`spec`]: the cell edges ([`GridSpec`]): regular from a cell count
//!   or a spacing, or rectilinear from explicit edges.
//! * [`label`](mod@label): the labels ([`Grid`], [`label()`]) and
//!   fractions, with their error bound.
//! * [`mask`]: sets of cells by region, formation or layer and their
//!   union, intersection, difference ([`Mask`], [`MaskExpr`]).
//!
//! ```
//! use glam::{DVec2, DVec3};
//! use terrane::data::{Formation, FormationTable};
//! use terrane::grid::{label, GridSpec, LabelOptions, MaskExpr};
//! use terrane::mesh::testing::{prism_stack, Surface};
//! use terrane::query::ModelLocator;
//! let foot = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)].map(|(x, y)| DVec2::new(x, y));
//! let (m, _) = prism_stack(&foot, &[Surface::flat(0.0), Surface::flat(4.0), Surface::flat(10.0)]);
//! let mut t = FormationTable::new();
//! t.insert(Formation::new("Base")).unwrap();
//! t.insert(Formation::new("Cover")).unwrap();
//! let b = terrane::geom::Aabb { min: DVec3::ZERO, max: DVec3::splat(10.0) };
//! let loc = ModelLocator::new(&m, &t, &b).unwrap();
//! let g = label(&loc, &GridSpec::regular(&b, [5, 5, 5]).unwrap(), &LabelOptions::default()).unwrap();
//! // Cell centres at z = 1 and 3 are in the base: 2 of 5 layers.
//! let base = "formation:Base".parse::<MaskExpr>().unwrap().eval(&g).unwrap();
//! assert_eq!(base.count(), 50);
//! ```

pub mod export;
pub mod label;
pub mod mask;
pub mod spec;

pub use export::ExportOptions;
pub use label::{label, Fractions, Grid, LabelOptions};
pub use mask::{Mask, MaskExpr, Selector};
pub use spec::{parse_box, parse_numbers, GridRequest, GridSize, GridSpec};

use thiserror::Error;

/// Why a grid cannot be made or masked.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum GridError {
    /// The grid's geometry is not usable.
    #[error("grid: {0}")]
    Spec(String),
    /// The grid would not fit in memory.
    #[error("grid: {cells} cells would need about {} GB for the labels alone; ask for fewer cells (a larger spacing or a smaller box)", bytes / 1_000_000_000)]
    TooLarge {
        /// Cells asked for.
        cells: u64,
        /// Bytes the labels would need.
        bytes: u64,
    },
    /// A mask expression that does not parse or names nothing.
    #[error("{0}")]
    Mask(String),
    /// A density grid of a formation without a density.
    #[error("formation `{formation}` has no density; give it one in the project's [formations] table (or leave --property density out)")]
    NoDensity {
        /// The formation.
        formation: String,
    },
}
