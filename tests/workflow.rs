//! The pipeline API (`terrane::Project`, `terrane::Model`): the saved model
//! is the model — loading it back answers every query as the built one
//! did, smoothing a loaded model (rebuilt from its saved sites) gives the
//! same boundary as smoothing the model just built, and failures are
//! typed errors naming what failed.

#[path = "support/cli.rs"]
mod cli;

use std::path::{Path, PathBuf};

use glam::DVec3;
use terrane::demo::truth::Rng;
use terrane::model_file::NativeFormat;
use terrane::smooth::SmoothConfig;
use terrane::{BuildOptions, Error, Model, Project, SmoothingPolicy};

fn project_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/project.toml")
}

fn scratch(name: &str) -> PathBuf {
    cli::scratch("workflow", name)
}

fn random_points(model: &Model, n: usize) -> Vec<DVec3> {
    let b = model.bounds();
    let mut rng = Rng::new(5, 1);
    (0..n)
        .map(|_| b.min + b.size() * DVec3::new(rng.unit(), rng.unit(), rng.unit()))
        .collect()
}

#[test]
fn a_saved_model_answers_as_the_built_one() {
    let project = Project::open(&project_file()).unwrap();
    let model = project.build(&BuildOptions::default()).unwrap();
    model.topology().validate().unwrap();
    assert!(!model.is_smoothed() && model.smoothing().is_none());
    let r = model
        .reconstruction()
        .expect("a built model keeps its reconstruction");
    // Raw model: the faces' answer is the nearest site's (away from faces,
    // where both are exact, they agree; nearly all random points are).
    let pts = random_points(&model, 3000);
    let found = model.locate(&pts).unwrap();
    let near = r.locate_many(&pts);
    let same = found
        .iter()
        .zip(&near)
        .filter(|(a, b)| a.map(|a| a.region) == b.map(|b| b.region))
        .count();
    assert!(same >= 2990, "{same} of 3000 agree with the nearest site");
    for format in [NativeFormat::Json, NativeFormat::Binary] {
        let dir = scratch(&format!("{format:?}"));
        let path = model.save(&dir, format).unwrap();
        let back = Model::load(&path).unwrap();
        // Bit for bit, JSON too (serde_json parses floats exactly only
        // with its `float_roundtrip` feature: without it 23 917 vertex
        // positions of this model came back one ulp off).
        assert!(back.file() == model.file(), "{format:?} round trip");
        assert_eq!(back.locate(&pts).unwrap(), found);
        assert!(back.reconstruction().is_none(), "loading does not rebuild");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// The demo's data at its small resolution as a project in memory.
fn demo_project() -> Project {
    use terrane::demo::cadomian;
    let res = cadomian::SMALL_RESOLUTION;
    Project::from_data("demo", cadomian::data(res), cadomian::config(res))
        .with_bounds(cadomian::extent().bounds)
}

#[test]
fn smoothing_a_loaded_model_equals_smoothing_the_built_one() {
    let project = demo_project();
    let cfg = SmoothConfig {
        max_sweeps: 20,
        ..SmoothConfig::default()
    };
    let built = project.build(&BuildOptions::default()).unwrap();
    let dir = scratch("smooth");
    built.save(&dir, NativeFormat::Binary).unwrap();
    let direct = built.smooth(&cfg, SmoothingPolicy::Refuse).unwrap();
    assert!(direct.is_smoothed());
    let rep = direct.smoothing().unwrap();
    assert!(rep.guarantees_hold(), "{rep:?}");
    direct.topology().validate().unwrap();
    assert_ne!(direct.topology(), built.topology());
    // Loaded: the raw reconstruction is rebuilt from the saved sites.
    let loaded = Model::load(&dir).unwrap();
    let again = loaded.smooth(&cfg, SmoothingPolicy::Refuse).unwrap();
    assert_eq!(again.topology(), direct.topology());
    // The one-call form gives the same model.
    let opts = BuildOptions {
        smoothing: Some(cfg),
        ..BuildOptions::default()
    };
    let once = project.build(&opts).unwrap();
    assert_eq!(once.topology(), direct.topology());
    // Its queries follow the smoothed faces: some random point changed
    // region against the raw model (the smoothed boundary moved).
    let pts = random_points(&built, 3000);
    let raw = built.locate(&pts).unwrap();
    let smooth = once.locate(&pts).unwrap();
    assert!(raw.iter().zip(&smooth).any(|(a, b)| a != b));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The failure policy, on whatever a short smoothing of the example
/// project gives: a result that breaks the guarantees is an error under
/// `Refuse` and the raw model (with the report) under `KeepRaw`; one that
/// keeps them is the smoothed model under both.
#[test]
fn the_smoothing_policy_refuses_or_keeps_the_raw_model() {
    let project = Project::open(&project_file()).unwrap();
    let raw = project.build(&BuildOptions::default()).unwrap();
    let cfg = SmoothConfig {
        max_sweeps: 5,
        ..SmoothConfig::default()
    };
    let kept = raw.smooth(&cfg, SmoothingPolicy::KeepRaw).unwrap();
    let rep = kept.smoothing().expect("the report is kept").clone();
    let refused = raw.smooth(&cfg, SmoothingPolicy::Refuse);
    if rep.guarantees_hold() {
        assert!(kept.is_smoothed());
        assert_eq!(refused.unwrap().topology(), kept.topology());
    } else {
        assert!(!kept.is_smoothed());
        assert_eq!(kept.topology(), raw.topology());
        match refused {
            Err(Error::SmoothingRefused {
                honoured,
                tested,
                self_intersections,
            }) => {
                assert_eq!(
                    (honoured, tested, self_intersections),
                    (rep.sites_honoured, rep.sites_tested, rep.self_intersections)
                );
            }
            other => panic!("expected a refusal, got {:?}", other.map(|_| ())),
        }
    }
}

#[test]
fn failures_are_typed_and_name_what_failed() {
    let e = Project::open(Path::new("no/such/project.toml"))
        .err()
        .unwrap();
    assert!(matches!(e, Error::Read(_)), "{e:?}");
    assert!(e.to_string().contains("no/such/project.toml"), "{e}");
    // A model without sites cannot be smoothed (nothing to rebuild from).
    let project = Project::open(&project_file()).unwrap();
    let file = project
        .build(&BuildOptions::default())
        .unwrap()
        .into_file()
        .with_sites(Vec::new());
    let e = Model::from_file(file)
        .smooth(&SmoothConfig::default(), SmoothingPolicy::Refuse)
        .err()
        .unwrap();
    assert!(matches!(e, Error::NotRebuildable { .. }), "{e:?}");
    assert!(e.to_string().contains("no sites"), "{e}");
    // Bad smoothing options are the smoothing's error.
    let bad = SmoothConfig {
        shrink: 1.5,
        ..SmoothConfig::default()
    };
    let opts = BuildOptions {
        smoothing: Some(bad),
        ..BuildOptions::default()
    };
    let e = project.build(&opts).err().unwrap();
    assert!(matches!(e, Error::Smooth(_)), "{e:?}");
    assert!(e.to_string().contains("shrink"), "{e}");
}
