//! The final untangling of the smoothing: faces whose triangles still
//! meet another improperly after the sweeps (exact test) get extra
//! umbrella steps (guarded like the sweeps' moves when asked), then are
//! pulled back toward their start.

use super::constraint;
use super::guard::{self, Targets};
use super::measure::ContactSearch;
use super::mesh::{BoundaryMesh, Role};
use glam::DVec3;
use smallvec::smallvec;

impl BoundaryMesh {
    /// Removes improper contacts of the implied triangles
    /// ([`BoundaryMesh::implied_triangles`], exact test): every movable
    /// vertex of a face whose triangles meet another improperly takes an
    /// umbrella step (half way to the mean of its neighbours, or of its two
    /// line neighbours), clamped into its allowed ball, for up to
    /// `smooth_rounds` rounds; then, if contacts remain, those vertices
    /// are pulled back toward [`BoundaryMesh::start`] by halving their
    /// displacement, for up to `back_rounds` rounds, the last putting them
    /// at their start. Every position stays in its allowed ball and on its
    /// box planes. Returns the rounds made and the contacts left.
    pub fn untangle(
        &mut self,
        smooth_rounds: usize,
        back_rounds: usize,
        guarded: bool,
    ) -> (usize, usize) {
        let mut rounds = 0;
        // The implied triangulation keeps its triangle numbering while
        // vertices move, so after the first full test only the corners and
        // fan points that moved are updated, only the triangles of faces
        // with a moved corner are retested, and contacts between two
        // unmoved triangles carry over.
        let (mut pts, tris, face) = self.implied_triangles();
        // A face's triangles are consecutive (from `first[f]`), and a fan's
        // centroid is the first corner of each of its triangles.
        let mut first = vec![0; self.faces.len() + 1];
        for &f in &face {
            first[f + 1] += 1;
        }
        for f in 0..self.faces.len() {
            first[f + 1] += first[f];
        }
        let fan = |f: usize| (self.faces[f].len() != 3).then(|| tris[first[f]][0] as usize);
        let mut search = ContactSearch::default();
        let mut moved_faces: Vec<usize> = (0..self.faces.len()).collect();
        let mut moved: Vec<usize> = Vec::new();
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let mut back = 0;
        loop {
            for &v in &moved {
                pts[v] = self.pos[v];
            }
            let mut changed = vec![false; self.faces.len()];
            let mut some: Vec<usize> = Vec::new();
            for &f in &moved_faces {
                changed[f] = true;
                if let Some(c) = fan(f) {
                    pts[c] = self.fan_point(f, &[]);
                }
                some.extend(first[f]..first[f + 1]);
            }
            pairs.retain(|&(a, b)| !changed[face[a]] && !changed[face[b]]);
            pairs.extend(search.pairs_of(&pts, &tris, &some));
            pairs.sort_unstable();
            pairs.dedup();
            if pairs.is_empty() || back >= back_rounds {
                return (rounds, pairs.len());
            }
            let umbrella = rounds < smooth_rounds;
            let movable = |v: usize| self.role[v] != Role::Fixed && self.budget[v] > 0.0;
            let mut mark = vec![false; self.pos.len()];
            for &(a, b) in &pairs {
                for t in [a, b] {
                    for &v in &self.faces[face[t]] {
                        mark[v] = movable(v);
                    }
                }
            }
            moved = (0..self.pos.len()).filter(|&v| mark[v]).collect();
            moved_faces = self.faces_around(&moved).into_vec();
            rounds += 1;
            for &v in &moved {
                let p = if umbrella {
                    let mean = match self.role[v] {
                        Role::Line => (self.pos[self.line[v][0]] + self.pos[self.line[v][1]]) / 2.0,
                        _ => {
                            let n = &self.nbrs[v];
                            n.iter().map(|&j| self.pos[j]).sum::<DVec3>() / n.len().max(1) as f64
                        }
                    };
                    // With `guarded`, like a sweep's move: an untangling
                    // step that turned a triangle over or folded the
                    // surface would trade one defect for another.
                    let mut step: Targets =
                        smallvec![(v, constraint::apply(self, v, (self.pos[v] + mean) / 2.0).0)];
                    let orient = self.orientation_guard(&[v]);
                    if guarded {
                        guard::shorten(self, &mut step, &orient, None);
                    }
                    step.first().map_or(self.pos[v], |m| m.1)
                } else if back + 1 >= back_rounds {
                    self.start[v]
                } else {
                    self.start[v] + (self.pos[v] - self.start[v]) * 0.5
                };
                self.pos[v] = p;
            }
            if !umbrella {
                back += 1;
            }
        }
    }
}
