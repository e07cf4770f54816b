//! The stratigraphic mesh operator (issue 17, part 4) against closed forms:
//! between flat contacts with free (zero-flux) sides the harmonic age is
//! linear in z, which P1 elements reproduce on any mesh, so every time line
//! is a horizontal plane at a known height. Checked on the background
//! meshes of every back end: isochron heights and areas, the age of each
//! tetrahedron at its centroid, tetrahedra between consecutive time lines,
//! conformity (every inner triangle shared by two tetrahedra with opposite
//! orientations), volumes and boundary areas kept; on a block with tilted
//! contacts (no closed form) the same invariants and the maximum principle.

use std::collections::HashMap;

use glam::DVec3;
use terrane::data::{Formation, FormationTable};
use terrane::mesh::stratigraphic::{
    stratigraphic, Horizon, StratigraphicConfig, StratigraphicMesh,
};
use terrane::mesh::testing::{layered_block, prism_stack, square, Surface};
use terrane::mesh::{mesh_model, MeshBackend, MeshConfig, TetMesh};
use terrane::topology::Model;

fn backends() -> Vec<MeshBackend> {
    if terrane::NATIVE {
        vec![MeshBackend::Native, MeshBackend::Pure]
    } else {
        vec![MeshBackend::Pure]
    }
}

/// Formation k of the fixtures is layer k from the bottom: oldest first.
fn table(layers: usize) -> FormationTable {
    let mut t = FormationTable::new();
    for k in 0..layers {
        t.insert(Formation::new(format!("L{k}")).with_age((layers - k) as i64))
            .unwrap();
    }
    t
}

fn background(model: &Model, backend: MeshBackend) -> TetMesh {
    let cfg = MeshConfig {
        backend,
        quality: Some(2.0),
        max_volume: Some(0.05),
        ..MeshConfig::default()
    };
    mesh_model(model, &cfg).unwrap().0
}

fn volume(p: [DVec3; 4]) -> f64 {
    (p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0])) / 6.0
}

/// Conformity and orientation: every triangle of a tetrahedron is used
/// once (then it is a boundary triangle) or twice in opposite directions.
fn check_conforming(s: &StratigraphicMesh) {
    let m = &s.mesh;
    let mut uses: HashMap<[u32; 3], Vec<bool>> = HashMap::new();
    for t in &m.tets {
        let p = t.map(|v| m.points[v as usize]);
        assert!(volume(p) > 0.0, "tetrahedron {t:?} not positive");
        for f in [[1, 2, 3], [0, 3, 2], [0, 1, 3], [0, 2, 1]] {
            let tri = f.map(|i| t[i]);
            let mut key = tri;
            key.sort_unstable();
            // Orientation parity of the face relative to its sorted key.
            let even = (0..3).any(|r| [tri[r], tri[(r + 1) % 3], tri[(r + 2) % 3]] == key);
            uses.entry(key).or_default().push(even);
        }
    }
    let boundary: std::collections::HashSet<[u32; 3]> = m
        .boundary
        .iter()
        .map(|b| {
            let mut k = b.vertices;
            k.sort_unstable();
            k
        })
        .collect();
    for (k, u) in &uses {
        match u.len() {
            1 => assert!(
                boundary.contains(k),
                "{k:?} is open but not a boundary triangle"
            ),
            2 => assert_ne!(u[0], u[1], "{k:?}: two tetrahedra on one side"),
            n => panic!("{k:?} used by {n} tetrahedra"),
        }
    }
}

fn region_volumes(m: &TetMesh) -> HashMap<u32, f64> {
    let mut v = HashMap::new();
    for (t, &r) in m.tets.iter().zip(&m.tet_region) {
        *v.entry(r).or_insert(0.0) += volume(t.map(|i| m.points[i as usize]));
    }
    v
}

fn boundary_area(m: &TetMesh) -> f64 {
    m.boundary
        .iter()
        .map(|b| {
            let p = b.vertices.map(|v| m.points[v as usize]);
            0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length()
        })
        .sum()
}

/// No time line strictly inside any tetrahedron's age range.
fn check_between_lines(s: &StratigraphicMesh, lines: usize) {
    for t in &s.mesh.tets {
        let a = t.map(|v| s.point_age[v as usize]);
        let lo = a.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let steps = (lines + 1) as f64;
        let crossed = ((lo * steps).floor() as i64 + 1..=(hi * steps).ceil() as i64 - 1)
            .map(|k| k as f64 / steps)
            .filter(|&l| lo < l - 1e-12 && l + 1e-12 < hi)
            .count();
        assert_eq!(crossed, 0, "a time line runs through {t:?} (ages {a:?})");
    }
}

/// Lower layer z in [0, 1], upper z in [1, 3] over a 4 × 4 square.
fn flat_layers() -> Model {
    prism_stack(
        &square(4.0),
        &[Surface::flat(0.0), Surface::flat(1.0), Surface::flat(3.0)],
    )
    .0
}

/// Height of age `age` in [`flat_layers`]: upper a = (3 − z)/2, lower
/// a = 2 − z.
fn z_of(age: f64) -> f64 {
    if age <= 1.0 {
        3.0 - 2.0 * age
    } else {
        2.0 - age
    }
}

#[test]
fn flat_layers_get_horizontal_time_lines_at_their_closed_form_heights() {
    // Lower layer (L0, rank 1: ages 1..2) z in [0, 1]; upper (L1, rank 0:
    // ages 0..1) z in [1, 3]. Harmonic ages: upper 0 at the top z = 3 (the
    // box top stands in: no younger formation), 1 at the contact:
    // a = (3 − z)/2; lower 1 at the contact, 2 at the floor: a = 2 − z.
    let model = flat_layers();
    let t = table(2);
    let lines = 4;
    let mut areas = Vec::new();
    for backend in backends() {
        let bg = background(&model, backend);
        let cfg = StratigraphicConfig { lines, snap: 0.0 };
        let s = stratigraphic(&bg, &model, &t, &cfg).unwrap();
        let r = &s.report;
        assert_eq!(r.flat, 0, "{backend:?}");
        assert_eq!(r.nonconforming_faces, 0, "{backend:?}");
        for l in &r.layers {
            let (top, base) = if l.formation == "L1" {
                (Horizon::OuterFaces, Horizon::Contact)
            } else {
                (Horizon::Contact, Horizon::OuterFaces)
            };
            assert_eq!((l.top, l.base), (top, base), "{backend:?} {}", l.formation);
            // Each time line cuts the whole 4 × 4 footprint.
            for a in &l.isochron_area {
                assert!((a - 16.0).abs() < 1e-9, "{backend:?}: isochron area {a}");
            }
        }
        for (tri, &age) in s.isochrons.triangles.iter().zip(&s.isochrons.age) {
            for &v in tri {
                let z = s.mesh.points[v as usize].z + s.mesh.origin.z;
                assert!(
                    (z - z_of(age)).abs() < 1e-9,
                    "{backend:?}: age {age} at z {z}"
                );
            }
        }
        // The P1 field is exact: every point's age is the closed form's.
        for (p, &a) in s.mesh.points.iter().zip(&s.point_age) {
            let z = p.z + s.mesh.origin.z;
            assert!((z_of(a) - z).abs() < 1e-9, "{backend:?}: age {a} at z {z}");
        }
        check_between_lines(&s, lines);
        check_conforming(&s);
        let (v0, v1) = (region_volumes(&bg), region_volumes(&s.mesh));
        for (r, v) in &v0 {
            assert!(
                (v1[r] - v).abs() < 1e-9 * v,
                "{backend:?}: region {r} volume"
            );
        }
        assert!((boundary_area(&s.mesh) - boundary_area(&bg)).abs() < 1e-9 * boundary_area(&bg));
        // relative_age is the centroid's: linear field, so the mean of the
        // corners' closed-form ages.
        for (tet, &a) in s.mesh.tets.iter().zip(&s.relative_age) {
            let c = tet
                .iter()
                .map(|&v| s.mesh.points[v as usize])
                .sum::<DVec3>()
                / 4.0;
            let z = c.z + s.mesh.origin.z;
            let want = if a <= 1.0 { (3.0 - z) / 2.0 } else { 2.0 - z };
            assert!(
                (a - want).abs() < 1e-9,
                "{backend:?}: tet age {a}, closed form {want}"
            );
        }
        areas.push(
            r.layers
                .iter()
                .map(|l| l.isochron_area.clone())
                .collect::<Vec<_>>(),
        );
    }
    // Both back ends' backgrounds give the same time lines.
    for w in areas.windows(2) {
        for (a, b) in w[0].iter().flatten().zip(w[1].iter().flatten()) {
            assert!((a - b).abs() < 1e-9, "back ends differ: {a} vs {b}");
        }
        assert_eq!(w[0].concat().len(), w[1].concat().len());
    }
}

#[test]
fn snapping_moves_a_time_line_by_at_most_its_share_of_a_spacing() {
    // The same layers; with snap s a node within s · spacing (in age) of a
    // line is put on it, so a time line point is within s · spacing · dz/da
    // of its plane: 0.1 · 1/5 · 2 = 0.04 m in the upper layer, 0.02 below.
    let model = flat_layers();
    let t = table(2);
    let bg = background(&model, MeshBackend::Pure);
    let cfg = StratigraphicConfig {
        lines: 4,
        snap: 0.1,
    };
    let s = stratigraphic(&bg, &model, &t, &cfg).unwrap();
    assert!(s.report.snapped > 0, "the test needs snapped nodes");
    for (tri, &age) in s.isochrons.triangles.iter().zip(&s.isochrons.age) {
        let bound = 0.1 * 0.2 * if age <= 1.0 { 2.0 } else { 1.0 };
        for &v in tri {
            let z = s.mesh.points[v as usize].z + s.mesh.origin.z;
            assert!((z - z_of(age)).abs() <= bound + 1e-9, "age {age}: z {z}");
        }
    }
    check_between_lines(&s, 4);
    check_conforming(&s);
    // No slab thinner than the snap next to a node: the smallest dihedral
    // is no worse than the unsnapped mesh's.
    let unsnapped = stratigraphic(
        &bg,
        &model,
        &t,
        &StratigraphicConfig {
            lines: 4,
            snap: 0.0,
        },
    )
    .unwrap();
    assert!(s.report.min_dihedral >= unsnapped.report.min_dihedral);
}

#[test]
fn tilted_contacts_keep_the_invariants_and_the_maximum_principle() {
    let (model, _) = layered_block(3);
    let t = table(3);
    for backend in backends() {
        let bg = background(&model, backend);
        let s = stratigraphic(&bg, &model, &t, &StratigraphicConfig::default()).unwrap();
        assert_eq!(s.report.flat, 0);
        check_conforming(&s);
        check_between_lines(&s, 4);
        let (v0, v1) = (region_volumes(&bg), region_volumes(&s.mesh));
        for (r, v) in &v0 {
            assert!(
                (v1[r] - v).abs() < 1e-9 * v,
                "{backend:?}: region {r} volume"
            );
        }
        // Each region's ages lie in its layer's interval, every time line
        // cuts the layer (it runs from side to side: 16 m² ± the tilt).
        for l in &s.report.layers {
            assert_eq!(l.isochron_area.len(), 4);
            for a in &l.isochron_area {
                assert!(
                    *a > 16.0 && *a < 16.1,
                    "{backend:?} {}: area {a}",
                    l.formation
                );
            }
        }
        for (tet, (&r, &a)) in s
            .mesh
            .tets
            .iter()
            .zip(s.mesh.tet_region.iter().zip(&s.relative_age))
        {
            let l = s
                .report
                .layers
                .iter()
                .find(|l| l.region.index() == r as usize)
                .unwrap();
            assert!(a >= l.top_age && a <= l.top_age + 1.0, "{tet:?}: {a}");
        }
    }
}

#[test]
fn bad_settings_are_refused() {
    let (model, _) = layered_block(2);
    let bg = background(&model, MeshBackend::Pure);
    for cfg in [
        StratigraphicConfig {
            lines: 0,
            snap: 0.1,
        },
        StratigraphicConfig {
            lines: 3,
            snap: 0.5,
        },
        StratigraphicConfig {
            lines: 3,
            snap: f64::NAN,
        },
    ] {
        let e = stratigraphic(&bg, &model, &table(2), &cfg).unwrap_err();
        assert!(e.to_string().contains("stratigraphic"), "{e}");
    }
}
