//! Interpolated contact sites: site pairs generated *between* the data,
//! along the horizons of an implicit field fitted to all of them.
//!
//! The 2001 method only places sites where a contact was observed; between
//! sparse sections the nearest-site rule then draws saw teeth, V-shaped
//! spikes and pinched-out layers. Courrioux et al. (2001, §5) name the cure:
//! discretisation that respects geological hypotheses (layer continuity,
//! smoothly varying thickness). This rule does it in three steps:
//!
//! 1. **Field** ([`field`]): one scalar field for the conformable series
//!    (every rock formation in stratigraphic order; a contact between
//!    formations that are not consecutive in the order, such as an
//!    intrusion, is not part of it). The observed site pairs are its data:
//!    each pair's midpoint is a value constraint on its horizon's level; a
//!    pair placed along a measured orientation (rule (d), surfaces, PCA
//!    normals) and every orientation of a series formation are gradient
//!    constraints pointing to younger rock (polarity from the stratigraphic
//!    order). Fault surfaces cut the field's smoothness, and a datum whose
//!    stencil reaches across a fault is left to its observed sites.
//!    Faults given as points and orientations get their own field first
//!    ([`fault`]): their surface is discretised as fault site pairs as far
//!    as the fault's data reach, and cuts the series' field likewise.
//! 2. **Horizons** ([`sample`]): points where φ equals each level, on
//!    lattice lines at the model's step (`[discretize] step`, else 1/50 of
//!    the box diagonal; not the sources' own steps: sparse data are where
//!    pairs between the data are needed most).
//! 3. **Pairs**: each horizon point becomes a pair at ±δ along the field's
//!    gradient, the younger formation on the younging side, with δ growing
//!    with the distance to the nearest observation (rule (e): the farther
//!    from data, the less certain). A point is dropped where the data
//!    already speak or the field must not: above the topography, outside
//!    the box, near a fault, within [`Config::exclusion`] steps of an
//!    observed contact, or where a generated site's nearest observed
//!    contact site lies within [`Config::agreement`] steps and is of
//!    another formation, or its nearest observed site of any kind (a map's
//!    ground, a drill hole's interval) lies within 2δ and is of another
//!    formation (the data win over the field).
//!
//! `interpolate = false` in `[discretize]` skips all of this and gives
//! exactly the sites of the 2001 method.

pub mod fault;
pub mod field;
pub mod sample;
mod series;

use glam::DVec3;
use rstar::primitives::GeomWithData;
use rstar::RTree;

use super::{Ctx, Rule, Side, Site};
use crate::data::{FormationId, FormationKind, Provenance, SurfaceKind};
use crate::geom::{Aabb, LocalFrame};
use field::{GradientConstraint, Grid, GridSpec, ScalarField, ValueConstraint, Weights};
use sample::{Terrain, Triangles};
use series::{Column, Fields, SeriesField};

/// Parameters of the interpolation rule (`[discretize]` keys in brackets).
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Generate interpolated contact sites (`interpolate`, default true).
    pub enabled: bool,
    /// Largest grid node count of the field (`interpolation_nodes`).
    pub max_nodes: usize,
    /// Wanted node spacing of the field's grid, in steps (the node count
    /// bound may coarsen it).
    pub grid_spacing: f64,
    /// Weight of the field's smoothness against its data (the weight of
    /// `∫‖Hφ‖²/step` against misfits in steps: independent of the grid).
    /// The default, 0.03, was chosen on the 1000 m demo: its
    /// leave-one-section-out median contact distance is 104–106 m from
    /// 0.01 to 0.05, 109 m at 0.07, 113 m at 0.1 (at 0.003 the field
    /// overfits between the data: 145 m; at 0.3 it flattens the horizons:
    /// 131 m). The smoothed demo remeshed to 1000 m meshes with TetGen at
    /// quality 1.4 without the Steiner cap at 0.03, not at 0.05, 0.07 or
    /// 0.1; but at 0.05 and below the Saint-Malo migmatites have a handle
    /// that the truth does not have (genus 2, truth 1).
    pub smoothness: f64,
    /// Samples closer than this many steps to an observed site are left
    /// to the observations.
    pub exclusion: f64,
    /// Radius, in steps, within which a generated site must agree with the
    /// formation of its nearest observed site.
    pub agreement: f64,
    /// Growth of δ with the distance to the nearest observation (δ = δ₀ +
    /// growth · distance).
    pub delta_growth: f64,
    /// Largest δ of a generated pair, as a fraction of the step (a pair
    /// must stay narrower than the spacing of its neighbours).
    pub max_delta_fraction: f64,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            enabled: true,
            max_nodes: 12_000,
            grid_spacing: 0.5,
            smoothness: 0.03,
            exclusion: 0.75,
            agreement: 2.0,
            delta_growth: 0.05,
            max_delta_fraction: 0.3,
        }
    }
}

/// What the rule did, for the sites report.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// Grid nodes per axis and spacing of the field.
    pub grid: Option<([usize; 3], DVec3)>,
    /// Value and gradient constraints.
    pub constraints: (usize, usize),
    /// Per horizon: younger and older formation, level, RMS misfit of its
    /// value constraints (user units), generated pairs.
    pub horizons: Vec<HorizonReport>,
    /// Samples dropped: outside the box or above the topography, near a
    /// fault, near data, disagreeing with data.
    pub dropped: Dropped,
    /// Observed pairs without a measured orientation turned to the
    /// field's gradient.
    pub reoriented: usize,
    /// Exterior sites put 2δ above the observed pairs of map contact
    /// traces.
    pub air_caps: usize,
    /// Why the rule made nothing, when it did not run.
    pub note: Option<String>,
    /// Series that were not interpolated (when others were), and why.
    pub series_notes: Vec<String>,
    /// Faults interpolated from their points and orientations.
    pub faults: Vec<fault::FaultReport>,
    /// Faults named by points that could not be interpolated, and why.
    pub fault_notes: Vec<String>,
}

/// One horizon of the report.
#[derive(Clone, Debug, PartialEq)]
pub struct HorizonReport {
    /// Younger formation (plus side).
    pub younger: FormationId,
    /// Older formation (minus side); for an unconformity, the youngest
    /// formation of the next older series (the pairs take the older
    /// formation found below it).
    pub older: FormationId,
    /// Whether the horizon is the base of its series: an erosional
    /// unconformity on the older series.
    pub unconformity: bool,
    /// Level of the field.
    pub level: f64,
    /// Value constraints on it.
    pub data: usize,
    /// RMS of φ − level at its data (user units: the field is in metres
    /// of stratigraphic thickness).
    pub rms: f64,
    /// Pairs generated along it.
    pub pairs: usize,
}

/// Counts of dropped horizon samples by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Dropped {
    /// Outside the box or above the topography.
    pub outside: usize,
    /// Within half a step of a fault.
    pub fault: usize,
    /// Within [`Config::exclusion`] steps of an observed site.
    pub near_data: usize,
    /// A site would contradict the formation of nearby data.
    pub disagree: usize,
    /// A site would lie outside the horizon's series: eroded by a younger
    /// series' base, or below its own series' base (or, for a base, no
    /// older formation is known there).
    pub eroded: usize,
}

/// The observed contact pairs of the series: indices into the sites.
type Pair = [usize; 2];

/// The constraints of one series' field.
#[derive(Default)]
struct SeriesData {
    values: Vec<ValueConstraint>,
    gradients: Vec<GradientConstraint>,
    /// The horizon `k` of each of the field's levels, in order of first
    /// datum.
    horizons: Vec<usize>,
}

impl SeriesData {
    /// The level index of horizon `k`, added on first use.
    fn horizon(&mut self, k: usize) -> usize {
        match self.horizons.iter().position(|&h| h == k) {
            Some(h) => h,
            None => {
                self.horizons.push(k);
                self.horizons.len() - 1
            }
        }
    }
}

/// Generates interpolated pairs from the observed `sites` and their
/// `pairs` (indices of the two sites across a contact).
pub(crate) fn generate(
    ctx: &Ctx,
    sites: &mut [Site],
    pairs: &[Pair],
    bbox: &crate::data::ModelExtent,
) -> (Vec<Site>, Report) {
    let mut report = Report::default();
    let cfg = &ctx.cfg.interpolation;
    let column = match Column::new(ctx.formations) {
        Ok(c) => c,
        Err(e) => {
            report.note = Some(format!("not interpolated: {e}"));
            return (Vec::new(), report);
        }
    };
    let order = &column.order;
    let frame = LocalFrame {
        origin: bbox.bounds.center().round(),
    };
    let b = Aabb {
        min: frame.to_local(bbox.bounds.min),
        max: frame.to_local(bbox.bounds.max),
    };
    // The model's resolution, not the data's sampling step: between sparse
    // sections is where the generated pairs are needed.
    let step = ctx.cfg.step.unwrap_or(ctx.default_step);
    let delta0 = ctx.cfg.delta.unwrap_or_else(|| {
        super::thickness::default_delta(
            step,
            ctx.cfg.delta_fraction,
            ctx.thinnest.map(|t| t.thickness),
        )
    });

    // Horizon k lies between order[k] (younger) and order[k + 1], or is
    // the base of its series ([`series`]); each series collects its own.
    let mut data: Vec<SeriesData> = (0..column.len()).map(|_| SeriesData::default()).collect();
    for &[a, c] in pairs {
        let (sa, sc) = (&sites[a], &sites[c]);
        let (Some(ra), Some(rc)) = (column.rank(sa.formation), column.rank(sc.formation)) else {
            continue;
        };
        let Some((s, k)) = column.horizon(ra, rc) else {
            continue;
        };
        let d = &mut data[s];
        let h = d.horizon(k);
        let (young, old) = if ra < rc { (sa, sc) } else { (sc, sa) };
        let (py, po) = (frame.to_local(young.position), frame.to_local(old.position));
        let delta = 0.5 * (py - po).length();
        d.values.push(ValueConstraint {
            position: 0.5 * (py + po),
            horizon: h,
            weight: (delta0 / delta.max(1e-300)).clamp(0.1, 1.0),
        });
        if matches!(sa.rule, Rule::Oriented | Rule::Surface | Rule::PointCloud) && delta > 0.0 {
            d.gradients.push(GradientConstraint {
                position: 0.5 * (py + po),
                younging: (py - po) / (2.0 * delta),
                weight: 1.0,
            });
        }
    }
    for o in &ctx.data.orientations {
        if let Some(s) = column.orientation_series(&o.target) {
            if o.position.is_finite() {
                data[s].gradients.push(GradientConstraint {
                    position: frame.to_local(o.position),
                    younging: o.attitude.younging(),
                    weight: 1.0,
                });
            }
        }
    }
    report.constraints = data.iter().fold((0, 0), |(v, g), d| {
        (v + d.values.len(), g + d.gradients.len())
    });
    let terrain = terrain(ctx, &frame);
    let mut out = air_caps(ctx, sites, pairs, terrain.is_some());
    report.air_caps = out.len();

    let grid = Grid::covering(
        &b,
        GridSpec {
            spacing: cfg.grid_spacing * step,
            max_nodes: cfg.max_nodes,
        },
    );
    let weights = Weights {
        smoothness: cfg.smoothness,
        length: Some(step),
        ..Weights::default()
    };
    // A pair's site `q`, δ from its surface, must be inside the box and
    // below the ground with room for the map's air sites.
    let inside = |q: DVec3, delta: f64| {
        (0..3).all(|a| q[a] > b.min[a] + delta0 && q[a] < b.max[a] - delta0)
            && terrain
                .as_ref()
                .and_then(|t| t.elevation(q.x, q.y))
                .is_none_or(|z| q.z < z - 2.0 * delta0 - delta)
    };
    let grow = |d_obs: f64| (delta0 + cfg.delta_growth * d_obs).min(cfg.max_delta_fraction * step);
    let faults = Triangles::new(fault_triangles(ctx, &frame));
    // A fault trace within a step of an interpreted fault surface along
    // most of its length is that surface's outcrop.
    let on_surface = |pts: &[DVec3]| {
        let near = pts.iter().filter(|&&p| faults.within(p, step)).count();
        !faults.is_empty() && near as f64 >= 0.8 * pts.len() as f64
    };
    let (point_faults, notes) = fault::fault_surfaces(
        ctx.data,
        &frame,
        (&grid, &b),
        terrain.as_ref(),
        &on_surface,
        step,
        weights,
    );
    report.fault_notes = notes;
    let (fault_sites, fault_reports) = fault::fault_pairs(
        &point_faults,
        sites,
        (&frame, &b, ctx.undetermined),
        (step, cfg.exclusion * step),
        &grow,
        &inside,
    );
    out.extend(fault_sites);
    report.faults = fault_reports;

    let cut =
        |p: DVec3, q: DVec3| faults.crosses(p, q) || point_faults.iter().any(|f| f.crosses(p, q));
    let mut fields: Vec<Option<SeriesField>> = Vec::with_capacity(data.len());
    let mut notes = Vec::new();
    for (s, d) in data.iter().enumerate() {
        let who = if column.len() == 1 {
            "the series".to_string()
        } else {
            format!("series `{}`", column.name(s))
        };
        if d.values.len() < 3 || d.gradients.is_empty() {
            notes.push(format!(
                "not interpolated: {who} has {} contact pair(s) and {} orientation(s); the field needs at least 3 contacts and 1 orientation (dips on traces, orientation files)",
                d.values.len(),
                d.gradients.len()
            ));
            fields.push(None);
            continue;
        }
        match field::solve(
            grid.clone(),
            d.horizons.len(),
            &d.values,
            &d.gradients,
            weights,
            &cut,
        ) {
            Ok(f) => {
                report
                    .horizons
                    .extend(horizon_reports(&f, &d.values, &d.horizons, &column));
                fields.push(Some(SeriesField {
                    field: f,
                    horizons: d.horizons.clone(),
                }));
            }
            Err(e) => {
                let e = e.to_string();
                notes.push(if column.len() == 1 {
                    format!("not interpolated: {e}")
                } else {
                    format!("not interpolated: {who}: {e}")
                });
                fields.push(None);
            }
        }
    }
    let fields = Fields {
        column: &column,
        fields,
    };
    if fields.fields.iter().all(Option::is_none) {
        report.note = Some(notes.join("; "));
        return (out, report);
    }
    report.series_notes = notes;
    report.grid = Some((grid.n, grid.h));
    report.reoriented = reorient(sites, pairs, &fields, &frame);

    let observed = ObservedSites::new(sites.iter(), &frame, ctx);
    // Only contacts exclude: the map's ground sites and a drill hole's
    // interior sites say which formation is there, not where a contact is.
    // (A map pair has the air on one side: its ground site is not a contact.)
    let rock = |i: usize| {
        ctx.formations
            .get(sites[i].formation)
            .is_some_and(|x| x.kind == FormationKind::Formation)
    };
    let contact_sites = pairs
        .iter()
        .filter(|&&[a, c]| rock(a) && rock(c))
        .flatten()
        .map(|&i| &sites[i]);
    let contacts = ObservedSites::new(contact_sites, &frame, ctx);
    // Each series' horizons, in series order; `first` is the index of the
    // series' first horizon in the report.
    let mut first = 0;
    for (s, sf) in fields.fields.iter().enumerate() {
        let Some(sf) = sf else { continue };
        let this = first;
        first += sf.horizons.len();
        for hp in sample::horizon_points(&sf.field, &b, step) {
            let k = sf.horizons[hp.horizon];
            let base = column.is_base(k);
            let p = hp.position;
            let d_obs = contacts.nearest_distance(p);
            if d_obs < cfg.exclusion * step {
                report.dropped.near_data += 1;
                continue;
            }
            let delta = grow(d_obs);
            let (plus, minus) = (p + hp.younging * delta, p - hp.younging * delta);
            if !inside(plus, delta) || !inside(minus, delta) {
                report.dropped.outside += 1;
                continue;
            }
            let near_fault =
                |r: f64| faults.within(p, r) || point_faults.iter().any(|f| f.within(p, r));
            if near_fault(0.5 * step) {
                report.dropped.fault += 1;
                continue;
            }
            // Both sites clearly in the series (a base's lower site below
            // it, in the older series' formation there), at least δ from
            // every other surface that decides: nothing is made where a
            // younger series eroded the horizon.
            let young = order[k];
            let old = if base {
                fields
                    .formation_below(minus, s, delta)
                    .filter(|_| fields.within(minus, s, delta, true))
            } else {
                Some(order[k + 1]).filter(|_| fields.within(minus, s, delta, false))
            };
            let Some(old) = old.filter(|_| fields.within(plus, s, delta, base)) else {
                report.dropped.eroded += 1;
                continue;
            };
            // Against contacts within the agreement radius (the field must not
            // cross an observed contact nearby), against any other datum (a
            // map's ground, a drill hole's interval) only at the pair itself.
            let agrees = |q: DVec3, f: FormationId| {
                contacts.agrees(q, f, cfg.agreement * step) && observed.agrees(q, f, 2.0 * delta)
            };
            if !agrees(plus, young) || !agrees(minus, old) {
                report.dropped.disagree += 1;
                continue;
            }
            report.horizons[this + hp.horizon].pairs += 1;
            let name = format!(
                "{} / {}",
                ctx.formations.get(young).map_or("?", |f| f.name.as_str()),
                ctx.formations.get(old).map_or("?", |f| f.name.as_str())
            );
            let provenance = Provenance {
                file: "interpolated".into(),
                line: None,
                object: Some(name),
                source: None,
            };
            for (q, formation, side) in [(plus, young, Side::Plus), (minus, old, Side::Minus)] {
                out.push(Site {
                    position: frame.to_world(q),
                    formation,
                    rule: Rule::Interpolated,
                    observation: provenance.clone(),
                    side: Some(side),
                });
            }
        }
    }
    (out, report)
}

/// An exterior site 2δ above the midpoint of every observed pair of a map
/// contact trace, when the project has a topography. The trace's sites lie
/// on the topography and the map rule's air sites δ above it are a step
/// apart, so without a cap the cell of a trace site reaches up to about
/// `(step²/4 + δ²)/2δ` into the air (1.3 km at a 1 km step and δ = 100 m):
/// the needles of rock through the topography of the 2001 method. With the
/// cap it stops δ above the ground.
fn air_caps(ctx: &Ctx, sites: &[Site], pairs: &[Pair], topography: bool) -> Vec<Site> {
    if !topography {
        return Vec::new();
    }
    let map_traces: std::collections::HashSet<&Provenance> = ctx
        .data
        .traces
        .iter()
        .filter(|t| t.support == crate::data::Support::Map)
        .map(|t| &t.provenance)
        .collect();
    let rock = |i: usize| {
        ctx.formations
            .get(sites[i].formation)
            .is_some_and(|x| x.kind == FormationKind::Formation)
    };
    pairs
        .iter()
        .filter(|&&[a, c]| rock(a) && rock(c) && map_traces.contains(&sites[a].observation))
        .map(|&[a, c]| {
            let (pa, pc) = (sites[a].position, sites[c].position);
            let delta = 0.5 * (pa - pc).length();
            Site {
                position: 0.5 * (pa + pc) + DVec3::Z * (2.0 * delta),
                formation: ctx.exterior,
                rule: Rule::Map,
                observation: sites[a].observation.clone(),
                side: None,
            }
        })
        .collect()
}

/// Turns each observed pair of the series that no orientation controls
/// (rule (b): offset within the map or section, normal to the trace, which
/// makes a vertical contact below a map trace) to the field's gradient at
/// its midpoint: rule (d) with the interpolated dip. The midpoint and δ
/// stay, so the contact stays where it was observed.
fn reorient(sites: &mut [Site], pairs: &[Pair], fields: &Fields, frame: &LocalFrame) -> usize {
    let column = fields.column;
    let mut n = 0;
    for &[a, c] in pairs {
        if sites[a].rule != Rule::Trace || sites[c].rule != Rule::Trace {
            continue;
        }
        let (Some(ra), Some(rc)) = (
            column.rank(sites[a].formation),
            column.rank(sites[c].formation),
        ) else {
            continue;
        };
        let Some(f) = column
            .horizon(ra, rc)
            .and_then(|(s, _)| fields.fields[s].as_ref())
        else {
            continue;
        };
        let f = &f.field;
        let (young, old) = if ra < rc { (a, c) } else { (c, a) };
        let (py, po) = (
            frame.to_local(sites[young].position),
            frame.to_local(sites[old].position),
        );
        let mid = 0.5 * (py + po);
        let delta = 0.5 * (py - po).length();
        let g = f.gradient(mid);
        let len = g.length();
        if !(len > 0.0 && len.is_finite() && delta > 0.0) {
            continue;
        }
        let dir = g / len;
        sites[young].position = frame.to_world(mid + dir * delta);
        sites[old].position = frame.to_world(mid - dir * delta);
        sites[young].rule = Rule::Oriented;
        sites[old].rule = Rule::Oriented;
        n += 1;
    }
    n
}

fn horizon_reports(
    f: &ScalarField,
    values: &[ValueConstraint],
    horizons: &[usize],
    column: &Column,
) -> Vec<HorizonReport> {
    horizons
        .iter()
        .enumerate()
        .map(|(h, &k)| {
            let res: Vec<f64> = values
                .iter()
                .filter(|v| v.horizon == h)
                .map(|v| f.value(v.position) - f.levels[h])
                .collect();
            let rms = (res.iter().map(|r| r * r).sum::<f64>() / res.len().max(1) as f64).sqrt();
            HorizonReport {
                younger: column.order[k],
                older: column.order[k + 1],
                unconformity: column.is_base(k),
                level: f.levels[h],
                data: res.len(),
                rms,
                pairs: 0,
            }
        })
        .collect()
}

fn fault_triangles(ctx: &Ctx, frame: &LocalFrame) -> Vec<[DVec3; 3]> {
    surface_triangles(ctx, frame, SurfaceKind::Fault)
}

fn surface_triangles(ctx: &Ctx, frame: &LocalFrame, kind: SurfaceKind) -> Vec<[DVec3; 3]> {
    ctx.data
        .surfaces
        .iter()
        .filter(|s| s.kind == kind)
        .flat_map(|s| {
            s.mesh.triangles.iter().filter_map(|t| {
                let p = t.map(|i| s.mesh.vertices.get(i as usize).copied());
                match p {
                    [Some(a), Some(b), Some(c)] => {
                        Some([frame.to_local(a), frame.to_local(b), frame.to_local(c)])
                    }
                    _ => None,
                }
            })
        })
        .collect()
}

fn terrain(ctx: &Ctx, frame: &LocalFrame) -> Option<Terrain> {
    let tris = surface_triangles(ctx, frame, SurfaceKind::Topography);
    (!tris.is_empty()).then(|| Terrain::new(tris))
}

/// The observed rock sites (not the box's exterior, the air or fault
/// sites): what generated sites must not contradict.
struct ObservedSites {
    tree: RTree<GeomWithData<[f64; 3], FormationId>>,
}

impl ObservedSites {
    fn new<'a>(
        sites: impl Iterator<Item = &'a Site>,
        frame: &LocalFrame,
        ctx: &Ctx,
    ) -> ObservedSites {
        let rock = |f: FormationId| {
            ctx.formations
                .get(f)
                .is_some_and(|x| x.kind == FormationKind::Formation)
        };
        let items = sites
            .filter(|s| rock(s.formation))
            .map(|s| GeomWithData::new(frame.to_local(s.position).to_array(), s.formation))
            .collect();
        ObservedSites {
            tree: RTree::bulk_load(items),
        }
    }

    fn nearest_distance(&self, p: DVec3) -> f64 {
        self.tree
            .nearest_neighbor(&p.to_array())
            .map_or(f64::INFINITY, |n| {
                (DVec3::from_array(*n.geom()) - p).length()
            })
    }

    /// True unless the nearest observed site lies within `radius` and is
    /// of another formation.
    fn agrees(&self, p: DVec3, formation: FormationId, radius: f64) -> bool {
        match self.tree.nearest_neighbor(&p.to_array()) {
            Some(n) => n.data == formation || (DVec3::from_array(*n.geom()) - p).length() > radius,
            None => true,
        }
    }
}

impl Report {
    /// The report as text, formation names from `formations`.
    ///
    /// ```
    /// let r = terrane::discretize::interpolate::Report::default();
    /// let t = terrane::data::FormationTable::new();
    /// assert!(r.display(&t).starts_with("interpolation:"));
    /// ```
    pub fn display(&self, formations: &crate::data::FormationTable) -> String {
        use std::fmt::Write as _;
        let mut s = String::from("interpolation:");
        if let Some(n) = &self.note {
            let _ = write!(s, " {n}");
            self.write_faults(&mut s);
            return s;
        }
        let (v, g) = self.constraints;
        let _ = write!(s, " {v} contact and {g} orientation constraints");
        if let Some((n, h)) = self.grid {
            let _ = write!(
                s,
                ", grid {}x{}x{} nodes at {:.0} x {:.0} x {:.0}",
                n[0], n[1], n[2], h.x, h.y, h.z
            );
        }
        let name = |f: FormationId| formations.get(f).map_or("?", |x| x.name.as_str());
        for h in &self.horizons {
            let older = if h.unconformity {
                format!("older series (unconformity on {} and below)", name(h.older))
            } else {
                name(h.older).to_string()
            };
            let _ = write!(
                s,
                "\n  {} / {}: level {:.1}, {} data, misfit rms {:.1}, {} pairs generated",
                name(h.younger),
                older,
                h.level,
                h.data,
                h.rms,
                h.pairs
            );
        }
        let _ = write!(
            s,
            "\n  {} observed pair(s) without a measured dip turned to the field's gradient, {} air site(s) capping map contact pairs",
            self.reoriented, self.air_caps
        );
        let d = self.dropped;
        let _ = write!(
            s,
            "\n  samples left out: {} outside the box or above the topography, {} near a fault, {} near data, {} against nearby data",
            d.outside, d.fault, d.near_data, d.disagree
        );
        if d.eroded > 0 {
            let _ = write!(s, ", {} outside their series (eroded)", d.eroded);
        }
        for n in &self.series_notes {
            let _ = write!(s, "\n  {n}");
        }
        self.write_faults(&mut s);
        s
    }

    fn write_faults(&self, s: &mut String) {
        use std::fmt::Write as _;
        for f in &self.faults {
            let _ = write!(
                s,
                "\n  fault {}: surface from {} point(s) and {} orientation(s), {} pairs generated",
                f.name, f.points, f.orientations, f.pairs
            );
        }
        for n in &self.fault_notes {
            let _ = write!(s, "\n  {n}");
        }
    }
}
