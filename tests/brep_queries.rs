//! `terrane locate` and `terrane section` answer for the saved model —
//! here a smoothed one, whose boundary is no longer its sites' Voronoi
//! faces — checked against an independent answer: the generalised
//! winding number of each region's boundary (a sum of solid angles, no
//! ray and no tie rule), and against the raw nearest-site answer they
//! used to give.

#[path = "support/cli.rs"]
mod cli;
use cli::terrane;

use std::path::PathBuf;

use glam::DVec3;
use rayon::prelude::*;
use terrane::demo::cadomian;
use terrane::demo::truth::Rng;
use terrane::discretize::discretize;
use terrane::model_file::{save_model_dir, ModelFile, NativeFormat};
use terrane::reconstruct::{reconstruct, Config};
use terrane::smooth::{smooth, SmoothConfig};
use terrane::topology::{Model, RegionId};

fn scratch(name: &str) -> PathBuf {
    cli::scratch("brep", name)
}

/// Every face as fan triangles with the regions in front of (the side
/// its loop's normal points to) and behind it.
fn oriented_triangles(m: &Model) -> Vec<([DVec3; 3], RegionId, RegionId)> {
    let mut out = Vec::new();
    for f in m.topology().faces() {
        let ring: Vec<DVec3> = m.topology().face_loops(f)[0]
            .iter()
            .map(|&v| m.world_position(v).unwrap())
            .collect();
        let (front, back) = m.topology().face_regions(f);
        for i in 1..ring.len() - 1 {
            out.push(([ring[0], ring[i], ring[i + 1]], front, back));
        }
    }
    out
}

/// Solid angle of triangle `t` seen from `p` (Van Oosterom & Strackee
/// 1983), positive when its normal points away from `p`.
fn solid_angle(t: &[DVec3; 3], p: DVec3) -> f64 {
    let (a, b, c) = (t[0] - p, t[1] - p, t[2] - p);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let det = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * det.atan2(den)
}

/// The winding number of each region's boundary around `p`: 1 inside
/// the region, 0 outside (regions indexed by handle).
fn winding(tris: &[([DVec3; 3], RegionId, RegionId)], regions: usize, p: DVec3) -> Vec<f64> {
    let mut w = vec![0.0; regions];
    for (t, front, back) in tris {
        let o = solid_angle(t, p) / (4.0 * std::f64::consts::PI);
        // The normal points out of `back` and into `front`.
        w[back.index()] += o;
        w[front.index()] -= o;
    }
    w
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
    let n_regions = smoothed
        .topology()
        .regions()
        .map(|g| g.index() + 1)
        .max()
        .unwrap();
    let judged: Vec<Option<RegionId>> = pts
        .par_iter()
        .map(|&p| {
            let w = winding(&tris, n_regions, p);
            let rock: Vec<_> = smoothed
                .topology()
                .regions()
                .filter(|&g| g != RegionId::EXTERIOR)
                .collect();
            if rock
                .iter()
                .any(|g| w[g.index()] > 0.02 && w[g.index()] < 0.98)
            {
                return None;
            }
            Some(
                rock.into_iter()
                    .find(|g| w[g.index()] >= 0.98)
                    .unwrap_or(RegionId::EXTERIOR),
            )
        })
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
