//! The guard of every smoothing move: a move (of one vertex, or of a
//! cluster) is halved toward the current positions, up to four times,
//! and else not made, while it would turn a positive triangle of the
//! final triangulation over about its raw face normal
//! (`BoundaryMesh::signs_after`) or fold the surface (`FoldGuard`: a
//! hinge of the final triangulation closed under
//! [`FOLD_ANGLE`] unless the touched hinges
//! already had a sharper one). The current position passes both tests
//! and lies in the allowed ball, so every halved move stays inside it.
//!
//! Why the fold test: neighbouring raw faces of a Voronoi staircase have
//! normals up to 90° apart, so two triangles can each stay positive
//! about their own face's normal while the surface folds at the edge
//! between them (see [`super::hinge`]).

use super::hinge::{hinge_cos, FOLD_ANGLE};
use super::mesh::{BoundaryMesh, FanSigns, OrientationGuard};
use glam::DVec3;
use smallvec::SmallVec;

/// A move's targets `(vertex, position)`: inline for a lone vertex.
pub type Targets = SmallVec<[(usize, DVec3); 2]>;

/// Halvings of a move before it is given up.
const HALVINGS: usize = 4;

/// Hinge cosines of the triangles a move touches, inline for one vertex.
type Cosines = SmallVec<[f64; 64]>;

impl BoundaryMesh {
    /// The apex across its edge `ab` of the triangle of face `g` on it in
    /// the final triangulation (its third corner, or its fan point: from
    /// `fans` when given), with the vertices of `moved` at their new
    /// positions.
    fn apex_on(
        &self,
        g: usize,
        [a, b]: [usize; 2],
        moved: &[(usize, DVec3)],
        fans: Option<&[DVec3]>,
    ) -> DVec3 {
        let vs = &self.faces[g];
        if vs.len() == 3 {
            let third = vs.iter().copied().find(|&x| x != a && x != b);
            return self.at(third.unwrap_or(vs[0]), moved);
        }
        match fans {
            Some(fans) => fans[g],
            None => self.fan_point(g, moved),
        }
    }

    /// The cosines (see [`hinge_cos`]) of every hinge of the final
    /// triangulation with a triangle of one of `faces` (sorted, every face
    /// of the vertices of `moved`), those vertices at their new positions:
    /// inside each fan, and across each face edge with every other face on
    /// it, in an order that depends only on `faces`. `fans` holds the
    /// current fan point of every face, if known.
    pub(crate) fn hinge_cosines(
        &self,
        faces: &[usize],
        moved: &[(usize, DVec3)],
        fans: Option<&[DVec3]>,
        out: &mut Cosines,
    ) {
        out.clear();
        for &f in faces {
            let vs = &self.faces[f];
            let n = vs.len();
            let p: SmallVec<[DVec3; 16]> = vs.iter().map(|&i| self.at(i, moved)).collect();
            let fan = (n > 3).then(|| match fans {
                Some(fans) if moved.is_empty() => fans[f],
                _ => self.fan_point_at(f, &p),
            });
            if let Some(c) = fan {
                for k in 0..n {
                    out.push(hinge_cos(c, p[k], p[(k + n - 1) % n], p[(k + 1) % n]));
                }
            }
            for k in 0..n {
                let (a, b) = (vs[k], vs[(k + 1) % n]);
                let apex = fan.unwrap_or(p[(k + 2) % n]);
                for &g in self.faces_across(f, k) {
                    let g = g as usize;
                    // A hinge between two of `faces` is counted once, from
                    // the smaller; their fan points move.
                    let touched = faces.binary_search(&g).is_ok();
                    if touched && g < f {
                        continue;
                    }
                    let cached = if touched && !moved.is_empty() {
                        None
                    } else {
                        fans
                    };
                    let q = self.apex_on(g, [a, b], moved, cached);
                    out.push(hinge_cos(p[k], p[(k + 1) % n], apex, q));
                }
            }
        }
    }
}

/// The fold test of one move: its hinges (see
/// [`BoundaryMesh::hinge_cosines`]) before, evaluated once and only when
/// a try leaves one under [`FOLD_ANGLE`].
pub(crate) struct FoldGuard {
    faces: SmallVec<[usize; 4]>,
    before: Option<Cosines>,
    after: Cosines,
}

impl FoldGuard {
    /// The guard of a move of the vertices whose faces are `faces`
    /// (sorted).
    pub(crate) fn new(faces: SmallVec<[usize; 4]>) -> FoldGuard {
        FoldGuard {
            faces,
            before: None,
            after: Cosines::new(),
        }
    }

    /// Whether `moved` leaves every hinge it touches at or above
    /// [`FOLD_ANGLE`], or its sharpest one no sharper than the sharpest
    /// one now (a fold may open while another hinge closes less far).
    /// `fans`: the current fan points, if known.
    pub(crate) fn allows(
        &mut self,
        bm: &BoundaryMesh,
        moved: &[(usize, DVec3)],
        fans: Option<&[DVec3]>,
    ) -> bool {
        let bound = FOLD_ANGLE.cos();
        bm.hinge_cosines(&self.faces, moved, fans, &mut self.after);
        if self.after.iter().all(|&c| c <= bound) {
            return true;
        }
        let faces = &self.faces;
        let before = self.before.get_or_insert_with(|| {
            let mut b = Cosines::new();
            bm.hinge_cosines(faces, &[], fans, &mut b);
            b
        });
        let sharpest = |c: &Cosines| c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        sharpest(&self.after) <= sharpest(before)
    }
}

/// Halves `moves` toward the current positions until it passes the
/// orientation guard `orient` (of at least the moved vertices, made at
/// the current positions) and, if on ([`BoundaryMesh::fold_guard`]), the
/// fold guard, at most [`HALVINGS`] times
/// (`fans`: the current fan point of every face, if known).
/// Returns the fan signs of `orient`'s faces after the move and the
/// number of halvings; `None` (and `moves` cleared) when no try passed.
pub(crate) fn shorten(
    bm: &BoundaryMesh,
    moves: &mut Targets,
    orient: &OrientationGuard,
    fans: Option<&[DVec3]>,
) -> (Option<FanSigns>, usize) {
    let vertices: SmallVec<[usize; 2]> = moves.iter().map(|m| m.0).collect();
    let mut fold = FoldGuard::new(bm.faces_around(&vertices));
    let mut test = |moves: &Targets| {
        bm.signs_after(orient, moves)
            .filter(|_| !bm.fold_guard || fold.allows(bm, moves, fans))
    };
    let mut after = test(moves);
    let mut tries = 0;
    while after.is_none() && tries < HALVINGS {
        for m in moves.iter_mut() {
            m.1 = bm.pos[m.0] + (m.1 - bm.pos[m.0]) * 0.5;
        }
        after = test(moves);
        tries += 1;
    }
    if after.is_none() {
        moves.clear();
    }
    (after, tries)
}
