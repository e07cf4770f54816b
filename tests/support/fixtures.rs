//! Models with a closed-form answer, and the small demo model, shared by
//! the grid and section tests.
#![allow(dead_code)] // each test file uses a part

use glam::{DVec2, DVec3};
use terrane::data::{Formation, FormationTable};
use terrane::geom::Aabb;
use terrane::mesh::testing::{prism_stack, Surface};
use terrane::reconstruct::Reconstruction;
use terrane::topology::Model;

/// The contact `z = −250 + 0.15 x − 0.1 y` between `Lower` (below, 2800
/// kg/m³) and `Upper` (2600 kg/m³) in the box [0, 1000] × [0, 600] ×
/// [−500, 0].
pub const CUT: Surface = Surface {
    a: -250.0,
    b: 0.15,
    c: -0.1,
};

/// The height of [`CUT`] at (x, y).
pub fn height(x: f64, y: f64) -> f64 {
    CUT.a + CUT.b * x + CUT.c * y
}

/// The slanted-contact model, its formations and box.
pub fn slanted() -> (Model, FormationTable, Aabb) {
    let foot =
        [(0.0, 0.0), (1000.0, 0.0), (1000.0, 600.0), (0.0, 600.0)].map(|(x, y)| DVec2::new(x, y));
    let (m, _) = prism_stack(&foot, &[Surface::flat(-500.0), CUT, Surface::flat(0.0)]);
    let mut t = FormationTable::new();
    t.insert(Formation::new("Lower").with_density(2800.0))
        .unwrap();
    t.insert(Formation::new("Upper").with_density(2600.0))
        .unwrap();
    let b = Aabb {
        min: DVec3::new(0.0, 0.0, -500.0),
        max: DVec3::new(1000.0, 600.0, 0.0),
    };
    (m, t, b)
}

/// The raw demo model at `cadomian::SMALL_RESOLUTION` and its box.
pub fn small_demo() -> (Reconstruction, Aabb) {
    use terrane::demo::cadomian;
    use terrane::discretize::discretize;
    use terrane::reconstruct::{reconstruct, Config};
    let res = cadomian::SMALL_RESOLUTION;
    let d = discretize(&cadomian::data(res), &cadomian::config(res)).unwrap();
    let b = cadomian::extent().bounds;
    let r = reconstruct(&d.sites, &d.formations, &b, &Config::default()).unwrap();
    (r, b)
}

/// [`slanted`] saved as `dir/model` (a model directory); its path.
pub fn saved_slanted(dir: &std::path::Path) -> String {
    use terrane::model_file::{save_model_dir, ModelFile, NativeFormat};
    let (m, t, b) = slanted();
    let path = dir.join("model");
    save_model_dir(
        &path,
        &ModelFile::new("slanted", b, t, m),
        NativeFormat::Json,
    )
    .unwrap();
    path.display().to_string()
}
