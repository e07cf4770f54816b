//! Every writer's output parsed back — with the crate's own readers where
//! they exist (GOCAD, OBJ) and independent minimal parsers otherwise (VTK
//! XML through quick-xml, legacy VTK, VRML, PLG, STL) — checking counts,
//! ids, offsets, types and array lengths.

mod export_fixtures;
#[path = "support/vtk.rs"]
mod vtk;
use vtk::{block, f64s, i32s, i64s, parse_vtk, Element};
#[path = "support/stl.rs"]
mod stl_text;
use stl_text::parse_stl;

use export_fixtures::{formations, layered_box, temp_dir, ORIGIN};
use glam::DVec3;
use std::collections::HashMap;
use terrane::io::export::{Legend, SurfaceExport, SurfaceKind, VolumeExport};
use terrane::io::{gocad, obj, plg, stl, vrml, vtk_legacy, vtk_xml};

fn export() -> SurfaceExport {
    let (m, _, _) = layered_box(true);
    SurfaceExport::from_model(&m, &formations()).unwrap()
}

/// Two tetrahedra sharing a face, in two regions.
fn volume() -> VolumeExport {
    VolumeExport {
        points: [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z, DVec3::ONE]
            .map(|p| ORIGIN + p)
            .to_vec(),
        tets: vec![[0, 1, 2, 3], [1, 2, 3, 4]],
        regions: vec![1, 2],
        formations: vec![0, 1],
        quality: vec![0.9, 0.5],
        relative_age: vec![],
        legend: Legend::from_table(&formations()),
    }
}

#[test]
fn surface_export_of_the_layered_box() {
    let s = export();
    s.check().unwrap();
    assert_eq!((s.points.len(), s.len()), (16, 12));
    let count = |k| s.kinds.iter().filter(|&&x| x == k).count();
    assert_eq!(count(SurfaceKind::Box), 10);
    assert_eq!(count(SurfaceKind::Interface), 1);
    assert_eq!(count(SurfaceKind::Dangling), 1);
    // User coordinates: the origin added back.
    assert!(s.points.contains(&(ORIGIN + DVec3::new(4.0, 4.0, 2.0))));
    // The interface runs from lower (back, formation 0) to upper (front).
    let i = s
        .kinds
        .iter()
        .position(|&k| k == SurfaceKind::Interface)
        .unwrap();
    assert_eq!(s.formations[i], [1, 0]);
    // Each region's shell is closed and outward: volume 16 each.
    for (r, f) in s.regions_with_formation() {
        let shell = s.region_shell(r);
        assert!(closed(&shell), "region {r}");
        let v = volume_of(&s.points, &shell);
        assert!((v - 16.0).abs() < 1e-9, "region {r} formation {f}: {v}");
    }
    let names: Vec<String> = s.groups().into_iter().map(|g| g.name).collect();
    assert_eq!(
        names,
        ["lower__upper", "lower__box", "upper__box", "upper__fault"]
    );
}

/// Every directed edge matched by its reverse.
fn closed(polys: &[Vec<u32>]) -> bool {
    let mut e: HashMap<(u32, u32), i32> = HashMap::new();
    for p in polys {
        for i in 0..p.len() {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            *e.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
        }
    }
    e.values().all(|&c| c == 0)
}

fn volume_of(points: &[DVec3], polys: &[Vec<u32>]) -> f64 {
    let o = points[polys[0][0] as usize];
    let mut six = 0.0;
    for p in polys {
        let q: Vec<DVec3> = p.iter().map(|&i| points[i as usize] - o).collect();
        for k in 1..q.len() - 1 {
            six += q[0].dot(q[k].cross(q[k + 1]));
        }
    }
    six / 6.0
}

// ---- VTK XML ------------------------------------------------------------

fn piece(els: &[Element]) -> &HashMap<String, String> {
    &els.iter().find(|e| e.name == "Piece").unwrap().attrs
}

/// Offsets, connectivity and cell data of a surface file against `s`.
fn check_surface_arrays(els: &[Element], app: &[u8], s: &SurfaceExport) {
    let (p, ty, n) = block(els, app, "Points");
    assert_eq!((ty.as_str(), n), ("Float64", s.points.len()));
    let coords = f64s(p);
    for (i, q) in s.points.iter().enumerate() {
        assert_eq!(coords[3 * i..3 * i + 3], q.to_array(), "point {i}");
    }
    let (c, _, nc) = block(els, app, "connectivity");
    let (o, _, no) = block(els, app, "offsets");
    assert_eq!(no, s.len());
    let (conn, offs) = (i64s(c), i64s(o));
    assert_eq!(*offs.last().unwrap() as usize, nc);
    let mut start = 0;
    for (k, poly) in s.polygons.iter().enumerate() {
        let end = offs[k] as usize;
        let got: Vec<u32> = conn[start..end].iter().map(|&x| x as u32).collect();
        assert_eq!(&got, poly);
        start = end;
    }
    for name in [
        "face",
        "region_front",
        "region_back",
        "formation_front",
        "formation_back",
        "formation",
    ] {
        let (b, ty, n) = block(els, app, name);
        assert_eq!((ty.as_str(), n), ("Int32", s.len()), "{name}");
        let v = i32s(b);
        match name {
            "face" => assert_eq!(v, s.faces.iter().map(|&f| f as i32).collect::<Vec<_>>()),
            "region_back" => {
                assert_eq!(v, s.regions.iter().map(|r| r[1] as i32).collect::<Vec<_>>())
            }
            "formation_front" => {
                assert_eq!(v, s.formations.iter().map(|f| f[0]).collect::<Vec<_>>())
            }
            _ => {}
        }
    }
    let (k, ty, n) = block(els, app, "kind");
    assert_eq!((ty.as_str(), n), ("UInt8", s.len()));
    assert_eq!(k, s.kinds.iter().map(|k| k.code()).collect::<Vec<_>>());
}

#[test]
fn vtu_surfaces_parse_back() {
    let s = export();
    let dir = temp_dir("vtu");
    let p = vtk_xml::write_vtu_surfaces(&dir.join("m.vtu"), &s).unwrap();
    let (els, app) = parse_vtk(&p);
    assert_eq!(els[0].name, "VTKFile");
    assert_eq!(els[0].attrs["type"], "UnstructuredGrid");
    assert_eq!(els[0].attrs["header_type"], "UInt64");
    let pc = piece(&els);
    assert_eq!(pc["NumberOfPoints"], "16");
    assert_eq!(pc["NumberOfCells"], "12");
    check_surface_arrays(&els, &app, &s);
    let (t, ty, n) = block(&els, &app, "types");
    assert_eq!((ty.as_str(), n), ("UInt8", 12));
    assert!(t.iter().all(|&x| x == 7), "quads are VTK_POLYGON");
    // Every block lies inside the appended section, back to back.
    let mut offs: Vec<usize> = els
        .iter()
        .filter(|e| e.name == "DataArray")
        .map(|e| e.attrs["offset"].parse().unwrap())
        .collect();
    offs.sort_unstable();
    for w in offs.windows(2) {
        let n = u64::from_le_bytes(app[w[0]..w[0] + 8].try_into().unwrap()) as usize;
        assert_eq!(w[0] + 8 + n, w[1]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn vtu_tetrahedra_parse_back() {
    let v = volume();
    let dir = temp_dir("vtu-tets");
    let p = vtk_xml::write_vtu_volume(&dir.join("mesh.vtu"), &v).unwrap();
    let (els, app) = parse_vtk(&p);
    assert_eq!(piece(&els)["NumberOfCells"], "2");
    let (t, _, _) = block(&els, &app, "types");
    assert_eq!(t, [10, 10]);
    let (c, _, _) = block(&els, &app, "connectivity");
    assert_eq!(i64s(c), [0, 1, 2, 3, 1, 2, 3, 4]);
    let (o, _, _) = block(&els, &app, "offsets");
    assert_eq!(i64s(o), [4, 8]);
    assert_eq!(i32s(block(&els, &app, "region").0), [1, 2]);
    assert_eq!(i32s(block(&els, &app, "formation").0), [0, 1]);
    assert_eq!(f64s(block(&els, &app, "quality").0), [0.9, 0.5]);
    // Bad arrays are refused before any file is made.
    let bad = VolumeExport {
        quality: vec![1.0],
        ..volume()
    };
    let e = vtk_xml::write_vtu_volume(&dir.join("bad.vtu"), &bad).unwrap_err();
    assert!(e.to_string().contains("quality"), "{e}");
    assert!(!dir.join("bad.vtu").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn vtp_and_groupings_parse_back() {
    let s = export();
    let dir = temp_dir("vtp");
    let p = vtk_xml::write_vtp(&dir.join("m.vtp"), &s).unwrap();
    let (els, app) = parse_vtk(&p);
    assert_eq!(els[0].attrs["type"], "PolyData");
    assert_eq!(piece(&els)["NumberOfPolys"], "12");
    check_surface_arrays(&els, &app, &s);
    for (grouping, ext, tag) in [
        (vtk_xml::Grouping::Multiblock, "vtm", "DataSet"),
        (vtk_xml::Grouping::Collection, "pvd", "DataSet"),
    ] {
        let index = dir.join(format!("run.{ext}"));
        let files = vtk_xml::write_grouped(&index, &s, grouping).unwrap();
        assert_eq!(files.len(), 4, "interfaces, dangling, box + index");
        assert_eq!(files.last().unwrap(), &index);
        let (els, _) = parse_vtk(&index);
        let sets: Vec<&Element> = els.iter().filter(|e| e.name == tag).collect();
        assert_eq!(sets.len(), 3);
        let mut polys = 0;
        for e in sets {
            let f = dir.join(&e.attrs["file"]);
            let (els, app) = parse_vtk(&f);
            let n: usize = piece(&els)["NumberOfPolys"].parse().unwrap();
            let kinds = block(&els, &app, "kind").0;
            assert!(kinds.iter().all(|&k| k == kinds[0]), "one kind per block");
            polys += n;
        }
        assert_eq!(polys, 12);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- legacy VTK -----------------------------------------------------------

#[test]
fn legacy_vtk_parses_back() {
    let s = export();
    let dir = temp_dir("vtk");
    let p = vtk_legacy::write_vtk_surfaces(&dir.join("m.vtk"), "layered box", &s).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("# vtk DataFile Version 4.2"));
    let tokens: Vec<&str> = text.split_whitespace().collect();
    let at = |key: &str| tokens.iter().position(|&t| t == key).unwrap();
    let np: usize = tokens[at("POINTS") + 1].parse().unwrap();
    assert_eq!(np, 16);
    let x: f64 = tokens[at("POINTS") + 3].parse().unwrap();
    assert_eq!(x, s.points[0].x);
    let c = at("CELLS");
    let (nc, size): (usize, usize) = (
        tokens[c + 1].parse().unwrap(),
        tokens[c + 2].parse().unwrap(),
    );
    assert_eq!((nc, size), (12, 12 * 5));
    let mut k = c + 3;
    for poly in &s.polygons {
        let n: usize = tokens[k].parse().unwrap();
        let ids: Vec<u32> = tokens[k + 1..k + 1 + n]
            .iter()
            .map(|t| t.parse().unwrap())
            .collect();
        assert_eq!(&ids, poly);
        k += n + 1;
    }
    assert_eq!(tokens[k], "CELL_TYPES");
    let kind = at("kind");
    let codes: Vec<u8> = tokens[kind + 4..kind + 4 + 12]
        .iter()
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(codes, s.kinds.iter().map(|k| k.code()).collect::<Vec<_>>());
    let p = vtk_legacy::write_vtk_volume(&dir.join("t.vtk"), "tets", &volume()).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("CELLS 2 10\n4 0 1 2 3\n4 1 2 3 4\nCELL_TYPES 2\n10\n10\n"));
    assert!(text.contains("quality 1 2 double\n0.9\n0.5\n"));
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- GOCAD ------------------------------------------------------------

#[test]
fn gocad_tsurfs_read_back_with_the_crate_reader() {
    let s = export();
    let dir = temp_dir("gocad");
    let files = gocad::write_gocad_surfaces(&dir.join("model.ts"), &s, false).unwrap();
    let objs = gocad::read_gocad(&files[0]).unwrap();
    let summary: Vec<(&str, Option<&str>, usize, usize)> = objs
        .iter()
        .map(|o| {
            (
                o.name.as_str(),
                o.geological_type.as_deref(),
                o.vertices.len(),
                o.triangles.len(),
            )
        })
        .collect();
    assert_eq!(
        summary,
        [
            ("lower__upper", Some("boundary"), 4, 2),
            ("lower__box", Some("boundary"), 8, 10),
            ("upper__box", Some("boundary"), 8, 10),
            ("upper__fault", Some("fault"), 4, 2),
        ]
    );
    // Coordinates come back bit for bit (shortest round-trip printing).
    let top = &objs[0];
    assert!(top.vertices.iter().all(|v| s.points.contains(v)));
    // One file per object.
    let files = gocad::write_gocad_surfaces(&dir.join("per"), &s, true).unwrap();
    assert_eq!(files.len(), 4);
    assert_eq!(files[3], dir.join("per").join("upper__fault.ts"));
    for f in &files {
        assert_eq!(gocad::read_gocad(f).unwrap().len(), 1);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gocad_traces_read_back_as_plines() {
    let s = export();
    let dir = temp_dir("gocad-pl");
    let files = gocad::write_gocad_traces(&dir.join("traces.pl"), &s, false).unwrap();
    let objs = gocad::read_gocad(&files[0]).unwrap();
    // Only the interface reaches the box: its trace is the closed ring
    // z = 1 round the four sides; the floating fault has none.
    assert_eq!(objs.len(), 1);
    let o = &objs[0];
    assert_eq!(
        (o.name.as_str(), o.kind),
        ("lower__upper", gocad::GocadKind::PLine)
    );
    assert_eq!(o.vertices.len(), 4);
    assert!(o.vertices.iter().all(|v| v.z == ORIGIN.z + 1.0));
    let segments: usize = o.polylines.iter().map(|l| l.len() - 1).sum();
    assert_eq!(segments, 4);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gocad_tsolids_parse_back() {
    /// Name, vertices by id, tetrahedra.
    type TSolidObject = (String, HashMap<u32, DVec3>, Vec<[u32; 4]>);
    let v = volume();
    let dir = temp_dir("tsolid");
    let files = gocad::write_gocad_volume(&dir.join("mesh.so"), &v, false).unwrap();
    let text = std::fs::read_to_string(&files[0]).unwrap();
    // A minimal TSolid parser: objects, vertices by id, tetrahedra.
    let mut objects: Vec<TSolidObject> = Vec::new();
    for l in text.lines() {
        let t: Vec<&str> = l.split_whitespace().collect();
        match t.first().copied() {
            Some("GOCAD") => {
                assert_eq!(t[1], "TSolid");
                objects.push((String::new(), HashMap::new(), Vec::new()));
            }
            Some(n) if n.starts_with("name:") => objects.last_mut().unwrap().0 = n[5..].to_string(),
            Some("VRTX") => {
                let p = DVec3::new(
                    t[2].parse().unwrap(),
                    t[3].parse().unwrap(),
                    t[4].parse().unwrap(),
                );
                objects
                    .last_mut()
                    .unwrap()
                    .1
                    .insert(t[1].parse().unwrap(), p);
            }
            Some("TETRA") => {
                let ids = [1, 2, 3, 4].map(|k| t[k].parse::<u32>().unwrap());
                let o = objects.last_mut().unwrap();
                assert!(ids.iter().all(|i| o.1.contains_key(i)), "{l}");
                o.2.push(ids);
            }
            _ => {}
        }
    }
    assert_eq!(objects.len(), 2);
    assert_eq!(objects[0].0, "lower_region1");
    assert_eq!(objects[1].0, "upper_region2");
    for (k, o) in objects.iter().enumerate() {
        assert_eq!((o.1.len(), o.2.len()), (4, 1));
        let got: Vec<DVec3> = o.2[0].iter().map(|i| o.1[i]).collect();
        let want: Vec<DVec3> = v.tets[k].iter().map(|&i| v.points[i as usize]).collect();
        assert_eq!(got, want);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---- OBJ, VRML, PLG, STL ------------------------------------------------

#[test]
fn obj_groups_and_materials_read_back() {
    let s = export();
    let dir = temp_dir("obj");
    let files = obj::write_obj(&dir.join("model.obj"), &s).unwrap();
    assert_eq!(files, [dir.join("model.obj"), dir.join("model.mtl")]);
    let groups = obj::read_obj(&files[0]).unwrap();
    let got: Vec<(&str, usize)> = groups
        .iter()
        .map(|g| (g.name.as_str(), g.mesh.triangles.len()))
        .collect();
    assert_eq!(
        got,
        [
            ("lower__upper", 2),
            ("lower__box", 10),
            ("upper__box", 10),
            ("upper__fault", 2)
        ]
    );
    let mtl = std::fs::read_to_string(&files[1]).unwrap();
    let mut kd = HashMap::new();
    let mut cur = String::new();
    for l in mtl.lines() {
        let t: Vec<&str> = l.split_whitespace().collect();
        match t.first().copied() {
            Some("newmtl") => cur = t[1].to_string(),
            Some("Kd") => {
                let c: Vec<f64> = t[1..4].iter().map(|x| x.parse().unwrap()).collect();
                kd.insert(cur.clone(), c);
            }
            _ => {}
        }
    }
    assert_eq!(kd.len(), 2);
    assert_eq!(kd["lower"], [200.0 / 255.0, 40.0 / 255.0, 30.0 / 255.0]);
    let text = std::fs::read_to_string(&files[0]).unwrap();
    assert!(text.contains("mtllib model.mtl"));
    assert!(text.contains("g upper__fault\nusemtl upper\n"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn vrml_shapes_parse_back() {
    let s = export();
    let dir = temp_dir("vrml");
    let p = vrml::write_vrml(&dir.join("m.wrl"), &s).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.starts_with("#VRML V2.0 utf8\n"));
    assert_eq!(text.matches("Shape {").count(), 4);
    assert_eq!(text.matches("coord USE points").count(), 3);
    let tr: Vec<f64> = text
        .lines()
        .find_map(|l| l.trim().strip_prefix("translation "))
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let i = text.find("point [").unwrap() + "point [".len();
    let j = i + text[i..].find(']').unwrap();
    let coords: Vec<f64> = text[i..j]
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|t| !t.is_empty())
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(coords.len(), 3 * s.points.len());
    for (k, p) in s.points.iter().enumerate() {
        let q = DVec3::new(
            coords[3 * k] + tr[0],
            coords[3 * k + 1] + tr[1],
            coords[3 * k + 2] + tr[2],
        );
        assert!((q - *p).length() < 1e-6, "{q} vs {p}");
    }
    let mut polygons = 0;
    for l in text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("coordIndex ["))
    {
        let ids: Vec<i64> = l
            .trim_end_matches(']')
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        assert_eq!(ids.last(), Some(&-1));
        assert!(ids
            .iter()
            .all(|&i| i == -1 || (i as usize) < s.points.len()));
        polygons += ids.iter().filter(|&&i| i == -1).count();
    }
    assert_eq!(polygons, 12);
    assert!(
        text.contains("diffuseColor 0.11764705882352941 0.35294117647058826 0.8627450980392157")
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plg_parses_back() {
    let s = export();
    let dir = temp_dir("plg");
    let p = plg::write_plg(&dir.join("m.plg"), "layered box", &s).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let head: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
    assert_eq!(head, ["layered_box", "16", "12"]);
    let pts: Vec<DVec3> = (0..16)
        .map(|_| {
            let c: Vec<f64> = lines
                .next()
                .unwrap()
                .split_whitespace()
                .map(|t| t.parse().unwrap())
                .collect();
            DVec3::new(c[0], c[1], c[2])
        })
        .collect();
    assert_eq!(pts, s.points);
    let mut colours = std::collections::BTreeSet::new();
    for poly in &s.polygons {
        let t: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
        let colour = u16::from_str_radix(t[0].trim_start_matches("0x"), 16).unwrap();
        assert_eq!(colour >> 12, 1, "cosine-lit surface type");
        colours.insert(colour);
        let n: usize = t[1].parse().unwrap();
        let ids: Vec<u32> = t[2..].iter().map(|x| x.parse().unwrap()).collect();
        assert_eq!((n, &ids), (poly.len(), poly));
    }
    assert!(lines.next().is_none());
    assert_eq!(colours.len(), 2, "one colour per formation");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn stl_solids_are_closed_and_outward() {
    let s = export();
    let dir = temp_dir("stl");
    let files = stl::write_stl_per_region(&dir.join("solids"), &s).unwrap();
    assert_eq!(
        files,
        [
            dir.join("solids/region1_lower.stl"),
            dir.join("solids/region2_upper.stl")
        ]
    );
    let one = stl::write_stl(&dir.join("all.stl"), &s).unwrap();
    let all = parse_stl(&std::fs::read_to_string(one).unwrap());
    assert_eq!(all.len(), 2);
    for (k, f) in files.iter().enumerate() {
        let solids = parse_stl(&std::fs::read_to_string(f).unwrap());
        assert_eq!(solids.len(), 1);
        let (name, tris, normals) = &solids[0];
        assert_eq!(name, &all[k].0);
        // lower: 6 quads; upper: 6 quads + the fault quad on both sides.
        assert_eq!(tris.len(), if k == 0 { 12 } else { 16 });
        let mut index: Vec<DVec3> = Vec::new();
        let mut polys = Vec::new();
        for (t, n) in tris.iter().zip(normals) {
            let ids: Vec<u32> = t
                .iter()
                .map(|p| match index.iter().position(|q| q == p) {
                    Some(i) => i as u32,
                    None => {
                        index.push(*p);
                        index.len() as u32 - 1
                    }
                })
                .collect();
            let g = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
            assert!((g - *n).length() < 1e-9);
            polys.push(ids);
        }
        assert!(closed(&polys), "{name} is watertight");
        let v = volume_of(&index, &polys);
        assert!((v - 16.0).abs() < 1e-6, "{name}: outward volume {v}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_export_leaves_no_file() {
    let s = export();
    let dir = temp_dir("fail");
    // The parent of the target is a file: nothing can be written.
    std::fs::write(dir.join("blocker"), b"x").unwrap();
    let target = dir.join("blocker").join("m.vtu");
    let e = vtk_xml::write_vtu_surfaces(&target, &s).unwrap_err();
    assert!(e.to_string().contains("blocker"), "{e}");
    // Invalid data is refused before a file is opened.
    let mut bad = export();
    bad.polygons[3][1] = 99;
    for (path, r) in [
        (
            "a.vtp",
            vtk_xml::write_vtp(&dir.join("a.vtp"), &bad).map(|_| ()),
        ),
        (
            "a.ts",
            gocad::write_gocad_surfaces(&dir.join("a.ts"), &bad, false).map(|_| ()),
        ),
        (
            "a.obj",
            obj::write_obj(&dir.join("a.obj"), &bad).map(|_| ()),
        ),
        (
            "a.stl",
            stl::write_stl(&dir.join("a.stl"), &bad).map(|_| ()),
        ),
    ] {
        let e = r.unwrap_err().to_string();
        assert!(e.contains("polygons[3]") && e.contains("99"), "{path}: {e}");
    }
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["blocker"]);
    std::fs::remove_dir_all(&dir).unwrap();
}
