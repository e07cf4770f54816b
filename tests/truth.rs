//! The truth measures (`demo::truth`, issue 16) against independent
//! answers: closed-form planes, and the demo geology.

#[path = "query_columns.rs"]
#[allow(dead_code)]
mod columns;

use glam::DVec3;
use terrane::demo::cadomian::SectionLine;
use terrane::demo::cadomian::{self, Geology};
use terrane::demo::pipeline::{build_model, Options};
use terrane::demo::truth::{
    score, score_against, score_section, ClosedForm, TruthOptions, TruthRow, TruthTable,
};

#[test]
fn the_lattice_plane_model_scores_exactly_against_its_closed_form() {
    let (r, b, [top, base]) = columns::plane_model();
    let c = b.center();
    let truth = ClosedForm {
        bounds: b,
        formation: move |p: DVec3| Some(if p.z > c.z { top } else { base }),
    };
    let opts = TruthOptions::default();
    let s = score_against(r.model(), r.formations(), &truth, &opts).unwrap();
    assert!(s.volume_samples >= 1_000_000, "{}", s.volume_samples);
    assert!(s.misclassified < 1e-3, "{}", s.misclassified);
    let d = s.contacts.unwrap();
    assert!(d.max < 1e-5 * b.size().z, "{d:?}");
    assert!(s.spurious().is_empty(), "{:?}", s.spurious());
    assert!(s.air_contacts.is_none());
    assert_eq!(s.shapes.len(), 2);
    for f in &s.shapes {
        assert_eq!(f.model_regions, vec![vec![Some(0)]], "{}", f.name);
        assert_eq!((f.truth.components, f.truth.genus()), (1, 0), "{}", f.name);
    }
    assert_eq!(s.euler, 1);
    // A vertical section across the box: the true contact is the model's.
    let line = SectionLine {
        start: b.min.truncate() + 10.0,
        end: b.max.truncate() - 30.0,
    };
    let sec = score_section(r.model(), r.formations(), &truth, &line, &opts).unwrap();
    assert!(sec.contacts.unwrap().max < 1e-5 * b.size().z, "{sec:?}");
    assert_eq!(sec.missing, 0);
    assert!(sec.misclassified < 1e-3);
}

#[test]
fn a_shifted_plane_is_measured_at_its_shift() {
    // The model's contact is z = 0, the truth's z = h: every model point
    // is h from it, and a slab of thickness h is misclassified.
    let (r, b, [top, base]) = columns::plane_model();
    let (c, h) = (b.center(), 7.3);
    let truth = ClosedForm {
        bounds: b,
        formation: move |p: DVec3| Some(if p.z > c.z + h { top } else { base }),
    };
    let s = score_against(r.model(), r.formations(), &truth, &TruthOptions::default()).unwrap();
    let d = s.contacts.unwrap();
    assert!(
        (d.median - h).abs() < 1e-3 && (d.max - h).abs() < 1e-3,
        "{d:?}"
    );
    let want = h / b.size().z;
    assert!(
        (s.misclassified - want).abs() < 0.05 * want,
        "{} vs {want}",
        s.misclassified
    );
}

#[test]
fn the_raw_demo_model_is_scored_against_the_geology() {
    let res = cadomian::SMALL_RESOLUTION;
    let data = cadomian::data(res);
    let opts = Options {
        resolution: res,
        smooth: None,
        ..Options::default()
    };
    // The 2001 method: observed sites only.
    let mut sites = cadomian::config(res);
    sites.interpolation.enabled = false;
    let model = build_model(&data, &sites, &opts).unwrap();
    let t = &data.formations;
    let s = score(&model, t, &Geology::new(res), &TruthOptions::default()).unwrap();
    assert!(
        s.misclassified > 0.0 && s.misclassified < 0.3,
        "{}",
        s.misclassified
    );
    let id = |n: &str| t.id(n).unwrap();
    let (mig, vol) = (id(cadomian::SAINT_MALO), id(cadomian::LANVOLLON));
    assert!(s.true_samples(mig, vol) > 1000);
    let p = s.pair(mig, vol).expect("the model has the contact");
    assert!(p.area_km2 > 10.0 && p.distance.is_some(), "{p:?}");
    let (ord, pen) = (id(cadomian::ORDOVICIAN), id(cadomian::PENTEVRIAN));
    assert_eq!(s.true_samples(ord, pen), 0, "never in contact in the truth");
    assert!(s
        .spurious()
        .iter()
        .all(|(p, _)| s.true_samples(p.0, p.1) == 0));
    // Each demo unit is one connected body in the truth, of genus 0 but
    // for the migmatites: the granite stock has no floor in the box (it
    // runs from the topography to the base), so it pierces them.
    let g = Geology::new(res);
    let stock = cadomian::ORIGIN + DVec3::new(20_000.0, -30_000.0, 0.0);
    let t100 = 100f64.to_radians();
    let at = |r: f64, z: f64| stock + DVec3::new(r * t100.cos(), r * t100.sin(), z);
    let pipe = (-5_990..=-10).step_by(100).all(|z| {
        (30_000..40_000)
            .step_by(20)
            .any(|r| g.unit_at(at(r as f64, z as f64)) == Some(cadomian::GRANITE))
    });
    assert!(pipe, "the granite reaches from the surface to the base");
    let units: Vec<_> = s.shapes.iter().filter(|f| f.truth.components > 0).collect();
    assert_eq!(units.len(), 5, "{:?}", s.shapes);
    for f in units {
        let genus = i64::from(f.name == cadomian::SAINT_MALO);
        assert_eq!(
            (f.truth.components, f.truth.genus()),
            (1, genus),
            "{}",
            f.name
        );
    }
    let table = TruthTable {
        rows: vec![TruthRow {
            name: "raw Voronoi".into(),
            score: s,
            held_out: None,
        }],
    };
    let text = table.to_string();
    eprintln!("{text}");
    assert!(
        text.contains("misclass %") && text.contains("raw Voronoi"),
        "{text}"
    );
}
