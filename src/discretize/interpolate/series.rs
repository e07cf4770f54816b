//! Conformable series and the erosional unconformities between them.
//!
//! The stratigraphic column splits into series ([`FormationTable::series`]),
//! youngest first. Each series gets its own field ([`super::field`]): its
//! *internal* horizons are the contacts between consecutive formations of
//! the series, and, when an older series lies below, its *base* is one more
//! level of the same field: a contact between the series' oldest formation
//! and any formation of an older series (GemPy's "erode" relation, the
//! default of its series; onlap is not modelled). The base cuts everything
//! older: a point is in series `s` when no younger series with a solved base
//! has it on its younger side (*not eroded*) and `s`'s own base (if solved)
//! does not have it on its older side. Below a base, the formation is the
//! older series' one at the point, found the same way.
//!
//! A series whose base was never observed cuts nothing (its extent
//! downward is unknown); with one series there is no base and every rule
//! here is the identity, so the one-series interpolation is unchanged.

use crate::data::{FormationId, FormationTable, OrientationTarget, ValueError};

use super::field::ScalarField;
use glam::DVec3;

/// The stratigraphic column cut into series.
#[derive(Clone, Debug)]
pub(super) struct Column {
    /// Rock formations, youngest first.
    pub order: Vec<FormationId>,
    /// Series index of each rank.
    series_of: Vec<usize>,
    /// Per series: its first and last rank.
    spans: Vec<(usize, usize)>,
    /// Per series: its name.
    names: Vec<Option<String>>,
}

impl Column {
    /// The column of `table` (refused when a series is not one run of the
    /// order).
    pub fn new(table: &FormationTable) -> Result<Column, ValueError> {
        let series = table.series()?;
        let mut order = Vec::new();
        let mut series_of = Vec::new();
        let mut spans = Vec::new();
        let mut names = Vec::new();
        for (s, x) in series.into_iter().enumerate() {
            let first = order.len();
            order.extend_from_slice(&x.formations);
            series_of.extend(std::iter::repeat_n(s, x.formations.len()));
            spans.push((first, order.len() - 1));
            names.push(x.name);
        }
        Ok(Column {
            order,
            series_of,
            spans,
            names,
        })
    }

    /// Number of series.
    pub fn len(&self) -> usize {
        self.spans.len()
    }

    /// Rank of a rock formation in the order.
    pub fn rank(&self, f: FormationId) -> Option<usize> {
        self.order.iter().position(|&o| o == f)
    }

    /// The series and horizon (`k`: between ranks `k` and `k + 1`, or the
    /// base of the series when `k` is its last rank) of a contact between
    /// ranks `ra` and `rc`: consecutive formations of one series, or the
    /// oldest formation of a series against any formation of an older one.
    pub fn horizon(&self, ra: usize, rc: usize) -> Option<(usize, usize)> {
        let (young, old) = (ra.min(rc), ra.max(rc));
        let s = self.series_of[young];
        let t = self.series_of[old];
        // Consecutive in one series, or the series' oldest formation on
        // an older series.
        let internal = t == s && old == young + 1;
        let base = t > s && young == self.spans[s].1;
        (internal || base).then_some((s, young))
    }

    /// Whether horizon `k` is the base of its series.
    pub fn is_base(&self, k: usize) -> bool {
        let s = self.series_of[k];
        k == self.spans[s].1 && s + 1 < self.len()
    }

    /// The series an orientation constrains: its formation's, the series
    /// it names (or the only one), none for a fault.
    pub fn orientation_series(&self, target: &OrientationTarget) -> Option<usize> {
        match target {
            OrientationTarget::Formation(f) => self.rank(*f).map(|r| self.series_of[r]),
            OrientationTarget::Series(_) if self.len() == 1 => Some(0),
            OrientationTarget::Series(name) => self
                .names
                .iter()
                .position(|n| n.as_deref() == Some(name.as_str())),
            OrientationTarget::Fault(_) => None,
        }
    }

    /// The name of series `s`, for reports.
    pub fn name(&self, s: usize) -> String {
        self.names[s]
            .clone()
            .unwrap_or_else(|| format!("series {}", s + 1))
    }
}

/// The solved field of one series: the field and the horizon `k` of each
/// of its levels.
#[derive(Clone, Debug)]
pub(super) struct SeriesField {
    pub field: ScalarField,
    pub horizons: Vec<usize>,
}

impl SeriesField {
    /// The level of horizon `k`, if the field has it.
    fn level(&self, k: usize) -> Option<f64> {
        self.horizons
            .iter()
            .position(|&h| h == k)
            .map(|i| self.field.levels[i])
    }
}

/// The fields of every series, and the rules of the module docs.
pub(super) struct Fields<'a> {
    pub column: &'a Column,
    /// Per series, its field if solved.
    pub fields: Vec<Option<SeriesField>>,
}

impl Fields<'_> {
    /// The solved base level of series `s`, with its field.
    fn base(&self, s: usize) -> Option<(&SeriesField, f64)> {
        let f = self.fields[s].as_ref()?;
        let k = self.column.spans[s].1;
        if !self.column.is_base(k) {
            return None;
        }
        f.level(k).map(|l| (f, l))
    }

    /// Whether `q` lies clearly within series `s`: no younger series'
    /// solved base has it on its younger side, and (unless `own_base`, for
    /// the upper site of a pair on that base) `s`'s own base does not have
    /// it on its older side; `false` also within `margin` of one of those
    /// surfaces (by `|φ − level| / |∇φ|`), where the fields' error could
    /// put it on either side.
    pub fn within(&self, q: DVec3, s: usize, margin: f64, own_base: bool) -> bool {
        let younger = (0..s).all(|t| match self.base(t) {
            Some((f, l)) => side(&f.field, q, l, margin) == Some(false),
            None => true,
        });
        younger
            && (own_base
                || match self.base(s) {
                    Some((f, l)) => side(&f.field, q, l, margin) == Some(true),
                    None => true,
                })
    }

    /// The formation at `q` below the base of series `s`: the first older
    /// series that has `q` within it decides by its levels. `None` when
    /// that series has no field, a level it would need is unknown, or `q`
    /// lies within `margin` of a surface that decides.
    pub fn formation_below(&self, q: DVec3, s: usize, margin: f64) -> Option<FormationId> {
        for t in s + 1..self.column.len() {
            if let Some((f, l)) = self.base(t) {
                if !side(&f.field, q, l, margin)? {
                    continue;
                }
            }
            let f = self.fields[t].as_ref()?;
            let (first, last) = self.column.spans[t];
            for k in first..last {
                if side(&f.field, q, f.level(k)?, margin)? {
                    return Some(self.column.order[k]);
                }
            }
            return Some(self.column.order[last]);
        }
        None
    }
}

/// Whether `q` is on the younger side of `f`'s `level`, `None` within
/// `margin` of it (estimated as `|φ − level| / |∇φ|`).
fn side(f: &ScalarField, q: DVec3, level: f64, margin: f64) -> Option<bool> {
    let d = f.value(q) - level;
    let g = f.gradient(q).length();
    (d.abs() >= margin * g).then_some(d >= 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::Formation;

    fn table(rows: &[(&str, Option<&str>)]) -> FormationTable {
        let mut t = FormationTable::new();
        for (i, &(n, s)) in rows.iter().enumerate() {
            let mut f = Formation::new(n).with_age(i as i64);
            f.series = s.map(str::to_string);
            t.insert(f).unwrap();
        }
        t
    }

    #[test]
    fn horizons_are_consecutive_pairs_and_series_bases() {
        let t = table(&[
            ("U1", Some("Up")),
            ("U2", Some("Up")),
            ("L1", Some("Low")),
            ("L2", Some("Low")),
            ("L3", Some("Low")),
        ]);
        let c = Column::new(&t).unwrap();
        assert_eq!(c.len(), 2);
        // U1/U2 internal, U2 against any L the base of Up (horizon 1).
        assert_eq!(c.horizon(0, 1), Some((0, 0)));
        assert_eq!(c.horizon(1, 2), Some((0, 1)));
        assert_eq!(c.horizon(4, 1), Some((0, 1)));
        // U1 against L: not a horizon (U1 is not the base of Up).
        assert_eq!(c.horizon(0, 3), None);
        assert_eq!(c.horizon(2, 3), Some((1, 2)));
        assert_eq!(c.horizon(2, 4), None);
        assert!(c.is_base(1) && !c.is_base(0) && !c.is_base(4));
        let low = OrientationTarget::Series("Low".into());
        assert_eq!(c.orientation_series(&low), Some(1));
        let other = OrientationTarget::Series("strati".into());
        assert_eq!(c.orientation_series(&other), None);
        assert_eq!(
            c.orientation_series(&OrientationTarget::Formation(t.id("U2").unwrap())),
            Some(0)
        );
    }

    #[test]
    fn one_series_has_no_base_and_takes_any_series_orientation() {
        let t = table(&[("A", None), ("B", None), ("C", None)]);
        let c = Column::new(&t).unwrap();
        assert_eq!(c.len(), 1);
        assert_eq!(c.horizon(0, 2), None);
        assert_eq!(c.horizon(1, 2), Some((0, 1)));
        assert!(!c.is_base(1));
        let any = OrientationTarget::Series("strati".into());
        assert_eq!(c.orientation_series(&any), Some(0));
    }

    /// φ = z in the upper series with its base at level 0; φ = x in the
    /// lower one with its internal horizon at level 0.
    #[test]
    fn the_base_erodes_the_older_series() {
        let t = table(&[("U", Some("Up")), ("L1", Some("Low")), ("L2", Some("Low"))]);
        let c = Column::new(&t).unwrap();
        let b = crate::geom::Aabb {
            min: DVec3::splat(-10.0),
            max: DVec3::splat(10.0),
        };
        let grid = super::super::field::Grid::covering(
            &b,
            super::super::field::GridSpec {
                spacing: 5.0,
                max_nodes: 1000,
            },
        );
        let linear = |axis: usize| {
            let mut values = vec![0.0; grid.len()];
            for k in 0..grid.n[2] {
                for j in 0..grid.n[1] {
                    for i in 0..grid.n[0] {
                        values[grid.index(i, j, k)] = grid.node(i, j, k)[axis];
                    }
                }
            }
            ScalarField {
                grid: grid.clone(),
                values,
                levels: vec![0.0],
            }
        };
        let fields = Fields {
            column: &c,
            fields: vec![
                Some(SeriesField {
                    field: linear(2),
                    horizons: vec![0],
                }),
                Some(SeriesField {
                    field: linear(0),
                    horizons: vec![1],
                }),
            ],
        };
        let up = DVec3::new(3.0, 0.0, 2.0);
        let down_east = DVec3::new(3.0, 0.0, -2.0);
        let down_west = DVec3::new(-3.0, 0.0, -2.0);
        assert!(fields.within(up, 0, 1.0, false) && !fields.within(down_east, 0, 1.0, false));
        assert!(!fields.within(up, 1, 1.0, false) && fields.within(down_east, 1, 1.0, false));
        assert_eq!(fields.formation_below(down_east, 0, 1.0), t.id("L1"));
        assert_eq!(fields.formation_below(down_west, 0, 1.0), t.id("L2"));
        // Within the margin of the older horizon (x = 0) nothing is said;
        // within that of the base, a site is not clearly in either series.
        let near = DVec3::new(0.5, 0.0, -2.0);
        assert_eq!(fields.formation_below(near, 0, 1.0), None);
        assert_eq!(fields.formation_below(near, 0, 0.25), t.id("L1"));
        let at_base = DVec3::new(3.0, 0.0, -0.5);
        assert!(!fields.within(at_base, 1, 1.0, false) && !fields.within(at_base, 0, 1.0, false));
        // The upper site of a pair on the base is not tested against it.
        assert!(fields.within(at_base, 0, 1.0, true));
        // Without the upper field nothing is eroded and nothing is known
        // below it.
        let none = Fields {
            column: &c,
            fields: vec![None, fields.fields[1].clone()],
        };
        assert!(none.within(up, 1, 1.0, false));
        assert_eq!(none.formation_below(down_east, 0, 1.0), t.id("L1"));
    }
}
