//! Stations, observed anomaly, misfit, station table and PNG maps.

use glam::DVec3;
use std::path::{Path, PathBuf};
use terrane::data::TriSurface;
use terrane::gravity::map::{map_size, write_png, MapGrid, Palette};
use terrane::gravity::observed::{read_observed, read_observed_str, write_table, Misfit};
use terrane::gravity::stations::{read_stations, read_stations_str, StationGrid};
use terrane::gravity::{Body, GravityError, PolyhedralModel};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/gravity")
        .join(name)
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("terrane-gravity-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The body the fixture `observed.csv` was computed from.
fn fixture_body() -> Body {
    let o = DVec3::new(451_000.0, 5_320_000.0, 0.0);
    Body::cuboid(
        o + DVec3::new(300.0, 200.0, -600.0),
        o + DVec3::new(700.0, 500.0, -150.0),
        250.0,
    )
}

#[test]
fn observed_fixture_misfit_recovers_base_level_and_noise() {
    let obs = read_observed(&data("observed.csv")).unwrap();
    assert_eq!(obs.stations.len(), 24);
    let computed = PolyhedralModel::new(&[fixture_body()])
        .unwrap()
        .gz(&obs.stations);
    let raw = Misfit::new(&obs.gz, &computed, false).unwrap();
    assert_eq!(raw.offset, 0.0);
    assert!((raw.mean - 1.5).abs() < 1e-9, "{}", raw.mean);
    assert!((raw.rms - (1.5f64 * 1.5 + 1e-4).sqrt()).abs() < 1e-9);
    let m = Misfit::new(&obs.gz, &computed, true).unwrap();
    assert!((m.offset - 1.5).abs() < 1e-9, "{}", m.offset);
    assert!(m.mean.abs() < 1e-12);
    assert!((m.rms - 0.01).abs() < 1e-9, "{}", m.rms);
    assert!((m.mean_abs - 0.01).abs() < 1e-9);
    assert!((m.max_abs - 0.01).abs() < 1e-9);
    for (k, r) in m.residual.iter().enumerate() {
        let noise = if k % 2 == 0 { 0.01 } else { -0.01 };
        assert!((r - noise).abs() < 1e-9);
    }
    // The station table round-trips through the observed reader.
    let dir = scratch("table");
    let path = dir.join("gravity.csv");
    write_table(&path, &obs.stations, &computed, Some((&obs.gz, &m))).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("x,y,z,gz,gz_obs,residual\n"));
    let back = read_observed_str("gravity.csv", &text).unwrap();
    assert_eq!(back, obs);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_csv_input_gives_typed_errors_naming_file_line_field() {
    let file = data("bad_observed.csv");
    let e = read_observed(&file).unwrap_err();
    assert_eq!(
        e,
        GravityError::BadNumber {
            file: file.display().to_string(),
            line: 4,
            field: "z".into(),
            text: "".into()
        }
    );
    assert!(
        e.to_string().contains("bad_observed.csv:4: column `z`"),
        "{e}"
    );
    let cases: [(&str, &str); 5] = [
        ("x,y,gz_obs\n1,2,3\n", "o.csv:1: missing column `z`"),
        (
            "x,y,z,gz_obs\n1,2,3,abc\n",
            "o.csv:2: column `gz_obs`: cannot parse `abc`",
        ),
        (
            "x,y,z,gz_obs\n1,2,3,4\n1,2,3,NaN\n",
            "o.csv:3: column `gz_obs`: cannot parse `NaN`",
        ),
        ("x,y,z,gz_obs\n1,2,3,4\n1,2\n", "o.csv:3:"),
        ("", "o.csv: file is empty"),
    ];
    for (text, want) in cases {
        let e = read_observed_str("o.csv", text).unwrap_err();
        assert!(e.to_string().starts_with(want), "{text:?}: {e}");
    }
    assert!(matches!(
        read_observed_str("o.csv", "x,y,z,gz_obs\n1,2,3,4\n1,2\n"),
        Err(GravityError::Malformed { line: 3, .. })
    ));
    assert!(matches!(
        read_observed_str("o.csv", "x,y,z,gz_obs\n"),
        Err(GravityError::Empty { .. })
    ));
    let missing = read_stations(&data("no_such_file.csv")).unwrap_err();
    assert!(matches!(missing, GravityError::Io { .. }));
    assert!(missing.to_string().contains("no_such_file.csv"));
    let e = read_stations_str("s.csv", "x,y,z\n1,2,3\n4,x5,6\n").unwrap_err();
    assert_eq!(
        e.to_string(),
        "s.csv:3: column `y`: cannot parse `x5` as a finite number"
    );
}

#[test]
fn stations_from_csv_grid_and_dem() {
    let s = read_stations(&data("stations.csv")).unwrap();
    assert_eq!(s.len(), 3);
    assert_eq!(s[2], DVec3::new(451_400.0, 5_320_200.0, 45.5));
    // Case-insensitive header, extra columns ignored.
    let s = read_stations_str("s.csv", "name,Z,X,Y\na,1,2,3\n").unwrap();
    assert_eq!(s, vec![DVec3::new(2.0, 3.0, 1.0)]);

    let g =
        StationGrid::spanning([451_000.0, 5_320_000.0], [452_000.0, 5_320_600.0], [11, 7]).unwrap();
    assert_eq!(g.len(), 77);
    let flat = g.at_height(50.0);
    assert_eq!(flat[76], DVec3::new(452_000.0, 5_320_600.0, 50.0));
    assert_eq!(flat[11], DVec3::new(451_000.0, 5_320_100.0, 50.0));
    assert!(StationGrid::new([0.0, 0.0], [0.0, 1.0], [2, 2]).is_err());
    assert!(StationGrid::new([0.0, 0.0], [1.0, 1.0], [0, 2]).is_err());

    // A DEM z = 100 + 0.01(x − x0) + 0.02(y − y0) triangulated on a 3×3 lattice
    // in UTM: linear, so draping is exact.
    let (x0, y0) = (450_900.0, 5_319_900.0);
    let z = |x: f64, y: f64| 100.0 + 0.01 * (x - x0) + 0.02 * (y - y0);
    let mut vertices = Vec::new();
    for j in 0..3 {
        for i in 0..3 {
            let (x, y) = (x0 + 600.0 * i as f64, y0 + 400.0 * j as f64);
            vertices.push(DVec3::new(x, y, z(x, y)));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..2u32 {
        for i in 0..2u32 {
            let a = j * 3 + i;
            triangles.push([a, a + 1, a + 4]);
            triangles.push([a, a + 4, a + 3]);
        }
    }
    let dem = TriSurface {
        vertices,
        triangles,
    };
    let draped = g.draped(&dem, 1.5).unwrap();
    for p in &draped {
        assert!((p.z - z(p.x, p.y) - 1.5).abs() < 1e-9, "{p}");
    }
    let outside = StationGrid::new([449_000.0, 5_320_000.0], [10.0, 10.0], [2, 2]).unwrap();
    assert!(matches!(
        outside.draped(&dem, 0.0),
        Err(GravityError::OutsideDem { .. })
    ));
}

fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

#[test]
fn png_maps_decode_with_the_expected_size() {
    let grid = StationGrid::spanning([451_000.0, 5_320_000.0], [452_000.0, 5_320_600.0], [41, 25])
        .unwrap();
    let stations = grid.at_height(40.0);
    let gz = PolyhedralModel::new(&[fixture_body()])
        .unwrap()
        .gz(&stations);
    let dir = scratch("maps");
    let computed = MapGrid::new(grid, gz.clone()).unwrap();
    let path = dir.join("computed.png");
    let size = write_png(&path, &computed, "COMPUTED GZ", "MGAL", Palette::Sequential).unwrap();
    assert_eq!(size, map_size(&grid));
    // The longer side of the plot is 480 px; aspect ratio kept (25/41 of it).
    assert_eq!(size, (136 + 480 + 160, 44 + 293 + 64));
    let (w, h, rgb) = decode(&path);
    assert_eq!((w, h), size);
    assert_eq!(rgb.len(), (w * h * 3) as usize);
    // Not blank: the raster has many colours, the margins hold black text.
    let mut colours: Vec<[u8; 3]> = rgb.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    assert!(colours.contains(&[0, 0, 0]));
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 50, "{} colours", colours.len());

    // A residual map from scattered stations, diverging palette, with holes.
    let obs = read_observed(&data("observed.csv")).unwrap();
    let res = MapGrid::from_scattered(&obs.stations, &obs.gz, [6, 4]).unwrap();
    assert!(res.values.iter().all(|v| v.is_finite()));
    let path = dir.join("residual.png");
    let size = write_png(&path, &res, "RESIDUAL", "MGAL", Palette::Diverging).unwrap();
    assert_eq!(decode(&path).0, size.0);
    // No temporary file is left next to the maps.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
