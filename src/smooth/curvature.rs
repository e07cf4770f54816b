//! Vertex moves: the curvature step of §3.3.1 and the Laplacian / Taubin
//! alternatives, all clamped by [`super::constraint`].
//!
//! # Curvature step
//!
//! For a surface vertex `P` with neighbours `Q1, Q2, Q3`: `N` is the unit
//! normal of the plane through the `Qk` (oriented toward the larger region
//! id of the interface), `O` and `r0` the circumcentre and circumradius of
//! the triangle `Q1 Q2 Q3`. Moving `P` along `N` keeps its offset `d` from
//! the axis through `O`; at height `h = (P − O)·N` the sphere through
//! `P, Q1, Q2, Q3` has signed curvature
//!
//! ```text
//! κ(h) = 2h / sqrt(4 h² r0² + (d² + h² − r0²)²)
//! ```
//!
//! (1/R, the sign telling which side of the plane `P` is on). The target
//! `κ*` is the mean of the neighbours' curvatures (those of surface
//! vertices of degree 3 on the same interface), and `P` moves to the
//! height `h*` with `κ(h*) = κ*` nearest the plane:
//! `h* = sign(κ*) · |sqrt(R² − r0²) − sqrt(R² − d²)|`, `R = 1/|κ*|`
//! raised to `max(r0, d)` when the neighbours are too curved to be
//! reached. Vertices of other degree (co-spherical clusters) take the
//! umbrella step.

use super::constraint;
use super::guard::{self, Targets};
use super::mesh::{BoundaryMesh, FanSigns, Role};
use super::{Method, SmoothConfig};
use glam::DVec3;
use rayon::prelude::*;
use smallvec::{smallvec, SmallVec};

/// Plane frame of three points: circumcentre, unit normal (toward `up`),
/// circumradius.
fn frame(q: [DVec3; 3], up: DVec3) -> Option<(DVec3, DVec3, f64)> {
    let (u, w) = (q[1] - q[0], q[2] - q[0]);
    let n = u.cross(w);
    let n2 = n.length_squared();
    // Also rejects NaN.
    if n2.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let o = q[0] + (w * u.length_squared() - u * w.length_squared()).cross(n) / (2.0 * n2);
    let mut n = n / n2.sqrt();
    if n.dot(up) < 0.0 {
        n = -n;
    }
    o.is_finite().then(|| (o, n, (o - q[0]).length()))
}

/// Height and axis offset of `p` in a plane frame.
fn height(p: DVec3, o: DVec3, n: DVec3) -> (f64, f64) {
    let h = (p - o).dot(n);
    let d2 = ((p - o).length_squared() - h * h).max(0.0);
    (h, d2.sqrt())
}

/// Signed curvature of the sphere through `P` and three points (see the
/// module docs).
fn signed_curvature(h: f64, d: f64, r0: f64) -> Option<f64> {
    let a = d * d + h * h - r0 * r0;
    let den = (4.0 * h * h * r0 * r0 + a * a).sqrt();
    (den > 0.0).then(|| 2.0 * h / den)
}

/// The height at which the sphere through `P` and the three points has
/// curvature `k`, nearest the plane.
fn height_for(k: f64, d: f64, r0: f64) -> f64 {
    if k == 0.0 || !k.is_finite() {
        return 0.0;
    }
    let r = (1.0 / k.abs()).max(r0).max(d);
    let z0 = (r * r - r0 * r0).max(0.0).sqrt();
    let s = (r * r - d * d).max(0.0).sqrt();
    k.signum() * (z0 - s).abs()
}

/// The three neighbours of a surface vertex of degree 3, unless the
/// four points are too close to degenerate for the sphere through them to
/// mean anything (two of them nearer than [`WELL_SHAPED`] × the largest
/// distance among them, as next to a cluster of near-duplicate vertices).
fn three(bm: &BoundaryMesh, i: usize) -> Option<[DVec3; 3]> {
    let n = &bm.nbrs[i];
    if bm.role[i] != Role::Surface || n.len() != 3 {
        return None;
    }
    let q = [bm.pos[n[0]], bm.pos[n[1]], bm.pos[n[2]]];
    let all = [bm.pos[i], q[0], q[1], q[2]];
    // Squared lengths, one root each for the least and the largest: the
    // root is monotone, so these are exactly the least and largest lengths.
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for a in 0..4 {
        for b in a + 1..4 {
            let d = (all[a] - all[b]).length_squared();
            lo = lo.min(d);
            hi = hi.max(d);
        }
    }
    (lo.sqrt() > WELL_SHAPED * hi.sqrt()).then_some(q)
}

/// See [`three`].
const WELL_SHAPED: f64 = 1e-3;

/// Discrete curvature 1/R of vertex `i` (signed along its reference
/// normal), for surface vertices of degree 3.
///
/// ```
/// # use terrane::smooth::curvature::sphere_curvature;
/// use glam::DVec3;
/// // A point and three neighbours on the unit sphere: curvature 1.
/// let q = [DVec3::X, DVec3::Y, DVec3::Z];
/// let p = DVec3::splat(1.0 / 3f64.sqrt());
/// let k = sphere_curvature(p, q, DVec3::ONE).unwrap();
/// assert!((k - 1.0).abs() < 1e-12);
/// ```
pub fn sphere_curvature(p: DVec3, q: [DVec3; 3], up: DVec3) -> Option<f64> {
    let (o, n, r0) = frame(q, up)?;
    let (h, d) = height(p, o, n);
    signed_curvature(h, d, r0)
}

/// Curvature of mesh vertex `i`, if it has one.
pub fn curvature(bm: &BoundaryMesh, i: usize) -> Option<f64> {
    sphere_curvature(bm.pos[i], three(bm, i)?, bm.normal[i])
}

/// Mean curvature of the neighbours of `i` on the same interface.
fn neighbour_curvature(bm: &BoundaryMesh, i: usize) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0);
    for &j in &bm.nbrs[i] {
        if bm.pair[j] == bm.pair[i] {
            if let Some(k) = curvature(bm, j) {
                sum += k;
                n += 1;
            }
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// Mean |κᵢ − mean κ of the neighbours| over surface vertices of degree 3.
pub fn curvature_deviation(bm: &BoundaryMesh) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for i in 0..bm.pos.len() {
        if let (Some(k), Some(m)) = (curvature(bm, i), neighbour_curvature(bm, i)) {
            sum += (k - m).abs();
            n += 1;
        }
    }
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

/// The unconstrained target of vertex `i` for a Laplacian factor `lambda`.
fn laplacian_target(bm: &BoundaryMesh, i: usize, lambda: f64) -> DVec3 {
    let p = bm.pos[i];
    let mean = match bm.role[i] {
        Role::Line => (bm.pos[bm.line[i][0]] + bm.pos[bm.line[i][1]]) / 2.0,
        _ => {
            let n = &bm.nbrs[i];
            n.iter().map(|&j| bm.pos[j]).sum::<DVec3>() / n.len().max(1) as f64
        }
    };
    p + (mean - p) * lambda
}

/// The unconstrained curvature target of surface vertex `i`.
fn curvature_target(bm: &BoundaryMesh, i: usize, relax: f64) -> Option<DVec3> {
    let p = bm.pos[i];
    let q = three(bm, i)?;
    let (o, n, r0) = frame(q, bm.normal[i])?;
    let (h, d) = height(p, o, n);
    let k = neighbour_curvature(bm, i)?;
    let target = height_for(k, d, r0);
    Some(p + n * ((target - h) * relax))
}

/// A mover's constrained targets `(vertex, position)`, the fan signs of
/// its faces after them, the number of targets the ball clamped, and
/// whether the orientation guard shortened (or cancelled) it.
type Move = (Targets, FanSigns, usize, bool);

/// The move of mover `i` (a lone vertex or a cluster's first vertex):
/// its constrained target(s) after the orientation guard, the fan signs
/// of its faces after the move, the number of clamped targets and
/// whether the guard shortened it; `None` when it does not move. `signs`
/// and `fans` hold the current fan signs and fan points of every face
/// (`fans` empty when the fold guard is off).
fn one_move(
    bm: &BoundaryMesh,
    i: usize,
    factor: f64,
    step: &(impl Fn(&BoundaryMesh, usize) -> Option<DVec3> + Sync),
    signs: &[u128],
    fans: &[DVec3],
) -> Option<Move> {
    let mut clamped = 0;
    let mut moves: Targets = if bm.cluster[i].len() > 1 {
        cluster_moves(bm, i, factor, &mut clamped)?
    } else {
        let (p, c) = constraint::apply(bm, i, step(bm, i)?);
        clamped += c as usize;
        smallvec![(i, p)]
    };
    // A move that would turn a fan triangle of one of the vertex's faces
    // over or fold the surface is shortened, else not made
    // ([`guard::shorten`]).
    let mut vertices = SmallVec::<[usize; 2]>::new();
    for m in &moves {
        vertices.push(m.0);
    }
    let orient = bm.guard_from(&vertices, signs);
    let (after, tries) = guard::shorten(bm, &mut moves, &orient, bm.fold_guard.then_some(fans));
    let shortened = tries > 0 || after.is_none();
    Some((moves, after.unwrap_or_default(), clamped, shortened))
}

/// One pass of `step` over the movers of `order`, colour class by colour
/// class ([`BoundaryMesh::colour_classes`]): the moves of a class are
/// computed in parallel from the same state and then made, which is
/// exactly a sequential visit of the class in any order, because no
/// member reads a position another member writes. The fan signs of the
/// faces are evaluated once per pass and then taken from each made
/// move: members of a class share no face, so a move's signs are those
/// of its faces after the class. Returns the total displacement.
fn pass(
    bm: &mut BoundaryMesh,
    order: &[usize],
    factor: f64,
    step: impl Fn(&BoundaryMesh, usize) -> Option<DVec3> + Sync,
    stats: &mut MoveStats,
) -> f64 {
    let mut moved = 0.0;
    let mut signs = bm.all_fan_signs();
    // Fan points are read only by the fold guard.
    let mut fans = if bm.fold_guard {
        bm.all_fan_points()
    } else {
        Vec::new()
    };
    for class in bm.colour_classes(order) {
        let shared: &BoundaryMesh = bm;
        let moves: Vec<Option<Move>> = class
            .par_iter()
            .map(|&i| one_move(shared, i, factor, &step, &signs, &fans))
            .collect();
        for (m, after, c, short) in moves.into_iter().flatten() {
            stats.clamped += c;
            stats.shortened += short as usize;
            for (v, p) in m {
                moved += (p - bm.pos[v]).length();
                bm.pos[v] = p;
            }
            for (f, s) in after {
                signs[f] = s;
                if let Some(c) = fans.get_mut(f) {
                    *c = bm.fan_point(f, &[]);
                }
            }
        }
    }
    moved
}

/// The moves of cluster `i` ([`BoundaryMesh::cluster`]): one umbrella
/// displacement, `factor` × (mean of the neighbours outside the cluster −
/// mean of the members), for every member, each clamped into its own
/// allowed ball.
fn cluster_moves(bm: &BoundaryMesh, i: usize, factor: f64, clamped: &mut usize) -> Option<Targets> {
    let members = &bm.cluster[i];
    let mut outside: Vec<usize> = members
        .iter()
        .flat_map(|&m| bm.nbrs[m].iter().copied())
        .filter(|j| !members.contains(j))
        .collect();
    outside.sort_unstable();
    outside.dedup();
    if outside.is_empty() {
        return None;
    }
    let mean = outside.iter().map(|&j| bm.pos[j]).sum::<DVec3>() / outside.len() as f64;
    let centre = members.iter().map(|&m| bm.pos[m]).sum::<DVec3>() / members.len() as f64;
    let d = (mean - centre) * factor;
    Some(
        members
            .iter()
            .map(|&m| {
                let (p, c) = constraint::apply(bm, m, bm.pos[m] + d);
                *clamped += c as usize;
                (m, p)
            })
            .collect(),
    )
}

/// Counts of moves changed by the constraints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MoveStats {
    /// Moves shortened by the ball constraint.
    pub clamped: usize,
    /// Moves halved (or not made) because they would turn a triangle over.
    pub shortened: usize,
}

/// One sweep over `order` (Gauss–Seidel: each move sees the previous
/// ones); returns the total displacement and counts clamped moves.
pub fn sweep(
    bm: &mut BoundaryMesh,
    order: &[usize],
    cfg: &SmoothConfig,
    stats: &mut MoveStats,
) -> f64 {
    let relax = cfg.relax;
    match cfg.method {
        Method::Curvature => pass(
            bm,
            order,
            relax,
            |bm, i| match bm.role[i] {
                Role::Line => Some(laplacian_target(bm, i, relax)),
                // Ill-shaped neighbourhoods (see `three`) take the umbrella
                // step.
                Role::Surface if bm.nbrs[i].len() == 3 => {
                    curvature_target(bm, i, relax).or_else(|| Some(laplacian_target(bm, i, relax)))
                }
                Role::Surface => Some(laplacian_target(bm, i, relax)),
                Role::Fixed => None,
            },
            stats,
        ),
        Method::Laplacian => pass(
            bm,
            order,
            relax,
            |bm, i| Some(laplacian_target(bm, i, relax)),
            stats,
        ),
        Method::Taubin { mu } => {
            let a = pass(
                bm,
                order,
                relax,
                |bm, i| Some(laplacian_target(bm, i, relax)),
                stats,
            );
            let b = pass(
                bm,
                order,
                mu,
                |bm, i| Some(laplacian_target(bm, i, mu)),
                stats,
            );
            a + b
        }
    }
}
