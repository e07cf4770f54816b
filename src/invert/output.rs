//! What an inversion writes: `trace.csv` (every iteration of every
//! chain), `parameters.csv` (prior, posterior mean and spread, MAP value
//! and R̂ of each parameter; monitored depths for groups), `samples.csv`,
//! `gravity.csv` (observed, start and MAP anomalies and residuals),
//! `residual_start.png` / `residual_map.png`, `summary.txt`, the MAP model
//! as `map/model.bin` (sites included, MAP densities in its formation
//! table) and, with a grid, the posterior formation probability and
//! entropy in `posterior/` (the ensemble writers). On failure the files
//! already written are removed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::run::Inversion;
use super::{InvertError, Problem};
use crate::ensemble::{Ensemble, OutputOptions, Summary};
use crate::gravity::map::{write_png, MapGrid, Palette};
use crate::io::export::ExportError;
use crate::model_file::{save_model_dir, ModelFile, NativeFormat};

/// Writes every output of `inv` into `dir` (see the module docs) and
/// returns the paths written.
pub fn write_outputs(
    dir: &Path,
    name: &str,
    p: &Problem,
    inv: &Inversion,
) -> Result<Vec<PathBuf>, InvertError> {
    std::fs::create_dir_all(dir).map_err(|e| ExportError::io(dir, e))?;
    let mut written = Vec::new();
    let result = write_all(dir, name, p, inv, &mut written);
    if result.is_err() {
        for f in &written {
            let _ = std::fs::remove_file(f);
        }
    }
    result.map(|_| written)
}

fn text(path: PathBuf, body: &str, written: &mut Vec<PathBuf>) -> Result<(), InvertError> {
    crate::atomic::write_bytes(&path, body.as_bytes()).map_err(|e| ExportError::io(&path, e))?;
    written.push(path);
    Ok(())
}

fn write_all(
    dir: &Path,
    name: &str,
    p: &Problem,
    inv: &Inversion,
    written: &mut Vec<PathBuf>,
) -> Result<(), InvertError> {
    let space = p.space;
    // The trace.
    let mut t = String::from("chain,iteration,chi2,rms,parameter,accepted,inadmissible,step\n");
    for c in &inv.chains {
        for r in &c.trace {
            let _ = writeln!(
                t,
                "{},{},{},{},{},{},{},{}",
                c.index,
                r.iteration,
                r.chi2,
                r.rms,
                r.parameter,
                u8::from(r.accepted),
                u8::from(r.inadmissible),
                r.step
            );
        }
    }
    text(dir.join("trace.csv"), &t, written)?;

    // Parameters.
    let map = inv.map();
    let mut t = String::from("parameter,kind,name,prior_mean,prior_sd,posterior_mean,posterior_sd,map,rhat,depth_start,depth_mean\n");
    let rhat = |k: usize| inv.rhat[k].map_or(String::new(), |v| v.to_string());
    for (k, g) in space.groups.iter().enumerate() {
        let (m, sd) = inv.posterior(k);
        let _ = writeln!(
            t,
            "{k},offset,\"{}\",0,{},{m},{sd},{},{},{},{}",
            g.name.replace('"', "'"),
            g.sigma,
            map.theta[k],
            rhat(k),
            g.depth,
            g.depth + m
        );
    }
    for (j, d) in space.densities.iter().enumerate() {
        let k = space.groups.len() + j;
        let (m, sd) = inv.posterior(k);
        let _ = writeln!(
            t,
            "{k},density,\"{}\",{},{},{m},{sd},{},{},,",
            d.name.replace('"', "'"),
            d.mean,
            d.sd,
            map.rho[j],
            rhat(k)
        );
    }
    text(dir.join("parameters.csv"), &t, written)?;

    let mut t = String::from("chain,sample,chi2");
    for k in 0..space.len() {
        let _ = write!(t, ",p{k}");
    }
    t.push('\n');
    for c in &inv.chains {
        for (i, (s, chi2)) in c.samples.iter().zip(&c.sample_chi2).enumerate() {
            let _ = write!(t, "{},{i},{chi2}", c.index);
            for v in s {
                let _ = write!(t, ",{v}");
            }
            t.push('\n');
        }
    }
    text(dir.join("samples.csv"), &t, written)?;

    // Gravity and residual maps.
    let start = &inv.chains[0].start;
    let obs = &p.observed;
    let mut t = String::from("x,y,z,gz_obs,gz_start,gz_map,residual_start,residual_map\n");
    let res_start: Vec<f64> = obs
        .gz
        .iter()
        .zip(&start.gz)
        .map(|(o, c)| o - c - start.offset)
        .collect();
    let res_map: Vec<f64> = obs
        .gz
        .iter()
        .zip(&map.fit.gz)
        .map(|(o, c)| o - c - map.fit.offset)
        .collect();
    for i in 0..obs.gz.len() {
        let s = obs.stations[i];
        let _ = writeln!(
            t,
            "{},{},{},{},{},{},{},{}",
            s.x, s.y, s.z, obs.gz[i], start.gz[i], map.fit.gz[i], res_start[i], res_map[i]
        );
    }
    text(dir.join("gravity.csv"), &t, written)?;
    let side = ((obs.gz.len() as f64).sqrt().round() as usize).clamp(2, 200);
    for (file, title, values) in [
        ("residual_start.png", "RESIDUAL, START MODEL", &res_start),
        ("residual_map.png", "RESIDUAL, MAP MODEL", &res_map),
    ] {
        let path = dir.join(file);
        let m = MapGrid::from_scattered(&obs.stations, values, [side, side])?;
        write_png(&path, &m, title, "MGAL", Palette::Diverging)?;
        written.push(path);
    }
    text(dir.join("summary.txt"), &inv.summary(space), written)?;

    // The MAP model, with its densities.
    let mut table = p.formations.clone();
    for (d, &rho) in space.densities.iter().zip(&map.rho) {
        table
            .set_density(d.formation, rho)
            .map_err(|e| InvertError::Internal(e.to_string()))?;
    }
    let file = ModelFile::new(name, p.bounds, table.clone(), map.model.clone())
        .with_sites(map.sites.clone());
    let path = save_model_dir(&dir.join("map"), &file, NativeFormat::Binary)?;
    written.push(path);

    // The posterior grid.
    if let Some(spec) = &p.grid {
        let mut summary = Summary::new(spec.len(), p.formations.len());
        for c in &inv.chains {
            if let Some(s) = &c.grid {
                let mut s = s.clone();
                // Gravity rows keyed by chain so that they do not collide.
                s = Summary::from_parts(
                    s.cells(),
                    s.formations(),
                    s.realisations(),
                    s.counts().to_vec(),
                    s.gravity()
                        .iter()
                        .map(|(k, v)| ((c.index as u64) << 32 | k, v.clone()))
                        .collect(),
                )?;
                summary.merge(s)?;
            }
        }
        let e = Ensemble {
            name: name.to_string(),
            formations: p.formations.clone(),
            summary,
            grid: spec.clone(),
            stations: obs.stations.clone(),
            station_grid: None,
        };
        written.extend(crate::ensemble::write_outputs(
            &dir.join("posterior"),
            &e,
            &OutputOptions::default(),
        )?);
    }
    Ok(())
}
