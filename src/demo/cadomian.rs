//! A synthetic field data set inspired by the Cadomian belt of northern
//! Brittany, the worked example of Courrioux et al. (2001, §4, Fig. 7–12).
//!
//! Everything is generated in code from one analytic *geology*
//! ([`Geology`]), so that every observation agrees with every other one and
//! a test can ask which unit a point lies in:
//!
//! * **An arcuate belt of five units** around a centre 30 km south of the
//!   area: from the inside out the Ordovician overstep sequence, the
//!   Saint-Malo–Guingamp migmatites (intruded by a Paleozoic granite stock),
//!   the Lanvollon–Binic metavolcanics and the Pentevrian orthogneiss.
//!   Contacts dip toward the centre, 62°–58° at the surface, and flatten at
//!   depth (35° at 6 km: the paper's question "do the structures flatten at
//!   depth?"), with a gentle undulation along strike.
//! * **A geological map**: contact traces on a gently undulating DEM
//!   (an ESRI grid, triangulated), the granite outcrop a closed trace.
//! * **Nine cross-sections radial to the arc** (as the paper's sections 1–9),
//!   with contact traces, a dip and dip direction at every vertex down to
//!   4 km, and — on sections 2, 4, 6 and 8 — the deepest parts of two
//!   contacts as *uncertain* traces (uncertainty 400 m, §4.3: "where a
//!   contact has an uncertain position … the points are generated farther
//!   away from the drawn contact").
//! * **Two drill holes**, one vertical across the migmatite/metavolcanic
//!   contact, one inclined and curved out of the granite.
//! * **Two faults**: `F1`, a tear fault that cuts the whole width of two
//!   units (migmatites and metavolcanics), offsets their common contact by
//!   1.5 km and ends on the contacts bounding them; `F2`, which offsets the
//!   Ordovician contact by up to 1 km and dies out inside the units on both
//!   sides and at 3 km depth (a dangling fault). Each is given as a fault
//!   surface (GOCAD TSurf) and a map trace.
//! * **Field orientations** (GemPy CSV), **densities** per unit (kg/m³) and
//!   UTM-like coordinates: the area spans x = 350–390 km, y = 5400–5424 km,
//!   z = −6 km to +1 km.
//!
//! The `resolution` (m) is the sampling step of every source: trace
//! vertices are digitised at it, the DEM has nodes every two steps, and the
//! exterior lattice of the model box is two steps apart ([`config`]).
//! [`DEFAULT_RESOLUTION`] (1 km, the paper's "one point per 1 km along
//! contacts") gives a few thousand sites, [`SMALL_RESOLUTION`] a few
//! hundred, for tests.
//!
//! [`data`] returns the data set in memory; [`write_project`] writes it as a
//! project folder (`project.toml`, GOCAD PLine/TSurf, an ESRI grid, drill
//! hole and GemPy CSVs) that [`crate::io::read_project`] reads back to the
//! same observations.
//!
//! ```
//! use terrane::demo::cadomian;
//! use terrane::discretize::discretize;
//! let data = cadomian::data(cadomian::SMALL_RESOLUTION);
//! assert_eq!(data.counts().drill_holes, 2);
//! let d = discretize(&data, &cadomian::config(cadomian::SMALL_RESOLUTION)).unwrap();
//! assert!(d.sites.len() > 300);
//! ```

use glam::{DVec2, DVec3};
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use thiserror::Error;

use crate::data::{
    Attitude, Contact, DrillHole, FormationId, FormationKind, FormationTable, GeoData,
    InterpretedSurface, Interval, ModelExtent, Orientation, OrientationTarget, Polarity,
    Provenance, Rgb, SourceId, SourceInfo, Support, SurfaceKind, SurveyStation, Trace, TraceDip,
    TraceKind, TriSurface,
};
use crate::discretize::{Config, ProjectOptions};
use crate::geom::Aabb;
use crate::io::asc::Grid;
use crate::io::gocad::{write_gocad, GocadKind, GocadObject};

/// World position of the local origin (the south-west corner of the map
/// at sea level): UTM-like metres, so that every coordinate has 6–7
/// significant digits before the decimal point.
pub const ORIGIN: DVec3 = DVec3::new(350_000.0, 5_400_000.0, 0.0);

/// Size of the model box (m): 40 km east, 24 km north, 7 km high.
pub const SIZE: DVec3 = DVec3::new(40_000.0, 24_000.0, 7_000.0);

/// Default sampling step (m): a few thousand sites.
pub const DEFAULT_RESOLUTION: f64 = 1_000.0;

/// A coarse step for tests (m): a few hundred sites.
pub const SMALL_RESOLUTION: f64 = 4_000.0;

/// Bottom and top of the model box (local z, m).
const Z_BOTTOM: f64 = -6_000.0;
const Z_TOP: f64 = 1_000.0;
/// Depth of the precisely drawn part of the sections, and of the uncertain
/// extensions below it.
const Z_PRECISE: f64 = -4_000.0;
const Z_DEEP: f64 = -5_500.0;
/// Uncertainty of the deep contacts (m).
const DEEP_UNCERTAINTY: f64 = 400.0;

/// Centre of the arc (local map coordinates, m).
const CENTRE: DVec2 = DVec2::new(20_000.0, -30_000.0);

/// Names of the table rows, youngest rock unit first.
pub const AIR: &str = "Air";
/// The undetermined colour of fault sites.
pub const FAULT_ZONE: &str = "Fault zone";
/// Paleozoic granite stock intruding the migmatites.
pub const GRANITE: &str = "Paleozoic granite";
/// Ordovician overstep sequence (clastic sediments), the inner band.
pub const ORDOVICIAN: &str = "Ordovician overstep";
/// Saint-Malo–Guingamp unit (Brioverian migmatites).
pub const SAINT_MALO: &str = "Saint-Malo migmatites";
/// Lanvollon–Binic basic metavolcanics.
pub const LANVOLLON: &str = "Lanvollon-Binic metavolcanics";
/// Pentevrian orthogneiss, the outer band.
pub const PENTEVRIAN: &str = "Pentevrian orthogneiss";

/// The five rock units, youngest first: name, colour, density (kg/m³).
pub const UNITS: [(&str, [u8; 3], f64); 5] = [
    (GRANITE, [232, 150, 160], 2_620.0),
    (ORDOVICIAN, [160, 200, 130], 2_600.0),
    (SAINT_MALO, [200, 180, 220], 2_690.0),
    (LANVOLLON, [80, 140, 100], 2_850.0),
    (PENTEVRIAN, [220, 165, 95], 2_710.0),
];

/// The three band contacts, inner unit first: `(inner, outer, radius at
/// the surface)`. The inner unit is the hanging wall (contacts dip inward).
const CONTACTS: [(&str, &str, f64); 3] = [
    (ORDOVICIAN, SAINT_MALO, 35_000.0),
    (SAINT_MALO, LANVOLLON, 42_000.0),
    (LANVOLLON, PENTEVRIAN, 48_000.0),
];

/// Fault F1: azimuth from the centre (degrees), offset of contact 1 east
/// of it (m).
const F1_THETA: f64 = 80.0;
const F1_OFFSET: f64 = 1_500.0;
/// Fault F2: azimuth, offset of contact 0 west of it at the surface, tip
/// depth, and its extent across the contact (inward, outward).
const F2_THETA: f64 = 108.0;
const F2_OFFSET: f64 = -1_000.0;
const F2_TIP: f64 = -3_000.0;
const F2_REACH: (f64, f64) = (1_500.0, 3_000.0);

/// The granite stock: azimuth, radius of its centre, semi-axes along
/// strike and across (m).
const GRANITE_THETA: f64 = 100.0;
const GRANITE_RADIUS: f64 = 38_500.0;
const GRANITE_AXES: (f64, f64) = (2_200.0, 1_400.0);

/// Why the demo project could not be written.
#[derive(Debug, Error)]
pub enum DemoError {
    /// The resolution is not a usable step.
    #[error("demo resolution {value} m: must be a finite step between 100 m and 20 000 m (default {DEFAULT_RESOLUTION} m)")]
    Resolution {
        /// The value given.
        value: f64,
    },
    /// A file or folder could not be written.
    #[error("{path}: cannot write the demo project: {message}; check that the folder is writable")]
    Write {
        /// The file or folder.
        path: String,
        /// The system's message.
        message: String,
    },
}

fn check_resolution(resolution: f64) -> Result<(), DemoError> {
    if resolution.is_finite() && (100.0..=20_000.0).contains(&resolution) {
        Ok(())
    } else {
        Err(DemoError::Resolution { value: resolution })
    }
}

/// The demo data set at a sampling step of `resolution` metres.
///
/// # Panics
///
/// When `resolution` is not between 100 m and 20 km
/// ([`write_project`] reports it as an error instead).
///
/// ```
/// let a = terrane::demo::cadomian::data(4_000.0);
/// assert_eq!(a, terrane::demo::cadomian::data(4_000.0)); // deterministic
/// assert_eq!(a.counts().fault_surfaces, 2);
/// ```
pub fn data(resolution: f64) -> GeoData {
    if let Err(e) = check_resolution(resolution) {
        panic!("{e}");
    }
    build(resolution).data
}

/// The project-level discretisation options of the demo: the exterior
/// lattice two steps apart (sources carry their own step).
///
/// ```
/// let o = terrane::demo::cadomian::options(1_000.0);
/// assert_eq!(o.exterior_step, Some(2_000.0));
/// ```
pub fn options(resolution: f64) -> ProjectOptions {
    ProjectOptions {
        exterior_step: Some(2.0 * resolution),
        ..ProjectOptions::default()
    }
}

/// The discretisation configuration matching [`options`] (what
/// `terrane sites` uses on the written project).
///
/// ```
/// use terrane::demo::cadomian;
/// use terrane::discretize::Config;
/// assert_eq!(Config::from_options(&cadomian::options(500.0)), cadomian::config(500.0));
/// ```
pub fn config(resolution: f64) -> Config {
    Config::from_options(&options(resolution))
}

/// The model box in world coordinates.
pub fn extent() -> ModelExtent {
    ModelExtent {
        bounds: Aabb {
            min: ORIGIN + DVec3::new(0.0, 0.0, Z_BOTTOM),
            max: ORIGIN + DVec3::new(SIZE.x, SIZE.y, Z_TOP),
        },
        crs: Some(CRS.to_string()),
    }
}

const CRS: &str = "local UTM-like metres (synthetic)";

/// The formation table: `Air` (exterior), `Fault zone` (undetermined) and
/// the five units youngest first, with colours and densities.
///
/// ```
/// let t = terrane::demo::cadomian::formations();
/// let g = t.get(t.id("Paleozoic granite").unwrap()).unwrap();
/// assert_eq!(g.density, Some(2620.0));
/// ```
pub fn formations() -> FormationTable {
    let mut t = FormationTable::new();
    let mut rows: Vec<crate::data::Formation> = vec![
        crate::data::Formation::new(AIR)
            .with_kind(FormationKind::Exterior)
            .with_color(Rgb([200, 225, 255])),
        crate::data::Formation::new(FAULT_ZONE)
            .with_kind(FormationKind::Undetermined)
            .with_color(Rgb([60, 60, 60])),
    ];
    for (name, c, d) in UNITS {
        rows.push(
            crate::data::Formation::new(name)
                .with_color(Rgb(c))
                .with_density(d),
        );
    }
    for (i, f) in rows.into_iter().enumerate() {
        // Ages are list positions, as the project reader assigns them.
        t.insert(f.with_age(i as i64))
            .expect("distinct demo names and positive densities");
    }
    t
}

/// Writes the demo data set as a project folder in `dir` (created if
/// needed) and returns the path of its `project.toml`. Every file is
/// written to a temporary name and renamed into place.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("terrane-doc-demo-{}", std::process::id()));
/// let toml = terrane::demo::cadomian::write_project(&dir, 4_000.0).unwrap();
/// let p = terrane::io::read_project(&toml).unwrap();
/// assert_eq!(p.data.counts(), terrane::demo::cadomian::data(4_000.0).counts());
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_project(dir: &Path, resolution: f64) -> Result<PathBuf, DemoError> {
    check_resolution(resolution)?;
    let b = build(resolution);
    let err = |p: &Path, e: std::io::Error| DemoError::Write {
        path: p.display().to_string(),
        message: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(|e| err(dir, e))?;
    // Section files that hold no object are not written (no source names them).
    let files = b.files.iter().filter(|(_, t)| !t.is_empty());
    for (rel, text) in files.chain(std::iter::once(&b.project)) {
        let path = dir.join(rel);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(|e| err(parent, e))?;
        }
        write_atomic(&path, text).map_err(|e| err(&path, e))?;
    }
    Ok(dir.join(PROJECT_FILE))
}

const PROJECT_FILE: &str = "project.toml";

fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    crate::atomic::write_bytes(path, text.as_bytes())
}

/// The analytic geology every observation is drawn from, in world
/// coordinates.
///
/// ```
/// use terrane::demo::cadomian::{Geology, ORIGIN, SAINT_MALO};
/// use glam::DVec3;
/// let g = Geology::new(1_000.0);
/// // 38 km from the arc's centre, 1 km down: the migmatites.
/// let p = ORIGIN + DVec3::new(20_000.0, 8_000.0, -1_000.0);
/// assert_eq!(g.unit_at(p), Some(SAINT_MALO));
/// assert_eq!(g.unit_at(p + DVec3::new(0.0, 0.0, 3_000.0)), None); // air
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Geology {
    dem: Grid,
}

impl Geology {
    /// The geology with its DEM sampled for a step of `resolution` (nodes
    /// two steps apart, at least 3 × 3; the step is clamped to 100 m–20 km,
    /// and a non-finite one is taken as [`DEFAULT_RESOLUTION`]).
    pub fn new(resolution: f64) -> Geology {
        let resolution = if resolution.is_finite() {
            resolution.clamp(100.0, 20_000.0)
        } else {
            DEFAULT_RESOLUTION
        };
        let n = |size: f64| ((size / (2.0 * resolution)).ceil() as usize).max(2) + 1;
        let (nx, ny) = (n(SIZE.x), n(SIZE.y));
        let spacing = [SIZE.x / (nx - 1) as f64, SIZE.y / (ny - 1) as f64];
        let mut values = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = (i as f64 * spacing[0], j as f64 * spacing[1]);
                values.push(Some(round_to(relief(x, y), 0.1)));
            }
        }
        Geology {
            dem: Grid {
                ncols: nx,
                nrows: ny,
                origin: [ORIGIN.x, ORIGIN.y],
                spacing,
                values,
            },
        }
    }

    /// The DEM as a grid (world coordinates).
    pub fn dem(&self) -> &Grid {
        &self.dem
    }

    /// Elevation of the topography at world (x, y): linear on the DEM's
    /// triangles (the ones [`Grid::triangulate`] makes), clamped to the grid.
    pub fn elevation(&self, x: f64, y: f64) -> f64 {
        let g = &self.dem;
        let fx = ((x - g.origin[0]) / g.spacing[0]).clamp(0.0, (g.ncols - 1) as f64);
        let fy = ((y - g.origin[1]) / g.spacing[1]).clamp(0.0, (g.nrows - 1) as f64);
        let i = (fx.floor() as usize).min(g.ncols - 2);
        let j = (fy.floor() as usize).min(g.nrows - 2);
        let (u, v) = (fx - i as f64, fy - j as f64);
        let z = |i: usize, j: usize| g.values[j * g.ncols + i].expect("no NODATA in the demo");
        let (sw, se, ne, nw) = (z(i, j), z(i + 1, j), z(i + 1, j + 1), z(i, j + 1));
        // Triangles SW–SE–NE and SW–NE–NW, as Grid::triangulate cuts a cell.
        if u >= v {
            sw + u * (se - sw) + v * (ne - se)
        } else {
            sw + u * (ne - nw) + v * (nw - sw)
        }
    }

    /// The rock unit at a world position, `None` above the topography.
    pub fn unit_at(&self, p: DVec3) -> Option<&'static str> {
        if p.z > self.elevation(p.x, p.y) {
            return None;
        }
        let q = p - ORIGIN;
        if in_granite(q) {
            return Some(GRANITE);
        }
        let (r, theta) = polar(q.truncate());
        for (k, (inner, _, _)) in CONTACTS.iter().enumerate() {
            if r < contact_radius(k, theta, q.z) {
                return Some(inner);
            }
        }
        Some(PENTEVRIAN)
    }

    /// The formation id of [`Geology::unit_at`] in `table` (the exterior
    /// row above the topography).
    pub fn formation_at(&self, table: &FormationTable, p: DVec3) -> Option<FormationId> {
        match self.unit_at(p) {
            Some(name) => table.id(name),
            None => table.exterior(),
        }
    }

    /// A point on the topography: `xy(z)` gives the map position of a
    /// curve point at elevation z (contacts dip, so it moves with z); the
    /// fixed point converges fast because relief slopes are gentle.
    fn drape(&self, xy: impl Fn(f64) -> DVec2) -> DVec3 {
        let mut z = 0.0;
        for _ in 0..12 {
            let p = xy(z);
            z = self.elevation(ORIGIN.x + p.x, ORIGIN.y + p.y);
        }
        xy(z).extend(z)
    }

    fn local_elevation(&self, p: DVec2) -> f64 {
        self.elevation(ORIGIN.x + p.x, ORIGIN.y + p.y)
    }
}

/// The gently undulating relief (local m): 100–400 m, lower toward the
/// northern coast.
fn relief(x: f64, y: f64) -> f64 {
    let tau = 2.0 * PI;
    220.0
        + 70.0 * (tau * x / 23_000.0).sin() * (tau * y / 17_000.0).cos()
        + 30.0 * (tau * (x + y) / 11_000.0).sin()
        + 80.0 * (1.0 - y / SIZE.y)
}

fn round_to(v: f64, q: f64) -> f64 {
    (v / q).round() * q
}

/// Radius and azimuth (radians, counter-clockwise from east) about the arc
/// centre.
fn polar(p: DVec2) -> (f64, f64) {
    let d = p - CENTRE;
    (d.length(), d.y.atan2(d.x))
}

fn radial(theta: f64) -> DVec2 {
    DVec2::new(theta.cos(), theta.sin())
}

/// Cotangent of the dip of contact `k` at depth `d` below sea level: 62°,
/// 60°, 58° at the surface, flattening linearly in cotangent to 35° at 6 km.
fn cot_dip(k: usize, d: f64) -> f64 {
    let c0 = 1.0 / (62.0 - 2.0 * k as f64).to_radians().tan();
    let c1 = 1.0 / 35f64.to_radians().tan();
    c0 + (c1 - c0) * d / 6_000.0
}

/// Horizontal inward shift of contact `k` at elevation z (the integral of
/// the cotangent of its dip over depth).
fn inward(k: usize, z: f64) -> f64 {
    let d = -z;
    let c0 = cot_dip(k, 0.0);
    let c1 = cot_dip(k, 6_000.0);
    c0 * d + (c1 - c0) * d * d / 12_000.0
}

/// Radius of contact `k` at azimuth θ and elevation z before faulting.
fn unfaulted_radius(k: usize, theta: f64, z: f64) -> f64 {
    CONTACTS[k].2 + 500.0 * (4.0 * theta + k as f64).sin() - inward(k, z)
}

/// Radius of contact `k` with the fault offsets: F1 moves contact 1
/// outward east of it; F2 moves contact 0 inward west of it, tapering to
/// nothing at its tip depth.
fn contact_radius(k: usize, theta: f64, z: f64) -> f64 {
    let mut r = unfaulted_radius(k, theta, z);
    if k == 1 && theta < F1_THETA.to_radians() {
        r += F1_OFFSET;
    }
    if k == 0 && theta > F2_THETA.to_radians() {
        r += F2_OFFSET * ((z - F2_TIP) / -F2_TIP).clamp(0.0, 1.0);
    }
    r
}

/// Centre and semi-axes of the granite's horizontal section at z: the
/// stock follows the dip of the migmatite band and widens with depth.
fn granite_section(z: f64) -> (DVec2, f64, f64) {
    let t = GRANITE_THETA.to_radians();
    let shift = 0.5 * (inward(0, z) + inward(1, z));
    let grow = 1.0 + 0.15 * (-z / 6_000.0).max(0.0);
    (
        CENTRE + radial(t) * (GRANITE_RADIUS - shift),
        GRANITE_AXES.0 * grow,
        GRANITE_AXES.1 * grow,
    )
}

fn in_granite(q: DVec3) -> bool {
    let (c, a, b) = granite_section(q.z);
    let t = GRANITE_THETA.to_radians();
    let (u, s) = (radial(t), DVec2::new(-t.sin(), t.cos()));
    let d = q.truncate() - c;
    (d.dot(s) / a).powi(2) + (d.dot(u) / b).powi(2) <= 1.0
}

/// True when a local map point is inside the box, `inset` from its sides.
fn in_box(p: DVec2, inset: f64) -> bool {
    p.x >= inset && p.x <= SIZE.x - inset && p.y >= inset && p.y <= SIZE.y - inset
}

/// Azimuth (degrees clockwise from north, [0, 360)) of a map direction.
fn azimuth(d: DVec2) -> f64 {
    let a = d.x.atan2(d.y).to_degrees();
    if a < 0.0 {
        a + 360.0
    } else {
        a
    }
}

/// A section: name, end points (local map), azimuth θ (radians).
struct Section {
    start: DVec2,
    end: DVec2,
    theta: f64,
}

/// Nine sections radial to the arc, 6° apart (65°–113°: the box's
/// corners leave too short a radial line further out; the faults at 80° and
/// 108° fall between sections), from the outer (northern)
/// edge of the box inward, 500 m inside it.
fn sections() -> Vec<Section> {
    (0..9)
        .map(|i| {
            let theta = (65.0 + 6.0 * i as f64).to_radians();
            let u = radial(theta);
            let inside: Vec<f64> = (0..=3_500)
                .map(|s| 25_000.0 + 10.0 * s as f64)
                .filter(|&r| in_box(CENTRE + u * r, 500.0))
                .collect();
            let (r_in, r_out) = (inside[0], inside[inside.len() - 1]);
            Section {
                start: round2(CENTRE + u * r_out),
                end: round2(CENTRE + u * r_in),
                theta,
            }
        })
        .collect()
}

/// One of the demo's nine vertical sections: the map end points of its
/// trace (world coordinates, outer end first), exactly the `start` and
/// `end` of the [`Support::Section`] of every trace drawn on it.
///
/// ```
/// use terrane::data::Support;
/// use terrane::demo::cadomian;
/// let lines = cadomian::section_lines();
/// assert_eq!(lines.len(), 9);
/// let data = cadomian::data(cadomian::SMALL_RESOLUTION);
/// let on_first = data.traces.iter().filter(|t| lines[0].holds(&t.support)).count();
/// assert!(on_first > 0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionLine {
    /// Outer (northern) end, world map coordinates.
    pub start: DVec2,
    /// Inner end.
    pub end: DVec2,
}

impl SectionLine {
    /// Is `support` this section?
    pub fn holds(&self, support: &Support) -> bool {
        matches!(support, Support::Section { start, end } if *start == self.start && *end == self.end)
    }
}

/// The nine radial sections (section 1 first), as the traces carry them.
pub fn section_lines() -> Vec<SectionLine> {
    sections()
        .iter()
        .map(|s| SectionLine {
            start: s.start + ORIGIN.truncate(),
            end: s.end + ORIGIN.truncate(),
        })
        .collect()
}

fn round2(p: DVec2) -> DVec2 {
    DVec2::new(round_to(p.x, 0.1), round_to(p.y, 0.1))
}

fn round3(p: DVec3) -> DVec3 {
    DVec3::new(
        round_to(p.x, 0.01),
        round_to(p.y, 0.01),
        round_to(p.z, 0.01),
    )
}

/// What a polyline is drawn on, for the "above on the left" rule.
#[derive(Clone, Copy)]
enum Drawn {
    Map,
    Section { toward_viewer: DVec3 },
}

/// The data set with the files it is written as.
struct Built {
    data: GeoData,
    files: Vec<(String, String)>,
    project: (String, String),
}

/// The radial extent `(inner, outer)` of a fault surface at elevation z.
type Reach = Box<dyn Fn(f64) -> (f64, f64)>;

/// One `[[sources]]` entry as TOML lines (without the header).
struct SourceToml {
    comment: String,
    lines: Vec<String>,
}

/// Collects objects per GOCAD file, with the line each object starts at
/// (what the reader puts in provenance).
#[derive(Default)]
struct GocadFile {
    text: String,
    lines: u64,
}

impl GocadFile {
    fn push(&mut self, o: &GocadObject) -> u64 {
        let start = self.lines + 1;
        let t = write_gocad(std::slice::from_ref(o));
        self.lines += t.lines().count() as u64;
        self.text.push_str(&t);
        start
    }
}

struct Builder {
    res: f64,
    geo: Geology,
    table: FormationTable,
    data: GeoData,
    sources: Vec<SourceToml>,
    map: GocadFile,
    section_files: Vec<GocadFile>,
    faults_pl: GocadFile,
    faults_ts: GocadFile,
}

fn q(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

fn f(v: f64) -> String {
    // `{:?}` keeps a decimal point (TOML floats) and every digit.
    format!("{v:?}")
}

impl Builder {
    fn new(res: f64) -> Builder {
        let table = formations();
        Builder {
            res,
            geo: Geology::new(res),
            data: GeoData {
                formations: table.clone(),
                extent: Some(extent()),
                ..GeoData::default()
            },
            table,
            sources: Vec::new(),
            map: GocadFile::default(),
            section_files: (0..9).map(|_| GocadFile::default()).collect(),
            faults_pl: GocadFile::default(),
            faults_ts: GocadFile::default(),
        }
    }

    fn id(&self, name: &str) -> FormationId {
        self.table.id(name).expect("a demo unit")
    }

    /// Registers a source: its `SourceInfo`, and the TOML describing it.
    fn source(
        &mut self,
        format: &str,
        path: &str,
        uncertainty: f64,
        comment: String,
        extra: Vec<String>,
    ) -> SourceId {
        let id = SourceId(self.data.sources.len() as u32);
        self.data.sources.push(SourceInfo {
            path: path.to_string(),
            format: format.to_string(),
            step: Some(self.res),
            uncertainty,
            delta: None,
            adaptive: None,
            k: None,
        });
        let mut lines = vec![format!("format = {}", q(format))];
        if format != "drillholes" {
            lines.push(format!("path = {}", q(path)));
        }
        lines.extend(extra);
        lines.push(format!("step = {}", f(self.res)));
        if uncertainty > 0.0 {
            lines.push(format!("uncertainty = {}", f(uncertainty)));
        }
        self.sources.push(SourceToml { comment, lines });
        id
    }

    /// Orients a polyline (local coordinates) so that `above` is on its
    /// left, by probing the geology beside its middle segment.
    fn orient(&self, mut line: Vec<DVec3>, above: &str, drawn: Drawn) -> Vec<DVec3> {
        let s = (line.len() - 1) / 2;
        let (a, b) = (line[s], line[s + 1]);
        let d = b - a;
        let left = match drawn {
            Drawn::Map => DVec3::Z.cross(DVec3::new(d.x, d.y, 0.0)).normalize(),
            Drawn::Section { toward_viewer: k } => k.cross(d - k * d.dot(k)).normalize(),
        };
        let mut probe = (a + b) * 0.5 + left * 40.0;
        if let Drawn::Map = drawn {
            probe.z = self.geo.local_elevation(probe.truncate()) - 1.0;
        }
        if self.geo.unit_at(ORIGIN + probe) != Some(above) {
            line.reverse();
        }
        line
    }

    /// A trace object: written to a GOCAD file (dips as vertex properties)
    /// and pushed to the data with a source of its own.
    #[allow(clippy::too_many_arguments)]
    fn trace(
        &mut self,
        file: Option<usize>,
        name: String,
        contact: Option<(&'static str, &'static str)>,
        section: Option<&Section>,
        lines: Vec<Vec<DVec3>>,
        dips: Option<Vec<Vec<TraceDip>>>,
        uncertainty: f64,
        comment: String,
    ) {
        let lines: Vec<Vec<DVec3>> = lines
            .into_iter()
            .map(|l| l.into_iter().map(|p| round3(ORIGIN + p)).collect())
            .collect();
        let mut o = GocadObject::new(GocadKind::PLine, name.clone());
        if dips.is_some() {
            o.properties = vec!["dip".into(), "dip_direction".into()];
        }
        for (k, l) in lines.iter().enumerate() {
            let mut chain = Vec::new();
            for (i, p) in l.iter().enumerate() {
                chain.push(o.vertices.len() as u32);
                o.vertices.push(*p);
                if let Some(d) = &dips {
                    let d = d[k][i];
                    o.vertex_properties.push(vec![d.dip, d.dip_direction]);
                }
            }
            o.polylines.push(chain);
        }
        let (gfile, path) = match (file, contact) {
            (Some(s), _) => (
                &mut self.section_files[s],
                format!("sections/section_{}.pl", s + 1),
            ),
            (None, Some(_)) => (&mut self.map, "map/contacts.pl".to_string()),
            (None, None) => (&mut self.faults_pl, "map/faults.pl".to_string()),
        };
        let line = gfile.push(&o);
        let mut extra = vec![format!("objects = [{}]", q(&name))];
        let kind = match contact {
            Some((a, b)) => {
                extra.push("role = \"contact-trace\"".into());
                extra.push(format!("above = {}", q(a)));
                extra.push(format!("below = {}", q(b)));
                TraceKind::Contact(Contact::new(self.id(a), self.id(b)).expect("distinct units"))
            }
            None => {
                extra.push("role = \"fault-trace\"".into());
                TraceKind::Fault
            }
        };
        let support = match section {
            Some(s) => {
                let (a, b) = (s.start + ORIGIN.truncate(), s.end + ORIGIN.truncate());
                extra.push("support = \"section\"".into());
                extra.push(format!(
                    "section = [[{}, {}], [{}, {}]]",
                    f(a.x),
                    f(a.y),
                    f(b.x),
                    f(b.y)
                ));
                Support::Section { start: a, end: b }
            }
            None => {
                // Vertices already lie on the DEM: no second draping.
                extra.push("support = \"map\"".into());
                extra.push("drape = false".into());
                Support::Map
            }
        };
        let src = self.source("gocad", &path, uncertainty, comment, extra);
        let dips = match dips {
            Some(d) => d
                .into_iter()
                .map(|l| l.into_iter().map(Some).collect())
                .collect(),
            None => lines.iter().map(|l| vec![None; l.len()]).collect(),
        };
        self.data.traces.push(Trace {
            name: name.clone(),
            kind,
            support,
            polylines: lines,
            dips,
            uncertainty,
            provenance: Provenance {
                source: Some(src),
                ..Provenance::object(path, name, line)
            },
        });
    }

    fn topography(&mut self) {
        let path = "dem.asc";
        let src = self.source(
            "asc",
            path,
            0.0,
            "The topography: an ESRI ASCII grid, triangulated (no decimation)".into(),
            vec!["role = \"topography\"".into()],
        );
        let mesh = self
            .geo
            .dem
            .triangulate()
            .expect("a grid of at least 3 × 3");
        self.data.surfaces.push(InterpretedSurface {
            name: "dem".into(),
            kind: SurfaceKind::Topography,
            mesh,
            provenance: Provenance {
                file: path.into(),
                line: None,
                object: Some("dem".into()),
                source: Some(src),
            },
        });
    }

    /// Map traces of the three band contacts, each split where a fault
    /// offsets it, and of the granite outcrop.
    fn map_contacts(&mut self) {
        for (k, &(inner, outer, r0)) in CONTACTS.iter().enumerate() {
            let gap = 150.0 / r0;
            let cut = match k {
                1 => Some(F1_THETA.to_radians()),
                0 => Some(F2_THETA.to_radians()),
                _ => None,
            };
            let (lo, hi) = (50f64.to_radians(), 130f64.to_radians());
            let spans = match cut {
                Some(c) => vec![(lo, c - gap), (c + gap, hi)],
                None => vec![(lo, hi)],
            };
            let mut lines = Vec::new();
            for (a, b) in spans {
                let n = (((b - a) * r0 / self.res).ceil() as usize).max(1);
                let mut run: Vec<DVec3> = Vec::new();
                for i in 0..=n {
                    let t = a + (b - a) * i as f64 / n as f64;
                    let p = self
                        .geo
                        .drape(|z| CENTRE + radial(t) * contact_radius(k, t, z));
                    if in_box(p.truncate(), 200.0) {
                        run.push(p);
                    } else if run.len() >= 2 {
                        lines.push(std::mem::take(&mut run));
                    } else {
                        run.clear();
                    }
                }
                if run.len() >= 2 {
                    lines.push(run);
                }
            }
            let lines = lines
                .into_iter()
                .map(|l| self.orient(l, inner, Drawn::Map))
                .collect();
            self.trace(
                None,
                format!("map_contact_{}", k + 1),
                Some((inner, outer)),
                None,
                lines,
                None,
                0.0,
                format!("Map contact: {inner} (inner, hanging wall) | {outer}"),
            );
        }
        // The granite outcrop: a closed trace.
        let tg = GRANITE_THETA.to_radians();
        let (u, s) = (radial(tg), DVec2::new(-tg.sin(), tg.cos()));
        let (_, a, b) = granite_section(0.0);
        let perimeter = PI * (3.0 * (a + b) - ((3.0 * a + b) * (a + 3.0 * b)).sqrt());
        // The ends of the long axis curve tightly (radius b²/a ≈ 900 m):
        // vertices four per step, so that pairs at ±δ stay on their side.
        let n = ((4.0 * perimeter / self.res).ceil() as usize).max(36);
        let mut ring: Vec<DVec3> = (0..n)
            .map(|i| {
                let phi = 2.0 * PI * i as f64 / n as f64;
                self.geo.drape(|z| {
                    let (c, a, b) = granite_section(z);
                    c + s * (a * phi.cos()) + u * (b * phi.sin())
                })
            })
            .collect();
        ring.push(ring[0]);
        let ring = self.orient(ring, GRANITE, Drawn::Map);
        self.trace(
            None,
            "map_granite".into(),
            Some((GRANITE, SAINT_MALO)),
            None,
            vec![ring],
            None,
            0.0,
            "Map contact: the granite outcrop, a closed trace".into(),
        );
    }

    /// Contact traces of the nine sections.
    fn sections(&mut self) {
        for (si, sec) in sections().iter().enumerate() {
            let u = radial(sec.theta);
            let (r_out, r_in) = ((sec.start - CENTRE).length(), (sec.end - CENTRE).length());
            let dir = (sec.end - sec.start).normalize().extend(0.0);
            let drawn = Drawn::Section {
                toward_viewer: dir.cross(DVec3::Z),
            };
            let dip_direction = round_to(azimuth(-u), 1.0) % 360.0;
            let res = self.res;
            for (k, &(inner, outer, _)) in CONTACTS.iter().enumerate() {
                let top = self
                    .geo
                    .drape(|z| CENTRE + u * contact_radius(k, sec.theta, z));
                let at = |z: f64| (CENTRE + u * contact_radius(k, sec.theta, z)).extend(z);
                let inside = |p: DVec3| {
                    let r = (p.truncate() - CENTRE).length();
                    r >= r_in && r <= r_out
                };
                let column = |from: f64, to: f64| -> Vec<f64> {
                    let n = (((from - to) / res).ceil() as usize).max(1);
                    (0..=n)
                        .map(|i| from + (to - from) * i as f64 / n as f64)
                        .collect()
                };
                let shallow: Vec<DVec3> = std::iter::once(top)
                    .chain(column(top.z, Z_PRECISE).into_iter().skip(1).map(at))
                    .take_while(|p| inside(*p))
                    .collect();
                if shallow.len() < 2 {
                    continue;
                }
                let dips: Vec<TraceDip> = shallow
                    .iter()
                    .map(|p| TraceDip {
                        dip: round_to((1.0 / cot_dip(k, -p.z)).atan().to_degrees(), 1.0),
                        dip_direction,
                    })
                    .collect();
                let line = self.orient(shallow, inner, drawn);
                // `orient` may reverse the line: keep dips parallel (they
                // vary with depth only, so reverse them alike).
                let dips = if line[0].z < line[line.len() - 1].z {
                    dips.into_iter().rev().collect()
                } else {
                    dips
                };
                self.trace(
                    Some(si),
                    format!("s{}_contact_{}", si + 1, k + 1),
                    Some((inner, outer)),
                    Some(sec),
                    vec![line],
                    Some(vec![dips]),
                    0.0,
                    format!(
                        "Section {}: {inner} | {outer}, with dips, surface to {} m",
                        si + 1,
                        Z_PRECISE
                    ),
                );
                // A few uncertain contacts at depth (sections 2, 4, 6, 8).
                if si % 2 == 1 && k >= 1 {
                    let deep: Vec<DVec3> = column(Z_PRECISE, Z_DEEP)
                        .into_iter()
                        .map(at)
                        .take_while(|p| inside(*p))
                        .collect();
                    if deep.len() >= 2 {
                        let line = self.orient(deep, inner, drawn);
                        self.trace(
                            Some(si),
                            format!("s{}_contact_{}_deep", si + 1, k + 1),
                            Some((inner, outer)),
                            Some(sec),
                            vec![line],
                            None,
                            DEEP_UNCERTAINTY,
                            format!(
                                "Section {}: {inner} | {outer} below {} m, uncertain",
                                si + 1,
                                Z_PRECISE
                            ),
                        );
                    }
                }
            }
            self.granite_walls(si, sec, drawn);
        }
    }

    /// The granite's walls where a section cuts the stock.
    fn granite_walls(&mut self, si: usize, sec: &Section, drawn: Drawn) {
        let u = radial(sec.theta);
        let tg = GRANITE_THETA.to_radians();
        let (ug, sg) = (radial(tg), DVec2::new(-tg.sin(), tg.cos()));
        // Radii where the section line meets the stock's ellipse at z.
        let roots = |z: f64| -> Option<[f64; 2]> {
            let (c, a, b) = granite_section(z);
            let w = CENTRE - c;
            let (ws, wu, us, uu) = (w.dot(sg) / a, w.dot(ug) / b, u.dot(sg) / a, u.dot(ug) / b);
            let qa = us * us + uu * uu;
            let qb = 2.0 * (ws * us + wu * uu);
            let qc = ws * ws + wu * wu - 1.0;
            let disc = qb * qb - 4.0 * qa * qc;
            (disc > 0.0).then(|| {
                let s = disc.sqrt();
                [(-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa)]
            })
        };
        if roots(0.0).is_none() {
            return;
        }
        let mut walls = Vec::new();
        for side in 0..2 {
            let top = self.geo.drape(|z| {
                let r = roots(z).or(roots(0.0)).expect("cut at the surface")[side];
                CENTRE + u * r
            });
            let n = (((top.z - Z_PRECISE) / self.res).ceil() as usize).max(1);
            let mut wall = vec![top];
            for i in 1..=n {
                let z = top.z + (Z_PRECISE - top.z) * i as f64 / n as f64;
                match roots(z) {
                    Some(r) => wall.push((CENTRE + u * r[side]).extend(z)),
                    None => break,
                }
            }
            if wall.len() >= 2 {
                walls.push(self.orient(wall, GRANITE, drawn));
            }
        }
        if walls.is_empty() {
            return;
        }
        self.trace(
            Some(si),
            format!("s{}_granite", si + 1),
            Some((GRANITE, SAINT_MALO)),
            Some(sec),
            walls,
            None,
            0.0,
            format!("Section {}: the walls of the granite stock", si + 1),
        );
    }

    /// The two faults: a fault surface each (one TSurf file) and a map
    /// trace each.
    fn faults(&mut self) {
        let f1 = F1_THETA.to_radians();
        let f2 = F2_THETA.to_radians();
        let specs: [(&str, f64, f64, Reach); 2] = [
            (
                "F1",
                f1,
                Z_BOTTOM + 200.0,
                Box::new(move |z| (unfaulted_radius(0, f1, z), unfaulted_radius(2, f1, z))),
            ),
            (
                "F2",
                f2,
                F2_TIP,
                Box::new(move |z| {
                    let r = unfaulted_radius(0, f2, z);
                    (r - F2_REACH.0, r + F2_REACH.1)
                }),
            ),
        ];
        let mut traces = Vec::new();
        let mut objects = Vec::new();
        for (name, theta, z_bottom, reach) in &specs {
            let u = radial(*theta);
            // Both faults stay 200 m inside the box's southern side, which
            // the inward-dipping contacts approach at depth.
            let r_box = (200.0 - CENTRE.y) / theta.sin();
            let point = |s: f64, z: f64| {
                let (a, b) = reach(z);
                let a = a.max(r_box);
                CENTRE + u * (a + s * (b - a))
            };
            let (a, b) = reach(0.0);
            let ni = (((b - a) / self.res).ceil() as usize).max(1) + 1;
            let nj = (((-z_bottom) / self.res).ceil() as usize).max(1) + 1;
            let mut mesh = TriSurface::default();
            let mut top_row = Vec::new();
            for i in 0..ni {
                let s = i as f64 / (ni - 1) as f64;
                let top = self.geo.drape(|z| point(s, z));
                top_row.push(top);
                for j in 0..nj {
                    let t = j as f64 / (nj - 1) as f64;
                    let z = z_bottom + t * (top.z - z_bottom);
                    let p = if j + 1 == nj {
                        top
                    } else {
                        point(s, z).extend(z)
                    };
                    mesh.vertices.push(round3(ORIGIN + p));
                }
            }
            for i in 0..ni - 1 {
                for j in 0..nj - 1 {
                    let v = |i: usize, j: usize| (i * nj + j) as u32;
                    mesh.triangles.push([v(i, j), v(i + 1, j), v(i + 1, j + 1)]);
                    mesh.triangles.push([v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
                }
            }
            let mut o = GocadObject::new(GocadKind::TSurf, *name);
            o.geological_type = Some("fault".into());
            o.vertices = mesh.vertices.clone();
            o.triangles = mesh.triangles.clone();
            let line = self.faults_ts.push(&o);
            objects.push((name.to_string(), mesh, line));
            traces.push((name.to_string(), top_row));
        }
        let path = "faults.ts";
        let src = self.source(
            "gocad",
            path,
            0.0,
            "Fault surfaces: F1 cuts the migmatites and the metavolcanics from contact to contact; F2 dies out inside the units and at 3 km depth".into(),
            vec!["role = \"fault\"".into()],
        );
        for (name, mesh, line) in objects {
            self.data.surfaces.push(InterpretedSurface {
                name: name.clone(),
                kind: SurfaceKind::Fault,
                mesh,
                provenance: Provenance {
                    source: Some(src),
                    ..Provenance::object(path, name, line)
                },
            });
        }
        for (name, row) in traces {
            self.trace(
                None,
                format!("{name}_trace"),
                None,
                None,
                vec![row],
                None,
                0.0,
                format!("Map trace of fault {name}"),
            );
        }
    }

    /// Two drill holes: `SB-1` vertical across the migmatite/metavolcanic
    /// contact, `SB-2` inclined and curving out of the granite.
    fn drill_holes(&mut self) -> [(String, String); 3] {
        let holes = [
            ("SB-1", 86.0, 41_800.0, vec![], 1_500.0),
            (
                "SB-2",
                101.0,
                39_500.0,
                vec![(0.0, 349.0, -55.0), (1_500.0, 352.0, -50.0)],
                1_500.0,
            ),
        ];
        let (mut collars, mut surveys, mut intervals) = (
            String::from("hole_id,x,y,z\n"),
            String::from("hole_id,depth,azimuth,dip\n"),
            String::from("hole_id,from,to,formation\n"),
        );
        let (cfile, sfile, ifile) = (
            "drillholes/collars.csv",
            "drillholes/surveys.csv",
            "drillholes/intervals.csv",
        );
        let src = self.source(
            "drillholes",
            cfile,
            0.0,
            "Drill holes: collars, surveys (minimum curvature), lithology logs".into(),
            vec![
                format!("collars = {}", q(cfile)),
                format!("surveys = {}", q(sfile)),
                format!("intervals = {}", q(ifile)),
            ],
        );
        let (mut cl, mut il) = (1u64, 1u64);
        for (id, theta, r, survey, td) in holes {
            let t = f64::to_radians(theta);
            let xy = CENTRE + radial(t) * r;
            let xy = round2(xy + ORIGIN.truncate()) - ORIGIN.truncate();
            let collar = ORIGIN + xy.extend(round_to(self.geo.local_elevation(xy), 0.01));
            cl += 1;
            let _ = writeln!(collars, "{id},{},{},{}", collar.x, collar.y, collar.z);
            let survey: Vec<SurveyStation> = survey
                .into_iter()
                .map(|(depth, azimuth, dip)| SurveyStation {
                    depth,
                    azimuth,
                    dip,
                })
                .collect();
            for s in &survey {
                let _ = writeln!(surveys, "{id},{},{},{}", s.depth, s.azimuth, s.dip);
            }
            let mut hole = DrillHole {
                id: id.to_string(),
                collar,
                survey,
                intervals: Vec::new(),
                provenance: Provenance {
                    object: Some(id.to_string()),
                    source: Some(src),
                    ..Provenance::line(cfile, cl)
                },
            };
            // Log: walk down the hole, bisect each change of unit to 1 cm.
            let unit = |h: &DrillHole, md: f64| self.geo.unit_at(h.position_at(md));
            let mut runs: Vec<(f64, &'static str)> = Vec::new();
            let mut md = 0.5;
            let mut current = unit(&hole, md).expect("collar below the DEM");
            runs.push((0.0, current));
            while md < td {
                let next = (md + 1.0).min(td);
                let u = unit(&hole, next).expect("hole below the DEM");
                if u != current {
                    let (mut lo, mut hi) = (md, next);
                    while hi - lo > 0.005 {
                        let mid = 0.5 * (lo + hi);
                        if unit(&hole, mid) == Some(current) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    runs.push((round_to(0.5 * (lo + hi), 0.01), u));
                    current = u;
                }
                md = next;
            }
            for (k, &(from, name)) in runs.iter().enumerate() {
                let to = runs.get(k + 1).map(|r| r.0).unwrap_or(td);
                il += 1;
                let _ = writeln!(intervals, "{id},{from},{to},{name}");
                hole.intervals.push(Interval {
                    from,
                    to,
                    formation: self.id(name),
                    provenance: Provenance {
                        object: Some(id.to_string()),
                        source: Some(src),
                        ..Provenance::line(ifile, il)
                    },
                });
            }
            self.data.drill_holes.push(hole);
        }
        [
            (cfile.to_string(), collars),
            (sfile.to_string(), surveys),
            (ifile.to_string(), intervals),
        ]
    }

    /// Field measurements of foliation in the four band units (GemPy CSV).
    fn orientations(&mut self) -> (String, String) {
        let path = "orientations.csv";
        let src = self.source(
            "gempy",
            path,
            0.0,
            "Field measurements of foliation (GemPy orientations)".into(),
            vec![],
        );
        let mut text = String::from("X,Y,Z,azimuth,dip,polarity,formation\n");
        let mut line = 1u64;
        // (unit, contact whose dip it shares, radial offset from it).
        let bands: [(&str, usize, f64); 4] = [
            (ORDOVICIAN, 0, -1_500.0),
            (SAINT_MALO, 1, -2_000.0),
            (LANVOLLON, 2, -2_500.0),
            (PENTEVRIAN, 2, 2_500.0),
        ];
        for (unit, k, offset) in bands {
            for theta in [65.0, 78.0, 92.0, 106.0, 118.0] {
                let t = f64::to_radians(theta);
                let xy = CENTRE + radial(t) * (contact_radius(k, t, 200.0) + offset);
                if !in_box(xy, 500.0) {
                    continue;
                }
                let p = round3(ORIGIN + xy.extend(self.geo.local_elevation(xy)));
                let dip = round_to((1.0 / cot_dip(k, 0.0)).atan().to_degrees(), 1.0);
                let az = round_to(azimuth(-radial(t)), 1.0) % 360.0;
                line += 1;
                let _ = writeln!(text, "{},{},{},{az},{dip},1,{unit}", p.x, p.y, p.z);
                self.data.orientations.push(Orientation {
                    position: p,
                    attitude: Attitude::from_dip_direction(dip, az, Polarity::Normal)
                        .expect("dip and azimuth in range"),
                    target: OrientationTarget::Formation(self.id(unit)),
                    provenance: Provenance {
                        source: Some(src),
                        ..Provenance::line(path, line)
                    },
                });
            }
        }
        (path.to_string(), text)
    }

    fn dem_text(&self) -> String {
        let g = &self.geo.dem;
        let mut t = format!(
            "ncols {}\nnrows {}\nxllcenter {}\nyllcenter {}\n",
            g.ncols, g.nrows, g.origin[0], g.origin[1]
        );
        if g.spacing[0] == g.spacing[1] {
            let _ = writeln!(t, "cellsize {}", g.spacing[0]);
        } else {
            let _ = writeln!(t, "dx {}\ndy {}", g.spacing[0], g.spacing[1]);
        }
        t.push_str("NODATA_value -9999\n");
        for j in (0..g.nrows).rev() {
            let row: Vec<String> = (0..g.ncols)
                .map(|i| g.values[j * g.ncols + i].expect("no NODATA").to_string())
                .collect();
            t.push_str(&row.join(" "));
            t.push('\n');
        }
        t
    }

    fn project_text(&self) -> String {
        let mut t = String::new();
        let _ = writeln!(
            t,
            "# terrane demo: a synthetic arcuate belt inspired by the Cadomian example of\n# Courrioux et al. (2001, §4). Generated by `terrane demo --write-project`\n# (terrane::demo::cadomian) at a step of {} m. Every key is documented in\n# docs/project-file.md.\n",
            self.res
        );
        let _ = writeln!(
            t,
            "[project]\nname = \"Cadomian demo\"\ncrs = {}\nunits = \"m\"\n",
            q(CRS)
        );
        let b = extent().bounds;
        let _ = writeln!(
            t,
            "[extent]\nmin = [{}, {}, {}]\nmax = [{}, {}, {}]\n",
            f(b.min.x),
            f(b.min.y),
            f(b.min.z),
            f(b.max.x),
            f(b.max.y),
            f(b.max.z)
        );
        let o = options(self.res);
        let _ = writeln!(
            t,
            "[discretize]\nexterior_step = {}\n",
            f(o.exterior_step.expect("set by options"))
        );
        let _ = writeln!(t, "# Formations, youngest first (densities in kg/m³).");
        for (_, fm) in self.table.iter() {
            let _ = writeln!(t, "[[formations]]\nname = {}", q(&fm.name));
            if fm.kind != FormationKind::Formation {
                let _ = writeln!(t, "kind = {}", q(&fm.kind.to_string()));
            }
            let _ = writeln!(t, "color = {}", q(&fm.color.to_hex()));
            if let Some(d) = fm.density {
                let _ = writeln!(t, "density = {}", f(d));
            }
            t.push('\n');
        }
        for s in &self.sources {
            let _ = writeln!(t, "# {}\n[[sources]]", s.comment);
            for l in &s.lines {
                let _ = writeln!(t, "{l}");
            }
            t.push('\n');
        }
        t
    }
}

/// Builds the data and its files. Source order (and so observation order)
/// is the order the project lists them in, so reading the project back
/// gives the same vectors.
fn build(res: f64) -> Built {
    let mut b = Builder::new(res);
    b.topography();
    b.map_contacts();
    b.sections();
    b.faults();
    let holes = b.drill_holes();
    let orientations = b.orientations();
    let mut files = vec![("dem.asc".to_string(), b.dem_text())];
    files.push(("map/contacts.pl".into(), std::mem::take(&mut b.map.text)));
    files.push((
        "map/faults.pl".into(),
        std::mem::take(&mut b.faults_pl.text),
    ));
    for (i, s) in b.section_files.iter_mut().enumerate() {
        files.push((
            format!("sections/section_{}.pl", i + 1),
            std::mem::take(&mut s.text),
        ));
    }
    files.push(("faults.ts".into(), std::mem::take(&mut b.faults_ts.text)));
    files.extend(holes);
    files.push(orientations);
    let project = (PROJECT_FILE.to_string(), b.project_text());
    Built {
        data: b.data,
        files,
        project,
    }
}
