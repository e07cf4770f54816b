//! `terrane remesh` end to end on the layered box (planar faces at UTM
//! coordinates, with and without a fault): the remeshed model loads back,
//! validates, keeps every region's volume exactly and its face kinds, and
//! records the edit; bad flags exit 1.

#[path = "support/cli.rs"]
mod cli;
use cli::terrane_in as terrane;

mod export_fixtures;

use export_fixtures::{model_file, temp_dir};
use terrane::model_file::{load_model_dir, save_model_dir, NativeFormat};
use terrane::topology::FaceKind;

#[test]
fn remesh_writes_a_valid_model_with_the_same_regions_and_volumes() {
    let dir = temp_dir("cli-remesh");
    for fault in [false, true] {
        let input = model_file(fault);
        let name = format!("in-{fault}");
        save_model_dir(&dir.join(&name), &input, NativeFormat::Binary).unwrap();
        let mut backends = vec!["pure"];
        if terrane::NATIVE {
            backends.push("native");
        }
        for b in backends {
            let out = format!("out-{fault}-{b}");
            let o = terrane(
                &[
                    "remesh",
                    &name,
                    "--edge",
                    "0.5",
                    "--remesh-backend",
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
            assert!(stdout.contains("remeshing:"), "{stdout}");
            let back = load_model_dir(&dir.join(&out)).unwrap();
            let (m, was) = (back.model(), input.model());
            m.validate().unwrap();
            assert_eq!(back.edits(), ["remesh 0.5"]);
            for r in was.topology().regions() {
                let (v0, v1) = (was.region_volume(r).unwrap(), m.region_volume(r).unwrap());
                assert!(
                    (v0 - v1).abs() < 1e-9 * v0.abs().max(1.0),
                    "{b}: {r:?} {v0} -> {v1}"
                );
                assert_eq!(m.formation(r), was.formation(r));
            }
            let faults = |x: &terrane::topology::Model| {
                x.topology()
                    .faces()
                    .filter(|&f| *x.attributes().face_kind.get(f) == FaceKind::Fault)
                    .count()
            };
            assert_eq!(faults(m) > 0, fault, "{b}");
            assert!(dir.join(&out).join("boundary.vtu").is_file());
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn remesh_refuses_bad_flags() {
    let dir = temp_dir("cli-remesh-bad");
    save_model_dir(&dir.join("m"), &model_file(false), NativeFormat::Json).unwrap();
    for (args, says) in [
        (vec!["remesh", "m", "--edge=-1"], "--edge"),
        (
            vec!["remesh", "m", "--remesh-backend", "cgal"],
            "--remesh-backend",
        ),
        (vec!["remesh", "m", "--tolerance", "0"], "--tolerance"),
        (vec!["remesh", "nowhere", "--edge", "1"], "nowhere"),
    ] {
        let o = terrane(&args, &dir);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    assert!(!dir.join("remeshed").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
