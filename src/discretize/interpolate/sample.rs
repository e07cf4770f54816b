//! Sampling the horizons of a solved field: points where φ = level along
//! lattice lines, and the spatial look-ups that decide which samples may
//! become site pairs (topography, faults, observed sites).

use glam::{DVec2, DVec3};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};

use super::field::ScalarField;
use crate::geom::{point_triangle_distance, Aabb};

/// A point on a horizon with the field's younging direction there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HorizonPoint {
    /// Index of the horizon (level).
    pub horizon: usize,
    /// Position (local frame).
    pub position: DVec3,
    /// Unit gradient of the field (toward younger rock).
    pub younging: DVec3,
}

/// Points of every horizon on lines parallel to each axis, `spacing` apart
/// in the two other axes. A crossing on a line along axis `a` is kept only
/// where `a` is the dominant axis of the gradient (ties to the lower axis),
/// so each part of a surface is sampled once, from the direction that
/// meets it most squarely: the samples' spacing on the surface lies
/// between `spacing` and `√3 · spacing`.
pub fn horizon_points(field: &ScalarField, b: &Aabb, spacing: f64) -> Vec<HorizonPoint> {
    let mut out = Vec::new();
    let size = b.size();
    let ds = field.grid.h.min_element() / 2.0;
    for a in 0..3 {
        let (u, v) = ((a + 1) % 3, (a + 2) % 3);
        let nu = ((size[u] / spacing).floor() as usize).max(1);
        let nv = ((size[v] / spacing).floor() as usize).max(1);
        let steps = ((size[a] / ds).ceil() as usize).max(1);
        for iu in 0..nu {
            for iv in 0..nv {
                let mut p0 = b.min;
                p0[u] += (iu as f64 + 0.5) * size[u] / nu as f64;
                p0[v] += (iv as f64 + 0.5) * size[v] / nv as f64;
                let at = |t: f64| {
                    let mut p = p0;
                    p[a] = b.min[a] + t * size[a];
                    p
                };
                let phi: Vec<f64> = (0..=steps)
                    .map(|s| field.value(at(s as f64 / steps as f64)))
                    .collect();
                for (horizon, &level) in field.levels.iter().enumerate() {
                    for s in 0..steps {
                        let (f0, f1) = (phi[s] - level, phi[s + 1] - level);
                        if (f0 < 0.0) == (f1 < 0.0) {
                            continue;
                        }
                        let (mut lo, mut hi) =
                            (s as f64 / steps as f64, (s + 1) as f64 / steps as f64);
                        let neg_lo = f0 < 0.0;
                        for _ in 0..40 {
                            let mid = 0.5 * (lo + hi);
                            if (field.value(at(mid)) - level < 0.0) == neg_lo {
                                lo = mid;
                            } else {
                                hi = mid;
                            }
                        }
                        let p = at(0.5 * (lo + hi));
                        let g = field.gradient(p);
                        let len = g.length();
                        if !(len > 0.0 && len.is_finite()) {
                            continue;
                        }
                        let m = g.abs();
                        let dominant = if m.x >= m.y && m.x >= m.z {
                            0
                        } else if m.y >= m.z {
                            1
                        } else {
                            2
                        };
                        if dominant == a {
                            out.push(HorizonPoint {
                                horizon,
                                position: p,
                                younging: g / len,
                            });
                        }
                    }
                }
            }
        }
    }
    out
}

type Tri = GeomWithData<Rectangle<[f64; 3]>, usize>;

/// Triangles in an R*-tree, for distances and segment crossings.
pub struct Triangles {
    tris: Vec<[DVec3; 3]>,
    tree: RTree<Tri>,
}

impl Triangles {
    /// From triangles (local frame).
    pub fn new(tris: Vec<[DVec3; 3]>) -> Triangles {
        let items = tris
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let lo = t[0].min(t[1]).min(t[2]);
                let hi = t[0].max(t[1]).max(t[2]);
                GeomWithData::new(Rectangle::from_corners(lo.to_array(), hi.to_array()), i)
            })
            .collect();
        Triangles {
            tris,
            tree: RTree::bulk_load(items),
        }
    }

    /// Whether there is no triangle.
    pub fn is_empty(&self) -> bool {
        self.tris.is_empty()
    }

    /// Whether the closed segment a–b crosses a triangle (exact
    /// orientation tests; touching counts as crossing).
    pub fn crosses(&self, a: DVec3, b: DVec3) -> bool {
        if self.tris.is_empty() {
            return false;
        }
        let env = AABB::from_corners(a.min(b).to_array(), a.max(b).to_array());
        self.tree
            .locate_in_envelope_intersecting(&env)
            .any(|t| segment_crosses_triangle(a, b, &self.tris[t.data]))
    }

    /// Whether a triangle lies within `r` of `p`.
    pub fn within(&self, p: DVec3, r: f64) -> bool {
        if self.tris.is_empty() {
            return false;
        }
        let env = AABB::from_corners((p - r).to_array(), (p + r).to_array());
        self.tree.locate_in_envelope_intersecting(&env).any(|t| {
            let [a, b, c] = self.tris[t.data];
            point_triangle_distance(p, a, b, c) <= r
        })
    }
}

fn orient(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> f64 {
    let c3 = |p: DVec3| robust::Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    };
    robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Exact test: the segment p–q and the triangle share a point (the
/// segment's ends on opposite sides or on the plane, and the segment's
/// line inside or on every edge). A segment lying in the triangle's plane
/// is not a crossing (it separates nothing).
pub fn segment_crosses_triangle(p: DVec3, q: DVec3, t: &[DVec3; 3]) -> bool {
    let sp = orient(t[0], t[1], t[2], p);
    let sq = orient(t[0], t[1], t[2], q);
    if (sp > 0.0 && sq > 0.0) || (sp < 0.0 && sq < 0.0) || (sp == 0.0 && sq == 0.0) {
        return false;
    }
    let e0 = orient(p, q, t[0], t[1]);
    let e1 = orient(p, q, t[1], t[2]);
    let e2 = orient(p, q, t[2], t[0]);
    (e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0) || (e0 <= 0.0 && e1 <= 0.0 && e2 <= 0.0)
}

/// The topography as a height field: the highest triangle above (x, y).
pub struct Terrain {
    tris: Vec<[DVec3; 3]>,
    tree: RTree<GeomWithData<Rectangle<[f64; 2]>, usize>>,
}

impl Terrain {
    /// From triangles (local frame).
    pub fn new(tris: Vec<[DVec3; 3]>) -> Terrain {
        let items = tris
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let lo = t[0].min(t[1]).min(t[2]);
                let hi = t[0].max(t[1]).max(t[2]);
                GeomWithData::new(Rectangle::from_corners([lo.x, lo.y], [hi.x, hi.y]), i)
            })
            .collect();
        Terrain {
            tris,
            tree: RTree::bulk_load(items),
        }
    }

    /// Elevation at (x, y), `None` off the surface.
    pub fn elevation(&self, x: f64, y: f64) -> Option<f64> {
        let q = DVec2::new(x, y);
        let env = AABB::from_point([x, y]);
        let mut best: Option<f64> = None;
        for t in self.tree.locate_in_envelope_intersecting(&env) {
            let [a, b, c] = self.tris[t.data];
            let (a2, b2, c2) = (a.truncate(), b.truncate(), c.truncate());
            let area = (b2 - a2).perp_dot(c2 - a2);
            if area == 0.0 {
                continue;
            }
            let wa = (b2 - q).perp_dot(c2 - q) / area;
            let wb = (c2 - q).perp_dot(a2 - q) / area;
            let wc = 1.0 - wa - wb;
            let tol = -1e-12;
            if wa >= tol && wb >= tol && wc >= tol {
                let z = wa * a.z + wb * b.z + wc * c.z;
                best = Some(best.map_or(z, |m: f64| m.max(z)));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dist(p: DVec3, t: &[DVec3; 3]) -> f64 {
        point_triangle_distance(p, t[0], t[1], t[2])
    }

    #[test]
    fn point_triangle_distance_by_region() {
        let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
        assert!((dist(DVec3::new(0.2, 0.2, 3.0), &t) - 3.0).abs() < 1e-12);
        assert!((dist(DVec3::new(-1.0, -1.0, 0.0), &t) - 2f64.sqrt()).abs() < 1e-12);
        assert!((dist(DVec3::new(0.5, -2.0, 0.0), &t) - 2.0).abs() < 1e-12);
        let h = dist(DVec3::new(1.0, 1.0, 0.0), &t);
        assert!((h - 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn segment_crossing_is_exact_on_edges() {
        let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let z = |x: f64, y: f64| (DVec3::new(x, y, -1.0), DVec3::new(x, y, 1.0));
        let (p, q) = z(0.25, 0.25);
        assert!(segment_crosses_triangle(p, q, &t));
        let (p, q) = z(0.5, 0.5); // through the hypotenuse
        assert!(segment_crosses_triangle(p, q, &t));
        let (p, q) = z(0.6, 0.6);
        assert!(!segment_crosses_triangle(p, q, &t));
        // In the plane: not a crossing.
        assert!(!segment_crosses_triangle(
            DVec3::new(-1.0, 0.2, 0.0),
            DVec3::new(2.0, 0.2, 0.0),
            &t
        ));
    }

    #[test]
    fn terrain_interpolates_its_triangles() {
        let t = Terrain::new(vec![[
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(2.0, 0.0, 3.0),
            DVec3::new(0.0, 2.0, 1.0),
        ]]);
        assert!((t.elevation(1.0, 0.5).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(t.elevation(3.0, 3.0), None);
    }
}
