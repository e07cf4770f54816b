//! ESRI ASCII grids, triangulation, and decimation by both back ends.

use glam::DVec3;
use terrane::data::{TriSurface, ValueError};
use terrane::decimate::{max_deviation, Backend, DecimateConfig, DecimateError};
use terrane::io::asc::{read_asc, read_asc_str, Grid};
use terrane::io::GridError;

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

#[test]
fn fixture_grid_and_nodata() {
    let g = read_asc(&data("dem.asc")).unwrap();
    assert_eq!((g.ncols, g.nrows), (12, 12));
    assert_eq!(g.spacing, [90.0, 90.0]);
    assert_eq!(g.origin, [548045.0, 7820045.0]);
    // The north-east node is NODATA.
    assert_eq!(g.node(11, 11), None);
    let s = g.triangulate().unwrap();
    assert_eq!(s.vertices.len(), 143);
    // 121 cells, the one at the NODATA corner keeps one triangle.
    assert_eq!(s.triangles.len(), 241);
    // Counter-clockwise from above: every normal points up.
    for t in &s.triangles {
        let [a, b, c] = t.map(|i| s.vertices[i as usize]);
        assert!((b - a).cross(c - a).z > 0.0);
    }
}

#[test]
fn header_variants() {
    let g = read_asc_str(
        "g.asc",
        "NCOLS 3\nNROWS 2\nXLLCENTER 100\nYLLCENTER 200\nDX 10\nDY 5\n1 2 3\n4 5 6\n",
    )
    .unwrap();
    assert_eq!(g.node(0, 0), Some(DVec3::new(100.0, 200.0, 4.0)));
    assert_eq!(g.node(2, 1), Some(DVec3::new(120.0, 205.0, 3.0)));
}

fn gerr(text: &str) -> GridError {
    read_asc_str("bad.asc", text).unwrap_err()
}

#[test]
fn bad_grids() {
    assert_eq!(
        gerr(""),
        GridError::Empty {
            file: "bad.asc".into()
        }
    );
    match gerr("ncols 2\nnrows 2\nxllcorner 0\ncellsize 1\n1 2\n3 4\n") {
        GridError::MissingHeader { field, line: 5, .. } => assert_eq!(field, "yllcorner"),
        e => panic!("{e}"),
    }
    match gerr("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 x\n") {
        GridError::BadNumber { line: 7, field, .. } => assert_eq!(field, "value 2"),
        e => panic!("{e}"),
    }
    match gerr("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3\n") {
        GridError::WrongCount {
            expected: 4,
            found: 3,
            ..
        } => {}
        e => panic!("{e}"),
    }
    match gerr("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize -1\n1 2\n3 4\n") {
        GridError::Value {
            field,
            source: ValueError::NotPositive(_),
            ..
        } => assert_eq!(field, "cellsize"),
        e => panic!("{e}"),
    }
    match gerr("ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 nan\n") {
        GridError::Value {
            field,
            source: ValueError::NotFinite,
            ..
        } => assert_eq!(field, "row 2 col 2"),
        e => panic!("{e}"),
    }
    match gerr("ncols 2.5\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n") {
        GridError::Value { line: 1, field, .. } => assert_eq!(field, "ncols"),
        e => panic!("{e}"),
    }
    // All NODATA: nothing to triangulate.
    let g = read_asc_str(
        "g.asc",
        "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nnodata_value -9\n-9 -9\n-9 -9\n",
    )
    .unwrap();
    assert!(g.triangulate().is_none());
}

/// A smooth DEM with a ridge, a flat plateau and a NODATA hole, in UTM
/// coordinates: the kind of input decimation meets in practice.
fn dem(n: usize) -> Grid {
    let mut values = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
            let hole = (x - 0.7).powi(2) + (y - 0.3).powi(2) < 0.004;
            let z = if x < 0.3 && y < 0.3 {
                120.0
            } else {
                100.0 + 30.0 * (-(((x - 0.5) * 4.0).powi(2))).exp() + 8.0 * (6.0 * y).sin() * x
            };
            values.push((!hole).then_some(z));
        }
    }
    Grid {
        ncols: n,
        nrows: n,
        origin: [548_000.0, 7_820_000.0],
        spacing: [25.0, 25.0],
        values,
    }
}

#[test]
fn pure_decimation_keeps_every_node_within_tolerance() {
    let g = dem(40);
    let s = g.triangulate().unwrap();
    for tol in [0.1, 0.5, 2.0] {
        let out = Backend::Pure
            .decimate(&s, &DecimateConfig::vertical(tol))
            .unwrap();
        assert!(out.triangles.len() < s.triangles.len());
        let dev = max_deviation(&out, &s.vertices, true);
        assert!(dev <= tol, "tolerance {tol}: deviation {dev}");
        // Surviving vertices are original nodes, exactly.
        for v in &out.vertices {
            assert!(s.vertices.contains(v));
        }
        // Still a height field facing up.
        for t in &out.triangles {
            let [a, b, c] = t.map(|i| out.vertices[i as usize]);
            assert!((b - a).cross(c - a).z > 0.0);
        }
    }
    // The flat plateau goes: a generous tolerance leaves few triangles.
    let coarse = Backend::Pure
        .decimate(&s, &DecimateConfig::vertical(2.0))
        .unwrap();
    assert!(
        coarse.triangles.len() * 4 < s.triangles.len(),
        "{}",
        coarse.triangles.len()
    );
}

#[test]
fn decimation_in_3d() {
    // A half cylinder is not a height field in every direction, but its
    // 3D distance bound still holds.
    let mut s = TriSurface::default();
    let (nu, nv) = (30u32, 10u32);
    for j in 0..nv {
        for i in 0..nu {
            let a = std::f64::consts::PI * i as f64 / (nu - 1) as f64;
            s.vertices
                .push(DVec3::new(10.0 * a.cos(), j as f64 * 2.0, 10.0 * a.sin()));
        }
    }
    for j in 0..nv - 1 {
        for i in 0..nu - 1 {
            let v = j * nu + i;
            s.triangles.push([v, v + nu + 1, v + 1]);
            s.triangles.push([v, v + nu, v + nu + 1]);
        }
    }
    let cfg = DecimateConfig {
        max_error: 0.2,
        vertical_only: false,
    };
    let out = Backend::Pure.decimate(&s, &cfg).unwrap();
    assert!(out.triangles.len() < s.triangles.len() / 2);
    assert!(max_deviation(&out, &s.vertices, false) <= 0.2);
}

#[test]
fn decimation_rejects_bad_input() {
    let s = TriSurface {
        vertices: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
        triangles: vec![[0, 1, 2]],
    };
    for b in Backend::all() {
        assert_eq!(
            b.decimate(&s, &DecimateConfig::vertical(-1.0)),
            Err(DecimateError::InvalidTolerance(-1.0))
        );
        let bad = TriSurface {
            triangles: vec![[0, 1, 3]],
            ..s.clone()
        };
        assert!(matches!(
            b.decimate(&bad, &DecimateConfig::vertical(1.0)),
            Err(DecimateError::InvalidSurface(_))
        ));
        let folded = TriSurface {
            vertices: s.vertices.clone(),
            triangles: vec![[0, 1, 2], [0, 2, 1]],
        };
        assert!(b.decimate(&folded, &DecimateConfig::vertical(1.0)).is_err());
    }
}

/// The differential test of the issue: both back ends keep every grid node
/// within the tolerance, and their triangle counts agree within 25%.
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
#[test]
fn native_and_pure_agree() {
    for (n, tol) in [(30, 0.25), (40, 1.0), (50, 3.0)] {
        let s = dem(n).triangulate().unwrap();
        let cfg = DecimateConfig::vertical(tol);
        let pure = Backend::Pure.decimate(&s, &cfg).unwrap();
        let native = Backend::OpenMesh.decimate(&s, &cfg).unwrap();
        for (name, out) in [("pure", &pure), ("openmesh", &native)] {
            let dev = max_deviation(out, &s.vertices, true);
            assert!(dev <= tol, "{name} n={n} tol={tol}: deviation {dev}");
        }
        let (a, b) = (pure.triangles.len() as f64, native.triangles.len() as f64);
        eprintln!(
            "n={n} tol={tol}: {} input, pure {a}, openmesh {b} triangles",
            s.triangles.len()
        );
        assert!(
            (a - b).abs() <= 0.25 * a.max(b),
            "n={n} tol={tol}: pure {a} vs openmesh {b} triangles"
        );
    }
}
