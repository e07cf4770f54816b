//! The ground surface: preparing a DEM for modelling (simplification to a
//! vertical tolerance) and draping points on it (plan-view location on its
//! triangles). `io::project` prepares the DEM sources it reads and drapes
//! map traces with it; `gravity::stations` drapes station grids.

use glam::{DVec2, DVec3};
use thiserror::Error;

use crate::data::TriSurface;
/// The simplification back ends ([`crate::decimate`]'s).
pub use crate::decimate::Backend;
use crate::decimate::DecimateConfig;

/// Why a surface cannot be draped on.
#[derive(Debug, Error)]
pub enum TerrainError {
    /// The surface has no triangle.
    #[error("the DEM has no triangles")]
    Empty,
    /// A triangle names a vertex the surface does not have.
    #[error("the DEM's triangle {triangle} names vertex {vertex}, but it has {vertices} vertices")]
    IndexOutOfRange {
        /// The triangle.
        triangle: usize,
        /// The vertex index it names.
        vertex: u32,
        /// The number of vertices.
        vertices: usize,
    },
    /// Simplifying the DEM failed.
    #[error("simplification failed: {0}")]
    Simplify(#[from] crate::decimate::DecimateError),
}

/// A triangulated DEM simplified so that every original node stays within
/// `tolerance` (vertical, in user units) of the result, by `backend`;
/// the DEM as given when either is `None`. Vertices keep their positions
/// (halfedge collapses never move one), so the result is a subset of the
/// DEM's nodes.
///
/// ```
/// use glam::DVec3;
/// use terrane::data::TriSurface;
/// use terrane::terrain::Backend;
/// // A tilted plane on a 5 × 5 grid: two triangles are enough.
/// let mut dem = TriSurface::default();
/// for j in 0..5 { for i in 0..5 { dem.vertices.push(DVec3::new(i as f64, j as f64, 0.1 * i as f64)); } }
/// for j in 0..4u32 { for i in 0..4u32 {
///     let v = j * 5 + i;
///     dem.triangles.extend([[v, v + 1, v + 6], [v, v + 6, v + 5]]);
/// }}
/// let s = terrane::terrain::simplified(&dem, Some(0.01), Some(Backend::Pure)).unwrap();
/// assert_eq!(s.triangles.len(), 2);
/// assert_eq!(terrane::terrain::simplified(&dem, None, Some(Backend::Pure)).unwrap(), dem);
/// ```
pub fn simplified(
    dem: &TriSurface,
    tolerance: Option<f64>,
    backend: Option<Backend>,
) -> Result<TriSurface, TerrainError> {
    match (backend, tolerance) {
        (Some(b), Some(t)) => Ok(b.decimate(dem, &DecimateConfig::vertical(t))?),
        _ => Ok(dem.clone()),
    }
}

/// Point location in the plan view of a DEM: triangles binned by bounding
/// box on a uniform grid (about one triangle per bin), so draping N
/// points costs O(N + T) instead of O(N·T).
///
/// ```
/// use glam::{DVec2, DVec3};
/// use terrane::data::TriSurface;
/// use terrane::terrain::Drape;
/// // The plane z = 100 + 0.1 x over [0, 1000]².
/// let dem = TriSurface {
///     vertices: vec![DVec3::new(0.0, 0.0, 100.0), DVec3::new(1000.0, 0.0, 200.0),
///                    DVec3::new(1000.0, 1000.0, 200.0), DVec3::new(0.0, 1000.0, 100.0)],
///     triangles: vec![[0, 1, 2], [0, 2, 3]],
/// };
/// let d = Drape::new(&dem).unwrap();
/// assert!((d.elevation(DVec2::new(500.0, 250.0)).unwrap() - 150.0).abs() < 1e-9);
/// assert_eq!(d.elevation(DVec2::new(-1.0, 0.0)), None);
/// ```
pub struct Drape<'a> {
    dem: &'a TriSurface,
    min: DVec2,
    cell: DVec2,
    n: [usize; 2],
    bins: Vec<Vec<u32>>,
}

impl<'a> Drape<'a> {
    /// Bins the triangles of `dem`.
    ///
    /// # Errors
    /// A DEM without triangles or with an index out of range.
    pub fn new(dem: &'a TriSurface) -> Result<Drape<'a>, TerrainError> {
        if dem.triangles.is_empty() {
            return Err(TerrainError::Empty);
        }
        for (triangle, t) in dem.triangles.iter().enumerate() {
            if let Some(&vertex) = t.iter().find(|&&i| i as usize >= dem.vertices.len()) {
                return Err(TerrainError::IndexOutOfRange {
                    triangle,
                    vertex,
                    vertices: dem.vertices.len(),
                });
            }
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

    /// The DEM elevation under `p` (linear on the first triangle, in
    /// triangle order, containing it in plan); `None` outside the DEM.
    pub fn elevation(&self, p: DVec2) -> Option<f64> {
        let b = self.bin(p);
        let mut hits = self.bins[b[1] * self.n[0] + b[0]].iter().filter_map(|&t| {
            let v = self.dem.triangles[t as usize].map(|i| self.dem.vertices[i as usize]);
            // Barycentric coordinates relative to the first vertex (a local
            // frame: UTM offsets cancel before any product).
            let (a, e1, e2) = (v[0].truncate(), v[1].truncate(), v[2].truncate());
            let (u, w, q) = (e1 - a, e2 - a, p - a);
            let det = u.perp_dot(w);
            if det == 0.0 {
                return None;
            }
            let l1 = q.perp_dot(w) / det;
            let l2 = u.perp_dot(q) / det;
            let tol = -1e-12;
            (l1 >= tol && l2 >= tol && 1.0 - l1 - l2 >= tol)
                .then(|| v[0].z + l1 * (v[1].z - v[0].z) + l2 * (v[2].z - v[0].z))
        });
        hits.next()
    }

    /// Moves every point of `points` covered by the DEM onto it (its z
    /// becomes the DEM's); returns how many were covered.
    pub fn drape(&self, points: &mut [DVec3]) -> usize {
        let mut covered = 0;
        for p in points {
            if let Some(z) = self.elevation(p.truncate()) {
                p.z = z;
                covered += 1;
            }
        }
        covered
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A DEM of a closed-form relief z = f(x, y) on a UTM-placed grid:
    /// draping returns f at the nodes exactly and the linear interpolant
    /// of the cell's triangle between them; the binned search agrees with
    /// a scan over every triangle.
    #[test]
    fn drape_matches_the_closed_form_and_a_full_scan() {
        let (x0, y0, h) = (6.0e5, 5.4e6, 25.0);
        let f = |x: f64, y: f64| {
            300.0 + 0.02 * (x - x0) - 0.01 * (y - y0) + ((x - x0) / 90.0).sin() * 8.0
        };
        let n = 12u32;
        let mut dem = TriSurface::default();
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (x0 + h * i as f64, y0 + h * j as f64);
                dem.vertices.push(DVec3::new(x, y, f(x, y)));
            }
        }
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let v = j * n + i;
                dem.triangles.push([v, v + 1, v + n + 1]);
                dem.triangles.push([v, v + n + 1, v + n]);
            }
        }
        let d = Drape::new(&dem).unwrap();
        for v in &dem.vertices {
            assert!((d.elevation(v.truncate()).unwrap() - v.z).abs() < 1e-9);
        }
        let scan = |p: DVec2| {
            dem.triangles.iter().find_map(|t| {
                let v = t.map(|i| dem.vertices[i as usize]);
                let (a, u, w) = (
                    v[0].truncate(),
                    v[1].truncate() - v[0].truncate(),
                    v[2].truncate() - v[0].truncate(),
                );
                let det = u.perp_dot(w);
                let (l1, l2) = ((p - a).perp_dot(w) / det, u.perp_dot(p - a) / det);
                (l1 >= 0.0 && l2 >= 0.0 && l1 + l2 <= 1.0)
                    .then(|| v[0].z + l1 * (v[1].z - v[0].z) + l2 * (v[2].z - v[0].z))
            })
        };
        let mut pts: Vec<DVec3> = (0..200)
            .map(|k| {
                let t = k as f64 * 0.618_033_988_75;
                DVec3::new(
                    x0 + (t.fract()) * 290.0 - 10.0,
                    y0 + ((t * 1.7).fract()) * 290.0 - 10.0,
                    0.0,
                )
            })
            .collect();
        for p in &pts {
            match (d.elevation(p.truncate()), scan(p.truncate())) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-9),
                (a, b) => assert_eq!(a.is_some(), b.is_some(), "{p}"),
            }
        }
        let inside = pts
            .iter()
            .filter(|p| {
                p.x <= x0 + h * (n - 1) as f64
                    && p.y <= y0 + h * (n - 1) as f64
                    && p.x >= x0
                    && p.y >= y0
            })
            .count();
        assert!(inside > 100 && inside < 200);
        assert_eq!(d.drape(&mut pts), inside);
    }

    #[test]
    fn bad_dems_are_refused() {
        let mut dem = TriSurface::default();
        assert!(matches!(Drape::new(&dem), Err(TerrainError::Empty)));
        dem.vertices = vec![DVec3::ZERO, DVec3::X];
        dem.triangles = vec![[0, 1, 2]];
        assert!(matches!(
            Drape::new(&dem),
            Err(TerrainError::IndexOutOfRange {
                triangle: 0,
                vertex: 2,
                vertices: 2
            })
        ));
    }
}
