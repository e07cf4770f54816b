//! Recovery of the PLC in the pure mesher's triangulation: missing
//! subsegments split at protected points (concentric shells), facets kept
//! 2-D Delaunay by flips, missing subfacets flipped toward or bisected,
//! until every facet is a union of Delaunay faces.

use super::*;

impl State<'_> {
    /// The split point of subsegment `ab`: concentric shells around an
    /// input endpoint, the midpoint otherwise.
    pub(super) fn segment_split_point(&self, a: u32, b: u32) -> DVec3 {
        let (pa, pb) = (self.pts[a as usize], self.pts[b as usize]);
        let (ia, ib) = (
            self.kind[a as usize] == Kind::Input,
            self.kind[b as usize] == Kind::Input,
        );
        if ia == ib {
            return (pa + pb) * 0.5;
        }
        let (from, to) = if ia { (pa, pb) } else { (pb, pa) };
        let len = (to - from).length();
        let shell = (len * 0.5).log2().round().exp2();
        // The shell must stay well inside the segment.
        let d = if shell > 0.2 * len && shell < 0.8 * len {
            shell
        } else {
            0.5 * len
        };
        if d == 0.5 * len {
            (pa + pb) * 0.5
        } else {
            from + (to - from) * (d / len)
        }
    }

    pub(super) fn split_segment(&mut self, a: u32, b: u32) -> Result<Option<u32>, MeshError> {
        let Some(seg) = self.subsegs.remove(&key2(a, b)) else {
            return Ok(None);
        };
        let p = self.segment_split_point(a, b);
        self.tri.start_walks_at(a, &self.inc);
        let Some(m) = self.try_add_point(p, Kind::Segment)? else {
            // Too short to split: left as it is, like a feature below the
            // refinement floor.
            self.subsegs.insert(key2(a, b), seg);
            return Ok(None);
        };
        self.subsegs.insert(key2(a, m), seg);
        self.subsegs.insert(key2(m, b), seg);
        for fi in self.seg_facets[seg as usize].clone() {
            let f = fi as usize;
            let fm = &self.facets[f];
            let (x, y, i, c) = if let Some((i, c)) = fm.across(a, b) {
                (a, b, i, c)
            } else if let Some((i, c)) = fm.across(b, a) {
                (b, a, i, c)
            } else {
                return Err(MeshError::Internal(format!(
                    "segment {a}-{b} has no triangle in facet {f}"
                )));
            };
            let fm = &mut self.facets[f];
            fm.remove(i);
            fm.add([x, m, c]);
            fm.add([m, y, c]);
            self.legalize(f, &[(c, x), (y, c)]);
        }
        Ok(Some(m))
    }

    /// Bisect the non-segment edge `ab` of facet `f`.
    pub(super) fn split_facet_edge(
        &mut self,
        f: usize,
        a: u32,
        b: u32,
    ) -> Result<Option<u32>, MeshError> {
        let fm = &self.facets[f];
        let (Some((i, c)), Some((j, d))) = (fm.across(a, b), fm.across(b, a)) else {
            return Ok(None);
        };
        let p = (self.pts[a as usize] + self.pts[b as usize]) * 0.5;
        self.tri.start_walks_at(a, &self.inc);
        let Some(m) = self.try_add_point(p, Kind::Facet)? else {
            return Ok(None);
        };
        let fm = &mut self.facets[f];
        fm.remove(i);
        fm.remove(j);
        fm.add([a, m, c]);
        fm.add([m, b, c]);
        fm.add([b, m, d]);
        fm.add([m, a, d]);
        self.legalize(f, &[(c, a), (b, c), (d, b), (a, d)]);
        Ok(Some(m))
    }

    pub(super) fn legalize(&mut self, f: usize, edges: &[(u32, u32)]) {
        let mut stack = edges.to_vec();
        let mut budget = 64 * (self.facets[f].tris.len() + 16);
        while let Some((a, b)) = stack.pop() {
            budget -= 1;
            if budget == 0 {
                break;
            }
            if let Some(new) = self.flip_if_illegal(f, a, b) {
                stack.extend(new);
            }
        }
    }

    /// Split `t`'s longest edge (a segment split when it is a segment).
    pub(super) fn split_longest(&mut self, f: usize, t: [u32; 3]) -> Result<(), MeshError> {
        let (a, b) = self.longest_edge(t);
        if self.subsegs.contains_key(&key2(a, b)) {
            self.split_segment(a, b)?;
        } else {
            self.split_facet_edge(f, a, b)?;
        }
        Ok(())
    }

    /// The longest edge of triangle `t` (the first of equal ones).
    pub(super) fn longest_edge(&self, t: [u32; 3]) -> (u32, u32) {
        let len = |a: u32, b: u32| (self.pts[a as usize] - self.pts[b as usize]).length_squared();
        let (mut a, mut b) = (t[0], t[1]);
        for k in 1..3 {
            let (x, y) = (t[k], t[(k + 1) % 3]);
            if len(x, y) > len(a, b) {
                (a, b) = (x, y);
            }
        }
        (a, b)
    }

    /// Distance from the point splitting `what` would insert to the
    /// nearer end of the edge it splits: the length of the shortest edge
    /// that split creates along the piece (its insertion radius when the
    /// piece's protecting ball is empty, and an upper bound of it
    /// otherwise).
    pub(super) fn split_radius(&self, what: Protected) -> f64 {
        let (a, b) = match what {
            Protected::Segment(a, b) => (a, b),
            Protected::Facet(_, t) => self.longest_edge(t),
        };
        let (pa, pb) = (self.pts[a as usize], self.pts[b as usize]);
        if self.subsegs.contains_key(&key2(a, b)) {
            let p = self.segment_split_point(a, b);
            (p - pa).length().min((p - pb).length())
        } else {
            (pb - pa).length() * 0.5
        }
    }

    pub(super) fn is_live(&self, f: usize, t: [u32; 3]) -> bool {
        self.facets[f]
            .across(t[0], t[1])
            .is_some_and(|(_, c)| c == t[2])
    }

    /// Steps 2–4 of the module docs; returns the final snapshot.
    pub(super) fn recover(&mut self, max_rounds: usize) -> Result<Snapshot, MeshError> {
        for _ in 0..max_rounds {
            let mut missing = self.missing_subsegments();
            if !missing.is_empty() {
                missing.sort_unstable();
                for (a, b) in missing {
                    self.split_segment(a, b)?;
                }
                continue;
            }
            // Every facet's missing subfacets are listed before any is
            // split, as the round's snapshot used to list them; a listed
            // piece that an earlier split of the round removed is skipped
            // (`is_live`).
            let (tri, inc) = (&self.tri, &mut self.inc);
            let lost: Vec<Vec<[u32; 3]>> = self
                .facets
                .iter()
                .map(|fm| fm.live().filter(|&t| !tri.has_face(t, inc)).collect())
                .collect();
            let mut changed = false;
            for (f, lost) in lost.into_iter().enumerate() {
                for t in lost {
                    if !self.is_live(f, t) {
                        continue;
                    }
                    changed = true;
                    if self.flip_towards(f, t) {
                        continue;
                    }
                    self.split_longest(f, t)?;
                }
            }
            if !changed {
                return Ok(Snapshot::of(&self.tri));
            }
        }
        let segments = self.missing_subsegments().len();
        let (tri, inc) = (&self.tri, &mut self.inc);
        let facets = self
            .facets
            .iter()
            .map(|fm| fm.live().filter(|&t| !tri.has_face(t, inc)).count())
            .sum();
        Err(MeshError::RecoveryFailed {
            rounds: max_rounds,
            segments,
            facets,
        })
    }

    /// The subsegments that are not edges of the tetrahedralisation.
    pub(super) fn missing_subsegments(&mut self) -> Vec<(u32, u32)> {
        let (tri, inc) = (&self.tri, &mut self.inc);
        self.subsegs
            .keys()
            .filter(|&&(a, b)| !tri.has_edge(a, b, inc))
            .copied()
            .collect()
    }

    /// Flip an edge of the missing subfacet `t` when the tetrahedralisation
    /// holds the other diagonal of its quadrilateral (co-circular ties).
    pub(super) fn flip_towards(&mut self, f: usize, t: [u32; 3]) -> bool {
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            if self.subsegs.contains_key(&key2(a, b)) {
                continue;
            }
            let Some((_, d)) = self.facets[f].across(b, a) else {
                continue;
            };
            let (tri, inc) = (&self.tri, &mut self.inc);
            if tri.has_edge(c, d, inc)
                && tri.has_face([c, a, d], inc)
                && tri.has_face([d, b, c], inc)
                && self.flip(f, a, b)
            {
                return true;
            }
        }
        false
    }

    pub(super) fn subfacet_set(&self) -> HashSet<[u32; 3]> {
        self.facets
            .iter()
            .flat_map(|fm| fm.live().map(key3))
            .collect()
    }
}
