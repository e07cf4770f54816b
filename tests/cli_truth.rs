//! `terrane demo --truth` end to end at the small resolution: exits 0 and
//! prints the table with its headings, every variant and its ratio.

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
