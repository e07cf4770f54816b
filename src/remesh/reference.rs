//! The input boundary the remeshed vertices are projected on, and the
//! sizing field that says how long an edge should be where.

use super::extract::Boundary;
use crate::geom::{closest_point_on_segment, closest_point_on_triangle};
use glam::DVec3;
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};

type Boxed = GeomWithData<Rectangle<[f64; 3]>, u32>;

fn boxed(points: &[DVec3], i: u32) -> Boxed {
    let lo = points.iter().fold(DVec3::INFINITY, |m, p| m.min(*p));
    let hi = points.iter().fold(DVec3::NEG_INFINITY, |m, p| m.max(*p));
    GeomWithData::new(Rectangle::from_corners(lo.to_array(), hi.to_array()), i)
}

/// The input triangles of every patch and segments of every curve, in
/// R*-trees, for closest points.
#[derive(Debug)]
pub struct Reference {
    triangles: Vec<[DVec3; 3]>,
    segments: Vec<[DVec3; 2]>,
    patch_trees: Vec<RTree<Boxed>>,
    curve_trees: Vec<RTree<Boxed>>,
}

/// The nearest item of `tree` to `p` by the exact distance `closest`
/// (boxes come in order of their distance, a lower bound).
fn nearest(tree: &RTree<Boxed>, p: DVec3, closest: impl Fn(u32) -> DVec3) -> Option<DVec3> {
    let mut best: Option<(f64, DVec3)> = None;
    for (item, d2) in tree.nearest_neighbor_iter_with_distance_2(&p.to_array()) {
        if let Some((b, _)) = best {
            if d2 > b {
                break;
            }
        }
        let q = closest(item.data);
        if !q.is_finite() {
            // A degenerate input triangle: its edges are its neighbours'.
            continue;
        }
        let e = (q - p).length_squared();
        if best.is_none_or(|(b, _)| e < b) {
            best = Some((e, q));
        }
    }
    best.map(|(_, q)| q)
}

/// [`nearest`] when it is within `radius` of `p`: the nearest of the items
/// whose boxes meet the cube of half-side `radius` about `p` (one
/// envelope query, no heap). The nearest item, if that near, is among
/// them (its box holds its nearest point); else `None`.
fn nearest_within(
    tree: &RTree<Boxed>,
    p: DVec3,
    radius: f64,
    closest: impl Fn(u32) -> DVec3,
) -> Option<DVec3> {
    if !(radius.is_finite() && radius > 0.0) {
        return None;
    }
    let env = AABB::from_corners(
        (p - DVec3::splat(radius)).to_array(),
        (p + DVec3::splat(radius)).to_array(),
    );
    let mut best: Option<(f64, DVec3)> = None;
    for item in tree.locate_in_envelope_intersecting(&env) {
        let q = closest(item.data);
        if !q.is_finite() {
            continue;
        }
        let e = (q - p).length_squared();
        if e <= radius * radius && best.is_none_or(|(b, _)| e < b) {
            best = Some((e, q));
        }
    }
    best.map(|(_, q)| q)
}

impl Reference {
    /// [`Reference::on_patch`] for a point `x` known to be within about
    /// `radius` of patch `p` (a vertex on the input moved by `radius`):
    /// the same point, found by a small envelope query when it is that
    /// near, by the nearest-neighbour walk otherwise.
    pub fn on_patch_near(&self, p: u32, x: DVec3, radius: f64) -> DVec3 {
        let closest = |i: u32| {
            let [a, b, c] = self.triangles[i as usize];
            closest_point_on_triangle(x, a, b, c)
        };
        nearest_within(&self.patch_trees[p as usize], x, radius, closest)
            .unwrap_or_else(|| self.on_patch(p, x))
    }

    /// [`Reference::on_curve`] as [`Reference::on_patch_near`] does it.
    pub fn on_curve_near(&self, c: u32, x: DVec3, radius: f64) -> DVec3 {
        let closest = |i: u32| {
            let [a, b] = self.segments[i as usize];
            closest_point_on_segment(x, a, b)
        };
        nearest_within(&self.curve_trees[c as usize], x, radius, closest)
            .unwrap_or_else(|| self.on_curve(c, x))
    }

    /// The reference of an extracted boundary.
    pub fn new(b: &Boundary) -> Reference {
        let triangles: Vec<[DVec3; 3]> = b
            .tris
            .iter()
            .map(|t| t.map(|v| b.pos[v as usize]))
            .collect();
        let mut per_patch: Vec<Vec<Boxed>> = vec![Vec::new(); b.patches.len()];
        for (i, t) in triangles.iter().enumerate() {
            per_patch[b.tri_patch[i] as usize].push(boxed(t, i as u32));
        }
        let mut segments = Vec::new();
        let mut per_curve: Vec<Vec<Boxed>> = Vec::with_capacity(b.curves.len());
        for c in &b.curves {
            let mut items = Vec::with_capacity(c.len());
            for s in c {
                items.push(boxed(s, segments.len() as u32));
                segments.push(*s);
            }
            per_curve.push(items);
        }
        use rayon::prelude::*;
        let build = |v: Vec<Vec<Boxed>>| -> Vec<RTree<Boxed>> {
            v.into_par_iter().map(RTree::bulk_load).collect()
        };
        Reference {
            triangles,
            segments,
            patch_trees: build(per_patch),
            curve_trees: build(per_curve),
        }
    }

    /// The point of patch `p`'s input triangles nearest to `x`.
    pub fn on_patch(&self, p: u32, x: DVec3) -> DVec3 {
        nearest(&self.patch_trees[p as usize], x, |i| {
            let [a, b, c] = self.triangles[i as usize];
            closest_point_on_triangle(x, a, b, c)
        })
        .unwrap_or(x)
    }

    /// The point of curve `c`'s input polyline nearest to `x`.
    pub fn on_curve(&self, c: u32, x: DVec3) -> DVec3 {
        nearest(&self.curve_trees[c as usize], x, |i| {
            let [a, b] = self.segments[i as usize];
            closest_point_on_segment(x, a, b)
        })
        .unwrap_or(x)
    }

    /// Whether `x` is within `d` of patch `p` of the input (the first
    /// input triangle found near enough decides: cheaper than the nearest).
    pub fn within(&self, p: u32, x: DVec3, d: f64) -> bool {
        self.within_from(p, x, d, &mut None)
    }

    /// [`Reference::within`], trying first the input triangle `hint` (one
    /// of patch `p`'s, which the last sample near `x` was within) and
    /// leaving in it the triangle that decided: the samples of one
    /// operation's triangles are a fraction of an edge apart, so most are
    /// decided without a query.
    pub fn within_from(&self, p: u32, x: DVec3, d: f64, hint: &mut Option<u32>) -> bool {
        let near = |i: u32| {
            let [a, b, c] = self.triangles[i as usize];
            let q = closest_point_on_triangle(x, a, b, c);
            q.is_finite() && (q - x).length() <= d
        };
        if hint.is_some_and(near) {
            return true;
        }
        let env = AABB::from_corners(
            (x - DVec3::splat(d)).to_array(),
            (x + DVec3::splat(d)).to_array(),
        );
        let found = self.patch_trees[p as usize]
            .locate_in_envelope_intersecting(&env)
            .map(|item| item.data)
            .find(|&i| near(i));
        if found.is_some() {
            *hint = found;
        }
        found.is_some()
    }

    /// Distance from `x` to patch `p` of the input.
    pub fn patch_distance(&self, p: u32, x: DVec3) -> f64 {
        (self.on_patch(p, x) - x).length()
    }
}

/// A local refinement of the sizing field: edges of length `length` within
/// `radius` of `centre`, growing by [`Sizing::GRADE`] per unit of distance
/// beyond.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refinement {
    /// Where the edges must be shorter.
    pub centre: DVec3,
    /// Radius of the ball of `length` edges.
    pub radius: f64,
    /// Edge length inside the ball.
    pub length: f64,
}

/// How long an edge should be at a point: the target length, shorter in
/// the refinement balls and graded away from them.
#[derive(Debug)]
pub struct Sizing {
    target: f64,
    shortest: f64,
    widest: f64,
    balls: Vec<Refinement>,
    tree: RTree<GeomWithData<[f64; 3], u32>>,
}

impl Sizing {
    /// Edge growth per unit of distance from a refinement ball: at 0.25
    /// neighbouring triangles differ in size by about a quarter.
    pub const GRADE: f64 = 0.25;

    /// Uniform `target` edges, refined in `balls`.
    pub fn new(target: f64, balls: Vec<Refinement>) -> Sizing {
        let shortest = balls.iter().map(|b| b.length).fold(target, f64::min);
        let widest = balls.iter().map(|b| b.radius).fold(0.0, f64::max);
        let tree = RTree::bulk_load(
            balls
                .iter()
                .enumerate()
                .map(|(i, b)| GeomWithData::new(b.centre.to_array(), i as u32))
                .collect(),
        );
        Sizing {
            target,
            shortest,
            widest,
            balls,
            tree,
        }
    }

    /// The uniform target length.
    pub fn target(&self) -> f64 {
        self.target
    }

    /// The refinement balls.
    pub fn balls(&self) -> &[Refinement] {
        &self.balls
    }

    /// Edge length wanted at `x`: balls are visited nearest centre first,
    /// until no farther one can give less (a ball at centre distance `d`
    /// gives at least `shortest + GRADE·(d − widest)`).
    pub fn at(&self, x: DVec3) -> f64 {
        let mut l = self.target;
        for (item, d2) in self
            .tree
            .nearest_neighbor_iter_with_distance_2(&x.to_array())
        {
            let d = d2.sqrt();
            if self.shortest + Self::GRADE * (d - self.widest) >= l {
                break;
            }
            let b = &self.balls[item.data as usize];
            l = l.min(b.length + Self::GRADE * (d - b.radius).max(0.0));
        }
        l
    }

    /// Adds `b` unless a ball already asks for edges as short where `b`
    /// would: the field is then unchanged.
    pub fn refine(&mut self, b: Refinement) -> bool {
        if self.at(b.centre) <= b.length {
            return false;
        }
        self.balls.push(b);
        true
    }

    /// The field again with its balls indexed (after [`Sizing::refine`]).
    pub fn rebuilt(self) -> Sizing {
        Sizing::new(self.target, self.balls)
    }
}

/// Bounding box of some points, as an `rstar` envelope.
pub fn envelope(points: &[DVec3]) -> AABB<[f64; 3]> {
    let lo = points.iter().fold(DVec3::INFINITY, |m, p| m.min(*p));
    let hi = points.iter().fold(DVec3::NEG_INFINITY, |m, p| m.max(*p));
    AABB::from_corners(lo.to_array(), hi.to_array())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizing_is_the_target_far_from_balls_and_graded_near_them() {
        let s = Sizing::new(
            10.0,
            vec![Refinement {
                centre: DVec3::ZERO,
                radius: 1.0,
                length: 2.0,
            }],
        );
        assert_eq!(s.at(DVec3::new(0.5, 0.0, 0.0)), 2.0);
        // 2 past the ball's radius: the ball's length plus the grade.
        assert_eq!(s.at(DVec3::new(3.0, 0.0, 0.0)), 2.0 + 2.0 * Sizing::GRADE);
        assert_eq!(s.at(DVec3::new(100.0, 0.0, 0.0)), 10.0);
        // Two balls: the nearer, shorter one rules; refine skips a ball
        // the field already covers.
        let mut s = s;
        assert!(!s.refine(Refinement {
            centre: DVec3::new(0.2, 0.0, 0.0),
            radius: 0.1,
            length: 3.0,
        }));
        assert!(s.refine(Refinement {
            centre: DVec3::new(50.0, 0.0, 0.0),
            radius: 1.0,
            length: 1.0,
        }));
        let s = s.rebuilt();
        assert_eq!(s.at(DVec3::new(50.0, 0.0, 0.0)), 1.0);
        assert_eq!(s.at(DVec3::new(0.0, 0.0, 0.0)), 2.0);
    }
}
