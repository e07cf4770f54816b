//! The closed-form gravity of a right rectangular prism (Nagy 1966,
//! Plouff 1976): the independent reference of the polyhedral code and of
//! the ensemble's per-realisation gravity.

#![allow(dead_code)]

use glam::DVec3;
use terrane::gravity::G;

/// `x ln(y + r)`, with the limit 0 when x = 0 and without cancellation
/// when y < 0 (`y + r = (x² + z²)/(r − y)`).
fn xlog(x: f64, y: f64, z: f64, r: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let s = if y >= 0.0 {
        y + r
    } else {
        (x * x + z * z) / (r - y)
    };
    x * s.ln()
}

/// Upward attraction `Gρ ∫ z/r³ dV` (m/s²) at the origin of the prism
/// `[x1,x2]×[y1,y2]×[z1,z2]` (coordinates relative to the station, z up):
/// Nagy (1966) / Plouff (1976), `Σ μ [x ln(y+r) + y ln(x+r) − z atan(xy/(zr))]`
/// with `μ = ±1` alternating over the eight corners.
pub fn prism_up(x: [f64; 2], y: [f64; 2], z: [f64; 2], rho: f64) -> f64 {
    let mut sum = 0.0;
    for (i, &xi) in x.iter().enumerate() {
        for (j, &yj) in y.iter().enumerate() {
            for (k, &zk) in z.iter().enumerate() {
                let mu = if (i + j + k) % 2 == 1 { -1.0 } else { 1.0 };
                let r = (xi * xi + yj * yj + zk * zk).sqrt();
                let at = if zk == 0.0 {
                    0.0
                } else {
                    zk * (xi * yj / (zk * r)).atan()
                };
                sum += mu * (xlog(xi, yj, zk, r) + xlog(yj, xi, zk, r) - at);
            }
        }
    }
    G * rho * sum
}

/// The attraction vector of the prism `[min, max]` at `p`, m/s², by the
/// closed form applied to each axis (the x and y components are the z
/// formula with the axes permuted).
pub fn prism_g(min: DVec3, max: DVec3, p: DVec3, rho: f64) -> DVec3 {
    let (a, b) = (min - p, max - p);
    let (x, y, z) = ([a.x, b.x], [a.y, b.y], [a.z, b.z]);
    DVec3::new(
        prism_up(y, z, x, rho),
        prism_up(z, x, y, rho),
        prism_up(x, y, z, rho),
    )
}
