//! Points inside formations bound the interpolated field (issue 16 item
//! 1: "points inside formations: inequality or interval constraints").
//!
//! A syncline: the contact of A over B is at −500 m on two sections 8 km
//! apart and sags to −1100 m midway. Between the sections only three
//! drill holes see anything, and they never reach B: A down to −1000 m.
//! The field fitted to the sections alone is flat at −500 m there, so its
//! pairs would put B where the holes are in A; bounded by the holes' points
//! (φ above the A/B level at each of them), the horizon sags below them.

use glam::{DVec2, DVec3};
use terrane::data::{
    Attitude, Contact, Formation, FormationId, GeoData, ModelExtent, Orientation,
    OrientationTarget, PointKind, PointObservation, Polarity, Provenance, Support, Trace,
    TraceKind,
};
use terrane::discretize::Config;
use terrane::geom::Aabb;

#[path = "support/columns.rs"]
mod columns;

const L: f64 = 10_000.0;
const HOLES_X: [f64; 3] = [2000.0, 5000.0, 8000.0];
const HOLE_BOTTOM: f64 = -1000.0;

/// The true contact: −500 m on the sections (y = 1000, 9000), −1100 m
/// midway.
fn true_contact(y: f64) -> f64 {
    -500.0 - 600.0 * (std::f64::consts::PI * (y - 1000.0) / 8000.0).sin()
}

fn data() -> (GeoData, FormationId) {
    let mut d = GeoData::default();
    let a = d.formations.insert(Formation::new("A")).unwrap();
    let b = d.formations.insert(Formation::new("B")).unwrap();
    for (n, y) in [1000.0, 9000.0].into_iter().enumerate() {
        let z = true_contact(y);
        d.traces.push(Trace {
            name: format!("contact {n}"),
            kind: TraceKind::Contact(Contact::new(a, b).unwrap()),
            support: Support::Section {
                start: DVec2::new(0.0, y),
                end: DVec2::new(L, y),
            },
            polylines: vec![(0..=50)
                .map(|k| DVec3::new(100.0 + 196.0 * k as f64, y, z))
                .collect()],
            dips: vec![],
            uncertainty: 0.0,
            provenance: Provenance::object("sections.pl", format!("contact {n}"), n as u64),
        });
        for x in [2500.0, 7500.0] {
            d.orientations.push(Orientation {
                position: DVec3::new(x, y, z),
                attitude: Attitude::from_dip_direction(0.0, 0.0, Polarity::Normal).unwrap(),
                target: OrientationTarget::Formation(a),
                provenance: Provenance::line("bedding.csv", 2 + n as u64),
            });
        }
    }
    // Three holes at y = 5000, in A from the ground to their bottom.
    let mut line = 1;
    for x in HOLES_X {
        for k in 0..10 {
            line += 1;
            d.points.push(PointObservation {
                position: DVec3::new(
                    x,
                    5000.0,
                    -100.0 - (HOLE_BOTTOM + 100.0).abs() * k as f64 / 9.0,
                ),
                kind: PointKind::Inside(a),
                provenance: Provenance::line("holes.csv", line),
            });
        }
    }
    d.extent = Some(ModelExtent {
        bounds: Aabb {
            min: DVec3::new(0.0, 0.0, -2000.0),
            max: DVec3::new(L, L, 0.0),
        },
        crs: None,
    });
    (d, a)
}

/// Columns on the line of the holes, between them and away from their
/// own sites (at least 750 m): the model's base of A there is
/// closer to the true syncline than to the −500 m of the sections, which
/// is where the field fitted to the sections alone would put it.
#[test]
fn points_inside_a_formation_bound_the_horizon() {
    let (d, a) = data();
    let cfg = Config::default();
    let (disc, r) = columns::build(&d, &cfg, terrane::reconstruct::Config::default().backend);
    let (n, active) = disc.interpolation.intervals;
    assert_eq!(n, 30, "{}", disc.interpolation.display(&disc.formations));
    assert!(active > 0, "the sections' flat field misses the holes");
    let flat = true_contact(1000.0);
    let columns = [
        (2750.0, 5000.0),
        (3500.0, 5000.0),
        (4250.0, 5000.0),
        (5750.0, 5000.0),
        (6500.0, 5000.0),
        (7250.0, 5000.0),
    ];
    for (x, y) in columns {
        let z = columns::boundary_z(&r, a, (x, y), (-50.0, -1950.0), 1.0);
        let truth = true_contact(y);
        assert!(
            (z - truth).abs() < (z - flat).abs(),
            "column ({x}, {y}): base of A at {z:.0}, truth {truth:.0}, sections {flat:.0}"
        );
    }
}
