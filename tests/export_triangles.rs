//! No export holds a zero-area triangle (issue 17, part 3). The model of
//! the `tests/data` project has edges of a few nanometres, whose ends are
//! one point in UTM coordinates: the triangulated exports (STL, GOCAD
//! TSurf) are read back and every triangle is tested exactly — three
//! points are on one line iff their projections on the three coordinate
//! planes are all collinear —, every region's STL solid is closed, and
//! every face's triangles cover its polygon's area.

#[path = "support/stl.rs"]
mod stl_text;
#[path = "support/vtk.rs"]
mod vtk;

use std::collections::HashMap;

use glam::{DVec2, DVec3};
use terrane::geom::intersect::orient2d;
use terrane::geom::polygon::newell;
use terrane::geom::predicates::Sign;
use terrane::io::export::SurfaceExport;
use terrane::io::{gocad, stl, vtk_xml};
use terrane::{BuildOptions, Project};

/// Exactly on one line (projections on xy, yz and zx all collinear).
fn flat(t: [DVec3; 3]) -> bool {
    let on = |f: fn(DVec3) -> DVec2| orient2d(f(t[0]), f(t[1]), f(t[2])) == Sign::Zero;
    on(|p| DVec2::new(p.x, p.y)) && on(|p| DVec2::new(p.y, p.z)) && on(|p| DVec2::new(p.z, p.x))
}

/// The export of the `tests/data` project's model, and how many model
/// vertices its faces use.
fn project_export() -> (SurfaceExport, usize) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/project.toml");
    let built = Project::open(&path)
        .unwrap()
        .build(&BuildOptions::default())
        .unwrap();
    let m = built.topology();
    let used = m
        .topology()
        .vertices()
        .filter(|&v| !m.topology().vertex_edges(v).is_empty())
        .count();
    (
        SurfaceExport::from_model(m, built.formations()).unwrap(),
        used,
    )
}

#[test]
fn the_project_exports_hold_no_zero_area_triangle() {
    let (s, used) = project_export();
    // The data this test is about: model vertices that are one point in
    // world coordinates (welded in the export).
    assert!(
        s.points.len() < used,
        "{} points for {used} vertices",
        s.points.len()
    );
    for p in &s.polygons {
        let n = p.len();
        assert!(n >= 3 && (0..n).all(|k| p[k] != p[(k + 1) % n]), "{p:?}");
    }

    // The triangles of every polygon: none flat, together its area.
    let tris = s.triangles();
    let mut area = vec![0.0; s.len()];
    for &(t, i) in &tris {
        let p = t.map(|k| s.points[k as usize]);
        assert!(!flat(p), "a flat triangle in polygon {i}: {p:?}");
        let poly: Vec<DVec3> = s.polygons[i]
            .iter()
            .map(|&k| s.points[k as usize])
            .collect();
        let n = newell(&poly).normalize();
        area[i] += (p[1] - p[0]).cross(p[2] - p[0]).dot(n) / 2.0;
    }
    for (i, poly) in s.polygons.iter().enumerate() {
        let pts: Vec<DVec3> = poly.iter().map(|&k| s.points[k as usize]).collect();
        let want = newell(&pts).length() / 2.0;
        assert!(
            (area[i] - want).abs() <= 1e-6 * want.max(1.0),
            "polygon {i}: triangles {} vs polygon {want}",
            area[i]
        );
    }

    let dir = std::env::temp_dir().join(format!("terrane-export-tris-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // STL: every region's solid, read back with an independent parser.
    let files = stl::write_stl_per_region(&dir.join("solids"), &s).unwrap();
    let mut stl_triangles = 0;
    for f in &files {
        for (name, tris, _) in stl_text::parse_stl(&std::fs::read_to_string(f).unwrap()) {
            // Closed: every directed edge is matched by its reverse, as
            // often (the points as read, bit for bit).
            let key = |p: DVec3| p.to_array().map(f64::to_bits);
            let mut edges: HashMap<([u64; 3], [u64; 3]), i64> = HashMap::new();
            for t in &tris {
                assert!(!flat(*t), "a flat STL facet in {name}: {t:?}");
                for k in 0..3 {
                    let (a, b) = (key(t[k]), key(t[(k + 1) % 3]));
                    *edges.entry((a.min(b), a.max(b))).or_default() += if a < b { 1 } else { -1 };
                }
            }
            assert!(edges.values().all(|&c| c == 0), "{name} is not closed");
            stl_triangles += tris.len();
        }
    }
    assert!(stl_triangles >= tris.len(), "{stl_triangles} STL facets");
    // GOCAD TSurf, read back with the crate's reader.
    let ts = gocad::write_gocad_surfaces(&dir.join("interfaces.ts"), &s, false).unwrap();
    let mut ts_triangles = 0;
    for o in gocad::read_gocad(&ts[0]).unwrap() {
        for t in &o.triangles {
            let p = t.map(|k| o.vertices[k as usize]);
            assert!(!flat(p), "a flat TSurf triangle in {}: {p:?}", o.name);
            ts_triangles += 1;
        }
    }
    assert_eq!(ts_triangles, tris.len());
    // VTK PolyData keeps the polygons: each, read back, has three or more
    // distinct points, not all on one line.
    let vtp = vtk_xml::write_vtp(&dir.join("boundary.vtp"), &s).unwrap();
    let (els, app) = vtk::parse_vtk(&vtp);
    let coords = vtk::f64s(vtk::block(&els, &app, "Points").0);
    let point = |i: i64| DVec3::from_slice(&coords[3 * i as usize..3 * i as usize + 3]);
    let conn = vtk::i64s(vtk::block(&els, &app, "connectivity").0);
    let offs = vtk::i64s(vtk::block(&els, &app, "offsets").0);
    assert_eq!(offs.len(), s.len());
    let mut start = 0;
    for &end in &offs {
        let p: Vec<DVec3> = conn[start..end as usize]
            .iter()
            .map(|&i| point(i))
            .collect();
        let n = p.len();
        assert!(n >= 3 && (0..n).all(|k| p[k] != p[(k + 1) % n]), "{p:?}");
        assert!(
            (1..n - 1).any(|k| !flat([p[0], p[k], p[k + 1]])),
            "a flat polygon {p:?}"
        );
        start = end as usize;
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
