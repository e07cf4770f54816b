//! Small models for the export and native-file tests: a box in UTM
//! coordinates cut into two layers, with a fault sheet floating in the
//! upper layer (a dangling face, one region on both sides).
#![allow(dead_code)]

use glam::DVec3;
use terrane::data::{Formation, FormationId, FormationTable, Provenance, Rgb};
use terrane::discretize::{Rule, Side, Site};
use terrane::geom::Aabb;
use terrane::model_file::ModelFile;
use terrane::topology::{FaceKind, Model, RegionId};

/// The local frame's origin (UTM-sized, so lost digits would show).
pub const ORIGIN: DVec3 = DVec3::new(548_000.25, 7_820_000.5, -900.0);

/// Two formations, `lower` (id 0) and `upper` (id 1), with colours.
pub fn formations() -> FormationTable {
    let mut t = FormationTable::new();
    t.insert(
        Formation::new("lower")
            .with_color(Rgb([200, 40, 30]))
            .with_density(2700.0),
    )
    .unwrap();
    t.insert(
        Formation::new("upper")
            .with_color(Rgb([30, 90, 220]))
            .with_density(2400.0),
    )
    .unwrap();
    t
}

/// The layered box: 4 × 4 × 2 (local), layers split at z = 1; faces of the
/// box are `ModelBox`, the interface a `Contact`; `with_fault` adds a
/// vertical fault quad floating inside the upper layer.
/// Returns the model and its regions `(lower, upper)`.
pub fn layered_box(with_fault: bool) -> (Model, RegionId, RegionId) {
    let mut m = Model::with_origin(ORIGIN);
    let lower = m.add_region(Some(FormationId(0)));
    let upper = m.add_region(Some(FormationId(1)));
    let ext = RegionId::EXTERIOR;
    let corners = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)];
    let mut rings = Vec::new();
    for z in [0.0, 1.0, 2.0] {
        let ring: Vec<_> = corners
            .iter()
            .map(|&(x, y)| m.add_vertex(DVec3::new(x, y, z)))
            .collect();
        rings.push(ring);
    }
    let (z0, z1, z2) = (&rings[0], &rings[1], &rings[2]);
    let bx = FaceKind::ModelBox;
    m.add_face_of_kind(&[z0[0], z0[3], z0[2], z0[1]], ext, lower, bx)
        .unwrap();
    m.add_face_of_kind(z2, ext, upper, bx).unwrap();
    m.add_face_of_kind(z1, upper, lower, FaceKind::Contact)
        .unwrap();
    for i in 0..4 {
        let j = (i + 1) % 4;
        m.add_face_of_kind(&[z0[i], z0[j], z1[j], z1[i]], ext, lower, bx)
            .unwrap();
        m.add_face_of_kind(&[z1[i], z1[j], z2[j], z2[i]], ext, upper, bx)
            .unwrap();
    }
    if with_fault {
        let q: Vec<_> = [(1.0, 1.2), (3.0, 1.2), (3.0, 1.8), (1.0, 1.8)]
            .iter()
            .map(|&(y, z)| m.add_vertex(DVec3::new(2.0, y, z)))
            .collect();
        m.add_face_of_kind(&q, upper, upper, FaceKind::Fault)
            .unwrap();
    }
    m.validate().unwrap();
    (m, lower, upper)
}

/// A few sites with provenance, one of a pair.
pub fn sites() -> Vec<Site> {
    vec![
        Site {
            position: ORIGIN + DVec3::new(1.0, 1.0, 0.5),
            formation: FormationId(0),
            rule: Rule::DrillHole,
            observation: Provenance::line("holes.csv", 4),
            side: None,
        },
        Site {
            position: ORIGIN + DVec3::new(1.0, 1.0, 1.5),
            formation: FormationId(1),
            rule: Rule::Trace,
            observation: Provenance::object("map.pl", "contact", 12),
            side: Some(Side::Plus),
        },
    ]
}

/// The model file of [`layered_box`], sites included.
pub fn model_file(with_fault: bool) -> ModelFile {
    let (model, _, _) = layered_box(with_fault);
    let bounds = Aabb {
        min: ORIGIN,
        max: ORIGIN + DVec3::new(4.0, 4.0, 2.0),
    };
    ModelFile::new("layered box", bounds, formations(), model)
        .with_crs(Some("EPSG:32722".into()))
        .with_sites(sites())
}

/// `f` with its model edited by `edit` (a file's fields are private: a
/// test that needs a broken or altered model makes a new file around it).
#[allow(dead_code)] // not every test file that includes the fixtures edits
pub fn with_model(f: &ModelFile, edit: impl FnOnce(&mut terrane::topology::Model)) -> ModelFile {
    let mut m = f.model().clone();
    edit(&mut m);
    ModelFile::new(f.name(), f.bounds(), f.formations().clone(), m)
        .with_crs(f.crs().map(str::to_string))
        .with_units(f.units())
        .with_sites(f.sites().to_vec())
        .with_metric(*f.metric())
}

/// A fresh empty directory under the system temp dir.
pub fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("terrane-export-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}
