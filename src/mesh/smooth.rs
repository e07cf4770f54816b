//! Laplacian and *smart* smoothing of interior nodes (paper: "Mesh
//! Smoothing Operators", Figs 13–14, after Freitag 1997). Nodes on PLC
//! facets (outer boundary, interfaces, faults) are fixed, so the mesh keeps
//! conforming to the model. Laplacian smoothing moves each node to the
//! mean of its neighbours and can invert elements in 3D; smart smoothing
//! keeps a move only when every incident tetrahedron stays positively
//! oriented (exact `orient3d`) and their minimum dihedral angle increases.

use super::quality::{min_dihedral, Histogram};
use super::TetMesh;
use crate::geom::predicates::{orient3d_raw, Sign};
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Smoothing parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SmoothConfig {
    /// Sweeps over the interior nodes.
    pub iterations: usize,
    /// Smart (accept only improving moves) rather than plain Laplacian.
    pub smart: bool,
}

impl Default for SmoothConfig {
    fn default() -> Self {
        SmoothConfig {
            iterations: 3,
            smart: true,
        }
    }
}

/// What a smoothing pass did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SmoothReport {
    /// Moves kept.
    pub moved: usize,
    /// Moves tried and undone (smart smoothing).
    pub rejected: usize,
    /// Tetrahedra not positively oriented afterwards (Laplacian can fold).
    pub inverted: usize,
    /// Smallest dihedral angle before, degrees.
    pub min_dihedral_before: f64,
    /// Smallest dihedral angle after, degrees.
    pub min_dihedral_after: f64,
    /// Per-tetrahedron minimum dihedral angle before (5° bins).
    pub histogram_before: Histogram,
    /// The same after.
    pub histogram_after: Histogram,
}

fn histogram(mesh: &TetMesh, label: &str) -> (f64, Histogram) {
    let mins: Vec<f64> = mesh
        .tets
        .iter()
        .map(|t| min_dihedral(t.map(|v| mesh.points[v as usize])))
        .collect();
    let lo = mins.iter().copied().fold(180.0, f64::min);
    (lo, Histogram::new(label, mins, 0.0, 5.0, 15))
}

fn positive(mesh: &TetMesh, t: &[u32; 4]) -> bool {
    let p = t.map(|v| mesh.points[v as usize].to_array());
    orient3d_raw(&p[0], &p[1], &p[2], &p[3]) == Sign::Positive
}

/// Smooth the interior nodes of `mesh` in place.
///
/// ```
/// use terrane::mesh::{mesh_model, MeshBackend, MeshConfig, SmoothConfig};
/// use terrane::mesh::smooth::smooth;
/// use terrane::mesh::testing::unit_cube;
/// let (model, r) = unit_cube();
/// let cfg = MeshConfig { backend: MeshBackend::Pure, max_volume: Some(0.01), ..MeshConfig::default() };
/// let (mut mesh, _) = mesh_model(&model, &cfg).unwrap();
/// let rep = smooth(&mut mesh, &SmoothConfig::default());
/// assert_eq!(rep.inverted, 0);
/// assert!(rep.min_dihedral_after >= rep.min_dihedral_before);
/// assert!((mesh.region_volume(r) - 1.0).abs() < 1e-12);
/// ```
pub fn smooth(mesh: &mut TetMesh, cfg: &SmoothConfig) -> SmoothReport {
    let (min_before, before) = histogram(mesh, "minimum dihedral angle before smoothing");
    let n = mesh.points.len();
    let fixed = mesh.boundary_nodes();
    let mut incident: Vec<Vec<u32>> = vec![Vec::new(); n];
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (c, t) in mesh.tets.iter().enumerate() {
        for i in 0..4 {
            incident[t[i] as usize].push(c as u32);
            for j in 0..4 {
                if i != j {
                    neighbours[t[i] as usize].push(t[j]);
                }
            }
        }
    }
    for nb in &mut neighbours {
        nb.sort_unstable();
        nb.dedup();
    }
    let (mut moved, mut rejected) = (0, 0);
    for _ in 0..cfg.iterations {
        for v in 0..n {
            if fixed[v] || neighbours[v].is_empty() {
                continue;
            }
            let target = neighbours[v]
                .iter()
                .map(|&w| mesh.points[w as usize])
                .sum::<DVec3>()
                / neighbours[v].len() as f64;
            let old = mesh.points[v];
            if !cfg.smart {
                mesh.points[v] = target;
                moved += 1;
                continue;
            }
            let star_min = |m: &TetMesh| {
                incident[v]
                    .iter()
                    .map(|&c| min_dihedral(m.tets[c as usize].map(|x| m.points[x as usize])))
                    .fold(180.0, f64::min)
            };
            let was = star_min(mesh);
            mesh.points[v] = target;
            let valid = incident[v]
                .iter()
                .all(|&c| positive(mesh, &mesh.tets[c as usize]));
            if valid && star_min(mesh) > was {
                moved += 1;
            } else {
                mesh.points[v] = old;
                rejected += 1;
            }
        }
    }
    let inverted = mesh.tets.iter().filter(|t| !positive(mesh, t)).count();
    let (min_after, after) = histogram(mesh, "minimum dihedral angle after smoothing");
    SmoothReport {
        moved,
        rejected,
        inverted,
        min_dihedral_before: min_before,
        min_dihedral_after: min_after,
        histogram_before: before,
        histogram_after: after,
    }
}
