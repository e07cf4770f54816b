//! Observation types. Each keeps its [`Provenance`] so that a site, a face
//! or a misfit can always be traced back to the line it came from.

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};
use std::fmt;

use super::orientation::Attitude;
use super::{FormationId, ValueError};

/// Index of a data source in [`super::GeoData::sources`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SourceId(pub u32);

/// Where an observation came from: a file, and a line or a named object in it.
///
/// ```
/// use terrane::data::Provenance;
/// let p = Provenance::line("points.csv", 12);
/// assert_eq!(p.to_string(), "points.csv:12");
/// let q = Provenance::object("faults.ts", "F1", 40);
/// assert_eq!(q.to_string(), "faults.ts:40 (object `F1`)");
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Provenance {
    /// The file as named by the user (project-relative when read through a
    /// project).
    pub file: String,
    /// 1-based line, when the format is line-oriented.
    pub line: Option<u64>,
    /// Object name (GOCAD `HEADER name`, OBJ group, drill-hole id).
    pub object: Option<String>,
    /// The project source it was read through, if any.
    pub source: Option<SourceId>,
}

impl Provenance {
    /// A line of a file.
    pub fn line(file: impl Into<String>, line: u64) -> Provenance {
        Provenance {
            file: file.into(),
            line: Some(line),
            object: None,
            source: None,
        }
    }

    /// A named object in a file, starting at `line`.
    pub fn object(file: impl Into<String>, object: impl Into<String>, line: u64) -> Provenance {
        Provenance {
            file: file.into(),
            line: Some(line),
            object: Some(object.into()),
            source: None,
        }
    }
}

impl fmt::Display for Provenance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if let Some(o) = &self.object {
            write!(f, " (object `{o}`)")?;
        }
        Ok(())
    }
}

/// A contact between two different formations.
///
/// ```
/// use terrane::data::{Contact, FormationId};
/// let c = Contact::new(FormationId(0), FormationId(1)).unwrap();
/// assert!(c.separates(FormationId(1)));
/// assert!(Contact::new(FormationId(2), FormationId(2)).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Contact {
    /// The formation above (or on the left of a trace, looking along it).
    pub above: FormationId,
    /// The formation below (or on the right of a trace).
    pub below: FormationId,
}

impl Contact {
    /// A contact; fails when both sides are the same formation. The error
    /// carries no name: callers that know the table use
    /// [`Contact::checked`].
    pub fn new(above: FormationId, below: FormationId) -> Result<Contact, ValueError> {
        if above == below {
            Err(ValueError::SameFormationContact(format!("{above:?}")))
        } else {
            Ok(Contact { above, below })
        }
    }

    /// Like [`Contact::new`] but names the formation in the error.
    pub fn checked(
        above: FormationId,
        below: FormationId,
        name: &str,
    ) -> Result<Contact, ValueError> {
        Contact::new(above, below).map_err(|_| ValueError::SameFormationContact(name.to_string()))
    }

    /// True when `f` is on one side.
    pub fn separates(&self, f: FormationId) -> bool {
        self.above == f || self.below == f
    }
}

/// What a point observation says about its position.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum PointKind {
    /// The point lies inside a formation.
    Inside(FormationId),
    /// The point lies on the contact between two formations.
    Contact(Contact),
    /// The point lies on a named fault (formations on either side unknown).
    Fault(String),
}

/// A point observation.
///
/// ```
/// use terrane::data::{FormationId, PointKind, PointObservation, Provenance};
/// use glam::DVec3;
/// let p = PointObservation {
///     position: DVec3::new(1.0, 2.0, 3.0),
///     kind: PointKind::Inside(FormationId(0)),
///     provenance: Provenance::line("a.csv", 2),
/// };
/// assert!(matches!(p.kind, PointKind::Inside(_)));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PointObservation {
    /// Position in user coordinates.
    pub position: DVec3,
    /// Inside a formation, on a contact or on a fault.
    pub kind: PointKind,
    /// Where it came from.
    pub provenance: Provenance,
}

/// What an orientation measurement is an orientation of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum OrientationTarget {
    /// The bedding (or top contact) of a formation.
    Formation(FormationId),
    /// A named fault plane.
    Fault(String),
    /// A stratigraphic series (a LoopStructural feature): the orientation
    /// of the conformable stack, not of one named formation.
    Series(String),
}

/// An orientation measurement: a plane at a position.
///
/// ```
/// use terrane::data::{Attitude, Orientation, OrientationTarget, FormationId, Polarity, Provenance};
/// use glam::DVec3;
/// let o = Orientation {
///     position: DVec3::ZERO,
///     attitude: Attitude::from_dip_direction(0.0, 0.0, Polarity::Normal).unwrap(),
///     target: OrientationTarget::Formation(FormationId(0)),
///     provenance: Provenance::line("o.csv", 2),
/// };
/// assert_eq!(o.attitude.younging(), DVec3::Z);
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Orientation {
    /// Position in user coordinates.
    pub position: DVec3,
    /// Unit normal + polarity.
    pub attitude: Attitude,
    /// Formation or fault it belongs to.
    pub target: OrientationTarget,
    /// Where it came from.
    pub provenance: Provenance,
}

/// A tangent constraint (LoopStructural `tx,ty,tz`): a unit vector lying in
/// the plane of a formation boundary or fault, with no polarity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tangent {
    /// Position in user coordinates.
    pub position: DVec3,
    /// Unit vector in the plane.
    pub direction: DVec3,
    /// Formation or fault it belongs to.
    pub target: OrientationTarget,
    /// Where it came from.
    pub provenance: Provenance,
}

/// One drill-hole survey station.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurveyStation {
    /// Measured depth along the hole from the collar.
    pub depth: f64,
    /// Azimuth of the hole, degrees clockwise from north, [0, 360).
    pub azimuth: f64,
    /// Dip of the hole from horizontal, degrees, negative downward
    /// (-90 = vertical down), as most core-logging software stores it.
    pub dip: f64,
}

impl SurveyStation {
    /// Unit direction of the hole at this station (x east, y north, z up).
    ///
    /// ```
    /// use terrane::data::SurveyStation;
    /// let s = SurveyStation { depth: 0.0, azimuth: 0.0, dip: -90.0 };
    /// assert!((s.direction() - glam::DVec3::NEG_Z).length() < 1e-15);
    /// ```
    pub fn direction(&self) -> DVec3 {
        let (a, d) = (self.azimuth.to_radians(), self.dip.to_radians());
        DVec3::new(d.cos() * a.sin(), d.cos() * a.cos(), d.sin())
    }
}

/// A lithology interval logged along a drill hole.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Depth of the top of the interval.
    pub from: f64,
    /// Depth of the base of the interval.
    pub to: f64,
    /// The formation logged.
    pub formation: FormationId,
    /// Line of the interval file.
    pub provenance: Provenance,
}

/// A drill hole: collar, survey and lithology log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DrillHole {
    /// Hole id.
    pub id: String,
    /// Collar position.
    pub collar: DVec3,
    /// Survey stations sorted by depth; empty means straight down.
    pub survey: Vec<SurveyStation>,
    /// Intervals sorted by depth, not overlapping.
    pub intervals: Vec<Interval>,
    /// Collar line.
    pub provenance: Provenance,
}

impl DrillHole {
    /// Position at measured depth `depth`, desurveyed by the minimum
    /// curvature method: between two stations the hole is a circular arc
    /// tangent to both station directions, the industry standard because it
    /// is exact for a hole that bends at a constant rate. Above the first
    /// station and below the last the hole runs straight.
    ///
    /// ```
    /// use terrane::data::{DrillHole, Provenance};
    /// use glam::DVec3;
    /// let h = DrillHole { id: "H1".into(), collar: DVec3::new(0.0, 0.0, 100.0),
    ///     survey: vec![], intervals: vec![], provenance: Provenance::line("c.csv", 2) };
    /// assert_eq!(h.position_at(30.0), DVec3::new(0.0, 0.0, 70.0));
    /// ```
    pub fn position_at(&self, depth: f64) -> DVec3 {
        super::trajectory::min_curvature_position(self.collar, &self.survey, depth)
    }

    /// Contacts between consecutive intervals of different formations, at
    /// the depth where one ends and the next begins.
    pub fn contacts(&self) -> Vec<(DVec3, Contact)> {
        let mut out = Vec::new();
        for w in self.intervals.windows(2) {
            if w[0].formation != w[1].formation && w[0].to == w[1].from {
                out.push((
                    self.position_at(w[0].to),
                    Contact {
                        above: w[0].formation,
                        below: w[1].formation,
                    },
                ));
            }
        }
        out
    }
}

/// The surface a trace was drawn on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Support {
    /// A geological map: vertices are draped on the topography (their z is
    /// taken from the DEM when one is loaded, else as given).
    Map,
    /// A vertical cross-section through two end points in map view (the
    /// Cadomian sections of Courrioux et al. 2001 are given this way).
    Section {
        /// First end point (x, y).
        start: DVec2,
        /// Second end point (x, y).
        end: DVec2,
    },
}

/// What a trace marks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum TraceKind {
    /// A contact between two formations: `above` is on the left looking
    /// along the polyline, `below` on the right.
    Contact(Contact),
    /// A fault; the formations on either side are unknown.
    Fault,
}

/// A per-vertex orientation of a trace (dip/dip-direction as measured in
/// the field at that vertex).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceDip {
    /// Dip, [0°, 90°].
    pub dip: f64,
    /// Dip direction, [0°, 360°).
    pub dip_direction: f64,
}

/// A contact or fault trace: polylines on a support.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Object name.
    pub name: String,
    /// Contact or fault.
    pub kind: TraceKind,
    /// Map or section.
    pub support: Support,
    /// Polylines, each with at least two vertices.
    pub polylines: Vec<Vec<DVec3>>,
    /// Optional dip per vertex, parallel to `polylines`.
    pub dips: Vec<Vec<Option<TraceDip>>>,
    /// Position uncertainty, in user units.
    pub uncertainty: f64,
    /// Where it came from.
    pub provenance: Provenance,
}

/// An indexed triangle surface (positions + counter-clockwise triangles).
///
/// ```
/// use terrane::data::TriSurface;
/// use glam::DVec3;
/// let s = TriSurface { vertices: vec![DVec3::ZERO, DVec3::X, DVec3::Y], triangles: vec![[0, 1, 2]] };
/// assert!((s.area() - 0.5).abs() < 1e-15);
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TriSurface {
    /// Vertex positions.
    pub vertices: Vec<DVec3>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

impl TriSurface {
    /// Total area.
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                (b - a).cross(c - a).length() * 0.5
            })
            .sum()
    }

    /// Flat `xyz` coordinates, the form data crosses the FFI in.
    pub fn flat_vertices(&self) -> Vec<f64> {
        self.vertices.iter().flat_map(|v| v.to_array()).collect()
    }

    /// Flat triangle indices.
    pub fn flat_triangles(&self) -> Vec<u32> {
        self.triangles.iter().flatten().copied().collect()
    }

    /// Rebuilds a surface from flat arrays; `None` when lengths are not
    /// multiples of three or an index is out of range.
    pub fn from_flat(vertices: &[f64], triangles: &[u32]) -> Option<TriSurface> {
        if vertices.len() % 3 != 0 || triangles.len() % 3 != 0 {
            return None;
        }
        let vs: Vec<DVec3> = vertices
            .chunks_exact(3)
            .map(|c| DVec3::new(c[0], c[1], c[2]))
            .collect();
        let ts: Vec<[u32; 3]> = triangles
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        if ts.iter().flatten().any(|&i| i as usize >= vs.len()) {
            return None;
        }
        Some(TriSurface {
            vertices: vs,
            triangles: ts,
        })
    }
}

/// What an interpreted surface is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum SurfaceKind {
    /// The interface between two formations.
    Interface(Contact),
    /// A fault surface; formations on either side unknown.
    Fault,
    /// The topographic surface (contact with the exterior), also the
    /// support that map traces are draped on.
    Topography,
}

/// An interpreted, triangulated surface.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InterpretedSurface {
    /// Object name.
    pub name: String,
    /// Interface, fault or topography.
    pub kind: SurfaceKind,
    /// The triangles.
    pub mesh: TriSurface,
    /// Where it came from.
    pub provenance: Provenance,
}
