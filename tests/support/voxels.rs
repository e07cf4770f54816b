//! A partition of a box into `n × n × n` unit voxels, each its own region,
//! built face by face with `Model::add_face` (shared by the gravity tests
//! and the gravity benchmark).

use glam::DVec3;
use terrane::data::FormationId;
use terrane::topology::{Model, RegionId};

/// The voxel model: cells of `size` metres from `origin` (the model's
/// origin, so positions are local), formation `formation(i, j, k)`.
pub fn voxel_model(
    n: usize,
    size: f64,
    origin: DVec3,
    formation: impl Fn(usize, usize, usize) -> FormationId,
) -> Model {
    let mut m = Model::with_origin(origin);
    let idx = |i: usize, j: usize, k: usize| (k * (n + 1) + j) * (n + 1) + i;
    let mut v = Vec::new();
    for k in 0..=n {
        for j in 0..=n {
            for i in 0..=n {
                v.push(m.add_vertex(
                    DVec3::new(i as f64, j as f64, k as f64) * size
                        - DVec3::new(0.0, 0.0, (n as f64 + 0.5) * size),
                ));
            }
        }
    }
    let mut cell = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                cell.push(m.add_region(Some(formation(i, j, k))));
            }
        }
    }
    let region = |i: isize, j: isize, k: isize| {
        let r = 0..n as isize;
        if r.contains(&i) && r.contains(&j) && r.contains(&k) {
            cell[((k as usize) * n + j as usize) * n + i as usize]
        } else {
            RegionId::EXTERIOR
        }
    };
    let at = |q: [usize; 4]| q.map(|x| v[x]);
    for a in 0..=n {
        let s = a as isize;
        for p in 0..n {
            for q in 0..n {
                let (p, q) = (p as isize, q as isize);
                let (pu, qu) = (p as usize, q as usize);
                // x = a: normal +x, the cell at i = a in front.
                let f = [
                    idx(a, pu, qu),
                    idx(a, pu + 1, qu),
                    idx(a, pu + 1, qu + 1),
                    idx(a, pu, qu + 1),
                ];
                m.add_face(&at(f), region(s, p, q), region(s - 1, p, q))
                    .unwrap();
                // y = a: normal +y.
                let f = [
                    idx(pu, a, qu),
                    idx(pu, a, qu + 1),
                    idx(pu + 1, a, qu + 1),
                    idx(pu + 1, a, qu),
                ];
                m.add_face(&at(f), region(p, s, q), region(p, s - 1, q))
                    .unwrap();
                // z = a: normal +z.
                let f = [
                    idx(pu, qu, a),
                    idx(pu + 1, qu, a),
                    idx(pu + 1, qu + 1, a),
                    idx(pu, qu + 1, a),
                ];
                m.add_face(&at(f), region(p, q, s), region(p, q, s - 1))
                    .unwrap();
            }
        }
    }
    m.sort_radial_all().unwrap();
    m
}
