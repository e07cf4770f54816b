//! `terrane invert` end to end on the flat-contact project: the density of
//! Lower (prior 2700 ± 50 kg/m³) is the only parameter; the observed
//! anomaly is the model's gravity with Lower at 2760 plus nothing, so the
//! posterior must move toward 2760. Outputs are read back; bad input gets
//! one line and exit 1.

#[path = "support/cli.rs"]
mod cli;
use cli::{scratch, terrane};

use glam::DVec3;
use std::path::Path;
use std::process::Output;
use terrane::gravity::model::ModelGravity;
use terrane::{BuildOptions, Project};

fn project() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ensemble/project.toml")
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn user_error(o: &Output, needle: &str) {
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {e}");
    assert_eq!(e.lines().count(), 1, "one line: {e}");
    assert!(e.contains(needle), "`{needle}` missing from: {e}");
}

/// Stations above the box and the anomaly with Lower at `rho`.
fn observed(dir: &Path, rho: f64) -> std::path::PathBuf {
    let p = Project::open(&project()).unwrap();
    let m = p.build(&BuildOptions::default()).unwrap();
    let mut t = m.formations().clone();
    t.set_density(t.id("Lower").unwrap(), rho).unwrap();
    let st: Vec<DVec3> = (0..16)
        .map(|k| {
            DVec3::new(
                10.0 + 25.0 * (k % 4) as f64,
                10.0 + 25.0 * (k / 4) as f64,
                105.0,
            )
        })
        .collect();
    let gz = ModelGravity::new(m.topology(), &t, 2670.0, &st)
        .unwrap()
        .gz();
    let mut s = String::from("x,y,z,gz_obs\n");
    for (p, g) in st.iter().zip(gz) {
        s.push_str(&format!("{},{},{},{g}\n", p.x, p.y, p.z));
    }
    std::fs::create_dir_all(dir).unwrap();
    let path = dir.join("obs.csv");
    std::fs::write(&path, s).unwrap();
    path
}

#[test]
fn invert_writes_its_outputs_and_moves_the_density() {
    let dir = scratch("invert", "run");
    let obs = observed(&dir, 2760.0);
    let out = dir.join("inv");
    let (pr, ob, o) = (
        project().display().to_string(),
        obs.display().to_string(),
        out.display().to_string(),
    );
    let stdout = ok(&terrane(&[
        "invert",
        &pr,
        "--observed",
        &ob,
        "--sigma",
        "0.01",
        "--iterations",
        "300",
        "--burn-in",
        "100",
        "--thin",
        "5",
        "--chains",
        "2",
        "--seed",
        "4",
        "--cells",
        "2,2,10",
        "-o",
        &o,
        "-q",
    ]));
    assert!(stdout.is_empty(), "quiet: {stdout}");
    let params = std::fs::read_to_string(out.join("parameters.csv")).unwrap();
    let row: Vec<&str> = params.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[1], "density");
    let (mean, sd): (f64, f64) = (row[5].parse().unwrap(), row[6].parse().unwrap());
    assert!(
        (mean - 2760.0).abs() < 15.0 && sd < 15.0,
        "posterior {mean} ± {sd}"
    );
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert_eq!(trace.lines().count(), 1 + 2 * 300);
    let samples = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    assert_eq!(samples.lines().count(), 1 + 2 * 40);
    let gravity = std::fs::read_to_string(out.join("gravity.csv")).unwrap();
    assert_eq!(gravity.lines().count(), 17);
    for f in [
        "residual_start.png",
        "residual_map.png",
        "summary.txt",
        "posterior/probability.vti",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The MAP model is a valid saved model with the MAP density.
    ok(&terrane(&[
        "validate",
        &out.join("map").display().to_string(),
    ]));
    let map = terrane::Model::load(&out.join("map")).unwrap();
    let lower = map.formations().id("Lower").unwrap();
    let rho = map.formations().get(lower).unwrap().density.unwrap();
    assert!((rho - 2760.0).abs() < 20.0, "MAP density {rho}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_is_one_line_and_exit_1() {
    let dir = scratch("invert", "bad");
    let obs = observed(&dir, 2700.0);
    let pr = project().display().to_string();
    let ob = obs.display().to_string();
    let o = dir.join("inv").display().to_string();
    user_error(
        &terrane(&["invert", &pr, "--observed", &ob, "--sigma", "0", "-o", &o]),
        "sigma must be a positive",
    );
    user_error(
        &terrane(&[
            "invert",
            &pr,
            "--observed",
            &ob,
            "--sigma",
            "1",
            "--rules",
            "some",
            "-o",
            &o,
        ]),
        "--rules some",
    );
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "x,y,z\n1,2,3\n").unwrap();
    user_error(
        &terrane(&[
            "invert",
            &pr,
            "--observed",
            &bad.display().to_string(),
            "--sigma",
            "1",
            "-o",
            &o,
        ]),
        "bad.csv:1: missing column `gz_obs`",
    );
    user_error(
        &terrane(&[
            "invert",
            &pr,
            "--observed",
            &ob,
            "--sigma",
            "1",
            "--iterations",
            "100000000",
            "--chains",
            "8",
            "-o",
            &o,
        ]),
        "would run for days",
    );
    assert!(!dir.join("inv").exists(), "nothing written on refusal");
    let _ = std::fs::remove_dir_all(&dir);
}
