//! Random draws of a realisation: one ChaCha8 stream per realisation
//! index, centred position errors and von Mises–Fisher orientations.
//!
//! A realisation depends on `(seed, index)` only: the generator is
//! ChaCha8 keyed by the seed with the index as its stream number, so the
//! realisations of one ensemble are independent and any one of them can
//! be remade alone, on any thread or MPI rank.

use glam::DVec3;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// The shape of a position error of stated size `e` (the source's
/// `uncertainty`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ErrorShape {
    /// Centred normal, standard deviation `e`.
    #[default]
    Gaussian,
    /// Uniform in `[x − e, x + e]` (standard deviation `e/√3`).
    Uniform,
}

impl std::str::FromStr for ErrorShape {
    type Err = String;
    fn from_str(s: &str) -> Result<ErrorShape, String> {
        match s {
            "gaussian" | "normal" => Ok(ErrorShape::Gaussian),
            "uniform" => Ok(ErrorShape::Uniform),
            _ => Err(format!(
                "unknown error shape `{s}` (expected gaussian or uniform)"
            )),
        }
    }
}

/// The random stream of one realisation.
///
/// ```
/// use terrane::ensemble::{Draws, ErrorShape};
/// let mut a = Draws::new(7, 3);
/// let mut b = Draws::new(7, 3);
/// assert_eq!(a.error(ErrorShape::Gaussian, 2.0), b.error(ErrorShape::Gaussian, 2.0));
/// let e = Draws::new(7, 4).error(ErrorShape::Uniform, 2.0);
/// assert!((-2.0..=2.0).contains(&e));
/// ```
pub struct Draws {
    rng: ChaCha8Rng,
}

impl Draws {
    /// The stream of realisation `index` of the ensemble seeded `seed`.
    pub fn new(seed: u64, index: u64) -> Draws {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(index);
        Draws { rng }
    }

    /// A standard normal variate.
    pub fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }

    /// A uniform variate in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        self.rng.random::<f64>()
    }

    /// A centred error of size `e` (see [`ErrorShape`]); exactly 0 when
    /// `e` is 0, so precisely known data never move (a draw is still
    /// taken, so the stream does not depend on which data are exact).
    pub fn error(&mut self, shape: ErrorShape, e: f64) -> f64 {
        let v = match shape {
            ErrorShape::Gaussian => self.normal(),
            ErrorShape::Uniform => 2.0 * self.unit() - 1.0,
        };
        if e > 0.0 {
            v * e
        } else {
            0.0
        }
    }

    /// An isotropic error vector (each component [`Draws::error`]).
    pub fn error_vec(&mut self, shape: ErrorShape, e: f64) -> DVec3 {
        DVec3::new(
            self.error(shape, e),
            self.error(shape, e),
            self.error(shape, e),
        )
    }

    /// A unit vector drawn from the von Mises–Fisher distribution about
    /// the unit vector `mean` with concentration `kappa` (Wood 1994: on
    /// the sphere the cosine to the mean has the closed-form inverse
    /// `w = 1 + ln(u + (1 − u) e^{−2κ}) / κ`; the azimuth about the mean
    /// is uniform). `kappa = ∞` returns `mean`.
    pub fn von_mises_fisher(&mut self, mean: DVec3, kappa: f64) -> DVec3 {
        // Two draws always, so the stream stays aligned.
        let u = 1.0 - self.unit(); // (0, 1]: ln never sees 0
        let phi = std::f64::consts::TAU * self.unit();
        if !kappa.is_finite() {
            return mean;
        }
        let w = (1.0 + (u + (1.0 - u) * (-2.0 * kappa).exp()).ln() / kappa).clamp(-1.0, 1.0);
        let (a, b) = mean.any_orthonormal_pair();
        let s = (1.0 - w * w).max(0.0).sqrt();
        (mean * w + (a * phi.cos() + b * phi.sin()) * s).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let take = |s, i| {
            let mut d = Draws::new(s, i);
            (0..8).map(|_| d.normal()).collect::<Vec<_>>()
        };
        assert_eq!(take(1, 2), take(1, 2));
        assert_ne!(take(1, 2), take(1, 3));
        assert_ne!(take(1, 2), take(2, 2));
    }

    #[test]
    fn errors_have_the_stated_spread() {
        let mut d = Draws::new(11, 0);
        let n = 40_000;
        let g: Vec<f64> = (0..n).map(|_| d.error(ErrorShape::Gaussian, 3.0)).collect();
        let mean = g.iter().sum::<f64>() / n as f64;
        let var = g.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // Standard errors: σ/√n = 0.015 for the mean, σ²·√(2/n) = 0.064
        // for the variance; 5 of each.
        assert!(mean.abs() < 0.075, "{mean}");
        assert!((var - 9.0).abs() < 0.32, "{var}");
        let u: Vec<f64> = (0..n).map(|_| d.error(ErrorShape::Uniform, 3.0)).collect();
        assert!(u.iter().all(|x| (-3.0..=3.0).contains(x)));
        let var_u = u.iter().map(|x| x * x).sum::<f64>() / n as f64;
        // Uniform on [−3, 3]: variance 3; its sampling sd is 0.017.
        assert!((var_u - 3.0).abs() < 0.09, "{var_u}");
        assert_eq!(d.error(ErrorShape::Gaussian, 0.0), 0.0);
    }

    #[test]
    fn von_mises_fisher_mean_cosine_is_coth_minus_inverse() {
        // E[μ·x] = coth κ − 1/κ on the sphere; the azimuth is uniform, so
        // the mean of the component across is 0.
        let mean = DVec3::new(1.0, 2.0, 2.0) / 3.0;
        for kappa in [1.0, 10.0, 200.0] {
            let mut d = Draws::new(5, kappa as u64);
            let n = 20_000;
            let xs: Vec<DVec3> = (0..n).map(|_| d.von_mises_fisher(mean, kappa)).collect();
            assert!(xs.iter().all(|x| (x.length() - 1.0).abs() < 1e-12));
            let c = xs.iter().map(|x| x.dot(mean)).sum::<f64>() / n as f64;
            let expected = 1.0 / kappa.tanh() - 1.0 / kappa;
            // The cosine's sd is below 1/κ (and below 1); 5 standard errors.
            let tol = 5.0 * (1.0f64 / kappa).min(1.0) / (n as f64).sqrt();
            assert!((c - expected).abs() < tol, "κ {kappa}: {c} vs {expected}");
            let (a, _) = mean.any_orthonormal_pair();
            let across = xs.iter().map(|x| x.dot(a)).sum::<f64>() / n as f64;
            assert!(across.abs() < tol.max(5.0 / (kappa.sqrt() * (n as f64).sqrt())));
        }
        assert_eq!(
            Draws::new(1, 1).von_mises_fisher(DVec3::Z, f64::INFINITY),
            DVec3::Z
        );
    }
}
