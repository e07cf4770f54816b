//! Gravity of a topological model, face by face: against independent
//! closed-body evaluations region by region, superposition, and the
//! incremental update against a full recompute.

#[path = "support/voxels.rs"]
mod voxels;

use glam::DVec3;
use terrane::data::{Formation, FormationId, FormationKind, FormationTable};
use terrane::gravity::model::{region_bodies, ModelGravity};
use terrane::gravity::{Body, GravityError, PolyhedralModel};
use terrane::topology::{FaceId, Model, RegionId, VertexId};

const ORIGIN: DVec3 = DVec3::new(352_000.0, 5_410_000.0, 0.0);
const REFERENCE: f64 = 2_670.0;

fn table() -> (FormationTable, [FormationId; 3]) {
    let mut t = FormationTable::new();
    let a = t
        .insert(Formation::new("Cover").with_density(2_300.0))
        .unwrap();
    let b = t
        .insert(Formation::new("Gneiss").with_density(2_750.0))
        .unwrap();
    let c = t
        .insert(Formation::new("Gabbro").with_density(2_950.0))
        .unwrap();
    (t, [a, b, c])
}

/// A 2 km × 1.5 km box from z = −1800 to −200 (local), cut at the given
/// levels into layers of the given formations (bottom first).
struct Layered {
    model: Model,
    rings: Vec<[VertexId; 4]>,
    regions: Vec<RegionId>,
}

fn layered(levels: &[f64], formations: &[FormationId]) -> Layered {
    assert_eq!(levels.len(), formations.len() + 1);
    let mut m = Model::with_origin(ORIGIN);
    let corners = [
        (0.0, 0.0),
        (2_000.0, 0.0),
        (2_000.0, 1_500.0),
        (0.0, 1_500.0),
    ];
    let rings: Vec<[VertexId; 4]> = levels
        .iter()
        .map(|&z| corners.map(|(x, y)| m.add_vertex(DVec3::new(x, y, z))))
        .collect();
    let regions: Vec<RegionId> = formations.iter().map(|&f| m.add_region(Some(f))).collect();
    let ext = RegionId::EXTERIOR;
    let r0 = rings[0];
    m.add_face(&[r0[0], r0[3], r0[2], r0[1]], ext, regions[0])
        .unwrap();
    m.add_face(&rings[rings.len() - 1], ext, regions[regions.len() - 1])
        .unwrap();
    for l in 1..regions.len() {
        m.add_face(&rings[l], regions[l], regions[l - 1]).unwrap();
    }
    for (l, &r) in regions.iter().enumerate() {
        for i in 0..4 {
            let j = (i + 1) % 4;
            let (lo, hi) = (rings[l], rings[l + 1]);
            m.add_face(&[lo[i], lo[j], hi[j], hi[i]], ext, r).unwrap();
        }
    }
    m.validate().unwrap();
    Layered {
        model: m,
        rings,
        regions,
    }
}

/// Stations above, on the top face, above an edge and a corner, and
/// beside the box (world coordinates).
fn stations() -> Vec<DVec3> {
    let mut s = Vec::new();
    for i in 0..6 {
        for j in 0..5 {
            s.push(ORIGIN + DVec3::new(-500.0 + 600.0 * i as f64, -400.0 + 550.0 * j as f64, 50.0));
        }
    }
    s.push(ORIGIN + DVec3::new(1_000.0, 700.0, -200.0)); // on the top face
    s.push(ORIGIN + DVec3::new(0.0, 700.0, -200.0)); // on a top edge
    s.push(ORIGIN + DVec3::new(2_000.0, 1_500.0, -200.0)); // on a corner
    s.push(ORIGIN + DVec3::new(2_500.0, 700.0, -1_000.0)); // beside
    s
}

fn assert_close(a: &[DVec3], b: &[DVec3], rel: f64) {
    let scale = b.iter().map(|v| v.length()).fold(0.0, f64::max);
    assert!(scale > 0.0);
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (*x - *y).length() <= rel * scale,
            "station {i}: {x} vs {y} (scale {scale})"
        );
    }
}

fn vectors(f: &[terrane::gravity::Field]) -> Vec<DVec3> {
    f.iter().map(|f| f.g).collect()
}

#[test]
fn a_layered_box_equals_its_layers_as_independent_prisms() {
    let (t, [a, b, c]) = table();
    let levels = [-1_800.0, -1_100.0, -600.0, -200.0];
    let l = layered(&levels, &[c, b, a]);
    let st = stations();
    let g = ModelGravity::new(&l.model, &t, REFERENCE, &st).unwrap();
    // Seven faces carry a weight: 6 per layer on the outside, 2 interfaces.
    assert_eq!(g.num_faces(), 2 + 2 + 12);
    // Independently: each layer an axis-aligned prism (Body::cuboid).
    let prisms: Vec<Body> = [(0, c), (1, b), (2, a)]
        .iter()
        .map(|&(k, f)| {
            Body::cuboid(
                ORIGIN + DVec3::new(0.0, 0.0, levels[k]),
                ORIGIN + DVec3::new(2_000.0, 1_500.0, levels[k + 1]),
                t.get(f).unwrap().density.unwrap() - REFERENCE,
            )
        })
        .collect();
    let expected = PolyhedralModel::new(&prisms).unwrap().field(&st);
    assert_close(&vectors(&g.field()), &vectors(&expected), 1e-11);
    // And through the model's own bodies (same fans, edge-dyad form).
    let bodies: Vec<Body> = region_bodies(&l.model, &t, REFERENCE)
        .unwrap()
        .into_iter()
        .map(|(_, b)| b)
        .collect();
    assert_eq!(bodies.len(), 3);
    let via_bodies = PolyhedralModel::new(&bodies).unwrap().field(&st);
    assert_close(&vectors(&g.field()), &vectors(&via_bodies), 1e-11);
    assert!(g.gz().iter().all(|v| v.is_finite()));
}

#[test]
fn equal_densities_superpose_to_one_body() {
    let (t, [_, b, _]) = table();
    let levels = [-1_800.0, -900.0, -200.0];
    let l = layered(&levels, &[b, b]);
    let st = stations();
    let g = ModelGravity::new(&l.model, &t, REFERENCE, &st).unwrap();
    // The interface between two regions of one formation weighs nothing.
    assert_eq!(g.num_faces(), 10);
    let one = Body::cuboid(
        ORIGIN + DVec3::new(0.0, 0.0, -1_800.0),
        ORIGIN + DVec3::new(2_000.0, 1_500.0, -200.0),
        2_750.0 - REFERENCE,
    );
    let expected = PolyhedralModel::new(&[one]).unwrap().field(&st);
    assert_close(&vectors(&g.field()), &vectors(&expected), 1e-12);
}

fn faces_of_vertex(m: &Model, v: VertexId) -> Vec<FaceId> {
    m.topology()
        .faces()
        .filter(|&f| m.topology().face_loops(f).iter().flatten().any(|&x| x == v))
        .collect()
}

#[test]
fn an_incremental_update_equals_a_full_recompute() {
    let (t, [a, b, c]) = table();
    let l = layered(&[-1_800.0, -1_100.0, -600.0, -200.0], &[c, b, a]);
    let mut m = l.model.clone();
    let st = stations();
    let mut g = ModelGravity::new(&m, &t, REFERENCE, &st).unwrap();
    let before = g.field();
    // Raise a point of the upper interface by 120 m and pull it 150 m into
    // the box: split its edge along y = 0 at a point off the box's side.
    // The interface and both side faces become non-planar. (A point moved
    // within the side plane would only add a zero-volume vertical sliver
    // to the interface's fan.)
    let ring = l.rings[2];
    let e = m.topology().find_edge(ring[0], ring[1]).unwrap();
    let changed = m.topology().edge_faces(e);
    assert_eq!(changed.len(), 3);
    let (v, _) = m
        .split_edge(e, DVec3::new(700.0, 150.0, -600.0 + 120.0))
        .unwrap();
    m.validate().unwrap();
    assert_eq!(faces_of_vertex(&m, v).len(), 3);
    let stats = g.update(&m, &changed, &changed).unwrap();
    assert_eq!((stats.removed, stats.evaluated), (3, 3));
    let full = ModelGravity::new(&m, &t, REFERENCE, &st).unwrap();
    let (inc, all) = (vectors(&g.field()), vectors(&full.field()));
    assert_close(&inc, &all, 1e-9);
    // The edit moved mass: gneiss (2750) replaced cover (2300) above the
    // line, so the field changed, by far more than the tolerance.
    let diff: f64 = inc
        .iter()
        .zip(vectors(&before))
        .map(|(x, y)| (*x - y).length())
        .fold(0.0, f64::max);
    assert!(diff > 1e-4, "{diff} mGal");
    // Against the closed-body form on the edited model's regions.
    let bodies: Vec<Body> = region_bodies(&m, &t, REFERENCE)
        .unwrap()
        .into_iter()
        .map(|(_, b)| b)
        .collect();
    let expected = PolyhedralModel::new(&bodies).unwrap().field(&st);
    assert_close(&inc, &vectors(&expected), 1e-10);
    // Splitting a face changes nothing in the geometry: two faces are
    // evaluated instead of one, and the field stays.
    let top = m
        .topology()
        .faces()
        .find(|&f| m.topology().face_vertices(f) == l.rings[3].to_vec())
        .unwrap();
    let (_, new_face) = m.split_face(top, l.rings[3][0], l.rings[3][2]).unwrap();
    let stats = g.update(&m, &[top], &[top, new_face]).unwrap();
    assert_eq!((stats.removed, stats.evaluated), (1, 2));
    assert_close(&vectors(&g.field()), &all, 1e-12);
}

#[test]
fn a_checkerboard_of_voxels_updates_incrementally() {
    let (t, [a, b, c]) = table();
    let fm = [a, b, c];
    let mut m = voxels::voxel_model(4, 250.0, ORIGIN, |i, j, k| fm[(i + 2 * j + k) % 3]);
    let st: Vec<DVec3> = (0..36)
        .map(|s| {
            ORIGIN
                + DVec3::new(
                    -300.0 + 80.0 * (s % 6) as f64 * 3.0,
                    -300.0 + 240.0 * (s / 6) as f64,
                    10.0,
                )
        })
        .collect();
    let mut g = ModelGravity::new(&m, &t, REFERENCE, &st).unwrap();
    let bodies: Vec<Body> = region_bodies(&m, &t, REFERENCE)
        .unwrap()
        .into_iter()
        .map(|(_, b)| b)
        .collect();
    assert_eq!(bodies.len(), 64);
    let expected = PolyhedralModel::new(&bodies).unwrap().field(&st);
    assert_close(&vectors(&g.field()), &vectors(&expected), 1e-10);
    // Move one interior lattice vertex: every face around it changes.
    let v = m
        .topology()
        .vertices()
        .find(|&v| m.position(v) == Some(DVec3::new(500.0, 500.0, 500.0 - 4.5 * 250.0)))
        .unwrap();
    let changed = faces_of_vertex(&m, v);
    assert_eq!(changed.len(), 12);
    m.set_position(v, DVec3::new(530.0, 470.0, 500.0 - 4.5 * 250.0 + 40.0))
        .unwrap();
    let stats = g.update(&m, &changed, &changed).unwrap();
    assert!(stats.evaluated <= 12);
    let full = ModelGravity::new(&m, &t, REFERENCE, &st).unwrap();
    assert_close(&vectors(&g.field()), &vectors(&full.field()), 1e-9);
    assert_eq!(g.num_faces(), full.num_faces());
}

#[test]
fn missing_formations_and_densities_are_errors() {
    let (mut t, [a, _, _]) = table();
    let shale = t.insert(Formation::new("Shale")).unwrap();
    let l = layered(&[-1_000.0, -500.0, -200.0], &[a, shale]);
    let e = ModelGravity::new(&l.model, &t, REFERENCE, &stations()).unwrap_err();
    assert_eq!(
        e,
        GravityError::NoDensity {
            formation: "Shale".into()
        }
    );
    assert!(e.to_string().contains("Shale"));
    // A region without a formation.
    let mut m = l.model.clone();
    m.set_formation(l.regions[1], None).unwrap();
    let e = ModelGravity::new(&m, &t, REFERENCE, &stations()).unwrap_err();
    assert!(matches!(e, GravityError::NoFormation { .. }), "{e}");
    // Air (an exterior formation) weighs nothing, whatever its density.
    let air = t
        .insert(Formation::new("Air").with_kind(FormationKind::Exterior))
        .unwrap();
    m.set_formation(l.regions[1], Some(air)).unwrap();
    let g = ModelGravity::new(&m, &t, REFERENCE, &stations()).unwrap();
    let only_bottom = Body::cuboid(
        ORIGIN + DVec3::new(0.0, 0.0, -1_000.0),
        ORIGIN + DVec3::new(2_000.0, 1_500.0, -500.0),
        2_300.0 - REFERENCE,
    );
    let expected = PolyhedralModel::new(&[only_bottom])
        .unwrap()
        .field(&stations());
    assert_close(&vectors(&g.field()), &vectors(&expected), 1e-11);
}

/// A model built by the pipeline (sites → Voronoi reconstruction, UTM
/// coordinates): the per-face field equals the regions evaluated one by one
/// as closed bodies, and the regions fill the box.
#[test]
fn a_reconstructed_model_equals_its_regions_one_by_one() {
    use terrane::data::Provenance;
    use terrane::discretize::{Rule, Site};
    use terrane::geom::Aabb;
    use terrane::reconstruct::{reconstruct, Config};
    let (t, [cover, gneiss, gabbro]) = table();
    let size = DVec3::new(8_000.0, 8_000.0, 3_000.0);
    let bounds = Aabb {
        min: ORIGIN - DVec3::new(0.0, 0.0, 3_000.0),
        max: ORIGIN + DVec3::new(size.x, size.y, 0.0),
    };
    let mut seed = 7u64;
    let mut u = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut sites = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..8 {
                let q = DVec3::new(
                    (i as f64 + 0.2 + 0.6 * u()) / 10.0,
                    (j as f64 + 0.2 + 0.6 * u()) / 10.0,
                    (k as f64 + 0.2 + 0.6 * u()) / 8.0,
                );
                let p = bounds.min + q * size;
                // A folded contact and a gabbro body at depth.
                let fold = 0.45 + 0.1 * (q.x * 6.0).sin();
                let f = if (q - DVec3::new(0.5, 0.5, 0.2)).length() < 0.2 {
                    gabbro
                } else if q.z > fold {
                    cover
                } else {
                    gneiss
                };
                sites.push(Site {
                    position: p,
                    formation: f,
                    rule: Rule::Point,
                    observation: Provenance::line("sites.csv", 1),
                    side: None,
                });
            }
        }
    }
    let r = reconstruct(&sites, &t, &bounds, &Config::default()).unwrap();
    r.model().validate().unwrap();
    let st: Vec<DVec3> = (0..25)
        .map(|i| {
            ORIGIN
                + DVec3::new(
                    size.x * (i % 5) as f64 / 4.0,
                    size.y * (i / 5) as f64 / 4.0,
                    50.0 + 10.0 * i as f64,
                )
        })
        .collect();
    let g = ModelGravity::new(r.model(), &t, REFERENCE, &st).unwrap();
    let bodies = region_bodies(r.model(), &t, REFERENCE).unwrap();
    assert_eq!(bodies.len(), r.report().regions.len());
    let volume: f64 = bodies.iter().map(|(_, b)| b.volume()).sum();
    let box_volume = size.x * size.y * size.z;
    assert!(
        (volume - box_volume).abs() < 1e-9 * box_volume,
        "{volume} vs {box_volume}"
    );
    let bodies: Vec<Body> = bodies.into_iter().map(|(_, b)| b).collect();
    let via_bodies = PolyhedralModel::new(&bodies).unwrap().field(&st);
    assert_close(&vectors(&g.field()), &vectors(&via_bodies), 1e-10);
    assert!(
        g.gz().iter().any(|&v| v.abs() > 0.01),
        "a measurable anomaly"
    );
    // The uncached evaluation shares every edge between the faces at it
    // (the cache shares only each face's inner edges): the same sum in
    // another order, and the same as every fan triangle on its own.
    let mut seen = Vec::new();
    let direct =
        terrane::gravity::model::model_field(r.model(), &t, REFERENCE, &st, &mut |d, n| {
            seen.push((d, n))
        })
        .unwrap();
    let fans = terrane::gravity::model::fan_field(r.model(), &t, REFERENCE, &st).unwrap();
    assert_close(&vectors(&direct), &vectors(&g.field()), 1e-12);
    assert_close(&vectors(&direct), &vectors(&fans), 1e-12);
    assert!(seen.windows(2).all(|w| w[0].0 < w[1].0));
    assert_eq!(seen.last(), Some(&(st.len(), st.len())));

    // Faces made non-planar (as smoothing leaves them): each is defined
    // by its fan, and the shared evaluation still equals the closed
    // regions one by one and the triangles one by one. Box vertices move
    // too: the algebra of the per-face sum does not need the box.
    let mut m = r.model().clone();
    let verts: Vec<_> = m.topology().vertices().collect();
    for (k, &v) in verts.iter().enumerate() {
        let p = m.position(v).unwrap();
        let d = DVec3::new(
            ((k * 7) % 11) as f64,
            ((k * 5) % 13) as f64,
            ((k * 3) % 7) as f64,
        );
        m.set_position(v, p + (d - DVec3::new(5.0, 6.0, 3.0)) * 4.0)
            .unwrap();
    }
    m.validate().unwrap();
    let shared =
        terrane::gravity::model::model_field(&m, &t, REFERENCE, &st, &mut |_, _| {}).unwrap();
    let fans = terrane::gravity::model::fan_field(&m, &t, REFERENCE, &st).unwrap();
    let bodies: Vec<Body> = region_bodies(&m, &t, REFERENCE)
        .unwrap()
        .into_iter()
        .map(|(_, b)| b)
        .collect();
    let via_bodies = PolyhedralModel::new(&bodies).unwrap().field(&st);
    assert_close(&vectors(&shared), &vectors(&fans), 1e-12);
    assert_close(&vectors(&shared), &vectors(&via_bodies), 1e-10);
    assert!(
        (vectors(&shared)[0] - vectors(&direct)[0]).length() > 1e-9,
        "the jitter changed the field"
    );
}
