//! One Markov chain: the model, its gravity, and the Metropolis step.
//!
//! The chain keeps a [`Reconstruction`] and, for every rock formation, the
//! gravity of its regions at unit density contrast ([`ModelGravity`] with
//! a table in which only that formation differs from the reference). The
//! field is `Σ_k (ρ_k − ρ_ref) U_k`, so a density move costs one weighted
//! sum and a contact move re-evaluates only the faces the local update
//! removed and added (each in the two formations it separates).
//!
//! A move changes one parameter. Its proposal is the preconditioned
//! Crank–Nicolson step `θ' = μ + √(1 − β²)(θ − μ) + β σ ξ`, reversible
//! with respect to the Gaussian prior `N(μ, σ²)`: the proposals sample the
//! prior, and the Metropolis rule needs only the likelihood ratio
//! (Mosegaard & Tarantola 1995). A move the model refuses (a site leaving
//! the box or landing on another) or that breaks a topology rule is
//! rejected; the prior is then truncated to the admissible models.

use std::collections::BTreeMap;

use glam::DVec3;

use super::space::ModelSpace;
use super::{InvertError, Likelihood, Problem, Rules};
use crate::data::{FormationId, FormationKind, FormationTable};
use crate::ensemble::Draws;
use crate::gravity::model::ModelGravity;
use crate::reconstruct::{reconstruct, ReconstructError, Reconstruction};

/// The fit of a computed anomaly.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// Computed `gz` (mGal).
    pub gz: Vec<f64>,
    /// The constant removed (0 unless asked for).
    pub offset: f64,
    /// `Σ (r/σ)²` of the residual `r = observed − computed − offset`.
    pub chi2: f64,
    /// RMS of the residual (mGal).
    pub rms: f64,
    /// The negative log-likelihood (up to a constant).
    pub nll: f64,
}

impl Fit {
    /// The fit of `gz` against `observed` under `likelihood`.
    pub fn of(
        gz: Vec<f64>,
        observed: &[f64],
        sigma: f64,
        likelihood: Likelihood,
        constant: bool,
    ) -> Fit {
        let n = observed.len() as f64;
        let offset = if constant {
            observed.iter().zip(&gz).map(|(o, c)| o - c).sum::<f64>() / n
        } else {
            0.0
        };
        let (mut chi2, mut nll, mut ss) = (0.0, 0.0, 0.0);
        for (o, c) in observed.iter().zip(&gz) {
            let r = o - c - offset;
            let z2 = (r / sigma).powi(2);
            ss += r * r;
            chi2 += z2;
            nll += match likelihood {
                Likelihood::Gaussian => 0.5 * z2,
                Likelihood::StudentT { nu } => 0.5 * (nu + 1.0) * (z2 / nu).ln_1p(),
            };
        }
        Fit {
            gz,
            offset,
            chi2,
            rms: (ss / n).sqrt(),
            nll,
        }
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The parameter proposed (groups first, then densities).
    pub parameter: usize,
    /// Whether the proposal was accepted.
    pub accepted: bool,
    /// Whether the model refused it or a rule rejected it.
    pub inadmissible: bool,
}

/// A chain's state.
pub struct Chain {
    recon: Reconstruction,
    unit: Vec<(FormationId, ModelGravity)>,
    /// Site positions at zero offsets.
    base: Vec<DVec3>,
    /// Offsets of the groups (m).
    pub theta: Vec<f64>,
    /// Densities of the density parameters (kg/m³).
    pub rho: Vec<f64>,
    /// The current fit.
    pub fit: Fit,
    regions: BTreeMap<FormationId, usize>,
}

impl Chain {
    /// A chain at the starting model (all offsets 0, prior mean densities).
    pub fn new(p: &Problem) -> Result<Chain, InvertError> {
        let recon = reconstruct(p.sites, p.formations, &p.bounds, &p.config)?;
        let mut unit = Vec::new();
        for (id, f) in p.formations.iter() {
            if f.kind != FormationKind::Formation
                || recon.model().regions_of_formation(id).is_empty()
            {
                continue;
            }
            if f.density.is_none() {
                return Err(InvertError::NoDensity(f.name.clone()));
            }
            let table = unit_table(p.formations, id, p.settings.reference_density)?;
            let g = ModelGravity::new(
                recon.model(),
                &table,
                p.settings.reference_density,
                &p.observed.stations,
            )?;
            unit.push((id, g));
        }
        let rho: Vec<f64> = p.space.densities.iter().map(|d| d.mean).collect();
        Ok(Chain {
            regions: region_counts(&recon, p.formations),
            fit: field_fit(&unit, p, &rho),
            recon,
            unit,
            base: p.sites.iter().map(|s| s.position).collect(),
            theta: vec![0.0; p.space.groups.len()],
            rho,
        })
    }

    /// The reconstruction the chain is at.
    pub fn reconstruction(&self) -> &Reconstruction {
        &self.recon
    }

    /// The fit of the current geometry with densities `rho`.
    fn evaluate(&self, p: &Problem, rho: &[f64]) -> Fit {
        field_fit(&self.unit, p, rho)
    }

    /// Moves group `g` to offset `theta`; `Ok(false)` when the model
    /// refuses the move (nothing changed then).
    fn set_offset(
        &mut self,
        space: &ModelSpace,
        g: usize,
        theta: f64,
    ) -> Result<bool, InvertError> {
        let moves = space.moved(g, &self.base, theta);
        let rep = match self.recon.move_sites(&moves) {
            Ok(r) => r,
            Err(ReconstructError::BadMove { .. }) => return Ok(false),
            Err(e) => return Err(e.into()),
        };
        debug_assert!(
            self.recon.model().validate().is_ok(),
            "{:?}",
            self.recon.model().validate()
        );
        for (_, u) in &mut self.unit {
            u.update(self.recon.model(), &rep.removed_faces, &rep.added_faces)?;
        }
        Ok(true)
    }

    /// Whether the current model keeps the rules.
    fn keeps(&self, p: &Problem) -> bool {
        let now = region_counts(&self.recon, p.formations);
        self.regions.iter().all(|(f, &n)| {
            let m = now.get(f).copied().unwrap_or(0);
            match p.settings.rules {
                Rules::KeepFormations => m > 0,
                Rules::KeepRegions => m == n,
                Rules::None => true,
            }
        })
    }

    /// One Metropolis step with step size `beta` (0 < β ≤ 1).
    pub fn step(&mut self, p: &Problem, draws: &mut Draws, beta: f64) -> Result<Step, InvertError> {
        let space = p.space;
        let k = ((draws.unit() * space.len() as f64) as usize).min(space.len() - 1);
        let keep = (1.0 - beta * beta).sqrt();
        let xi = draws.normal();
        let u = draws.unit();
        let mut step = Step {
            parameter: k,
            accepted: false,
            inadmissible: false,
        };
        if k < space.groups.len() {
            let old = self.theta[k];
            let new = keep * old + beta * space.groups[k].sigma * xi;
            if !self.set_offset(space, k, new)? {
                step.inadmissible = true;
                return Ok(step);
            }
            let fit = if self.keeps(p) {
                Some(self.evaluate(p, &self.rho.clone()))
            } else {
                step.inadmissible = true;
                None
            };
            match fit {
                Some(f) if u.ln() < self.fit.nll - f.nll => {
                    self.theta[k] = new;
                    self.fit = f;
                    step.accepted = true;
                }
                _ => {
                    // Back to where it was: the same Delaunay
                    // tetrahedralisation, hence the same model.
                    if !self.set_offset(space, k, old)? {
                        return Err(InvertError::Internal(format!(
                            "group {} could not return to offset {old}",
                            space.groups[k].name
                        )));
                    }
                }
            }
        } else {
            let j = k - space.groups.len();
            let d = &space.densities[j];
            let new = d.mean + keep * (self.rho[j] - d.mean) + beta * d.sd * xi;
            let mut rho = self.rho.clone();
            rho[j] = new;
            let f = self.evaluate(p, &rho);
            if u.ln() < self.fit.nll - f.nll {
                self.rho = rho;
                self.fit = f;
                step.accepted = true;
            }
        }
        Ok(step)
    }

    /// The log prior density of the current parameters (up to a constant).
    pub fn log_prior(&self, space: &ModelSpace) -> f64 {
        let a: f64 = space
            .groups
            .iter()
            .zip(&self.theta)
            .map(|(g, t)| -0.5 * (t / g.sigma).powi(2))
            .sum();
        let b: f64 = space
            .densities
            .iter()
            .zip(&self.rho)
            .map(|(d, r)| -0.5 * ((r - d.mean) / d.sd).powi(2))
            .sum();
        a + b
    }

    /// The current monitored depths: each group's mean elevation.
    pub fn depths(&self, space: &ModelSpace) -> Vec<f64> {
        space
            .groups
            .iter()
            .zip(&self.theta)
            .map(|(g, t)| g.depth + t)
            .collect()
    }
}

/// The fit of the field `Σ_k (ρ_k − ρ_ref) U_k` with densities `rho` for
/// the density parameters and the table's elsewhere.
fn field_fit(unit: &[(FormationId, ModelGravity)], p: &Problem, rho: &[f64]) -> Fit {
    let mut gz = vec![0.0; p.observed.stations.len()];
    for (id, g) in unit {
        let density = p
            .space
            .densities
            .iter()
            .position(|d| d.formation == *id)
            .map(|k| rho[k])
            .or(p.formations.get(*id).and_then(|f| f.density))
            .expect("checked in Chain::new");
        let c = density - p.settings.reference_density;
        for (t, u) in gz.iter_mut().zip(g.gz()) {
            *t += c * u;
        }
    }
    let s = &p.settings;
    Fit::of(gz, &p.observed.gz, s.sigma, s.likelihood, s.remove_constant)
}

/// `table` with every density at `reference` but formation `k`'s, one
/// more: the gravity of `k`'s regions at unit contrast.
fn unit_table(
    table: &FormationTable,
    k: FormationId,
    reference: f64,
) -> Result<FormationTable, InvertError> {
    let mut t = table.clone();
    let ids: Vec<FormationId> = t.iter().map(|(id, _)| id).collect();
    for id in ids {
        let d = if id == k { reference + 1.0 } else { reference };
        t.set_density(id, d)
            .map_err(|e| InvertError::Internal(e.to_string()))?;
    }
    Ok(t)
}

/// Regions per formation.
fn region_counts(r: &Reconstruction, table: &FormationTable) -> BTreeMap<FormationId, usize> {
    table
        .iter()
        .filter(|(_, f)| f.kind == FormationKind::Formation)
        .map(|(id, _)| (id, r.model().regions_of_formation(id).len()))
        .filter(|&(_, n)| n > 0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn likelihoods_match_their_closed_forms() {
        let obs = [1.0, 2.0, 10.0];
        let gz = vec![1.5, 1.0, 2.0];
        let g = Fit::of(gz.clone(), &obs, 0.5, Likelihood::Gaussian, false);
        // r = (−0.5, 1, 8); z² = (1, 4, 256).
        assert_eq!(g.chi2, 261.0);
        assert_eq!(g.nll, 130.5);
        assert!((g.rms - (65.25f64 / 3.0).sqrt()).abs() < 1e-12);
        let t = Fit::of(
            gz.clone(),
            &obs,
            0.5,
            Likelihood::StudentT { nu: 4.0 },
            false,
        );
        let want: f64 = [1.0f64, 4.0, 256.0]
            .iter()
            .map(|z2| 2.5 * (1.0 + z2 / 4.0).ln())
            .sum();
        assert!((t.nll - want).abs() < 1e-12);
        // The outlier weighs far less under Student-t.
        assert!(2.5 * (1.0f64 + 64.0).ln() < 0.5 * 256.0);
        // The best-fit constant is the mean of observed − computed.
        let c = Fit::of(gz, &obs, 0.5, Likelihood::Gaussian, true);
        assert!((c.offset - 8.5 / 3.0).abs() < 1e-12);
    }
}
