//! The default δ follows the data (issue 16, item 4): a unit thinner than
//! the step-based δ would hold (a tenth of 1/50 of the box diagonal) keeps
//! its pairs apart when no δ is given.

use glam::{DVec2, DVec3};
use terrane::data::{
    Contact, Formation, FormationId, GeoData, ModelExtent, Provenance, Support, Trace, TraceKind,
};
use terrane::discretize::{discretize, Config};
use terrane::geom::Aabb;

#[path = "support/columns.rs"]
mod columns;

const TOP: f64 = -500.0;
/// The middle unit's thickness: less than 2δ of the default run (the box
/// diagonal is 14.3 km, so δ = 28.6 m).
const THICKNESS: f64 = 40.0;

/// Flat layers A / B / C seen on five vertical sections across the box.
fn data() -> (GeoData, FormationId) {
    let mut d = GeoData::default();
    let a = d.formations.insert(Formation::new("A")).unwrap();
    let b = d.formations.insert(Formation::new("B")).unwrap();
    let c = d.formations.insert(Formation::new("C")).unwrap();
    let mut n = 0;
    for y in [1000.0, 3000.0, 5000.0, 7000.0, 9000.0] {
        for (z, above, below) in [(TOP, a, b), (TOP - THICKNESS, b, c)] {
            n += 1;
            d.traces.push(Trace {
                name: format!("trace {n}"),
                kind: TraceKind::Contact(Contact::new(above, below).unwrap()),
                support: Support::Section {
                    start: DVec2::new(0.0, y),
                    end: DVec2::new(10_000.0, y),
                },
                polylines: vec![(0..=50)
                    .map(|k| DVec3::new(100.0 + k as f64 * 196.0, y, z))
                    .collect()],
                dips: vec![],
                uncertainty: 0.0,
                provenance: Provenance::object("sections.pl", format!("trace {n}"), n),
            });
        }
    }
    d.extent = Some(ModelExtent {
        bounds: Aabb {
            min: DVec3::new(0.0, 0.0, -2000.0),
            max: DVec3::new(10_000.0, 10_000.0, 0.0),
        },
        crs: None,
    });
    (d, b)
}

/// The largest error of the model's top and base of B in columns on the
/// sections and between them, and whether the sites report flags B thin.
fn contact_error(d: &GeoData, cfg: &Config, b: FormationId) -> (f64, bool) {
    let (disc, r) = columns::build(d, cfg, terrane::reconstruct::Config::default().backend);
    let mut worst: f64 = 0.0;
    for i in 0..20 {
        for j in 0..17 {
            let (x, y) = (500.0 + i as f64 * 450.0, 1000.0 + j as f64 * 500.0);
            let mid = TOP - 0.5 * THICKNESS;
            // From B's middle to 300 m above and below it.
            for far in [mid + 300.0, mid - 300.0] {
                let z = columns::boundary_z(&r, b, (x, y), (mid, far), 1e-3);
                let truth = if far > mid { TOP } else { TOP - THICKNESS };
                worst = worst.max((z - truth).abs());
            }
        }
    }
    (worst, !disc.report.thin.is_empty())
}

#[test]
fn a_thin_unit_sets_the_default_delta() {
    let (d, b) = data();
    for interpolate in [false, true] {
        let mut cfg = Config::default();
        cfg.interpolation.enabled = interpolate;
        let disc = discretize(&d, &cfg).unwrap();
        let t = disc.report.thinnest.expect("B's top and base are observed");
        assert_eq!(t.formation, b);
        assert!((t.thickness - THICKNESS).abs() < 1e-9, "{t:?}");
        assert!(disc.report.thin.is_empty(), "{:?}", disc.report.thin);
        assert!(
            disc.report
                .display(&disc.formations)
                .contains("thinnest unit: B, 40"),
            "{}",
            disc.report.display(&disc.formations)
        );
        // With δ a quarter of B's thickness the pairs of its top and base
        // stay apart and both contacts are where the sections put them.
        let (error, flagged) = contact_error(&d, &cfg, b);
        // The step-based δ the default used to be: the pairs cross (the
        // report flags B as thin) and both contacts move out by
        // δ − thickness / 2 = 8.6 m.
        let mut old = cfg.clone();
        old.delta = Some(0.1 * (2.0 * 10_000f64.powi(2) + 2000f64.powi(2)).sqrt() / 50.0);
        let (old_error, old_flagged) = contact_error(&d, &old, b);
        assert!(
            error < 0.5 && !flagged && old_error > 5.0 && old_flagged,
            "interpolate = {interpolate}: contact error {error} m (flagged {flagged}) with the data's δ, {old_error} m (flagged {old_flagged}) with the step's"
        );
    }
}
