//! The stratigraphic mesh operator (Mello & Cavalcanti, MMT, "Stratigraphic
//! Mesh Operator", Fig. 19): a mesh whose elements follow the time lines of
//! each layer.
//!
//! 1. **Relative ages.** The rock formations in stratigraphic order get
//!    ranks 0, 1, … (youngest first). A layer of rank `i` spans ages
//!    `[i, i + 1]`: its top horizon has age `i`, its base `i + 1`, so the
//!    age is continuous across a conformable contact (the base of one layer
//!    is the top of the next).
//! 2. **Laplace on a background mesh.** Each region (a layer, or one fault
//!    block of it) of a conforming tetrahedral mesh is solved on its own:
//!    P1 finite elements, `Δa = 0`, the region's faces against a younger
//!    formation at age `i`, against an older one at `i + 1` (Dirichlet),
//!    every other face (box sides, faults, a block of the same formation)
//!    free (natural, zero flux). A layer without a top horizon (the
//!    youngest, under the ground or the box top) takes its upward-facing
//!    outer faces in its place, one without a base (the oldest) its
//!    downward-facing outer faces (the box floor): proportional layering,
//!    reported per layer. A node on both the top and the base (a
//!    pinch-out) takes the mean. The system is solved by sparse Cholesky
//!    ([`crate::geom::sparse`]); values are clamped to the layer's interval
//!    (P1 on obtuse tetrahedra need not keep the maximum principle).
//! 3. **Isochrons.** `lines` time lines per layer at ages
//!    `i + k/(lines + 1)`, `k = 1..=lines`. The field is linear in each
//!    tetrahedron, so each isochron is planar there: the level sets of the
//!    P1 field, exactly. A node whose age is within `snap` of a level
//!    spacing of a level is moved onto it (in age, not in space), so no
//!    piece thinner than that is made next to a node.
//! 4. **The constrained mesh.** Every background tetrahedron is cut by the
//!    isochrons through it into convex slabs; each slab is split into
//!    tetrahedra by *pulling* its smallest vertex: every face polygon is
//!    fanned from its own smallest vertex and coned to the slab's
//!    smallest. Vertices are keyed globally (a node with its age, or an
//!    edge's two keys with a level), so a face shared by two slabs — of
//!    one tetrahedron or of neighbours — is fanned the same way from both
//!    sides and the mesh is conforming: every tetrahedron lies between two
//!    consecutive time lines, its faces on isochrons or on the background
//!    mesh's faces. Across a contact both sides see a constant age, so
//!    regions share their nodes there; across a fault the two blocks'
//!    time lines differ, and the faces cut differently on the two sides
//!    are counted (`nonconforming_faces`).
//!
//! The new mesh keeps the background's boundary facets (its triangles on
//! the model's faces), so it is a realisation of the same regions; each
//! tetrahedron's `relative_age` is the P1 field at its centroid.
//!
//! ```
//! use terrane::data::{Formation, FormationTable};
//! use terrane::mesh::stratigraphic::{stratigraphic, StratigraphicConfig};
//! use terrane::mesh::testing::layered_block;
//! use terrane::mesh::{mesh_model, MeshBackend, MeshConfig};
//! let (model, _) = layered_block(2);
//! let mut t = FormationTable::new();
//! t.insert(Formation::new("Base").with_age(2)).unwrap(); // formation 0: bottom
//! t.insert(Formation::new("Top").with_age(1)).unwrap();
//! let cfg = MeshConfig { backend: MeshBackend::Pure, quality: None, ..MeshConfig::default() };
//! let (background, _) = mesh_model(&model, &cfg).unwrap();
//! let s = stratigraphic(&background, &model, &t, &StratigraphicConfig::default()).unwrap();
//! // Every tetrahedron lies between two consecutive time lines.
//! assert!(s.relative_age.iter().all(|a| (0.0..=2.0).contains(a)));
//! assert!(s.mesh.tets.len() > background.tets.len());
//! ```

use std::collections::HashMap;
use std::fmt;

use faer::sparse::{SparseColMat, Triplet};
use glam::{DMat3, DVec3};
use rustc_hash::{FxHashMap, FxHashSet};

use super::{quality, BoundaryFace, MeshError, TetMesh};
use crate::data::FormationTable;
use crate::geom::predicates::{orient3d, Sign};
use crate::geom::sparse::cholesky_solve;
use crate::topology::{Model, RegionId};

/// Settings of [`stratigraphic`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StratigraphicConfig {
    /// Time lines (isochrons) per layer, between its top and base.
    pub lines: usize,
    /// A node whose age is within this fraction of a level spacing of a
    /// level is put on it (0 for none, below 0.5; default 0.25): no slab
    /// thinner than that next to a node, at the cost of moving the time
    /// line by up to that much (in age) near nodes.
    pub snap: f64,
}

impl Default for StratigraphicConfig {
    fn default() -> Self {
        // 0.25: on the 4000 m demo remeshed to 1000 m (3 lines) the share of
        // tetrahedra under 10° is 14.4% unsnapped, 9.5% at 0.1, 7.1% at
        // 0.25 (the background mesh: 3.1%).
        StratigraphicConfig {
            lines: 4,
            snap: 0.25,
        }
    }
}

/// Where a layer's top or base ages came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Horizon {
    /// Its contacts with a younger (top) or older (base) formation.
    Contact,
    /// No such contact: its outer faces facing up (top: the ground or the
    /// box top) or down (base: the box floor) stand in.
    OuterFaces,
    /// Neither: the layer has no value on this side.
    Missing,
}

/// What [`stratigraphic`] did to one region.
#[derive(Clone, Debug, PartialEq)]
pub struct LayerReport {
    /// The region.
    pub region: RegionId,
    /// Its formation's name (empty for a region of no ranked formation).
    pub formation: String,
    /// Age of its top horizon (its rank in the column).
    pub top_age: f64,
    /// Where its top values came from.
    pub top: Horizon,
    /// Where its base values came from.
    pub base: Horizon,
    /// Background nodes of the region.
    pub nodes: usize,
    /// Tetrahedra of the region in the stratigraphic mesh.
    pub tets: usize,
    /// Area of each isochron (m², `lines` values, top to base).
    pub isochron_area: Vec<f64>,
}

/// Summary of [`stratigraphic`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StratigraphicReport {
    /// One entry per region of the background mesh.
    pub layers: Vec<LayerReport>,
    /// Tetrahedra of the background mesh.
    pub background_tets: usize,
    /// Tetrahedra of the stratigraphic mesh.
    pub tets: usize,
    /// Node ages put on a level (`snap`).
    pub snapped: usize,
    /// Node ages outside the layer's interval, clamped (beyond 1e-9).
    pub clamped: usize,
    /// Nodes on both the top and the base of their layer (mean age).
    pub pinched: usize,
    /// Background faces between two regions that the two sides cut
    /// differently (across faults: the blocks' time lines differ).
    pub nonconforming_faces: usize,
    /// Smallest dihedral angle of the stratigraphic mesh (degrees).
    pub min_dihedral: f64,
    /// Tetrahedra of no volume (exactly flat, from rounded crossing
    /// points) left out.
    pub flat: usize,
}

impl fmt::Display for StratigraphicReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "stratigraphic mesh: {} -> {} tetrahedra, minimum dihedral {:.2}°; {} node ages snapped to a time line, {} clamped, {} pinch-out nodes; {} interface faces cut differently on their two sides",
            self.background_tets,
            self.tets,
            self.min_dihedral,
            self.snapped,
            self.clamped,
            self.pinched,
            self.nonconforming_faces
        )?;
        for l in &self.layers {
            let side = |h: Horizon| match h {
                Horizon::Contact => "contacts",
                Horizon::OuterFaces => "outer faces",
                Horizon::Missing => "none",
            };
            let area: Vec<String> = l
                .isochron_area
                .iter()
                .map(|a| format!("{:.3e}", a))
                .collect();
            writeln!(
                f,
                "  region {} {}: ages {}..{} (top: {}, base: {}), {} nodes, {} tetrahedra, isochron areas [{}] m²",
                l.region.0,
                l.formation,
                l.top_age,
                l.top_age + 1.0,
                side(l.top),
                side(l.base),
                l.nodes,
                l.tets,
                area.join(", ")
            )?;
        }
        Ok(())
    }
}

/// The isochron triangles of a stratigraphic mesh (indices into its
/// points), each with its age and region.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Isochrons {
    /// Triangles.
    pub triangles: Vec<[u32; 3]>,
    /// Age of each triangle's time line.
    pub age: Vec<f64>,
    /// Region of each triangle.
    pub region: Vec<u32>,
}

/// The result of [`stratigraphic`].
#[derive(Clone, Debug, PartialEq)]
pub struct StratigraphicMesh {
    /// The mesh: tetrahedra between consecutive time lines.
    pub mesh: TetMesh,
    /// Relative age of each tetrahedron (the P1 field at its centroid).
    pub relative_age: Vec<f64>,
    /// Relative age of each point.
    pub point_age: Vec<f64>,
    /// The time lines.
    pub isochrons: Isochrons,
    /// What was done.
    pub report: StratigraphicReport,
}

/// A point of the new mesh, keyed so that every tetrahedron computes the
/// same key for it: a background node with its age, or the crossing of a
/// level with the edge between two such (smaller key first).
type PointKey = (u32, u64, u32, u64, u64);

fn node_key(n: u32, age: f64) -> PointKey {
    (n, age.to_bits(), u32::MAX, u64::MAX, u64::MAX)
}

/// The age of time line `k` (1-based) of the layer of rank `i`: one
/// expression, so every caller gets the same bits.
fn level(i: usize, k: usize, lines: usize) -> f64 {
    i as f64 + k as f64 / (lines + 1) as f64
}

/// A corner of a tetrahedron being cut.
#[derive(Clone, Copy)]
struct Corner {
    key: PointKey,
    pos: DVec3,
    age: f64,
}

/// A point of a slab.
#[derive(Clone, Copy)]
struct SlabPoint {
    key: PointKey,
    pos: DVec3,
    age: f64,
}

fn crossing(a: &Corner, b: &Corner, l: f64) -> SlabPoint {
    let (p, q) = if a.key < b.key { (a, b) } else { (b, a) };
    let t = (l - p.age) / (q.age - p.age);
    SlabPoint {
        key: (p.key.0, p.key.1, q.key.0, q.key.1, l.to_bits()),
        pos: p.pos + t * (q.pos - p.pos),
        age: l,
    }
}

fn node_point(c: &Corner) -> SlabPoint {
    SlabPoint {
        key: c.key,
        pos: c.pos,
        age: c.age,
    }
}

/// A polygon rotated to start at its smallest key, fanned from there.
fn fan(poly: &[SlabPoint]) -> Vec<[SlabPoint; 3]> {
    let m = (0..poly.len()).min_by_key(|&i| poly[i].key).unwrap_or(0);
    let n = poly.len();
    (1..n.saturating_sub(1))
        .map(|j| [poly[m], poly[(m + j) % n], poly[(m + j + 1) % n]])
        .collect()
}

/// `triangle ∩ {lo ≤ age ≤ hi}` in cyclic order: the corners inside and
/// the crossings of the bounds that are time lines, walking the triangle's
/// edges.
fn face_polygon(tri: [&Corner; 3], lo: f64, hi: f64, cuts: &[f64]) -> Vec<SlabPoint> {
    let mut out = Vec::with_capacity(5);
    for e in 0..3 {
        let (p, q) = (tri[e], tri[(e + 1) % 3]);
        if lo <= p.age && p.age <= hi {
            out.push(node_point(p));
        }
        let (a, b) = (p.age.min(q.age), p.age.max(q.age));
        let mut ls: Vec<f64> = cuts
            .iter()
            .copied()
            .filter(|&l| (l == lo || l == hi) && a < l && l < b)
            .collect();
        if p.age > q.age {
            ls.reverse();
        }
        out.extend(ls.into_iter().map(|l| crossing(p, q, l)));
    }
    out
}

/// The section of the tetrahedron by the time line `l` (strictly inside
/// its age range), in cyclic order.
fn level_polygon(c: &[Corner; 4], l: f64) -> Vec<SlabPoint> {
    let mut pts: Vec<SlabPoint> = c.iter().filter(|k| k.age == l).map(node_point).collect();
    for a in 0..4 {
        for b in a + 1..4 {
            let (lo, hi) = (c[a].age.min(c[b].age), c[a].age.max(c[b].age));
            if lo < l && l < hi {
                pts.push(crossing(&c[a], &c[b], l));
            }
        }
    }
    if pts.len() == 4 {
        // A quadrilateral: order by angle about its centroid in its plane.
        let m = pts.iter().map(|p| p.pos).sum::<DVec3>() / 4.0;
        let n = (pts[1].pos - pts[0].pos).cross(pts[2].pos - pts[0].pos);
        let u = (pts[0].pos - m).normalize_or_zero();
        let w = n.cross(u).normalize_or_zero();
        let angle = |p: &SlabPoint| {
            let d = p.pos - m;
            d.dot(w).atan2(d.dot(u))
        };
        pts.sort_by(|a, b| angle(a).total_cmp(&angle(b)));
    }
    pts
}

impl Isochrons {
    /// Adds the triangles of one isochron piece at `age` in region `r`
    /// (their points made in `b`) and returns their area.
    fn add(&mut self, b: &mut Builder, piece: &[[SlabPoint; 3]], age: f64, r: u32) -> f64 {
        let mut area = 0.0;
        for tri in piece {
            self.triangles.push(b.triangle(tri));
            self.age.push(age);
            self.region.push(r);
            area += 0.5
                * (tri[1].pos - tri[0].pos)
                    .cross(tri[2].pos - tri[0].pos)
                    .length();
        }
        area
    }
}

/// Output under construction: points by key, tetrahedra, boundary pieces.
struct Builder {
    index: FxHashMap<PointKey, u32>,
    points: Vec<DVec3>,
    point_age: Vec<f64>,
    tets: Vec<[u32; 4]>,
    tet_region: Vec<u32>,
    flat: usize,
}

impl Builder {
    fn point(&mut self, p: &SlabPoint) -> u32 {
        if let Some(&i) = self.index.get(&p.key) {
            return i;
        }
        let i = self.points.len() as u32;
        self.index.insert(p.key, i);
        self.points.push(p.pos);
        self.point_age.push(p.age);
        i
    }

    fn tet(&mut self, q: [&SlabPoint; 4], region: u32) {
        let mut v = [
            self.point(q[0]),
            self.point(q[1]),
            self.point(q[2]),
            self.point(q[3]),
        ];
        match orient3d(q[0].pos, q[1].pos, q[2].pos, q[3].pos) {
            Sign::Positive => {}
            Sign::Negative => v.swap(2, 3),
            Sign::Zero => {
                self.flat += 1;
                return;
            }
        }
        self.tets.push(v);
        self.tet_region.push(region);
    }

    fn triangle(&mut self, t: &[SlabPoint; 3]) -> [u32; 3] {
        [self.point(&t[0]), self.point(&t[1]), self.point(&t[2])]
    }
}

fn sorted3(mut t: [u32; 3]) -> [u32; 3] {
    t.sort_unstable();
    t
}

/// Local faces of a tetrahedron: the corners other than `k`.
const FACES: [[usize; 3]; 4] = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];

/// The face-to-tetrahedra map of a mesh: each sorted triangle with its one
/// or two tetrahedra.
fn face_map(mesh: &TetMesh) -> FxHashMap<[u32; 3], [u32; 2]> {
    let mut map: FxHashMap<[u32; 3], [u32; 2]> = FxHashMap::default();
    map.reserve(mesh.tets.len() * 2 + 16);
    for (t, tet) in mesh.tets.iter().enumerate() {
        for f in FACES {
            let key = sorted3(f.map(|i| tet[i]));
            map.entry(key)
                .and_modify(|e| e[1] = t as u32)
                .or_insert([t as u32, u32::MAX]);
        }
    }
    map
}

/// The triangles one tetrahedron (the index) made on a background face.
type SidePieces = (usize, Vec<[u32; 3]>);

/// Which side of the layer a boundary face bounds.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Side {
    Top,
    Base,
    Up,
    Down,
    Free,
}

/// Builds the stratigraphic mesh of every region of `background` (a
/// conforming mesh of `model`'s regions, e.g. from [`super::mesh_model`]).
///
/// # Errors
/// [`MeshError::Config`] for `lines` of 0 (or over 1000) or `snap` outside
/// `[0, 0.5)`; [`MeshError::Internal`] if a Laplace system cannot be
/// factorised.
pub fn stratigraphic(
    background: &TetMesh,
    model: &Model,
    formations: &FormationTable,
    cfg: &StratigraphicConfig,
) -> Result<StratigraphicMesh, MeshError> {
    if cfg.lines == 0 || cfg.lines > 1000 {
        return Err(MeshError::Config(format!(
            "stratigraphic: {} time lines per layer; give 1 to 1000",
            cfg.lines
        )));
    }
    if !(0.0..0.5).contains(&cfg.snap) {
        return Err(MeshError::Config(format!(
            "stratigraphic: snap {} is outside [0, 0.5)",
            cfg.snap
        )));
    }
    let order = formations.stratigraphic_order();
    let rank = |r: u32| {
        model
            .formation(RegionId(r))
            .and_then(|f| order.iter().position(|&o| o == f))
    };
    let faces = face_map(background);
    let facet_of: HashMap<[u32; 3], u32> = background
        .boundary
        .iter()
        .map(|b| (sorted3(b.vertices), b.facet))
        .collect();
    let mut b = Builder {
        index: FxHashMap::default(),
        points: Vec::new(),
        point_age: Vec::new(),
        tets: Vec::new(),
        tet_region: Vec::new(),
        flat: 0,
    };
    let mut report = StratigraphicReport {
        background_tets: background.tets.len(),
        ..StratigraphicReport::default()
    };
    let mut isochrons = Isochrons::default();
    // Boundary triangles by background face, per side: compared at the end.
    let mut sides: FxHashMap<[u32; 3], Vec<SidePieces>> = FxHashMap::default();
    for region in background.regions() {
        let r = region.0;
        let tets: Vec<usize> = (0..background.tets.len())
            .filter(|&t| background.tet_region[t] == r)
            .collect();
        let before = b.tets.len();
        let rk = rank(r);
        let ages = region_ages(background, &faces, &tets, r, rk, &rank, cfg, &mut report)?;
        let mut layer = LayerReport {
            region,
            formation: model
                .formation(region)
                .and_then(|f| formations.get(f))
                .map(|f| f.name.clone())
                .unwrap_or_default(),
            top_age: rk.map_or(f64::NAN, |i| i as f64),
            top: ages.top,
            base: ages.base,
            nodes: ages.age.len(),
            tets: 0,
            isochron_area: vec![0.0; if rk.is_some() { cfg.lines } else { 0 }],
        };
        let cuts: Vec<f64> = rk.map_or(Vec::new(), |i| {
            (1..=cfg.lines).map(|k| level(i, k, cfg.lines)).collect()
        });
        for &t in &tets {
            let tet = background.tets[t];
            let c: [Corner; 4] = tet.map(|n| {
                let age = ages.age[&n];
                Corner {
                    key: node_key(n, age),
                    pos: background.points[n as usize],
                    age,
                }
            });
            let (vmin, vmax) = c
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, z), k| {
                    (a.min(k.age), z.max(k.age))
                });
            let inside: Vec<f64> = cuts
                .iter()
                .copied()
                .filter(|&l| vmin < l && l < vmax)
                .collect();
            let mut bounds = vec![vmin];
            bounds.extend(&inside);
            bounds.push(vmax);
            for j in 0..bounds.len() - 1 {
                let (lo, hi) = (bounds[j], bounds[j + 1]);
                let mut polys: Vec<Vec<SlabPoint>> = Vec::with_capacity(6);
                for f in FACES {
                    let poly = face_polygon([&c[f[0]], &c[f[1]], &c[f[2]]], lo, hi, &inside);
                    if poly.len() < 3 {
                        continue;
                    }
                    let bg = sorted3(f.map(|i| tet[i]));
                    if facet_of.contains_key(&bg) {
                        let tris: Vec<[u32; 3]> =
                            fan(&poly).iter().map(|t| sorted3(b.triangle(t))).collect();
                        // One list per side (tetrahedron): its slabs add to it.
                        let s = sides.entry(bg).or_default();
                        match s.iter_mut().find(|(owner, _)| *owner == t) {
                            Some((_, l)) => l.extend(tris),
                            None => s.push((t, tris)),
                        }
                    }
                    polys.push(poly);
                }
                if j > 0 {
                    polys.push(level_polygon(&c, lo));
                }
                if j + 2 < bounds.len() {
                    let top = level_polygon(&c, hi);
                    // Each isochron piece once: from the slab below it.
                    let k = cuts.iter().position(|&l| l == hi).unwrap_or(0);
                    let piece = fan(&top);
                    layer.isochron_area[k] += isochrons.add(&mut b, &piece, hi, r);
                    polys.push(top);
                }
                pull(&mut b, &polys, r);
            }
            // A time line through a face of this tetrahedron (its three
            // nodes on the line, snapped or solved there) is inside no
            // slab's range, so the slabs above add no piece for it: it is
            // added here, from the tetrahedron below it, as the rule above.
            if let Some(k) = cuts.iter().position(|&l| l == vmax) {
                if c.iter().filter(|x| x.age == vmax).count() == 3 {
                    let piece = fan(&level_polygon(&c, vmax));
                    layer.isochron_area[k] += isochrons.add(&mut b, &piece, vmax, r);
                }
            }
        }
        layer.tets = b.tets.len() - before;
        report.layers.push(layer);
    }
    // Boundary triangles: every piece of a background boundary face, once.
    let mut boundary = Vec::new();
    let mut seen: FxHashSet<[u32; 3]> = FxHashSet::default();
    let mut bg_faces: Vec<_> = sides.iter().collect();
    bg_faces.sort_unstable_by_key(|(k, _)| **k);
    for (bg, lists) in bg_faces {
        let facet = facet_of[bg];
        let mut sets: Vec<Vec<[u32; 3]>> = lists
            .iter()
            .map(|(_, l)| {
                let mut v = l.clone();
                v.sort_unstable();
                v
            })
            .collect();
        if sets.len() == 2 && sets[0] != sets[1] {
            report.nonconforming_faces += 1;
        }
        for set in sets.drain(..) {
            for t in set {
                if seen.insert(t) {
                    boundary.push(BoundaryFace { vertices: t, facet });
                }
            }
        }
    }
    let relative_age: Vec<f64> = b
        .tets
        .iter()
        .map(|t| t.iter().map(|&v| b.point_age[v as usize]).sum::<f64>() / 4.0)
        .collect();
    report.tets = b.tets.len();
    report.min_dihedral = b
        .tets
        .iter()
        .map(|t| quality::min_dihedral(t.map(|v| b.points[v as usize])))
        .fold(f64::INFINITY, f64::min);
    report.flat = b.flat;
    let mesh = TetMesh {
        origin: background.origin,
        points: b.points,
        tets: b.tets,
        tet_region: b.tet_region,
        boundary,
        input_points: 0,
        facet_faces: background.facet_faces.clone(),
    };
    Ok(StratigraphicMesh {
        mesh,
        relative_age,
        point_age: b.point_age,
        isochrons,
        report,
    })
}

/// Splits one convex slab, given by its face polygons, into tetrahedra by
/// pulling its smallest vertex: each face not holding it is fanned from
/// its own smallest vertex and coned to it.
fn pull(b: &mut Builder, polys: &[Vec<SlabPoint>], region: u32) {
    let apex = polys
        .iter()
        .flatten()
        .min_by_key(|p| p.key)
        .copied()
        .expect("a slab has faces");
    for poly in polys {
        if poly.iter().any(|p| p.key == apex.key) {
            continue;
        }
        for t in fan(poly) {
            b.tet([&apex, &t[0], &t[1], &t[2]], region);
        }
    }
}

/// Node ages of one region and where its two sides' values came from.
struct RegionAges {
    age: FxHashMap<u32, f64>,
    top: Horizon,
    base: Horizon,
}

/// Classifies the region's boundary faces, sets the Dirichlet ages and
/// solves the Laplace equation for the others; then clamps and snaps.
#[allow(clippy::too_many_arguments)]
fn region_ages(
    mesh: &TetMesh,
    faces: &FxHashMap<[u32; 3], [u32; 2]>,
    tets: &[usize],
    r: u32,
    rank: Option<usize>,
    rank_of: &dyn Fn(u32) -> Option<usize>,
    cfg: &StratigraphicConfig,
    report: &mut StratigraphicReport,
) -> Result<RegionAges, MeshError> {
    let mut nodes: Vec<u32> = tets.iter().flat_map(|&t| mesh.tets[t]).collect();
    nodes.sort_unstable();
    nodes.dedup();
    let Some(i) = rank else {
        // No place in the column: no ages (NaN), no time lines.
        return Ok(RegionAges {
            age: nodes.iter().map(|&n| (n, f64::NAN)).collect(),
            top: Horizon::Missing,
            base: Horizon::Missing,
        });
    };
    let mut side_nodes: [Vec<u32>; 4] = Default::default();
    for &t in tets {
        let tet = mesh.tets[t];
        for (k, f) in FACES.iter().enumerate() {
            let key = sorted3(f.map(|j| tet[j]));
            let pair = faces[&key];
            let other = if pair[0] == t as u32 {
                pair[1]
            } else {
                pair[0]
            };
            let other_region = (other != u32::MAX).then(|| mesh.tet_region[other as usize]);
            if other_region == Some(r) {
                continue;
            }
            let side = match other_region.and_then(rank_of) {
                Some(j) if j < i => Side::Top,
                Some(j) if j > i => Side::Base,
                Some(_) => Side::Free,
                None => {
                    // The outside (the box, the air): by the face's outward
                    // normal.
                    let p = f.map(|j| mesh.points[tet[j] as usize]);
                    let mut n = (p[1] - p[0]).cross(p[2] - p[0]);
                    if n.dot(p[0] - mesh.points[tet[k] as usize]) < 0.0 {
                        n = -n;
                    }
                    if n.z > 0.5 * n.length() {
                        Side::Up
                    } else if n.z < -0.5 * n.length() {
                        Side::Down
                    } else {
                        Side::Free
                    }
                }
            };
            let slot = match side {
                Side::Top => 0,
                Side::Base => 1,
                Side::Up => 2,
                Side::Down => 3,
                Side::Free => continue,
            };
            side_nodes[slot].extend(key);
        }
    }
    let pick = |contact: usize, outer: usize| {
        if !side_nodes[contact].is_empty() {
            (contact, Horizon::Contact)
        } else if !side_nodes[outer].is_empty() {
            (outer, Horizon::OuterFaces)
        } else {
            (contact, Horizon::Missing)
        }
    };
    let (top_slot, top) = pick(0, 2);
    let (base_slot, base) = pick(1, 3);
    let (a_top, a_base) = (i as f64, (i + 1) as f64);
    let mut fixed: FxHashMap<u32, f64> = FxHashMap::default();
    for &n in &side_nodes[top_slot] {
        fixed.insert(n, a_top);
    }
    for &n in &side_nodes[base_slot] {
        let e = fixed.entry(n).or_insert(a_base);
        if *e == a_top {
            // On the top and the base: a pinch-out.
            *e = 0.5 * (a_top + a_base);
            report.pinched += 1;
        }
    }
    let mut age: FxHashMap<u32, f64> = FxHashMap::default();
    if top == Horizon::Missing || base == Horizon::Missing {
        // One side at most: the harmonic field is that constant.
        let a = match (top, base) {
            (Horizon::Missing, Horizon::Missing) => 0.5 * (a_top + a_base),
            (Horizon::Missing, _) => a_base,
            _ => a_top,
        };
        age.extend(nodes.iter().map(|&n| (n, a)));
    } else {
        solve_laplace(mesh, tets, &nodes, &fixed, &mut age)?;
    }
    let spacing = 1.0 / (cfg.lines + 1) as f64;
    for v in age.values_mut() {
        if *v < a_top - 1e-9 || *v > a_base + 1e-9 {
            report.clamped += 1;
        }
        *v = v.clamp(a_top, a_base);
        let k = ((*v - a_top) / spacing).round() as usize;
        if (1..=cfg.lines).contains(&k) {
            let l = level(i, k, cfg.lines);
            if *v != l && (*v - l).abs() <= cfg.snap * spacing {
                *v = l;
                report.snapped += 1;
            }
        }
    }
    Ok(RegionAges { age, top, base })
}

/// P1 finite elements: `K_ff a_f = −K_fd a_d` on the free nodes.
fn solve_laplace(
    mesh: &TetMesh,
    tets: &[usize],
    nodes: &[u32],
    fixed: &FxHashMap<u32, f64>,
    age: &mut FxHashMap<u32, f64>,
) -> Result<(), MeshError> {
    let mut local: FxHashMap<u32, usize> = FxHashMap::default();
    for &n in nodes {
        if !fixed.contains_key(&n) {
            let next = local.len();
            local.insert(n, next);
        }
    }
    let free = local.len();
    if free == 0 {
        // Every node on a horizon (a layer one element thick).
        age.extend(nodes.iter().map(|&n| (n, fixed[&n])));
        return Ok(());
    }
    let mut trip: Vec<Triplet<usize, usize, f64>> = Vec::with_capacity(tets.len() * 10);
    let mut rhs = vec![0.0; free];
    let mut diag = vec![0.0; free];
    for &t in tets {
        let tet = mesh.tets[t];
        let p = tet.map(|n| mesh.points[n as usize]);
        let j = DMat3::from_cols(p[1] - p[0], p[2] - p[0], p[3] - p[0]);
        let det = j.determinant();
        if det.abs() <= f64::MIN_POSITIVE {
            continue;
        }
        // Rows of J⁻¹ are the gradients of the barycentric coordinates 1..3.
        let inv = j.inverse().transpose();
        let g1 = inv.x_axis;
        let g2 = inv.y_axis;
        let g3 = inv.z_axis;
        let g = [-(g1 + g2 + g3), g1, g2, g3];
        let vol = det.abs() / 6.0;
        for a in 0..4 {
            let Some(&la) = local.get(&tet[a]) else {
                continue;
            };
            for bb in 0..4 {
                let kab = vol * g[a].dot(g[bb]);
                match local.get(&tet[bb]) {
                    Some(&lb) if lb == la => diag[la] += kab,
                    Some(&lb) if lb < la => trip.push(Triplet::new(la, lb, kab)),
                    Some(_) => {}
                    None => rhs[la] -= kab * fixed[&tet[bb]],
                }
            }
        }
    }
    // A ridge far below the entries keeps a part that no fixed node reaches
    // (joined to the rest through a vertex only) definite.
    let scale = diag.iter().copied().fold(0.0, f64::max).max(1e-300);
    for (k, d) in diag.iter().enumerate() {
        trip.push(Triplet::new(k, k, d + 1e-12 * scale));
    }
    let m = SparseColMat::<usize, f64>::try_new_from_triplets(free, free, &trip)
        .map_err(|e| MeshError::Internal(format!("stratigraphic: Laplace matrix: {e:?}")))?;
    let x = cholesky_solve(&m, &rhs)
        .map_err(|e| MeshError::Internal(format!("stratigraphic: Laplace solve: {e}")))?;
    for &n in nodes {
        let v = match local.get(&n) {
            Some(&l) => x[l],
            None => fixed[&n],
        };
        age.insert(n, v);
    }
    Ok(())
}
