//! End to end: `terrane sites` on a fixture project.

use std::path::PathBuf;
use std::process::Command;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/discretize")
        .join(name)
}

fn out_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("terrane-sites-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn sites_command_writes_csv_and_prints_the_report() {
    let dir = out_dir("ok");
    let out = dir.join("sites.csv");
    let run = Command::new(env!("CARGO_BIN_EXE_terrane"))
        .arg("sites")
        .arg(fixture("project.toml"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains("adjacency: 100.0%"), "{stdout}");
    assert!(stdout.contains("conflicts: 0"), "{stdout}");
    let mut r = csv::Reader::from_path(&out).unwrap();
    assert_eq!(
        r.headers().unwrap().iter().collect::<Vec<_>>(),
        ["x", "y", "z", "formation", "rule", "observation"]
    );
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert!(stdout.starts_with(&format!("{} sites written", rows.len())));
    let rules: std::collections::BTreeSet<&str> = rows.iter().map(|r| &r[4]).collect();
    // With the default interpolation, trace pairs without a dip are turned
    // to the field's gradient (oriented) and pairs fill the gaps; every
    // site, interpolated ones included, must agree with the analytic model.
    for want in ["drillhole", "oriented", "interpolated", "exterior"] {
        assert!(rules.contains(want), "{rules:?}");
    }
    for row in &rows {
        let (x, z): (f64, f64) = (row[0].parse().unwrap(), row[2].parse().unwrap());
        // The analytic model of the fixture: contacts z = 100 − 0.364 (x − 548000)
        // and 20 below it.
        let top = 100.0 - 0.364 * (x - 548_000.0);
        let expect = if z > top {
            "A"
        } else if z > top - 20.0 {
            "B"
        } else {
            "C"
        };
        match &row[4] {
            "exterior" => assert_eq!(&row[3], "exterior"),
            _ => assert_eq!(&row[3], expect, "{row:?}"),
        }
        assert!(!row[5].is_empty());
    }
    // Trace sites name their object, hole sites their interval line.
    assert!(rows
        .iter()
        .any(|r| r[5].contains("section.pl") && r[5].contains("top_c")));
    assert!(rows.iter().any(|r| r[5].contains("intervals.csv:3")));
    // Nothing but the output is left in the folder (the temporary file was renamed).
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(left.len(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_1_naming_file_line_and_field() {
    let dir = out_dir("bad");
    for (file, line, field) in [
        ("bad_step.toml", ":14", "`step`"),
        ("bad_k.toml", ":5", "`k`"),
    ] {
        let out = dir.join("sites.csv");
        let run = Command::new(env!("CARGO_BIN_EXE_terrane"))
            .arg("sites")
            .arg(fixture(file))
            .arg("-o")
            .arg(&out)
            .output()
            .unwrap();
        assert_eq!(run.status.code(), Some(1));
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(
            err.contains(file) && err.contains(line) && err.contains(field),
            "{err}"
        );
        assert!(!out.exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
