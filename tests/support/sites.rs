//! Coloured-site fixtures shared by the reconstruction and smoothing
//! tests: a seeded generator, plain and fault sites, and the formation
//! table A, B, C + undetermined.
#![allow(dead_code)] // each test file uses a part

use glam::DVec3;
use terrane::data::{Formation, FormationId, FormationKind, FormationTable, Provenance};
use terrane::discretize::{Rule, Side, Site};

/// A 64-bit LCG giving uniform numbers in [0, 1).
pub struct Rng(pub u64);

impl Rng {
    /// The next number in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A point site of formation `f`.
pub fn site(p: DVec3, f: FormationId) -> Site {
    Site {
        position: p,
        formation: f,
        rule: Rule::Point,
        observation: Provenance::line("test.csv", 1),
        side: None,
    }
}

/// A fault site on `side` of the fault observation `name`.
pub fn fault_site(p: DVec3, f: FormationId, side: Side, name: &str) -> Site {
    Site {
        position: p,
        formation: f,
        rule: Rule::Fault,
        observation: Provenance::line(name, 1),
        side: Some(side),
    }
}

/// Formations A (base), B, C and an undetermined row.
pub fn table() -> (FormationTable, [FormationId; 4]) {
    let mut t = FormationTable::new();
    let a = t.insert(Formation::new("A")).unwrap();
    let b = t.insert(Formation::new("B")).unwrap();
    let c = t.insert(Formation::new("C")).unwrap();
    let u = t
        .insert(Formation::new("undetermined").with_kind(FormationKind::Undetermined))
        .unwrap();
    (t, [a, b, c, u])
}
