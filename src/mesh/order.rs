//! Node ordering (paper: "Node Ordering Operators", Fig. 17): the mesh as
//! a graph, renumbered either region-interior nodes first then interface
//! nodes — the block structure substructuring solvers want, one block per
//! region and the interface last — or by reverse Cuthill–McKee to reduce
//! the bandwidth and profile of the stiffness matrix. Inside each block of
//! the interior-first order the nodes are in reverse Cuthill–McKee order.

use super::TetMesh;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Which renumbering.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Ordering {
    /// Interior nodes of each region (in region id order), then nodes
    /// shared by several regions.
    InteriorFirst,
    /// Reverse Cuthill–McKee over the whole mesh.
    ReverseCuthillMcKee,
}

/// A renumbering: old vertex `v` becomes `new_of[v]`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Permutation {
    /// New index of each old vertex.
    pub new_of: Vec<u32>,
}

/// Bandwidth and profile of the node graph, before and after.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct OrderReport {
    /// max |i − j| over mesh edges, before.
    pub bandwidth_before: usize,
    /// The same after.
    pub bandwidth_after: usize,
    /// Σ over rows of (i − smallest neighbour ≤ i), before.
    pub profile_before: u64,
    /// The same after.
    pub profile_after: u64,
    /// Interior nodes per region (`(RegionId.0, count)`), interior-first only.
    pub interior: Vec<(u32, usize)>,
    /// Nodes shared by several regions.
    pub interface: usize,
}

fn graph(mesh: &TetMesh) -> Vec<Vec<u32>> {
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); mesh.points.len()];
    for t in &mesh.tets {
        for i in 0..4 {
            for j in 0..4 {
                if i != j {
                    adj[t[i] as usize].push(t[j]);
                }
            }
        }
    }
    for a in &mut adj {
        a.sort_unstable();
        a.dedup();
    }
    adj
}

/// Bandwidth and profile of the node graph of `mesh` in its numbering.
///
/// ```
/// use terrane::mesh::order::{bandwidth_profile, renumber, Ordering};
/// use terrane::mesh::{mesh_model, MeshBackend, MeshConfig};
/// use terrane::mesh::testing::stacked_boxes;
/// let (model, _) = stacked_boxes();
/// let cfg = MeshConfig { backend: MeshBackend::Pure, max_volume: Some(0.02), ..MeshConfig::default() };
/// let (mut mesh, _) = mesh_model(&model, &cfg).unwrap();
/// let rep = renumber(&mut mesh, Ordering::ReverseCuthillMcKee);
/// assert!(rep.bandwidth_after <= rep.bandwidth_before);
/// assert_eq!(bandwidth_profile(&mesh).0, rep.bandwidth_after);
/// ```
pub fn bandwidth_profile(mesh: &TetMesh) -> (usize, u64) {
    let adj = graph(mesh);
    let mut bw = 0;
    let mut profile = 0u64;
    for (i, nb) in adj.iter().enumerate() {
        let lowest = nb
            .iter()
            .map(|&j| j as usize)
            .filter(|&j| j <= i)
            .min()
            .unwrap_or(i);
        profile += (i - lowest) as u64;
        for &j in nb {
            bw = bw.max(i.abs_diff(j as usize));
        }
    }
    (bw, profile)
}

/// Reverse Cuthill–McKee order of the nodes in `nodes` (a subgraph of
/// `adj`): each connected part from a pseudo-peripheral node (the end of
/// repeated breadth-first searches), neighbours by increasing degree.
fn rcm(adj: &[Vec<u32>], nodes: &[u32]) -> Vec<u32> {
    let n = adj.len();
    let mut member = vec![false; n];
    for &v in nodes {
        member[v as usize] = true;
    }
    let degree = |v: u32| {
        adj[v as usize]
            .iter()
            .filter(|&&w| member[w as usize])
            .count()
    };
    let mut placed = vec![false; n];
    let mut order = Vec::with_capacity(nodes.len());
    let mut sorted: Vec<u32> = nodes.to_vec();
    sorted.sort_by_key(|&v| (degree(v), v));
    let bfs = |start: u32, mark: &mut Vec<bool>| -> Vec<u32> {
        let mut out = vec![start];
        mark[start as usize] = true;
        let mut q = VecDeque::from([start]);
        while let Some(v) = q.pop_front() {
            let mut next: Vec<u32> = adj[v as usize]
                .iter()
                .copied()
                .filter(|&w| member[w as usize] && !mark[w as usize])
                .collect();
            next.sort_by_key(|&w| (degree(w), w));
            for w in next {
                mark[w as usize] = true;
                out.push(w);
                q.push_back(w);
            }
        }
        out
    };
    for &s in &sorted {
        if placed[s as usize] {
            continue;
        }
        // Pseudo-peripheral start: hop to the last node of a BFS twice.
        let mut start = s;
        for _ in 0..2 {
            let mut mark = placed.clone();
            let level = bfs(start, &mut mark);
            start = *level.last().expect("non-empty");
        }
        let part = bfs(start, &mut placed);
        order.extend(part);
    }
    order.reverse();
    order
}

/// Renumber the nodes of `mesh` in place and report bandwidth and profile.
pub fn renumber(mesh: &mut TetMesh, ordering: Ordering) -> OrderReport {
    let (bandwidth_before, profile_before) = bandwidth_profile(mesh);
    let adj = graph(mesh);
    let n = mesh.points.len();
    let mut interior = Vec::new();
    let mut interface = 0;
    let sequence: Vec<u32> = match ordering {
        Ordering::ReverseCuthillMcKee => rcm(&adj, &(0..n as u32).collect::<Vec<_>>()),
        Ordering::InteriorFirst => {
            // The regions each node touches.
            let mut regions: Vec<Vec<u32>> = vec![Vec::new(); n];
            for (t, &r) in mesh.tets.iter().zip(&mesh.tet_region) {
                for &v in t {
                    regions[v as usize].push(r);
                }
            }
            for r in &mut regions {
                r.sort_unstable();
                r.dedup();
            }
            let mut seq = Vec::with_capacity(n);
            for r in mesh.regions() {
                let block: Vec<u32> = (0..n as u32)
                    .filter(|&v| regions[v as usize] == [r.0])
                    .collect();
                interior.push((r.0, block.len()));
                seq.extend(rcm(&adj, &block));
            }
            let shared: Vec<u32> = (0..n as u32)
                .filter(|&v| regions[v as usize].len() != 1)
                .collect();
            interface = shared.len();
            seq.extend(rcm(&adj, &shared));
            seq
        }
    };
    let mut new_of = vec![0u32; n];
    for (new, &old) in sequence.iter().enumerate() {
        new_of[old as usize] = new as u32;
    }
    mesh.apply(&Permutation { new_of });
    let (bandwidth_after, profile_after) = bandwidth_profile(mesh);
    OrderReport {
        bandwidth_before,
        bandwidth_after,
        profile_before,
        profile_after,
        interior,
        interface,
    }
}
