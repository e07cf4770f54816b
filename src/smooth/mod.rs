//! Topology-preserving smoothing of the formation boundaries of a
//! Voronoi reconstruction (Courrioux et al. 2001, §3.3).
//!
//! 1. **Boundary mesh** ([`mesh`]): every face of the reconstructed model
//!    is a boundary face (contact, fault or box), so the boundary mesh is
//!    the model's edge graph. A vertex where four manifold faces of one
//!    interface meet (a saddle of the Voronoi surface) is split into two
//!    vertices of degree three (paper, Fig. 4) by `split_edge`,
//!    `split_face` and `merge_faces`; the two halves start at the old
//!    position (a zero-length edge) and are then placed apart, each a
//!    quarter of the way toward the centroid of the face it alone keeps
//!    (the two faces lie on opposite sides of the saddle), within half
//!    its allowed ball.
//! 2. **Moves** ([`curvature`]): the §3.3.1 curvature step, or a
//!    Laplacian / Taubin step for comparison, on every movable vertex in
//!    a seeded random order, sweep after sweep until the total
//!    displacement of a sweep is below ε or the sweep limit is reached.
//!    A sweep runs in parallel (rayon) by colour classes: a greedy
//!    colouring in the sweep's random order puts in one class only movers
//!    that read no position another member writes (within two edges, or
//!    on a shared face), so a class's moves computed from one state equal
//!    a sequential visit of it, and the result does not depend on the
//!    number of threads.
//!    Near-duplicate Voronoi vertices (raw edges shorter than
//!    [`mesh::CLUSTER`] × spacing, from nearly co-spherical sites) move
//!    as one cluster by an umbrella step, so their tiny faces are
//!    translated rather than turned over.
//! 3. **Constraint** ([`constraint`], §3.3.2): every move is clamped into
//!    the vertex's allowed ball, a shrunk part of its own empty Delaunay
//!    ball; box vertices stay on their box planes; vertices on a triple
//!    line (an edge with other than two faces, or where the face kind
//!    changes) move as a curve along the line; junctions and box corners
//!    are fixed. The rule and why it keeps every site inside its own
//!    region are in [`constraint`]. A move that would turn over a triangle
//!    of the final triangulation (about its raw face's normal), or with
//!    [`SmoothConfig::keep_positive`] fold the surface (close a hinge
//!    under [`hinge::FOLD_ANGLE`] unless one was sharper), is halved, up
//!    to four times, and else not made ([`guard`]). After the sweeps, faces whose triangles still meet
//!    another improperly (exact test) get extra constrained umbrella
//!    steps, then are pulled back toward their start
//!    (`BoundaryMesh::untangle`; its steps are guarded too with
//!    [`SmoothConfig::keep_positive`]).
//! 4. **Triangulation** ([`mesh::triangulate`]): the faces, no longer
//!    planar, are fanned from a new centroid vertex with `split_face`, so
//!    every region is bounded by a watertight triangulated surface and
//!    [`Model::validate`] passes.
//! 5. **Measures** ([`measure`]): roughness (dihedral angles across
//!    interfaces, curvature deviation) before and after, sites honoured by
//!    an exact point-in-polyhedron test, exact self-intersection test
//!    (`rstar` candidates), region volume changes.
//!
//! ```
//! use glam::DVec3;
//! use terrane::data::{Formation, FormationTable, Provenance};
//! use terrane::discretize::{Rule, Site};
//! use terrane::geom::Aabb;
//! use terrane::reconstruct::{reconstruct, Config};
//! use terrane::smooth::{smooth, SmoothConfig};
//! let mut formations = FormationTable::new();
//! let top = formations.insert(Formation::new("Top")).unwrap();
//! let base = formations.insert(Formation::new("Base")).unwrap();
//! let mut sites = Vec::new();
//! let mut seed = 1u64;
//! for i in 0..5 {
//!     for j in 0..5 {
//!         for k in 0..5 {
//!             seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
//!             let jit = ((seed >> 40) as f64 / (1u64 << 24) as f64 - 0.5) * 0.4;
//!             let p = DVec3::new(i as f64 + 0.5 + jit, j as f64 + 0.5, k as f64 + 0.5 - jit);
//!             let f = if p.z + 0.3 * p.x > 3.0 { top } else { base };
//!             sites.push(Site { position: p, formation: f, rule: Rule::Point,
//!                               observation: Provenance::line("s.csv", 1), side: None });
//!         }
//!     }
//! }
//! let bounds = Aabb { min: DVec3::ZERO, max: DVec3::splat(5.0) };
//! let r = reconstruct(&sites, &formations, &bounds, &Config::default()).unwrap();
//! let (model, report) = smooth(&r, &SmoothConfig::default()).unwrap();
//! model.validate().unwrap();
//! assert_eq!(report.sites_honoured, report.sites_tested);
//! assert_eq!(report.self_intersections, 0);
//! ```

pub mod constraint;
pub mod curvature;
mod error;
pub mod guard;
pub mod hinge;
pub mod measure;
pub mod mesh;
pub mod split;
mod untangle;

pub use error::SmoothError;

use crate::reconstruct::Reconstruction;
use crate::topology::{Model, RegionId};
use glam::DVec3;

/// How vertices move in a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// §3.3.1: along the normal of the plane through the three neighbours,
    /// to the curvature interpolated from the neighbours' curvatures.
    Curvature,
    /// Umbrella operator: toward the mean of the neighbours, by `relax`.
    Laplacian,
    /// Taubin's λ|μ: a Laplacian step by `relax`, then one by `mu` (< 0),
    /// which does not shrink closed surfaces.
    Taubin {
        /// The inflating factor (Taubin's μ, typically −0.53 for λ = 0.5).
        mu: f64,
    },
}

/// Options of [`smooth`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothConfig {
    /// The move rule.
    pub method: Method,
    /// Fraction of each computed move applied (0 < relax ≤ 1).
    pub relax: f64,
    /// Shrink factor of the allowed ball (0 < shrink < 1): strict
    /// inequalities in [`constraint`].
    pub shrink: f64,
    /// Sweep limit.
    pub max_sweeps: usize,
    /// ε, the total displacement of a sweep below which smoothing stops;
    /// `None`: `relative_tolerance × spacing × movable vertices`, with the
    /// spacing the mean length of the Delaunay edges dual to the faces.
    pub tolerance: Option<f64>,
    /// See `tolerance`.
    pub relative_tolerance: f64,
    /// Seed of the random visiting order.
    pub seed: u64,
    /// Start and end with no triangle turned over and make no fold: the
    /// halves of each saddle split are placed so that every triangle
    /// around them is positive where a tried placement allows it
    /// ([`mesh::BoundaryMesh::separate_split_pairs`]), every move is also
    /// guarded against folds and the final untangling's steps like the
    /// sweeps' moves ([`guard`]; contacts the guarded untangling leaves
    /// are then cleared by unguarded steps, a fold being better than a
    /// self-intersection), and no vertex goes more than half way
    /// to a box side ([`constraint::apply`]; a topography vertex near the
    /// box left it by 8.8 m without this). On the 1000 m demo this takes the folds under
    /// [`hinge::FOLD_ANGLE`] from 2 028 to 37 (one under 1°), and the demo
    /// remeshed to 1000 m edges then meshes with TetGen at quality 1.4
    /// without reaching the Steiner cap. It smooths less where saddles
    /// are dense and sites close to the surface (a sphere sampled by site
    /// pairs keeps a mean dihedral angle of 0.43 rad instead of going to
    /// 0.085): off by default (the smoothing every earlier model was made
    /// with), on in the demo.
    pub keep_positive: bool,
}

impl Default for SmoothConfig {
    fn default() -> Self {
        SmoothConfig {
            method: Method::Curvature,
            relax: 0.5,
            shrink: 0.9,
            max_sweeps: 200,
            tolerance: None,
            relative_tolerance: 1e-4,
            seed: 0x5EED,
            keep_positive: false,
        }
    }
}

/// Roughness of the boundary.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Roughness {
    /// Mean dihedral angle (radians, 0 = flat) between adjacent triangles
    /// of one interface (edges with exactly two faces, neither a box face).
    pub mean_dihedral: f64,
    /// Largest such angle.
    pub max_dihedral: f64,
    /// Mean |κᵢ − mean κ of the neighbours| over surface vertices of
    /// degree three (1/length).
    pub curvature_deviation: f64,
}

/// Volume of one region before and after.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeChange {
    /// The region.
    pub region: RegionId,
    /// Raw volume.
    pub before: f64,
    /// Smoothed volume.
    pub after: f64,
}

/// What [`smooth`] did and measured.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SmoothReport {
    /// Degree-4 vertices split into two of degree 3.
    pub split_vertices: usize,
    /// Vertices moved by the surface rule, as a line, and fixed.
    pub surface_vertices: usize,
    /// Vertices on a triple line or box edge.
    pub line_vertices: usize,
    /// Junctions and box corners.
    pub fixed_vertices: usize,
    /// Sweeps done.
    pub sweeps: usize,
    /// Whether the last sweep moved less than ε.
    pub converged: bool,
    /// ε used.
    pub tolerance: f64,
    /// Total displacement of each sweep.
    pub displacement: Vec<f64>,
    /// Moves shortened by the ball constraint (all sweeps).
    pub clamped: usize,
    /// Moves halved or not made because they would turn a triangle of the
    /// final triangulation over (all sweeps).
    pub shortened: usize,
    /// Rounds of the final untangling (extra constrained umbrella steps,
    /// then pull-backs, of the vertices whose triangles meet improperly;
    /// see [`mesh::BoundaryMesh::untangle`]), 0 when none was needed.
    pub untangle_rounds: usize,
    /// The smoothing was made again from split halves placed with every
    /// triangle positive where possible, because the simple placement left
    /// contacts the untangling could not clear (never with
    /// `keep_positive`, which places them so from the start).
    pub replaced: bool,
    /// Triangles of the smoothed boundary.
    pub triangles: usize,
    /// Roughness of the raw boundary (same triangulation, raw positions).
    pub before: Roughness,
    /// Roughness of the smoothed boundary.
    pub after: Roughness,
    /// Sites in a region tested (air and mirrors are not).
    pub sites_tested: usize,
    /// Sites strictly inside their own region's smoothed boundary.
    pub sites_honoured: usize,
    /// Pairs of triangles that meet improperly (exact test).
    pub self_intersections: usize,
    /// Pairs of triangles of the smoothed boundary that meet at an edge
    /// under [`hinge::FOLD_ANGLE`]: folds of the surface (see
    /// [`hinge`]).
    pub folds: usize,
    /// Region volumes before and after.
    pub volumes: Vec<VolumeChange>,
}

impl SmoothReport {
    /// Whether the result keeps the ball rule's guarantees: every tested
    /// site inside its own smoothed region and no self-intersection.
    pub fn guarantees_hold(&self) -> bool {
        self.self_intersections == 0 && self.sites_honoured == self.sites_tested
    }

    /// Fraction of the tested sites honoured (1 when none was tested).
    pub fn honoured_fraction(&self) -> f64 {
        if self.sites_tested == 0 {
            1.0
        } else {
            self.sites_honoured as f64 / self.sites_tested as f64
        }
    }

    /// Largest relative volume change of a region.
    pub fn max_volume_change(&self) -> f64 {
        self.volumes
            .iter()
            .map(|v| ((v.after - v.before) / v.before.abs().max(f64::MIN_POSITIVE)).abs())
            .fold(0.0, f64::max)
    }
}

/// Umbrella rounds of the untangling ([`mesh::BoundaryMesh::untangle`]).
const UNTANGLE_SMOOTH: usize = 60;
/// Pull-back rounds of the untangling, the last back to the start.
const UNTANGLE_BACK: usize = 20;

/// What [`smooth_with_progress`] is doing, for a progress bar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SmoothStep {
    /// A sweep ended: `done` of at most `limit`, with its total
    /// displacement.
    Sweep {
        /// Sweeps done.
        done: usize,
        /// The sweep limit.
        limit: usize,
        /// Total displacement of this sweep.
        moved: f64,
    },
    /// The sweeps are over; the exact untangling runs.
    Untangling,
    /// Triangulating and measuring (sites honoured, self-intersections).
    Measuring,
}

/// Smooths the boundaries of `r`'s model on a copy and measures the
/// result (see the [module docs](self)). The returned model is in the same
/// local frame as `r.model()`, with every face a triangle.
pub fn smooth(
    r: &Reconstruction,
    cfg: &SmoothConfig,
) -> Result<(Model, SmoothReport), SmoothError> {
    smooth_with_progress(r, cfg, &mut |_| {})
}

/// [`smooth`], telling `progress` after every sweep and at each later
/// stage.
///
/// ```
/// # use glam::DVec3;
/// # use terrane::data::{Formation, FormationTable, Provenance};
/// # use terrane::discretize::{Rule, Site};
/// # use terrane::geom::Aabb;
/// # use terrane::reconstruct::{reconstruct, Config};
/// use terrane::smooth::{smooth_with_progress, SmoothConfig, SmoothStep};
/// # let mut formations = FormationTable::new();
/// # let top = formations.insert(Formation::new("Top")).unwrap();
/// # let base = formations.insert(Formation::new("Base")).unwrap();
/// # let mut sites = Vec::new();
/// # for i in 0..4 { for j in 0..4 { for k in 0..4 {
/// #     let p = DVec3::new(i as f64 + 0.5 + 0.1 * (j as f64), j as f64 + 0.5, k as f64 + 0.5 + 0.07 * (i as f64));
/// #     let f = if p.z > 2.0 { top } else { base };
/// #     sites.push(Site { position: p, formation: f, rule: Rule::Point,
/// #                       observation: Provenance::line("s.csv", 1), side: None });
/// # } } }
/// # let bounds = Aabb { min: DVec3::ZERO, max: DVec3::splat(4.0) };
/// # let r = reconstruct(&sites, &formations, &bounds, &Config::default()).unwrap();
/// let cfg = SmoothConfig { max_sweeps: 5, ..SmoothConfig::default() };
/// let mut sweeps = 0;
/// let (_model, report) = smooth_with_progress(&r, &cfg, &mut |step| {
///     if let SmoothStep::Sweep { done, .. } = step {
///         sweeps = done;
///     }
/// })
/// .unwrap();
/// assert_eq!(sweeps, report.sweeps);
/// ```
pub fn smooth_with_progress(
    r: &Reconstruction,
    cfg: &SmoothConfig,
    progress: &mut dyn FnMut(SmoothStep),
) -> Result<(Model, SmoothReport), SmoothError> {
    if !(cfg.shrink > 0.0 && cfg.shrink < 1.0) {
        return Err(SmoothError::Config(format!(
            "shrink = {} must lie strictly between 0 and 1 (the allowed ball must be smaller than the empty ball)",
            cfg.shrink
        )));
    }
    if !(cfg.relax > 0.0 && cfg.relax <= 1.0) {
        return Err(SmoothError::Config(format!(
            "relax = {} must lie in (0, 1]",
            cfg.relax
        )));
    }
    let mut model = r.model.clone();
    // Under an anisotropic metric the Delaunay balls, the allowed balls
    // and the curvature live in the transformed space: smooth there (the
    // reconstruction's proof that sites stay inside holds there) and map
    // the result back, a linear map that keeps every containment.
    let metric = r.frame.metric;
    if !metric.is_isotropic() {
        map_positions(&mut model, |p| metric.apply(p));
    }
    let mut report = SmoothReport::default();
    let mut pairs = mesh::face_pairs(r);
    report.split_vertices = split::split_degree_four(&mut model, &mut pairs)?;
    let mut bm = mesh::BoundaryMesh::extract(&model, r, &pairs, cfg.shrink)?;
    bm.keep_positive(cfg.keep_positive);
    report.surface_vertices = bm.count(mesh::Role::Surface);
    report.line_vertices = bm.count(mesh::Role::Line);
    report.fixed_vertices = bm.count(mesh::Role::Fixed);
    let movable = bm.movable();
    let eps = cfg
        .tolerance
        .unwrap_or(cfg.relative_tolerance * bm.spacing * movable.len().max(1) as f64);
    report.tolerance = eps;
    // Without `keep_positive` the halves of a split are placed by the
    // simplest rule, which lets the sweeps smooth most (a start with every
    // triangle positive constrains them: a sphere of site pairs keeps a
    // mean dihedral of 0.43 rad instead of going to 0.085). But the final
    // untangling pulls back to that start, and a start with triangles
    // turned over can hold contacts it cannot clear (16 on the
    // `tests/data` project): then the smoothing is made again from halves
    // placed by the search of `keep_positive`.
    // Only a run that may be made again needs the mesh before separation.
    let unsplit = (!cfg.keep_positive).then(|| bm.clone());
    let mut run = |bm: &mut mesh::BoundaryMesh, search: bool, report: &mut SmoothReport| {
        sweep_and_untangle(bm, movable.clone(), cfg, eps, search, progress, report)
    };
    let left = run(&mut bm, cfg.keep_positive, &mut report);
    if let Some(unsplit) = unsplit.filter(|_| left > 0) {
        bm = unsplit;
        run(&mut bm, true, &mut report);
        report.replaced = true;
    }
    report.after.curvature_deviation = curvature::curvature_deviation(&bm);
    progress(SmoothStep::Measuring);
    bm.write_positions(&mut model);
    let mut raw = mesh::triangulate(&mut model, &bm)?;
    if !metric.is_isotropic() {
        map_positions(&mut model, |p| metric.unapply(p));
        raw.iter_mut().for_each(|p| *p = metric.unapply(*p));
    }
    model.validate().map_err(SmoothError::Invalid)?;
    measure::measure(r, &model, &raw, &mut report);
    Ok((model, report))
}

/// The sweeps and the final untangling from the split halves placed by
/// [`mesh::BoundaryMesh::separate_split_pairs`] (`search`: the search of
/// `keep_positive`), into `report` (sweep counts and statistics are
/// those of this run). Returns the contacts left.
fn sweep_and_untangle(
    bm: &mut mesh::BoundaryMesh,
    movable: Vec<usize>,
    cfg: &SmoothConfig,
    eps: f64,
    search: bool,
    progress: &mut dyn FnMut(SmoothStep),
    report: &mut SmoothReport,
) -> usize {
    report.sweeps = 0;
    report.converged = false;
    report.displacement.clear();
    let mut rng = crate::delaunay::pure::order::SplitMix64(cfg.seed);
    let mut order = movable;
    bm.separate_split_pairs(search);
    // The raw curvature deviation is measured once the split halves are
    // apart (at one point they make every neighbouring sphere degenerate).
    report.before.curvature_deviation = curvature::curvature_deviation(bm);
    let mut stats = curvature::MoveStats::default();
    for _ in 0..cfg.max_sweeps {
        // Fisher–Yates with the seeded generator: the paper visits vertices
        // in random order so no direction of the mesh is favoured.
        for i in (1..order.len()).rev() {
            let j = rng.below(i + 1);
            order.swap(i, j);
        }
        let moved = curvature::sweep(bm, &order, cfg, &mut stats);
        report.sweeps += 1;
        report.displacement.push(moved);
        progress(SmoothStep::Sweep {
            done: report.sweeps,
            limit: cfg.max_sweeps,
            moved,
        });
        if moved < eps {
            report.converged = true;
            break;
        }
    }
    report.clamped = stats.clamped;
    report.shortened = stats.shortened;
    progress(SmoothStep::Untangling);
    let (mut rounds, mut left) = bm.untangle(UNTANGLE_SMOOTH, UNTANGLE_BACK, cfg.keep_positive);
    if left > 0 && cfg.keep_positive {
        // The guarded untangling pulls back to the start, and with
        // `keep_positive` the split halves' placement can leave contacts
        // there (the raw 1000 m demo of the 2001 method: 5): unguarded
        // steps then clear them, since a fold is a blemish and a
        // self-intersection a broken model.
        let (more, still) = bm.untangle(UNTANGLE_SMOOTH, UNTANGLE_BACK, false);
        rounds += more;
        left = still;
    }
    report.untangle_rounds = rounds;
    left
}

/// Moves every vertex of `model` by `f` and refits the face planes.
fn map_positions(model: &mut Model, f: impl Fn(DVec3) -> DVec3) {
    let vs: Vec<_> = model.topology.vertices().collect();
    for v in vs {
        if let Some(p) = model.position(v) {
            model.geometry.positions.set(v, Some(f(p)));
        }
    }
    let fs: Vec<_> = model.topology.faces().collect();
    for face in fs {
        model.refit_plane(face);
    }
}
