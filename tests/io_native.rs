//! The native model file: lossless round trips in both encodings, the
//! model-directory convention, and the errors of malformed files.

mod export_fixtures;

use export_fixtures::{model_file, temp_dir, with_model};
use glam::DVec3;
use terrane::data::FormationId;
use terrane::model_file::{
    decode, encode, load_model, load_model_dir, save_model, save_model_dir, NativeError,
    NativeFormat, FORMAT_VERSION,
};
use terrane::topology::Model;

/// Structural comparison beyond `==`: what the exports and operators use.
fn same_structure(a: &Model, b: &Model) {
    b.validate().unwrap();
    let (ta, tb) = (&a.topology(), &b.topology());
    assert_eq!(ta.euler_summary(), tb.euler_summary());
    assert_eq!(
        ta.faces().collect::<Vec<_>>(),
        tb.faces().collect::<Vec<_>>()
    );
    for f in ta.faces() {
        assert_eq!(ta.face_loops(f), tb.face_loops(f));
        assert_eq!(ta.face_regions(f), tb.face_regions(f));
        assert_eq!(
            a.attributes().face_kind.get(f),
            b.attributes().face_kind.get(f)
        );
    }
    for v in ta.vertices() {
        let (p, q) = (a.world_position(v).unwrap(), b.world_position(v).unwrap());
        assert_eq!(
            p.to_array().map(f64::to_bits),
            q.to_array().map(f64::to_bits)
        );
    }
    for r in ta.regions() {
        assert_eq!(a.formation(r), b.formation(r));
        assert_eq!(a.region_volume(r), b.region_volume(r));
    }
}

#[test]
fn both_encodings_round_trip_bit_for_bit() {
    // Digits that a lossy float printer would drop.
    let file = with_model(&model_file(true), |m| {
        let v = m.topology().vertices().next().unwrap();
        m.set_position(v, DVec3::new(0.1 + 0.2, 1.0 / 3.0, -1e-17))
            .unwrap();
    });
    let dir = temp_dir("native-rt");
    for format in [NativeFormat::Json, NativeFormat::Binary] {
        let path = dir.join(format!("m.{}", format.extension()));
        save_model(&path, &file, format).unwrap();
        let back = load_model(&path).unwrap();
        assert_eq!(back, file, "{format:?}");
        same_structure(file.model(), back.model());
        assert_eq!(back.sites(), file.sites());
        assert_eq!(back.formations(), file.formations());
    }
    // The binary file is the compact one.
    let j = std::fs::metadata(dir.join("m.json")).unwrap().len();
    let b = std::fs::metadata(dir.join("m.bin")).unwrap().len();
    assert!(b * 2 < j, "binary {b} bytes, json {j} bytes");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn tombstones_survive_the_round_trip() {
    let original = model_file(true);
    let fault = original.model().topology().dangling_faces()[0];
    let file = with_model(&original, |m| m.kill_faces(&[fault]).unwrap());
    file.model().validate().unwrap();
    for format in [NativeFormat::Json, NativeFormat::Binary] {
        let back = decode("m", &encode(&file, format).unwrap()).unwrap();
        assert_eq!(back, file);
        assert!(!back.model().topology().has_face(fault));
        assert_eq!(back.model().topology().num_faces(), 11);
    }
}

#[test]
fn model_directory_convention() {
    let dir = temp_dir("native-dir");
    let file = model_file(false);
    let run = dir.join("run1");
    let written = save_model_dir(&run, &file, NativeFormat::Binary).unwrap();
    assert_eq!(written, run.join("model.bin"));
    assert_eq!(load_model_dir(&run).unwrap(), file);
    assert_eq!(load_model_dir(&written).unwrap(), file);
    // A path with an extension is a file, whatever format is asked for.
    let p = save_model_dir(&dir.join("x.json"), &file, NativeFormat::Binary).unwrap();
    assert!(std::fs::read(&p).unwrap().starts_with(b"{"));
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let e = load_model_dir(&empty).unwrap_err();
    assert!(matches!(e, NativeError::NoModel { .. }), "{e}");
    assert!(e.to_string().contains("model.json"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn json_of(file: &terrane::model_file::ModelFile) -> String {
    String::from_utf8(encode(file, NativeFormat::Json).unwrap()).unwrap()
}

#[test]
fn malformed_json_names_line_and_column() {
    let text = json_of(&model_file(false));
    let cut = &text[..text.len() / 2];
    let e = decode("m.json", cut.as_bytes()).unwrap_err();
    match &e {
        NativeError::Json { file, line, .. } => {
            assert_eq!(file, "m.json");
            assert!(*line > 1);
        }
        e => panic!("{e}"),
    }
    assert!(e.to_string().starts_with("m.json:"), "{e}");
    // A missing field is named.
    let no_bounds = text.replacen("\"bounds\"", "\"bounds_renamed\"", 1);
    let e = decode("m.json", no_bounds.as_bytes()).unwrap_err();
    assert!(e.to_string().contains("bounds"), "{e}");
    let e = decode("m.txt", b"solid cube\nendsolid\n").unwrap_err();
    assert!(matches!(e, NativeError::NotAModel { .. }), "{e}");
}

#[test]
fn newer_versions_are_refused_in_both_encodings() {
    let file = model_file(false);
    // A file written by a newer terrane: the version edited in the JSON
    // text, and in both the header and the body of the binary file.
    let newer = |format| {
        let mut bytes = encode(&file, format).unwrap();
        let (old, new) = (
            FORMAT_VERSION.to_le_bytes(),
            (FORMAT_VERSION + 1).to_le_bytes(),
        );
        if format == NativeFormat::Json {
            let text = String::from_utf8(bytes).unwrap().replacen(
                &format!("\"version\": {FORMAT_VERSION}"),
                &format!("\"version\": {}", FORMAT_VERSION + 1),
                1,
            );
            return text.into_bytes();
        }
        assert_eq!(bytes[8..12], old);
        bytes[8..12].copy_from_slice(&new);
        bytes
    };
    for format in [NativeFormat::Json, NativeFormat::Binary] {
        let e = decode("m", &newer(format)).unwrap_err();
        match e {
            NativeError::Version {
                found, supported, ..
            } => {
                assert_eq!((found, supported), (FORMAT_VERSION + 1, FORMAT_VERSION));
            }
            e => panic!("{format:?}: {e}"),
        }
    }
    // Even when the body would not decode as this version's schema.
    let text = json_of(&model_file(false)).replacen(
        &format!("\"version\": {FORMAT_VERSION}"),
        "\"version\": 7, \"meshes\": 3",
        1,
    );
    let text = text.replacen("\"bounds\"", "\"box\"", 1);
    let e = decode("m", text.as_bytes()).unwrap_err();
    assert!(matches!(e, NativeError::Version { found: 7, .. }), "{e}");
    // A truncated binary header.
    let e = decode("m.bin", b"TERRANE\0\x01").unwrap_err();
    assert!(matches!(e, NativeError::Binary { .. }), "{e}");
}

#[test]
fn broken_topology_is_reported_with_the_invariant() {
    let broken = with_model(&model_file(false), |m| {
        let (t, _, _) = m.raw_parts_mut();
        let f = t.faces().next().unwrap();
        let [s, _] = t.face_uses(f);
        let fu_other = t.face_uses(t.faces().nth(1).unwrap())[0];
        let shell = t.fu_shell(fu_other);
        if shell != t.fu_shell(s) {
            t.raw_links().set_fu_shell(s, shell);
        } else {
            let r1 = t.region_at(1).expect("region 1");
            let other = t.raw_links().new_shell(r1);
            t.raw_links().set_fu_shell(s, other);
        }
    });
    for format in [NativeFormat::Json, NativeFormat::Binary] {
        let e = decode("m", &encode(&broken, format).unwrap()).unwrap_err();
        assert!(matches!(e, NativeError::Topology { .. }), "{e}");
        assert!(e.to_string().contains("model.topology"), "{e}");
    }
}

#[test]
fn cross_references_are_checked() {
    let f = model_file(false);
    let mut sites = f.sites().to_vec();
    sites[1].formation = FormationId(9);
    let file = f.with_sites(sites);
    let e = decode("m", &encode(&file, NativeFormat::Json).unwrap()).unwrap_err();
    assert!(e.to_string().contains("sites[1].formation"), "{e}");

    let file = with_model(&model_file(false), |m| {
        let r = m.topology().regions().nth(1).unwrap();
        m.set_formation(r, Some(FormationId(5))).unwrap();
    });
    let e = decode("m", &encode(&file, NativeFormat::Binary).unwrap()).unwrap_err();
    assert!(e.to_string().contains("region_formation[1]"), "{e}");

    // A live count that disagrees with the records (hand-edited file).
    let text = json_of(&model_file(false));
    let i = text.find("\"vertices\"").unwrap();
    let j = i + text[i..].find("\"live\": 12").unwrap();
    let edited = format!(
        "{}\"live\": 13{}",
        &text[..j],
        &text[j + "\"live\": 12".len()..]
    );
    let e = decode("m", edited.as_bytes()).unwrap_err();
    assert!(e.to_string().contains("vertices.live"), "{e}");
}

#[test]
fn a_model_that_cannot_be_read_back_is_not_written() {
    let dir = temp_dir("native-nan");
    let file = with_model(&model_file(false), |m| {
        let v = m.topology().vertices().next().unwrap();
        m.set_position(v, DVec3::new(f64::NAN, 0.0, 0.0)).unwrap();
    });
    for format in [NativeFormat::Json, NativeFormat::Binary] {
        let path = dir.join(format!("m.{}", format.extension()));
        let e = save_model(&path, &file, format).unwrap_err();
        assert!(e.to_string().contains("not finite"), "{e}");
        assert!(!path.exists());
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every single-byte change of a small JSON file either loads as a valid
/// model or fails with an error: never a panic.
#[test]
fn corrupted_numbers_never_panic() {
    let text = json_of(&model_file(true));
    let bytes = text.as_bytes();
    let digits: Vec<usize> = (0..bytes.len())
        .filter(|&i| bytes[i].is_ascii_digit())
        .collect();
    let mut failures = 0;
    for (k, &i) in digits.iter().enumerate().step_by(3) {
        let mut b = bytes.to_vec();
        b[i] = b'0' + ((b[i] - b'0' + 1 + (k % 7) as u8) % 10);
        let r = std::panic::catch_unwind(|| decode("m", &b).map(|_| ()));
        match r {
            Ok(Ok(())) => {}
            Ok(Err(_)) => failures += 1,
            Err(_) => panic!("decode panicked after changing byte {i}"),
        }
    }
    assert!(failures > 0);
}

/// Models broken in ways the validator names: the binary file keeps the
/// links as they are (no link is rebuilt on load), so both encodings load
/// to the same first broken invariant.
#[test]
fn broken_links_load_to_the_same_error_from_both_encodings() {
    type Edit = fn(&mut Model);
    let edits: [(&str, Edit); 4] = [
        ("a next link whose prev was not updated", |m| {
            let (t, _, _) = m.raw_parts_mut();
            let v = t.vertices().next().unwrap();
            let u = t.vertex_edge_uses(v);
            let n = t.eu_next(u[1]);
            t.raw_links().set_eu_next(u[0], n);
        }),
        ("an origin off its edge", |m| {
            let (t, _, _) = m.raw_parts_mut();
            let v: Vec<_> = t.vertices().collect();
            let u = t.vertex_edge_uses(v[0]);
            let far = *v
                .iter()
                .find(|&&w| {
                    !t.vertex_edges(v[0])
                        .iter()
                        .any(|&e| t.edge_vertices(e).contains(&w))
                })
                .unwrap();
            t.raw_links().set_eu_origin(u[0], far);
        }),
        ("a killed edge use still linked", |m| {
            let (t, _, _) = m.raw_parts_mut();
            let v = t.vertices().nth(3).unwrap();
            let u = t.vertex_edge_uses(v)[0];
            t.raw_links().kill_eu(u);
        }),
        ("a radial link to the wrong edge", |m| {
            let (t, _, _) = m.raw_parts_mut();
            let v: Vec<_> = t.vertices().collect();
            let (a, b) = (t.vertex_edge_uses(v[0])[0], t.vertex_edge_uses(v[5])[0]);
            t.raw_links().set_eu_radial(a, b);
        }),
    ];
    for (what, edit) in edits {
        let file = with_model(&model_file(true), edit);
        assert!(file.model().validate().is_err(), "{what}: not broken");
        let load = |format| {
            decode("m", &encode(&file, format).unwrap())
                .unwrap_err()
                .to_string()
        };
        let (json, binary) = (load(NativeFormat::Json), load(NativeFormat::Binary));
        assert_eq!(json, binary, "{what}");
        assert!(binary.contains("model.topology"), "{what}: {binary}");
    }
}

/// Planes that are not the refit of their face, vertices without a
/// position and tombstones in every store come back as they were.
#[test]
fn the_binary_file_keeps_what_it_cannot_derive() {
    let file = with_model(&model_file(true), |m| {
        let fault = m.topology().dangling_faces()[0];
        m.kill_faces(&[fault]).unwrap();
        let f = m.topology().faces().nth(2).unwrap();
        let (_, g, _) = m.raw_parts_mut();
        let tilted = terrane::topology::Plane {
            normal: DVec3::new(0.6, 0.0, 0.8),
            offset: -0.0,
        };
        g.planes.set(f, Some(tilted));
        let f = m.topology().faces().nth(3).unwrap();
        let (_, g, _) = m.raw_parts_mut();
        g.planes.set(f, None);
        let v = m.topology().vertices().nth(1).unwrap();
        let (_, g, _) = m.raw_parts_mut();
        g.positions.set(v, None);
    });
    let back = decode("m", &encode(&file, NativeFormat::Binary).unwrap()).unwrap();
    assert_eq!(back, file);
    let f = file.model().topology().faces().nth(2).unwrap();
    let p = back.model().geometry().planes.get(f).unwrap();
    assert_eq!(p.offset.to_bits(), (-0.0f64).to_bits());
    assert!(back
        .model()
        .geometry()
        .planes
        .get(file.model().topology().faces().nth(3).unwrap())
        .is_none());
}

/// Single-byte changes and truncations of a binary file (deflated
/// columns included) load as a valid model or fail with an error: never a
/// panic, never a hang.
#[test]
fn corrupted_binary_files_never_panic() {
    let file = with_model(&model_file(true), |m| {
        let fault = m.topology().dangling_faces()[0];
        m.kill_faces(&[fault]).unwrap();
    });
    let bytes = encode(&file, NativeFormat::Binary).unwrap();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut rand = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut failures = 0;
    for k in 0..600 {
        let mut b = bytes.clone();
        if k % 5 == 4 {
            b.truncate(rand() as usize % bytes.len());
        } else {
            let i = 12 + rand() as usize % (bytes.len() - 12);
            b[i] ^= 1 << (rand() % 8);
        }
        match std::panic::catch_unwind(|| decode("m.bin", &b).map(|_| ())) {
            Ok(Ok(())) => {}
            Ok(Err(_)) => failures += 1,
            Err(_) => panic!("decode panicked after change {k}"),
        }
    }
    assert!(failures > 100, "{failures}");
}
