//! Refinement of the conforming mesh: volume and radius–edge bounds with
//! the encroachment rules, the protecting balls of subsegments and
//! subfacets, and sliver removal by picking a point near the sliver's
//! circumcentre whose cavity keeps conformity (see "Method" in the parent
//! module's documentation).

use super::*;

impl State<'_> {
    pub(super) fn max_volume(&self, r: RegionId, cfg: &PureConfig) -> Option<f64> {
        let own = self
            .plc
            .seeds
            .iter()
            .find(|s| s.region == r)
            .and_then(|s| s.max_volume);
        match (own, cfg.max_volume) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// The small-feature floor: [`PureConfig::feature_fraction`] of the
    /// median input segment length once the rules are on, 0 before.
    pub(super) fn feature_floor(&self, cfg: &PureConfig) -> f64 {
        if self.report.small_feature_rules {
            cfg.feature_fraction * self.median_segment
        } else {
            0.0
        }
    }

    /// Cells above a bound, worst radius–edge ratio first, each with the
    /// length of its shortest edge when it is bad by its radius–edge ratio
    /// only (the cells the encroachment rule of step 6 applies to); and
    /// the number of cells bad by their ratio only that the small-feature
    /// floor keeps (not in the list).
    pub(super) fn bad_cells(
        &self,
        snap: &Snapshot,
        region: &[RegionId],
        cfg: &PureConfig,
    ) -> (Vec<(usize, Option<f64>)>, usize) {
        let floor = self.feature_floor(cfg);
        let mut bad: Vec<(f64, usize, Option<f64>)> = Vec::new();
        let mut kept = 0;
        for (c, t) in snap.mesh.tetrahedra.iter().enumerate() {
            let r = region[c];
            if r == RegionId::EXTERIOR {
                continue;
            }
            let p = t.map(|v| self.pts[v as usize]);
            let ratio = crate::mesh::quality::radius_edge(p);
            let too_big = self
                .max_volume(r, cfg)
                .is_some_and(|m| crate::geom::tet_volume(p[0], p[1], p[2], p[3]) > m);
            let too_bad = cfg.radius_edge.is_some_and(|q| ratio > q);
            if too_big {
                bad.push((ratio, c, None));
            } else if too_bad {
                let l = shortest_edge(p);
                if l < floor {
                    kept += 1;
                } else {
                    bad.push((ratio, c, Some(l)));
                }
            }
        }
        bad.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        (bad.into_iter().map(|(_, c, g)| (c, g)).collect(), kept)
    }

    /// Diametral balls of subsegments and equatorial balls of subfacets.
    pub(super) fn protecting_balls(&self) -> Balls {
        let mut balls = Vec::new();
        let mut push = |c: DVec3, r: f64, what: Protected| {
            let lo = (c - DVec3::splat(r)).to_array();
            let hi = (c + DVec3::splat(r)).to_array();
            balls.push(GeomWithData::new(Rectangle::from_corners(lo, hi), what));
        };
        let mut segs: Vec<(u32, u32)> = self.subsegs.keys().copied().collect();
        segs.sort_unstable();
        for (a, b) in segs {
            let (pa, pb) = (self.pts[a as usize], self.pts[b as usize]);
            push(
                (pa + pb) * 0.5,
                (pb - pa).length() * 0.5,
                Protected::Segment(a, b),
            );
        }
        for (f, fm) in self.facets.iter().enumerate() {
            for t in fm.live() {
                let p = t.map(|v| self.pts[v as usize]);
                if let Some((c, r)) = triangle_circumsphere(p[0], p[1], p[2]) {
                    push(c, r, Protected::Facet(f as u32, t));
                }
            }
        }
        RTree::bulk_load(balls)
    }

    /// One refinement round (step 6); returns the number of points added
    /// and the number of cells the small-feature rule kept.
    pub(super) fn refine(
        &mut self,
        snap: &Snapshot,
        region: &[RegionId],
        bad: &[(usize, Option<f64>)],
    ) -> Result<(usize, usize), MeshError> {
        let balls = self.protecting_balls();
        let mesh = &snap.mesh;
        // Locate every candidate against the unmodified triangulation.
        let mut plans: Vec<(usize, DVec3, Option<usize>, Option<f64>)> =
            Vec::with_capacity(bad.len());
        for &(c, guard) in bad {
            let p = mesh.tetrahedra[c].map(|v| self.pts[v as usize]);
            let Some(cc) = circumcenter(p[0], p[1], p[2], p[3]).or_else(|| flat_centre(p)) else {
                continue;
            };
            let target = snap.cell_at(&self.tri, &mut self.inc, cc, Some(c));
            plans.push((c, cc, target, guard));
        }
        let mut touched = vec![false; mesh.tetrahedra.len()];
        let mark = |cell: usize, touched: &mut Vec<bool>| mark_with_neighbours(mesh, cell, touched);
        let mut added = 0;
        let mut rejected = 0;
        for (c, cc, target, guard) in plans {
            if touched[c] || target.is_some_and(|t| touched[t]) {
                continue;
            }
            let hit = self.encroached(&balls, cc);
            // The small-feature rule (b): a cell bad by its shape only
            // does not split a piece when that would create an edge
            // shorter than the cell's shortest edge. Such a cell changes
            // nothing, so it does not hold its neighbourhood.
            if let (Ok(Some(what)), Some(l)) = (hit, guard) {
                if self.report.small_feature_rules && self.split_radius(what) < l {
                    rejected += 1;
                    continue;
                }
            }
            mark(c, &mut touched);
            if let Some(t) = target {
                mark(t, &mut touched);
            }
            let Ok(hit) = hit else {
                continue;
            };
            match hit {
                Some(what) => {
                    if self.split_protected(what)? {
                        added += 1;
                    }
                }
                None => {
                    // Located again now: a point of this round may sit there.
                    self.tri.start_walks_in(snap.slot[c]);
                    let on_vertex = matches!(self.tri.locate(cc)?, Location::OnVertex(_));
                    if !on_vertex && target.is_some_and(|t| region[t] != RegionId::EXTERIOR) {
                        self.add_point(cc, Kind::Volume)?;
                        added += 1;
                    }
                }
            }
        }
        Ok((added, rejected))
    }

    /// The live subsegment or subfacet whose protecting ball holds `p`
    /// strictly inside, if any. `Err(())` when only balls of pieces split
    /// earlier in this round hold it: their new pieces (not in the tree)
    /// may be encroached, so the candidate waits for the next round.
    pub(super) fn encroached(&self, balls: &Balls, p: DVec3) -> Result<Option<Protected>, ()> {
        let mut stale = false;
        let mut hits: Vec<Protected> = balls
            .locate_all_at_point(&p.to_array())
            .map(|g| g.data)
            .filter(|what| match self.encroaches(p, *what) {
                Some(e) => e,
                None => {
                    stale = true;
                    false
                }
            })
            .collect();
        // Deterministic choice: subsegments before subfacets, then by ids.
        hits.sort_unstable_by_key(|w| match *w {
            Protected::Segment(a, b) => (0, [a, b, 0]),
            Protected::Facet(_, t) => (1, key3(t)),
        });
        match hits.first() {
            Some(&w) => Ok(Some(w)),
            None if stale => Err(()),
            None => Ok(None),
        }
    }

    /// Split an encroached subsegment (at its shell point) or subfacet
    /// (its longest edge); false when it is gone already.
    pub(super) fn split_protected(&mut self, what: Protected) -> Result<bool, MeshError> {
        match what {
            Protected::Segment(a, b) => Ok(self.split_segment(a, b)?.is_some()),
            Protected::Facet(f, t) => {
                if self.is_live(f as usize, t) {
                    self.split_longest(f as usize, t)?;
                    Ok(true)
                } else {
                    Ok(false)
                }
            }
        }
    }

    /// In-region cells whose smallest dihedral angle is below `bound`
    /// degrees, worst first, and the number of such cells the
    /// small-feature floor keeps (shortest edge below it; not listed).
    pub(super) fn slivers(
        &self,
        snap: &Snapshot,
        region: &[RegionId],
        bound: f64,
        cfg: &PureConfig,
    ) -> (Vec<(f64, usize)>, usize) {
        let floor = self.feature_floor(cfg);
        let mut kept = 0;
        let mut out: Vec<(f64, usize)> = Vec::new();
        for (c, t) in snap.mesh.tetrahedra.iter().enumerate() {
            if region[c] == RegionId::EXTERIOR {
                continue;
            }
            let p = t.map(|v| self.pts[v as usize]);
            let a = min_dihedral(p);
            if a >= bound {
                continue;
            }
            if shortest_edge(p) < floor {
                kept += 1;
            } else {
                out.push((a, c));
            }
        }
        out.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        (out, kept)
    }

    /// The Bowyer–Watson cavity of `q` in the snapshot, grown from `start`
    /// (whose circumsphere must hold `q`), and the smallest dihedral angle
    /// of the cells inserting `q` would create. `None` when `q` is not in
    /// `start`'s circumsphere, when the cavity would swallow a subfacet
    /// (the insertion would break conformity, so `q` encroaches), or when
    /// a new cell would not be positively oriented (exact `orient3d`:
    /// `q` is outside the star of its cavity, on a face or on a vertex).
    pub(super) fn cavity(
        &self,
        snap: &Snapshot,
        blocked: &HashSet<[u32; 3]>,
        start: usize,
        q: DVec3,
    ) -> Option<(Vec<usize>, f64)> {
        let mesh = &snap.mesh;
        let corners = |c: usize| mesh.tetrahedra[c].map(|v| self.pts[v as usize]);
        let holds = |c: usize| {
            let p = corners(c);
            insphere(p[0], p[1], p[2], p[3], q) == Sign::Positive
        };
        if !holds(start) {
            return None;
        }
        let mut cavity = vec![start];
        let mut stack = vec![start];
        let mut new_min = 180.0f64;
        while let Some(c) = stack.pop() {
            let t = mesh.tetrahedra[c];
            for (i, (&n, fv)) in mesh.neighbors[c].iter().zip(FACET_VERTICES).enumerate() {
                let face = fv.map(|k| t[k]);
                if n != NO_NEIGHBOR {
                    let n = n as usize;
                    let internal = cavity.contains(&n) || {
                        let h = holds(n);
                        if h {
                            cavity.push(n);
                            stack.push(n);
                        }
                        h
                    };
                    if internal {
                        if blocked.contains(&key3(face)) {
                            return None;
                        }
                        continue;
                    }
                }
                // A face of the cavity's boundary: the new cell replaces
                // vertex i of `c` by `q`.
                let mut p = corners(c);
                p[i] = q;
                if orient3d(p[0], p[1], p[2], p[3]) != Sign::Positive {
                    return None;
                }
                new_min = new_min.min(min_dihedral(p));
            }
        }
        Some((cavity, new_min))
    }

    /// One sliver-removal round (step 7 of the module docs); returns the
    /// number of points added (splits included).
    pub(super) fn remove_slivers(
        &mut self,
        snap: &Snapshot,
        region: &[RegionId],
        slivers: &[(f64, usize)],
    ) -> Result<usize, MeshError> {
        let balls = self.protecting_balls();
        let blocked = self.subfacet_set();
        let mesh = &snap.mesh;
        let mut touched = vec![false; mesh.tetrahedra.len()];
        let mark = |cell: usize, touched: &mut Vec<bool>| mark_with_neighbours(mesh, cell, touched);
        let mut added = 0;
        for &(_, c) in slivers {
            if touched[c] || region[c] == RegionId::EXTERIOR {
                continue;
            }
            let p = mesh.tetrahedra[c].map(|v| self.pts[v as usize]);
            let Some(cc) = circumcenter(p[0], p[1], p[2], p[3]) else {
                continue;
            };
            let radius = (cc - p[0]).length();
            if !cc.is_finite() || !radius.is_finite() {
                continue;
            }
            // Shewchuk's rule first: an encroached subsegment or subfacet
            // is split instead.
            let Ok(hit) = self.encroached(&balls, cc) else {
                continue;
            };
            if let Some(what) = hit {
                // The encroachment rule of step 6: no split creating an
                // edge shorter than the sliver's shortest edge.
                if self.report.small_feature_rules && self.split_radius(what) < shortest_edge(p) {
                    continue;
                }
                mark(c, &mut touched);
                if self.split_protected(what)? {
                    self.report.sliver_splits += 1;
                    added += 1;
                }
                continue;
            }
            // The picking region: the circumcentre and points on shells
            // of radius δR around it; keep the one whose new cells have
            // the largest smallest dihedral angle.
            let mut best: Option<(f64, DVec3, Vec<usize>)> = None;
            for q in picking_region(cc, radius) {
                let Some((cavity, new_min)) = self.cavity(snap, &blocked, c, q) else {
                    continue;
                };
                if cavity.iter().any(|&x| touched[x]) {
                    continue;
                }
                if best.as_ref().is_none_or(|b| new_min > b.0) {
                    best = Some((new_min, q, cavity));
                }
            }
            let Some((new_min, q, cavity)) = best else {
                continue;
            };
            // Only a strict local improvement is inserted: the smallest
            // angle among the cells it replaces must rise.
            let old_min = cavity
                .iter()
                .map(|&x| min_dihedral(mesh.tetrahedra[x].map(|v| self.pts[v as usize])))
                .fold(180.0, f64::min);
            if new_min <= old_min {
                continue;
            }
            self.tri.start_walks_in(snap.slot[c]);
            self.add_point(q, Kind::Volume)?;
            self.report.sliver_points += 1;
            added += 1;
            for &x in &cavity {
                mark(x, &mut touched);
            }
        }
        Ok(added)
    }

    /// Is `p` strictly inside the protecting ball of `what`? `None` when
    /// `p` is inside the ball but `what` has been split since the ball
    /// tree was built.
    pub(super) fn encroaches(&self, p: DVec3, what: Protected) -> Option<bool> {
        let (inside, live) = match what {
            Protected::Segment(a, b) => {
                let (pa, pb) = (self.pts[a as usize], self.pts[b as usize]);
                // Strictly inside the diametral sphere: the angle apb is obtuse.
                (
                    (pa - p).dot(pb - p) < 0.0,
                    self.subsegs.contains_key(&key2(a, b)),
                )
            }
            Protected::Facet(f, t) => {
                let q = t.map(|v| self.pts[v as usize]);
                let inside = triangle_circumsphere(q[0], q[1], q[2])
                    .is_some_and(|(c, r)| (p - c).length() < r * (1.0 - 1e-12));
                (inside, self.is_live(f as usize, t))
            }
        };
        match (inside, live) {
            (false, _) => Some(false),
            (true, true) => Some(true),
            (true, false) => None,
        }
    }
}

pub(super) type Balls = RTree<GeomWithData<Rectangle<[f64; 3]>, Protected>>;

/// Fractions δ of the circumradius of the shells of the picking region.
pub(super) const PICKING_SHELLS: [f64; 3] = [0.1, 0.2, 0.35];

/// The candidate points of a sliver's picking region (Li & Teng 2001):
/// its circumcentre `c`, then points at distance δR from it along the 6
/// axis and 8 diagonal directions for each δ of [`PICKING_SHELLS`].
pub(super) fn picking_region(c: DVec3, r: f64) -> impl Iterator<Item = DVec3> {
    let s = 1.0 / 3.0f64.sqrt();
    let mut dirs = vec![
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
        DVec3::Z,
        -DVec3::Z,
    ];
    for x in [-s, s] {
        for y in [-s, s] {
            for z in [-s, s] {
                dirs.push(DVec3::new(x, y, z));
            }
        }
    }
    std::iter::once(c).chain(
        PICKING_SHELLS
            .into_iter()
            .flat_map(move |d| dirs.clone().into_iter().map(move |u| c + u * (d * r))),
    )
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Protected {
    Segment(u32, u32),
    Facet(u32, [u32; 3]),
}

/// The point refinement inserts for a flat cell (no circumcentre: four
/// co-planar, co-circular vertices): the centre of the circle through its
/// largest face, which every sphere through the four vertices contains.
pub(super) fn flat_centre(p: [DVec3; 4]) -> Option<DVec3> {
    let area = |t: [usize; 3]| (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).length();
    let t = FACET_VERTICES
        .into_iter()
        .max_by(|a, b| area(*a).total_cmp(&area(*b)))?;
    triangle_circumsphere(p[t[0]], p[t[1]], p[t[2]])
        .map(|(c, _)| c)
        .filter(|c| c.is_finite())
}

/// Length of the shortest edge of a tetrahedron.
pub(super) fn shortest_edge(p: [DVec3; 4]) -> f64 {
    let mut l = f64::INFINITY;
    for i in 0..4 {
        for j in i + 1..4 {
            l = l.min((p[i] - p[j]).length());
        }
    }
    l
}

/// Centre and radius of the smallest sphere through a triangle whose
/// centre lies in the triangle's plane (its equatorial sphere).
pub(super) fn triangle_circumsphere(a: DVec3, b: DVec3, c: DVec3) -> Option<(DVec3, f64)> {
    let (ab, ac) = (b - a, c - a);
    let n = ab.cross(ac);
    let d = 2.0 * n.length_squared();
    if d.is_nan() || d <= 0.0 {
        return None;
    }
    let off = (n.cross(ab) * ac.length_squared() + ac.cross(n) * ab.length_squared()) / d;
    Some((a + off, off.length()))
}

/// Marks `cell` and its neighbours: a cell whose cavity an insertion of
/// this round may change is left to the next round.
fn mark_with_neighbours(mesh: &Tetrahedralization, cell: usize, touched: &mut [bool]) {
    touched[cell] = true;
    for &n in &mesh.neighbors[cell] {
        if n != NO_NEIGHBOR {
            touched[n as usize] = true;
        }
    }
}
