//! The anisotropic metric (`[discretize] anisotropy`, issue 16 item 2)
//! against independent answers: the closed-form bisector plane of two
//! sites, brute-force nearest-site classification under the metric, the
//! other Delaunay back end, and the command on a project.

#[path = "support/cli.rs"]
mod cli;
use cli::terrane;

use glam::DVec3;
use std::path::{Path, PathBuf};
use terrane::data::{Formation, FormationId, FormationTable, Provenance};
use terrane::delaunay::Backend;
use terrane::discretize::{Rule, Site};
use terrane::geom::{Aabb, Anisotropy, Metric};
use terrane::query::ColumnLocator;
use terrane::reconstruct::{reconstruct, Config, Reconstruction};
use terrane::topology::{FaceKind, RegionId};

const SHIFT: DVec3 = DVec3::new(351_000.0, 5_400_000.0, -1200.0);

fn bounds() -> Aabb {
    Aabb {
        min: SHIFT + DVec3::new(-1000.0, -1000.0, -250.0),
        max: SHIFT + DVec3::new(1000.0, 1000.0, 250.0),
    }
}

fn table() -> (FormationTable, Vec<FormationId>) {
    let mut t = FormationTable::new();
    let ids = ["A", "B", "C"]
        .iter()
        .map(|n| t.insert(Formation::new(*n)).unwrap())
        .collect();
    (t, ids)
}

fn site(p: DVec3, f: FormationId) -> Site {
    Site {
        position: p,
        formation: f,
        rule: Rule::Point,
        observation: Provenance::line("s.csv", 1),
        side: None,
    }
}

fn metric(azimuth: f64, dip: f64, ratio: [f64; 3]) -> Metric {
    Metric::from_anisotropy(&Anisotropy {
        azimuth,
        dip,
        ratio,
    })
    .unwrap()
}

fn build(sites: &[Site], t: &FormationTable, metric: Metric, backend: Backend) -> Reconstruction {
    let r = reconstruct(sites, t, &bounds(), &Config { backend, metric }).unwrap();
    r.model().validate().unwrap();
    r
}

/// Seeded uniform numbers in [0, 1).
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn point(&mut self, b: &Aabb) -> DVec3 {
        b.min + b.size() * DVec3::new(self.unit(), self.unit(), self.unit())
    }
}

/// 400 sites of three formations: wavy layers with a few odd picks.
fn sites(ids: &[FormationId]) -> Vec<Site> {
    let b = bounds();
    let mut rng = Rng(7);
    (0..400)
        .map(|i| {
            let p = rng.point(&b);
            let l = p - SHIFT;
            let h = l.z + 60.0 * (l.x / 400.0).sin();
            let f = if i % 17 == 0 {
                ids[i % 3]
            } else if h > 80.0 {
                ids[0]
            } else if h > -60.0 {
                ids[1]
            } else {
                ids[2]
            };
            site(p, f)
        })
        .collect()
}

/// The formation of the nearest site under `m`, and the margin to the
/// nearest site of another formation (0: a tie).
fn nearest(sites: &[Site], m: Metric, p: DVec3) -> (FormationId, f64) {
    let mut d: Vec<(f64, FormationId)> = sites
        .iter()
        .map(|s| (m.distance(p, s.position), s.formation))
        .collect();
    d.sort_by(|a, b| a.0.total_cmp(&b.0));
    let other = d
        .iter()
        .find(|x| x.1 != d[0].1)
        .map_or(f64::INFINITY, |x| x.0);
    (d[0].1, other - d[0].0)
}

/// A contact between two sites is the metric bisector plane, in closed
/// form: sites at (−300, 0, −50) and (300, 0, 50) about the box centre
/// under ranges 4 : 4 : 1 (z counts four times) meet on 600x + 1600z = 0,
/// i.e. z = −0.375 x (the Euclidean bisector is z = −6 x), and the
/// contact's area is that plane's inside the box.
#[test]
fn two_sites_meet_on_the_metric_bisector_plane() {
    let (t, ids) = table();
    let s = [
        site(SHIFT + DVec3::new(-300.0, 0.0, -50.0), ids[0]),
        site(SHIFT + DVec3::new(300.0, 0.0, 50.0), ids[1]),
    ];
    let m = metric(0.0, 0.0, [4.0, 4.0, 1.0]);
    assert_eq!(m.scale, DVec3::new(1.0, 1.0, 4.0));
    for backend in Backend::all() {
        let r = build(&s, &t, m, backend);
        let model = &r.model();
        let mut area = 0.0;
        for f in model.topology().faces() {
            if *model.attributes().face_kind.get(f) != FaceKind::Contact {
                continue;
            }
            area += model.face_area(f).unwrap();
            for v in model.topology().face_vertices(f) {
                let p = model.world_position(v).unwrap() - SHIFT;
                assert!(
                    (p.z + 0.375 * p.x).abs() < 1e-9 * 2000.0,
                    "{}: vertex {p} off the plane z = -0.375 x",
                    backend.name()
                );
            }
        }
        // |x| ≤ 250 / 0.375 inside the box, every y, tilted by √(1 + 0.375²).
        let want = 2.0 * 250.0 / 0.375 * 2000.0 * (1.0f64 + 0.375 * 0.375).sqrt();
        assert!(
            (area - want).abs() < 1e-9 * want,
            "{}: contact area {area} vs {want}",
            backend.name()
        );
        let total: f64 = r.report().regions.iter().map(|x| x.volume).sum();
        assert!((total - r.report().box_volume).abs() < 1e-9 * r.report().box_volume);
    }
}

/// The model is the Voronoi diagram of the metric: at 4000 random points,
/// the region the model's own faces put a point in (vertical ray
/// shooting, no triangulation involved) has the formation of the nearest
/// site under the metric by brute force, and so does point location; the
/// Euclidean diagram of the same sites disagrees with the metric's at
/// many of them, so the test tells the two apart.
#[test]
fn the_model_is_the_anisotropic_voronoi_diagram() {
    let (t, ids) = table();
    let s = sites(&ids);
    let b = bounds();
    for m in [
        metric(0.0, 0.0, [5.0, 5.0, 1.0]),
        metric(90.0, 90.0, [3.0, 2.0, 1.0]),
    ] {
        let r = build(&s, &t, m, Backend::Pure);
        let total: f64 = r.report().regions.iter().map(|x| x.volume).sum();
        assert!((total - r.report().box_volume).abs() < 1e-9 * r.report().box_volume);
        let loc = ColumnLocator::new(r.model(), &b).unwrap();
        let mut rng = Rng(11);
        let pts: Vec<DVec3> = (0..4000).map(|_| rng.point(&b)).collect();
        let by_faces = loc.locate(&pts);
        let by_walk = r.locate_many(&pts);
        let (mut checked, mut differ) = (0, 0);
        for ((p, g), w) in pts.iter().zip(&by_faces).zip(&by_walk) {
            let (want, margin) = nearest(&s, m, *p);
            if nearest(&s, Metric::ISOTROPIC, *p).0 != want {
                differ += 1;
            }
            if margin < 1e-6 {
                continue;
            }
            checked += 1;
            let g: RegionId = g.expect("inside the box");
            assert_eq!(
                r.model().formation(g),
                Some(want),
                "{p} (faces), metric {m:?}"
            );
            assert_eq!(w.map(|l| l.formation), Some(want), "{p} (walk)");
        }
        assert!(checked > 3900, "{checked} points away from ties");
        assert!(differ > 100, "the metric changes {differ} of 4000 points");
    }
}

/// Both Delaunay back ends give the same anisotropic model.
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
#[test]
fn both_back_ends_give_the_same_anisotropic_model() {
    let (t, ids) = table();
    let s = sites(&ids);
    for m in [
        metric(0.0, 0.0, [5.0, 5.0, 1.0]),
        metric(90.0, 90.0, [3.0, 2.0, 1.0]),
    ] {
        let pure = build(&s, &t, m, Backend::Pure);
        let cgal = build(&s, &t, m, Backend::Cgal);
        let sig = |r: &Reconstruction| {
            let mut v: Vec<(u32, i64)> = r
                .report()
                .regions
                .iter()
                .map(|x| (x.formation.0, (x.volume * 1e3).round() as i64))
                .collect();
            v.sort_unstable();
            (
                v,
                r.model().topology().num_faces(),
                r.model().topology().euler_summary(),
            )
        };
        assert_eq!(sig(&pure), sig(&cgal));
    }
}

/// Smoothing works in the transformed space and maps back: the smoothed
/// anisotropic model validates, keeps every site in its formation, has
/// no self-intersection and fills the box.
#[test]
fn smoothing_an_anisotropic_model_keeps_sites_and_box() {
    let (t, ids) = table();
    let s = sites(&ids);
    let r = build(&s, &t, metric(0.0, 0.0, [5.0, 5.0, 1.0]), Backend::Pure);
    let cfg = terrane::smooth::SmoothConfig {
        max_sweeps: 10,
        ..Default::default()
    };
    let (model, rep) = terrane::smooth::smooth(&r, &cfg).unwrap();
    model.validate().unwrap();
    assert!(rep.sites_tested > 350);
    assert_eq!(rep.sites_honoured, rep.sites_tested);
    assert_eq!(rep.self_intersections, 0);
    let total: f64 = rep.volumes.iter().map(|v| v.after).sum();
    assert!((total - r.report().box_volume).abs() < 1e-6 * r.report().box_volume);
    // Box faces stay on the user's box planes.
    let b = bounds();
    for f in model.topology().faces() {
        if *model.attributes().face_kind.get(f) != FaceKind::ModelBox {
            continue;
        }
        let vs: Vec<DVec3> = model
            .topology()
            .face_vertices(f)
            .iter()
            .map(|&v| model.world_position(v).unwrap())
            .collect();
        let on = (0..3).any(|k| {
            vs.iter().all(|p| (p[k] - b.min[k]).abs() < 1e-6)
                || vs.iter().all(|p| (p[k] - b.max[k]).abs() < 1e-6)
        });
        assert!(on, "box face off the box: {vs:?}");
    }
}

fn copy_example(name: &str, discretize: &str) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let dir = std::env::temp_dir().join(format!("terrane-aniso-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for e in std::fs::read_dir(&src).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), dir.join(e.file_name())).unwrap();
        }
    }
    let mut p = std::fs::read_to_string(dir.join("project.toml")).unwrap();
    p.push_str(&format!("\n[discretize]\n{discretize}\n"));
    std::fs::write(dir.join("project.toml"), p).unwrap();
    dir
}

/// `terrane build` with an anisotropy saves its metric, so `terrane
/// locate` rebuilds the same model from the sites; a rotated or bad
/// anisotropy exits 1 naming the project file, the line and the key.
#[test]
fn build_reads_and_keeps_the_anisotropy() {
    let dir = copy_example(
        "ok",
        "anisotropy = { azimuth = 0, dip = 0, ratio = [6, 6, 1] }",
    );
    let out = dir.join("model");
    let project = dir.join("project.toml").display().to_string();
    let o = terrane(&["build", &project, "-o", &out.display().to_string(), "-q"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let file = terrane::model_file::load_model_dir(&out).unwrap();
    assert_eq!(file.metric().scale, DVec3::new(1.0, 1.0, 6.0));
    let s = file
        .sites()
        .iter()
        .find(|s| {
            let k = file.formations().get(s.formation).unwrap().kind;
            k == terrane::data::FormationKind::Formation
        })
        .unwrap();
    let pts = dir.join("p.csv");
    std::fs::write(
        &pts,
        format!(
            "id,x,y,z\na,{},{},{}\n",
            s.position.x, s.position.y, s.position.z
        ),
    )
    .unwrap();
    let res = dir.join("located.csv");
    let o = terrane(&[
        "locate",
        &out.display().to_string(),
        &pts.display().to_string(),
        "-o",
        &res.display().to_string(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let got = std::fs::read_to_string(&res).unwrap();
    let name = &file.formations().get(s.formation).unwrap().name;
    assert!(got.contains(name.as_str()), "{got}");
    std::fs::remove_dir_all(&dir).unwrap();

    for (bad, says) in [
        (
            "anisotropy = { azimuth = 30, dip = 20, ratio = [6, 6, 1] }",
            "rotated",
        ),
        (
            "anisotropy = { azimuth = 0, dip = 0, ratio = [6, 0, 1] }",
            "positive",
        ),
    ] {
        let dir = copy_example("bad", bad);
        let project = dir.join("project.toml").display().to_string();
        let out = dir.join("model");
        let o = terrane(&["build", &project, "-o", &out.display().to_string()]);
        assert_eq!(o.status.code(), Some(1));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.contains("project.toml") && err.contains("anisotropy") && err.contains(says),
            "{err}"
        );
        let line = std::fs::read_to_string(dir.join("project.toml"))
            .unwrap()
            .lines()
            .position(|l| l.starts_with("anisotropy"))
            .unwrap()
            + 1;
        assert!(err.contains(&format!("project.toml:{line}:")), "{err}");
        assert!(!out.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
