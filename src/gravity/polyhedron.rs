//! The analytic gravity of homogeneous closed polyhedra.
//!
//! # Formula
//!
//! For a body of constant density ρ bounded by the closed surface S, the
//! attraction at P is `g(P) = Gρ ∫_V (q−P)/|q−P|³ dV = −Gρ ∮_S n/|q−P| dS`
//! (Gauss's theorem on `(q−P)/|q−P|³ = −∇_q 1/|q−P|`). On one planar face
//! the surface integral of `1/R` has the closed form (Okabe 1979; written
//! as line integrals by Werner & Scheeres 1997, Singh & Guptasarma 2001,
//! Tsoulis 2012, Eq. 8–16):
//!
//! ```text
//! ∫_f 1/R dS = Σ_edges (ν_e · r_e) L_e − (n_f · r_f) ω_f
//! L_e = ∫_e ds/R = ln((R_a + R_b + l)/(R_a + R_b − l))
//! ω_f = 2 atan2(r_1·(r_2×r_3), R_1R_2R_3 + R_1 r_2·r_3 + R_2 r_3·r_1 + R_3 r_1·r_2)
//! ```
//!
//! with `r = q − P` for any q on the edge or face, `ν_e` the outward unit
//! normal of edge e in the plane of f, and ω_f the signed solid angle of the
//! face (Van Oosterom & Strackee 1983). Summed over the faces:
//!
//! ```text
//! g = −Gρ [ Σ_e E_e r_e L_e − Σ_f n_f (n_f·r_f) ω_f ],   E_e = Σ_{f ∋ e} n_f ν_fe^T
//! T = ∇g = Gρ [ Σ_e E_e L_e − Σ_f n_f n_f^T ω_f ]
//! ```
//!
//! Grouping the per-face edge terms by edge (the dyad `E_e` of Werner &
//! Scheeres) evaluates each `L_e` once instead of twice, and each vertex
//! distance `R` once instead of six times: per face and station this costs
//! about one `atan2`, 1.5 `ln` and 0.5 `sqrt`.
//!
//! # Singular stations
//!
//! `g` is bounded everywhere, and the formula has finite limits:
//! * on a face plane, `n·r = 0` so the ω term vanishes whatever ω is;
//! * on an edge or a vertex, `ν·r = 0` for every face of that edge while
//!   `L_e → ∞`; the product `x ln x → 0`, so the edge term is dropped
//!   (Tsoulis & Petrović 2001, the singularity terms of the line integrals).
//!   `R_a + R_b − l` is computed as `2(R_aR_b + r_a·r_b)/(R_a + R_b + l)`,
//!   which has no cancellation on the edge's extension, and `L` as
//!   `ln_1p(2l/(R_a+R_b−l))`, which keeps its digits far from the edge.
//!
//! The tensor `T` is singular (logarithmically) on edges; there it is
//! finite but meaningless.
//!
//! # Numbers
//!
//! Vertices are stored relative to a local origin (the rounded centre of
//! the bodies' bounding box), stations are moved into that frame before any
//! difference is taken: UTM coordinates (~10^6–10^7 m) keep every digit of
//! the sub-metre geometry.

use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

use super::error::GravityError;
use super::{Body, Field, Tensor, EOTVOS, G, MGAL};
use crate::geom::LocalFrame;

/// Precomputed face and edge data of a set of homogeneous closed bodies,
/// ready to be evaluated at any number of stations.
///
/// Structure-of-arrays layout: one `Vec<f64>` per component, so that the
/// per-station loops stream through memory.
///
/// ```
/// use glam::DVec3;
/// use terrane::gravity::{Body, PolyhedralModel};
/// // A 2 km cube of +300 kg/m³ whose top is 500 m below the station.
/// let cube = Body::cuboid(DVec3::new(-1e3, -1e3, -2.5e3), DVec3::new(1e3, 1e3, -0.5e3), 300.0);
/// let model = PolyhedralModel::new(&[cube]).unwrap();
/// let f = model.field(&[DVec3::ZERO])[0];
/// assert!(f.gz() > 0.0); // excess mass below: positive anomaly (mGal)
/// assert!(f.g.x.abs() < 1e-9 && f.g.y.abs() < 1e-9);
/// ```
#[derive(Clone, Debug)]
pub struct PolyhedralModel {
    frame: LocalFrame,
    // Vertices in the local frame.
    vx: Vec<f64>,
    vy: Vec<f64>,
    vz: Vec<f64>,
    // Edges: end points, length, and ρ-weighted dyad E_e (row-major 3×3).
    ea: Vec<u32>,
    eb: Vec<u32>,
    el: Vec<f64>,
    ed: [Vec<f64>; 9],
    // Faces: vertices, unit outward normal, twice the area, density.
    f0: Vec<u32>,
    f1: Vec<u32>,
    f2: Vec<u32>,
    nx: Vec<f64>,
    ny: Vec<f64>,
    nz: Vec<f64>,
    area2: Vec<f64>,
    rho: Vec<f64>,
}

impl PolyhedralModel {
    /// Checks the bodies and precomputes their face and edge data.
    ///
    /// Each body must be closed and consistently oriented outward (every
    /// directed edge `a→b` matched by `b→a`, positive volume). Degenerate
    /// (zero-area) triangles are allowed and contribute nothing; bodies of
    /// zero density contrast are skipped.
    pub fn new(bodies: &[Body]) -> Result<PolyhedralModel, GravityError> {
        let all: Vec<DVec3> = bodies
            .iter()
            .flat_map(|b| b.vertices.iter().copied())
            .collect();
        let frame = LocalFrame::around(&all);
        let mut m = PolyhedralModel {
            frame,
            vx: Vec::new(),
            vy: Vec::new(),
            vz: Vec::new(),
            ea: Vec::new(),
            eb: Vec::new(),
            el: Vec::new(),
            ed: Default::default(),
            f0: Vec::new(),
            f1: Vec::new(),
            f2: Vec::new(),
            nx: Vec::new(),
            ny: Vec::new(),
            nz: Vec::new(),
            area2: Vec::new(),
            rho: Vec::new(),
        };
        for (bi, body) in bodies.iter().enumerate() {
            m.add_body(bi, body)?;
        }
        Ok(m)
    }

    fn add_body(&mut self, bi: usize, body: &Body) -> Result<(), GravityError> {
        body.check(bi)?;
        let rho = body.density_contrast;
        if rho == 0.0 {
            return Ok(());
        }
        let base = self.vx.len() as u32;
        let local: Vec<DVec3> = body
            .vertices
            .iter()
            .map(|&v| self.frame.to_local(v))
            .collect();
        for v in &local {
            self.vx.push(v.x);
            self.vy.push(v.y);
            self.vz.push(v.z);
        }
        // Undirected edge (min, max) → index into the edge arrays, so that
        // the two faces of an edge share one L_e (Werner & Scheeres' E_e).
        let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
        for t in &body.triangles {
            let p = t.map(|i| local[i as usize]);
            let cross = (p[1] - p[0]).cross(p[2] - p[0]);
            let a2 = cross.length();
            if a2 == 0.0 {
                // A zero-area face: its own face and edge terms sum to its
                // (zero) surface integral, so it is dropped whole.
                continue;
            }
            let n = cross / a2;
            self.f0.push(base + t[0]);
            self.f1.push(base + t[1]);
            self.f2.push(base + t[2]);
            self.nx.push(n.x);
            self.ny.push(n.y);
            self.nz.push(n.z);
            self.area2.push(a2);
            self.rho.push(rho);
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let d = p[(k + 1) % 3] - p[k];
                let l = d.length();
                // Outward edge normal in the face plane: for a
                // counter-clockwise face seen along −n, d × n points out.
                let nu = d.cross(n) / l;
                let key = (base + a.min(b), base + a.max(b));
                let e = *edges.entry(key).or_insert_with(|| {
                    self.ea.push(key.0);
                    self.eb.push(key.1);
                    self.el.push(l);
                    for c in &mut self.ed {
                        c.push(0.0);
                    }
                    self.el.len() - 1
                });
                let (nn, vv) = (n.to_array(), nu.to_array());
                for (i, ni) in nn.iter().enumerate() {
                    for (j, vj) in vv.iter().enumerate() {
                        self.ed[3 * i + j][e] += rho * ni * vj;
                    }
                }
            }
        }
        Ok(())
    }

    /// Number of (non-degenerate) faces over all bodies.
    pub fn num_faces(&self) -> usize {
        self.f0.len()
    }

    /// Number of distinct edges over all bodies.
    pub fn num_edges(&self) -> usize {
        self.el.len()
    }

    /// The local frame the computation runs in.
    pub fn frame(&self) -> LocalFrame {
        self.frame
    }

    /// The attraction at each station (world coordinates, m), in mGal.
    /// Parallel over stations.
    pub fn field(&self, stations: &[DVec3]) -> Vec<Field> {
        self.evaluate::<false>(stations)
            .into_iter()
            .map(|(f, _)| f)
            .collect()
    }

    /// The vertical anomaly `g_z` (mGal, positive downward) at each station.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::gravity::{Body, PolyhedralModel};
    /// let b = Body::cuboid(DVec3::new(0.0, 0.0, -200.0), DVec3::new(100.0, 100.0, -100.0), -400.0);
    /// let gz = PolyhedralModel::new(&[b]).unwrap().gz(&[DVec3::new(50.0, 50.0, 0.0)]);
    /// assert!(gz[0] < 0.0); // a mass deficit gives a negative anomaly
    /// ```
    pub fn gz(&self, stations: &[DVec3]) -> Vec<f64> {
        self.field(stations).iter().map(Field::gz).collect()
    }

    /// The attraction (mGal) and the gravity gradient tensor (Eötvös) at
    /// each station.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::gravity::{Body, PolyhedralModel};
    /// let b = Body::cuboid(DVec3::splat(-1.0), DVec3::splat(1.0), 1000.0);
    /// let (_, t) = PolyhedralModel::new(&[b]).unwrap().field_and_tensor(&[DVec3::new(3.0, 1.0, 2.0)])[0];
    /// assert!(t.trace().abs() < 1e-9); // Laplace outside the mass
    /// ```
    pub fn field_and_tensor(&self, stations: &[DVec3]) -> Vec<(Field, Tensor)> {
        self.evaluate::<true>(stations)
    }

    fn evaluate<const TENSOR: bool>(&self, stations: &[DVec3]) -> Vec<(Field, Tensor)> {
        let nv = self.vx.len();
        stations
            .par_iter()
            .map_init(
                || vec![[0.0f64; 4]; nv],
                |scratch, &p| self.at::<TENSOR>(self.frame.to_local(p), scratch),
            )
            .collect()
    }

    /// One station, in the local frame. `r` is scratch for the vertex
    /// vectors `q − P` and their lengths.
    fn at<const TENSOR: bool>(&self, p: DVec3, r: &mut [[f64; 4]]) -> (Field, Tensor) {
        for (i, ri) in r.iter_mut().enumerate() {
            let (x, y, z) = (self.vx[i] - p.x, self.vy[i] - p.y, self.vz[i] - p.z);
            *ri = [x, y, z, (x * x + y * y + z * z).sqrt()];
        }
        let mut g = [0.0f64; 3];
        let mut t = [0.0f64; 9];
        for e in 0..self.el.len() {
            let a = r[self.ea[e] as usize];
            let b = r[self.eb[e] as usize];
            let l = self.el[e];
            let s = a[3] + b[3];
            // R_a + R_b − l without cancellation off the edge (see module doc).
            let den = 2.0 * (a[3] * b[3] + a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (s + l);
            if den <= 0.0 || !den.is_finite() {
                // The station is on the edge: ν·r = 0 there, and x ln x → 0.
                continue;
            }
            let le = (2.0 * l / den).ln_1p();
            let d = |k: usize| self.ed[k][e];
            for (i, gi) in g.iter_mut().enumerate() {
                *gi += le * (d(3 * i) * a[0] + d(3 * i + 1) * a[1] + d(3 * i + 2) * a[2]);
            }
            if TENSOR {
                for (k, tk) in t.iter_mut().enumerate() {
                    *tk += le * d(k);
                }
            }
        }
        for f in 0..self.f0.len() {
            let a = r[self.f0[f] as usize];
            let b = r[self.f1[f] as usize];
            let c = r[self.f2[f] as usize];
            let n = [self.nx[f], self.ny[f], self.nz[f]];
            let dot = |u: &[f64; 4], v: &[f64; 4]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
            // Signed distance of the face plane, averaged over the three
            // vertices so that rounding does not favour one of them.
            let h = (n[0] * (a[0] + b[0] + c[0])
                + n[1] * (a[1] + b[1] + c[1])
                + n[2] * (a[2] + b[2] + c[2]))
                / 3.0;
            // r_1·(r_2×r_3) = 2·area·h exactly; this form has the sign of h
            // by construction, which keeps h·ω ≥ 0 (Van Oosterom & Strackee).
            let triple = self.area2[f] * h;
            let denom =
                a[3] * b[3] * c[3] + a[3] * dot(&b, &c) + b[3] * dot(&c, &a) + c[3] * dot(&a, &b);
            let omega = 2.0 * triple.atan2(denom);
            let w = self.rho[f] * omega;
            for i in 0..3 {
                g[i] -= w * h * n[i];
            }
            if TENSOR {
                for i in 0..3 {
                    for j in 0..3 {
                        t[3 * i + j] -= w * n[i] * n[j];
                    }
                }
            }
        }
        let s = -G / MGAL;
        let field = Field {
            g: DVec3::new(g[0] * s, g[1] * s, g[2] * s),
        };
        let tensor = if TENSOR {
            let s = G / EOTVOS;
            Tensor {
                t: [
                    [t[0] * s, t[1] * s, t[2] * s],
                    [t[3] * s, t[4] * s, t[5] * s],
                    [t[6] * s, t[7] * s, t[8] * s],
                ],
            }
        } else {
            Tensor::default()
        };
        (field, tensor)
    }
}
