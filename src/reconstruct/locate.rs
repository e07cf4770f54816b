//! Point location: the formation and region at a point are those of the
//! nearest site (the point lies in its Voronoi cell, clipped to the box).
//!
//! The nearest site is found by a greedy walk on the Delaunay graph: from
//! a vertex, move to any neighbour nearer to the query until none is; on a
//! Delaunay triangulation the walk ends at the nearest vertex, because a
//! vertex whose Voronoi cell does not hold the query always has a Voronoi
//! neighbour nearer to it. One query starts at a vertex of the cell the
//! triangulation's exact `locate` returns; many queries run in parallel
//! over the snapshot, each chunk starting from its previous answer (the
//! triangulation object itself need not be shared between threads).

use super::{Point, Reconstruction, State};
use crate::data::FormationId;
use crate::delaunay::{Location, Tetrahedralization};
use crate::topology::RegionId;
use glam::DVec3;
use rayon::prelude::*;

/// The answer of a point location.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Located {
    /// The nearest site (index into the sites given).
    pub site: usize,
    /// Its formation (after recolouring).
    pub formation: FormationId,
    /// The region of its cell ([`RegionId::EXTERIOR`] for air).
    pub region: RegionId,
}

/// Delaunay neighbours of every vertex, compressed rows.
pub(crate) struct Adjacency {
    start: Vec<u32>,
    next: Vec<u32>,
}

impl Adjacency {
    pub(crate) fn of(mesh: &Tetrahedralization) -> Adjacency {
        let n = mesh.points.len();
        let mut pairs: Vec<(u32, u32)> = mesh
            .tetrahedra
            .par_iter()
            .flat_map_iter(|t| {
                let mut out = Vec::with_capacity(12);
                for i in 0..4 {
                    for j in 0..4 {
                        if i != j {
                            out.push((t[i], t[j]));
                        }
                    }
                }
                out
            })
            .collect();
        pairs.par_sort_unstable();
        pairs.dedup();
        let mut start = vec![0u32; n + 1];
        for &(a, _) in &pairs {
            start[a as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        Adjacency {
            start,
            next: pairs.into_iter().map(|p| p.1).collect(),
        }
    }

    pub(crate) fn neighbours(&self, v: u32) -> &[u32] {
        &self.next[self.start[v as usize] as usize..self.start[v as usize + 1] as usize]
    }
}

/// Nearest vertex to `q` from `v` (ties: the smaller index).
fn walk(mesh: &Tetrahedralization, adj: &Adjacency, mut v: u32, q: DVec3) -> u32 {
    let d = |u: u32| (mesh.points[u as usize] - q).length_squared();
    let mut dv = d(v);
    loop {
        let mut best = (dv, v);
        for &u in adj.neighbours(v) {
            let du = d(u);
            if (du, u) < best {
                best = (du, u);
            }
        }
        if best.1 == v {
            return v;
        }
        (dv, v) = best;
    }
}

/// The site, formation and region of triangulation point `v`.
fn answer(st: &State, site_formation: &[Option<FormationId>], v: u32) -> Option<Located> {
    {
        let v = match st.points[v as usize] {
            Point::Site(_) => v,
            // On a box plane a site and its mirror tie.
            Point::Mirror { of, .. } => of,
            Point::Far => return None,
        };
        let Point::Site(i) = st.points[v as usize] else {
            return None;
        };
        Some(Located {
            site: i as usize,
            formation: site_formation[i as usize]?,
            region: st.region[v as usize],
        })
    }
}

impl Reconstruction {
    fn adjacency(&self) -> &Adjacency {
        self.state
            .adjacency
            .get_or_init(|| Adjacency::of(&self.state.mesh))
    }
}

/// Whether a local point is in the (closed) box.
fn in_box(b: &crate::geom::Aabb, q: DVec3) -> bool {
    (0..3).all(|k| q[k] >= b.min[k] && q[k] <= b.max[k])
}

pub(crate) fn locate(r: &Reconstruction, p: DVec3) -> Option<Located> {
    let q = r.frame.unrounded(p);
    if !in_box(&r.frame.bounds, q) {
        return None;
    }
    let location = match r.tri.lock() {
        Ok(t) => t.locate(q),
        Err(poisoned) => poisoned.into_inner().locate(q),
    };
    // The located cell only gives the walk a near start; the greedy walk
    // on the Delaunay graph reaches the nearest site from any vertex, so a
    // failed native location (out of memory) starts it at vertex 0.
    let start = match location {
        Ok(Location::InCell(c)) => c[0],
        Ok(Location::OnFacet(f)) => f[0],
        Ok(Location::OnEdge(e)) => e[0],
        Ok(Location::OnVertex(v)) => v,
        Ok(Location::OutsideHull { visible_facet }) => visible_facet[0],
        Err(_) => 0,
    };
    let start = r.state.mesh.representative[start as usize];
    let v = walk(&r.state.mesh, r.adjacency(), start, q);
    answer(&r.state, &r.site_formation, v)
}

pub(crate) fn locate_many(r: &Reconstruction, points: &[DVec3]) -> Vec<Option<Located>> {
    let adj = r.adjacency();
    let (st, sf, frame) = (&r.state, &r.site_formation[..], r.frame);
    let mesh = &st.mesh;
    let first = st.site_point.iter().flatten().next().copied().unwrap_or(0);
    points
        .par_chunks(256)
        .flat_map_iter(|chunk| {
            let mut v = first;
            chunk
                .iter()
                .map(|&p| {
                    let q = frame.unrounded(p);
                    if !in_box(&frame.bounds, q) {
                        return None;
                    }
                    v = walk(mesh, adj, v, q);
                    answer(st, sf, v)
                })
                .collect::<Vec<_>>()
        })
        .collect()
}
