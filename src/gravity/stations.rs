//! Station layouts: a regular grid at a height, a grid draped on a
//! triangulated DEM, or a CSV list `x,y,z`.
//!
//! Coordinates are world metres (x east, y north, z up).

use glam::{DVec2, DVec3};
use std::path::Path;

use super::table::{read_columns, read_text};
use super::GravityError;
use crate::data::TriSurface;

/// A regular grid of stations in plan: `nx × ny` nodes from `(x0, y0)` with
/// spacings `dx`, `dy`. Nodes are ordered row by row (x fastest), the
/// first row at `y0`: node `(i, j)` is number `j·nx + i`.
///
/// ```
/// use terrane::gravity::stations::StationGrid;
/// let g = StationGrid::new([1000.0, 2000.0], [50.0, 25.0], [3, 2]).unwrap();
/// let s = g.at_height(120.0);
/// assert_eq!(s.len(), 6);
/// assert_eq!(s[4].to_array(), [1050.0, 2025.0, 120.0]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationGrid {
    /// `(x0, y0)`: the first node, m.
    pub origin: [f64; 2],
    /// `(dx, dy)`: node spacing, m (positive).
    pub spacing: [f64; 2],
    /// `(nx, ny)`: node counts (≥ 1).
    pub counts: [usize; 2],
}

impl StationGrid {
    /// A grid; fails on a non-positive spacing, a zero count or a
    /// non-finite origin.
    pub fn new(
        origin: [f64; 2],
        spacing: [f64; 2],
        counts: [usize; 2],
    ) -> Result<StationGrid, GravityError> {
        if !origin.iter().all(|v| v.is_finite()) {
            return Err(GravityError::Parameter {
                what: format!("station grid origin {origin:?} is not finite"),
            });
        }
        if !spacing.iter().all(|&d| d > 0.0 && d.is_finite()) {
            return Err(GravityError::Parameter {
                what: format!("station grid spacing {spacing:?} must be positive"),
            });
        }
        if counts.contains(&0) {
            return Err(GravityError::Parameter {
                what: format!("station grid counts {counts:?} must be at least 1"),
            });
        }
        Ok(StationGrid {
            origin,
            spacing,
            counts,
        })
    }

    /// `nx × ny` nodes spanning `[min, max]` (both corners are nodes).
    ///
    /// ```
    /// use terrane::gravity::stations::StationGrid;
    /// let g = StationGrid::spanning([0.0, 0.0], [100.0, 50.0], [11, 6]).unwrap();
    /// assert_eq!(g.spacing, [10.0, 10.0]);
    /// ```
    pub fn spanning(
        min: [f64; 2],
        max: [f64; 2],
        counts: [usize; 2],
    ) -> Result<StationGrid, GravityError> {
        let step = |k: usize| {
            if counts[k] > 1 {
                (max[k] - min[k]) / (counts[k] - 1) as f64
            } else {
                1.0
            }
        };
        StationGrid::new(min, [step(0), step(1)], counts)
    }

    /// Number of stations.
    pub fn len(&self) -> usize {
        self.counts[0] * self.counts[1]
    }

    /// Always false: a grid has at least one node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Plan position of node `(i, j)`.
    pub fn xy(&self, i: usize, j: usize) -> DVec2 {
        DVec2::new(
            self.origin[0] + i as f64 * self.spacing[0],
            self.origin[1] + j as f64 * self.spacing[1],
        )
    }

    /// All plan positions, row by row.
    pub fn nodes(&self) -> Vec<DVec2> {
        let [nx, ny] = self.counts;
        (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| self.xy(i, j))
            .collect()
    }

    /// Stations at a constant elevation `z` (m).
    pub fn at_height(&self, z: f64) -> Vec<DVec3> {
        self.nodes().iter().map(|p| p.extend(z)).collect()
    }

    /// Stations on the surface of a triangulated DEM, raised by
    /// `clearance` (m; the height of the gravimeter above ground).
    /// Fails when a node lies outside the DEM in plan.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::data::TriSurface;
    /// use terrane::gravity::stations::StationGrid;
    /// // A plane z = 100 + 0.1 x over [0, 1000]².
    /// let dem = TriSurface {
    ///     vertices: vec![DVec3::new(0.0, 0.0, 100.0), DVec3::new(1000.0, 0.0, 200.0),
    ///                    DVec3::new(1000.0, 1000.0, 200.0), DVec3::new(0.0, 1000.0, 100.0)],
    ///     triangles: vec![[0, 1, 2], [0, 2, 3]],
    /// };
    /// let g = StationGrid::spanning([0.0, 0.0], [1000.0, 1000.0], [5, 5]).unwrap();
    /// let s = g.draped(&dem, 1.0).unwrap();
    /// assert!((s[2].z - 151.0).abs() < 1e-9);
    /// ```
    pub fn draped(&self, dem: &TriSurface, clearance: f64) -> Result<Vec<DVec3>, GravityError> {
        let drape = Drape::new(dem)?;
        self.nodes()
            .iter()
            .map(|&p| {
                drape
                    .elevation(p)
                    .map(|z| p.extend(z + clearance))
                    .ok_or(GravityError::OutsideDem { x: p.x, y: p.y })
            })
            .collect()
    }
}

/// Point location in the plan view of a DEM: triangles binned by bounding
/// box on a uniform grid (about one triangle per bin), so draping N
/// stations costs O(N + T) instead of O(N·T).
struct Drape<'a> {
    dem: &'a TriSurface,
    min: DVec2,
    cell: DVec2,
    n: [usize; 2],
    bins: Vec<Vec<u32>>,
}

impl<'a> Drape<'a> {
    fn new(dem: &'a TriSurface) -> Result<Drape<'a>, GravityError> {
        if dem.triangles.is_empty()
            || dem
                .triangles
                .iter()
                .flatten()
                .any(|&i| i as usize >= dem.vertices.len())
        {
            return Err(GravityError::Parameter {
                what: "the DEM has no triangles or a triangle index out of range".into(),
            });
        }
        let (mut min, mut max) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for v in &dem.vertices {
            min = min.min(v.truncate());
            max = max.max(v.truncate());
        }
        let side = (dem.triangles.len() as f64).sqrt().ceil().max(1.0) as usize;
        let n = [side, side];
        let cell = ((max - min) / side as f64).max(DVec2::splat(f64::MIN_POSITIVE));
        let mut d = Drape {
            dem,
            min,
            cell,
            n,
            bins: vec![Vec::new(); side * side],
        };
        for (t, tri) in dem.triangles.iter().enumerate() {
            let p = tri.map(|i| dem.vertices[i as usize].truncate());
            let lo = d.bin(p[0].min(p[1]).min(p[2]));
            let hi = d.bin(p[0].max(p[1]).max(p[2]));
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    d.bins[j * n[0] + i].push(t as u32);
                }
            }
        }
        Ok(d)
    }

    fn bin(&self, p: DVec2) -> [usize; 2] {
        let q = (p - self.min) / self.cell;
        [
            (q.x.max(0.0) as usize).min(self.n[0] - 1),
            (q.y.max(0.0) as usize).min(self.n[1] - 1),
        ]
    }

    /// The DEM elevation under `p` (linear on the triangle containing it).
    fn elevation(&self, p: DVec2) -> Option<f64> {
        let b = self.bin(p);
        for &t in &self.bins[b[1] * self.n[0] + b[0]] {
            let v = self.dem.triangles[t as usize].map(|i| self.dem.vertices[i as usize]);
            // Barycentric coordinates relative to the first vertex (a local
            // frame: UTM offsets cancel before any product).
            let (a, e1, e2) = (v[0].truncate(), v[1].truncate(), v[2].truncate());
            let (u, w, q) = (e1 - a, e2 - a, p - a);
            let det = u.perp_dot(w);
            if det == 0.0 {
                continue;
            }
            let l1 = q.perp_dot(w) / det;
            let l2 = u.perp_dot(q) / det;
            let tol = -1e-12;
            if l1 >= tol && l2 >= tol && 1.0 - l1 - l2 >= tol {
                return Some(v[0].z + l1 * (v[1].z - v[0].z) + l2 * (v[2].z - v[0].z));
            }
        }
        None
    }
}

/// The header of a station file.
pub const STATIONS_HEADER: &str = "x,y,z";

/// Reads stations from a CSV file with columns `x,y,z` (m; other columns
/// are ignored, `#` starts a comment line).
pub fn read_stations(path: &Path) -> Result<Vec<DVec3>, GravityError> {
    read_stations_str(&path.display().to_string(), &read_text(path)?)
}

/// [`read_stations`] on text already in memory; `file` names it in errors.
///
/// ```
/// use terrane::gravity::stations::read_stations_str;
/// let s = read_stations_str("s.csv", "x,y,z\n1,2,3\n4,5,6\n").unwrap();
/// assert_eq!(s[1].to_array(), [4.0, 5.0, 6.0]);
/// let e = read_stations_str("s.csv", "x,y,z\n1,2,three\n").unwrap_err();
/// assert_eq!(e.to_string(), "s.csv:2: column `z`: cannot parse `three` as a finite number");
/// ```
pub fn read_stations_str(file: &str, text: &str) -> Result<Vec<DVec3>, GravityError> {
    Ok(read_columns(file, text, &["x", "y", "z"])?
        .into_iter()
        .map(|(_, v)| DVec3::new(v[0], v[1], v[2]))
        .collect())
}
