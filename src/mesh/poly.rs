//! TetGen's `.poly` format: the validated multi-region PLC that `terrane
//! mesh` meshes, for running the `tetgen` command on it by hand (other
//! switches, another TetGen version, a bug report upstream).
//!
//! Layout (TetGen 1.5 manual, "`.poly` files"): a node section with user
//! coordinates (the local frame plus the origin, so the file is in the
//! model's own UTM metres), one facet per PLC facet with its index + 1 as
//! boundary marker (the same markers the native back end gives TetGen), no
//! holes, and one region line per seed: `x y z attribute max_volume`.
//! Coordinates are printed in shortest round-trip form, so reading the
//! file gives the exact same doubles.

use std::fmt::Write as _;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::Plc;
use crate::io::export::{write_file, ExportError};

/// The `.poly` text of `plc`, points shifted by `plc.origin` when
/// `user_frame` is true (TetGen's tolerances are relative, so the local
/// frame is the one that reproduces `terrane mesh` bit for bit).
///
/// ```
/// use terrane::mesh::poly::poly_text;
/// use terrane::mesh::Plc;
/// use terrane::mesh::testing::unit_cube;
/// let (model, _) = unit_cube();
/// let text = poly_text(&Plc::from_model(&model).unwrap(), false);
/// let mut lines = text.lines().filter(|l| !l.starts_with('#'));
/// assert_eq!(lines.next(), Some("8 3 0 0"));
/// assert!(text.contains("\n6 1\n"), "6 facets with markers");
/// assert!(text.contains("\n1\n1 "), "one region");
/// ```
pub fn poly_text(plc: &Plc, user_frame: bool) -> String {
    let shift = if user_frame {
        plc.origin
    } else {
        glam::DVec3::ZERO
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# terrane PLC: {} points, {} facets, {} regions{}",
        plc.points.len(),
        plc.facets.len(),
        plc.seeds.len(),
        if user_frame {
            String::new()
        } else {
            format!(
                " (local frame; origin {} {} {})",
                plc.origin.x, plc.origin.y, plc.origin.z
            )
        }
    );
    let _ = writeln!(s, "{} 3 0 0", plc.points.len());
    for (i, p) in plc.points.iter().enumerate() {
        let q = *p + shift;
        let _ = writeln!(s, "{} {} {} {}", i + 1, q.x, q.y, q.z);
    }
    let _ = writeln!(s, "{} 1", plc.facets.len());
    for (f, facet) in plc.facets.iter().enumerate() {
        let _ = writeln!(s, "1 0 {}", f + 1);
        let _ = write!(s, "{}", facet.polygon.len());
        for v in &facet.polygon {
            let _ = write!(s, " {}", v + 1);
        }
        s.push('\n');
    }
    s.push_str("0\n");
    let _ = writeln!(s, "{}", plc.seeds.len());
    for (k, seed) in plc.seeds.iter().enumerate() {
        let q = seed.point + shift;
        let _ = writeln!(
            s,
            "{} {} {} {} {} {}",
            k + 1,
            q.x,
            q.y,
            q.z,
            seed.region.0,
            seed.max_volume.unwrap_or(-1.0)
        );
    }
    s
}

/// Writes [`poly_text`] to `path` atomically (nothing is left on failure).
///
/// # Errors
/// [`ExportError`] naming `path` when it cannot be written.
pub fn write_poly(path: &Path, plc: &Plc, user_frame: bool) -> Result<PathBuf, ExportError> {
    let text = poly_text(plc, user_frame);
    write_file(path, |w| w.write_all(text.as_bytes()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::testing::stacked_boxes;

    /// Reads the text back (the format's own grammar, 1-based) and checks
    /// that it is the PLC: same points to the bit, same polygons, seeds.
    #[test]
    fn the_poly_file_reads_back_as_the_same_plc() {
        let (model, _) = stacked_boxes();
        let mut plc = Plc::from_model(&model).unwrap();
        plc.origin = glam::DVec3::new(455_000.25, 5_360_000.5, -1200.0);
        for user in [false, true] {
            let text = poly_text(&plc, user);
            let mut it = text
                .lines()
                .filter(|l| !l.starts_with('#'))
                .map(|l| l.split_whitespace().collect::<Vec<_>>());
            let head = it.next().unwrap();
            let n: usize = head[0].parse().unwrap();
            assert_eq!(n, plc.points.len());
            let shift = if user { plc.origin } else { glam::DVec3::ZERO };
            for (i, p) in plc.points.iter().enumerate() {
                let l = it.next().unwrap();
                assert_eq!(l[0], (i + 1).to_string());
                let q: Vec<f64> = l[1..4].iter().map(|v| v.parse().unwrap()).collect();
                assert_eq!(q, (*p + shift).to_array().to_vec());
            }
            let nf: usize = it.next().unwrap()[0].parse().unwrap();
            assert_eq!(nf, plc.facets.len());
            for (f, facet) in plc.facets.iter().enumerate() {
                assert_eq!(it.next().unwrap(), vec!["1", "0", &(f + 1).to_string()]);
                let l = it.next().unwrap();
                let poly: Vec<u32> = l[1..]
                    .iter()
                    .map(|v| v.parse::<u32>().unwrap() - 1)
                    .collect();
                assert_eq!(l[0].parse::<usize>().unwrap(), poly.len());
                assert_eq!(poly, facet.polygon);
            }
            assert_eq!(it.next().unwrap(), vec!["0"], "no holes");
            let nr: usize = it.next().unwrap()[0].parse().unwrap();
            assert_eq!(nr, plc.seeds.len());
            for seed in &plc.seeds {
                let l = it.next().unwrap();
                let q: Vec<f64> = l[1..4].iter().map(|v| v.parse().unwrap()).collect();
                assert_eq!(q, (seed.point + shift).to_array().to_vec());
                assert_eq!(l[4], seed.region.0.to_string());
            }
            assert!(it.next().is_none());
        }
    }
}
