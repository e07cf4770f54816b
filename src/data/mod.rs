//! The geological data model: formations, observations and the model extent.
//!
//! [`GeoData`] is what every reader in [`crate::io`] produces and what
//! discretisation consumes. Observations refer to formations by
//! [`FormationId`] into the [`FormationTable`], and each keeps the
//! [`Provenance`] (file, line or object) it was read from.
//!
//! ```
//! use terrane::data::{Formation, GeoData};
//! let mut data = GeoData::default();
//! data.formations.insert(Formation::new("Granite")).unwrap();
//! assert_eq!(data.counts().points_inside, 0);
//! ```

mod error;
mod extent;
mod formation;
mod observation;
mod options;
mod orientation;
mod site;
pub mod trajectory;

pub use error::ValueError;
pub use extent::{LengthUnit, ModelExtent};
pub use formation::{Formation, FormationId, FormationKind, FormationTable, Rgb, Series};
pub use observation::{
    Contact, DrillHole, InterpretedSurface, Interval, Orientation, OrientationTarget, PointKind,
    PointObservation, Provenance, SourceId, Support, SurfaceKind, SurveyStation, Tangent, Trace,
    TraceDip, TraceKind, TriSurface,
};
pub use options::ProjectOptions;
pub use orientation::{check_azimuth, Attitude, Polarity};
pub use site::{Rule, Side, Site};

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// A data source declared by a project, with the parameters that
/// discretisation applies to its observations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SourceInfo {
    /// Path as written in the project.
    pub path: String,
    /// Format name (`gempy`, `gocad`, …).
    pub format: String,
    /// Sampling step along traces, surfaces and holes, in user units.
    pub step: Option<f64>,
    /// Position uncertainty of the source's observations, in user units.
    pub uncertainty: f64,
    /// δ of the source's precisely known contacts (discretisation), in
    /// user units; none means the discretiser's default.
    #[serde(default)]
    pub delta: Option<f64>,
    /// Adaptive refinement of the source's sites; none means the
    /// project's setting.
    #[serde(default)]
    pub adaptive: Option<bool>,
    /// Neighbours of a PCA normal for the source's contact points.
    #[serde(default)]
    pub k: Option<usize>,
    /// Concentration κ of the von Mises–Fisher error of the source's
    /// orientations and dips (ensembles); none means the default.
    #[serde(default)]
    pub kappa: Option<f64>,
    /// Standard deviation of a whole-trace shift (ensembles: a section
    /// drawn off its place), in user units; none means no shift.
    #[serde(default)]
    pub shift: Option<f64>,
}

/// Everything a model is built from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GeoData {
    /// The formation attribute table.
    pub formations: FormationTable,
    /// Point observations (inside a formation, on a contact, on a fault).
    pub points: Vec<PointObservation>,
    /// Orientation measurements.
    pub orientations: Vec<Orientation>,
    /// Tangent constraints.
    pub tangents: Vec<Tangent>,
    /// Drill holes.
    pub drill_holes: Vec<DrillHole>,
    /// Contact and fault traces.
    pub traces: Vec<Trace>,
    /// Interpreted surfaces (interfaces, faults, topography).
    pub surfaces: Vec<InterpretedSurface>,
    /// The model box, when given or derived.
    pub extent: Option<ModelExtent>,
    /// Sources read through a project.
    pub sources: Vec<SourceInfo>,
}

/// Observation counts per kind, as `terrane info` prints them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ObservationCounts {
    /// Points inside a formation.
    pub points_inside: usize,
    /// Points on a contact.
    pub points_contact: usize,
    /// Points on a fault.
    pub points_fault: usize,
    /// Orientation measurements.
    pub orientations: usize,
    /// Tangent constraints.
    pub tangents: usize,
    /// Drill holes.
    pub drill_holes: usize,
    /// Lithology intervals over all holes.
    pub intervals: usize,
    /// Contact traces.
    pub contact_traces: usize,
    /// Fault traces.
    pub fault_traces: usize,
    /// Interface surfaces.
    pub interface_surfaces: usize,
    /// Fault surfaces.
    pub fault_surfaces: usize,
    /// Topographic surfaces.
    pub topography: usize,
}

impl GeoData {
    /// Appends every observation of `other` (formations are not merged:
    /// readers share the project's table, so ids already agree).
    pub fn append(&mut self, mut other: GeoData) {
        self.points.append(&mut other.points);
        self.orientations.append(&mut other.orientations);
        self.tangents.append(&mut other.tangents);
        self.drill_holes.append(&mut other.drill_holes);
        self.traces.append(&mut other.traces);
        self.surfaces.append(&mut other.surfaces);
    }

    /// Counts observations per kind.
    pub fn counts(&self) -> ObservationCounts {
        let mut c = ObservationCounts::default();
        for p in &self.points {
            match p.kind {
                PointKind::Inside(_) => c.points_inside += 1,
                PointKind::Contact(_) => c.points_contact += 1,
                PointKind::Fault(_) => c.points_fault += 1,
            }
        }
        c.orientations = self.orientations.len();
        c.tangents = self.tangents.len();
        c.drill_holes = self.drill_holes.len();
        c.intervals = self.drill_holes.iter().map(|h| h.intervals.len()).sum();
        for t in &self.traces {
            match t.kind {
                TraceKind::Contact(_) => c.contact_traces += 1,
                TraceKind::Fault => c.fault_traces += 1,
            }
        }
        for s in &self.surfaces {
            match s.kind {
                SurfaceKind::Interface(_) => c.interface_surfaces += 1,
                SurfaceKind::Fault => c.fault_surfaces += 1,
                SurfaceKind::Topography => c.topography += 1,
            }
        }
        c
    }

    /// Every observed position (points, orientations, holes at collar and
    /// end of log, trace and surface vertices): what a derived extent wraps.
    pub fn positions(&self) -> Vec<DVec3> {
        let mut out: Vec<DVec3> = self.points.iter().map(|p| p.position).collect();
        out.extend(self.orientations.iter().map(|o| o.position));
        out.extend(self.tangents.iter().map(|o| o.position));
        for h in &self.drill_holes {
            out.push(h.collar);
            if let Some(last) = h.intervals.last() {
                out.push(h.position_at(last.to));
            }
        }
        for t in &self.traces {
            out.extend(t.polylines.iter().flatten().copied());
        }
        for s in &self.surfaces {
            out.extend(s.mesh.vertices.iter().copied());
        }
        out
    }

    /// `(points, orientations)` per formation, indexed by id; a contact
    /// point counts for both of its formations.
    pub fn counts_per_formation(&self) -> Vec<(usize, usize)> {
        let mut v = vec![(0usize, 0usize); self.formations.len()];
        for p in &self.points {
            let ids: &[FormationId] = match &p.kind {
                PointKind::Inside(f) => std::slice::from_ref(f),
                PointKind::Contact(c) => &[c.above, c.below],
                PointKind::Fault(_) => &[],
            };
            for f in ids {
                // Ids from another table would be a caller's bug; count
                // nothing rather than panic in a report.
                if let Some(e) = v.get_mut(f.index()) {
                    e.0 += 1;
                }
            }
        }
        for o in &self.orientations {
            if let OrientationTarget::Formation(f) = o.target {
                if let Some(e) = v.get_mut(f.index()) {
                    e.1 += 1;
                }
            }
        }
        v
    }
}
