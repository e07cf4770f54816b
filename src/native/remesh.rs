//! Isotropic remeshing of a surface patch with CGAL's
//! `Polygon_mesh_processing::isotropic_remeshing`, through a `cxx` bridge
//! to `cpp/cgal_remesh.cc`.
//!
//! Each round splits the edges longer than 4/3 of the target length,
//! collapses those shorter than 4/5 of it, flips edges towards valence 6,
//! relaxes the vertices tangentially and projects them back onto the input
//! surface (Botsch and Kobbelt's scheme, as CGAL implements it). What is
//! kept:
//!
//! * the border: every border edge is constrained and protected (neither
//!   split nor collapsed) and every border vertex is held in place, so the
//!   remeshed patch has exactly the input's boundary polygons and still
//!   fits its neighbours;
//! * the `fixed` vertices: never moved or removed (CGAL 5.5's own
//!   relaxation step moves such vertices, so the C++ side runs CGAL's
//!   `tangential_relaxation` with the constraints itself; see the comment
//!   at the top of `cpp/cgal_remesh.cc`);
//! * the orientation: every output triangle is oriented like the input
//!   triangles it replaces;
//! * the geometry: every other vertex lies on the input triangles.
//!
//! Each connected component is remeshed, and projected, on its own. The
//! coordinates reach CGAL in a [`LocalFrame`] centred on the data, so that
//! UTM-size values keep their digits; kept input vertices come back with
//! their exact input coordinates.
//!
//! ```
//! use terrane::native::remesh::remesh_patch;
//! // A flat 4 x 4 grid of the unit square (32 triangles), remeshed to
//! // edges of about 0.4: the 16 border vertices stay where they were.
//! let n = 4u32;
//! let mut xyz = Vec::new();
//! for j in 0..=n { for i in 0..=n { xyz.extend([i as f64 / 4.0, j as f64 / 4.0, 0.0]); } }
//! let mut tris = Vec::new();
//! for j in 0..n { for i in 0..n {
//!     let v = j * (n + 1) + i;
//!     tris.extend([v, v + 1, v + n + 2, v, v + n + 2, v + n + 1]);
//! }}
//! let out = remesh_patch(&xyz, &tris, &[], 0.4, 3).unwrap();
//! assert!(out.input.iter().flatten().count() >= 16);
//! assert!(out.xyz.chunks(3).all(|p| p[2].abs() < 1e-12));
//! ```

use super::{points_from_xyz, NativeError};
use crate::geom::LocalFrame;
use glam::DVec3;
use std::collections::HashMap;

#[cxx::bridge(namespace = "terrane::cgal_remesh")]
mod ffi {
    /// The remeshed surface: 3 coordinates per vertex, 3 vertex indices per
    /// triangle, and per vertex the input index of a kept input vertex or
    /// -1 for a new (or moved) one.
    struct Remeshed {
        xyz: Vec<f64>,
        triangles: Vec<u32>,
        input: Vec<i64>,
    }

    unsafe extern "C++" {
        include!("terrane/cpp/cgal_remesh.h");

        fn remesh_patch(
            xyz: &[f64],
            triangles: &[u32],
            fixed: &[u32],
            target: f64,
            iterations: u32,
        ) -> Result<Remeshed>;
    }
}

/// A remeshed surface patch, in the flat layout of the input.
#[derive(Clone, Debug, PartialEq)]
pub struct RemeshedPatch {
    /// x, y, z per output vertex.
    pub xyz: Vec<f64>,
    /// Three indices into the output vertices per triangle, oriented like
    /// the input.
    pub triangles: Vec<u32>,
    /// For each output vertex, `Some(input index)` if it is an input vertex
    /// kept in place (with its exact input coordinates), else `None`. Every
    /// border vertex and every fixed vertex is in this list. The kept
    /// vertices come first, in input order, then the new ones.
    pub input: Vec<Option<u32>>,
}

/// Remesh one surface patch — a triangle mesh that is an orientable
/// 2-manifold, with boundary or closed: `xyz` holds x, y, z per vertex and
/// `triangles` three vertex indices per face — with CGAL's isotropic
/// remeshing to edges of about `target`, in `iterations` rounds (see the
/// [module docs](self)).
///
/// Border edges and border vertices are kept exactly, and so is every
/// vertex listed in `fixed` (indices into the input vertices, each used by
/// some triangle); all other vertices end on the input surface. Input
/// vertices used by no triangle are dropped. `iterations = 0` returns the
/// used input vertices and the triangles unchanged.
///
/// # Errors
///
/// * [`NativeError::InvalidInput`]: a length not a multiple of 3, a
///   non-finite coordinate, a vertex index out of range or repeated within a
///   triangle, a fixed vertex out of range or used by no triangle, a
///   `target` that is not finite and positive, a border edge longer than
///   4/3 of `target` (CGAL cannot keep such an edge; split the border or
///   raise the target), or a `target` so small that the result could not be
///   indexed with `u32`;
/// * [`NativeError::Cxx`]: the triangles do not form an oriented 2-manifold
///   (an edge shared by three triangles, two triangles that share an edge
///   in the same direction, triangles meeting at a vertex only), or CGAL
///   failed. The message names the triangle or vertex.
pub fn remesh_patch(
    xyz: &[f64],
    triangles: &[u32],
    fixed: &[u32],
    target: f64,
    iterations: u32,
) -> Result<RemeshedPatch, NativeError> {
    let points = points_from_xyz(xyz)?;
    super::check_points(&points)?;
    if !(target.is_finite() && target > 0.0) {
        return Err(NativeError::InvalidInput(format!(
            "the target edge length must be finite and positive, got {target}"
        )));
    }
    let faces = super::check_triangles(points.len(), triangles)?;
    check_fixed(points.len(), &faces, fixed)?;
    if faces.is_empty() {
        return Ok(RemeshedPatch {
            xyz: Vec::new(),
            triangles: Vec::new(),
            input: Vec::new(),
        });
    }
    let frame = LocalFrame::around(&points);
    let local: Vec<DVec3> = points.iter().map(|&p| frame.to_local(p)).collect();
    check_size(&local, &faces, target)?;
    check_border(&local, &faces, target)?;
    let flat: Vec<f64> = local.iter().flat_map(|p| p.to_array()).collect();
    let out = ffi::remesh_patch(&flat, triangles, fixed, target, iterations)?;
    let input: Vec<Option<u32>> = out.input.iter().map(|&i| u32::try_from(i).ok()).collect();
    let xyz = out
        .xyz
        .chunks_exact(3)
        .zip(&input)
        .flat_map(|(c, k)| match k {
            Some(k) => points[*k as usize].to_array(),
            None => frame.to_world(DVec3::new(c[0], c[1], c[2])).to_array(),
        })
        .collect();
    Ok(RemeshedPatch {
        xyz,
        triangles: out.triangles,
        input,
    })
}

/// Every fixed vertex exists and is a corner of some triangle (a vertex of
/// no triangle would not be in the output).
fn check_fixed(n: usize, faces: &[[u32; 3]], fixed: &[u32]) -> Result<(), NativeError> {
    let mut used = vec![false; n];
    for f in faces {
        for &v in f {
            used[v as usize] = true;
        }
    }
    for &v in fixed {
        if v as usize >= n {
            return Err(NativeError::InvalidInput(format!(
                "fixed vertex {v} is out of range: there are only {n} vertices"
            )));
        }
        if !used[v as usize] {
            return Err(NativeError::InvalidInput(format!(
                "fixed vertex {v} is used by no triangle, so it cannot be kept in the \
                 remeshed surface"
            )));
        }
    }
    Ok(())
}

/// Every border edge (used by one triangle) is at most 4/3 of the target
/// long: CGAL's precondition for protected constraints, decided as CGAL
/// decides it (squared length of the local coordinates against the square
/// of `4 / 3 * target`).
fn check_border(local: &[DVec3], faces: &[[u32; 3]], target: f64) -> Result<(), NativeError> {
    let mut uses: HashMap<(u32, u32), u32> = HashMap::with_capacity(faces.len() * 3 / 2 + 3);
    for f in faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let high = 4. / 3. * target;
    let mut longest: Option<((u32, u32), f64)> = None;
    for (&(a, b), &count) in &uses {
        if count != 1 {
            continue;
        }
        let d = local[a as usize] - local[b as usize];
        let sq = d.x * d.x + d.y * d.y + d.z * d.z;
        if high * high < sq && longest.is_none_or(|(_, l)| sq > l) {
            longest = Some(((a, b), sq));
        }
    }
    match longest {
        None => Ok(()),
        Some(((a, b), sq)) => Err(NativeError::InvalidInput(format!(
            "the border edge {a}-{b} is {:.6e} long, more than 4/3 of the target edge length \
             {target:e}: CGAL cannot keep a border edge that long; use a target of at least \
             {:.6e} or split the border edges first",
            sq.sqrt(),
            0.75 * sq.sqrt()
        ))),
    }
}

/// The remeshed surface fits `u32` indices: about one triangle of area
/// `sqrt(3) / 4 * target²` per input area, and half as many vertices.
fn check_size(local: &[DVec3], faces: &[[u32; 3]], target: f64) -> Result<(), NativeError> {
    let area: f64 = faces
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|v| local[v as usize]);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum();
    let estimate = area / (3f64.sqrt() / 4.0 * target * target);
    if estimate > f64::from(u32::MAX) {
        return Err(NativeError::InvalidInput(format!(
            "a target edge length of {target:e} would make about {estimate:.3e} triangles of \
             the surface's area {area:.6e}, more than u32 indices can hold; raise the target"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::point_triangle_distance;
    use std::collections::HashSet;

    /// An n x n grid of the square [0, size]² at height `z`, shifted by
    /// `origin`, two counter-clockwise triangles per cell.
    fn grid(n: u32, size: f64, origin: DVec3) -> (Vec<f64>, Vec<u32>) {
        let mut xyz = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let p = origin
                    + DVec3::new(
                        size * f64::from(i) / f64::from(n),
                        size * f64::from(j) / f64::from(n),
                        0.0,
                    );
                xyz.extend(p.to_array());
            }
        }
        let mut tris = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let v = j * (n + 1) + i;
                tris.extend([v, v + 1, v + n + 2, v, v + n + 2, v + n + 1]);
            }
        }
        (xyz, tris)
    }

    fn point(xyz: &[f64], v: u32) -> DVec3 {
        let k = 3 * v as usize;
        DVec3::new(xyz[k], xyz[k + 1], xyz[k + 2])
    }

    fn corners(out: &RemeshedPatch, t: &[u32]) -> [DVec3; 3] {
        [
            point(&out.xyz, t[0]),
            point(&out.xyz, t[1]),
            point(&out.xyz, t[2]),
        ]
    }

    /// The input vertices on a border edge (used by one triangle).
    fn border_vertices(tris: &[u32]) -> HashSet<u32> {
        let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
        for t in tris.chunks_exact(3) {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *uses.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        uses.into_iter()
            .filter(|&(_, c)| c == 1)
            .flat_map(|((a, b), _)| [a, b])
            .collect()
    }

    /// The output is a valid index structure and every kept input vertex is
    /// where it was, exactly.
    fn check_structure(xyz: &[f64], out: &RemeshedPatch) {
        let n = out.xyz.len() / 3;
        assert_eq!(out.xyz.len(), 3 * n);
        assert_eq!(out.input.len(), n);
        assert_eq!(out.triangles.len() % 3, 0);
        assert!(out.triangles.iter().all(|&v| (v as usize) < n));
        for (k, i) in out.input.iter().enumerate() {
            if let Some(i) = *i {
                assert_eq!(point(&out.xyz, k as u32), point(xyz, i), "kept vertex {i}");
            }
        }
        let kept: Vec<u32> = out.input.iter().flatten().copied().collect();
        let mut sorted = kept.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(kept, sorted, "kept vertices come in input order, once each");
        assert!(out.input.iter().skip(kept.len()).all(Option::is_none));
    }

    fn mean_edge_length(out: &RemeshedPatch) -> f64 {
        let mut edges = HashSet::new();
        for t in out.triangles.chunks_exact(3) {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                edges.insert((a.min(b), a.max(b)));
            }
        }
        let total: f64 = edges
            .iter()
            .map(|&(a, b)| point(&out.xyz, a).distance(point(&out.xyz, b)))
            .sum();
        total / edges.len() as f64
    }

    #[test]
    fn a_flat_square_keeps_its_border_and_fixed_vertices() {
        let (xyz, tris) = grid(10, 1.0, DVec3::ZERO);
        assert_eq!(tris.len() / 3, 200);
        // Two interior vertices fixed: (3, 7) and (6, 2) of the grid.
        let fixed = [7 * 11 + 3, 2 * 11 + 6];
        let out = remesh_patch(&xyz, &tris, &fixed, 0.25, 5).unwrap();
        check_structure(&xyz, &out);
        assert!(out.xyz.chunks(3).all(|p| p[2].abs() <= 1e-12));
        let kept: HashSet<u32> = out.input.iter().flatten().copied().collect();
        let border = border_vertices(&tris);
        assert_eq!(border.len(), 40);
        assert!(border.is_subset(&kept), "border vertices missing");
        assert!(
            fixed.iter().all(|v| kept.contains(v)),
            "fixed vertices missing"
        );
        let mut area = 0.0;
        for t in out.triangles.chunks_exact(3) {
            let [a, b, c] = corners(&out, t);
            let n = (b - a).cross(c - a);
            assert!(n.z > 0.0, "triangle {t:?} is not oriented +z");
            area += 0.5 * n.z;
        }
        assert!((area - 1.0).abs() < 1e-9, "area {area}");
        let mean = mean_edge_length(&out);
        assert!((0.15..=0.35).contains(&mean), "mean edge length {mean}");
        // Fewer, longer edges than the input's 0.1 grid.
        assert!(
            out.triangles.len() < tris.len() / 2,
            "{} triangles",
            out.triangles.len() / 3
        );
    }

    #[test]
    fn utm_coordinates_keep_their_digits() {
        let origin = DVec3::new(548_123.25, 7_820_456.5, 1_234.0);
        let (xyz, tris) = grid(10, 100.0, origin);
        let out = remesh_patch(&xyz, &tris, &[60], 25.0, 3).unwrap();
        check_structure(&xyz, &out);
        let kept: HashSet<u32> = out.input.iter().flatten().copied().collect();
        assert!(border_vertices(&tris).is_subset(&kept));
        assert!(kept.contains(&60));
        assert!(out.xyz.chunks(3).all(|p| (p[2] - 1_234.0).abs() <= 1e-9));
        let area: f64 = out
            .triangles
            .chunks_exact(3)
            .map(|t| {
                let [a, b, c] = corners(&out, t);
                0.5 * (b - a).cross(c - a).z
            })
            .sum();
        assert!((area - 10_000.0).abs() < 1e-6, "area {area}");
    }

    /// A cap of the unit sphere (polar angle up to 60°) triangulated from a
    /// polar grid: the pole, then `rings` rings of `around` vertices, faces
    /// oriented outwards.
    fn sphere_cap(rings: u32, around: u32) -> (Vec<f64>, Vec<u32>) {
        let mut xyz = vec![0.0, 0.0, 1.0];
        let theta_max = std::f64::consts::FRAC_PI_3;
        for r in 1..=rings {
            let theta = theta_max * f64::from(r) / f64::from(rings);
            for j in 0..around {
                let phi = std::f64::consts::TAU * f64::from(j) / f64::from(around);
                xyz.extend([
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                ]);
            }
        }
        let ring = |r: u32, j: u32| 1 + (r - 1) * around + j % around;
        let mut tris = Vec::new();
        for j in 0..around {
            tris.extend([0, ring(1, j), ring(1, j + 1)]);
        }
        for r in 1..rings {
            for j in 0..around {
                let (a, b) = (ring(r, j), ring(r, j + 1));
                let (c, d) = (ring(r + 1, j), ring(r + 1, j + 1));
                tris.extend([a, c, d, a, d, b]);
            }
        }
        (xyz, tris)
    }

    #[test]
    fn a_sphere_cap_stays_on_its_input_and_keeps_its_rim() {
        let (rings, around) = (8, 32);
        let (xyz, tris) = sphere_cap(rings, around);
        // The rim's edges are 2 sin(π/32) sin(60°) ≈ 0.17 long.
        let out = remesh_patch(&xyz, &tris, &[], 0.15, 5).unwrap();
        check_structure(&xyz, &out);
        let kept: HashSet<u32> = out.input.iter().flatten().copied().collect();
        let rim: HashSet<u32> = (0..around).map(|j| 1 + (rings - 1) * around + j).collect();
        assert_eq!(border_vertices(&tris), rim);
        assert!(rim.is_subset(&kept), "rim vertices missing");
        // The input triangles lie inside the sphere by at most their
        // sagitta 1 - sqrt(1 - r²) (r: circumradius); the output vertices,
        // on those triangles, too.
        let inputs: Vec<[DVec3; 3]> = tris
            .chunks_exact(3)
            .map(|t| [point(&xyz, t[0]), point(&xyz, t[1]), point(&xyz, t[2])])
            .collect();
        let sagitta = inputs
            .iter()
            .map(|&[a, b, c]| {
                let (ab, ac) = (b - a, c - a);
                let r =
                    ab.length() * ac.length() * (b - c).length() / (2.0 * ab.cross(ac).length());
                1.0 - (1.0 - r * r).sqrt()
            })
            .fold(0.0, f64::max);
        for p in out.xyz.chunks_exact(3) {
            let p = DVec3::from_slice(p);
            let on_input = inputs
                .iter()
                .map(|&[a, b, c]| point_triangle_distance(p, a, b, c))
                .fold(f64::INFINITY, f64::min);
            assert!(on_input < 1e-9, "{p} is {on_input} off the input surface");
            let depth = 1.0 - p.length();
            assert!(
                (-1e-12..=sagitta + 1e-12).contains(&depth),
                "{p}: depth {depth}"
            );
        }
        for t in out.triangles.chunks_exact(3) {
            let [a, b, c] = corners(&out, t);
            assert!(
                (b - a).cross(c - a).dot(a + b + c) > 0.0,
                "{t:?} faces inwards"
            );
        }
        let mean = mean_edge_length(&out);
        assert!((0.1..=0.2).contains(&mean), "mean edge length {mean}");
    }

    #[test]
    fn components_are_remeshed_each_on_its_own() {
        // Two parallel squares 0.05 apart, one above the other.
        let (mut xyz, mut tris) = grid(10, 1.0, DVec3::ZERO);
        let (upper, upper_tris) = grid(10, 1.0, DVec3::new(0.0, 0.0, 0.05));
        let offset = (xyz.len() / 3) as u32;
        xyz.extend(upper);
        tris.extend(upper_tris.iter().map(|v| v + offset));
        let out = remesh_patch(&xyz, &tris, &[], 0.25, 5).unwrap();
        check_structure(&xyz, &out);
        assert!(out
            .xyz
            .chunks(3)
            .all(|p| p[2].abs() <= 1e-12 || (p[2] - 0.05).abs() <= 1e-12));
        for t in out.triangles.chunks_exact(3) {
            let [a, b, c] = corners(&out, t);
            assert_eq!(a.z, b.z, "{t:?} joins the two squares");
            assert_eq!(a.z, c.z, "{t:?} joins the two squares");
            assert!((b - a).cross(c - a).z > 0.0);
        }
    }

    #[test]
    fn no_iterations_returns_the_input() {
        let (xyz, tris) = grid(3, 1.0, DVec3::ZERO);
        let out = remesh_patch(&xyz, &tris, &[], 0.5, 0).unwrap();
        assert_eq!(out.xyz, xyz);
        assert_eq!(out.triangles, tris);
        assert_eq!(out.input, (0..16).map(Some).collect::<Vec<_>>());
        let empty = remesh_patch(&xyz, &[], &[], 0.5, 3).unwrap();
        assert!(empty.xyz.is_empty() && empty.triangles.is_empty() && empty.input.is_empty());
    }

    fn invalid(r: Result<RemeshedPatch, NativeError>) -> String {
        match r {
            Err(NativeError::InvalidInput(m)) => m,
            other => panic!("expected InvalidInput, got {other:?}"),
        }
    }

    #[test]
    fn invalid_input_is_an_err() {
        let (xyz, tris) = grid(2, 1.0, DVec3::ZERO);
        let mut bad = tris.clone();
        bad[4] = 99;
        assert!(invalid(remesh_patch(&xyz, &bad, &[], 0.5, 1)).contains("names vertex 99"));
        let mut nan = xyz.clone();
        nan[7] = f64::NAN;
        assert!(invalid(remesh_patch(&nan, &tris, &[], 0.5, 1)).contains("vertex 2"));
        assert!(invalid(remesh_patch(&xyz[..8], &tris, &[], 0.5, 1)).contains("multiple of 3"));
        assert!(invalid(remesh_patch(&xyz, &tris[..5], &[], 0.5, 1)).contains("multiple of 3"));
        let mut repeated = tris.clone();
        repeated[1] = repeated[0];
        assert!(invalid(remesh_patch(&xyz, &repeated, &[], 0.5, 1)).contains("repeats"));
        for target in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(invalid(remesh_patch(&xyz, &tris, &[], target, 1)).contains("target"));
        }
        assert!(invalid(remesh_patch(&xyz, &tris, &[9], 0.5, 1)).contains("fixed vertex 9"));
        let mut extra = xyz.clone();
        extra.extend([5.0, 5.0, 5.0]);
        assert!(invalid(remesh_patch(&extra, &tris, &[9], 0.5, 1)).contains("no triangle"));
        // Border edges of 0.5 need a target of at least 0.375.
        assert!(invalid(remesh_patch(&xyz, &tris, &[], 0.3, 1)).contains("border edge"));
        assert!(remesh_patch(&xyz, &tris, &[], 0.375, 1).is_ok());
        assert!(invalid(remesh_patch(&xyz, &tris, &[], 1e-300, 1)).contains("u32"));
    }

    fn cxx_error(r: Result<RemeshedPatch, NativeError>) -> String {
        match r {
            Err(NativeError::Cxx(m)) => m,
            other => panic!("expected a C++ error, got {other:?}"),
        }
    }

    #[test]
    fn a_non_manifold_input_is_an_err() {
        // Three triangles on the edge 0-1.
        let xyz = [
            0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.5, -1.0, 0.0, 0.5, 0.0, 1.0,
        ];
        let m = cxx_error(remesh_patch(
            &xyz,
            &[0, 1, 2, 1, 0, 3, 0, 1, 4],
            &[],
            1.5,
            1,
        ));
        assert!(m.contains("triangle 2 (0, 1, 4)"), "{m}");
        // Two triangles sharing the edge 0-1 in the same direction.
        let m = cxx_error(remesh_patch(&xyz, &[0, 1, 2, 0, 1, 3], &[], 1.5, 1));
        assert!(m.contains("triangle 1"), "{m}");
        // Two fans meeting at vertex 0 only.
        let bowtie = [
            0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, -1.0, 0.0, 0.0, -1.0, -1.0, 0.0,
        ];
        let m = cxx_error(remesh_patch(&bowtie, &[0, 1, 2, 0, 3, 4], &[], 1.5, 1));
        assert!(m.contains("vertex 0"), "{m}");
    }

    #[test]
    fn a_cpp_exception_is_an_err() {
        let xyz = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
        let err = ffi::remesh_patch(&xyz, &[0, 1, 9], &[], 1.0, 1)
            .err()
            .expect("index 9 of 3");
        assert!(err.what().contains("names vertex 9"), "{}", err.what());
        let err = ffi::remesh_patch(&xyz, &[0, 1, 2], &[], 0.1, 1)
            .err()
            .expect("border edges longer than 4/3 of the target");
        assert!(err.what().contains("border edge"), "{}", err.what());
    }
}
