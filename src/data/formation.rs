//! The formation table: the geologic attribute table of the papers.
//!
//! Topological entities (regions, sites, face uses) never carry a formation's
//! name or colour: they hold a [`FormationId`] that points into this table,
//! as in the MMT framework where geologic attributes live in tables apart
//! from topology (Mello & Cavalcanti, "attributes").

use serde::{Deserialize, Serialize};
use std::fmt;

use super::ValueError;

/// Index of a formation in its [`FormationTable`].
///
/// ```
/// use terrane::data::FormationId;
/// assert_eq!(format!("{:?}", FormationId(3)), "Fm3");
/// ```
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(transparent)]
pub struct FormationId(pub u32);

impl fmt::Debug for FormationId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Fm{}", self.0)
    }
}

impl FormationId {
    /// The id as an index into [`FormationTable::formations`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What a row of the formation table stands for.
///
/// ```
/// use terrane::data::FormationKind;
/// assert_eq!(FormationKind::default(), FormationKind::Formation);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FormationKind {
    /// A rock unit.
    #[default]
    Formation,
    /// The air above a geological map, or the outside of the model box.
    Exterior,
    /// The unknown colour given to fault sites (Courrioux et al. 2001, §4):
    /// a fault separates blocks without telling which formation lies on
    /// either side.
    Undetermined,
}

impl fmt::Display for FormationKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FormationKind::Formation => "formation",
            FormationKind::Exterior => "exterior",
            FormationKind::Undetermined => "undetermined",
        })
    }
}

/// An RGB colour, 8 bits per channel.
///
/// ```
/// use terrane::data::Rgb;
/// assert_eq!(Rgb::parse_hex("#ff8000"), Some(Rgb([255, 128, 0])));
/// assert_eq!(Rgb([255, 128, 0]).to_hex(), "#ff8000");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Rgb(pub [u8; 3]);

impl Rgb {
    /// Parses `#rrggbb` (the `#` is optional).
    pub fn parse_hex(s: &str) -> Option<Rgb> {
        let h = s.strip_prefix('#').unwrap_or(s);
        if h.len() != 6 || !h.is_ascii() {
            return None;
        }
        let byte = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
        Some(Rgb([byte(0)?, byte(2)?, byte(4)?]))
    }

    /// `#rrggbb`, lower case.
    pub fn to_hex(self) -> String {
        format!("#{:02x}{:02x}{:02x}", self.0[0], self.0[1], self.0[2])
    }

    /// A distinct default colour for the `i`-th formation, so that a project
    /// that names no colours still renders readably (golden-angle hues).
    pub fn palette(i: usize) -> Rgb {
        let h = (i as f64 * 137.507_764) % 360.0;
        let (s, v) = (0.55, 0.9);
        let c = v * s;
        let x = c * (1.0 - ((h / 60.0) % 2.0 - 1.0).abs());
        let (r, g, b) = match (h / 60.0) as u32 {
            0 => (c, x, 0.0),
            1 => (x, c, 0.0),
            2 => (0.0, c, x),
            3 => (0.0, x, c),
            4 => (x, 0.0, c),
            _ => (c, 0.0, x),
        };
        let m = v - c;
        let to = |u: f64| ((u + m) * 255.0).round().clamp(0.0, 255.0) as u8;
        Rgb([to(r), to(g), to(b)])
    }
}

/// One row of the formation table.
///
/// ```
/// use terrane::data::{Formation, FormationKind, Rgb};
/// let f = Formation::new("Granite").with_density(2650.0);
/// assert_eq!(f.kind, FormationKind::Formation);
/// assert_eq!(f.density, Some(2650.0));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Formation {
    /// Unique name, as spelled in the data files.
    pub name: String,
    /// Display colour.
    pub color: Rgb,
    /// Bulk density in kg/m³, for the gravity forward model.
    pub density: Option<f64>,
    /// Standard deviation of the density (kg/m³): ensembles draw each
    /// realisation's density from a normal of this spread.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_sd: Option<f64>,
    /// Relative age: smaller is younger. Formations are sorted by it to
    /// give the stratigraphic order (youngest, i.e. top, first).
    pub age: i64,
    /// What the row stands for.
    pub kind: FormationKind,
    /// The conformable series (GemPy's "series", LoopStructural's
    /// "group") the formation belongs to: consecutive formations of the
    /// stratigraphic order with the same series share one interpolated
    /// field, and the base of each series is an erosional unconformity
    /// on the older ones ([`FormationTable::series`]). `None` for every
    /// formation: one series.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series: Option<String>,
}

impl Formation {
    /// A rock formation with a palette colour, no density and age 0.
    pub fn new(name: impl Into<String>) -> Formation {
        Formation {
            name: name.into(),
            color: Rgb([128, 128, 128]),
            density: None,
            density_sd: None,
            age: 0,
            kind: FormationKind::Formation,
            series: None,
        }
    }

    /// Puts the formation in the conformable series `name` (see
    /// [`Formation::series`]).
    pub fn with_series(mut self, name: impl Into<String>) -> Formation {
        self.series = Some(name.into());
        self
    }

    /// Sets the density (kg/m³).
    pub fn with_density(mut self, density: f64) -> Formation {
        self.density = Some(density);
        self
    }

    /// Sets the standard deviation of the density (kg/m³).
    pub fn with_density_sd(mut self, sd: f64) -> Formation {
        self.density_sd = Some(sd);
        self
    }

    /// Sets the kind.
    pub fn with_kind(mut self, kind: FormationKind) -> Formation {
        self.kind = kind;
        self
    }

    /// Sets the relative age (smaller is younger).
    pub fn with_age(mut self, age: i64) -> Formation {
        self.age = age;
        self
    }

    /// Sets the colour.
    pub fn with_color(mut self, color: Rgb) -> Formation {
        self.color = color;
        self
    }
}

/// A conformable series of the stratigraphic column
/// ([`FormationTable::series`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Series {
    /// Its name ([`Formation::series`]).
    pub name: Option<String>,
    /// Its formations, youngest first.
    pub formations: Vec<FormationId>,
}

/// The formation table: formations addressed by [`FormationId`].
///
/// Ids are stable: they are positions in insertion order, never reused, so
/// that attribute columns keyed by id stay valid while the table grows.
/// The stratigraphic order is a separate view sorted by age.
///
/// ```
/// use terrane::data::{Formation, FormationTable};
/// let mut t = FormationTable::new();
/// let sand = t.insert(Formation::new("Sandstone").with_age(1)).unwrap();
/// let shale = t.insert(Formation::new("Shale").with_age(2)).unwrap();
/// assert_eq!(t.id("Shale"), Some(shale));
/// assert_eq!(t.younger_neighbour(shale), Some(sand));
/// assert_eq!(t.older_neighbour(sand), Some(shale));
/// assert!(t.insert(Formation::new("Shale")).is_err());
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FormationTable {
    formations: Vec<Formation>,
}

impl FormationTable {
    /// An empty table.
    pub fn new() -> FormationTable {
        FormationTable::default()
    }

    /// Adds a formation; fails when the name is empty or already used.
    pub fn insert(&mut self, f: Formation) -> Result<FormationId, ValueError> {
        if f.name.trim().is_empty() {
            return Err(ValueError::EmptyName);
        }
        if self.id(&f.name).is_some() {
            return Err(ValueError::DuplicateFormation(f.name));
        }
        if let Some(d) = f.density {
            if !d.is_finite() || d <= 0.0 {
                return Err(ValueError::BadDensity(d));
            }
        }
        if let Some(sd) = f.density_sd {
            if !sd.is_finite() || sd < 0.0 {
                return Err(ValueError::BadDensity(sd));
            }
        }
        let id = FormationId(self.formations.len() as u32);
        self.formations.push(f);
        Ok(id)
    }

    /// Number of formations.
    pub fn len(&self) -> usize {
        self.formations.len()
    }

    /// True when the table is empty.
    pub fn is_empty(&self) -> bool {
        self.formations.is_empty()
    }

    /// Replaces the density of formation `id` (a realisation's draw);
    /// fails on an unknown id or a density that is not positive.
    pub fn set_density(&mut self, id: FormationId, density: f64) -> Result<(), ValueError> {
        if !density.is_finite() || density <= 0.0 {
            return Err(ValueError::BadDensity(density));
        }
        let known = format!("{} formations", self.formations.len());
        let f =
            self.formations
                .get_mut(id.index())
                .ok_or_else(|| ValueError::UnknownFormation {
                    name: format!("{id:?}"),
                    known,
                })?;
        f.density = Some(density);
        Ok(())
    }

    /// All formations, in id order.
    pub fn formations(&self) -> &[Formation] {
        &self.formations
    }

    /// `(id, formation)` pairs in id order.
    pub fn iter(&self) -> impl Iterator<Item = (FormationId, &Formation)> {
        self.formations
            .iter()
            .enumerate()
            .map(|(i, f)| (FormationId(i as u32), f))
    }

    /// The formation of an id.
    pub fn get(&self, id: FormationId) -> Option<&Formation> {
        self.formations.get(id.index())
    }

    /// The id of a name (exact match: formation names are case-sensitive
    /// in GemPy and GOCAD alike).
    pub fn id(&self, name: &str) -> Option<FormationId> {
        self.formations
            .iter()
            .position(|f| f.name == name)
            .map(|i| FormationId(i as u32))
    }

    /// The id of a name, or [`ValueError::UnknownFormation`] listing the
    /// known names so the user can fix the spelling.
    pub fn resolve(&self, name: &str) -> Result<FormationId, ValueError> {
        self.id(name.trim())
            .ok_or_else(|| ValueError::UnknownFormation {
                name: name.to_string(),
                known: self.names_list(),
            })
    }

    /// Names joined by `, ` (for error messages).
    pub fn names_list(&self) -> String {
        let names: Vec<&str> = self.formations.iter().map(|f| f.name.as_str()).collect();
        if names.is_empty() {
            "(none declared)".to_string()
        } else {
            names.join(", ")
        }
    }

    /// The conformable series of the stratigraphic column, youngest
    /// first: runs of consecutive rock formations of the
    /// [stratigraphic order](FormationTable::stratigraphic_order) with the
    /// same [`Formation::series`] (`None` is a name like any other, so a
    /// table without series is one series). A series name (or the unnamed
    /// series) that comes back after another series is refused: a series
    /// is a run of the column.
    ///
    /// ```
    /// use terrane::data::{Formation, FormationTable};
    /// let mut t = FormationTable::new();
    /// for (name, series) in [("Cover", "Upper"), ("Marl", "Upper"), ("Sand", "Lower"), ("Shale", "Lower")] {
    ///     t.insert(Formation::new(name).with_series(series)).unwrap();
    /// }
    /// let s = t.series().unwrap();
    /// assert_eq!(s.len(), 2);
    /// assert_eq!(s[1].name.as_deref(), Some("Lower"));
    /// assert_eq!(s[1].formations, vec![t.id("Sand").unwrap(), t.id("Shale").unwrap()]);
    /// // A series that comes back below another is refused.
    /// t.insert(Formation::new("Granite").with_series("Upper")).unwrap();
    /// assert!(t.series().is_err());
    /// ```
    pub fn series(&self) -> Result<Vec<Series>, ValueError> {
        let mut out: Vec<Series> = Vec::new();
        for id in self.stratigraphic_order() {
            let name = &self.formations[id.index()].series;
            match out.last_mut() {
                Some(last) if last.name == *name => last.formations.push(id),
                _ => {
                    if out.iter().any(|s| s.name == *name) {
                        return Err(ValueError::SplitSeries {
                            series: name.clone().unwrap_or_else(|| "(unnamed)".into()),
                            formation: self.formations[id.index()].name.clone(),
                        });
                    }
                    out.push(Series {
                        name: name.clone(),
                        formations: vec![id],
                    });
                }
            }
        }
        Ok(out)
    }

    /// The rock formations (kind `formation`) in stratigraphic order,
    /// youngest first; ties in age keep insertion order.
    pub fn stratigraphic_order(&self) -> Vec<FormationId> {
        let mut ids: Vec<FormationId> = self
            .iter()
            .filter(|(_, f)| f.kind == FormationKind::Formation)
            .map(|(id, _)| id)
            .collect();
        ids.sort_by_key(|id| (self.formations[id.index()].age, id.0));
        ids
    }

    /// The rock formations between `a` and `b` in the stratigraphic column,
    /// both included, in stratigraphic order (youngest first); either may
    /// come first. `Err` names one that is not a rock formation of the
    /// column.
    ///
    /// ```
    /// use terrane::data::{Formation, FormationTable};
    /// let mut t = FormationTable::new();
    /// let ids: Vec<_> = [("A", 3), ("B", 2), ("C", 1)]
    ///     .iter()
    ///     .map(|&(n, age)| t.insert(Formation::new(n).with_age(age)).unwrap())
    ///     .collect();
    /// assert_eq!(t.column_run(ids[0], ids[1]).unwrap().len(), 2);
    /// ```
    pub fn column_run(
        &self,
        a: FormationId,
        b: FormationId,
    ) -> Result<Vec<FormationId>, FormationId> {
        let order = self.stratigraphic_order();
        let pos = |f: FormationId| order.iter().position(|&o| o == f).ok_or(f);
        let (pa, pb) = (pos(a)?, pos(b)?);
        Ok(order[pa.min(pb)..=pa.max(pb)].to_vec())
    }

    /// The formation directly above `id` in the stratigraphic order. For the
    /// youngest formation this is the exterior (air) when the table has one:
    /// a GemPy surface point on the top of the youngest unit lies on the
    /// topographic contact.
    pub fn younger_neighbour(&self, id: FormationId) -> Option<FormationId> {
        let order = self.stratigraphic_order();
        let pos = order.iter().position(|&o| o == id)?;
        if pos > 0 {
            Some(order[pos - 1])
        } else {
            self.exterior()
        }
    }

    /// The formation directly below `id` in the stratigraphic order: GemPy
    /// surface points of a formation lie on its base, the contact with this
    /// neighbour.
    pub fn older_neighbour(&self, id: FormationId) -> Option<FormationId> {
        let order = self.stratigraphic_order();
        let pos = order.iter().position(|&o| o == id)?;
        order.get(pos + 1).copied()
    }

    /// The first formation of kind `exterior`, if any.
    pub fn exterior(&self) -> Option<FormationId> {
        self.iter()
            .find(|(_, f)| f.kind == FormationKind::Exterior)
            .map(|(id, _)| id)
    }
}
