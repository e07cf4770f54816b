//! The TOML project reader and `terrane info`.

use std::path::Path;
use std::process::Command;
use terrane::data::{PointKind, Support, SurfaceKind, TraceKind, ValueError};
use terrane::io::project::{read_project, read_project_str};
use terrane::io::{ProjectError, ReadError};

fn data(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

#[test]
fn example_project_loads_every_source() {
    let p = read_project(&data("project.toml")).unwrap();
    assert_eq!(p.name, "Example basin");
    assert_eq!(p.crs.as_deref(), Some("EPSG:32722"));
    let d = &p.data;
    assert_eq!(d.formations.len(), 5);
    assert_eq!(d.sources.len(), 12);
    let c = d.counts();
    // GemPy 6; LoopStructural: two `val` horizons and one `interface` row.
    assert_eq!(c.points_contact, 6 + 3);
    assert_eq!(c.points_inside, 1 + 2);
    assert_eq!(c.points_fault, 1);
    assert_eq!(c.orientations, 2 + 1 + 3);
    assert_eq!(c.tangents, 1);
    assert_eq!((c.drill_holes, c.intervals), (2, 5));
    assert_eq!((c.contact_traces, c.fault_traces), (1, 1));
    assert_eq!(
        (c.interface_surfaces, c.fault_surfaces, c.topography),
        (2, 1, 1)
    );
    // Colours from hex and arrays; density.
    let sand = d
        .formations
        .get(d.formations.id("Sandstone").unwrap())
        .unwrap();
    assert_eq!(sand.color.0, [230, 180, 90]);
    assert_eq!(sand.density, Some(2350.0));
    // Per-source parameters and provenance.
    let trace = &d.traces[0];
    assert_eq!(trace.uncertainty, 5.0);
    assert_eq!(trace.support, Support::Map);
    assert!(matches!(trace.kind, TraceKind::Contact(_)));
    let src = trace.provenance.source.unwrap();
    assert_eq!(d.sources[src.0 as usize].step, Some(25.0));
    assert_eq!(trace.dips[0][1].unwrap().dip, 14.0);
    // The map trace was draped on the DEM (elevations ≈ 2..18 m, not 0).
    for p in trace.polylines.iter().flatten() {
        assert!(p.z > 1.0 && p.z < 20.0, "{p}");
    }
    // Object filtering: each TSurf went to its own interface.
    let names: Vec<&str> = d.surfaces.iter().map(|s| s.name.as_str()).collect();
    assert!(names.contains(&"top_shale") && names.contains(&"top_granite"));
    let topo = d
        .surfaces
        .iter()
        .find(|s| s.kind == SurfaceKind::Topography)
        .unwrap();
    // Decimated with 0.5 m tolerance: fewer triangles than the 241 of the grid.
    assert!(topo.mesh.triangles.len() < 241);
    let ext = d.extent.as_ref().unwrap();
    assert!(ext.contains(glam::DVec3::new(548500.0, 7820500.0, -100.0)));
    assert!(d
        .points
        .iter()
        .all(|p| p.provenance.source.is_some() && ext.contains(p.position)));
    assert!(d
        .points
        .iter()
        .any(|p| matches!(p.kind, PointKind::Inside(_))));
}

fn perr(text: &str) -> ProjectError {
    match read_project_str("p.toml", text, &data("")) {
        Err(ReadError::Project(e)) => e,
        other => panic!("{other:?}"),
    }
}

const F: &str = "[[formations]]\nname = \"A\"\n[[formations]]\nname = \"B\"\n";

#[test]
fn project_errors_name_line_and_key() {
    assert_eq!(
        perr("# nothing\n\n"),
        ProjectError::Empty {
            file: "p.toml".into()
        }
    );
    match perr("[project]\nname = \"x\"\nbogus = 1\n") {
        ProjectError::Toml {
            line: 3, message, ..
        } => assert!(message.contains("bogus"), "{message}"),
        e => panic!("{e}"),
    }
    match perr("[project\n") {
        ProjectError::Toml { line: 1, .. } => {}
        e => panic!("{e}"),
    }
    match perr(&format!("{F}[[formations]]\nname = \"A\"\n")) {
        ProjectError::Value {
            line: 6,
            field,
            source: ValueError::DuplicateFormation(_),
            ..
        } => {
            assert_eq!(field, "name")
        }
        e => panic!("{e}"),
    }
    match perr("[[formations]]\nname = \"A\"\ncolor = \"#12\"\n") {
        ProjectError::Invalid { line: 3, field, .. } => assert_eq!(field, "color"),
        e => panic!("{e}"),
    }
    match perr("[[formations]]\nname = \"A\"\ndensity = -3.0\n") {
        ProjectError::Value {
            line: 3,
            field,
            source: ValueError::BadDensity(_),
            ..
        } => {
            assert_eq!(field, "density")
        }
        e => panic!("{e}"),
    }
    let src = "[[sources]]\nformat = \"gocad\"\npath = \"horizons.ts\"\nrole = \"interface\"\n";
    match perr(&format!("{F}{src}above = \"A\"\nbelow = \"A\"\n")) {
        ProjectError::Value {
            line: 10,
            field,
            source: ValueError::SameFormationContact(n),
            ..
        } => {
            assert_eq!((field.as_str(), n.as_str()), ("below", "A"))
        }
        e => panic!("{e}"),
    }
    match perr(&format!("{F}{src}above = \"A\"\nbelow = \"C\"\n")) {
        ProjectError::Value {
            line: 10,
            field,
            source: ValueError::UnknownFormation { name, .. },
            ..
        } => {
            assert_eq!((field.as_str(), name.as_str()), ("below", "C"))
        }
        e => panic!("{e}"),
    }
    match perr(&format!("{F}{src}above = \"A\"\n")) {
        ProjectError::Missing { line: 5, field, .. } => assert_eq!(field, "below"),
        e => panic!("{e}"),
    }
    match perr(&format!("{F}[[sources]]\nformat = \"gempy\"\n")) {
        ProjectError::Missing { line: 5, field, .. } => assert_eq!(field, "path"),
        e => panic!("{e}"),
    }
    match perr(&format!(
        "{F}[[sources]]\nformat = \"shapefile\"\npath = \"x\"\n"
    )) {
        ProjectError::Toml {
            line: 6, message, ..
        } => assert!(message.contains("shapefile")),
        e => panic!("{e}"),
    }
    match perr(&format!(
        "{F}{src}above = \"A\"\nbelow = \"B\"\nuncertainty = -1.0\n"
    )) {
        ProjectError::Value {
            line: 11,
            field,
            source: ValueError::NotPositive(_),
            ..
        } => {
            assert_eq!(field, "uncertainty")
        }
        e => panic!("{e}"),
    }
    match perr("[extent]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, -1.0, 1.0]\n") {
        ProjectError::Invalid { line: 3, field, .. } => assert_eq!(field, "max"),
        e => panic!("{e}"),
    }
    match perr("[extent]\nmin = [0.0, 0.0, 0.0]\n") {
        ProjectError::Missing { field, .. } => assert_eq!(field, "max"),
        e => panic!("{e}"),
    }
    match perr(&format!(
        "{F}{src}above = \"A\"\nbelow = \"B\"\nobjects = [\"nope\"]\n"
    )) {
        ProjectError::Invalid { line: 5, field, .. } => assert_eq!(field, "objects"),
        e => panic!("{e}"),
    }
    // A PLine given a surface role.
    match perr(&format!("{F}[[sources]]\nformat = \"gocad\"\npath = \"traces.pl\"\nrole = \"interface\"\nabove = \"A\"\nbelow = \"B\"\n")) {
        ProjectError::Invalid { line: 8, field, .. } => assert_eq!(field, "role"),
        e => panic!("{e}"),
    }
    // A source file error comes back as that reader's error, naming the file.
    let e = read_project_str(
        "p.toml",
        &format!("{F}[[sources]]\nformat = \"gempy\"\npath = \"intervals.csv\"\n"),
        &data(""),
    )
    .unwrap_err();
    assert!(e.to_string().contains("intervals.csv"), "{e}");
    let missing = read_project_str(
        "p.toml",
        &format!("{F}[[sources]]\nformat = \"gempy\"\npath = \"nope.csv\"\n"),
        &data(""),
    )
    .unwrap_err();
    assert!(matches!(missing, ReadError::Io { .. }), "{missing}");
}

#[test]
fn explicit_extent_and_loop_horizon_errors() {
    let p = read_project_str(
        "p.toml",
        "[project]\ncrs = \"EPSG:2154\"\n[extent]\nmin = [0.0, 0.0, -10.0]\nmax = [5.0, 5.0, 0.0]\n",
        Path::new("."),
    )
    .unwrap();
    let e = p.data.extent.unwrap();
    assert_eq!(e.bounds.max.x, 5.0);
    assert_eq!(e.crs.as_deref(), Some("EPSG:2154"));
    match perr(&format!(
        "{F}[[sources]]\nformat = \"loopstructural\"\npath = \"loop.csv\"\nhorizons = {{ B = 1.0 }}\n"
    )) {
        ProjectError::Invalid { line: 8, field, message, .. } => {
            assert_eq!(field, "horizons");
            assert!(message.contains("oldest"), "{message}");
        }
        e => panic!("{e}"),
    }
}

#[test]
fn terrane_info_prints_summary() {
    let out = Command::new(env!("CARGO_BIN_EXE_terrane"))
        .args(["info", data("project.toml").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = String::from_utf8(out.stdout).unwrap();
    assert!(s.contains("project: Example basin"), "{s}");
    assert!(s.contains("EPSG:32722"));
    for name in ["Air", "Cover", "Sandstone", "Shale", "Granite"] {
        assert!(s.lines().any(|l| l.contains(name)), "{name} missing:\n{s}");
    }
    let count = |k: &str| -> usize {
        s.lines()
            .find(|l| l.starts_with(k))
            .and_then(|l| l.split_whitespace().last())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no `{k}` line in\n{s}"))
    };
    assert_eq!(count("drill holes"), 2);
    assert_eq!(count("intervals"), 5);
    assert_eq!(count("orientations"), 6);
    assert_eq!(count("fault surfaces"), 1);
}

#[test]
fn terrane_info_fails_on_bad_input() {
    let dir = std::env::temp_dir().join(format!("terrane-info-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[[formations]]\nname = \"A\"\n[[formations]]\nname = \"A\"\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_terrane"))
        .args(["info", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml:4") && err.contains("declared twice"),
        "{err}"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_terrane"))
        .args(["info", dir.join("missing.toml").to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    std::fs::remove_dir_all(&dir).ok();
}
