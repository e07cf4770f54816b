//! Topology-preserving isotropic remeshing of a model's boundary (MMT,
//! "Mesh Smoothing Operators"; Botsch & Kobbelt 2004).
//!
//! Every face of the model (interfaces, faults with their dangling parts,
//! box faces) is remeshed to a target edge length at once, as one triangle
//! complex ([`extract`]): *patches* are the surfaces of one kind between one
//! ordered pair of regions, *curves* the chains of feature edges (where
//! three or more face uses meet, where the kind or the regions change,
//! fault tips and lamina edges, box edges), *corners* their ends and box
//! corners. Curves are resampled along themselves (a curve vertex is
//! projected on its input polyline), surface vertices are projected on
//! their input patch, corners never move, except that two corners a
//! rounding apart (closer than [`pure::CORNER_MERGE`] of the target)
//! merge and a needle patch that narrow closes up when another patch
//! between the same regions remains ([`pure`]); edges below [`extract::MICRO_EDGE`] of the diagonal
//! are welded before anything is classified. The remeshed triangles
//! become the model's faces again, between the same regions, with the
//! same kinds and faults ([`rebuild`]). No new triangle is flatter than
//! [`pure::FLATNESS`], so no vertex ends on the inside of another edge.
//!
//! # What is checked, and the bound
//!
//! Every operation is made only if its triangles meet no other triangle
//! improperly, stay within the tolerance of their input patch, sweep over
//! no kept site, keep the regions around every shared edge in order and
//! make no fold sharper than [`guard::FOLD_ANGLE`] ([`guard`]): the local tests alone let folds start at the curves of a
//! raw Voronoi boundary. After the rounds, three things are measured
//! again over the whole result ([`check`]) and, where one
//! fails, the sizing field is refined there (a ball of half the local edge
//! length, graded by [`Sizing::GRADE`]) and more rounds run, up to
//! [`RemeshConfig::refinements`] times:
//!
//! * the **one-sided Hausdorff distance** from the new boundary to the
//!   input, sampled at the vertices (on the input by construction), edge
//!   midpoints and centroids of every triangle, each measured to the input
//!   triangles of its own patch, must not exceed
//!   [`RemeshConfig::tolerance`] (default a quarter of the edge length);
//! * every **site inside its formation** in the input model (exact ray
//!   parity) must still be inside it;
//! * **no two triangles may meet** other than in a shared edge or vertex
//!   (exact triangle–triangle tests).
//!
//! A remeshing that still fails one of them is refused
//! ([`RemeshError::Unfaithful`]), so the bound holds for every result
//! returned: at the samples, the new boundary is within the tolerance of
//! the input, patch by patch. `validate()` passes on every result (it is
//! run before returning).
//!
//! ```
//! use terrane::remesh::{remesh, RemeshConfig};
//! let (m, _) = terrane::mesh::testing::stacked_boxes();
//! let (out, report) = remesh(&m, &[], &RemeshConfig::new(0.25)).unwrap();
//! out.validate().unwrap();
//! assert!(report.triangles > 100);
//! assert!((report.volumes[0].after - 1.0).abs() < 1e-9);
//! ```

pub mod check;
pub mod extract;
pub mod grid;
pub mod guard;
pub mod pure;
pub mod rebuild;
pub mod reference;

use crate::data::FormationId;
use crate::smooth::VolumeChange;
use crate::topology::{EditError, Model, RegionId, TopologyError};
use extract::{Boundary, Class};
use glam::DVec3;
use reference::{Reference, Refinement, Sizing};
use thiserror::Error;

/// Which code remeshes the patches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RemeshBackend {
    /// Split / collapse / flip / relax in Rust ([`pure`]).
    #[default]
    Pure,
    /// CGAL's `isotropic_remeshing` for the inside of every patch, after
    /// the curves are resampled by [`pure`] (native builds only).
    Native,
}

/// What to remesh to.
#[derive(Clone, Debug, PartialEq)]
pub struct RemeshConfig {
    /// Target edge length (model units).
    pub edge: f64,
    /// Rounds of split, collapse, flip and relaxation (default 10).
    pub rounds: usize,
    /// Largest distance of the new boundary to the input (default
    /// `edge / 4`).
    pub tolerance: f64,
    /// Times the sizing field may be refined where a check fails
    /// (default 4).
    pub refinements: usize,
    /// Balls of shorter edges asked for up front (finer near
    /// observations).
    pub balls: Vec<Refinement>,
    /// The back end.
    pub backend: RemeshBackend,
    /// The formation of the exterior region inside the box (the air
    /// above a topography): its sites are kept out of every region.
    /// `None`: sites of formations no region has are not tested.
    pub air: Option<FormationId>,
}

impl RemeshConfig {
    /// Defaults for target edge length `edge`.
    pub fn new(edge: f64) -> RemeshConfig {
        RemeshConfig {
            edge,
            rounds: 10,
            tolerance: edge / 4.0,
            refinements: 4,
            balls: Vec::new(),
            backend: RemeshBackend::Pure,
            air: None,
        }
    }
}

/// Largest boundary, in triangles, a remeshing is allowed to make.
pub const MAX_TRIANGLES: f64 = 2e7;

/// What a remeshing did and how faithful it is.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RemeshReport {
    /// Triangles of the input's faces (after the micro weld of [`extract`]).
    pub input_triangles: usize,
    /// Triangles (faces) of the result.
    pub triangles: usize,
    /// Vertices of the result.
    pub vertices: usize,
    /// Patches, curves and corners of the boundary.
    pub patches: usize,
    /// Feature curves.
    pub curves: usize,
    /// Corners (fixed vertices).
    pub corners: usize,
    /// Operations of the pure rounds.
    pub counts: pure::Counts,
    /// Edge lengths of the result: shortest, mean, longest.
    pub edge_lengths: [f64; 3],
    /// Share of the edges within [4/5, 4/3] of their target length.
    pub in_band: f64,
    /// One-sided Hausdorff distance to the input (sampled, see the module
    /// docs).
    pub hausdorff: f64,
    /// The tolerance it was held to.
    pub tolerance: f64,
    /// Sites tested (inside their formation in the input).
    pub sites_tested: usize,
    /// Of those, sites no longer inside their formation.
    pub sites_outside: usize,
    /// Pairs of triangles meeting improperly.
    pub self_intersections: usize,
    /// Refinement balls added by the checks.
    pub refinement_balls: usize,
    /// Native back end: patches left with the pure triangles (refused by
    /// CGAL, or refined where a check failed).
    pub pure_patches: usize,
    /// Region volumes before and after.
    pub volumes: Vec<VolumeChange>,
    /// Patches of the input with no triangle left, in patch order: thin
    /// patches closed by roundings ([`pure`]'s module docs), needles or
    /// ones with another patch of their key left.
    pub closed: Vec<ClosedPatch>,
}

/// A patch of the input that closed up in a remeshing (a sliver of the
/// raw boundary, below the rounding bound), so no face stands for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosedPatch {
    /// Its regions, kind, fault and box plane.
    pub key: extract::PatchKey,
    /// Its area in the input.
    pub input_area: f64,
    /// Whether no face of the result has its regions, kind and fault: the
    /// two regions no longer meet across that kind of face.
    pub last_of_key: bool,
}

/// Why a remeshing failed.
#[derive(Debug, Error)]
pub enum RemeshError {
    /// The configuration is not usable.
    #[error("invalid remeshing request: {0}")]
    Invalid(String),
    /// The result would be too large.
    #[error("remeshing to edges of {edge} would make about {estimate:.3e} triangles (limit {limit:.0e}): use a longer edge")]
    TooLarge {
        /// Target edge.
        edge: f64,
        /// Estimated triangles.
        estimate: f64,
        /// [`MAX_TRIANGLES`].
        limit: f64,
    },
    /// The checks still fail after every refinement.
    #[error("the remeshed boundary is not faithful after {refinements} refinements: {sites_outside} sites outside their formation, {far} samples farther than {tolerance} from the input, {intersections} intersecting triangle pairs")]
    Unfaithful {
        /// Refinements made.
        refinements: usize,
        /// Sites that left their formation.
        sites_outside: usize,
        /// Samples beyond the tolerance.
        far: usize,
        /// The tolerance.
        tolerance: f64,
        /// Intersecting pairs.
        intersections: usize,
    },
    /// The topology refused the remeshed triangles (a defect).
    #[error("the remeshed triangles do not make a model: {0}")]
    Edit(#[from] EditError),
    /// The remeshed model does not validate (a defect).
    #[error("the remeshed model is invalid: {0}")]
    Topology(#[from] TopologyError),
    /// The native back end failed or is not built.
    #[error("native remeshing: {0}")]
    Native(String),
}

fn check_config(model: &Model, cfg: &RemeshConfig) -> Result<(), RemeshError> {
    if !(cfg.edge.is_finite() && cfg.edge > 0.0) {
        return Err(RemeshError::Invalid(format!(
            "the edge length must be a positive number, not {}",
            cfg.edge
        )));
    }
    if !(cfg.tolerance.is_finite() && cfg.tolerance > 0.0) {
        return Err(RemeshError::Invalid(format!(
            "the tolerance must be a positive number, not {}",
            cfg.tolerance
        )));
    }
    if cfg.rounds == 0 {
        return Err(RemeshError::Invalid("at least one round is needed".into()));
    }
    let area: f64 = model
        .topology()
        .faces()
        .filter_map(|f| model.face_area(f))
        .sum();
    let estimate = area / (cfg.edge * cfg.edge * 3f64.sqrt() / 4.0);
    if estimate > MAX_TRIANGLES {
        return Err(RemeshError::TooLarge {
            edge: cfg.edge,
            estimate,
            limit: MAX_TRIANGLES,
        });
    }
    Ok(())
}

/// Remeshes every face of `model` to edges of `cfg.edge` (see the module
/// docs), keeping each of `sites` (positions in the model's local frame,
/// formation) that is inside its formation there.
///
/// # Errors
/// [`RemeshError::Invalid`] / [`RemeshError::TooLarge`] up front;
/// [`RemeshError::Unfaithful`] when the checks still fail after every
/// refinement; [`RemeshError::Native`] when the native back end fails.
pub fn remesh(
    model: &Model,
    sites: &[(DVec3, FormationId)],
    cfg: &RemeshConfig,
) -> Result<(Model, RemeshReport), RemeshError> {
    check_config(model, cfg)?;
    let b = Boundary::extract(model);
    let r = Reference::new(&b);
    let before = check::sites_inside(
        model,
        (&b.pos, &b.tris),
        &b.tri_patch,
        &b.patches,
        sites,
        cfg.air,
    );
    let tested: Vec<(usize, (DVec3, FormationId))> = before
        .iter()
        .zip(sites)
        .enumerate()
        .filter(|(_, (inside, _))| **inside == Some(true))
        .map(|(i, (_, s))| (i, *s))
        .collect();
    let mut sizing = Sizing::new(cfg.edge, cfg.balls.clone());
    let mut work = pure::Work::new(&b);
    let mut counts = pure::Counts::default();
    let kept: Vec<(DVec3, FormationId)> = tested.iter().map(|x| x.1).collect();
    let mut g = guard::Guard::new(model, &b.patches, &r, cfg.tolerance, &kept, cfg.air);
    work.close_needles(&sizing, &mut g, &mut counts);
    let mut rounds = |w: &mut pure::Work, s: &Sizing, n: usize, c: &mut pure::Counts| {
        for _ in 0..n {
            w.round(&r, s, &mut g, c);
        }
    };
    rounds(&mut work, &sizing, cfg.rounds, &mut counts);
    let mut attempt = 0;
    // Native: patches where a check failed keep the pure triangles (CGAL
    // 5.5 remeshes to one uniform length, the refinement needs a field).
    let mut keep_pure = std::collections::HashSet::new();
    let mut pure_patches = 0;
    let mut cache = NativeCache::default();
    loop {
        let (pos, tris, patch, _) = match cfg.backend {
            RemeshBackend::Pure => work.compacted(),
            RemeshBackend::Native => {
                let (cols, left) = native_patches(&work, &sizing, &keep_pure, &mut cache)?;
                pure_patches = left;
                cols
            }
        };
        let (hausdorff, far) = check::deviation(&r, &pos, &tris, &patch, cfg.tolerance);
        let crossing = check::intersections(&pos, &tris);
        let out = rebuild::rebuild(model, &pos, &tris, &patch, &b.patches)?;
        let now = check::sites_inside(
            model,
            (&pos, &tris),
            &patch,
            &b.patches,
            &tested.iter().map(|x| x.1).collect::<Vec<_>>(),
            cfg.air,
        );
        let outside: Vec<DVec3> = tested
            .iter()
            .zip(&now)
            .filter(|(_, n)| **n != Some(true))
            .map(|(s, _)| s.1 .0)
            .collect();
        if far.is_empty() && crossing.is_empty() && outside.is_empty() {
            out.validate()?;
            let report = report(
                model,
                &out,
                &b,
                (&pos, &tris, &patch),
                &sizing,
                counts,
                hausdorff,
                cfg,
                tested.len(),
                sizing.balls().len() - cfg.balls.len(),
                pure_patches,
            );
            return Ok((out, report));
        }
        if cfg.backend == RemeshBackend::Native {
            let marked = keep_pure.len();
            let tree = rstar::RTree::bulk_load(
                tris.iter()
                    .zip(&patch)
                    .map(|(t, &p)| {
                        let c = t.map(|v| pos[v as usize]);
                        rstar::primitives::GeomWithData::new(
                            ((c[0] + c[1] + c[2]) / 3.0).to_array(),
                            p,
                        )
                    })
                    .collect(),
            );
            for x in far
                .iter()
                .map(|d| d.at)
                .chain(crossing.iter().copied())
                .chain(outside.iter().copied())
            {
                if let Some(n) = tree.nearest_neighbor(&x.to_array()) {
                    keep_pure.insert(n.data);
                }
            }
            // A failure in a patch CGAL remeshed is cured by keeping that
            // patch's pure triangles: try again before refining anything
            // (this ends: the set only grows, and a failure only in pure
            // patches goes on to the refinement).
            if keep_pure.len() > marked {
                continue;
            }
        }
        if attempt == cfg.refinements {
            return Err(RemeshError::Unfaithful {
                refinements: attempt,
                sites_outside: outside.len(),
                far: far.len(),
                tolerance: cfg.tolerance,
                intersections: crossing.len() / 2,
            });
        }
        attempt += 1;
        let floor = cfg.edge / 256.0;
        // Balls are added against the field as it was, so a cluster of
        // failures halves the length once, not once per failure.
        let mut next = Sizing::new(cfg.edge, sizing.balls().to_vec());
        let mut cells = std::collections::HashSet::new();
        for x in far
            .iter()
            .map(|d| d.at)
            .chain(crossing.iter().copied())
            .chain(outside.iter().copied())
        {
            let l = sizing.at(x);
            // One ball per cell of the local length in one batch.
            let cell = (x / l).floor().as_i64vec3().to_array();
            if !cells.insert((cell, l.to_bits())) {
                continue;
            }
            next.refine(Refinement {
                centre: x,
                radius: l,
                length: (0.5 * l).max(floor),
            });
        }
        sizing = next.rebuilt();
        rounds(&mut work, &sizing, 3, &mut counts);
        // New pure triangles: CGAL's results are of the old ones.
        cache = NativeCache::default();
    }
}

/// CGAL's result for each patch, valid while the pure triangles and the
/// sizing stay as they are: a retry that only keeps more patches pure
/// reuses them (every other patch's input is unchanged, so the result is
/// the one CGAL would give again).
#[derive(Default)]
struct NativeCache {
    #[cfg(all(feature = "native", not(feature = "pure-rust")))]
    patches: std::collections::HashMap<usize, Option<crate::native::remesh::RemeshedPatch>>,
}

/// The triangles of `work` with the inside of every patch not in
/// `keep_pure` remeshed by CGAL's `isotropic_remeshing` to the uniform
/// target (its curves and corners, from the pure rounds, fixed: both
/// sides of a curve keep sharing its vertices). A patch CGAL refuses
/// (e.g. two fans touching at a vertex) keeps its pure triangles.
/// Returns the result and the patches left pure.
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
#[allow(clippy::type_complexity)] // the four columns of `Work::compacted`
fn native_patches(
    work: &pure::Work,
    sizing: &Sizing,
    keep_pure: &std::collections::HashSet<u32>,
    cache: &mut NativeCache,
) -> Result<((Vec<DVec3>, Vec<[u32; 3]>, Vec<u32>, Vec<Class>), usize), RemeshError> {
    use rayon::prelude::*;
    let (pos, tris, patch, class) = work.compacted();
    let n_patches = patch.iter().map(|&p| p as usize + 1).max().unwrap_or(0);
    let mut of_patch: Vec<Vec<usize>> = vec![Vec::new(); n_patches];
    for (i, &p) in patch.iter().enumerate() {
        of_patch[p as usize].push(i);
    }
    let target = sizing.target();
    let wanted = |p: usize| !of_patch[p].is_empty() && !keep_pure.contains(&(p as u32));
    let todo: Vec<usize> = (0..n_patches)
        .filter(|&p| wanted(p) && !cache.patches.contains_key(&p))
        .collect();
    let fresh: Vec<(usize, Option<crate::native::remesh::RemeshedPatch>)> = todo
        .par_iter()
        .map(|&p| {
            let ts = &of_patch[p];
            let mut local = std::collections::HashMap::new();
            let mut global = Vec::new();
            let mut flat = Vec::with_capacity(3 * ts.len());
            for &t in ts {
                for v in tris[t] {
                    let l = *local.entry(v).or_insert_with(|| {
                        global.push(v);
                        global.len() as u32 - 1
                    });
                    flat.push(l);
                }
            }
            let xyz: Vec<f64> = global
                .iter()
                .flat_map(|&v| pos[v as usize].to_array())
                .collect();
            let fixed: Vec<u32> = global
                .iter()
                .enumerate()
                .filter(|(_, &v)| !matches!(class[v as usize], Class::Surface(_)))
                .map(|(l, _)| l as u32)
                .collect();
            let r = crate::native::remesh::remesh_patch(&xyz, &flat, &fixed, target, 3)
                .ok()
                .map(|mut r| {
                    // Input ids back to global vertex ids.
                    for id in r.input.iter_mut().flatten() {
                        *id = global[*id as usize];
                    }
                    r
                });
            (p, r)
        })
        .collect();
    cache.patches.extend(fresh);
    let results: Vec<Option<crate::native::remesh::RemeshedPatch>> = (0..n_patches)
        .map(|p| {
            if wanted(p) {
                cache.patches[&p].clone()
            } else {
                None
            }
        })
        .collect();
    let mut out_pos = pos.clone();
    let mut out_class = class.clone();
    let mut out_tris = Vec::with_capacity(tris.len());
    let mut out_patch = Vec::with_capacity(tris.len());
    let mut pure_left = 0;
    for (p, r) in results.into_iter().enumerate() {
        match r {
            None => {
                if !of_patch[p].is_empty() {
                    pure_left += 1;
                }
                for &t in &of_patch[p] {
                    out_tris.push(tris[t]);
                    out_patch.push(p as u32);
                }
            }
            Some(r) => {
                let ids: Vec<u32> = r
                    .input
                    .iter()
                    .enumerate()
                    .map(|(k, id)| match id {
                        Some(g) => *g,
                        None => {
                            out_pos.push(DVec3::from_slice(&r.xyz[3 * k..3 * k + 3]));
                            out_class.push(Class::Surface(p as u32));
                            out_pos.len() as u32 - 1
                        }
                    })
                    .collect();
                for t in r.triangles.chunks_exact(3) {
                    out_tris.push([ids[t[0] as usize], ids[t[1] as usize], ids[t[2] as usize]]);
                    out_patch.push(p as u32);
                }
            }
        }
    }
    // Vertices the remeshed patches no longer use are left out.
    let mut used = vec![u32::MAX; out_pos.len()];
    let (mut cpos, mut cclass) = (Vec::new(), Vec::new());
    for t in out_tris.iter_mut() {
        for v in t.iter_mut() {
            if used[*v as usize] == u32::MAX {
                used[*v as usize] = cpos.len() as u32;
                cpos.push(out_pos[*v as usize]);
                cclass.push(out_class[*v as usize]);
            }
            *v = used[*v as usize];
        }
    }
    Ok(((cpos, out_tris, out_patch, cclass), pure_left))
}

#[cfg(not(all(feature = "native", not(feature = "pure-rust"))))]
#[allow(clippy::type_complexity)] // the four columns of `Work::compacted`
fn native_patches(
    _work: &pure::Work,
    _sizing: &Sizing,
    _keep_pure: &std::collections::HashSet<u32>,
    _cache: &mut NativeCache,
) -> Result<((Vec<DVec3>, Vec<[u32; 3]>, Vec<u32>, Vec<Class>), usize), RemeshError> {
    Err(RemeshError::Native(
        "this build has no native back end (built with --features pure-rust): use the pure one"
            .into(),
    ))
}

#[allow(clippy::too_many_arguments)] // the parts of one result, borrowed
fn report(
    input: &Model,
    out: &Model,
    b: &Boundary,
    (pos, tris, patch): (&[DVec3], &[[u32; 3]], &[u32]),
    sizing: &Sizing,
    counts: pure::Counts,
    hausdorff: f64,
    cfg: &RemeshConfig,
    sites_tested: usize,
    refinement_balls: usize,
    pure_patches: usize,
) -> RemeshReport {
    let mut edges: Vec<(u32, u32)> = tris
        .iter()
        .flat_map(|t| [0, 1, 2].map(|k| extract::edge_key(t[k], t[(k + 1) % 3])))
        .collect();
    edges.sort_unstable();
    edges.dedup();
    let (mut lo, mut hi, mut sum, mut band) = (f64::INFINITY, 0.0f64, 0.0, 0usize);
    for &(a, c) in &edges {
        let (pa, pc) = (pos[a as usize], pos[c as usize]);
        let l = (pa - pc).length();
        let t = sizing.at(0.5 * (pa + pc));
        lo = lo.min(l);
        hi = hi.max(l);
        sum += l;
        if l >= 0.8 * t && l <= 4.0 / 3.0 * t {
            band += 1;
        }
    }
    let n = edges.len().max(1) as f64;
    RemeshReport {
        input_triangles: b.tris.len(),
        triangles: tris.len(),
        vertices: pos.len(),
        patches: b.patches.len(),
        curves: b.curves.len(),
        // Vertices welded away by the micro weld are in no triangle.
        corners: {
            let mut used = vec![false; b.class.len()];
            for &v in b.tris.iter().flatten() {
                used[v as usize] = true;
            }
            b.class
                .iter()
                .zip(&used)
                .filter(|&(c, &u)| u && *c == Class::Corner)
                .count()
        },
        counts,
        edge_lengths: [lo, sum / n, hi],
        in_band: band as f64 / n,
        hausdorff,
        tolerance: cfg.tolerance,
        sites_tested,
        sites_outside: 0,
        self_intersections: 0,
        refinement_balls,
        pure_patches,
        volumes: input
            .topology()
            .regions()
            .filter(|&g| g != RegionId::EXTERIOR)
            .map(|g| VolumeChange {
                region: g,
                before: input.region_volume(g).unwrap_or(f64::NAN),
                after: out.region_volume(g).unwrap_or(f64::NAN),
            })
            .collect(),
        closed: closed_patches(b, patch),
    }
}

/// The patches of `b` with no triangle in `patch` (the result's patch of
/// each triangle).
fn closed_patches(b: &Boundary, patch: &[u32]) -> Vec<ClosedPatch> {
    let mut left = vec![false; b.patches.len()];
    for &p in patch {
        left[p as usize] = true;
    }
    let same = |x: &extract::PatchKey, y: &extract::PatchKey| {
        (x.front, x.back, x.kind, x.fault) == (y.front, y.back, y.kind, y.fault)
            || (x.back, x.front, x.kind, x.fault) == (y.front, y.back, y.kind, y.fault)
    };
    let area = b.patch_areas();
    (0..b.patches.len())
        .filter(|&p| !left[p])
        .map(|p| {
            let key = b.patches[p];
            ClosedPatch {
                key,
                input_area: area[p],
                last_of_key: !(0..b.patches.len()).any(|q| left[q] && same(&b.patches[q], &key)),
            }
        })
        .collect()
}
