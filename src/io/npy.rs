//! NumPy `.npy` files (format version 1.0) of grid properties: one array
//! per property, shape `(nz, ny, nx)` in C order — exactly the cells'
//! x-fastest order — little-endian `int32` codes or `float32` values.
//! `numpy.load` reads them; `arr[k, j, i]` is cell `(i, j, k)`.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::export::{file_safe, write_file, ExportError};
use super::grid_export::{sibling, GridExport, GridValues};

/// The header of an array of `descr` and `shape`: magic, version 1.0,
/// the header length, and the dictionary padded with spaces and a newline
/// so the data starts on a multiple of 64 bytes.
fn header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
    let shape = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let unpadded = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

/// Writes one property as `.npy` of shape `(nz, ny, nx)`.
///
/// ```
/// use terrane::io::grid_export::GridValues;
/// use terrane::io::npy::write_npy;
/// let p = std::env::temp_dir().join(format!("terrane-npy-doc-{}.npy", std::process::id()));
/// write_npy(&p, [2, 1, 1], &GridValues::I32(vec![3, -1])).unwrap();
/// let b = std::fs::read(&p).unwrap();
/// assert!(b.starts_with(b"\x93NUMPY\x01\x00"));
/// // The data (two int32) starts on a multiple of 64 bytes.
/// assert_eq!((b.len() - 8) % 64, 0);
/// # std::fs::remove_file(&p).unwrap();
/// ```
pub fn write_npy(path: &Path, cells: [usize; 3], v: &GridValues) -> Result<PathBuf, ExportError> {
    let [nx, ny, nz] = cells;
    let (descr, bytes): (&str, Vec<u8>) = match v {
        GridValues::I32(v) => ("<i4", v.iter().flat_map(|x| x.to_le_bytes()).collect()),
        GridValues::F32(v) => ("<f4", v.iter().flat_map(|x| x.to_le_bytes()).collect()),
    };
    let head = header(descr, &[nz, ny, nx]);
    write_file(path, |w| {
        w.write_all(&head)?;
        w.write_all(&bytes)
    })
}

/// The file of property `name` of a set written at `path`: the first
/// property takes `path` itself, the others `<stem>.<name>.npy` (in the
/// name, characters other than letters, digits, `_` and `-` become `_`).
pub fn property_path(path: &Path, name: &str) -> PathBuf {
    sibling(path, &format!(".{}.npy", file_safe(name)))
}

/// Writes every property of `g`: the first (the formation codes) at
/// `path`, the others beside it ([`property_path`]), and the cell edges
/// as `<stem>.x.npy`, `<stem>.y.npy`, `<stem>.z.npy` (`float64`), so a
/// rectilinear grid keeps its geometry. Files are pushed to `written` as
/// they are made, the main file last.
pub fn write_npy_set(
    path: &Path,
    g: &GridExport,
    written: &mut Vec<PathBuf>,
) -> Result<(), ExportError> {
    g.check()?;
    for (axis, e) in ["x", "y", "z"].iter().zip(&g.edges) {
        let p = property_path(path, axis);
        let head = header("<f8", &[e.len()]);
        let bytes: Vec<u8> = e.iter().flat_map(|x| x.to_le_bytes()).collect();
        written.push(write_file(&p, |w| {
            w.write_all(&head)?;
            w.write_all(&bytes)
        })?);
    }
    for a in g.arrays.iter().skip(1) {
        written.push(write_npy(
            &property_path(path, &a.name),
            g.cells(),
            &a.values,
        )?);
    }
    if let Some(first) = g.arrays.first() {
        written.push(write_npy(path, g.cells(), &first.values)?);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_align_the_data_on_64_bytes() {
        for shape in [vec![1], vec![3, 4, 5], vec![100_000, 2000, 7]] {
            let h = header("<f4", &shape);
            assert_eq!(h.len() % 64, 0);
            assert_eq!(*h.last().unwrap(), b'\n');
            let len = u16::from_le_bytes([h[8], h[9]]) as usize;
            assert_eq!(len + 10, h.len());
        }
        let h = header("<i4", &[7]);
        assert!(String::from_utf8_lossy(&h).contains("'shape': (7,)"));
    }
}
