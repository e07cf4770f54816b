//! Voronoi sites: the coloured points the reconstruction partitions space
//! by, with the rule and the observation each came from. Made by
//! `discretize`, stored in the model file, read by `reconstruct`.

use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::fmt;

use super::{FormationId, Provenance};

/// The rule that made a site (the `rule` column of `terrane sites`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Rule {
    /// (a) along a drill hole.
    DrillHole,
    /// (b) a pair across a trace, within its support (map or section).
    Trace,
    /// (d) a pair along the measured normal of a contact (trace or point).
    Oriented,
    /// (c) a pair across an interpreted surface, along its normal.
    Surface,
    /// A pair across an interface point cloud, along its PCA normal.
    PointCloud,
    /// A point observation inside a formation.
    Point,
    /// The geological map draped on the DEM: formation below, exterior above.
    Map,
    /// The faces of the model box (the exterior formation).
    Exterior,
    /// Both sides of a fault (the undetermined colour, §3.2).
    Fault,
    /// A pair generated between the data along a horizon of the
    /// interpolated field (`discretize::interpolate`).
    Interpolated,
}

impl Rule {
    /// The name written to the `rule` column.
    ///
    /// ```
    /// assert_eq!(terrane::discretize::Rule::PointCloud.name(), "pointcloud");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Rule::DrillHole => "drillhole",
            Rule::Trace => "trace",
            Rule::Oriented => "oriented",
            Rule::Surface => "surface",
            Rule::PointCloud => "pointcloud",
            Rule::Point => "point",
            Rule::Map => "map",
            Rule::Exterior => "exterior",
            Rule::Fault => "fault",
            Rule::Interpolated => "interpolated",
        }
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A Voronoi site: a position inside one formation, and the datum it
/// came from, so that a wrong cell can be traced back to its observation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Site {
    /// Position in user coordinates.
    pub position: DVec3,
    /// The formation the site lies in (an `exterior` or `undetermined`
    /// row for the box, the air and faults).
    pub formation: FormationId,
    /// The rule that made it.
    pub rule: Rule,
    /// The observation it was made from.
    pub observation: Provenance,
    /// Which side of its contact or fault the site lies on, when it is one
    /// of a pair (`Plus` along the pair's direction). Reconstruction keeps
    /// the Voronoi faces between opposite sides of one fault observation
    /// as the fault surface (§3.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub side: Option<Side>,
}

/// The side of a pair a site lies on (Fig. 2e: sites δ on either side).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Side {
    /// `base + δ·dir`.
    Plus,
    /// `base − δ·dir`.
    Minus,
}

impl Side {
    /// The other side.
    pub fn opposite(self) -> Side {
        match self {
            Side::Plus => Side::Minus,
            Side::Minus => Side::Plus,
        }
    }
}
