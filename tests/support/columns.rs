//! Building a small model from hand-made data and reading it in vertical
//! columns: shared by the tests that measure contacts against a closed
//! form.
#![allow(dead_code)]

use glam::DVec3;
use terrane::data::{FormationId, GeoData};
use terrane::delaunay::Backend;
use terrane::discretize::{discretize, Config, Discretization};
use terrane::reconstruct::{reconstruct, Reconstruction};

/// Discretises `d` (which has an extent) and reconstructs it on
/// `backend`; the model is validated.
pub fn build(d: &GeoData, cfg: &Config, backend: Backend) -> (Discretization, Reconstruction) {
    let disc = discretize(d, cfg).unwrap();
    let r = reconstruct(
        &disc.sites,
        &disc.formations,
        &d.extent.as_ref().expect("the data set its box").bounds,
        &terrane::reconstruct::Config {
            backend,
            metric: cfg.metric().unwrap(),
        },
    )
    .unwrap();
    r.model().validate().unwrap();
    (disc, r)
}

/// The height in the column at (x, y) between `inside` (in formation
/// `f`) and `outside` (not in it) where the model leaves `f`, by bisection
/// to `tol`.
pub fn boundary_z(
    r: &Reconstruction,
    f: FormationId,
    (x, y): (f64, f64),
    (inside, outside): (f64, f64),
    tol: f64,
) -> f64 {
    let is_f = |z: f64| r.locate(DVec3::new(x, y, z)).map(|l| l.formation) == Some(f);
    assert!(
        is_f(inside) && !is_f(outside),
        "formation {f:?} at z = {inside} and not at {outside} in the column ({x}, {y})"
    );
    let (mut a, mut b) = (inside, outside);
    while (a - b).abs() > tol {
        let m = 0.5 * (a + b);
        if is_f(m) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}
