//! Drill-hole CSVs: fixture, desurveying, and bad input.

use glam::DVec3;
use terrane::data::{Formation, FormationTable, ValueError};
use terrane::io::drillhole::{read_drillholes, read_drillholes_str};
use terrane::io::CsvError;

fn table() -> FormationTable {
    let mut t = FormationTable::new();
    for (i, n) in ["Cover", "Sandstone", "Shale", "Granite"]
        .iter()
        .enumerate()
    {
        t.insert(Formation::new(*n).with_age(i as i64)).unwrap();
    }
    t
}

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

#[test]
fn fixture_holes_are_desurveyed() {
    let t = table();
    let d = read_drillholes(
        &data("collars.csv"),
        Some(&data("surveys.csv")),
        &data("intervals.csv"),
        &t,
    )
    .unwrap();
    assert_eq!(d.drill_holes.len(), 2);
    let h1 = &d.drill_holes[0];
    assert_eq!(h1.id, "DH1");
    assert_eq!(h1.intervals.len(), 3);
    // DH1 is vertical: the Cover/Sandstone contact is 20 m below the collar.
    let c = h1.contacts();
    assert_eq!(c.len(), 2);
    assert!((c[0].0 - DVec3::new(548300.0, 7820300.0, -10.0)).length() < 1e-9);
    assert_eq!(c[0].1.above, t.id("Cover").unwrap());
    assert_eq!(c[0].1.below, t.id("Sandstone").unwrap());
    // DH2 bends from vertical toward the north-east: below 150 m it has
    // moved east and north equally, and less than the hole length down.
    let h2 = &d.drill_holes[1];
    assert_eq!(h2.survey.len(), 3);
    let p = h2.position_at(300.0);
    assert!((p.x - 548700.0 - (p.y - 7820700.0)).abs() < 1e-6);
    assert!(p.x > 548700.0 + 50.0);
    assert!(p.z > 12.0 - 300.0 && p.z < 12.0 - 200.0);
    assert_eq!(h2.intervals[1].provenance.line, Some(6));
}

#[test]
fn aliases_and_no_survey_file() {
    let t = table();
    let d = read_drillholes_str(
        ("c.csv", "HOLEID;East;North;RL\nA;10;20;30\n"),
        None,
        (
            "i.csv",
            "bhid,depth_from,depth_to,lith\nA,0,5,Cover\nA,5,9,Granite\n",
        ),
        &t,
    )
    .unwrap();
    let (p, _) = d.drill_holes[0].contacts()[0];
    assert_eq!(p, DVec3::new(10.0, 20.0, 25.0));
}

fn err(collars: &str, surveys: Option<&str>, intervals: &str) -> CsvError {
    read_drillholes_str(
        ("c.csv", collars),
        surveys.map(|s| ("s.csv", s)),
        ("i.csv", intervals),
        &table(),
    )
    .unwrap_err()
}

const C: &str = "hole_id,x,y,z\nA,0,0,0\n";
const I: &str = "hole_id,from,to,formation\nA,0,5,Cover\n";

#[test]
fn bad_input_names_file_line_and_field() {
    match err(
        C,
        None,
        "hole_id,from,to,formation\nA,0,5,Cover\nA,9,6,Shale\n",
    ) {
        CsvError::Value {
            file,
            line,
            field,
            source: ValueError::IntervalFromAfterTo { from, to },
        } => {
            assert_eq!(
                (file.as_str(), line, field.as_str(), from, to),
                ("i.csv", 3, "from", 9.0, 6.0)
            )
        }
        e => panic!("{e}"),
    }
    match err(C, None, "hole_id,from,to,formation\nB,0,5,Cover\n") {
        CsvError::UnknownHole {
            file,
            line: 2,
            hole,
            ..
        } => {
            assert_eq!((file.as_str(), hole.as_str()), ("i.csv", "B"))
        }
        e => panic!("{e}"),
    }
    match err(
        C,
        None,
        "hole_id,from,to,formation\nA,0,5,Cover\nA,4,8,Shale\n",
    ) {
        CsvError::Overlap { line: 3, hole, .. } => assert_eq!(hole, "A"),
        e => panic!("{e}"),
    }
    match err(C, None, "hole_id,from,to,formation\nA,0,5,Basalt\n") {
        CsvError::Value {
            field,
            source: ValueError::UnknownFormation { .. },
            ..
        } => {
            assert_eq!(field, "formation")
        }
        e => panic!("{e}"),
    }
    match err(C, None, "hole_id,from,to,formation\nA,-1,5,Cover\n") {
        CsvError::Value {
            source: ValueError::NegativeDepth(_),
            ..
        } => {}
        e => panic!("{e}"),
    }
    match err("hole_id,x,y,z\nA,0,0,0\nA,1,1,1\n", None, I) {
        CsvError::DuplicateHole { line: 3, .. } => {}
        e => panic!("{e}"),
    }
    match err("hole_id,x,y\nA,0,0\n", None, I) {
        CsvError::MissingColumn { file, field, .. } => {
            assert_eq!((file.as_str(), field.as_str()), ("c.csv", "z"))
        }
        e => panic!("{e}"),
    }
    match err("hole_id,x,y,z\nA,0,NaN,0\n", None, I) {
        CsvError::Value {
            field,
            source: ValueError::NotFinite,
            ..
        } => assert_eq!(field, "y"),
        e => panic!("{e}"),
    }
    let s = "hole_id,depth,azimuth,dip\n";
    // 360 is due north (read as 0); beyond it is an error.
    match err(C, Some(&format!("{s}A,0,360.5,-90\n")), I) {
        CsvError::Value {
            file,
            field,
            source: ValueError::AzimuthOutOfRange(_),
            ..
        } => {
            assert_eq!((file.as_str(), field.as_str()), ("s.csv", "azimuth"))
        }
        e => panic!("{e}"),
    }
    match err(C, Some(&format!("{s}A,0,10,-95\n")), I) {
        CsvError::Value {
            field,
            source: ValueError::SurveyDipOutOfRange(_),
            ..
        } => assert_eq!(field, "dip"),
        e => panic!("{e}"),
    }
    match err(C, Some(&format!("{s}A,10,10,-80\nA,10,12,-80\n")), I) {
        CsvError::Overlap { line: 3, field, .. } => assert_eq!(field, "depth"),
        e => panic!("{e}"),
    }
    assert!(matches!(err("", None, I), CsvError::Empty { .. }));
    assert!(matches!(err(C, None, ""), CsvError::Empty { .. }));
}
