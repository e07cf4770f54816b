//! A synthetic cross-section through dipping analytic layers, and PCA
//! normals on sampled analytic surfaces.

use glam::{DVec2, DVec3};
use terrane::data::{
    Attitude, Contact, DrillHole, Formation, FormationId, FormationKind, GeoData, Interval,
    ModelExtent, Orientation, OrientationTarget, PointKind, PointObservation, Polarity, Provenance,
    Support, Trace, TraceKind,
};
use terrane::discretize::pointcloud::pca_normals;
use terrane::discretize::{discretize, Config, Rule};
use terrane::geom::Aabb;

/// Contacts z = c − x·tan(20°): A above the first, then B, C, D.
const OFFSETS: [f64; 3] = [0.0, -12.0, -24.0];

fn plane_z(k: usize, x: f64) -> f64 {
    OFFSETS[k] - x * 20f64.to_radians().tan()
}

/// The analytic model: the number of contacts above the point.
fn formation_at(p: DVec3) -> usize {
    (0..3).filter(|&k| p.z < plane_z(k, p.x)).count()
}

fn section_data() -> (GeoData, Vec<FormationId>) {
    let mut d = GeoData::default();
    let ids: Vec<FormationId> = ["A", "B", "C", "D"]
        .iter()
        .map(|n| d.formations.insert(Formation::new(*n)).unwrap())
        .collect();
    for k in 0..3 {
        let line = vec![
            DVec3::new(0.0, 0.0, plane_z(k, 0.0)),
            DVec3::new(100.0, 0.0, plane_z(k, 100.0)),
        ];
        d.traces.push(Trace {
            name: format!("c{k}"),
            kind: TraceKind::Contact(Contact::new(ids[k], ids[k + 1]).unwrap()),
            support: Support::Section {
                start: DVec2::new(-10.0, 0.0),
                end: DVec2::new(110.0, 0.0),
            },
            polylines: vec![line],
            dips: vec![],
            uncertainty: 0.0,
            provenance: Provenance::object("section.pl", format!("c{k}"), 1 + 10 * k as u64),
        });
    }
    // The middle contact's attitude is measured once (dip 20° west).
    d.orientations.push(Orientation {
        position: DVec3::new(50.0, 0.0, plane_z(1, 50.0)),
        attitude: Attitude::from_dip_direction(20.0, 90.0, Polarity::Normal).unwrap(),
        target: OrientationTarget::Formation(ids[2]),
        provenance: Provenance::line("orient.csv", 2),
    });
    // A vertical hole at x = 70 logging every layer.
    let top = 10.0;
    let depth = |k: usize| top - plane_z(k, 70.0);
    let iv = |from, to, f: FormationId, line| Interval {
        from,
        to,
        formation: f,
        provenance: Provenance::line("intervals.csv", line),
    };
    d.drill_holes.push(DrillHole {
        id: "DH".into(),
        collar: DVec3::new(70.0, 0.0, top),
        survey: vec![],
        intervals: vec![
            iv(0.0, depth(0), ids[0], 2),
            iv(depth(0), depth(1), ids[1], 3),
            iv(depth(1), depth(2), ids[2], 4),
            iv(depth(2), depth(2) + 15.0, ids[3], 5),
        ],
        provenance: Provenance::line("collars.csv", 2),
    });
    d.extent = Some(ModelExtent {
        bounds: Aabb {
            min: DVec3::new(-60.0, -60.0, -120.0),
            max: DVec3::new(160.0, 60.0, 80.0),
        },
        crs: None,
    });
    (d, ids)
}

#[test]
fn every_site_agrees_with_the_analytic_model_and_adaptive_reaches_full_adjacency() {
    let (d, ids) = section_data();
    let base = Config {
        step: Some(40.0),
        delta: Some(0.5),
        ..Config::default()
    };
    let fixed = discretize(&d, &base).unwrap();
    let adaptive = discretize(
        &d,
        &Config {
            adaptive: true,
            max_refinements: 6,
            ..base
        },
    )
    .unwrap();
    for r in [&fixed, &adaptive] {
        let mut seen = 0;
        for s in &r.sites {
            let f = r.formations.get(s.formation).unwrap();
            if f.kind == FormationKind::Exterior {
                assert_eq!(s.rule, Rule::Exterior);
                continue;
            }
            let want = ids[formation_at(s.position)];
            assert_eq!(s.formation, want, "{s:?}");
            seen += 1;
        }
        assert!(seen > 20);
        assert!(r.report.conflicts.is_empty());
        assert!(r.report.thin.is_empty(), "{:?}", r.report.thin);
    }
    // The middle contact's sample near the measurement is oriented by it.
    assert!(fixed.sites.iter().any(|s| s.rule == Rule::Oriented));
    let before = fixed.report.adjacency.as_ref().unwrap();
    let after = adaptive.report.adjacency.as_ref().unwrap();
    assert!(
        before.percent() < 100.0,
        "step 40 across 12-thick layers should not be enough: {}",
        before.percent()
    );
    assert_eq!(
        after.percent(),
        100.0,
        "{}",
        adaptive.report.display(&adaptive.formations)
    );
    assert!(after.rounds >= 1);
    assert_eq!(after.initial_percent(), before.percent());
    assert!(adaptive.sites.len() > fixed.sites.len());
}

fn angle_deg(a: DVec3, b: DVec3) -> f64 {
    a.angle_between(b).to_degrees()
}

/// A deterministic jitter in [-0.5, 0.5).
fn jitter(i: usize) -> f64 {
    ((i as f64 * 0.618_033_988_749_895) % 1.0) - 0.5
}

#[test]
fn pca_normals_of_a_plane_within_two_degrees() {
    let truth = Attitude::from_dip_direction(35.0, 120.0, Polarity::Normal)
        .unwrap()
        .normal;
    let u = truth.any_orthonormal_vector();
    let v = truth.cross(u);
    let o = DVec3::new(548_000.0, 7_820_000.0, -500.0);
    let mut pts = Vec::new();
    for i in 0..15 {
        for j in 0..15 {
            let k = i * 15 + j;
            pts.push(
                o + u * (i as f64 * 10.0 + jitter(k) * 4.0)
                    + v * (j as f64 * 10.0 + jitter(k + 7) * 4.0),
            );
        }
    }
    let n = pca_normals(&pts, 12, |_| DVec3::Z);
    for x in n {
        assert!(angle_deg(x.unwrap(), truth) < 2.0);
    }
}

#[test]
fn pca_normals_of_a_sphere_cap_within_two_degrees() {
    let (c, r) = (DVec3::new(0.0, 0.0, -2000.0), 2000.0);
    let mut pts = Vec::new();
    for i in 0..25 {
        for j in 0..25 {
            let (x, y) = (-300.0 + i as f64 * 25.0, -300.0 + j as f64 * 25.0);
            let z = (r * r - x * x - y * y).sqrt();
            pts.push(c + DVec3::new(x, y, z));
        }
    }
    let n = pca_normals(&pts, 12, |_| DVec3::Z);
    for (p, x) in pts.iter().zip(n) {
        let truth = (*p - c).normalize();
        assert!(
            angle_deg(x.unwrap(), truth) < 2.0,
            "{}",
            angle_deg(x.unwrap(), truth)
        );
    }
}

#[test]
fn point_clouds_are_oriented_by_the_stratigraphic_order() {
    // Two horizons as point clouds: A/B at z ≈ 0 and B/C at z ≈ −20. The
    // younger formation of each contact lies on the positive side.
    let mut d = GeoData::default();
    let a = d.formations.insert(Formation::new("A")).unwrap();
    let b = d.formations.insert(Formation::new("B")).unwrap();
    let c = d.formations.insert(Formation::new("C")).unwrap();
    for (k, (z, contact)) in [
        (0.0, Contact::new(a, b).unwrap()),
        (-20.0, Contact::new(c, b).unwrap()),
    ]
    .into_iter()
    .enumerate()
    {
        for i in 0..8 {
            for j in 0..8 {
                let x = i as f64 * 10.0;
                let y = j as f64 * 10.0;
                d.points.push(PointObservation {
                    position: DVec3::new(x, y, z + 0.1 * x),
                    kind: PointKind::Contact(contact),
                    provenance: Provenance::line(format!("h{k}.csv"), 2 + (i * 8 + j) as u64),
                });
            }
        }
    }
    let r = discretize(
        &d,
        &Config {
            step: Some(10.0),
            delta: Some(0.5),
            exterior: false,
            ..Config::default()
        },
    )
    .unwrap();
    assert_eq!(r.sites.len(), 4 * 64);
    assert!(r.sites.iter().all(|s| s.rule == Rule::PointCloud));
    let truth = DVec3::new(-0.1, 0.0, 1.0).normalize();
    for p in r.sites.chunks(2) {
        // The first site of each pair is the younger formation, above.
        let dir = (p[0].position - p[1].position).normalize();
        assert!(angle_deg(dir, truth) < 2.0);
        let young = if p[0].formation == a { a } else { b };
        assert_eq!(p[0].formation, young);
    }
    assert!(r.report.skipped.is_empty());
}
