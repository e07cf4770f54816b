//! The built-in demos.
//!
//! * [`triangulation`]: a synthetic site set in UTM coordinates,
//!   triangulated by every back end with statistics and an agreement check
//!   (`terrane demo`); its items are re-exported here, so
//!   `terrane::demo::demo_sites` and `terrane::demo::run` keep working.
//! * [`cadomian`]: a synthetic, geologically plausible field data set
//!   inspired by the Cadomian belt of Courrioux et al. (2001, §4): an
//!   arcuate belt of five units, a geological map on a DEM, nine radial
//!   cross-sections, two drill holes, two faults and densities, as a
//!   [`crate::data::GeoData`] or written out as a project folder.
//!
//! ```
//! let sites = terrane::demo::demo_sites(500);
//! assert!(sites.len() >= 500);
//! let data = terrane::demo::cadomian::data(terrane::demo::cadomian::SMALL_RESOLUTION);
//! assert_eq!(data.formations.stratigraphic_order().len(), 5);
//! ```

pub mod cadomian;
pub mod pipeline;
pub mod triangulation;
pub mod truth;

pub use triangulation::{demo_sites, run, BackendRun, DemoReport, DEMO_ORIGIN};
