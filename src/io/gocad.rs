//! GOCAD ASCII objects: TSurf (triangulated surfaces), PLine (polylines)
//! and VSet (point sets), several objects per file.
//!
//! Handled records: `GOCAD <type> <version>`, `HEADER { name: … }`,
//! `GEOLOGICAL_TYPE`, the `GOCAD_ORIGINAL_COORDINATE_SYSTEM` block with
//! `ZPOSITIVE Depth` (z counted positive downward, flipped here so that z is
//! always elevation), `PROPERTIES`, `TFACE`, `ILINE`, `VRTX`, `PVRTX`,
//! `ATOM`, `PATOM`, `TRGL`, `SEG` and `END`. Other records (`BSTONE`,
//! `BORDER`, property classes, styles) carry no geometry and are skipped.

use glam::DVec3;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use super::error::{GocadError, ReadError};
use crate::data::{TriSurface, ValueError};

/// The GOCAD object types this module reads and writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GocadKind {
    /// Triangulated surface.
    TSurf,
    /// Polyline set.
    PLine,
    /// Vertex set.
    VSet,
}

impl GocadKind {
    fn keyword(self) -> &'static str {
        match self {
            GocadKind::TSurf => "TSurf",
            GocadKind::PLine => "PLine",
            GocadKind::VSet => "VSet",
        }
    }
}

/// One GOCAD object.
///
/// ```
/// use terrane::io::gocad::{read_gocad_str, GocadKind};
/// let ts = "GOCAD TSurf 1\nHEADER {\nname: top\n}\nTFACE\nVRTX 1 0 0 0\nVRTX 2 1 0 0\nVRTX 3 0 1 0\nTRGL 1 2 3\nEND\n";
/// let objs = read_gocad_str("s.ts", ts).unwrap();
/// assert_eq!(objs[0].kind, GocadKind::TSurf);
/// assert_eq!(objs[0].name, "top");
/// assert_eq!(objs[0].triangles, vec![[0, 1, 2]]);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct GocadObject {
    /// TSurf, PLine or VSet.
    pub kind: GocadKind,
    /// `HEADER` name (the file name plus an index when absent).
    pub name: String,
    /// Line of the `GOCAD` header.
    pub line: u64,
    /// `GEOLOGICAL_TYPE` (e.g. `fault`, `boundary`, `top`), if given.
    pub geological_type: Option<String>,
    /// Vertex positions, z as elevation.
    pub vertices: Vec<DVec3>,
    /// Line of each vertex record.
    pub vertex_lines: Vec<u64>,
    /// `PROPERTIES` names.
    pub properties: Vec<String>,
    /// Property values per vertex (`PVRTX`); empty rows for `VRTX`.
    pub vertex_properties: Vec<Vec<f64>>,
    /// TSurf triangles (indices into `vertices`).
    pub triangles: Vec<[u32; 3]>,
    /// PLine polylines (chains of indices into `vertices`).
    pub polylines: Vec<Vec<u32>>,
}

impl GocadObject {
    /// An empty object.
    pub fn new(kind: GocadKind, name: impl Into<String>) -> GocadObject {
        GocadObject {
            kind,
            name: name.into(),
            line: 0,
            geological_type: None,
            vertices: Vec::new(),
            vertex_lines: Vec::new(),
            properties: Vec::new(),
            vertex_properties: Vec::new(),
            triangles: Vec::new(),
            polylines: Vec::new(),
        }
    }

    /// The triangles of a TSurf as a [`TriSurface`].
    pub fn surface(&self) -> TriSurface {
        TriSurface {
            vertices: self.vertices.clone(),
            triangles: self.triangles.clone(),
        }
    }

    /// The value of property `name` at vertex `i` (NaN-free), if any.
    pub fn property(&self, name: &str, i: usize) -> Option<f64> {
        let k = self
            .properties
            .iter()
            .position(|p| p.eq_ignore_ascii_case(name))?;
        self.vertex_properties
            .get(i)?
            .get(k)
            .copied()
            .filter(|v| v.is_finite())
    }
}

/// Reads a GOCAD ASCII file.
pub fn read_gocad(path: &Path) -> Result<Vec<GocadObject>, ReadError> {
    let text = super::error::read_text(path)?;
    Ok(read_gocad_str(&path.display().to_string(), &text)?)
}

struct Parser<'a> {
    file: &'a str,
    obj: GocadObject,
    ids: HashMap<i64, u32>,
    depth_positive: bool,
    in_header: bool,
    /// Segments of the current ILINE, chained when the part ends.
    segments: Vec<(u32, u32)>,
}

impl Parser<'_> {
    fn err_num(&self, line: u64, field: &str, text: &str) -> GocadError {
        GocadError::BadNumber {
            file: self.file.to_string(),
            object: self.obj.name.clone(),
            line,
            field: field.to_string(),
            text: text.to_string(),
        }
    }

    fn need(&self, line: u64, keyword: &str, toks: &[&str], n: usize) -> Result<(), GocadError> {
        if toks.len() < n {
            Err(GocadError::TooFewFields {
                file: self.file.to_string(),
                object: self.obj.name.clone(),
                line,
                keyword: keyword.to_string(),
                expected: n - 1,
                found: toks.len() - 1,
            })
        } else {
            Ok(())
        }
    }

    fn id(&self, line: u64, field: &str, tok: &str) -> Result<i64, GocadError> {
        tok.parse::<i64>()
            .map_err(|_| self.err_num(line, field, tok))
    }

    fn vertex_ref(&self, line: u64, field: &str, tok: &str) -> Result<u32, GocadError> {
        let id = self.id(line, field, tok)?;
        self.ids
            .get(&id)
            .copied()
            .ok_or_else(|| GocadError::MissingVertex {
                file: self.file.to_string(),
                object: self.obj.name.clone(),
                line,
                field: field.to_string(),
                id,
            })
    }

    fn coord(&self, line: u64, field: &str, tok: &str) -> Result<f64, GocadError> {
        let v: f64 = tok.parse().map_err(|_| self.err_num(line, field, tok))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(GocadError::Value {
                file: self.file.to_string(),
                object: self.obj.name.clone(),
                line,
                field: field.to_string(),
                source: ValueError::NotFinite,
            })
        }
    }

    fn define(&mut self, line: u64, id: i64, index: u32) -> Result<(), GocadError> {
        if self.ids.insert(id, index).is_some() {
            return Err(GocadError::DuplicateVertex {
                file: self.file.to_string(),
                object: self.obj.name.clone(),
                line,
                id,
            });
        }
        Ok(())
    }

    fn props(&self, line: u64, toks: &[&str]) -> Result<Vec<f64>, GocadError> {
        toks.iter()
            .enumerate()
            .map(|(k, t)| {
                // Property no-data values are often written as text
                // (`-99999` or `nan`); NaN means "absent" for properties.
                t.parse::<f64>().map_err(|_| {
                    let name = self
                        .obj
                        .properties
                        .get(k)
                        .cloned()
                        .unwrap_or_else(|| format!("property {}", k + 1));
                    self.err_num(line, &name, t)
                })
            })
            .collect()
    }

    fn finish_part(&mut self) {
        let segs = std::mem::take(&mut self.segments);
        self.obj.polylines.extend(chain_segments(&segs));
    }

    fn finish(mut self) -> Result<GocadObject, GocadError> {
        self.finish_part();
        if self.depth_positive {
            for v in &mut self.obj.vertices {
                v.z = -v.z;
            }
        }
        let missing = match self.obj.kind {
            GocadKind::TSurf if self.obj.triangles.is_empty() => Some("triangles (TRGL)"),
            GocadKind::PLine if self.obj.polylines.is_empty() => Some("segments (SEG)"),
            GocadKind::VSet if self.obj.vertices.is_empty() => Some("vertices (VRTX)"),
            _ => None,
        };
        if let Some(what) = missing {
            return Err(GocadError::NoGeometry {
                file: self.file.to_string(),
                object: self.obj.name.clone(),
                line: self.obj.line,
                what: what.to_string(),
            });
        }
        Ok(self.obj)
    }
}

/// Orders the segments of one `ILINE` into polylines: walks from each
/// endpoint (a vertex of degree ≠ 2) in order of first appearance, then
/// closes the remaining cycles. Branching lines split into several chains.
fn chain_segments(segs: &[(u32, u32)]) -> Vec<Vec<u32>> {
    let mut adj: HashMap<u32, Vec<(u32, usize)>> = HashMap::new();
    let mut order = Vec::new();
    for (k, &(a, b)) in segs.iter().enumerate() {
        for (p, q) in [(a, b), (b, a)] {
            let e = adj.entry(p).or_default();
            if e.is_empty() {
                order.push(p);
            }
            e.push((q, k));
        }
    }
    let mut used = vec![false; segs.len()];
    let mut out = Vec::new();
    let walk = |start: u32, used: &mut Vec<bool>| -> Option<Vec<u32>> {
        let mut chain = vec![start];
        let mut cur = start;
        while let Some(&(next, k)) = adj[&cur].iter().find(|&&(_, k)| !used[k]) {
            used[k] = true;
            chain.push(next);
            cur = next;
            if adj[&cur].len() != 2 {
                break;
            }
        }
        (chain.len() > 1).then_some(chain)
    };
    for &v in &order {
        if adj[&v].len() != 2 {
            while let Some(c) = walk(v, &mut used) {
                out.push(c);
            }
        }
    }
    for &v in &order {
        while let Some(c) = walk(v, &mut used) {
            out.push(c);
        }
    }
    out
}

/// Reads GOCAD ASCII text.
pub fn read_gocad_str(file: &str, text: &str) -> Result<Vec<GocadObject>, GocadError> {
    let mut objects = Vec::new();
    let mut cur: Option<Parser> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = i as u64 + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let toks: Vec<&str> = l.split_whitespace().collect();
        let key = toks[0];
        if key == "GOCAD" {
            if let Some(p) = cur.take() {
                objects.push(p.finish()?);
            }
            let kind_name = toks.get(1).copied().unwrap_or("");
            let kind = match kind_name.to_ascii_lowercase().as_str() {
                "tsurf" => GocadKind::TSurf,
                "pline" => GocadKind::PLine,
                "vset" => GocadKind::VSet,
                _ => {
                    return Err(GocadError::Unsupported {
                        file: file.to_string(),
                        line,
                        kind: kind_name.to_string(),
                    })
                }
            };
            let mut obj =
                GocadObject::new(kind, format!("{}#{}", kind.keyword(), objects.len() + 1));
            obj.line = line;
            cur = Some(Parser {
                file,
                obj,
                ids: HashMap::new(),
                depth_positive: false,
                in_header: false,
                segments: Vec::new(),
            });
            continue;
        }
        let Some(p) = cur.as_mut() else {
            return Err(GocadError::OutsideObject {
                file: file.to_string(),
                line,
                keyword: key.chars().take(40).collect(),
            });
        };
        if p.in_header {
            if l.starts_with('}') {
                p.in_header = false;
            } else {
                header_entry(p, l.trim_end_matches('}'));
                if l.ends_with('}') {
                    p.in_header = false;
                }
            }
            continue;
        }
        match key {
            "HEADER" => {
                // `HEADER {` opens a block; `HEADER {name:x}` is one line.
                let rest = l["HEADER".len()..].trim().trim_start_matches('{');
                if let Some(inner) = rest.strip_suffix('}') {
                    header_entry(p, inner);
                } else {
                    header_entry(p, rest);
                    p.in_header = true;
                }
            }
            "ZPOSITIVE" => {
                p.depth_positive = toks.get(1).is_some_and(|t| t.eq_ignore_ascii_case("depth"));
            }
            "GEOLOGICAL_TYPE" => {
                p.obj.geological_type = toks.get(1).map(|s| s.to_string());
            }
            "PROPERTIES" => {
                p.obj.properties = toks[1..].iter().map(|s| s.to_string()).collect();
            }
            "TFACE" | "ILINE" => p.finish_part(),
            "VRTX" | "PVRTX" => {
                p.need(line, key, &toks, 5)?;
                let id = p.id(line, &format!("{key} id"), toks[1])?;
                let v = DVec3::new(
                    p.coord(line, "x", toks[2])?,
                    p.coord(line, "y", toks[3])?,
                    p.coord(line, "z", toks[4])?,
                );
                let props = if key == "PVRTX" {
                    p.props(line, &toks[5..])?
                } else {
                    Vec::new()
                };
                let index = p.obj.vertices.len() as u32;
                p.define(line, id, index)?;
                p.obj.vertices.push(v);
                p.obj.vertex_lines.push(line);
                p.obj.vertex_properties.push(props);
            }
            "ATOM" | "PATOM" => {
                // An atom is a second id for an existing vertex (GOCAD uses
                // them on TFACE borders); sharing the index keeps the
                // surface connected.
                p.need(line, key, &toks, 3)?;
                let id = p.id(line, &format!("{key} id"), toks[1])?;
                let target = p.vertex_ref(line, &format!("{key} vertex"), toks[2])?;
                p.define(line, id, target)?;
            }
            "TRGL" => {
                p.need(line, key, &toks, 4)?;
                let mut t = [0u32; 3];
                for (k, slot) in t.iter_mut().enumerate() {
                    *slot = p.vertex_ref(line, &format!("TRGL vertex {}", k + 1), toks[k + 1])?;
                }
                p.obj.triangles.push(t);
            }
            "SEG" => {
                p.need(line, key, &toks, 3)?;
                let a = p.vertex_ref(line, "SEG vertex 1", toks[1])?;
                let b = p.vertex_ref(line, "SEG vertex 2", toks[2])?;
                p.segments.push((a, b));
            }
            "END" => {
                if let Some(p) = cur.take() {
                    objects.push(p.finish()?);
                }
            }
            _ => {}
        }
    }
    if let Some(p) = cur.take() {
        // Tolerate a missing final END: several exporters omit it.
        objects.push(p.finish()?);
    }
    if objects.is_empty() {
        return Err(GocadError::Empty {
            file: file.to_string(),
        });
    }
    Ok(objects)
}

fn header_entry(p: &mut Parser, entry: &str) {
    if let Some((k, v)) = entry.split_once(':') {
        if k.trim()
            .trim_start_matches('*')
            .eq_ignore_ascii_case("name")
        {
            let v = v.trim().trim_matches('"').trim();
            if !v.is_empty() {
                p.obj.name = v.to_string();
            }
        }
    }
}

/// Writes GOCAD objects as ASCII text. Coordinates are printed in Rust's
/// shortest round-trip form, so [`read_gocad_str`] gives back the same
/// doubles; z is written as elevation (`ZPOSITIVE Elevation`).
///
/// ```
/// use terrane::data::TriSurface;
/// use terrane::io::gocad::{read_gocad_str, write_tsurf};
/// use glam::DVec3;
/// let s = TriSurface { vertices: vec![DVec3::ZERO, DVec3::X, DVec3::new(0.1, 0.7, -3.25)], triangles: vec![[0, 1, 2]] };
/// let text = write_tsurf("base", &s);
/// let back = read_gocad_str("b.ts", &text).unwrap();
/// assert_eq!(back[0].surface(), s);
/// ```
pub fn write_gocad(objects: &[GocadObject]) -> String {
    let mut out = String::new();
    for o in objects {
        let _ = writeln!(out, "GOCAD {} 1", o.kind.keyword());
        let _ = writeln!(out, "HEADER {{\nname:{}\n}}", o.name);
        if let Some(t) = &o.geological_type {
            let _ = writeln!(out, "GEOLOGICAL_TYPE {t}");
        }
        out.push_str(
            "GOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME Default\nAXIS_NAME \"X\" \"Y\" \"Z\"\nZPOSITIVE Elevation\nEND_ORIGINAL_COORDINATE_SYSTEM\n",
        );
        let has_props = !o.properties.is_empty();
        if has_props {
            let _ = writeln!(out, "PROPERTIES {}", o.properties.join(" "));
        }
        let vertex = |out: &mut String, i: usize| {
            let v = o.vertices[i];
            let props = o
                .vertex_properties
                .get(i)
                .filter(|p| has_props && !p.is_empty());
            match props {
                Some(ps) => {
                    let _ = write!(out, "PVRTX {} {} {} {}", i + 1, v.x, v.y, v.z);
                    for p in ps {
                        let _ = write!(out, " {p}");
                    }
                    out.push('\n');
                }
                None => {
                    let _ = writeln!(out, "VRTX {} {} {} {}", i + 1, v.x, v.y, v.z);
                }
            }
        };
        match o.kind {
            GocadKind::TSurf => {
                out.push_str("TFACE\n");
                for i in 0..o.vertices.len() {
                    vertex(&mut out, i);
                }
                for t in &o.triangles {
                    let _ = writeln!(out, "TRGL {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
                }
            }
            GocadKind::PLine => {
                // Vertex ids are global to the object, so each ILINE may
                // refer to any vertex; all vertices go in the first part.
                for (k, line) in o.polylines.iter().enumerate() {
                    out.push_str("ILINE\n");
                    if k == 0 {
                        for i in 0..o.vertices.len() {
                            vertex(&mut out, i);
                        }
                    }
                    for w in line.windows(2) {
                        let _ = writeln!(out, "SEG {} {}", w[0] + 1, w[1] + 1);
                    }
                }
            }
            GocadKind::VSet => {
                for i in 0..o.vertices.len() {
                    vertex(&mut out, i);
                }
            }
        }
        out.push_str("END\n");
    }
    out
}

/// Writes one triangulated surface as a GOCAD TSurf.
pub fn write_tsurf(name: &str, surface: &TriSurface) -> String {
    let mut o = GocadObject::new(GocadKind::TSurf, name);
    o.vertices = surface.vertices.clone();
    o.triangles = surface.triangles.clone();
    write_gocad(&[o])
}

/// One TSurf per object of a surface export ([`SurfaceExport::groups`]):
/// named `formationA__formationB` (see there), `GEOLOGICAL_TYPE fault`
/// for faults and `boundary` otherwise, polygons ear-clipped into
/// triangles, vertices numbered per object.
///
/// [`SurfaceExport::groups`]: super::export::SurfaceExport::groups
pub fn surface_objects(s: &super::export::SurfaceExport) -> Vec<GocadObject> {
    let tris = s.triangles();
    let mut by_polygon: Vec<Vec<[u32; 3]>> = vec![Vec::new(); s.len()];
    for (t, i) in tris {
        by_polygon[i].push(t);
    }
    s.groups()
        .into_iter()
        .map(|g| {
            let mut o =
                GocadObject::new(GocadKind::TSurf, g.name.replace(char::is_whitespace, "_"));
            o.geological_type = Some(
                if g.kind.is_fault() {
                    "fault"
                } else {
                    "boundary"
                }
                .into(),
            );
            let mut map: HashMap<u32, u32> = HashMap::new();
            for &i in &g.polygons {
                for t in &by_polygon[i] {
                    let t = t.map(|p| {
                        *map.entry(p).or_insert_with(|| {
                            o.vertices.push(s.points[p as usize]);
                            o.vertices.len() as u32 - 1
                        })
                    });
                    o.triangles.push(t);
                }
            }
            o
        })
        .collect()
}

/// Writes the TSurfs of [`surface_objects`]: all in the file `path`, or
/// with `per_object` one `<name>.ts` per object in the directory `path`.
/// Returns the files written.
///
/// ```
/// # use glam::DVec3;
/// use terrane::io::export::{Legend, SurfaceExport, SurfaceKind};
/// use terrane::io::gocad::{read_gocad, write_gocad_surfaces};
/// let s = SurfaceExport {
///     points: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::ONE],
///     polygons: vec![vec![0, 1, 3, 2]], faces: vec![0], regions: vec![[2, 1]],
///     formations: vec![[1, 0]], kinds: vec![SurfaceKind::Interface],
///     legend: Legend { names: vec!["lower".into(), "upper".into()], colors: vec![] },
/// };
/// let path = std::env::temp_dir().join(format!("terrane-ts-doc-{}.ts", std::process::id()));
/// write_gocad_surfaces(&path, &s, false).unwrap();
/// let back = read_gocad(&path).unwrap();
/// assert_eq!((back[0].name.as_str(), back[0].triangles.len()), ("lower__upper", 2));
/// assert_eq!(back[0].geological_type.as_deref(), Some("boundary"));
/// # std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_gocad_surfaces(
    path: &Path,
    s: &super::export::SurfaceExport,
    per_object: bool,
) -> Result<Vec<std::path::PathBuf>, super::export::ExportError> {
    s.check()?;
    write_objects(path, &surface_objects(s), "ts", per_object, write_gocad)
}

fn write_objects<T>(
    path: &Path,
    objects: &[T],
    ext: &str,
    per_object: bool,
    text: impl Fn(&[T]) -> String,
) -> Result<Vec<std::path::PathBuf>, super::export::ExportError>
where
    T: Named,
{
    use std::io::Write as _;
    let write = |p: &Path, t: String| super::export::write_file(p, |w| w.write_all(t.as_bytes()));
    if per_object {
        objects
            .iter()
            .map(|o| {
                let name = format!("{}.{ext}", super::export::file_safe(o.name()));
                write(&path.join(name), text(std::slice::from_ref(o)))
            })
            .collect()
    } else {
        Ok(vec![write(path, text(objects))?])
    }
}

trait Named {
    fn name(&self) -> &str;
}

impl Named for GocadObject {
    fn name(&self) -> &str {
        &self.name
    }
}

/// One PLine per trace of a surface export on its box
/// ([`SurfaceExport::traces`]): segments chained into polylines, vertices
/// numbered per object, `GEOLOGICAL_TYPE` as for the surfaces.
///
/// [`SurfaceExport::traces`]: super::export::SurfaceExport::traces
pub fn trace_objects(s: &super::export::SurfaceExport) -> Vec<GocadObject> {
    s.traces()
        .into_iter()
        .map(|t| {
            let mut o =
                GocadObject::new(GocadKind::PLine, t.name.replace(char::is_whitespace, "_"));
            o.geological_type = Some(
                if t.kind.is_fault() {
                    "fault"
                } else {
                    "boundary"
                }
                .into(),
            );
            let mut map: HashMap<u32, u32> = HashMap::new();
            let segs: Vec<(u32, u32)> = t
                .segments
                .iter()
                .map(|seg| {
                    let [a, b] = seg.map(|p| {
                        *map.entry(p).or_insert_with(|| {
                            o.vertices.push(s.points[p as usize]);
                            o.vertices.len() as u32 - 1
                        })
                    });
                    (a, b)
                })
                .collect();
            o.polylines = chain_segments(&segs);
            o
        })
        .collect()
}

/// Writes the PLines of [`trace_objects`] like [`write_gocad_surfaces`]
/// (`.pl` files); writes nothing and returns no file when the model has
/// no trace.
pub fn write_gocad_traces(
    path: &Path,
    s: &super::export::SurfaceExport,
    per_object: bool,
) -> Result<Vec<std::path::PathBuf>, super::export::ExportError> {
    s.check()?;
    let objects = trace_objects(s);
    if objects.is_empty() {
        return Ok(Vec::new());
    }
    write_objects(path, &objects, "pl", per_object, write_gocad)
}

/// An exact section as GOCAD objects: one TSurf per formation (its
/// polygons triangulated, world coordinates) and one PLine per pair of
/// formations in contact (`formationA__formationB`, `GEOLOGICAL_TYPE
/// fault` for faults).
pub fn section_objects(
    s: &super::section_export::SectionExport,
) -> (Vec<GocadObject>, Vec<GocadObject>) {
    let (points, tris) = s.triangles();
    let mut surfaces: Vec<(i32, GocadObject, HashMap<u32, u32>)> = Vec::new();
    for (t, k) in tris {
        let f = s.pieces[k].formation;
        let at = match surfaces.iter().position(|x| x.0 == f) {
            Some(i) => i,
            None => {
                let name = format!("{}__{}", s.name, s.legend.name(f));
                let mut o =
                    GocadObject::new(GocadKind::TSurf, name.replace(char::is_whitespace, "_"));
                o.geological_type = Some("boundary".into());
                surfaces.push((f, o, HashMap::new()));
                surfaces.len() - 1
            }
        };
        let (_, o, map) = &mut surfaces[at];
        let tri = t.map(|p| {
            *map.entry(p).or_insert_with(|| {
                o.vertices.push(points[p as usize]);
                o.vertices.len() as u32 - 1
            })
        });
        o.triangles.push(tri);
    }
    let lines = s
        .contact_groups()
        .into_iter()
        .map(|(name, kind, members)| {
            let mut o = GocadObject::new(GocadKind::PLine, name.replace(char::is_whitespace, "_"));
            o.geological_type = Some(if kind.is_fault() { "fault" } else { "boundary" }.into());
            // Ends shared bit for bit are one vertex.
            let mut map: HashMap<[u64; 3], u32> = HashMap::new();
            let segs: Vec<(u32, u32)> = members
                .iter()
                .map(|&i| {
                    let [a, b] = s.contacts[i].world.map(|p| {
                        let key = p.to_array().map(f64::to_bits);
                        *map.entry(key).or_insert_with(|| {
                            o.vertices.push(p);
                            o.vertices.len() as u32 - 1
                        })
                    });
                    (a, b)
                })
                .collect();
            o.polylines = chain_segments(&segs);
            o
        })
        .collect();
    (surfaces.into_iter().map(|x| x.1).collect(), lines)
}

/// Writes [`section_objects`]: the TSurfs at `path` (`.ts`) and the
/// PLines beside it (`<stem>.pl`, when there are contacts). Returns the
/// files written.
pub fn write_gocad_section(
    path: &Path,
    s: &super::section_export::SectionExport,
) -> Result<Vec<std::path::PathBuf>, super::export::ExportError> {
    let (surfaces, lines) = section_objects(s);
    let mut out = write_objects(path, &surfaces, "ts", false, write_gocad)?;
    if !lines.is_empty() {
        let pl = super::grid_export::sibling(path, ".pl");
        match write_objects(&pl, &lines, "pl", false, write_gocad) {
            Ok(p) => out.extend(p),
            Err(e) => {
                for p in &out {
                    let _ = std::fs::remove_file(p);
                }
                return Err(e);
            }
        }
    }
    Ok(out)
}

/// One GOCAD TSolid: a named set of tetrahedra (`TETRA`, 1-based ids of
/// its `VRTX` records).
#[derive(Clone, Debug, PartialEq)]
pub struct TSolid {
    /// `HEADER` name.
    pub name: String,
    /// Vertex positions.
    pub vertices: Vec<DVec3>,
    /// Tetrahedra (indices into `vertices`).
    pub tetrahedra: Vec<[u32; 4]>,
    /// The model region the tetrahedra fill.
    pub region: u32,
}

impl Named for TSolid {
    fn name(&self) -> &str {
        &self.name
    }
}

/// One TSolid per region of a tetrahedral mesh, named
/// `<formation>_region<r>`.
pub fn volume_objects(v: &super::export::VolumeExport) -> Vec<TSolid> {
    let mut by_region: std::collections::BTreeMap<u32, Vec<usize>> = Default::default();
    for (i, &r) in v.regions.iter().enumerate() {
        by_region.entry(r).or_default().push(i);
    }
    by_region
        .into_iter()
        .map(|(r, tets)| {
            let f = v.formations[tets[0]];
            let mut o = TSolid {
                name: format!("{}_region{r}", v.legend.name(f)).replace(char::is_whitespace, "_"),
                vertices: Vec::new(),
                tetrahedra: Vec::new(),
                region: r,
            };
            let mut map: HashMap<u32, u32> = HashMap::new();
            for i in tets {
                let t = v.tets[i].map(|p| {
                    *map.entry(p).or_insert_with(|| {
                        o.vertices.push(v.points[p as usize]);
                        o.vertices.len() as u32 - 1
                    })
                });
                o.tetrahedra.push(t);
            }
            o
        })
        .collect()
}

/// GOCAD ASCII text of TSolids (`GOCAD TSolid 1`, `TVOLUME`, `VRTX`,
/// `TETRA`, `END`), z as elevation.
///
/// ```
/// use glam::DVec3;
/// use terrane::io::gocad::{tsolid_text, TSolid};
/// let s = TSolid { name: "granite".into(), vertices: vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z], tetrahedra: vec![[0, 1, 2, 3]], region: 1 };
/// let t = tsolid_text(&[s]);
/// assert!(t.contains("TETRA 1 2 3 4"));
/// ```
pub fn tsolid_text(solids: &[TSolid]) -> String {
    let mut out = String::new();
    for s in solids {
        let _ = writeln!(out, "GOCAD TSolid 1\nHEADER {{\nname:{}\n}}", s.name);
        out.push_str(
            "GOCAD_ORIGINAL_COORDINATE_SYSTEM\nNAME Default\nAXIS_NAME \"X\" \"Y\" \"Z\"\nZPOSITIVE Elevation\nEND_ORIGINAL_COORDINATE_SYSTEM\n",
        );
        out.push_str("TVOLUME\n");
        for (i, v) in s.vertices.iter().enumerate() {
            let _ = writeln!(out, "VRTX {} {} {} {}", i + 1, v.x, v.y, v.z);
        }
        for t in &s.tetrahedra {
            let _ = writeln!(
                out,
                "TETRA {} {} {} {}",
                t[0] + 1,
                t[1] + 1,
                t[2] + 1,
                t[3] + 1
            );
        }
        out.push_str("END\n");
    }
    out
}

/// Writes the TSolids of [`volume_objects`] to one file, or with
/// `per_object` one `<name>.so` per region in the directory `path`.
pub fn write_gocad_volume(
    path: &Path,
    v: &super::export::VolumeExport,
    per_object: bool,
) -> Result<Vec<std::path::PathBuf>, super::export::ExportError> {
    v.check()?;
    write_objects(path, &volume_objects(v), "so", per_object, tsolid_text)
}
