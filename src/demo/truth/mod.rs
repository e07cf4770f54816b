//! Measures of a model against the demo's exact truth (issue 16): the
//! analytic [`Geology`] every observation of the demo is drawn from.
//!
//! [`score`] compares a [`Model`] (raw Voronoi or smoothed) with the truth
//! over the whole box; [`score_section`] on one vertical section, and
//! [`leave_one_section_out`] rebuilds the model without each of the nine
//! sections in turn (with the caller's build) and scores the held-out one.
//! Points are located in the model by exact vertical ray shooting on its
//! faces ([`crate::query::ColumnLocator`]), so the measures are those of
//! the boundaries given. Every sample is seeded: the same model gives the
//! same numbers on any number of threads.
//!
//! * **Misclassified volume**: jittered columns × jittered points per
//!   column in the box, the model's formation against the truth's.
//! * **Contact distance**: area-weighted points on the model's boundaries
//!   between two rock formations, each measured to the true contact of the
//!   same pair. True contacts are sampled by bisecting every change of
//!   formation along lattice lines in x, y and z; the distance is to the
//!   plane through the nearest true samples ([`TrueContacts::distance`]).
//!   Contacts with the air (the topography) are reported apart.
//! * **Spurious contacts**: pairs in contact in the model with no true
//!   sample at all, with their area.
//! * **Topology**: regions per formation and the genus of each
//!   ([`region_genus`]), against the components and genus of each
//!   formation on a lattice of the truth ([`lattice_shapes`]); the model's
//!   `V − E + F − C`.
//!
//! ```
//! use glam::DVec3;
//! use terrane::demo::truth::{score_against, ClosedForm, TruthOptions};
//! # use terrane::data::{Formation, FormationTable, Provenance};
//! # use terrane::discretize::{Rule, Site};
//! # use terrane::geom::Aabb;
//! # use terrane::reconstruct::{reconstruct, Config};
//! # let mut t = FormationTable::new();
//! # let top = t.insert(Formation::new("Top")).unwrap();
//! # let base = t.insert(Formation::new("Base")).unwrap();
//! # let mut sites = Vec::new();
//! # for i in 0..4 { for j in 0..4 { for k in 0..4 {
//! #     let p = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5);
//! #     let f = if k >= 2 { top } else { base };
//! #     sites.push(Site { position: p, formation: f, rule: Rule::Point,
//! #                       observation: Provenance::line("s.csv", 1), side: None });
//! # } } }
//! let bounds = Aabb { min: DVec3::ZERO, max: DVec3::splat(4.0) };
//! # let r = reconstruct(&sites, &t, &bounds, &Config::default()).unwrap();
//! let truth = ClosedForm { bounds, formation: |p: DVec3| Some(if p.z > 2.0 { top } else { base }) };
//! let opts = TruthOptions { columns: 400, points_per_column: 50, ..TruthOptions::default() };
//! let s = score_against(r.model(), &t, &truth, &opts).unwrap();
//! assert_eq!(s.misclassified, 0.0);
//! // Within the bisection tolerance (1e-6 of the diagonal).
//! assert!(s.contacts.unwrap().max < 1e-5);
//! ```

mod sample;
mod table;
mod topo;

pub use sample::{
    area_samples, closest_on_triangle, contact_triangles, line_contacts, pair, region_formation,
    ContactTri, DistanceStats, Pair, Rng, TrueContacts, BISECT_TOL,
};
pub use table::{TruthRow, TruthTable};
pub use topo::{lattice_shapes, region_genus, LatticeShape};

use super::cadomian::{self, Geology, SectionLine};
use crate::data::{FormationId, FormationTable, GeoData};
use crate::geom::Aabb;
use crate::query::{ColumnLocator, QueryError};
use crate::topology::Model;
use glam::{DVec2, DVec3};
use rayon::prelude::*;
use rstar::RTree;
use std::collections::BTreeMap;
use thiserror::Error;

/// What a model is measured against: a box and the formation at every
/// point of it (the exterior row for the air).
pub trait Truth: Sync {
    /// The box, world coordinates.
    fn bounds(&self) -> Aabb;
    /// The formation at world point `p` (`None` outside the box).
    fn formation_at(&self, p: DVec3) -> Option<FormationId>;
}

/// The demo's geology as a [`Truth`] in the demo box, formations of
/// `formations`.
///
/// ```
/// use terrane::demo::{cadomian, truth::{GeologyTruth, Truth}};
/// let g = cadomian::Geology::new(4_000.0);
/// let t = cadomian::formations();
/// let truth = GeologyTruth { geology: &g, formations: &t };
/// let deep = truth.bounds().center() - glam::DVec3::new(0.0, 0.0, 3_000.0);
/// assert!(truth.formation_at(deep).is_some());
/// ```
pub struct GeologyTruth<'a> {
    /// The geology.
    pub geology: &'a Geology,
    /// The table of the ids returned.
    pub formations: &'a FormationTable,
}

impl Truth for GeologyTruth<'_> {
    fn bounds(&self) -> Aabb {
        cadomian::extent().bounds
    }
    fn formation_at(&self, p: DVec3) -> Option<FormationId> {
        self.geology.formation_at(self.formations, p)
    }
}

/// A closed-form truth: a box and a function (see the [module docs](self)).
pub struct ClosedForm<F> {
    /// The box, world coordinates.
    pub bounds: Aabb,
    /// The formation at a point of the box.
    pub formation: F,
}

impl<F: Fn(DVec3) -> Option<FormationId> + Sync> Truth for ClosedForm<F> {
    fn bounds(&self) -> Aabb {
        self.bounds
    }
    fn formation_at(&self, p: DVec3) -> Option<FormationId> {
        let b = &self.bounds;
        let inside = p.cmpge(b.min).all() && p.cmple(b.max).all();
        if inside {
            (self.formation)(p)
        } else {
            None
        }
    }
}

/// Sampling densities of the measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthOptions {
    /// Columns of the misclassified-volume sample (jittered on a grid).
    pub columns: usize,
    /// Points per column (jittered strata).
    pub points_per_column: usize,
    /// Spacing of the lattice lines along which true contacts are sampled
    /// (m); `None`: the box diagonal / 470, about 100 m for the demo.
    pub contact_step: Option<f64>,
    /// Points sampled on the model's contacts.
    pub contact_samples: usize,
    /// Spacing of the truth lattice for components and genus (m); `None`:
    /// the box diagonal / 235, about 200 m for the demo.
    pub topology_step: Option<f64>,
    /// Points of the misclassified fraction in a section (jittered grid).
    pub section_points: usize,
    /// Seed of every sample.
    pub seed: u64,
}

impl Default for TruthOptions {
    fn default() -> Self {
        TruthOptions {
            columns: 10_000,
            points_per_column: 100,
            contact_step: None,
            contact_samples: 50_000,
            topology_step: None,
            section_points: 40_000,
            seed: 0x7275_7468,
        }
    }
}

impl TruthOptions {
    fn contact_step(&self, b: &Aabb) -> f64 {
        self.contact_step.unwrap_or(b.diagonal() / 470.0)
    }
    fn topology_step(&self, b: &Aabb) -> f64 {
        self.topology_step.unwrap_or(b.diagonal() / 235.0)
    }
}

/// Why a model could not be measured.
#[derive(Debug, Error)]
pub enum TruthError<E: std::error::Error + 'static = std::convert::Infallible> {
    /// Point location could not be prepared on the model.
    #[error(transparent)]
    Query(#[from] QueryError),
    /// The caller's build failed for a held-out section.
    #[error("building the model without section {section}: {source}")]
    Build {
        /// The section (1–9).
        section: usize,
        /// Why.
        source: E,
    },
}

/// One pair of formations in contact in the model.
#[derive(Clone, Debug, PartialEq)]
pub struct PairScore {
    /// The pair.
    pub pair: Pair,
    /// Area of the model's contact (km²).
    pub area_km2: f64,
    /// True contact samples of the pair (0: the contact is spurious).
    pub true_samples: usize,
    /// Distances of the model's points to the true contact.
    pub distance: Option<DistanceStats>,
}

/// Shape of one formation: in the model and in the truth.
#[derive(Clone, Debug, PartialEq)]
pub struct FormationShape {
    /// The formation.
    pub formation: FormationId,
    /// Its name.
    pub name: String,
    /// Genus of each closed shell of each of its regions in the model
    /// (`None`: not a closed surface); one entry per region.
    pub model_regions: Vec<Vec<Option<u32>>>,
    /// Components and Euler characteristic on the truth lattice.
    pub truth: LatticeShape,
}

impl FormationShape {
    /// Regions of the formation in the model.
    pub fn regions(&self) -> usize {
        self.model_regions.len()
    }

    /// As many regions as the truth has components, each one closed
    /// shell, their genera summing to the truth's?
    pub fn matches_truth(&self) -> bool {
        let shells_ok = self.model_regions.iter().all(|s| s.len() == 1);
        let g: Option<i64> = self
            .model_regions
            .iter()
            .flatten()
            .map(|g| g.map(i64::from))
            .sum();
        shells_ok && self.regions() == self.truth.components && g == Some(self.truth.genus())
    }

    /// Is every region a single closed shell of genus 0 (a ball)?
    pub fn all_balls(&self) -> bool {
        self.model_regions.iter().all(|s| s == &vec![Some(0)])
    }
}

/// The measures of one model against the truth.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthScore {
    /// Points of the misclassified-volume sample inside the box.
    pub volume_samples: usize,
    /// Fraction of them whose formation in the model is not the truth's.
    pub misclassified: f64,
    /// Distances from the model's rock–rock contacts to the true ones.
    pub contacts: Option<DistanceStats>,
    /// The same for the contacts with the air (the topography).
    pub air_contacts: Option<DistanceStats>,
    /// Every pair in contact in the model (air pairs included).
    pub pairs: Vec<PairScore>,
    /// Pairs in contact in the truth (with true samples).
    pub true_pairs: Vec<(Pair, usize)>,
    /// The shape of each rock formation.
    pub shapes: Vec<FormationShape>,
    /// The model's `V − E + F − H − C`.
    pub euler: i64,
}

impl TruthScore {
    /// Pairs in contact in the model with no true contact: `(pair, km²)`.
    pub fn spurious(&self) -> Vec<(Pair, f64)> {
        self.pairs
            .iter()
            .filter(|p| p.true_samples == 0)
            .map(|p| (p.pair, p.area_km2))
            .collect()
    }

    /// The score of a pair, if in contact in the model.
    pub fn pair(&self, a: FormationId, b: FormationId) -> Option<&PairScore> {
        self.pairs.iter().find(|p| p.pair == pair(a, b))
    }

    /// True contact samples of a pair.
    pub fn true_samples(&self, a: FormationId, b: FormationId) -> usize {
        let p = pair(a, b);
        self.true_pairs.iter().find(|x| x.0 == p).map_or(0, |x| x.1)
    }
}

/// The formation the model puts at each point (`None` outside the box).
fn model_formations(
    model: &Model,
    loc: &ColumnLocator,
    exterior: Option<FormationId>,
    points: &[DVec3],
) -> Vec<Option<FormationId>> {
    loc.locate(points)
        .into_iter()
        .map(|r| r.and_then(|r| region_formation(model, exterior, r)))
        .collect()
}

/// Scores `model` (formations of `formations`) against the demo's
/// `geology` in the demo box (see the [module docs](self)).
///
/// ```no_run
/// use terrane::demo::{cadomian, pipeline, truth};
/// let res = cadomian::SMALL_RESOLUTION;
/// let data = cadomian::data(res);
/// let opts = pipeline::Options { smooth: None, ..pipeline::Options::default() };
/// let m = pipeline::build_model(&data, &cadomian::config(res), &opts).unwrap();
/// let s = truth::score(&m, &data.formations, &cadomian::Geology::new(res), &truth::TruthOptions::default()).unwrap();
/// assert!(s.misclassified < 0.5);
/// ```
pub fn score(
    model: &Model,
    formations: &FormationTable,
    geology: &Geology,
    opts: &TruthOptions,
) -> Result<TruthScore, TruthError> {
    score_against(
        model,
        formations,
        &GeologyTruth {
            geology,
            formations,
        },
        opts,
    )
}

/// [`score`] against any [`Truth`].
pub fn score_against(
    model: &Model,
    formations: &FormationTable,
    truth: &dyn Truth,
    opts: &TruthOptions,
) -> Result<TruthScore, TruthError> {
    let b = truth.bounds();
    let exterior = formations.exterior();
    let loc = ColumnLocator::new(model, &b)?;
    let (volume_samples, misclassified) = misclassified_volume(model, &loc, exterior, truth, opts);

    let step = opts.contact_step(&b);
    let true_contacts = TrueContacts::sample(truth, step);
    let tris = contact_triangles(model, exterior, true_contacts.centre);
    let is_air = |p: Pair| Some(p.0) == exterior || Some(p.1) == exterior;
    let mut all: Vec<(Pair, ContactTri)> = Vec::new();
    for (p, ts) in &tris {
        all.extend(ts.iter().map(|t| (*p, *t)));
    }
    let flat: Vec<ContactTri> = all.iter().map(|x| x.1).collect();
    let samples = area_samples(&flat, opts.contact_samples, opts.seed ^ 0xC0);
    let measured: Vec<(Pair, Option<f64>)> = samples
        .par_iter()
        .map(|&(k, x)| {
            let p = all[k].0;
            (p, true_contacts.distance(p, x + true_contacts.centre))
        })
        .collect();
    let mut by: BTreeMap<Pair, Vec<f64>> = BTreeMap::new();
    let (mut rock, mut air) = (Vec::new(), Vec::new());
    for (p, d) in measured {
        if let Some(d) = d {
            by.entry(p).or_default().push(d);
            if is_air(p) {
                air.push(d);
            } else {
                rock.push(d);
            }
        }
    }
    let pairs = tris
        .iter()
        .map(|(p, ts)| PairScore {
            pair: *p,
            area_km2: ts.iter().map(ContactTri::area).sum::<f64>() / 1e6,
            true_samples: true_contacts.count(*p),
            distance: by.remove(p).and_then(DistanceStats::of),
        })
        .collect();
    let true_pairs = true_contacts
        .pairs
        .iter()
        .map(|(p, t)| (*p, t.size()))
        .collect();

    let lattice = lattice_shapes(truth, opts.topology_step(&b));
    let shapes = formations
        .iter()
        .filter(|(id, _)| Some(*id) != exterior)
        .filter_map(|(id, f)| {
            let regions = model.regions_of_formation(id);
            let truth = lattice.get(&id).copied().unwrap_or_default();
            if regions.is_empty() && truth.components == 0 {
                return None;
            }
            Some(FormationShape {
                formation: id,
                name: f.name.clone(),
                model_regions: regions
                    .iter()
                    .map(|&r| region_genus(&model.topology, r))
                    .collect(),
                truth,
            })
        })
        .collect();
    Ok(TruthScore {
        volume_samples,
        misclassified,
        contacts: DistanceStats::of(rock),
        air_contacts: DistanceStats::of(air),
        pairs,
        true_pairs,
        shapes,
        euler: model.topology.euler_summary().box_characteristic(),
    })
}

/// `(points inside the box, misclassified fraction)` of the jittered
/// columns × strata sample.
fn misclassified_volume(
    model: &Model,
    loc: &ColumnLocator,
    exterior: Option<FormationId>,
    truth: &dyn Truth,
    opts: &TruthOptions,
) -> (usize, f64) {
    let b = truth.bounds();
    let s = b.size();
    let nx = ((opts.columns as f64 * s.x / s.y).sqrt().round() as usize).max(1);
    let ny = (opts.columns / nx).max(1);
    let nz = opts.points_per_column.max(1);
    let counts: Vec<(usize, usize)> = (0..nx * ny)
        .into_par_iter()
        .map(|c| {
            let mut r = Rng::new(opts.seed, c as u64);
            let (i, j) = (c % nx, c / nx);
            let x = b.min.x + (i as f64 + r.unit()) * s.x / nx as f64;
            let y = b.min.y + (j as f64 + r.unit()) * s.y / ny as f64;
            let zs: Vec<f64> = (0..nz)
                .map(|k| b.min.z + (k as f64 + r.unit()) * s.z / nz as f64)
                .collect();
            let regions = loc.locate_column(x, y, &zs);
            let mut n = (0, 0);
            for (&z, reg) in zs.iter().zip(regions) {
                let t = truth.formation_at(DVec3::new(x, y, z));
                if t.is_none() {
                    continue;
                }
                n.0 += 1;
                let m = reg.and_then(|r| region_formation(model, exterior, r));
                if m != t {
                    n.1 += 1;
                }
            }
            n
        })
        .collect();
    let (n, bad) = counts.iter().fold((0, 0), |a, c| (a.0 + c.0, a.1 + c.1));
    (n, if n == 0 { 0.0 } else { bad as f64 / n as f64 })
}

/// The measures of a model on one vertical section.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionScore {
    /// The section.
    pub line: SectionLine,
    /// Distances from the true rock–rock contacts of the section plane to
    /// the model's contacts of the same pair.
    pub contacts: Option<DistanceStats>,
    /// True contact samples whose pair has no contact in the model.
    pub missing: usize,
    /// Fraction of the section's points with the wrong formation.
    pub misclassified: f64,
}

/// Scores `model` on the vertical section `line` (from `start` to `end`,
/// the whole height of the truth's box): true contacts sampled by
/// bisection along horizontal and vertical lines of the plane, each
/// measured to the nearest model triangle between the same pair; and the
/// misclassified fraction of a jittered grid of the plane.
pub fn score_section(
    model: &Model,
    formations: &FormationTable,
    truth: &dyn Truth,
    line: &SectionLine,
    opts: &TruthOptions,
) -> Result<SectionScore, TruthError> {
    let b = truth.bounds();
    let exterior = formations.exterior();
    let loc = ColumnLocator::new(model, &b)?;
    let step = opts.contact_step(&b);
    let (zmin, zmax) = (b.min.z, b.max.z);
    let length = (line.end - line.start).length();
    let at = |s: f64, z: f64| -> DVec3 {
        let m: DVec2 = line.start + (line.end - line.start) * (s / length.max(f64::MIN_POSITIVE));
        m.extend(z)
    };
    let (ns, nz) = (
        ((length / step).ceil() as usize).max(1),
        (((zmax - zmin) / step).ceil() as usize).max(1),
    );
    let mut lines: Vec<(DVec3, DVec3)> = (0..nz)
        .map(|k| {
            let z = zmin + (k as f64 + 0.5) * (zmax - zmin) / nz as f64;
            (at(0.0, z), at(length, z))
        })
        .collect();
    lines.extend((0..ns).map(|i| {
        let s = (i as f64 + 0.5) * length / ns as f64;
        (at(s, zmin), at(s, zmax))
    }));
    let found: Vec<(Pair, DVec3)> = lines
        .par_iter()
        .flat_map_iter(|&(a, c)| line_contacts(truth, a, c, step, BISECT_TOL * b.diagonal()))
        .collect();
    let centre = b.center();
    let trees: BTreeMap<Pair, RTree<ContactTri>> = contact_triangles(model, exterior, centre)
        .into_iter()
        .map(|(p, t)| (p, RTree::bulk_load(t)))
        .collect();
    let is_air = |p: Pair| Some(p.0) == exterior || Some(p.1) == exterior;
    let measured: Vec<Option<f64>> = found
        .par_iter()
        .filter(|(p, _)| !is_air(*p))
        .map(|(p, x)| {
            let q = (*x - centre).to_array();
            trees.get(p).and_then(|t| t.nearest_neighbor(&q)).map(|t| {
                (closest_on_triangle(DVec3::from_array(q), t.p) - DVec3::from_array(q)).length()
            })
        })
        .collect();
    let missing = measured.iter().filter(|d| d.is_none()).count();
    let contacts = DistanceStats::of(measured.into_iter().flatten().collect());

    // A jittered grid of the plane, the same aspect as the section.
    let n = opts.section_points.max(1) as f64;
    let gs = ((n * length / (zmax - zmin)).sqrt().round() as usize).max(1);
    let gz = ((n / gs as f64).round() as usize).max(1);
    let points: Vec<DVec3> = (0..gs * gz)
        .map(|c| {
            let mut r = Rng::new(opts.seed ^ 0x5EC7, c as u64);
            let (i, k) = (c % gs, c / gs);
            at(
                (i as f64 + r.unit()) * length / gs as f64,
                zmin + (k as f64 + r.unit()) * (zmax - zmin) / gz as f64,
            )
        })
        .collect();
    let model_f = model_formations(model, &loc, exterior, &points);
    let (mut inside, mut bad) = (0usize, 0usize);
    for (p, m) in points.iter().zip(model_f) {
        let t = truth.formation_at(*p);
        if t.is_some() {
            inside += 1;
            bad += usize::from(m != t);
        }
    }
    Ok(SectionScore {
        line: *line,
        contacts,
        missing,
        misclassified: if inside == 0 {
            0.0
        } else {
            bad as f64 / inside as f64
        },
    })
}

/// The demo data without the traces drawn on `line` (and nothing else).
///
/// ```
/// use terrane::demo::{cadomian, truth};
/// let data = cadomian::data(cadomian::SMALL_RESOLUTION);
/// let line = cadomian::section_lines()[4];
/// let less = truth::without_section(&data, &line);
/// assert!(less.traces.len() < data.traces.len());
/// assert!(less.traces.iter().all(|t| !line.holds(&t.support)));
/// ```
pub fn without_section(data: &GeoData, line: &SectionLine) -> GeoData {
    let mut d = data.clone();
    d.traces.retain(|t| !line.holds(&t.support));
    d
}

/// The held-out scores of the nine sections.
#[derive(Clone, Debug, PartialEq)]
pub struct HeldOut {
    /// Section `i + 1` scored on the model built without it.
    pub sections: Vec<SectionScore>,
}

impl HeldOut {
    /// Mean over sections of the misclassified fraction in the section.
    pub fn mean_misclassified(&self) -> f64 {
        self.sections.iter().map(|s| s.misclassified).sum::<f64>()
            / self.sections.len().max(1) as f64
    }

    /// Mean over sections of the median contact distance (m); sections
    /// with no measured contact are left out.
    pub fn mean_median(&self) -> Option<f64> {
        let m: Vec<f64> = self
            .sections
            .iter()
            .filter_map(|s| s.contacts.map(|c| c.median))
            .collect();
        (!m.is_empty()).then(|| m.iter().sum::<f64>() / m.len() as f64)
    }

    /// The largest 90th percentile of the sections' contact distances (m).
    pub fn worst_p90(&self) -> Option<f64> {
        self.sections
            .iter()
            .filter_map(|s| s.contacts.map(|c| c.p90))
            .reduce(f64::max)
    }

    /// True contact samples of all sections with no model contact of
    /// their pair.
    pub fn missing(&self) -> usize {
        self.sections.iter().map(|s| s.missing).sum()
    }
}

/// Leave-one-section-out: for each of the nine sections, the demo data
/// at `resolution` without that section's traces is given to `build`
/// (the caller decides how a model is made: raw, smoothed, …), and the
/// section is scored on the result against the geology.
///
/// ```no_run
/// use terrane::demo::{cadomian, pipeline, truth};
/// let res = cadomian::SMALL_RESOLUTION;
/// let opts = pipeline::Options { smooth: None, ..pipeline::Options::default() };
/// let build = |d: &terrane::data::GeoData| pipeline::build_model(d, &cadomian::config(res), &opts);
/// let h = truth::leave_one_section_out(res, &truth::TruthOptions::default(), &build).unwrap();
/// assert_eq!(h.sections.len(), 9);
/// ```
pub fn leave_one_section_out<E: std::error::Error + 'static>(
    resolution: f64,
    opts: &TruthOptions,
    build: &dyn Fn(&GeoData) -> Result<Model, E>,
) -> Result<HeldOut, TruthError<E>> {
    let data = cadomian::data(resolution);
    let geology = Geology::new(resolution);
    let truth = GeologyTruth {
        geology: &geology,
        formations: &data.formations,
    };
    let mut sections = Vec::new();
    for (i, line) in cadomian::section_lines().iter().enumerate() {
        let model = build(&without_section(&data, line)).map_err(|source| TruthError::Build {
            section: i + 1,
            source,
        })?;
        let s =
            score_section(&model, &data.formations, &truth, line, opts).map_err(|e| match e {
                TruthError::Query(q) => TruthError::Query(q),
                TruthError::Build { source, .. } => match source {},
            })?;
        sections.push(s);
    }
    Ok(HeldOut { sections })
}
