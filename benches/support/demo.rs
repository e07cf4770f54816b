//! Shared by the query benchmarks: sizes from the environment and the raw
//! demo model.
#![allow(dead_code)] // each benchmark uses a part

use terrane::demo::cadomian;
use terrane::discretize::discretize;
use terrane::geom::Aabb;
use terrane::reconstruct::{reconstruct, Config, Reconstruction};

/// The number in environment variable `name`, or `default`.
pub fn env(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// The raw (unsmoothed) demo model at resolution `res` (m) and its box.
pub fn raw_demo(res: f64) -> (Reconstruction, Aabb) {
    let d = discretize(&cadomian::data(res), &cadomian::config(res)).unwrap();
    let b = cadomian::extent().bounds;
    let r = reconstruct(&d.sites, &d.formations, &b, &Config::default()).unwrap();
    (r, b)
}
