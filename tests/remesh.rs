//! Remeshing (issue 17, part 1) judged against independent answers: the
//! exact volumes of planar boxes, the corners and region pairs of the
//! input, the sites of the `tests/data` project inside their formations.

use std::collections::BTreeSet;

use glam::DVec3;
use terrane::remesh::{remesh, RemeshConfig};
use terrane::topology::{Model, RegionId};

/// The region pairs of the faces (a face's two sides, in either order:
/// which side a face is stored from is not topology) with their kinds.
fn pairs(m: &Model) -> BTreeSet<(String, String, String)> {
    m.topology()
        .faces()
        .map(|f| {
            let (a, b) = m.topology().face_regions(f);
            let (a, b) = (a.min(b), a.max(b));
            (
                format!("{a:?}"),
                format!("{b:?}"),
                format!("{:?}", m.attributes().face_kind.get(f)),
            )
        })
        .collect()
}

#[test]
fn stacked_boxes_remesh_to_the_target_with_exact_volumes() {
    let (m, [a, b]) = terrane::mesh::testing::stacked_boxes();
    let (out, rep) = remesh(&m, &[], &RemeshConfig::new(0.2)).unwrap();
    out.validate().unwrap();
    assert_eq!(pairs(&out), pairs(&m));
    // Planar faces: vertices projected on them stay on them, so the
    // volumes are the boxes' (1 each), to rounding.
    for r in [a, b] {
        assert!(
            (out.region_volume(r).unwrap() - 1.0).abs() < 1e-12,
            "{rep:?}"
        );
    }
    // Every box corner is still a vertex.
    let pts: Vec<DVec3> = out
        .topology()
        .vertices()
        .filter_map(|v| out.position(v))
        .collect();
    for x in [0.0, 1.0] {
        for y in [0.0, 1.0] {
            for z in [0.0, 1.0, 2.0] {
                assert!(pts.contains(&DVec3::new(x, y, z)), "corner {x} {y} {z}");
            }
        }
    }
    // 10 unit squares of box faces + 1 contact, at 0.2 m edges: about
    // 11 / (0.2² √3/4) ≈ 635 triangles.
    assert!(rep.triangles > 400 && rep.triangles < 900, "{rep:?}");
    assert!(rep.in_band > 0.8, "{rep:?}");
    assert!(
        rep.edge_lengths[1] > 0.8 * 0.2 && rep.edge_lengths[1] < 4.0 / 3.0 * 0.2,
        "{rep:?}"
    );
}

/// A sphere of radius `r` (an octahedron subdivided `k` times, vertices
/// on the sphere) inside the cube [-1, 1]³: region `a` (formation 0)
/// inside the sphere, `b` (formation 1) between it and the cube.
fn sphere_in_cube(r: f64, k: usize) -> (Model, RegionId, RegionId) {
    let mut pts = vec![
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ];
    let mut tris: Vec<[usize; 3]> = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    for _ in 0..k {
        let mut mid = std::collections::HashMap::new();
        let mut next = Vec::new();
        for t in &tris {
            let mut m = [0; 3];
            for e in 0..3 {
                let (a, b) = (t[e].min(t[(e + 1) % 3]), t[e].max(t[(e + 1) % 3]));
                m[e] = *mid.entry((a, b)).or_insert_with(|| {
                    pts.push((pts[a] + pts[b]).normalize());
                    pts.len() - 1
                });
            }
            next.extend([
                [t[0], m[0], m[2]],
                [m[0], t[1], m[1]],
                [m[2], m[1], t[2]],
                [m[0], m[1], m[2]],
            ]);
        }
        tris = next;
    }
    let mut m = Model::new();
    let a = m.add_region(Some(terrane::data::FormationId(0)));
    let b = m.add_region(Some(terrane::data::FormationId(1)));
    let vs: Vec<_> = pts.iter().map(|&p| m.add_vertex(p * r)).collect();
    for t in &tris {
        m.add_face(&[vs[t[0]], vs[t[1]], vs[t[2]]], b, a).unwrap();
    }
    let c: Vec<_> = (0..8)
        .map(|i| {
            let s = |bit: usize| if i & bit != 0 { 1.0 } else { -1.0 };
            m.add_vertex(DVec3::new(s(1), s(2), s(4)))
        })
        .collect();
    // Cube sides, normals out (into the exterior, their front).
    for q in [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ] {
        m.add_face(&q.map(|i| c[i]), RegionId::EXTERIOR, b).unwrap();
    }
    m.validate().unwrap();
    assert!((m.region_volume(b).unwrap() + m.region_volume(a).unwrap() - 8.0).abs() < 1e-12);
    (m, a, b)
}

#[test]
fn a_sphere_remeshes_onto_its_input_and_keeps_its_volume_and_sites() {
    let r = 0.6;
    let (m, a, b) = sphere_in_cube(r, 5);
    let sites = [
        (DVec3::ZERO, terrane::data::FormationId(0)),
        (DVec3::new(0.0, 0.0, 0.59), terrane::data::FormationId(0)),
        (DVec3::splat(0.9), terrane::data::FormationId(1)),
        (DVec3::new(0.0, 0.0, 0.61), terrane::data::FormationId(1)),
    ];
    let cfg = RemeshConfig::new(0.1);
    let (out, rep) = remesh(&m, &sites, &cfg).unwrap();
    out.validate().unwrap();
    assert_eq!(pairs(&out), pairs(&m));
    assert_eq!((rep.sites_tested, rep.sites_outside), (4, 0));
    assert!(rep.hausdorff <= cfg.tolerance, "{rep:?}");
    // The input's vertices are on the sphere and its triangles within the
    // sagitta of their longest edge of it: every remeshed vertex lies
    // between the two spheres (closed form, not the input's own mesh).
    let longest = 2.0 * r * (std::f64::consts::PI / 64.0).sin() * 1.5;
    // A triangle inscribed in the sphere has circumradius at most l/√3.
    let sagitta = r - (r * r - longest * longest / 3.0).sqrt();
    for v in out.topology().vertices() {
        let p = out.position(v).unwrap();
        if p.abs().max_element() < 1.0 {
            let d = p.length();
            assert!(d <= r + 1e-12 && d >= r - sagitta - 1e-12, "{p} at {d}");
        }
    }
    // Volumes: the cube is planar and exact; the sphere moves by at most
    // the sampled distance over its area.
    let vin = m.region_volume(a).unwrap();
    let vout = out.region_volume(a).unwrap();
    let area = 4.0 * std::f64::consts::PI * r * r;
    assert!(
        (vout - vin).abs() <= area * rep.hausdorff.max(1e-12),
        "{vin} {vout} {rep:?}"
    );
    let (va, vb) = (out.region_volume(a).unwrap(), out.region_volume(b).unwrap());
    assert!((va + vb - 8.0).abs() < 1e-9, "{va} + {vb} {rep:?}");
    // At 0.1 edges the sphere (area 4.52) is ~1 000 triangles and the cube
    // (area 24) ~5 500, far fewer than the 8·4⁵ = 8 192 of the input.
    assert!(rep.triangles < 9000 && rep.triangles > 3000, "{rep:?}");
    assert!(rep.in_band > 0.7, "{rep:?}");
}

/// A tolerance no coarser boundary can meet: every operation that would
/// leave the input is refused as it is made, so what comes back is the
/// input's surface (within the tolerance) with no edge collapsed, and its
/// volumes.
#[test]
fn an_impossible_tolerance_keeps_the_input_surface() {
    let (m, _, _) = sphere_in_cube(0.6, 3);
    let mut cfg = RemeshConfig::new(0.3);
    cfg.tolerance = 1e-9;
    cfg.refinements = 0;
    let (out, rep) = remesh(&m, &[], &cfg).unwrap();
    out.validate().unwrap();
    assert!(rep.hausdorff <= 1e-9, "{rep:?}");
    // Every collapse on the sphere would move the surface by far more.
    assert_eq!(rep.counts.collapses, 0, "{rep:?}");
    for v in &rep.volumes {
        assert!((v.after - v.before).abs() < 1e-12 * v.before, "{rep:?}");
    }
}

#[test]
fn bad_requests_are_refused() {
    let (m, _, _) = sphere_in_cube(0.6, 3);
    let e = remesh(&m, &[], &RemeshConfig::new(-1.0)).unwrap_err();
    assert!(e.to_string().contains("positive"), "{e}");
    let e = remesh(&m, &[], &RemeshConfig::new(1e-6)).unwrap_err();
    assert!(e.to_string().contains("triangles"), "{e}");
}

/// Both back ends on the sphere: the same region pairs, edges in the same
/// band around the target, the same sites inside.
#[cfg(not(feature = "pure-rust"))]
#[test]
fn native_and_pure_remesh_the_sphere_alike() {
    use terrane::remesh::RemeshBackend;
    let (m, _, _) = sphere_in_cube(0.6, 5);
    let sites = [(DVec3::ZERO, terrane::data::FormationId(0))];
    let mut cfg = RemeshConfig::new(0.1);
    let (pure, rp) = remesh(&m, &sites, &cfg).unwrap();
    cfg.backend = RemeshBackend::Native;
    let (native, rn) = remesh(&m, &sites, &cfg).unwrap();
    native.validate().unwrap();
    assert_eq!(pairs(&native), pairs(&pure));
    assert_eq!(rn.sites_outside, 0);
    assert!(rn.hausdorff <= cfg.tolerance, "{rn:?}");
    for r in [&rp, &rn] {
        assert!(
            r.edge_lengths[1] > 0.6 * 0.1 && r.edge_lengths[1] < 4.0 / 3.0 * 0.1,
            "{r:?}"
        );
    }
    let ratio = rn.triangles as f64 / rp.triangles as f64;
    assert!(
        ratio > 0.6 && ratio < 1.6,
        "{} vs {}",
        rn.triangles,
        rp.triangles
    );
    // CGAL remeshed the patches (none left pure).
    assert_eq!(rn.pure_patches, 0, "{rn:?}");
}

/// The `tests/data` project's raw Voronoi boundary (steps of a site
/// spacing, curves and corners centimetres apart, dangling faults) remeshes
/// to a diagonal/40 edge: the result validates, has the same region pairs,
/// meets no triangle improperly (counted by the smoothing's independent
/// measure), stays within the tolerance, and every site located in its
/// formation in the input (by the point locator, not the remesher's ray
/// parity) is located in it in the result.
#[test]
fn the_project_boundary_remeshes_faithfully() {
    let project = terrane::Project::open(std::path::Path::new("tests/data/project.toml")).unwrap();
    let model = project.build(&terrane::BuildOptions::default()).unwrap();
    let b = model.bounds();
    let edge = (b.max - b.min).length() / 40.0;
    let (out, rep) = model.remesh(&RemeshConfig::new(edge)).unwrap();
    let (m0, m1) = (model.topology(), out.topology());
    m1.validate().unwrap();
    // Every region pair of the result is one of the input; a pair that is
    // gone was the last needle face of its kind between its regions,
    // reported, with an input area under the needle bound.
    let (p0, p1) = (pairs(m0), pairs(m1));
    assert!(p1.is_subset(&p0), "{:?}", p1.difference(&p0));
    let needle = (terrane::remesh::pure::CORNER_MERGE * edge).powi(2);
    for gone in p0.difference(&p1) {
        let c = rep
            .closed
            .iter()
            .find(|c| {
                let (a, b) = (c.key.front.min(c.key.back), c.key.front.max(c.key.back));
                (
                    format!("{a:?}"),
                    format!("{b:?}"),
                    format!("{:?}", c.key.kind),
                ) == *gone
            })
            .unwrap_or_else(|| panic!("{gone:?} is gone and not reported: {rep:?}"));
        assert!(c.last_of_key && c.input_area < needle, "{c:?}");
    }
    assert!(rep.hausdorff <= edge / 4.0, "{rep:?}");
    assert!(rep.triangles * 4 < rep.input_triangles, "{rep:?}");
    let tris = terrane::smooth::measure::triangles(m1);
    let mut pts = vec![DVec3::ZERO; m1.topology().vertex_slots()];
    for v in m1.topology().vertices() {
        pts[v.index()] = m1.position(v).unwrap();
    }
    let flat: Vec<[u32; 3]> = tris.iter().map(|x| x.1).collect();
    assert_eq!(terrane::smooth::measure::self_intersections(&pts, &flat), 0);
    let sites: Vec<_> = model.file().sites().to_vec();
    let at: Vec<DVec3> = sites.iter().map(|s| s.position).collect();
    let (before, after) = (model.locate(&at).unwrap(), out.locate(&at).unwrap());
    let mut kept = 0;
    for ((s, x), y) in sites.iter().zip(&before).zip(&after) {
        if x.and_then(|l| l.formation) == Some(s.formation) {
            kept += 1;
            assert_eq!(
                y.and_then(|l| l.formation),
                Some(s.formation),
                "{:?}",
                s.position
            );
        }
    }
    assert!(kept > sites.len() / 2, "{kept} of {}", sites.len());
    // No vertex on the inside of an edge it is not an end of (a
    // T-junction: a mesher must resolve a gap of zero width there, and
    // TetGen aborts). Before the micro weld, the curve-loop rule and the
    // flatness bound of `remesh::pure`, this remeshing had 9.
    assert_eq!(
        t_junctions(&pts, &flat, 1e-6),
        Vec::<(u32, u32, u32)>::new()
    );
}

/// The (vertex, edge end, edge end) triples where a vertex lies within
/// `rel` × the edge's length of the inside of an edge of `tris` and
/// farther than that from both ends, found through a uniform grid.
fn t_junctions(pts: &[DVec3], tris: &[[u32; 3]], rel: f64) -> Vec<(u32, u32, u32)> {
    let mut edges: Vec<(u32, u32)> = tris
        .iter()
        .flat_map(|t| [0, 1, 2].map(|k| (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3]))))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let used: BTreeSet<u32> = tris.iter().flatten().copied().collect();
    let mean = edges
        .iter()
        .map(|&(a, b)| pts[a as usize].distance(pts[b as usize]))
        .sum::<f64>()
        / edges.len() as f64;
    let cell = |p: DVec3| (p / mean).floor().as_i64vec3().to_array();
    let mut grid: std::collections::HashMap<[i64; 3], Vec<u32>> = Default::default();
    for &v in &used {
        grid.entry(cell(pts[v as usize])).or_default().push(v);
    }
    let mut out = Vec::new();
    for &(a, b) in &edges {
        let (pa, pb) = (pts[a as usize], pts[b as usize]);
        let tol = rel * pa.distance(pb);
        let (lo, hi) = (cell(pa.min(pb)), cell(pa.max(pb)));
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    for &v in grid.get(&[x, y, z]).into_iter().flatten() {
                        let p = pts[v as usize];
                        let d = pb - pa;
                        let s = (p - pa).dot(d) / d.length_squared();
                        if v != a
                            && v != b
                            && s > 0.0
                            && s < 1.0
                            && (pa + s * d).distance(p) < tol
                            && p.distance(pa) > tol
                            && p.distance(pb) > tol
                        {
                            out.push((v, a, b));
                        }
                    }
                }
            }
        }
    }
    out
}

/// The box faces of the unit cube over the counter-clockwise footprint
/// `foot` (its corners and the points where the interface's dividers meet
/// the sides), with region `a` below z = ½ and `b` above, and the
/// footprint's vertices at z = 0, ½ and 1; the interface is the caller's.
fn two_layer_cube(
    foot: &[(f64, f64)],
) -> (
    Model,
    RegionId,
    RegionId,
    Vec<Vec<terrane::topology::VertexId>>,
) {
    use terrane::topology::FaceKind;
    let mut m = Model::new();
    let a = m.add_region(Some(terrane::data::FormationId(0)));
    let b = m.add_region(Some(terrane::data::FormationId(1)));
    let v: Vec<Vec<_>> = [0.0, 0.5, 1.0]
        .iter()
        .map(|&z| {
            foot.iter()
                .map(|&(x, y)| m.add_vertex(DVec3::new(x, y, z)))
                .collect()
        })
        .collect();
    let ext = RegionId::EXTERIOR;
    let side = FaceKind::ModelBox;
    // Bottom (normal −z) and top (+z), both toward the exterior.
    let mut bottom = v[0].clone();
    bottom.reverse();
    m.add_face_of_kind(&bottom, ext, a, side).unwrap();
    m.add_face_of_kind(&v[2], ext, b, side).unwrap();
    // Sides: the footprint runs counter-clockwise, so (k, k+1, up) faces out.
    for (layer, r) in [(0, a), (1, b)] {
        for k in 0..foot.len() {
            let j = (k + 1) % foot.len();
            let (lo, hi) = (&v[layer], &v[layer + 1]);
            m.add_face_of_kind(&[lo[k], lo[j], hi[j], hi[k]], ext, r, side)
                .unwrap();
        }
    }
    (m, a, b, v)
}

/// The unit cube cut at z = ½ into regions `a` (below) and `b`, whose
/// interface is a contact on y ∈ [w, 1] and a fault strip on y ∈ [0, w]
/// along the side y = 0: with w far below any target edge, a needle face
/// of the kind a raw Voronoi boundary has (the only fault face between
/// the two regions).
fn cube_with_a_fault_strip(w: f64) -> (Model, RegionId, RegionId) {
    use terrane::topology::FaceKind;
    let foot = [
        (0.0, 0.0),
        (1.0, 0.0),
        (1.0, w),
        (1.0, 1.0),
        (0.0, 1.0),
        (0.0, w),
    ];
    let (mut m, a, b, v) = two_layer_cube(&foot);
    let fault = m.add_fault("strip");
    // The interface, normals up (into b).
    let mid = &v[1];
    let strip = m
        .add_face_of_kind(&[mid[0], mid[1], mid[2], mid[5]], b, a, FaceKind::Fault)
        .unwrap();
    m.set_face_fault(strip, Some(fault)).unwrap();
    m.add_face_of_kind(&[mid[5], mid[2], mid[3], mid[4]], b, a, FaceKind::Contact)
        .unwrap();
    m.validate().unwrap();
    (m, a, b)
}

/// A fault strip 1e-7 wide (area 1e-7, below the needle bound of
/// (CORNER_MERGE · 0.25)² = 6.25e-6) closes up: the remeshing reports it,
/// the regions still meet across the contact, the volumes stay exact and
/// the result validates. A strip 0.05 wide (area 0.05) is kept.
#[test]
fn a_needle_face_closes_up_and_is_reported() {
    for (w, closes) in [(1e-7, true), (0.05, false)] {
        let (m, a, b) = cube_with_a_fault_strip(w);
        let (out, rep) = remesh(&m, &[], &RemeshConfig::new(0.25)).unwrap();
        out.validate().unwrap();
        let kinds = pairs(&out);
        let fault = (format!("{a:?}"), format!("{b:?}"), "Fault".to_string());
        let contact = (format!("{a:?}"), format!("{b:?}"), "Contact".to_string());
        assert!(kinds.contains(&contact), "{kinds:?}");
        assert_eq!(kinds.contains(&fault), !closes, "w = {w}: {rep:?}");
        if closes {
            assert_eq!(rep.closed.len(), 1, "{rep:?}");
            let c = rep.closed[0];
            assert!(c.last_of_key);
            assert_eq!(c.key.kind, terrane::topology::FaceKind::Fault);
            assert!((c.input_area - w).abs() < 1e-12, "{c:?}");
            // Nothing of the strip is left to mesh: no edge near its width.
            assert!(rep.edge_lengths[0] > 100.0 * w, "{rep:?}");
        } else {
            assert!(rep.closed.is_empty(), "{rep:?}");
        }
        for v in &rep.volumes {
            assert!((v.after - 0.5).abs() < 1e-9, "{v:?}");
        }
        assert_eq!(pairs(&m).len(), kinds.len() + usize::from(closes));
    }
}

/// Triangles of `tris` whose apex lies less than `height` from their
/// longest edge (caps: slivers to a tetrahedral mesher).
fn caps(pts: &[DVec3], tris: &[[u32; 3]], height: f64) -> usize {
    tris.iter()
        .filter(|t| {
            let p = t.map(|v| pts[v as usize]);
            let longest = (0..3)
                .map(|k| p[k].distance(p[(k + 1) % 3]))
                .fold(0.0, f64::max);
            (p[1] - p[0]).cross(p[2] - p[0]).length() < height * longest
        })
        .count()
}

/// The smoothed 4000 m demo (30 sweeps, as `terrane demo`) remeshed to
/// 1000 m edges has no fold (two triangles at an edge under the remesh
/// guard's 10°, counted by `smooth::hinge`, independent of the remesher)
/// and no cap (an apex a rounding, 1% of the edge, from its longest
/// edge), though its input has folds: the smoothing's, which the
/// remeshing opens and makes none of (TetGen stopped at its Steiner cap
/// at `--quality 1.4` on every remeshed demo that had one).
#[test]
fn the_remeshed_smoothed_demo_has_no_fold_and_no_cap() {
    use terrane::demo::{cadomian, pipeline};
    use terrane::remesh::{
        extract::Boundary,
        guard::FOLD_ANGLE,
        pure::{CORNER_MERGE, FLATNESS, OBTUSE},
    };
    use terrane::smooth::hinge::folds;
    let res = cadomian::SMALL_RESOLUTION;
    let m = pipeline::build_model(
        &cadomian::data(res),
        &cadomian::config(res),
        &pipeline::Options {
            resolution: res,
            ..pipeline::Options::default()
        },
    )
    .unwrap();
    let input = Boundary::extract(&m);
    let before = folds(&input.pos, &input.tris, FOLD_ANGLE);
    let edge = 1000.0;
    let (out, rep) = remesh(&m, &[], &RemeshConfig::new(edge)).unwrap();
    out.validate().unwrap();
    let b = Boundary::extract(&out);
    let after = folds(&b.pos, &b.tris, FOLD_ANGLE);
    let capped = caps(&b.pos, &b.tris, CORNER_MERGE * edge);
    eprintln!(
        "folds under 10°: {before} -> {after}; caps under {:.0} m: {capped}; {} triangles",
        CORNER_MERGE * edge,
        rep.triangles
    );
    assert!(before > 0, "the input has no fold to open");
    assert_eq!(after, 0);
    // The remesher's own bound, which six triangles broke here (heights
    // of 1.5e-8 to 4.7e-7 m on edges of 60 to 612 m: a curve vertex
    // beside another curve's chord) before caps were welded.
    let flat: Vec<_> = b
        .tris
        .iter()
        .filter(|t| {
            let p = t.map(|v| b.pos[v as usize]);
            let longest = (0..3)
                .map(|k| p[k].distance_squared(p[(k + 1) % 3]))
                .fold(0.0, f64::max);
            (p[1] - p[0]).cross(p[2] - p[0]).length() <= FLATNESS * longest
        })
        .collect();
    assert!(flat.is_empty(), "{flat:?}");
    // Obtuse caps (an angle over 150°: a vertex near a segment, which a
    // tetrahedral mesher resolves with tetrahedra that small) are left
    // only on curves, where opening them would weld two curves.
    let mut on_edge: std::collections::HashMap<(u32, u32), Vec<usize>> = Default::default();
    for (i, t) in b.tris.iter().enumerate() {
        for k in 0..3 {
            let (x, y) = (t[k], t[(k + 1) % 3]);
            on_edge.entry((x.min(y), x.max(y))).or_default().push(i);
        }
    }
    let mut obtuse = 0;
    for t in &b.tris {
        let p = t.map(|v| b.pos[v as usize]);
        for k in 0..3 {
            let (u, v) = (p[(k + 1) % 3] - p[k], p[(k + 2) % 3] - p[k]);
            if u.dot(v) >= OBTUSE.cos() * u.length() * v.length() {
                continue;
            }
            obtuse += 1;
            let (x, y) = (t[(k + 1) % 3], t[(k + 2) % 3]);
            let ts = &on_edge[&(x.min(y), x.max(y))];
            let feature = ts.len() != 2 || b.tri_patch[ts[0]] != b.tri_patch[ts[1]];
            assert!(
                feature,
                "an obtuse cap ({:.1}°) on a flippable edge at {:?}",
                u.angle_between(v).to_degrees(),
                p[k]
            );
        }
    }
    eprintln!("obtuse caps left, all on curves: {obtuse}");
}

/// The parallel steps (relaxation judged class by class, targets and
/// projections) give the same boundary whatever the number of threads:
/// vertex for vertex, bit for bit.
#[test]
fn the_remeshing_does_not_depend_on_the_thread_count() {
    let (m, _, _) = sphere_in_cube(0.6, 4);
    let sites = [(DVec3::ZERO, terrane::data::FormationId(0))];
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (out, rep) = pool.install(|| remesh(&m, &sites, &RemeshConfig::new(0.15)).unwrap());
        out.validate().unwrap();
        let positions: Vec<[u64; 3]> = out
            .topology()
            .vertices()
            .map(|v| out.position(v).unwrap().to_array().map(f64::to_bits))
            .collect();
        (positions, rep.triangles, rep.counts.moves)
    };
    let one = run(1);
    assert!(one.2 > 0, "the relaxation moved nothing");
    assert_eq!(one, run(3));
}

/// The unit cube cut at z = ½ into regions `a` (below) and `b`, whose
/// interface is four faces around its centre: contacts in the north-west
/// and south-east quarters, faults `f1` (north-east) and `f2` (south-west)
/// between them. The quarters' dividers meet at two corners `eps` apart,
/// (½, ½) and (½ + eps, ½), joined by a curve between the two faults: a
/// perturbed four-way junction, as a raw Voronoi boundary leaves them.
fn cube_with_a_short_curve(eps: f64) -> Model {
    use terrane::topology::FaceKind;
    let ring = [
        (0.0, 0.0),
        (0.5 + eps, 0.0),
        (1.0, 0.0),
        (1.0, 0.5),
        (1.0, 1.0),
        (0.5, 1.0),
        (0.0, 1.0),
        (0.0, 0.5),
    ];
    let (mut m, a, b, v) = two_layer_cube(&ring);
    let (f1, f2) = (m.add_fault("f1"), m.add_fault("f2"));
    let p = m.add_vertex(DVec3::new(0.5, 0.5, 0.5));
    let q = m.add_vertex(DVec3::new(0.5 + eps, 0.5, 0.5));
    let mid = &v[1];
    // Counter-clockwise seen from above: normals up, into b.
    let sw = m
        .add_face_of_kind(&[mid[0], mid[1], q, p, mid[7]], b, a, FaceKind::Fault)
        .unwrap();
    m.set_face_fault(sw, Some(f2)).unwrap();
    m.add_face_of_kind(&[mid[1], mid[2], mid[3], q], b, a, FaceKind::Contact)
        .unwrap();
    let ne = m
        .add_face_of_kind(&[q, mid[3], mid[4], mid[5], p], b, a, FaceKind::Fault)
        .unwrap();
    m.set_face_fault(ne, Some(f1)).unwrap();
    m.add_face_of_kind(&[mid[7], p, mid[5], mid[6]], b, a, FaceKind::Contact)
        .unwrap();
    m.validate().unwrap();
    m
}

/// A curve between two corners shorter than `CURVE_MERGE` of the target
/// (0.02 on 0.25 edges: 8%) merges its corners: no edge as short is
/// left, the four faces still meet the same regions across the same
/// kinds, and the volumes stay exact (the corner moves in the interface's
/// plane). One of 0.1 (40%) is a curve of the model and is kept, as one
/// edge of its length.
#[test]
fn a_curve_below_the_merge_bound_merges_its_corners() {
    use terrane::remesh::pure::CURVE_MERGE;
    let edge = 0.25;
    for (eps, merges) in [(0.02, true), (0.1, false)] {
        assert_eq!(eps < CURVE_MERGE * edge, merges);
        let m = cube_with_a_short_curve(eps);
        let (out, rep) = remesh(&m, &[], &RemeshConfig::new(edge)).unwrap();
        out.validate().unwrap();
        assert_eq!(pairs(&out), pairs(&m));
        assert!(rep.closed.is_empty(), "{rep:?}");
        for v in &rep.volumes {
            assert!((v.after - 0.5).abs() < 1e-9, "{v:?}");
        }
        let shortest = rep.edge_lengths[0];
        if merges {
            assert!(shortest > CURVE_MERGE * edge, "eps = {eps}: {rep:?}");
        } else {
            assert!((shortest - eps).abs() < 1e-9, "eps = {eps}: {rep:?}");
        }
    }
}
