//! Two-dimensional sampling shared by surfaces, the map and faults: a copy
//! of the surface refined by longest-edge bisection (Rivara) until no edge
//! exceeds the step. Bisection keeps the mesh conforming and every new
//! vertex on the input surface (it is the midpoint of an edge lying in an
//! input triangle), so the same operation serves the initial sampling
//! ("vertices plus interior samples at the step", Fig. 2c) and the local
//! halving of the adaptive option.

use glam::DVec3;
use std::collections::{BTreeSet, HashMap};

use crate::data::TriSurface;

/// A conforming triangle mesh with per-vertex normals.
#[derive(Clone, Debug, Default)]
pub(crate) struct SampleMesh {
    pub vertices: Vec<DVec3>,
    /// Linear interpolations of the input vertex normals (not normalised:
    /// a midpoint's value is the mean of its ends', so a sample's normal
    /// is the barycentric interpolation of the input's).
    pub normals: Vec<DVec3>,
    tris: Vec<[u32; 3]>,
    alive: Vec<bool>,
    edge_tris: HashMap<(u32, u32), Vec<usize>>,
}

fn key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

impl SampleMesh {
    /// The input surface with angle-weighted vertex normals, degenerate
    /// triangles dropped. When `up` is set the normals are flipped so that
    /// their area-weighted mean points up (unless the surface is vertical).
    pub fn from_surface(s: &TriSurface, up: bool) -> SampleMesh {
        let mut m = SampleMesh {
            vertices: s.vertices.clone(),
            normals: vec![DVec3::ZERO; s.vertices.len()],
            ..SampleMesh::default()
        };
        let mut mean = DVec3::ZERO;
        for t in &s.triangles {
            if t.iter().any(|&i| i as usize >= s.vertices.len()) {
                continue;
            }
            let p = t.map(|i| s.vertices[i as usize]);
            let n = (p[1] - p[0]).cross(p[2] - p[0]);
            if n.length().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
                || t[0] == t[1]
                || t[1] == t[2]
                || t[0] == t[2]
            {
                continue;
            }
            mean += n;
            let un = n.normalize();
            for k in 0..3 {
                let (a, b) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
                let angle = a.angle_between(b);
                m.normals[t[k] as usize] += un * angle;
            }
            m.push_tri(*t);
        }
        if up && mean.z < -1e-9 * mean.length() {
            for n in &mut m.normals {
                *n = -*n;
            }
        }
        for n in &mut m.normals {
            if n.length() > 0.0 {
                *n = n.normalize();
            }
        }
        m
    }

    fn push_tri(&mut self, t: [u32; 3]) {
        let id = self.tris.len();
        self.tris.push(t);
        self.alive.push(true);
        for k in 0..3 {
            self.edge_tris
                .entry(key(t[k], t[(k + 1) % 3]))
                .or_default()
                .push(id);
        }
    }

    fn kill_tri(&mut self, id: usize) {
        self.alive[id] = false;
        let t = self.tris[id];
        for k in 0..3 {
            let e = key(t[k], t[(k + 1) % 3]);
            if let Some(v) = self.edge_tris.get_mut(&e) {
                v.retain(|&x| x != id);
                if v.is_empty() {
                    self.edge_tris.remove(&e);
                }
            }
        }
    }

    fn len2(&self, e: (u32, u32)) -> f64 {
        (self.vertices[e.0 as usize] - self.vertices[e.1 as usize]).length_squared()
    }

    /// The longest edge of a triangle; ties broken by vertex ids so that
    /// the refinement is deterministic.
    fn longest(&self, id: usize) -> (u32, u32) {
        let t = self.tris[id];
        let mut best = key(t[0], t[1]);
        for k in 1..3 {
            let e = key(t[k], t[(k + 1) % 3]);
            let (l, lb) = (self.len2(e), self.len2(best));
            if l > lb || (l == lb && e > best) {
                best = e;
            }
        }
        best
    }

    /// Whether the edge is in the mesh.
    pub fn has_edge(&self, a: u32, b: u32) -> bool {
        self.edge_tris.contains_key(&key(a, b))
    }

    /// Bisects edge `(a, b)` after bisecting, recursively, the longest edge
    /// of every neighbouring triangle for which `(a, b)` is not the longest
    /// (Rivara's rule, which keeps the mesh conforming and its angles
    /// bounded).
    pub fn bisect(&mut self, a: u32, b: u32) {
        let e = key(a, b);
        let mut guard = 0;
        loop {
            guard += 1;
            let Some(ts) = self.edge_tris.get(&e).cloned() else {
                return;
            };
            let other = ts
                .iter()
                .map(|&t| (t, self.longest(t)))
                .find(|&(_, l)| l != e);
            match other {
                Some((_, l)) if guard < 64 => self.bisect(l.0, l.1),
                _ => break,
            }
        }
        let Some(ts) = self.edge_tris.get(&e).cloned() else {
            return;
        };
        let m = self.vertices.len() as u32;
        let (pa, pb) = (self.vertices[e.0 as usize], self.vertices[e.1 as usize]);
        self.vertices.push((pa + pb) * 0.5);
        let n = self.normals[e.0 as usize] + self.normals[e.1 as usize];
        self.normals.push(n * 0.5);
        for id in ts {
            let t = self.tris[id];
            self.kill_tri(id);
            // Rotate so that the bisected edge is (t0, t1); keep orientation.
            let r = (0..3)
                .find(|&k| key(t[k], t[(k + 1) % 3]) == e)
                .expect("the triangle holds the edge");
            let (u, v, w) = (t[r], t[(r + 1) % 3], t[(r + 2) % 3]);
            self.push_tri([u, m, w]);
            self.push_tri([m, v, w]);
        }
    }

    /// Bisects until no edge is longer than `step`.
    pub fn refine_to(&mut self, step: f64) {
        let s2 = step * step;
        loop {
            let mut long: Vec<(u32, u32)> = self
                .edge_tris
                .keys()
                .copied()
                .filter(|&e| self.len2(e) > s2)
                .collect();
            if long.is_empty() {
                return;
            }
            long.sort_by(|x, y| self.len2(*y).total_cmp(&self.len2(*x)).then(x.cmp(y)));
            for e in long {
                if self.has_edge(e.0, e.1) && self.len2(e) > s2 {
                    self.bisect(e.0, e.1);
                }
            }
        }
    }

    /// Unique edges, sorted.
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let set: BTreeSet<(u32, u32)> = self.edge_tris.keys().copied().collect();
        set.into_iter().collect()
    }

    /// Vertices used by at least one triangle (isolated input vertices make
    /// no sample).
    pub fn used(&self) -> Vec<bool> {
        let mut u = vec![false; self.vertices.len()];
        for (t, &alive) in self.tris.iter().zip(&self.alive) {
            if alive {
                for &i in t {
                    u[i as usize] = true;
                }
            }
        }
        u
    }

    /// The two vertices opposite an interior edge (one per triangle).
    pub fn opposite(&self, a: u32, b: u32) -> Option<(u32, u32)> {
        let ts = self.edge_tris.get(&key(a, b))?;
        let [t, u] = ts.as_slice() else {
            return None;
        };
        let other = |id: usize| {
            self.tris[id]
                .into_iter()
                .find(|&v| v != a && v != b)
                .expect("a triangle has a third vertex")
        };
        Some((other(*t), other(*u)))
    }

    /// Edge length.
    pub fn length(&self, a: u32, b: u32) -> f64 {
        self.len2(key(a, b)).sqrt()
    }

    /// Live triangles.
    #[cfg(test)]
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        self.tris
            .iter()
            .zip(&self.alive)
            .filter(|(_, &a)| a)
            .map(|(t, _)| *t)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refine_keeps_area_and_conformity() {
        let s = TriSurface {
            vertices: vec![
                DVec3::ZERO,
                DVec3::new(10.0, 0.0, 0.0),
                DVec3::new(10.0, 10.0, 0.0),
                DVec3::new(0.0, 10.0, 0.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        };
        let mut m = SampleMesh::from_surface(&s, true);
        m.refine_to(3.0);
        let tris = m.triangles();
        let area: f64 = tris
            .iter()
            .map(|t| {
                let p = t.map(|i| m.vertices[i as usize]);
                (p[1] - p[0]).cross(p[2] - p[0]).z * 0.5
            })
            .sum();
        assert!((area - 100.0).abs() < 1e-9, "{area}");
        for (a, b) in m.edges() {
            assert!(m.length(a, b) <= 3.0 + 1e-12);
            let n = m.edge_tris[&(a, b)].len();
            assert!(n == 1 || n == 2);
        }
        assert!(m
            .normals
            .iter()
            .all(|n| (n.normalize() - DVec3::Z).length() < 1e-12));
    }
}
