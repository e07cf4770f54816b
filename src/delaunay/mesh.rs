//! A back-end-neutral snapshot of a tetrahedralisation, with the checks the
//! differential tests rely on (orientation, adjacency, empty spheres, hull).

use crate::geom::predicates::{insphere_raw, orient3d_raw, Sign};
use crate::geom::{tet_volume, LocalFrame};
use glam::DVec3;
use std::collections::HashMap;
use thiserror::Error;

/// Marks a missing neighbour: the facet is on the convex hull.
pub const NO_NEIGHBOR: u32 = u32::MAX;

/// The vertices of facet `i` of a cell `[v0, v1, v2, v3]`, ordered so that
/// the facet's normal (right-hand rule) points away from vertex `i`, i.e.
/// out of the cell.
pub const FACET_VERTICES: [[usize; 3]; 4] = [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]];

/// A defect found by one of the checks of [`Tetrahedralization`].
#[derive(Debug, Error, Clone, PartialEq)]
pub enum MeshDefect {
    /// A cell is flat or negatively oriented.
    #[error("cell {cell} {vertices:?} is not positively oriented")]
    Orientation {
        /// Cell index.
        cell: usize,
        /// Its vertices.
        vertices: [u32; 4],
    },
    /// Neighbour links are not symmetric or the shared facet differs.
    #[error("cells {cell} and {other} are not mutual neighbours across facet {facet}")]
    Adjacency {
        /// Cell index.
        cell: usize,
        /// Facet index in `cell`.
        facet: usize,
        /// The neighbour it names.
        other: u32,
    },
    /// A vertex lies strictly inside a cell's circumsphere.
    #[error("vertex {vertex} lies strictly inside the circumsphere of cell {cell} {vertices:?}")]
    EmptySphere {
        /// Cell index.
        cell: usize,
        /// Its vertices.
        vertices: [u32; 4],
        /// The offending vertex.
        vertex: u32,
    },
    /// The hull is not convex at an edge.
    #[error("hull facets {facet:?} and {other:?} form a reflex edge")]
    HullNotConvex {
        /// A hull facet.
        facet: [u32; 3],
        /// The adjacent hull facet.
        other: [u32; 3],
    },
    /// A vertex is in no cell.
    #[error("distinct vertex {vertex} is in no cell")]
    MissingVertex {
        /// The vertex.
        vertex: u32,
    },
    /// The Euler characteristic of the triangulated ball is not 1.
    #[error("V - E + F - T = {value}, expected 1 for a triangulated ball")]
    Euler {
        /// The value found.
        value: i64,
    },
}

/// A tetrahedralisation as plain arrays, the same for every back end.
///
/// Cells are positively oriented (`orient3d(v0, v1, v2, v3) > 0`);
/// `neighbors[c][i]` is the cell across the facet opposite `v_i`, or
/// [`NO_NEIGHBOR`] on the convex hull. Vertex ids are input indices.
#[derive(Clone, Debug, Default)]
pub struct Tetrahedralization {
    /// Every input point, duplicates included.
    pub points: Vec<DVec3>,
    /// For each input point, the vertex id representing it (the smallest
    /// index with the same coordinates).
    pub representative: Vec<u32>,
    /// Finite cells.
    pub tetrahedra: Vec<[u32; 4]>,
    /// Neighbour cells, facet `i` opposite vertex `i`.
    pub neighbors: Vec<[u32; 4]>,
}

impl Tetrahedralization {
    /// Number of distinct vertices.
    pub fn num_vertices(&self) -> usize {
        self.representative
            .iter()
            .enumerate()
            .filter(|&(i, &r)| r as usize == i)
            .count()
    }

    /// Number of finite cells.
    pub fn num_cells(&self) -> usize {
        self.tetrahedra.len()
    }

    /// Hull facets, oriented with their normal pointing out of the hull.
    pub fn hull_facets(&self) -> Vec<[u32; 3]> {
        let mut out = Vec::new();
        for (c, nb) in self.neighbors.iter().enumerate() {
            for (i, &n) in nb.iter().enumerate() {
                if n == NO_NEIGHBOR {
                    let t = self.tetrahedra[c];
                    out.push(FACET_VERTICES[i].map(|k| t[k]));
                }
            }
        }
        out
    }

    /// Sorted list of sorted vertex quadruples: equal for two back ends iff
    /// they produced the same tetrahedralisation.
    pub fn canonical_cells(&self) -> Vec<[u32; 4]> {
        let mut cells: Vec<[u32; 4]> = self
            .tetrahedra
            .iter()
            .map(|t| {
                let mut s = *t;
                s.sort_unstable();
                s
            })
            .collect();
        cells.sort_unstable();
        cells
    }

    /// Sorted list of sorted hull facets.
    pub fn canonical_hull(&self) -> Vec<[u32; 3]> {
        let mut f: Vec<[u32; 3]> = self
            .hull_facets()
            .into_iter()
            .map(|mut t| {
                t.sort_unstable();
                t
            })
            .collect();
        f.sort_unstable();
        f
    }

    /// Unique edges, each as `[low, high]`, sorted.
    pub fn edges(&self) -> Vec<[u32; 2]> {
        let mut e: Vec<[u32; 2]> = Vec::with_capacity(self.tetrahedra.len() * 7);
        for t in &self.tetrahedra {
            for i in 0..4 {
                for j in i + 1..4 {
                    e.push([t[i].min(t[j]), t[i].max(t[j])]);
                }
            }
        }
        e.sort_unstable();
        e.dedup();
        e
    }

    fn raw(&self, v: u32) -> [f64; 3] {
        self.points[v as usize].to_array()
    }

    /// A local frame around the points, for constructions.
    pub fn frame(&self) -> LocalFrame {
        LocalFrame::around(&self.points)
    }

    /// Total volume of the cells (computed in the local frame).
    pub fn volume(&self) -> f64 {
        let f = self.frame();
        let p = |v: u32| f.to_local(self.points[v as usize]);
        self.tetrahedra
            .iter()
            .map(|t| tet_volume(p(t[0]), p(t[1]), p(t[2]), p(t[3])))
            .sum()
    }

    /// Volume enclosed by the hull facets (divergence theorem, local frame).
    pub fn hull_volume(&self) -> f64 {
        let f = self.frame();
        let p = |v: u32| f.to_local(self.points[v as usize]);
        self.hull_facets()
            .iter()
            .map(|h| p(h[0]).dot(p(h[1]).cross(p(h[2]))) / 6.0)
            .sum()
    }

    /// Exact structural checks: positive orientation of every cell,
    /// symmetric adjacency with matching facets, every distinct vertex used,
    /// and V − E + F − T = 1.
    pub fn check_structure(&self) -> Result<(), MeshDefect> {
        let mut used = vec![false; self.points.len()];
        for (c, t) in self.tetrahedra.iter().enumerate() {
            let [a, b, cc, d] = t.map(|v| self.raw(v));
            if orient3d_raw(&a, &b, &cc, &d) != Sign::Positive {
                return Err(MeshDefect::Orientation {
                    cell: c,
                    vertices: *t,
                });
            }
            for &v in t {
                used[v as usize] = true;
            }
            for i in 0..4 {
                let n = self.neighbors[c][i];
                if n == NO_NEIGHBOR {
                    continue;
                }
                let bad = MeshDefect::Adjacency {
                    cell: c,
                    facet: i,
                    other: n,
                };
                let u = self.tetrahedra.get(n as usize).ok_or(bad.clone())?;
                let back = self.neighbors[n as usize]
                    .iter()
                    .position(|&m| m as usize == c);
                let Some(j) = back else { return Err(bad) };
                let mut f1: Vec<u32> = (0..4).filter(|&k| k != i).map(|k| t[k]).collect();
                let mut f2: Vec<u32> = (0..4).filter(|&k| k != j).map(|k| u[k]).collect();
                f1.sort_unstable();
                f2.sort_unstable();
                if f1 != f2 || t[i] == u[j] {
                    return Err(bad);
                }
            }
        }
        for (i, &r) in self.representative.iter().enumerate() {
            if r as usize == i && !used[i] {
                return Err(MeshDefect::MissingVertex { vertex: i as u32 });
            }
        }
        let v = self.num_vertices() as i64;
        let e = self.edges().len() as i64;
        let interior = self
            .neighbors
            .iter()
            .flatten()
            .filter(|&&n| n != NO_NEIGHBOR)
            .count()
            / 2;
        let f = (interior + self.hull_facets().len()) as i64;
        let t = self.tetrahedra.len() as i64;
        let value = v - e + f - t;
        if value != 1 {
            return Err(MeshDefect::Euler { value });
        }
        Ok(())
    }

    /// The local Delaunay criterion, exactly: across every interior facet the
    /// opposite vertex is not strictly inside the circumsphere, and the hull
    /// is convex at every edge. With [`Self::check_structure`] this proves the
    /// empty-sphere property for all vertices (Delaunay's lemma).
    pub fn check_delaunay(&self) -> Result<(), MeshDefect> {
        self.check_structure()?;
        for (c, t) in self.tetrahedra.iter().enumerate() {
            let [a, b, cc, d] = t.map(|v| self.raw(v));
            for i in 0..4 {
                let n = self.neighbors[c][i];
                if n == NO_NEIGHBOR {
                    continue;
                }
                let u = self.tetrahedra[n as usize];
                let opposite = *u
                    .iter()
                    .find(|v| !t.contains(v))
                    .expect("checked adjacency");
                if insphere_raw(&a, &b, &cc, &d, &self.raw(opposite)) == Sign::Positive {
                    return Err(MeshDefect::EmptySphere {
                        cell: c,
                        vertices: *t,
                        vertex: opposite,
                    });
                }
            }
        }
        self.check_hull_convex()
    }

    /// Every hull edge is convex: for two hull facets sharing an edge, the
    /// third vertex of one is not strictly outside the other.
    pub fn check_hull_convex(&self) -> Result<(), MeshDefect> {
        let hull = self.hull_facets();
        let mut by_edge: HashMap<(u32, u32), usize> = HashMap::with_capacity(hull.len() * 3);
        for (k, f) in hull.iter().enumerate() {
            for e in 0..3 {
                by_edge.insert((f[e], f[(e + 1) % 3]), k);
            }
        }
        for f in &hull {
            for e in 0..3 {
                let (u, v) = (f[e], f[(e + 1) % 3]);
                let Some(&k) = by_edge.get(&(v, u)) else {
                    return Err(MeshDefect::HullNotConvex {
                        facet: *f,
                        other: *f,
                    });
                };
                let g = hull[k];
                let w = *g.iter().find(|&&x| x != u && x != v).expect("triangle");
                let [a, b, c] = f.map(|x| self.raw(x));
                if orient3d_raw(&a, &b, &c, &self.raw(w)) == Sign::Positive {
                    return Err(MeshDefect::HullNotConvex {
                        facet: *f,
                        other: g,
                    });
                }
            }
        }
        Ok(())
    }

    /// The empty-sphere property checked against every vertex: O(V·T), for
    /// small sets and for testing [`Self::check_delaunay`] itself.
    pub fn check_empty_sphere_brute_force(&self) -> Result<(), MeshDefect> {
        let verts: Vec<u32> = (0..self.points.len() as u32)
            .filter(|&i| self.representative[i as usize] == i)
            .collect();
        for (c, t) in self.tetrahedra.iter().enumerate() {
            let [a, b, cc, d] = t.map(|v| self.raw(v));
            for &v in &verts {
                if !t.contains(&v) && insphere_raw(&a, &b, &cc, &d, &self.raw(v)) == Sign::Positive
                {
                    return Err(MeshDefect::EmptySphere {
                        cell: c,
                        vertices: *t,
                        vertex: v,
                    });
                }
            }
        }
        Ok(())
    }

    /// Every vertex lies on the inner side (or on the plane) of every hull
    /// facet: the hull facets bound the convex hull. O(V·H).
    pub fn check_hull_contains_all(&self) -> Result<(), MeshDefect> {
        for f in self.hull_facets() {
            let [a, b, c] = f.map(|x| self.raw(x));
            for (i, p) in self.points.iter().enumerate() {
                if orient3d_raw(&a, &b, &c, &p.to_array()) == Sign::Positive {
                    return Err(MeshDefect::HullNotConvex {
                        facet: f,
                        other: [i as u32; 3],
                    });
                }
            }
        }
        Ok(())
    }
}
