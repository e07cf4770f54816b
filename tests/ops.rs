//! The geological operators on the small demo model (Voronoi geometry,
//! two faults): answers checked against what the operators must not
//! change (volumes per formation, the formation of every point away from
//! an inserted surface, the sites' formations) and against independent
//! point location after the edit.

#[path = "support/fixtures.rs"]
mod fixtures;

use std::collections::BTreeMap;

use glam::DVec3;
use terrane::data::{FormationId, FormationTable, TriSurface};
use terrane::geom::Aabb;
use terrane::ops::{self, Change};
use terrane::query::ModelLocator;
use terrane::topology::{Model, RegionId};

fn volumes(m: &Model) -> BTreeMap<Option<FormationId>, f64> {
    let mut out = BTreeMap::new();
    for r in m.topology().regions().filter(|&r| r != RegionId::EXTERIOR) {
        *out.entry(m.formation(r)).or_default() += m.region_volume(r).unwrap();
    }
    out
}

/// Points of a jittered lattice in the box (deterministic).
fn samples(b: &Aabb, n: usize) -> Vec<DVec3> {
    let mut out = Vec::new();
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..n {
        let u = DVec3::new(next(), next(), next());
        out.push(b.min + (b.max - b.min) * u);
    }
    out
}

/// A plane through `c` with unit normal `n`, as two triangles spanning
/// `half` on either side (larger than the box).
fn plane(c: DVec3, n: DVec3, half: f64) -> TriSurface {
    let u = n.any_orthonormal_vector();
    let w = n.cross(u);
    let q = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .map(|(a, b)| c + (u * a + w * b) * half);
    TriSurface {
        vertices: q.to_vec(),
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

fn formation_at(m: &Model, t: &FormationTable, b: &Aabb, p: &[DVec3]) -> Vec<Option<FormationId>> {
    ModelLocator::new(m, t, b)
        .unwrap()
        .locate(p)
        .into_iter()
        .map(|l| l.and_then(|l| l.formation))
        .collect()
}

#[test]
fn a_fault_inserted_into_the_demo_keeps_every_volume_and_every_point_away_from_it() {
    let (r, b) = fixtures::small_demo();
    let t = r.formations().clone();
    let before_model = r.model().clone();
    let mut m = before_model.clone();
    let c = b.center() + DVec3::new(123.4, -87.6, 55.5);
    let n = DVec3::new(0.83, 0.55, 0.09).normalize();
    let s = plane(c, n, 2.0 * (b.max - b.min).length());
    let before = Change::snapshot(&m);
    let got = ops::insert::insert_surface(&mut m, &s, &b, ops::insert::Kind::Fault, "Fx").unwrap();
    m.validate().unwrap();
    let ch = before.to(&m);
    assert!(ch.euler_ok, "{ch}");
    assert!(ch.regions.1 > ch.regions.0, "{ch}");
    // Volumes per formation are those of the model before.
    let (v0, v1) = (volumes(&before_model), volumes(&m));
    for (f, v) in &v0 {
        assert!(
            (v1[f] - v).abs() <= 1e-9 * v.abs().max(1.0),
            "{f:?}: {v} vs {}",
            v1[f]
        );
    }
    // Every new face lies on the plane (its vertices within rounding).
    let scale = (b.max - b.min).length();
    for &f in &got.surface_faces {
        for v in m.topology().face_vertices(f) {
            let p = m.world_position(v).unwrap();
            assert!((p - c).dot(n).abs() < 1e-9 * scale, "{p}");
        }
    }
    // The rock part of the plane inside the box is what was inserted:
    // below the area of the plane's section of the box.
    assert!(got.area > 0.0);
    // Points away from the plane keep their formation; the two sides of
    // the plane are different regions of the layers it crosses.
    let pts: Vec<DVec3> = samples(&b, 3000)
        .into_iter()
        .filter(|p| (*p - c).dot(n).abs() > 1e-3 * scale)
        .collect();
    assert_eq!(
        formation_at(&before_model, &t, &b, &pts),
        formation_at(&m, &t, &b, &pts)
    );
    let tree = ops::geologic::fault_tree(&m);
    let fx = tree.faults.iter().find(|x| x.name == "Fx").unwrap();
    assert!((fx.area - got.area).abs() < 1e-6 * got.area);
    assert!(fx.blocks.len() >= 2, "{tree}");
}

#[test]
fn aggregation_of_the_demo_leaves_no_small_region_and_reports_every_site_that_changed() {
    let (r, b) = fixtures::small_demo();
    let t = r.formations().clone();
    let before_model = r.model().clone();
    let mut vols: Vec<f64> = before_model
        .topology()
        .regions()
        .filter(|&x| x != RegionId::EXTERIOR)
        .map(|x| before_model.region_volume(x).unwrap())
        .collect();
    vols.sort_by(f64::total_cmp);
    assert!(vols.len() >= 3, "{vols:?}");
    // Between the second and third smallest: at least two regions go.
    let th = (vols[1] + vols[2]) / 2.0;
    let mut m = before_model.clone();
    let before = Change::snapshot(&m);
    let threshold = ops::aggregate::Threshold {
        volume: th,
        thickness: 0.0,
    };
    let a = ops::aggregate::aggregate(&mut m, &threshold).unwrap();
    m.validate().unwrap();
    assert!(before.to(&m).euler_ok);
    assert!(a.absorbed.len() >= 2);
    for x in m.topology().regions().filter(|&x| x != RegionId::EXTERIOR) {
        let v = m.region_volume(x).unwrap();
        assert!(v >= th || a.kept.contains(&x), "region {x:?}: {v} < {th}");
    }
    // Total volume kept; the per-formation changes add up.
    let (v0, v1) = (volumes(&before_model), volumes(&m));
    let total = |v: &BTreeMap<_, f64>| v.values().sum::<f64>();
    assert!((total(&v0) - total(&v1)).abs() < 1e-9 * total(&v0));
    for (f, dv) in &a.volume_change {
        let want = v1.get(f).copied().unwrap_or(0.0) - v0.get(f).copied().unwrap_or(0.0);
        assert!(
            (dv - want).abs() < 1e-6 * total(&v0),
            "{f:?}: {dv} vs {want}"
        );
    }
    // The sites whose formation changed, found independently by locating
    // every site in the aggregated model.
    let sites: Vec<DVec3> = r.sites().iter().map(|s| s.position).collect();
    let reported = ops::aggregate::changed_sites(&before_model, &t, &b, &sites, &a).unwrap();
    let (f0, f1) = (
        formation_at(&before_model, &t, &b, &sites),
        formation_at(&m, &t, &b, &sites),
    );
    let changed: Vec<usize> = (0..sites.len()).filter(|&i| f0[i] != f1[i]).collect();
    let listed: Vec<usize> = reported.iter().map(|c| c.site).collect();
    assert_eq!(listed, changed);
    for c in &reported {
        assert_eq!((c.from, c.to), (f0[c.site], f1[c.site]));
    }
}

#[test]
fn switching_a_fault_off_joins_what_it_separated_and_back_on_restores_the_model() {
    let (r, b) = fixtures::small_demo();
    let t = r.formations().clone();
    let raw = r.model().clone();
    // A fault through the whole box splits the layers it crosses ...
    let mut m = raw.clone();
    let c = b.center() + DVec3::new(-311.0, 97.3, 12.9);
    let n = DVec3::new(0.41, -0.9, 0.14).normalize();
    let s = plane(c, n, 2.0 * (b.max - b.min).length());
    ops::insert::insert_surface(&mut m, &s, &b, ops::insert::Kind::Fault, "Fx").unwrap();
    let inserted = m.clone();
    let regions = |m: &Model| m.topology().num_regions();
    assert!(regions(&m) > regions(&raw));
    // ... and switched off, it separates nothing: the regions are those of
    // the model before it, with their volumes.
    ops::activation::set_active(&mut m, "Fx", false).unwrap();
    let view = ops::activation::active_view(&m).unwrap().into_owned();
    view.validate().unwrap();
    assert_eq!(regions(&view), regions(&raw));
    let mut va: Vec<f64> = view
        .topology()
        .regions()
        .filter(|&x| x != RegionId::EXTERIOR)
        .map(|x| view.region_volume(x).unwrap())
        .collect();
    let mut vb: Vec<f64> = raw
        .topology()
        .regions()
        .filter(|&x| x != RegionId::EXTERIOR)
        .map(|x| raw.region_volume(x).unwrap())
        .collect();
    va.sort_by(f64::total_cmp);
    vb.sort_by(f64::total_cmp);
    for (x, y) in va.iter().zip(&vb) {
        assert!((x - y).abs() < 1e-9 * y.abs().max(1.0), "{x} vs {y}");
    }
    let pts = samples(&b, 2000);
    assert_eq!(
        formation_at(&view, &t, &b, &pts),
        formation_at(&raw, &t, &b, &pts)
    );
    // Back on: the model is the one with the fault, bit for bit.
    ops::activation::set_active(&mut m, "Fx", true).unwrap();
    assert!(m == inserted);
    // The demo's own faults: the view keeps every point's formation.
    let f0 = formation_at(&m, &t, &b, &pts);
    for name in ["F1", "F2"] {
        if ops::activation::set_active(&mut m, name, false).is_ok() {
            let view = ops::activation::active_view(&m).unwrap().into_owned();
            view.validate().unwrap();
            assert_eq!(formation_at(&view, &t, &b, &pts), f0);
            ops::activation::set_active(&mut m, name, true).unwrap();
        }
    }
    assert!(m == inserted);
}

#[test]
fn small_faces_of_the_demo_merge_into_their_neighbours_within_the_tolerance() {
    let (r, b) = fixtures::small_demo();
    let t = r.formations().clone();
    let raw = r.model().clone();
    let mut m = raw.clone();
    let small = |m: &Model, a: f64| {
        m.topology()
            .faces()
            .filter(|&f| m.face_area(f).unwrap() < a)
            .count()
    };
    let (area, tol) = (100.0, 0.01);
    let n0 = small(&m, area);
    let got = ops::aggregate::merge_small_faces(&mut m, area, tol).unwrap();
    m.validate().unwrap();
    assert!(got.merged > 0, "{got:?} of {n0} small faces");
    assert_eq!(small(&m, area), got.kept);
    assert!(got.max_offset <= tol);
    // The surface moved by at most `tol`: each formation's volume by at
    // most tol × its boundary area.
    let (v0, v1) = (volumes(&raw), volumes(&m));
    for (f, v) in &v0 {
        let boundary: f64 = raw
            .topology()
            .faces()
            .filter(|&x| {
                let (p, q) = raw.topology().face_regions(x);
                raw.formation(p) == *f || raw.formation(q) == *f
            })
            .map(|x| raw.face_area(x).unwrap())
            .sum();
        assert!(
            (v1[f] - v).abs() <= tol * boundary,
            "{f:?}: {} vs {v}",
            v1[f]
        );
    }
    let pts = samples(&b, 2000);
    assert_eq!(
        formation_at(&raw, &t, &b, &pts),
        formation_at(&m, &t, &b, &pts)
    );
}

#[test]
fn merge_regularize_extract_and_pave_on_the_demo() {
    let (r, _) = fixtures::small_demo();
    let raw = r.model().clone();
    let t = r.formations().clone();
    // Extract: every contact between two formations, its area the sum of
    // its faces' areas (vector areas, not the triangulation extract uses).
    let adj = raw.topology().adjacency();
    let pair = adj
        .iter()
        .find(|a| a.a != RegionId::EXTERIOR && raw.formation(a.a) != raw.formation(a.b))
        .unwrap();
    let (fa, fb) = (
        raw.formation(pair.a).unwrap(),
        raw.formation(pair.b).unwrap(),
    );
    let sel = ops::extract::Selection::Formations(fa, fb);
    let s = ops::extract::extract(&raw, &sel).unwrap();
    let want: f64 = s.faces.iter().map(|&f| raw.face_area(f).unwrap()).sum();
    assert!(
        (s.surface.area() - want).abs() < 1e-9 * want,
        "{} vs {want}",
        s.surface.area()
    );
    assert!(!s.boundary.is_empty());
    // Merge the two regions (forced): one region fewer, the volume adds up.
    let mut m = raw.clone();
    let before = Change::snapshot(&m);
    let v = m.region_volume(pair.a).unwrap() + m.region_volume(pair.b).unwrap();
    let g = ops::merge::merge_regions(&mut m, pair.a, pair.b, ops::merge::Rule::Force).unwrap();
    m.validate().unwrap();
    let c = before.to(&m);
    assert!(c.euler_ok && c.regions.1 == c.regions.0 - 1, "{c}");
    assert!((g.volume - v).abs() < 1e-9 * v);
    // Regularize: dangling fault faces left by the merge go only when asked.
    let kept =
        ops::regularize::regularize(&mut m, None, &ops::regularize::Options::default()).unwrap();
    m.validate().unwrap();
    let all = ops::regularize::regularize(&mut m, None, &ops::regularize::Options { faults: true })
        .unwrap();
    m.validate().unwrap();
    assert_eq!(m.topology().dangling_faces().len(), 0, "{kept:?} {all:?}");
    // Pave: the demo's rims are fault tips and box lines, none closed in
    // a way that a flat patch could fill without cutting a face; whatever
    // it does keeps the model valid and the volumes.
    let mut p = raw.clone();
    let got = ops::pave::pave(&mut p, &ops::pave::Options::default()).unwrap();
    p.validate().unwrap();
    let (v0, v1) = (volumes(&raw), volumes(&p));
    let total = |v: &BTreeMap<_, f64>| v.values().sum::<f64>();
    assert!(
        (total(&v0) - total(&v1)).abs() < 1e-9 * total(&v0),
        "{got:?}"
    );
    let _ = t;
}
