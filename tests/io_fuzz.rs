//! Bounded fuzzing of every text reader: arbitrary bytes, and fixtures with
//! random byte edits and truncations, must give `Ok` or a typed error,
//! never a panic. The case counts keep the whole file to a few seconds so
//! CI runs it on every build; raise `TERRANE_FUZZ_CASES` to fuzz longer.

use proptest::prelude::*;
use std::path::Path;
use terrane::data::{Formation, FormationKind, FormationTable};
use terrane::io::loopstructural::LoopConfig;

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data")
            .join(name),
    )
    .unwrap()
}

fn table() -> FormationTable {
    let mut t = FormationTable::new();
    t.insert(Formation::new("Air").with_kind(FormationKind::Exterior))
        .unwrap();
    for (i, n) in ["Cover", "Sandstone", "Shale", "Granite"]
        .iter()
        .enumerate()
    {
        t.insert(Formation::new(*n).with_age(i as i64 + 1)).unwrap();
    }
    t
}

fn cases(default: u32) -> u32 {
    std::env::var("TERRANE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Random bytes, or a fixture with up to 8 byte edits and a random cut.
fn input(seed: &'static str) -> impl Strategy<Value = String> {
    let base = fixture(seed);
    let len = base.len();
    let random = proptest::collection::vec(any::<u8>(), 0..400);
    let edited = (
        proptest::collection::vec((0..len, any::<u8>()), 0..8),
        0..=len,
    )
        .prop_map(move |(edits, cut)| {
            let mut b = base.clone();
            for (i, v) in edits {
                // Printable bytes and separators are what break parsers in
                // interesting ways; raw bytes are covered by `random`.
                b[i] = b" ,;\n-.e0123456789nNaA#{}:"[v as usize % 25];
            }
            b.truncate(cut.max(1));
            b
        });
    prop_oneof![random, edited].prop_map(|b| String::from_utf8_lossy(&b).into_owned())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(200), ..ProptestConfig::default() })]

    #[test]
    fn gempy_never_panics(a in input("gempy_points.csv"), b in input("gempy_orientations.csv")) {
        let t = table();
        let _ = terrane::io::gempy::read_gempy_str("f.csv", &a, &t);
        let _ = terrane::io::gempy::read_gempy_str("f.csv", &b, &t);
    }

    #[test]
    fn loopstructural_never_panics(a in input("loop.csv")) {
        let t = table();
        let cfg = LoopConfig {
            feature: Some("strati".into()),
            horizons: vec![(t.id("Sandstone").unwrap(), 100.0), (t.id("Shale").unwrap(), 0.0)],
            faults: vec!["F1".into()],
            interfaces: vec![(1, t.id("Shale").unwrap())],
            increasing_up: true,
        };
        let _ = terrane::io::loopstructural::read_loopstructural_str("f.csv", &a, &t, &cfg);
    }

    #[test]
    fn drillholes_never_panic(c in input("collars.csv"), s in input("surveys.csv"), i in input("intervals.csv")) {
        let t = table();
        if let Ok(d) = terrane::io::drillhole::read_drillholes_str(("c", &c), Some(("s", &s)), ("i", &i), &t) {
            for h in &d.drill_holes {
                let _ = h.contacts();
            }
        }
    }

    #[test]
    fn gocad_never_panics(a in input("horizons.ts"), b in input("traces.pl")) {
        let _ = terrane::io::gocad::read_gocad_str("f.ts", &a);
        let _ = terrane::io::gocad::read_gocad_str("f.pl", &b);
    }

    #[test]
    fn obj_never_panics(a in input("fault.obj")) {
        let _ = terrane::io::obj::read_obj_str("f.obj", &a);
    }

    #[test]
    fn asc_never_panics(a in input("dem.asc")) {
        if let Ok(g) = terrane::io::asc::read_asc_str("f.asc", &a) {
            let _ = g.triangulate();
        }
    }
}

proptest! {
    // Each project case may read and decimate the fixture DEM: fewer cases.
    #![proptest_config(ProptestConfig { cases: cases(60), ..ProptestConfig::default() })]

    #[test]
    fn project_never_panics(a in input("project.toml")) {
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
        let _ = terrane::io::project::read_project_str("p.toml", &a, &base);
    }
}
