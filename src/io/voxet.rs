//! GOCAD Voxet: an ASCII header (`.vo`) and one raw big-endian property
//! file per property (`<stem>_<property>@@`, GOCAD's naming). Voxet
//! values sit on nodes, so the voxet's nodes are the grid's cell centres:
//! `AXIS_O` is the first centre and `AXIS_U/V/W` span `(n − 1)` spacings
//! (`AXIS_MIN 0`, `AXIS_MAX 1`; an axis of one cell has `AXIS_MAX 0`).
//! Formation codes are bytes (`PROP_ETYPE Octet`, no data 255) when the
//! table has fewer than 255 formations, else `IEEE` floats; every other
//! property is `IEEE` 4-byte floats with no data −99999. Values run x
//! fastest, then y, then z.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::export::{file_safe, write_file, ExportError};
use super::grid_export::{sibling, GridExport, GridValues};

/// No-data value of float properties.
pub const NO_DATA: f32 = -99999.0;
/// No-data value of byte properties.
pub const NO_DATA_BYTE: u8 = 255;

/// The property file of `name` for a header at `path`.
pub fn property_path(path: &Path, name: &str) -> PathBuf {
    sibling(path, &format!("_{}@@", file_safe(name)))
}

/// Writes `g` as a voxet: the property files (pushed to `written`), then
/// the header at `path` (`.vo`). The grid must be regular.
///
/// ```
/// use terrane::io::export::Legend;
/// use terrane::io::grid_export::{GridArray, GridExport, GridValues};
/// use terrane::io::voxet::write_voxet;
/// let g = GridExport {
///     name: "demo".into(),
///     edges: [vec![0.0, 10.0, 20.0], vec![0.0, 10.0], vec![-5.0, 0.0]],
///     spacing: Some(glam::DVec3::new(10.0, 10.0, 5.0)),
///     arrays: vec![GridArray { name: "formation".into(), values: GridValues::I32(vec![0, -1]) }],
///     legend: Legend { names: vec!["Base".into()], colors: vec![] },
///     densities: vec![],
/// };
/// let dir = std::env::temp_dir().join(format!("terrane-voxet-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let mut files = vec![];
/// write_voxet(&dir.join("g.vo"), &g, &mut files).unwrap();
/// let head = std::fs::read_to_string(dir.join("g.vo")).unwrap();
/// assert!(head.contains("AXIS_N 2 1 1") && head.contains("AXIS_O 5 5 -2.5"));
/// assert_eq!(std::fs::read(dir.join("g_formation@@")).unwrap(), vec![0, 255]);
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_voxet(
    path: &Path,
    g: &GridExport,
    written: &mut Vec<PathBuf>,
) -> Result<(), ExportError> {
    g.check()?;
    let d = g.regular("a GOCAD Voxet")?;
    let n = g.cells();
    let o = g.origin() + 0.5 * d;
    let span = |a: usize| {
        if n[a] > 1 {
            (n[a] - 1) as f64 * d[a]
        } else {
            d[a]
        }
    };
    let max = |a: usize| if n[a] > 1 { 1 } else { 0 };
    let mut h = format!(
        "GOCAD Voxet 1\nHEADER {{\nname:{}\n}}\nGOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME Default\nAXIS_NAME \"X\" \"Y\" \"Z\"\nAXIS_UNIT \"m\" \"m\" \"m\"\nZPOSITIVE Elevation\nEND_ORIGINAL_COORDINATE_SYSTEM\n",
        file_safe(&g.name)
    );
    h.push_str(&format!("AXIS_O {} {} {}\n", o.x, o.y, o.z));
    h.push_str(&format!("AXIS_U {} 0 0\n", span(0)));
    h.push_str(&format!("AXIS_V 0 {} 0\n", span(1)));
    h.push_str(&format!("AXIS_W 0 0 {}\n", span(2)));
    h.push_str("AXIS_MIN 0 0 0\n");
    h.push_str(&format!("AXIS_MAX {} {} {}\n", max(0), max(1), max(2)));
    h.push_str(&format!("AXIS_N {} {} {}\n", n[0], n[1], n[2]));
    h.push_str(
        "AXIS_NAME \"X\" \"Y\" \"Z\"\nAXIS_UNIT \"m\" \"m\" \"m\"\nAXIS_TYPE even even even\n",
    );
    let bytes_codes = g.legend.names.len() < NO_DATA_BYTE as usize;
    for (k, a) in g.arrays.iter().enumerate() {
        let id = k + 1;
        let name = file_safe(&a.name);
        let file = property_path(path, &name);
        let (esize, etype, no_data, bytes): (u8, &str, String, Vec<u8>) = match &a.values {
            GridValues::I32(v) if a.name == "formation" && bytes_codes => (
                1,
                "Octet",
                NO_DATA_BYTE.to_string(),
                v.iter()
                    .map(|&x| if x < 0 { NO_DATA_BYTE } else { x as u8 })
                    .collect(),
            ),
            GridValues::I32(v) => (
                4,
                "IEEE",
                NO_DATA.to_string(),
                v.iter()
                    .flat_map(|&x| (if x < 0 { NO_DATA } else { x as f32 }).to_be_bytes())
                    .collect(),
            ),
            GridValues::F32(v) => (
                4,
                "IEEE",
                NO_DATA.to_string(),
                v.iter()
                    .flat_map(|&x| (if x.is_finite() { x } else { NO_DATA }).to_be_bytes())
                    .collect(),
            ),
        };
        written.push(write_file(&file, |w| w.write_all(&bytes))?);
        let file_name = file
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        h.push_str(&format!(
            "PROPERTY {id} \"{name}\"\nPROPERTY_CLASS {id} \"{name}\"\nPROP_ORIGINAL_UNIT {id} none\nPROP_UNIT {id} none\nPROP_NO_DATA_VALUE {id} {no_data}\nPROP_ESIZE {id} {esize}\nPROP_ETYPE {id} {etype}\nPROP_FORMAT {id} RAW\nPROP_OFFSET {id} 0\nPROP_FILE {id} {file_name}\n"
        ));
    }
    h.push_str("END\n");
    written.push(write_file(path, |w| w.write_all(h.as_bytes()))?);
    Ok(())
}
