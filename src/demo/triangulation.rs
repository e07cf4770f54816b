//! The triangulation demo: a synthetic site set in UTM coordinates, triangulated
//! by every back end of the build, with statistics and an agreement check.
//!
//! The site set imitates what discretisation produces from field data
//! (Courrioux et al. 2001, §3.1): pairs of sites straddling three folded
//! horizons sampled on a regular survey grid (co-planar and co-circular
//! points abound), sites along three vertical drill holes, and scattered
//! interior sites, all offset to UTM zone coordinates.
//!
//! ```
//! let sites = terrane::demo::demo_sites(2_000);
//! let report = terrane::demo::run(&sites, &terrane::delaunay::Backend::all()).unwrap();
//! assert!(report.agree);
//! print!("{report}");
//! ```

use crate::delaunay::pure::order::SplitMix64;
use crate::delaunay::{Backend, DVec3, DelaunayError, Tetrahedralization, VoronoiDiagram};
use std::fmt;
use std::time::{Duration, Instant};

/// UTM-like origin of the demo (metres): coordinates of order 10^6–10^7.
pub const DEMO_ORIGIN: DVec3 = DVec3::new(548_000.0, 7_820_000.0, -9_000.0);

/// About `n` demo sites (at least a few hundred).
pub fn demo_sites(n: usize) -> Vec<DVec3> {
    let n = n.max(300);
    let mut rng = SplitMix64(0xDE30);
    let mut u = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
    let mut sites = Vec::with_capacity(n + 64);
    // Horizons on a 2 km × 2 km grid with 25 % of the budget each, two
    // sites (±2 m) per grid node: a contact known precisely.
    let per_horizon = n / 4 / 2;
    let side = (per_horizon as f64).sqrt().max(2.0) as usize;
    let step = 2_000.0 / (side - 1) as f64;
    for (h, depth) in [300.0, 600.0, 900.0].into_iter().enumerate() {
        for i in 0..side {
            for j in 0..side {
                // Survey grids are in whole metres.
                let (x, y) = ((i as f64 * step).round(), (j as f64 * step).round());
                let fold = 80.0 * (x / 700.0 + h as f64).sin() * (y / 900.0).cos();
                let z = 1_000.0 - depth + fold;
                for dz in [-2.0, 2.0] {
                    sites.push(DEMO_ORIGIN + DVec3::new(x, y, (z + dz).round()));
                }
            }
        }
    }
    // Drill holes: a site every 5 m down three vertical holes.
    for (hx, hy) in [(400.0, 500.0), (1_200.0, 900.0), (1_700.0, 1_500.0)] {
        for k in 0..200 {
            sites.push(DEMO_ORIGIN + DVec3::new(hx, hy, 1_000.0 - 5.0 * k as f64));
        }
    }
    while sites.len() < n {
        sites.push(DEMO_ORIGIN + DVec3::new(2_000.0 * u(), 2_000.0 * u(), 1_000.0 * u()));
    }
    sites
}

/// Statistics of one back end's run.
#[derive(Clone, Debug)]
pub struct BackendRun {
    /// Back-end name.
    pub backend: &'static str,
    /// Build time (bulk insertion).
    pub build: Duration,
    /// The result.
    pub mesh: Tetrahedralization,
}

/// What the demo measured.
#[derive(Clone, Debug)]
pub struct DemoReport {
    /// Number of sites given.
    pub sites: usize,
    /// One run per back end.
    pub runs: Vec<BackendRun>,
    /// Bounded Voronoi cells (of the first back end's result).
    pub bounded_cells: usize,
    /// Voronoi faces.
    pub voronoi_faces: usize,
    /// True when all back ends returned the same set of tetrahedra.
    pub agree: bool,
}

/// Triangulate `sites` with each back end, check each result exactly, and
/// build the Voronoi dual.
pub fn run(sites: &[DVec3], backends: &[Backend]) -> Result<DemoReport, DelaunayError> {
    let mut runs = Vec::new();
    for &b in backends {
        let t0 = Instant::now();
        let tri = b.build(sites)?;
        let build = t0.elapsed();
        let mesh = tri.snapshot()?;
        mesh.check_delaunay().map_err(|e| {
            DelaunayError::Native(format!("{} result failed its check: {e}", b.name()))
        })?;
        runs.push(BackendRun {
            backend: b.name(),
            build,
            mesh,
        });
    }
    let agree = runs
        .windows(2)
        .all(|w| w[0].mesh.canonical_cells() == w[1].mesh.canonical_cells());
    let (bounded_cells, voronoi_faces) = runs
        .first()
        .map(|r| {
            let vd = VoronoiDiagram::from_tetrahedralization(&r.mesh);
            (
                vd.cells.iter().filter(|c| c.bounded).count(),
                vd.faces.len(),
            )
        })
        .unwrap_or((0, 0));
    Ok(DemoReport {
        sites: sites.len(),
        runs,
        bounded_cells,
        voronoi_faces,
        agree,
    })
}

impl fmt::Display for DemoReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "terrane demo: Delaunay tetrahedralisation of {} built-in sites (UTM frame)",
            self.sites
        )?;
        writeln!(
            f,
            "{:<8} {:>10} {:>10} {:>8} {:>10} {:>16} {:>14}",
            "backend", "vertices", "cells", "hull", "build ms", "volume m3", "empty-sphere"
        )?;
        for r in &self.runs {
            writeln!(
                f,
                "{:<8} {:>10} {:>10} {:>8} {:>10.1} {:>16.1} {:>14}",
                r.backend,
                r.mesh.num_vertices(),
                r.mesh.num_cells(),
                r.mesh.hull_facets().len(),
                r.build.as_secs_f64() * 1e3,
                r.mesh.volume(),
                "exact ok"
            )?;
        }
        writeln!(
            f,
            "voronoi: {} faces, {} bounded cells",
            self.voronoi_faces, self.bounded_cells
        )?;
        if self.runs.len() > 1 {
            writeln!(
                f,
                "back ends agree on every tetrahedron: {}",
                if self.agree { "yes" } else { "NO" }
            )?;
        }
        Ok(())
    }
}
