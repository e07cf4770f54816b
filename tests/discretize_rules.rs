//! Each discretisation rule on a hand-made case with its exact sites.

use glam::{DVec2, DVec3};
use terrane::data::{
    Attitude, Contact, DrillHole, Formation, FormationId, GeoData, InterpretedSurface, Interval,
    ModelExtent, Orientation, OrientationTarget, PointKind, PointObservation, Polarity, Provenance,
    SourceId, SourceInfo, Support, SurfaceKind, Trace, TraceDip, TraceKind, TriSurface,
};
use terrane::discretize::{discretize, Config, DiscretizeError, Rule, Site};
use terrane::geom::Aabb;

fn three() -> (GeoData, FormationId, FormationId, FormationId) {
    let mut d = GeoData::default();
    let a = d.formations.insert(Formation::new("A")).unwrap();
    let b = d.formations.insert(Formation::new("B")).unwrap();
    let c = d.formations.insert(Formation::new("C")).unwrap();
    (d, a, b, c)
}

/// The 2001 rules alone: no interpolated sites between the data (those
/// are tested in `tests/interpolate.rs`).
fn cfg(step: f64, delta: f64) -> Config {
    let mut c = Config {
        step: Some(step),
        delta: Some(delta),
        exterior: false,
        ..Config::default()
    };
    c.interpolation.enabled = false;
    c
}

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-12
}

fn section_trace(c: Contact, line: Vec<DVec3>, dips: Vec<Vec<Option<TraceDip>>>) -> Trace {
    Trace {
        name: "t".into(),
        kind: TraceKind::Contact(c),
        support: Support::Section {
            start: DVec2::new(0.0, 0.0),
            end: DVec2::new(100.0, 0.0),
        },
        polylines: vec![line],
        dips,
        uncertainty: 0.0,
        provenance: Provenance::object("s.pl", "t", 3),
    }
}

fn sites_of(sites: &[Site], rule: Rule) -> Vec<&Site> {
    sites.iter().filter(|s| s.rule == rule).collect()
}

#[test]
fn drill_hole_rule_a_exact_sites_and_pairs() {
    let (mut d, a, b, c) = three();
    let iv = |from, to, f, line| Interval {
        from,
        to,
        formation: f,
        provenance: Provenance::line("i.csv", line),
    };
    d.drill_holes.push(DrillHole {
        id: "H".into(),
        collar: DVec3::new(500_000.0, 7_000_000.0, 50.0),
        survey: vec![],
        // Two touching A intervals merge into one run; C is 1 thick < 2δ.
        intervals: vec![
            iv(0.0, 4.0, a, 2),
            iv(4.0, 8.0, a, 3),
            iv(8.0, 20.0, b, 4),
            iv(20.0, 21.0, c, 5),
            iv(21.0, 30.0, b, 6),
        ],
        provenance: Provenance::line("c.csv", 2),
    });
    let r = discretize(&d, &cfg(4.0, 1.0)).unwrap();
    // Runs [0, 8] A, [8, 20] B, [20, 21] C, [21, 30] B; depths from + δ ..= to − δ
    // in equal pieces of at most 4; the thin C run gets its middle.
    let depths = [
        1.0,
        4.0,
        7.0,
        9.0,
        9.0 + 10.0 / 3.0,
        9.0 + 20.0 / 3.0,
        19.0,
        20.5,
        22.0,
        25.5,
        29.0,
    ];
    let forms = [a, a, a, b, b, b, b, c, b, b, b];
    assert_eq!(r.sites.len(), depths.len());
    for ((s, dz), f) in r.sites.iter().zip(depths).zip(forms) {
        assert!((s.position.z - (50.0 - dz)).abs() < 1e-12, "{s:?} vs {dz}");
        assert_eq!(s.formation, f);
    }
    assert!(r
        .sites
        .iter()
        .all(|s| s.position.x == 500_000.0 && s.rule == Rule::DrillHole));
    assert_eq!(r.sites[0].observation.to_string(), "i.csv:2");
    assert_eq!(r.sites[3].observation.to_string(), "i.csv:4");
    // Consecutive sites along the hole are Delaunay neighbours.
    assert_eq!(r.report.adjacency.unwrap().percent(), 100.0);
    // The C run between two contacts is thinner than 2δ = 2.
    assert!(r
        .report
        .thin
        .iter()
        .any(|t| t.formation == c && t.thickness == 1.0));
}

#[test]
fn drill_hole_follows_the_desurveyed_path() {
    let (mut d, a, b, _) = three();
    d.drill_holes.push(DrillHole {
        id: "H".into(),
        collar: DVec3::ZERO,
        survey: vec![
            terrane::data::SurveyStation {
                depth: 0.0,
                azimuth: 90.0,
                dip: -60.0,
            },
            terrane::data::SurveyStation {
                depth: 50.0,
                azimuth: 90.0,
                dip: -30.0,
            },
        ],
        intervals: vec![
            Interval {
                from: 0.0,
                to: 20.0,
                formation: a,
                provenance: Provenance::line("i", 2),
            },
            Interval {
                from: 20.0,
                to: 50.0,
                formation: b,
                provenance: Provenance::line("i", 3),
            },
        ],
        provenance: Provenance::line("c", 2),
    });
    let r = discretize(&d, &cfg(5.0, 0.5)).unwrap();
    let h = &d.drill_holes[0];
    assert!(close(r.sites[0].position, h.position_at(0.5)));
    let pair: Vec<DVec3> = r
        .sites
        .iter()
        .filter(|s| (s.position - h.position_at(20.0)).length() < 0.6)
        .map(|s| s.position)
        .collect();
    assert_eq!(pair.len(), 2);
    assert!(close(pair[0], h.position_at(19.5)) && close(pair[1], h.position_at(20.5)));
}

#[test]
fn section_trace_rule_b_pairs_in_the_section_plane() {
    let (mut d, a, b, _) = three();
    let c = Contact::new(a, b).unwrap();
    // A trace dipping 45° in an E–W section, drawn from west to east and
    // going down: `above` (A) is on its left, i.e. up and to the east.
    d.traces.push(section_trace(
        c,
        vec![DVec3::new(0.0, 0.0, 0.0), DVec3::new(8.0, 0.0, -6.0)],
        vec![],
    ));
    let r = discretize(&d, &cfg(5.0, 0.5)).unwrap();
    assert_eq!(r.sites.len(), 6);
    let t = DVec3::new(0.8, 0.0, -0.6);
    let left = DVec3::new(0.6, 0.0, 0.8);
    for (i, s) in [0.0, 5.0, 10.0].into_iter().enumerate() {
        let base = t * s;
        assert!(
            close(r.sites[2 * i].position, base + left * 0.5),
            "{:?}",
            r.sites[2 * i]
        );
        assert_eq!(r.sites[2 * i].formation, a);
        assert!(close(r.sites[2 * i + 1].position, base - left * 0.5));
        assert_eq!(r.sites[2 * i + 1].formation, b);
        assert_eq!(r.sites[2 * i].rule, Rule::Trace);
        assert_eq!(r.sites[2 * i].position.y, 0.0);
    }
}

#[test]
fn map_trace_rule_b_pairs_are_horizontal_and_uncertainty_widens_delta() {
    let (mut d, a, b, _) = three();
    let c = Contact::new(a, b).unwrap();
    d.sources.push(SourceInfo {
        path: "t.pl".into(),
        format: "gocad".into(),
        step: Some(20.0),
        uncertainty: 2.0,
        delta: None,
        adaptive: None,
        k: None,
        kappa: None,
        shift: None,
    });
    let mut prov = Provenance::object("t.pl", "t", 1);
    prov.source = Some(SourceId(0));
    d.traces.push(Trace {
        name: "t".into(),
        kind: TraceKind::Contact(c),
        support: Support::Map,
        polylines: vec![vec![DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.0, 10.0, 7.0)]],
        dips: vec![],
        uncertainty: 0.0,
        provenance: prov,
    });
    // Rule (e): δ = max(precise δ, uncertainty) = 2; the pair is 2δ apart.
    let r = discretize(&d, &cfg(3.0, 0.1)).unwrap();
    assert_eq!(r.sites.len(), 4);
    assert!(close(r.sites[0].position, DVec3::new(-2.0, 0.0, 5.0)));
    assert!(close(r.sites[1].position, DVec3::new(2.0, 0.0, 5.0)));
    assert!(close(r.sites[2].position, DVec3::new(-2.0, 10.0, 7.0)));
    assert_eq!((r.sites[0].formation, r.sites[1].formation), (a, b));
}

#[test]
fn corner_pairs_follow_the_bisector() {
    let (mut d, a, b, _) = three();
    let c = Contact::new(a, b).unwrap();
    let mut t = section_trace(
        c,
        vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(10.0, 0.0, 0.0),
            DVec3::new(10.0, 0.0, -10.0),
        ],
        vec![],
    );
    t.support = Support::Section {
        start: DVec2::ZERO,
        end: DVec2::X,
    };
    d.traces.push(t);
    let r = discretize(&d, &cfg(10.0, 1.0)).unwrap();
    let s = 0.5f64.sqrt();
    assert!(close(r.sites[2].position, DVec3::new(10.0 + s, 0.0, s)));
    assert!(close(r.sites[3].position, DVec3::new(10.0 - s, 0.0, -s)));
}

#[test]
fn oriented_trace_rule_d_pair_is_the_dip_normal_to_1e_12() {
    for (dip, az) in [(30.0, 90.0), (60.0, 270.0), (10.0, 45.0), (85.0, 180.0)] {
        let (mut d, a, b, _) = three();
        let c = Contact::new(a, b).unwrap();
        let td = Some(TraceDip {
            dip,
            dip_direction: az,
        });
        d.traces.push(section_trace(
            c,
            vec![DVec3::ZERO, DVec3::new(20.0, 0.0, 0.0)],
            vec![vec![td, td]],
        ));
        let r = discretize(&d, &cfg(5.0, 0.5)).unwrap();
        let n = Attitude::from_dip_direction(dip, az, Polarity::Normal)
            .unwrap()
            .normal;
        for p in r.sites.chunks(2) {
            assert_eq!(p[0].rule, Rule::Oriented);
            let dir = (p[0].position - p[1].position).normalize();
            assert!(
                (dir - n).length() < 1e-12 || (dir + n).length() < 1e-12,
                "{dir} vs {n}"
            );
            // A (above) is on the left of the trace in the section, i.e. up.
            assert!(dir.z > 0.0);
            assert!(((p[0].position - p[1].position).length() - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn measured_orientation_controls_a_trace_without_dips() {
    let (mut d, a, b, _) = three();
    let c = Contact::new(a, b).unwrap();
    let att = Attitude::from_dip_direction(40.0, 120.0, Polarity::Normal).unwrap();
    d.orientations.push(Orientation {
        position: DVec3::new(10.0, 0.0, 0.0),
        attitude: att,
        target: OrientationTarget::Formation(b),
        provenance: Provenance::line("o.csv", 2),
    });
    d.traces.push(section_trace(
        c,
        vec![DVec3::ZERO, DVec3::new(20.0, 0.0, 0.0)],
        vec![],
    ));
    let mut k = cfg(10.0, 0.5);
    k.trace.orientation_radius = Some(5.0);
    let r = discretize(&d, &k).unwrap();
    // Only the middle sample (10, 0, 0) is within 5 of the measurement.
    let rules: Vec<Rule> = r.sites.iter().map(|s| s.rule).collect();
    assert_eq!(
        rules,
        vec![
            Rule::Trace,
            Rule::Trace,
            Rule::Oriented,
            Rule::Oriented,
            Rule::Trace,
            Rule::Trace
        ]
    );
    let dir = (r.sites[2].position - r.sites[3].position).normalize();
    assert!((dir - att.normal).length() < 1e-12);
}

#[test]
fn surface_rule_c_vertices_and_interior_samples() {
    let (mut d, a, b, _) = three();
    let s = TriSurface {
        vertices: vec![
            DVec3::ZERO,
            DVec3::new(4.0, 0.0, 0.0),
            DVec3::new(4.0, 4.0, 0.0),
            DVec3::new(0.0, 4.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    };
    d.surfaces.push(InterpretedSurface {
        name: "s".into(),
        kind: SurfaceKind::Interface(Contact::new(a, b).unwrap()),
        mesh: s,
        provenance: Provenance::object("h.ts", "s", 1),
    });
    // Step 4: the diagonal (√32 > 4) is bisected once, giving the centre.
    let r = discretize(&d, &cfg(4.0, 0.25)).unwrap();
    let mut above: Vec<[f64; 3]> = r
        .sites
        .iter()
        .filter(|s| s.formation == a)
        .map(|s| s.position.to_array())
        .collect();
    above.sort_by(|x, y| x.partial_cmp(y).unwrap());
    assert_eq!(
        above,
        vec![
            [0.0, 0.0, 0.25],
            [0.0, 4.0, 0.25],
            [2.0, 2.0, 0.25],
            [4.0, 0.0, 0.25],
            [4.0, 4.0, 0.25]
        ]
    );
    assert!(r
        .sites
        .iter()
        .filter(|s| s.formation == b)
        .all(|s| s.position.z == -0.25));
    assert!(r.sites.iter().all(|s| s.rule == Rule::Surface));
    // Step 1: every edge of the sampled mesh is at most 1 long, vertices kept.
    let r = discretize(&d, &cfg(1.0, 0.1)).unwrap();
    let above: Vec<DVec3> = r
        .sites
        .iter()
        .filter(|s| s.formation == a)
        .map(|s| s.position)
        .collect();
    assert!(above.len() >= 25, "{}", above.len());
    for corner in [DVec3::new(0.0, 0.0, 0.1), DVec3::new(4.0, 4.0, 0.1)] {
        assert!(above.iter().any(|&p| close(p, corner)));
    }
    assert_eq!(r.report.adjacency.unwrap().percent(), 100.0);
}

fn dem(z: f64) -> TriSurface {
    TriSurface {
        vertices: vec![
            DVec3::new(-10.0, -10.0, z),
            DVec3::new(10.0, -10.0, z),
            DVec3::new(10.0, 10.0, z),
            DVec3::new(-10.0, 10.0, z),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

#[test]
fn map_surface_formation_below_exterior_above() {
    let (mut d, a, b, _) = three();
    let air = d
        .formations
        .insert(Formation::new("Air").with_kind(terrane::data::FormationKind::Exterior))
        .unwrap();
    d.surfaces.push(InterpretedSurface {
        name: "dem".into(),
        kind: SurfaceKind::Topography,
        mesh: dem(100.0),
        provenance: Provenance::object("dem.asc", "dem", 1),
    });
    // A N–S map trace at x = 0: A to the west (left), B to the east.
    d.traces.push(Trace {
        name: "t".into(),
        kind: TraceKind::Contact(Contact::new(a, b).unwrap()),
        support: Support::Map,
        polylines: vec![vec![
            DVec3::new(0.0, -10.0, 100.0),
            DVec3::new(0.0, 10.0, 100.0),
        ]],
        dips: vec![],
        uncertainty: 0.0,
        provenance: Provenance::object("t.pl", "t", 1),
    });
    let r = discretize(&d, &cfg(30.0, 0.5)).unwrap();
    let map = sites_of(&r.sites, Rule::Map);
    assert_eq!(map.len(), 8);
    for s in &map {
        if s.position.z > 100.0 {
            assert_eq!((s.formation, s.position.z), (air, 100.5));
        } else {
            assert_eq!(s.position.z, 99.5);
            assert_eq!(s.formation, if s.position.x < 0.0 { a } else { b });
        }
    }
    // No exterior row is added when the table has one.
    assert_eq!(r.formations.len(), 5);
}

#[test]
fn map_without_traces_makes_exterior_sites_and_says_so() {
    let (mut d, ..) = three();
    d.surfaces.push(InterpretedSurface {
        name: "dem".into(),
        kind: SurfaceKind::Topography,
        mesh: dem(0.0),
        provenance: Provenance::object("dem.asc", "dem", 1),
    });
    let r = discretize(&d, &cfg(30.0, 0.5)).unwrap();
    assert_eq!(r.sites.len(), 4);
    let ext = r.formations.id("exterior").unwrap();
    assert!(r
        .sites
        .iter()
        .all(|s| s.formation == ext && s.position.z == 0.5));
    assert_eq!(r.report.skipped.len(), 1);
}

#[test]
fn model_box_exterior_sites_on_the_faces() {
    let (mut d, a, ..) = three();
    d.points.push(PointObservation {
        position: DVec3::splat(5.0),
        kind: PointKind::Inside(a),
        provenance: Provenance::line("p", 2),
    });
    d.extent = Some(ModelExtent {
        bounds: Aabb {
            min: DVec3::ZERO,
            max: DVec3::splat(10.0),
        },
        crs: None,
    });
    let mut k = cfg(1.0, 0.1);
    k.exterior = true;
    k.box_exterior.step = Some(5.0);
    let r = discretize(&d, &k).unwrap();
    let ext = sites_of(&r.sites, Rule::Exterior);
    // 3×3×3 lattice minus its one interior node.
    assert_eq!(ext.len(), 26);
    let e = r.formations.id("exterior").unwrap();
    for s in ext {
        assert_eq!(s.formation, e);
        let on_face = s.position.to_array().iter().any(|&c| c == 0.0 || c == 10.0);
        assert!(on_face);
    }
}

#[test]
fn fault_trace_and_surface_sites_are_undetermined() {
    let (mut d, ..) = three();
    d.traces.push(Trace {
        name: "F1".into(),
        kind: TraceKind::Fault,
        support: Support::Map,
        polylines: vec![vec![DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0)]],
        dips: vec![],
        uncertainty: 0.0,
        provenance: Provenance::object("f.pl", "F1", 1),
    });
    d.surfaces.push(InterpretedSurface {
        name: "F2".into(),
        kind: SurfaceKind::Fault,
        mesh: dem(-50.0),
        provenance: Provenance::object("f.obj", "F2", 1),
    });
    let r = discretize(&d, &cfg(30.0, 1.0)).unwrap();
    let u = r.formations.id("undetermined").unwrap();
    assert_eq!(r.sites.len(), 4 + 8);
    assert!(r
        .sites
        .iter()
        .all(|s| s.formation == u && s.rule == Rule::Fault));
    // Map fault trace: horizontal pair, y = ±δ.
    assert!(close(r.sites[0].position, DVec3::new(0.0, 1.0, 0.0)));
    assert!(close(r.sites[1].position, DVec3::new(0.0, -1.0, 0.0)));
    // Fault sites never conflict, whatever their distance.
    assert!(r.report.conflicts.is_empty());
}

#[test]
fn points_inside_contact_with_orientation_and_without() {
    let (mut d, a, b, _) = three();
    let c = Contact::new(a, b).unwrap();
    d.points.push(PointObservation {
        position: DVec3::new(1.0, 2.0, 3.0),
        kind: PointKind::Inside(b),
        provenance: Provenance::line("p.csv", 2),
    });
    d.points.push(PointObservation {
        position: DVec3::ZERO,
        kind: PointKind::Contact(c),
        provenance: Provenance::line("p.csv", 3),
    });
    d.points.push(PointObservation {
        position: DVec3::new(100.0, 0.0, 0.0),
        kind: PointKind::Contact(c),
        provenance: Provenance::line("p.csv", 4),
    });
    // Overturned: younger rock (A) lies below the upward pole.
    let att = Attitude::from_dip_direction(20.0, 0.0, Polarity::Overturned).unwrap();
    d.orientations.push(Orientation {
        position: DVec3::new(0.5, 0.0, 0.0),
        attitude: att,
        target: OrientationTarget::Formation(a),
        provenance: Provenance::line("o.csv", 2),
    });
    let r = discretize(&d, &cfg(2.0, 0.5)).unwrap();
    assert_eq!(r.sites.len(), 3);
    assert_eq!((r.sites[0].rule, r.sites[0].formation), (Rule::Oriented, a));
    assert!(close(r.sites[0].position, -att.normal * 0.5));
    assert!(close(r.sites[1].position, att.normal * 0.5));
    assert_eq!(r.sites[1].formation, b);
    assert_eq!(
        (r.sites[2].rule, r.sites[2].position),
        (Rule::Point, DVec3::new(1.0, 2.0, 3.0))
    );
    // The lone contact point far from any orientation is reported, not guessed.
    assert_eq!(r.report.skipped.len(), 1);
    assert_eq!(r.report.skipped[0].observation.to_string(), "p.csv:4");
}

#[test]
fn conflicts_are_reported_with_both_provenances_and_kept() {
    let (mut d, a, b, c) = three();
    d.traces.push(section_trace(
        Contact::new(a, b).unwrap(),
        vec![DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0)],
        vec![],
    ));
    // A point said to be in C, 0.05 from an A site of the trace.
    d.points.push(PointObservation {
        position: DVec3::new(0.0, 0.0, 0.55),
        kind: PointKind::Inside(c),
        provenance: Provenance::line("p.csv", 9),
    });
    let r = discretize(&d, &cfg(10.0, 0.5)).unwrap();
    assert_eq!(r.sites.len(), 5);
    assert_eq!(r.report.conflicts.len(), 1);
    let k = &r.report.conflicts[0];
    let (x, y) = (&r.sites[k.first], &r.sites[k.second]);
    let provs = [x.observation.to_string(), y.observation.to_string()];
    assert!(provs.contains(&"p.csv:9".to_string()));
    assert!(provs.contains(&"s.pl:3 (object `t`)".to_string()));
    assert!((k.distance - 0.05).abs() < 1e-12);
    let text = r.report.display_with(&r.formations, &r.sites);
    assert!(
        text.contains("conflicts: 1") && text.contains("p.csv:9"),
        "{text}"
    );
}

#[test]
fn thin_unit_between_two_traces_is_warned() {
    let (mut d, a, b, c) = three();
    d.traces.push(section_trace(
        Contact::new(a, b).unwrap(),
        vec![DVec3::ZERO, DVec3::new(10.0, 0.0, 0.0)],
        vec![],
    ));
    let mut t2 = section_trace(
        Contact::new(b, c).unwrap(),
        vec![DVec3::new(0.0, 0.0, -0.6), DVec3::new(10.0, 0.0, -0.6)],
        vec![],
    );
    t2.provenance = Provenance::object("s.pl", "t2", 20);
    d.traces.push(t2);
    let r = discretize(&d, &cfg(5.0, 0.5)).unwrap();
    assert!(!r.report.thin.is_empty());
    let t = &r.report.thin[0];
    assert_eq!(t.formation, b);
    assert!((t.thickness - 0.6).abs() < 1e-12);
}

#[test]
fn bad_input_gives_typed_errors() {
    let (mut d, a, b, _) = three();
    let c = Contact::new(a, b).unwrap();
    let bad = |k: Config, d: &GeoData| discretize(d, &k).unwrap_err();
    let ok_trace = section_trace(c, vec![DVec3::ZERO, DVec3::X], vec![]);
    d.traces.push(ok_trace.clone());
    assert!(matches!(
        bad(cfg(0.0, 1.0), &d),
        DiscretizeError::NotPositive { field: "step", .. }
    ));
    assert!(matches!(
        bad(cfg(-1.0, 1.0), &d),
        DiscretizeError::NotPositive { field: "step", .. }
    ));
    assert!(matches!(
        bad(cfg(1.0, 0.0), &d),
        DiscretizeError::NotPositive { field: "delta", .. }
    ));
    assert!(matches!(
        bad(cfg(1.0, -2.0), &d),
        DiscretizeError::NotPositive { field: "delta", .. }
    ));
    let mut k = cfg(1.0, 1.0);
    k.pointcloud.k = 2;
    assert!(matches!(
        bad(k, &d),
        DiscretizeError::NeighbourCount { k: 2, .. }
    ));
    // A source whose step is not positive (built in code, past the reader).
    let mut d2 = d.clone();
    d2.sources.push(SourceInfo {
        path: "s.pl".into(),
        format: "gocad".into(),
        step: Some(-3.0),
        uncertainty: 0.0,
        delta: None,
        adaptive: None,
        k: None,
        kappa: None,
        shift: None,
    });
    d2.traces[0].provenance.source = Some(SourceId(0));
    let e = bad(cfg(1.0, 1.0), &d2);
    assert!(
        matches!(e, DiscretizeError::NotPositive { field: "step", value, .. } if value == -3.0),
        "{e}"
    );
    assert!(e.to_string().contains("s.pl:3"), "{e}");
    // Fewer than two (distinct) vertices.
    for line in [vec![DVec3::ZERO], vec![DVec3::X, DVec3::X], vec![]] {
        let mut d3 = d.clone();
        d3.traces[0].polylines = vec![line];
        assert!(matches!(
            bad(cfg(1.0, 1.0), &d3),
            DiscretizeError::TraceTooShort { .. }
        ));
    }
    // A section with coincident end points.
    let mut d4 = d.clone();
    d4.traces[0].support = Support::Section {
        start: DVec2::new(3.0, 4.0),
        end: DVec2::new(3.0, 4.0),
    };
    let e = bad(cfg(1.0, 1.0), &d4);
    assert!(matches!(e, DiscretizeError::SectionDegenerate { .. }));
    assert!(e.to_string().contains("s.pl:3"));
}

#[test]
fn utm_coordinates_keep_exact_offsets() {
    let (mut d, a, b, _) = three();
    let o = DVec3::new(548_123.0, 7_820_456.0, -1_000.0);
    let mut t = section_trace(
        Contact::new(a, b).unwrap(),
        vec![o, o + DVec3::new(10.0, 0.0, 0.0)],
        vec![],
    );
    t.support = Support::Section {
        start: o.truncate(),
        end: o.truncate() + DVec2::X,
    };
    d.traces.push(t);
    d.extent = Some(ModelExtent {
        bounds: Aabb {
            min: o - DVec3::splat(50.0),
            max: o + DVec3::splat(60.0),
        },
        crs: None,
    });
    let r = discretize(
        &d,
        &Config {
            step: Some(5.0),
            delta: Some(0.25),
            ..Config::default()
        },
    )
    .unwrap();
    assert_eq!(r.sites[0].position, o + DVec3::new(0.0, 0.0, 0.25));
    assert_eq!(r.report.adjacency.as_ref().unwrap().percent(), 100.0);
}
