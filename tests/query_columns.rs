//! Point location by vertical ray shooting (`query::columns`) against
//! independent answers: the nearest-site location of the raw demo model,
//! and a closed-form plane.

use glam::DVec3;
use rstar::RTree;
use terrane::data::{Formation, FormationTable, Provenance};
use terrane::demo::cadomian;
use terrane::demo::truth::{ContactTri, Rng};
use terrane::discretize::{discretize, Rule, Site};
use terrane::geom::Aabb;
use terrane::query::ColumnLocator;
use terrane::reconstruct::{reconstruct, Config, Reconstruction};
use terrane::topology::Model;

/// Every face of `model` as fan triangles, world coordinates.
fn face_triangles(model: &Model) -> RTree<ContactTri> {
    let mut out = Vec::new();
    for f in model.topology().faces() {
        let ring: Vec<DVec3> = model
            .topology()
            .face_vertices(f)
            .iter()
            .map(|&v| model.world_position(v).unwrap())
            .collect();
        for i in 1..ring.len() - 1 {
            out.push(ContactTri {
                p: [ring[0], ring[i], ring[i + 1]],
            });
        }
    }
    RTree::bulk_load(out)
}

#[test]
fn ray_shooting_agrees_with_nearest_site_location_on_the_raw_demo_model() {
    let res = cadomian::SMALL_RESOLUTION;
    let data = cadomian::data(res);
    let d = discretize(&data, &cadomian::config(res)).unwrap();
    let b = cadomian::extent().bounds;
    let r = reconstruct(&d.sites, &d.formations, &b, &Config::default()).unwrap();
    let loc = ColumnLocator::new(r.model(), &b).unwrap();
    let n = 20_000;
    let mut rng = Rng::new(16, 3);
    let points: Vec<DVec3> = (0..n)
        .map(|_| b.min + b.size() * DVec3::new(rng.unit(), rng.unit(), rng.unit()))
        .collect();
    let ours = loc.locate(&points);
    let theirs = r.locate_many(&points);
    let faces = face_triangles(r.model());
    let mut disagree = 0;
    for ((p, a), t) in points.iter().zip(&ours).zip(&theirs) {
        let t = t.map(|l| l.region);
        assert!(a.is_some(), "{p} is inside the box");
        if *a != t {
            disagree += 1;
            let near = faces.nearest_neighbor(&p.to_array()).unwrap();
            let d = rstar::PointDistance::distance_2(near, &p.to_array()).sqrt();
            assert!(
                d < 1e-6 * b.diagonal(),
                "{p}: {a:?} vs {t:?}, {d} m from a face"
            );
        }
    }
    assert!(
        disagree as f64 <= 1e-3 * n as f64,
        "{disagree} of {n} points disagree"
    );
    // Columns far outside the box locate nothing.
    assert_eq!(
        loc.locate_column(b.min.x - 10.0, b.min.y, &[0.0]),
        vec![None]
    );
}

/// Sites on a lattice of spacing 50 m in a 400 m box around a UTM-like
/// origin, `Top` above z = 0 and `Base` below; faces on integer multiples
/// of 50 m, so columns through lattice lines hit edges and vertices.
pub fn plane_model() -> (Reconstruction, Aabb, [terrane::data::FormationId; 2]) {
    let mut t = FormationTable::new();
    let top = t.insert(Formation::new("Top")).unwrap();
    let base = t.insert(Formation::new("Base")).unwrap();
    let o = DVec3::new(350_000.0, 5_400_000.0, 0.0);
    let mut sites = Vec::new();
    for i in 0..8 {
        for j in 0..8 {
            for k in 0..8 {
                let p = DVec3::new(i as f64, j as f64, k as f64 - 4.0) * 50.0 + 25.0;
                let f = if p.z > 0.0 { top } else { base };
                sites.push(Site {
                    position: o + DVec3::new(p.x - 200.0, p.y - 200.0, p.z),
                    formation: f,
                    rule: Rule::Point,
                    observation: Provenance::line("lattice.csv", 1),
                    side: None,
                });
            }
        }
    }
    let b = Aabb {
        min: o - DVec3::splat(200.0),
        max: o + DVec3::splat(200.0),
    };
    let r = reconstruct(&sites, &t, &b, &Config::default()).unwrap();
    (r, b, [top, base])
}

#[test]
fn a_lattice_model_of_a_plane_locates_every_point_off_the_plane() {
    let (r, b, [top, base]) = plane_model();
    let loc = ColumnLocator::new(r.model(), &b).unwrap();
    let mut rng = Rng::new(7, 0);
    let mut points = Vec::new();
    for _ in 0..20_000 {
        points.push(b.min + b.size() * DVec3::new(rng.unit(), rng.unit(), rng.unit()));
    }
    // Columns exactly through the faces' vertical edges and corners, the
    // box's sides and corners included (on its east and north sides the
    // column is taken one float inside).
    for i in 0..=8 {
        for j in 0..=8 {
            for z in [-150.0, -0.01, 0.01, 120.0] {
                points.push(b.min + DVec3::new(50.0 * i as f64, 50.0 * j as f64, 200.0 + z));
            }
        }
    }
    let found = loc.locate(&points);
    let size = b.size().x;
    let mut checked = 0;
    for (p, reg) in points.iter().zip(found) {
        let z = p.z - b.center().z;
        if z.abs() <= 1e-6 * size {
            continue;
        }
        let want = if z > 0.0 { top } else { base };
        assert_eq!(reg.and_then(|x| r.model().formation(x)), Some(want), "{p}");
        checked += 1;
    }
    assert!(checked > 20_000);
}
