//! The Delaunay-ball constraint (Courrioux et al. 2001, §3.3.2) and the
//! box and triple-line constraints.
//!
//! # The rule
//!
//! Every model face `f` is (a part of) the Voronoi face of a Delaunay
//! edge `ab`: all its raw points have `a` and `b` among their nearest
//! triangulation points (sites, mirrors, far points). Let
//! `D_f = dist(a, raw polygon of f) > 0`. A vertex `v` may move anywhere
//! in the closed ball
//!
//! ```text
//! B(raw v, ρ · min(R_v, min over faces f ∋ v of D_f)),   0 < ρ < 1,
//! ```
//!
//! with `R_v` the radius of its dual empty Delaunay ball
//! (the circumsphere of its Delaunay cell, through `a` and `b`). Since `raw v` lies on
//! `f`, `D_f ≤ |a − raw v| = R_v`: the allowed ball is the vertex's own
//! empty ball shrunk by `ρ` and possibly more. Moves that leave it are
//! clamped to its sphere, not dropped.
//!
//! # Why every site stays strictly inside its own region
//!
//! Let `y` be a raw point of a face `f` and `s` any site. Because `y` is
//! on the Voronoi face of `ab`, no point is nearer to `y` than `a`, so
//! `|y − s| ≥ |y − a| ≥ D_f`. The smoothed faces are triangulated with
//! corners among `f`'s vertices and its centroid; along the straight-line
//! homotopy from raw to smoothed positions each corner moves by at most
//! `ρ D_f` (the centroid by the mean of its corners' moves, no more), so
//! every point of every triangle stays within `ρ D_f < D_f` of a raw point
//! of `f` and never touches a site. The winding number of a region's
//! closed boundary about a point is invariant under homotopies that avoid
//! the point; it is 1 about each site of the region in the raw model, so
//! it is 1 after smoothing. The triangle corners stay within the union of
//! the empty balls of the face's Voronoi vertices (the paper's
//! formulation), and the strict `ρ < 1` keeps a positive gap for floating
//! point; the result is still checked exactly ([`measure`](super::measure)).
//! Self-intersection is not implied by the rule and is checked apart.
//!
//! Every position the smoothing produces obeys the rule: the split halves
//! are placed apart through [`apply`]; a sweep's move goes through
//! [`apply`] (for a cluster, every member through its own) and is then
//! only halved toward the current position (the ball
//! is convex and both ends are in it, on the same box planes); the
//! untangling's umbrella steps go through [`apply`] and its pull-backs are
//! convex combinations of the current and start positions. So the proof
//! above holds for the final positions, whatever the orientation guard
//! and the untangling did. The topology is unchanged because smoothing
//! only moves vertices; the split and the triangulation are Euler
//! operators that keep regions, face adjacency and Euler numbers.
//!
//! Box vertices are projected on their box planes before the clamp (the
//! ball is centred on the plane, so the clamp keeps them there: the
//! coordinate on the plane is copied bit for bit); line vertices take a
//! curve move along their two line neighbours.

use super::mesh::BoundaryMesh;
use glam::DVec3;

/// Radius of the allowed ball: `shrink · min(reach, ball)` (see the
/// module docs), 0 when unknown.
///
/// ```
/// use terrane::smooth::constraint::allowed_radius;
/// assert_eq!(allowed_radius(2.0, 3.0, 0.5), 1.0);
/// assert_eq!(allowed_radius(f64::INFINITY, f64::INFINITY, 0.5), 0.0);
/// ```
pub fn allowed_radius(reach: f64, ball: f64, shrink: f64) -> f64 {
    let r = reach.min(ball);
    if r.is_finite() && r > 0.0 {
        shrink * r
    } else {
        0.0
    }
}

/// `target` moved onto vertex `i`'s box planes, kept inside the box and
/// clamped into its allowed ball; whether the ball clamp shortened it.
///
/// On an axis where the vertex is on no box plane, it may at most halve
/// its raw distance to each side of the box: the allowed ball of a vertex
/// near the box can reach past it, and a vertex outside the box (or on a
/// box face it is not part of) would make the boundary cross itself.
/// The raw position lies inside that shrunk box, so clamping into it is
/// a projection onto a convex set holding the ball's centre and moves no
/// point farther from it: the ball rule still holds.
pub fn apply(bm: &BoundaryMesh, i: usize, target: DVec3) -> (DVec3, bool) {
    let mut p = target;
    let raw = bm.raw[i];
    let [lo, hi] = bm.bounds;
    for k in 0..3 {
        if bm.planes[i].iter().all(|&(axis, _)| axis != k) {
            let (a, b) = (0.5 * (lo[k] + raw[k]), 0.5 * (hi[k] + raw[k]));
            // Infinite sides (no box plane there) give NaN or ±inf: no
            // bound on that side.
            if a.is_finite() && p[k] < a {
                p[k] = a;
            }
            if b.is_finite() && p[k] > b {
                p[k] = b;
            }
        }
    }
    for &(k, value) in &bm.planes[i] {
        p[k] = value;
    }
    let d = p - raw;
    let len = d.length();
    let limit = bm.budget[i];
    let mut clamped = false;
    // NaN lengths fall through to the clamp as well.
    if len.partial_cmp(&limit) != Some(std::cmp::Ordering::Less)
        && len.partial_cmp(&limit) != Some(std::cmp::Ordering::Equal)
    {
        p = if len > 0.0 && len.is_finite() {
            raw + d * (limit / len)
        } else {
            raw
        };
        for &(k, value) in &bm.planes[i] {
            p[k] = value;
        }
        clamped = true;
    }
    (p, clamped)
}
