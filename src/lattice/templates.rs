//! Regular point templates: the background meshes of MMT's automatic
//! point creation. 2-D: square (the "cubic" lattice of a section, right
//! isosceles triangles, smallest angle 45°) and hexagonal (equilateral
//! triangles, 60°). 3-D: simple cubic, body-centred cubic (the lattice of
//! tetrahedral isosurface stuffing) and hexagonal close-packed (twelve
//! neighbours at the spacing).

use glam::{DVec2, DVec3};

use super::{LatticeError, MAX_POINTS};
use crate::geom::Aabb;

/// A 2-D lattice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lattice2 {
    /// Points `(i h, j h)`.
    Square,
    /// Rows `h √3 / 2` apart, every other row shifted by `h / 2`:
    /// six neighbours at `h`.
    Hexagonal,
}

/// A 3-D lattice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Lattice3 {
    /// Points `(i, j, k) h`: six neighbours at `h`.
    Cubic,
    /// The cubic lattice and the cube centres: eight neighbours at
    /// `h √3 / 2`.
    BodyCentred,
    /// Hexagonal layers stacked ABAB `h √(2/3)` apart: twelve neighbours
    /// at `h`.
    ClosePacked,
}

impl std::str::FromStr for Lattice2 {
    type Err = String;
    fn from_str(s: &str) -> Result<Lattice2, String> {
        match s {
            "square" | "cubic" => Ok(Lattice2::Square),
            "hex" | "hexagonal" => Ok(Lattice2::Hexagonal),
            _ => Err(format!("lattice `{s}`: expected square or hex")),
        }
    }
}

impl std::str::FromStr for Lattice3 {
    type Err = String;
    fn from_str(s: &str) -> Result<Lattice3, String> {
        match s {
            "cubic" => Ok(Lattice3::Cubic),
            "bcc" | "body-centred" => Ok(Lattice3::BodyCentred),
            "hcp" | "close-packed" => Ok(Lattice3::ClosePacked),
            _ => Err(format!("lattice `{s}`: expected cubic, bcc or hcp")),
        }
    }
}

fn check(h: f64, count: f64) -> Result<(), LatticeError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(LatticeError::Spacing(h));
    }
    // NaN counts (from an infinite extent) are refused too.
    if count.is_nan() || count > MAX_POINTS as f64 {
        return Err(LatticeError::TooMany {
            spacing: h,
            points: if count.is_finite() {
                count as u64
            } else {
                u64::MAX
            },
            limit: MAX_POINTS,
        });
    }
    Ok(())
}

/// The points of `kind` with spacing `h` in the rectangle
/// `[[u0, u1], [v0, v1]]` (closed), anchored at its lower left corner.
///
/// ```
/// use terrane::lattice::{points_2d, Lattice2};
/// assert_eq!(points_2d(Lattice2::Square, [[0.0, 2.0], [0.0, 1.0]], 1.0).unwrap().len(), 6);
/// // Rows at 0 and √3/2; the second is shifted by a half.
/// let hex = points_2d(Lattice2::Hexagonal, [[0.0, 2.0], [0.0, 1.0]], 1.0).unwrap();
/// assert_eq!(hex.len(), 3 + 2);
/// ```
pub fn points_2d(kind: Lattice2, rect: [[f64; 2]; 2], h: f64) -> Result<Vec<DVec2>, LatticeError> {
    let [u, v] = rect;
    let dy = match kind {
        Lattice2::Square => h,
        Lattice2::Hexagonal => h * 3f64.sqrt() / 2.0,
    };
    let (nx, ny) = ((u[1] - u[0]) / h, (v[1] - v[0]) / dy);
    check(h, (nx + 2.0) * (ny + 2.0))?;
    let mut out = Vec::new();
    let rows = ny.floor() as i64;
    for j in 0..=rows {
        let y = v[0] + j as f64 * dy;
        let shift = if kind == Lattice2::Hexagonal && j % 2 == 1 {
            0.5 * h
        } else {
            0.0
        };
        let mut i = 0i64;
        loop {
            let x = u[0] + shift + i as f64 * h;
            if x > u[1] {
                break;
            }
            out.push(DVec2::new(x, y));
            i += 1;
        }
    }
    Ok(out)
}

/// The points of `kind` with spacing `h` in box `b` (closed), anchored at
/// its lowest corner.
///
/// ```
/// use glam::DVec3;
/// use terrane::geom::Aabb;
/// use terrane::lattice::{points_3d, Lattice3};
/// let b = Aabb { min: DVec3::ZERO, max: DVec3::splat(2.0) };
/// assert_eq!(points_3d(Lattice3::Cubic, &b, 1.0).unwrap().len(), 27);
/// assert_eq!(points_3d(Lattice3::BodyCentred, &b, 1.0).unwrap().len(), 27 + 8);
/// ```
pub fn points_3d(kind: Lattice3, b: &Aabb, h: f64) -> Result<Vec<DVec3>, LatticeError> {
    let s = b.size();
    let layer = match kind {
        Lattice3::ClosePacked => h * (2.0f64 / 3.0).sqrt(),
        _ => h,
    };
    let row = match kind {
        Lattice3::ClosePacked => h * 3f64.sqrt() / 2.0,
        _ => h,
    };
    let per = if kind == Lattice3::BodyCentred {
        2.0
    } else {
        1.0
    };
    check(
        h,
        per * (s.x / h + 2.0) * (s.y / row + 2.0) * (s.z / layer + 2.0),
    )?;
    let mut out = Vec::new();
    let inside = |p: DVec3| p.cmpge(b.min).all() && p.cmple(b.max).all();
    let (nx, ny, nz) = (
        (s.x / h).floor() as i64,
        (s.y / row).floor() as i64,
        (s.z / layer).floor() as i64,
    );
    match kind {
        Lattice3::Cubic | Lattice3::BodyCentred => {
            for k in 0..=nz {
                for j in 0..=ny {
                    for i in 0..=nx {
                        out.push(b.min + DVec3::new(i as f64, j as f64, k as f64) * h);
                    }
                }
            }
            if kind == Lattice3::BodyCentred {
                for k in 0..nz.max(0) {
                    for j in 0..ny.max(0) {
                        for i in 0..nx.max(0) {
                            let p = b.min + (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * h;
                            out.push(p);
                        }
                    }
                }
            }
        }
        Lattice3::ClosePacked => {
            for k in 0..=nz {
                // B layers sit over the centres of A's triangles.
                let (ox, oy) = if k % 2 == 1 {
                    (0.5 * h, h / (2.0 * 3f64.sqrt()))
                } else {
                    (0.0, 0.0)
                };
                for j in 0..=ny + 1 {
                    let shift = if j % 2 == 1 { 0.5 * h } else { 0.0 };
                    for i in 0..=nx + 1 {
                        let p = b.min
                            + DVec3::new(
                                ox + shift + i as f64 * h,
                                oy + j as f64 * row,
                                k as f64 * layer,
                            );
                        if inside(p) {
                            out.push(p);
                        }
                    }
                }
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distances from `p` to the others, sorted.
    fn distances<P: Copy>(pts: &[P], p: P, d: impl Fn(P, P) -> f64) -> Vec<f64> {
        let mut v: Vec<f64> = pts.iter().map(|&q| d(p, q)).filter(|&x| x > 0.0).collect();
        v.sort_by(f64::total_cmp);
        v
    }

    #[test]
    fn neighbours_are_where_the_lattice_puts_them() {
        let h = 2.0;
        let hex = points_2d(Lattice2::Hexagonal, [[0.0, 20.0], [0.0, 20.0]], h).unwrap();
        let c = hex
            .iter()
            .copied()
            .min_by(|a, b| {
                a.distance(DVec2::splat(10.0))
                    .total_cmp(&b.distance(DVec2::splat(10.0)))
            })
            .unwrap();
        let d = distances(&hex, c, |a, b| a.distance(b));
        assert!(
            d[..6].iter().all(|&x| (x - h).abs() < 1e-12),
            "{:?}",
            &d[..7]
        );
        assert!(d[6] > h * 1.7);
        let b = Aabb {
            min: DVec3::ZERO,
            max: DVec3::splat(12.0),
        };
        let centre = DVec3::splat(6.0);
        for (kind, n, near) in [
            (Lattice3::Cubic, 6, h),
            (Lattice3::BodyCentred, 8, h * 3f64.sqrt() / 2.0),
            (Lattice3::ClosePacked, 12, h),
        ] {
            let pts = points_3d(kind, &b, h).unwrap();
            let c = pts
                .iter()
                .copied()
                .min_by(|a, b| a.distance(centre).total_cmp(&b.distance(centre)))
                .unwrap();
            let d = distances(&pts, c, |a, b| a.distance(b));
            assert!(
                d[..n].iter().all(|&x| (x - near).abs() < 1e-9),
                "{kind:?}: {:?}",
                &d[..n + 1]
            );
            assert!(d[n] > near * 1.1, "{kind:?}: {:?}", &d[..n + 1]);
        }
    }

    #[test]
    fn bad_spacings_and_huge_lattices_are_refused() {
        assert!(points_2d(Lattice2::Square, [[0.0, 1.0], [0.0, 1.0]], 0.0).is_err());
        assert!(points_2d(Lattice2::Square, [[0.0, 1.0], [0.0, 1.0]], f64::NAN).is_err());
        let b = Aabb {
            min: DVec3::ZERO,
            max: DVec3::splat(1e5),
        };
        match points_3d(Lattice3::Cubic, &b, 1.0) {
            Err(LatticeError::TooMany { points, .. }) => assert!(points > 1_000_000_000_000),
            r => panic!("{r:?}"),
        }
    }
}
