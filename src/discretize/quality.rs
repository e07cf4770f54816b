//! Quality checks of a discretisation, printed by `terrane sites`.
//!
//! * **Adjacency.** §3.1 requires that "successive points on a discretized
//!   curve or surface belong to adjacent cells in the Voronoi diagram (or
//!   equivalently, are joined by an edge in the Delaunay triangulation)";
//!   this is always possible with enough points (Boissonnat 1988). Every
//!   rule lists the site pairs that must be adjacent (consecutive along the
//!   curve or surface on each side, and the two sites of each pair); the
//!   check builds the Delaunay tetrahedralisation of all sites in a local
//!   frame and counts the pairs that are edges. With the adaptive option
//!   the step is halved locally around every failing pair and the check
//!   repeated, until 100% or the refinement limit.
//! * **Conflicts.** Two sites of different formations closer than a
//!   tolerance are contradictory data: both are kept and reported with
//!   their provenances.
//! * **Thin units.** A formation whose opposite contacts are closer than
//!   the sum of their δ (2δ) cannot hold its sites between them (§5, the
//!   Yffiniac Formation): warned with both provenances.
//!
//! ```
//! use terrane::data::{Contact, Formation, GeoData, ModelExtent, Provenance, Support, Trace, TraceKind};
//! use terrane::discretize::{discretize, Config};
//! use glam::{DVec2, DVec3};
//! let mut data = GeoData::default();
//! let a = data.formations.insert(Formation::new("A")).unwrap();
//! let b = data.formations.insert(Formation::new("B")).unwrap();
//! data.traces.push(Trace {
//!     name: "c".into(), kind: TraceKind::Contact(Contact::new(a, b).unwrap()),
//!     support: Support::Map, polylines: vec![vec![DVec3::ZERO, DVec3::new(100.0, 0.0, 0.0)]],
//!     dips: vec![], uncertainty: 0.0, provenance: Provenance::object("t.pl", "c", 1),
//! });
//! data.extent = ModelExtent::around(&[DVec3::splat(-100.0), DVec3::splat(200.0)], 0.0, None);
//! let d = discretize(&data, &Config { step: Some(10.0), ..Config::default() }).unwrap();
//! let adj = d.report.adjacency.as_ref().unwrap();
//! assert_eq!(adj.percent(), 100.0);
//! assert!(d.report.conflicts.is_empty());
//! ```

use glam::DVec3;
use rstar::primitives::GeomWithData;
use rstar::RTree;
use std::collections::{BTreeSet, HashSet};
use std::fmt::Write as _;

use super::{Ctx, DiscretizeError, Element, Site, Skipped, Token};
use crate::data::{FormationId, FormationKind, FormationTable, Provenance};
use crate::delaunay::{Backend, DelaunayError};
use crate::geom::LocalFrame;

/// Parameters of the quality checks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Config {
    /// Sites of different formations closer than this conflict; `None`
    /// takes half the smallest δ of the run (a pair is 2δ apart by
    /// construction, so consistent data never conflicts).
    pub conflict_tolerance: Option<f64>,
    /// Skip the Delaunay adjacency check (it triangulates every site).
    pub skip_adjacency: bool,
}

/// Adjacency of one discretised observation.
#[derive(Clone, Debug, PartialEq)]
pub struct ElementAdjacency {
    /// Observation name (trace, surface, hole).
    pub name: String,
    /// Where it came from.
    pub observation: Provenance,
    /// Pairs that must be adjacent.
    pub links: usize,
    /// Pairs that are Delaunay edges.
    pub adjacent: usize,
}

/// The adjacency check, before and after refinement.
#[derive(Clone, Debug, PartialEq)]
pub struct Adjacency {
    /// Pairs checked in the first pass.
    pub initial_links: usize,
    /// Adjacent pairs in the first pass.
    pub initial_adjacent: usize,
    /// Pairs checked in the last pass.
    pub links: usize,
    /// Adjacent pairs in the last pass.
    pub adjacent: usize,
    /// Refinement rounds run.
    pub rounds: u32,
    /// Per observation (last pass), only those with pairs to check.
    pub per_element: Vec<ElementAdjacency>,
}

impl Adjacency {
    /// Percentage of adjacent pairs in the last pass (100 when there are
    /// none to check).
    pub fn percent(&self) -> f64 {
        pct(self.adjacent, self.links)
    }

    /// Percentage in the first pass.
    pub fn initial_percent(&self) -> f64 {
        pct(self.initial_adjacent, self.initial_links)
    }
}

fn pct(a: usize, n: usize) -> f64 {
    if n == 0 {
        100.0
    } else {
        100.0 * a as f64 / n as f64
    }
}

/// Two sites of different formations closer than the tolerance.
#[derive(Clone, Debug, PartialEq)]
pub struct Conflict {
    /// Index of the first site.
    pub first: usize,
    /// Index of the second site.
    pub second: usize,
    /// Their distance.
    pub distance: f64,
}

/// A formation thinner than its two contacts' δ can hold.
#[derive(Clone, Debug, PartialEq)]
pub struct ThinUnit {
    /// The formation.
    pub formation: FormationId,
    /// Distance between the two contacts.
    pub thickness: f64,
    /// δ of the contacts (the larger one).
    pub delta: f64,
    /// Provenance of the first contact.
    pub first: Provenance,
    /// Provenance of the second contact.
    pub second: Provenance,
}

/// Everything [`super::discretize`] checked.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QualityReport {
    /// The adjacency check, when it could run.
    pub adjacency: Option<Adjacency>,
    /// Why the adjacency check did not run.
    pub adjacency_note: Option<String>,
    /// Conflicting sites (all kept).
    pub conflicts: Vec<Conflict>,
    /// The tolerance the conflicts were found with.
    pub conflict_tolerance: f64,
    /// Thin units.
    pub thin: Vec<ThinUnit>,
    /// The thinnest unit the data show, which bounds the default δ
    /// ([`super::thickness`]).
    pub thinnest: Option<super::thickness::UnitThickness>,
    /// Observations that made no site.
    pub skipped: Vec<Skipped>,
    /// Site pairs across a contact (indices of the two sites), from which
    /// thin units are found.
    pub pairs: Vec<[usize; 2]>,
}

impl QualityReport {
    /// The printed report.
    pub fn display(&self, formations: &FormationTable) -> String {
        self.display_with(formations, &[])
    }

    /// The printed report, naming the sites of conflicts.
    pub fn display_with(&self, formations: &FormationTable, sites: &[Site]) -> String {
        let name = |f: FormationId| {
            formations
                .get(f)
                .map(|x| x.name.clone())
                .unwrap_or_else(|| format!("{f:?}"))
        };
        let mut o = String::new();
        match (&self.adjacency, &self.adjacency_note) {
            (Some(a), _) => {
                let _ = writeln!(
                    o,
                    "adjacency: {:.1}% of {} consecutive site pairs are Delaunay neighbours",
                    a.percent(),
                    a.links
                );
                if a.rounds > 0 {
                    let _ = writeln!(
                        o,
                        "  adaptive: {} refinement round(s), from {:.1}% of {} pairs",
                        a.rounds,
                        a.initial_percent(),
                        a.initial_links
                    );
                }
                for e in a.per_element.iter().filter(|e| e.adjacent < e.links) {
                    let _ = writeln!(
                        o,
                        "  {} ({}): {}/{} adjacent",
                        e.name, e.observation, e.adjacent, e.links
                    );
                }
            }
            (None, Some(n)) => {
                let _ = writeln!(o, "adjacency: not checked ({n})");
            }
            (None, None) => {
                let _ = writeln!(o, "adjacency: not checked");
            }
        }
        let _ = writeln!(
            o,
            "conflicts: {} (sites of different formations closer than {:.6})",
            self.conflicts.len(),
            self.conflict_tolerance
        );
        for c in self.conflicts.iter().take(20) {
            match (sites.get(c.first), sites.get(c.second)) {
                (Some(a), Some(b)) => {
                    let _ = writeln!(
                        o,
                        "  {} ({}, {}) vs {} ({}, {}): {:.4} apart",
                        name(a.formation),
                        a.rule,
                        a.observation,
                        name(b.formation),
                        b.rule,
                        b.observation,
                        c.distance
                    );
                }
                _ => {
                    let _ = writeln!(
                        o,
                        "  sites {} and {}: {:.4} apart",
                        c.first, c.second, c.distance
                    );
                }
            }
        }
        if self.conflicts.len() > 20 {
            let _ = writeln!(o, "  … and {} more", self.conflicts.len() - 20);
        }
        if let Some(t) = &self.thinnest {
            let name = formations
                .get(t.formation)
                .map(|f| f.name.as_str())
                .unwrap_or("?");
            let _ = writeln!(
                o,
                "thinnest unit: {name}, {:.4} thick (10th percentile of {} measurements); the default δ stays under a quarter of it",
                t.thickness, t.measurements
            );
        }
        let _ = writeln!(o, "thin units: {}", self.thin.len());
        for t in self.thin.iter().take(20) {
            let _ = writeln!(
                o,
                "  {}: {:.4} thick between {} and {}, less than 2δ = {}; reduce the uncertainty or δ there",
                name(t.formation),
                t.thickness,
                t.first,
                t.second,
                2.0 * t.delta
            );
        }
        if self.thin.len() > 20 {
            let _ = writeln!(o, "  … and {} more", self.thin.len() - 20);
        }
        let _ = writeln!(o, "skipped observations: {}", self.skipped.len());
        for s in self.skipped.iter().take(20) {
            let _ = writeln!(o, "  {}: {}", s.observation, s.reason);
        }
        if self.skipped.len() > 20 {
            let _ = writeln!(o, "  … and {} more", self.skipped.len() - 20);
        }
        o
    }
}

/// The Delaunay edges among `points` (local frame), as representative
/// vertex pairs, and the representative of each point. A co-planar set
/// (a single cross-section) is lifted by two far apexes on either side of
/// its plane: the edges among the planar points are then those of their
/// 2D Delaunay triangulation.
/// Delaunay edges (sorted vertex pairs) and each point's representative.
type Edges = (HashSet<(u32, u32)>, Vec<u32>);

fn delaunay_edges(points: &[DVec3]) -> Result<Edges, DelaunayError> {
    let tri = match Backend::Pure.build(points) {
        Ok(t) => t,
        Err(DelaunayError::AllCoplanar { .. }) => {
            let b = crate::geom::Aabb::from_points(points).expect("non-empty");
            let (p0, p1) = (points[0], points[points.len() - 1]);
            let mut n = DVec3::ZERO;
            for &q in points {
                let c = (p1 - p0).cross(q - p0);
                if c.length() > n.length() {
                    n = c;
                }
            }
            let far = b.diagonal().max(1.0) * 1e3;
            let mut pts = points.to_vec();
            if n.length() > 0.0 {
                let n = n.normalize();
                pts.push(b.center() + n * far);
                pts.push(b.center() - n * far);
            } else {
                // Collinear (one vertical drill hole): apexes on two axes
                // normal to the line.
                let line = (p1 - p0).normalize_or(DVec3::Z);
                let u = line.any_orthonormal_vector();
                let v = line.cross(u);
                for a in [u, -u, v, -v] {
                    pts.push(b.center() + a * far);
                }
            }
            Backend::Pure.build(&pts)?
        }
        Err(e) => return Err(e),
    };
    let m = tri.snapshot()?;
    let edges = m
        .edges()
        .into_iter()
        .map(|[a, b]| (a, b))
        .collect::<HashSet<_>>();
    Ok((edges, m.representative))
}

/// Emits every element, checks adjacency, refines the adaptive ones and
/// repeats; returns the final sites and the report.
pub(crate) fn run(
    ctx: &Ctx,
    elements: &mut [Box<dyn Element>],
) -> Result<(Vec<Site>, QualityReport), DiscretizeError> {
    let mut report = QualityReport::default();
    let mut rounds = 0;
    let mut first: Option<(usize, usize)> = None;
    let mut previous: Option<(f64, Vec<Site>, QualityReport)> = None;
    loop {
        let mut sites = Vec::new();
        let mut links = Vec::new();
        let mut spans = Vec::new();
        for (e, el) in elements.iter().enumerate() {
            let (s, l) = el.emit(ctx);
            let off = sites.len();
            spans.push((links.len(), links.len() + l.len()));
            links.extend(l.into_iter().map(|k| {
                let alt = k.alt.map(|(x, y)| (off + x, off + y));
                (e, off + k.a, off + k.b, k.token, k.across, alt)
            }));
            sites.extend(s);
        }
        report.pairs = links
            .iter()
            .filter(|l| l.4 && sites[l.1].formation != sites[l.2].formation)
            .map(|l| [l.1, l.2])
            .collect();
        if ctx.cfg.quality.skip_adjacency {
            report.adjacency_note = Some("skipped by configuration".into());
            return Ok((sites, report));
        }
        if sites.len() < 4 {
            report.adjacency_note = Some(format!(
                "{} site(s): a tetrahedralisation needs 4",
                sites.len()
            ));
            return Ok((sites, report));
        }
        let frame = LocalFrame::around(&sites.iter().map(|s| s.position).collect::<Vec<_>>());
        // Neighbours in the reconstruction's metric.
        let metric = ctx.cfg.metric()?;
        let local: Vec<DVec3> = sites
            .iter()
            .map(|s| metric.apply(frame.to_local(s.position)))
            .collect();
        let (edges, rep) = match delaunay_edges(&local) {
            Ok(x) => x,
            Err(e @ (DelaunayError::TooFewPoints { .. } | DelaunayError::AllCoplanar { .. })) => {
                report.adjacency_note = Some(e.to_string());
                return Ok((sites, report));
            }
            Err(e) => return Err(e.into()),
        };
        let ok = |a: usize, b: usize| {
            let (x, y) = (rep[a], rep[b]);
            x != y && edges.contains(&(x.min(y), x.max(y)))
        };
        // Neighbour lists, for links along a contact that another site of
        // the same formation interrupts (a drill hole crossing a trace):
        // their two cells then still belong to one connected region of
        // that formation, which is what the boundary needs.
        let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); local.len() + 4];
        for &(x, y) in &edges {
            nbrs[x as usize].push(y);
            nbrs[y as usize].push(x);
        }
        let via_same = |a: usize, b: usize| {
            let f = sites[a].formation;
            if sites[b].formation != f {
                return false;
            }
            let (x, y) = (rep[a] as usize, rep[b] as usize);
            nbrs[x].iter().any(|&w| {
                (w as usize) < sites.len()
                    && sites[w as usize].formation == f
                    && edges.contains(&(w.min(y as u32), w.max(y as u32)))
            })
        };
        let mut failing: Vec<Vec<Token>> = vec![Vec::new(); elements.len()];
        let mut adjacent = 0;
        let mut per = Vec::new();
        for (e, el) in elements.iter().enumerate() {
            let (s, t) = spans[e];
            let mut good = 0;
            for &(_, a, b, tok, across, alt) in &links[s..t] {
                if ok(a, b) || alt.is_some_and(|(c, d)| ok(c, d)) || (!across && via_same(a, b)) {
                    good += 1;
                } else {
                    failing[e].push(tok);
                }
            }
            adjacent += good;
            if t > s {
                let (name, observation) = el.label();
                per.push(ElementAdjacency {
                    name,
                    observation,
                    links: t - s,
                    adjacent: good,
                });
            }
        }
        let first = *first.get_or_insert((links.len(), adjacent));
        let fraction = pct(adjacent, links.len());
        // A round that made the fraction of adjacent pairs no better is
        // undone: the remaining failures are where refinement cannot help
        // (two discretised surfaces crossing, a fault through a horizon).
        if let Some((best_fraction, _, _)) = &previous {
            if fraction <= *best_fraction {
                let (_, s, mut r) = previous.take().expect("checked");
                if let Some(a) = &mut r.adjacency {
                    a.initial_links = first.0;
                    a.initial_adjacent = first.1;
                }
                return Ok((s, r));
            }
        }
        let mut this = report.clone();
        this.adjacency = Some(Adjacency {
            initial_links: first.0,
            initial_adjacent: first.1,
            links: links.len(),
            adjacent,
            rounds,
            per_element: per,
        });
        let done = adjacent == links.len() || rounds >= ctx.cfg.max_refinements;
        let mut changed = false;
        if !done {
            for (el, f) in elements.iter_mut().zip(&failing) {
                if el.adaptive() && !f.is_empty() {
                    changed |= el.refine(ctx, f);
                }
            }
        }
        if done || !changed {
            return Ok((sites, this));
        }
        previous = Some((fraction, sites, this));
        rounds += 1;
    }
}

fn tree(points: impl Iterator<Item = (usize, DVec3)>) -> RTree<GeomWithData<[f64; 3], usize>> {
    RTree::bulk_load(
        points
            .map(|(i, p)| GeomWithData::new(p.to_array(), i))
            .collect(),
    )
}

/// Pairs of sites of different formations closer than the tolerance.
/// Undetermined (fault) sites conflict with nothing: their colour is to be
/// decided from their neighbours (§3.2).
pub(crate) fn conflicts(ctx: &Ctx, sites: &[Site], report: &QualityReport) -> Vec<Conflict> {
    let tol = conflict_tolerance(ctx, sites, report);
    if sites.is_empty() {
        return Vec::new();
    }
    let frame = LocalFrame::around(&sites.iter().map(|s| s.position).collect::<Vec<_>>());
    let kind = |f: FormationId| ctx.formations.get(f).map(|x| x.kind);
    let t = tree(
        sites
            .iter()
            .enumerate()
            .filter(|(_, s)| kind(s.formation) != Some(FormationKind::Undetermined))
            .map(|(i, s)| (i, frame.to_local(s.position))),
    );
    let mut out = Vec::new();
    for (i, s) in sites.iter().enumerate() {
        if kind(s.formation) == Some(FormationKind::Undetermined) {
            continue;
        }
        let q = frame.to_local(s.position).to_array();
        for g in t.locate_within_distance(q, tol * tol) {
            let j = g.data;
            if j > i && sites[j].formation != s.formation {
                let d = (sites[j].position - s.position).length();
                if d < tol {
                    out.push(Conflict {
                        first: i,
                        second: j,
                        distance: d,
                    });
                }
            }
        }
    }
    out.sort_by_key(|c| (c.first, c.second));
    out
}

/// The tolerance used: the configured one, else half the smallest δ.
fn conflict_tolerance(ctx: &Ctx, sites: &[Site], report: &QualityReport) -> f64 {
    if let Some(t) = ctx.cfg.quality.conflict_tolerance {
        return t;
    }
    let min_pair = report
        .pairs
        .iter()
        .map(|&[a, b]| (sites[a].position - sites[b].position).length())
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    if min_pair.is_finite() {
        // A pair is 2δ apart; half of δ is a quarter of the pair.
        min_pair * 0.25
    } else {
        ctx.default_step * ctx.cfg.delta_fraction * 0.5
    }
}

/// Thin units from the pairs across contacts: for a formation F, a pair
/// whose F site points (from its contact) toward another contact of F
/// that faces back, closer than the two δ together.
pub(crate) fn thin_units(ctx: &Ctx, sites: &[Site], report: &mut QualityReport) {
    report.conflict_tolerance = conflict_tolerance(ctx, sites, report);
    // (base, unit direction into F, δ, formation, provenance)
    let mut samples: Vec<(DVec3, DVec3, f64, FormationId, &Provenance)> = Vec::new();
    for &[a, b] in &report.pairs {
        for (f, o) in [(a, b), (b, a)] {
            let fm = sites[f].formation;
            if ctx.formations.get(fm).map(|x| x.kind) != Some(FormationKind::Formation) {
                continue;
            }
            let d = sites[f].position - sites[o].position;
            let len = d.length();
            if len == 0.0 {
                continue;
            }
            let base = (sites[f].position + sites[o].position) * 0.5;
            samples.push((base, d / len, len * 0.5, fm, &sites[f].observation));
        }
    }
    if samples.is_empty() {
        return;
    }
    let frame = LocalFrame::around(&samples.iter().map(|s| s.0).collect::<Vec<_>>());
    let max_delta = samples.iter().map(|s| s.2).fold(0.0, f64::max);
    let t = tree(
        samples
            .iter()
            .enumerate()
            .map(|(i, s)| (i, frame.to_local(s.0))),
    );
    let mut seen: BTreeSet<(u32, String, String)> = BTreeSet::new();
    for (i, &(p, u, d, f, prov)) in samples.iter().enumerate() {
        let r = d + max_delta;
        for g in t.locate_within_distance(frame.to_local(p).to_array(), r * r) {
            let j = g.data;
            let (q, v, dq, fq, provq) = samples[j];
            // Opposite contacts face each other (within 60°); neighbours
            // along one contact, or a contact meeting another at an angle
            // (a trace on the DEM), do not.
            if j == i || fq != f || u.dot(v) > -0.5 {
                continue;
            }
            let thickness = (q - p).dot(u);
            if thickness > 0.0 && thickness < d + dq {
                let (x, y) = (prov.to_string(), provq.to_string());
                let key = if x <= y { (f.0, x, y) } else { (f.0, y, x) };
                if seen.insert(key) {
                    report.thin.push(ThinUnit {
                        formation: f,
                        thickness,
                        delta: d.max(dq),
                        first: prov.clone(),
                        second: provq.clone(),
                    });
                }
            }
        }
    }
}
