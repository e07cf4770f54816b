//! Unit tests of the link store, the operators and the validator.

use super::*;

const EXT: RegionId = RegionId::EXTERIOR;

/// A unit tetrahedron region, faces counter-clockwise seen from outside.
fn tetra(t: &mut Topology, r: RegionId) -> Vec<VertexId> {
    let v: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
    for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
        t.add_face(&[v[f[0]], v[f[1]], v[f[2]]], EXT, r).unwrap();
    }
    v
}

/// Faces of a unit box cut into `n` layers at z = 0..n, as
/// `(vertices, front, back)`; `layers[k]` is the region of layer k.
fn layered_faces(v: &[VertexId], layers: &[RegionId]) -> Vec<(Vec<VertexId>, RegionId, RegionId)> {
    let n = layers.len();
    let ring = |z: usize| [v[4 * z], v[4 * z + 1], v[4 * z + 2], v[4 * z + 3]];
    let mut out = Vec::new();
    let b = ring(0);
    out.push((vec![b[0], b[3], b[2], b[1]], EXT, layers[0]));
    out.push((ring(n).to_vec(), EXT, layers[n - 1]));
    for z in 1..n {
        out.push((ring(z).to_vec(), layers[z], layers[z - 1]));
    }
    for (z, &layer) in layers.iter().enumerate() {
        let (lo, hi) = (ring(z), ring(z + 1));
        for i in 0..4 {
            let j = (i + 1) % 4;
            out.push((vec![lo[i], lo[j], hi[j], hi[i]], EXT, layer));
        }
    }
    out
}

fn layered(n: usize, order: &[usize]) -> (Topology, Vec<RegionId>) {
    let mut t = Topology::new();
    let layers: Vec<_> = (0..n).map(|_| t.make_region()).collect();
    let v: Vec<_> = (0..4 * (n + 1)).map(|_| t.make_vertex()).collect();
    let faces = layered_faces(&v, &layers);
    for &i in order {
        let (lp, f, b) = &faces[i % faces.len()];
        t.add_face(lp, *f, *b).unwrap();
    }
    (t, layers)
}

fn identity(k: usize) -> Vec<usize> {
    (0..k).collect()
}

#[test]
fn tetrahedron_is_valid_with_two_shells() {
    let mut t = Topology::new();
    let r = t.make_region();
    tetra(&mut t, r);
    t.validate().unwrap();
    assert_eq!(t.num_shells(), 2);
    assert_eq!(t.region_shells(r).len(), 1);
    let s = t.region_shells(r)[0];
    let c = t.shell_euler(s);
    assert_eq!(
        (c.vertices, c.edges, c.faces, c.genus()),
        (4, 6, 4, Some(0))
    );
    assert_eq!(t.euler_summary().box_characteristic(), 1);
    for e in t.edges().collect::<Vec<_>>() {
        assert_eq!(t.radial_sheets(e).len(), 2);
    }
}

#[test]
fn any_insertion_order_gives_a_valid_partition() {
    let nf = 2 + 2 + 12; // 3 layers
    let mut order = identity(nf);
    // A few deterministic permutations (LCG shuffles).
    let mut seed = 12345u64;
    for _ in 0..20 {
        for i in (1..nf).rev() {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            order.swap(i, (seed >> 33) as usize % (i + 1));
        }
        let (t, layers) = layered(3, &order);
        t.validate().unwrap();
        assert_eq!(t.euler_summary().box_characteristic(), 1);
        assert_eq!(t.interface(layers[0], layers[1]).len(), 1);
        assert_eq!(t.interface(layers[0], layers[2]).len(), 0);
    }
}

#[test]
fn open_shell_is_reported_then_closed() {
    let (t, _) = layered(2, &identity(10));
    t.validate_links().unwrap();
    assert!(matches!(
        t.validate(),
        Err(TopologyError::ShellNotClosed { .. })
    ));
    let (t2, _) = layered(2, &identity(11));
    t2.validate().unwrap();
    let f = t2.faces().last().unwrap();
    let mut t3 = t2.clone();
    t3.kill_face(f).unwrap();
    assert!(matches!(
        t3.validate(),
        Err(TopologyError::ShellNotClosed { .. })
    ));
}

#[test]
fn split_and_join_edge_round_trip() {
    let (mut t, _) = layered(2, &identity(11));
    let before = t.euler_summary();
    // A triple-junction edge: 3 faces.
    let e = t.edges().find(|&e| t.radial_sheets(e).len() == 3).unwrap();
    let faces = t.edge_faces(e);
    let (v, e2) = t.split_edge(e).unwrap();
    t.validate().unwrap();
    assert_eq!(t.edge_faces(e), faces);
    assert_eq!(t.edge_faces(e2), faces);
    assert_eq!(t.euler_summary().box_characteristic(), 1);
    assert_eq!(t.join_edges(v).unwrap(), e);
    t.validate().unwrap();
    let after = t.euler_summary();
    assert_eq!(
        (after.vertices, after.edges, after.faces),
        (before.vertices, before.edges, before.faces)
    );
}

#[test]
fn split_and_merge_face_round_trip() {
    let (mut t, layers) = layered(2, &identity(11));
    let f = t.interface(layers[0], layers[1])[0];
    let vs = t.face_vertices(f);
    let (e, g) = t.split_face(f, vs[0], vs[2]).unwrap();
    t.validate().unwrap();
    assert_eq!(t.interface(layers[0], layers[1]).len(), 2);
    assert_eq!(t.face_regions(g), t.face_regions(f));
    assert_eq!(t.edge_faces(e).len(), 2);
    assert_eq!(t.merge_faces(e).unwrap(), f);
    t.validate().unwrap();
    assert_eq!(t.face_vertices(f).len(), 4);
    assert_eq!(t.euler_summary().box_characteristic(), 1);
}

#[test]
fn operator_errors_leave_the_model_valid() {
    let (mut t, layers) = layered(1, &identity(6));
    let f = t.faces().next().unwrap();
    let vs = t.face_vertices(f);
    assert!(matches!(
        t.split_face(f, vs[0], vs[1]),
        Err(EditError::AdjacentVertices { .. })
    ));
    assert!(matches!(
        t.add_face(&vs[..2], EXT, layers[0]),
        Err(EditError::LoopTooShort(2))
    ));
    // A cube corner has degree 3.
    assert!(matches!(
        t.join_edges(vs[0]),
        Err(EditError::NotJoinable { .. })
    ));
    // A cube edge joins two faces of the same region pair, but across a
    // corner — merging is allowed topologically.
    assert!(matches!(
        t.kill_region(layers[0]),
        Err(EditError::RegionNotEmpty { .. })
    ));
    assert_eq!(t.kill_region(EXT), Err(EditError::Exterior));
    assert!(matches!(
        t.kill_vertex(vs[0]),
        Err(EditError::VertexInUse(_))
    ));
    t.validate().unwrap();
}

#[test]
fn floating_dangling_face_is_an_extra_shell() {
    let mut t = Topology::new();
    let r = t.make_region();
    tetra(&mut t, r);
    let q: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
    let f = t.add_face(&q, r, r).unwrap();
    t.validate().unwrap();
    assert_eq!(t.dangling_faces(), vec![f]);
    assert_eq!(t.lamina_edges().len(), 4);
    assert_eq!(t.region_shells(r).len(), 2);
    let s = t.euler_summary();
    assert_eq!((s.box_characteristic(), s.extra_shells()), (2, 1));
    t.kill_face(f).unwrap();
    t.validate().unwrap();
    assert_eq!(t.region_shells(r).len(), 1);
}

#[test]
fn killing_a_face_splits_a_shell() {
    // Two dangling triangles sharing an edge form one shell of r; killing
    // one leaves a single-sheet shell.
    let mut t = Topology::new();
    let r = t.make_region();
    let v: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
    let a = t.add_face(&[v[0], v[1], v[2]], r, r).unwrap();
    let b = t.add_face(&[v[1], v[0], v[3]], r, r).unwrap();
    t.validate().unwrap();
    assert_eq!(t.region_shells(r).len(), 1);
    t.kill_face(a).unwrap();
    t.validate().unwrap();
    assert_eq!(t.region_faces(r), vec![b]);
    assert_eq!(t.num_vertices(), 3);
}

#[test]
fn merge_regions_makes_dangling_faces() {
    let (mut t, layers) = layered(2, &identity(11));
    let f = t.interface(layers[0], layers[1])[0];
    t.merge_regions(layers[0], layers[1]).unwrap();
    t.validate().unwrap();
    assert_eq!(t.dangling_faces(), vec![f]);
    // The face still cuts the merged region in two: one shell per side.
    assert_eq!(t.region_shells(layers[0]).len(), 2);
    assert_eq!(t.euler_summary().box_characteristic(), 2);
    t.kill_faces(&[f]).unwrap();
    assert_eq!(t.region_shells(layers[0]).len(), 1);
    t.validate().unwrap();
    let s = t.euler_summary();
    assert_eq!(
        (s.regions, s.box_characteristic(), s.dangling_faces),
        (1, 1, 0)
    );
}

#[test]
fn face_with_a_hole() {
    // A cube whose top is an annulus around a smaller square face.
    let mut t = Topology::new();
    let r = t.make_region();
    let v: Vec<_> = (0..12).map(|_| t.make_vertex()).collect();
    let (b, u, h) = (
        [v[0], v[1], v[2], v[3]],
        [v[4], v[5], v[6], v[7]],
        [v[8], v[9], v[10], v[11]],
    );
    t.add_face(&[b[0], b[3], b[2], b[1]], EXT, r).unwrap();
    for i in 0..4 {
        let j = (i + 1) % 4;
        t.add_face(&[b[i], b[j], u[j], u[i]], EXT, r).unwrap();
    }
    let hole = [h[0], h[3], h[2], h[1]];
    let ann = t.add_face_with_holes(&u, &[&hole], EXT, r).unwrap();
    t.add_face(&h, EXT, r).unwrap();
    t.validate().unwrap();
    assert_eq!(t.face_loops(ann).len(), 2);
    let s = t.euler_summary();
    assert_eq!((s.holes, s.box_characteristic()), (1, 1));
}

#[test]
fn block_with_a_tunnel_has_genus_one() {
    // Outer square 0..3 and inner square 1..2 in x, y; z = 0, 1.
    let mut t = Topology::new();
    let r = t.make_region();
    let v: Vec<_> = (0..16).map(|_| t.make_vertex()).collect();
    let o = |z: usize| [v[8 * z], v[8 * z + 1], v[8 * z + 2], v[8 * z + 3]];
    let i = |z: usize| [v[8 * z + 4], v[8 * z + 5], v[8 * z + 6], v[8 * z + 7]];
    for k in 0..4 {
        let j = (k + 1) % 4;
        // Top and bottom trapezoids, outer and inner walls.
        t.add_face(&[o(1)[k], o(1)[j], i(1)[j], i(1)[k]], EXT, r)
            .unwrap();
        t.add_face(&[o(0)[j], o(0)[k], i(0)[k], i(0)[j]], EXT, r)
            .unwrap();
        t.add_face(&[o(0)[k], o(0)[j], o(1)[j], o(1)[k]], EXT, r)
            .unwrap();
        t.add_face(&[i(0)[j], i(0)[k], i(1)[k], i(1)[j]], EXT, r)
            .unwrap();
    }
    t.validate().unwrap();
    for s in t.shells().collect::<Vec<_>>() {
        assert_eq!(t.shell_euler(s).genus(), Some(1));
    }
    assert_eq!(t.euler_summary().box_characteristic(), -1);
}

#[test]
fn checkerboard_edge_needs_the_geometric_radial_order() {
    // A 2×2×1 block of unit cubes; regions A on cells (0,0),(1,1) and B on
    // (1,0),(0,1): around the central vertical edge the wedges go A B A B.
    let mut t = Topology::new();
    let (a, b) = (t.make_region(), t.make_region());
    let v: Vec<VertexId> = (0..18).map(|_| t.make_vertex()).collect();
    let id = |x: usize, y: usize, z: usize| v[z * 9 + y * 3 + x];
    let cell = |x: usize, y: usize| if (x + y) % 2 == 0 { a } else { b };
    let region = |x: isize, y: isize| {
        if (0..2).contains(&x) && (0..2).contains(&y) {
            cell(x as usize, y as usize)
        } else {
            EXT
        }
    };
    // Horizontal faces.
    for x in 0..2 {
        for y in 0..2 {
            let q = |z| {
                [
                    id(x, y, z),
                    id(x + 1, y, z),
                    id(x + 1, y + 1, z),
                    id(x, y + 1, z),
                ]
            };
            t.add_face(&q(1), EXT, cell(x, y)).unwrap();
            let l = q(0);
            t.add_face(&[l[0], l[3], l[2], l[1]], EXT, cell(x, y))
                .unwrap();
        }
    }
    // Vertical faces x = const (normal +x) and y = const (normal −y).
    for x in 0..3 {
        for y in 0..2 {
            let lp = [id(x, y, 0), id(x, y + 1, 0), id(x, y + 1, 1), id(x, y, 1)];
            let (front, back) = (
                region(x as isize, y as isize),
                region(x as isize - 1, y as isize),
            );
            if front != back {
                t.add_face(&lp, front, back).unwrap();
            }
        }
    }
    for y in 0..3 {
        for x in 0..2 {
            let lp = [id(x, y, 0), id(x + 1, y, 0), id(x + 1, y, 1), id(x, y, 1)];
            let (front, back) = (
                region(x as isize, y as isize - 1),
                region(x as isize, y as isize),
            );
            if front != back {
                t.add_face(&lp, front, back).unwrap();
            }
        }
    }
    let centre = t.find_edge(id(1, 1, 0), id(1, 1, 1)).unwrap();
    assert_eq!(t.radial_sheets(centre).len(), 4);
    // Geometric order counter-clockwise about +z: the faces at +x, +y, −x, −y.
    let sheet_of = |t: &Topology, other: VertexId| {
        t.radial_sheets(centre)
            .into_iter()
            .find(|&s| t.face_vertices(t.eu_face(s)).contains(&other))
            .unwrap()
    };
    let geometric: Vec<EdgeUseId> = [id(2, 1, 0), id(1, 2, 0), id(0, 1, 0), id(1, 0, 0)]
        .into_iter()
        .map(|o| sheet_of(&t, o))
        .collect();
    let other: Vec<EdgeUseId> = [0, 3, 2, 1].iter().map(|&i| geometric[i]).collect();
    t.set_radial_order(centre, &geometric).unwrap();
    t.validate().unwrap();
    // Each region is two cubes touching along the edge: two shells each.
    assert_eq!(t.region_shells(a).len(), 2);
    t.set_radial_order(centre, &other).unwrap();
    t.validate_links().unwrap();
    // A's corners at the edge's ends close up across both cubes: fewer
    // cones than the link sphere has domains.
    assert!(matches!(
        t.validate(),
        Err(TopologyError::VertexLink {
            cones: 3,
            domains: 5,
            ..
        })
    ));
    assert!(matches!(
        t.set_radial_order(centre, &geometric[..3]),
        Err(EditError::NotASheetPermutation(_))
    ));
}

#[test]
fn compaction_keeps_links() {
    let (mut t, layers) = layered(2, &identity(11));
    let f = t.interface(layers[0], layers[1])[0];
    let vs = t.face_vertices(f);
    let (e, _) = t.split_face(f, vs[1], vs[3]).unwrap();
    t.merge_faces(e).unwrap();
    let e0 = t.edges().next().unwrap();
    let (v, _) = t.split_edge(e0).unwrap();
    t.join_edges(v).unwrap();
    let before = t.euler_summary();
    let m = t.compact();
    t.validate().unwrap();
    assert_eq!(t.euler_summary(), before);
    assert_eq!(m.regions.get(EXT), Some(EXT));
    assert_eq!(t.vertex_slots(), t.num_vertices());
    assert_eq!(t.face_slots(), t.num_faces());
}

#[test]
fn model_tables_follow_the_topology() {
    use glam::DVec3;
    let mut m = Model::new();
    let r = m.add_region(Some(crate::data::FormationId(2)));
    let p = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
    let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x)).collect();
    let f = m.add_face_of_kind(&v, r, r, FaceKind::Fault).unwrap();
    assert_eq!(m.geometry.planes.get(f).unwrap().normal, DVec3::Z);
    let (_, g) = m.split_face(f, v[0], v[2]).unwrap();
    assert_eq!(*m.attributes.face_kind.get(g), FaceKind::Fault);
    let e = m.topology.find_edge(v[0], v[1]).unwrap();
    let (w, _) = m.split_edge(e, DVec3::new(0.5, 0.0, 0.0)).unwrap();
    m.kill_faces(&[g]).unwrap();
    assert!(!m.topology.has_vertex(v[3]));
    let remap = m.compact();
    m.validate().unwrap();
    let w = remap.vertices.get(w).unwrap();
    assert_eq!(m.position(w), Some(DVec3::new(0.5, 0.0, 0.0)));
    assert_eq!(m.topology.face_vertices(FaceId(0)).len(), 4);
    assert_eq!(
        m.regions_of_formation(crate::data::FormationId(2)),
        vec![RegionId(1)]
    );
    assert_eq!(*m.attributes.face_kind.get(FaceId(0)), FaceKind::Fault);
}

/// The Euler summary's shell sum and pinches, made by the validator's
/// all-shell passes, agree with the per-shell and per-vertex queries on
/// closed and open partitions (every prefix of a layered build, in two
/// insertion orders) and on a floating dangling face.
#[test]
fn euler_summary_matches_the_per_shell_counts() {
    let by_shell = |t: &Topology| {
        let sum: i64 = t
            .shells()
            .map(|s| t.shell_euler(s).characteristic() / 2)
            .sum();
        let pinches: i64 = t.vertices().map(|v| t.vertex_link(v).pinches()).sum();
        (sum, pinches)
    };
    let mut cases = Vec::new();
    for n in [1, 3] {
        let total = layered_faces(&vec![VertexId(0); 4 * (n + 1)], &vec![EXT; n]).len();
        for k in 1..=total {
            cases.push(layered(n, &identity(k)).0);
            let reversed: Vec<usize> = (0..k).rev().collect();
            cases.push(layered(n, &reversed).0);
        }
    }
    let mut t = Topology::new();
    let r = t.make_region();
    tetra(&mut t, r);
    let q: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
    t.add_face(&q, r, r).unwrap();
    cases.push(t);
    let mut open = 0;
    for t in &cases {
        // Partial builds: open shells, vertices not used yet; links sound.
        open += usize::from(t.validate().is_err());
        let s = t.euler_summary();
        assert_eq!((s.shell_sum, s.vertex_pinches), by_shell(t));
    }
    assert!(open > 10, "open partitions among the cases: {open}");
}
