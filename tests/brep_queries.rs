//! `terrane locate` and `terrane section` answer for the saved model —
//! here a smoothed one, whose boundary is no longer its sites' Voronoi
//! faces — checked against an independent answer: the generalised
//! winding number of each region's boundary (a sum of solid angles, no
//! ray and no tie rule), and against the raw nearest-site answer they
//! used to give.

#[path = "support/cli.rs"]
mod cli;
#[path = "support/winding.rs"]
mod winding;
use cli::terrane;
use winding::{judged_region, oriented_triangles};

use std::path::PathBuf;

use glam::DVec3;
use rayon::prelude::*;
use terrane::demo::cadomian;
use terrane::demo::truth::Rng;
use terrane::discretize::discretize;
use terrane::model_file::{save_model_dir, ModelFile, NativeFormat};
use terrane::reconstruct::{reconstruct, Config};
use terrane::smooth::{smooth, SmoothConfig};
use terrane::topology::RegionId;

fn scratch(name: &str) -> PathBuf {
    cli::scratch("brep", name)
}

#[test]
fn locate_and_section_answer_for_the_smoothed_model() {
    let res = cadomian::SMALL_RESOLUTION;
    let d = discretize(&cadomian::data(res), &cadomian::config(res)).unwrap();
    let b = cadomian::extent().bounds;
    let r = reconstruct(&d.sites, &d.formations, &b, &Config::default()).unwrap();
    let cfg = SmoothConfig {
        max_sweeps: 20,
        ..SmoothConfig::default()
    };
    let (smoothed, rep) = smooth(&r, &cfg).unwrap();
    assert_eq!(rep.self_intersections, 0);
    smoothed.validate().unwrap();
    let dir = scratch("smoothed");
    std::fs::create_dir_all(&dir).unwrap();
    let file = ModelFile::new("smoothed demo", b, r.formations().clone(), smoothed.clone())
        .with_sites(r.sites().to_vec());
    save_model_dir(&dir, &file, NativeFormat::Json).unwrap();

    // Random points, and `terrane locate` on them.
    let mut rng = Rng::new(18, 2);
    let pts: Vec<DVec3> = (0..1500)
        .map(|_| b.min + b.size() * DVec3::new(rng.unit(), rng.unit(), rng.unit()))
        .collect();
    let mut csv = String::from("id,x,y,z\n");
    for (i, p) in pts.iter().enumerate() {
        csv.push_str(&format!("p{i},{},{},{}\n", p.x, p.y, p.z));
    }
    let input = dir.join("points.csv");
    std::fs::write(&input, csv).unwrap();
    let answer = dir.join("located.csv");
    let o = terrane(&[
        "locate",
        &dir.display().to_string(),
        &input.display().to_string(),
        "-o",
        &answer.display().to_string(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&answer).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), pts.len());

    // The independent answer: the rock region whose boundary winds once
    // around the point, else the exterior (air); points within reach of
    // a face (a winding number not near 0 or 1) are not judged.
    let tris = oriented_triangles(&smoothed);
    let judged: Vec<Option<RegionId>> = pts
        .par_iter()
        .map(|&p| judged_region(&smoothed, &tris, p))
        .collect();
    let raw = r.locate_many(&pts);
    let name = |f| r.formations().get(f).unwrap().name.clone();
    let (mut checked, mut moved) = (0, 0);
    for (i, want) in judged.iter().enumerate() {
        let Some(want) = want else { continue };
        checked += 1;
        let row = &rows[i];
        assert_eq!(row[5], want.index().to_string(), "{}: {row:?}", pts[i]);
        let formation = smoothed
            .formation(*want)
            .or_else(|| r.formations().exterior())
            .map(name)
            .unwrap();
        assert_eq!(row[4], formation, "{row:?}");
        // The nearest-site column stays: a distance and an observation.
        assert!(row[6].parse::<f64>().unwrap() >= 0.0 && !row[7].is_empty());
        if name(raw[i].unwrap().formation) != formation {
            moved += 1;
        }
    }
    eprintln!(
        "{checked} of {} points judged, {moved} moved by smoothing",
        pts.len()
    );
    assert!(checked >= 1400, "{checked} of {} points judged", pts.len());
    // Smoothing moved the contacts: some points have changed formation,
    // and there `locate` follows the smoothed faces, not the sites.
    assert!(moved > 0, "no point changed formation");

    // Sections and the map of the smoothed model draw.
    for plane in ["map".to_string(), format!("y={}", b.center().y)] {
        let png = dir.join("s.png");
        let o = terrane(&[
            "section",
            &dir.display().to_string(),
            "--plane",
            &plane,
            "-o",
            &png.display().to_string(),
            "-q",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
