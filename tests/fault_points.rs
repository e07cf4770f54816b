//! A fault given only as points with orientations (the kind of export
//! map2loop writes) becomes a surface across the model (issue 16, item 4):
//! its own implicit field, discretised along the whole surface as far as
//! its data reach, and a cut of the series' field.

use glam::{DVec2, DVec3};
use terrane::data::{
    Attitude, Contact, Formation, FormationId, GeoData, ModelExtent, Orientation,
    OrientationTarget, PointKind, PointObservation, Polarity, Provenance, Support, Trace, TraceDip,
    TraceKind,
};
use terrane::discretize::Config;
use terrane::geom::Aabb;
use terrane::reconstruct::Reconstruction;
use terrane::topology::FaceKind;

#[path = "support/columns.rs"]
mod columns;

const L: f64 = 4000.0;
const STEP: f64 = 200.0;
/// The fault: x + 0.3 z = 2000, dipping 73.3° east; the east block is
/// down by 400 m.
const FAULT_DIP: f64 = 73.300_755_766_006_35;

fn fault_x(z: f64) -> f64 {
    2000.0 - 0.3 * z
}

/// The true A/B contact: z = −800 west of the fault, −1200 east of it.
fn contact_z(x: f64, z: f64) -> f64 {
    if x < fault_x(z) {
        -800.0
    } else {
        -1200.0
    }
}

fn data(as_trace: bool) -> (GeoData, FormationId) {
    let mut d = GeoData::default();
    let a = d.formations.insert(Formation::new("A")).unwrap();
    let b = d.formations.insert(Formation::new("B")).unwrap();
    let prov = |file: &str, line: u64| Provenance {
        object: Some("F1".into()),
        ..Provenance::line(file, line)
    };
    // The fault trace on the map, 20 m below the top of the box: ten
    // points and two dip measurements, or one trace with its dips.
    let top: Vec<DVec3> = (0..10)
        .map(|k| DVec3::new(fault_x(-20.0), 200.0 + 400.0 * k as f64, -20.0))
        .collect();
    let dip = || Attitude::from_dip_direction(FAULT_DIP, 90.0, Polarity::Normal).unwrap();
    if as_trace {
        d.traces.push(Trace {
            name: "F1".into(),
            kind: TraceKind::Fault,
            support: Support::Map,
            dips: vec![(0..10)
                .map(|k| {
                    (k % 5 == 2).then_some(TraceDip {
                        dip: FAULT_DIP,
                        dip_direction: 90.0,
                    })
                })
                .collect()],
            polylines: vec![top],
            uncertainty: 0.0,
            provenance: Provenance::object("faults.pl", "F1", 1),
        });
    } else {
        for (k, &p) in top.iter().enumerate() {
            d.points.push(PointObservation {
                position: p,
                kind: PointKind::Fault("F1".into()),
                provenance: prov("faults.csv", k as u64 + 2),
            });
        }
        for k in [2, 7] {
            d.orientations.push(Orientation {
                position: top[k],
                attitude: dip(),
                target: OrientationTarget::Fault("F1".into()),
                provenance: prov("fault_orientations.csv", k as u64),
            });
        }
    }
    // Two sections across the fault, each contact drawn up to the fault,
    // and flat bedding measured in both blocks.
    let mut n = 0;
    for y in [1000.0, 3000.0] {
        for (x0, x1, z) in [
            (0.0, fault_x(-800.0) - 50.0, -800.0),
            (fault_x(-1200.0) + 50.0, L, -1200.0),
        ] {
            n += 1;
            let k = ((x1 - x0) / 100.0).ceil() as usize;
            d.traces.push(Trace {
                name: format!("contact {n}"),
                kind: TraceKind::Contact(Contact::new(a, b).unwrap()),
                support: Support::Section {
                    start: DVec2::new(0.0, y),
                    end: DVec2::new(L, y),
                },
                polylines: vec![(0..=k)
                    .map(|i| DVec3::new(x0 + (x1 - x0) * i as f64 / k as f64, y, z))
                    .collect()],
                dips: vec![],
                uncertainty: 0.0,
                provenance: Provenance::object("sections.pl", format!("contact {n}"), n),
            });
            d.orientations.push(Orientation {
                position: DVec3::new(0.5 * (x0 + x1), y, z),
                attitude: Attitude::from_dip_direction(0.0, 0.0, Polarity::Normal).unwrap(),
                target: OrientationTarget::Formation(a),
                provenance: Provenance::line("bedding.csv", n + 1),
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

fn model(interpolate: bool, as_trace: bool) -> (Reconstruction, FormationId, String) {
    let (d, a) = data(as_trace);
    let mut cfg = Config {
        step: Some(STEP),
        ..Config::default()
    };
    cfg.interpolation.enabled = interpolate;
    let (disc, r) = columns::build(&d, &cfg, terrane::reconstruct::Config::default().backend);
    (r, a, disc.interpolation.display(&disc.formations))
}

/// Area of the model's fault faces, and the distance of their vertices to
/// the true fault plane (median, max).
fn fault_faces(r: &Reconstruction) -> (f64, f64, f64) {
    let m = &r.model();
    let n = DVec3::new(1.0, 0.0, 0.3).normalize();
    let mut area = 0.0;
    let mut dist = Vec::new();
    for f in m.topology().faces() {
        if *m.attributes().face_kind.get(f) != FaceKind::Fault {
            continue;
        }
        area += m.face_area(f).unwrap();
        for v in m.topology().face_vertices(f) {
            let p = m.world_position(v).unwrap();
            dist.push((p - DVec3::new(2000.0, 0.0, 0.0)).dot(n).abs());
        }
    }
    dist.sort_by(f64::total_cmp);
    if dist.is_empty() {
        return (0.0, f64::NAN, f64::NAN);
    }
    (area, dist[dist.len() / 2], dist[dist.len() - 1])
}

/// The model's A/B contact depth in the column at (x, y).
fn contact_depth(r: &Reconstruction, a: FormationId, x: f64, y: f64) -> f64 {
    columns::boundary_z(r, a, (x, y), (-400.0, -1600.0), 1e-2)
}

fn check_fault_surface(as_trace: bool) {
    // The true fault within the box: 4 km along strike, 2 km deep at a
    // dip of 73.3°.
    let true_area = L * 2000.0 / FAULT_DIP.to_radians().sin();
    let (raw, _, _) = model(false, as_trace);
    let (raw_area, _, _) = fault_faces(&raw);
    let (r, a, report) = model(true, as_trace);
    let (area, median, max) = fault_faces(&r);
    eprintln!(
        "{report}\nfault area: {:.2} km² (raw {:.2}, truth {:.2}); distance to the plane median {median:.1} m, max {max:.1} m",
        area / 1e6,
        raw_area / 1e6,
        true_area / 1e6
    );
    assert!(
        report.contains("fault F1: surface from 10 point(s) and 2 orientation(s)"),
        "{report}"
    );
    // The 2001 rules make a small pair at each point, or a strip of pairs
    // along the trace at the top of the box; the interpolated
    // surface covers most of the fault (it stops half a step inside the
    // box and under the pairs of the two points nearest each end).
    assert!(raw_area < 0.5 * true_area, "{raw_area}");
    assert!(area > 0.7 * true_area && area < 1.1 * true_area, "{area}");
    // Its faces lie on the plane: the bisectors of pairs ±δ about the
    // field's zero level, which the data fix to within the grid's
    // resolution (half a step).
    assert!(median < 0.25 * STEP && max < STEP, "{median} {max}");
    // The series' field is cut by the fault: between the sections, 300 m
    // from the fault on either side, each block keeps its own depth.
    for (x, z) in [
        (fault_x(-800.0) - 300.0, -800.0),
        (fault_x(-1200.0) + 300.0, -1200.0),
    ] {
        let got = contact_depth(&r, a, x, 2000.0);
        assert!((got - z).abs() < 0.25 * STEP, "at x = {x}: {got} vs {z}");
        assert_eq!(contact_z(x, z), z);
    }
}

#[test]
fn fault_points_and_orientations_make_a_fault_surface() {
    check_fault_surface(false);
}

#[test]
fn a_fault_trace_with_dips_makes_a_fault_surface() {
    check_fault_surface(true);
}
