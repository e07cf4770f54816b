//! The polyhedral forward model against exact references: the closed-form
//! prism (Nagy 1966, Plouff 1976), the sphere, superposition, the point
//! mass and the Poisson equation.

use glam::DVec3;
use terrane::gravity::{Body, PolyhedralModel, EOTVOS, G, MGAL};

#[path = "support/prism.rs"]
mod prism;
use prism::prism_g;

fn model(bodies: &[Body]) -> PolyhedralModel {
    PolyhedralModel::new(bodies).unwrap()
}

#[test]
fn prism_reference_has_the_sign_of_an_attraction() {
    // Sanity of the independent reference itself: far above, it is GM/r² down.
    let (min, max) = (DVec3::splat(-1.0), DVec3::splat(1.0));
    let g = prism_g(min, max, DVec3::new(0.0, 0.0, 1000.0), 1000.0);
    let point = G * 8000.0 / 1e6;
    assert!((g.z + point).abs() < 1e-5 * point, "{g} vs {point}");
}

#[test]
fn prism_matches_closed_form_at_special_stations() {
    let (min, max) = (
        DVec3::new(0.0, 0.0, -150.0),
        DVec3::new(100.0, 200.0, -50.0),
    );
    let rho = 350.0;
    let stations = [
        ("outside", DVec3::new(300.0, -50.0, 20.0)),
        ("far outside", DVec3::new(-2000.0, 3000.0, 500.0)),
        ("above a corner", DVec3::new(100.0, 200.0, 10.0)),
        ("above the centre", DVec3::new(50.0, 100.0, 0.0)),
        ("on an edge extension", DVec3::new(150.0, 0.0, -50.0)),
        ("on a vertical edge extension", DVec3::new(0.0, 0.0, 30.0)),
        ("on the top face", DVec3::new(30.0, 80.0, -50.0)),
        (
            "on the top face plane, outside",
            DVec3::new(130.0, 80.0, -50.0),
        ),
        ("below", DVec3::new(20.0, 10.0, -400.0)),
    ];
    for (shift, tol) in [
        (DVec3::ZERO, 1e-10),
        (DVec3::new(512_345.0, 7_034_567.0, 1_200.0), 1e-10),
    ] {
        let m = model(&[Body::cuboid(min + shift, max + shift, rho)]);
        let pts: Vec<DVec3> = stations.iter().map(|s| s.1 + shift).collect();
        let got = m.field(&pts);
        for ((name, p), f) in stations.iter().zip(&got) {
            let want = prism_g(min, max, *p, rho) / MGAL;
            let err = (f.g - want).length() / want.length();
            assert!(
                err <= tol,
                "{name} (shift {shift}): got {} want {want}, rel {err:e}",
                f.g
            );
            // Each component on its own, relative to the field's size.
            assert!((f.gz() + want.z).abs() <= tol * want.length(), "{name}");
        }
    }
}

#[test]
fn singular_stations_are_finite_and_continuous() {
    let (min, max) = (DVec3::new(0.0, 0.0, -100.0), DVec3::new(100.0, 100.0, 0.0));
    let m = model(&[Body::cuboid(min, max, 1000.0)]);
    let cases = [
        DVec3::new(0.0, 0.0, 0.0),      // vertex
        DVec3::new(50.0, 0.0, 0.0),     // edge
        DVec3::new(50.0, 50.0, 0.0),    // face
        DVec3::new(100.0, 30.0, -40.0), // side face
        DVec3::new(0.0, 0.0, -50.0),    // vertical edge
    ];
    for p in cases {
        let on = m.field_and_tensor(&[p])[0].0.g;
        assert!(on.is_finite(), "{p}: {on}");
        let want = prism_g(min, max, p, 1000.0) / MGAL;
        assert!(
            (on - want).length() <= 1e-10 * want.length(),
            "{p}: {on} vs {want}"
        );
        // g is continuous across the boundary: a nudge changes it little.
        let near = m.field(&[p + DVec3::new(1e-7, -1e-7, 1e-7)])[0].g;
        assert!(
            (on - near).length() < 1e-6 * on.length(),
            "{p}: {on} vs {near}"
        );
    }
}

/// An icosphere of radius `a` with `level` subdivisions, vertices on the sphere.
fn icosphere(a: f64, level: u32, centre: DVec3, rho: f64) -> Body {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<DVec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid = std::collections::HashMap::new();
        let mut next = Vec::with_capacity(f.len() * 4);
        let mut m = |a: u32, b: u32, v: &mut Vec<DVec3>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a as usize] + v[b as usize]) * 0.5).normalize());
                v.len() as u32 - 1
            })
        };
        for [a, b, c] in f {
            let (ab, bc, ca) = (m(a, b, &mut v), m(b, c, &mut v), m(c, a, &mut v));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    Body::new(v.iter().map(|&p| centre + p * a).collect(), f, rho)
}

#[test]
fn sphere_approximations_converge_to_gm_over_r2_at_second_order() {
    let (a, rho) = (1000.0f64, 500.0);
    let centre = DVec3::new(400_000.0, 5_000_000.0, -3000.0);
    let p = centre + DVec3::new(300.0, -400.0, 2500.0);
    let r = (p - centre).length();
    let sphere = G * rho * 4.0 / 3.0 * std::f64::consts::PI * a.powi(3) / (r * r) / MGAL;
    let mut errors = Vec::new();
    for level in 1..=5 {
        let body = icosphere(a, level, centre, rho);
        assert!(body.volume() > 0.0);
        let g = model(&[body]).field(&[p])[0].g;
        // Magnitude and direction: towards the centre.
        errors.push((g.length() - sphere).abs() / sphere);
        assert!(g.normalize().dot((centre - p).normalize()) > 1.0 - 1e-3);
    }
    // Each subdivision halves the edge length: a second-order error drops 4×.
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((3.5..4.5).contains(&ratio), "errors {errors:?}");
    }
    assert!(errors[4] < 2e-3, "{errors:?}");
}

#[test]
fn inside_the_sphere_the_field_is_linear_and_poisson_holds() {
    let (a, rho) = (100.0, 1000.0);
    let body = icosphere(a, 4, DVec3::ZERO, rho);
    let m = model(&[body]);
    for p in [DVec3::new(10.0, 20.0, -30.0), DVec3::new(-50.0, 5.0, 40.0)] {
        let (f, t) = m.field_and_tensor(&[p])[0];
        let want = -4.0 / 3.0 * std::f64::consts::PI * G * rho * p / MGAL;
        assert!(
            (f.g - want).length() < 2e-2 * want.length(),
            "{} vs {want}",
            f.g
        );
        let poisson = -4.0 * std::f64::consts::PI * G * rho / EOTVOS;
        assert!(
            (t.trace() - poisson).abs() < 1e-9 * poisson.abs(),
            "{}",
            t.trace()
        );
        for i in 0..3 {
            for j in 0..3 {
                assert!((t.t[i][j] - t.t[j][i]).abs() < 1e-9 * poisson.abs());
            }
        }
    }
    let (_, t) = m.field_and_tensor(&[DVec3::new(150.0, 0.0, 70.0)])[0];
    assert!(t.trace().abs() < 1e-9, "Laplace outside: {}", t.trace());
}

#[test]
fn tensor_matches_finite_differences_of_g() {
    let b = Body::cuboid(
        DVec3::new(0.0, 0.0, -300.0),
        DVec3::new(200.0, 100.0, -100.0),
        400.0,
    );
    let m = model(&[b]);
    let p = DVec3::new(250.0, -60.0, 20.0);
    let (_, t) = m.field_and_tensor(&[p])[0];
    let h = 1e-2;
    for j in 0..3 {
        let mut d = DVec3::ZERO;
        d[j] = h;
        let g = m.field(&[p + d, p - d]);
        let col = (g[0].g - g[1].g) / (2.0 * h) * MGAL / EOTVOS;
        for i in 0..3 {
            assert!(
                (t.t[i][j] - col[i]).abs() < 1e-5 * t.t[i][j].abs().max(1.0),
                "T{i}{j}: {} vs {}",
                t.t[i][j],
                col[i]
            );
        }
    }
}

#[test]
fn superposition_of_split_bodies() {
    let rho = 270.0;
    let o = DVec3::new(650_000.0, 4_800_000.0, 0.0);
    let (min, max) = (
        o + DVec3::new(0.0, 0.0, -300.0),
        o + DVec3::new(400.0, 250.0, -20.0),
    );
    let whole = Body::cuboid(min, max, rho);
    // Split by a horizontal plane.
    let cut = o.z - 170.0;
    let lower = Body::cuboid(min, DVec3::new(max.x, max.y, cut), rho);
    let upper = Body::cuboid(DVec3::new(min.x, min.y, cut), max, rho);
    // Split by the diagonal plane through x = y·(400/250): two triangular prisms.
    let c = whole.vertices.clone();
    let tri_prism = |ids: [u32; 6]| {
        // Bottom triangle 0,1,2 (counter-clockwise seen from above), top 3,4,5.
        let v: Vec<DVec3> = ids.iter().map(|&i| c[i as usize]).collect();
        let mut b = Body::new(
            v,
            vec![
                [0, 2, 1],
                [3, 4, 5],
                [0, 1, 4],
                [0, 4, 3],
                [1, 2, 5],
                [1, 5, 4],
                [2, 0, 3],
                [2, 3, 5],
            ],
            rho,
        );
        if b.volume() < 0.0 {
            b.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        }
        b
    };
    // Cuboid vertex i has bits (x, y, z).
    let a = tri_prism([0, 1, 3, 4, 5, 7]);
    let b = tri_prism([0, 3, 2, 4, 7, 6]);
    assert!((a.volume() + b.volume() - whole.volume()).abs() < 1e-6);
    let stations: Vec<DVec3> = (0..50)
        .map(|i| {
            let t = i as f64;
            o + DVec3::new(
                -300.0 + 23.0 * t,
                -100.0 + 9.0 * t,
                if i % 5 == 0 { -20.0 } else { 15.0 + t },
            )
        })
        .collect();
    let full = model(&[whole]).field(&stations);
    let split1 = model(&[lower, upper]).field(&stations);
    let split2 = model(&[a, b]).field(&stations);
    let scale = full.iter().map(|f| f.g.length()).fold(0.0, f64::max);
    for ((f, s1), s2) in full.iter().zip(&split1).zip(&split2) {
        assert!(
            (f.g - s1.g).length() <= 1e-12 * scale,
            "{} vs {}",
            f.g,
            s1.g
        );
        assert!(
            (f.g - s2.g).length() <= 1e-12 * scale,
            "{} vs {}",
            f.g,
            s2.g
        );
    }
}

#[test]
fn far_field_tends_to_a_point_mass() {
    let rho = 2670.0;
    let b = Body::cuboid(
        DVec3::new(-30.0, -10.0, -20.0),
        DVec3::new(10.0, 50.0, 5.0),
        rho,
    );
    let mass = rho * b.volume();
    let centroid = DVec3::new(-10.0, 20.0, -7.5);
    let m = model(&[b]);
    let mut prev = f64::INFINITY;
    for d in [1e3, 1e4, 1e5] {
        let dir = DVec3::new(0.3, -0.5, 0.8).normalize();
        let p = centroid + dir * d;
        let g = m.field(&[p])[0].g;
        let point = -dir * G * mass / (d * d) / MGAL;
        let err = (g - point).length() / point.length();
        // The quadrupole term decays like (size/d)².
        assert!(err < 10.0 * (60.0 / d).powi(2), "d {d}: {err:e}");
        assert!(err < prev);
        prev = err;
    }
}

#[test]
fn zero_contrast_bodies_and_degenerate_faces_contribute_nothing() {
    let mut b = Body::cuboid(DVec3::ZERO, DVec3::splat(10.0), 100.0);
    let p = [DVec3::new(5.0, 5.0, 20.0)];
    let want = model(&[b.clone()]).field(&p)[0].g;
    // A sliver pair (a zero-area triangle and its twin) keeps it closed.
    b.triangles.push([0, 1, 1]);
    let empty = Body::cuboid(DVec3::splat(100.0), DVec3::splat(200.0), 0.0);
    let m = model(&[b, empty]);
    assert_eq!(m.num_faces(), 12);
    assert!((m.field(&p)[0].g - want).length() < 1e-15);
}
