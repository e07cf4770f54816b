//! `terrane mesh` end to end on the layered box: every back end of the
//! build writes the VTU, the TSolid and the model with the mesh attached;
//! region volumes of the mesh equal the model's; bad flags exit 1.

#[path = "support/cli.rs"]
mod cli;
use cli::terrane_in as terrane;

mod export_fixtures;

use export_fixtures::{model_file, temp_dir};
use terrane::model_file::{load_model_dir, save_model_dir, NativeFormat};

fn backends() -> Vec<&'static str> {
    if terrane::NATIVE {
        vec!["native", "pure"]
    } else {
        vec!["pure"]
    }
}

#[test]
fn mesh_writes_vtu_tsolid_and_the_model_with_its_mesh() {
    let dir = temp_dir("cli-mesh");
    save_model_dir(&dir.join("run1"), &model_file(false), NativeFormat::Json).unwrap();
    for b in backends() {
        let out = format!("m-{b}");
        let o = terrane(
            &[
                "mesh",
                "run1",
                "--quality",
                "2",
                "--max-volume",
                "0.5",
                "--backend",
                b,
                "-o",
                &out,
            ],
            &dir,
        );
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{b}: {stdout}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(stdout.contains("minimum dihedral"), "{stdout}");
        assert!(stdout.contains("bandwidth"), "{stdout}");
        let out = dir.join(&out);
        // The model comes back with the mesh as an attribute of both regions.
        let f = load_model_dir(&out).unwrap();
        let e = f.meshes().get("mesh").expect("mesh registered");
        assert_eq!(e.regions.len(), 2, "{b}");
        let mesh = &e.mesh;
        for r in e
            .regions
            .iter()
            .map(|&r| f.model().topology().region_at(r as usize).unwrap())
        {
            let v = mesh.region_volume(r);
            assert!(
                (v - 16.0).abs() < 1e-9 * 16.0,
                "{b}: region {r:?} volume {v}"
            );
        }
        // Every tetrahedron is written, with its cell data.
        let vtu = std::fs::read(out.join("mesh.vtu")).unwrap();
        let text = String::from_utf8_lossy(&vtu);
        let cells = format!("NumberOfCells=\"{}\"", mesh.tets.len());
        assert!(text.contains(&cells), "{b}: {cells} missing");
        for a in ["\"region\"", "\"formation\"", "\"quality\""] {
            assert!(text.contains(a), "{b}: {a}");
        }
        let so = std::fs::read_to_string(out.join("mesh.so")).unwrap();
        assert!(so.starts_with("GOCAD TSolid"), "{b}");
        assert_eq!(
            so.lines().filter(|l| l.starts_with("TETRA ")).count(),
            mesh.tets.len(),
            "{b}"
        );
        let v = terrane(&["validate", out.to_str().unwrap()], &dir);
        assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--poly` writes the meshed PLC as TetGen `.poly` in model coordinates:
/// as many nodes and facets as the PLC, one region line per region, and
/// nothing when the model fails validation.
#[test]
fn mesh_writes_the_plc_as_tetgen_poly() {
    let dir = temp_dir("cli-mesh-poly");
    let file = model_file(false);
    save_model_dir(&dir.join("run1"), &file, NativeFormat::Json).unwrap();
    let o = terrane(
        &[
            "mesh",
            "run1",
            "--backend",
            "pure",
            "--poly",
            "run1.poly",
            "-o",
            "m",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let plc = terrane::mesh::Plc::from_model(file.model()).unwrap();
    let text = std::fs::read_to_string(dir.join("run1.poly")).unwrap();
    assert_eq!(text, terrane::mesh::poly::poly_text(&plc, true));
    let head: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(head[0], format!("{} 3 0 0", plc.points.len()));
    assert_eq!(
        head[plc.points.len() + 1],
        format!("{} 1", plc.facets.len())
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn mesh_rejects_bad_flags_with_one_line() {
    let dir = temp_dir("cli-mesh-bad");
    save_model_dir(&dir.join("run1"), &model_file(false), NativeFormat::Json).unwrap();
    for (args, needle) in [
        (
            vec!["mesh", "run1", "--backend", "magic"],
            "unknown mesher `magic`",
        ),
        (
            vec!["mesh", "run1", "--order", "random"],
            "unknown numbering `random`",
        ),
        (vec!["mesh", "missing"], "missing"),
        (
            vec!["mesh", "run1", "--time-limit=-1"],
            "--time-limit: -1 is not a number of seconds",
        ),
    ] {
        let o = terrane(&args, &dir);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(e.contains(needle), "{e}");
    }
    assert!(!dir.join("mesh").exists(), "nothing written on failure");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `terrane mesh MODEL --backend native --quality 1.4 -o m` in `dir`:
/// asserts it exits 0 and reports TetGen's mesh; its standard output.
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
fn tetgen_at_1_4(dir: &std::path::Path, model: &str) -> String {
    let o = terrane(
        &[
            "mesh",
            model,
            "--backend",
            "native",
            "--quality",
            "1.4",
            "-o",
            "m",
        ],
        dir,
    );
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(out.contains("native mesher:"), "{out}");
    out
}

/// The raw 2000 m demo model meshes with TetGen at the bound
/// 1.4: the command exits 0, reports that refinement stopped at the
/// Steiner cap (TetGen 1.5 need not end on the model's small input angles
/// without it) and writes the mesh. Before the PLC fixes of issue 9,
/// TetGen crashed inside the library here (segmentation fault in its
/// memory pools); TetGen still runs in a child process, so a crash could
/// never end `terrane` by a signal.
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
#[test]
fn the_raw_2000m_demo_meshes_at_quality_1_4_with_tetgen() {
    let dir = temp_dir("cli-mesh-crash");
    let o = terrane(
        &["demo", "--write-project", "proj", "--resolution", "2000"],
        &dir,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = terrane(&["build", "proj/project.toml", "-o", "raw", "-q"], &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = tetgen_at_1_4(&dir, "raw");
    assert!(
        out.contains("refinement stopped at the Steiner cap"),
        "{out}"
    );
    for f in ["mesh.vtu", "mesh.so", "model.bin"] {
        assert!(dir.join("m").join(f).is_file(), "{f}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The smoothed 4000 m demo (as `terrane demo` writes it) remeshed to
/// 1000 m edges meshes with TetGen at the bound 1.4 without
/// reaching the Steiner cap (issue 17): the remeshing makes no fold
/// (hinge under 10°), opens the smoothing's and removes the caps, which
/// kept TetGen's refinement from ending before (it stopped at the cap
/// with 328 147 tetrahedra still above the bound on a remeshed demo).
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
#[test]
fn the_remeshed_demo_meshes_at_quality_1_4_with_tetgen_without_the_cap() {
    remeshed_demo_meshes_uncapped(
        "cli-mesh-remeshed",
        &["--resolution", "4000", "--edge", "1000"],
    );
}

/// `terrane demo DEMO_ARGS` (which remeshes its boundary), then TetGen at
/// 1.4 on what it wrote (in a fresh directory `name`): asserts the mesh is
/// written and the Steiner cap is not reached.
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
fn remeshed_demo_meshes_uncapped(name: &str, demo_args: &[&str]) {
    let dir = temp_dir(name);
    let mut args = vec!["demo"];
    args.extend_from_slice(demo_args);
    args.extend(["-o", "d", "-q"]);
    let o = terrane(&args, &dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = tetgen_at_1_4(&dir, "d");
    assert!(!out.contains("Steiner cap"), "{out}");
    assert!(dir.join("m").join("mesh.vtu").is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 17's case: the demo as it ships (1000 m resolution, smoothed with
/// `keep_positive`, remeshed to 1000 m edges) meshes with TetGen at
/// `--quality 1.4` without reaching the Steiner cap. Before the smoothing
/// placed its saddle splits with every triangle positive and guarded
/// every move against folds, the smoothed demo had 2 028 folds, its
/// remesh kept 7 under 1° where fault Ft2 dies out, and TetGen stopped
/// at the cap with 328 535 tetrahedra above the bound; now it ends with
/// 215 842 (1.9 s in release).
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
#[test]
fn the_remeshed_smoothed_1000_m_demo_meshes_at_quality_1_4_without_the_cap() {
    remeshed_demo_meshes_uncapped("cli-mesh-remeshed-1000", &[]);
}

/// `terrane mesh --stratigraphic N` on the layered box with its column
/// (lower older than upper): the box top stands in for the missing top of
/// the upper layer, the floor for the base of the lower, so the harmonic
/// age is the closed form `2 − (z − z0)` through both layers; every cell's
/// `relative_age` in mesh.vtu is that at its centroid (read back from the
/// file's points and connectivity), the isochrons are written with their
/// ages, and bad values exit 1 with one line.
#[test]
fn mesh_stratigraphic_writes_relative_ages_and_isochrons() {
    use export_fixtures::{layered_box, ORIGIN};
    #[path = "support/vtk.rs"]
    mod vtk;
    let dir = temp_dir("cli-mesh-strat");
    let mut t = terrane::data::FormationTable::new();
    t.insert(terrane::data::Formation::new("lower").with_age(2))
        .unwrap();
    t.insert(terrane::data::Formation::new("upper").with_age(1))
        .unwrap();
    let bounds = terrane::geom::Aabb {
        min: ORIGIN,
        max: ORIGIN + glam::DVec3::new(4.0, 4.0, 2.0),
    };
    let file = terrane::model_file::ModelFile::new("column", bounds, t, layered_box(false).0);
    save_model_dir(&dir.join("run1"), &file, NativeFormat::Json).unwrap();
    for b in backends() {
        let out = format!("s-{b}");
        let o = terrane(
            &[
                "mesh",
                "run1",
                "--backend",
                b,
                "--max-volume",
                "0.05",
                "--stratigraphic",
                "3",
                "--snap",
                "0",
                "-o",
                &out,
            ],
            &dir,
        );
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{b}: {stdout}{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(stdout.contains("stratigraphic mesh"), "{stdout}");
        let (els, app) = vtk::parse_vtk(&dir.join(&out).join("mesh.vtu"));
        let points = vtk::f64s(vtk::block(&els, &app, "Points").0);
        let conn = vtk::i64s(vtk::block(&els, &app, "connectivity").0);
        let ages = vtk::f64s(vtk::block(&els, &app, "relative_age").0);
        assert_eq!(ages.len() * 4, conn.len(), "{b}");
        for (c, &a) in conn.chunks(4).zip(&ages) {
            let z = c.iter().map(|&v| points[3 * v as usize + 2]).sum::<f64>() / 4.0;
            let want = 2.0 - (z - ORIGIN.z);
            assert!(
                (a - want).abs() < 1e-9,
                "{b}: age {a} at z {z}, closed form {want}"
            );
        }
        let (els, app) = vtk::parse_vtk(&dir.join(&out).join("isochrons.vtp"));
        let mut levels = vtk::f64s(vtk::block(&els, &app, "relative_age").0);
        levels.sort_by(f64::total_cmp);
        levels.dedup();
        assert_eq!(levels, [0.25, 0.5, 0.75, 1.25, 1.5, 1.75], "{b}");
        let v = terrane(&["validate", &out], &dir);
        assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    }
    for (args, needle) in [
        (vec!["mesh", "run1", "--stratigraphic", "0"], "time lines"),
        (
            vec!["mesh", "run1", "--stratigraphic", "2", "--snap", "0.7"],
            "snap",
        ),
        (vec!["mesh", "run1", "--snap", "0.2"], "--stratigraphic"),
    ] {
        let o = terrane(&args, &dir);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_ne!(o.status.code(), Some(0), "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: {e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
