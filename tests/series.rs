//! Series and erosional unconformities (issue 16: "for each conformable
//! series (formations between unconformities) fit one smooth implicit
//! field"), scored against a closed-form geology: tilted layers truncated
//! by a gently dipping unconformity with a cover of two units above it.

use glam::{DVec2, DVec3};
use terrane::data::{
    Attitude, Contact, Formation, FormationId, GeoData, ModelExtent, Orientation,
    OrientationTarget, Provenance, Support, Trace, TraceKind,
};
use terrane::demo::pipeline::{build_model, Options, Remeshing};
use terrane::demo::truth::{score_against, ClosedForm, TruthOptions, TruthScore};
use terrane::discretize::{discretize, Config, Rule};
use terrane::geom::Aabb;

const L: f64 = 8_000.0;
const DEPTH: f64 = 3_000.0;

/// The cover's contacts: U1 over U2, and the unconformity (base of U2).
fn cover(y: f64) -> [f64; 2] {
    let tilt = 0.03 * (y - 0.5 * L);
    [-700.0 + tilt, -1_300.0 + tilt]
}

/// The older series' field, larger is younger: layers dipping at 26.6°
/// toward +x; L1 over L2 at ψ = -1500, L2 over L3 at ψ = -2300.
fn psi(p: DVec3) -> f64 {
    p.z + 0.5 * (p.x - 0.5 * L)
}
const LOWER: [f64; 2] = [-1_500.0, -2_300.0];

struct Column {
    ids: [FormationId; 5],
}

impl Column {
    /// U1, U2, L1, L2, L3 at `p`.
    fn unit(&self, p: DVec3) -> FormationId {
        let [c0, c1] = cover(p.y);
        let k = if p.z > c0 {
            0
        } else if p.z > c1 {
            1
        } else if psi(p) > LOWER[0] {
            2
        } else if psi(p) > LOWER[1] {
            3
        } else {
            4
        };
        self.ids[k]
    }
}

/// Four vertical sections along x, each with the true contacts sampled
/// every 100 m and a dip every kilometre; the formations put in two
/// series when `series`.
fn data(series: bool) -> (GeoData, Column) {
    let mut d = GeoData::default();
    let names = ["U1", "U2", "L1", "L2", "L3"];
    let ids = names.map(|n| {
        let mut f = Formation::new(n);
        if series {
            f = f.with_series(if n.starts_with('U') {
                "Cover"
            } else {
                "Basement"
            });
        }
        d.formations.insert(f).unwrap()
    });
    let col = Column { ids };
    let mut line_no = 0;
    let mut push = |d: &mut GeoData, above: usize, below: usize, pts: Vec<DVec3>, y: f64| {
        if pts.len() < 2 {
            return;
        }
        line_no += 1;
        let name = format!("{}_{}_{y}", names[above], names[below]);
        d.traces.push(Trace {
            name: name.clone(),
            kind: TraceKind::Contact(Contact::new(ids[above], ids[below]).unwrap()),
            support: Support::Section {
                start: DVec2::new(0.0, y),
                end: DVec2::new(L, y),
            },
            polylines: vec![pts],
            dips: vec![],
            uncertainty: 0.0,
            provenance: Provenance::object("sections.pl", name, line_no),
        });
    };
    for y in [700.0, 3_100.0, 5_300.0, 7_400.0] {
        let [c0, c1] = cover(y);
        let xs: Vec<f64> = (1..80).map(|k| k as f64 * 100.0).collect();
        push(
            &mut d,
            0,
            1,
            xs.iter().map(|&x| DVec3::new(x, y, c0)).collect(),
            y,
        );
        // The unconformity, split where the lower unit below it changes.
        let mut run: Vec<DVec3> = Vec::new();
        let mut below = None;
        for &x in &xs {
            let p = DVec3::new(x, y, c1);
            let u = col.unit(p - DVec3::Z);
            let k = ids.iter().position(|&i| i == u).unwrap();
            if below.is_some_and(|b| b != k) {
                push(&mut d, 1, below.unwrap(), std::mem::take(&mut run), y);
            }
            below = Some(k);
            run.push(p);
        }
        push(&mut d, 1, below.unwrap(), run, y);
        // The older contacts below the unconformity: ψ = level along x.
        for (k, level) in LOWER.into_iter().enumerate() {
            let pts: Vec<DVec3> = xs
                .iter()
                .map(|&x| DVec3::new(x, y, level - 0.5 * (x - 0.5 * L)))
                .filter(|p| p.z < c1 - 1.0 && p.z > -DEPTH + 1.0)
                .collect();
            push(&mut d, 2 + k, 3 + k, pts, y);
        }
        // Dips: the cover's planes and the older layers' (younging up).
        for x in [1_000.0, 3_000.0, 5_000.0, 7_000.0] {
            let dip = |d: &mut GeoData, p: DVec3, g: DVec3, f: usize| {
                d.orientations.push(Orientation {
                    position: p,
                    attitude: Attitude::from_gradient(g).unwrap(),
                    target: OrientationTarget::Formation(ids[f]),
                    provenance: Provenance::line("dips.csv", d.orientations.len() as u64 + 2),
                });
            };
            let cover_normal = DVec3::new(0.0, -0.03, 1.0);
            dip(&mut d, DVec3::new(x, y, c0), cover_normal, 0);
            dip(&mut d, DVec3::new(x, y, c1), cover_normal, 1);
            let p = DVec3::new(x, y, LOWER[0] - 0.5 * (x - 0.5 * L));
            if p.z < c1 && p.z > -DEPTH {
                dip(&mut d, p, DVec3::new(0.5, 0.0, 1.0), 2);
            }
        }
    }
    d.extent = Some(ModelExtent {
        bounds: bounds(),
        crs: None,
    });
    (d, col)
}

fn bounds() -> Aabb {
    Aabb {
        min: DVec3::new(0.0, 0.0, -DEPTH),
        max: DVec3::new(L, L, 0.0),
    }
}

/// The model of the data (raw Voronoi cells), scored against the truth.
fn scored(series: bool, interpolate: bool) -> TruthScore {
    let (d, col) = data(series);
    let mut cfg = Config {
        step: Some(250.0),
        ..Config::default()
    };
    cfg.interpolation.enabled = interpolate;
    let opts = Options {
        smooth: None,
        remesh: Remeshing::Off,
        ..Options::default()
    };
    let model = build_model(&d, &cfg, &opts).unwrap();
    let truth = ClosedForm {
        bounds: bounds(),
        formation: move |p: DVec3| Some(col.unit(p)),
    };
    let topts = TruthOptions {
        columns: 2_500,
        points_per_column: 100,
        ..TruthOptions::default()
    };
    score_against(&model, &d.formations, &truth, &topts).unwrap()
}

#[test]
fn two_series_model_the_unconformity_that_one_field_cannot() {
    let one = scored(false, true);
    let two = scored(true, true);
    let raw = scored(true, false);
    let dist = |s: &TruthScore| s.contacts.map(|c| (c.median, c.p90));
    eprintln!(
        "misclassified: raw {:.4}, one series {:.4}, two series {:.4}; contacts (median, p90): raw {:?}, one {:?}, two {:?}; spurious: raw {:?}, one {:?}, two {:?}",
        raw.misclassified,
        one.misclassified,
        two.misclassified,
        dist(&raw),
        dist(&one),
        dist(&two),
        raw.spurious(),
        one.spurious(),
        two.spurious()
    );
    // One field through tilted layers and their flat cover bends both: it
    // does worse than no interpolation at all.
    assert!(one.misclassified > raw.misclassified);
    // Two fields beat the 2001 method by the factor of three, and
    // put every contact within a tenth of the step of the truth (the data
    // are exact planes).
    assert!(
        two.misclassified <= raw.misclassified / 3.0,
        "two series {:.4} vs raw {:.4}",
        two.misclassified,
        raw.misclassified
    );
    let c = two.contacts.expect("the model has contacts");
    assert!(c.p90 < 25.0, "{c:?}");
    assert!(two.spurious().is_empty(), "{:?}", two.spurious());
}

#[test]
fn the_cover_erodes_the_older_horizons() {
    let (d, col) = data(true);
    let cfg = Config {
        step: Some(250.0),
        ..Config::default()
    };
    let out = discretize(&d, &cfg).unwrap();
    let r = &out.interpolation;
    assert!(r.note.is_none() && r.series_notes.is_empty(), "{r:?}");
    // U1/U2, the unconformity, L1/L2, L2/L3: each interpolated.
    assert_eq!(r.horizons.len(), 4, "{:?}", r.horizons);
    let base: Vec<_> = r.horizons.iter().filter(|h| h.unconformity).collect();
    assert_eq!(base.len(), 1);
    assert_eq!(base[0].younger, col.ids[1]);
    assert!(r.horizons.iter().all(|h| h.pairs > 50), "{:?}", r.horizons);
    // The older horizons run on above the unconformity in their own field:
    // those samples are cut.
    assert!(r.dropped.eroded > 100, "{:?}", r.dropped);
    // Every generated site is in its true formation, the unconformity's
    // lower sites in the subcropping layer found by the older field.
    let generated: Vec<_> = out
        .sites
        .iter()
        .filter(|s| s.rule == Rule::Interpolated)
        .collect();
    let wrong: Vec<_> = generated
        .iter()
        .filter(|s| col.unit(s.position) != s.formation)
        .map(|s| (s.position, s.formation, s.observation.object.clone()))
        .collect();
    assert!(generated.len() > 500, "{}", generated.len());
    assert!(
        wrong.is_empty(),
        "of {} generated sites: {wrong:?}",
        generated.len()
    );
    let below_base: std::collections::BTreeSet<FormationId> = generated
        .iter()
        .filter(|s| {
            s.observation
                .object
                .as_deref()
                .is_some_and(|o| o.starts_with("U2 /"))
        })
        .map(|s| s.formation)
        .filter(|&f| f != col.ids[1])
        .collect();
    assert_eq!(below_base, col.ids[2..].iter().copied().collect());
}

#[test]
fn the_project_file_reads_series_and_refuses_a_split_one() {
    let dir = std::env::temp_dir().join(format!("terrane-series-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let formations = |third: &str| {
        format!(
            "[[formations]]\nname = \"Chalk\"\nseries = \"Cover\"\n\n\
             [[formations]]\nname = \"Coal\"\nseries = \"Carboniferous\"\n\n\
             [[formations]]\nname = \"Limestone\"\nseries = \"{third}\"\n"
        )
    };
    let path = dir.join("project.toml");
    std::fs::write(&path, formations("Carboniferous")).unwrap();
    let p = terrane::io::read_project(&path).unwrap();
    let s = p.data.formations.series().unwrap();
    assert_eq!(s.len(), 2);
    assert_eq!(s[1].name.as_deref(), Some("Carboniferous"));
    assert_eq!(s[1].formations.len(), 2);
    std::fs::write(&path, formations("Cover")).unwrap();
    let e = terrane::io::read_project(&path).unwrap_err().to_string();
    assert!(e.contains("project.toml") && e.contains(":11"), "{e}");
    assert!(
        e.contains("series `Cover`") && e.contains("Limestone"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
