//! `terrane op`: every operator through the command on the `tests/data`
//! project's model, outputs read back, bad input refused on one line.

#[path = "support/cli.rs"]
mod cli;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use cli::terrane;
use terrane::model_file::load_model_dir;

fn data(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(p)
        .display()
        .to_string()
}

/// The project's model, built once for the file.
fn model() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = cli::scratch("ops", "model");
        let out = terrane(&[
            "-q",
            "build",
            &data("project.toml"),
            "-o",
            &dir.display().to_string(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        dir
    })
}

fn run_ok(args: &[&str]) -> String {
    let out = terrane(args);
    assert!(
        out.status.success(),
        "terrane {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn run_err(args: &[&str]) -> String {
    let out = terrane(args);
    assert_eq!(out.status.code(), Some(1), "terrane {args:?}");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    err
}

#[test]
fn insert_then_faults_then_switching_the_fault_off_and_on() {
    let m = model().display().to_string();
    let ins = cli::scratch("ops", "insert");
    let ins_s = ins.display().to_string();
    let out = run_ok(&[
        "op",
        "insert",
        &m,
        &data("ops/fault.ts"),
        "--kind",
        "fault",
        "-o",
        &ins_s,
    ]);
    assert!(out.contains("Euler-Poincare holds"), "{out}");
    assert!(out.contains("split"), "{out}");
    let file = load_model_dir(&ins).unwrap();
    assert_eq!(file.edits().len(), 1);
    let base = load_model_dir(model()).unwrap();
    assert!(file.model().topology().num_regions() > base.model().topology().num_regions());
    // The fault tree names it, crossing the project's own F1.
    let tree = run_ok(&["op", "faults", &ins_s]);
    assert!(tree.contains("Fnew"), "{tree}");
    assert!(tree.contains("crosses"), "{tree}");
    // Off and on again: the same model.
    let off = cli::scratch("ops", "off");
    let on = cli::scratch("ops", "on");
    let out = run_ok(&[
        "op",
        "deactivate",
        &ins_s,
        "--fault",
        "Fnew",
        "-o",
        &off.display().to_string(),
    ]);
    assert!(out.contains("active -> inactive"), "{out}");
    run_ok(&[
        "op",
        "activate",
        &off.display().to_string(),
        "--fault",
        "Fnew",
        "-o",
        &on.display().to_string(),
    ]);
    let back = load_model_dir(&on).unwrap();
    assert!(back.model() == file.model());
    assert_eq!(back.edits().len(), 3);
    // An edited model is not smoothed from its sites.
    let err = run_err(&[
        "smooth",
        &ins_s,
        "-o",
        &cli::scratch("ops", "smooth").display().to_string(),
    ]);
    assert!(err.contains("edited"), "{err}");
    for d in [ins, off, on] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn merge_aggregate_and_extract() {
    let m = model().display().to_string();
    // Different formations: refused without --force.
    let err = run_err(&[
        "op",
        "merge",
        &m,
        "--regions",
        "1,2",
        "-o",
        "/nonexistent/x",
    ]);
    assert!(err.contains("different formations"), "{err}");
    let agg = cli::scratch("ops", "aggregate");
    let out = run_ok(&[
        "op",
        "aggregate",
        &m,
        "--min-volume",
        "1e6",
        "-o",
        &agg.display().to_string(),
    ]);
    assert!(out.contains("changed formation"), "{out}");
    let file = load_model_dir(&agg).unwrap();
    let fm = file.model();
    for r in fm.topology().regions().skip(1) {
        assert!(fm.region_volume(r).unwrap() >= 1e6, "region {r:?}");
    }
    // Extract a contact as TSurf (+ boundary PLine) and read it back.
    let ts = cli::scratch("ops", "extract").with_extension("ts");
    let out = run_ok(&[
        "op",
        "extract",
        &m,
        "--formations",
        "Sandstone,Shale",
        "-o",
        &ts.display().to_string(),
    ]);
    assert!(out.contains("triangles"), "{out}");
    let objs = terrane::io::gocad::read_gocad(&ts).unwrap();
    let area = objs[0].surface().area();
    let base = load_model_dir(model()).unwrap();
    let t = base.formations();
    let sel = terrane::ops::extract::Selection::Formations(
        t.id("Sandstone").unwrap(),
        t.id("Shale").unwrap(),
    );
    let want = terrane::ops::extract::extract(base.model(), &sel)
        .unwrap()
        .surface
        .area();
    assert!((area - want).abs() < 1e-6 * want, "{area} vs {want}");
    assert!(ts.with_extension("boundary.pl").is_file());
    let layer = run_ok(&["op", "layer", &m, "--formations", "Shale..Sandstone"]);
    assert!(layer.contains("regions"), "{layer}");
    let _ = std::fs::remove_dir_all(agg);
    let _ = std::fs::remove_file(&ts);
    let _ = std::fs::remove_file(ts.with_extension("boundary.pl"));
}

#[test]
fn bad_input_is_refused_on_one_line_and_writes_nothing() {
    let m = model().display().to_string();
    let out = cli::scratch("ops", "bad");
    let o = out.display().to_string();
    for (args, want) in [
        (
            vec!["op", "deactivate", &m, "--fault", "Nope", "-o", &o],
            "no fault named",
        ),
        (
            vec!["op", "merge", &m, "--regions", "1", "-o", &o],
            "two region numbers",
        ),
        (
            vec!["op", "merge", &m, "--regions", "1,99", "-o", &o],
            "region 99",
        ),
        (
            vec!["op", "insert", &m, "missing.ts", "-o", &o],
            "missing.ts",
        ),
        (
            vec![
                "op",
                "insert",
                &m,
                &data("ops/fault.ts"),
                "--kind",
                "dyke",
                "-o",
                &o,
            ],
            "--kind",
        ),
        (vec!["op", "extract", &m, "-o", &o], "give one of"),
        (
            vec!["op", "aggregate", &m, "--min-volume=-1", "-o", &o],
            "thresholds",
        ),
    ] {
        let err = run_err(&args);
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote {o}");
    }
}
