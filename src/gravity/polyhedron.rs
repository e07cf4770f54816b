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

use super::error::GravityError;
use super::kernel::{Kernel, KernelBuilder, TILE_TRIANGLES};
use super::{Body, Field, Tensor, EOTVOS, G, MGAL};
use crate::geom::LocalFrame;

/// Precomputed face and edge data of a set of homogeneous closed bodies,
/// ready to be evaluated at any number of stations.
///
/// Structure-of-arrays layout in cache-sized tiles (the crate-private `gravity::kernel`),
/// evaluated in parallel blocks of stations.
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
    /// Every body's triangles, edges grouped by body and edge
    /// (the crate-private `gravity::kernel`).
    kernel: Kernel,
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
        let mut kernel = KernelBuilder::new(TILE_TRIANGLES);
        // Vertex keys: the body's first key plus the vertex index, so
        // that the two faces of an edge share one L_e (Werner & Scheeres'
        // E_e) and different bodies share nothing.
        let mut base = 0u64;
        for (bi, body) in bodies.iter().enumerate() {
            body.check(bi)?;
            let rho = body.density_contrast;
            if rho != 0.0 {
                let local: Vec<DVec3> = body.vertices.iter().map(|&v| frame.to_local(v)).collect();
                for t in &body.triangles {
                    kernel.triangle(
                        t.map(|i| base + u64::from(i)),
                        t.map(|i| local[i as usize]),
                        rho,
                    );
                }
            }
            base += body.vertices.len() as u64;
        }
        Ok(PolyhedralModel {
            frame,
            kernel: kernel.finish(),
        })
    }

    /// Number of (non-degenerate) faces over all bodies.
    pub fn num_faces(&self) -> usize {
        self.kernel.num_triangles()
    }

    /// Number of edges evaluated over all bodies: each edge once (once per
    /// tile of the crate-private `gravity::kernel` it is in), none whose faces are coplanar.
    pub fn num_edges(&self) -> usize {
        self.kernel.num_edges()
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
        let local: Vec<DVec3> = stations.iter().map(|&p| self.frame.to_local(p)).collect();
        let sg = -G / MGAL;
        let st = G / EOTVOS;
        self.kernel
            .evaluate::<TENSOR>(&local, &mut |_, _| {})
            .into_iter()
            .map(|s| {
                let (g, t) = (s.g, s.t);
                let field = Field {
                    g: DVec3::new(g[0] * sg, g[1] * sg, g[2] * sg),
                };
                let tensor = if TENSOR {
                    Tensor {
                        t: [
                            [t[0] * st, t[1] * st, t[2] * st],
                            [t[3] * st, t[4] * st, t[5] * st],
                            [t[6] * st, t[7] * st, t[8] * st],
                        ],
                    }
                } else {
                    Tensor::default()
                };
                (field, tensor)
            })
            .collect()
    }
}
