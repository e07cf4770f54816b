//! The built-in Cadomian demo data set: determinism, discretisation, the
//! project folder round trip, faults, and agreement of the sites with the
//! analytic geology they were drawn from.

#[path = "support/cli.rs"]
mod cli;

use glam::{DVec2, DVec3};
use std::path::PathBuf;

use terrane::data::{FormationKind, GeoData, Provenance, Support, SurfaceKind, TraceKind};
use terrane::demo::cadomian::{self, DemoError, Geology, SMALL_RESOLUTION};
use terrane::discretize::{discretize, Config, Rule, Side};

fn scratch(name: &str) -> PathBuf {
    cli::scratch("demo", name)
}

/// Clears the file of every provenance: readers name data files by the
/// path they opened (the project folder joined), the generator by the
/// project-relative path. Lines, objects and sources must still agree.
fn strip_files(d: &mut GeoData) {
    let clear = |p: &mut Provenance| p.file.clear();
    d.points.iter_mut().for_each(|x| clear(&mut x.provenance));
    d.orientations
        .iter_mut()
        .for_each(|x| clear(&mut x.provenance));
    d.tangents.iter_mut().for_each(|x| clear(&mut x.provenance));
    for h in &mut d.drill_holes {
        clear(&mut h.provenance);
        h.intervals
            .iter_mut()
            .for_each(|x| clear(&mut x.provenance));
    }
    d.traces.iter_mut().for_each(|x| clear(&mut x.provenance));
    d.surfaces.iter_mut().for_each(|x| clear(&mut x.provenance));
}

#[test]
fn the_data_set_is_deterministic_and_complete() {
    let a = cadomian::data(SMALL_RESOLUTION);
    assert_eq!(a, cadomian::data(SMALL_RESOLUTION));
    let c = a.counts();
    assert_eq!(c.drill_holes, 2);
    assert!(
        a.drill_holes.iter().all(|h| h.intervals.len() >= 2),
        "each hole crosses a contact"
    );
    assert_eq!(c.fault_surfaces, 2);
    assert_eq!(c.fault_traces, 2);
    assert_eq!(c.topography, 1);
    assert!(c.orientations >= 12, "{} orientations", c.orientations);
    // Five rock units with densities, plus air and the fault colour.
    let order = a.formations.stratigraphic_order();
    assert_eq!(order.len(), 5);
    for id in &order {
        let d = a.formations.get(*id).unwrap().density.unwrap();
        assert!((2_500.0..3_000.0).contains(&d));
    }
    assert!(a.formations.exterior().is_some());
    // Nine radial sections, and the map.
    let mut sections: Vec<(DVec2, DVec2)> = a
        .traces
        .iter()
        .filter_map(|t| match t.support {
            Support::Section { start, end } => Some((start, end)),
            Support::Map => None,
        })
        .collect();
    sections.dedup();
    assert_eq!(sections.len(), 9);
    let centre = DVec2::new(370_000.0, 5_370_000.0);
    for (s, e) in &sections {
        // Radial: both ends on one line through the arc's centre.
        let (u, v) = (*s - centre, *e - centre);
        assert!((u.perp_dot(v) / (u.length() * v.length())).abs() < 1e-5);
    }
    let map_contacts = a
        .traces
        .iter()
        .filter(|t| t.support == Support::Map && matches!(t.kind, TraceKind::Contact(_)))
        .count();
    assert_eq!(
        map_contacts, 4,
        "three band contacts and the granite outcrop"
    );
    // A few uncertain contacts at depth, and dips on the precise ones.
    let uncertain = a.traces.iter().filter(|t| t.uncertainty > 0.0).count();
    assert!(
        (2..=12).contains(&uncertain),
        "{uncertain} uncertain traces"
    );
    assert!(a
        .traces
        .iter()
        .any(|t| t.dips.iter().flatten().any(|d| d.is_some())));
    // UTM-like coordinates.
    let b = a.extent.as_ref().unwrap().bounds;
    assert!(b.min.x >= 300_000.0 && b.min.y >= 5_000_000.0);
    for p in a.positions() {
        assert!(
            a.extent.as_ref().unwrap().contains(p),
            "{p} outside the box"
        );
    }
}

#[test]
fn it_discretises_to_a_sensible_number_of_sites() {
    let small = cadomian::data(SMALL_RESOLUTION);
    let d = discretize(&small, &cadomian::config(SMALL_RESOLUTION)).unwrap();
    let n_small = d.sites.len();
    assert!(
        (300..3_000).contains(&n_small),
        "{n_small} sites at the small resolution"
    );
    let full = cadomian::data(cadomian::DEFAULT_RESOLUTION);
    let d = discretize(&full, &cadomian::config(cadomian::DEFAULT_RESOLUTION)).unwrap();
    let n = d.sites.len();
    assert!(
        (2_000..12_000).contains(&n),
        "{n} sites at the default resolution"
    );
    // Every rule that the data calls for made sites.
    for rule in [
        Rule::DrillHole,
        Rule::Trace,
        Rule::Oriented,
        Rule::Map,
        Rule::Fault,
        Rule::Exterior,
    ] {
        assert!(d.sites.iter().any(|s| s.rule == rule), "no {rule} site");
    }
    // The default configuration works too.
    discretize(&small, &Config::default()).unwrap();
    eprintln!(
        "{n_small} / {n} sites; report:\n{}",
        d.report.display_with(&d.formations, &d.sites)
    );
}

#[test]
fn the_project_folder_reads_back_to_the_same_data_and_sites() {
    let dir = scratch("roundtrip");
    let toml = cadomian::write_project(&dir, SMALL_RESOLUTION).unwrap();
    assert_eq!(toml, dir.join("project.toml"));
    let p = terrane::io::read_project(&toml).unwrap();
    let mut expected = cadomian::data(SMALL_RESOLUTION);
    assert_eq!(p.data.formations, expected.formations);
    assert_eq!(p.data.counts(), expected.counts());
    assert_eq!(p.data.extent, expected.extent);
    assert_eq!(p.data.sources, expected.sources);
    let mut got = p.data.clone();
    strip_files(&mut got);
    strip_files(&mut expected);
    assert_eq!(got.traces, expected.traces);
    assert_eq!(got.surfaces, expected.surfaces);
    assert_eq!(got.drill_holes, expected.drill_holes);
    assert_eq!(got.orientations, expected.orientations);
    assert_eq!(got, expected);
    // Same sites, in the same order, from the project's own [discretize].
    let cfg = Config::from_options(&p.discretize);
    assert_eq!(cfg, cadomian::config(SMALL_RESOLUTION));
    let a = discretize(&p.data, &cfg).unwrap();
    let b = discretize(&cadomian::data(SMALL_RESOLUTION), &cfg).unwrap();
    assert_eq!(a.sites.len(), b.sites.len());
    for (x, y) in a.sites.iter().zip(&b.sites) {
        assert_eq!(
            (x.position, x.formation, x.rule, x.side),
            (y.position, y.formation, y.rule, y.side)
        );
    }
    // Writing again gives the same bytes.
    let again = scratch("roundtrip-again");
    cadomian::write_project(&again, SMALL_RESOLUTION).unwrap();
    for rel in [
        "project.toml",
        "dem.asc",
        "map/contacts.pl",
        "sections/section_5.pl",
        "faults.ts",
        "drillholes/intervals.csv",
        "orientations.csv",
    ] {
        assert_eq!(
            std::fs::read(dir.join(rel)).unwrap(),
            std::fs::read(again.join(rel)).unwrap(),
            "{rel}"
        );
    }
    // No temporary file is left behind.
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::remove_dir_all(&again).unwrap();
}

/// Signed distance in map view from the vertical plane of a radial fault.
fn fault_side(p: DVec3, theta_deg: f64) -> f64 {
    let c = DVec2::new(370_000.0, 5_370_000.0);
    let t = theta_deg.to_radians();
    let u = DVec2::new(t.cos(), t.sin());
    u.perp_dot(p.truncate() - c)
}

#[test]
fn both_faults_have_undetermined_sites_on_both_sides() {
    let data = cadomian::data(SMALL_RESOLUTION);
    let d = discretize(&data, &cadomian::config(SMALL_RESOLUTION)).unwrap();
    let und = d
        .formations
        .iter()
        .find(|(_, f)| f.kind == FormationKind::Undetermined)
        .map(|(id, _)| id)
        .unwrap();
    assert_eq!(d.formations.get(und).unwrap().name, cadomian::FAULT_ZONE);
    for (name, theta, deepest) in [("F1", 80.0, -5_000.0), ("F2", 108.0, -3_100.0)] {
        let sites: Vec<_> = d
            .sites
            .iter()
            .filter(|s| s.rule == Rule::Fault && s.observation.object.as_deref() == Some(name))
            .collect();
        assert!(sites.len() >= 8, "{name}: {} sites", sites.len());
        assert!(sites.iter().all(|s| s.formation == und));
        let plus = sites.iter().filter(|s| s.side == Some(Side::Plus));
        let minus = sites.iter().filter(|s| s.side == Some(Side::Minus));
        let (sp, sm): (Vec<f64>, Vec<f64>) = (
            plus.map(|s| fault_side(s.position, theta)).collect(),
            minus.map(|s| fault_side(s.position, theta)).collect(),
        );
        assert!(!sp.is_empty() && sp.len() == sm.len());
        // Each side of the pair lies on one side of the fault plane.
        let pos = sp.iter().all(|&x| x > 0.0);
        assert!(
            pos || sp.iter().all(|&x| x < 0.0),
            "{name}: plus sites straddle the plane"
        );
        assert!(
            sm.iter().all(|&x| (x > 0.0) != pos),
            "{name}: minus sites not opposite"
        );
        let zmin = sites
            .iter()
            .map(|s| s.position.z)
            .fold(f64::INFINITY, f64::min);
        if name == "F1" {
            assert!(zmin < deepest, "F1 reaches the base of the model");
        } else {
            assert!(zmin > deepest, "F2 dies out at 3 km: {zmin}");
        }
    }
    // F2 dies out laterally inside the units: its surface is narrower than
    // the band it cuts, F1 spans two whole units.
    let width = |n: &str| {
        let s = data
            .surfaces
            .iter()
            .find(|s| s.name == n && s.kind == SurfaceKind::Fault)
            .unwrap();
        let c = DVec2::new(370_000.0, 5_370_000.0);
        let r: Vec<f64> = s
            .mesh
            .vertices
            .iter()
            .map(|v| (v.truncate() - c).length())
            .collect();
        r.iter().cloned().fold(f64::MIN, f64::max) - r.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(width("F1") > 12_000.0, "F1 spans {} m", width("F1"));
    assert!(
        width("F2") < 0.6 * width("F1"),
        "F2 spans {} m",
        width("F2")
    );
}

#[test]
fn contact_sites_lie_in_the_formation_the_geology_has_there() {
    let res = 2_000.0;
    let data = cadomian::data(res);
    let geo = Geology::new(res);
    let d = discretize(&data, &cadomian::config(res)).unwrap();
    let mut checked = 0;
    let mut wrong = Vec::new();
    for s in &d.sites {
        if !matches!(
            s.rule,
            Rule::Trace | Rule::Oriented | Rule::DrillHole | Rule::Map
        ) {
            continue;
        }
        checked += 1;
        // Pairs across a map trace are horizontal, at the trace's z on
        // the DEM: where the relief rises, one may sit a little above the
        // ground; the map there shows the formation below it.
        let mut p = s.position;
        if s.rule != Rule::Map {
            p.z = p.z.min(geo.elevation(p.x, p.y) - 0.01);
        }
        let expected = geo.formation_at(&d.formations, p);
        if expected != Some(s.formation) {
            wrong.push((s.position, s.rule, s.observation.to_string()));
        }
    }
    assert!(checked > 500, "{checked}");
    // Pairs straddle contacts at δ: only where two contacts meet (the
    // granite wall at the map, trace ends at a fault) may one fall across.
    assert!(
        wrong.len() * 100 <= checked,
        "{} of {checked} sites in the wrong unit, e.g. {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(5)]
    );
}

#[test]
fn bad_resolution_and_unwritable_folder_are_errors() {
    let dir = scratch("bad");
    assert!(matches!(
        cadomian::write_project(&dir, 0.0),
        Err(DemoError::Resolution { .. })
    ));
    assert!(matches!(
        cadomian::write_project(&dir, f64::NAN),
        Err(DemoError::Resolution { .. })
    ));
    // A file where the folder should be.
    std::fs::write(&dir, "not a folder").unwrap();
    let e = cadomian::write_project(&dir, SMALL_RESOLUTION).unwrap_err();
    assert!(matches!(e, DemoError::Write { .. }));
    assert!(e.to_string().contains(&dir.display().to_string()), "{e}");
    std::fs::remove_file(&dir).unwrap();
}
