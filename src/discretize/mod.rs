//! Discretisation: every observation becomes coloured Voronoi *sites*.
//!
//! The Voronoi method of Courrioux et al. (2001) only knows points that lie
//! *inside* a formation (§3.1): a contact, a trace, a drill hole or a
//! surface is therefore turned into sites, each assigned to one formation,
//! placed so that the Voronoi face between the two sides of a contact
//! follows it. One rule per file, after Fig. 2 of the paper:
//!
//! | rule | file | observation | sites |
//! |---|---|---|---|
//! | (a) | [`drillhole`] | lithology intervals | along the desurveyed path at the step; a pair across each contact |
//! | (b), (d), (e) | [`trace`] | contact traces on maps and sections | a pair at ±δ at each step, in the support or along the measured dip |
//! | (c) | [`surface`] | interpreted interfaces | vertices + interior samples, duplicated along the local normal |
//! | map | [`map`] | the DEM a map is draped on | formation below, `exterior` above |
//! | box | [`exterior`] | the model box | `exterior` sites on its faces |
//! | §3.2 | [`fault`] | fault traces, surfaces, points | `undetermined` sites on both sides |
//! | cloud | [`pointcloud`] | contact points without orientation | PCA normals, then rule (c) |
//! | point | [`point`] | point observations | one site inside, or a pair on a contact |
//!
//! [`orientation`] finds the measured orientation that controls a pair
//! (Fig. 2d); [`quality`] checks the result: Delaunay adjacency of
//! consecutive sites (with adaptive refinement), conflicts, thin units.
//!
//! ```
//! use terrane::data::{Formation, GeoData, PointKind, PointObservation, Provenance};
//! use terrane::discretize::{discretize, Config, Rule};
//! use glam::DVec3;
//! let mut data = GeoData::default();
//! let granite = data.formations.insert(Formation::new("Granite")).unwrap();
//! data.points.push(PointObservation {
//!     position: DVec3::new(1.0, 2.0, 3.0),
//!     kind: PointKind::Inside(granite),
//!     provenance: Provenance::line("pts.csv", 2),
//! });
//! let cfg = Config { exterior: false, ..Config::default() };
//! let d = discretize(&data, &cfg).unwrap();
//! assert_eq!(d.sites.len(), 1);
//! assert_eq!(d.sites[0].rule, Rule::Point);
//! assert_eq!(d.sites[0].observation.to_string(), "pts.csv:2");
//! ```

// Errors carry provenances (file, object) as owned strings so that each
// message is complete on its own; they are built once per failed run.
#![allow(clippy::result_large_err)]

pub mod drillhole;
pub mod exterior;
pub mod fault;
pub mod interpolate;
pub mod map;
pub mod orientation;
pub mod point;
pub mod pointcloud;
pub mod quality;
pub mod surface;
pub mod thickness;
pub mod trace;

mod chain;
mod patch;

use glam::DVec3;
use std::fmt;
use std::path::Path;
use thiserror::Error;

use crate::data::{
    Formation, FormationId, FormationKind, FormationTable, GeoData, ModelExtent, Provenance,
    SourceInfo,
};
use crate::delaunay::DelaunayError;

pub use quality::{Conflict, QualityReport, ThinUnit};

pub use crate::data::{ProjectOptions, Rule, Side, Site};

/// Why discretisation failed. Every variant names the observation (file,
/// line or object) or the setting, and says how to fix it.
#[derive(Debug, Error)]
pub enum DiscretizeError {
    /// A step, δ or spacing that must be strictly positive.
    #[error("{context}: `{field}` = {value} must be a positive number of user units; set it in the project (`[discretize]` or the source) or remove it to use the default")]
    NotPositive {
        /// The key (`step`, `delta`, `uncertainty`, `exterior_step`, …).
        field: &'static str,
        /// The value found.
        value: f64,
        /// Where it was set: a source, an observation or `[discretize]`.
        context: String,
    },
    /// A trace polyline with fewer than two vertices has no direction.
    #[error("{provenance}: trace `{name}` polyline {polyline} has {vertices} vertex(es); a trace needs at least 2 distinct vertices")]
    TraceTooShort {
        /// Trace name.
        name: String,
        /// Where it came from.
        provenance: Provenance,
        /// Index of the polyline in the trace.
        polyline: usize,
        /// Number of distinct vertices.
        vertices: usize,
    },
    /// A section whose two end points coincide defines no plane.
    #[error("{provenance}: trace `{name}` lies on a section whose end points coincide ({x}, {y}); give two distinct end points in `section`")]
    SectionDegenerate {
        /// Trace name.
        name: String,
        /// Where it came from.
        provenance: Provenance,
        /// x of the end points.
        x: f64,
        /// y of the end points.
        y: f64,
    },
    /// A neighbour count too small for a PCA plane fit.
    #[error("{context}: `k` = {k} is too small; a PCA normal needs at least 3 neighbours")]
    NeighbourCount {
        /// The value found.
        k: usize,
        /// Where it was set.
        context: String,
    },
    /// A coordinate is NaN or infinite.
    #[error("{provenance}: `{field}` is not a finite number")]
    NotFinite {
        /// Where it came from.
        provenance: Provenance,
        /// The field.
        field: &'static str,
    },
    /// An observation names a formation the table does not have.
    #[error("{provenance}: formation id {id} is not in the formation table ({known})")]
    UnknownFormation {
        /// Where it came from.
        provenance: Provenance,
        /// The id.
        id: u32,
        /// Known names.
        known: String,
    },
    /// `[discretize] anisotropy` is not one the reconstruction can use.
    #[error("[discretize] anisotropy: {0}")]
    Anisotropy(#[from] crate::geom::MetricError),
    /// The adjacency check could not triangulate the sites.
    #[error("adjacency check: {0}")]
    Delaunay(#[from] DelaunayError),
    /// Writing the sites failed.
    #[error("{path}: cannot write the sites: {message}")]
    Write {
        /// The output file.
        path: String,
        /// The system's message.
        message: String,
    },
}

/// Parameters shared by every rule, overridden per source.
///
/// ```
/// use terrane::discretize::Config;
/// let c = Config::default();
/// assert!(c.step.is_none());
/// assert_eq!(c.delta_fraction, 0.1);
/// c.validate().unwrap();
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Step along traces, holes and surfaces for sources that set none;
    /// `None` takes 1/50 of the model box diagonal.
    pub step: Option<f64>,
    /// δ of precisely known contacts (uncertainty 0) for sources that set
    /// no `delta`; `None` takes `delta_fraction × step`, held under a
    /// quarter of the thinnest unit the data show ([`thickness`]).
    pub delta: Option<f64>,
    /// δ of a precisely known contact relative to the step. The paper
    /// takes δ "very close to 0" for precise contacts (§3.1); a tenth of
    /// the step keeps the pair well inside the Voronoi cells of its
    /// neighbours along the contact.
    pub delta_fraction: f64,
    /// Refine locally (halve the step) where consecutive sites are not
    /// Delaunay neighbours.
    pub adaptive: bool,
    /// How many times the step may be halved.
    pub max_refinements: u32,
    /// Exterior sites on the model box faces.
    pub exterior: bool,
    /// Drill holes, rule (a).
    pub drillhole: drillhole::Config,
    /// Traces, rules (b), (d), (e).
    pub trace: trace::Config,
    /// Surfaces, rule (c).
    pub surface: surface::Config,
    /// The map on the DEM.
    pub map: map::Config,
    /// The model box.
    pub box_exterior: exterior::Config,
    /// Faults.
    pub fault: fault::Config,
    /// Interface point clouds.
    pub pointcloud: pointcloud::Config,
    /// Point observations.
    pub point: point::Config,
    /// Quality checks.
    pub quality: quality::Config,
    /// Interpolated contact sites between the data.
    pub interpolation: interpolate::Config,
    /// The metric of the Voronoi cells ([`crate::geom::Anisotropy`];
    /// `None`: Euclidean). The adjacency check uses it too, since it
    /// decides which sites are neighbours in the reconstruction.
    pub anisotropy: Option<crate::geom::Anisotropy>,
}

impl Default for Config {
    fn default() -> Config {
        Config {
            step: None,
            delta: None,
            delta_fraction: 0.1,
            adaptive: false,
            max_refinements: 6,
            exterior: true,
            drillhole: drillhole::Config::default(),
            trace: trace::Config::default(),
            surface: surface::Config::default(),
            map: map::Config::default(),
            box_exterior: exterior::Config::default(),
            fault: fault::Config::default(),
            pointcloud: pointcloud::Config::default(),
            point: point::Config::default(),
            quality: quality::Config::default(),
            interpolation: interpolate::Config::default(),
            anisotropy: None,
        }
    }
}

pub(crate) fn check_positive(
    v: Option<f64>,
    field: &'static str,
    context: &str,
) -> Result<(), DiscretizeError> {
    match v {
        Some(x) if !(x > 0.0 && x.is_finite()) => Err(DiscretizeError::NotPositive {
            field,
            value: x,
            context: context.to_string(),
        }),
        _ => Ok(()),
    }
}

impl Config {
    /// The configuration a project's `[discretize]` table asks for.
    pub fn from_options(o: &ProjectOptions) -> Config {
        let mut c = Config {
            step: o.step,
            delta: o.delta,
            ..Config::default()
        };
        if let Some(a) = o.adaptive {
            c.adaptive = a;
        }
        if let Some(m) = o.max_refinements {
            c.max_refinements = m;
        }
        if let Some(k) = o.k {
            c.pointcloud.k = k;
        }
        if o.conflict_tolerance.is_some() {
            c.quality.conflict_tolerance = o.conflict_tolerance;
        }
        if o.exterior_step.is_some() {
            c.box_exterior.step = o.exterior_step;
        }
        if let Some(e) = o.exterior {
            c.exterior = e;
        }
        if let Some(i) = o.interpolate {
            c.interpolation.enabled = i;
        }
        if let Some(n) = o.interpolation_nodes {
            c.interpolation.max_nodes = n;
        }
        c.anisotropy = o.anisotropy;
        c
    }

    /// The metric of the reconstruction this configuration asks for.
    ///
    /// ```
    /// use terrane::discretize::Config;
    /// use terrane::geom::Anisotropy;
    /// let mut c = Config::default();
    /// assert!(c.metric().unwrap().is_isotropic());
    /// c.anisotropy = Some(Anisotropy { azimuth: 0.0, dip: 0.0, ratio: [8.0, 8.0, 1.0] });
    /// assert_eq!(c.metric().unwrap().scale.z, 8.0);
    /// ```
    pub fn metric(&self) -> Result<crate::geom::Metric, DiscretizeError> {
        match &self.anisotropy {
            None => Ok(crate::geom::Metric::ISOTROPIC),
            Some(a) => Ok(crate::geom::Metric::from_anisotropy(a)?),
        }
    }

    /// Checks every length is positive and `k` is at least 3.
    pub fn validate(&self) -> Result<(), DiscretizeError> {
        let cx = "[discretize]";
        check_positive(self.step, "step", cx)?;
        check_positive(self.delta, "delta", cx)?;
        check_positive(Some(self.delta_fraction), "delta_fraction", cx)?;
        check_positive(self.box_exterior.step, "exterior_step", cx)?;
        check_positive(self.quality.conflict_tolerance, "conflict_tolerance", cx)?;
        check_positive(self.trace.orientation_radius, "orientation_radius", cx)?;
        check_positive(self.point.orientation_radius, "orientation_radius", cx)?;
        if self.pointcloud.k < 3 {
            return Err(DiscretizeError::NeighbourCount {
                k: self.pointcloud.k,
                context: cx.to_string(),
            });
        }
        self.metric()?;
        Ok(())
    }
}

/// Step, δ and options resolved for one observation: the source's values
/// first, then the configuration's, then the defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sampling {
    /// Spacing of samples along the observation.
    pub step: f64,
    /// Distance of each site of a pair from the contact (the pair is 2δ
    /// apart, Fig. 2e).
    pub delta: f64,
    /// Whether adaptive refinement applies.
    pub adaptive: bool,
    /// Neighbours of a PCA normal.
    pub k: usize,
}

impl Sampling {
    /// The smallest spacing adaptive refinement may reach: the step halved
    /// `max_refinements` times, but never below the pair separation 2δ.
    /// Closer than that, consecutive sites are nearer to each other than to
    /// their partner across the contact and halving again cannot make them
    /// neighbours; where two discretised surfaces cross (a fault through a
    /// horizon) no step would, and refining there only multiplies sites.
    ///
    /// ```
    /// use terrane::discretize::Sampling;
    /// let s = Sampling { step: 10.0, delta: 0.5, adaptive: true, k: 12 };
    /// assert_eq!(s.min_spacing(6), 1.0);
    /// assert_eq!(s.min_spacing(2), 2.5);
    /// ```
    pub fn min_spacing(&self, max_refinements: u32) -> f64 {
        let halved = self.step / f64::from(1u32 << max_refinements.min(30));
        halved.max(2.0 * self.delta)
    }
}

/// The context every rule reads: data, configuration, resolved defaults.
pub(crate) struct Ctx<'a> {
    pub data: &'a GeoData,
    pub cfg: &'a Config,
    pub default_step: f64,
    /// The thinnest unit the data show, which bounds the default δ.
    pub thinnest: Option<thickness::UnitThickness>,
    pub formations: &'a FormationTable,
    pub exterior: FormationId,
    pub undetermined: FormationId,
}

impl Ctx<'_> {
    fn source(&self, p: &Provenance) -> Option<&SourceInfo> {
        p.source.and_then(|s| self.data.sources.get(s.0 as usize))
    }

    /// Resolves step and δ for an observation with a position uncertainty
    /// (rule (e): δ is never less than the uncertainty).
    pub fn sampling(&self, p: &Provenance, uncertainty: f64) -> Result<Sampling, DiscretizeError> {
        let src = self.source(p);
        let context = p.to_string();
        let step = src
            .and_then(|s| s.step)
            .or(self.cfg.step)
            .unwrap_or(self.default_step);
        check_positive(Some(step), "step", &context)?;
        let precise = src
            .and_then(|s| s.delta)
            .or(self.cfg.delta)
            .unwrap_or_else(|| {
                thickness::default_delta(
                    step,
                    self.cfg.delta_fraction,
                    self.thinnest.map(|t| t.thickness),
                )
            });
        check_positive(Some(precise), "delta", &context)?;
        let unc = uncertainty.max(src.map(|s| s.uncertainty).unwrap_or(0.0));
        if !(unc >= 0.0 && unc.is_finite()) {
            return Err(DiscretizeError::NotPositive {
                field: "uncertainty",
                value: unc,
                context,
            });
        }
        let k = src.and_then(|s| s.k).unwrap_or(self.cfg.pointcloud.k);
        if k < 3 {
            return Err(DiscretizeError::NeighbourCount { k, context });
        }
        Ok(Sampling {
            step,
            delta: precise.max(unc),
            adaptive: src.and_then(|s| s.adaptive).unwrap_or(self.cfg.adaptive),
            k,
        })
    }

    pub fn check_formation(&self, f: FormationId, p: &Provenance) -> Result<(), DiscretizeError> {
        if self.formations.get(f).is_some() {
            Ok(())
        } else {
            Err(DiscretizeError::UnknownFormation {
                provenance: p.clone(),
                id: f.0,
                known: self.formations.names_list(),
            })
        }
    }
}

/// A note about an observation that made no site (or fewer than asked).
#[derive(Clone, Debug, PartialEq)]
pub struct Skipped {
    /// The observation.
    pub observation: Provenance,
    /// Why, and how to fix it.
    pub reason: String,
}

/// The result of [`discretize`]: the sites, the formation table they
/// refer to (the input's, plus `exterior` / `undetermined` rows when the
/// data needed them and had none) and the quality report.
#[derive(Clone, Debug)]
pub struct Discretization {
    /// The sites.
    pub sites: Vec<Site>,
    /// Formations the sites refer to.
    pub formations: FormationTable,
    /// Adjacency, conflicts, thin units, skipped observations.
    pub report: QualityReport,
    /// What the interpolation rule did (default when it is off).
    pub interpolation: interpolate::Report,
}

/// A refinable group of sites with the site pairs that must be Delaunay
/// neighbours (consecutive along a curve or surface, and across a pair).
pub(crate) trait Element {
    /// Sites and links (indices into the returned sites), each link with
    /// the token [`Element::refine`] gets back when the link fails.
    fn emit(&self, ctx: &Ctx) -> (Vec<Site>, Vec<Link>);
    /// Halve the step locally around the failing links; `false` when
    /// nothing could be refined (the limit is reached).
    fn refine(&mut self, ctx: &Ctx, failing: &[Token]) -> bool;
    /// Whether adaptive refinement applies to this element.
    fn adaptive(&self) -> bool;
    /// Name and provenance for the report.
    fn label(&self) -> (String, Provenance);
}

/// Two sites (indices local to an element) that should be neighbours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Link {
    pub a: usize,
    pub b: usize,
    pub token: Token,
    /// The two sites of a pair across a contact (what thin units are
    /// found from), as opposed to neighbours along it.
    pub across: bool,
    /// Another pair whose adjacency satisfies this link equally: the other
    /// diagonal of the quadrilateral around a sample-mesh edge. Where four
    /// sites are (nearly) co-circular either diagonal is Delaunay, and the
    /// sheet of Voronoi faces is continuous with both.
    pub alt: Option<(usize, usize)>,
}

/// What to refine when a link fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Token {
    /// The interval between samples `i` and `i + 1` of a chain.
    Segment(usize),
    /// Both intervals around sample `i` of a chain.
    Sample(usize),
    /// The edge between two vertices of a sample mesh.
    Edge(u32, u32),
    /// Every edge around a vertex of a sample mesh.
    Vertex(u32),
    /// Nothing can be refined (a single point pair).
    Fixed,
}

/// A fixed group of sites (points, clouds, the box): links can be checked
/// but not refined.
pub(crate) struct FixedElement {
    pub name: String,
    pub provenance: Provenance,
    pub sites: Vec<Site>,
    pub links: Vec<[usize; 2]>,
}

impl Element for FixedElement {
    fn emit(&self, _ctx: &Ctx) -> (Vec<Site>, Vec<Link>) {
        let links = self
            .links
            .iter()
            .map(|&[a, b]| Link {
                a,
                b,
                token: Token::Fixed,
                across: self.sites[a].formation != self.sites[b].formation,
                alt: None,
            })
            .collect();
        (self.sites.clone(), links)
    }
    fn refine(&mut self, _ctx: &Ctx, _failing: &[Token]) -> bool {
        false
    }
    fn adaptive(&self) -> bool {
        false
    }
    fn label(&self) -> (String, Provenance) {
        (self.name.clone(), self.provenance.clone())
    }
}

/// A sample on a contact: base point, unit offset direction pointing to
/// the `plus` formation, δ. The pair is `base ± δ·dir` (Fig. 2b–e).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PairSample {
    pub base: DVec3,
    pub dir: DVec3,
    pub delta: f64,
}

impl PairSample {
    pub fn plus(&self) -> DVec3 {
        self.base + self.dir * self.delta
    }
    pub fn minus(&self) -> DVec3 {
        self.base - self.dir * self.delta
    }
}

/// The formation table the sites refer to, with the ids of the
/// `exterior` and `undetermined` rows (added when missing).
fn site_formations(t: &FormationTable) -> (FormationTable, FormationId, FormationId) {
    let mut t = t.clone();
    let find = |t: &FormationTable, k: FormationKind| {
        t.iter().find(|(_, f)| f.kind == k).map(|(id, _)| id)
    };
    let add = |t: &mut FormationTable, base: &str, k: FormationKind| {
        let mut name = base.to_string();
        while t.id(&name).is_some() {
            name.push('_');
        }
        t.insert(Formation::new(name).with_kind(k))
            .expect("a fresh non-empty name")
    };
    let ext = match find(&t, FormationKind::Exterior) {
        Some(id) => id,
        None => add(&mut t, "exterior", FormationKind::Exterior),
    };
    let und = match find(&t, FormationKind::Undetermined) {
        Some(id) => id,
        None => add(&mut t, "undetermined", FormationKind::Undetermined),
    };
    (t, ext, und)
}

/// The model box of `data`: its `[extent]`, else the bounding box of its
/// observations grown by 10% on each side.
pub fn model_box(data: &GeoData) -> Option<ModelExtent> {
    data.extent
        .clone()
        .or_else(|| ModelExtent::around(&data.positions(), 0.1, None))
}

/// Turns every observation of `data` into sites and checks them.
///
/// Rules run in a fixed order (holes, traces, surfaces, the map, faults,
/// points and clouds, the box) so that the output is deterministic; with
/// [`Config::adaptive`] the step is halved locally where consecutive sites
/// are not Delaunay neighbours, at most [`Config::max_refinements`] times.
pub fn discretize(data: &GeoData, cfg: &Config) -> Result<Discretization, DiscretizeError> {
    cfg.validate()?;
    let (formations, exterior, undetermined) = site_formations(&data.formations);
    let bbox = model_box(data);
    let default_step = bbox
        .as_ref()
        .map(|e| e.bounds.diagonal() / 50.0)
        .filter(|s| *s > 0.0)
        .unwrap_or(1.0);
    let thinnest = thickness::thinnest_unit(&formations, data);
    let ctx = Ctx {
        data,
        cfg,
        default_step,
        thinnest,
        formations: &formations,
        exterior,
        undetermined,
    };
    let mut skipped = Vec::new();
    let mut thin = Vec::new();
    let mut elements: Vec<Box<dyn Element>> = Vec::new();
    drillhole::elements(&ctx, &mut elements, &mut thin)?;
    trace::elements(&ctx, &mut elements)?;
    surface::elements(&ctx, &mut elements)?;
    map::elements(&ctx, &mut elements, &mut skipped)?;
    fault::elements(&ctx, &mut elements)?;
    point::elements(&ctx, &mut elements, &mut skipped)?;
    if cfg.exterior {
        if let Some(b) = &bbox {
            elements.push(Box::new(exterior::element(&ctx, b)?));
        }
    }
    let (mut sites, mut report) = quality::run(&ctx, &mut elements)?;
    // Interpolated pairs come after the adjacency check of the observed
    // ones: they fill the gaps between data, and are not refined.
    let mut interpolation = interpolate::Report::default();
    if cfg.interpolation.enabled {
        if let Some(b) = &bbox {
            let (generated, r) = interpolate::generate(&ctx, &mut sites, &report.pairs, b);
            sites.extend(generated);
            interpolation = r;
        }
    }
    report.skipped = skipped;
    report.thinnest = thinnest;
    report.thin.extend(thin);
    quality::thin_units(&ctx, &sites, &mut report);
    report.conflicts = quality::conflicts(&ctx, &sites, &report);
    Ok(Discretization {
        sites,
        formations,
        report,
        interpolation,
    })
}

/// Writes sites as CSV (`x,y,z,formation,rule,observation`), through a
/// temporary file renamed into place so that a failed run never leaves a
/// truncated output.
pub fn write_sites_csv(
    path: &Path,
    sites: &[Site],
    formations: &FormationTable,
) -> Result<(), DiscretizeError> {
    let err = |e: &dyn fmt::Display| DiscretizeError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    crate::atomic::write_with(path, |out| -> std::io::Result<()> {
        let mut w = csv::Writer::from_writer(out);
        w.write_record(["x", "y", "z", "formation", "rule", "observation"])?;
        for s in sites {
            let fm = formations
                .get(s.formation)
                .map(|f| f.name.as_str())
                .unwrap_or("?");
            // `{}` on f64 prints the shortest string that reads back to the
            // same double, so UTM coordinates keep every digit.
            w.write_record([
                s.position.x.to_string(),
                s.position.y.to_string(),
                s.position.z.to_string(),
                fm.to_string(),
                s.rule.name().to_string(),
                s.observation.to_string(),
            ])?;
        }
        w.flush()
    })
    .map_err(|e| err(&e))
}
