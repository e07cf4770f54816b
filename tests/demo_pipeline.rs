//! The built-in demo end to end (issue 8): sites → model → smoothing →
//! gravity → files, at the small resolution, on every back end; and once with the
//! boundaries smoothed as the default demo does.

use terrane::delaunay::Backend;
use terrane::demo::cadomian::SMALL_RESOLUTION;
use terrane::demo::cadomian::{self, Geology};
use terrane::demo::pipeline::{
    build_model, run, run_with_progress, Options, Remeshing, DEMO_SWEEPS,
};
use terrane::demo::truth::{score, TruthOptions};

#[test]
fn the_demo_runs_end_to_end_on_every_back_end() {
    let mut volumes = Vec::new();
    for backend in Backend::all() {
        if backend == Backend::PureParallel {
            continue;
        }
        let out = std::env::temp_dir().join(format!(
            "terrane-demo-pipeline-{}-{}",
            backend.name(),
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&out);
        let rep = run(
            &out,
            &Options {
                resolution: SMALL_RESOLUTION,
                backend,
                ..Options::default()
            },
        )
        .unwrap();
        let r = &rep.reconstruction;
        r.model().validate().unwrap();
        // The default pipeline smooths, and uses the smoothed model.
        let s = rep.smoothing.as_ref().expect("smoothed by default");
        assert!(rep.smoothed, "{}", backend.name());
        assert_eq!(s.sites_honoured, s.sites_tested);
        assert_eq!(s.self_intersections, 0);
        assert!(r.report().regions.len() >= 5, "{:?}", r.report().regions);
        assert!(
            r.report().fault_faces > 0,
            "the demo's faults are in the model"
        );
        assert!(
            r.report().dangling_faces > 0,
            "the fault that dies out dangles"
        );
        let total: f64 = r.report().regions.iter().map(|x| x.volume).sum();
        // The air above the topography is outside the model.
        assert!(total > 0.5 * r.report().box_volume && total < r.report().box_volume);
        assert!(rep.gz_range[0] < rep.gz_range[1], "a non-flat anomaly");
        for f in [
            "model.bin",
            "boundary.vtu",
            "interfaces.ts",
            "gravity.csv",
            "gravity.png",
            "overview.png",
        ] {
            let p = out.join(f);
            assert!(
                p.is_file() && std::fs::metadata(&p).unwrap().len() > 0,
                "{f}"
            );
        }
        // The default pipeline then remeshes the smoothed boundary, with
        // every site still inside its formation, and writes that: its
        // faces are the remeshed triangles, its regions the raw model's.
        assert!(rep.remesh_failed.is_none(), "{:?}", rep.remesh_failed);
        let re = rep.remeshing.as_ref().expect("remeshed by default");
        assert_eq!(re.sites_outside, 0);
        assert!(re.sites_tested > 0);
        assert_eq!(re.self_intersections, 0);
        assert!(re.hausdorff <= re.tolerance, "{re:?}");
        let loaded = terrane::model_file::load_model_dir(&out).unwrap();
        loaded.model().validate().unwrap();
        assert_eq!(loaded.model().topology().num_faces(), re.triangles);
        // The compact file (issue 21): at most 100 bytes per boundary
        // triangle, sites and everything else included (of the smoothed
        // boundary: the remeshed one has a few times fewer triangles for
        // the same sites).
        let bytes = std::fs::metadata(out.join("model.bin")).unwrap().len();
        assert!(
            bytes <= 100 * s.triangles as u64,
            "{bytes} bytes for {} triangles",
            s.triangles
        );
        assert_eq!(
            loaded.model().topology().num_regions(),
            r.model().topology().num_regions()
        );
        let mut v: Vec<(u32, f64)> = r
            .report()
            .regions
            .iter()
            .map(|x| (x.formation.0, x.volume))
            .collect();
        v.sort_unstable_by(|a, b| a.partial_cmp(b).unwrap());
        volumes.push((v, r.model().topology().num_faces()));
        std::fs::remove_dir_all(&out).unwrap();
    }
    // Both back ends give the same model: same faces, same regions, the
    // same volumes up to the order of floating-point sums (1e-9 relative).
    let (first, faces) = &volumes[0];
    for (v, f) in &volumes[1..] {
        assert_eq!(f, faces);
        assert_eq!(v.len(), first.len());
        for (a, b) in v.iter().zip(first) {
            assert_eq!(a.0, b.0);
            assert!((a.1 - b.1).abs() <= 1e-9 * b.1, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn the_smoothed_demo_keeps_every_site_and_its_topology() {
    let out = std::env::temp_dir().join(format!("terrane-demo-smooth-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let mut steps = Vec::new();
    let rep = run_with_progress(
        &out,
        &Options {
            resolution: SMALL_RESOLUTION,
            backend: Backend::Pure,
            ..Options::default()
        },
        &mut |s| steps.push(s),
    )
    .unwrap();
    // Every stage is announced, in the order of the timings, and the long
    // ones count up to their length (sweeps done, every face's gravity).
    let mut stages: Vec<&str> = steps.iter().map(|s| s.stage).collect();
    stages.dedup();
    let timed: Vec<&str> = rep.timings.iter().map(|t| t.0).collect();
    assert_eq!(stages, timed);
    let last = |name: &str| *steps.iter().rev().find(|s| s.stage == name).unwrap();
    let smooth = last("smooth");
    assert_eq!(smooth.total, DEMO_SWEEPS as u64);
    assert_eq!(smooth.done, rep.smoothing.as_ref().unwrap().sweeps as u64);
    let gravity = last("gravity");
    assert!(gravity.total > 0 && gravity.done == gravity.total);
    // The default demo smooths, with the demo's sweep limit.
    assert_eq!(Options::default().smooth, Some(DEMO_SWEEPS));
    assert!(rep.smoothed, "the smoothed model is the one written");
    let s = rep.smoothing.as_ref().expect("smoothed");
    assert!(s.sweeps >= 1 && s.sweeps <= DEMO_SWEEPS);
    assert!(s.sites_tested > 0);
    assert_eq!(
        s.sites_honoured, s.sites_tested,
        "every site inside its region"
    );
    assert_eq!(s.self_intersections, 0);
    assert!(s.after.curvature_deviation < s.before.curvature_deviation);
    // The saved model is the smoothed one, remeshed: triangles only, same
    // regions.
    assert!(rep.remeshing.is_some(), "{:?}", rep.remesh_failed);
    let loaded = terrane::model_file::load_model_dir(&out).unwrap();
    loaded.model().validate().unwrap();
    let t = &loaded.model().topology();
    assert!(t.faces().all(|f| t.face_loops(f)[0].len() == 3));
    assert_eq!(
        t.num_regions(),
        rep.reconstruction.model().topology().num_regions()
    );
    std::fs::remove_dir_all(&out).unwrap();

    // Judged against the demo's analytic geology, the written model (the
    // interpolated sites, smoothed and remeshed) beats the 2001 method's raw model on
    // the same data: less misclassified volume and contacts nearer the
    // true ones. (A site is in its own cell by construction: locating the
    // sites proves nothing.)
    let data = cadomian::data(SMALL_RESOLUTION);
    let geology = Geology::new(SMALL_RESOLUTION);
    let judge = |m: &terrane::topology::Model| {
        score(m, &data.formations, &geology, &TruthOptions::default()).unwrap()
    };
    let new = judge(loaded.model());
    let mut sites = cadomian::config(SMALL_RESOLUTION);
    sites.interpolation.enabled = false;
    let raw_opts = Options {
        resolution: SMALL_RESOLUTION,
        smooth: None,
        remesh: Remeshing::Off,
        ..Options::default()
    };
    let raw = judge(&build_model(&data, &sites, &raw_opts).unwrap());
    let median = |s: &terrane::demo::truth::TruthScore| s.contacts.as_ref().unwrap().median;
    eprintln!(
        "misclassified {:.4} vs raw {:.4}; contact median {:.1} m vs raw {:.1} m; spurious {:?} vs raw {:?}",
        new.misclassified,
        raw.misclassified,
        median(&new),
        median(&raw),
        new.spurious(),
        raw.spurious()
    );
    assert!(
        new.misclassified < 0.8 * raw.misclassified,
        "misclassified {} vs raw {}",
        new.misclassified,
        raw.misclassified
    );
    assert!(
        median(&new) < 0.8 * median(&raw),
        "contact median {} vs raw {}",
        median(&new),
        median(&raw)
    );
    let spurious_area =
        |s: &terrane::demo::truth::TruthScore| -> f64 { s.spurious().iter().map(|x| x.1).sum() };
    assert!(spurious_area(&new) <= spurious_area(&raw));
}
