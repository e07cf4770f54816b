//! `terrane gravity` end to end: grid and CSV stations, the observed
//! misfit, the maps, and its user errors. The computed anomaly is checked
//! against the same bodies evaluated directly as cuboids.

#[path = "support/cli.rs"]
mod cli;
use cli::terrane_in as terrane;

mod export_fixtures;
#[path = "support/vtk.rs"]
mod vtk;

use export_fixtures::{model_file, temp_dir, ORIGIN};
use glam::DVec3;
use std::path::Path;
use std::process::Output;
use terrane::data::{Formation, FormationTable};
use terrane::gravity::{Body, PolyhedralModel, DEFAULT_REFERENCE_DENSITY};
use terrane::model_file::{save_model_dir, NativeFormat};

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Exit 1 and one line on stderr containing every `needle`.
fn user_error(o: &Output, needles: &[&str]) {
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {e}");
    assert_eq!(e.lines().count(), 1, "one line: {e}");
    for n in needles {
        assert!(e.contains(n), "`{n}` missing from: {e}");
    }
}

/// Rows of a CSV written by the command, as numbers, after the header.
fn rows(path: &Path, header: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(header));
    lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

/// The fixture's two layers as cuboids with their contrasts (2700 and
/// 2400 kg/m³ against the reference).
fn reference_model() -> PolyhedralModel {
    let lower = Body::cuboid(
        ORIGIN,
        ORIGIN + DVec3::new(4.0, 4.0, 1.0),
        2700.0 - DEFAULT_REFERENCE_DENSITY,
    );
    let upper = Body::cuboid(
        ORIGIN + DVec3::new(0.0, 0.0, 1.0),
        ORIGIN + DVec3::new(4.0, 4.0, 2.0),
        2400.0 - DEFAULT_REFERENCE_DENSITY,
    );
    PolyhedralModel::new(&[lower, upper]).unwrap()
}

fn assert_close(got: f64, want: f64) {
    assert!(
        (got - want).abs() <= 1e-9 * want.abs().max(1e-300),
        "{got} vs {want}"
    );
}

#[test]
fn a_grid_gives_the_csv_the_map_and_the_exact_anomaly() {
    let dir = temp_dir("cli-gravity-grid");
    save_model_dir(&dir.join("run1"), &model_file(true), NativeFormat::Json).unwrap();
    let out = ok(&terrane(
        &["gravity", "run1", "--stations", "grid:5,4", "-o", "g"],
        &dir,
    ));
    assert!(out.contains("at 20 stations"), "{out}");
    let r = rows(&dir.join("g/gravity.csv"), "x,y,z,gz");
    assert_eq!(r.len(), 20);
    let stations: Vec<DVec3> = r.iter().map(|v| DVec3::new(v[0], v[1], v[2])).collect();
    // The default grid spans the box, 100 m above its top, x fastest.
    assert_eq!(
        stations[0],
        DVec3::new(ORIGIN.x, ORIGIN.y, ORIGIN.z + 102.0)
    );
    assert_eq!(stations[19].x, ORIGIN.x + 4.0);
    assert_eq!(stations[19].y, ORIGIN.y + 4.0);
    assert_eq!(stations[1].y, ORIGIN.y);
    let want = reference_model().gz(&stations);
    for (v, w) in r.iter().zip(&want) {
        assert_close(v[3], *w);
    }
    // The upper layer's deficit dominates: the anomaly is negative.
    assert!(want.iter().all(|&g| g < 0.0));
    let png = std::fs::read(dir.join("g/gz.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `cells:NX,NY,NZ` puts a station at each cell centre of a 3-D grid
/// over the model box — inside the bodies too — and writes the field as
/// a VTK image; the values are the cuboids' closed form.
#[test]
fn a_grid_of_cells_gives_the_field_inside_the_model() {
    let dir = temp_dir("cli-gravity-cells");
    save_model_dir(&dir.join("run1"), &model_file(true), NativeFormat::Json).unwrap();
    ok(&terrane(
        &["gravity", "run1", "--stations", "cells:3,3,4", "-o", "g"],
        &dir,
    ));
    let r = rows(&dir.join("g/gravity.csv"), "x,y,z,gz");
    assert_eq!(r.len(), 36);
    let stations: Vec<DVec3> = r.iter().map(|v| DVec3::new(v[0], v[1], v[2])).collect();
    // Centres, x fastest, then y, then z.
    let d = DVec3::new(4.0 / 3.0, 4.0 / 3.0, 0.5);
    assert!((stations[0] - (ORIGIN + 0.5 * d)).length() < 1e-9);
    assert!((stations[1] - (ORIGIN + DVec3::new(1.5, 0.5, 0.5) * d)).length() < 1e-9);
    assert!((stations[35] - (ORIGIN + DVec3::new(2.5, 2.5, 3.5) * d)).length() < 1e-9);
    let want = reference_model().gz(&stations);
    for (v, w) in r.iter().zip(&want) {
        assert_close(v[3], *w);
    }
    // The image: one cell per station, gz, gx, gy as f32.
    let (els, appended) = vtk::parse_vtk(&dir.join("g/gravity.vti"));
    assert_eq!(
        vtk::element(&els, "ImageData").attrs["WholeExtent"],
        "0 3 0 3 0 4"
    );
    let (gz, ty, count) = vtk::block(&els, &appended, "gz");
    assert_eq!((ty.as_str(), count), ("Float32", 36));
    for (g, w) in vtk::f32s(gz).iter().zip(&want) {
        let g = *g as f64;
        assert!((g - w).abs() <= 1e-6 * w.abs().max(1e-3), "{g} vs {w}");
    }
    for name in ["gx", "gy"] {
        assert_eq!(vtk::block(&els, &appended, name).2, 36);
    }
    assert_eq!(&std::fs::read(dir.join("g/gz.png")).unwrap()[1..4], b"PNG");
    // Its errors name the layout.
    user_error(
        &terrane(
            &["gravity", "run1", "--stations", "cells:3,3", "-o", "g"],
            &dir,
        ),
        &["cells:3,3", "2 numbers after `cells:`"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `ground:NX,NY,CLEARANCE` stands the grid on the model's own top of
/// rock: this model has no air, so its ground is the box top (z0 + 2),
/// corners and east/north sides included.
#[test]
fn ground_stations_stand_on_the_model() {
    let dir = temp_dir("cli-gravity-ground");
    save_model_dir(&dir.join("run1"), &model_file(true), NativeFormat::Json).unwrap();
    let out = ok(&terrane(
        &["gravity", "run1", "--stations", "ground:5,4,0.5", "-o", "g"],
        &dir,
    ));
    assert!(out.contains("at 20 stations"), "{out}");
    let r = rows(&dir.join("g/gravity.csv"), "x,y,z,gz");
    assert_eq!(r.len(), 20);
    let stations: Vec<DVec3> = r.iter().map(|v| DVec3::new(v[0], v[1], v[2])).collect();
    for s in &stations {
        assert!((s.z - (ORIGIN.z + 2.5)).abs() < 1e-9, "{s}");
    }
    let want = reference_model().gz(&stations);
    for (v, w) in r.iter().zip(&want) {
        assert_close(v[3], *w);
    }
    let o = terrane(
        &["gravity", "run1", "--stations", "ground:5", "-o", "g"],
        &dir,
    );
    user_error(&o, &["ground:5", "2 or 3 numbers"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn observed_stations_give_the_misfit_and_its_maps() {
    let dir = temp_dir("cli-gravity-observed");
    save_model_dir(&dir.join("run1"), &model_file(false), NativeFormat::Binary).unwrap();
    // Observations: the exact anomaly plus a regional level of 2 mGal.
    let pts: Vec<DVec3> = (0..12)
        .map(|i| ORIGIN + DVec3::new(-3.0 + i as f64, 0.5 * i as f64, 10.0 + i as f64))
        .collect();
    let exact = reference_model().gz(&pts);
    let mut csv = String::from("x,y,z,gz_obs\n");
    for (p, g) in pts.iter().zip(&exact) {
        csv.push_str(&format!("{},{},{},{}\n", p.x, p.y, p.z, g + 2.0));
    }
    std::fs::write(dir.join("obs.csv"), csv).unwrap();
    let out = ok(&terrane(
        &[
            "gravity",
            "run1/model.bin",
            "--observed",
            "obs.csv",
            "--remove-constant",
            "--stations",
            "grid:3,3,5000",
            "-o",
            "fit",
        ],
        &dir,
    ));
    assert!(out.contains("misfit at 12 observed stations"), "{out}");
    assert!(out.contains("(constant 2.000 mGal removed)"), "{out}");
    let r = rows(&dir.join("fit/gravity.csv"), "x,y,z,gz,gz_obs,residual");
    assert_eq!(r.len(), 12);
    for (v, w) in r.iter().zip(&exact) {
        assert_close(v[3], *w);
        assert_eq!(v[4], w + 2.0);
        // The residual after removing the constant is rounding only.
        assert!(v[5].abs() < 1e-9, "residual {}", v[5]);
    }
    let grid = rows(&dir.join("fit/gravity-stations.csv"), "x,y,z,gz");
    assert_eq!(grid.len(), 9);
    assert!(grid.iter().all(|v| v[2] == 5000.0));
    for name in ["gz.png", "observed.png", "residual.png"] {
        assert!(dir.join("fit").join(name).is_file(), "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn csv_stations_and_their_errors() {
    let dir = temp_dir("cli-gravity-csv");
    save_model_dir(&dir.join("run1"), &model_file(false), NativeFormat::Json).unwrap();
    let p = ORIGIN + DVec3::new(2.0, 2.0, 50.0);
    std::fs::write(
        dir.join("st.csv"),
        format!(
            "x,y,z\n{},{},{}\n{},{},{}\n",
            p.x,
            p.y,
            p.z,
            p.x + 5.0,
            p.y,
            p.z
        ),
    )
    .unwrap();
    ok(&terrane(
        &["gravity", "run1", "--stations", "csv:st.csv", "-o", "c"],
        &dir,
    ));
    let r = rows(&dir.join("c/gravity.csv"), "x,y,z,gz");
    assert_close(r[0][3], reference_model().gz(&[p])[0]);

    std::fs::write(dir.join("bad.csv"), "x,y,z\n1,2,3\n4,five,6\n").unwrap();
    user_error(
        &terrane(&["gravity", "run1", "--stations", "csv:bad.csv"], &dir),
        &["bad.csv:3", "column `y`"],
    );
    user_error(
        &terrane(&["gravity", "run1", "--stations", "grid:4"], &dir),
        &["--stations `grid:4`", "grid:NX,NY"],
    );
    user_error(
        &terrane(&["gravity", "run1", "--stations", "ring:3"], &dir),
        &["unknown layout kind `ring`"],
    );
    user_error(&terrane(&["gravity", "run1"], &dir), &["no stations"]);
    user_error(
        &terrane(&["gravity", "nowhere", "--stations", "grid:2,2"], &dir),
        &["nowhere"],
    );
    // A formation without a density cannot be evaluated: exit 1, naming it.
    let f = model_file(false);
    let mut t = FormationTable::new();
    t.insert(Formation::new("lower").with_density(2700.0))
        .unwrap();
    t.insert(Formation::new("upper")).unwrap();
    let f = terrane::model_file::ModelFile::new(f.name(), f.bounds(), t, f.model().clone())
        .with_sites(f.sites().to_vec());
    save_model_dir(&dir.join("nodensity"), &f, NativeFormat::Json).unwrap();
    user_error(
        &terrane(&["gravity", "nodensity", "--stations", "grid:2,2"], &dir),
        &["`upper` has no density"],
    );
    // Nothing was written for the failed runs.
    assert!(!dir.join("gravity").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
