//! Exact cross-sections of a model's boundary representation (MMT
//! "Extracting 2-D and 2.5-D Cross Sections"): a plane — vertical along a
//! path of one or more straight panels (`x=`, `y=`, `line:`, `polyline:`)
//! or horizontal (`z=`) — cut through every face, giving the polygons of
//! each region (outer rings counter-clockwise, holes clockwise) in the
//! section's own 2-D coordinates and the contact segments between them.
//!
//! # How
//!
//! Each face is fanned into triangles (raw Voronoi faces are convex,
//! smoothed ones triangles already). A vertex is on one side of the plane
//! by an exact sign (`robust::orient2d` for vertical planes, a float
//! comparison for horizontal ones); a vertex exactly on the plane counts
//! as being on the side away from the box interior (the plane is moved
//! symbolically into the box), so no triangle is ever cut through a
//! vertex or along an edge. A triangle with vertices on both sides is cut
//! in one segment between the crossings of its two straddling edges; each
//! crossing is computed once per edge of the model (keyed by the edge's
//! vertices), so segments of neighbouring faces share their end points
//! bit for bit, and the segment is oriented from the edge entering the
//! positive side to the edge leaving it, which puts the face's front
//! region on its left — all combinatorial, no floating-point decision.
//!
//! Triangles of the box faces are left out: the section's own rectangle
//! `D` (the panel's extent along the path × the box's height, or the
//! box's plan) bounds it instead. Each region's directed segments form
//! chains that close on themselves or end on `∂D`; walking `∂D`
//! counter-clockwise, the region between two consecutive chain ends is
//! known from how the segments meet it, so chains are closed along `∂D`
//! into rings. A dangling face (a fault tip inside one region) separates
//! nothing: it is a contact line, not a ring edge.

use std::collections::HashMap;

use glam::{DVec2, DVec3};

use super::SectionError;
use crate::data::FormationId;
use crate::geom::polygon::inside_rings;
use crate::geom::Aabb;
use crate::query::ModelLocator;
use crate::topology::{FaceId, FaceKind, Model, RegionId, VertexId};

/// How a panel's points map to the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PanelFrame {
    /// A vertical plane through `from` → `to` (plan); `u` is the distance
    /// along the section path (`offset` at `from`), `v` the elevation.
    Vertical {
        /// Start of the panel (x, y).
        from: DVec2,
        /// End of the panel.
        to: DVec2,
        /// Distance along the whole path at `from`.
        offset: f64,
    },
    /// A horizontal plane at `z`; `u`, `v` are x and y.
    Horizontal {
        /// The elevation.
        z: f64,
    },
}

/// One planar piece of a section and its rectangle in section coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Panel {
    /// The plane.
    pub frame: PanelFrame,
    /// `[[u_min, u_max], [v_min, v_max]]` of its part inside the box.
    pub domain: [[f64; 2]; 2],
}

impl Panel {
    /// The world point of section coordinates `uv` on this panel.
    pub fn world(&self, uv: DVec2) -> DVec3 {
        match self.frame {
            PanelFrame::Vertical { from, to, offset } => {
                let d = (to - from) / from.distance(to);
                (from + d * (uv.x - offset)).extend(uv.y)
            }
            PanelFrame::Horizontal { z } => uv.extend(z),
        }
    }
}

/// The cut of one region in one panel: an outer ring and its holes.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionPolygon {
    /// The region.
    pub region: RegionId,
    /// Its formation (the air for the exterior when the table has one).
    pub formation: Option<FormationId>,
    /// Index of the panel in [`Section::panels`].
    pub panel: usize,
    /// The outer ring (counter-clockwise) then the holes (clockwise),
    /// section coordinates, not closed (the last point is not repeated).
    pub rings: Vec<Vec<DVec2>>,
}

impl SectionPolygon {
    /// Area (m², section coordinates): the outer ring's minus the holes'.
    pub fn area(&self) -> f64 {
        self.rings.iter().map(|r| ring_area(r)).sum()
    }
}

/// A piece of a face cut by the section: a contact, a fault or a
/// dangling fault tip.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSegment {
    /// Ends, section coordinates.
    pub a: DVec2,
    /// Second end.
    pub b: DVec2,
    /// Index of the panel.
    pub panel: usize,
    /// The face cut.
    pub face: FaceId,
    /// The region on the left of `a → b` (the face's front).
    pub left: RegionId,
    /// The region on its right.
    pub right: RegionId,
    /// Contact or fault.
    pub kind: FaceKind,
}

/// An exact cross-section (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// For titles.
    pub name: String,
    /// The planar pieces, in order along the path.
    pub panels: Vec<Panel>,
    /// Region polygons.
    pub polygons: Vec<SectionPolygon>,
    /// Contact segments (every cut face but the box's).
    pub contacts: Vec<ContactSegment>,
}

impl Section {
    /// `[[u_min, u_max], [v_min, v_max]]` over all panels.
    pub fn extent(&self) -> [[f64; 2]; 2] {
        let mut e = [[f64::INFINITY, f64::NEG_INFINITY]; 2];
        for p in &self.panels {
            for (e, d) in e.iter_mut().zip(p.domain) {
                e[0] = e[0].min(d[0]);
                e[1] = e[1].max(d[1]);
            }
        }
        e
    }

    /// Is the section vertical?
    pub fn is_vertical(&self) -> bool {
        matches!(
            self.panels.first().map(|p| p.frame),
            Some(PanelFrame::Vertical { .. })
        )
    }
}

/// Signed area of a ring (positive counter-clockwise), about its first
/// vertex so that UTM coordinates keep their digits.
pub fn ring_area(r: &[DVec2]) -> f64 {
    let Some(&o) = r.first() else {
        return 0.0;
    };
    let n = r.len();
    (1..n.saturating_sub(1))
        .map(|i| (r[i] - o).perp_dot(r[i + 1] - o))
        .sum::<f64>()
        * 0.5
}

/// Where a crossing of the plane with the model lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Key {
    /// On the model edge between two vertices (smaller id first).
    Edge(u32, u32),
    /// At a vertex exactly on the plane.
    Vertex(u32),
}

struct Node {
    uv: DVec2,
    /// Perimeter parameter on `∂D`, when the node lies on it.
    boundary: Option<f64>,
}

/// A directed cut segment between nodes, the face's front on its left.
struct Seg {
    a: usize,
    b: usize,
    face: FaceId,
    left: RegionId,
    right: RegionId,
    kind: FaceKind,
}

/// The panel's plane: the exact side of a point and its coordinates.
struct Plane {
    frame: PanelFrame,
    /// Side given to points exactly on the plane.
    zero: i8,
}

impl Plane {
    fn raw_side(&self, p: DVec3) -> f64 {
        match self.frame {
            PanelFrame::Vertical { from, to, .. } => {
                let c = |q: DVec2| robust::Coord { x: q.x, y: q.y };
                // The positive side is the right of from → to, so that
                // u (along the path) × v (up) points to it.
                -robust::orient2d(c(from), c(to), c(p.truncate()))
            }
            PanelFrame::Horizontal { z } => p.z - z,
        }
    }

    fn side(&self, p: DVec3) -> i8 {
        let s = self.raw_side(p);
        if s > 0.0 {
            1
        } else if s < 0.0 {
            -1
        } else {
            self.zero
        }
    }

    /// A signed distance for interpolation only (not for decisions).
    fn distance(&self, p: DVec3) -> f64 {
        match self.frame {
            PanelFrame::Vertical { from, to, .. } => {
                let d = (to - from) / from.distance(to);
                -d.perp_dot(p.truncate() - from)
            }
            PanelFrame::Horizontal { z } => p.z - z,
        }
    }

    fn uv(&self, p: DVec3) -> DVec2 {
        match self.frame {
            PanelFrame::Vertical { from, to, offset } => {
                let d = (to - from) / from.distance(to);
                DVec2::new(offset + d.dot(p.truncate() - from), p.z)
            }
            PanelFrame::Horizontal { .. } => p.truncate(),
        }
    }
}

/// The rectangle `D` and its counter-clockwise perimeter.
struct Rect {
    u: [f64; 2],
    v: [f64; 2],
}

impl Rect {
    fn w(&self) -> f64 {
        self.u[1] - self.u[0]
    }
    fn h(&self) -> f64 {
        self.v[1] - self.v[0]
    }
    fn perimeter(&self) -> f64 {
        2.0 * (self.w() + self.h())
    }

    /// The side (0 bottom, 1 right, 2 top, 3 left; corners belong to the
    /// side they start) and perimeter parameter of a point on `∂D`.
    fn param(&self, p: DVec2) -> (usize, f64) {
        let (w, h) = (self.w(), self.h());
        if p.y == self.v[0] && p.x < self.u[1] {
            (0, p.x - self.u[0])
        } else if p.x == self.u[1] && p.y < self.v[1] {
            (1, w + p.y - self.v[0])
        } else if p.y == self.v[1] && p.x > self.u[0] {
            (2, w + h + self.u[1] - p.x)
        } else {
            (3, 2.0 * w + h + self.v[1] - p.y)
        }
    }

    fn corner(&self, k: usize) -> DVec2 {
        match k % 4 {
            0 => DVec2::new(self.u[0], self.v[0]),
            1 => DVec2::new(self.u[1], self.v[0]),
            2 => DVec2::new(self.u[1], self.v[1]),
            _ => DVec2::new(self.u[0], self.v[1]),
        }
    }

    /// Perimeter parameter of corner `k` (0 at the bottom left).
    fn corner_param(&self, k: usize) -> f64 {
        let (w, h) = (self.w(), self.h());
        [0.0, w, w + h, 2.0 * w + h][k % 4]
    }

    /// Moves a point within `tol` of `∂D` onto it; `None` if it is not
    /// that close.
    fn snap(&self, mut p: DVec2, tol: f64) -> Option<DVec2> {
        let mut on = false;
        for (c, lim) in [(0, self.u), (1, self.v)] {
            for l in lim {
                if (p[c] - l).abs() <= tol {
                    p[c] = l;
                    on = true;
                }
            }
        }
        on.then_some(p)
    }
}

/// Is the triangle a piece of the box's surface (all three vertices on
/// one box plane, to `tol`)?
fn on_box_plane(t: &[DVec3; 3], b: &Aabb, tol: f64) -> bool {
    (0..3).any(|a| {
        [b.min[a], b.max[a]]
            .iter()
            .any(|&l| t.iter().all(|p| (p[a] - l).abs() <= tol))
    })
}

/// Cuts `model` (with the formations of `loc`) by one panel.
fn cut_panel(
    model: &Model,
    loc: &ModelLocator,
    panel: &Panel,
    index: usize,
    out: &mut Section,
) -> Result<(), SectionError> {
    let b = loc.bounds();
    let tol = 1e-9 * b.diagonal();
    let rect = Rect {
        u: panel.domain[0],
        v: panel.domain[1],
    };
    // Points exactly on the plane count as being on the side away from
    // the box centre (the plane is moved into the box).
    let mut plane = Plane {
        frame: panel.frame,
        zero: 1,
    };
    let c = plane.raw_side(b.center());
    plane.zero = if c > 0.0 { -1 } else { 1 };

    let topo = model.topology();
    let kinds = &model.attributes().face_kind;
    let mut nodes: Vec<Node> = Vec::new();
    let mut index_of: HashMap<Key, usize> = HashMap::new();
    let mut segs: Vec<Seg> = Vec::new();
    let mut node = |key: Key, p: DVec3, nodes: &mut Vec<Node>| -> usize {
        *index_of.entry(key).or_insert_with(|| {
            let uv = plane.uv(p);
            let (uv, boundary) = match rect.snap(uv, tol) {
                Some(s) => (s, Some(rect.param(s).1)),
                None => (uv, None),
            };
            nodes.push(Node { uv, boundary });
            nodes.len() - 1
        })
    };
    for f in topo.faces() {
        let kind = *kinds.get(f);
        if kind == FaceKind::ModelBox {
            continue;
        }
        let loops = topo.face_loops(f);
        if loops.len() > 1 {
            return Err(SectionError::Parameter(format!(
                "face {f:?} has holes; sections need faces without inner loops (smooth the model, which triangulates it)"
            )));
        }
        let ring = loops.into_iter().next().unwrap_or_default();
        let pos: Vec<DVec3> = ring
            .iter()
            .map(|&v| {
                model.world_position(v).ok_or_else(|| {
                    SectionError::Parameter(format!(
                        "vertex {v:?} of face {f:?} has no position; the model's geometry is incomplete"
                    ))
                })
            })
            .collect::<Result<_, _>>()?;
        let (front, back) = topo.face_regions(f);
        for i in 1..ring.len().saturating_sub(1) {
            let tv = [ring[0], ring[i], ring[i + 1]];
            let tp = [pos[0], pos[i], pos[i + 1]];
            if on_box_plane(&tp, &b, tol) {
                continue;
            }
            let s = tp.map(|p| plane.side(p));
            if s.iter().all(|&x| x == s[0]) {
                continue;
            }
            // The entry (− → +) and exit (+ → −) edges in loop order.
            let mut entry = None;
            let mut exit = None;
            for k in 0..3 {
                let (p, q) = (k, (k + 1) % 3);
                if s[p] != s[q] {
                    let at = crossing(&plane, (tv[p], tp[p]), (tv[q], tp[q]));
                    if s[p] < 0 {
                        entry = Some(at);
                    } else {
                        exit = Some(at);
                    }
                }
            }
            let (Some((ka, pa)), Some((kb, pb))) = (entry, exit) else {
                continue;
            };
            let a = node(ka, pa, &mut nodes);
            let bn = node(kb, pb, &mut nodes);
            if a != bn {
                segs.push(Seg {
                    a,
                    b: bn,
                    face: f,
                    left: front,
                    right: back,
                    kind,
                });
            }
        }
    }
    let segs = clip(segs, &mut nodes, &rect);
    for s in &segs {
        out.contacts.push(ContactSegment {
            a: nodes[s.a].uv,
            b: nodes[s.b].uv,
            panel: index,
            face: s.face,
            left: s.left,
            right: s.right,
            kind: s.kind,
        });
    }
    let rings = rings(&segs, &nodes, &rect, loc, panel)?;
    for (region, rs) in rings {
        for rings in group_holes(rs) {
            out.polygons.push(SectionPolygon {
                region,
                formation: loc.location(region).formation,
                panel: index,
                rings,
            });
        }
    }
    Ok(())
}

/// The crossing of the plane with the edge `p → q` (sides differ): a
/// vertex when one end is exactly on the plane, else the edge's point,
/// computed from the edge's ends in id order so every face around the
/// edge gets the same bits.
fn crossing(plane: &Plane, p: (VertexId, DVec3), q: (VertexId, DVec3)) -> (Key, DVec3) {
    for (v, x) in [p, q] {
        if plane.raw_side(x) == 0.0 {
            return (Key::Vertex(v.index() as u32), x);
        }
    }
    let (p, q) = if p.0.index() < q.0.index() {
        (p, q)
    } else {
        (q, p)
    };
    let (dp, dq) = (plane.distance(p.1), plane.distance(q.1));
    let t = if dp == dq {
        0.5
    } else {
        (dp / (dp - dq)).clamp(0.0, 1.0)
    };
    (
        Key::Edge(p.0.index() as u32, q.0.index() as u32),
        p.1 + (q.1 - p.1) * t,
    )
}

/// Clips segments to the panel's `u` range (a path's panels end inside
/// the box); the new ends lie on `∂D`.
fn clip(segs: Vec<Seg>, nodes: &mut Vec<Node>, rect: &Rect) -> Vec<Seg> {
    let mut out = Vec::with_capacity(segs.len());
    for mut s in segs {
        let (pa, pb) = (nodes[s.a].uv, nodes[s.b].uv);
        let (lo, hi) = (rect.u[0], rect.u[1]);
        let outside = |u: f64| u < lo || u > hi;
        if !outside(pa.x) && !outside(pb.x) {
            out.push(s);
            continue;
        }
        if (pa.x < lo && pb.x < lo) || (pa.x > hi && pb.x > hi) {
            continue;
        }
        // Fresh nodes: a clip point belongs to its segment alone.
        let cut = |u: f64, nodes: &mut Vec<Node>| {
            let t = (u - pa.x) / (pb.x - pa.x);
            let uv = DVec2::new(u, pa.y + (pb.y - pa.y) * t);
            let uv = rect.snap(uv, 0.0).unwrap_or(uv);
            nodes.push(Node {
                uv,
                boundary: Some(rect.param(uv).1),
            });
            nodes.len() - 1
        };
        if outside(pa.x) {
            s.a = cut(if pa.x < lo { lo } else { hi }, nodes);
        }
        if outside(pb.x) {
            s.b = cut(if pb.x < lo { lo } else { hi }, nodes);
        }
        out.push(s);
    }
    out
}

/// A region and its closed rings.
type RegionRings = (RegionId, Vec<Vec<DVec2>>);

/// One step of a region's boundary walk: from node to node, through the
/// corners of `∂D` in between for a boundary arc.
struct Step {
    from: usize,
    to: usize,
    corners: Vec<DVec2>,
}

/// The closed rings of every region: its directed segments plus the arcs
/// of `∂D` that close its chains.
fn rings(
    segs: &[Seg],
    nodes: &[Node],
    rect: &Rect,
    loc: &ModelLocator,
    panel: &Panel,
) -> Result<Vec<RegionRings>, SectionError> {
    let mut steps: HashMap<RegionId, Vec<Step>> = HashMap::new();
    // Boundary events: (parameter, angle key, after-region, before-region, node).
    let mut events: Vec<(f64, f64, RegionId, RegionId, usize)> = Vec::new();
    for s in segs.iter().filter(|s| s.left != s.right) {
        steps.entry(s.left).or_default().push(Step {
            from: s.a,
            to: s.b,
            corners: Vec::new(),
        });
        steps.entry(s.right).or_default().push(Step {
            from: s.b,
            to: s.a,
            corners: Vec::new(),
        });
        for (at, other, head) in [(s.b, s.a, true), (s.a, s.b, false)] {
            let Some(t) = nodes[at].boundary else {
                continue;
            };
            let (side, _) = rect.param(nodes[at].uv);
            let tangent = [DVec2::X, DVec2::Y, DVec2::NEG_X, DVec2::NEG_Y][side];
            let w = nodes[other].uv - nodes[at].uv;
            let theta = w.dot(tangent.perp()).atan2(w.dot(tangent));
            // The front is after a head on ∂D, the back after a tail.
            let (after, before) = if head {
                (s.left, s.right)
            } else {
                (s.right, s.left)
            };
            events.push((t, -theta, after, before, at));
        }
    }
    events.sort_by(|a, b| {
        (a.0, a.1)
            .partial_cmp(&(b.0, b.1))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let perimeter = rect.perimeter();
    if events.is_empty() {
        // No chain reaches ∂D: one region holds all of it. Locate it just
        // inside the middle of the bottom side, nearer than any node.
        let min_gap = nodes
            .iter()
            .map(|n| n.uv.y - rect.v[0])
            .fold(rect.h(), f64::min);
        let probe = DVec2::new(
            0.5 * (rect.u[0] + rect.u[1]),
            rect.v[0] + 0.5 * min_gap.max(0.0),
        );
        // Off the plane toward the box centre, as the plane was moved.
        let b = loc.bounds();
        let normal = match panel.frame {
            PanelFrame::Vertical { from, to, .. } => {
                let d = (to - from).normalize();
                DVec3::new(d.y, -d.x, 0.0)
            }
            PanelFrame::Horizontal { .. } => DVec3::Z,
        };
        let inward = if normal.dot(b.center() - panel.world(probe)) < 0.0 {
            -normal
        } else {
            normal
        };
        let region = loc
            .locate(&[panel.world(probe) + inward * (1e-7 * b.diagonal())])
            .into_iter()
            .next()
            .flatten()
            .map(|l| l.region)
            .unwrap_or(RegionId::EXTERIOR);
        let ring: Vec<DVec2> = (0..4).map(|k| rect.corner(k)).collect();
        let mut out: Vec<RegionRings> = Vec::new();
        out.push((region, vec![ring]));
        for (r, rs) in walk(steps, nodes)? {
            out.push((r, rs));
        }
        return Ok(merge_by_region(out));
    }
    let n = events.len();
    for i in 0..n {
        let (t0, _, after, _, from) = events[i];
        let (t1, _, _, before, to) = events[(i + 1) % n];
        if before != after {
            return Err(SectionError::Parameter(format!(
                "section boundary inconsistent between {:?} and {:?} (regions {after:?} and {before:?}); the model may not be valid",
                nodes[from].uv, nodes[to].uv
            )));
        }
        // Corners strictly between t0 and t1 going counter-clockwise.
        let span = if i + 1 == n {
            t1 + perimeter - t0
        } else {
            t1 - t0
        };
        let mut corners = Vec::new();
        for k in 0..8 {
            let mut c = rect.corner_param(k) - t0;
            if k >= 4 {
                c += perimeter;
            }
            if c > 0.0 && c < span {
                corners.push(rect.corner(k));
            }
        }
        steps
            .entry(after)
            .or_default()
            .push(Step { from, to, corners });
    }
    walk(steps, nodes)
}

/// The rings of each region together (the boundary region's rectangle
/// with its own rings around inclusions, which become its holes).
fn merge_by_region(v: Vec<RegionRings>) -> Vec<RegionRings> {
    let mut map: HashMap<RegionId, Vec<Vec<DVec2>>> = HashMap::new();
    for (r, rs) in v {
        map.entry(r).or_default().extend(rs);
    }
    let mut out: Vec<_> = map.into_iter().collect();
    out.sort_by_key(|(r, _)| r.index());
    out
}

/// Follows each region's steps into closed rings.
fn walk(
    steps: HashMap<RegionId, Vec<Step>>,
    nodes: &[Node],
) -> Result<Vec<RegionRings>, SectionError> {
    let mut out = Vec::new();
    let mut regions: Vec<_> = steps.into_iter().collect();
    regions.sort_by_key(|(r, _)| r.index());
    for (region, steps) in regions {
        let mut from: HashMap<usize, Vec<usize>> = HashMap::new();
        for (i, s) in steps.iter().enumerate() {
            from.entry(s.from).or_default().push(i);
        }
        let mut used = vec![false; steps.len()];
        let mut rings = Vec::new();
        for start in 0..steps.len() {
            if used[start] {
                continue;
            }
            let mut ring: Vec<DVec2> = Vec::new();
            let mut i = start;
            loop {
                used[i] = true;
                let s = &steps[i];
                ring.push(nodes[s.from].uv);
                ring.extend_from_slice(&s.corners);
                if s.to == steps[start].from {
                    break;
                }
                let next = from
                    .get(&s.to)
                    .and_then(|c| c.iter().copied().find(|&j| !used[j]));
                match next {
                    Some(j) => i = j,
                    None => {
                        return Err(SectionError::Parameter(format!(
                            "the cut of region {region:?} does not close at {:?}; the model may not be valid",
                            nodes[s.to].uv
                        )))
                    }
                }
            }
            ring.dedup();
            while ring.len() > 1 && ring.first() == ring.last() {
                ring.pop();
            }
            if ring.len() >= 3 && ring_area(&ring) != 0.0 {
                rings.push(ring);
            }
        }
        out.push((region, rings));
    }
    Ok(out)
}

/// Rings of one region → polygons: each hole (clockwise ring) goes to the
/// smallest outer ring holding it.
fn group_holes(rings: Vec<Vec<DVec2>>) -> Vec<Vec<Vec<DVec2>>> {
    let (outer, holes): (Vec<_>, Vec<_>) = rings.into_iter().partition(|r| ring_area(r) > 0.0);
    let mut polys: Vec<Vec<Vec<DVec2>>> = outer.into_iter().map(|r| vec![r]).collect();
    for h in holes {
        // A vertex of the hole strictly inside (holes may touch their
        // outer ring at a vertex).
        let best = polys
            .iter()
            .enumerate()
            .filter(|(_, p)| {
                h.iter()
                    .any(|&q| inside_rings(q, std::slice::from_ref(&p[0])) && !p[0].contains(&q))
            })
            .min_by(|a, b| ring_area(&a.1[0]).total_cmp(&ring_area(&b.1[0])))
            .map(|(i, _)| i);
        if let Some(i) = best {
            polys[i].push(h);
        }
    }
    polys
}

/// Cuts `model` by `panels` (see the [module docs](self)).
pub fn cut(
    model: &Model,
    loc: &ModelLocator,
    name: &str,
    panels: Vec<Panel>,
) -> Result<Section, SectionError> {
    let mut s = Section {
        name: name.to_string(),
        panels: panels.clone(),
        polygons: Vec::new(),
        contacts: Vec::new(),
    };
    for (i, p) in panels.iter().enumerate() {
        cut_panel(model, loc, p, i, &mut s)?;
    }
    Ok(s)
}

impl Section {
    /// The section as the writers' neutral record, formation codes of
    /// `loc`'s table.
    pub fn export(&self, loc: &ModelLocator) -> crate::io::section_export::SectionExport {
        use crate::io::export::{Legend, SurfaceKind};
        use crate::io::section_export::{SectionContact, SectionExport, SectionPiece};
        let code = |f: Option<FormationId>| f.map_or(-1, |f| f.0 as i32);
        let formation = |r: RegionId| code(loc.location(r).formation);
        SectionExport {
            name: self.name.clone(),
            pieces: self
                .polygons
                .iter()
                .map(|p| SectionPiece {
                    region: p.region.index() as u32,
                    formation: code(p.formation),
                    panel: p.panel,
                    rings: p.rings.clone(),
                    world: p
                        .rings
                        .iter()
                        .map(|r| r.iter().map(|&q| self.panels[p.panel].world(q)).collect())
                        .collect(),
                })
                .collect(),
            contacts: self
                .contacts
                .iter()
                .map(|c| {
                    let panel = &self.panels[c.panel];
                    SectionContact {
                        panel: c.panel,
                        uv: [c.a, c.b],
                        world: [panel.world(c.a), panel.world(c.b)],
                        regions: [c.left.index() as u32, c.right.index() as u32],
                        formations: [formation(c.left), formation(c.right)],
                        kind: if c.left == c.right {
                            SurfaceKind::Dangling
                        } else if c.kind == FaceKind::Fault {
                            SurfaceKind::Fault
                        } else {
                            SurfaceKind::Interface
                        },
                    }
                })
                .collect(),
            legend: Legend::from_table(loc.formations()),
        }
    }
}
