//! Interface point clouds without orientations (horizons picked in
//! seismic, LoopStructural `val` points, GemPy surface points): normals by
//! local PCA, oriented consistently, then rule (c).
//!
//! * The normal at a point is the eigenvector of the smallest eigenvalue of
//!   the covariance of its `k` nearest neighbours (itself included), found
//!   with an R*-tree (`rstar`) and computed relative to the neighbourhood's
//!   centroid, so UTM coordinates lose nothing. A neighbourhood whose two
//!   smallest eigenvalues are both negligible (collinear points) gives no
//!   normal and its point is reported.
//! * PCA gives no sign. Signs are made consistent by propagating along a
//!   maximum-alignment spanning tree of the k-nearest-neighbour graph
//!   (Hoppe et al. 1992), then each connected part is turned so that the
//!   normals point to the younger side: toward the younger data of the
//!   stratigraphic order, away from the older, or up when the cloud is the
//!   only interface.
//! * Each point then gives a pair at ±δ along its normal, the younger
//!   formation on the positive side (rule (c), Fig. 2c).
//!
//! ```
//! use terrane::discretize::pointcloud::pca_normals;
//! use glam::DVec3;
//! let mut pts = Vec::new();
//! for i in 0..6 { for j in 0..6 { pts.push(DVec3::new(i as f64, j as f64, 0.5 * i as f64)); } }
//! let n = pca_normals(&pts, 8, |_| DVec3::Z);
//! let truth = DVec3::new(-0.5, 0.0, 1.0).normalize();
//! assert!(n.iter().all(|n| n.unwrap().angle_between(truth) < 1e-9));
//! ```

use glam::{DMat3, DVec3};
use rstar::primitives::GeomWithData;
use rstar::RTree;
use std::collections::BTreeMap;

use super::orientation::rank;
use super::{Ctx, DiscretizeError, Element, FixedElement, PairSample, Rule, Side, Site, Skipped};
use crate::data::{Contact, PointObservation};
use crate::geom::LocalFrame;

/// Parameters of the point-cloud rule.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Neighbours of each PCA fit (the point included), at least 3;
    /// a source's `k` overrides it.
    pub k: usize,
    /// Smallest number of points a cloud needs for PCA normals; smaller
    /// groups of contact points are reported and skipped.
    pub min_points: usize,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            k: 12,
            min_points: 4,
        }
    }
}

/// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi
/// rotations: eigenvalues ascending, with their unit eigenvectors.
// Index loops mirror the textbook rotation formulas (Numerical Recipes §11.1).
#[allow(clippy::needless_range_loop)]
pub fn symmetric_eigen(m: DMat3) -> ([f64; 3], [DVec3; 3]) {
    let mut a = m.to_cols_array_2d();
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..64 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let scale = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= 1e-300 || off <= f64::EPSILON * 1e-3 * scale {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for k in 0..3 {
                let (akp, akq) = (a[k][p], a[k][q]);
                a[k][p] = c * akp - s * akq;
                a[k][q] = s * akp + c * akq;
            }
            for k in 0..3 {
                let (apk, aqk) = (a[p][k], a[q][k]);
                a[p][k] = c * apk - s * aqk;
                a[q][k] = s * apk + c * aqk;
            }
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let mut idx = [0usize, 1, 2];
    idx.sort_by(|&i, &j| a[i][i].total_cmp(&a[j][j]));
    let vals = idx.map(|i| a[i][i]);
    let vecs = idx.map(|i| DVec3::new(v[0][i], v[1][i], v[2][i]).normalize());
    (vals, vecs)
}

/// Unoriented PCA normals of `points` over `k` nearest neighbours, made
/// consistent along the neighbour graph and turned, per connected part,
/// to agree with `reference(p)` (the expected direction at `p`).
pub fn pca_normals(
    points: &[DVec3],
    k: usize,
    reference: impl Fn(DVec3) -> DVec3,
) -> Vec<Option<DVec3>> {
    let n = points.len();
    if n < 3 {
        return vec![None; n];
    }
    let frame = LocalFrame::around(points);
    let local: Vec<DVec3> = points.iter().map(|&p| frame.to_local(p)).collect();
    let tree: RTree<GeomWithData<[f64; 3], usize>> = RTree::bulk_load(
        local
            .iter()
            .enumerate()
            .map(|(i, p)| GeomWithData::new(p.to_array(), i))
            .collect(),
    );
    let k = k.clamp(3, n);
    let mut knn: Vec<Vec<usize>> = Vec::with_capacity(n);
    let mut normals: Vec<Option<DVec3>> = Vec::with_capacity(n);
    for p in &local {
        let nb: Vec<usize> = tree
            .nearest_neighbor_iter(&p.to_array())
            .take(k)
            .map(|g| g.data)
            .collect();
        let c = nb.iter().map(|&i| local[i]).sum::<DVec3>() / nb.len() as f64;
        let mut cov = DMat3::ZERO;
        for &i in &nb {
            let d = local[i] - c;
            cov += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
        }
        let (vals, vecs) = symmetric_eigen(cov);
        // Collinear neighbourhood: the plane is not determined.
        let ok = vals[2] > 0.0 && vals[1] > 1e-10 * vals[2];
        normals.push(ok.then_some(vecs[0]));
        knn.push(nb);
    }
    orient(&mut normals, &knn, points, reference);
    normals
}

/// Consistent signs by a maximum-alignment spanning tree (Prim's
/// algorithm on weight `1 − |nᵢ·nⱼ|` over the symmetrised neighbour graph).
fn orient(
    normals: &mut [Option<DVec3>],
    knn: &[Vec<usize>],
    points: &[DVec3],
    reference: impl Fn(DVec3) -> DVec3,
) {
    let n = normals.len();
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, nb) in knn.iter().enumerate() {
        for &j in nb {
            if i != j && normals[i].is_some() && normals[j].is_some() {
                adj[i].push(j);
                adj[j].push(i);
            }
        }
    }
    let mut done = vec![false; n];
    for seed in 0..n {
        if done[seed] || normals[seed].is_none() {
            continue;
        }
        let mut part = vec![seed];
        done[seed] = true;
        // Max-heap on alignment via ordered keys.
        let mut heap: BTreeMap<(u64, usize, usize), ()> = BTreeMap::new();
        let push = |heap: &mut BTreeMap<(u64, usize, usize), ()>,
                    from: usize,
                    normals: &[Option<DVec3>]| {
            for &to in &adj[from] {
                if let (Some(a), Some(b)) = (normals[from], normals[to]) {
                    let w = 1.0 - a.dot(b).abs();
                    heap.insert((w.max(0.0).to_bits(), to, from), ());
                }
            }
        };
        push(&mut heap, seed, normals);
        while let Some(((_, to, from), ())) = heap.pop_first() {
            if done[to] {
                continue;
            }
            done[to] = true;
            if let (Some(a), Some(b)) = (normals[from], normals[to]) {
                if a.dot(b) < 0.0 {
                    normals[to] = Some(-b);
                }
            }
            part.push(to);
            push(&mut heap, to, normals);
        }
        let vote: f64 = part
            .iter()
            .map(|&i| normals[i].map_or(0.0, |nv| nv.dot(reference(points[i]))))
            .sum();
        if vote < 0.0 {
            for &i in &part {
                normals[i] = normals[i].map(|v| -v);
            }
        }
    }
}

/// One cloud: the contact points of one contact from one source.
pub(crate) struct Cloud<'a> {
    pub contact: Contact,
    pub points: Vec<&'a PointObservation>,
}

/// Pairs for every cloud; clouds too small or degenerate points go to
/// `skipped`.
pub(crate) fn elements(
    ctx: &Ctx,
    clouds: &[Cloud],
    out: &mut Vec<Box<dyn Element>>,
    skipped: &mut Vec<Skipped>,
) -> Result<(), DiscretizeError> {
    let t = ctx.formations;
    // Centroids of every cloud and interface surface, with the ranks of
    // their two formations, for the stratigraphic sign.
    let mut data: Vec<(DVec3, i64, i64)> = clouds
        .iter()
        .map(|c| {
            let p = c.points.iter().map(|p| p.position).sum::<DVec3>() / c.points.len() as f64;
            let (ra, rb) = (rank(t, c.contact.above), rank(t, c.contact.below));
            (p, ra.min(rb), ra.max(rb))
        })
        .collect();
    for s in &ctx.data.surfaces {
        if let crate::data::SurfaceKind::Interface(c) = s.kind {
            if let Some(b) = crate::geom::Aabb::from_points(&s.mesh.vertices) {
                let (ra, rb) = (rank(t, c.above), rank(t, c.below));
                data.push((b.center(), ra.min(rb), ra.max(rb)));
            }
        }
    }
    for (ci, c) in clouds.iter().enumerate() {
        let first = &c.points[0].provenance;
        if c.points.len() < ctx.cfg.pointcloud.min_points.max(3) {
            for p in &c.points {
                skipped.push(Skipped {
                    observation: p.provenance.clone(),
                    reason: format!(
                        "contact point with no orientation within reach, in a group of {} (fewer than {} points for a PCA normal); add an orientation measurement near it or more points on the contact",
                        c.points.len(),
                        ctx.cfg.pointcloud.min_points.max(3)
                    ),
                });
            }
            continue;
        }
        let sampling = ctx.sampling(first, 0.0)?;
        let (ra, rb) = (rank(t, c.contact.above), rank(t, c.contact.below));
        let (young, old) = if ra <= rb {
            (c.contact.above, c.contact.below)
        } else {
            (c.contact.below, c.contact.above)
        };
        let (ry, ro) = (ra.min(rb), ra.max(rb));
        let younger: Vec<DVec3> = data
            .iter()
            .enumerate()
            .filter(|&(j, d)| j != ci && d.2 <= ry)
            .map(|(_, d)| d.0)
            .collect();
        let older: Vec<DVec3> = data
            .iter()
            .enumerate()
            .filter(|&(j, d)| j != ci && d.1 >= ro)
            .map(|(_, d)| d.0)
            .collect();
        let nearest = |set: &[DVec3], p: DVec3| {
            set.iter().copied().min_by(|a, b| {
                (*a - p)
                    .length_squared()
                    .total_cmp(&(*b - p).length_squared())
            })
        };
        let reference = |p: DVec3| match (nearest(&younger, p), nearest(&older, p)) {
            (Some(y), _) => (y - p).normalize_or_zero(),
            (None, Some(o)) => (p - o).normalize_or_zero(),
            (None, None) => DVec3::Z,
        };
        let positions: Vec<DVec3> = c.points.iter().map(|p| p.position).collect();
        let normals = pca_normals(&positions, sampling.k, reference);
        for (p, n) in c.points.iter().zip(normals) {
            let Some(n) = n else {
                skipped.push(Skipped {
                    observation: p.provenance.clone(),
                    reason: "its nearest neighbours on the contact are collinear, so PCA gives no normal; add points off that line or an orientation".into(),
                });
                continue;
            };
            let s = PairSample {
                base: p.position,
                dir: n,
                delta: sampling.delta,
            };
            let site = |position, formation, side: Side| Site {
                position,
                formation,
                rule: Rule::PointCloud,
                observation: p.provenance.clone(),
                side: Some(side),
            };
            out.push(Box::new(FixedElement {
                name: "contact point".into(),
                provenance: p.provenance.clone(),
                sites: vec![
                    site(s.plus(), young, Side::Plus),
                    site(s.minus(), old, Side::Minus),
                ],
                links: vec![[0, 1]],
            }));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobi_diagonalises() {
        let m = DMat3::from_cols(
            DVec3::new(4.0, 1.0, 0.5),
            DVec3::new(1.0, 3.0, 0.2),
            DVec3::new(0.5, 0.2, 1.0),
        );
        let (vals, vecs) = symmetric_eigen(m);
        assert!(vals[0] <= vals[1] && vals[1] <= vals[2]);
        for (l, v) in vals.iter().zip(vecs) {
            assert!((m * v - v * *l).length() < 1e-12);
        }
    }
}
