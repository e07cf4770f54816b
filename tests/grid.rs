//! Grids of a model by ray shooting, checked against independent answers:
//! a slanted planar contact in closed form (labels and volume fractions),
//! the generalised winding number of the demo model's faces and its exact
//! point location, and every writer parsed back by an independent reader
//! (`quick-xml` for VTK XML, the Voxet header and raw files, the `.npy`
//! header).

#[path = "support/cli.rs"]
mod cli;
#[path = "support/fixtures.rs"]
mod fixtures;
use fixtures::{height, saved_slanted, slanted, small_demo, CUT};
#[path = "support/vtk.rs"]
mod vtk;
#[path = "support/winding.rs"]
mod winding;

use glam::DVec3;
use rayon::prelude::*;
use terrane::data::{Formation, FormationTable};
use terrane::geom::Aabb;
use terrane::grid::{label, ExportOptions, Grid, GridError, GridSpec, LabelOptions, MaskExpr};
use terrane::io::grid_export::{write_grid, GridExport, GridFormat};
use terrane::query::ModelLocator;
use terrane::topology::RegionId;

fn check_labels_against_the_plane(g: &Grid, b: &Aabb) -> usize {
    let spec = g.spec();
    let [nx, ny, nz] = spec.cells();
    let mut checked = 0;
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let p = spec.centre(i, j, k);
                let h = height(p.x, p.y);
                if (p.z - h).abs() < 1e-9 || p.cmplt(b.min).any() || p.cmpgt(b.max).any() {
                    continue;
                }
                let want = if p.z < h { 0 } else { 1 };
                let c = spec.index(i, j, k);
                assert_eq!(g.formation()[c], want, "cell ({i},{j},{k}) at {p}");
                // Region handles: the prism's layers are regions 1 and 2.
                assert_eq!(g.region()[c], want + 1, "cell ({i},{j},{k})");
                checked += 1;
            }
        }
    }
    checked
}

#[test]
fn labels_follow_a_slanted_contact_exactly() {
    let (m, t, b) = slanted();
    let loc = ModelLocator::new(&m, &t, &b).unwrap();
    let spec = GridSpec::regular(&b, [37, 23, 29]).unwrap();
    let g = label(&loc, &spec, &LabelOptions::default()).unwrap();
    assert_eq!(check_labels_against_the_plane(&g, &b), spec.len());
    // A rectilinear grid, finer near the contact, reaching past the box:
    // cells outside it have no data.
    let z = vec![
        -600.0, -500.0, -320.0, -300.0, -250.0, -240.0, -100.0, 0.0, 50.0,
    ];
    let x: Vec<f64> = (0..=20).map(|i| (i * i) as f64 * 2.5).collect();
    let spec = GridSpec::rectilinear([x, spec.edges(1).to_vec(), z]).unwrap();
    assert_eq!(spec.spacing(), None);
    let g = label(&loc, &spec, &LabelOptions::default()).unwrap();
    let [nx, ny, nz] = spec.cells();
    for j in 0..ny {
        for i in 0..nx {
            for k in [0, nz - 1] {
                let c = spec.index(i, j, k);
                assert_eq!((g.region()[c], g.formation()[c]), (-1, -1));
            }
        }
    }
    let inside = check_labels_against_the_plane(&g, &b);
    assert_eq!(inside, nx * ny * (nz - 2) - count_outside(&spec, &b));
}

/// Cells of `spec` whose centre lies outside `b` other than the bottom
/// and top layers (none here: x and y stay inside).
fn count_outside(spec: &GridSpec, b: &Aabb) -> usize {
    let [nx, ny, nz] = spec.cells();
    let mut n = 0;
    for k in 1..nz - 1 {
        for j in 0..ny {
            for i in 0..nx {
                let p = spec.centre(i, j, k);
                if p.x > b.max.x || p.y > b.max.y {
                    n += 1;
                }
            }
        }
    }
    n
}

/// The exact share of cell `(x0..x1) × (y0..y1) × (z0..z1)` below the
/// plane: along x the integrand is piecewise linear, so a fine midpoint
/// rule in y of exact integrals in x (breakpoints found in closed form).
fn exact_below(x: [f64; 2], y: [f64; 2], z: [f64; 2]) -> f64 {
    let dz = z[1] - z[0];
    // ∫ clamp((h(x, y) − z0) / dz, 0, 1) dx for h linear in x.
    let along_x = |yy: f64| -> f64 {
        let f = |xx: f64| ((height(xx, yy) - z[0]) / dz).clamp(0.0, 1.0);
        // Breakpoints where h crosses z0 and z1.
        let mut pts = vec![x[0], x[1]];
        for zz in z {
            let xb = (zz - CUT.a - CUT.c * yy) / CUT.b;
            if xb > x[0] && xb < x[1] {
                pts.push(xb);
            }
        }
        pts.sort_by(f64::total_cmp);
        // Linear between breakpoints: the trapezoid rule is exact.
        pts.windows(2)
            .map(|w| 0.5 * (f(w[0]) + f(w[1])) * (w[1] - w[0]))
            .sum()
    };
    // Along y the integral of a piecewise-linear-in-y function whose
    // breakpoints move with y: a fine midpoint rule (error ~1e-8).
    let n = 4000;
    let dy = (y[1] - y[0]) / n as f64;
    (0..n)
        .map(|i| along_x(y[0] + (i as f64 + 0.5) * dy) * dy)
        .sum::<f64>()
        / ((x[1] - x[0]) * (y[1] - y[0]))
}

#[test]
fn volume_fractions_are_within_their_stated_bound() {
    let (m, t, b) = slanted();
    let loc = ModelLocator::new(&m, &t, &b).unwrap();
    let spec = GridSpec::regular(&b, [10, 6, 10]).unwrap();
    let [nx, ny, nz] = spec.cells();
    let d = spec.spacing().unwrap();
    let slope = (CUT.b * CUT.b + CUT.c * CUT.c).sqrt();
    let exact: Vec<f64> = (0..spec.len())
        .into_par_iter()
        .map(|c| {
            let (i, j, k) = (c % nx, (c / nx) % ny, c / (nx * ny));
            let e = |a: usize, n: usize| [spec.edges(a)[n], spec.edges(a)[n + 1]];
            exact_below(e(0, i), e(1, j), e(2, k))
        })
        .collect();
    let mut worst = Vec::new();
    for s in [1, 2, 4, 8] {
        let g = label(&loc, &spec, &LabelOptions { fractions: Some(s) }).unwrap();
        let f = g.fractions().unwrap();
        assert_eq!((f.samples, f.values.len()), (s, 2));
        // The module's bound: one sheet of slope σ.
        let bound = slope * ((d.x * d.x + d.y * d.y) / 12.0).sqrt() / (s as f64 * d.z);
        let mut max_err: f64 = 0.0;
        let mut partial = 0;
        for (c, &ex) in exact.iter().enumerate() {
            let (lo, up) = (f.values[0][c] as f64, f.values[1][c] as f64);
            assert!((lo + up - 1.0).abs() < 1e-5, "cell {c}: {lo} + {up}");
            let err = (lo - ex).abs();
            assert!(
                err <= bound + 1e-6,
                "s = {s}, cell {c}: {lo} vs exact {ex} (bound {bound})"
            );
            max_err = max_err.max(err);
            if ex > 1e-6 && ex < 1.0 - 1e-6 {
                partial += 1;
            }
        }
        // The contact crosses many cells, so the test means something.
        assert!(partial >= nx * ny, "{partial} partial cells");
        eprintln!("s = {s}: max fraction error {max_err:.2e} (bound {bound:.2e})");
        worst.push(max_err);
    }
    // The midpoint rule converges.
    assert!(worst[3] < 0.5 * worst[0], "{worst:?}");

    // Densities: fraction-weighted, exact where a cell is all one unit.
    let g = label(&loc, &spec, &LabelOptions { fractions: Some(4) }).unwrap();
    let rho = g.density().unwrap();
    let f = g.fractions().unwrap();
    for (c, &r) in rho.iter().enumerate() {
        let want = 2800.0 * f.values[0][c] as f64 + 2600.0 * f.values[1][c] as f64;
        assert!((r as f64 - want).abs() < 1e-2, "cell {c}");
    }
    assert_eq!(rho[spec.index(0, 0, 0)], 2800.0);
    assert_eq!(rho[spec.index(0, 0, nz - 1)], 2600.0);
    // Without a density for a unit present, a clear error.
    let mut t2 = FormationTable::new();
    t2.insert(Formation::new("Lower")).unwrap();
    t2.insert(Formation::new("Upper").with_density(2600.0))
        .unwrap();
    let loc2 = ModelLocator::new(&m, &t2, &b).unwrap();
    let g2 = label(&loc2, &spec, &LabelOptions::default()).unwrap();
    match g2.density() {
        Err(GridError::NoDensity { formation }) => assert_eq!(formation, "Lower"),
        r => panic!("{r:?}"),
    }
}

#[test]
fn masks_select_regions_formations_and_layers() {
    let (m, mut t, b) = slanted();
    // A third, unused formation between them in age: a layer from the
    // oldest to the youngest spans all three.
    t.insert(Formation::new("Middle")).unwrap();
    let loc = ModelLocator::new(&m, &t, &b).unwrap();
    let spec = GridSpec::regular(&b, [20, 12, 10]).unwrap();
    let g = label(&loc, &spec, &LabelOptions::default()).unwrap();
    let count = |f: i32| g.formation().iter().filter(|&&x| x == f).count();
    let (lower, upper) = (count(0), count(1));
    assert_eq!(lower + upper, spec.len());
    let eval = |s: &str| s.parse::<MaskExpr>().unwrap().eval(&g).unwrap().count();
    assert_eq!(eval("formation:Lower"), lower);
    assert_eq!(eval("region:2"), upper);
    assert_eq!(eval("layer:Lower..Upper"), spec.len());
    assert_eq!(eval("layer:Upper"), upper);
    assert_eq!(eval("all - formation:Lower"), upper);
    assert_eq!(eval("!formation:Lower & region:1,2"), upper);
    assert_eq!(eval("formation:Lower & region:2"), 0);
    assert_eq!(
        eval("formation:Lower | (region:2 - formation:Upper)"),
        lower
    );
    let e = "formation:Granite"
        .parse::<MaskExpr>()
        .unwrap()
        .eval(&g)
        .unwrap_err();
    assert!(e.to_string().contains("no formation `Granite`"), "{e}");
    // Restriction: no data outside the mask, labels kept inside.
    let keep = "formation:Upper"
        .parse::<MaskExpr>()
        .unwrap()
        .eval(&g)
        .unwrap();
    let r = g.restricted(&keep).unwrap();
    for c in 0..spec.len() {
        if keep.cells()[c] {
            assert_eq!(r.formation()[c], 1);
        } else {
            assert_eq!((r.formation()[c], r.region()[c]), (-1, -1));
        }
    }
}

#[test]
fn the_demo_grid_agrees_with_point_location_and_the_winding_number() {
    let (r, b) = small_demo();
    let model = r.model();
    let loc = ModelLocator::new(model, r.formations(), &b).unwrap();
    let spec = GridSpec::regular(&b, [48, 32, 24]).unwrap();
    let g = label(&loc, &spec, &LabelOptions::default()).unwrap();
    // Exact point location of every centre, one point at a time.
    let [nx, ny, _] = spec.cells();
    let centres: Vec<DVec3> = (0..spec.len())
        .map(|c| spec.centre(c % nx, (c / nx) % ny, c / (nx * ny)))
        .collect();
    let located = loc.locate(&centres);
    for (c, l) in located.iter().enumerate() {
        let l = l.expect("centres are inside the box");
        assert_eq!(g.region()[c], l.region.index() as i32, "cell {c}");
        assert_eq!(
            g.formation()[c],
            l.formation.map_or(-1, |f| f.0 as i32),
            "cell {c}"
        );
    }
    // The independent answer on every 7th cell: the winding number.
    let tris = winding::oriented_triangles(model);
    let sample: Vec<usize> = (0..spec.len()).step_by(7).collect();
    let judged: Vec<(usize, Option<RegionId>)> = sample
        .par_iter()
        .map(|&c| (c, winding::judged_region(model, &tris, centres[c])))
        .collect();
    let mut checked = 0;
    for (c, want) in judged {
        let Some(want) = want else { continue };
        assert_eq!(
            g.region()[c],
            want.index() as i32,
            "cell {c} at {}",
            centres[c]
        );
        checked += 1;
    }
    assert!(
        checked * 100 >= sample.len() * 95,
        "{checked} of {}",
        sample.len()
    );
    // Every formation of the model appears, and air above the ground.
    let present: std::collections::HashSet<i32> = g.formation().iter().copied().collect();
    for (id, _) in r.formations().iter() {
        let in_model = model
            .topology()
            .regions()
            .any(|rg| model.formation(rg) == Some(id));
        if in_model {
            assert!(present.contains(&(id.0 as i32)), "{id:?} missing");
        }
    }
}

// ---- writers, parsed back ----

fn sample_export() -> (Grid, GridExport) {
    let (m, t, b) = slanted();
    let loc = ModelLocator::new(&m, &t, &b).unwrap();
    let spec = GridSpec::regular(&b, [8, 5, 4]).unwrap();
    let g = label(&loc, &spec, &LabelOptions { fractions: Some(2) }).unwrap();
    let e = g
        .export(
            "slanted",
            &ExportOptions {
                fractions: true,
                density: true,
            },
        )
        .unwrap();
    (g, e)
}

#[test]
fn vtk_image_and_rectilinear_grids_parse_back() {
    let (g, e) = sample_export();
    let dir = cli::scratch("grid", "vtk");
    std::fs::create_dir_all(&dir).unwrap();
    let names = [
        "formation",
        "region",
        "fraction_Lower",
        "fraction_Upper",
        "density",
    ];
    for format in [GridFormat::Vti, GridFormat::Vtr] {
        let path = dir.join(format!(
            "g.{}",
            if format == GridFormat::Vti {
                "vti"
            } else {
                "vtr"
            }
        ));
        let files = write_grid(&path, &e, format).unwrap();
        assert_eq!(files.last().unwrap(), &path);
        assert!(dir.join("g.legend.csv").exists());
        let (els, appended) = vtk::parse_vtk(&path);
        let root = if format == GridFormat::Vti {
            "ImageData"
        } else {
            "RectilinearGrid"
        };
        let attrs = &vtk::element(&els, root).attrs;
        assert_eq!(attrs["WholeExtent"], "0 8 0 5 0 4");
        let got: Vec<&str> = els
            .iter()
            .filter(|e| e.name == "DataArray")
            .map(|e| e.attrs["Name"].as_str())
            .collect();
        let (bytes, ty, count) = vtk::block(&els, &appended, "formation");
        assert_eq!((ty.as_str(), count), ("Int32", 160));
        assert_eq!(vtk::i32s(bytes), g.formation());
        let (bytes, ty, _) = vtk::block(&els, &appended, "fraction_Upper");
        let upper = &g.fractions().unwrap().values[1];
        assert_eq!((ty.as_str(), vtk::f32s(bytes)), ("Float32", upper.clone()));
        if format == GridFormat::Vti {
            assert_eq!(got, names);
            assert_eq!(attrs["Origin"], "0 0 -500");
            assert_eq!(attrs["Spacing"], "125 120 125");
        } else {
            assert_eq!(&got[..5], names);
            assert_eq!(&got[5..], ["x", "y", "z"]);
            let (z, _, _) = vtk::block(&els, &appended, "z");
            assert_eq!(vtk::f64s(z), vec![-500.0, -375.0, -250.0, -125.0, 0.0]);
        }
    }
    let legend = std::fs::read_to_string(dir.join("g.legend.csv")).unwrap();
    assert_eq!(
        legend.lines().collect::<Vec<_>>()[..3],
        [
            "code,formation,color,density",
            "-1,no data,,",
            "0,Lower,#808080,2800"
        ]
    );
    // A rectilinear grid is refused as ImageData, with the reason.
    let mut r = e.clone();
    r.spacing = None;
    let err = write_grid(&dir.join("r.vti"), &r, GridFormat::Vti).unwrap_err();
    assert!(err.to_string().contains("regular grid"), "{err}");
    assert!(!dir.join("r.vti").exists() && !dir.join("r.legend.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn voxet_npy_and_csv_parse_back() {
    let (g, e) = sample_export();
    let dir = cli::scratch("grid", "voxet");
    std::fs::create_dir_all(&dir).unwrap();
    let n = g.spec().len();
    // Voxet: header keys, one property file per property of the right size.
    let vo = dir.join("g.vo");
    write_grid(&vo, &e, GridFormat::Voxet).unwrap();
    let head = std::fs::read_to_string(&vo).unwrap();
    let key = |k: &str| -> Vec<String> {
        head.lines()
            .filter(|l| l.starts_with(&format!("{k} ")))
            .map(|l| l[k.len() + 1..].to_string())
            .collect()
    };
    assert!(head.starts_with("GOCAD Voxet 1\n") && head.ends_with("END\n"));
    assert_eq!(key("AXIS_N"), ["8 5 4"]);
    assert_eq!(key("AXIS_O"), ["62.5 60 -437.5"]);
    assert_eq!(key("AXIS_U"), ["875 0 0"]);
    let files = key("PROP_FILE");
    let sizes = key("PROP_ESIZE");
    assert_eq!(files.len(), 5);
    for (f, s) in files.iter().zip(&sizes) {
        let (id, name) = f.split_once(' ').unwrap();
        let (sid, size) = s.split_once(' ').unwrap();
        assert_eq!(id, sid);
        let data = std::fs::read(dir.join(name)).unwrap();
        assert_eq!(data.len(), n * size.parse::<usize>().unwrap(), "{name}");
    }
    let codes = std::fs::read(dir.join("g_formation@@")).unwrap();
    assert_eq!(
        codes.iter().map(|&c| c as i32).collect::<Vec<_>>(),
        g.formation()
    );
    let region: Vec<f32> = std::fs::read(dir.join("g_region@@"))
        .unwrap()
        .chunks(4)
        .map(|c| f32::from_be_bytes(c.try_into().unwrap()))
        .collect();
    assert_eq!(
        region,
        g.region().iter().map(|&r| r as f32).collect::<Vec<_>>()
    );
    // NumPy: the header's shape and type, the data after it.
    let npy = dir.join("g.npy");
    write_grid(&npy, &e, GridFormat::Npy).unwrap();
    for (file, descr, count) in [
        ("g.npy", "<i4", n),
        ("g.region.npy", "<i4", n),
        ("g.density.npy", "<f4", n),
        ("g.z.npy", "<f8", 5),
    ] {
        let b = std::fs::read(dir.join(file)).unwrap();
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let len = u16::from_le_bytes([b[8], b[9]]) as usize;
        let dict = std::str::from_utf8(&b[10..10 + len]).unwrap();
        assert!(dict.contains(&format!("'descr': '{descr}'")), "{dict}");
        let shape = if count == n { "(4, 5, 8)" } else { "(5,)" };
        assert!(dict.contains(&format!("'shape': {shape}")), "{dict}");
        let size: usize = descr[2..].parse().unwrap();
        assert_eq!(b.len() - 10 - len, count * size, "{file}");
    }
    let b = std::fs::read(&npy).unwrap();
    let len = u16::from_le_bytes([b[8], b[9]]) as usize;
    assert_eq!(vtk::i32s(&b[10 + len..]), g.formation());
    // CSV: a header and a row per cell, centres and codes.
    let csv = dir.join("g.csv");
    write_grid(&csv, &e, GridFormat::Csv).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(
        rows[0],
        "i,j,k,x,y,z,formation,region,fraction_Lower,fraction_Upper,density"
    );
    assert_eq!(rows.len(), n + 1);
    assert!(
        rows[1].starts_with("0,0,0,62.5,60,-437.5,0,1,1,0,2800"),
        "{}",
        rows[1]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn terrane_grid_writes_every_format_and_refuses_bad_requests() {
    let dir = cli::scratch("grid", "cli");
    std::fs::create_dir_all(&dir).unwrap();
    let model = saved_slanted(&dir);
    let run = |extra: &[&str]| {
        let mut a = vec!["grid", model.as_str(), "-q"];
        a.extend_from_slice(extra);
        cli::terrane(&a)
    };
    for out in ["g.vti", "g.vtr", "g.vo", "g.csv", "g.npy"] {
        let path = dir.join(out).display().to_string();
        let o = run(&[
            "--cells",
            "10,6,5",
            "--fractions",
            "--property",
            "density",
            "-o",
            &path,
        ]);
        assert!(
            o.status.success(),
            "{out}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(dir.join(out).exists(), "{out}");
    }
    let csv = std::fs::read_to_string(dir.join("g.csv")).unwrap();
    assert_eq!(csv.lines().count(), 301);
    // A mask: only the upper unit keeps its codes.
    let path = dir.join("m.csv").display().to_string();
    let o = run(&[
        "--spacing",
        "100,100,100",
        "--mask",
        "formation:Upper",
        "-o",
        &path,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(dir.join("m.csv")).unwrap();
    for row in text.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        assert!(f[6] == "1" || f[6].is_empty(), "{row}");
    }
    // A rectilinear grid as vtr.
    let path = dir.join("r.vtr").display().to_string();
    let o = run(&[
        "--cells",
        "4,4,1",
        "--z-edges",
        "-500,-300,-260,-240,0",
        "-o",
        &path,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Bad requests: a clear message, exit 1, nothing written.
    for (args, want) in [
        (vec!["--cells", "0,6,5"], "whole numbers"),
        (vec!["--cells", "10,6"], "three values"),
        (vec!["--spacing", "10,x,5"], "not a number"),
        (
            vec!["--cells", "4,4,1", "--z-edges", "0,-1"],
            "strictly increasing",
        ),
        (
            vec![
                "--cells",
                "4,4,1",
                "--z-edges",
                "-500,-300,0",
                "--format",
                "vti",
            ],
            "rectilinear",
        ),
        (
            vec!["--cells", "4,4,4", "--mask", "formation:Granite"],
            "no formation `Granite`",
        ),
        (
            vec!["--cells", "4,4,4", "--mask", "granite"],
            "not a mask term",
        ),
        (
            vec!["--cells", "4,4,4", "--property", "porosity"],
            "known: density",
        ),
        (vec!["--cells", "4,4,4", "--format", "tiff"], "unknown"),
        (vec!["--cells", "100000,100000,100"], "GB"),
    ] {
        let path = dir.join("bad.vti").display().to_string();
        let mut a = args.clone();
        a.extend(["-o", &path]);
        let o = run(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!dir.join("bad.vti").exists(), "{args:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
