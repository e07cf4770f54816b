//! Queries the papers rely on: interfaces, dangling faces, lamina edges,
//! the region adjacency graph (Mello & Cavalcanti, "Extract Interface",
//! "Regularize Region", "Pave Hole" and "Node Ordering" operators), and
//! the Euler–Poincaré summary of the partition.

use super::handles::*;
use super::store::Topology;
use std::collections::BTreeMap;

/// Two regions that share faces, and the faces between them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Adjacency {
    /// The region with the smaller id.
    pub a: RegionId,
    /// The region with the larger id.
    pub b: RegionId,
    /// Their interface: the faces between them, in id order.
    pub faces: Vec<FaceId>,
}

/// The Euler–Poincaré numbers of a partition (see the
/// [module docs](super#euler-poincaré)).
///
/// ```
/// use terrane::topology::{RegionId, Topology};
/// let t = Topology::new();
/// let s = t.euler_summary();
/// assert_eq!((s.regions, s.box_characteristic()), (0, 0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct EulerSummary {
    /// V.
    pub vertices: usize,
    /// E.
    pub edges: usize,
    /// F.
    pub faces: usize,
    /// H: inner loops (holes) of faces.
    pub holes: usize,
    /// C: regions other than the exterior.
    pub regions: usize,
    /// Shells, the exterior's included.
    pub shells: usize,
    /// Faces with the same region on both sides (counted in F as well).
    pub dangling_faces: usize,
    /// Edges with a single face.
    pub lamina_edges: usize,
    /// `Σ over shells (1 − G)`.
    pub shell_sum: i64,
    /// `Σ over vertices` of [`VertexLink::pinches`](super::VertexLink::pinches):
    /// `V − E + F − H = shell_sum − vertex_pinches`.
    pub vertex_pinches: i64,
}

impl EulerSummary {
    /// `V − E + F − H − C`: 1 for a box cut into C ball-shaped regions,
    /// whether or not dangling faces slit them from their boundary; one
    /// more for each extra shell (a fault sheet floating inside a region, a
    /// region nested in another), one less per handle and per vertex pinch:
    /// `1 + extra_shells() − vertex_pinches`.
    pub fn box_characteristic(&self) -> i64 {
        self.vertices as i64 - self.edges as i64 + self.faces as i64
            - self.holes as i64
            - self.regions as i64
    }

    /// Shells beyond one per region and one for the exterior, minus
    /// handles: `shell_sum − C − 1`, the correction to
    /// `V − E + F − H − C = 1`.
    pub fn extra_shells(&self) -> i64 {
        self.shell_sum - self.regions as i64 - 1
    }
}

impl Topology {
    /// The interface between regions `a` and `b` (`a ≠ b`): the faces with
    /// `a` on one side and `b` on the other, in id order. With `a == b`,
    /// the dangling faces of `a`.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let (a, b) = (t.make_region(), t.make_region());
    /// let v: Vec<_> = (0..3).map(|_| t.make_vertex()).collect();
    /// let f = t.add_face(&v, a, b).unwrap();
    /// assert_eq!(t.interface(b, a), vec![f]);
    /// ```
    pub fn interface(&self, a: RegionId, b: RegionId) -> Vec<FaceId> {
        self.faces()
            .filter(|&f| {
                let (x, y) = self.face_regions(f);
                (x == a && y == b) || (x == b && y == a)
            })
            .collect()
    }

    /// Faces with one region on both sides — faults ending inside a
    /// formation, or rims left by mismatched surfaces (what the MMT
    /// *regularize* operator deletes).
    pub fn dangling_faces(&self) -> Vec<FaceId> {
        self.faces()
            .filter(|&f| {
                let (x, y) = self.face_regions(f);
                x == y
            })
            .collect()
    }

    /// Is `f` dangling (the same region on both sides)?
    pub fn is_dangling(&self, f: FaceId) -> bool {
        let (x, y) = self.face_regions(f);
        x == y
    }

    /// Lamina edges: edges with a single face, which bound dangling faces
    /// and holes (the MMT *pave hole* operator walks their cycles).
    pub fn lamina_edges(&self) -> Vec<EdgeId> {
        self.edges().filter(|&e| self.is_lamina(e)).collect()
    }

    /// Does `e` have a single sheet (`radial == mate`)?
    pub fn is_lamina(&self, e: EdgeId) -> bool {
        let u = self.edges[e].first_eu;
        self.eus[u].radial == self.eus[u].mate
    }

    /// The faces bounding region `r`, in id order (a dangling face once).
    pub fn region_faces(&self, r: RegionId) -> Vec<FaceId> {
        let mut out: Vec<FaceId> = self.regions[r]
            .shells
            .iter()
            .flat_map(|&s| self.shell_face_uses(s))
            .map(|fu| self.fus[fu].face)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// The region adjacency graph: one entry per pair of regions sharing
    /// at least one face, sorted by `(a, b)`; dangling faces are left out.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let (a, b) = (t.make_region(), t.make_region());
    /// let v: Vec<_> = (0..3).map(|_| t.make_vertex()).collect();
    /// t.add_face(&v, a, b).unwrap();
    /// let g = t.adjacency();
    /// assert_eq!((g.len(), g[0].a, g[0].b), (1, a, b));
    /// ```
    pub fn adjacency(&self) -> Vec<Adjacency> {
        let mut m: BTreeMap<(RegionId, RegionId), Vec<FaceId>> = BTreeMap::new();
        for f in self.faces() {
            let (x, y) = self.face_regions(f);
            if x != y {
                m.entry((x.min(y), x.max(y))).or_default().push(f);
            }
        }
        m.into_iter()
            .map(|((a, b), faces)| Adjacency { a, b, faces })
            .collect()
    }

    /// The regions sharing a face with `r`, in id order.
    pub fn region_neighbours(&self, r: RegionId) -> Vec<RegionId> {
        let mut out: Vec<RegionId> = self
            .region_faces(r)
            .into_iter()
            .map(|f| {
                let (x, y) = self.face_regions(f);
                if x == r {
                    y
                } else {
                    x
                }
            })
            .filter(|&x| x != r)
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// V, E, F, H, C, shells, dangling faces, lamina edges and the shell
    /// sum of the Euler–Poincaré formula.
    pub fn euler_summary(&self) -> EulerSummary {
        // The validator's passes: corner classes of all shells at once, the
        // vertex links in parallel.
        let mut corners = self.corner_classes();
        let mut stamp = vec![u32::MAX; self.eus.slots()];
        EulerSummary {
            vertices: self.num_vertices(),
            edges: self.num_edges(),
            faces: self.num_faces(),
            holes: self.num_loops() - self.num_faces(),
            regions: self.num_regions() - 1,
            shells: self.num_shells(),
            dangling_faces: self.dangling_faces().len(),
            lamina_edges: self.lamina_edges().len(),
            shell_sum: self
                .shells()
                .map(|s| {
                    self.shell_euler_with(s, &mut corners, &mut stamp)
                        .characteristic()
                        / 2
                })
                .sum(),
            vertex_pinches: self.vertex_links().iter().map(|(_, l)| l.pinches()).sum(),
        }
    }
}
