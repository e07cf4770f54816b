//! `terrane build`: a project to a model directory, then `validate` and
//! `export` on it; bad input exits 1 with a one-line message.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn terrane(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_terrane"))
        .args(args)
        .output()
        .expect("the terrane binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("terrane-cli-build-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn build_writes_a_valid_model_and_its_boundary() {
    let out = scratch("ok");
    let o = terrane(&[
        "build",
        &data("project.toml"),
        "-o",
        &out.display().to_string(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{}{}",
        stdout,
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("topology: valid"), "{stdout}");
    assert!(stdout.contains("Granite"), "{stdout}");
    assert!(out.join("model.json").is_file());
    // Appended raw binary after an XML header.
    let vtu = std::fs::read(out.join("boundary.vtu")).unwrap();
    let has = |w: &str| vtu.windows(w.len()).any(|x| x == w.as_bytes());
    assert!(has("UnstructuredGrid") && has("\"formation\""));
    // The saved model loads and validates on its own.
    let v = terrane(&["validate", &out.display().to_string()]);
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn build_rejects_bad_input_with_one_line() {
    let out = scratch("bad");
    let o = terrane(&[
        "build",
        "no/such/project.toml",
        "-o",
        &out.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("no/such/project.toml"), "{err}");
    assert!(!out.exists(), "nothing written for a failed build");
    let o = terrane(&[
        "build",
        &data("project.toml"),
        "--backend",
        "magic",
        "-o",
        &out.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown back end `magic`"));
}
