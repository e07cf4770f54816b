//! `terrane demo --truth` end to end at the small resolution: exits 0 and
//! prints the table with its headings, every variant and its ratio; and
//! the demo's remeshing flags.

use std::process::Command;

#[test]
fn demo_truth_prints_the_table_of_every_variant() {
    let o = Command::new(env!("CARGO_BIN_EXE_terrane"))
        .args(["demo", "--truth", "--resolution", "4000", "--sweeps", "5"])
        .current_dir(std::env::temp_dir())
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for h in [
        "variant",
        "misclass %",
        "contact med m",
        "spurious",
        "V-E+F-C",
        "LOSO miscl %",
        "LOSO worst p90 m",
        "raw Voronoi",
        "raw + smoothed",
        "ratio raw + smoothed / raw Voronoi",
        "interpolated",
        "interpolated + smoothed",
        "ratio interpolated / raw Voronoi",
        "Saint-Malo migmatites",
    ] {
        assert!(out.contains(h), "no {h:?} in\n{out}");
    }
}

#[test]
fn demo_truth_refuses_no_smooth() {
    let o = Command::new(env!("CARGO_BIN_EXE_terrane"))
        .args(["demo", "--truth", "--no-smooth"])
        .output()
        .unwrap();
    assert!(!o.status.success());
}

/// `terrane demo` prints its remeshing (on by default, edges from the
/// resolution: 4000 m capped at a fortieth of the box diagonal), takes
/// `--edge` and `--no-remesh`, and refuses an edge that is no length
/// (exit 1, the flag named, no output directory) or both flags at once.
#[test]
fn demo_remeshes_by_default_and_refuses_bad_edges() {
    let dir = std::env::temp_dir().join(format!("terrane-demo-edge-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_terrane"))
            .arg("demo")
            .args(args)
            .current_dir(&dir)
            .output()
            .unwrap()
    };
    let o = run(&["--resolution", "4000", "--sweeps", "5", "-o", "a"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("remeshed to 1179 m edges"), "{out}");
    let o = run(&[
        "--resolution",
        "4000",
        "--sweeps",
        "5",
        "--no-remesh",
        "-o",
        "b",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}");
    assert!(!out.contains("remeshed"), "{out}");
    for bad in ["0", "-5", "NaN"] {
        let o = run(&[&format!("--edge={bad}"), "-o", "c"]);
        assert_eq!(o.status.code(), Some(1), "--edge {bad}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("--edge"), "{err}");
        assert!(!dir.join("c").exists());
    }
    let o = run(&["--edge", "500", "--no-remesh", "-o", "c"]);
    assert!(!o.status.success());
    std::fs::remove_dir_all(&dir).unwrap();
}
