//! Random sequences of geological operators keep the Radial Edge model
//! valid (`validate()` after every operator) and the Euler–Poincaré
//! formula true; the box's volume never changes.

use glam::DVec3;
use proptest::prelude::*;
use terrane::data::TriSurface;
use terrane::geom::Aabb;
use terrane::mesh::testing::layered_block;
use terrane::ops::{self, Change};
use terrane::topology::{Model, RegionId};

#[derive(Clone, Debug)]
enum Op {
    /// A plane through (x, y, z) with normal from two angles.
    Insert {
        c: [f64; 3],
        az: f64,
        dip: f64,
        small: bool,
    },
    Merge(usize),
    Aggregate(f64),
    Regularize,
    Pave,
    Toggle(usize),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        3 => (
            [0.1f64..3.9, 0.1f64..3.9, 0.1f64..2.9],
            0.0f64..std::f64::consts::TAU,
            0.05f64..1.5,
            any::<bool>()
        )
            .prop_map(|(c, az, dip, small)| Op::Insert { c, az, dip, small }),
        2 => (0usize..64).prop_map(Op::Merge),
        1 => (0.5f64..20.0).prop_map(Op::Aggregate),
        1 => Just(Op::Regularize),
        1 => Just(Op::Pave),
        1 => (0usize..8).prop_map(Op::Toggle),
    ]
}

fn rock_volume(m: &Model) -> f64 {
    m.topology()
        .regions()
        .filter(|&r| r != RegionId::EXTERIOR)
        .map(|r| m.region_volume(r).unwrap())
        .sum()
}

fn apply(m: &mut Model, op: &Op, k: usize) {
    let b = Aabb {
        min: DVec3::ZERO,
        max: DVec3::new(4.0, 4.0, 3.0),
    };
    match *op {
        Op::Insert { c, az, dip, small } => {
            let n = DVec3::new(dip.sin() * az.cos(), dip.sin() * az.sin(), dip.cos());
            let (u, w) = (
                n.any_orthonormal_vector(),
                n.cross(n.any_orthonormal_vector()),
            );
            let half = if small { 0.6 } else { 20.0 };
            let c = DVec3::from(c);
            let q = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .map(|(a, bb)| c + (u * a + w * bb) * half);
            let s = TriSurface {
                vertices: q.to_vec(),
                triangles: vec![[0, 1, 2], [0, 2, 3]],
            };
            let saved = m.clone();
            let name = format!("P{k}");
            if let Err(e) = ops::insert::insert_surface(m, &s, &b, ops::insert::Kind::Fault, &name)
            {
                // Refusals leave the model as it was.
                assert!(*m == saved, "{e}");
            }
        }
        Op::Merge(i) => {
            let adj = m.topology().adjacency();
            let pairs: Vec<_> = adj
                .iter()
                .filter(|a| a.a != RegionId::EXTERIOR && a.b != RegionId::EXTERIOR)
                .collect();
            if let Some(a) = pairs.get(i % pairs.len().max(1)) {
                let (x, y) = (a.a, a.b);
                let _ = ops::merge::merge_regions(m, x, y, ops::merge::Rule::Force);
            }
        }
        Op::Aggregate(v) => {
            let th = ops::aggregate::Threshold {
                volume: v,
                thickness: 0.0,
            };
            ops::aggregate::aggregate(m, &th).unwrap();
        }
        Op::Regularize => {
            ops::regularize::regularize(m, None, &ops::regularize::Options::default()).unwrap();
        }
        Op::Pave => {
            ops::pave::pave(m, &ops::pave::Options::default()).unwrap();
        }
        Op::Toggle(i) => {
            let names: Vec<String> = m.faults().iter().map(|f| f.name.clone()).collect();
            if let Some(n) = names.get(i % names.len().max(1)) {
                let active = m.faults()[m.fault_named(n).unwrap().0 as usize].active;
                ops::activation::set_active(m, n, !active).unwrap();
                let view = ops::activation::active_view(m).unwrap();
                view.validate().unwrap();
                assert!((rock_volume(&view) - rock_volume(m)).abs() < 1e-9);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn random_operator_sequences_keep_the_model_valid(ops in prop::collection::vec(op(), 1..6)) {
        let (mut m, _) = layered_block(3);
        let v0 = rock_volume(&m);
        for (k, o) in ops.iter().enumerate() {
            let before = Change::snapshot(&m);
            apply(&mut m, o, k);
            m.validate().unwrap();
            let c = before.to(&m);
            prop_assert!(c.euler_ok, "after {o:?}: {c}");
            prop_assert!((rock_volume(&m) - v0).abs() < 1e-9, "after {o:?}: {} vs {v0}", rock_volume(&m));
        }
    }
}

/// Applies `ops` to the layered block with the checks of the property
/// test after each, as plain asserts.
fn run_checked(ops: &[Op]) -> Model {
    let (mut m, _) = layered_block(3);
    let v0 = rock_volume(&m);
    for (k, o) in ops.iter().enumerate() {
        let before = Change::snapshot(&m);
        apply(&mut m, o, k);
        m.validate().unwrap();
        assert!(before.to(&m).euler_ok, "after {o:?}");
        assert!((rock_volume(&m) - v0).abs() < 1e-9, "after {o:?}");
    }
    m
}

/// The minimal failing input proptest found in CI (stop 33): a small plane,
/// a nearly flat small plane crossing it, and a large plane through the
/// corner region.
#[test]
fn three_crossing_planes_from_ci() {
    let ops = [
        Op::Insert {
            c: [0.7343064591299936, 3.439551484740794, 0.620616259691106],
            az: 3.240367884145633,
            dip: 0.6791345165858235,
            small: true,
        },
        Op::Insert {
            c: [1.0482454013629, 3.26798600944628, 0.7540339184447287],
            az: 0.0,
            dip: 0.05,
            small: true,
        },
        Op::Insert {
            c: [0.1, 3.310122165215107, 0.1],
            az: 5.453336482426229,
            dip: 0.5138075253029263,
            small: false,
        },
    ];
    let m = run_checked(&ops);
    // The large plane crosses the box: it is in the model.
    assert_eq!(m.faults().len(), 3);
}

/// Proptest's minimal failing input: a small gently dipping fault across
/// the upper contact, then pave.
#[test]
fn pave_after_a_small_fault_across_a_contact() {
    let ops = [
        Op::Insert {
            c: [2.1838302367594227, 3.2463247491177545, 2.045474914683681],
            az: 3.6536778992476973,
            dip: 0.1957297811356063,
            small: true,
        },
        Op::Pave,
    ];
    run_checked(&ops);
}

/// Proptest's minimal failing input: a small steep fault in the middle
/// layer, aggregation of every region under 19.8 m³, then pave.
#[test]
fn pave_after_aggregating_around_a_small_fault() {
    let ops = [
        Op::Insert {
            c: [1.6251311261322292, 2.1864438007514546, 1.4111583583853082],
            az: 0.2534142619011098,
            dip: 1.2783581276110987,
            small: true,
        },
        Op::Aggregate(19.82198993445537),
        Op::Pave,
    ];
    run_checked(&ops);
}
