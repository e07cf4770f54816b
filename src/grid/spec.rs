//! The geometry of a grid: cell edges along each world axis.
//!
//! A grid is *rectilinear*: each axis has its own strictly increasing
//! list of cell edges, so cells are boxes. A *regular* grid has equal
//! spacing along each axis (VTK ImageData, GOCAD Voxet); a rectilinear
//! one (VTK RectilinearGrid) may, for example, refine towards the
//! surface. Cells are numbered with x fastest, then y, then z:
//! `index = i + nx (j + ny k)` — the order of VTK, Voxet property files
//! and a C-ordered NumPy array of shape `(nz, ny, nx)`.

use crate::geom::Aabb;
use glam::DVec3;

use super::GridError;

/// The most cells one grid may hold (4·10⁹: past this the labels alone
/// need tens of gigabytes and the cell index leaves `u32`).
pub const MAX_CELLS: u64 = 4_000_000_000;

/// The cell edges of a rectilinear grid, world coordinates.
///
/// ```
/// use glam::DVec3;
/// use terrane::geom::Aabb;
/// use terrane::grid::GridSpec;
/// let b = Aabb { min: DVec3::ZERO, max: DVec3::new(100.0, 50.0, 10.0) };
/// let g = GridSpec::regular(&b, [10, 5, 2]).unwrap();
/// assert_eq!(g.cells(), [10, 5, 2]);
/// assert_eq!(g.centre(0, 0, 1), DVec3::new(5.0, 5.0, 7.5));
/// assert_eq!(g.spacing(), Some(DVec3::new(10.0, 10.0, 5.0)));
/// // Spacing that does not divide the box: the last cell ends past it.
/// let s = GridSpec::with_spacing(&b, DVec3::new(30.0, 50.0, 10.0)).unwrap();
/// assert_eq!(s.cells(), [4, 1, 1]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct GridSpec {
    edges: [Vec<f64>; 3],
}

const AXES: [char; 3] = ['x', 'y', 'z'];

impl GridSpec {
    /// A rectilinear grid from its cell edges along x, y and z (each
    /// strictly increasing, finite, at least two values).
    pub fn rectilinear(edges: [Vec<f64>; 3]) -> Result<GridSpec, GridError> {
        for (a, e) in edges.iter().enumerate() {
            if e.len() < 2 {
                return Err(GridError::Spec(format!(
                    "{} axis: {} edge(s); a grid needs at least two edges (one cell) per axis",
                    AXES[a],
                    e.len()
                )));
            }
            if let Some(w) = e.windows(2).find(|w| !(w[0].is_finite() && w[1] > w[0])) {
                return Err(GridError::Spec(format!(
                    "{} axis: edges {} then {} are not finite and strictly increasing",
                    AXES[a], w[0], w[1]
                )));
            }
            if !e[e.len() - 1].is_finite() {
                return Err(GridError::Spec(format!(
                    "{} axis: the last edge is not finite",
                    AXES[a]
                )));
            }
        }
        let n: u64 = edges.iter().map(|e| e.len() as u64 - 1).product();
        if n > MAX_CELLS {
            return Err(GridError::TooLarge {
                cells: n,
                bytes: n.saturating_mul(8),
            });
        }
        Ok(GridSpec { edges })
    }

    /// `cells[0] × cells[1] × cells[2]` equal cells spanning `bounds`.
    pub fn regular(bounds: &Aabb, cells: [usize; 3]) -> Result<GridSpec, GridError> {
        check_box(bounds)?;
        let mut edges: [Vec<f64>; 3] = Default::default();
        for a in 0..3 {
            let n = cells[a];
            if n == 0 {
                return Err(GridError::Spec(format!(
                    "{} axis: 0 cells; give at least one",
                    AXES[a]
                )));
            }
            let (lo, hi) = (bounds.min[a], bounds.max[a]);
            let d = (hi - lo) / n as f64;
            edges[a] = (0..=n)
                .map(|i| if i == n { hi } else { lo + d * i as f64 })
                .collect();
        }
        check_count(&cells)?;
        GridSpec::rectilinear(edges)
    }

    /// Cells of size `spacing` from `bounds.min`, as many as cover the
    /// box (the last cell along an axis ends past the box when the
    /// spacing does not divide it; its part outside the box has no data).
    pub fn with_spacing(bounds: &Aabb, spacing: DVec3) -> Result<GridSpec, GridError> {
        check_box(bounds)?;
        let mut cells = [0usize; 3];
        for a in 0..3 {
            let d = spacing[a];
            if !(d.is_finite() && d > 0.0) {
                return Err(GridError::Spec(format!(
                    "{} spacing {d}: must be a positive number of metres",
                    AXES[a]
                )));
            }
            let len = bounds.max[a] - bounds.min[a];
            // A spacing that divides the box up to rounding gives exactly
            // the quotient, not one sliver cell more.
            let q = len / d;
            let n = if (q - q.round()).abs() < 1e-9 * q.max(1.0) {
                q.round()
            } else {
                q.ceil()
            };
            if n > MAX_CELLS as f64 {
                return Err(GridError::TooLarge {
                    cells: u64::MAX,
                    bytes: u64::MAX,
                });
            }
            cells[a] = (n as usize).max(1);
        }
        check_count(&cells)?;
        let mut edges: [Vec<f64>; 3] = Default::default();
        for a in 0..3 {
            edges[a] = (0..=cells[a])
                .map(|i| bounds.min[a] + spacing[a] * i as f64)
                .collect();
        }
        GridSpec::rectilinear(edges)
    }

    /// Cells along x, y, z.
    pub fn cells(&self) -> [usize; 3] {
        [
            self.edges[0].len() - 1,
            self.edges[1].len() - 1,
            self.edges[2].len() - 1,
        ]
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells().iter().product()
    }

    /// Always false: a grid has at least one cell.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The cell edges along `axis` (0 x, 1 y, 2 z).
    pub fn edges(&self, axis: usize) -> &[f64] {
        &self.edges[axis]
    }

    /// The cell centres along `axis`.
    pub fn centres(&self, axis: usize) -> Vec<f64> {
        self.edges[axis]
            .windows(2)
            .map(|w| 0.5 * (w[0] + w[1]))
            .collect()
    }

    /// The centre of cell `(i, j, k)`.
    pub fn centre(&self, i: usize, j: usize, k: usize) -> DVec3 {
        let c = |a: usize, n: usize| 0.5 * (self.edges[a][n] + self.edges[a][n + 1]);
        DVec3::new(c(0, i), c(1, j), c(2, k))
    }

    /// The linear index of cell `(i, j, k)` (x fastest).
    pub fn index(&self, i: usize, j: usize, k: usize) -> usize {
        let [nx, ny, _] = self.cells();
        i + nx * (j + ny * k)
    }

    /// The box the cells span.
    pub fn bounds(&self) -> Aabb {
        let lo = |a: usize| self.edges[a][0];
        let hi = |a: usize| self.edges[a][self.edges[a].len() - 1];
        Aabb {
            min: DVec3::new(lo(0), lo(1), lo(2)),
            max: DVec3::new(hi(0), hi(1), hi(2)),
        }
    }

    /// The spacing when every axis is evenly spaced (to 1e-9 of the
    /// spacing), else `None` (a rectilinear grid).
    pub fn spacing(&self) -> Option<DVec3> {
        let mut s = DVec3::ZERO;
        for a in 0..3 {
            let e = &self.edges[a];
            let d = (e[e.len() - 1] - e[0]) / (e.len() - 1) as f64;
            let even = e
                .iter()
                .enumerate()
                .all(|(i, &x)| (x - (e[0] + d * i as f64)).abs() <= 1e-9 * d.max(1e-300));
            if !even {
                return None;
            }
            s[a] = d;
        }
        Some(s)
    }

    /// The memory the labels of this grid need, in bytes: region and
    /// formation codes (8 bytes a cell), plus 4 bytes a cell for each of
    /// `extra` further `f32` properties (fractions, density), counted
    /// twice because a writer encodes them once more.
    pub fn estimate_bytes(&self, extra: usize) -> u64 {
        (self.len() as u64).saturating_mul(2 * (8 + 4 * extra as u64))
    }
}

/// How big the cells are: a count per axis or a size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GridSize {
    /// `[nx, ny, nz]` equal cells spanning the box.
    Cells([usize; 3]),
    /// Cells of this size (m) from the box's lowest corner.
    Spacing(DVec3),
}

/// A grid as the command line asks for it: a size and optionally a box
/// (default: the model's), resolved against the model box by
/// [`GridRequest::spec`]. Written `cells:NX,NY,NZ` or
/// `spacing:DX,DY,DZ`, each optionally followed by
/// `,XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX` (`terrane gravity --stations`);
/// `terrane grid` takes the parts as `--cells`, `--spacing` and `--box`.
///
/// ```
/// use glam::DVec3;
/// use terrane::geom::Aabb;
/// use terrane::grid::{GridRequest, GridSize};
/// let r: GridRequest = "cells:4,3,2".parse().unwrap();
/// assert_eq!(r.size, GridSize::Cells([4, 3, 2]));
/// let b = Aabb { min: DVec3::ZERO, max: DVec3::new(40.0, 30.0, 20.0) };
/// assert_eq!(r.spec(&b).unwrap().centre(0, 0, 0), DVec3::new(5.0, 5.0, 5.0));
/// let w: GridRequest = "spacing:10,10,5,0,0,-10,100,50,0".parse().unwrap();
/// assert_eq!(w.spec(&b).unwrap().cells(), [10, 5, 2]);
/// assert!("cells:4,3".parse::<GridRequest>().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridRequest {
    /// The cells.
    pub size: GridSize,
    /// The box to grid; `None`: the model box.
    pub window: Option<Aabb>,
}

/// A comma-separated list of finite numbers; errors name `what`.
pub fn parse_numbers(what: &str, s: &str) -> Result<Vec<f64>, GridError> {
    s.split(',')
        .map(|x| {
            x.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| GridError::Spec(format!("{what} `{s}`: `{x}` is not a number")))
        })
        .collect()
}

impl GridSize {
    /// `NX,NY,NZ`: whole numbers ≥ 1.
    pub fn parse_cells(s: &str) -> Result<GridSize, GridError> {
        let v = parse_numbers("cells", s)?;
        if v.len() != 3 {
            return Err(GridError::Spec(format!(
                "cells `{s}`: give three values NX,NY,NZ, not {}",
                v.len()
            )));
        }
        if v.iter().any(|&n| n < 1.0 || n.fract() != 0.0) {
            return Err(GridError::Spec(format!(
                "cells `{s}`: cell counts are whole numbers ≥ 1"
            )));
        }
        Ok(GridSize::Cells([
            v[0] as usize,
            v[1] as usize,
            v[2] as usize,
        ]))
    }

    /// `DX,DY,DZ` in metres.
    pub fn parse_spacing(s: &str) -> Result<GridSize, GridError> {
        let v = parse_numbers("spacing", s)?;
        if v.len() != 3 {
            return Err(GridError::Spec(format!(
                "spacing `{s}`: give three values DX,DY,DZ, not {}",
                v.len()
            )));
        }
        Ok(GridSize::Spacing(DVec3::new(v[0], v[1], v[2])))
    }
}

/// `XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX`.
pub fn parse_box(s: &str) -> Result<Aabb, GridError> {
    let v = parse_numbers("box", s)?;
    if v.len() != 6 {
        return Err(GridError::Spec(format!(
            "box `{s}`: give six values XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX, not {}",
            v.len()
        )));
    }
    let b = Aabb {
        min: DVec3::new(v[0], v[1], v[2]),
        max: DVec3::new(v[3], v[4], v[5]),
    };
    check_box(&b)?;
    Ok(b)
}

impl GridRequest {
    /// The cell edges over `window`, or over `model_box` without one.
    pub fn spec(&self, model_box: &Aabb) -> Result<GridSpec, GridError> {
        let b = self.window.unwrap_or(*model_box);
        match self.size {
            GridSize::Cells(n) => GridSpec::regular(&b, n),
            GridSize::Spacing(d) => GridSpec::with_spacing(&b, d),
        }
    }
}

impl std::str::FromStr for GridRequest {
    type Err = GridError;

    fn from_str(s: &str) -> Result<GridRequest, GridError> {
        let forms = "cells:NX,NY,NZ[,XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX] or spacing:DX,DY,DZ[,XMIN,…]";
        let (kind, rest) = s
            .split_once(':')
            .ok_or_else(|| GridError::Spec(format!("`{s}`: expected {forms}")))?;
        let fields: Vec<&str> = rest.split(',').collect();
        let (size, window) = match fields.len() {
            3 => (rest.to_string(), None),
            9 => (
                fields[..3].join(","),
                Some(parse_box(&fields[3..].join(","))?),
            ),
            n => {
                return Err(GridError::Spec(format!(
                    "{n} numbers after `{kind}:`; expected {forms}"
                )))
            }
        };
        let size = match kind {
            "cells" => GridSize::parse_cells(&size)?,
            "spacing" => GridSize::parse_spacing(&size)?,
            other => {
                return Err(GridError::Spec(format!(
                    "unknown kind `{other}`; expected {forms}"
                )))
            }
        };
        Ok(GridRequest { size, window })
    }
}

fn check_box(b: &Aabb) -> Result<(), GridError> {
    for (a, name) in AXES.iter().enumerate() {
        if !(b.min[a].is_finite() && b.max[a].is_finite() && b.max[a] > b.min[a]) {
            return Err(GridError::Spec(format!(
                "the box is empty or not finite along {name} ({} .. {})",
                b.min[a], b.max[a]
            )));
        }
    }
    Ok(())
}

fn check_count(cells: &[usize; 3]) -> Result<(), GridError> {
    let n = cells
        .iter()
        .try_fold(1u64, |acc, &c| acc.checked_mul(c as u64))
        .unwrap_or(u64::MAX);
    if n > MAX_CELLS {
        return Err(GridError::TooLarge {
            cells: n,
            bytes: n.saturating_mul(8),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Aabb {
        Aabb {
            min: DVec3::new(350_000.0, 5_400_000.0, -500.0),
            max: DVec3::new(351_000.0, 5_400_600.0, 0.0),
        }
    }

    #[test]
    fn regular_edges_end_exactly_on_the_box() {
        let g = GridSpec::regular(&unit(), [7, 3, 9]).unwrap();
        assert_eq!(g.bounds(), unit());
        assert_eq!(g.len(), 189);
        let s = g.spacing().unwrap();
        assert!((s.x - 1000.0 / 7.0).abs() < 1e-9);
        assert_eq!(g.index(6, 2, 8), 188);
    }

    #[test]
    fn spacing_that_divides_the_box_gives_the_quotient() {
        // 600 / 0.1 is 5999.999… in floating point.
        let g = GridSpec::with_spacing(&unit(), DVec3::new(100.0, 0.1, 50.0)).unwrap();
        assert_eq!(g.cells(), [10, 6000, 10]);
    }

    #[test]
    fn rectilinear_axes_are_checked() {
        let ok = [vec![0.0, 1.0, 3.0], vec![0.0, 1.0], vec![0.0, 2.0, 2.5]];
        let g = GridSpec::rectilinear(ok).unwrap();
        assert_eq!(g.spacing(), None);
        assert_eq!(g.centres(2), vec![1.0, 2.25]);
        let bad = [vec![0.0, 1.0, 1.0], vec![0.0, 1.0], vec![0.0, 1.0]];
        let e = GridSpec::rectilinear(bad).unwrap_err().to_string();
        assert!(
            e.contains("x axis") && e.contains("strictly increasing"),
            "{e}"
        );
        let e = GridSpec::rectilinear([vec![0.0], vec![0.0, 1.0], vec![0.0, 1.0]]).unwrap_err();
        assert!(e.to_string().contains("at least two edges"), "{e}");
        let e = GridSpec::rectilinear([vec![0.0, f64::NAN], vec![0.0, 1.0], vec![0.0, 1.0]]);
        assert!(e.is_err());
    }

    #[test]
    fn huge_grids_are_refused_with_the_estimate() {
        let e = GridSpec::regular(&unit(), [100_000, 100_000, 1000]).unwrap_err();
        match e {
            GridError::TooLarge { cells, .. } => assert_eq!(cells, 10_000_000_000_000),
            e => panic!("{e}"),
        }
        assert!(GridSpec::regular(&unit(), [0, 1, 1]).is_err());
        assert!(GridSpec::with_spacing(&unit(), DVec3::new(1.0, -1.0, 1.0)).is_err());
        assert!(GridSpec::with_spacing(&unit(), DVec3::splat(1e-6)).is_err());
    }
}
