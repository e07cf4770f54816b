//! Gravity forward model: the exact attraction of homogeneous closed bodies.
//!
//! The Cadomian study of Courrioux et al. (2001, §4.4, Fig. 12) validated a
//! geological hypothesis by computing the gravity effect of the model's
//! closed volumes with Okabe's (1979) method and comparing it with the
//! observed anomaly. This module does the same with the equivalent
//! line-integral form of the polyhedral formula ([`polyhedron`]):
//!
//! * a [`Body`] is a closed triangulated boundary, oriented outward, with a
//!   constant density contrast (formation density minus a reference
//!   density, [`density_contrast`]);
//! * [`PolyhedralModel`] precomputes the face and edge data of a set of
//!   bodies and evaluates `g` (and the gradient tensor) at any stations,
//!   in parallel;
//! * [`model`] evaluates a whole [`crate::topology::Model`] face by face
//!   (each face shared by two regions computed once, weighted by the
//!   difference of their contrasts) and updates the field incrementally
//!   when faces are removed or added;
//! * [`stations`] lays out stations (grid at a height, draped on a DEM, CSV);
//! * [`observed`] reads an observed anomaly and computes the misfit;
//! * [`map`] draws a PNG map with a colour scale and station coordinates.
//!
//! # Units and conventions
//!
//! SI in: coordinates in metres (x east, y north, z up — elevations),
//! densities in kg/m³. Out: accelerations in **mGal** (1 mGal = 10⁻⁵ m/s²),
//! gradients in **Eötvös** (1 E = 10⁻⁹ s⁻²). [`Field::g`] is the attraction
//! vector in world axes (pointing towards the masses, so `g.z < 0` below an
//! excess mass); [`Field::gz`] is the vertical anomaly as a gravimeter
//! reports it, positive downward: an excess mass gives a positive anomaly.
//!
//! ```
//! use glam::DVec3;
//! use terrane::gravity::{Body, PolyhedralModel, G};
//! // A sphere is not a polyhedron, but far away any body acts as a point mass.
//! let cube = Body::cuboid(DVec3::splat(-50.0), DVec3::splat(50.0), 500.0);
//! let mass = 500.0 * 100.0f64.powi(3);
//! let p = DVec3::new(0.0, 0.0, 10_000.0);
//! let gz = PolyhedralModel::new(&[cube]).unwrap().gz(&[p])[0];
//! let point = G * mass / 1e8 / 1e-5; // GM/r² in mGal
//! assert!((gz - point).abs() < 1e-6 * point);
//! ```

mod error;
mod kernel;
pub mod map;
pub mod model;
pub mod observed;
pub mod polyhedron;
pub mod stations;
mod table;

pub use error::GravityError;
pub use polyhedron::PolyhedralModel;

use glam::DVec3;

use crate::data::{FormationId, FormationTable};

/// The usual reference density of a Bouguer anomaly (kg/m³): the mean
/// density of the upper crust, subtracted from each formation's density
/// to give its contrast.
pub const DEFAULT_REFERENCE_DENSITY: f64 = 2670.0;

/// Newtonian constant of gravitation, m³ kg⁻¹ s⁻² (CODATA 2018).
pub const G: f64 = 6.674_30e-11;
/// One milligal in m/s².
pub const MGAL: f64 = 1e-5;
/// One Eötvös in s⁻².
pub const EOTVOS: f64 = 1e-9;

/// A closed triangulated body of constant density contrast.
///
/// Triangles index `vertices` and are oriented counter-clockwise seen from
/// outside (outward normals). Vertices are world coordinates (UTM metres
/// are fine: the computation runs in a local frame).
///
/// ```
/// use glam::DVec3;
/// use terrane::gravity::Body;
/// let b = Body::cuboid(DVec3::ZERO, DVec3::new(2.0, 3.0, 4.0), 100.0);
/// assert_eq!(b.triangles.len(), 12);
/// assert!((b.volume() - 24.0).abs() < 1e-12);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Vertex positions, m.
    pub vertices: Vec<DVec3>,
    /// Triangles, oriented outward.
    pub triangles: Vec<[u32; 3]>,
    /// Density contrast, kg/m³.
    pub density_contrast: f64,
}

impl Body {
    /// A body from its boundary and density contrast.
    pub fn new(vertices: Vec<DVec3>, triangles: Vec<[u32; 3]>, density_contrast: f64) -> Body {
        Body {
            vertices,
            triangles,
            density_contrast,
        }
    }

    /// An axis-aligned box `[min, max]` (12 outward triangles).
    pub fn cuboid(min: DVec3, max: DVec3, density_contrast: f64) -> Body {
        let vertices = (0..8)
            .map(|i| {
                DVec3::new(
                    if i & 1 == 0 { min.x } else { max.x },
                    if i & 2 == 0 { min.y } else { max.y },
                    if i & 4 == 0 { min.z } else { max.z },
                )
            })
            .collect();
        // Vertex i has bits (x, y, z); each quad listed counter-clockwise
        // seen from outside.
        let quads = [
            [0, 2, 3, 1], // z = min
            [4, 5, 7, 6], // z = max
            [0, 1, 5, 4], // y = min
            [2, 6, 7, 3], // y = max
            [0, 4, 6, 2], // x = min
            [1, 3, 7, 5], // x = max
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Body::new(vertices, triangles, density_contrast)
    }

    /// Signed enclosed volume (positive when oriented outward), m³.
    /// Computed about the first vertex so that UTM offsets cost no digits.
    pub fn volume(&self) -> f64 {
        let Some(&o) = self.vertices.first() else {
            return 0.0;
        };
        self.triangles
            .iter()
            .filter(|t| t.iter().all(|&i| (i as usize) < self.vertices.len()))
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize] - o);
                a.dot(b.cross(c))
            })
            .sum::<f64>()
            / 6.0
    }

    /// Checks indices, finiteness, closedness and orientation.
    pub(crate) fn check(&self, body: usize) -> Result<(), GravityError> {
        if !self.density_contrast.is_finite() {
            return Err(GravityError::NotFinite {
                body,
                what: "density contrast".into(),
            });
        }
        if let Some(i) = self.vertices.iter().position(|v| !v.is_finite()) {
            return Err(GravityError::NotFinite {
                body,
                what: format!("vertex {i}"),
            });
        }
        let count = self.vertices.len();
        let mut directed = std::collections::HashMap::new();
        for (ti, t) in self.triangles.iter().enumerate() {
            if let Some(&vertex) = t.iter().find(|&&i| i as usize >= count) {
                return Err(GravityError::BadIndex {
                    body,
                    triangle: ti,
                    vertex,
                    count,
                });
            }
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if a != b {
                    *directed.entry((a, b)).or_insert(0i64) += 1;
                }
            }
        }
        // Closed and consistently oriented: each directed edge as often as
        // its reverse (non-manifold contacts may share an edge 2k times).
        let mut keys: Vec<_> = directed.keys().copied().collect();
        keys.sort_unstable();
        for (a, b) in keys {
            if directed.get(&(a, b)) != directed.get(&(b, a)) {
                return Err(GravityError::OpenBoundary { body, a, b });
            }
        }
        let volume = self.volume();
        if volume < 0.0 {
            return Err(GravityError::InwardOrientation { body, volume });
        }
        Ok(())
    }
}

/// The density contrast of a formation: its density in the table minus
/// `reference` (kg/m³).
///
/// ```
/// use terrane::data::{Formation, FormationTable};
/// use terrane::gravity::density_contrast;
/// let mut t = FormationTable::new();
/// let granite = t.insert(Formation::new("Granite").with_density(2650.0)).unwrap();
/// let shale = t.insert(Formation::new("Shale")).unwrap();
/// assert_eq!(density_contrast(&t, granite, 2670.0).unwrap(), -20.0);
/// assert!(density_contrast(&t, shale, 2670.0).is_err());
/// ```
pub fn density_contrast(
    table: &FormationTable,
    id: FormationId,
    reference: f64,
) -> Result<f64, GravityError> {
    let f = table.get(id).ok_or_else(|| GravityError::NoDensity {
        formation: format!("{id:?}"),
    })?;
    f.density
        .map(|d| d - reference)
        .ok_or_else(|| GravityError::NoDensity {
            formation: f.name.clone(),
        })
}

/// The attraction at one station.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Field {
    /// Attraction vector in world axes (x east, y north, z up), mGal.
    pub g: DVec3,
}

impl Field {
    /// The vertical anomaly, positive downward (mGal): `−g.z`.
    pub fn gz(&self) -> f64 {
        -self.g.z
    }
}

/// The gravity gradient tensor `∂g_i/∂x_j` at one station, Eötvös, in
/// world axes (z up). Symmetric, with trace `−4πGρ` inside a body and 0
/// outside (Poisson, Laplace).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tensor {
    /// Rows i, columns j.
    pub t: [[f64; 3]; 3],
}

impl Tensor {
    /// `t_xx + t_yy + t_zz`.
    pub fn trace(&self) -> f64 {
        self.t[0][0] + self.t[1][1] + self.t[2][2]
    }
}
