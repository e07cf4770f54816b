//! Region meshing on hand-built models, with both back ends on the same
//! PLCs: validity (exact orientation), conformity to every facet, region
//! volumes, shared interface nodes, quality, typed failures before TetGen.

use glam::DVec3;
use std::collections::{HashMap, HashSet};
use terrane::geom::predicates::{orient3d_raw, Sign};
use terrane::mesh::conform::{mesh_pure, PureConfig, DEFAULT_MIN_DIHEDRAL};
use terrane::mesh::testing::{
    l_shape, layered_block, region_volume_mismatch, slanted_box, stacked_boxes, unit_cube,
};
use terrane::mesh::{
    mesh_model, mesh_plc, Facet, MeshBackend, MeshConfig, MeshError, MeshQuality, Plc, TetMesh,
};
use terrane::topology::{Model, RegionId};

/// Serialises the meshing calls of this file: with the demo model's
/// TetGen runs in parallel with the fixtures' ones, a run was seen to
/// grow without bound (not reproduced with either alone or serially;
/// not diagnosed yet), so every successful `mesh_model` here holds it.
static MESHING: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    MESHING.lock().unwrap_or_else(|e| e.into_inner())
}

fn key3(mut t: [u32; 3]) -> [u32; 3] {
    t.sort_unstable();
    t
}

/// Every check of the issue, on one mesh of one PLC.
fn check_mesh(plc: &Plc, mesh: &TetMesh) {
    assert!(!mesh.tets.is_empty());
    assert_eq!(&mesh.points[..plc.points.len()], &plc.points[..]);
    // 1. Positive orientation by the exact predicate.
    for t in &mesh.tets {
        let p = t.map(|v| mesh.points[v as usize].to_array());
        assert_eq!(
            orient3d_raw(&p[0], &p[1], &p[2], &p[3]),
            Sign::Positive,
            "{t:?}"
        );
    }
    // Faces of the mesh with the regions on their sides.
    let mut sides: HashMap<[u32; 3], Vec<u32>> = HashMap::new();
    for (t, &r) in mesh.tets.iter().zip(&mesh.tet_region) {
        for f in [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]] {
            sides.entry(key3(f.map(|k| t[k]))).or_default().push(r);
        }
    }
    let boundary: HashSet<[u32; 3]> = mesh.boundary.iter().map(|f| key3(f.vertices)).collect();
    // Every face between two regions or on the outside lies on a facet.
    for (f, rs) in &sides {
        assert!(rs.len() <= 2, "face {f:?} in {} cells", rs.len());
        if rs.len() == 1 || rs[0] != rs[1] {
            assert!(
                boundary.contains(f),
                "face {f:?} separates {rs:?} but is on no facet"
            );
        }
    }
    let diag = plc.diagonal_for_tests();
    for (i, facet) in plc.facets.iter().enumerate() {
        let faces: Vec<_> = mesh
            .boundary
            .iter()
            .filter(|f| f.facet as usize == i)
            .collect();
        let n = plc.facet_normal(i);
        let unit = n.normalize();
        let p0 = plc.points[facet.polygon[0] as usize];
        // A facet's own vertices may be off its Newell plane by up to the
        // planarity tolerance (reconstructed models): so may its faces.
        let plane_tol = 1e-12 * diag + plc.facet_off_plane(i);
        let mut area = 0.0;
        for f in &faces {
            let p = f.vertices.map(|v| mesh.points[v as usize]);
            // 2. On the facet's plane (exactly for the axis-parallel and
            // dyadic fixtures' own points; TetGen rounds on slanted ones).
            for q in p {
                assert!(
                    (q - p0).dot(unit).abs() <= plane_tol,
                    "facet {i}: {q} off plane"
                );
            }
            let a = (p[1] - p[0]).cross(p[2] - p[0]);
            assert!(
                a.dot(n) > 0.0,
                "facet {i}: face {:?} oriented against it",
                f.vertices
            );
            area += a.length() / 2.0;
            // A face of the mesh, with the facet's regions on its sides.
            let rs = sides
                .get(&key3(f.vertices))
                .unwrap_or_else(|| panic!("face {:?} not in mesh", f.vertices));
            let mut want: Vec<u32> = [facet.front.index() as u32, facet.back.index() as u32]
                .into_iter()
                .filter(|&r| r != 0)
                .collect();
            let mut got = rs.clone();
            want.sort_unstable();
            got.sort_unstable();
            if facet.front != facet.back {
                // 4. An interface face has a cell of each side: its nodes
                // are shared by both regions.
                assert_eq!(got, want, "facet {i} face {:?}", f.vertices);
            }
        }
        // 2'. The faces tile the facet: equal area and no overlap (they
        // are distinct faces of a valid tetrahedralisation).
        let facet_area = n.length() / 2.0;
        assert!(
            (area - facet_area).abs() <= 1e-9 * facet_area,
            "facet {i}: area {area} vs {facet_area}"
        );
    }
    // 3. Region volumes.
    if let Some(m) = region_volume_mismatch(plc, mesh) {
        panic!("{m}");
    }
    let total: f64 = plc.seeds.iter().map(|s| mesh.region_volume(s.region)).sum();
    assert!(mesh.regions().len() == plc.seeds.len(), "{total}");
}

fn cfg(backend: MeshBackend, quality: Option<f64>, max_volume: Option<f64>) -> MeshConfig {
    MeshConfig {
        quality,
        max_volume,
        backend,
        preserve_boundary: false,
        ..MeshConfig::default()
    }
}

fn fixtures() -> Vec<(&'static str, Model)> {
    vec![
        ("unit cube", unit_cube().0),
        ("stacked boxes", stacked_boxes().0),
        ("slanted interface", slanted_box().0),
        ("L-shape", l_shape().0),
        ("layered block", layered_block(3).0),
    ]
}

fn mesh_and_check(name: &str, model: &Model, c: &MeshConfig) -> MeshQuality {
    let plc = Plc::from_model(model).unwrap();
    let (mesh, report) = {
        let _guard = serial();
        mesh_model(model, c).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    check_mesh(&plc, &mesh);
    if let Some(q) = c.quality {
        if let Some(p) = &report.pure {
            // The fixtures meet the bound without a cap and without the
            // small-feature rules (they have no small input features).
            assert!(
                !p.capped && !p.small_feature_rules && p.bad_cells_left == 0,
                "{name}: {p:?}"
            );
            assert!(
                report.quality.max_radius_edge <= q * (1.0 + 1e-9),
                "{name}: ratio {}",
                report.quality.max_radius_edge
            );
        }
    }
    if let Some(p) = &report.pure {
        // Sliver removal ran (refinement was asked for) and left nothing
        // below its bound: the output mesh must agree.
        if (c.quality.is_some() || c.max_volume.is_some()) && p.slivers_left == 0 {
            assert!(
                report.quality.min_dihedral >= DEFAULT_MIN_DIHEDRAL,
                "{name}: min dihedral {} with no sliver left",
                report.quality.min_dihedral
            );
        }
    }
    report.quality
}

trait Diag {
    fn diagonal_for_tests(&self) -> f64;
}
impl Diag for Plc {
    fn diagonal_for_tests(&self) -> f64 {
        let (lo, hi) = self.points.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &q| (lo.min(q), hi.max(q)),
        );
        (hi - lo).length()
    }
}

macro_rules! backend_suite {
    ($name:ident, $backend:expr) => {
        mod $name {
            use super::*;

            #[test]
            fn boundary_only() {
                for (name, m) in fixtures() {
                    mesh_and_check(name, &m, &cfg($backend, None, None));
                }
            }

            #[test]
            fn quality_two() {
                for (name, m) in fixtures() {
                    mesh_and_check(name, &m, &cfg($backend, Some(2.0), None));
                }
            }

            #[test]
            fn quality_and_volume() {
                for (name, m) in fixtures() {
                    let q = mesh_and_check(name, &m, &cfg($backend, Some(1.6), Some(0.01)));
                    // TetGen optimises the mesh (flips, vertex smoothing)
                    // after refining, which can push a volume a little
                    // over the bound; the pure mesher stops refining only
                    // when every cell meets it.
                    let slack = if $backend == MeshBackend::Native {
                        1.05
                    } else {
                        1.0 + 1e-9
                    };
                    assert!(q.max_volume <= 0.01 * slack, "{name}: {}", q.max_volume);
                }
            }

            #[test]
            fn open_region_is_a_typed_error() {
                let (mut m, _) = unit_cube();
                let f = m.topology().faces().next().unwrap();
                m.kill_faces(&[f]).unwrap();
                let err = mesh_model(&m, &cfg($backend, Some(2.0), None)).unwrap_err();
                assert!(
                    matches!(err, MeshError::OpenRegion { .. } | MeshError::NoSeed { .. }),
                    "{err}"
                );
                // From the PLC directly: the seed exists, the region is open.
                let (m, _) = unit_cube();
                let mut plc = Plc::from_model(&m).unwrap();
                plc.facets.remove(2);
                let err = mesh_plc(&plc, &cfg($backend, Some(2.0), None)).unwrap_err();
                assert!(matches!(err, MeshError::OpenRegion { .. }), "{err}");
            }

            #[test]
            fn intersecting_facets_are_a_typed_error() {
                let (m, _) = unit_cube();
                let mut plc = Plc::from_model(&m).unwrap();
                // A triangle piercing the top face; its own edges are
                // balanced by the reverse triangle, so the region stays closed.
                let base = plc.points.len() as u32;
                plc.points.extend([
                    DVec3::new(0.25, 0.25, 0.5),
                    DVec3::new(0.75, 0.25, 0.5),
                    DVec3::new(0.5, 0.5, 1.5),
                ]);
                let r = plc.seeds[0].region;
                for poly in [vec![base, base + 1, base + 2]] {
                    plc.facets.push(Facet {
                        polygon: poly,
                        face: None,
                        front: r,
                        back: r,
                    });
                }
                let err = mesh_plc(&plc, &cfg($backend, Some(2.0), None)).unwrap_err();
                assert!(matches!(err, MeshError::IntersectingFacets { .. }), "{err}");
            }

            #[test]
            fn duplicate_vertices_and_flat_facets_are_typed_errors() {
                let (m, _) = unit_cube();
                let mut plc = Plc::from_model(&m).unwrap();
                plc.points.push(plc.points[3]);
                let err = mesh_plc(&plc, &cfg($backend, None, None)).unwrap_err();
                assert!(
                    matches!(err, MeshError::DuplicateVertices { first: 3, .. }),
                    "{err}"
                );
                // Closer than POINT_SEPARATION (1e-12 of the diagonal):
                // TetGen would merge the two.
                let mut plc = Plc::from_model(&m).unwrap();
                plc.points
                    .push(plc.points[3] + glam::DVec3::new(1e-13, 0.0, 0.0));
                let err = mesh_plc(&plc, &cfg($backend, None, None)).unwrap_err();
                assert!(
                    matches!(
                        err,
                        MeshError::ClosePoints {
                            first: 3,
                            second: 8,
                            ..
                        }
                    ),
                    "{err}"
                );
                let mut plc = Plc::from_model(&m).unwrap();
                let [a, b] = [plc.facets[0].polygon[0], plc.facets[0].polygon[1]];
                let r = plc.seeds[0].region;
                plc.facets.push(Facet {
                    polygon: vec![a, b, a],
                    face: None,
                    front: r,
                    back: r,
                });
                let err = mesh_plc(&plc, &cfg($backend, None, None)).unwrap_err();
                assert!(matches!(err, MeshError::DegenerateFacet { .. }), "{err}");
            }
        }
    };
}

backend_suite!(pure, MeshBackend::Pure);
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
backend_suite!(native, MeshBackend::Native);

#[test]
fn pure_build_reports_native_unavailable() {
    if terrane::NATIVE {
        return;
    }
    let (m, _) = unit_cube();
    let err = mesh_model(&m, &cfg(MeshBackend::Native, None, None)).unwrap_err();
    assert!(matches!(err, MeshError::BackendUnavailable(_)));
}

#[test]
fn seeds_are_strictly_inside_and_volumes_match_the_model() {
    for (name, m) in fixtures() {
        let plc = Plc::from_model(&m).unwrap();
        plc.validate().unwrap();
        let tris = plc.triangulate_facets().unwrap();
        for s in &plc.seeds {
            assert_eq!(plc.contains(s.region, s.point, &tris), Some(true), "{name}");
            let model_v = m.region_volume(s.region).unwrap();
            assert!(
                (plc.region_volume(s.region) - model_v).abs() < 1e-12,
                "{name}"
            );
        }
    }
    // The L's notch is outside.
    let (m, r) = l_shape();
    let plc = Plc::from_model(&m).unwrap();
    let tris = plc.triangulate_facets().unwrap();
    assert_eq!(
        plc.contains(r, DVec3::new(1.5, 1.5, 0.5), &tris),
        Some(false)
    );
    assert_eq!(
        plc.contains(r, DVec3::new(0.5, 1.5, 0.5), &tris),
        Some(true)
    );
    assert_eq!(plc.contains(r, DVec3::new(0.5, 1.5, 1.0), &tris), None);
    let _ = RegionId::EXTERIOR;
}

/// The pure mesh's smallest dihedral angle may be worse than TetGen's by
/// at most this many degrees on the fixtures. The pure mesher removes
/// slivers below 20° (conform.rs, step 7) without a guaranteed bound; on
/// the fixtures it reaches 20–28°, while TetGen (radius–edge refinement
/// followed by its mesh optimisation) reaches 41° on the boxes, so the
/// margin is 20°: it fails if a box mesh drops below 21°.
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
const DIHEDRAL_MARGIN_DEGREES: f64 = 20.0;

#[cfg(all(feature = "native", not(feature = "pure-rust")))]
#[test]
fn differential_quality_side_by_side() {
    use terrane::mesh::smooth::smooth;
    use terrane::mesh::SmoothConfig;
    for (name, m) in fixtures() {
        let plc = Plc::from_model(&m).unwrap();
        let mut rows = Vec::new();
        for backend in [MeshBackend::Native, MeshBackend::Pure] {
            let (mut mesh, rep) = {
                let _guard = serial();
                mesh_model(&m, &cfg(backend, Some(2.0), Some(0.02))).unwrap()
            };
            check_mesh(&plc, &mesh);
            let sm = smooth(&mut mesh, &SmoothConfig::default());
            check_mesh(&plc, &mesh);
            eprintln!(
                "{name:>18} {:>6}: {:>6} tets, dihedral {:6.2}–{:6.2}°, max radius-edge {:.3}, smart-smoothed min {:6.2}°",
                backend.name(),
                rep.tets,
                rep.quality.min_dihedral,
                rep.quality.max_dihedral,
                rep.quality.max_radius_edge,
                sm.min_dihedral_after
            );
            if let Some(p) = &rep.pure {
                eprintln!("{:>26} {p:?}", "");
            }
            rows.push(rep.quality.min_dihedral);
        }
        assert!(
            rows[1] >= rows[0] - DIHEDRAL_MARGIN_DEGREES,
            "{name}: pure {:.2}° vs TetGen {:.2}°",
            rows[1],
            rows[0]
        );
    }
}

/// Sliver removal (conform.rs step 7) on every fixture, in both builds:
/// no cell below the bound is left, without a cap, and with it off the
/// radius–edge refinement alone leaves slivers (so the step is needed).
#[test]
fn pure_sliver_removal_meets_its_bound_on_the_fixtures() {
    for (name, m) in fixtures() {
        let plc = Plc::from_model(&m).unwrap();
        plc.validate().unwrap();
        let mut rows = Vec::new();
        for bound in [None, Some(DEFAULT_MIN_DIHEDRAL)] {
            let pc = PureConfig {
                radius_edge: Some(2.0),
                max_volume: Some(0.02),
                min_dihedral: bound,
                ..PureConfig::default()
            };
            let (mesh, rep) = {
                let _guard = serial();
                mesh_pure(&plc, &pc).unwrap()
            };
            check_mesh(&plc, &mesh);
            let q = MeshQuality::of(&mesh);
            eprintln!(
                "{name:>18} bound {bound:?}: {:>6} tets, dihedral {:6.2}–{:6.2}°, ratio {:.3}, {} sliver rounds, {} points, {} splits, {} left{}",
                mesh.tets.len(),
                q.min_dihedral,
                q.max_dihedral,
                q.max_radius_edge,
                rep.sliver_rounds,
                rep.sliver_points,
                rep.sliver_splits,
                rep.slivers_left,
                if rep.sliver_capped { " (capped)" } else { "" }
            );
            assert!(!rep.capped, "{name}");
            assert!(q.max_radius_edge <= 2.0 * (1.0 + 1e-9), "{name}");
            rows.push((q.min_dihedral, rep));
        }
        assert!(
            rows[0].0 < DEFAULT_MIN_DIHEDRAL,
            "{name}: no sliver to remove"
        );
        let (min, rep) = &rows[1];
        assert!(
            !rep.sliver_capped && rep.slivers_left == 0,
            "{name}: {rep:?}"
        );
        assert!(*min >= DEFAULT_MIN_DIHEDRAL, "{name}: {min}");
    }
}

#[test]
fn meshes_are_saved_with_the_model_as_region_attributes() {
    use terrane::data::{Formation, FormationTable};
    use terrane::geom::Aabb;
    use terrane::mesh::MeshSet;
    use terrane::model_file::{decode, encode, ModelFile, NativeFormat};
    let (model, [lower, upper]) = stacked_boxes();
    let c = cfg(MeshBackend::Pure, Some(2.0), Some(0.05));
    let (mesh, _) = {
        let _guard = serial();
        mesh_model(&model, &c).unwrap()
    };
    let mut set = MeshSet::default();
    set.insert("fine", c, mesh.clone());
    let (coarse, _) = {
        let _guard = serial();
        mesh_model(&model, &cfg(MeshBackend::Pure, None, None)).unwrap()
    };
    set.insert("coarse", cfg(MeshBackend::Pure, None, None), coarse);
    assert_eq!(set.for_region(lower).count(), 2);
    assert_eq!(
        set.get("fine").unwrap().regions,
        vec![lower.index() as u32, upper.index() as u32]
    );
    // All 11 faces of the two boxes, the shared interface included.
    assert_eq!(set.get("fine").unwrap().faces.len(), 11);
    let bounds = Aabb {
        min: DVec3::ZERO,
        max: DVec3::new(1.0, 1.0, 2.0),
    };
    let mut formations = FormationTable::new();
    formations.insert(Formation::new("lower")).unwrap();
    formations.insert(Formation::new("upper")).unwrap();
    let mut file = ModelFile::new("boxes", bounds, formations, model.clone());
    for e in set.meshes.clone() {
        file.insert_mesh(&e.name, e.config, e.mesh).unwrap();
    }
    assert_eq!(file.meshes(), &set);
    for format in [NativeFormat::Json, NativeFormat::Binary] {
        let back = decode("boxes", &encode(&file, format).unwrap()).unwrap();
        assert_eq!(back.meshes(), file.meshes());
    }
    // A mesh of a region the model does not have is refused, both when it
    // is registered and when a (hand-edited) file carries it.
    let mut stray = mesh.clone();
    stray.tet_region[0] = 99;
    let e = file.clone().insert_mesh("stray", c, stray).unwrap_err();
    assert!(e.to_string().contains("region 99"), "{e}");
    let mut json: serde_json::Value =
        serde_json::from_slice(&encode(&file, NativeFormat::Json).unwrap()).unwrap();
    json["meshes"]["meshes"][0]["mesh"]["tet_region"][0] = 99.into();
    let e = decode("edited", &serde_json::to_vec(&json).unwrap()).unwrap_err();
    assert!(
        e.to_string().contains("meshes[0].mesh.tet_region[0]"),
        "{e}"
    );
    json["meshes"]["meshes"][0]["regions"][0] = 99.into();
    let e = decode("edited", &serde_json::to_vec(&json).unwrap()).unwrap_err();
    assert!(e.to_string().contains("meshes[0].regions"), "{e}");
}

/// Sampling step (m) of the demo model meshed here: coarse enough for the
/// pure mesher to finish in seconds (about 1 100 faces), fine enough to
/// have every kind of Voronoi artefact the clean-up handles (welded
/// points, needles, non-planar faces, cancelling pockets).
const DEMO_RESOLUTION: f64 = 8_000.0;

/// The built-in demo model as `terrane demo` built it before the
/// interpolated sites (issue 16).
fn demo_model(resolution: f64) -> Model {
    demo_reconstruction(resolution).into_model()
}

fn demo_reconstruction(resolution: f64) -> terrane::reconstruct::Reconstruction {
    use terrane::demo::cadomian;
    let data = cadomian::data(resolution);
    // The 2001 discretisation (observed sites only), on which these
    // meshing measures were made: the interpolated sites add a raw Voronoi
    // boundary at the default step whatever the resolution, which is the
    // remeshing operator's input (issue 17), not the mesher's.
    let mut cfg = cadomian::config(resolution);
    cfg.interpolation.enabled = false;
    let d = terrane::discretize::discretize(&data, &cfg).unwrap();
    terrane::reconstruct::reconstruct(
        &d.sites,
        &d.formations,
        &cadomian::extent().bounds,
        &terrane::reconstruct::Config::on(terrane::delaunay::Backend::Pure),
    )
    .unwrap()
}

/// Welding merges only the endpoints of short facet edges: two points of
/// different sheets that are merely close stay apart (merging them
/// pinched the smoothed demo model's faces into crossing, issue 9), a
/// short edge still collapses.
#[test]
fn weld_merges_short_edges_not_close_sheets() {
    // Any live region will do: the PLC only compares them.
    let r = terrane::topology::Topology::new().make_region();
    let tri = |polygon: Vec<u32>| Facet {
        polygon,
        face: None,
        front: r,
        back: RegionId::EXTERIOR,
    };
    let p = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
    // Two triangles whose apexes 2 and 5 are 1e-4 apart, no edge between.
    let mut plc = Plc {
        points: vec![
            p(0.0, 0.0, 0.0),
            p(1.0, 0.0, 0.0),
            p(0.5, 0.5, 0.0),
            p(0.0, 1.0, 1e-4),
            p(1.0, 1.0, 1e-4),
            p(0.5, 0.5, 1e-4),
        ],
        facets: vec![tri(vec![0, 1, 2]), tri(vec![4, 3, 5])],
        ..Plc::default()
    };
    let before = plc.clone();
    assert_eq!(plc.weld(1e-3), 0);
    assert_eq!(plc, before);
    // A short edge 2–6 in a quadrilateral collapses.
    plc.points.push(p(0.5 + 1e-4, 0.5, 0.0));
    plc.facets[0].polygon = vec![0, 1, 6, 2];
    assert_eq!(plc.weld(1e-3), 1);
    assert_eq!(plc.facets[0].polygon, vec![0, 1, 2]);
    assert_eq!(plc.points.len(), 6);
}

/// Sampling step (m) of the demo model of issue 9: at 1000 m the PLC of
/// the raw model had crossing facets (made by needle collapse) and so
/// had its smoothed model's (made by the weld pinching close sheets); at
/// 2000 m both PLCs validated already.
const ISSUE9_RESOLUTION: f64 = 1_000.0;

/// Issue 9: the raw demo model and the same model smoothed (30 sweeps,
/// as `terrane smooth --sweeps 30`) give PLCs that validate (before the
/// fix: intersecting facets made by needle collapse, resp. by the weld)
/// and stay within the documented volume bound of the model. The raw
/// PLC is meshed, boundary only, by every back end and checked like the
/// fixtures: before the weld tolerance was raised to the needle tolerance
/// and covered corners were cut, TetGen crashed on it (a needle 500 m
/// long at 0.02°; a triangle on a neighbour's corner) and the pure mesher
/// did not finish in 200 s even at 2000 m. The smoothed PLC is not
/// meshed here: TetGen 1.5 fails an assertion in its facet recovery
/// (`fillcavity`) on it, after 257 057 Steiner points on segments (its
/// fault faces are split into sheets 0.27 mm apart), and the pure mesher
/// takes over ten minutes. The native back end runs TetGen in a child
/// process, so the assertion comes back as `MeshError::Native` (asserted:
/// an error or a checked mesh, never the end of the test process).
#[test]
fn issue9_demo_raw_and_smoothed_plcs_validate() {
    use terrane::mesh::plc::{NEEDLE_TOLERANCE, WELD_TOLERANCE};
    use terrane::smooth::{smooth, SmoothConfig};
    let r = demo_reconstruction(ISSUE9_RESOLUTION);
    let (smoothed, _) = smooth(
        &r,
        &SmoothConfig {
            max_sweeps: 30,
            ..SmoothConfig::default()
        },
    )
    .unwrap();
    for (name, m) in [("raw", r.model()), ("smoothed", &smoothed)] {
        let t = std::time::Instant::now();
        let plc = Plc::from_model(m).unwrap();
        plc.validate()
            .unwrap_or_else(|e| panic!("{name} demo at {ISSUE9_RESOLUTION} m: {e}"));
        eprintln!(
            "{name}: PLC {} points, {} facets in {:.1} s",
            plc.points.len(),
            plc.facets.len(),
            t.elapsed().as_secs_f64()
        );
        let delta = (WELD_TOLERANCE + NEEDLE_TOLERANCE) * plc.diagonal();
        for s in &plc.seeds {
            let model_v = m.region_volume(s.region).unwrap();
            let plc_v = plc.region_volume(s.region);
            let bound = 2.0 * delta * plc_region_area(&plc, s.region);
            assert!(
                (plc_v - model_v).abs() <= bound,
                "{name} region {:?}: {plc_v} vs {model_v}",
                s.region
            );
        }
        if name != "raw" {
            // TetGen fails an assertion on this PLC; it runs in a child
            // process, so that is an error and this test lives on. Other
            // smoothings of it have kept TetGen busy for half an hour: the
            // time limit makes that an error too (TetGen meshes PLCs of
            // this size with no quality bound in seconds).
            #[cfg(all(feature = "native", not(feature = "pure-rust")))]
            match mesh_plc(
                &plc,
                &MeshConfig {
                    time_limit: Some(std::time::Duration::from_secs(120)),
                    ..cfg(MeshBackend::Native, None, None)
                },
            ) {
                Ok((mesh, _)) => check_mesh(&plc, &mesh),
                Err(MeshError::Native(msg)) => {
                    eprintln!("{name}: native: {msg}");
                    assert!(msg.contains("TetGen"), "{msg}");
                }
                Err(e) => panic!("{name}: native: {e}"),
            }
            continue;
        }
        for backend in demo_backends() {
            let t = std::time::Instant::now();
            let (mesh, _) = {
                let _guard = serial();
                mesh_plc(&plc, &cfg(backend, None, None))
                    .unwrap_or_else(|e| panic!("{name} on {}: {e}", backend.name()))
            };
            check_mesh(&plc, &mesh);
            eprintln!(
                "{name}: {} meshed ({} tets) in {:.1} s",
                backend.name(),
                mesh.tets.len(),
                t.elapsed().as_secs_f64()
            );
        }
    }
}

/// Area of the boundary of region `r` in the PLC.
fn plc_region_area(plc: &Plc, r: RegionId) -> f64 {
    (0..plc.facets.len())
        .filter(|&i| {
            let f = &plc.facets[i];
            !f.is_dangling() && (f.front == r || f.back == r)
        })
        .map(|i| plc.facet_normal(i).length() / 2.0)
        .sum()
}

/// The cleaned PLC of the demo model validates, and each region's volume
/// is within the documented bound of the model's: the clean-up moves the
/// boundary by at most `δ = (WELD_TOLERANCE + NEEDLE_TOLERANCE)·diagonal`,
/// so a region's volume changes by at most `δ·area` (asserted with a
/// factor 2 for the second-order terms).
#[test]
fn demo_model_plc_is_valid_and_close_to_the_model() {
    use terrane::mesh::plc::{NEEDLE_TOLERANCE, WELD_TOLERANCE};
    let m = demo_model(DEMO_RESOLUTION);
    let plc = Plc::from_model(&m).unwrap();
    plc.validate().unwrap();
    assert!(plc.seeds.len() >= 5, "{} regions", plc.seeds.len());
    let delta = (WELD_TOLERANCE + NEEDLE_TOLERANCE) * plc.diagonal();
    for s in &plc.seeds {
        let model_v = m.region_volume(s.region).unwrap();
        let plc_v = plc.region_volume(s.region);
        let area = plc_region_area(&plc, s.region);
        let bound = 2.0 * delta * area;
        eprintln!(
            "region {:?}: model {model_v:.6e} m³, PLC {plc_v:.6e} m³, |ΔV| {:.3e} m³ ({:.2e} relative), bound {bound:.3e} m³",
            s.region,
            (plc_v - model_v).abs(),
            (plc_v - model_v).abs() / model_v
        );
        assert!((plc_v - model_v).abs() <= bound, "region {:?}", s.region);
    }
}

fn demo_backends() -> Vec<MeshBackend> {
    let mut b = vec![MeshBackend::Pure];
    if terrane::NATIVE && !cfg!(feature = "pure-rust") {
        b.insert(0, MeshBackend::Native);
    }
    b
}

/// The pure mesher's quality refinement terminates on the demo model
/// (16 000 m) with the radius–edge bound 2 and the default sliver bound:
/// the mesh is checked like the fixtures (exact orientation, conformity,
/// region volumes to 1e-9 relative, shared interface nodes); refinement
/// ran, the small-feature rules of `mesh::conform` step 6 were needed
/// (the demo has input edges of centimetres), and the report's count of
/// cells left above the bound is exactly the output's.
#[test]
fn demo_model_pure_quality_refinement_terminates() {
    let m = demo_model(16_000.0);
    let plc = Plc::from_model(&m).unwrap();
    let q = 2.0;
    let t = std::time::Instant::now();
    let (mesh, rep) = {
        let _guard = serial();
        mesh_model(&m, &cfg(MeshBackend::Pure, Some(q), None)).unwrap()
    };
    check_mesh(&plc, &mesh);
    let p = rep.pure.clone().unwrap();
    eprintln!("{rep}\n{p:?}\n{:.1} s", t.elapsed().as_secs_f64());
    // Flat cells on facets were flipped away where a 3–2 flip exists;
    // the report counts those left, as the output has them.
    assert_eq!(
        terrane::mesh::conform::flat::count_facet_slivers(&mesh),
        rep.facet_slivers
    );
    assert_eq!(p.facet_slivers_left, rep.facet_slivers);
    assert!(p.refinement_rounds > 0 && p.volume_points > 0, "{p:?}");
    assert!(p.small_feature_rules, "{p:?}");
    let above = mesh
        .tets
        .iter()
        .filter(|t| terrane::mesh::quality::radius_edge(t.map(|v| mesh.points[v as usize])) > q)
        .count();
    assert_eq!(above, p.bad_cells_left);
    assert!(p.rejected_cells <= p.bad_cells_left);
    // Refinement improved the mesh: fewer cells above the bound than the
    // boundary-only conforming mesh has.
    let (plain, _) = {
        let _guard = serial();
        mesh_model(&m, &cfg(MeshBackend::Pure, None, None)).unwrap()
    };
    let plain_above = plain
        .tets
        .iter()
        .filter(|t| terrane::mesh::quality::radius_edge(t.map(|v| plain.points[v as usize])) > q)
        .count();
    assert!(
        (above as f64) < 0.9 * plain_above as f64,
        "{above} cells above the bound vs {plain_above} before refinement"
    );
    let text = rep.to_string();
    assert!(
        text.contains(&format!("{} tets still above the bounds", p.bad_cells_left)),
        "{text}"
    );
}

/// The issue's differential test on the demo model's regions: every
/// available back end, boundary only, and TetGen also with the
/// radius–edge bound 2, checked like the fixtures (positive tets,
/// conformity to every facet, region volumes equal to the PLC's to 1e-9,
/// shared interface nodes). The pure mesher's refinement to the bound 2
/// on the demo is `demo_model_pure_quality_refinement_terminates` (at
/// 16 000 m: it ends by the small-feature rules, about a minute).
#[test]
fn demo_model_meshes_on_every_back_end() {
    let m = demo_model(DEMO_RESOLUTION);
    for backend in demo_backends() {
        let qualities: &[Option<f64>] = if backend == MeshBackend::Native {
            &[None, Some(2.0)]
        } else {
            &[None]
        };
        for &quality in qualities {
            let t = std::time::Instant::now();
            let q = mesh_and_check("demo", &m, &cfg(backend, quality, None));
            eprintln!(
                "demo {:>6} quality {quality:?}: dihedral {:.2}–{:.2}°, max radius-edge {:.3}, {:.1} s",
                backend.name(),
                q.min_dihedral,
                q.max_dihedral,
                q.max_radius_edge,
                t.elapsed().as_secs_f64()
            );
        }
    }
}

/// Native and pure quality side by side on the demo model (boundary-only
/// meshes: Delaunay tetrahedralisations conforming to the PLC).
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
#[test]
fn demo_model_quality_side_by_side() {
    let m = demo_model(DEMO_RESOLUTION);
    let plc = Plc::from_model(&m).unwrap();
    let mut rows = Vec::new();
    for backend in [MeshBackend::Native, MeshBackend::Pure] {
        let (mesh, rep) = {
            let _guard = serial();
            mesh_model(&m, &cfg(backend, None, None)).unwrap()
        };
        check_mesh(&plc, &mesh);
        eprintln!(
            "demo {:>6}: {:>7} tets, {:>6} points, dihedral {:6.2}–{:6.2}°, max radius-edge {:.3}, {:.2} s",
            backend.name(),
            rep.tets,
            rep.points,
            rep.quality.min_dihedral,
            rep.quality.max_dihedral,
            rep.quality.max_radius_edge,
            rep.seconds
        );
        if let Some(p) = &rep.pure {
            eprintln!("{:>12} {p:?}", "");
        }
        rows.push(rep.quality.min_dihedral);
    }
    eprintln!(
        "demo min dihedral: pure {:.2}° vs TetGen {:.2}°",
        rows[1], rows[0]
    );
}
