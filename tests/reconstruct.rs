//! Voronoi reconstruction of formations into the Radial Edge model
//! (issue 5): layers, faults, lenses, back ends, point location,
//! incremental update.

use glam::DVec3;
use proptest::prelude::*;
use terrane::data::{Formation, FormationId, FormationKind, FormationTable};
use terrane::delaunay::Backend;
use terrane::discretize::{Rule, Side, Site};
use terrane::geom::Aabb;
use terrane::reconstruct::{reconstruct, Config, Reconstruction};
use terrane::topology::{FaceKind, RegionId};

#[path = "support/sites.rs"]
mod sites;
use sites::{fault_site, site, table, Rng};

const BOX: Aabb = Aabb {
    min: DVec3::new(0.0, 0.0, 0.0),
    max: DVec3::new(100.0, 100.0, 60.0),
};

/// A jittered grid of spacing `h` in the box, shifted to UTM-like
/// coordinates by `shift`.
fn grid(h: f64, rng: &mut Rng) -> Vec<DVec3> {
    let n = |s: f64| (s / h).round() as usize;
    let s = BOX.size();
    let mut out = Vec::new();
    for i in 0..n(s.x) {
        for j in 0..n(s.y) {
            for k in 0..n(s.z) {
                let c = DVec3::new(i as f64, j as f64, k as f64) + 0.5;
                let jit = DVec3::new(rng.next(), rng.next(), rng.next()) - 0.5;
                out.push(BOX.min + (c + 0.6 * jit) * h);
            }
        }
    }
    out
}

/// Pairs across the horizontal plane z = `z` (±δ), a grid of spacing `h`.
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

fn layers(shift: DVec3) -> (Vec<Site>, FormationTable, Aabb) {
    let (t, [a, b, c, _]) = table();
    let mut rng = Rng(7);
    let layer = |z: f64| {
        if z < 20.0 {
            a
        } else if z < 40.0 {
            b
        } else {
            c
        }
    };
    let mut sites: Vec<Site> = grid(6.0, &mut rng)
        .into_iter()
        .filter(|p| (p.z - 20.0).abs() > 1.0 && (p.z - 40.0).abs() > 1.0)
        .map(|p| site(p, layer(p.z)))
        .collect();
    pairs_across(20.0, 5.0, a, b, &mut sites);
    pairs_across(40.0, 5.0, b, c, &mut sites);
    for s in &mut sites {
        s.position += shift;
    }
    let bounds = Aabb {
        min: BOX.min + shift,
        max: BOX.max + shift,
    };
    (sites, t, bounds)
}

fn build(sites: &[Site], t: &FormationTable, b: &Aabb, backend: Backend) -> Reconstruction {
    let r = reconstruct(sites, t, b, &Config::on(backend)).unwrap();
    r.model().validate().unwrap();
    r
}

fn check_volumes_sum(r: &Reconstruction) {
    let total: f64 = r.report().regions.iter().map(|x| x.volume).sum();
    assert!(
        (total - r.report().box_volume).abs() <= 1e-9 * r.report().box_volume,
        "regions {total} vs box {}",
        r.report().box_volume
    );
}

fn check_sites_located(r: &Reconstruction) {
    let used: Vec<usize> = (0..r.sites().len())
        .filter(|&i| r.site_region()[i].is_some())
        .collect();
    let pts: Vec<DVec3> = used.iter().map(|&i| r.sites()[i].position).collect();
    let got = r.locate_many(&pts);
    for (k, &i) in used.iter().enumerate() {
        let l = got[k].expect("a site inside the box is located");
        assert_eq!(Some(l.formation), r.site_formation()[i], "site {i}");
        assert_eq!(Some(l.region), r.site_region()[i], "site {i}");
    }
}

#[test]
fn three_layers_give_three_regions_close_to_the_planes() {
    for shift in [DVec3::ZERO, DVec3::new(351_000.0, 5_400_000.0, -1200.0)] {
        let (sites, t, b) = layers(shift);
        let r = build(&sites, &t, &b, Backend::Pure);
        assert_eq!(r.report().regions.len(), 3, "{:?}", r.report().regions);
        let e = r.report().euler;
        assert_eq!(e.box_characteristic(), 1, "{e:?}");
        check_volumes_sum(&r);
        for reg in &r.report().regions {
            let name = &t.get(reg.formation).unwrap().name;
            let want = 100.0 * 100.0 * 20.0;
            assert!(
                (reg.volume - want).abs() < 0.02 * want,
                "{name}: {} vs {want}",
                reg.volume
            );
        }
        // Interfaces: every vertex of a face between A and B is within one
        // site spacing of z = 20 (in the local frame, z = 20 − 30).
        let m = &r.model();
        let region_of = |name: &str| m.regions_of_formation(t.id(name).unwrap())[0];
        for (lo, hi, z) in [("A", "B", 20.0), ("B", "C", 40.0)] {
            let faces = m.topology().interface(region_of(lo), region_of(hi));
            assert!(!faces.is_empty());
            let mut dev: f64 = 0.0;
            for f in faces {
                for v in m.topology().face_vertices(f) {
                    let p = m.world_position(v).unwrap() - shift;
                    dev = dev.max((p.z - z).abs());
                }
            }
            assert!(dev <= 5.0, "{lo}/{hi} deviates by {dev}");
        }
        // Box faces lie exactly on the box.
        for f in m.topology().faces() {
            if *m.attributes().face_kind.get(f) == FaceKind::ModelBox {
                let vs: Vec<DVec3> = m
                    .topology()
                    .face_vertices(f)
                    .iter()
                    .map(|&v| m.position(v).unwrap())
                    .collect();
                let on = (0..3).any(|k| {
                    let lo = r.frame().bounds.min[k];
                    let hi = r.frame().bounds.max[k];
                    vs.iter().all(|p| p[k] == lo) || vs.iter().all(|p| p[k] == hi)
                });
                assert!(on, "box face {f:?} off the box: {vs:?}");
            }
        }
        check_sites_located(&r);
    }
}

/// Formation of the faulted layers: a normal fault dipping 60° to +x
/// through (50, *, 30), hanging wall (x beyond the plane) down by 10.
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

fn fault_normal() -> DVec3 {
    // Plane x − 50 = (z − 30)·tan 30°: normal ∝ (1, 0, −tan 30°).
    DVec3::new(1.0, 0.0, -(30f64.to_radians().tan())).normalize()
}

fn fault_distance(p: DVec3) -> f64 {
    (p - DVec3::new(50.0, 0.0, 30.0)).dot(fault_normal())
}

fn fault_model(extent: Option<(f64, f64)>) -> (Vec<Site>, FormationTable, [FormationId; 4]) {
    let (t, ids) = table();
    let mut rng = Rng(11);
    let n = fault_normal();
    let on_patch = |p: DVec3| match extent {
        None => true,
        Some((y0, y1)) => p.y > y0 && p.y < y1 && p.z > 22.0 && p.z < 38.0,
    };
    let mut sites: Vec<Site> = grid(5.0, &mut rng)
        .into_iter()
        .filter(|&p| !(fault_distance(p).abs() < 3.5 && on_patch(p)))
        .map(|p| {
            site(
                p,
                if extent.is_some() {
                    ids[1]
                } else {
                    faulted(p, ids)
                },
            )
        })
        .collect();
    // Fault sites: pairs ±2 along the normal on a grid of spacing 2.5 over
    // the plane, close enough that each site's partner is its nearest
    // neighbour across (the adjacency rule of the discretisation).
    let along = DVec3::new(30f64.to_radians().tan(), 0.0, 1.0).normalize();
    // The rows run past the box (reconstruction drops what is outside) so
    // that a full fault cuts the box from side to side.
    for i in 0..40 {
        for j in 0..33 {
            let base =
                DVec3::new(50.0, 1.25 + 2.5 * i as f64, 30.0) + along * (-40.6 + 2.5 * j as f64);
            if !on_patch(base) {
                continue;
            }
            sites.push(fault_site(base + 2.0 * n, ids[3], Side::Plus, "fault.csv"));
            sites.push(fault_site(base - 2.0 * n, ids[3], Side::Minus, "fault.csv"));
        }
    }
    (sites, t, ids)
}

#[test]
fn a_normal_fault_offsets_two_layers() {
    let (sites, t, _) = fault_model(None);
    let r = build(&sites, &t, &BOX, Backend::Pure);
    assert!(r.report().recoloured > 0);
    assert!(r.report().fault_faces > 0);
    check_volumes_sum(&r);
    // Offset layers: A, B and C on each side of the fault, some of them
    // joined where the throw (10) is less than the thickness (20).
    let m = &r.model();
    let fault_faces: Vec<_> = m
        .topology()
        .faces()
        .filter(|&f| *m.attributes().face_kind.get(f) == FaceKind::Fault)
        .collect();
    let separating = fault_faces
        .iter()
        .filter(|&&f| {
            let (a, b) = m.topology().face_regions(f);
            m.formation(a) != m.formation(b)
        })
        .count();
    assert!(separating > 0, "the fault separates formations somewhere");
    // The fault cuts the box from side to side: every layer is split
    // into a footwall and a hanging-wall region.
    for f in ["A", "B", "C"] {
        assert_eq!(m.regions_of_formation(t.id(f).unwrap()).len(), 2, "{f}");
    }
    // Where A meets A across the fault, the fault faces separate two
    // regions of one formation.
    assert!(fault_faces.len() > separating);
    check_sites_located(&r);
    // Fault sites took a formation of the side they are on.
    for (i, s) in sites.iter().enumerate() {
        if s.rule == Rule::Fault && r.site_region()[i].is_some() {
            assert_ne!(r.site_formation()[i], Some(t.id("undetermined").unwrap()));
        }
    }
}

#[test]
fn a_fault_dying_out_inside_a_layer_gives_dangling_faces() {
    let (sites, t, ids) = fault_model(Some((30.0, 70.0)));
    let r = build(&sites, &t, &BOX, Backend::Pure);
    assert_eq!(r.report().regions.len(), 1, "{:?}", r.report().regions);
    assert_eq!(r.report().regions[0].formation, ids[1]);
    assert!(r.report().fault_faces > 0);
    assert_eq!(r.report().dangling_faces, r.report().fault_faces);
    assert!(!r.model().topology().lamina_edges().is_empty());
    assert!(r.report().euler.dangling_faces > 0);
    check_volumes_sum(&r);
}

#[test]
fn two_lenses_are_two_regions_of_one_formation() {
    let (t, [a, b, _, _]) = table();
    let mut rng = Rng(3);
    let lens = |p: DVec3| {
        let c1 = DVec3::new(25.0, 50.0, 30.0);
        let c2 = DVec3::new(75.0, 50.0, 30.0);
        (p - c1).length() < 15.0 || (p - c2).length() < 15.0
    };
    let sites: Vec<Site> = grid(4.0, &mut rng)
        .into_iter()
        .map(|p| site(p, if lens(p) { b } else { a }))
        .collect();
    let r = build(&sites, &t, &BOX, Backend::Pure);
    assert_eq!(r.model().regions_of_formation(b).len(), 2);
    assert_eq!(r.model().regions_of_formation(a).len(), 1);
    let lenses: Vec<f64> = r
        .report()
        .regions
        .iter()
        .filter(|x| x.formation == b)
        .map(|x| x.volume)
        .collect();
    let sphere = 4.0 / 3.0 * std::f64::consts::PI * 15f64.powi(3);
    for v in lenses {
        assert!((v - sphere).abs() < 0.15 * sphere, "{v} vs {sphere}");
    }
    check_volumes_sum(&r);
    check_sites_located(&r);
}

#[test]
fn air_above_a_topography_joins_the_exterior() {
    let mut t = FormationTable::new();
    let air = t
        .insert(Formation::new("Air").with_kind(FormationKind::Exterior))
        .unwrap();
    let rock = t.insert(Formation::new("Rock")).unwrap();
    let mut rng = Rng(5);
    let ground = |p: DVec3| 40.0 + 5.0 * (p.x / 20.0).sin();
    let sites: Vec<Site> = grid(5.0, &mut rng)
        .into_iter()
        .map(|p| site(p, if p.z > ground(p) { air } else { rock }))
        .collect();
    let r = build(&sites, &t, &BOX, Backend::Pure);
    assert_eq!(r.report().regions.len(), 1);
    let v = r.report().regions[0].volume;
    assert!((v - 100.0 * 100.0 * 40.0).abs() < 0.03 * 4e5, "{v}");
    assert_eq!(r.report().euler.box_characteristic(), 1);
    let top = r.locate(DVec3::new(50.0, 50.0, 59.0)).unwrap();
    assert_eq!((top.formation, top.region), (air, RegionId::EXTERIOR));
    assert_eq!(r.locate(DVec3::new(50.0, 50.0, 200.0)), None);
}

#[test]
fn lattice_sites_give_clean_polygons() {
    // Sites on an exact lattice: every Voronoi vertex is shared by many
    // co-spherical cells, and mirrors sit on the lattice too.
    let (t, [a, b, _, _]) = table();
    let mut sites = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..6 {
                let p = DVec3::new(i as f64, j as f64, k as f64) * 10.0 + 5.0;
                sites.push(site(p, if k < 3 { a } else { b }));
            }
        }
    }
    let r = build(&sites, &t, &BOX, Backend::Pure);
    assert_eq!(r.report().regions.len(), 2);
    // The interface is the plane z = 30 made of 100 squares; each box
    // side is one square per cell.
    let m = &r.model();
    let (ra, rb) = (m.regions_of_formation(a)[0], m.regions_of_formation(b)[0]);
    let faces = m.topology().interface(ra, rb);
    assert_eq!(faces.len(), 100);
    for f in faces {
        assert_eq!(m.topology().face_vertices(f).len(), 4);
        assert!((m.face_area(f).unwrap() - 100.0).abs() < 1e-9);
    }
    assert_eq!(r.report().box_faces, 2 * (100 + 60 + 60));
    assert_eq!(r.report().regions[0].volume, 100.0 * 100.0 * 30.0);
    check_volumes_sum(&r);
}

#[test]
fn incremental_insertion_equals_a_rebuild() {
    let (sites, t, b) = layers(DVec3::new(400_000.0, 6_000_000.0, 0.0));
    let (old, new) = sites.split_at(sites.len() - 40);
    let mut inc = build(old, &t, &b, Backend::Pure);
    let mut local_edits = 0;
    for chunk in new.chunks(8) {
        let rep = inc.insert_sites(chunk).unwrap();
        inc.model().validate().unwrap();
        if !rep.rebuilt {
            local_edits += 1;
        }
    }
    let full = build(&sites, &t, &b, Backend::Pure);
    assert_eq!(signature(&inc), signature(&full));
    assert!(local_edits > 0, "the common case is a local edit");
    check_sites_located(&inc);
}

/// Regions (formation, volume) and faces (kind, regions' formations,
/// area, centroid), sorted, rounded to 1e-9 relative.
/// (kind, formation, formation, area, centroid) of a face, rounded.
type FaceSignature = (u8, u32, u32, i64, [i64; 3]);

fn signature(r: &Reconstruction) -> (Vec<(u32, i64)>, Vec<FaceSignature>) {
    let q = |x: f64| (x * 1e6).round() as i64;
    let mut regions: Vec<_> = r
        .report()
        .regions
        .iter()
        .map(|x| (x.formation.0, q(x.volume)))
        .collect();
    regions.sort_unstable();
    let m = &r.model();
    let fid = |reg: RegionId| m.formation(reg).map(|f| f.0).unwrap_or(u32::MAX);
    let mut faces: Vec<_> = m
        .topology()
        .faces()
        .map(|f| {
            let (a, b) = m.topology().face_regions(f);
            let vs = m.topology().face_vertices(f);
            let c = vs.iter().map(|&v| m.position(v).unwrap()).sum::<DVec3>() / vs.len() as f64;
            let kind = *m.attributes().face_kind.get(f) as u8;
            let (fa, fb) = (fid(a).min(fid(b)), fid(a).max(fid(b)));
            (
                kind,
                fa,
                fb,
                q(m.face_area(f).unwrap()),
                [q(c.x), q(c.y), q(c.z)],
            )
        })
        .collect();
    faces.sort_unstable();
    (regions, faces)
}

#[cfg(all(feature = "native", not(feature = "pure-rust")))]
#[test]
fn both_back_ends_give_the_same_model() {
    for (sites, t, b) in [layers(DVec3::new(351_000.0, 5_400_000.0, 0.0)), {
        let (s, t, _) = fault_model(None);
        (s, t, BOX)
    }] {
        let pure = build(&sites, &t, &b, Backend::Pure);
        let cgal = build(&sites, &t, &b, Backend::Cgal);
        assert_eq!(signature(&pure), signature(&cgal));
        assert_eq!(
            pure.model().topology().num_faces(),
            cgal.model().topology().num_faces()
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn random_coloured_sites_always_validate(
        seed in 0u64..1_000_000,
        n in 20usize..300,
        colours in 1u32..4,
        lattice in any::<bool>(),
    ) {
        let (t, ids) = table();
        let mut rng = Rng(seed);
        let sites: Vec<Site> = (0..n)
            .map(|_| {
                let mut u = DVec3::new(rng.next(), rng.next(), rng.next());
                if lattice {
                    // Few distinct coordinates: duplicates and co-spherical
                    // sets everywhere.
                    u = (u * 4.0).floor() / 4.0 + 0.125;
                }
                let f = ids[(rng.next() * colours as f64) as usize % 3];
                site(BOX.min + u * BOX.size(), f)
            })
            .collect();
        let r = reconstruct(&sites, &t, &BOX, &Config::default()).unwrap();
        prop_assert!(r.model().validate().is_ok(), "{:?}", r.model().validate());
        check_volumes_sum(&r);
        check_sites_located(&r);
    }
}

#[test]
fn moving_sites_equals_a_rebuild_in_model_and_gravity() {
    use terrane::gravity::model::ModelGravity;
    let (mut sites, mut t, b) = layers(DVec3::new(400_000.0, 6_000_000.0, 0.0));
    for (k, rho) in [2300.0, 2500.0, 2700.0, 2900.0].into_iter().enumerate() {
        t.set_density(FormationId(k as u32), rho).unwrap();
    }
    let stations: Vec<DVec3> = (0..25)
        .map(|k| {
            let (i, j) = ((k % 5) as f64, (k / 5) as f64);
            b.min + DVec3::new(10.0 + 20.0 * i, 10.0 + 20.0 * j, b.max.z - b.min.z + 5.0)
        })
        .collect();
    // PureParallel differs from Pure only in bulk insertion.
    let backends: Vec<Backend> = Backend::all()
        .into_iter()
        .filter(|&b| b != Backend::PureParallel)
        .collect();
    for backend in backends {
        let mut inc = build(&sites, &t, &b, backend);
        let mut g = ModelGravity::new(inc.model(), &t, 2670.0, &stations).unwrap();
        let mut rng = Rng(11);
        let (mut local, mut rebuilt) = (0, 0);
        for step in 0..12 {
            // Batches of moves: small shifts of contact pairs, sites carried
            // across a contact (new shapes of the regions), and sites pushed
            // against the box (new mirrors).
            let moves: Vec<(usize, DVec3)> = (0..3)
                .map(|k| {
                    let i = (rng.next() * sites.len() as f64) as usize;
                    let p = sites[i].position;
                    let d = match (step + k) % 3 {
                        0 => DVec3::new(0.0, 0.0, 2.0 * rng.next() - 1.0),
                        1 => DVec3::new(0.0, 0.0, 25.0 * (rng.next() - 0.5)),
                        _ => DVec3::new(b.max.x - 0.5 - p.x, 0.0, 0.0),
                    };
                    let q = (p + d).clamp(b.min + 0.25, b.max - 0.25);
                    (i, q)
                })
                .collect();
            let mut distinct = moves.clone();
            distinct.sort_by_key(|m| m.0);
            distinct.dedup_by_key(|m| m.0);
            let rep = inc.move_sites(&distinct).unwrap();
            inc.model().validate().unwrap();
            g.update(inc.model(), &rep.removed_faces, &rep.added_faces)
                .unwrap();
            if rep.rebuilt {
                rebuilt += 1;
            } else {
                local += 1;
            }
            for &(i, q) in &distinct {
                sites[i].position = q;
            }
            let full = build(&sites, &t, &b, backend);
            assert_eq!(signature(&inc), signature(&full), "{backend:?} step {step}");
            let want = ModelGravity::new(full.model(), &t, 2670.0, &stations).unwrap();
            for (a, w) in g.gz().iter().zip(want.gz()) {
                assert!((a - w).abs() <= 1e-9 * w.abs().max(1e-3), "{a} vs {w}");
            }
        }
        check_sites_located(&inc);
        assert!(local > 0, "local edits happen");
        assert!(local + rebuilt == 12);
    }
    // Refusals change nothing.
    let mut r = build(&sites, &t, &b, Backend::Pure);
    let before = signature(&r);
    let outside = b.max + DVec3::splat(1.0);
    let onto = sites[1].position;
    for bad in [
        vec![(0, outside)],
        vec![(0, DVec3::new(f64::NAN, 0.0, 0.0))],
        vec![(sites.len(), onto)],
        vec![(0, onto)],
        vec![(2, onto + DVec3::X * 0.1), (2, onto)],
    ] {
        let err = r.move_sites(&bad).unwrap_err();
        assert!(err.to_string().contains("cannot move site"), "{err}");
        assert_eq!(signature(&r), before);
    }
}
