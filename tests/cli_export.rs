//! The `terrane` command end to end: `export` in every format, `validate`,
//! and the exit codes and one-line messages of user errors.

#[path = "support/cli.rs"]
mod cli;
use cli::terrane_in as terrane;

mod export_fixtures;

use export_fixtures::{model_file, temp_dir};
use std::process::Output;
use terrane::model_file::{save_model_dir, NativeFormat};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit 1 and exactly one line on stderr containing every `needle`.
fn user_error(o: &Output, needles: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(1), "stderr: {e}");
    assert_eq!(e.lines().count(), 1, "one line: {e}");
    for n in needles {
        assert!(e.contains(n), "`{n}` missing from: {e}");
    }
}

#[test]
fn export_writes_every_format() {
    let dir = temp_dir("cli-export");
    save_model_dir(&dir.join("run1"), &model_file(true), NativeFormat::Binary).unwrap();
    let cases: [(&str, &str, &[&str]); 11] = [
        ("vtu", "m.vtu", &["m.vtu"]),
        ("vtp", "m.vtp", &["m.vtp"]),
        (
            "vtm",
            "v/m.vtm",
            &[
                "v/m.vtm",
                "v/m/interfaces.vtp",
                "v/m/box.vtp",
                "v/m/dangling.vtp",
            ],
        ),
        ("pvd", "m.pvd", &["m.pvd", "m/box.vtp"]),
        ("vtk", "m.vtk", &["m.vtk"]),
        ("gocad", "m.ts", &["m.ts", "m_traces.pl"]),
        ("obj", "m.obj", &["m.obj", "m.mtl"]),
        ("vrml", "m.wrl", &["m.wrl"]),
        ("plg", "m.plg", &["m.plg"]),
        (
            "stl",
            "solids",
            &["solids/region1_lower.stl", "solids/region2_upper.stl"],
        ),
        ("native", "copy.json", &["copy.json"]),
    ];
    for (format, out, files) in cases {
        let o = terrane(&["export", "run1", "--format", format, "-o", out], &dir);
        assert!(o.status.success(), "{format}: {}", stderr(&o));
        let stdout = String::from_utf8_lossy(&o.stdout);
        for f in files {
            let p = dir.join(f);
            assert!(p.is_file(), "{format}: {f} missing; stdout: {stdout}");
            assert!(std::fs::metadata(&p).unwrap().len() > 0);
        }
        for f in files {
            assert!(stdout.contains(&format!("wrote {f}")), "{format}: {stdout}");
        }
    }
    // The exports parse: GOCAD with the crate's reader, the copy as a model.
    let ts = terrane::io::gocad::read_gocad(&dir.join("m.ts")).unwrap();
    assert_eq!(ts.len(), 4);
    let copy = terrane::model_file::load_model(&dir.join("copy.json")).unwrap();
    assert_eq!(copy, model_file(true));
    let vtu = std::fs::read(dir.join("m.vtu")).unwrap();
    let head = String::from_utf8_lossy(&vtu[..vtu.len().min(2000)]);
    assert!(
        head.contains("NumberOfPoints=\"16\" NumberOfCells=\"12\""),
        "{head}"
    );
    // Per-object GOCAD and --quiet.
    let o = terrane(
        &[
            "export",
            "run1/model.bin",
            "-f",
            "gocad",
            "--per-object",
            "-o",
            "ts",
            "-q",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.is_empty() && o.stderr.is_empty());
    // 4 TSurfs and the PLine of the interface's trace.
    assert_eq!(std::fs::read_dir(dir.join("ts")).unwrap().count(), 5);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn validate_prints_the_euler_summary_and_volumes() {
    let dir = temp_dir("cli-validate");
    save_model_dir(&dir.join("run1"), &model_file(true), NativeFormat::Json).unwrap();
    let o = terrane(&["validate", "run1"], &dir);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("valid (format version 2)"), "{out}");
    assert!(out.contains("V 16  E 24  F 12  H 0  C 2"), "{out}");
    assert!(out.contains("dangling faces 1"), "{out}");
    // A fault sheet floating in a region adds a shell: 1 + 1.
    assert!(out.contains("V - E + F - H - C = 2"), "{out}");
    let line = |name: &str| {
        out.lines()
            .find(|l| l.starts_with(name))
            .unwrap()
            .to_string()
    };
    assert!(line("lower").ends_with("16.000"), "{out}");
    assert!(line("total").ends_with("32.000"), "{out}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `-o out` without an extension for the grouped formats: the index gets
/// the format's (`out.vtm`, pieces in `out/`; it used to write the pieces
/// into `out/`, then fail with "Is a directory" and leave them behind),
/// and an index path that is a directory is refused with nothing written.
#[test]
fn grouped_exports_name_their_index_and_write_all_or_nothing() {
    let dir = temp_dir("cli-export-grouped");
    save_model_dir(&dir.join("run1"), &model_file(true), NativeFormat::Json).unwrap();
    for (format, index) in [("vtm", "out.vtm"), ("pvd", "col.pvd")] {
        let stem = index.split('.').next().unwrap();
        let o = terrane(&["export", "run1", "--format", format, "-o", stem], &dir);
        assert!(o.status.success(), "{format}: {}", stderr(&o));
        assert!(dir.join(index).is_file(), "{format}: {index} missing");
        assert!(dir.join(stem).join("box.vtp").is_file());
        let text = std::fs::read_to_string(dir.join(index)).unwrap();
        assert!(text.contains(&format!("{stem}/box.vtp")), "{text}");
    }
    std::fs::create_dir_all(dir.join("taken.vtm")).unwrap();
    let o = terrane(
        &["export", "run1", "--format", "vtm", "-o", "taken.vtm"],
        &dir,
    );
    user_error(&o, &["taken.vtm", "is a directory"]);
    assert!(!dir.join("taken").exists(), "pieces were left behind");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn user_errors_exit_1_with_one_line() {
    let dir = temp_dir("cli-errors");
    // A path that does not exist.
    let o = terrane(&["validate", "no/such/model.json"], &dir);
    user_error(&o, &["no/such/model.json", "cannot read"]);
    // A directory without a model.
    std::fs::create_dir_all(dir.join("empty")).unwrap();
    let o = terrane(&["export", "empty", "--format", "vtu"], &dir);
    user_error(&o, &["empty", "model.json"]);
    // A bad format name: named, with the list of known ones.
    save_model_dir(&dir.join("run1"), &model_file(false), NativeFormat::Json).unwrap();
    let o = terrane(&["export", "run1", "--format", "dxf", "-o", "x.dxf"], &dir);
    user_error(&o, &["`dxf`", "vtu, vtp, vtm"]);
    assert!(!dir.join("x.dxf").exists());
    // A malformed model file: file, line and column.
    let text = std::fs::read_to_string(dir.join("run1/model.json")).unwrap();
    std::fs::write(dir.join("bad.json"), &text[..text.len() / 3]).unwrap();
    let o = terrane(&["validate", "bad.json"], &dir);
    user_error(&o, &["bad.json:", "invalid model file"]);
    let e = stderr(&o);
    let rest = e.split("bad.json:").nth(1).unwrap();
    assert!(
        rest.split(':').next().unwrap().parse::<usize>().unwrap() > 1,
        "{e}"
    );
    // A file that is not a model at all.
    std::fs::write(dir.join("notes.txt"), "hello").unwrap();
    let o = terrane(&["export", "notes.txt", "--format", "obj"], &dir);
    user_error(&o, &["notes.txt", "not a terrane model file"]);
    // A broken topology is named.
    let broken = export_fixtures::with_model(&model_file(false), |m| {
        let r = m.topology().regions().nth(1).unwrap();
        m.set_formation(r, Some(terrane::data::FormationId(7)))
            .unwrap();
    });
    let json = terrane::model_file::encode(&broken, NativeFormat::Json).unwrap();
    std::fs::write(dir.join("xref.json"), json).unwrap();
    let o = terrane(&["validate", "xref.json"], &dir);
    user_error(&o, &["xref.json", "region_formation[1]"]);
    // Usage errors: an unknown subcommand, a missing argument.
    let o = terrane(&["frobnicate"], &dir);
    user_error(&o, &["frobnicate"]);
    let o = terrane(&["export", "run1"], &dir);
    user_error(&o, &["--format"]);
    let o = terrane(&["export", "run1", "-f", "vtu", "--threads", "0"], &dir);
    user_error(&o, &["--threads"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn help_has_examples_and_exits_0() {
    let dir = temp_dir("cli-help");
    for args in [
        &["--help"][..],
        &["export", "--help"],
        &["validate", "--help"],
    ] {
        let o = terrane(args, &dir);
        assert_eq!(o.status.code(), Some(0));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains("Examples:"), "{args:?}: {out}");
    }
    let o = terrane(&["--version"], &dir);
    assert_eq!(o.status.code(), Some(0));
    std::fs::remove_dir_all(&dir).unwrap();
}
