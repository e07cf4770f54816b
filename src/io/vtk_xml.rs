//! VTK XML writers (the formats ParaView, PyVista and VisIt read):
//! `UnstructuredGrid` (`.vtu`) for surfaces and tetrahedral meshes,
//! `PolyData` (`.vtp`) for surfaces, and the `.vtm` multiblock and `.pvd`
//! collection files that group several of them.
//!
//! Arrays are written as *appended raw binary* (`<AppendedData
//! encoding="raw">`, little-endian, `header_type="UInt64"`): each block is
//! its byte count as a `u64` followed by the bytes, and each `DataArray`'s
//! `offset` is the position of its block after the `_` marker. Points are
//! `Float64` in user coordinates, so UTM coordinates keep every digit.
//!
//! Cell data of surfaces: `face` (model face id), `region_front`,
//! `region_back`, `formation_front`, `formation_back` (Int32, `-1` for the
//! exterior), `formation` (the colouring formation, see
//! [`SurfaceExport::groups`]) and `kind` (UInt8: 0 interface, 1 fault,
//! 2 box, 3 dangling). Cell data of tetrahedra: `region`, `formation` and
//! `quality` (when computed). The formation names are listed in an XML
//! comment at the top of the file.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::export::{write_file, ExportError, Legend, SurfaceExport, SurfaceKind, VolumeExport};
use super::grid_export::{GridExport, GridValues};
use super::section_export::SectionExport;

/// VTK cell type codes.
const VTK_TRIANGLE: u8 = 5;
const VTK_POLYGON: u8 = 7;
const VTK_TETRA: u8 = 10;

/// The values of one `DataArray`.
enum Values {
    F64(Vec<f64>),
    F32(Vec<f32>),
    I32(Vec<i32>),
    I64(Vec<i64>),
    U8(Vec<u8>),
}

impl Values {
    fn vtk_type(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::F32(_) => "Float32",
            Values::I32(_) => "Int32",
            Values::I64(_) => "Int64",
            Values::U8(_) => "UInt8",
        }
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            Values::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::F32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::U8(v) => v.clone(),
        }
    }
}

struct Array {
    name: String,
    components: usize,
    values: Values,
}

fn array(name: impl Into<String>, values: Values) -> Array {
    Array {
        name: name.into(),
        components: 1,
        values,
    }
}

/// The XML text and the appended blocks of one file.
struct Doc {
    xml: String,
    appended: Vec<u8>,
}

impl Doc {
    fn new(kind: &str, legend: &Legend) -> Doc {
        let mut xml = String::from("<?xml version=\"1.0\"?>\n");
        xml.push_str("<!-- written by terrane");
        for (i, n) in legend.names.iter().enumerate() {
            // `--` may not appear inside an XML comment.
            xml.push_str(&format!("\n     formation {i}: {}", n.replace("--", "- -")));
        }
        xml.push_str(" -->\n");
        xml.push_str(&format!(
            "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
        ));
        Doc {
            xml,
            appended: Vec::new(),
        }
    }

    fn data_array(&mut self, indent: &str, a: &Array) {
        let bytes = a.values.bytes();
        self.xml.push_str(&format!(
            "{indent}<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"appended\" offset=\"{}\"/>\n",
            a.values.vtk_type(),
            xml_attr(&a.name),
            a.components,
            self.appended.len()
        ));
        self.appended
            .extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        self.appended.extend_from_slice(&bytes);
    }

    fn section(&mut self, tag: &str, arrays: &[Array]) {
        self.section_tagged(tag, tag, arrays);
    }

    /// A section whose opening tag carries attributes.
    fn section_tagged(&mut self, open: &str, close: &str, arrays: &[Array]) {
        self.xml.push_str(&format!("      <{open}>\n"));
        for a in arrays {
            self.data_array("        ", a);
        }
        self.xml.push_str(&format!("      </{close}>\n"));
    }

    fn write(&self, w: &mut impl Write) -> std::io::Result<()> {
        w.write_all(self.xml.as_bytes())?;
        w.write_all(b"  <AppendedData encoding=\"raw\">\n   _")?;
        w.write_all(&self.appended)?;
        w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")
    }
}

fn points_array(points: &[glam::DVec3]) -> Array {
    Array {
        name: "Points".into(),
        components: 3,
        values: Values::F64(points.iter().flat_map(|p| p.to_array()).collect()),
    }
}

/// Connectivity and offsets of a list of cells.
fn connectivity<'a>(cells: impl Iterator<Item = &'a [u32]>) -> (Vec<i64>, Vec<i64>) {
    let (mut conn, mut offsets) = (Vec::new(), Vec::new());
    for c in cells {
        conn.extend(c.iter().map(|&i| i as i64));
        offsets.push(conn.len() as i64);
    }
    (conn, offsets)
}

fn surface_cell_data(s: &SurfaceExport) -> Vec<Array> {
    let group_formation = colouring_formations(s);
    vec![
        array(
            "face",
            Values::I32(s.faces.iter().map(|&f| f as i32).collect()),
        ),
        array(
            "region_front",
            Values::I32(s.regions.iter().map(|r| r[0] as i32).collect()),
        ),
        array(
            "region_back",
            Values::I32(s.regions.iter().map(|r| r[1] as i32).collect()),
        ),
        array(
            "formation_front",
            Values::I32(s.formations.iter().map(|f| f[0]).collect()),
        ),
        array(
            "formation_back",
            Values::I32(s.formations.iter().map(|f| f[1]).collect()),
        ),
        array("formation", Values::I32(group_formation)),
        array(
            "kind",
            Values::U8(s.kinds.iter().map(|k| k.code()).collect()),
        ),
    ]
}

/// The colouring formation of each polygon: the one of its group.
fn colouring_formations(s: &SurfaceExport) -> Vec<i32> {
    let mut out = vec![-1; s.len()];
    for g in s.groups() {
        for &i in &g.polygons {
            out[i] = g.formation;
        }
    }
    out
}

/// Writes a surface export as a VTK XML `UnstructuredGrid` of polygons
/// (triangles as `VTK_TRIANGLE`, others as `VTK_POLYGON`). Returns the
/// path written.
///
/// ```
/// # use glam::DVec3;
/// use terrane::io::export::{Legend, SurfaceExport, SurfaceKind};
/// use terrane::io::vtk_xml::write_vtu_surfaces;
/// let s = SurfaceExport {
///     points: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
///     polygons: vec![vec![0, 1, 2]], faces: vec![0], regions: vec![[0, 1]],
///     formations: vec![[-1, 0]], kinds: vec![SurfaceKind::Box], legend: Legend::default(),
/// };
/// let path = std::env::temp_dir().join(format!("terrane-vtu-doc-{}.vtu", std::process::id()));
/// write_vtu_surfaces(&path, &s).unwrap();
/// assert!(std::fs::read(&path).unwrap().starts_with(b"<?xml"));
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_vtu_surfaces(path: &Path, s: &SurfaceExport) -> Result<PathBuf, ExportError> {
    s.check()?;
    let (conn, offsets) = connectivity(s.polygons.iter().map(|p| p.as_slice()));
    let types = s
        .polygons
        .iter()
        .map(|p| {
            if p.len() == 3 {
                VTK_TRIANGLE
            } else {
                VTK_POLYGON
            }
        })
        .collect();
    let doc = unstructured(
        &s.legend,
        &s.points,
        conn,
        offsets,
        types,
        surface_cell_data(s),
    );
    write_file(path, |w| doc.write(w))
}

/// Writes a tetrahedral mesh as a VTK XML `UnstructuredGrid`
/// (`VTK_TETRA` cells with `region`, `formation`, `quality` and, for a
/// stratigraphic mesh, `relative_age`).
pub fn write_vtu_volume(path: &Path, v: &VolumeExport) -> Result<PathBuf, ExportError> {
    v.check()?;
    let (conn, offsets) = connectivity(v.tets.iter().map(|t| t.as_slice()));
    let mut cell = vec![
        array(
            "region",
            Values::I32(v.regions.iter().map(|&r| r as i32).collect()),
        ),
        array("formation", Values::I32(v.formations.clone())),
    ];
    if !v.quality.is_empty() {
        cell.push(array("quality", Values::F64(v.quality.clone())));
    }
    if !v.relative_age.is_empty() {
        cell.push(array("relative_age", Values::F64(v.relative_age.clone())));
    }
    let types = vec![VTK_TETRA; v.tets.len()];
    let doc = unstructured(&v.legend, &v.points, conn, offsets, types, cell);
    write_file(path, |w| doc.write(w))
}

fn unstructured(
    legend: &Legend,
    points: &[glam::DVec3],
    conn: Vec<i64>,
    offsets: Vec<i64>,
    types: Vec<u8>,
    cell_data: Vec<Array>,
) -> Doc {
    let mut d = Doc::new("UnstructuredGrid", legend);
    d.xml.push_str("  <UnstructuredGrid>\n");
    d.xml.push_str(&format!(
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n",
        points.len(),
        offsets.len()
    ));
    d.section("Points", &[points_array(points)]);
    d.section(
        "Cells",
        &[
            array("connectivity", Values::I64(conn)),
            array("offsets", Values::I64(offsets)),
            array("types", Values::U8(types)),
        ],
    );
    d.section("CellData", &cell_data);
    d.xml.push_str("    </Piece>\n  </UnstructuredGrid>\n");
    d
}

/// A `PolyData` document: points, optional lines, polygons (each as
/// connectivity and offsets) and their cell data (lines first, as VTK
/// orders cells).
fn poly_data(
    legend: &Legend,
    points: &[glam::DVec3],
    lines: Option<(Vec<i64>, Vec<i64>)>,
    polys: (Vec<i64>, Vec<i64>),
    cell_data: &[Array],
) -> Doc {
    let mut d = Doc::new("PolyData", legend);
    d.xml.push_str("  <PolyData>\n");
    let nl = lines.as_ref().map_or(0, |l| l.1.len());
    d.xml.push_str(&format!(
        "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{nl}\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
        points.len(),
        polys.1.len()
    ));
    d.section("Points", &[points_array(points)]);
    if let Some((conn, off)) = lines {
        d.section(
            "Lines",
            &[
                array("connectivity", Values::I64(conn)),
                array("offsets", Values::I64(off)),
            ],
        );
    }
    d.section(
        "Polys",
        &[
            array("connectivity", Values::I64(polys.0)),
            array("offsets", Values::I64(polys.1)),
        ],
    );
    d.section("CellData", cell_data);
    d.xml.push_str("    </Piece>\n  </PolyData>\n");
    d
}

/// Writes a surface export as VTK XML `PolyData` (`Polys`).
pub fn write_vtp(path: &Path, s: &SurfaceExport) -> Result<PathBuf, ExportError> {
    s.check()?;
    let polys = connectivity(s.polygons.iter().map(|p| p.as_slice()));
    let d = poly_data(&s.legend, &s.points, None, polys, &surface_cell_data(s));
    write_file(path, |w| d.write(w))
}

fn grid_cell_data(g: &GridExport) -> Vec<Array> {
    g.arrays
        .iter()
        .map(|a| {
            let v = match &a.values {
                GridValues::I32(v) => Values::I32(v.clone()),
                GridValues::F32(v) => Values::F32(v.clone()),
            };
            array(a.name.clone(), v)
        })
        .collect()
}

fn extent(g: &GridExport) -> String {
    let [nx, ny, nz] = g.cells();
    format!("0 {nx} 0 {ny} 0 {nz}")
}

/// Writes a regular grid as VTK XML `ImageData` (`.vti`): one cell per
/// grid cell, its properties as cell data (`formation` the active
/// scalars; `-1` and NaN for no data), the formation names in the
/// comment at the top (and in the legend file beside it, see
/// [`super::grid_export::write_grid`]).
pub fn write_vti(path: &Path, g: &GridExport) -> Result<PathBuf, ExportError> {
    g.check()?;
    let d = g.regular("VTK ImageData (.vti)")?;
    let o = g.origin();
    let mut doc = Doc::new("ImageData", &g.legend);
    let ext = extent(g);
    doc.xml.push_str(&format!(
        "  <ImageData WholeExtent=\"{ext}\" Origin=\"{} {} {}\" Spacing=\"{} {} {}\">\n    <Piece Extent=\"{ext}\">\n",
        o.x, o.y, o.z, d.x, d.y, d.z
    ));
    let cells = grid_cell_data(g);
    let tag = match cells.first() {
        Some(a) => format!("CellData Scalars=\"{}\"", xml_attr(&a.name)),
        None => "CellData".into(),
    };
    doc.section_tagged(&tag, "CellData", &cells);
    doc.xml.push_str("    </Piece>\n  </ImageData>\n");
    write_file(path, |w| doc.write(w))
}

/// Writes a grid (regular or not) as VTK XML `RectilinearGrid` (`.vtr`):
/// the cell edges as `Float64` coordinates, the properties as cell data.
pub fn write_vtr(path: &Path, g: &GridExport) -> Result<PathBuf, ExportError> {
    g.check()?;
    let mut doc = Doc::new("RectilinearGrid", &g.legend);
    let ext = extent(g);
    doc.xml.push_str(&format!(
        "  <RectilinearGrid WholeExtent=\"{ext}\">\n    <Piece Extent=\"{ext}\">\n"
    ));
    let cells = grid_cell_data(g);
    let tag = match cells.first() {
        Some(a) => format!("CellData Scalars=\"{}\"", xml_attr(&a.name)),
        None => "CellData".into(),
    };
    doc.section_tagged(&tag, "CellData", &cells);
    let coords: Vec<Array> = ["x", "y", "z"]
        .iter()
        .zip(&g.edges)
        .map(|(n, e)| array(*n, Values::F64(e.clone())))
        .collect();
    doc.section("Coordinates", &coords);
    doc.xml.push_str("    </Piece>\n  </RectilinearGrid>\n");
    write_file(path, |w| doc.write(w))
}

/// Writes an exact section as VTK XML `PolyData`: the contact segments
/// as `Lines`, then the region polygons triangulated as `Polys` (world
/// coordinates). Cell data: `region`, `formation` (Int32; for a line, of
/// the region on its left), `formation_right` (lines; `-1` on polygons)
/// and `kind` (UInt8: 0 polygon, 1 contact, 2 fault, 3 fault tip).
pub fn write_section_vtp(path: &Path, s: &SectionExport) -> Result<PathBuf, ExportError> {
    let (mut points, tris) = s.triangles();
    let base = points.len() as i64;
    let mut line_conn = Vec::new();
    let mut line_off = Vec::new();
    for (k, c) in s.contacts.iter().enumerate() {
        points.extend_from_slice(&c.world);
        line_conn.extend([base + 2 * k as i64, base + 2 * k as i64 + 1]);
        line_off.push(2 * (k as i64 + 1));
    }
    let mut poly_conn = Vec::new();
    let mut poly_off = Vec::new();
    for (t, _) in &tris {
        poly_conn.extend(t.iter().map(|&i| i as i64));
        poly_off.push(poly_conn.len() as i64);
    }
    let (mut region, mut formation, mut right, mut kind) = (vec![], vec![], vec![], vec![]);
    for c in &s.contacts {
        region.push(c.regions[0] as i32);
        formation.push(c.formations[0]);
        right.push(c.formations[1]);
        kind.push(match c.kind {
            SurfaceKind::Fault => 2,
            SurfaceKind::Dangling => 3,
            _ => 1,
        });
    }
    for (_, k) in &tris {
        let p = &s.pieces[*k];
        region.push(p.region as i32);
        formation.push(p.formation);
        right.push(-1);
        kind.push(0u8);
    }
    let d = poly_data(
        &s.legend,
        &points,
        Some((line_conn, line_off)),
        (poly_conn, poly_off),
        &[
            array("region", Values::I32(region)),
            array("formation", Values::I32(formation)),
            array("formation_right", Values::I32(right)),
            array("kind", Values::U8(kind)),
        ],
    );
    write_file(path, |w| d.write(w))
}

/// Writes a triangle mesh (a lattice mesh of a section) as VTK XML
/// `PolyData` (`Polys`, world coordinates) with Int32 cell data `region`
/// and `formation` and Float64 `min_angle` (degrees).
pub fn write_triangles_vtp(
    path: &Path,
    points: &[glam::DVec3],
    triangles: &[[u32; 3]],
    region: Vec<i32>,
    formation: Vec<i32>,
    min_angle: Vec<f64>,
    legend: &Legend,
) -> Result<PathBuf, ExportError> {
    write_triangle_arrays_vtp(
        path,
        points,
        triangles,
        vec![("region", region), ("formation", formation)],
        vec![("min_angle", min_angle)],
        legend,
    )
}

/// Writes triangles (world coordinates) as VTK XML `PolyData` with the
/// given Int32 and Float64 cell arrays, one value per triangle each: the
/// isochrons of a stratigraphic mesh (`relative_age`, `region`), a section's
/// lattice mesh.
///
/// ```
/// use glam::DVec3;
/// use terrane::io::vtk_xml::write_triangle_arrays_vtp;
/// let dir = std::env::temp_dir().join("terrane-doc-tri-arrays");
/// std::fs::create_dir_all(&dir).unwrap();
/// let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
/// let path = dir.join("t.vtp");
/// write_triangle_arrays_vtp(&path, &p, &[[0, 1, 2]], vec![("region", vec![1])],
///     vec![("relative_age", vec![0.5])], &Default::default()).unwrap();
/// // The arrays are appended raw, after the XML header that names them.
/// let bytes = std::fs::read(&path).unwrap();
/// assert!(String::from_utf8_lossy(&bytes).contains("Name=\"relative_age\""));
/// // An array of the wrong length is refused before anything is written.
/// assert!(write_triangle_arrays_vtp(&dir.join("bad.vtp"), &p, &[[0, 1, 2]],
///     vec![], vec![("relative_age", vec![])], &Default::default()).is_err());
/// ```
pub fn write_triangle_arrays_vtp(
    path: &Path,
    points: &[glam::DVec3],
    triangles: &[[u32; 3]],
    ints: Vec<(&str, Vec<i32>)>,
    floats: Vec<(&str, Vec<f64>)>,
    legend: &Legend,
) -> Result<PathBuf, ExportError> {
    let lengths = ints
        .iter()
        .map(|(f, v)| (*f, v.len()))
        .chain(floats.iter().map(|(f, v)| (*f, v.len())));
    for (field, n) in lengths {
        if n != triangles.len() {
            return Err(ExportError::Invalid {
                field: field.into(),
                what: format!("{n} values for {} triangles", triangles.len()),
            });
        }
    }
    if let Some(t) = triangles
        .iter()
        .find(|t| t.iter().any(|&i| i as usize >= points.len()))
    {
        return Err(ExportError::Invalid {
            field: "triangles".into(),
            what: format!("{t:?} refers past the {} points", points.len()),
        });
    }
    let polys = connectivity(triangles.iter().map(|t| t.as_slice()));
    let cells: Vec<Array> = ints
        .into_iter()
        .map(|(f, v)| array(f, Values::I32(v)))
        .chain(floats.into_iter().map(|(f, v)| array(f, Values::F64(v))))
        .collect();
    let d = poly_data(legend, points, None, polys, &cells);
    write_file(path, |w| d.write(w))
}

fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A path relative to the directory of the index file, with `/`
/// separators, as `.vtm` and `.pvd` files want.
fn relative(index: &Path, file: &Path) -> String {
    let dir = index.parent().unwrap_or(Path::new(""));
    let rel = file.strip_prefix(dir).unwrap_or(file);
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

/// Writes an index file: `root` element, one `DataSet` per file (named,
/// path relative to the index's directory when below it) with the extra
/// attributes `attrs(i)`.
fn write_index(
    path: &Path,
    vtk_type: &str,
    version: &str,
    root: &str,
    files: &[(String, PathBuf)],
    attrs: impl Fn(usize) -> String,
) -> Result<PathBuf, ExportError> {
    let mut x = format!("<?xml version=\"1.0\"?>\n<VTKFile type=\"{vtk_type}\" version=\"{version}\" byte_order=\"LittleEndian\">\n  <{root}>\n");
    for (i, (name, file)) in files.iter().enumerate() {
        x.push_str(&format!(
            "    <DataSet {} name=\"{}\" file=\"{}\"/>\n",
            attrs(i),
            xml_attr(name),
            xml_attr(&relative(path, file))
        ));
    }
    x.push_str(&format!("  </{root}>\n</VTKFile>\n"));
    write_file(path, |w| w.write_all(x.as_bytes()))
}

/// Writes a `.vtm` multiblock file whose blocks are the files given (named
/// datasets, paths relative to the `.vtm`'s directory when below it).
///
/// ```
/// use std::path::PathBuf;
/// use terrane::io::vtk_xml::write_vtm;
/// let dir = std::env::temp_dir().join(format!("terrane-vtm-doc-{}", std::process::id()));
/// let vtm = dir.join("model.vtm");
/// write_vtm(&vtm, &[("faults".into(), dir.join("model/faults.vtp"))]).unwrap();
/// let text = std::fs::read_to_string(&vtm).unwrap();
/// assert!(text.contains("file=\"model/faults.vtp\""));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_vtm(path: &Path, blocks: &[(String, PathBuf)]) -> Result<PathBuf, ExportError> {
    write_index(
        path,
        "vtkMultiBlockDataSet",
        "1.0",
        "vtkMultiBlockDataSet",
        blocks,
        |i| format!("index=\"{i}\""),
    )
}

/// Writes a `.pvd` collection: one `DataSet` per file, `part` numbered in
/// order, all at `timestep` 0 (a run's outputs, not a time series).
pub fn write_pvd(path: &Path, parts: &[(String, PathBuf)]) -> Result<PathBuf, ExportError> {
    write_index(path, "Collection", "0.1", "Collection", parts, |i| {
        format!("timestep=\"0\" part=\"{i}\"")
    })
}

/// How [`write_grouped`] indexes its per-kind files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grouping {
    /// A `.vtm` multiblock.
    Multiblock,
    /// A `.pvd` collection.
    Collection,
}

/// Writes one `.vtp` per kind of surface present (`interfaces`, `faults`,
/// `box`, `dangling`) into the directory `<stem>/` next to `index`, then
/// the index file (`.vtm` or `.pvd`) referencing them: in ParaView each
/// kind is a block that can be shown, hidden and coloured on its own.
/// An `index` without an extension gets the grouping's (`out` →
/// `out.vtm`, pieces in `out/`). All or nothing: when a write fails, the
/// pieces already written (and the directory, if this call made it) are
/// removed. Returns every file written, the index last.
///
/// ```
/// use terrane::io::export::SurfaceExport;
/// use terrane::io::vtk_xml::{write_grouped, Grouping};
/// # let dir = std::env::temp_dir().join(format!("terrane-doc-vtm-{}", std::process::id()));
/// # std::fs::create_dir_all(&dir).unwrap();
/// let s = SurfaceExport::default();
/// let files = write_grouped(&dir.join("view"), &s, Grouping::Multiblock).unwrap();
/// assert_eq!(files.last().unwrap(), &dir.join("view.vtm"));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn write_grouped(
    index: &Path,
    s: &SurfaceExport,
    grouping: Grouping,
) -> Result<Vec<PathBuf>, ExportError> {
    s.check()?;
    let ext = match grouping {
        Grouping::Multiblock => "vtm",
        Grouping::Collection => "pvd",
    };
    let index = if index.extension().is_none() {
        index.with_extension(ext)
    } else {
        index.to_path_buf()
    };
    let io = |file: &Path, source| ExportError::Io {
        file: file.display().to_string(),
        source,
    };
    if index.is_dir() {
        return Err(io(
            &index,
            std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                format!("is a directory; name the .{ext} file to write"),
            ),
        ));
    }
    let stem = index
        .file_stem()
        .map(|x| x.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    let dir = index.with_file_name(&stem);
    let made_dir = !dir.exists();
    let mut written = Vec::new();
    let result = (|| {
        let mut blocks = Vec::new();
        for (kind, name) in [
            (SurfaceKind::Interface, "interfaces"),
            (SurfaceKind::Fault, "faults"),
            (SurfaceKind::Dangling, "dangling"),
            (SurfaceKind::Box, "box"),
        ] {
            let keep: Vec<usize> = (0..s.len()).filter(|&i| s.kinds[i] == kind).collect();
            if keep.is_empty() {
                continue;
            }
            let p = write_vtp(&dir.join(format!("{name}.vtp")), &s.subset(&keep))?;
            blocks.push((name.to_string(), p.clone()));
            written.push(p);
        }
        written.push(match grouping {
            Grouping::Multiblock => write_vtm(&index, &blocks)?,
            Grouping::Collection => write_pvd(&index, &blocks)?,
        });
        Ok(())
    })();
    if let Err(e) = result {
        for p in &written {
            let _ = std::fs::remove_file(p);
        }
        if made_dir {
            let _ = std::fs::remove_dir(&dir);
        }
        return Err(e);
    }
    Ok(written)
}
