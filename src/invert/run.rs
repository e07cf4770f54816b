//! Running the chains: burn-in with step adaptation, sampling, the MAP
//! model, and the Gelman–Rubin diagnostic.

use std::fmt::Write as _;

use rayon::prelude::*;

use super::chain::{Chain, Fit};
use super::space::ModelSpace;
use super::{InvertError, Problem};
use crate::discretize::Site;
use crate::ensemble::{Draws, Summary};
use crate::grid::{label, LabelOptions};
use crate::query::ModelLocator;
use crate::topology::Model;

/// Iterations between two step adaptations during burn-in.
const ADAPT_EVERY: usize = 25;

/// One row of a chain's trace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceRow {
    /// Iteration (0-based).
    pub iteration: usize,
    /// χ² of the current model after the step.
    pub chi2: f64,
    /// RMS residual (mGal).
    pub rms: f64,
    /// The parameter proposed.
    pub parameter: usize,
    /// Whether it was accepted.
    pub accepted: bool,
    /// Whether it was inadmissible (refused by the model or the rules).
    pub inadmissible: bool,
    /// The step size β used.
    pub step: f64,
}

/// The best model a chain visited.
#[derive(Clone, Debug)]
pub struct MapModel {
    /// Log posterior (up to a constant).
    pub log_posterior: f64,
    /// The model.
    pub model: Model,
    /// Its sites.
    pub sites: Vec<Site>,
    /// Its fit.
    pub fit: Fit,
    /// Its offsets.
    pub theta: Vec<f64>,
    /// Its densities.
    pub rho: Vec<f64>,
}

/// What one chain produced.
#[derive(Clone, Debug)]
pub struct ChainResult {
    /// The chain's index (its random stream).
    pub index: usize,
    /// Every iteration.
    pub trace: Vec<TraceRow>,
    /// Samples after burn-in, every `thin` iterations: offsets, then
    /// densities.
    pub samples: Vec<Vec<f64>>,
    /// χ² of each sample.
    pub sample_chi2: Vec<f64>,
    /// The starting fit.
    pub start: Fit,
    /// The maximum a posteriori model visited.
    pub map: MapModel,
    /// Acceptance rate during burn-in.
    pub acceptance_burn_in: f64,
    /// Acceptance rate after burn-in.
    pub acceptance: f64,
    /// The step size after burn-in.
    pub step: f64,
    /// Posterior formation counts on the grid, when asked.
    pub grid: Option<Summary>,
}

/// All chains of an inversion.
#[derive(Clone, Debug)]
pub struct Inversion {
    /// The chains, in index order.
    pub chains: Vec<ChainResult>,
    /// R̂ of χ² across chains (`None` with one chain).
    pub rhat_misfit: Option<f64>,
    /// R̂ of every parameter (offsets, then densities).
    pub rhat: Vec<Option<f64>>,
}

/// Runs every chain of `p` (in parallel), calling `progress(chain,
/// iteration)` as they go.
pub fn run(
    p: &Problem,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Inversion, InvertError> {
    p.settings.check()?;
    if p.observed.stations.is_empty() {
        return Err(InvertError::NoStations);
    }
    if p.space.is_empty() {
        return Err(InvertError::EmptySpace);
    }
    let chains: Vec<ChainResult> = (0..p.settings.chains)
        .into_par_iter()
        .map(|c| run_chain(p, c, progress))
        .collect::<Result<_, _>>()?;
    let series =
        |f: &dyn Fn(&ChainResult) -> Vec<f64>| -> Vec<Vec<f64>> { chains.iter().map(f).collect() };
    let rhat_misfit = gelman_rubin(&series(&|c| c.sample_chi2.clone()));
    let rhat = (0..p.space.len())
        .map(|k| gelman_rubin(&series(&|c| c.samples.iter().map(|s| s[k]).collect())))
        .collect();
    Ok(Inversion {
        chains,
        rhat_misfit,
        rhat,
    })
}

fn run_chain(
    p: &Problem,
    index: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<ChainResult, InvertError> {
    let s = &p.settings;
    let mut chain = Chain::new(p)?;
    let mut draws = Draws::new(s.seed, index as u64);
    let start = chain.fit.clone();
    let mut map = snapshot(&chain, p);
    let mut beta = s.step;
    let mut trace = Vec::with_capacity(s.iterations);
    let mut samples = Vec::new();
    let mut sample_chi2 = Vec::new();
    let (mut window, mut window_accepted) = (0usize, 0usize);
    let (mut burn_accepted, mut after_accepted) = (0usize, 0usize);
    let mut grid = p
        .grid
        .as_ref()
        .map(|g| Summary::new(g.len(), p.formations.len()));
    for it in 0..s.iterations {
        let step = chain.step(p, &mut draws, beta)?;
        trace.push(TraceRow {
            iteration: it,
            chi2: chain.fit.chi2,
            rms: chain.fit.rms,
            parameter: step.parameter,
            accepted: step.accepted,
            inadmissible: step.inadmissible,
            step: beta,
        });
        if step.accepted {
            let lp = -chain.fit.nll + chain.log_prior(p.space);
            if lp > map.log_posterior {
                map = snapshot(&chain, p);
            }
        }
        if it < s.burn_in {
            burn_accepted += usize::from(step.accepted);
            window += 1;
            window_accepted += usize::from(step.accepted);
            if window == ADAPT_EVERY {
                // Robbins–Monro on log β: up when accepting too often.
                let rate = window_accepted as f64 / window as f64;
                beta = (beta * (rate - s.target_acceptance).exp().powi(2)).clamp(1e-4, 1.0);
                window = 0;
                window_accepted = 0;
            }
        } else {
            after_accepted += usize::from(step.accepted);
            if (it - s.burn_in) % s.thin == 0 {
                let mut v = chain.theta.clone();
                v.extend_from_slice(&chain.rho);
                samples.push(v);
                sample_chi2.push(chain.fit.chi2);
                if let (Some(summary), Some(spec)) = (grid.as_mut(), p.grid.as_ref()) {
                    let m = chain.reconstruction().model();
                    let loc = ModelLocator::new(m, p.formations, &p.bounds)?;
                    let g = label(&loc, spec, &LabelOptions::default())?;
                    summary.add_labels(g.formation())?;
                    summary.add_gravity(samples.len() as u64 - 1, chain.fit.gz.clone());
                }
            }
        }
        progress(index, it + 1);
    }
    let after = (s.iterations - s.burn_in).max(1);
    Ok(ChainResult {
        index,
        trace,
        samples,
        sample_chi2,
        start,
        map,
        acceptance_burn_in: burn_accepted as f64 / s.burn_in.max(1) as f64,
        acceptance: after_accepted as f64 / after as f64,
        step: beta,
        grid,
    })
}

fn snapshot(chain: &Chain, p: &Problem) -> MapModel {
    MapModel {
        log_posterior: -chain.fit.nll + chain.log_prior(p.space),
        model: chain.reconstruction().model().clone(),
        sites: chain.reconstruction().sites().to_vec(),
        fit: chain.fit.clone(),
        theta: chain.theta.clone(),
        rho: chain.rho.clone(),
    }
}

/// The Gelman–Rubin potential scale reduction R̂ of one scalar across
/// chains (each a series of samples): `√(V̂ / W)` with `W` the mean
/// within-chain variance, `B/n` the variance of the chain means and
/// `V̂ = (n − 1)/n · W + B/n`. `None` with fewer than two chains or two
/// samples per chain; 1 when every sample is equal.
///
/// ```
/// use terrane::invert::gelman_rubin;
/// let a = vec![1.0, 2.0, 3.0, 4.0];
/// let b = vec![2.0, 3.0, 4.0, 1.0];
/// assert!((gelman_rubin(&[a.clone(), b]).unwrap() - 1.0).abs() < 0.2);
/// let far = vec![11.0, 12.0, 13.0, 14.0];
/// assert!(gelman_rubin(&[a, far]).unwrap() > 3.0);
/// ```
pub fn gelman_rubin(chains: &[Vec<f64>]) -> Option<f64> {
    let n = chains.iter().map(Vec::len).min()?;
    if chains.len() < 2 || n < 2 {
        return None;
    }
    let m = chains.len() as f64;
    let nf = n as f64;
    let means: Vec<f64> = chains
        .iter()
        .map(|c| c[..n].iter().sum::<f64>() / nf)
        .collect();
    let grand = means.iter().sum::<f64>() / m;
    let b = nf / (m - 1.0) * means.iter().map(|x| (x - grand).powi(2)).sum::<f64>();
    let w = chains
        .iter()
        .zip(&means)
        .map(|(c, mu)| c[..n].iter().map(|x| (x - mu).powi(2)).sum::<f64>() / (nf - 1.0))
        .sum::<f64>()
        / m;
    if w == 0.0 {
        return Some(if b == 0.0 { 1.0 } else { f64::INFINITY });
    }
    let v = (nf - 1.0) / nf * w + b / nf;
    Some((v / w).sqrt())
}

impl Inversion {
    /// Posterior mean and standard deviation of parameter `k` over every
    /// chain's samples.
    pub fn posterior(&self, k: usize) -> (f64, f64) {
        let all: Vec<f64> = self
            .chains
            .iter()
            .flat_map(|c| c.samples.iter().map(move |s| s[k]))
            .collect();
        let n = all.len().max(1) as f64;
        let mean = all.iter().sum::<f64>() / n;
        let var = all.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
        (mean, var.sqrt())
    }

    /// The best model over all chains.
    pub fn map(&self) -> &MapModel {
        &self
            .chains
            .iter()
            .max_by(|a, b| a.map.log_posterior.total_cmp(&b.map.log_posterior))
            .expect("at least one chain")
            .map
    }

    /// A text summary: acceptance, misfits, R̂, posterior of every
    /// parameter.
    pub fn summary(&self, space: &ModelSpace) -> String {
        let mut s = String::new();
        let n = self.chains[0].start.gz.len();
        for c in &self.chains {
            let last = c.trace.last().map_or(f64::NAN, |t| t.chi2);
            let _ = writeln!(
                s,
                "chain {}: acceptance {:.2} (burn-in {:.2}), step {:.3}, χ²/N {:.3} → {:.3} (MAP {:.3}), RMS {:.4} → {:.4} mGal",
                c.index,
                c.acceptance,
                c.acceptance_burn_in,
                c.step,
                c.start.chi2 / n as f64,
                last / n as f64,
                c.map.fit.chi2 / n as f64,
                c.start.rms,
                c.map.fit.rms
            );
        }
        let r = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.3}"));
        let _ = writeln!(s, "R̂ of χ²: {}", r(self.rhat_misfit));
        for (k, g) in space.groups.iter().enumerate() {
            let (m, sd) = self.posterior(k);
            let _ = writeln!(
                s,
                "{}: offset {m:.2} ± {sd:.2} m (prior σ {:.2}), depth {:.2} ± {sd:.2} m, R̂ {}",
                g.name,
                g.sigma,
                g.depth + m,
                r(self.rhat[k])
            );
        }
        for (j, d) in space.densities.iter().enumerate() {
            let k = space.groups.len() + j;
            let (m, sd) = self.posterior(k);
            let _ = writeln!(
                s,
                "density of {}: {m:.1} ± {sd:.1} kg/m³ (prior {:.1} ± {:.1}), R̂ {}",
                d.name,
                d.mean,
                d.sd,
                r(self.rhat[k])
            );
        }
        s
    }
}
