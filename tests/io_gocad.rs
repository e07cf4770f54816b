//! GOCAD TSurf / PLine / VSet and OBJ readers: fixtures, round trips and
//! bad input.

use glam::DVec3;
use terrane::data::{TriSurface, ValueError};
use terrane::io::gocad::{read_gocad, read_gocad_str, write_gocad, write_tsurf, GocadKind};
use terrane::io::obj::{read_obj, read_obj_str};
use terrane::io::{GocadError, ObjError};

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

#[test]
fn tsurf_fixture_with_several_objects_atoms_and_depth() {
    let objs = read_gocad(&data("horizons.ts")).unwrap();
    assert_eq!(objs.len(), 2);
    let a = &objs[0];
    assert_eq!(
        (a.kind, a.name.as_str(), a.line),
        (GocadKind::TSurf, "top_shale", 1)
    );
    assert_eq!(a.vertices.len(), 4);
    assert_eq!(a.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(a.vertices[1], DVec3::new(549000.0, 7820000.0, -255.0));
    let b = &objs[1];
    assert_eq!(b.name, "top_granite");
    // ZPOSITIVE Depth: depths 400.. become elevations -400..
    assert_eq!(b.vertices[0], DVec3::new(548000.0, 7820000.0, -400.0));
    // The ATOM shares vertex 10, so the second TFACE is connected.
    assert_eq!(b.vertices.len(), 4);
    assert_eq!(b.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(b.properties, vec!["thickness".to_string()]);
    assert_eq!(b.property("thickness", 1), Some(13.0));
}

#[test]
fn pline_and_vset_fixtures() {
    let objs = read_gocad(&data("traces.pl")).unwrap();
    let o = &objs[0];
    assert_eq!(o.kind, GocadKind::PLine);
    assert_eq!(o.polylines, vec![vec![0, 1, 2]]);
    assert_eq!(o.property("dip", 1), Some(14.0));
    assert_eq!(o.property("dip_direction", 2), Some(98.0));
    let v = read_gocad(&data("granite_points.vs")).unwrap();
    assert_eq!(v[0].kind, GocadKind::VSet);
    assert_eq!(v[0].vertices.len(), 2);
    assert_eq!(v[0].vertex_lines, vec![5, 6]);
}

#[test]
fn pline_segments_out_of_order_are_chained() {
    let text = "GOCAD PLine 1\nILINE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 2 0 0\nVRTX 4 3 0 0\nSEG 3 4\nSEG 1 2\nSEG 2 3\nILINE\nVRTX 5 0 5 0\nVRTX 6 1 5 0\nVRTX 7 1 6 0\nSEG 5 6\nSEG 6 7\nSEG 7 5\nEND\n";
    let o = &read_gocad_str("l.pl", text).unwrap()[0];
    assert_eq!(o.polylines.len(), 2);
    // The open line runs from an end point through all four vertices.
    let open = &o.polylines[0];
    assert_eq!(open.len(), 4);
    assert!(
        open == &vec![3, 2, 1, 0] || open == &vec![0, 1, 2, 3],
        "{open:?}"
    );
    // The closed ring comes back to its start.
    let ring = &o.polylines[1];
    assert_eq!(ring.len(), 4);
    assert_eq!(ring.first(), ring.last());
}

#[test]
fn gocad_round_trips() {
    for f in ["horizons.ts", "traces.pl", "granite_points.vs"] {
        let objs = read_gocad(&data(f)).unwrap();
        let text = write_gocad(&objs);
        let back = read_gocad_str("back", &text).unwrap();
        assert_eq!(back.len(), objs.len(), "{f}");
        for (a, b) in objs.iter().zip(&back) {
            assert_eq!(a.kind, b.kind);
            assert_eq!(a.name, b.name);
            assert_eq!(a.vertices, b.vertices, "{f}");
            assert_eq!(a.triangles, b.triangles);
            assert_eq!(a.polylines, b.polylines);
            assert_eq!(a.properties, b.properties);
            assert_eq!(a.vertex_properties, b.vertex_properties);
        }
    }
    // Several ILINEs in one PLine, and a closed ring.
    let two = "GOCAD PLine 1\nILINE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 2 0 0\nSEG 1 2\nSEG 2 3\nILINE\nVRTX 5 0 5 0\nVRTX 6 1 5 0\nVRTX 7 1 6 0\nSEG 5 6\nSEG 6 7\nSEG 7 5\nEND\n";
    let objs = read_gocad_str("l.pl", two).unwrap();
    let back = read_gocad_str("back", &write_gocad(&objs)).unwrap();
    assert_eq!(back[0].polylines, objs[0].polylines);
    assert_eq!(back[0].polylines.len(), 2);
    assert_eq!(back[0].vertices, objs[0].vertices);

    // Awkward doubles survive exactly.
    let s = TriSurface {
        vertices: vec![
            DVec3::new(548_123.456_789_012_3, 7_820_000.1, -0.1 - 0.2),
            DVec3::new(1e-300, f64::MAX, -5e-324),
            DVec3::new(0.1, 0.2, 0.3),
        ],
        triangles: vec![[0, 1, 2]],
    };
    let back = read_gocad_str("s.ts", &write_tsurf("s", &s)).unwrap();
    assert_eq!(back[0].surface(), s);
}

fn gerr(text: &str) -> GocadError {
    read_gocad_str("bad.ts", text).unwrap_err()
}

#[test]
fn gocad_bad_input() {
    assert_eq!(
        gerr(""),
        GocadError::Empty {
            file: "bad.ts".into()
        }
    );
    assert_eq!(
        gerr("# only a comment\n"),
        GocadError::Empty {
            file: "bad.ts".into()
        }
    );
    let head =
        "GOCAD TSurf 1\nHEADER {\nname:s\n}\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\n";
    match gerr(&format!("{head}TRGL 1 2 4\nEND\n")) {
        GocadError::MissingVertex {
            object,
            line,
            field,
            id,
            ..
        } => {
            assert_eq!(
                (object.as_str(), line, field.as_str(), id),
                ("s", 9, "TRGL vertex 3", 4)
            )
        }
        e => panic!("{e}"),
    }
    match gerr(&format!("{head}VRTX 4 0 x 0\n")) {
        GocadError::BadNumber {
            line, field, text, ..
        } => {
            assert_eq!((line, field.as_str(), text.as_str()), (9, "y", "x"))
        }
        e => panic!("{e}"),
    }
    match gerr(&format!("{head}VRTX 4 0 0 nan\n")) {
        GocadError::Value {
            field,
            source: ValueError::NotFinite,
            ..
        } => assert_eq!(field, "z"),
        e => panic!("{e}"),
    }
    match gerr(&format!("{head}VRTX 3 0 0 0\n")) {
        GocadError::DuplicateVertex { id: 3, line: 9, .. } => {}
        e => panic!("{e}"),
    }
    match gerr(&format!("{head}TRGL 1 2\n")) {
        GocadError::TooFewFields {
            keyword,
            expected: 3,
            found: 2,
            ..
        } => assert_eq!(keyword, "TRGL"),
        e => panic!("{e}"),
    }
    match gerr(&format!("{head}END\n")) {
        GocadError::NoGeometry {
            object, line: 1, ..
        } => assert_eq!(object, "s"),
        e => panic!("{e}"),
    }
    match gerr("GOCAD Well 1\nEND\n") {
        GocadError::Unsupported { kind, line: 1, .. } => assert_eq!(kind, "Well"),
        e => panic!("{e}"),
    }
    match gerr("VRTX 1 0 0 0\n") {
        GocadError::OutsideObject { line: 1, .. } => {}
        e => panic!("{e}"),
    }
    match gerr("GOCAD PLine 1\nILINE\nVRTX 1 0 0 0\nSEG 1 2\n") {
        GocadError::MissingVertex { field, id: 2, .. } => assert_eq!(field, "SEG vertex 2"),
        e => panic!("{e}"),
    }
    match gerr("GOCAD TSurf 1\nATOM 2 1\n") {
        GocadError::MissingVertex { field, id: 1, .. } => assert_eq!(field, "ATOM vertex"),
        e => panic!("{e}"),
    }
    let msg = gerr(&format!("{head}TRGL 1 2 9\n")).to_string();
    assert!(
        msg.contains("bad.ts:9") && msg.contains("`s`") && msg.contains("TRGL vertex 3"),
        "{msg}"
    );
}

#[test]
fn obj_fixture_and_groups() {
    let s = read_obj(&data("fault.obj")).unwrap();
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].name, "F1");
    assert_eq!(s[0].mesh.triangles.len(), 2);
    // f64 positions: UTM coordinates keep their digits.
    assert_eq!(s[0].mesh.vertices[1], DVec3::new(548470.0, 7821000.0, 50.0));
    let two = read_obj_str(
        "t.obj",
        "g a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\ng b\nv 548000.125 7820000.5 1\nv 1 1 1\nv 0 1 1\nf 4 5 6\n",
    )
    .unwrap();
    assert_eq!(two.len(), 2);
    assert_eq!((two[0].name.as_str(), two[1].name.as_str()), ("a", "b"));
    assert_eq!(
        two[1].mesh.vertices[0],
        DVec3::new(548000.125, 7820000.5, 1.0)
    );
}

#[test]
fn obj_bad_input() {
    assert!(matches!(
        read_obj_str("e.obj", ""),
        Err(ObjError::Empty { .. })
    ));
    assert!(matches!(
        read_obj_str("e.obj", "v 0 0 0\n"),
        Err(ObjError::Empty { .. })
    ));
    match read_obj_str("e.obj", "o s\nv 0 0 0\nv 1 0 0\nf 1 2 3\n") {
        Err(ObjError::Parse { .. } | ObjError::MissingVertex { .. }) => {}
        other => panic!("{other:?}"),
    }
    match read_obj_str("e.obj", "o s\nv 0 0 x\nv 1 0 0\nv 0 1 0\nf 1 2 3\n") {
        Err(ObjError::Parse { file, .. }) => assert_eq!(file, "e.obj"),
        other => panic!("{other:?}"),
    }
    match read_obj_str("e.obj", "o s\nv 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n") {
        Err(ObjError::Value {
            object,
            index: 0,
            source: ValueError::NotFinite,
            ..
        }) => {
            assert_eq!(object, "s")
        }
        other => panic!("{other:?}"),
    }
}
