//! Integration tests of the Radial Edge topology (`terrane::topology`):
//! boxes cut into layers, dangling fault faces, the Euler operators, the
//! validator on corrupted structures, compaction, and a property test of
//! random operator sequences.

use glam::DVec3;
use proptest::prelude::*;
use terrane::data::FormationId;
use terrane::topology::*;

const EXT: RegionId = RegionId::EXTERIOR;

/// A unit square box cut into `n` horizontal layers of height 1; layer k
/// (from the bottom) is formation k. Faces are added in `order` (indices
/// into the face list, modulo its length).
fn layered_box(n: usize, order: Option<&[usize]>) -> (Model, Vec<RegionId>) {
    let mut m = Model::new();
    let layers: Vec<_> = (0..n)
        .map(|k| m.add_region(Some(FormationId(k as u32))))
        .collect();
    let corners = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
    let mut rings = Vec::new();
    for z in 0..=n {
        let r: Vec<VertexId> = corners
            .iter()
            .map(|&(x, y)| m.add_vertex(DVec3::new(x, y, z as f64)))
            .collect();
        rings.push(r);
    }
    let mut faces: Vec<(Vec<VertexId>, RegionId, RegionId)> = Vec::new();
    let b = &rings[0];
    faces.push((vec![b[0], b[3], b[2], b[1]], EXT, layers[0]));
    faces.push((rings[n].clone(), EXT, layers[n - 1]));
    for z in 1..n {
        faces.push((rings[z].clone(), layers[z], layers[z - 1]));
    }
    for z in 0..n {
        for i in 0..4 {
            let j = (i + 1) % 4;
            let (lo, hi) = (&rings[z], &rings[z + 1]);
            faces.push((vec![lo[i], lo[j], hi[j], hi[i]], EXT, layers[z]));
        }
    }
    let all: Vec<usize> = (0..faces.len()).collect();
    for &i in order.unwrap_or(&all) {
        let (lp, f, b) = &faces[i % faces.len()];
        m.add_face(lp, *f, *b).unwrap();
    }
    (m, layers)
}

fn edges_with_faces(t: &Topology, k: usize) -> usize {
    t.edges().filter(|&e| t.edge_faces(e).len() == k).count()
}

#[test]
fn single_cube() {
    let (m, layers) = layered_box(1, None);
    m.validate().unwrap();
    let t = &m.topology();
    let s = t.euler_summary();
    assert_eq!((s.vertices, s.edges, s.faces, s.regions), (8, 12, 6, 1));
    assert_eq!(s.box_characteristic(), 1);
    assert_eq!((s.shells, s.dangling_faces, s.lamina_edges), (2, 0, 0));
    assert_eq!(t.region_shells(layers[0]).len(), 1);
    assert_eq!(t.region_shells(EXT).len(), 1);
    assert_eq!(t.interface(EXT, layers[0]).len(), 6);
    assert_eq!(edges_with_faces(t, 2), 12);
    let g = t.adjacency();
    assert_eq!(g.len(), 1);
    assert_eq!((g[0].a, g[0].b, g[0].faces.len()), (EXT, layers[0], 6));
    // Every face use of the cube's shell has an outward plane.
    for f in t.faces() {
        let p = m.geometry().planes.get(f).unwrap();
        let c: DVec3 = t
            .face_vertices(f)
            .iter()
            .map(|&v| m.position(v).unwrap())
            .sum::<DVec3>()
            / 4.0;
        assert!(p.normal.dot(c - DVec3::splat(0.5)) > 0.0);
    }
}

#[test]
fn two_and_three_layers() {
    for n in [2usize, 3] {
        let (m, layers) = layered_box(n, None);
        m.validate().unwrap();
        let t = &m.topology();
        let s = t.euler_summary();
        assert_eq!(s.vertices, 4 * (n + 1));
        assert_eq!(s.edges, 4 * (n + 1) + 4 * n);
        assert_eq!(s.faces, 2 + (n - 1) + 4 * n);
        assert_eq!(s.regions, n);
        assert_eq!(
            s.box_characteristic(),
            1,
            "V − E + F − C = 1 for {n} layers"
        );
        // Triple junctions: where an interface meets the box sides.
        assert_eq!(edges_with_faces(t, 3), 4 * (n - 1));
        for k in 1..n {
            let i = t.interface(layers[k - 1], layers[k]);
            assert_eq!(i.len(), 1);
            assert_eq!(t.face_regions(i[0]), (layers[k], layers[k - 1]));
            for e in t.edges() {
                let fs = t.edge_faces(e);
                if fs.len() == 3 {
                    // Around a triple junction, exterior, lower and upper
                    // layer each own one wedge.
                    let mut rs: Vec<RegionId> = fs
                        .iter()
                        .flat_map(|&f| {
                            let (a, b) = t.face_regions(f);
                            [a, b]
                        })
                        .collect();
                    rs.sort();
                    rs.dedup();
                    assert_eq!(rs.len(), 3);
                }
            }
        }
        let g = t.adjacency();
        assert_eq!(g.len(), n + (n - 1)); // exterior–layer and layer–layer
        if n == 3 {
            assert!(t.interface(layers[0], layers[2]).is_empty());
            assert_eq!(
                t.region_neighbours(layers[1]),
                vec![EXT, layers[0], layers[2]]
            );
        }
        for (k, &r) in layers.iter().enumerate() {
            assert_eq!(m.regions_of_formation(FormationId(k as u32)), vec![r]);
            assert_eq!(t.region_shells(r).len(), 1);
            assert!((m.region_volume(r).unwrap() - 1.0).abs() < 1e-12);
        }
        assert!((m.region_volume(EXT).unwrap() + n as f64).abs() < 1e-12);
    }
}

#[test]
fn insertion_order_does_not_matter() {
    let nf = 2 + 2 + 12;
    let mut order: Vec<usize> = (0..nf).rev().collect();
    let (m, _) = layered_box(3, Some(&order));
    m.validate().unwrap();
    order.rotate_left(5);
    let (m2, _) = layered_box(3, Some(&order));
    m2.validate().unwrap();
    assert_eq!(m.topology().euler_summary(), m2.topology().euler_summary());
}

/// Two layers (z ∈ [0, 1] and [1, 2]) and a fault plane x = 0.5 hanging
/// from the interface down to z = 0.5 inside the lower layer: it spans the
/// box in y and dies out at a lamina edge. The interface is cut in two at
/// the fault; the lower layer's y = 0 and y = 1 sides are cut along
/// x = 0.5 so the fault's side edges are edges of the model.
fn hanging_fault() -> (Model, [RegionId; 2], FaceId) {
    let mut m = Model::new();
    let lo = m.add_region(Some(FormationId(0)));
    let hi = m.add_region(Some(FormationId(1)));
    let mut p = |x: f64, y: f64, z: f64| m.add_vertex(DVec3::new(x, y, z));
    let c: Vec<Vec<VertexId>> = (0..3)
        .map(|z| {
            [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
                .iter()
                .map(|&(x, y)| p(x, y, z as f64))
                .collect()
        })
        .collect();
    let (m0, m1) = (p(0.5, 0.0, 1.0), p(0.5, 1.0, 1.0));
    let (t0, t1) = (p(0.5, 0.0, 0.5), p(0.5, 1.0, 0.5));
    let (b0, b1) = (p(0.5, 0.0, 0.0), p(0.5, 1.0, 0.0));
    let (z0, z1, z2) = (&c[0], &c[1], &c[2]);
    let faces: Vec<(Vec<VertexId>, RegionId, RegionId)> = vec![
        // Base (normal −z), a hexagon through b0 and b1.
        (vec![z0[0], z0[3], b1, z0[2], z0[1], b0], EXT, lo),
        (z2.clone(), EXT, hi),
        // Interface, cut at the fault.
        (vec![z1[0], m0, m1, z1[3]], hi, lo),
        (vec![m0, z1[1], z1[2], m1], hi, lo),
        // Upper layer sides.
        (vec![z1[0], m0, z1[1], z2[1], z2[0]], EXT, hi),
        (vec![z1[1], z1[2], z2[2], z2[1]], EXT, hi),
        (vec![z1[2], m1, z1[3], z2[3], z2[2]], EXT, hi),
        (vec![z1[3], z1[0], z2[0], z2[3]], EXT, hi),
        // Lower layer sides, y = 0 and y = 1 cut along x = 0.5.
        (vec![z0[0], b0, t0, m0, z1[0]], EXT, lo),
        (vec![b0, z0[1], z1[1], m0, t0], EXT, lo),
        (vec![z0[1], z0[2], z1[2], z1[1]], EXT, lo),
        (vec![z0[2], b1, t1, m1, z1[2]], EXT, lo),
        (vec![b1, z0[3], z1[3], m1, t1], EXT, lo),
        (vec![z0[3], z0[0], z1[0], z1[3]], EXT, lo),
    ];
    for (lp, f, b) in &faces {
        m.add_face(lp, *f, *b).unwrap();
    }
    let fault = m
        .add_face_of_kind(&[m0, t0, t1, m1], lo, lo, FaceKind::Fault)
        .unwrap();
    (m, [lo, hi], fault)
}

#[test]
fn dangling_fault_ending_inside_a_layer() {
    let (m, [lo, hi], fault) = hanging_fault();
    m.validate().unwrap();
    let t = &m.topology();
    assert_eq!(t.dangling_faces(), vec![fault]);
    assert!(t.is_dangling(fault));
    assert_eq!(*m.attributes().face_kind.get(fault), FaceKind::Fault);
    // The fault tip is the only lamina edge.
    let lamina = t.lamina_edges();
    assert_eq!(lamina.len(), 1);
    assert_eq!(t.edge_faces(lamina[0]), vec![fault]);
    // The fault meets the model along three edges (its top on the
    // interface, its sides on the box walls), each with three faces; the
    // lower layer owns two of the three wedges there.
    let junctions: Vec<EdgeId> = t
        .edges()
        .filter(|&e| t.edge_faces(e).contains(&fault) && t.edge_faces(e).len() == 3)
        .collect();
    assert_eq!(junctions.len(), 3);
    for e in junctions {
        let wedges: Vec<RegionId> = t
            .radial_sheets(e)
            .into_iter()
            .map(|s| t.eu_region(t.eu_mate(s)))
            .collect();
        assert_eq!(wedges.iter().filter(|&&r| r == lo).count(), 2);
    }
    assert_eq!(t.interface(lo, hi).len(), 2);
    // The lower layer is slit from its boundary, still one ball, one shell.
    assert_eq!(t.region_shells(lo).len(), 1);
    let s = t.euler_summary();
    assert_eq!((s.vertices, s.edges, s.faces, s.regions), (18, 30, 15, 2));
    assert_eq!((s.dangling_faces, s.lamina_edges), (1, 1));
    assert_eq!(s.box_characteristic(), 1);
    assert_eq!(s.extra_shells(), 0);
    // Volumes: the fault's two sides cancel; its area is 1 × 0.5.
    assert!((m.region_volume(lo).unwrap() - 1.0).abs() < 1e-12);
    assert!((m.region_volume(hi).unwrap() - 1.0).abs() < 1e-12);
    assert_eq!(m.face_area(fault), Some(0.5));
    // The adjacency graph ignores dangling faces.
    assert!(t.adjacency().iter().all(|a| !a.faces.contains(&fault)));
}

#[test]
fn floating_fault_sheet_is_a_second_shell() {
    let (mut m, layers) = layered_box(1, None);
    let q: Vec<VertexId> = [(0.3, 0.3), (0.7, 0.3), (0.7, 0.7), (0.3, 0.7)]
        .iter()
        .map(|&(y, z)| m.add_vertex(DVec3::new(0.5, y, z)))
        .collect();
    let f = m
        .add_face_of_kind(&q, layers[0], layers[0], FaceKind::Fault)
        .unwrap();
    m.validate().unwrap();
    let t = &m.topology();
    assert_eq!(t.region_shells(layers[0]).len(), 2);
    let s = t.euler_summary();
    assert_eq!((s.dangling_faces, s.lamina_edges), (1, 4));
    // V − E + F − C = 1 + one extra shell.
    assert_eq!((s.box_characteristic(), s.extra_shells()), (2, 1));
    assert_eq!(t.interface(layers[0], layers[0]), vec![f]);
}

#[test]
fn formation_in_two_lenses_gives_two_regions() {
    // Two disjoint tetrahedra of one formation in the exterior.
    let mut m = Model::new();
    let fm = FormationId(7);
    let mut regions = Vec::new();
    for dx in [0.0, 5.0] {
        let r = m.add_region(Some(fm));
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x + DVec3::X * dx)).collect();
        for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
            m.add_face(&[v[f[0]], v[f[1]], v[f[2]]], EXT, r).unwrap();
        }
        regions.push(r);
    }
    m.validate().unwrap();
    assert_eq!(m.regions_of_formation(fm), regions);
    assert_eq!(m.topology().region_shells(EXT).len(), 2);
}

#[test]
fn split_edge_and_split_face_keep_the_counts() {
    let (mut m, layers) = layered_box(3, None);
    // Split every triple-junction edge at its midpoint.
    let triple: Vec<EdgeId> = m
        .topology()
        .edges()
        .filter(|&e| m.topology().edge_faces(e).len() == 3)
        .collect();
    for e in triple {
        let [a, b] = m.topology().edge_vertices(e);
        let mid = (m.position(a).unwrap() + m.position(b).unwrap()) / 2.0;
        let (v, e2) = m.split_edge(e, mid).unwrap();
        m.validate().unwrap();
        assert_eq!(m.topology().edge_faces(e2).len(), 3);
        assert_eq!(m.topology().vertex_edges(v).len(), 2);
    }
    // Split each interface diagonally.
    for k in 1..3 {
        let f = m.topology().interface(layers[k - 1], layers[k])[0];
        let vs = m.topology().face_vertices(f);
        let (e, g) = m.split_face(f, vs[0], vs[vs.len() / 2]).unwrap();
        m.validate().unwrap();
        let mut around = m.topology().edge_faces(e);
        around.sort();
        assert_eq!(around, if f < g { vec![f, g] } else { vec![g, f] });
        assert_eq!(m.topology().interface(layers[k - 1], layers[k]).len(), 2);
    }
    let s = m.topology().euler_summary();
    assert_eq!(s.vertices, 16 + 8);
    assert_eq!(s.edges, 28 + 8 + 2);
    assert_eq!(s.faces, 16 + 2);
    assert_eq!(s.box_characteristic(), 1);
}

/// A valid cube and the sheets of one of its edges.
fn cube() -> (Topology, EdgeId, Vec<EdgeUseId>) {
    let (m, _) = layered_box(1, None);
    m.validate().unwrap();
    let t = m.topology().clone();
    let e = t.edges().next().unwrap();
    let sheets = t.radial_sheets(e);
    assert_eq!(sheets.len(), 2);
    (t, e, sheets)
}

#[test]
fn corrupted_mate_is_named() {
    let (mut t, _, s) = cube();
    let other = t.eu_next(s[0]);
    t.raw_links().set_eu_mate(s[0], other);
    assert_eq!(
        t.validate(),
        Err(TopologyError::MateInvolution(Entity::EdgeUse(s[0])))
    );
}

#[test]
fn corrupted_loop_use_mate_is_named() {
    let (mut t, _, s) = cube();
    let lu = t.fu_loop_uses(t.eu_face_use(s[0]))[0];
    t.raw_links().set_lu_mate(lu, lu);
    assert_eq!(
        t.validate(),
        Err(TopologyError::MateInvolution(Entity::LoopUse(lu)))
    );
}

#[test]
fn corrupted_radial_is_named() {
    let (mut t, _, s) = cube();
    // Half of a radial pair redirected: the involution breaks.
    let m0 = t.eu_mate(s[0]);
    t.raw_links().set_eu_radial(s[0], m0);
    assert!(matches!(
        t.validate(),
        Err(TopologyError::RadialInvolution(_))
    ));
}

#[test]
fn radial_pairs_running_the_same_way_break_orientation_parity() {
    let (mut t, _, s) = cube();
    // Pair forward with forward and backward with backward: involutive,
    // on the right edge, but adjacent face uses no longer run opposite.
    let (m0, m1) = (t.eu_mate(s[0]), t.eu_mate(s[1]));
    let mut raw = t.raw_links();
    raw.set_eu_radial(s[0], s[1]);
    raw.set_eu_radial(s[1], s[0]);
    raw.set_eu_radial(m0, m1);
    raw.set_eu_radial(m1, m0);
    assert!(matches!(
        t.validate(),
        Err(TopologyError::OrientationParity { .. })
    ));
}

#[test]
fn radial_to_another_edge_is_named() {
    let (mut t, e, s) = cube();
    let far = t.edges().find(|&x| x != e).unwrap();
    let f = t.radial_sheets(far)[0];
    let (a, b) = (s[0], t.eu_mate(f));
    let (ra, rb) = (t.eu_radial(a), t.eu_radial(b));
    let mut raw = t.raw_links();
    raw.set_eu_radial(a, b);
    raw.set_eu_radial(b, a);
    raw.set_eu_radial(ra, rb);
    raw.set_eu_radial(rb, ra);
    assert!(matches!(
        t.validate(),
        Err(TopologyError::RadialVertices { .. })
    ));
}

#[test]
fn broken_loop_list_is_named() {
    let (mut t, _, s) = cube();
    let skip = t.eu_next(t.eu_next(s[0]));
    t.raw_links().set_eu_next(s[0], skip);
    assert!(matches!(t.validate(), Err(TopologyError::NextPrev { .. })));
}

#[test]
fn dead_link_is_named() {
    let (mut t, _, s) = cube();
    t.raw_links().kill_eu(s[0]);
    assert!(matches!(
        t.validate(),
        Err(TopologyError::DeadLink {
            to: Entity::EdgeUse(x),
            ..
        }) if x == s[0]
    ));
}

#[test]
fn wrong_parent_is_named() {
    let (mut t, _, s) = cube();
    let fu = t.eu_face_use(s[0]);
    let other = t.shells().find(|&x| x != t.fu_shell(fu)).unwrap();
    let mine = t.fu_shell(fu);
    t.raw_links().set_fu_shell(fu, other);
    // The shell whose list holds it is the first to disagree.
    assert_eq!(
        t.validate(),
        Err(TopologyError::ParentChild {
            child: Entity::FaceUse(fu),
            parent: Entity::Shell(mine),
        })
    );
}

#[test]
fn flipped_face_use_is_named() {
    let (mut t, _, s) = cube();
    let fu = t.eu_face_use(s[0]);
    let o = t.fu_orientation(fu).flip();
    t.raw_links().set_fu_orientation(fu, o);
    assert!(matches!(
        t.validate(),
        Err(TopologyError::ParentChild { child: Entity::FaceUse(x), .. }) if x == fu
    ));
}

#[test]
fn face_use_in_a_foreign_shell_opens_it() {
    let (mut t, _, s) = cube();
    let fu = t.eu_face_use(s[0]);
    let r = t.fu_region(fu);
    let mut raw = t.raw_links();
    let lone = raw.new_shell(r);
    raw.move_face_use(fu, lone);
    assert!(matches!(
        t.validate(),
        Err(TopologyError::ShellNotClosed { .. })
    ));
}

#[test]
fn missing_face_opens_the_shell() {
    let (mut t, _, _) = cube();
    let f = t.faces().next().unwrap();
    t.kill_face(f).unwrap();
    t.validate_links().unwrap();
    assert!(matches!(
        t.validate(),
        Err(TopologyError::ShellNotClosed { .. })
    ));
}

#[test]
fn isolated_vertex_is_named() {
    let (mut t, _, _) = cube();
    let v = t.make_vertex();
    assert_eq!(t.validate(), Err(TopologyError::IsolatedVertex(v)));
    t.kill_vertex(v).unwrap();
    t.validate().unwrap();
}

#[test]
fn missing_position_is_named() {
    let (mut m, _) = layered_box(1, None);
    let e = m.topology().edges().next().unwrap();
    // The topology's own operator, bypassing the model's geometry.
    let (v, _) = m.raw_parts_mut().0.split_edge(e).unwrap();
    assert_eq!(m.validate(), Err(TopologyError::MissingPosition(v)));
}

#[test]
fn compaction_remap_keeps_the_model_valid() {
    let (mut m, layers) = layered_box(3, None);
    // Make tombstones: split and rejoin edges, split faces, kill a face.
    let es: Vec<EdgeId> = m.topology().edges().step_by(3).collect();
    for e in es {
        let (v, _) = m.split_edge(e, DVec3::splat(0.25)).unwrap();
        m.join_edges(v).unwrap();
    }
    let f = m.topology().interface(layers[1], layers[2])[0];
    let vs = m.topology().face_vertices(f);
    let (e, g) = m.split_face(f, vs[1], vs[3]).unwrap();
    m.set_face_kind(g, FaceKind::Fault).unwrap();
    m.merge_regions(layers[1], layers[2]).unwrap();
    m.kill_faces(&[f]).unwrap();
    let before = m.topology().euler_summary();
    let positions: Vec<DVec3> = m
        .topology()
        .vertices()
        .map(|v| m.position(v).unwrap())
        .collect();
    let (g_loop, g_regions) = (m.topology().face_vertices(g), m.topology().face_regions(g));
    let remap = m.compact();
    m.validate().unwrap();
    let t = &m.topology();
    assert_eq!(t.euler_summary(), before);
    // The edge that split f now ends g alone: a lamina edge.
    assert!(t.is_lamina(remap.edges.get(e).unwrap()));
    let g2 = remap.faces.get(g).unwrap();
    assert_eq!(*m.attributes().face_kind.get(g2), FaceKind::Fault);
    let mapped: Vec<VertexId> = g_loop
        .iter()
        .map(|&v| remap.vertices.get(v).unwrap())
        .collect();
    assert_eq!(t.face_vertices(g2), mapped);
    let r = |x: RegionId| remap.regions.get(x).unwrap();
    assert_eq!(t.face_regions(g2), (r(g_regions.0), r(g_regions.1)));
    assert!(remap.regions.get(layers[2]).is_none());
    assert_eq!(m.formation(r(layers[1])), Some(FormationId(1)));
    let after: Vec<DVec3> = t.vertices().map(|v| m.position(v).unwrap()).collect();
    assert_eq!(after, positions);
    assert_eq!(t.vertex_slots(), t.num_vertices());
}

/// One step of a random edit of a layered box.
#[derive(Clone, Debug)]
enum Op {
    SplitEdge(usize),
    SplitFace(usize, usize, usize),
    JoinEdges(usize),
    MergeFaces(usize),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => any::<usize>().prop_map(Op::SplitEdge),
        3 => (any::<usize>(), any::<usize>(), any::<usize>()).prop_map(|(f, i, k)| Op::SplitFace(f, i, k)),
        1 => any::<usize>().prop_map(Op::JoinEdges),
        1 => any::<usize>().prop_map(Op::MergeFaces),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_splits_keep_the_box_valid(n in 1usize..4, ops in prop::collection::vec(op(), 1..40)) {
        let (mut m, _) = layered_box(n, None);
        for op in ops {
            let t = &m.topology();
            match op {
                Op::SplitEdge(i) => {
                    let es: Vec<EdgeId> = t.edges().collect();
                    let e = es[i % es.len()];
                    let [a, b] = t.edge_vertices(e);
                    let mid = (m.position(a).unwrap() + m.position(b).unwrap()) / 2.0;
                    let faces = t.edge_faces(e);
                    let (_, e2) = m.split_edge(e, mid).unwrap();
                    prop_assert_eq!(m.topology().edge_faces(e2), faces);
                }
                Op::SplitFace(f, i, k) => {
                    let fs: Vec<FaceId> = t.faces().collect();
                    let f = fs[f % fs.len()];
                    let vs = t.face_vertices(f);
                    if vs.len() >= 4 {
                        let a = vs[i % vs.len()];
                        let b = vs[(i + 2 + k % (vs.len() - 3)) % vs.len()];
                        let regions = t.face_regions(f);
                        let twice = |v| vs.iter().filter(|&&x| x == v).count() > 1;
                        let (ta, tb) = (twice(a), twice(b));
                        match m.split_face(f, a, b) {
                            Ok((_, g)) => prop_assert_eq!(m.topology().face_regions(g), regions),
                            // A merge can leave a loop through a vertex twice
                            // (a spike); such a vertex does not name a split.
                            Err(EditError::NotOnLoop { .. }) => prop_assert!(ta || tb),
                            Err(e) => prop_assert!(false, "split_face failed: {e}"),
                        }
                    }
                }
                Op::JoinEdges(i) => {
                    let vs: Vec<VertexId> = t.vertices().collect();
                    // Refusals are fine; they must leave the model intact.
                    let _ = m.join_edges(vs[i % vs.len()]);
                }
                Op::MergeFaces(i) => {
                    let es: Vec<EdgeId> = t.edges().collect();
                    let _ = m.merge_faces(es[i % es.len()]);
                }
            }
            prop_assert_eq!(m.validate(), Ok(()));
            let s = m.topology().euler_summary();
            prop_assert_eq!(s.box_characteristic(), 1);
            prop_assert_eq!(s.regions, n);
        }
    }
}

/// A 2×2×1 block of unit cubes with formation A on cells (0,0), (1,1) and
/// B on (1,0), (0,1): one region each, touching along the central edge,
/// where the wedges go A B A B — the case the combinatorial radial rule
/// cannot settle alone.
fn checkerboard(order_seed: u64) -> (Model, [RegionId; 2], EdgeId) {
    let mut m = Model::new();
    let a = m.add_region(Some(FormationId(0)));
    let b = m.add_region(Some(FormationId(1)));
    let mut v = Vec::new();
    for z in 0..2 {
        for y in 0..3 {
            for x in 0..3 {
                v.push(m.add_vertex(DVec3::new(x as f64, y as f64, z as f64)));
            }
        }
    }
    let id = |x: usize, y: usize, z: usize| v[z * 9 + y * 3 + x];
    let region = |x: isize, y: isize| {
        if (0..2).contains(&x) && (0..2).contains(&y) {
            if (x + y) % 2 == 0 {
                a
            } else {
                b
            }
        } else {
            EXT
        }
    };
    let mut faces = Vec::new();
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
            let r = region(x as isize, y as isize);
            faces.push((q(1).to_vec(), EXT, r));
            let l = q(0);
            faces.push((vec![l[0], l[3], l[2], l[1]], EXT, r));
        }
    }
    for x in 0..3 {
        for y in 0..2 {
            let lp = vec![id(x, y, 0), id(x, y + 1, 0), id(x, y + 1, 1), id(x, y, 1)];
            let (f, bk) = (
                region(x as isize, y as isize),
                region(x as isize - 1, y as isize),
            );
            if f != bk {
                faces.push((lp, f, bk));
            }
        }
    }
    for y in 0..3 {
        for x in 0..2 {
            let lp = vec![id(x, y, 0), id(x + 1, y, 0), id(x + 1, y, 1), id(x, y, 1)];
            let (f, bk) = (
                region(x as isize, y as isize - 1),
                region(x as isize, y as isize),
            );
            if f != bk {
                faces.push((lp, f, bk));
            }
        }
    }
    let mut seed = order_seed;
    for i in (1..faces.len()).rev() {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        faces.swap(i, (seed >> 33) as usize % (i + 1));
    }
    for (lp, f, bk) in &faces {
        m.add_face(lp, *f, *bk).unwrap();
    }
    let centre = m.topology().find_edge(id(1, 1, 0), id(1, 1, 1)).unwrap();
    (m, [a, b], centre)
}

#[test]
fn geometric_radial_sort_settles_checkerboard_edges() {
    for seed in 0..12 {
        let (mut m, [a, b], centre) = checkerboard(seed);
        m.topology().validate_links().unwrap();
        // Depending on insertion order the combinatorial rule may pair A's
        // faces across the two cubes: consistent wedges, but not an
        // embeddable partition, which the Euler count of the whole model
        // catches.
        assert!(matches!(
            m.validate(),
            Ok(()) | Err(TopologyError::EulerModel { .. }) | Err(TopologyError::VertexLink { .. })
        ));
        assert_eq!(m.topology().radial_sheets(centre).len(), 4);
        let edges: Vec<EdgeId> = m.topology().edges().collect();
        for e in edges {
            m.sort_radial(e).unwrap();
        }
        m.validate().unwrap();
        // Each region is two cubes touching along an edge: two shells.
        assert_eq!(m.topology().region_shells(a).len(), 2);
        assert_eq!(m.topology().region_shells(b).len(), 2);
        let s = m.topology().euler_summary();
        assert_eq!((s.vertices, s.edges, s.faces), (18, 33, 20));
        assert_eq!((s.box_characteristic(), s.extra_shells()), (3, 2));
        // Around the central edge the wedges alternate.
        let wedges: Vec<RegionId> = m
            .topology()
            .radial_sheets(centre)
            .into_iter()
            .map(|s| m.topology().eu_region(s))
            .collect();
        assert!(wedges[0] != wedges[1] && wedges[0] == wedges[2] && wedges[1] == wedges[3]);
    }
}

/// The partition of an `n.0 × n.1 × n.2` block of unit voxels coloured by
/// `labels` (x fastest): regions are the face-connected components of one
/// colour, faces the unit squares between different regions and on the
/// block's boundary — a stand-in for merged Voronoi cells, with the
/// degenerate edges (four cells, wedges A B A B) and pinched vertices that
/// lattice sites give. Returns the model and the number of regions.
fn voxel_partition(n: (usize, usize, usize), labels: &[u8], sort: bool) -> (Model, usize) {
    let (nx, ny, nz) = n;
    let cell = |x: usize, y: usize, z: usize| x + nx * (y + ny * z);
    // Face-connected components of equal labels.
    let mut comp = vec![usize::MAX; labels.len()];
    let mut count = 0;
    for start in 0..labels.len() {
        if comp[start] != usize::MAX {
            continue;
        }
        comp[start] = count;
        let mut stack = vec![start];
        while let Some(c) = stack.pop() {
            let (x, y, z) = (c % nx, (c / nx) % ny, c / (nx * ny));
            let mut nb = Vec::new();
            if x > 0 {
                nb.push(cell(x - 1, y, z));
            }
            if x + 1 < nx {
                nb.push(cell(x + 1, y, z));
            }
            if y > 0 {
                nb.push(cell(x, y - 1, z));
            }
            if y + 1 < ny {
                nb.push(cell(x, y + 1, z));
            }
            if z > 0 {
                nb.push(cell(x, y, z - 1));
            }
            if z + 1 < nz {
                nb.push(cell(x, y, z + 1));
            }
            for d in nb {
                if comp[d] == usize::MAX && labels[d] == labels[c] {
                    comp[d] = count;
                    stack.push(d);
                }
            }
        }
        count += 1;
    }
    let mut m = Model::new();
    let mut first_cell = vec![usize::MAX; count];
    for (c, &k) in comp.iter().enumerate() {
        if first_cell[k] == usize::MAX {
            first_cell[k] = c;
        }
    }
    let regions: Vec<RegionId> = first_cell
        .iter()
        .map(|&c| m.add_region(Some(FormationId(labels[c] as u32))))
        .collect();
    let region_at = |x: isize, y: isize, z: isize| {
        if x < 0 || y < 0 || z < 0 || x >= nx as isize || y >= ny as isize || z >= nz as isize {
            EXT
        } else {
            regions[comp[cell(x as usize, y as usize, z as usize)]]
        }
    };
    let mut vid = std::collections::HashMap::new();
    let mut vertex = |m: &mut Model, p: [usize; 3]| {
        *vid.entry(p)
            .or_insert_with(|| m.add_vertex(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)))
    };
    for axis in 0..3 {
        let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
        let dims = [nx, ny, nz];
        for a in 0..=dims[axis] {
            for i in 0..dims[u] {
                for j in 0..dims[w] {
                    let mut lo = [0isize; 3];
                    lo[axis] = a as isize - 1;
                    lo[u] = i as isize;
                    lo[w] = j as isize;
                    let mut hi = lo;
                    hi[axis] += 1;
                    let back = region_at(lo[0], lo[1], lo[2]);
                    let front = region_at(hi[0], hi[1], hi[2]);
                    if back == front {
                        continue;
                    }
                    // Corners counter-clockwise about +axis: (u, w) square.
                    let corner = |du: usize, dw: usize| {
                        let mut p = [0usize; 3];
                        p[axis] = a;
                        p[u] = i + du;
                        p[w] = j + dw;
                        p
                    };
                    let lp: Vec<VertexId> = [(0, 0), (1, 0), (1, 1), (0, 1)]
                        .iter()
                        .map(|&(du, dw)| vertex(&mut m, corner(du, dw)))
                        .collect();
                    m.add_face(&lp, front, back).unwrap();
                }
            }
        }
    }
    if sort {
        m.sort_radial_all().unwrap();
    }
    (m, count)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random coloured voxels: after sorting the degenerate edges by angle,
    /// every invariant holds, including both Euler–Poincaré counts.
    #[test]
    fn random_voxel_partitions_are_valid(
        dims in (1usize..4, 1usize..4, 1usize..4),
        seed in any::<u64>(),
        colours in 1u8..4,
    ) {
        let len = dims.0 * dims.1 * dims.2;
        let mut s = seed;
        let labels: Vec<u8> = (0..len)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((s >> 33) % colours as u64) as u8
            })
            .collect();
        let (m, count) = voxel_partition(dims, &labels, true);
        prop_assert_eq!(m.validate(), Ok(()));
        // The regions' volumes sum to the block's.
        let total: f64 = m.topology().regions().skip(1).map(|r| m.region_volume(r).unwrap()).sum();
        prop_assert!((total - len as f64).abs() < 1e-9);
        let t = &m.topology();
        prop_assert_eq!(t.num_regions(), count + 1);
        prop_assert!(t.dangling_faces().is_empty());
        prop_assert!(t.lamina_edges().is_empty());
        let s = t.euler_summary();
        prop_assert_eq!(s.box_characteristic(), 1 + s.extra_shells() - s.vertex_pinches);
        // Two regions are adjacent exactly when a face separates them.
        for a in t.adjacency() {
            prop_assert_eq!(t.interface(a.a, a.b), a.faces);
        }
    }
}

#[test]
fn larger_voxel_partition_builds_and_validates() {
    let n = (14, 12, 10);
    let mut s = 7u64;
    let labels: Vec<u8> = (0..n.0 * n.1 * n.2)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) % 3) as u8
        })
        .collect();
    let (mut m, count) = voxel_partition(n, &labels, true);
    m.validate().unwrap();
    assert_eq!(m.topology().num_regions(), count + 1);
    // Kill the interfaces of one region with its neighbours and merge:
    // the MMT merge operator built from the Euler operators.
    let r = m.topology().region_at(1).expect("region 1");
    if let Some(&nb) = m
        .topology()
        .region_neighbours(r)
        .iter()
        .find(|&&x| x != EXT)
    {
        let between = m.topology().interface(r, nb);
        m.merge_regions(r, nb).unwrap();
        m.validate().unwrap();
        m.kill_faces(&between).unwrap();
        m.validate().unwrap();
        assert!(m.topology().interface(r, nb).is_empty());
    }
    m.compact();
    m.validate().unwrap();
}
