//! Smoothing of 2-D triangle meshes (MMT "Mesh Smoothing Operators",
//! Figs. 13–16): Laplacian (each free node to the mean of its
//! neighbours) and smart smoothing (Freitag 1997: the same move, kept
//! only when the smallest angle of the triangles around the node grows).
//! Boundary nodes stay; a move that would turn a triangle over (exact
//! orientation) is not made, so the mesh stays valid.

use glam::DVec2;

use super::tri2d::{orient, TriMesh2};

/// What a smoothing did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SmoothStats {
    /// Sweeps run.
    pub sweeps: usize,
    /// Node moves made.
    pub moved: usize,
    /// Moves refused (a triangle would turn over, or smart smoothing
    /// would not gain).
    pub refused: usize,
    /// Smallest triangle angle before and after (degrees).
    pub min_angle: [f64; 2],
    /// Mean of the triangles' smallest angles before and after.
    pub mean_min_angle: [f64; 2],
}

/// The smallest angle of triangle `t` (degrees).
fn min_angle(m: &TriMesh2, t: &[u32; 3]) -> f64 {
    let p = t.map(|i| m.points[i as usize]);
    let mut best = f64::INFINITY;
    for k in 0..3 {
        let (a, b, c) = (p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
        let (u, v) = (b - a, c - a);
        let ang = u.perp_dot(v).abs().atan2(u.dot(v));
        best = best.min(ang);
    }
    best.to_degrees()
}

/// The smallest angle of every triangle (degrees).
pub fn min_angles(m: &TriMesh2) -> Vec<f64> {
    m.triangles.iter().map(|t| min_angle(m, t)).collect()
}

/// Counts of `angles` in bins of `width` degrees from 0 to 60 (the last
/// bin holds 60).
///
/// ```
/// use terrane::lattice::smooth2d::histogram;
/// assert_eq!(histogram(&[10.0, 44.0, 45.0, 60.0], 15.0), vec![1, 0, 1, 2]);
/// ```
pub fn histogram(angles: &[f64], width: f64) -> Vec<usize> {
    let n = (60.0 / width).ceil() as usize;
    let mut h = vec![0; n];
    for &a in angles {
        let k = ((a / width).floor() as usize).min(n - 1);
        h[k] += 1;
    }
    h
}

/// Triangles around each node.
fn stars(m: &TriMesh2) -> Vec<Vec<u32>> {
    let mut s = vec![Vec::new(); m.points.len()];
    for (i, t) in m.triangles.iter().enumerate() {
        for &v in t {
            s[v as usize].push(i as u32);
        }
    }
    s
}

fn summary(m: &TriMesh2) -> (f64, f64) {
    let a = min_angles(m);
    let min = a.iter().copied().fold(f64::INFINITY, f64::min);
    let mean = a.iter().sum::<f64>() / a.len().max(1) as f64;
    (min, mean)
}

/// One rule of accepting a move.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Rule {
    Laplacian,
    Smart,
}

fn run(m: &mut TriMesh2, sweeps: usize, rule: Rule) -> SmoothStats {
    let (min0, mean0) = summary(m);
    let star = stars(m);
    let mut stats = SmoothStats {
        sweeps,
        ..SmoothStats::default()
    };
    for _ in 0..sweeps {
        for (v, around) in star.iter().enumerate() {
            if m.fixed[v] || around.is_empty() {
                continue;
            }
            // The neighbours: the other nodes of the star's triangles.
            let mut sum = DVec2::ZERO;
            let mut n = 0usize;
            for &t in around {
                for &w in &m.triangles[t as usize] {
                    if w as usize != v {
                        sum += m.points[w as usize];
                        n += 1;
                    }
                }
            }
            // Each neighbour of an interior node is counted twice (two
            // triangles share each spoke), so the mean is unbiased.
            let target = sum / n as f64;
            let old = m.points[v];
            let before = around
                .iter()
                .map(|&t| min_angle(m, &m.triangles[t as usize]))
                .fold(f64::INFINITY, f64::min);
            m.points[v] = target;
            let valid = around
                .iter()
                .all(|&t| orient(m, &m.triangles[t as usize]) > 0.0);
            let gain = rule == Rule::Laplacian
                || around
                    .iter()
                    .map(|&t| min_angle(m, &m.triangles[t as usize]))
                    .fold(f64::INFINITY, f64::min)
                    > before;
            if valid && gain {
                stats.moved += 1;
            } else {
                m.points[v] = old;
                stats.refused += 1;
            }
        }
    }
    let (min1, mean1) = summary(m);
    stats.min_angle = [min0, min1];
    stats.mean_min_angle = [mean0, mean1];
    stats
}

/// Laplacian smoothing, `sweeps` passes over the free nodes in order;
/// moves that would turn a triangle over are not made.
pub fn laplacian(m: &mut TriMesh2, sweeps: usize) -> SmoothStats {
    run(m, sweeps, Rule::Laplacian)
}

/// Smart smoothing: a Laplacian move is made only when the smallest
/// angle of the node's triangles grows (and none turns over).
pub fn smart(m: &mut TriMesh2, sweeps: usize) -> SmoothStats {
    run(m, sweeps, Rule::Smart)
}
