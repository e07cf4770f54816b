//! Observations on the faces of the model box are honoured (issue 16,
//! item 4): map exports and sections drawn on the box's sides put data
//! exactly on its faces, where a site is its own mirror image.

use glam::{DVec2, DVec3};
use terrane::data::{
    Contact, Formation, FormationId, GeoData, ModelExtent, Provenance, Support, Trace, TraceKind,
};
use terrane::delaunay::Backend;
use terrane::discretize::Config;
use terrane::geom::Aabb;
use terrane::reconstruct::Reconstruction;

#[path = "support/columns.rs"]
mod columns;

const L: f64 = 4000.0;
const STEP: f64 = 200.0;

/// The true contact: a plane dipping to the south-west, A above, B below.
fn contact_z(x: f64, y: f64) -> f64 {
    -1200.0 + 0.1 * x + 0.1 * y
}

/// Three vertical sections along x, at y = 0 and y = L (the south and
/// north faces of the box) and y = L/2, each the true contact sampled
/// every 100 m from face to face.
fn data() -> (GeoData, FormationId, FormationId) {
    let mut d = GeoData::default();
    let a = d.formations.insert(Formation::new("A")).unwrap();
    let b = d.formations.insert(Formation::new("B")).unwrap();
    for (i, y) in [0.0, 0.5 * L, L].into_iter().enumerate() {
        let line = (0..=40)
            .map(|k| {
                let x = k as f64 * 100.0;
                DVec3::new(x, y, contact_z(x, y))
            })
            .collect();
        d.traces.push(Trace {
            name: format!("section {i}"),
            kind: TraceKind::Contact(Contact::new(a, b).unwrap()),
            support: Support::Section {
                start: DVec2::new(0.0, y),
                end: DVec2::new(L, y),
            },
            polylines: vec![line],
            dips: vec![],
            uncertainty: 0.0,
            provenance: Provenance::object("sections.pl", format!("section {i}"), i as u64 + 1),
        });
    }
    d.extent = Some(ModelExtent {
        bounds: Aabb {
            min: DVec3::new(0.0, 0.0, -2000.0),
            max: DVec3::new(L, L, 0.0),
        },
        crs: None,
    });
    (d, a, b)
}

fn model(interpolate: bool, backend: Backend) -> (Reconstruction, FormationId) {
    let (d, a, _) = data();
    let mut cfg = Config {
        step: Some(STEP),
        ..Config::default()
    };
    cfg.interpolation.enabled = interpolate;
    (columns::build(&d, &cfg, backend).1, a)
}

/// The model's contact depth in the column at (x, y): the A/B change
/// found by bisection to a millimetre.
fn model_contact(r: &Reconstruction, a: FormationId, x: f64, y: f64) -> f64 {
    columns::boundary_z(r, a, (x, y), (-1.0, -1999.0), 1e-3)
}

/// Contact errors (m) one metre inside the south and north faces.
fn face_errors(r: &Reconstruction, a: FormationId) -> Vec<f64> {
    let mut e = Vec::new();
    for y in [1.0, L - 1.0] {
        for k in 1..20 {
            let x = k as f64 * 200.0 + 50.0;
            e.push((model_contact(r, a, x, y) - contact_z(x, y)).abs());
        }
    }
    e.sort_by(f64::total_cmp);
    e
}

#[test]
fn sections_on_the_box_faces_are_honoured() {
    for (interpolate, backend) in [false, true]
        .into_iter()
        .flat_map(|i| Backend::all().into_iter().map(move |b| (i, b)))
    {
        let (r, a) = model(interpolate, backend);
        // Every site of the face sections is used.
        assert!(r.report().sites_on_box > 0, "{:?}", r.report().sites_on_box);
        let e = face_errors(&r, a);
        let (median, max) = (e[e.len() / 2], e[e.len() - 1]);
        // Without the face sections the nearest data are the middle
        // section, 2 km away, where the contact is 200 m higher or lower.
        // With them, the contact between two sites a step apart on a
        // plane of slope 0.1 is off by no more than a tenth of a step.
        assert!(
            max < 0.1 * STEP,
            "interpolate = {interpolate}, {}: median {median:.1} m, max {max:.1} m",
            backend.name()
        );
    }
}
