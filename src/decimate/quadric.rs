//! Pure-Rust decimation: halfedge collapses in quadric-error order under an
//! explicit error bound.
//!
//! The algorithm is the one OpenMesh's `DecimaterT` runs with `ModQuadricT`
//! (Garland & Heckbert 1997) and our tolerance module, so that both back
//! ends give comparable surfaces:
//!
//! 1. every vertex carries the quadric of the planes of its faces;
//! 2. a vertex v₀ may collapse onto a neighbour v₁ (v₀ disappears, v₁ keeps
//!    its position) at cost `(Q₀ + Q₁)(p₁)`; the cheapest legal collapse of
//!    each vertex sits in a priority queue, re-evaluated when popped;
//! 3. a collapse is legal when it keeps the surface manifold (link
//!    condition, boundary stays boundary), keeps every moved face facing the
//!    same way (plan-view orientation, exactly, for height fields; normal
//!    otherwise), and keeps every original vertex that the collapse touches
//!    within the bound of one of the new faces.
//!
//! Invariant of step 3: each removed original vertex (a *sample*) is stored
//! on exactly one live face and lies within the bound of it, so the bound
//! holds for every original vertex at every step.

use glam::DVec3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::{check_tolerance, DecimateConfig, DecimateError, Decimator};
use crate::data::TriSurface;
use crate::geom::LocalFrame;

/// The pure-Rust decimator.
#[derive(Clone, Copy, Debug, Default)]
pub struct QuadricDecimator;

impl Decimator for QuadricDecimator {
    fn name(&self) -> &'static str {
        "pure"
    }

    fn decimate(
        &self,
        surface: &TriSurface,
        config: &DecimateConfig,
    ) -> Result<TriSurface, DecimateError> {
        check_tolerance(config.max_error)?;
        let mut m = Mesh::new(surface, config)?;
        m.run();
        Ok(m.output(surface))
    }
}

/// Exact plan-view orientation of (a, b, c): +1 counter-clockwise.
fn orient2(a: DVec3, b: DVec3, c: DVec3) -> i32 {
    let o = robust::orient2d(
        robust::Coord { x: a.x, y: a.y },
        robust::Coord { x: b.x, y: b.y },
        robust::Coord { x: c.x, y: c.y },
    );
    if o > 0.0 {
        1
    } else if o < 0.0 {
        -1
    } else {
        0
    }
}

/// Vertical distance from `s` to the plane of `t` when `t` covers `s` in
/// plan view (boundary included), else infinity. `orientation` is the
/// plan-view orientation of the faces (computed from `t` when `None`).
pub(crate) fn vertical_error(s: DVec3, t: &[DVec3; 3], orientation: Option<i32>) -> f64 {
    let o = orientation.unwrap_or_else(|| orient2(t[0], t[1], t[2]));
    if o == 0
        || orient2(t[0], t[1], s) * o < 0
        || orient2(t[1], t[2], s) * o < 0
        || orient2(t[2], t[0], s) * o < 0
    {
        return f64::INFINITY;
    }
    let (ab, ac, as_) = (t[1] - t[0], t[2] - t[0], s - t[0]);
    let cross = |u: DVec3, v: DVec3| u.x * v.y - u.y * v.x;
    let area = cross(ab, ac);
    if area == 0.0 {
        return f64::INFINITY;
    }
    let lb = cross(as_, ac) / area;
    let lc = cross(ab, as_) / area;
    (s.z - (t[0].z + lb * ab.z + lc * ac.z)).abs()
}

/// Euclidean distance from `p` to triangle `t` (Ericson, *Real-Time
/// Collision Detection* §5.1.5); infinity for a degenerate triangle.
pub(crate) fn point_triangle_distance(p: DVec3, t: &[DVec3; 3]) -> f64 {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (ap - ab * (d1 / (d1 - d3))).length();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (ap - ac * (d2 / (d2 - d6))).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (bp - (c - b) * w).length();
    }
    let denom = va + vb + vc;
    if denom <= 0.0 || !denom.is_finite() {
        return f64::INFINITY;
    }
    (ap - ab * (vb / denom) - ac * (vc / denom)).length()
}

/// A symmetric 4×4 quadric, upper triangle: a², ab, ac, ad, b², bc, bd, c², cd, d².
#[derive(Clone, Copy, Debug, Default)]
struct Quadric([f64; 10]);

impl Quadric {
    fn plane(n: DVec3, d: f64) -> Quadric {
        let (a, b, c) = (n.x, n.y, n.z);
        Quadric([
            a * a,
            a * b,
            a * c,
            a * d,
            b * b,
            b * c,
            b * d,
            c * c,
            c * d,
            d * d,
        ])
    }

    fn add(&mut self, o: &Quadric) {
        for (x, y) in self.0.iter_mut().zip(o.0.iter()) {
            *x += y;
        }
    }

    fn eval(&self, p: DVec3) -> f64 {
        let q = &self.0;
        let (x, y, z) = (p.x, p.y, p.z);
        q[0] * x * x
            + 2.0 * q[1] * x * y
            + 2.0 * q[2] * x * z
            + 2.0 * q[3] * x
            + q[4] * y * y
            + 2.0 * q[5] * y * z
            + 2.0 * q[6] * y
            + q[7] * z * z
            + 2.0 * q[8] * z
            + q[9]
    }
}

struct Candidate {
    cost: f64,
    v0: u32,
    stamp: u32,
}

impl PartialEq for Candidate {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Candidate {}
impl PartialOrd for Candidate {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Candidate {
    // Min-heap on cost; ties broken by vertex index so runs are repeatable.
    fn cmp(&self, o: &Self) -> Ordering {
        o.cost
            .total_cmp(&self.cost)
            .then_with(|| o.v0.cmp(&self.v0))
    }
}

struct Mesh {
    pos: Vec<DVec3>,
    faces: Vec<[u32; 3]>,
    face_alive: Vec<bool>,
    vf: Vec<Vec<u32>>,
    samples: Vec<Vec<DVec3>>,
    quadric: Vec<Quadric>,
    stamp: Vec<u32>,
    tolerance: f64,
    vertical: bool,
    orientation: i32,
}

/// Result of checking one collapse.
struct Plan {
    cost: f64,
    v1: u32,
}

impl Mesh {
    fn new(s: &TriSurface, config: &DecimateConfig) -> Result<Mesh, DecimateError> {
        let n = s.vertices.len();
        if let Some((i, p)) = s.vertices.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(DecimateError::InvalidSurface(format!(
                "vertex {i} has a non-finite coordinate ({p})"
            )));
        }
        let mut edges = std::collections::HashMap::new();
        for (t, f) in s.triangles.iter().enumerate() {
            if let Some(&v) = f.iter().find(|&&v| v as usize >= n) {
                return Err(DecimateError::InvalidSurface(format!(
                    "triangle {t} {f:?} names vertex {v}, but there are only {n} vertices"
                )));
            }
            if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
                return Err(DecimateError::InvalidSurface(format!(
                    "triangle {t} {f:?} repeats a vertex"
                )));
            }
            for k in 0..3 {
                if let Some(o) = edges.insert((f[k], f[(k + 1) % 3]), t) {
                    return Err(DecimateError::InvalidSurface(format!(
                        "triangles {o} and {t} both use the edge {} -> {}: non-manifold or inconsistently oriented",
                        f[k],
                        f[(k + 1) % 3]
                    )));
                }
            }
        }
        // Quadrics square coordinates: work relative to the data's centre
        // so UTM-size values keep their digits.
        let frame = LocalFrame::around(&s.vertices);
        let pos: Vec<DVec3> = s.vertices.iter().map(|&p| frame.to_local(p)).collect();
        let mut orientation = 1;
        if config.vertical_only {
            for (t, f) in s.triangles.iter().enumerate() {
                let o = orient2(pos[f[0] as usize], pos[f[1] as usize], pos[f[2] as usize]);
                if t == 0 {
                    orientation = o;
                }
                if o == 0 || o != orientation {
                    return Err(DecimateError::NotHeightField(format!(
                        "triangle {t} {f:?} is {} in plan view",
                        if o == 0 { "vertical" } else { "folded over" }
                    )));
                }
            }
        }
        let mut vf = vec![Vec::new(); n];
        let mut quadric = vec![Quadric::default(); n];
        for (t, f) in s.triangles.iter().enumerate() {
            let [a, b, c] = f.map(|i| pos[i as usize]);
            let nrm = (b - a).cross(c - a);
            let len = nrm.length();
            let q = if len > 0.0 {
                let u = nrm / len;
                Quadric::plane(u, -u.dot(a))
            } else {
                Quadric::default()
            };
            for &v in f {
                vf[v as usize].push(t as u32);
                quadric[v as usize].add(&q);
            }
        }
        Ok(Mesh {
            pos,
            faces: s.triangles.clone(),
            face_alive: vec![true; s.triangles.len()],
            vf,
            samples: vec![Vec::new(); s.triangles.len()],
            quadric,
            stamp: vec![0; n],
            // The same relative shrink as the native module, so a caller
            // re-measuring with other rounding still finds the bound held.
            tolerance: config.max_error * (1.0 - 1e-9),
            vertical: config.vertical_only,
            orientation,
        })
    }

    fn error(&self, s: DVec3, t: &[DVec3; 3]) -> f64 {
        if self.vertical {
            vertical_error(s, t, Some(self.orientation))
        } else {
            point_triangle_distance(s, t)
        }
    }

    /// Neighbours of `v` with the number of live faces each shared edge
    /// has (1 = boundary edge).
    fn neighbours(&self, v: u32) -> Vec<(u32, u32)> {
        let mut out: Vec<(u32, u32)> = Vec::new();
        for &f in &self.vf[v as usize] {
            for &w in &self.faces[f as usize] {
                if w == v {
                    continue;
                }
                match out.iter_mut().find(|e| e.0 == w) {
                    Some(e) => e.1 += 1,
                    None => out.push((w, 1)),
                }
            }
        }
        out
    }

    /// Checks the collapse v0 → v1; returns its cost when legal.
    fn check(&self, v0: u32, v1: u32, n0: &[(u32, u32)], b0: bool) -> Option<f64> {
        let edge_faces = n0.iter().find(|e| e.0 == v1)?.1;
        let n1 = self.neighbours(v1);
        let b1 = n1.iter().any(|e| e.1 == 1);
        // Moving a boundary vertex inward would shrink the footprint; an
        // interior edge between two boundary vertices would pinch the
        // surface into a non-manifold vertex.
        if b0 && !b1 {
            return None;
        }
        if b0 && b1 && edge_faces != 1 {
            return None;
        }
        // Link condition: the common neighbours are exactly the opposite
        // vertices of the faces on the edge.
        let opposite: Vec<u32> = self.vf[v0 as usize]
            .iter()
            .map(|&f| self.faces[f as usize])
            .filter(|f| f.contains(&v1))
            .flat_map(|f| f.into_iter().filter(|&w| w != v0 && w != v1))
            .collect();
        let common = n0
            .iter()
            .filter(|e| e.0 != v1 && n1.iter().any(|g| g.0 == e.0))
            .count();
        if common != opposite.len() {
            return None;
        }
        // A closed tetrahedron-like fan would collapse to a doubled face.
        if self.vf[v0 as usize].len() as u32 <= edge_faces {
            return None;
        }
        let p1 = self.pos[v1 as usize];
        let mut after: Vec<[DVec3; 3]> = Vec::new();
        let mut samples: Vec<DVec3> = vec![self.pos[v0 as usize]];
        for &f in &self.vf[v0 as usize] {
            samples.extend_from_slice(&self.samples[f as usize]);
            let tri = self.faces[f as usize];
            if tri.contains(&v1) {
                continue;
            }
            let before = tri.map(|i| self.pos[i as usize]);
            let moved = tri.map(|i| if i == v0 { p1 } else { self.pos[i as usize] });
            let ok = if self.vertical {
                orient2(moved[0], moved[1], moved[2]) == self.orientation
            } else {
                let a = (before[1] - before[0]).cross(before[2] - before[0]);
                let b = (moved[1] - moved[0]).cross(moved[2] - moved[0]);
                a.dot(b) > 0.0
            };
            if !ok {
                return None;
            }
            after.push(moved);
        }
        for s in &samples {
            if !after.iter().any(|t| self.error(*s, t) <= self.tolerance) {
                return None;
            }
        }
        let mut q = self.quadric[v0 as usize];
        q.add(&self.quadric[v1 as usize]);
        Some(q.eval(p1).max(0.0))
    }

    /// The cheapest legal collapse of `v0`.
    fn best(&self, v0: u32) -> Option<Plan> {
        if self.vf[v0 as usize].is_empty() {
            return None;
        }
        let n0 = self.neighbours(v0);
        let b0 = n0.iter().any(|e| e.1 == 1);
        let mut best: Option<Plan> = None;
        for &(v1, _) in &n0 {
            if let Some(cost) = self.check(v0, v1, &n0, b0) {
                if best.as_ref().is_none_or(|b| cost < b.cost) {
                    best = Some(Plan { cost, v1 });
                }
            }
        }
        best
    }

    fn collapse(&mut self, v0: u32, v1: u32) {
        let mut pending = vec![self.pos[v0 as usize]];
        let mut survivors = Vec::new();
        let faces = std::mem::take(&mut self.vf[v0 as usize]);
        for &f in &faces {
            pending.append(&mut self.samples[f as usize]);
            let tri = self.faces[f as usize];
            if tri.contains(&v1) {
                self.face_alive[f as usize] = false;
                for &w in &tri {
                    if w != v0 {
                        self.vf[w as usize].retain(|&g| g != f);
                    }
                }
            } else {
                for w in self.faces[f as usize].iter_mut() {
                    if *w == v0 {
                        *w = v1;
                    }
                }
                self.vf[v1 as usize].push(f);
                survivors.push(f);
            }
        }
        for s in pending {
            let mut best = (f64::INFINITY, None);
            for &f in &survivors {
                let t = self.faces[f as usize].map(|i| self.pos[i as usize]);
                let e = self.error(s, &t);
                if e < best.0 {
                    best = (e, Some(f));
                }
            }
            // check() accepted the collapse with the same faces and measure,
            // so every sample has a face; a miss would only drop a sample.
            if let (_, Some(f)) = best {
                self.samples[f as usize].push(s);
            }
        }
        let q0 = self.quadric[v0 as usize];
        self.quadric[v1 as usize].add(&q0);
        self.stamp[v0 as usize] += 1;
    }

    fn run(&mut self) {
        let mut heap = BinaryHeap::new();
        for v in 0..self.pos.len() as u32 {
            if let Some(p) = self.best(v) {
                heap.push(Candidate {
                    cost: p.cost,
                    v0: v,
                    stamp: self.stamp[v as usize],
                });
            }
        }
        while let Some(c) = heap.pop() {
            if c.stamp != self.stamp[c.v0 as usize] || self.vf[c.v0 as usize].is_empty() {
                continue;
            }
            // Neighbourhoods may have changed since the candidate was
            // queued: re-plan, and requeue when it got dearer.
            let Some(plan) = self.best(c.v0) else {
                continue;
            };
            if plan.cost > c.cost {
                self.stamp[c.v0 as usize] += 1;
                heap.push(Candidate {
                    cost: plan.cost,
                    v0: c.v0,
                    stamp: self.stamp[c.v0 as usize],
                });
                continue;
            }
            self.collapse(c.v0, plan.v1);
            let mut ring: Vec<u32> = self.neighbours(plan.v1).into_iter().map(|e| e.0).collect();
            ring.push(plan.v1);
            for v in ring {
                self.stamp[v as usize] += 1;
                if let Some(p) = self.best(v) {
                    heap.push(Candidate {
                        cost: p.cost,
                        v0: v,
                        stamp: self.stamp[v as usize],
                    });
                }
            }
        }
    }

    /// Live faces over the used vertices, in input order, with the input's
    /// exact coordinates.
    fn output(&self, input: &TriSurface) -> TriSurface {
        let mut remap = vec![u32::MAX; self.pos.len()];
        let mut used = vec![false; self.pos.len()];
        for (f, t) in self.faces.iter().enumerate() {
            if self.face_alive[f] {
                for &v in t {
                    used[v as usize] = true;
                }
            }
        }
        let mut vertices = Vec::new();
        for (v, &u) in used.iter().enumerate() {
            if u {
                remap[v] = vertices.len() as u32;
                vertices.push(input.vertices[v]);
            }
        }
        let triangles = self
            .faces
            .iter()
            .enumerate()
            .filter(|(f, _)| self.face_alive[*f])
            .map(|(_, t)| t.map(|v| remap[v as usize]))
            .collect();
        TriSurface {
            vertices,
            triangles,
        }
    }
}
