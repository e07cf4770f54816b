//! Exact cross-sections against independent answers: a slanted planar
//! contact in closed form (areas, contact lines) for vertical sections,
//! oblique lines, curtains and slices; an inclusion touching nothing (the
//! ring of the boundary region gets a hole); and on the demo model the
//! polygons against exact point location of random points of the plane.

#[path = "support/fixtures.rs"]
mod fixtures;
use fixtures::{height, saved_slanted, slanted, small_demo};

use glam::{DVec2, DVec3};
use terrane::data::{Formation, FormationKind, FormationTable};
use terrane::demo::truth::Rng;
use terrane::geom::polygon::inside_rings;
use terrane::geom::Aabb;
use terrane::query::ModelLocator;
use terrane::section::cut::ring_area;
use terrane::section::{Section, SectionSpec};
use terrane::topology::{Model, RegionId};

fn section(spec: &str) -> (Section, Model, ModelLocator) {
    let (m, t, b) = slanted();
    let loc = ModelLocator::new(&m, &t, &b).unwrap();
    let plane = spec.parse::<SectionSpec>().unwrap().plane(&b).unwrap();
    let s = plane.cut(&m, &loc).unwrap();
    (s, m, loc)
}

/// Area per formation id (0 Lower, 1 Upper).
fn areas(s: &Section) -> [f64; 2] {
    let mut a = [0.0; 2];
    for p in &s.polygons {
        assert!(
            ring_area(&p.rings[0]) > 0.0,
            "outer rings are counter-clockwise"
        );
        for h in &p.rings[1..] {
            assert!(ring_area(h) < 0.0, "holes are clockwise");
        }
        a[p.formation.unwrap().0 as usize] += p.area();
    }
    a
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * b.abs().max(1.0),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn vertical_sections_give_the_closed_form_areas_and_contact() {
    // y = 300: the contact is v = −280 + 0.15 u over u = x in [0, 1000].
    let (s, _, _) = section("y=300");
    let [lower, upper] = areas(&s);
    close(lower, 220.0 * 1000.0 + 0.075 * 1e6, "lower");
    close(upper, 500.0 * 1000.0 - lower, "upper");
    assert_eq!(s.polygons.len(), 2);
    let contacts: Vec<_> = s.contacts.iter().collect();
    assert!(!contacts.is_empty());
    for c in &contacts {
        for p in [c.a, c.b] {
            close(p.y, height(p.x, 300.0), "contact on the plane");
        }
        // Lower (region 1) on the right of a → b: the contact runs west.
        assert_eq!(c.right.index(), 1, "{c:?}");
    }
    // x = 1000 lies on the box side: the plane moves inside, nothing lost.
    let (s, _, _) = section("x=1000");
    let [lower, upper] = areas(&s);
    // v = −250 + 150 − 0.1 u over u = y − 0 in [0, 600].
    close(lower, 400.0 * 600.0 - 0.05 * 360_000.0, "lower at x = 1000");
    close(lower + upper, 600.0 * 500.0, "all of x = 1000");
}

#[test]
fn oblique_lines_and_curtains_cut_each_panel() {
    // A line from (100, 50) to (900, 550) beyond the box's north-east:
    // length 943.4; the contact along it is linear in u.
    let (s, _, _) = section("line:100,50,1100,675");
    let d = DVec2::new(1000.0, 625.0).normalize();
    let inside = 1000.0_f64.hypot(625.0) * 0.88; // leaves through y = 600
    let p = s.panels[0];
    close(p.domain[0][1], inside, "the panel stops at the box");
    let at = |u: f64| {
        let q = DVec2::new(100.0, 50.0) + d * u;
        height(q.x, q.y) + 500.0
    };
    // Trapezoid: the contact is linear along the line.
    let want = 0.5 * (at(0.0) + at(inside)) * inside;
    let [lower, upper] = areas(&s);
    close(lower, want, "lower along the line");
    close(lower + upper, inside * 500.0, "the panel's area");
    // A curtain of three panels, one partly outside the box.
    let (s, _, _) = section("polyline:0,0,500,300,800,300,800,-200");
    assert_eq!(s.panels.len(), 3);
    let lens = [500.0_f64.hypot(300.0), 300.0, 300.0];
    let mut total = 0.0;
    for (k, p) in s.panels.iter().enumerate() {
        let w = p.domain[0][1] - p.domain[0][0];
        close(w, lens[k], "panel width");
        let a: f64 = s
            .polygons
            .iter()
            .filter(|q| q.panel == k)
            .map(|q| q.area())
            .sum();
        close(a, w * 500.0, "panel area");
        total += a;
    }
    assert!(total > 0.0);
    // Panel 2 (800, 300) → (800, 0): u from 883.1 to 1183.1, contact at
    // z = −130 − 0.1 y.
    let u0 = s.panels[2].domain[0][0];
    let lower: f64 = s
        .polygons
        .iter()
        .filter(|q| q.panel == 2 && q.formation.unwrap().0 == 0)
        .map(|q| q.area())
        .sum();
    // ∫ (370 − 0.1 y) dy over y in [0, 300].
    close(lower, 370.0 * 300.0 - 0.05 * 90_000.0, "lower on panel 2");
    for c in s.contacts.iter().filter(|c| c.panel == 2) {
        for p in [c.a, c.b] {
            close(p.y, height(800.0, 300.0 - (p.x - u0)), "curtain contact");
        }
    }
}

#[test]
fn slices_follow_the_contact_trace() {
    // z = −250: Lower where 0.15 x > 0.1 y.
    let (s, _, _) = section("z=-250");
    let [lower, upper] = areas(&s);
    close(upper, 600.0 * 600.0 / 3.0, "upper");
    close(lower, 600_000.0 - upper, "lower");
    for c in &s.contacts {
        for p in [c.a, c.b] {
            close(0.15 * p.x, 0.1 * p.y, "trace");
        }
    }
    // A slice through the box top and bottom planes moves inside them.
    for z in ["z=0", "z=-500"] {
        let (s, _, _) = section(z);
        let [lower, upper] = areas(&s);
        close(lower + upper, 600_000.0, z);
    }
}

/// A tetrahedron of granite floating in a unit box of air: no face
/// reaches the box, so the air's ring is the whole slice with a hole.
#[test]
fn an_inclusion_is_a_hole_in_the_region_around_it() {
    let mut t = FormationTable::new();
    t.insert(Formation::new("Air").with_kind(FormationKind::Exterior))
        .unwrap();
    let granite = t.insert(Formation::new("Granite")).unwrap();
    let mut m = Model::new();
    let r = m.add_region(Some(granite));
    let o = DVec3::splat(0.2);
    let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z].map(|q| o + 0.5 * q);
    let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x)).collect();
    for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
        m.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r)
            .unwrap();
    }
    let b = Aabb {
        min: DVec3::ZERO,
        max: DVec3::ONE,
    };
    let loc = ModelLocator::new(&m, &t, &b).unwrap();
    let plane = "z=0.3".parse::<SectionSpec>().unwrap().plane(&b).unwrap();
    let s = plane.cut(&m, &loc).unwrap();
    // The slice of the tetrahedron at height 0.1 above its base: a right
    // triangle of legs 0.4.
    let rock: Vec<_> = s.polygons.iter().filter(|p| p.region == r).collect();
    assert_eq!(rock.len(), 1);
    close(rock[0].area(), 0.08, "triangle");
    let air: Vec<_> = s
        .polygons
        .iter()
        .filter(|p| p.region == RegionId::EXTERIOR)
        .collect();
    assert_eq!(air.len(), 1);
    assert_eq!(air[0].rings.len(), 2, "the rectangle and its hole");
    close(air[0].area(), 1.0 - 0.08, "air");
    assert_eq!(air[0].formation, t.exterior());
}

#[test]
fn demo_section_polygons_agree_with_point_location() {
    let (r, b) = small_demo();
    let loc = ModelLocator::new(r.model(), r.formations(), &b).unwrap();
    let c = b.center();
    for spec in [
        format!("y={}", c.y),
        format!("x={}", c.x + 1234.5),
        format!("z={}", b.min.z + 0.7 * b.size().z),
        format!(
            "polyline:{},{},{},{},{},{}",
            b.min.x + 100.0,
            b.min.y + 200.0,
            c.x,
            c.y,
            b.max.x - 300.0,
            b.min.y + 500.0
        ),
    ] {
        let plane = spec.parse::<SectionSpec>().unwrap().plane(&b).unwrap();
        let s = plane.cut(r.model(), &loc).unwrap();
        // The polygons tile each panel.
        for (k, p) in s.panels.iter().enumerate() {
            let want = (p.domain[0][1] - p.domain[0][0]) * (p.domain[1][1] - p.domain[1][0]);
            let got: f64 = s
                .polygons
                .iter()
                .filter(|q| q.panel == k)
                .map(|q| q.area())
                .sum();
            assert!((got - want).abs() < 1e-6 * want, "{spec}: {got} vs {want}");
        }
        // Random points of the plane: the polygon holding each has the
        // region exact point location gives (points within 1 m of a
        // contact are not judged).
        let mut rng = Rng::new(19, 1);
        let mut judged = 0;
        for _ in 0..2000 {
            let k = (rng.unit() * s.panels.len() as f64) as usize % s.panels.len();
            let p = s.panels[k];
            let uv = DVec2::new(
                p.domain[0][0] + rng.unit() * (p.domain[0][1] - p.domain[0][0]),
                p.domain[1][0] + rng.unit() * (p.domain[1][1] - p.domain[1][0]),
            );
            let near = s.contacts.iter().filter(|c| c.panel == k).any(|c| {
                let t = ((uv - c.a).dot(c.b - c.a) / (c.b - c.a).length_squared()).clamp(0.0, 1.0);
                (c.a + (c.b - c.a) * t).distance(uv) < 1.0
            });
            if near {
                continue;
            }
            let holder: Vec<_> = s
                .polygons
                .iter()
                .filter(|q| q.panel == k && inside_rings(uv, &q.rings))
                .collect();
            assert_eq!(holder.len(), 1, "{spec}: {uv} in {} polygons", holder.len());
            let want = loc.locate(&[p.world(uv)])[0].unwrap();
            assert_eq!(holder[0].region, want.region, "{spec}: {uv}");
            judged += 1;
        }
        assert!(judged > 1500, "{spec}: {judged}");
    }
}

#[path = "support/cli.rs"]
mod cli;
#[path = "support/vtk.rs"]
mod vtk;

fn triangle_area(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    0.5 * (b - a).cross(c - a).length()
}

#[test]
fn terrane_section_writes_polygons_in_every_format() {
    let dir = cli::scratch("sections", "cli");
    std::fs::create_dir_all(&dir).unwrap();
    let model = saved_slanted(&dir);
    let run = |extra: &[&str]| {
        let mut a = vec!["section", model.as_str(), "--plane", "y=300", "-q"];
        a.extend_from_slice(extra);
        cli::terrane(&a)
    };
    let lower = 220.0 * 1000.0 + 0.075 * 1e6;
    let out = |f: &str| dir.join(f).display().to_string();
    // CSV: the rings' shoelace areas.
    let o = run(&["-o", &out("s.csv")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(dir.join("s.csv")).unwrap();
    let mut rings: std::collections::BTreeMap<(usize, usize), (i32, Vec<DVec2>)> =
        Default::default();
    for row in text.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        let key = (f[0].parse().unwrap(), f[1].parse().unwrap());
        let e = rings
            .entry(key)
            .or_insert((f[5].parse().unwrap(), Vec::new()));
        e.1.push(DVec2::new(f[6].parse().unwrap(), f[7].parse().unwrap()));
    }
    let csv_lower: f64 = rings
        .values()
        .filter(|(f, _)| *f == 0)
        .map(|(_, r)| ring_area(r))
        .sum();
    close(csv_lower, lower, "csv");
    let contacts = std::fs::read_to_string(dir.join("s.contacts.csv")).unwrap();
    assert!(contacts.lines().count() > 1);
    assert!(contacts.lines().nth(1).unwrap().contains(",contact,"));
    // VTP: lines then triangles, world coordinates on the plane y = 300.
    let o = run(&["-o", &out("s.vtp")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (els, app) = vtk::parse_vtk(&dir.join("s.vtp"));
    let piece = vtk::element(&els, "Piece");
    let nl: usize = piece.attrs["NumberOfLines"].parse().unwrap();
    assert_eq!(nl, contacts.lines().count() - 1);
    let pts: Vec<DVec3> = vtk::f64s(vtk::block(&els, &app, "Points").0)
        .chunks(3)
        .map(|c| DVec3::new(c[0], c[1], c[2]))
        .collect();
    assert!(pts.iter().all(|p| p.y == 300.0));
    let formation = vtk::i32s(vtk::block(&els, &app, "formation").0);
    let kind = vtk::block(&els, &app, "kind").0.to_vec();
    // The second connectivity array is the polygons'.
    let polys = els
        .iter()
        .filter(|e| e.name == "DataArray" && e.attrs["Name"] == "connectivity")
        .nth(1)
        .unwrap();
    let off: usize = polys.attrs["offset"].parse().unwrap();
    let n = u64::from_le_bytes(app[off..off + 8].try_into().unwrap()) as usize;
    let tri = vtk::i64s(&app[off + 8..off + 8 + n]);
    let mut vtp_lower = 0.0;
    for (k, t) in tri.chunks(3).enumerate() {
        assert_eq!(kind[nl + k], 0);
        if formation[nl + k] == 0 {
            vtp_lower += triangle_area(pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]);
        }
    }
    close(vtp_lower, lower, "vtp");
    // GOCAD: a TSurf per formation, a PLine of the contact.
    let o = run(&["--format", "gocad", "-o", &out("s.ts")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ts = terrane::io::gocad::read_gocad(&dir.join("s.ts")).unwrap();
    assert_eq!(ts.len(), 2);
    let lo = ts.iter().find(|o| o.name.ends_with("__Lower")).unwrap();
    let a: f64 = lo
        .triangles
        .iter()
        .map(|t| {
            triangle_area(
                lo.vertices[t[0] as usize],
                lo.vertices[t[1] as usize],
                lo.vertices[t[2] as usize],
            )
        })
        .sum();
    close(a, lower, "gocad");
    let pl = terrane::io::gocad::read_gocad(&dir.join("s.pl")).unwrap();
    assert_eq!(pl.len(), 1);
    assert_eq!(pl[0].name, "Lower__Upper");
    for v in &pl[0].vertices {
        close(v.z, height(v.x, v.y), "PLine on the contact");
    }
    // PNG, and the refusals.
    let o = run(&["-o", &out("s.png")]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(&std::fs::read(dir.join("s.png")).unwrap()[1..4], b"PNG");
    let o = cli::terrane(&[
        "section",
        &model,
        "--plane",
        "map",
        "-o",
        &out("m.vtp"),
        "-q",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("picture only"));
    let o = run(&["-o", &out("s.tiff")]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("unknown section format"));
    assert!(!dir.join("m.vtp").exists() && !dir.join("s.tiff").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
