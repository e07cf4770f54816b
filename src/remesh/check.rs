//! What a remeshing is judged by: the distance of the new boundary to the
//! input one, the sites left inside their formation (exact ray parity),
//! self-intersections (exact), region volumes.

use super::extract::PatchKey;
use super::reference::Reference;
use crate::data::FormationId;
use crate::smooth::measure::{inside, self_intersection_pairs, tree};
use crate::topology::{Model, RegionId};
use glam::DVec3;
use rayon::prelude::*;

/// A point of the new boundary farther from its input patch than allowed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deviation {
    /// The sample (local frame).
    pub at: DVec3,
    /// Its distance to the input patch.
    pub distance: f64,
}

/// The one-sided Hausdorff distance from triangles `tris` (patch
/// `tri_patch`) to their input patches, sampled at the vertices, edge
/// midpoints and centroids of the triangles; with the samples farther
/// than `tolerance`.
pub fn deviation(
    r: &Reference,
    pos: &[DVec3],
    tris: &[[u32; 3]],
    tri_patch: &[u32],
    tolerance: f64,
) -> (f64, Vec<Deviation>) {
    let per: Vec<(f64, Vec<Deviation>)> = tris
        .par_iter()
        .zip(tri_patch)
        .map(|(t, &p)| {
            let [a, b, c] = t.map(|v| pos[v as usize]);
            let samples = [
                a,
                b,
                c,
                0.5 * (a + b),
                0.5 * (b + c),
                0.5 * (c + a),
                (a + b + c) / 3.0,
            ];
            let mut worst = 0.0f64;
            let mut far = Vec::new();
            for x in samples {
                let d = r.patch_distance(p, x);
                worst = worst.max(d);
                if d > tolerance {
                    far.push(Deviation { at: x, distance: d });
                }
            }
            (worst, far)
        })
        .collect();
    let max = per.iter().map(|x| x.0).fold(0.0, f64::max);
    (max, per.into_iter().flat_map(|x| x.1).collect())
}

/// For each site `(position in the model's local frame, formation)`,
/// whether it is strictly inside a region of its formation of `model`,
/// whose faces are the triangles `tris` (positions `pos`, patch
/// `tri_patch` into `patches`): exact ray parity over the outward
/// triangles of the regions of that formation. A site of formation `air`
/// (the exterior region's inside the box) is inside it when it is inside
/// the box and in no region. Sites of other formations no region has are
/// `None`.
pub fn sites_inside(
    model: &Model,
    (pos, tris): (&[DVec3], &[[u32; 3]]),
    tri_patch: &[u32],
    patches: &[PatchKey],
    sites: &[(DVec3, FormationId)],
    air: Option<FormationId>,
) -> Vec<Option<bool>> {
    // Outward triangles of every region: the back region takes a face as
    // given, the front one reversed; dangling faces have the region on
    // both sides and cancel.
    let mut out = Vec::with_capacity(2 * tris.len());
    let mut labels = Vec::with_capacity(2 * tris.len());
    for (t, &p) in tris.iter().zip(tri_patch) {
        let k = patches[p as usize];
        if k.front == k.back {
            continue;
        }
        if k.back != RegionId::EXTERIOR {
            out.push(*t);
            labels.push(model.formation(k.back));
        }
        if k.front != RegionId::EXTERIOR {
            out.push([t[0], t[2], t[1]]);
            labels.push(model.formation(k.front));
        }
    }
    let rt = tree(pos, &out);
    let bounds = out.iter().flatten().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), &v| (lo.min(pos[v as usize]), hi.max(pos[v as usize])),
    );
    let known: std::collections::HashSet<FormationId> = model
        .topology()
        .regions()
        .filter(|&g| g != RegionId::EXTERIOR)
        .filter_map(|g| model.formation(g))
        .collect();
    let any = vec![true; out.len()];
    sites
        .par_iter()
        .enumerate()
        .map(|(i, &(s, f))| {
            let seed = i as u64 + 1;
            if known.contains(&f) {
                Some(inside(s, Some(f), pos, &out, &labels, &rt, bounds, seed))
            } else if Some(f) == air {
                let in_box = s.cmpgt(bounds.0).all() && s.cmplt(bounds.1).all();
                Some(in_box && !inside(s, true, pos, &out, &any, &rt, bounds, seed))
            } else {
                None
            }
        })
        .collect()
}

/// Centroids of the triangles of `tris` that meet another one improperly
/// (exact).
pub fn intersections(pos: &[DVec3], tris: &[[u32; 3]]) -> Vec<DVec3> {
    let pairs = self_intersection_pairs(pos, tris);
    let mut out = Vec::with_capacity(2 * pairs.len());
    for (i, j) in pairs {
        for k in [i, j] {
            let [a, b, c] = tris[k].map(|v| pos[v as usize]);
            out.push((a + b + c) / 3.0);
        }
    }
    out
}
