//! The lattice operators: 2-D meshes of section polygons from square and
//! hexagonal lattices, checked for conformity (every polygon exactly
//! covered, contact nodes shared, boundaries kept), validity (exact
//! orientation) and quality (the lattice's angles; smoothing raising
//! them), on closed-form polygons, the demo's sections and random
//! partitions (proptest).

#[path = "support/fixtures.rs"]
mod fixtures;
use fixtures::{saved_slanted, slanted, small_demo};

use std::collections::HashSet;

use glam::DVec2;
use proptest::prelude::*;
use terrane::lattice::smooth2d::{histogram, min_angles};
use terrane::lattice::{laplacian, smart, triangulate, Lattice2, TriMesh2};
use terrane::query::ModelLocator;
use terrane::section::cut::ring_area;
use terrane::section::{Section, SectionSpec};

fn polygons(s: &Section) -> Vec<Vec<Vec<DVec2>>> {
    s.polygons.iter().map(|p| p.rings.clone()).collect()
}

fn area(rings: &[Vec<DVec2>]) -> f64 {
    rings.iter().map(|r| ring_area(r)).sum()
}

/// Every boundary edge of every polygon is covered by mesh edges (the
/// boundary is conformed), and each polygon's triangles add up to it.
fn check_conforms(polys: &[Vec<Vec<DVec2>>], m: &TriMesh2) {
    assert!(m.is_valid(), "a triangle is not counter-clockwise");
    for (k, p) in polys.iter().enumerate() {
        let (want, got) = (area(p), m.area(k));
        assert!(
            (want - got).abs() <= 1e-9 * want.abs().max(1.0),
            "polygon {k}: {got} vs {want}"
        );
    }
    let edges: HashSet<[u32; 2]> = m
        .triangles
        .iter()
        .flat_map(|t| (0..3).map(move |i| [t[i].min(t[(i + 1) % 3]), t[i].max(t[(i + 1) % 3])]))
        .collect();
    // Nodes on each boundary edge, in order along it, are joined by mesh
    // edges.
    for p in polys {
        for r in p {
            for i in 0..r.len() {
                let (a, b) = (r[i], r[(i + 1) % r.len()]);
                if a == b {
                    continue;
                }
                let d = b - a;
                let mut on: Vec<(f64, u32)> = m
                    .points
                    .iter()
                    .enumerate()
                    .filter(|(_, &q)| {
                        let t = (q - a).dot(d) / d.length_squared();
                        (-1e-12..=1.0 + 1e-12).contains(&t)
                            && (q - a).perp_dot(d).abs() <= 1e-9 * d.length_squared()
                    })
                    .map(|(j, &q)| ((q - a).dot(d), j as u32))
                    .collect();
                on.sort_by(|x, y| x.0.total_cmp(&y.0));
                for w in on.windows(2) {
                    let e = [w[0].1.min(w[1].1), w[0].1.max(w[1].1)];
                    assert!(edges.contains(&e), "boundary piece {a} → {b} not conformed");
                }
            }
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

#[test]
fn section_polygons_mesh_from_both_lattices_and_conform() {
    let (m, t, b) = slanted();
    let loc = ModelLocator::new(&m, &t, &b).unwrap();
    let plane = "y=300".parse::<SectionSpec>().unwrap().plane(&b).unwrap();
    let s = plane.cut(&m, &loc).unwrap();
    let polys = polygons(&s);
    let mut medians = Vec::new();
    for lattice in [Lattice2::Square, Lattice2::Hexagonal] {
        let mesh = triangulate(&polys, lattice, 25.0).unwrap();
        check_conforms(&polys, &mesh);
        // Nodes on the contact are shared by both polygons' triangles.
        let shared = (0..mesh.points.len() as u32)
            .filter(|&v| {
                let k: HashSet<usize> = mesh
                    .triangles
                    .iter()
                    .zip(&mesh.polygon)
                    .filter(|(t, _)| t.contains(&v))
                    .map(|(_, &k)| k)
                    .collect();
                k.len() == 2
            })
            .count();
        assert!(shared >= 1000 / 25, "{shared} contact nodes");
        medians.push(median(min_angles(&mesh)));
    }
    // The square lattice's triangles are right isosceles (45°), the
    // hexagonal lattice's equilateral (60°).
    assert!((medians[0] - 45.0).abs() < 1e-6, "{medians:?}");
    assert!((medians[1] - 60.0).abs() < 1e-6, "{medians:?}");
}

#[test]
fn smoothing_keeps_the_mesh_valid_and_raises_its_angles() {
    let (m, t, b) = slanted();
    let loc = ModelLocator::new(&m, &t, &b).unwrap();
    let plane = "line:0,37,1000,512"
        .parse::<SectionSpec>()
        .unwrap()
        .plane(&b)
        .unwrap();
    let s = plane.cut(&m, &loc).unwrap();
    let polys = polygons(&s);
    let mesh = triangulate(&polys, Lattice2::Square, 20.0).unwrap();
    let before = min_angles(&mesh);
    // Laplacian: valid, boundary fixed, areas kept, mean min angle up.
    let mut lap = mesh.clone();
    let st = laplacian(&mut lap, 8);
    check_conforms(&polys, &lap);
    for (i, p) in mesh.points.iter().enumerate() {
        if mesh.fixed[i] {
            assert_eq!(lap.points[i], *p);
        }
    }
    assert!(st.moved > 0);
    assert!(
        st.mean_min_angle[1] > st.mean_min_angle[0],
        "{:?}",
        st.mean_min_angle
    );
    // Smart: never lowers the smallest angle anywhere.
    let mut sm = mesh.clone();
    let st = smart(&mut sm, 8);
    check_conforms(&polys, &sm);
    assert!(st.min_angle[1] >= st.min_angle[0], "{:?}", st.min_angle);
    let h0 = histogram(&before, 5.0);
    let h1 = histogram(&min_angles(&lap), 5.0);
    eprintln!("min-angle histogram (5° bins) square lattice: {h0:?}, after Laplacian: {h1:?}");
    assert_eq!(h0.iter().sum::<usize>(), h1.iter().sum::<usize>());
}

#[test]
fn demo_sections_mesh_conformingly() {
    let (r, b) = small_demo();
    let loc = ModelLocator::new(r.model(), r.formations(), &b).unwrap();
    let c = b.center();
    for spec in [
        format!("y={}", c.y),
        format!("z={}", b.min.z + 0.8 * b.size().z),
    ] {
        let plane = spec.parse::<SectionSpec>().unwrap().plane(&b).unwrap();
        let s = plane.cut(r.model(), &loc).unwrap();
        let polys = polygons(&s);
        let mut mesh = triangulate(&polys, Lattice2::Hexagonal, 400.0).unwrap();
        check_conforms(&polys, &mesh);
        smart(&mut mesh, 3);
        check_conforms(&polys, &mesh);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// A rectangle split by a random polyline into a lower and an upper
    /// polygon: both lattices give a valid, conforming mesh.
    #[test]
    fn random_partitions_mesh_conformingly(
        heights in proptest::collection::vec(1.0f64..9.0, 2..7),
        h in 0.4f64..2.0,
        hex in any::<bool>(),
    ) {
        let n = heights.len();
        let line: Vec<DVec2> = heights
            .iter()
            .enumerate()
            .map(|(i, &y)| DVec2::new(20.0 * i as f64 / (n - 1) as f64, y))
            .collect();
        let mut lower = vec![DVec2::new(0.0, 0.0), DVec2::new(20.0, 0.0)];
        lower.extend(line.iter().rev());
        let mut upper = line.clone();
        upper.extend([DVec2::new(0.0, 10.0)]);
        upper.insert(upper.len() - 1, DVec2::new(20.0, 10.0));
        let polys = vec![vec![lower], vec![upper]];
        let lattice = if hex { Lattice2::Hexagonal } else { Lattice2::Square };
        let mut mesh = triangulate(&polys, lattice, h).unwrap();
        check_conforms(&polys, &mesh);
        let st = smart(&mut mesh, 2);
        check_conforms(&polys, &mesh);
        prop_assert!(st.min_angle[1] >= st.min_angle[0]);
    }
}

#[path = "support/cli.rs"]
mod cli;
#[path = "support/vtk.rs"]
mod vtk;

#[test]
fn terrane_section_meshes_a_section_from_a_lattice() {
    use glam::DVec3;
    let dir = cli::scratch("lattice", "cli");
    std::fs::create_dir_all(&dir).unwrap();
    let model = saved_slanted(&dir);
    let out = dir.join("mesh.vtp").display().to_string();
    let o = cli::terrane(&[
        "section", &model, "--plane", "y=300", "--mesh", "hex:25", "--smooth", "smart:3", "-o",
        &out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("min-angle histogram") && said.contains("smart smoothing"),
        "{said}"
    );
    let (els, app) = vtk::parse_vtk(&dir.join("mesh.vtp"));
    let pts: Vec<DVec3> = vtk::f64s(vtk::block(&els, &app, "Points").0)
        .chunks(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]))
        .collect();
    let tri = vtk::i64s(vtk::block(&els, &app, "connectivity").0);
    let formation = vtk::i32s(vtk::block(&els, &app, "formation").0);
    let mut lower = 0.0;
    for (k, t) in tri.chunks(3).enumerate() {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| pts[i as usize]);
        assert_eq!((a.y, b.y, c.y), (300.0, 300.0, 300.0));
        if formation[k] == 0 {
            lower += 0.5 * (b - a).cross(c - a).length();
        }
    }
    let want = 220.0 * 1000.0 + 0.075 * 1e6;
    assert!((lower - want).abs() < 1e-6 * want, "{lower} vs {want}");
    for (args, needle) in [
        (vec!["--mesh", "tri:25"], "hex:SPACING"),
        (vec!["--mesh", "hex:-1"], "hex:SPACING"),
        (
            vec!["--mesh", "hex:25", "--smooth", "taubin:2"],
            "laplacian:SWEEPS",
        ),
        (
            vec!["--mesh", "hex:25", "--format", "png"],
            "written as .vtp",
        ),
    ] {
        let bad = dir.join("bad.vtp").display().to_string();
        let mut a = vec![
            "section",
            model.as_str(),
            "--plane",
            "y=300",
            "-q",
            "-o",
            &bad,
        ];
        a.extend(args.iter().copied());
        let o = cli::terrane(&a);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(
            String::from_utf8_lossy(&o.stderr).contains(needle),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!dir.join("bad.vtp").exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A body-centred cubic lattice grown into a two-layer box: the mesh
/// keeps the regions' volumes, holds every lattice point, and around
/// each point two spacings or more from the boundary it is the lattice's
/// own Delaunay tetrahedra, whose smallest dihedral angle is 60°.
#[test]
fn a_bcc_lattice_mesh_conforms_and_keeps_its_tetrahedra() {
    use terrane::mesh::lattice::{interior_points, LatticeSpec};
    use terrane::mesh::quality::min_dihedral;
    use terrane::mesh::testing::{prism_stack, region_volume_mismatch, Surface};
    use terrane::mesh::{mesh_plc_reported, MeshBackend, MeshConfig, Plc};
    let foot = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)].map(|(x, y)| DVec2::new(x, y));
    let (m, _) = prism_stack(
        &foot,
        &[Surface::flat(0.0), Surface::flat(5.0), Surface::flat(10.0)],
    );
    let plc = Plc::from_model(&m).unwrap();
    let spec: LatticeSpec = "bcc:1".parse().unwrap();
    let inner = interior_points(&plc, &spec).unwrap();
    // Cubic points off the faces and the interface, centres farther than
    // half a spacing: 9 × 9 × 8 + 8 × 8 × 6.
    assert_eq!(inner.len(), 648 + 384);
    let cfg = MeshConfig {
        backend: MeshBackend::Pure,
        lattice: Some(spec),
        ..MeshConfig::default()
    };
    let (mesh, report) = mesh_plc_reported(&plc, &cfg).unwrap();
    assert_eq!(region_volume_mismatch(&plc, &mesh), None);
    assert_eq!(report.pure.as_ref().unwrap().lattice_points, inner.len());
    let origin = plc.origin;
    let have: HashSet<[u64; 3]> = mesh
        .points
        .iter()
        .map(|p| (*p - origin).to_array().map(f64::to_bits))
        .collect();
    assert!(inner
        .iter()
        .all(|p| have.contains(&p.to_array().map(f64::to_bits))));
    // Points at least two spacings from every face and the interface.
    let deep = inner
        .iter()
        .filter(|p| {
            let d = [
                p.x,
                10.0 - p.x,
                p.y,
                10.0 - p.y,
                p.z,
                10.0 - p.z,
                (p.z - 5.0).abs(),
            ];
            d.iter().all(|&x| x >= 2.0)
        })
        .count();
    let sixty = mesh
        .tets
        .iter()
        .filter(|t| {
            let q = t.map(|v| mesh.points[v as usize] - origin);
            (min_dihedral(q) - 60.0).abs() < 1e-6
        })
        .count();
    assert!(
        sixty >= 6 * deep,
        "{sixty} tetrahedra at 60°, {deep} deep points"
    );
    eprintln!("{report}");
}

#[test]
fn terrane_mesh_grows_a_lattice_and_reports_tetgen_beside_it() {
    let dir = cli::scratch("lattice", "mesh");
    std::fs::create_dir_all(&dir).unwrap();
    let model = saved_slanted(&dir);
    let out = dir.join("m").display().to_string();
    let o = cli::terrane(&["mesh", &model, "--lattice", "bcc:60", "-o", &out]);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(said.contains("lattice points grown from"), "{said}");
    if terrane::NATIVE {
        assert!(said.contains("TetGen on the same PLC"), "{said}");
    }
    eprintln!("{said}");
    assert!(dir.join("m/mesh.vtu").exists());
    for (args, needle) in [
        (vec!["--lattice", "fcc:60"], "bcc:SPACING"),
        (vec!["--lattice", "bcc:0"], "bcc:SPACING"),
    ] {
        let mut a = vec!["mesh", model.as_str(), "-q", "-o", &out];
        a.extend(args.iter().copied());
        let o = cli::terrane(&a);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(needle));
    }
    if terrane::NATIVE {
        let o = cli::terrane(&[
            "mesh",
            &model,
            "-q",
            "--lattice",
            "bcc:60",
            "--backend",
            "native",
            "-o",
            &out,
        ]);
        assert_eq!(o.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&o.stderr).contains("pure mesher"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
