//! Topology-preserving smoothing (issue 6): a sphere, layers, a fault, a
//! thin layer; sites honoured, no self-intersection, same topology,
//! reproducible.

use glam::DVec3;
use std::collections::BTreeSet;
use terrane::data::{FormationId, FormationTable};
use terrane::discretize::{Side, Site};
use terrane::geom::Aabb;
use terrane::reconstruct::{reconstruct, Config, Reconstruction};
use terrane::smooth::{smooth, Method, SmoothConfig, SmoothReport};
use terrane::topology::{Model, RegionId};

#[path = "support/sites.rs"]
mod sites;
use sites::{fault_site, site, table, Rng};

const BOX: Aabb = Aabb {
    min: DVec3::new(0.0, 0.0, 0.0),
    max: DVec3::new(100.0, 100.0, 60.0),
};

fn grid(b: &Aabb, h: f64, rng: &mut Rng) -> Vec<DVec3> {
    let n = |s: f64| (s / h).round() as usize;
    let s = b.size();
    let mut out = Vec::new();
    for i in 0..n(s.x) {
        for j in 0..n(s.y) {
            for k in 0..n(s.z) {
                let c = DVec3::new(i as f64, j as f64, k as f64) + 0.5;
                let jit = DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5;
                out.push(b.min + (c + 0.6 * jit) * h);
            }
        }
    }
    out
}

fn pairs_across(z: f64, h: f64, below: FormationId, above: FormationId, out: &mut Vec<Site>) {
    let n = (100.0 / h) as usize;
    for i in 0..n {
        for j in 0..n {
            let x = (i as f64 + 0.5) * h;
            let y = (j as f64 + 0.5) * h;
            out.push(site(DVec3::new(x, y, z - 0.5), below));
            out.push(site(DVec3::new(x, y, z + 0.5), above));
        }
    }
}

/// Layers A | B | C with contacts at `z1` and `z2` (sites kept 1 away).
fn layers(z1: f64, z2: f64, h: f64) -> (Vec<Site>, FormationTable) {
    let (t, [a, b, c, _]) = table();
    let mut rng = Rng(7);
    let layer = |z: f64| {
        if z < z1 {
            a
        } else if z < z2 {
            b
        } else {
            c
        }
    };
    let mut sites: Vec<Site> = grid(&BOX, h, &mut rng)
        .into_iter()
        .filter(|p| {
            (p.z - z1).abs() > 1.0
                && (p.z - z2).abs() > 1.0
                && !(p.z > z1 && p.z < z2 && z2 - z1 < 4.0)
        })
        .map(|p| site(p, layer(p.z)))
        .collect();
    pairs_across(z1, 5.0, a, b, &mut sites);
    pairs_across(z2, 5.0, b, c, &mut sites);
    (sites, t)
}

fn fault_distance(p: DVec3) -> f64 {
    (p - DVec3::new(50.0, 0.0, 30.0)).dot(fault_normal())
}

fn fault_normal() -> DVec3 {
    DVec3::new(1.0, 0.0, -(30f64.to_radians().tan())).normalize()
}

fn faulted(p: DVec3, [a, b, c, _]: [FormationId; 4]) -> FormationId {
    let throw = if fault_distance(p) > 0.0 { 10.0 } else { 0.0 };
    let z = p.z + throw;
    if z < 20.0 {
        a
    } else if z < 40.0 {
        b
    } else {
        c
    }
}

fn fault_model() -> (Vec<Site>, FormationTable) {
    let (t, ids) = table();
    let mut rng = Rng(11);
    let n = fault_normal();
    let mut sites: Vec<Site> = grid(&BOX, 6.0, &mut rng)
        .into_iter()
        .filter(|&p| fault_distance(p).abs() >= 3.5)
        .map(|p| site(p, faulted(p, ids)))
        .collect();
    let along = DVec3::new(30f64.to_radians().tan(), 0.0, 1.0).normalize();
    for i in 0..40 {
        for j in 0..33 {
            let base =
                DVec3::new(50.0, 1.25 + 2.5 * i as f64, 30.0) + along * (-40.6 + 2.5 * j as f64);
            sites.push(fault_site(base + 2.0 * n, ids[3], Side::Plus, "fault.csv"));
            sites.push(fault_site(base - 2.0 * n, ids[3], Side::Minus, "fault.csv"));
        }
    }
    (sites, t)
}

const CENTRE: DVec3 = DVec3::new(20.0, 20.0, 20.0);
const RADIUS: f64 = 11.0;

/// A ball of B inside A, its surface sampled by pairs ±0.6 on a Fibonacci
/// lattice, a jittered grid elsewhere.
fn sphere() -> (Vec<Site>, FormationTable, Aabb) {
    let (t, [a, b, _, _]) = table();
    let bounds = Aabb {
        min: DVec3::ZERO,
        max: DVec3::splat(40.0),
    };
    let mut rng = Rng(5);
    let mut sites: Vec<Site> = grid(&bounds, 3.0, &mut rng)
        .into_iter()
        .filter(|p| ((*p - CENTRE).length() - RADIUS).abs() > 1.8)
        .map(|p| site(p, if (p - CENTRE).length() < RADIUS { b } else { a }))
        .collect();
    let n = (4.0 * std::f64::consts::PI * RADIUS * RADIUS / 4.0) as usize;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    for i in 0..n {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let rxy = (1.0 - z * z).sqrt();
        let u = DVec3::new(
            rxy * (golden * i as f64).cos(),
            rxy * (golden * i as f64).sin(),
            z,
        );
        sites.push(site(CENTRE + u * (RADIUS - 0.6), b));
        sites.push(site(CENTRE + u * (RADIUS + 0.6), a));
    }
    (sites, t, bounds)
}

fn build(sites: &[Site], t: &FormationTable, b: &Aabb) -> Reconstruction {
    let r = reconstruct(sites, t, b, &Config::default()).unwrap();
    r.model().validate().unwrap();
    r
}

/// Regions with formations, the adjacency graph, the Euler numbers that
/// do not depend on the triangulation.
type Signature = (
    Vec<(RegionId, Option<FormationId>)>,
    BTreeSet<(RegionId, RegionId)>,
    (i64, usize, i64, i64),
);

fn signature(m: &Model) -> Signature {
    let regions = m
        .topology()
        .regions()
        .map(|g| (g, m.formation(g)))
        .collect();
    let adj = m
        .topology()
        .adjacency()
        .iter()
        .map(|a| (a.a, a.b))
        .collect();
    let e = m.euler_summary_or();
    (regions, adj, e)
}

trait Euler {
    fn euler_summary_or(&self) -> (i64, usize, i64, i64);
}
impl Euler for Model {
    fn euler_summary_or(&self) -> (i64, usize, i64, i64) {
        let e = self.topology().euler_summary();
        (
            e.box_characteristic(),
            e.shells,
            e.shell_sum,
            e.vertex_pinches,
        )
    }
}

fn check(r: &Reconstruction, cfg: &SmoothConfig) -> (Model, SmoothReport) {
    let (m, rep) = smooth(r, cfg).unwrap();
    m.validate().unwrap();
    assert!(m
        .topology()
        .faces()
        .all(|f| m.topology().face_vertices(f).len() == 3));
    assert_eq!(signature(&m), signature(r.model()), "topology changed");
    assert!(rep.sites_tested > 0);
    assert_eq!(rep.sites_honoured, rep.sites_tested, "{rep:?}");
    assert_eq!(rep.self_intersections, 0, "{rep:?}");
    (m, rep)
}

fn interface_deviation(m: &Model, inner: RegionId, outer: RegionId) -> f64 {
    let (mut s, mut n) = (0.0, 0);
    let mut seen = BTreeSet::new();
    for f in m.topology().interface(inner, outer) {
        for v in m.topology().face_vertices(f) {
            if seen.insert(v) {
                let d = (m.world_position(v).unwrap() - CENTRE).length() - RADIUS;
                s += d * d;
                n += 1;
            }
        }
    }
    (s / n as f64).sqrt()
}

/// The sphere smoothed by both methods: deviation raw → smoothed, and the
/// reports.
fn smoothed_sphere() -> Vec<(Method, f64, f64, SmoothReport)> {
    let (sites, t, b) = sphere();
    let r = build(&sites, &t, &b);
    let fb = t.id("B").unwrap();
    let fa = t.id("A").unwrap();
    let inner = r.model().regions_of_formation(fb)[0];
    let outer = r.model().regions_of_formation(fa)[0];
    let raw = interface_deviation(r.model(), inner, outer);
    [Method::Curvature, Method::Taubin { mu: -0.53 }]
        .into_iter()
        .map(|method| {
            let cfg = SmoothConfig {
                method,
                ..SmoothConfig::default()
            };
            let (m, rep) = check(&r, &cfg);
            let got = interface_deviation(&m, inner, outer);
            eprintln!(
                "{method:?}: deviation {raw:.4} -> {got:.4}, sweeps {}, dihedral {:.4}/{:.4} -> {:.4}/{:.4}, curv dev {:.4} -> {:.4}, splits {}, clamped {}, folds {} shortened {} untangle {}",
                rep.sweeps, rep.before.mean_dihedral, rep.before.max_dihedral, rep.after.mean_dihedral,
                rep.after.max_dihedral, rep.before.curvature_deviation, rep.after.curvature_deviation,
                rep.split_vertices, rep.clamped, rep.folds, rep.shortened, rep.untangle_rounds
            );
            (method, raw, got, rep)
        })
        .collect()
}

/// Issue 6 asked for half the raw radius deviation; issue 16 retired that
/// test. The raw interface of a sphere sampled by site pairs lies wholly
/// outside it (the Voronoi vertices at +0.075 ± 0.009: bisectors of pairs
/// along neighbouring radii meet beyond the sphere), so the raw deviation
/// is a bias, not roughness; the smoothing is nearly volume-preserving
/// and keeps a +0.038 mean offset, under which the RMS cannot go. What it
/// does remove, the roughness, is what this test bounds.
#[test]
fn a_sphere_gets_rounder_and_keeps_its_sites() {
    for (method, raw, got, rep) in smoothed_sphere() {
        // `check` asserted every site inside, no self-intersection, same
        // topology. Measured: 0.0757 -> 0.049 (both methods), mean
        // dihedral 0.40 -> 0.085 rad.
        assert!(got <= 0.7 * raw, "{method:?}: {raw} -> {got}");
        assert!(rep.after.mean_dihedral < 0.25 * rep.before.mean_dihedral);
        assert!(rep.max_volume_change() < 0.1, "{:?}", rep.volumes);
    }
}

#[test]
fn three_layers_keep_their_topology() {
    let (sites, t) = layers(20.0, 40.0, 6.0);
    let r = build(&sites, &t, &BOX);
    let (_, rep) = check(&r, &SmoothConfig::default());
    eprintln!("layers: {rep:?}");
    assert!(
        rep.after.mean_dihedral < rep.before.mean_dihedral
            || rep.after.max_dihedral < rep.before.max_dihedral
    );
}

#[test]
fn a_faulted_model_keeps_its_topology() {
    let (sites, t) = fault_model();
    let r = build(&sites, &t, &BOX);
    let (_, rep) = check(&r, &SmoothConfig::default());
    eprintln!(
        "fault: sweeps {} split {} lines {} fixed {}",
        rep.sweeps, rep.split_vertices, rep.line_vertices, rep.fixed_vertices
    );
    assert!(rep.line_vertices > 0);
}

#[test]
fn a_thin_layer_stays_connected() {
    let (sites, t) = layers(29.0, 31.0, 6.0);
    let r = build(&sites, &t, &BOX);
    let b = t.id("B").unwrap();
    assert_eq!(r.model().regions_of_formation(b).len(), 1);
    let (m, rep) = check(&r, &SmoothConfig::default());
    assert_eq!(m.regions_of_formation(b).len(), 1);
    let g = m.regions_of_formation(b)[0];
    let v = rep.volumes.iter().find(|x| x.region == g).unwrap();
    assert!(v.after > 0.5 * v.before, "{v:?}");
}

#[test]
fn a_fixed_seed_is_reproducible() {
    let (sites, t, b) = sphere();
    let r = build(&sites, &t, &b);
    let cfg = SmoothConfig {
        max_sweeps: 5,
        ..SmoothConfig::default()
    };
    let (m1, r1) = smooth(&r, &cfg).unwrap();
    let (m2, r2) = smooth(&r, &cfg).unwrap();
    assert_eq!(m1, m2);
    assert_eq!(r1, r2);
    // The parallel sweep does not depend on the number of threads.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let (m4, r4) = pool.install(|| smooth(&r, &cfg).unwrap());
    assert_eq!(m1, m4);
    assert_eq!(r1, r4);
    let (m3, _) = smooth(&r, &SmoothConfig { seed: 99, ..cfg }).unwrap();
    assert_ne!(m1.geometry().positions, m3.geometry().positions);
}

#[test]
fn a_bad_shrink_is_refused() {
    let (sites, t, b) = sphere();
    let r = build(&sites, &t, &b);
    let e = smooth(
        &r,
        &SmoothConfig {
            shrink: 1.0,
            ..SmoothConfig::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("shrink"));
}

/// The colour classes of a parallel sweep: every mover once, and no member
/// of a class writes a position another member reads (so a class's moves,
/// computed from one state, are a sequential visit in any order).
#[test]
fn colour_classes_are_independent_and_cover_every_mover() {
    use terrane::smooth::mesh::{face_pairs, BoundaryMesh};
    use terrane::smooth::split::split_degree_four;
    let (sites, t) = fault_model();
    let r = build(&sites, &t, &BOX);
    let mut model = r.model().clone();
    let mut pairs = face_pairs(&r);
    split_degree_four(&mut model, &mut pairs).unwrap();
    let bm = BoundaryMesh::extract(&model, &r, &pairs, 0.9).unwrap();
    let mut order = bm.movable();
    order.reverse();
    let classes = bm.colour_classes(&order);
    assert!(
        classes.len() > 1 && classes.len() < order.len() / 10,
        "{}",
        classes.len()
    );
    let mut seen: Vec<usize> = classes.iter().flatten().copied().collect();
    seen.sort_unstable();
    let mut want = order.clone();
    want.sort_unstable();
    assert_eq!(seen, want);
    // Writes and reads recomputed here from the mesh, independently of
    // `conflicts`.
    let writes = |m: usize| bm.cluster[m].clone();
    let reads = |m: usize| {
        let mut r = BTreeSet::new();
        for w in writes(m) {
            r.insert(w);
            for &a in &bm.nbrs[w] {
                r.insert(a);
                r.extend(bm.nbrs[a].iter().copied());
            }
            for &f in &bm.vert_faces[w] {
                r.extend(bm.faces[f].iter().copied());
            }
        }
        r
    };
    for class in &classes {
        let read: Vec<BTreeSet<usize>> = class.iter().map(|&m| reads(m)).collect();
        for (x, &a) in class.iter().enumerate() {
            for (y, _) in class.iter().enumerate().filter(|&(y, _)| y != x) {
                assert!(
                    writes(a).iter().all(|w| !read[y].contains(w)),
                    "movers {a} and {} of one class conflict",
                    class[y]
                );
            }
        }
    }
}

#[test]
fn keep_positive_smoothing_of_the_raw_1000_m_demo_keeps_its_guarantees() {
    // The 2001 method's demo model (observed sites only), smoothed as the
    // demo smooths. The split halves' positive placement left 5 contacts
    // at the sweeps' start, and the guarded untangling pulled back to
    // them: the smoothing was refused and `demo --truth`'s "raw +
    // smoothed" row was the raw model. Unguarded untangling steps now
    // clear what the guarded ones leave.
    use terrane::demo::cadomian;
    use terrane::{BuildOptions, Project, SmoothingPolicy};
    let res = 1_000.0;
    let mut sites = cadomian::config(res);
    sites.interpolation.enabled = false;
    let cfg = SmoothConfig {
        max_sweeps: 30,
        keep_positive: true,
        ..SmoothConfig::default()
    };
    let built = Project::from_data("raw demo", cadomian::data(res), sites)
        .with_bounds(cadomian::extent().bounds)
        .build(&BuildOptions {
            smoothing: Some(cfg),
            policy: SmoothingPolicy::Refuse,
            ..BuildOptions::default()
        })
        .unwrap();
    let report = built.smoothing().expect("smoothed");
    assert!(built.is_smoothed());
    assert!(report.guarantees_hold(), "{report:?}");
    assert_eq!(report.self_intersections, 0);
    assert!(report.sites_tested > 5_000, "{}", report.sites_tested);
    built.topology().validate().unwrap();
}
