//! Gravity inversion (issue 23) against a synthetic truth: a layered
//! model whose contact is known at four uncertain places; the truth moves
//! one of them down by 45 m, its gravity plus Gaussian noise is the observed
//! anomaly, and the chains start from the unmoved model.

#[path = "support/sites.rs"]
mod sites;

use glam::DVec3;
use sites::Rng;
use terrane::data::{Formation, FormationId, FormationTable, Provenance};
use terrane::discretize::{Rule, Site};
use terrane::geom::Aabb;
use terrane::gravity::model::ModelGravity;
use terrane::gravity::observed::Observed;
use terrane::invert::{run, Chain, Group, ModelSpace, Problem, Settings};
use terrane::reconstruct::{reconstruct, Config};

const SHIFT: DVec3 = DVec3::new(500_000.0, 5_400_000.0, 0.0);
const CONTACT: f64 = -400.0;
const TRUE_GROUP: usize = 2;
const TRUE_OFFSET: f64 = -45.0;
const NOISE: f64 = 0.001;

fn table() -> FormationTable {
    let mut t = FormationTable::new();
    t.insert(Formation::new("Upper").with_density(2300.0).with_age(1))
        .unwrap();
    t.insert(Formation::new("Lower").with_density(2800.0).with_age(2))
        .unwrap();
    t
}

fn bounds() -> Aabb {
    Aabb {
        min: SHIFT + DVec3::new(0.0, 0.0, -1000.0),
        max: SHIFT + DVec3::new(1000.0, 1000.0, 0.0),
    }
}

/// A jittered lattice (100 m across, 50 m vertically) more than 60 m from
/// the contact, and four contact pairs (±20 m) on a 2 × 2 grid: the groups.
fn sites() -> (Vec<Site>, ModelSpace) {
    let (upper, lower) = (FormationId(0), FormationId(1));
    let mut rng = Rng(5);
    let mut out = Vec::new();
    let site = |p: DVec3, f, rule, line| Site {
        position: SHIFT + p,
        formation: f,
        rule,
        observation: Provenance::line("synthetic.csv", line),
        side: None,
    };
    for i in 0..10 {
        for j in 0..10 {
            for k in 0..20 {
                let mut p = DVec3::new(
                    100.0 * i as f64 + 50.0,
                    100.0 * j as f64 + 50.0,
                    -25.0 - 50.0 * k as f64,
                );
                p += DVec3::new(rng.next(), rng.next(), rng.next()) * 10.0 - 5.0;
                if (p.z - CONTACT).abs() < 60.0 {
                    continue;
                }
                let f = if p.z > CONTACT { upper } else { lower };
                out.push(site(p, f, Rule::Point, 1));
            }
        }
    }
    let mut groups = Vec::new();
    for g in 0..4 {
        let (x, y) = (
            250.0 + 500.0 * (g % 2) as f64,
            250.0 + 500.0 * (g / 2) as f64,
        );
        let first = out.len();
        for (dz, f) in [(20.0, upper), (-20.0, lower)] {
            out.push(site(
                DVec3::new(x, y, CONTACT + dz),
                f,
                Rule::Oriented,
                10 + g,
            ));
        }
        groups.push(Group {
            name: format!("pair {g}"),
            sites: vec![first, first + 1],
            sigma: 30.0,
            depth: CONTACT + SHIFT.z,
        });
    }
    (
        out,
        ModelSpace {
            groups,
            densities: vec![],
        },
    )
}

fn stations() -> Vec<DVec3> {
    (0..144)
        .map(|k| {
            SHIFT
                + DVec3::new(
                    40.0 + 84.0 * (k % 12) as f64,
                    40.0 + 84.0 * (k / 12) as f64,
                    5.0,
                )
        })
        .collect()
}

fn gz_of(sites: &[Site], t: &FormationTable, st: &[DVec3]) -> Vec<f64> {
    let r = reconstruct(sites, t, &bounds(), &Config::default()).unwrap();
    ModelGravity::new(r.model(), t, 2670.0, st).unwrap().gz()
}

/// The observed anomaly: the truth's gravity plus seeded Gaussian noise.
fn observed(sites: &[Site], space: &ModelSpace, t: &FormationTable) -> Observed {
    let mut truth = sites.to_vec();
    for &i in &space.groups[TRUE_GROUP].sites {
        truth[i].position.z += TRUE_OFFSET;
    }
    let st = stations();
    let mut draws = terrane::ensemble::Draws::new(99, 0);
    let gz = gz_of(&truth, t, &st)
        .into_iter()
        .map(|g| g + NOISE * draws.normal())
        .collect();
    Observed { stations: st, gz }
}

fn settings() -> Settings {
    Settings {
        sigma: NOISE,
        iterations: 1000,
        burn_in: 300,
        thin: 5,
        chains: 2,
        seed: 7,
        ..Settings::default()
    }
}

#[test]
fn chains_recover_the_moved_contact() {
    let t = table();
    let (sites, space) = sites();
    let obs = observed(&sites, &space, &t);
    let p = Problem {
        sites: &sites,
        formations: &t,
        bounds: bounds(),
        config: Config::default(),
        space: &space,
        observed: &obs,
        grid: None,
        settings: settings(),
    };
    let inv = run(&p, &|_, _| {}).unwrap();
    let n = obs.gz.len() as f64;
    for c in &inv.chains {
        // The start misfits the data by far more than the noise; the MAP
        // model fits them to the noise level (χ²/N ≈ 1).
        assert!(c.start.chi2 / n > 20.0, "start χ²/N {}", c.start.chi2 / n);
        assert!(c.map.fit.chi2 / n < 2.0, "MAP χ²/N {}", c.map.fit.chi2 / n);
        assert!(
            c.acceptance > 0.05 && c.acceptance < 0.8,
            "acceptance {}",
            c.acceptance
        );
    }
    let (mean, sd) = inv.posterior(TRUE_GROUP);
    assert!(
        (mean - TRUE_OFFSET).abs() <= 2.0 * sd,
        "posterior {mean} ± {sd} vs truth {TRUE_OFFSET}"
    );
    // The data constrain it: the posterior is much narrower than the prior.
    assert!(sd < 0.5 * space.groups[TRUE_GROUP].sigma, "sd {sd}");
    // The unmoved contacts stay near their place.
    for k in (0..4).filter(|&k| k != TRUE_GROUP) {
        let (m, s) = inv.posterior(k);
        assert!(m.abs() <= 2.0 * s + 10.0, "group {k}: {m} ± {s}");
    }
    assert!(inv.rhat_misfit.is_some());
    let summary = inv.summary(&space);
    assert!(summary.contains("pair 2: offset"), "{summary}");
    eprintln!("{summary}");
}

#[test]
fn the_incremental_chain_equals_a_rebuild() {
    let t = table();
    let (sites, space) = sites();
    let obs = observed(&sites, &space, &t);
    let p = Problem {
        sites: &sites,
        formations: &t,
        bounds: bounds(),
        config: Config::default(),
        space: &space,
        observed: &obs,
        grid: None,
        settings: settings(),
    };
    let mut chain = Chain::new(&p).unwrap();
    let mut draws = terrane::ensemble::Draws::new(3, 0);
    let (mut accepted, mut rejected) = (0, 0);
    for k in 0..120 {
        // Large steps: many rejections, each undone by a move back.
        let s = chain
            .step(&p, &mut draws, if k % 2 == 0 { 0.9 } else { 0.2 })
            .unwrap();
        if s.accepted {
            accepted += 1;
        } else {
            rejected += 1;
        }
        if k % 40 == 39 {
            let now = chain.reconstruction().sites().to_vec();
            // The sites are where the offsets say.
            for (g, grp) in space.groups.iter().enumerate() {
                for &i in &grp.sites {
                    let want = sites[i].position.z + chain.theta[g];
                    assert!((now[i].position.z - want).abs() < 1e-9);
                }
            }
            let want = gz_of(&now, &t, &obs.stations);
            for (a, w) in chain.fit.gz.iter().zip(&want) {
                assert!((a - w).abs() <= 1e-9 * w.abs().max(1e-3), "{a} vs {w}");
            }
            let rebuilt = reconstruct(&now, &t, &bounds(), &Config::default()).unwrap();
            chain.reconstruction().model().validate().unwrap();
            let vol = |m: &terrane::topology::Model, f| -> f64 {
                m.regions_of_formation(f)
                    .iter()
                    .map(|&r| m.region_volume(r).unwrap())
                    .sum()
            };
            for f in [FormationId(0), FormationId(1)] {
                let (a, b) = (
                    vol(chain.reconstruction().model(), f),
                    vol(rebuilt.model(), f),
                );
                assert!((a - b).abs() <= 1e-9 * b, "{a} vs {b}");
            }
        }
    }
    assert!(
        accepted > 0 && rejected > 0,
        "{accepted} accepted, {rejected} rejected"
    );
}
