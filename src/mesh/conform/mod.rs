//! Pure-Rust conforming Delaunay tetrahedralisation of a multi-region PLC,
//! on the pure Delaunay back end ([`crate::delaunay::Backend::Pure`]).
//!
//! # Method
//!
//! *Conforming* (not constrained) Delaunay: Steiner points are added on
//! the boundary until every input segment and facet is a union of edges
//! and faces of the ordinary Delaunay tetrahedralisation of all points.
//!
//! 1. **Surface.** Every facet is triangulated (ear clipping) and then kept
//!    as a 2D Delaunay triangulation in the facet's plane by Lawson flips
//!    (exact `incircle` on in-plane coordinates); its polygon edges are
//!    *segments* that are never flipped. Neighbouring facets share their
//!    segments, so the two sides of an interface see the same triangles.
//! 2. **Segment recovery.** A subsegment that is not an edge of the
//!    current Delaunay tetrahedralisation is split: at its midpoint, or —
//!    when one end is an input vertex — at the power-of-two distance from
//!    that vertex nearest the midpoint (Ruppert's concentric shells, so
//!    segments meeting at a small angle are split at matching distances
//!    and stop encroaching on each other). The split point is added to
//!    every facet incident to the segment.
//! 3. **Facet recovery.** A subfacet that is not a Delaunay face is first
//!    flipped when its quadrilateral is co-circular and the Delaunay
//!    tetrahedralisation holds the other diagonal (ties broken by symbolic
//!    perturbation in 3D need not match the 2D ones); otherwise its longest
//!    edge is bisected (a subsegment split if it is a segment), and the
//!    facet is made Delaunay again by flips.
//! 4. Steps 2–3 repeat until nothing is missing. The test is exact and
//!    combinatorial (is this vertex pair / triple an edge / face of the
//!    tetrahedralisation?), so on exit every input facet **is** a union of
//!    mesh faces. Subfacets shrink under bisection until their equatorial
//!    spheres are empty, when they are Delaunay faces; this terminates for
//!    PLCs without very small input angles, and an iteration cap turns any
//!    other case into [`MeshError::RecoveryFailed`] rather than a wrong mesh.
//! 5. **Regions.** Cells are flood-filled from the cell containing each
//!    region seed, never crossing a subfacet; cells no seed reaches are
//!    outside the PLC (the notch of an L-shaped model) and are dropped. A
//!    flood that reaches another region's seed is reported as a leak.
//! 6. **Quality refinement.** Cells whose radius–edge ratio exceeds the
//!    bound (or whose volume exceeds the region's bound) get their
//!    circumcentre inserted, unless it encroaches upon a subsegment
//!    (strictly inside its diametral sphere) or subfacet (strictly inside
//!    its equatorial sphere), which is then split instead (Shewchuk's
//!    rules); circumcentres outside every region are skipped. Each round
//!    inserts at most one point per neighbourhood of the snapshot, then
//!    boundary recovery runs again. Shewchuk's analysis guarantees
//!    termination for bounds above 2 and input angles of at least 90°.
//!    Inputs with small angles or tiny features (reconstructed models
//!    have Voronoi edges of centimetres in kilometre-sized regions) make
//!    these rules cascade: each split near a small angle encroaches upon
//!    the next piece, and the shortest edge shrinks without end. So:
//!
//!    * **Small-feature rules.** While the mesh has at most
//!      [`PureConfig::soft_steiner_per_input`] Steiner points per input
//!      point (and per 1024 more, plus twice the points a volume bound
//!      asks for), the rules
//!      above run unrestricted — inputs without small features (every
//!      fixture of `mesh::testing`) meet the bound there. Past that
//!      budget ([`PureReport::small_feature_rules`]), for a cell bad by
//!      its radius–edge ratio only (volume-bad cells are always refined)
//!      and for a sliver of step 7: (a) a cell whose shortest edge is
//!      shorter than the floor `h₀` = [`PureConfig::feature_fraction`] ×
//!      the median input segment length is not refined — its shape is a
//!      feature of the input, or of recovery around one; (b) an
//!      encroached subsegment or subfacet is split only if the split
//!      point is at least the cell's shortest edge `l` from the ends of
//!      the edge it splits (Shewchuk's *Terminator* rule for small
//!      angles, carried to 3D): refinement never creates an edge shorter
//!      than the edge of the cell that asked for it. A cell left by (a)
//!      or (b) counts in [`PureReport::rejected_cells`].
//!    * **Guarantee.** Under the rules, a circumcentre is inserted only
//!      for cells with `l ≥ h₀`, at distance `R > q·l ≥ q·h₀` from every
//!      vertex (its circumsphere is empty), and a split of (b) creates
//!      edges of length at least `l ≥ h₀` along its piece; so refinement
//!      points are spaced at least `h₀` apart where they are placed, and
//!      the number the rules allow is bounded by packing. Boundary
//!      recovery after an insertion has no such bound, so a hard cap
//!      ends it: [`PureConfig::max_steiner_per_input`] Steiner points per
//!      input point (counted likewise), and the round cap
//!      [`PureConfig::max_refinement_rounds`]. Refinement therefore
//!      always ends, and says how: no cell above the bounds
//!      ([`PureReport::bad_cells_left`] = 0, the bound holds everywhere),
//!      stopped by the rules ([`PureReport::rejected_cells`] of the
//!      `bad_cells_left` cells kept by them), or at a cap
//!      ([`PureReport::capped`]); the report prints "refinement stopped:
//!      N tets still above the bounds". Conformity, regions and volumes
//!      hold in every case (steps 1–5 run after every round). On the
//!      demo model at 16 000 m the bound 2 stops by the rules, with the
//!      cells left above it at the model's small features.
//! 7. **Sliver removal.** Radius–edge refinement does not remove slivers
//!    (four nearly co-circular vertices: small radius–edge ratio, dihedral
//!    angles near 0° and 180°). Once step 6 has no bad cell left, every
//!    in-region cell whose smallest dihedral angle is below
//!    [`PureConfig::min_dihedral`] (default [`DEFAULT_MIN_DIHEDRAL`]°) is
//!    bad, worst first. Its circumcentre is tested against the protecting
//!    balls as in step 6: an encroached subsegment or subfacet is split
//!    instead. Otherwise the point inserted is chosen from the sliver's
//!    *picking region* (Li & Teng 2001): the circumcentre `c` and points
//!    at distance δR from it (R the circumradius, δ ∈ {0.1, 0.2, 0.35},
//!    14 directions each). For each candidate the Bowyer–Watson cavity is
//!    grown in the snapshot from the sliver (exact `insphere`); a
//!    candidate is rejected when the cavity would swallow a subfacet (the
//!    insertion would break conformity, so the candidate encroaches) or
//!    when a cell joining it to a cavity face is not positively oriented
//!    (exact `orient3d`: the candidate is outside the cavity's star, i.e.
//!    outside the region, or on a face). The candidate whose new cells
//!    have the largest smallest dihedral angle is inserted, and only if
//!    that angle exceeds the smallest angle of the cells it replaces (a
//!    strict local improvement). The cavities of one round's insertions
//!    stay clear of each other's neighbourhoods, so their evaluation on
//!    the round's snapshot is exact unless a boundary split of the same
//!    round reached them (correctness never depends on it: recovery runs
//!    after every round). Radius–edge refinement
//!    runs again whenever a sliver round created bad cells, then boundary
//!    recovery as always, so steps 1–6's guarantees (conformity,
//!    regions, the radius–edge bound when not capped) are kept.
//!    **Limits:** no angle is guaranteed — Li & Teng's bound is
//!    astronomically small and this is their algorithm with finitely
//!    many candidates. A sliver none of whose candidates improves it is
//!    left; the count is [`PureReport::slivers_left`], and the round cap
//!    [`PureConfig::max_sliver_rounds`] is reported as
//!    [`PureReport::sliver_capped`]. In practice, on the fixtures of
//!    `mesh::testing` with the default bound of 20°, every sliver goes
//!    within a few rounds (the smallest angle is 20–28°, against
//!    TetGen's 6–41°).
//!
//! Geometry decisions of the mesh (orientation, in-sphere, edge and face
//! membership) are exact; circumcentres and split points are rounded
//! constructions, so a Steiner point on a slanted facet lies on it to
//! rounding (points on axis-parallel facets, and midpoints of dyadic
//! coordinates, are exact).

pub mod flat;

use super::plc::Plc;
use super::quality::min_dihedral;
use super::{BoundaryFace, MeshError, TetMesh};
use crate::delaunay::mesh::FACET_VERTICES;
use crate::delaunay::pure::{incidence::Incidence, PureTriangulation};
use crate::delaunay::{Location, Tetrahedralization, Triangulation, NO_NEIGHBOR};
use crate::geom::polygon::newell;
use crate::geom::predicates::Sign;
use crate::geom::{circumcenter, insphere, orient3d};
use crate::topology::RegionId;
use glam::{DVec2, DVec3};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::RTree;
// Fx hashing: the keys are vertex ids, and SipHash was a measurable
// share of the mesher's time.
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

mod recover;
mod refine;
use refine::*;

/// The Steiner budgets of [`PureConfig::max_steiner_per_input`] and
/// [`PureConfig::soft_steiner_per_input`] also allow this many points per
/// unit of `per_input`, so that small inputs (a cube has 8 points) can
/// reach the bounds.
const MIN_STEINER_PER_BUDGET_UNIT: usize = 1024;

/// Default sliver bound of [`PureConfig::min_dihedral`], degrees.
pub const DEFAULT_MIN_DIHEDRAL: f64 = 20.0;

/// Limits and bounds of the pure mesher.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PureConfig {
    /// Radius–edge ratio bound for refinement (`None`: no refinement).
    pub radius_edge: Option<f64>,
    /// Volume bound applied to every region (seeds may carry their own).
    pub max_volume: Option<f64>,
    /// Rounds of boundary recovery before giving up.
    pub max_recovery_rounds: usize,
    /// Rounds of quality refinement before stopping (reported).
    pub max_refinement_rounds: usize,
    /// Total number of points before refinement stops (reported).
    pub max_points: usize,
    /// Hard Steiner-point cap of refinement and sliver removal, relative
    /// to the input size `n`: refinement stops (reported as
    /// [`PureReport::capped`]) once the mesh has more than
    /// `(n + 1024) × max_steiner_per_input + n` points plus, when a
    /// volume bound is set, twice the number of points that bound asks
    /// for (region volume / bound). See step 6 of the module docs.
    pub max_steiner_per_input: usize,
    /// The soft Steiner budget, in points per input point, counted like
    /// [`PureConfig::max_steiner_per_input`]: once the mesh has more
    /// points, the small-feature rules of step 6 are switched on.
    pub soft_steiner_per_input: usize,
    /// The small-feature floor of refinement, as a fraction of the median
    /// input segment length: a cell bad by its radius–edge ratio (or a
    /// sliver) whose shortest edge is shorter than this floor is not
    /// refined (it is a feature of the input, or of boundary recovery
    /// around it, not of the mesh). See step 6 of the module docs.
    pub feature_fraction: f64,
    /// Sliver removal (step 7): cells whose smallest dihedral angle is
    /// below this many degrees are removed by a point of their picking
    /// region (`None`: no sliver removal). Runs only after radius–edge or
    /// volume refinement, i.e. when one of those bounds is set.
    pub min_dihedral: Option<f64>,
    /// Rounds of sliver removal before stopping (reported).
    pub max_sliver_rounds: usize,
}

impl Default for PureConfig {
    fn default() -> Self {
        PureConfig {
            radius_edge: Some(2.0),
            max_volume: None,
            max_recovery_rounds: 200,
            max_refinement_rounds: 100,
            max_points: 2_000_000,
            max_steiner_per_input: 10,
            soft_steiner_per_input: 2,
            feature_fraction: 1.0 / 16.0,
            min_dihedral: Some(DEFAULT_MIN_DIHEDRAL),
            max_sliver_rounds: 40,
        }
    }
}

/// What the pure mesher did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PureReport {
    /// Steiner points on segments.
    pub segment_points: usize,
    /// Steiner points inside facets.
    pub facet_points: usize,
    /// Steiner points inside regions (circumcentres).
    pub volume_points: usize,
    /// Quality refinement rounds run.
    pub refinement_rounds: usize,
    /// True when refinement stopped at a cap with bad cells left.
    pub capped: bool,
    /// Cells still above the radius–edge or volume bound at the end.
    pub bad_cells_left: usize,
    /// Of the cells above the radius–edge bound in the last refinement
    /// round, those left by the small-feature rule (step 6): their
    /// circumcentre encroaches upon a subsegment or subfacet whose split
    /// would create an edge shorter than the cell's own shortest edge.
    #[serde(default)]
    pub rejected_cells: usize,
    /// True when the Steiner count passed the soft budget
    /// ([`PureConfig::soft_steiner_per_input`]) and the small-feature
    /// rules of step 6 were switched on.
    #[serde(default)]
    pub small_feature_rules: bool,
    /// Sliver removal rounds run (step 7).
    #[serde(default)]
    pub sliver_rounds: usize,
    /// Points inserted inside regions by sliver removal (also counted in
    /// `volume_points`).
    #[serde(default)]
    pub sliver_points: usize,
    /// Subsegment and subfacet splits made by sliver removal because a
    /// sliver's circumcentre encroached upon them (also counted in
    /// `segment_points` / `facet_points`).
    #[serde(default)]
    pub sliver_splits: usize,
    /// Lattice points inserted before recovery ([`mesh_pure_with`]).
    #[serde(default)]
    pub lattice_points: usize,
    /// True when sliver removal stopped at its round or point cap.
    #[serde(default)]
    pub sliver_capped: bool,
    /// Cells still below the dihedral bound at the end (no insertion in
    /// their picking region improved them, or a cap was reached).
    #[serde(default)]
    pub slivers_left: usize,
    /// Flat cells with two faces on one facet removed by a 3–2 flip at
    /// the end ([`flat`]).
    #[serde(default)]
    pub facet_slivers_removed: usize,
    /// Such cells left (their neighbours were no pyramid over them).
    #[serde(default)]
    pub facet_slivers_left: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Input,
    Segment,
    Facet,
    Volume,
}

/// In-plane orthonormal coordinates of a facet. Axis-parallel facets use
/// the two other axes directly, so their coordinates are exact.
#[derive(Clone, Copy, Debug)]
struct Frame2 {
    origin: DVec3,
    u: DVec3,
    v: DVec3,
}

impl Frame2 {
    fn new(normal: DVec3, origin: DVec3) -> Frame2 {
        let n = normal.normalize();
        let axis = [DVec3::X, DVec3::Y, DVec3::Z];
        for k in 0..3 {
            if normal[(k + 1) % 3] == 0.0 && normal[(k + 2) % 3] == 0.0 {
                let s = normal[k].signum();
                // (u, v, n) right-handed: u × v = n.
                let (u, v) = (axis[(k + 1) % 3], axis[(k + 2) % 3] * s);
                return Frame2 {
                    origin: DVec3::ZERO,
                    u,
                    v,
                };
            }
        }
        let helper = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let u = helper.cross(n).normalize();
        let v = n.cross(u);
        Frame2 { origin, u, v }
    }

    fn apply(&self, p: DVec3) -> DVec2 {
        let d = p - self.origin;
        DVec2::new(d.dot(self.u), d.dot(self.v))
    }
}

fn orient2(a: DVec2, b: DVec2, c: DVec2) -> Sign {
    let k = |p: DVec2| robust::Coord { x: p.x, y: p.y };
    Sign::of(robust::orient2d(k(a), k(b), k(c)))
}

fn incircle(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> Sign {
    let k = |p: DVec2| robust::Coord { x: p.x, y: p.y };
    Sign::of(robust::incircle(k(a), k(b), k(c), k(d)))
}

fn key2(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

fn key3(t: [u32; 3]) -> [u32; 3] {
    let mut t = t;
    t.sort_unstable();
    t
}

/// One facet's triangulation: triangles counter-clockwise in its frame,
/// a directed-edge index, and tombstones for removed triangles.
#[derive(Clone, Debug)]
struct FacetMesh {
    frame: Frame2,
    tris: Vec<Option<[u32; 3]>>,
    edge: HashMap<(u32, u32), usize>,
}

impl FacetMesh {
    fn add(&mut self, t: [u32; 3]) {
        let i = self.tris.len();
        self.tris.push(Some(t));
        for k in 0..3 {
            self.edge.insert((t[k], t[(k + 1) % 3]), i);
        }
    }

    fn remove(&mut self, i: usize) -> [u32; 3] {
        let t = self.tris[i].take().expect("live triangle");
        for k in 0..3 {
            self.edge.remove(&(t[k], t[(k + 1) % 3]));
        }
        t
    }

    /// The live triangle holding the directed edge `a → b`, rotated so
    /// that it reads `[a, b, c]`.
    fn across(&self, a: u32, b: u32) -> Option<(usize, u32)> {
        let &i = self.edge.get(&(a, b))?;
        let t = self.tris[i]?;
        let k = t.iter().position(|&x| x == a)?;
        Some((i, t[(k + 2) % 3]))
    }

    fn live(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.tris.iter().flatten().copied()
    }
}

struct State<'a> {
    plc: &'a Plc,
    pts: Vec<DVec3>,
    kind: Vec<Kind>,
    /// Subsegment → its input segment.
    subsegs: HashMap<(u32, u32), u32>,
    /// Facets incident to each input segment.
    seg_facets: Vec<Vec<u32>>,
    facets: Vec<FacetMesh>,
    tri: PureTriangulation,
    /// Scratch and hint of the edge and face queries of recovery.
    inc: Incidence,
    /// Median length of the input segments (the scale of the input).
    median_segment: f64,
    report: PureReport,
}

/// The tetrahedralisation after recovery, for flooding and refinement,
/// with the map from the triangulation's cell slots to its cells. Recovery
/// itself asks the triangulation (local edge and face queries), so a
/// snapshot is taken once per refinement round, not once per recovery
/// round, and holds no hashed edge or face sets.
struct Snapshot {
    mesh: Tetrahedralization,
    /// Cell → the triangulation's slot of it.
    slot: Vec<u32>,
    /// Slot → cell (`NO_NEIGHBOR` for ghosts and free slots).
    index: Vec<u32>,
}

impl Snapshot {
    fn of(tri: &PureTriangulation) -> Snapshot {
        let (mesh, slot, index) = tri.snapshot_with_slots();
        Snapshot { mesh, slot, index }
    }

    /// The cell holding `q` in `tri` (which must be the triangulation this
    /// snapshot was taken of), found by a walk from cell `from` when given;
    /// `None` outside the hull. When `q` lies on a face, an edge or a
    /// vertex, the first of the cells sharing it (in snapshot order), so
    /// the choice does not depend on where the walk came from.
    fn cell_at(
        &self,
        tri: &PureTriangulation,
        inc: &mut Incidence,
        q: DVec3,
        from: Option<usize>,
    ) -> Option<usize> {
        let c = tri.finite_cell_at(q, from.map(|k| self.slot[k]))?;
        let k = match self.index[c as usize] {
            NO_NEIGHBOR => return None,
            k => k as usize,
        };
        let t = self.mesh.tetrahedra[k];
        let p = t.map(|v| self.mesh.points[v as usize]);
        let on: Vec<u32> = (0..4)
            .filter(|&i| {
                let mut r = p;
                r[i] = q;
                orient3d(r[0], r[1], r[2], r[3]) != Sign::Zero
            })
            .map(|i| t[i])
            .collect();
        if on.len() == 4 {
            return Some(k);
        }
        // The cells around the shared face, edge or vertex: those of the
        // star of its first vertex that hold the others.
        let mut first = k;
        tri.for_star(on[0], inc, |slot| {
            let i = self.index[slot as usize];
            if i != NO_NEIGHBOR {
                let cell = self.mesh.tetrahedra[i as usize];
                if on.iter().all(|v| cell.contains(v)) {
                    first = first.min(i as usize);
                }
            }
        });
        Some(first)
    }
}

/// Mesh `plc` (already validated) with the pure conforming mesher.
///
/// # Errors
/// [`MeshError::Delaunay`] from the back end, [`MeshError::RecoveryFailed`]
/// when the boundary is not recovered within the cap,
/// [`MeshError::RegionLeak`] / [`MeshError::SeedOutside`] if flooding
/// finds an inconsistent region.
pub fn mesh_pure(plc: &Plc, cfg: &PureConfig) -> Result<(TetMesh, PureReport), MeshError> {
    mesh_pure_with(plc, cfg, &[])
}

/// [`mesh_pure`] with `interior` points (local frame, strictly inside
/// the regions and clear of the boundary: a lattice's, see
/// [`crate::mesh::lattice`]) inserted before boundary recovery, so the
/// mesh grows from them.
pub fn mesh_pure_with(
    plc: &Plc,
    cfg: &PureConfig,
    interior: &[DVec3],
) -> Result<(TetMesh, PureReport), MeshError> {
    let mut st = State::new(plc)?;
    for &p in interior {
        if st.try_add_point(p, Kind::Volume)?.is_some() {
            // Counted apart from refinement's points.
            st.report.volume_points -= 1;
            st.report.lattice_points += 1;
        }
    }
    let mut snap;
    let mut region;
    let refining = cfg.radius_edge.is_some()
        || cfg.max_volume.is_some()
        || plc.seeds.iter().any(|s| s.max_volume.is_some());
    let cap = st.point_cap(cfg, cfg.max_steiner_per_input);
    let soft = st.point_cap(cfg, cfg.soft_steiner_per_input);
    loop {
        snap = st.recover(cfg.max_recovery_rounds)?;
        region = st.flood(&snap)?;
        if !refining {
            break;
        }
        if !st.report.small_feature_rules && st.pts.len() >= soft {
            st.report.small_feature_rules = true;
        }
        let (bad, kept) = st.bad_cells(&snap, &region, cfg);
        st.report.bad_cells_left = bad.len() + kept;
        st.report.rejected_cells = kept;
        if !bad.is_empty() {
            if st.report.refinement_rounds >= cfg.max_refinement_rounds || st.pts.len() >= cap {
                st.report.capped = true;
                break;
            }
            st.report.refinement_rounds += 1;
            let (inserted, rejected) = st.refine(&snap, &region, &bad)?;
            st.report.rejected_cells = kept + rejected;
            if inserted > 0 {
                continue;
            }
            if rejected == 0 {
                st.report.capped = true;
                break;
            }
            // Every bad cell left is one the small-feature rules keep:
            // refinement is over; go on to sliver removal.
        }
        // Step 7: radius–edge and volume bounds hold (but for cells the
        // small-feature rule keeps); remove slivers.
        let Some(bound) = cfg.min_dihedral else {
            break;
        };
        let (slivers, kept) = st.slivers(&snap, &region, bound, cfg);
        st.report.slivers_left = slivers.len() + kept;
        if slivers.is_empty() {
            break;
        }
        if st.report.sliver_rounds >= cfg.max_sliver_rounds || st.pts.len() >= cap {
            st.report.sliver_capped = true;
            break;
        }
        st.report.sliver_rounds += 1;
        if st.remove_slivers(&snap, &region, &slivers)? == 0 {
            break;
        }
    }
    let mut mesh = st.output(&snap, &region);
    // The cells' badness as `bad_cells` judges it, so the report's count
    // of cells left above the bounds stays the output's.
    let floor = st.feature_floor(cfg);
    let bad = |p: [DVec3; 4], r: u32| -> Option<bool> {
        let too_big = st
            .max_volume(RegionId(r), cfg)
            .is_some_and(|m| crate::geom::tet_volume(p[0], p[1], p[2], p[3]) > m);
        let too_bad = cfg
            .radius_edge
            .is_some_and(|q| crate::mesh::quality::radius_edge(p) > q);
        (too_big || too_bad).then(|| !too_big && refine::shortest_edge(p) < floor)
    };
    let flat = flat::remove_facet_slivers(&mut mesh, &bad);
    if refining {
        let change = |n: usize, d: isize| n.saturating_add_signed(d);
        st.report.bad_cells_left = change(st.report.bad_cells_left, flat.bad_change[0]);
        st.report.rejected_cells = change(st.report.rejected_cells, flat.bad_change[1]);
    }
    st.report.facet_slivers_removed = flat.removed;
    st.report.facet_slivers_left = flat.left;
    Ok((mesh, st.report))
}

impl<'a> State<'a> {
    fn new(plc: &'a Plc) -> Result<State<'a>, MeshError> {
        let tris = plc.triangulate_facets()?;
        let mut subsegs = HashMap::default();
        let mut seg_facets: Vec<Vec<u32>> = Vec::new();
        let mut facets = Vec::with_capacity(plc.facets.len());
        for (fi, (f, ts)) in plc.facets.iter().zip(&tris).enumerate() {
            let m = f.polygon.len();
            for k in 0..m {
                let key = key2(f.polygon[k], f.polygon[(k + 1) % m]);
                let s = *subsegs.entry(key).or_insert_with(|| {
                    seg_facets.push(Vec::new());
                    (seg_facets.len() - 1) as u32
                });
                seg_facets[s as usize].push(fi as u32);
            }
            let p: Vec<DVec3> = f.polygon.iter().map(|&v| plc.points[v as usize]).collect();
            let mut fm = FacetMesh {
                frame: Frame2::new(newell(&p), p[0]),
                tris: Vec::new(),
                edge: HashMap::default(),
            };
            for &t in ts {
                fm.add(t);
            }
            facets.push(fm);
        }
        let tri = PureTriangulation::new(&plc.points)?;
        let mut lengths: Vec<f64> = subsegs
            .keys()
            .map(|&(a, b)| (plc.points[a as usize] - plc.points[b as usize]).length())
            .collect();
        let median_segment = if lengths.is_empty() {
            0.0
        } else {
            let k = lengths.len() / 2;
            *lengths.select_nth_unstable_by(k, f64::total_cmp).1
        };
        let mut st = State {
            plc,
            pts: plc.points.clone(),
            kind: vec![Kind::Input; plc.points.len()],
            subsegs,
            seg_facets,
            facets,
            tri,
            inc: Incidence::default(),
            median_segment,
            report: PureReport::default(),
        };
        for f in 0..st.facets.len() {
            st.make_delaunay(f);
        }
        Ok(st)
    }

    /// A point cap of refinement: `per_input` Steiner points per input
    /// point plus twice what the volume bounds ask for (see
    /// [`PureConfig::max_steiner_per_input`]), never above
    /// [`PureConfig::max_points`].
    fn point_cap(&self, cfg: &PureConfig, per_input: usize) -> usize {
        let n = self.plc.points.len();
        let mut cap = n
            .saturating_mul(1 + per_input)
            .saturating_add(per_input.saturating_mul(MIN_STEINER_PER_BUDGET_UNIT));
        for s in &self.plc.seeds {
            if let Some(a) = self.max_volume(s.region, cfg) {
                let asked = self.plc.region_volume(s.region) / a;
                cap = cap.saturating_add((2.0 * asked.min(1e12)).ceil() as usize);
            }
        }
        cap.min(cfg.max_points)
    }

    fn uv(&self, f: usize, v: u32) -> DVec2 {
        self.facets[f].frame.apply(self.pts[v as usize])
    }

    fn add_point(&mut self, p: DVec3, kind: Kind) -> Result<u32, MeshError> {
        self.try_add_point(p, kind)?
            .ok_or_else(|| MeshError::Internal(format!("Steiner point {p} duplicates a vertex")))
    }

    /// Inserts `p`; `None` when it has exactly the coordinates of a vertex
    /// (a subsegment or facet edge split so often that its midpoint rounds
    /// onto a vertex: seen after minutes of refinement of the 2000 m demo
    /// at 1.4). The triangulation numbers the duplicate anyway, so it is
    /// kept as a point no cell uses, to keep the indices in step; the
    /// mesh's unused points are dropped at the end.
    fn try_add_point(&mut self, p: DVec3, kind: Kind) -> Result<Option<u32>, MeshError> {
        let ins = self.tri.insert(p)?;
        let i = self.pts.len() as u32;
        if ins.index != i {
            return Err(MeshError::Internal(format!(
                "the triangulation numbered Steiner point {p} {}, expected {i}",
                ins.index
            )));
        }
        self.pts.push(p);
        self.kind.push(kind);
        if ins.is_duplicate() {
            return Ok(None);
        }
        match kind {
            Kind::Segment => self.report.segment_points += 1,
            Kind::Facet => self.report.facet_points += 1,
            Kind::Volume => self.report.volume_points += 1,
            Kind::Input => {}
        }
        Ok(Some(i))
    }

    /// Lawson flips over the whole facet until it is Delaunay in its plane.
    fn make_delaunay(&mut self, f: usize) {
        let mut stack: Vec<(u32, u32)> = self.facets[f]
            .live()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .collect();
        while let Some((a, b)) = stack.pop() {
            if let Some(new) = self.flip_if_illegal(f, a, b) {
                stack.extend(new);
            }
        }
    }

    /// Flip edge `ab` of facet `f` when it is not a segment and the apex
    /// across it lies strictly inside the circumcircle; returns the four
    /// edges of the new quadrilateral to check next.
    fn flip_if_illegal(&mut self, f: usize, a: u32, b: u32) -> Option<[(u32, u32); 4]> {
        if self.subsegs.contains_key(&key2(a, b)) {
            return None;
        }
        let fm = &self.facets[f];
        let (_, c) = fm.across(a, b)?;
        let (_, d) = fm.across(b, a)?;
        let [pa, pb, pc, pd] = [a, b, c, d].map(|v| self.uv(f, v));
        if incircle(pa, pb, pc, pd) != Sign::Positive {
            return None;
        }
        self.flip(f, a, b)
            .then_some([(a, d), (d, b), (b, c), (c, a)])
    }

    /// Replace triangles `[a, b, c]` and `[b, a, d]` by `[c, a, d]` and
    /// `[d, b, c]` when the quadrilateral is strictly convex.
    fn flip(&mut self, f: usize, a: u32, b: u32) -> bool {
        let fm = &self.facets[f];
        let (Some((i, c)), Some((j, d))) = (fm.across(a, b), fm.across(b, a)) else {
            return false;
        };
        let [pa, pb, pc, pd] = [a, b, c, d].map(|v| self.uv(f, v));
        if orient2(pc, pa, pd) != Sign::Positive || orient2(pd, pb, pc) != Sign::Positive {
            return false;
        }
        let fm = &mut self.facets[f];
        fm.remove(i);
        fm.remove(j);
        fm.add([c, a, d]);
        fm.add([d, b, c]);
        true
    }

    /// Region of every cell: flood fill from the seeds, never across a
    /// subfacet; `EXTERIOR` for cells no seed reaches.
    fn flood(&mut self, snap: &Snapshot) -> Result<Vec<RegionId>, MeshError> {
        let blocked = self.subfacet_set();
        let mesh = &snap.mesh;
        let mut region = vec![RegionId::EXTERIOR; mesh.tetrahedra.len()];
        let plc = self.plc;
        for s in &plc.seeds {
            let Some(start) = snap.cell_at(&self.tri, &mut self.inc, s.point, None) else {
                return Err(MeshError::SeedOutside { region: s.region });
            };
            if region[start] == s.region {
                continue;
            }
            if region[start] != RegionId::EXTERIOR {
                return Err(MeshError::RegionLeak {
                    first: region[start],
                    second: s.region,
                });
            }
            region[start] = s.region;
            let mut stack = vec![start];
            while let Some(c) = stack.pop() {
                let t = mesh.tetrahedra[c];
                for (&n, fv) in mesh.neighbors[c].iter().zip(FACET_VERTICES) {
                    if n == NO_NEIGHBOR {
                        continue;
                    }
                    if blocked.contains(&key3(fv.map(|k| t[k]))) {
                        continue;
                    }
                    let n = n as usize;
                    if region[n] == s.region {
                        continue;
                    }
                    if region[n] != RegionId::EXTERIOR {
                        return Err(MeshError::RegionLeak {
                            first: region[n],
                            second: s.region,
                        });
                    }
                    region[n] = s.region;
                    stack.push(n);
                }
            }
        }
        Ok(region)
    }

    fn output(&self, snap: &Snapshot, region: &[RegionId]) -> TetMesh {
        let mut tets = Vec::new();
        let mut tet_region = Vec::new();
        for (c, t) in snap.mesh.tetrahedra.iter().enumerate() {
            if region[c] != RegionId::EXTERIOR {
                tets.push(*t);
                tet_region.push(region[c].0);
            }
        }
        let mut boundary = Vec::new();
        for (f, fm) in self.facets.iter().enumerate() {
            for t in fm.live() {
                boundary.push(BoundaryFace {
                    vertices: t,
                    facet: f as u32,
                });
            }
        }
        let mut mesh = TetMesh {
            origin: self.plc.origin,
            points: self.pts.clone(),
            tets,
            tet_region,
            boundary,
            input_points: self.plc.points.len(),
            facet_faces: self
                .plc
                .facets
                .iter()
                .map(|f| f.face.map(|x| x.0))
                .collect(),
        };
        mesh.drop_unused_points();
        mesh
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::testing::{stacked_boxes, unit_cube};

    #[test]
    fn picking_region_is_the_circumcentre_and_three_shells() {
        let c = DVec3::new(1.0, 2.0, 3.0);
        let q: Vec<DVec3> = picking_region(c, 2.0).collect();
        assert_eq!(q.len(), 1 + 14 * PICKING_SHELLS.len());
        assert_eq!(q[0], c);
        for (k, d) in PICKING_SHELLS.iter().enumerate() {
            for p in &q[1 + 14 * k..1 + 14 * (k + 1)] {
                assert!(((*p - c).length() - 2.0 * d).abs() < 1e-12);
            }
        }
    }

    /// The cavity grown from a cell is every cell whose circumsphere holds
    /// the point (brute force), and its new cells are positive.
    #[test]
    fn cavity_matches_brute_force() {
        let (m, _) = unit_cube();
        let plc = Plc::from_model(&m).unwrap();
        let mut st = State::new(&plc).unwrap();
        for p in [
            DVec3::new(0.3, 0.4, 0.5),
            DVec3::new(0.6, 0.5, 0.3),
            DVec3::new(0.5, 0.7, 0.6),
        ] {
            st.add_point(p, Kind::Volume).unwrap();
        }
        let snap = Snapshot::of(&st.tri);
        let none = HashSet::default();
        let corners = |c: usize| snap.mesh.tetrahedra[c].map(|v| st.pts[v as usize]);
        let mut checked = 0;
        for q in [DVec3::new(0.45, 0.5, 0.45), DVec3::new(0.2, 0.8, 0.3)] {
            let holding: Vec<usize> = (0..snap.mesh.tetrahedra.len())
                .filter(|&c| {
                    let p = corners(c);
                    insphere(p[0], p[1], p[2], p[3], q) == Sign::Positive
                })
                .collect();
            let (mut cavity, new_min) = st.cavity(&snap, &none, holding[0], q).unwrap();
            cavity.sort_unstable();
            assert_eq!(cavity, holding);
            assert!(new_min > 0.0 && new_min < 90.0);
            // With every face blocked, no cavity of more than one cell.
            let all: HashSet<[u32; 3]> = snap
                .mesh
                .tetrahedra
                .iter()
                .flat_map(|t| FACET_VERTICES.map(|f| key3(f.map(|k| t[k]))))
                .collect();
            assert_eq!(
                st.cavity(&snap, &all, holding[0], q).is_none(),
                holding.len() > 1
            );
            checked += 1;
        }
        assert_eq!(checked, 2);
        // A point outside every circumsphere of the cell: no cavity.
        assert!(st.cavity(&snap, &none, 0, DVec3::splat(10.0)).is_none());
    }

    #[test]
    fn sliver_removal_meets_the_bound_and_keeps_the_regions() {
        let (m, [lower, upper]) = stacked_boxes();
        let plc = Plc::from_model(&m).unwrap();
        let base = PureConfig {
            max_volume: Some(0.02),
            ..PureConfig::default()
        };
        let off = PureConfig {
            min_dihedral: None,
            ..base
        };
        let (before, rep0) = mesh_pure(&plc, &off).unwrap();
        let (after, rep) = mesh_pure(&plc, &base).unwrap();
        let q0 = super::super::MeshQuality::of(&before);
        let q = super::super::MeshQuality::of(&after);
        assert_eq!(rep0.sliver_rounds, 0);
        assert!(q0.min_dihedral < DEFAULT_MIN_DIHEDRAL);
        assert!(rep.sliver_rounds > 0 && rep.sliver_points > 0);
        assert!(!rep.sliver_capped && rep.slivers_left == 0, "{rep:?}");
        assert!(q.min_dihedral >= DEFAULT_MIN_DIHEDRAL, "{}", q.min_dihedral);
        assert!(q.max_radius_edge <= 2.0);
        for r in [lower, upper] {
            assert!((after.region_volume(r) - 1.0).abs() < 1e-12);
        }
    }
}
