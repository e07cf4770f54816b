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

mod builder;
use builder::build;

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
