//! Ensembles against answers known in closed form: a flat contact seen by
//! one vertical drill hole with a depth uncertainty (the probability
//! profile across it is the normal CDF, or the uniform ramp), each
//! realisation's labels and gravity against its drawn contact (the
//! Nagy–Plouff prism), and outputs independent of the thread count.

#[path = "support/cli.rs"]
mod cli;
#[path = "support/prism.rs"]
mod prism;
#[path = "support/vtk.rs"]
mod vtk;

use std::path::{Path, PathBuf};

use glam::DVec3;
use terrane::ensemble::{
    perturb, realise, run, Draws, EnsembleConfig, ErrorShape, Perturbation, Summary,
};
use terrane::gravity::{DEFAULT_REFERENCE_DENSITY, MGAL};
use terrane::grid::GridSpec;
use terrane::{BuildOptions, Project};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// The flat-contact project: collar at z = 99, contact 49 m down the
/// hole (z = 50) with a depth uncertainty of 5 m, box [0, 100]³.
fn flat() -> Project {
    Project::open(&fixture("ensemble/project.toml")).unwrap()
}

const CONTACT: f64 = 50.0;
const SIGMA: f64 = 5.0;

fn config(p: &Project, n: u64, shape: ErrorShape, stations: Vec<DVec3>) -> EnsembleConfig {
    EnsembleConfig {
        realisations: n,
        seed: 2026,
        perturbation: Perturbation {
            shape,
            ..Perturbation::default()
        },
        // One column of 1 m cells through the hole.
        grid: GridSpec::regular(&p.bounds().unwrap(), [1, 1, 100]).unwrap(),
        stations,
        station_grid: None,
        reference_density: DEFAULT_REFERENCE_DENSITY,
        build: BuildOptions::default(),
    }
}

/// Standard normal CDF (Abramowitz & Stegun 7.1.26 for erf is too coarse
/// for a 1e-3 check; this is the complementary error function by its
/// continued fraction / series, accurate to ~1e-12).
fn phi(x: f64) -> f64 {
    0.5 * erfc(-x / std::f64::consts::SQRT_2)
}

fn erfc(x: f64) -> f64 {
    if x < 0.0 {
        return 2.0 - erfc(-x);
    }
    if x < 2.0 {
        // erf by its Taylor series.
        let mut term = x;
        let mut sum = x;
        for n in 1..60 {
            term *= -x * x / n as f64;
            sum += term / (2 * n + 1) as f64;
        }
        1.0 - 2.0 / std::f64::consts::PI.sqrt() * sum
    } else {
        // Continued fraction (Lentz), converges fast for x ≥ 2.
        let mut f = x;
        let mut c = x;
        let mut d = 0.0;
        for n in 1..200 {
            let a = n as f64 / 2.0;
            d = 1.0 / (x + a * d);
            c = x + a / c;
            f *= c * d;
        }
        (-x * x).exp() / (f * std::f64::consts::PI.sqrt())
    }
}

/// The contact elevation and the Lower unit's density of realisation `k`,
/// from the drawn data alone.
fn drawn(p: &Project, cfg: &EnsembleConfig, k: u64) -> (f64, f64) {
    let d = perturb(p.data(), &cfg.perturbation, &mut Draws::new(cfg.seed, k));
    let hole = &d.drill_holes[0];
    let lower = d.formations.id("Lower").unwrap();
    (
        hole.collar.z - hole.intervals[0].to,
        d.formations.get(lower).unwrap().density.unwrap(),
    )
}

/// Kolmogorov–Smirnov distance between the profile of `p_upper` at the
/// cell centres and a CDF.
fn ks(p_upper: &[f32], z: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    p_upper
        .iter()
        .zip(z)
        .map(|(p, z)| (*p as f64 - cdf(*z)).abs())
        .fold(0.0, f64::max)
}

/// Mean and standard deviation of the contact elevation read off a
/// probability profile (`p` at the centres rises from 0 below to 1
/// above): the probability gained between two centres is the chance the
/// contact lies between them, put at their mid point.
fn moments(p_upper: &[f32], z: &[f64]) -> (f64, f64) {
    let (mut m1, mut m2) = (0.0, 0.0);
    for k in 0..z.len() - 1 {
        let dp = (p_upper[k + 1] - p_upper[k]) as f64;
        let zm = 0.5 * (z[k] + z[k + 1]);
        m1 += dp * zm;
        m2 += dp * zm * zm;
    }
    (m1, (m2 - m1 * m1).max(0.0).sqrt())
}

#[test]
fn probability_across_a_flat_contact_is_the_normal_cdf() {
    let p = flat();
    let n = 400;
    let cfg = config(&p, n, ErrorShape::Gaussian, vec![]);
    let e = run(&p, &cfg, &|_| {}).unwrap();
    let s = &e.summary;
    assert_eq!(s.realisations(), n);
    let z = cfg.grid.centres(2);
    let upper = s.probability(0);
    // Kolmogorov–Smirnov at the 0.1% level: 1.95/√N.
    let d = ks(&upper, &z, |z| phi((z - CONTACT) / SIGMA));
    assert!(d < 1.95 / (n as f64).sqrt(), "KS distance {d}");
    // Moments of the drawn depth: the mean within 4 standard errors
    // (σ/√N = 0.25 m), the spread within 3.5 (σ/√(2N) = 0.18 m).
    let (mean, sd) = moments(&upper, &z);
    eprintln!(
        "normal: KS {d:.4} (bound {:.4}), mean {mean:.3} m, sd {sd:.3} m",
        1.95 / (n as f64).sqrt()
    );
    assert!((mean - CONTACT).abs() < 1.0, "mean {mean}");
    assert!((sd - SIGMA).abs() < 0.62, "sd {sd}");
    // Far from the contact every realisation agrees: one formation,
    // no entropy (a 5σ excursion in 400 draws has odds 2e-4).
    let h = s.entropy();
    let card = s.cardinality();
    for (k, zk) in z.iter().enumerate() {
        if (zk - CONTACT).abs() > 5.0 * SIGMA {
            assert_eq!(card[k], 1, "z {zk}");
            assert_eq!(h[k], 0.0);
            assert_eq!(s.mode()[k], if *zk > CONTACT { 0 } else { 1 });
        } else {
            // The entropy of two outcomes is H(p) of the profile.
            let q = upper[k] as f64;
            let want = if q <= 0.0 || q >= 1.0 {
                0.0
            } else {
                -(q * q.log2() + (1.0 - q) * (1.0 - q).log2())
            };
            assert!((h[k] as f64 - want).abs() < 1e-5, "z {zk}");
        }
    }
    assert!(s.probability_none().iter().all(|&x| x == 0.0));
}

#[test]
fn uniform_errors_give_the_uniform_ramp() {
    let p = flat();
    let n = 400;
    let cfg = config(&p, n, ErrorShape::Uniform, vec![]);
    let e = run(&p, &cfg, &|_| {}).unwrap();
    let z = cfg.grid.centres(2);
    let upper = e.summary.probability(0);
    let ramp = |z: f64| ((z - (CONTACT - SIGMA)) / (2.0 * SIGMA)).clamp(0.0, 1.0);
    let d = ks(&upper, &z, ramp);
    eprintln!("uniform: KS {d:.4}");
    assert!(d < 1.95 / (n as f64).sqrt(), "KS distance {d}");
    // A draw never leaves [x − e, x + e]: certainty outside, exactly.
    for (k, zk) in z.iter().enumerate() {
        if *zk < CONTACT - SIGMA {
            assert_eq!(upper[k], 0.0, "z {zk}");
        }
        if *zk > CONTACT + SIGMA {
            assert_eq!(upper[k], 1.0, "z {zk}");
        }
    }
}

#[test]
fn each_realisation_is_the_model_of_its_drawn_data() {
    let p = flat();
    let stations = vec![
        DVec3::new(50.0, 50.0, 150.0),
        DVec3::new(-40.0, 20.0, 120.0),
        DVec3::new(130.0, 170.0, 300.0),
    ];
    let cfg = config(&p, 12, ErrorShape::Gaussian, stations.clone());
    let z = cfg.grid.centres(2);
    let upper_rho = 2400.0;
    let mut lower_rhos = Vec::new();
    for k in 0..cfg.realisations {
        let (zc, rho_lower) = drawn(&p, &cfg, k);
        lower_rhos.push(rho_lower);
        let r = realise(&p, &cfg, k).unwrap();
        for (c, zk) in z.iter().enumerate() {
            if (zk - zc).abs() < 1e-6 {
                continue;
            }
            let want = if *zk > zc { 0 } else { 1 };
            assert_eq!(
                r.formation[c], want,
                "realisation {k}, z {zk}, contact {zc}"
            );
        }
        // Two prisms of the box split at the drawn contact, with the
        // drawn density of the lower unit (closed form, Nagy/Plouff).
        let gz = r.gz.unwrap();
        for (s, got) in stations.iter().zip(&gz) {
            let up = prism::prism_g(
                DVec3::new(0.0, 0.0, zc),
                DVec3::splat(100.0),
                *s,
                upper_rho - DEFAULT_REFERENCE_DENSITY,
            );
            let lo = prism::prism_g(
                DVec3::ZERO,
                DVec3::new(100.0, 100.0, zc),
                *s,
                rho_lower - DEFAULT_REFERENCE_DENSITY,
            );
            let want = -(up + lo).z / MGAL;
            assert!(
                (got - want).abs() < 1e-9 * want.abs().max(1e-3),
                "realisation {k}: {got} vs {want}"
            );
        }
    }
    // The densities were drawn (density_sd = 50): not all equal.
    assert!(lower_rhos.iter().any(|r| (r - lower_rhos[0]).abs() > 1.0));
}

#[test]
fn summaries_do_not_depend_on_the_thread_count() {
    let in_pool = |threads: usize, p: &Project, cfg: &EnsembleConfig| -> Summary {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run(p, cfg, &|_| {}).unwrap().summary)
    };
    // The flat contact (observed sites only), and the example project,
    // whose interpolated sites come from a sparse solve (sequential for
    // this reason: a parallel one sums by the thread count).
    let flat = flat();
    let cfg = config(
        &flat,
        24,
        ErrorShape::Gaussian,
        vec![DVec3::new(20.0, 30.0, 140.0)],
    );
    let example = Project::open(&fixture("project.toml")).unwrap();
    let b = example.bounds().unwrap();
    let cfg2 = EnsembleConfig {
        realisations: 3,
        grid: GridSpec::regular(&b, [10, 8, 6]).unwrap(),
        stations: vec![
            b.max + DVec3::new(-300.0, -200.0, 100.0),
            b.min.with_z(b.max.z + 50.0),
        ],
        ..cfg.clone()
    };
    for (p, cfg) in [(&flat, &cfg), (&example, &cfg2)] {
        let one = in_pool(1, p, cfg);
        let two = in_pool(2, p, cfg);
        assert_eq!(one, two, "{}", p.name());
        assert_eq!(one.gravity_stats(), two.gravity_stats());
    }
}

#[test]
fn command_writes_every_output_and_threads_change_no_byte() {
    let project = fixture("ensemble/project.toml");
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = cli::scratch("ensemble", &format!("flat-{threads}"));
        let o = cli::terrane(&[
            "--threads",
            threads,
            "ensemble",
            project.to_str().unwrap(),
            "-n",
            "40",
            "--seed",
            "7",
            "--cells",
            "4,4,50",
            "--stations",
            "grid:3,3,150",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("40 realisations (seed 7)"), "{text}");
        assert!(text.contains("most uncertain formation"), "{text}");
        assert!(text.contains("time per realisation"), "{text}");
        outs.push(out);
    }
    let (a, b) = (cli::dir_files(&outs[0]), cli::dir_files(&outs[1]));
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    for want in [
        "probability.vti",
        "probability.vo",
        "probability_entropy@@",
        "probability.legend.csv",
        "gravity.csv",
        "gravity_realisations.csv",
        "gz_mean.png",
        "gz_sd.png",
        "entropy_map.png",
        "entropy_section.png",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    assert_eq!(a, b, "outputs differ between 1 and 2 threads");

    // The VTI read back by an independent XML parser: the probabilities
    // of every cell sum to one, the entropy is that of the probabilities.
    let (els, appended) = vtk::parse_vtk(&outs[0].join("probability.vti"));
    let get = |name: &str| vtk::f32s(vtk::block(&els, &appended, name).0);
    let (pu, pl, pn, h) = (
        get("p_Upper"),
        get("p_Lower"),
        get("p_none"),
        get("entropy"),
    );
    assert_eq!(pu.len(), 4 * 4 * 50);
    for c in 0..pu.len() {
        assert!((pu[c] + pl[c] + pn[c] - 1.0).abs() < 1e-6);
        let q = pu[c] as f64;
        let want = if q == 0.0 || q == 1.0 {
            0.0
        } else {
            -(q * q.log2() + (1.0 - q) * (1.0 - q).log2())
        };
        assert!((h[c] as f64 - want).abs() < 1e-5);
    }
    // A column's cells all see the same flat contact.
    assert!(pu
        .chunks(16)
        .all(|layer| layer.iter().all(|&x| x == layer[0])));
    let csv = std::fs::read_to_string(outs[0].join("gravity.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("x,y,z,gz_mean,gz_sd"));
    assert_eq!(csv.lines().count(), 1 + 9);
    let rows = std::fs::read_to_string(outs[0].join("gravity_realisations.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 40 * 9);
    for out in &outs {
        std::fs::remove_dir_all(out).unwrap();
    }
}

#[test]
fn command_on_the_example_project() {
    let out = cli::scratch("ensemble", "example");
    let o = cli::terrane(&[
        "ensemble",
        fixture("project.toml").to_str().unwrap(),
        "-n",
        "3",
        "--cells",
        "12,10,6",
        "--stations",
        "grid:5,4",
        "--format",
        "vti",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (els, appended) = vtk::parse_vtk(&out.join("probability.vti"));
    let names = [
        "p_Air",
        "p_Cover",
        "p_Sandstone",
        "p_Shale",
        "p_Granite",
        "p_none",
    ];
    let ps: Vec<Vec<f32>> = names
        .iter()
        .map(|n| vtk::f32s(vtk::block(&els, &appended, n).0))
        .collect();
    for c in 0..12 * 10 * 6 {
        let s: f32 = ps.iter().map(|p| p[c]).sum();
        assert!((s - 1.0).abs() < 1e-6, "cell {c}: {s}");
        // Three realisations: every probability is a multiple of 1/3.
        for p in &ps {
            assert!(((p[c] * 3.0).round() - p[c] * 3.0).abs() < 1e-5);
        }
    }
    let card = vtk::i32s(vtk::block(&els, &appended, "cardinality").0);
    assert!(card.iter().all(|&c| (1..=3).contains(&c)));
    assert!(out.join("gz_sd.png").exists());
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn command_on_the_demo_project() {
    // The demo's data as a project (coarse), as a user would write it.
    let dir = cli::scratch("ensemble", "demo-project");
    let o = cli::terrane(&[
        "demo",
        "--write-project",
        dir.to_str().unwrap(),
        "--resolution",
        "4000",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = cli::scratch("ensemble", "demo");
    let o = cli::terrane(&[
        "ensemble",
        dir.join("project.toml").to_str().unwrap(),
        "-n",
        "4",
        "--cells",
        "20,16,10",
        "--stations",
        "grid:6,5",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (els, appended) = vtk::parse_vtk(&out.join("probability.vti"));
    let h = vtk::f32s(vtk::block(&els, &appended, "entropy").0);
    let card = vtk::i32s(vtk::block(&els, &appended, "cardinality").0);
    // The deep contacts of the demo's sections are uncertain (400 m):
    // some cells see more than one formation, none more than four draws.
    assert!(card.iter().any(|&c| c > 1));
    assert!(card.iter().all(|&c| (1..=4).contains(&c)));
    // Four realisations: at most log2(4) = 2 bits.
    assert!(h.iter().all(|&x| (0.0..=2.0 + 1e-6).contains(&x)));
    let rows = std::fs::read_to_string(out.join("gravity_realisations.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 4 * 30);
    assert!(out.join("probability.vo").exists() && out.join("entropy_section.png").exists());
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_requests_are_refused_with_one_line_and_no_output() {
    let project = fixture("ensemble/project.toml");
    let p = project.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["-n", "0", "--cells", "2,2,2"],
            "at least one realisation",
        ),
        (vec!["--cells", "2,2"], "NX,NY,NZ"),
        (
            vec!["--cells", "2,2,2", "--format", "tiff"],
            "--format tiff",
        ),
        (vec!["--cells", "2,2,2", "--shape", "cauchy"], "cauchy"),
        (vec!["--cells", "2,2,2", "--kappa", "-1"], "--kappa"),
        (vec![], "--cells"),
        (vec!["--cells", "2000,2000,2000"], "cells"),
    ];
    for (extra, want) in cases {
        let out = cli::scratch("ensemble", "refused");
        let mut args = vec!["ensemble", p];
        args.extend(extra.iter().copied());
        args.extend(["-o", out.to_str().unwrap()]);
        let o = cli::terrane(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {err}");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none());
    }
    if !cfg!(feature = "mpi") {
        let o = cli::terrane(&["ensemble", p, "--cells", "2,2,2", "--mpi"]);
        assert_eq!(o.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&o.stderr).contains("mpi"));
    }
    // A project that does not exist names the file.
    let o = cli::terrane(&["ensemble", "nowhere.toml", "--cells", "2,2,2"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nowhere.toml"));
}
