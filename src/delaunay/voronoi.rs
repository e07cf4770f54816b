//! The Voronoi diagram as the dual of a Delaunay tetrahedralisation.
//!
//! * a Voronoi **vertex** per finite Delaunay cell: its circumcentre,
//!   computed relative to the cell's first vertex (local frame) so UTM-size
//!   coordinates keep their digits;
//! * a Voronoi **face** per Delaunay edge `(a, b)`: the cycle of the
//!   circumcentres of the cells around the edge, ordered so that its normal
//!   (right-hand rule) points from site `a` to site `b`; faces of hull edges
//!   are open chains extending to infinity and are marked unbounded;
//! * a Voronoi **cell** per site: its faces; the cells of hull sites are
//!   unbounded and marked as such.
//!
//! In Courrioux et al. (2001) the formations are unions of Voronoi cells of
//! sites of one colour, and the boundaries between formations are the faces
//! between sites of different colours.
//!
//! ```
//! use terrane::delaunay::{Backend, DVec3, VoronoiDiagram};
//! let mut pts = vec![DVec3::ZERO];
//! for d in [DVec3::X, DVec3::Y, DVec3::Z] { pts.push(d); pts.push(-d); }
//! let mesh = Backend::Pure.build(&pts).unwrap().snapshot().unwrap();
//! let vd = VoronoiDiagram::from_tetrahedralization(&mesh);
//! // The centre is the only interior site: its cell is the only bounded one.
//! assert!(vd.cells[0].bounded);
//! assert_eq!(vd.cells.iter().filter(|c| c.bounded).count(), 1);
//! assert_eq!(vd.cells[0].faces.len(), 6);
//! ```

use super::mesh::{Tetrahedralization, FACET_VERTICES, NO_NEIGHBOR};
use crate::geom::circumcenter;
use crate::geom::predicates::{orient3d_raw, Sign};
use glam::DVec3;
use rayon::prelude::*;

/// A Voronoi face: the bisector polygon between two sites.
#[derive(Clone, Debug, PartialEq)]
pub struct VoronoiFace {
    /// The two sites (`sites[0] < sites[1]`): the Delaunay edge.
    pub sites: [u32; 2],
    /// Voronoi vertex ids (= Delaunay cell ids) in order; the normal by the
    /// right-hand rule points from `sites[0]` to `sites[1]`.
    pub vertices: Vec<u32>,
    /// False for a face of a hull edge: `vertices` is then an open chain
    /// whose two ends continue to infinity along `rays`.
    pub bounded: bool,
    /// For an unbounded face, the outward normals of the two hull facets at
    /// the start and at the end of the chain: the directions of its rays.
    pub rays: Option<[DVec3; 2]>,
}

/// A Voronoi cell: the region of space closer to its site than to any other.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VoronoiCell {
    /// Face ids.
    pub faces: Vec<u32>,
    /// False for the cell of a hull site (it extends to infinity).
    pub bounded: bool,
}

/// The Voronoi diagram of the vertices of a tetrahedralisation.
#[derive(Clone, Debug, Default)]
pub struct VoronoiDiagram {
    /// Site positions (all input points; duplicates have empty cells).
    pub sites: Vec<DVec3>,
    /// Voronoi vertices: circumcentres of the Delaunay cells, same ids.
    pub vertices: Vec<DVec3>,
    /// Faces, one per Delaunay edge.
    pub faces: Vec<VoronoiFace>,
    /// Cells, one per input point (empty for a duplicate).
    pub cells: Vec<VoronoiCell>,
}

impl VoronoiDiagram {
    /// The dual of a Delaunay tetrahedralisation.
    pub fn from_tetrahedralization(mesh: &Tetrahedralization) -> VoronoiDiagram {
        let vertices: Vec<DVec3> = mesh
            .tetrahedra
            .par_iter()
            .map(|t| {
                let p = t.map(|v| mesh.points[v as usize]);
                // Cells are positively oriented, hence never flat.
                circumcenter(p[0], p[1], p[2], p[3]).unwrap_or(p[0])
            })
            .collect();
        // One starting cell per edge: sort (edge, cell) pairs.
        let mut starts: Vec<([u32; 2], u32)> = Vec::with_capacity(mesh.tetrahedra.len() * 6);
        for (c, t) in mesh.tetrahedra.iter().enumerate() {
            for i in 0..4 {
                for j in i + 1..4 {
                    starts.push(([t[i].min(t[j]), t[i].max(t[j])], c as u32));
                }
            }
        }
        starts.par_sort_unstable();
        starts.dedup_by_key(|s| s.0);
        let faces: Vec<VoronoiFace> = starts
            .par_iter()
            .map(|&(edge, cell)| face_around_edge(mesh, edge, cell))
            .collect();
        let mut cells = vec![VoronoiCell::default(); mesh.points.len()];
        for (i, c) in cells.iter_mut().enumerate() {
            c.bounded = mesh.representative[i] as usize == i;
        }
        for (k, f) in faces.iter().enumerate() {
            for &s in &f.sites {
                let cell = &mut cells[s as usize];
                cell.faces.push(k as u32);
                if !f.bounded {
                    cell.bounded = false;
                }
            }
        }
        // A duplicate point owns no region.
        for (i, c) in cells.iter_mut().enumerate() {
            if c.faces.is_empty() {
                c.bounded = false;
            }
            debug_assert!(mesh.representative[i] as usize == i || c.faces.is_empty());
        }
        VoronoiDiagram {
            sites: mesh.points.clone(),
            vertices,
            faces,
            cells,
        }
    }

    /// The vertex positions of a face, in order.
    pub fn face_polygon(&self, face: u32) -> Vec<DVec3> {
        self.faces[face as usize]
            .vertices
            .iter()
            .map(|&v| self.vertices[v as usize])
            .collect()
    }
}

/// The two vertices of cell `t` other than `a` and `b`.
fn others(t: &[u32; 4], a: u32, b: u32) -> [u32; 2] {
    let mut o = [0; 2];
    let mut k = 0;
    for &v in t {
        if v != a && v != b {
            o[k] = v;
            k += 1;
        }
    }
    o
}

/// Outward normal of the hull facet of cell `c` opposite its vertex `v`.
fn hull_normal(mesh: &Tetrahedralization, c: u32, v: u32) -> DVec3 {
    let t = mesh.tetrahedra[c as usize];
    let i = t.iter().position(|&x| x == v).expect("vertex of cell");
    let f = FACET_VERTICES[i].map(|k| mesh.points[t[k] as usize]);
    (f[1] - f[0]).cross(f[2] - f[0]).normalize_or_zero()
}

/// Walk around edge `(a, b)` from cell `start`, crossing the facet that
/// keeps the ring vertex `keep`; returns the cells met (start excluded) and
/// the last cell with the ring vertex it would cross next if the walk ended
/// on the hull.
fn rotate(
    mesh: &Tetrahedralization,
    a: u32,
    b: u32,
    start: u32,
    mut keep: u32,
    mut drop: u32,
) -> (Vec<u32>, Option<(u32, u32)>) {
    let mut out = Vec::new();
    let mut c = start;
    loop {
        let t = mesh.tetrahedra[c as usize];
        let i = t.iter().position(|&x| x == drop).expect("ring vertex");
        let n = mesh.neighbors[c as usize][i];
        if n == NO_NEIGHBOR {
            return (out, Some((c, drop)));
        }
        if n == start {
            return (out, None);
        }
        out.push(n);
        let u = mesh.tetrahedra[n as usize];
        let [x, y] = others(&u, a, b);
        // The neighbour holds `keep` and one new ring vertex.
        let fresh = if x == keep { y } else { x };
        drop = keep;
        keep = fresh;
        c = n;
    }
}

/// The Voronoi face of Delaunay edge `(a, b)`, walking around it from cell
/// `start` (which must contain both): cells in order, the normal pointing
/// from `a` to `b` by the right-hand rule.
pub fn face_around_edge(mesh: &Tetrahedralization, [a, b]: [u32; 2], start: u32) -> VoronoiFace {
    let t = mesh.tetrahedra[start as usize];
    let [mut c, mut d] = others(&t, a, b);
    let p = |v: u32| mesh.points[v as usize].to_array();
    // If (a, b, c, d) is positive, the ring c → d turns counter-clockwise
    // about a → b: crossing the facet opposite c (keeping d) goes that way.
    if orient3d_raw(&p(a), &p(b), &p(c), &p(d)) == Sign::Negative {
        std::mem::swap(&mut c, &mut d);
    }
    let (forward, end) = rotate(mesh, a, b, start, d, c);
    let mut vertices = vec![start];
    vertices.extend(forward);
    match end {
        None => VoronoiFace {
            sites: [a, b],
            vertices,
            bounded: true,
            rays: None,
        },
        Some((last, last_drop)) => {
            // Open chain: walk the other way from the start and prepend.
            let (backward, first) = rotate(mesh, a, b, start, c, d);
            let (first_cell, first_drop) = first.expect("a hull edge has two hull facets");
            let mut chain: Vec<u32> = backward.into_iter().rev().collect();
            chain.extend(vertices);
            VoronoiFace {
                sites: [a, b],
                vertices: chain,
                bounded: false,
                rays: Some([
                    hull_normal(mesh, first_cell, first_drop),
                    hull_normal(mesh, last, last_drop),
                ]),
            }
        }
    }
}
