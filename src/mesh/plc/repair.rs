//! The clean-up passes of a raw PLC (see "Clean-up" and "Refused edits"
//! in the parent module's documentation): welding, needle collapse,
//! splitting non-planar facets and covered corners, cancelling coincident
//! facets and triangles, and the bookkeeping of refused edits ([`Kept`]).

use super::{Facet, Plc, NEEDLE_TOLERANCE, WELD_TOLERANCE};
use crate::geom::intersect::{orient2d, Projection};
use crate::geom::predicates::Sign;
use crate::geom::UnionFind;
use crate::topology::{FaceId, RegionId};
use glam::{DVec2, DVec3};
use std::collections::{HashMap, HashSet};

impl Plc {
    /// Drops the facets marked `dead` and the points no facet uses any
    /// more, when `removed` says some went.
    fn drop_facets(&mut self, dead: &[bool], removed: usize) {
        if removed > 0 {
            let mut k = 0;
            self.facets.retain(|_| {
                k += 1;
                !dead[k - 1]
            });
            self.compact_points();
        }
    }

    /// The clean-up of a raw PLC (one facet per model face, points not yet
    /// merged; see the module documentation): [`Plc::weld`],
    /// [`Plc::collapse_needles`], [`Plc::split_non_planar_facets`],
    /// [`Plc::cancel_coincident_facets`] and
    /// [`Plc::cancel_coincident_triangles`], then the exact facet–facet
    /// intersection test; while two facets intersect, the edits that
    /// touched their faces are refused and the clean-up is run again from
    /// the raw PLC (see "Refused edits" in the module documentation). The
    /// points and facets are those of the last run; a PLC that still has
    /// intersecting facets is reported by [`Plc::validate`].
    pub fn cleaned(&self) -> Plc {
        let raw = self;
        let mut kept = Kept::new(raw);
        let mut round = 0;
        loop {
            let mut plc = raw.clone();
            plc.clean_once(&kept);
            if plc.facets.is_empty() || round == MAX_REPAIR_ROUNDS {
                return plc;
            }
            let Ok(tris) = plc.triangulate_facets() else {
                return plc;
            };
            let pairs = plc.intersecting_pairs(&tris, None, false);
            if pairs.is_empty() || !kept.refuse(raw, &plc, &pairs) {
                return plc;
            }
            round += 1;
        }
    }

    /// One run of the clean-up steps, with the edits `kept` refuses left
    /// out.
    fn clean_once(&mut self, kept: &Kept) {
        let diag = self.diagonal();
        self.weld_except(WELD_TOLERANCE * diag, &kept.frozen);
        if self.facets.is_empty() {
            return;
        }
        self.collapse_needles_except(NEEDLE_TOLERANCE * self.diagonal(), &kept.faces);
        if self.facets.is_empty() {
            return;
        }
        self.split_non_planar_facets();
        self.split_covered_corners();
        self.cancel_coincident_facets();
        self.cancel_coincident_triangles();
    }

    /// Merges the endpoints of facet edges shorter than `tol` (the first
    /// of each cluster keeps its position, and no point of a cluster is
    /// `tol` or more away from it; points not joined by a short edge stay
    /// apart), removes repeated consecutive vertices from the polygons,
    /// drops facets left with fewer than three vertices, and drops points
    /// no facet uses. Returns the number of points merged away.
    ///
    /// A Voronoi reconstruction has Voronoi vertices from nearly
    /// co-spherical Delaunay cells a few millimetres apart, and faces of a
    /// few square millimetres between them: real, but no mesh should
    /// resolve them. Welding is consistent across facets (every facet sees
    /// the same merged point), so a watertight PLC stays watertight; a
    /// facet that folds onto itself is reported by [`Plc::validate`].
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::mesh::Plc;
    /// use terrane::mesh::testing::unit_cube;
    /// let (model, _) = unit_cube();
    /// let mut plc = Plc::from_model(&model).unwrap();
    /// assert_eq!(plc.weld(1e-3), 0);
    /// plc.points[1] = plc.points[0] + DVec3::splat(1e-4); // collapse an edge
    /// assert_eq!(plc.weld(1e-3), 1);
    /// assert_eq!(plc.points.len(), 7);
    /// assert!(plc.facets.iter().all(|f| f.polygon.len() >= 3));
    /// ```
    pub fn weld(&mut self, tol: f64) -> usize {
        self.weld_except(tol, &[])
    }

    /// [`Plc::weld`] leaving the points `frozen[i]` where they are: they
    /// merge with no other point.
    fn weld_except(&mut self, tol: f64, frozen: &[bool]) -> usize {
        let frozen = |i: usize| frozen.get(i).copied().unwrap_or(false);
        if tol.is_nan() || tol <= 0.0 || self.points.is_empty() {
            return 0;
        }
        // Only the endpoints of facet edges shorter than `tol` merge: that
        // removes every edge, needle side and face below the tolerance,
        // while two points that are merely close (two sheets of faces
        // that pass near each other, e.g. the split halves of a smoothed
        // saddle) stay apart — merging them would pinch the sheets
        // together and can make their faces cross. Union–find keeps the
        // smallest index as the cluster's point, and two clusters join
        // only if every member stays within `tol` of that point, so no
        // point moves by `tol` or more.
        let n = self.points.len();
        let mut parent = UnionFind::new(n);
        let mut members: Vec<Vec<u32>> = (0..n as u32).map(|i| vec![i]).collect();
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for f in &self.facets {
            let m = f.polygon.len();
            for k in 0..m {
                let (u, v) = (f.polygon[k], f.polygon[(k + 1) % m]);
                let (u, v) = (u.min(v), u.max(v));
                if u != v
                    && !frozen(u as usize)
                    && !frozen(v as usize)
                    && self.points[u as usize].distance(self.points[v as usize]) < tol
                {
                    edges.push((u, v));
                }
            }
        }
        edges.sort_unstable();
        edges.dedup();
        for (u, v) in edges {
            let (a, b) = (
                parent.find(u as usize) as u32,
                parent.find(v as usize) as u32,
            );
            if a == b {
                continue;
            }
            let (lo, hi) = (a.min(b), a.max(b));
            let centre = self.points[lo as usize];
            let near = |w: &u32| self.points[*w as usize].distance(centre) < tol;
            if members[lo as usize].iter().all(near) && members[hi as usize].iter().all(near) {
                parent.union(lo as usize, hi as usize);
                let moved = std::mem::take(&mut members[hi as usize]);
                members[lo as usize].extend(moved);
            }
        }
        let rep: Vec<u32> = parent
            .representatives()
            .into_iter()
            .map(|r| r as u32)
            .collect();
        let merged = rep
            .iter()
            .enumerate()
            .filter(|&(i, &r)| r as usize != i)
            .count();
        if merged == 0 {
            return 0;
        }
        for f in &mut self.facets {
            let mut poly: Vec<u32> = Vec::with_capacity(f.polygon.len());
            for &v in &f.polygon {
                let r = rep[v as usize];
                if poly.last() != Some(&r) {
                    poly.push(r);
                }
            }
            while poly.len() > 1 && poly.first() == poly.last() {
                poly.pop();
            }
            f.polygon = poly;
        }
        self.facets.retain(|f| f.polygon.len() >= 3);
        self.compact_points();
        merged
    }

    /// Drops the points no facet uses, keeping the others in order.
    fn compact_points(&mut self) {
        let mut used = vec![false; self.points.len()];
        for f in &self.facets {
            for &v in &f.polygon {
                used[v as usize] = true;
            }
        }
        let mut new_of = vec![u32::MAX; self.points.len()];
        let mut points = Vec::new();
        for (i, p) in self.points.iter().enumerate() {
            if used[i] {
                new_of[i] = points.len() as u32;
                points.push(*p);
            }
        }
        self.points = points;
        for f in &mut self.facets {
            for v in &mut f.polygon {
                *v = new_of[*v as usize];
            }
        }
    }

    /// Removes needle facets: a facet whose vertices all lie within `tol`
    /// of the line through its two farthest vertices has (next to) no
    /// area — a Voronoi face of a nearly flat Delaunay cell, common where
    /// data are sampled on regular sections. It is dropped, and every
    /// other facet's edge between two of its vertices gets the needle's
    /// vertices in between inserted, in order along the line, so the two
    /// sides of the needle now meet edge to edge and every region stays
    /// watertight. Returns the number of facets removed.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::mesh::{Facet, Plc};
    /// use terrane::topology::{RegionId, Topology};
    /// let r = Topology::new().make_region();
    /// let mut plc = Plc {
    ///     points: vec![DVec3::ZERO, DVec3::new(1.0, 1e-9, 0.0), DVec3::new(2.0, 0.0, 0.0), DVec3::new(1.0, 1.0, 0.0)],
    ///     facets: vec![
    ///         Facet { polygon: vec![0, 1, 2], face: None, front: r, back: RegionId::EXTERIOR },
    ///         Facet { polygon: vec![0, 2, 3], face: None, front: r, back: RegionId::EXTERIOR },
    ///     ],
    ///     ..Plc::default()
    /// };
    /// assert_eq!(plc.collapse_needles(1e-6), 1);
    /// assert_eq!(plc.facets.len(), 1);
    /// assert_eq!(plc.facets[0].polygon, vec![0, 1, 2, 3]);
    /// ```
    pub fn collapse_needles(&mut self, tol: f64) -> usize {
        self.collapse_needles_except(tol, &HashSet::new())
    }

    /// [`Plc::collapse_needles`] leaving the facets of the faces `kept`
    /// as they are: a needle of such a face stays, and so does a needle
    /// whose collapse would change such a facet.
    fn collapse_needles_except(&mut self, tol: f64, kept: &HashSet<FaceId>) -> usize {
        let is_kept = |f: &Facet| f.face.is_some_and(|x| kept.contains(&x));
        // Facets around each point (polygons only gain vertices here, so
        // an entry is never stale; removed facets are marked dead).
        let mut at: Vec<Vec<usize>> = vec![Vec::new(); self.points.len()];
        for (j, f) in self.facets.iter().enumerate() {
            for &v in &f.polygon {
                at[v as usize].push(j);
            }
        }
        let mut dead = vec![false; self.facets.len()];
        let mut removed = 0;
        for i in 0..self.facets.len() {
            if dead[i] || is_kept(&self.facets[i]) {
                continue;
            }
            let Some(line) = self.needle(i, tol) else {
                continue;
            };
            let t = |v: u32| line.iter().find(|(u, _)| *u == v).map(|(_, t)| *t);
            // The neighbours' polygons with the needle's vertices inserted
            // (only a facet with two of its vertices can change).
            let mut near: Vec<usize> = line
                .iter()
                .flat_map(|&(v, _)| at[v as usize].iter().copied())
                .filter(|&j| j != i && !dead[j])
                .collect();
            near.sort_unstable();
            near.dedup();
            let mut changed: Vec<(usize, Vec<u32>)> = Vec::new();
            for j in near {
                let f = &self.facets[j];
                let n = f.polygon.len();
                let mut poly = Vec::with_capacity(n + line.len());
                for k in 0..n {
                    let (u, v) = (f.polygon[k], f.polygon[(k + 1) % n]);
                    poly.push(u);
                    if let (Some(tu), Some(tv)) = (t(u), t(v)) {
                        let mut mid: Vec<(u32, f64)> = line
                            .iter()
                            .copied()
                            .filter(|&(_, tw)| tw > tu.min(tv) && tw < tu.max(tv))
                            .collect();
                        mid.sort_by(|a, b| a.1.total_cmp(&b.1));
                        if tu > tv {
                            mid.reverse();
                        }
                        poly.extend(mid.into_iter().map(|(w, _)| w));
                    }
                }
                if poly.len() != n {
                    changed.push((j, poly));
                }
            }
            // Try it: every changed neighbour must stay a simple polygon
            // that triangulates (exact orient2d in its projection), and a
            // vertex must not repeat; otherwise the needle stays.
            let old: Vec<Vec<u32>> = changed
                .iter()
                .map(|(j, poly)| std::mem::replace(&mut self.facets[*j].polygon, poly.clone()))
                .collect();
            let ok = changed.iter().all(|(j, poly)| {
                if is_kept(&self.facets[*j]) {
                    return false;
                }
                let mut sorted = poly.clone();
                sorted.sort_unstable();
                !sorted.windows(2).any(|w| w[0] == w[1])
                    && self.check_simple(*j).is_ok()
                    && self.triangulate_facet(*j).is_ok()
            });
            if !ok {
                for ((j, _), poly) in changed.iter().zip(old) {
                    self.facets[*j].polygon = poly;
                }
                continue;
            }
            dead[i] = true;
            removed += 1;
            for (j, poly) in &changed {
                for &v in poly {
                    if !at[v as usize].contains(j) {
                        at[v as usize].push(*j);
                    }
                }
            }
        }
        self.drop_facets(&dead, removed);
        removed
    }

    /// The vertices of facet `i` with their parameter along its long axis
    /// when it is a needle of width below `tol`.
    fn needle(&self, i: usize, tol: f64) -> Option<Vec<(u32, f64)>> {
        let poly = &self.facets[i].polygon;
        let p: Vec<DVec3> = poly.iter().map(|&v| self.points[v as usize]).collect();
        let (mut a, mut b, mut far) = (0, 0, -1.0);
        for x in 0..p.len() {
            for y in x + 1..p.len() {
                let d = p[x].distance_squared(p[y]);
                if d > far {
                    (a, b, far) = (x, y, d);
                }
            }
        }
        let axis = (p[b] - p[a]).normalize_or_zero();
        if axis == DVec3::ZERO {
            return None;
        }
        let mut line = Vec::with_capacity(p.len());
        for (k, q) in p.iter().enumerate() {
            let r = *q - p[a];
            let t = r.dot(axis);
            if (r - axis * t).length() >= tol {
                return None;
            }
            line.push((poly[k], t));
        }
        Some(line)
    }

    /// Largest distance of a vertex of facet `i` from the plane through its
    /// first vertex with the facet's Newell normal (0 for a degenerate
    /// facet, which [`Plc::validate`] reports on its own).
    pub fn facet_off_plane(&self, i: usize) -> f64 {
        let f = &self.facets[i];
        let n = self.facet_normal(i);
        if n.length().is_nan() || n.length() <= 0.0 {
            return 0.0;
        }
        let unit = n.normalize();
        let p0 = self.points[f.polygon[0] as usize];
        f.polygon
            .iter()
            .map(|&v| (self.points[v as usize] - p0).dot(unit).abs())
            .fold(0.0, f64::max)
    }

    /// Replaces every facet that is not planar to
    /// [`PLANARITY_TOLERANCE`](crate::mesh::validate::PLANARITY_TOLERANCE) by the
    /// triangles of its ear clipping (same face, same regions). A Voronoi
    /// face is planar in exact arithmetic, but its vertices are rounded
    /// circumcentres, and nearly co-spherical Delaunay cells put them off
    /// the plane by more than the tolerance; a triangle is always planar,
    /// and both regions of the face see the same triangles, so the mesh
    /// still conforms to the face and its interfaces still match. Facets
    /// whose ear clipping fails are left for [`Plc::validate`] to report.
    pub fn split_non_planar_facets(&mut self) {
        let diag = self.diagonal();
        let tol = crate::mesh::validate::PLANARITY_TOLERANCE * diag;
        let mut out = Vec::with_capacity(self.facets.len());
        for i in 0..self.facets.len() {
            let f = &self.facets[i];
            if f.polygon.len() > 3 && self.facet_off_plane(i) > tol {
                if let Ok(tris) = self.triangulate_facet(i) {
                    for t in tris {
                        out.push(Facet {
                            polygon: t.to_vec(),
                            ..f.clone()
                        });
                    }
                    continue;
                }
            }
            out.push(f.clone());
        }
        self.facets = out;
    }

    /// Cuts covered corners off facets: where a triangular facet `T` has
    /// for vertices three consecutive vertices `a, b, c` of a larger facet
    /// `G`, and the triangle `abc` is a corner of `G` (counter-clockwise in
    /// `G`'s projection, exact `orient2d`, with `G` minus `b` still simple
    /// and of positive area), `G` is replaced by the triangle `abc` and `G`
    /// minus `b` (same face, same regions). Returns the number of facets
    /// cut.
    ///
    /// `T` lies on `G`'s corner: `G` is planar to rounding and `T`'s
    /// vertices are `G`'s. Such a pair is a fold of zero thickness (on the
    /// raw 1000 m demo model, 13 small faces lay on a corner of a
    /// neighbour between the same two regions); the exact intersection test
    /// misses it, since the two are only coplanar to rounding, but TetGen,
    /// which triangulates `G` its own way and compares with tolerances,
    /// finds "two duplicated facets" and gives up (or corrupts its memory
    /// pools). Once the corner is its own facet,
    /// [`Plc::cancel_coincident_facets`] and
    /// [`Plc::cancel_coincident_triangles`] sum the two triangles as
    /// oriented chains like any other coincident pair. The union of the two
    /// new facets is `G`, so no boundary or volume changes.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::mesh::{Facet, Plc};
    /// use terrane::topology::{RegionId, Topology};
    /// let mut plc = Plc::default();
    /// plc.points = vec![DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
    /// let r = Topology::new().make_region();
    /// let f = |p: Vec<u32>| Facet { polygon: p, face: None, front: r, back: RegionId::EXTERIOR };
    /// plc.facets = vec![f(vec![0, 1, 2, 3]), f(vec![2, 1, 0])];
    /// assert_eq!(plc.split_covered_corners(), 1);
    /// assert_eq!(plc.facets.len(), 3);
    /// // The corner and the fold onto it now cancel as coincident facets.
    /// // What is left is the square minus its corner at point 1, which no
    /// // facet uses any more and is dropped (the others are renumbered).
    /// assert_eq!(plc.cancel_coincident_facets(), 2);
    /// assert_eq!(plc.facets.len(), 1);
    /// assert_eq!(plc.points.len(), 3);
    /// assert_eq!(plc.facets[0].polygon, vec![0, 1, 2]);
    /// ```
    pub fn split_covered_corners(&mut self) -> usize {
        let mut by_point: HashMap<u32, Vec<usize>> = HashMap::new();
        for (i, f) in self.facets.iter().enumerate() {
            for &v in &f.polygon {
                by_point.entry(v).or_default().push(i);
            }
        }
        // Cuts of each facet, as the position of `b` in its polygon.
        let mut cuts: HashMap<usize, Vec<usize>> = HashMap::new();
        for t in &self.facets {
            if t.polygon.len() != 3 {
                continue;
            }
            for &g in &by_point[&t.polygon[0]] {
                let poly = &self.facets[g].polygon;
                let m = poly.len();
                if m <= 3 {
                    continue;
                }
                // `b` at position k with its neighbours the other two.
                let mid = (0..m).find(|&k| {
                    let (a, b, c) = (poly[(k + m - 1) % m], poly[k], poly[(k + 1) % m]);
                    t.polygon.contains(&b)
                        && t.polygon.contains(&a)
                        && t.polygon.contains(&c)
                        && a != c
                });
                if let Some(k) = mid {
                    cuts.entry(g).or_default().push(k);
                }
            }
        }
        let mut keys: Vec<usize> = cuts.keys().copied().collect();
        keys.sort_unstable();
        let mut replaced: HashMap<usize, Vec<Facet>> = HashMap::new();
        for g in keys {
            let mut ks = cuts.remove(&g).unwrap_or_default();
            ks.sort_unstable();
            ks.dedup();
            let facet = self.facets[g].clone();
            let proj = Projection::dominant(self.facet_normal(g));
            let mut rest = facet.polygon.clone();
            let mut pieces = Vec::new();
            // From the last position down, so earlier positions stay valid;
            // two cuts on adjacent corners are not both made.
            let mut last_cut = usize::MAX;
            for &k in ks.iter().rev() {
                let m = rest.len();
                if m <= 3 || k >= m || k + 1 == last_cut {
                    continue;
                }
                let (a, b, c) = (rest[(k + m - 1) % m], rest[k], rest[(k + 1) % m]);
                let q = |v: u32| proj.apply(self.points[v as usize]);
                if orient2d(q(a), q(b), q(c)) != Sign::Positive {
                    continue;
                }
                let mut candidate = rest.clone();
                candidate.remove(k);
                if !self.simple_ccw(&candidate, &proj) {
                    continue;
                }
                pieces.push(Facet {
                    polygon: vec![a, b, c],
                    ..facet.clone()
                });
                rest = candidate;
                last_cut = k;
            }
            if !pieces.is_empty() {
                pieces.push(Facet {
                    polygon: rest,
                    ..facet
                });
                replaced.insert(g, pieces);
            }
        }
        let cut = replaced.values().map(|p| p.len() - 1).sum();
        if cut > 0 {
            let mut out = Vec::with_capacity(self.facets.len() + cut);
            for (i, f) in self.facets.iter().enumerate() {
                match replaced.remove(&i) {
                    Some(pieces) => out.extend(pieces),
                    None => out.push(f.clone()),
                }
            }
            self.facets = out;
        }
        cut
    }

    /// Is `poly` simple (exact, [`Plc::check_simple`]) and counter-clockwise
    /// with positive area in the projection `proj`?
    fn simple_ccw(&self, poly: &[u32], proj: &Projection) -> bool {
        let q: Vec<DVec2> = poly
            .iter()
            .map(|&v| proj.apply(self.points[v as usize]))
            .collect();
        // Shoelace about the first vertex, so large offsets cancel first.
        let area: f64 = (1..q.len().saturating_sub(1))
            .map(|i| (q[i] - q[0]).perp_dot(q[i + 1] - q[0]))
            .sum();
        if area <= 0.0 {
            return false;
        }
        crate::geom::intersect::first_meeting_edges(&q).is_none()
    }

    /// Removes pairs of facets that cancel: the same polygon (same
    /// vertices, same or reversed cyclic order) with contributions to every
    /// region's boundary that sum to zero — `(P, front X, back Y)` with
    /// `(reverse P, front X, back Y)` or with `(P, front Y, back X)`. Such
    /// a pair is a pocket of zero thickness: two faces of the model that
    /// were closer than the needle tolerance and met after
    /// [`Plc::collapse_needles`] and [`Plc::split_non_planar_facets`]. Every
    /// region's boundary (as a chain of oriented polygons) and volume is
    /// unchanged, so watertightness is kept. The test is combinatorial
    /// (vertex indices), no coordinates are read. Returns the number of
    /// facets removed.
    ///
    /// ```
    /// use terrane::mesh::{Facet, Plc};
    /// use terrane::mesh::testing::unit_cube;
    /// use terrane::topology::RegionId;
    /// let (model, r) = unit_cube();
    /// let mut plc = Plc::from_model(&model).unwrap();
    /// let mut twin = plc.facets[0].clone();
    /// twin.polygon.reverse();
    /// plc.facets.push(plc.facets[0].clone());
    /// plc.facets.push(twin);
    /// assert_eq!(plc.cancel_coincident_facets(), 2);
    /// assert_eq!(plc.facets.len(), 6);
    /// plc.validate().unwrap();
    /// ```
    pub fn cancel_coincident_facets(&mut self) -> usize {
        let mut groups: HashMap<Vec<u32>, Vec<usize>> = HashMap::new();
        for (i, f) in self.facets.iter().enumerate() {
            let mut key = f.polygon.clone();
            key.sort_unstable();
            groups.entry(key).or_default().push(i);
        }
        // Orientation of polygon `b` relative to `a` (same vertex set):
        // Some(true) same cyclic order, Some(false) reversed.
        let same_order = |a: &[u32], b: &[u32]| -> Option<bool> {
            let n = a.len();
            let k = b.iter().position(|&v| v == a[0])?;
            if (0..n).all(|j| a[j] == b[(k + j) % n]) {
                Some(true)
            } else if (0..n).all(|j| a[j] == b[(k + n - j) % n]) {
                Some(false)
            } else {
                None
            }
        };
        let mut dead = vec![false; self.facets.len()];
        let mut removed = 0;
        let mut keys: Vec<_> = groups.into_iter().filter(|(_, g)| g.len() > 1).collect();
        keys.sort();
        for (_, g) in keys {
            for x in 0..g.len() {
                if dead[g[x]] {
                    continue;
                }
                for y in x + 1..g.len() {
                    if dead[g[y]] {
                        continue;
                    }
                    let (a, b) = (&self.facets[g[x]], &self.facets[g[y]]);
                    let Some(same) = same_order(&a.polygon, &b.polygon) else {
                        continue;
                    };
                    let (bf, bb) = if same {
                        (b.front, b.back)
                    } else {
                        (b.back, b.front)
                    };
                    if a.front == bb && a.back == bf {
                        dead[g[x]] = true;
                        dead[g[y]] = true;
                        removed += 2;
                        break;
                    }
                }
            }
        }
        self.drop_facets(&dead, removed);
        removed
    }

    /// Removes the parts of facets that cancel triangle by triangle: every
    /// facet is triangulated ([`Plc::triangulate_facet`]); where a
    /// triangle of one facet and a triangle of another have the same three
    /// vertices, their net contribution to each region's boundary (+1 for
    /// the back region, −1 for the front, in one orientation) is summed.
    /// When it is zero for every region (the rule of
    /// [`Plc::cancel_coincident_facets`]) both triangles are dropped; when
    /// it is +1 for one region X and −1 for one region Y (a region of zero
    /// thickness between two faces, e.g. `(X|Z)` and `(Z|Y)`), both are
    /// replaced by one triangle between X and Y; otherwise they stay. The
    /// two facets are replaced by their remaining triangles (same face,
    /// same regions). This removes the zero-thickness pockets where a small
    /// face came to lie on (a part of) a larger one. Combinatorial, like
    /// the polygon rule; boundaries and volumes are unchanged. Returns the
    /// number of triangles removed.
    pub fn cancel_coincident_triangles(&mut self) -> usize {
        let tris: Vec<Vec<[u32; 3]>> = (0..self.facets.len())
            .map(|i| self.triangulate_facet(i).unwrap_or_default())
            .collect();
        let mut occ: HashMap<[u32; 3], Vec<(usize, usize)>> = HashMap::new();
        for (f, ts) in tris.iter().enumerate() {
            for (k, t) in ts.iter().enumerate() {
                let mut key = *t;
                key.sort_unstable();
                occ.entry(key).or_default().push((f, k));
            }
        }
        let mut groups: Vec<_> = occ.into_values().filter(|g| g.len() > 1).collect();
        groups.sort();
        let mut dead: std::collections::HashSet<(usize, usize)> = Default::default();
        let mut added = Vec::new();
        for g in groups {
            for x in 0..g.len() {
                if dead.contains(&g[x]) {
                    continue;
                }
                for y in x + 1..g.len() {
                    if dead.contains(&g[y]) || g[x].0 == g[y].0 {
                        continue;
                    }
                    let (ta, tb) = (tris[g[x].0][g[x].1], tris[g[y].0][g[y].1]);
                    let k = tb.iter().position(|&v| v == ta[0]).expect("same vertices");
                    let same = ta[1] == tb[(k + 1) % 3];
                    let (a, b) = (&self.facets[g[x].0], &self.facets[g[y].0]);
                    let (bf, bb) = if same {
                        (b.front, b.back)
                    } else {
                        (b.back, b.front)
                    };
                    // Net contribution of the pair to each region's
                    // boundary, in the orientation of `ta`.
                    let mut net: Vec<(RegionId, i32)> = Vec::new();
                    for (r, d) in [(a.back, 1), (a.front, -1), (bb, 1), (bf, -1)] {
                        match net.iter_mut().find(|(q, _)| *q == r) {
                            Some(e) => e.1 += d,
                            None => net.push((r, d)),
                        }
                    }
                    net.retain(|&(_, d)| d != 0);
                    let merged = match net[..] {
                        [] => None,
                        [(x, 1), (y, -1)] | [(y, -1), (x, 1)] => Some((x, y)),
                        _ => continue,
                    };
                    dead.insert(g[x]);
                    dead.insert(g[y]);
                    if let Some((back, front)) = merged {
                        // Two faces on one triangle with a region of zero
                        // thickness between them: one facet remains.
                        added.push(Facet {
                            polygon: ta.to_vec(),
                            face: a.face,
                            front,
                            back,
                        });
                    }
                    break;
                }
            }
        }
        if dead.is_empty() {
            return 0;
        }
        let mut out = Vec::with_capacity(self.facets.len() + dead.len());
        for (f, facet) in self.facets.iter().enumerate() {
            if !(0..tris[f].len()).any(|k| dead.contains(&(f, k))) {
                out.push(facet.clone());
                continue;
            }
            for (k, t) in tris[f].iter().enumerate() {
                if !dead.contains(&(f, k)) {
                    out.push(Facet {
                        polygon: t.to_vec(),
                        ..facet.clone()
                    });
                }
            }
        }
        out.extend(added);
        self.facets = out;
        self.compact_points();
        dead.len()
    }
}

/// Rounds of refused edits [`Plc::cleaned`] tries before it leaves the
/// remaining intersections to [`Plc::validate`].
const MAX_REPAIR_ROUNDS: usize = 8;

/// The clean-up edits refused so far, by model face: a face's level
/// rises each time one of its facets intersects another after the
/// clean-up. Level 1: no needle collapse changes its facets; level 2:
/// its points are not welded either; level 3: its neighbours (faces
/// sharing a raw point) get level 2.
struct Kept {
    /// Raw points that merge with no other.
    frozen: Vec<bool>,
    /// Faces whose facets no needle collapse changes.
    faces: HashSet<FaceId>,
    level: HashMap<FaceId, u8>,
    /// Raw facet of each face.
    facet_of: HashMap<FaceId, usize>,
    /// Faces around each raw point.
    faces_at: Vec<Vec<FaceId>>,
}

impl Kept {
    fn new(raw: &Plc) -> Kept {
        let mut faces_at = vec![Vec::new(); raw.points.len()];
        let mut facet_of = HashMap::new();
        for (i, f) in raw.facets.iter().enumerate() {
            if let Some(face) = f.face {
                facet_of.insert(face, i);
                for &v in &f.polygon {
                    faces_at[v as usize].push(face);
                }
            }
        }
        Kept {
            frozen: vec![false; raw.points.len()],
            faces: HashSet::new(),
            level: HashMap::new(),
            facet_of,
            faces_at,
        }
    }

    /// Raises the level of the faces to at least `level`; true if it rose.
    fn raise(&mut self, raw: &Plc, face: FaceId, level: u8) -> bool {
        let old = self.level.get(&face).copied().unwrap_or(0);
        if old >= level {
            return false;
        }
        self.level.insert(face, level);
        self.faces.insert(face);
        if level >= 2 {
            if let Some(&i) = self.facet_of.get(&face) {
                for &v in &raw.facets[i].polygon {
                    self.frozen[v as usize] = true;
                }
            }
        }
        if level >= 3 {
            if let Some(&i) = self.facet_of.get(&face) {
                let around: Vec<FaceId> = raw.facets[i]
                    .polygon
                    .iter()
                    .flat_map(|&v| self.faces_at[v as usize].iter().copied())
                    .collect();
                for g in around {
                    self.raise(raw, g, 2);
                }
            }
        }
        true
    }

    /// Refuses the edits on the faces of the intersecting facet pairs of
    /// `plc` (one level more); false when nothing more can be refused.
    fn refuse(&mut self, raw: &Plc, plc: &Plc, pairs: &[(usize, usize)]) -> bool {
        let mut faces: Vec<FaceId> = pairs
            .iter()
            .flat_map(|&(a, b)| [plc.facets[a].face, plc.facets[b].face])
            .flatten()
            .collect();
        faces.sort();
        faces.dedup();
        let mut changed = false;
        for f in faces {
            let next = self.level.get(&f).copied().unwrap_or(0) + 1;
            if next <= 3 {
                changed |= self.raise(raw, f, next);
            }
        }
        changed
    }
}
