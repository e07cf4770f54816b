//! Station layouts: a regular grid at a height, a grid draped on a
//! triangulated DEM, or a CSV list `x,y,z`.
//!
//! Coordinates are world metres (x east, y north, z up).

use glam::{DVec2, DVec3};
use std::path::Path;

use super::table::{read_columns, read_text};
use super::GravityError;
use crate::data::TriSurface;
use crate::terrain::Drape;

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
        let drape = Drape::new(dem).map_err(|e| GravityError::Parameter {
            what: e.to_string(),
        })?;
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

/// A station layout as written on the command line (`terrane gravity
/// --stations ...`):
///
/// * `grid:NX,NY` — `NX × NY` nodes spanning the model box in plan, at a
///   default height (the caller's: `terrane gravity` uses 100 m above the
///   top of the box);
/// * `grid:NX,NY,Z` — the same at elevation `Z` (m);
/// * `grid:XMIN,YMIN,XMAX,YMAX,NX,NY,Z` — an explicit window;
/// * `dem:FILE,NX,NY[,CLEARANCE]` — the grid spanning the model box draped
///   on an ESRI ASCII DEM, `CLEARANCE` m above it (default 1 m);
/// * `ground:NX,NY[,CLEARANCE]` — the grid spanning the model box on the
///   model's own ground (the exact top of its rock), `CLEARANCE` m above
///   it (default 1 m); it needs the model ([`StationSpec::stations_on`]);
/// * `cells:NX,NY,NZ[,XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX]` or
///   `spacing:DX,DY,DZ[,…]` — the centres of a 3-D grid of cells, the
///   grid specification of `terrane grid` ([`crate::grid::GridRequest`]),
///   x fastest then y then z (the field inside and around the model, for
///   other geophysics codes or a `.vti`); the map is of its top layer;
/// * `csv:FILE` — a list `x,y,z` ([`read_stations`]).
///
/// ```
/// use terrane::gravity::stations::StationSpec;
/// let s: StationSpec = "grid:41,25,350".parse().unwrap();
/// assert_eq!(s, StationSpec::Grid { window: None, counts: [41, 25], z: Some(350.0) });
/// assert!("grid:41".parse::<StationSpec>().unwrap_err().to_string().contains("grid:NX,NY"));
/// ```
#[derive(Clone, Debug, PartialEq)]
pub enum StationSpec {
    /// A grid at one elevation.
    Grid {
        /// `[xmin, ymin, xmax, ymax]`; `None`: the model box.
        window: Option<[f64; 4]>,
        /// `[nx, ny]`.
        counts: [usize; 2],
        /// Elevation, m; `None`: the caller's default.
        z: Option<f64>,
    },
    /// A grid over the model box draped on a DEM.
    Dem {
        /// The ESRI ASCII grid.
        file: std::path::PathBuf,
        /// `[nx, ny]`.
        counts: [usize; 2],
        /// Height above the DEM, m.
        clearance: f64,
    },
    /// A grid over the model box on the model's own ground.
    Ground {
        /// `[nx, ny]`.
        counts: [usize; 2],
        /// Height above the ground, m.
        clearance: f64,
    },
    /// The centres of a grid of cells (3-D).
    Cells(crate::grid::GridRequest),
    /// Stations listed in a CSV file.
    Csv(std::path::PathBuf),
}

/// The elevation of a model's ground at plan points (`None` per point
/// where it has none; `None` in all when there is no model).
pub type Ground<'a> = dyn Fn(&[DVec2]) -> Option<Vec<Option<f64>>> + 'a;

/// The forms [`StationSpec`] accepts, for error messages.
const SPEC_FORMS: &str = "grid:NX,NY | grid:NX,NY,Z | grid:XMIN,YMIN,XMAX,YMAX,NX,NY,Z | dem:FILE,NX,NY[,CLEARANCE] | ground:NX,NY[,CLEARANCE] | cells:NX,NY,NZ[,XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX] | spacing:DX,DY,DZ[,…] | csv:FILE";

impl std::str::FromStr for StationSpec {
    type Err = GravityError;

    fn from_str(s: &str) -> Result<StationSpec, GravityError> {
        let bad = |why: String| GravityError::Parameter {
            what: format!("--stations `{s}`: {why}; expected {SPEC_FORMS}"),
        };
        let (kind, rest) = s
            .split_once(':')
            .ok_or_else(|| bad("no layout kind before `:`".into()))?;
        let num = |t: &str| -> Result<f64, GravityError> {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("`{t}` is not a finite number")))
        };
        let count = |t: &str| -> Result<usize, GravityError> {
            t.trim()
                .parse::<usize>()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| bad(format!("`{t}` is not a node count (an integer ≥ 1)")))
        };
        match kind {
            "grid" => {
                let f: Vec<&str> = rest.split(',').collect();
                match f.len() {
                    2 | 3 => Ok(StationSpec::Grid {
                        window: None,
                        counts: [count(f[0])?, count(f[1])?],
                        z: f.get(2).map(|t| num(t)).transpose()?,
                    }),
                    7 => {
                        let w = [num(f[0])?, num(f[1])?, num(f[2])?, num(f[3])?];
                        if w[2] < w[0] || w[3] < w[1] {
                            return Err(bad("the window's maximum is below its minimum".into()));
                        }
                        Ok(StationSpec::Grid {
                            window: Some(w),
                            counts: [count(f[4])?, count(f[5])?],
                            z: Some(num(f[6])?),
                        })
                    }
                    n => Err(bad(format!("a grid takes 2, 3 or 7 numbers, not {n}"))),
                }
            }
            "dem" => {
                // The file name may itself hold commas: the numbers are
                // the last two or three fields.
                let f: Vec<&str> = rest.rsplitn(4, ',').collect();
                let parsed = |f: &[&str]| -> Option<StationSpec> {
                    match f {
                        [c, ny, nx, file] => Some(StationSpec::Dem {
                            file: file.into(),
                            counts: [count(nx).ok()?, count(ny).ok()?],
                            clearance: num(c).ok()?,
                        }),
                        _ => None,
                    }
                };
                if let Some(spec) = parsed(&f) {
                    return Ok(spec);
                }
                let f: Vec<&str> = rest.rsplitn(3, ',').collect();
                match f.as_slice() {
                    [ny, nx, file] if !file.is_empty() => Ok(StationSpec::Dem {
                        file: (*file).into(),
                        counts: [count(nx)?, count(ny)?],
                        clearance: 1.0,
                    }),
                    _ => Err(bad("a DEM layout takes a file and 2 or 3 numbers".into())),
                }
            }
            "ground" => {
                let f: Vec<&str> = rest.split(',').collect();
                match f.len() {
                    2 | 3 => Ok(StationSpec::Ground {
                        counts: [count(f[0])?, count(f[1])?],
                        clearance: f.get(2).map(|t| num(t)).transpose()?.unwrap_or(1.0),
                    }),
                    n => Err(bad(format!(
                        "a ground layout takes 2 or 3 numbers, not {n}"
                    ))),
                }
            }
            "cells" | "spacing" => s
                .parse::<crate::grid::GridRequest>()
                .map(StationSpec::Cells)
                .map_err(|e| GravityError::Parameter {
                    what: format!("--stations `{s}`: {e}"),
                }),
            "csv" if !rest.is_empty() => Ok(StationSpec::Csv(rest.into())),
            "csv" => Err(bad("no file after `csv:`".into())),
            other => Err(bad(format!("unknown layout kind `{other}`"))),
        }
    }
}

impl StationSpec {
    /// The stations of this layout over the model box `bounds` (world
    /// coordinates), with `default_z` for a grid without an elevation;
    /// the grid is returned too when there is one (for maps). A `ground:`
    /// layout needs the model: see [`StationSpec::stations_on`].
    pub fn stations(
        &self,
        bounds: &crate::geom::Aabb,
        default_z: f64,
    ) -> Result<(Vec<DVec3>, Option<StationGrid>), GravityError> {
        self.stations_on(bounds, default_z, &|_| None)
    }

    /// [`StationSpec::stations`], with `ground` giving the elevation of
    /// the model's ground at each plan point (`None` where it has none:
    /// an error for a `ground:` layout).
    pub fn stations_on(
        &self,
        bounds: &crate::geom::Aabb,
        default_z: f64,
        ground: &Ground<'_>,
    ) -> Result<(Vec<DVec3>, Option<StationGrid>), GravityError> {
        let plan = |counts: [usize; 2]| {
            StationGrid::spanning(
                [bounds.min.x, bounds.min.y],
                [bounds.max.x, bounds.max.y],
                counts,
            )
        };
        match self {
            StationSpec::Grid { window, counts, z } => {
                let g = match window {
                    Some(w) => StationGrid::spanning([w[0], w[1]], [w[2], w[3]], *counts)?,
                    None => plan(*counts)?,
                };
                Ok((g.at_height(z.unwrap_or(default_z)), Some(g)))
            }
            StationSpec::Dem {
                file,
                counts,
                clearance,
            } => {
                let grid = crate::io::asc::read_asc(file).map_err(|e| GravityError::Parameter {
                    what: e.to_string(),
                })?;
                let dem = grid.triangulate().ok_or_else(|| GravityError::Parameter {
                    what: format!(
                        "{}: the DEM has fewer than 2×2 nodes with data; it cannot be draped on",
                        file.display()
                    ),
                })?;
                let g = plan(*counts)?;
                Ok((g.draped(&dem, *clearance)?, Some(g)))
            }
            StationSpec::Ground { counts, clearance } => {
                let g = plan(*counts)?;
                let nodes = g.nodes();
                let z = ground(&nodes).ok_or_else(|| GravityError::Parameter {
                    what: "--stations ground:...: the stations on the ground need the model (StationSpec::stations_on)".into(),
                })?;
                let stations = nodes
                    .iter()
                    .zip(z)
                    .map(|(p, z)| match z {
                        Some(z) => Ok(p.extend(z + clearance)),
                        None => Err(GravityError::Parameter {
                            what: format!(
                                "--stations ground:...: the model has no rock below ({}, {}) to put a station on",
                                p.x, p.y
                            ),
                        }),
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                Ok((stations, Some(g)))
            }
            StationSpec::Cells(req) => {
                let spec = cell_grid(req, bounds)?;
                let [nx, ny, nz] = spec.cells();
                let mut out = Vec::with_capacity(spec.len());
                for k in 0..nz {
                    for j in 0..ny {
                        for i in 0..nx {
                            out.push(spec.centre(i, j, k));
                        }
                    }
                }
                let (xs, ys) = (spec.centres(0), spec.centres(1));
                let step = |c: &[f64], e: &[f64]| {
                    if c.len() > 1 {
                        c[1] - c[0]
                    } else {
                        e[1] - e[0]
                    }
                };
                let top = StationGrid::new(
                    [xs[0], ys[0]],
                    [step(&xs, spec.edges(0)), step(&ys, spec.edges(1))],
                    [nx, ny],
                )?;
                Ok((out, Some(top)))
            }
            StationSpec::Csv(file) => Ok((read_stations(file)?, None)),
        }
    }

    /// The grid of cells of a `cells:` or `spacing:` layout over the
    /// model box `bounds`, `None` for the other layouts.
    pub fn cells(
        &self,
        bounds: &crate::geom::Aabb,
    ) -> Result<Option<crate::grid::GridSpec>, GravityError> {
        match self {
            StationSpec::Cells(req) => cell_grid(req, bounds).map(Some),
            _ => Ok(None),
        }
    }
}

fn cell_grid(
    req: &crate::grid::GridRequest,
    bounds: &crate::geom::Aabb,
) -> Result<crate::grid::GridSpec, GravityError> {
    req.spec(bounds).map_err(|e| GravityError::Parameter {
        what: format!("--stations: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn station_specs_parse_every_form() {
        let p = |s: &str| s.parse::<StationSpec>();
        assert_eq!(
            p("grid:3,4").unwrap(),
            StationSpec::Grid {
                window: None,
                counts: [3, 4],
                z: None
            }
        );
        assert_eq!(
            p("grid:0,1,10,11,3,4,-5.5").unwrap(),
            StationSpec::Grid {
                window: Some([0.0, 1.0, 10.0, 11.0]),
                counts: [3, 4],
                z: Some(-5.5)
            }
        );
        assert_eq!(
            p("dem:a,b.asc,7,8,2.5").unwrap(),
            StationSpec::Dem {
                file: "a,b.asc".into(),
                counts: [7, 8],
                clearance: 2.5
            }
        );
        assert_eq!(
            p("dem:dem.asc,7,8").unwrap(),
            StationSpec::Dem {
                file: "dem.asc".into(),
                counts: [7, 8],
                clearance: 1.0
            }
        );
        assert_eq!(p("csv:s.csv").unwrap(), StationSpec::Csv("s.csv".into()));
        assert_eq!(
            p("ground:5,6,2").unwrap(),
            StationSpec::Ground {
                counts: [5, 6],
                clearance: 2.0
            }
        );
        assert_eq!(
            p("ground:5,6").unwrap(),
            StationSpec::Ground {
                counts: [5, 6],
                clearance: 1.0
            }
        );
        assert!(p("ground:5").is_err());
        for bad in [
            "grid:0,4",
            "grid:3,4,nan",
            "grid:1,2,3,4,5",
            "grid:10,0,0,10,3,3,0",
            "dem:7,8",
            "csv:",
            "stations",
            "ring:1,2",
            "cells:4,3",
            "cells:0,3,2",
            "spacing:1,1,x",
            "cells:2,2,2,0,0,0,1,1",
        ] {
            let e = p(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--stations `{bad}`")), "{e}");
        }
    }

    #[test]
    fn a_spec_lays_out_its_stations_over_the_box() {
        let b = crate::geom::Aabb {
            min: DVec3::new(500.0, 1000.0, -50.0),
            max: DVec3::new(600.0, 1200.0, 20.0),
        };
        let spec: StationSpec = "grid:3,5".parse().unwrap();
        let (s, g) = spec.stations(&b, 120.0).unwrap();
        assert_eq!(s.len(), 15);
        assert_eq!(g.unwrap().spacing, [50.0, 50.0]);
        assert_eq!(s[14].to_array(), [600.0, 1200.0, 120.0]);
        let dir = std::env::temp_dir().join(format!("terrane-spec-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let dem = dir.join("flat.asc");
        std::fs::write(
            &dem,
            "ncols 3\nnrows 3\nxllcorner 400\nyllcorner 900\ncellsize 200\nNODATA_value -9999\n\
             30 30 30\n30 30 30\n30 30 30\n",
        )
        .unwrap();
        let spec: StationSpec = format!("dem:{},2,2,5", dem.display()).parse().unwrap();
        let (s, _) = spec.stations(&b, 0.0).unwrap();
        assert!(s.iter().all(|p| p.z == 35.0), "{s:?}");
        std::fs::remove_dir_all(&dir).unwrap();
        // The centres of a grid of cells, x fastest; the map grid is the
        // plan of one layer.
        let spec: StationSpec = "cells:2,4,7".parse().unwrap();
        let (s, g) = spec.stations(&b, 0.0).unwrap();
        assert_eq!(s.len(), 56);
        assert_eq!(s[0].to_array(), [525.0, 1025.0, -45.0]);
        assert_eq!(s[1].to_array(), [575.0, 1025.0, -45.0]);
        assert_eq!(s[55].to_array(), [575.0, 1175.0, 15.0]);
        let g = g.unwrap();
        assert_eq!(
            (g.origin, g.spacing, g.counts),
            ([525.0, 1025.0], [50.0, 50.0], [2, 4])
        );
        assert_eq!(spec.cells(&b).unwrap().unwrap().cells(), [2, 4, 7]);
        let spec: StationSpec = "spacing:50,50,10,0,0,0,100,100,10".parse().unwrap();
        assert_eq!(spec.stations(&b, 0.0).unwrap().0.len(), 4);
    }
}
