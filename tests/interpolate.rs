//! Interpolated contact sites (issue 16) measured against the demo's exact
//! analytic geology, not against the data they were made from.
//!
//! The raw Voronoi model of a site set locates a point in the cell of its
//! nearest site, so `Reconstruction::locate_many` is the model's exact
//! point location; `Geology::formation_at` is the truth.

use glam::{DVec2, DVec3};
use terrane::data::{GeoData, Support};
use terrane::demo::cadomian::{self, Geology};
use terrane::discretize::{discretize, Config, Rule};
use terrane::reconstruct::{self, reconstruct, Reconstruction};

const RES: f64 = 2_000.0;

fn model(data: &GeoData, cfg: &Config) -> (Reconstruction, usize) {
    let d = discretize(data, cfg).unwrap();
    let generated = d
        .sites
        .iter()
        .filter(|s| s.rule == Rule::Interpolated)
        .count();
    let r = reconstruct(
        &d.sites,
        &d.formations,
        &cadomian::extent().bounds,
        &reconstruct::Config::default(),
    )
    .unwrap();
    r.model().validate().unwrap();
    (r, generated)
}

fn config(interpolate: bool) -> Config {
    let mut c = cadomian::config(RES);
    c.interpolation.enabled = interpolate;
    c
}

/// Fraction of `points` (rock only, by the truth) whose model formation
/// is not the true one.
fn misclassified(r: &Reconstruction, g: &Geology, points: &[DVec3]) -> f64 {
    let found = r.locate_many(points);
    let (mut bad, mut n) = (0usize, 0usize);
    for (p, l) in points.iter().zip(&found) {
        let truth = g.formation_at(r.formations(), *p);
        if truth == r.formations().exterior() {
            continue;
        }
        n += 1;
        if l.map(|l| l.formation) != truth {
            bad += 1;
        }
    }
    bad as f64 / n as f64
}

fn sections(data: &GeoData) -> Vec<(DVec2, DVec2)> {
    let mut out = Vec::new();
    for t in &data.traces {
        if let Support::Section { start, end } = t.support {
            if !out.contains(&(start, end)) {
                out.push((start, end));
            }
        }
    }
    out
}

fn section_points(s: DVec2, e: DVec2) -> Vec<DVec3> {
    let b = cadomian::extent().bounds;
    let mut q = Vec::new();
    for i in 0..200 {
        for j in 0..70 {
            let p = s + (e - s) * (i as f64 + 0.5) / 200.0;
            let z = b.min.z + (b.max.z - b.min.z) * (j as f64 + 0.5) / 70.0;
            q.push(p.extend(z));
        }
    }
    q
}

#[test]
fn a_held_out_section_is_predicted_three_times_better_than_by_the_2001_method() {
    // The goal: leave one section out, rebuild, and score the held
    // out section against the truth; the interpolated model must make at
    // most a third of the raw Voronoi model's errors there.
    let data = cadomian::data(RES);
    let g = Geology::new(RES);
    let all = sections(&data);
    assert_eq!(all.len(), 9);
    let (mut raw, mut interp) = (0.0, 0.0);
    for &k in &[1usize, 4, 7] {
        let (s, e) = all[k];
        let mut held = data.clone();
        held.traces
            .retain(|t| t.support != Support::Section { start: s, end: e });
        let pts = section_points(s, e);
        let (r0, n0) = model(&held, &config(false));
        let (r1, n1) = model(&held, &config(true));
        assert_eq!(n0, 0);
        assert!(n1 > 100, "{n1} interpolated sites");
        let (m0, m1) = (misclassified(&r0, &g, &pts), misclassified(&r1, &g, &pts));
        eprintln!("section {k}: misclassified raw {m0:.4}, interpolated {m1:.4}");
        raw += m0;
        interp += m1;
    }
    assert!(
        interp <= raw / 3.0,
        "held-out sections: interpolated {interp:.4} vs raw {raw:.4} (sum of three)"
    );
}

#[test]
fn the_interpolated_model_misclassifies_less_of_the_volume() {
    let data = cadomian::data(RES);
    let g = Geology::new(RES);
    let b = cadomian::extent().bounds;
    let n = [80usize, 48, 28];
    let mut pts = Vec::with_capacity(n[0] * n[1] * n[2]);
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                let f = DVec3::new(
                    (i as f64 + 0.37) / n[0] as f64,
                    (j as f64 + 0.61) / n[1] as f64,
                    (k as f64 + 0.53) / n[2] as f64,
                );
                pts.push(b.min + f * b.size());
            }
        }
    }
    let (r0, _) = model(&data, &config(false));
    let (r1, _) = model(&data, &config(true));
    let (m0, m1) = (misclassified(&r0, &g, &pts), misclassified(&r1, &g, &pts));
    eprintln!("misclassified volume: raw {m0:.4}, interpolated {m1:.4}");
    assert!(m1 <= 0.8 * m0, "raw {m0:.4}, interpolated {m1:.4}");
}

/// FNV-1a over every site's coordinates (bits), formation and rule.
fn digest(sites: &[terrane::discretize::Site]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |b: &[u8]| {
        for &x in b {
            h ^= u64::from(x);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for s in sites {
        for c in s.position.to_array() {
            eat(&c.to_bits().to_le_bytes());
        }
        eat(&s.formation.0.to_le_bytes());
        eat(s.rule.name().as_bytes());
    }
    h
}

#[test]
fn interpolate_false_is_the_2001_method_exactly() {
    // The digest of the 1000 m demo's sites as the discretisation wrote
    // them into `model.json` before the interpolation rule existed (commit
    // 9e8572b, `terrane demo`; digest computed from that file): switching
    // the rule off must give those sites bit for bit.
    let res = cadomian::DEFAULT_RESOLUTION;
    let data = cadomian::data(res);
    let mut cfg = cadomian::config(res);
    cfg.interpolation.enabled = false;
    let d = discretize(&data, &cfg).unwrap();
    assert_eq!(d.sites.len(), 10_672);
    assert_eq!(digest(&d.sites), OLD_DIGEST, "{:#x}", digest(&d.sites));
    assert!(d.interpolation.horizons.is_empty());
}

const OLD_DIGEST: u64 = 0x8b45_775b_3eae_31b4;

#[test]
fn the_project_file_switches_the_rule() {
    let dir = std::env::temp_dir().join(format!("terrane-interp-{}", std::process::id()));
    let toml = cadomian::write_project(&dir, cadomian::SMALL_RESOLUTION).unwrap();
    let text = std::fs::read_to_string(&toml).unwrap();
    let off = text.replace("[discretize]", "[discretize]\ninterpolate = false");
    assert_ne!(off, text, "the demo project has a [discretize] table");
    std::fs::write(&toml, &off).unwrap();
    let p = terrane::io::read_project(&toml).unwrap();
    assert_eq!(p.discretize.interpolate, Some(false));
    assert!(!Config::from_options(&p.discretize).interpolation.enabled);
    let bad = text.replace("[discretize]", "[discretize]\ninterpolation_nodes = 3");
    std::fs::write(&toml, &bad).unwrap();
    let e = terrane::io::read_project(&toml).unwrap_err().to_string();
    assert!(e.contains("interpolation_nodes"), "{e}");
    assert!(e.contains("project.toml"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn map_contacts_no_longer_poke_needles_into_the_air() {
    // The sites of a map contact pair lie on the topography; without a cap
    // their cells reach far into the air (the needles of the 2001 method).
    // Measured 1.5 δ above each map pair's midpoint, where the truth is air.
    let data = cadomian::data(RES);
    let g = Geology::new(RES);
    let map_traces: Vec<_> = data
        .traces
        .iter()
        .filter(|t| t.support == Support::Map)
        .map(|t| t.provenance.clone())
        .collect();
    let mut rock_above = [0usize; 2];
    let mut tested = 0;
    for (slot, interpolate) in [(0, false), (1, true)] {
        let d = discretize(&data, &config(interpolate)).unwrap();
        let r = reconstruct(
            &d.sites,
            &d.formations,
            &cadomian::extent().bounds,
            &reconstruct::Config::default(),
        )
        .unwrap();
        let ext = d.formations.exterior();
        let mut probes = Vec::new();
        for &[a, b] in &d.report.pairs {
            let (sa, sb) = (&d.sites[a], &d.sites[b]);
            let rock = |f| Some(f) != ext && d.formations.get(f).is_some();
            if !map_traces.contains(&sa.observation) || !rock(sa.formation) || !rock(sb.formation) {
                continue;
            }
            let delta = 0.5 * (sa.position - sb.position).length();
            let p = 0.5 * (sa.position + sb.position) + DVec3::Z * (1.5 * delta);
            if g.formation_at(&d.formations, p) == ext {
                probes.push(p);
            }
        }
        assert!(probes.len() > 50, "{} probes", probes.len());
        tested = probes.len();
        rock_above[slot] = r
            .locate_many(&probes)
            .iter()
            .filter(|l| l.map(|l| Some(l.formation)) != Some(ext))
            .count();
    }
    eprintln!("rock 1.5 δ above map pairs: raw {rock_above:?} of {tested}");
    assert!(rock_above[0] > tested / 2, "{rock_above:?} of {tested}");
    assert_eq!(rock_above[1], 0, "{rock_above:?} of {tested}");
}

#[test]
fn leaving_each_section_of_the_1000_m_demo_out_the_interpolation_makes_a_third_of_the_errors() {
    // The goal, as `terrane demo --truth` measures it: each of the
    // nine sections held out in turn, the model rebuilt from the rest and
    // scored on the held-out section's exact geology. The interpolated
    // sites must reach a third of the 2001 method's misclassified fraction
    // and of its median distance to the true contacts.
    use terrane::demo::pipeline::{build_model, Options, Remeshing};
    use terrane::demo::truth::{leave_one_section_out, TruthOptions};
    let res = 1_000.0;
    let opts = Options {
        resolution: res,
        smooth: None,
        remesh: Remeshing::Off,
        ..Options::default()
    };
    let held_out = |interpolate: bool| {
        let mut cfg = cadomian::config(res);
        cfg.interpolation.enabled = interpolate;
        let build = |d: &GeoData| build_model(d, &cfg, &opts);
        leave_one_section_out(res, &TruthOptions::default(), &build).unwrap()
    };
    let (raw, new) = (held_out(false), held_out(true));
    let (mr, mn) = (raw.mean_misclassified(), new.mean_misclassified());
    let (dr, dn) = (raw.mean_median().unwrap(), new.mean_median().unwrap());
    eprintln!("held out: misclassified {mn:.4} vs raw {mr:.4}; median contact distance {dn:.1} m vs raw {dr:.1} m");
    assert!(mn <= mr / 3.0, "misclassified {mn} vs raw {mr}");
    assert!(dn <= dr / 3.0, "median {dn} m vs raw {dr} m");
}
