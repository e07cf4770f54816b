//! The data model: orientation conversions against hand-computed normals,
//! the formation table, the extent, and minimum-curvature desurveying.

use glam::DVec3;
use terrane::data::{
    Attitude, Contact, DrillHole, Formation, FormationKind, FormationTable, ModelExtent, Polarity,
    Provenance, Rgb, SurveyStation, ValueError,
};

fn close(a: DVec3, b: DVec3) -> bool {
    (a - b).length() < 1e-12
}

#[test]
fn dip_direction_gives_hand_computed_normals() {
    let s = 0.5f64.sqrt();
    // (dip, dip direction) → upward pole, computed by hand:
    // n = (sin δ sin α, sin δ cos α, cos δ).
    let cases = [
        (0.0, 0.0, DVec3::Z),
        (90.0, 0.0, DVec3::Y),
        (90.0, 90.0, DVec3::X),
        (45.0, 180.0, DVec3::new(0.0, -s, s)),
        (30.0, 90.0, DVec3::new(0.5, 0.0, 0.75f64.sqrt())),
        (60.0, 270.0, DVec3::new(-(0.75f64.sqrt()), 0.0, 0.5)),
        (45.0, 45.0, DVec3::new(0.5, 0.5, s)),
    ];
    for (dip, az, n) in cases {
        let a = Attitude::from_dip_direction(dip, az, Polarity::Normal).unwrap();
        assert!(close(a.normal, n), "dip {dip} az {az}: {} vs {n}", a.normal);
        assert!((a.normal.length() - 1.0).abs() < 1e-15);
        assert!((a.dip() - dip).abs() < 1e-9);
        if dip > 0.0 {
            assert!(
                (a.dip_direction() - az).abs() < 1e-9,
                "{}",
                a.dip_direction()
            );
        }
    }
}

#[test]
fn strike_right_hand_rule_dips_to_the_right() {
    // Strike 0 (north): the bed dips east, pole leans east.
    let a = Attitude::from_strike_rhr(30.0, 0.0, Polarity::Normal).unwrap();
    assert!(close(a.normal, DVec3::new(0.5, 0.0, 0.75f64.sqrt())));
    // Strike 270 (west): dips north (270 + 90 = 360 ≡ 0).
    let b = Attitude::from_strike_rhr(45.0, 270.0, Polarity::Normal).unwrap();
    let s = 0.5f64.sqrt();
    assert!(close(b.normal, DVec3::new(0.0, s, s)), "{}", b.normal);
    // Strike 135: dips toward 225 (south-west).
    let c = Attitude::from_strike_rhr(90.0, 135.0, Polarity::Normal).unwrap();
    assert!(close(c.normal, DVec3::new(-s, -s, 0.0)), "{}", c.normal);
}

#[test]
fn gradient_gives_unit_normal_and_polarity() {
    let a = Attitude::from_gradient(DVec3::new(3.0, 0.0, 4.0)).unwrap();
    assert!(close(a.normal, DVec3::new(0.6, 0.0, 0.8)));
    assert_eq!(a.polarity, Polarity::Normal);
    // Downward gradient: overturned; the normal is kept in the upper
    // hemisphere and the younging vector is the gradient direction.
    let b = Attitude::from_gradient(DVec3::new(0.0, -3.0, -4.0)).unwrap();
    assert!(close(b.normal, DVec3::new(0.0, 0.6, 0.8)));
    assert_eq!(b.polarity, Polarity::Overturned);
    assert!(close(b.younging(), DVec3::new(0.0, -0.6, -0.8)));
    // The GemPy identity G = polarity · n for angles.
    let c = Attitude::from_dip_direction(30.0, 90.0, Polarity::Overturned).unwrap();
    assert!(close(
        c.younging(),
        DVec3::new(-0.5, 0.0, -(0.75f64.sqrt()))
    ));
    let d = Attitude::from_gradient(c.younging()).unwrap();
    assert!(close(d.normal, c.normal));
    assert_eq!(d.polarity, c.polarity);
}

#[test]
fn orientation_values_are_checked() {
    assert_eq!(
        Attitude::from_dip_direction(91.0, 0.0, Polarity::Normal),
        Err(ValueError::DipOutOfRange(91.0))
    );
    assert_eq!(
        Attitude::from_dip_direction(-1.0, 0.0, Polarity::Normal),
        Err(ValueError::DipOutOfRange(-1.0))
    );
    // 360° is due north, as many exports write it (issue 16).
    assert_eq!(
        Attitude::from_dip_direction(10.0, 360.0, Polarity::Normal),
        Attitude::from_dip_direction(10.0, 0.0, Polarity::Normal)
    );
    assert_eq!(
        Attitude::from_dip_direction(10.0, 360.5, Polarity::Normal),
        Err(ValueError::AzimuthOutOfRange(360.5))
    );
    assert_eq!(
        Attitude::from_strike_rhr(10.0, -5.0, Polarity::Normal),
        Err(ValueError::AzimuthOutOfRange(-5.0))
    );
    assert_eq!(
        Attitude::from_dip_direction(f64::NAN, 0.0, Polarity::Normal),
        Err(ValueError::NotFinite)
    );
    assert_eq!(
        Attitude::from_gradient(DVec3::ZERO),
        Err(ValueError::ZeroVector)
    );
    assert_eq!(
        Polarity::from_f64(0.0),
        Err(ValueError::PolarityNotUnit(0.0))
    );
    assert_eq!(Polarity::from_f64(1.0), Ok(Polarity::Normal));
}

#[test]
fn formation_table_orders_by_age_and_rejects_duplicates() {
    let mut t = FormationTable::new();
    let air = t
        .insert(Formation::new("Air").with_kind(FormationKind::Exterior))
        .unwrap();
    let granite = t.insert(Formation::new("Granite").with_age(30)).unwrap();
    let cover = t.insert(Formation::new("Cover").with_age(10)).unwrap();
    let shale = t.insert(Formation::new("Shale").with_age(20)).unwrap();
    assert_eq!(t.stratigraphic_order(), vec![cover, shale, granite]);
    assert_eq!(t.older_neighbour(cover), Some(shale));
    assert_eq!(t.older_neighbour(granite), None);
    assert_eq!(t.younger_neighbour(cover), Some(air));
    assert_eq!(
        t.insert(Formation::new("Shale")),
        Err(ValueError::DuplicateFormation("Shale".into()))
    );
    assert_eq!(
        t.insert(Formation::new("X").with_density(-1.0)),
        Err(ValueError::BadDensity(-1.0))
    );
    match t.resolve("shale") {
        Err(ValueError::UnknownFormation { name, known }) => {
            assert_eq!(name, "shale");
            assert!(known.contains("Shale") && known.contains("Granite"));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        Contact::checked(shale, shale, "Shale"),
        Err(ValueError::SameFormationContact("Shale".into()))
    );
    // serde round trip of the attribute table.
    let json = toml::to_string(&Wrapper { t: t.clone() }).unwrap();
    let back: Wrapper = toml::from_str(&json).unwrap();
    assert_eq!(back.t, t);
}

#[derive(serde::Serialize, serde::Deserialize)]
struct Wrapper {
    t: FormationTable,
}

#[test]
fn palette_colours_are_distinct() {
    let cs: Vec<Rgb> = (0..8).map(Rgb::palette).collect();
    for i in 0..cs.len() {
        for j in i + 1..cs.len() {
            assert_ne!(cs[i], cs[j]);
        }
    }
    assert_eq!(Rgb::parse_hex("12345"), None);
    assert_eq!(Rgb::parse_hex("#zz0000"), None);
}

#[test]
fn extent_grows_by_margin_and_never_is_flat() {
    let e = ModelExtent::around(
        &[DVec3::new(0.0, 0.0, 5.0), DVec3::new(100.0, 50.0, 5.0)],
        0.1,
        Some("EPSG:2154".into()),
    )
    .unwrap();
    assert_eq!(e.bounds.min, DVec3::new(-10.0, -5.0, -5.0));
    assert_eq!(e.bounds.max, DVec3::new(110.0, 55.0, 15.0));
    assert_eq!(e.crs.as_deref(), Some("EPSG:2154"));
    assert!(ModelExtent::around(&[], 0.1, None).is_none());
}

fn hole(survey: Vec<SurveyStation>) -> DrillHole {
    DrillHole {
        id: "H".into(),
        collar: DVec3::new(1000.0, 2000.0, 300.0),
        survey,
        intervals: vec![],
        provenance: Provenance::line("c.csv", 2),
    }
}

#[test]
fn minimum_curvature_matches_hand_computation() {
    // Straight inclined hole: azimuth 90, dip -30 (down 30° toward east).
    let h = hole(vec![SurveyStation {
        depth: 0.0,
        azimuth: 90.0,
        dip: -30.0,
    }]);
    let p = h.position_at(100.0);
    let expect = DVec3::new(1000.0 + 100.0 * 0.75f64.sqrt(), 2000.0, 300.0 - 50.0);
    assert!((p - expect).length() < 1e-9, "{p}");

    // Quarter circle in the north-vertical plane: from vertical to
    // horizontal north over 157.08 m of hole: radius 100.
    let l = 100.0 * std::f64::consts::FRAC_PI_2;
    let h = hole(vec![
        SurveyStation {
            depth: 0.0,
            azimuth: 0.0,
            dip: -90.0,
        },
        SurveyStation {
            depth: l,
            azimuth: 0.0,
            dip: 0.0,
        },
    ]);
    let end = h.position_at(l);
    assert!(
        (end - DVec3::new(1000.0, 2100.0, 200.0)).length() < 1e-9,
        "{end}"
    );
    // Half-way along the arc: 45° round the circle.
    let mid = h.position_at(l / 2.0);
    let r = 100.0;
    let expect = DVec3::new(
        1000.0,
        2000.0 + r * (1.0 - std::f64::consts::FRAC_PI_4.cos()),
        300.0 - r * std::f64::consts::FRAC_PI_4.sin(),
    );
    assert!((mid - expect).length() < 1e-9, "{mid} vs {expect}");
    // Beyond the last station the hole goes straight on (north, horizontal).
    let beyond = h.position_at(l + 10.0);
    assert!((beyond - DVec3::new(1000.0, 2110.0, 200.0)).length() < 1e-9);
    // Each arc length equals the measured depth: sample the arc finely.
    let mut len = 0.0;
    let mut prev = h.position_at(0.0);
    for k in 1..=1000 {
        let p = h.position_at(l * k as f64 / 1000.0);
        len += (p - prev).length();
        prev = p;
    }
    assert!((len - l).abs() < 1e-3, "{len} vs {l}");
}

#[test]
fn vertical_hole_without_survey() {
    let h = hole(vec![]);
    assert_eq!(h.position_at(25.0), DVec3::new(1000.0, 2000.0, 275.0));
}
