//! Element quality: dihedral angles, radius–edge ratio, volumes, and their
//! histograms (the paper's Fig. 14 is the minimum-angle histogram before
//! and after smoothing).

use super::{PureReport, TetMesh};
use crate::geom::{circumcenter, tet_volume};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Circumradius over shortest edge: √(3/8) ≈ 0.612 for the regular
/// tetrahedron, large for needles and caps, infinite when flat. Slivers
/// (four nearly co-circular points) can have a small ratio, which is why
/// dihedral angles are reported too.
///
/// ```
/// use glam::DVec3;
/// use terrane::mesh::quality::radius_edge;
/// let s = 0.5f64.sqrt();
/// let regular = [DVec3::new(1.0, 0.0, -s), DVec3::new(-1.0, 0.0, -s), DVec3::new(0.0, 1.0, s), DVec3::new(0.0, -1.0, s)];
/// assert!((radius_edge(regular) - (3.0f64 / 8.0).sqrt()).abs() < 1e-12);
/// ```
pub fn radius_edge(p: [DVec3; 4]) -> f64 {
    let Some(c) = circumcenter(p[0], p[1], p[2], p[3]) else {
        return f64::INFINITY;
    };
    let r = (c - p[0]).length();
    let mut lmin = f64::INFINITY;
    for i in 0..4 {
        for j in i + 1..4 {
            lmin = lmin.min((p[i] - p[j]).length());
        }
    }
    r / lmin
}

/// The six dihedral angles of a tetrahedron, in degrees, at edges
/// (01, 02, 03, 12, 13, 23).
///
/// ```
/// use glam::DVec3;
/// use terrane::mesh::quality::dihedral_angles;
/// let a = dihedral_angles([DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z]);
/// assert!((a[0] - 90.0).abs() < 1e-12); // edge 01: faces 012 and 013 are orthogonal
/// ```
pub fn dihedral_angles(p: [DVec3; 4]) -> [f64; 6] {
    // Outward normal of the face opposite vertex k.
    let faces = crate::delaunay::mesh::FACET_VERTICES;
    let n: Vec<DVec3> = faces
        .iter()
        .map(|f| {
            let (a, b, c) = (p[f[0]], p[f[1]], p[f[2]]);
            (b - a).cross(c - a).normalize_or_zero()
        })
        .collect();
    let mut out = [0.0; 6];
    let mut e = 0;
    for i in 0..4 {
        for j in i + 1..4 {
            // The faces through edge ij are those opposite the other two.
            let (k, l) = match (i, j) {
                (0, 1) => (2, 3),
                (0, 2) => (1, 3),
                (0, 3) => (1, 2),
                (1, 2) => (0, 3),
                (1, 3) => (0, 2),
                _ => (0, 1),
            };
            out[e] = (-n[k].dot(n[l])).clamp(-1.0, 1.0).acos().to_degrees();
            e += 1;
        }
    }
    out
}

/// The smallest dihedral angle of a tetrahedron, degrees.
pub fn min_dihedral(p: [DVec3; 4]) -> f64 {
    dihedral_angles(p).into_iter().fold(180.0, f64::min)
}

/// Counts in equal bins from `lo`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    /// Left edge of the first bin.
    pub lo: f64,
    /// Bin width.
    pub width: f64,
    /// Counts per bin (values beyond the last bin go into it).
    pub counts: Vec<usize>,
    /// Label of the quantity (for printing).
    pub label: String,
}

impl Histogram {
    /// A histogram of `values` with `bins` bins of `width` from `lo`.
    ///
    /// ```
    /// use terrane::mesh::Histogram;
    /// let h = Histogram::new("x", [0.5, 1.5, 1.7, 9.0], 0.0, 1.0, 3);
    /// assert_eq!(h.counts, vec![1, 2, 1]);
    /// ```
    pub fn new(
        label: &str,
        values: impl IntoIterator<Item = f64>,
        lo: f64,
        width: f64,
        bins: usize,
    ) -> Histogram {
        let mut counts = vec![0; bins];
        for v in values {
            let k = ((v - lo) / width).floor();
            let k = if k.is_nan() || k < 0.0 {
                0
            } else {
                (k as usize).min(bins - 1)
            };
            counts[k] += 1;
        }
        Histogram {
            lo,
            width,
            counts,
            label: label.to_string(),
        }
    }
}

impl fmt::Display for Histogram {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let max = self.counts.iter().copied().max().unwrap_or(0).max(1);
        writeln!(f, "{}", self.label)?;
        for (k, &c) in self.counts.iter().enumerate() {
            let a = self.lo + k as f64 * self.width;
            let bar = "#".repeat((c * 40).div_ceil(max));
            writeln!(f, "  {:>8.3} – {:>8.3} {:>8} {}", a, a + self.width, c, bar)?;
        }
        Ok(())
    }
}

/// Quality statistics of a mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshQuality {
    /// Smallest dihedral angle, degrees.
    pub min_dihedral: f64,
    /// Largest dihedral angle, degrees.
    pub max_dihedral: f64,
    /// Mean of the per-tetrahedron minimum dihedral angle.
    pub mean_min_dihedral: f64,
    /// Largest radius–edge ratio.
    pub max_radius_edge: f64,
    /// Mean radius–edge ratio.
    pub mean_radius_edge: f64,
    /// Smallest tetrahedron volume.
    pub min_volume: f64,
    /// Largest tetrahedron volume.
    pub max_volume: f64,
    /// Per-tetrahedron minimum dihedral angle, 5° bins from 0 to 75°.
    pub min_dihedral_histogram: Histogram,
    /// Radius–edge ratio, 0.25 bins from 0.5 to 3.
    pub radius_edge_histogram: Histogram,
    /// log10 of the volume, 10 bins between the smallest and largest.
    pub volume_histogram: Histogram,
}

impl MeshQuality {
    /// Statistics of `mesh`.
    pub fn of(mesh: &TetMesh) -> MeshQuality {
        let mut min_d = 180.0f64;
        let mut max_d = 0.0f64;
        let mut mins = Vec::with_capacity(mesh.tets.len());
        let mut ratios = Vec::with_capacity(mesh.tets.len());
        let mut vols = Vec::with_capacity(mesh.tets.len());
        for t in &mesh.tets {
            let p = t.map(|v| mesh.points[v as usize]);
            let a = dihedral_angles(p);
            let lo = a.iter().copied().fold(180.0, f64::min);
            min_d = min_d.min(lo);
            max_d = max_d.max(a.iter().copied().fold(0.0, f64::max));
            mins.push(lo);
            ratios.push(radius_edge(p));
            vols.push(tet_volume(p[0], p[1], p[2], p[3]));
        }
        let n = mesh.tets.len().max(1) as f64;
        let vmin = vols.iter().copied().fold(f64::INFINITY, f64::min);
        let vmax = vols.iter().copied().fold(0.0, f64::max);
        let (l0, l1) = (
            vmin.max(f64::MIN_POSITIVE).log10(),
            vmax.max(f64::MIN_POSITIVE).log10(),
        );
        let w = ((l1 - l0) / 10.0).max(1e-12);
        MeshQuality {
            min_dihedral: min_d,
            max_dihedral: max_d,
            mean_min_dihedral: mins.iter().sum::<f64>() / n,
            max_radius_edge: ratios.iter().copied().fold(0.0, f64::max),
            mean_radius_edge: ratios.iter().sum::<f64>() / n,
            min_volume: vmin,
            max_volume: vmax,
            min_dihedral_histogram: Histogram::new(
                "minimum dihedral angle per tetrahedron (degrees)",
                mins,
                0.0,
                5.0,
                15,
            ),
            radius_edge_histogram: Histogram::new("radius-edge ratio", ratios, 0.5, 0.25, 10),
            volume_histogram: Histogram::new(
                "log10 tetrahedron volume",
                vols.iter().map(|v| v.max(f64::MIN_POSITIVE).log10()),
                l0,
                w,
                10,
            ),
        }
    }
}

impl fmt::Display for MeshQuality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "dihedral angles {:.2}° – {:.2}° (mean per-tet minimum {:.2}°)",
            self.min_dihedral, self.max_dihedral, self.mean_min_dihedral
        )?;
        writeln!(
            f,
            "radius-edge ratio max {:.3}, mean {:.3}",
            self.max_radius_edge, self.mean_radius_edge
        )?;
        writeln!(
            f,
            "volume {:.3e} – {:.3e}",
            self.min_volume, self.max_volume
        )?;
        write!(f, "{}", self.min_dihedral_histogram)?;
        write!(f, "{}", self.radius_edge_histogram)?;
        write!(f, "{}", self.volume_histogram)
    }
}

/// What [`super::mesh_model`] returns next to the mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QualityReport {
    /// `native` or `pure`.
    pub backend: String,
    /// Meshing time (validation included), seconds.
    pub seconds: f64,
    /// Mesh vertices.
    pub points: usize,
    /// Vertices that are not PLC points.
    pub steiner_points: usize,
    /// Tetrahedra.
    pub tets: usize,
    /// Regions meshed.
    pub regions: usize,
    /// Element quality.
    pub quality: MeshQuality,
    /// What the pure mesher did (pure back end only).
    pub pure: Option<PureReport>,
    /// TetGen's refinement stopped at its Steiner cap (native back end:
    /// [`super::MeshConfig::max_steiner_per_input`]); the pure mesher
    /// reports its own caps in [`PureReport`].
    #[serde(default)]
    pub capped: bool,
    /// Tetrahedra above the radius–edge bound, when one was set.
    #[serde(default)]
    pub above_bound: usize,
    /// Flat cells left with two faces on one facet
    /// ([`super::conform::flat`]: both back ends' meshes are repaired by
    /// a 3–2 flip where one exists).
    #[serde(default)]
    pub facet_slivers: usize,
}

impl fmt::Display for QualityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} mesher: {} tetrahedra, {} points ({} Steiner), {} regions in {:.3} s",
            self.backend, self.tets, self.points, self.steiner_points, self.regions, self.seconds
        )?;
        if self.capped {
            writeln!(
                f,
                "refinement stopped at the Steiner cap (--max-steiner): {} tets still above the radius-edge bound",
                self.above_bound
            )?;
        }
        if self.facet_slivers > 0 {
            writeln!(
                f,
                "{} flat cells left with two faces on one facet (no 3-2 flip removes them)",
                self.facet_slivers
            )?;
        }
        if let Some(p) = self.pure.as_ref().filter(|p| p.lattice_points > 0) {
            writeln!(
                f,
                "lattice points grown from: {} (inside the regions, half a spacing clear of the boundary)",
                p.lattice_points
            )?;
        }
        if let Some(p) = &self.pure {
            writeln!(
                f,
                "Steiner points: {} on segments, {} in facets, {} in regions; {} refinement rounds{}",
                p.segment_points,
                p.facet_points,
                p.volume_points,
                p.refinement_rounds,
                if p.bad_cells_left == 0 {
                    String::new()
                } else if p.capped {
                    format!(
                        "; refinement stopped at the Steiner or round cap: {} tets still above the bounds",
                        p.bad_cells_left
                    )
                } else {
                    format!(
                        "; refinement stopped by the small-feature rules: {} tets still above the bounds ({} kept by the rules)",
                        p.bad_cells_left, p.rejected_cells
                    )
                }
            )?;
            if p.sliver_rounds > 0 {
                writeln!(
                    f,
                    "sliver removal: {} rounds, {} points in regions, {} boundary splits, {} cells below the dihedral bound left{}",
                    p.sliver_rounds,
                    p.sliver_points,
                    p.sliver_splits,
                    p.slivers_left,
                    if p.sliver_capped { " (stopped at the cap)" } else { "" }
                )?;
            }
            if p.facet_slivers_removed + p.facet_slivers_left > 0 {
                writeln!(
                    f,
                    "flat cells on facets (co-circular facet points): {} flipped away, {} left",
                    p.facet_slivers_removed, p.facet_slivers_left
                )?;
            }
        }
        write!(f, "{}", self.quality)
    }
}
