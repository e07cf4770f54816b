//! The `[discretize]` table of a project file: read by `io::project`,
//! turned into rule parameters by `discretize::Config::from_options`.

use serde::{Deserialize, Serialize};

/// Project-level discretisation settings (`[discretize]` in the project
/// file, see `docs/project-file.md`); every key is optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ProjectOptions {
    /// Default step for sources that set none.
    pub step: Option<f64>,
    /// Default δ for precisely known contacts.
    pub delta: Option<f64>,
    /// Adaptive refinement until every consecutive pair is adjacent.
    pub adaptive: Option<bool>,
    /// Maximum number of step halvings.
    pub max_refinements: Option<u32>,
    /// Neighbours of a PCA normal.
    pub k: Option<usize>,
    /// Distance under which two sites of different formations conflict.
    pub conflict_tolerance: Option<f64>,
    /// Spacing of the exterior sites on the model box faces.
    pub exterior_step: Option<f64>,
    /// Whether to put exterior sites on the box faces.
    pub exterior: Option<bool>,
    /// Generate contact sites between the data from an interpolated field
    /// (default true; false is the 2001 method exactly).
    pub interpolate: Option<bool>,
    /// Largest node count of the interpolated field's grid.
    pub interpolation_nodes: Option<usize>,
    /// Ranges of continuity along strike, dip and normal: the metric of
    /// the Voronoi cells (default: Euclidean).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub anisotropy: Option<crate::geom::Anisotropy>,
}
