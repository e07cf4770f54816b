//! The exact Voronoi dual the model is cut from: Voronoi vertices as
//! clusters of co-spherical Delaunay cells, faces as rings of those
//! vertices.
//!
//! With symbolic perturbation a set of five or more co-spherical sites (a
//! lattice cube, a cube face's four co-circular corners, a site and its
//! mirrors) is triangulated into several cells with one and the same
//! circumcentre. Kept apart, they would give zero-length Voronoi edges and
//! zero-area faces, slivers that no geologist wants in a model. So a
//! Voronoi vertex is a **cluster**: the cells connected through facets
//! whose opposite vertex lies exactly on the cell's circumsphere (exact
//! `insphere == 0`). A cluster is keyed by the smallest sorted vertex
//! quadruple of its cells, which does not depend on cell numbering, so a
//! triangulation updated by insertion and one built from scratch give the
//! same keys; its position is the circumcentre of that quadruple, so they
//! give the same coordinates bitwise.
//!
//! Around a Delaunay edge the cells of one cluster are consecutive (the
//! true Voronoi face is a convex polygon). A face whose ring keeps fewer
//! than three distinct clusters has zero area (the edge lies inside a
//! co-spherical polytope or a co-circular polygon of the Delaunay
//! subdivision) and is not a face at all: it is dropped, and the faces
//! around it still close up, because they were all built from the same
//! clusters.

use crate::delaunay::voronoi::face_around_edge;
use crate::delaunay::{Tetrahedralization, NO_NEIGHBOR};
use crate::geom::circumcenter;
use crate::geom::predicates::{insphere_raw, Sign};
use glam::DVec3;
use rayon::prelude::*;

/// A Voronoi vertex: the smallest sorted vertex quadruple of its cluster.
pub type VertexKey = [u32; 4];

/// Key of a cell not looked at.
pub const NO_KEY: VertexKey = [u32::MAX; 4];

fn sorted(mut t: [u32; 4]) -> [u32; 4] {
    t.sort_unstable();
    t
}

/// The cells of the cluster of cell `c`: breadth-first over neighbours
/// whose opposite vertex lies exactly on the cell's circumsphere.
pub fn cluster_cells(mesh: &Tetrahedralization, c: u32) -> Vec<u32> {
    let mut seen = vec![c];
    let mut i = 0;
    while i < seen.len() {
        let t = seen[i];
        i += 1;
        let cell = mesh.tetrahedra[t as usize];
        let p = cell.map(|v| mesh.points[v as usize].to_array());
        for &n in &mesh.neighbors[t as usize] {
            if n == NO_NEIGHBOR || seen.contains(&n) {
                continue;
            }
            let other = mesh.tetrahedra[n as usize];
            let opp = other
                .iter()
                .copied()
                .find(|v| !cell.contains(v))
                .expect("neighbours share a facet");
            let q = mesh.points[opp as usize].to_array();
            if insphere_raw(&p[0], &p[1], &p[2], &p[3], &q) == Sign::Zero {
                seen.push(n);
            }
        }
    }
    seen
}

/// The cluster key of cell `c` (the smallest sorted quadruple of
/// [`cluster_cells`]).
pub fn cluster_key(mesh: &Tetrahedralization, c: u32) -> VertexKey {
    cluster_cells(mesh, c)
        .into_iter()
        .map(|t| sorted(mesh.tetrahedra[t as usize]))
        .min()
        .expect("a cluster holds its cell")
}

/// Cluster keys of every cell for which `wanted` holds (others get
/// [`NO_KEY`]), in parallel.
pub fn cluster_keys(
    mesh: &Tetrahedralization,
    wanted: impl Fn(&[u32; 4]) -> bool + Sync,
) -> Vec<VertexKey> {
    (0..mesh.tetrahedra.len() as u32)
        .into_par_iter()
        .map(|c| {
            if wanted(&mesh.tetrahedra[c as usize]) {
                cluster_key(mesh, c)
            } else {
                NO_KEY
            }
        })
        .collect()
}

/// The position of a Voronoi vertex: the circumcentre of its key cell.
pub fn key_centre(points: &[DVec3], k: &VertexKey) -> DVec3 {
    let p = k.map(|v| points[v as usize]);
    // Key cells are Delaunay cells, never flat; the fallback is unreachable
    // for a valid key.
    circumcenter(p[0], p[1], p[2], p[3]).unwrap_or(p[0])
}

/// Whether `start` is the smallest cell index around edge `(a, b)`: each
/// edge is then handled once, from one of its cells, with no sort of all
/// edges. Stops at the first smaller cell.
pub fn is_first_cell(mesh: &Tetrahedralization, a: u32, b: u32, start: u32) -> bool {
    let t = mesh.tetrahedra[start as usize];
    let mut ring = t.iter().copied().filter(|&v| v != a && v != b);
    let (mut keep, mut drop) = (ring.next().unwrap(), ring.next().unwrap());
    let mut c = start;
    loop {
        let cell = mesh.tetrahedra[c as usize];
        let i = cell.iter().position(|&x| x == drop).expect("ring vertex");
        let n = mesh.neighbors[c as usize][i];
        if n == start || n == NO_NEIGHBOR {
            return true;
        }
        if n < start {
            return false;
        }
        let u = mesh.tetrahedra[n as usize];
        let fresh = u
            .iter()
            .copied()
            .find(|&v| v != a && v != b && v != keep)
            .expect("a neighbour around the edge has one new ring vertex");
        drop = keep;
        keep = fresh;
        c = n;
    }
}

/// The Voronoi face of edge `(a, b)` (`a < b`) as a ring of cluster keys,
/// normal from `a` to `b`; `None` when it has zero area. `key` gives the
/// cluster key of every cell around the edge.
pub fn face_ring(
    mesh: &Tetrahedralization,
    key: impl Fn(u32) -> VertexKey,
    a: u32,
    b: u32,
    start: u32,
) -> Option<Vec<VertexKey>> {
    let face = face_around_edge(mesh, [a, b], start);
    debug_assert!(face.bounded, "edges with a site are interior");
    ring_of(face.vertices.iter().map(|&c| key(c)))
}

/// Consecutive equal keys collapsed (cyclically); `None` below three.
pub fn ring_of(cells: impl Iterator<Item = VertexKey>) -> Option<Vec<VertexKey>> {
    let mut ring: Vec<VertexKey> = Vec::new();
    for k in cells {
        debug_assert!(k != NO_KEY);
        if ring.last() != Some(&k) {
            ring.push(k);
        }
    }
    while ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    (ring.len() >= 3).then_some(ring)
}

/// Area of a planar polygon.
pub fn polygon_area(p: &[DVec3]) -> f64 {
    let mut a = DVec3::ZERO;
    for i in 1..p.len().saturating_sub(1) {
        a += (p[i] - p[0]).cross(p[i + 1] - p[0]);
    }
    a.length() / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delaunay::Backend;

    #[test]
    fn lattice_cube_cells_share_one_vertex() {
        // 3×3×3 lattice: the centre site's cell is a cube with 8 vertices
        // and 6 faces, however the perturbation split the cubes.
        let mut pts = Vec::new();
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..3 {
                    pts.push(DVec3::new(i as f64, j as f64, k as f64));
                }
            }
        }
        let mesh = Backend::Pure.build(&pts).unwrap().snapshot().unwrap();
        let keys = cluster_keys(&mesh, |_| true);
        let centre = 13u32;
        let mut faces = 0;
        let mut vertices = std::collections::BTreeSet::new();
        for (c, t) in mesh.tetrahedra.iter().enumerate() {
            for &b in t {
                if b == centre || !t.contains(&centre) {
                    continue;
                }
                let (a, b) = (centre.min(b), centre.max(b));
                if !is_first_cell(&mesh, a, b, c as u32) {
                    continue;
                }
                if let Some(r) = face_ring(&mesh, |c| keys[c as usize], a, b, c as u32) {
                    faces += 1;
                    assert_eq!(r.len(), 4);
                    for k in &r {
                        let p = key_centre(&mesh.points, k);
                        assert!((p - DVec3::splat(1.0)).abs().max_element() == 0.5);
                        vertices.insert(*k);
                    }
                    let poly: Vec<DVec3> = r.iter().map(|k| key_centre(&mesh.points, k)).collect();
                    assert!((polygon_area(&poly) - 1.0).abs() < 1e-12);
                }
            }
        }
        assert_eq!(faces, 6);
        assert_eq!(vertices.len(), 8);
    }
}
