//! GemPy and LoopStructural CSV readers: fixtures, aliases, separators,
//! round trips and every bad-input case.

use glam::DVec3;
use terrane::data::{
    Formation, FormationId, FormationKind, FormationTable, OrientationTarget, PointKind, Polarity,
    ValueError,
};
use terrane::io::gempy::{
    read_gempy, read_gempy_str, write_gempy_orientations, write_gempy_points, OrientationColumns,
};
use terrane::io::loopstructural::{read_loopstructural, read_loopstructural_str, LoopConfig};
use terrane::io::CsvError;

fn table() -> (FormationTable, [FormationId; 4]) {
    let mut t = FormationTable::new();
    t.insert(Formation::new("Air").with_kind(FormationKind::Exterior))
        .unwrap();
    let cover = t.insert(Formation::new("Cover").with_age(1)).unwrap();
    let sand = t.insert(Formation::new("Sandstone").with_age(2)).unwrap();
    let shale = t.insert(Formation::new("Shale").with_age(3)).unwrap();
    let granite = t.insert(Formation::new("Granite").with_age(4)).unwrap();
    let _ = cover;
    (t, [cover, sand, shale, granite])
}

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

#[test]
fn gempy_points_fixture() {
    let (t, [_, sand, shale, granite]) = table();
    let d = read_gempy(&data("gempy_points.csv"), &t).unwrap();
    assert_eq!(d.points.len(), 6);
    let p = &d.points[1];
    assert_eq!(p.position, DVec3::new(548500.5, 7820500.25, -60.0));
    // GemPy points mark the base of their formation.
    match p.kind {
        PointKind::Contact(c) => assert_eq!((c.above, c.below), (sand, shale)),
        ref k => panic!("{k:?}"),
    }
    match d.points[3].kind {
        PointKind::Contact(c) => assert_eq!((c.above, c.below), (shale, granite)),
        ref k => panic!("{k:?}"),
    }
    assert_eq!(p.provenance.line, Some(3));
    assert!(p.provenance.file.ends_with("gempy_points.csv"));
}

#[test]
fn gempy_orientations_fixture_and_aliases() {
    let (t, [_, sand, _, _]) = table();
    let d = read_gempy(&data("gempy_orientations.csv"), &t).unwrap();
    assert_eq!(d.orientations.len(), 2);
    let o = &d.orientations[0];
    let n = o.attitude.normal;
    let (s, c) = (10f64.to_radians().sin(), 10f64.to_radians().cos());
    assert!((n - DVec3::new(s, 0.0, c)).length() < 1e-12);
    assert_eq!(o.target, OrientationTarget::Formation(sand));

    // `;` separator, decimal commas, lower-case x/y/z, `surface`, `G_x`.
    let d = read_gempy(&data("gempy_orientations_semicolon.csv"), &t).unwrap();
    let o = &d.orientations[0];
    assert_eq!(o.position, DVec3::new(548300.0, 7820300.0, -55.5));
    let g = DVec3::new(0.1, 0.0, 0.99).normalize();
    assert!((o.attitude.normal - g).length() < 1e-12);

    // `gradient_x` aliases and `Formation`.
    let d = read_gempy_str(
        "g.csv",
        "X,Y,Z,gradient_x,gradient_y,gradient_z,Formation\n0,0,0,0,0,-2,Shale\n",
        &t,
    )
    .unwrap();
    assert_eq!(d.orientations[0].attitude.polarity, Polarity::Overturned);
    assert_eq!(d.orientations[0].attitude.normal, DVec3::Z);
    // Missing polarity defaults to +1, as in GemPy.
    let d = read_gempy_str("g.csv", "X,Y,Z,azimuth,dip,surface\n0,0,0,0,0,Shale\n", &t).unwrap();
    assert_eq!(d.orientations[0].attitude.polarity, Polarity::Normal);
    // Azimuth 360 (due north, as map2loop exports write it) reads as 0.
    let d = read_gempy_str(
        "g.csv",
        "X,Y,Z,azimuth,dip,polarity,surface\n0,0,0,360,30,1,Shale\n",
        &t,
    )
    .unwrap();
    let north = DVec3::new(0.0, 30f64.to_radians().sin(), 30f64.to_radians().cos());
    assert!((d.orientations[0].attitude.normal - north).length() < 1e-12);
}

#[test]
fn gempy_round_trip() {
    let (t, _) = table();
    let pts = read_gempy(&data("gempy_points.csv"), &t).unwrap();
    let text = write_gempy_points(&pts).unwrap();
    let back = read_gempy_str("back.csv", &text, &t).unwrap();
    assert_eq!(back.points.len(), pts.points.len());
    for (a, b) in pts.points.iter().zip(&back.points) {
        assert_eq!(a.position, b.position);
        assert_eq!(a.kind, b.kind);
    }
    let ors = read_gempy(&data("gempy_orientations.csv"), &t).unwrap();
    for cols in [OrientationColumns::Gradient, OrientationColumns::Angles] {
        let text = write_gempy_orientations(&ors, cols).unwrap();
        let back = read_gempy_str("back.csv", &text, &t).unwrap();
        assert_eq!(back.orientations.len(), 2);
        for (a, b) in ors.orientations.iter().zip(&back.orientations) {
            assert_eq!(a.position, b.position);
            assert_eq!(a.target, b.target);
            assert_eq!(a.attitude.polarity, b.attitude.polarity);
            assert!((a.attitude.normal - b.attitude.normal).length() < 1e-14);
        }
    }
}

fn gempy_err(text: &str) -> CsvError {
    let (t, _) = table();
    read_gempy_str("bad.csv", text, &t).unwrap_err()
}

#[test]
fn gempy_bad_input() {
    assert!(matches!(gempy_err(""), CsvError::Empty { ref file, .. } if file == "bad.csv"));
    assert!(matches!(gempy_err("\n\n"), CsvError::Empty { .. }));
    match gempy_err("X,Y,formation\n1,2,Shale\n") {
        CsvError::MissingColumn { line, field, .. } => assert_eq!((line, field.as_str()), (1, "Z")),
        e => panic!("{e}"),
    }
    match gempy_err("X,Y,Z,formation\n1,2,3,Shale\n1,2,abc,Shale\n") {
        CsvError::BadNumber {
            line, field, text, ..
        } => {
            assert_eq!((line, field.as_str(), text.as_str()), (3, "Z", "abc"))
        }
        e => panic!("{e}"),
    }
    match gempy_err("X,Y,Z,formation\nNaN,2,3,Shale\n") {
        CsvError::Value {
            line: 2,
            field,
            source: ValueError::NotFinite,
            ..
        } => {
            assert_eq!(field, "X")
        }
        e => panic!("{e}"),
    }
    match gempy_err("X,Y,Z,formation\n1,2,3,Shael\n") {
        CsvError::Value {
            line: 2,
            field,
            source: ValueError::UnknownFormation { name, .. },
            ..
        } => {
            assert_eq!((field.as_str(), name.as_str()), ("formation", "Shael"))
        }
        e => panic!("{e}"),
    }
    match gempy_err("X,Y,Z,formation\n1,2,3,Granite\n") {
        CsvError::NoFormationBelow {
            line: 2, formation, ..
        } => assert_eq!(formation, "Granite"),
        e => panic!("{e}"),
    }
    let o = "X,Y,Z,azimuth,dip,polarity,formation\n";
    match gempy_err(&format!("{o}1,2,3,10,95,1,Shale\n")) {
        CsvError::Value {
            line: 2,
            field,
            source: ValueError::DipOutOfRange(d),
            ..
        } => {
            assert_eq!((field.as_str(), d), ("dip", 95.0))
        }
        e => panic!("{e}"),
    }
    match gempy_err(&format!("{o}1,2,3,361,45,1,Shale\n")) {
        CsvError::Value {
            field,
            source: ValueError::AzimuthOutOfRange(a),
            ..
        } => {
            assert_eq!((field.as_str(), a), ("azimuth", 361.0))
        }
        e => panic!("{e}"),
    }
    match gempy_err(&format!("{o}1,2,3,10,45,0.5,Shale\n")) {
        CsvError::Value {
            field,
            source: ValueError::PolarityNotUnit(p),
            ..
        } => {
            assert_eq!((field.as_str(), p), ("polarity", 0.5))
        }
        e => panic!("{e}"),
    }
    match gempy_err("X,Y,Z,G_x,G_y,G_z,formation\n1,2,3,0,0,0,Shale\n") {
        CsvError::Value {
            field,
            source: ValueError::ZeroVector,
            ..
        } => assert_eq!(field, "G_x"),
        e => panic!("{e}"),
    }
    match gempy_err("X,Y,Z,formation\n1,2,3\n") {
        CsvError::Malformed { line: 2, .. } => {}
        e => panic!("{e}"),
    }
    match gempy_err("X,Y,Z,formation\n1,2,3,\n") {
        CsvError::MissingValue { line: 2, field, .. } => assert_eq!(field, "formation"),
        e => panic!("{e}"),
    }
    // Messages name file, line and field.
    let msg = gempy_err("X,Y,Z,formation\n1,2,x,Shale\n").to_string();
    assert!(
        msg.starts_with("bad.csv:2:") && msg.contains("`Z`"),
        "{msg}"
    );
}

fn loop_cfg(t: &FormationTable) -> LoopConfig {
    LoopConfig {
        feature: Some("strati".into()),
        horizons: vec![
            (t.id("Sandstone").unwrap(), 100.0),
            (t.id("Shale").unwrap(), 0.0),
        ],
        faults: vec!["F1".into()],
        interfaces: vec![(1, t.id("Shale").unwrap())],
        increasing_up: true,
    }
}

#[test]
fn loopstructural_fixture() {
    let (t, [_, sand, shale, granite]) = table();
    let d = read_loopstructural(&data("loop.csv"), &t, &loop_cfg(&t)).unwrap();
    let kinds: Vec<&PointKind> = d.points.iter().map(|p| &p.kind).collect();
    assert_eq!(kinds.len(), 5);
    assert!(matches!(kinds[0], PointKind::Contact(c) if c.above == sand && c.below == shale));
    assert_eq!(*kinds[1], PointKind::Inside(shale));
    assert!(matches!(kinds[2], PointKind::Contact(c) if c.above == shale && c.below == granite));
    assert_eq!(*kinds[3], PointKind::Fault("F1".into()));
    assert!(matches!(kinds[4], PointKind::Contact(c) if c.above == shale && c.below == granite));
    // nx row, strike/dip row, fault gradient row.
    assert_eq!(d.orientations.len(), 3);
    assert_eq!(d.orientations[0].attitude.normal, DVec3::Z);
    assert_eq!(
        d.orientations[0].target,
        OrientationTarget::Series("strati".into())
    );
    // strike 0 dip 20 (RHR) dips east.
    let n = d.orientations[1].attitude.normal;
    let (s, c) = (20f64.to_radians().sin(), 20f64.to_radians().cos());
    assert!((n - DVec3::new(s, 0.0, c)).length() < 1e-12);
    assert_eq!(
        d.orientations[2].target,
        OrientationTarget::Fault("F1".into())
    );
    assert_eq!(d.tangents.len(), 1);
    assert_eq!(d.tangents[0].direction, DVec3::X);
    // The leading index column is ignored, and lines are counted.
    assert_eq!(d.points[0].provenance.line, Some(2));
}

#[test]
fn loopstructural_value_mapping() {
    let (t, [_, sand, shale, granite]) = table();
    let cfg = loop_cfg(&t);
    let row = |v: f64| format!("X,Y,Z,feature_name,val\n0,0,0,strati,{v}\n");
    let kind = |v: f64| {
        read_loopstructural_str("l.csv", &row(v), &t, &cfg).map(|d| d.points[0].kind.clone())
    };
    assert_eq!(kind(50.0).unwrap(), PointKind::Inside(shale));
    assert_eq!(kind(-10.0).unwrap(), PointKind::Inside(granite));
    // Above the base of Sandstone lies Sandstone only up to its (unknown)
    // top: Cover is younger, so the value cannot be mapped.
    assert!(matches!(
        kind(150.0),
        Err(CsvError::UnmappedValue { line: 2, .. })
    ));
    // A value written with rounding noise still hits its horizon.
    assert!(matches!(kind(100.00000000000001).unwrap(), PointKind::Contact(c) if c.above == sand));
    // Decreasing field.
    let down = LoopConfig {
        horizons: vec![(sand, -100.0), (shale, 0.0)],
        increasing_up: false,
        ..cfg.clone()
    };
    let d = read_loopstructural_str("l.csv", &row(-50.0), &t, &down).unwrap();
    assert_eq!(d.points[0].kind, PointKind::Inside(shale));
    // Non-monotonic horizons are rejected by validate().
    let bad = LoopConfig {
        horizons: vec![(sand, 0.0), (shale, 100.0)],
        ..cfg
    };
    assert!(bad.validate(&t).unwrap_err().contains("Sandstone"));
}

fn loop_err(text: &str) -> CsvError {
    let (t, _) = table();
    read_loopstructural_str("bad.csv", text, &t, &loop_cfg(&t)).unwrap_err()
}

#[test]
fn loopstructural_bad_input() {
    assert!(matches!(loop_err(""), CsvError::Empty { .. }));
    match loop_err("X,Y,Z,val\n0,0,0,1\n") {
        CsvError::MissingColumn { field, .. } => assert_eq!(field, "feature_name"),
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name\n0,0,0,strati\n") {
        CsvError::MissingColumn { field, .. } => assert_eq!(field, "val"),
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name,nx,ny\n0,0,0,strati,1,0\n") {
        CsvError::MissingColumn { field, .. } => assert_eq!(field, "nz"),
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name,val\n0,0,0,other,1\n") {
        CsvError::UnknownFeature {
            line: 2, feature, ..
        } => assert_eq!(feature, "other"),
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name,val\n0,0,inf,strati,1\n") {
        CsvError::Value {
            field,
            source: ValueError::NotFinite,
            ..
        } => assert_eq!(field, "Z"),
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name,val\n0,0,0,strati,1..2\n") {
        CsvError::BadNumber { field, .. } => assert_eq!(field, "val"),
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name,strike,dip\n0,0,0,strati,10,100\n") {
        CsvError::Value {
            field,
            source: ValueError::DipOutOfRange(_),
            ..
        } => assert_eq!(field, "dip"),
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name,strike,dip\n0,0,0,strati,400,10\n") {
        CsvError::Value {
            field,
            source: ValueError::AzimuthOutOfRange(_),
            ..
        } => {
            assert_eq!(field, "strike")
        }
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name,gx,gy,gz,polarity\n0,0,0,strati,0,0,1,2\n") {
        CsvError::Value {
            field,
            source: ValueError::PolarityNotUnit(_),
            ..
        } => {
            assert_eq!(field, "polarity")
        }
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name,gx,gy,gz\n0,0,0,strati,0,,1\n") {
        CsvError::MissingValue { field, .. } => assert_eq!(field, "gy"),
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name,val,gx,gy,gz\n0,0,0,strati,,,,\n") {
        CsvError::EmptyRow { line: 2, .. } => {}
        e => panic!("{e}"),
    }
    match loop_err("X,Y,Z,feature_name,interface\n0,0,0,strati,7\n") {
        CsvError::UnmappedValue { field, .. } => assert_eq!(field, "interface"),
        e => panic!("{e}"),
    }
}
