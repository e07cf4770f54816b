//! Sampling of the truth and of the model: true contacts by bisection
//! along lattice lines, local PCA planes, the model's contact triangles,
//! distance statistics and the seeded generator everything draws from.

use super::Truth;
use crate::data::FormationId;
use crate::topology::{FaceKind, Model, RegionId};
use glam::{DMat3, DVec3};
use rayon::prelude::*;
use rstar::{PointDistance, RTree, RTreeObject, AABB};
use std::collections::BTreeMap;

/// An unordered pair of formations, smaller id first.
pub type Pair = (FormationId, FormationId);

/// The pair of `a` and `b`, smaller id first.
pub fn pair(a: FormationId, b: FormationId) -> Pair {
    (a.min(b), a.max(b))
}

/// SplitMix64: a seeded generator whose streams are cheap to split by
/// index, so parallel sampling does not depend on the thread count.
#[derive(Clone, Copy, Debug)]
pub struct Rng(u64);

impl Rng {
    /// The stream `index` of `seed`.
    pub fn new(seed: u64, index: u64) -> Rng {
        let mut r = Rng(seed ^ index.wrapping_mul(0xA24B_AED4_963E_E407));
        r.next_u64();
        r
    }

    /// The next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Median, 90th percentile, maximum and mean of a set of distances (m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DistanceStats {
    /// Number of distances.
    pub count: usize,
    /// Median.
    pub median: f64,
    /// 90th percentile.
    pub p90: f64,
    /// Maximum.
    pub max: f64,
    /// Mean.
    pub mean: f64,
}

impl DistanceStats {
    /// The statistics of `d` (`None` when empty).
    ///
    /// ```
    /// use terrane::demo::truth::DistanceStats;
    /// let s = DistanceStats::of(vec![3.0, 1.0, 2.0]).unwrap();
    /// assert_eq!((s.median, s.max), (2.0, 3.0));
    /// ```
    pub fn of(mut d: Vec<f64>) -> Option<DistanceStats> {
        if d.is_empty() {
            return None;
        }
        d.sort_by(f64::total_cmp);
        let at = |q: f64| d[((d.len() - 1) as f64 * q).round() as usize];
        Some(DistanceStats {
            count: d.len(),
            median: at(0.5),
            p90: at(0.9),
            max: d[d.len() - 1],
            mean: d.iter().sum::<f64>() / d.len() as f64,
        })
    }
}

/// Bisects the change of formation between `a` (formation `fa`) and `b`
/// to `tol`: the change point and the formation beyond it.
fn bisect(
    truth: &dyn Truth,
    mut a: DVec3,
    fa: Option<FormationId>,
    mut b: DVec3,
    tol: f64,
) -> (DVec3, Option<FormationId>) {
    let mut fb = truth.formation_at(b);
    while (b - a).length() > tol {
        let m = (a + b) * 0.5;
        let fm = truth.formation_at(m);
        if fm == fa {
            a = m;
        } else {
            b = m;
            fb = fm;
        }
    }
    ((a + b) * 0.5, fb)
}

/// Bisection tolerance of true contacts relative to the box diagonal:
/// 5 cm for the demo (sub-metre, as asked of the measure), far below any
/// sampling step, and as small for a closed-form test in a small box.
pub const BISECT_TOL: f64 = 1e-6;

/// The true contact points found along the segment `from → to` sampled
/// every `step` (at least once per end): one per change of formation
/// between consecutive samples, bisected to `tol`, with its pair (both
/// sides inside the truth's box).
pub fn line_contacts(
    truth: &dyn Truth,
    from: DVec3,
    to: DVec3,
    step: f64,
    tol: f64,
) -> Vec<(Pair, DVec3)> {
    let n = (((to - from).length() / step).ceil() as usize).max(1);
    let mut out = Vec::new();
    let mut prev = from;
    let mut fp = truth.formation_at(prev);
    for i in 1..=n {
        let p = from + (to - from) * (i as f64 / n as f64);
        let f = truth.formation_at(p);
        if f != fp {
            if let (Some(a), Some(_)) = (fp, f) {
                let (x, fb) = bisect(truth, prev, fp, p, tol);
                if let Some(b) = fb.filter(|&b| b != a) {
                    out.push((pair(a, b), x));
                }
            }
        }
        prev = p;
        fp = f;
    }
    out
}

/// True contact samples per pair, in an R*-tree each, relative to `centre`.
pub struct TrueContacts {
    /// World position the samples are relative to.
    pub centre: DVec3,
    /// Lattice spacing of the sampling lines (m).
    pub step: f64,
    /// The samples of each pair.
    pub pairs: BTreeMap<Pair, RTree<[f64; 3]>>,
}

impl TrueContacts {
    /// Samples the truth's contacts along lattice lines parallel to x, y
    /// and z, `step` apart, each change bisected to [`BISECT_TOL`] of the
    /// box diagonal.
    pub fn sample(truth: &dyn Truth, step: f64) -> TrueContacts {
        let b = truth.bounds();
        let tol = BISECT_TOL * b.diagonal();
        let size = b.size();
        let counts = (size / step).ceil().as_uvec3().max(glam::UVec3::ONE);
        let mut lines: Vec<(DVec3, DVec3)> = Vec::new();
        // Lines through cell centres, so none runs along a box face.
        let at =
            |axis: usize, i: u32| b.min[axis] + (i as f64 + 0.5) * size[axis] / counts[axis] as f64;
        for axis in 0..3 {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..counts[u] {
                for j in 0..counts[v] {
                    let mut p = DVec3::ZERO;
                    p[u] = at(u, i);
                    p[v] = at(v, j);
                    let (mut a, mut c) = (p, p);
                    a[axis] = b.min[axis];
                    c[axis] = b.max[axis];
                    lines.push((a, c));
                }
            }
        }
        let found: Vec<(Pair, DVec3)> = lines
            .par_iter()
            .flat_map_iter(|&(a, c)| line_contacts(truth, a, c, step, tol))
            .collect();
        TrueContacts::from_points(b.center(), step, found)
    }

    /// The trees of given samples (world positions).
    pub fn from_points(centre: DVec3, step: f64, found: Vec<(Pair, DVec3)>) -> TrueContacts {
        let mut by: BTreeMap<Pair, Vec<[f64; 3]>> = BTreeMap::new();
        for (p, x) in found {
            by.entry(p).or_default().push((x - centre).to_array());
        }
        TrueContacts {
            centre,
            step,
            pairs: by
                .into_iter()
                .map(|(p, v)| (p, RTree::bulk_load(v)))
                .collect(),
        }
    }

    /// Number of samples of `p`.
    pub fn count(&self, p: Pair) -> usize {
        self.pairs.get(&p).map_or(0, |t| t.size())
    }

    /// Distance (m) from world point `q` to the true contact of `p`: to
    /// the plane fitted (PCA) through the k = 8 nearest samples, so the
    /// sampling step does not add to it; beyond about one step from the
    /// samples the plane no longer stands for the surface, and the lateral
    /// gap counts too. `None` when the pair has no sample.
    pub fn distance(&self, p: Pair, q: DVec3) -> Option<f64> {
        let tree = self.pairs.get(&p)?;
        let q = q - self.centre;
        let near: Vec<DVec3> = tree
            .nearest_neighbor_iter(&q.to_array())
            .take(8)
            .map(|a| DVec3::from_array(*a))
            .collect();
        let nearest = near[0];
        if near.len() < 3 {
            return Some((q - nearest).length());
        }
        let c = near.iter().copied().sum::<DVec3>() / near.len() as f64;
        let mut m = DMat3::ZERO;
        for &x in &near {
            let d = x - c;
            m += DMat3::from_cols(d * d.x, d * d.y, d * d.z);
        }
        let n = smallest_eigenvector(m);
        let h = n.dot(q - c);
        let foot = q - n * h;
        let gap = ((foot - nearest).length() - self.step).max(0.0);
        Some((h * h + gap * gap).sqrt())
    }
}

/// The eigenvector of the smallest eigenvalue of a symmetric 3 × 3 matrix
/// (cyclic Jacobi rotations).
fn smallest_eigenvector(m: DMat3) -> DVec3 {
    let mut a = m.to_cols_array_2d();
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..50 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let scale = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= 1e-15 * scale || off == 0.0 {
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
            for row in a.iter_mut() {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (rp, rq) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * rp[k] - s * rq[k];
                a[q][k] = s * rp[k] + c * rq[k];
            }
            for row in v.iter_mut() {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    let k = (0..3)
        .min_by(|&i, &j| a[i][i].total_cmp(&a[j][j]))
        .unwrap_or(0);
    DVec3::new(v[0][k], v[1][k], v[2][k]).normalize_or(DVec3::Z)
}

/// A triangle of a model contact (relative to a centre).
#[derive(Clone, Copy, Debug)]
pub struct ContactTri {
    /// Corners.
    pub p: [DVec3; 3],
}

impl ContactTri {
    /// Area.
    pub fn area(&self) -> f64 {
        0.5 * (self.p[1] - self.p[0])
            .cross(self.p[2] - self.p[0])
            .length()
    }
}

impl RTreeObject for ContactTri {
    type Envelope = AABB<[f64; 3]>;
    fn envelope(&self) -> Self::Envelope {
        let lo = self.p[0].min(self.p[1]).min(self.p[2]);
        let hi = self.p[0].max(self.p[1]).max(self.p[2]);
        AABB::from_corners(lo.to_array(), hi.to_array())
    }
}

impl PointDistance for ContactTri {
    fn distance_2(&self, q: &[f64; 3]) -> f64 {
        let q = DVec3::from_array(*q);
        (closest_on_triangle(q, self.p) - q).length_squared()
    }
}

/// The point of triangle `t` nearest to `q` (Ericson, Real-Time Collision
/// Detection §5.1.5: by Voronoi regions of the corners and edges).
pub fn closest_on_triangle(q: DVec3, t: [DVec3; 3]) -> DVec3 {
    let [a, b, c] = t;
    let (ab, ac, ap) = (b - a, c - a, q - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = q - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = q - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom == 0.0 {
        // A degenerate triangle: its nearest corner.
        return *t
            .iter()
            .min_by(|x, y| {
                (**x - q)
                    .length_squared()
                    .total_cmp(&(**y - q).length_squared())
            })
            .unwrap_or(&a);
    }
    a + ab * (vb / denom) + ac * (vc / denom)
}

/// The formation of a region for the measures: the exterior row for
/// [`RegionId::EXTERIOR`] (the air inside the box), the region's own
/// otherwise.
pub fn region_formation(
    model: &Model,
    exterior: Option<FormationId>,
    r: RegionId,
) -> Option<FormationId> {
    if r == RegionId::EXTERIOR {
        exterior
    } else {
        model.formation(r)
    }
}

/// The model's boundaries between two formations, fanned into triangles
/// relative to `centre`: contact faces, and fault faces with a different
/// formation on each side (there the two are in contact across the
/// fault). Box faces and faces with an unclassified side are left out.
pub fn contact_triangles(
    model: &Model,
    exterior: Option<FormationId>,
    centre: DVec3,
) -> BTreeMap<Pair, Vec<ContactTri>> {
    let topo = &model.topology;
    let mut out: BTreeMap<Pair, Vec<ContactTri>> = BTreeMap::new();
    let shift = model.geometry.origin - centre;
    for f in topo.faces() {
        if *model.attributes.face_kind.get(f) == FaceKind::ModelBox {
            continue;
        }
        let (front, back) = topo.face_regions(f);
        let (Some(a), Some(b)) = (
            region_formation(model, exterior, front),
            region_formation(model, exterior, back),
        ) else {
            continue;
        };
        if a == b {
            continue;
        }
        let ring: Option<Vec<DVec3>> = topo
            .face_vertices(f)
            .iter()
            .map(|&v| model.position(v).map(|p| p + shift))
            .collect();
        let Some(ring) = ring else { continue };
        let tris = out.entry(pair(a, b)).or_default();
        for i in 1..ring.len().saturating_sub(1) {
            tris.push(ContactTri {
                p: [ring[0], ring[i], ring[i + 1]],
            });
        }
    }
    out
}

/// `n` points on the triangles, area-weighted: systematic positions along
/// the cumulative area (jittered by the seeded streams), each a uniform
/// point of its triangle. Returns `(index of the triangle, point)`.
pub fn area_samples(tris: &[ContactTri], n: usize, seed: u64) -> Vec<(usize, DVec3)> {
    let mut cum = Vec::with_capacity(tris.len());
    let mut total = 0.0;
    for t in tris {
        total += t.area();
        cum.push(total);
    }
    if tris.is_empty() || total <= 0.0 || n == 0 {
        return Vec::new();
    }
    (0..n)
        .into_par_iter()
        .map(|i| {
            let mut r = Rng::new(seed, i as u64);
            let u = (i as f64 + r.unit()) / n as f64 * total;
            let k = cum.partition_point(|&c| c < u).min(tris.len() - 1);
            let (s, t) = (r.unit().sqrt(), r.unit());
            let [a, b, c] = tris[k].p;
            (k, a * (1.0 - s) + b * (s * (1.0 - t)) + c * (s * t))
        })
        .collect()
}
