//! The TOML project file: formations, data sources and the model extent.
//! Every key is documented in `docs/project-file.md`.
//!
//! ```
//! use terrane::io::project::read_project_str;
//! let toml = r#"
//! [project]
//! name = "demo"
//! crs = "EPSG:2154"
//! [[formations]]
//! name = "Cover"
//! [[formations]]
//! name = "Granite"
//! density = 2650.0
//! "#;
//! let p = read_project_str("demo.toml", toml, std::path::Path::new(".")).unwrap();
//! assert_eq!(p.data.formations.len(), 2);
//! assert_eq!(p.crs.as_deref(), Some("EPSG:2154"));
//! ```

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::Spanned;

use super::error::{GocadError, ProjectError, ReadError};
use super::loopstructural::LoopConfig;
use crate::data::{
    check_azimuth, Contact, Formation, FormationId, FormationKind, FormationTable, GeoData,
    InterpretedSurface, LengthUnit, ModelExtent, PointKind, PointObservation, Provenance, Rgb,
    SourceId, SourceInfo, Support, SurfaceKind, Trace, TraceDip, TraceKind, TriSurface, ValueError,
};
use crate::geom::Aabb;
use crate::terrain::Backend;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProjectFile {
    project: Option<ProjectTable>,
    extent: Option<Spanned<ExtentTable>>,
    #[serde(default)]
    formations: Vec<Spanned<FormationTableEntry>>,
    #[serde(default)]
    sources: Vec<Spanned<SourceTable>>,
    discretize: Option<Spanned<DiscretizeTable>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DiscretizeTable {
    step: Option<Spanned<f64>>,
    delta: Option<Spanned<f64>>,
    adaptive: Option<bool>,
    max_refinements: Option<u32>,
    k: Option<Spanned<i64>>,
    conflict_tolerance: Option<Spanned<f64>>,
    exterior_step: Option<Spanned<f64>>,
    exterior: Option<bool>,
    interpolate: Option<bool>,
    interpolation_nodes: Option<Spanned<i64>>,
    anisotropy: Option<Spanned<AnisotropyTable>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct AnisotropyTable {
    azimuth: f64,
    dip: f64,
    ratio: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProjectTable {
    name: Option<String>,
    crs: Option<Spanned<String>>,
    units: Option<LengthUnit>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExtentTable {
    min: Option<Spanned<[f64; 3]>>,
    max: Option<Spanned<[f64; 3]>>,
    margin: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FormationTableEntry {
    name: Spanned<String>,
    color: Option<Spanned<toml::Value>>,
    density: Option<Spanned<f64>>,
    density_sd: Option<Spanned<f64>>,
    age: Option<i64>,
    series: Option<Spanned<String>>,
    #[serde(default)]
    kind: FormationKind,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "kebab-case")]
enum Format {
    Gempy,
    Loopstructural,
    Gocad,
    Obj,
    Drillholes,
    Asc,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "kebab-case")]
enum Role {
    Interface,
    Fault,
    Topography,
    ContactTrace,
    FaultTrace,
    Points,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "kebab-case")]
enum SupportKind {
    Map,
    Section,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "kebab-case")]
enum DecimateChoice {
    Native,
    Pure,
    None,
}

#[derive(Deserialize, Clone, Copy, PartialEq, Eq, Debug)]
#[serde(rename_all = "kebab-case")]
enum Direction {
    Up,
    Down,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SourceTable {
    format: Spanned<Format>,
    path: Option<Spanned<String>>,
    step: Option<Spanned<f64>>,
    uncertainty: Option<Spanned<f64>>,
    delta: Option<Spanned<f64>>,
    adaptive: Option<bool>,
    k: Option<Spanned<i64>>,
    // Ensembles
    kappa: Option<Spanned<f64>>,
    shift: Option<Spanned<f64>>,
    // GOCAD / OBJ / ASC
    role: Option<Spanned<Role>>,
    above: Option<Spanned<String>>,
    below: Option<Spanned<String>>,
    formation: Option<Spanned<String>>,
    objects: Option<Vec<String>>,
    support: Option<Spanned<SupportKind>>,
    section: Option<Spanned<[[f64; 2]; 2]>>,
    drape: Option<bool>,
    // ASC
    tolerance: Option<Spanned<f64>>,
    decimate: Option<Spanned<DecimateChoice>>,
    // Drill holes
    collars: Option<Spanned<String>>,
    surveys: Option<Spanned<String>>,
    intervals: Option<Spanned<String>>,
    // LoopStructural
    feature: Option<String>,
    horizons: Option<Spanned<BTreeMap<String, f64>>>,
    faults: Option<Vec<String>>,
    interfaces: Option<Spanned<BTreeMap<String, String>>>,
    increasing: Option<Direction>,
}

/// A loaded project.
#[derive(Clone, Debug, PartialEq)]
pub struct Project {
    /// `[project] name`.
    pub name: String,
    /// Coordinate reference label.
    pub crs: Option<String>,
    /// Length unit of the coordinates.
    pub units: LengthUnit,
    /// Formations and every observation of every source.
    pub data: GeoData,
    /// The `[discretize]` table.
    pub discretize: crate::data::ProjectOptions,
}

/// Reads a project file and every source it names (paths are relative to
/// the project file's folder).
pub fn read_project(path: &Path) -> Result<Project, ReadError> {
    let text = super::error::read_text(path)?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    read_project_str(&path.display().to_string(), &text, &base)
}

struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
}

impl Ctx<'_> {
    fn line(&self, offset: usize) -> u64 {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count() as u64
            + 1
    }

    fn at<T>(&self, s: &Spanned<T>) -> u64 {
        self.line(s.span().start)
    }

    fn value(&self, line: u64, field: &str, source: ValueError) -> ProjectError {
        ProjectError::Value {
            file: self.file.to_string(),
            line,
            field: field.to_string(),
            source,
        }
    }

    fn invalid(&self, line: u64, field: &str, message: impl Into<String>) -> ProjectError {
        ProjectError::Invalid {
            file: self.file.to_string(),
            line,
            field: field.to_string(),
            message: message.into(),
        }
    }

    fn missing(&self, line: u64, field: &str, context: impl Into<String>) -> ProjectError {
        ProjectError::Missing {
            file: self.file.to_string(),
            line,
            field: field.to_string(),
            context: context.into(),
        }
    }

    fn formation(
        &self,
        t: &FormationTable,
        s: &Spanned<String>,
        field: &str,
    ) -> Result<FormationId, ProjectError> {
        t.resolve(s.get_ref())
            .map_err(|e| self.value(self.at(s), field, e))
    }

    fn positive(&self, s: &Option<Spanned<f64>>, field: &str) -> Result<Option<f64>, ProjectError> {
        match s {
            None => Ok(None),
            Some(v) if *v.get_ref() > 0.0 && v.get_ref().is_finite() => Ok(Some(*v.get_ref())),
            Some(v) => Err(self.value(self.at(v), field, ValueError::NotPositive(*v.get_ref()))),
        }
    }

    /// A PCA neighbour count: an integer of at least 3.
    fn node_count(&self, s: &Option<Spanned<i64>>) -> Result<Option<usize>, ProjectError> {
        match s {
            None => Ok(None),
            Some(v) if (64..=10_000_000).contains(v.get_ref()) => Ok(Some(*v.get_ref() as usize)),
            Some(v) => Err(self.invalid(
                self.at(v),
                "interpolation_nodes",
                format!(
                    "{} grid nodes: use 64 to 10000000 (default 12000; the solve grows faster than the node count)",
                    v.get_ref()
                ),
            )),
        }
    }

    /// An anisotropy the reconstruction can use (axes along the box).
    fn anisotropy(
        &self,
        s: &Option<Spanned<AnisotropyTable>>,
    ) -> Result<Option<crate::geom::Anisotropy>, ProjectError> {
        let Some(t) = s else { return Ok(None) };
        let v = t.get_ref();
        let a = crate::geom::Anisotropy {
            azimuth: if v.azimuth == 360.0 { 0.0 } else { v.azimuth },
            dip: v.dip,
            ratio: v.ratio,
        };
        match crate::geom::Metric::from_anisotropy(&a) {
            Ok(_) => Ok(Some(a)),
            Err(e) => Err(self.invalid(self.at(t), "anisotropy", e.to_string())),
        }
    }

    fn neighbours(&self, s: &Option<Spanned<i64>>) -> Result<Option<usize>, ProjectError> {
        match s {
            None => Ok(None),
            Some(v) if *v.get_ref() >= 3 => Ok(Some(*v.get_ref() as usize)),
            Some(v) => Err(self.invalid(
                self.at(v),
                "k",
                format!(
                    "{} neighbours are too few for a PCA plane fit; use 3 or more (default 12)",
                    v.get_ref()
                ),
            )),
        }
    }
}

/// Reads project text; `base` is the folder source paths are relative to.
pub fn read_project_str(file: &str, text: &str, base: &Path) -> Result<Project, ReadError> {
    let cx = Ctx { file, text };
    if text
        .lines()
        .all(|l| l.trim().is_empty() || l.trim_start().starts_with('#'))
    {
        return Err(ProjectError::Empty {
            file: file.to_string(),
        }
        .into());
    }
    let pf: ProjectFile = toml::from_str(text).map_err(|e| ProjectError::Toml {
        file: file.to_string(),
        line: e.span().map(|s| cx.line(s.start)).unwrap_or(1),
        message: e.message().to_string(),
    })?;
    let (name, crs, units) = match &pf.project {
        Some(p) => {
            if let Some(c) = &p.crs {
                if c.get_ref().trim().is_empty() {
                    return Err(cx
                        .invalid(
                            cx.at(c),
                            "crs",
                            "the CRS label is empty; write e.g. \"EPSG:2154\" or remove the key",
                        )
                        .into());
                }
            }
            (
                p.name.clone().unwrap_or_default(),
                p.crs.as_ref().map(|c| c.get_ref().trim().to_string()),
                p.units.unwrap_or_default(),
            )
        }
        None => (String::new(), None, LengthUnit::default()),
    };

    let mut formations = FormationTable::new();
    for (i, f) in pf.formations.iter().enumerate() {
        let line = cx.at(f);
        let e = f.get_ref();
        let mut fm = Formation::new(e.name.get_ref().trim())
            .with_age(e.age.unwrap_or(i as i64))
            .with_kind(e.kind)
            .with_color(Rgb::palette(i));
        if let Some(c) = &e.color {
            fm.color = parse_color(c.get_ref()).ok_or_else(|| {
                cx.invalid(
                    cx.at(c),
                    "color",
                    "expected \"#rrggbb\" or [r, g, b] with 0–255 integers",
                )
            })?;
        }
        if let Some(d) = &e.density {
            fm.density = Some(*d.get_ref());
        }
        if let Some(d) = &e.density_sd {
            fm.density_sd = Some(*d.get_ref());
        }
        if let Some(sr) = &e.series {
            let name = sr.get_ref().trim();
            if name.is_empty() {
                return Err(cx
                    .invalid(
                        cx.at(sr),
                        "series",
                        "the series name is empty; name the series or remove the key",
                    )
                    .into());
            }
            fm.series = Some(name.to_string());
        }
        formations.insert(fm).map_err(|err| {
            let (l, field) = match &err {
                ValueError::BadDensity(v)
                    if e.density_sd.as_ref().map(|d| *d.get_ref()) == Some(*v) =>
                {
                    (
                        e.density_sd.as_ref().map(|d| cx.at(d)).unwrap_or(line),
                        "density_sd",
                    )
                }
                ValueError::BadDensity(_) => (
                    e.density.as_ref().map(|d| cx.at(d)).unwrap_or(line),
                    "density",
                ),
                _ => (cx.at(&e.name), "name"),
            };
            cx.value(l, field, err)
        })?;
    }

    if let Err(err) = formations.series() {
        // Name the formation where the series comes back.
        let at = match &err {
            ValueError::SplitSeries { formation, .. } => pf
                .formations
                .iter()
                .find(|f| f.get_ref().name.get_ref().trim() == formation)
                .map(|f| {
                    let e = f.get_ref();
                    e.series.as_ref().map_or_else(|| cx.at(f), |s| cx.at(s))
                }),
            _ => None,
        };
        return Err(cx.value(at.unwrap_or(0), "series", err).into());
    }
    let mut data = GeoData {
        formations: formations.clone(),
        ..GeoData::default()
    };
    let mut pending_drape: Vec<usize> = Vec::new();
    for (k, src) in pf.sources.iter().enumerate() {
        let line = cx.at(src);
        let s = src.get_ref();
        let uncertainty = cx.positive(&s.uncertainty, "uncertainty")?.unwrap_or(0.0);
        let step = cx.positive(&s.step, "step")?;
        let delta = cx.positive(&s.delta, "delta")?;
        let k_nb = cx.neighbours(&s.k)?;
        let kappa = cx.positive(&s.kappa, "kappa")?;
        let shift = cx.positive(&s.shift, "shift")?;
        let fmt = *s.format.get_ref();
        let mut drape = false;
        let path_of =
            |p: &Option<Spanned<String>>, field: &str| -> Result<(String, PathBuf), ProjectError> {
                let p = p.as_ref().ok_or_else(|| {
                    cx.missing(line, field, format!("for a `{}` source", fmt_name(fmt)))
                })?;
                Ok((p.get_ref().clone(), base.join(p.get_ref())))
            };
        let mut got = match fmt {
            Format::Gempy => {
                let (_, p) = path_of(&s.path, "path")?;
                super::gempy::read_gempy(&p, &formations)?
            }
            Format::Loopstructural => {
                let (_, p) = path_of(&s.path, "path")?;
                let cfg = loop_config(&cx, s, &formations, line)?;
                super::loopstructural::read_loopstructural(&p, &formations, &cfg)?
            }
            Format::Drillholes => {
                let (_, c) = path_of(&s.collars, "collars")?;
                let (_, i) = path_of(&s.intervals, "intervals")?;
                let sv = match &s.surveys {
                    Some(_) => Some(path_of(&s.surveys, "surveys")?.1),
                    None => None,
                };
                super::drillhole::read_drillholes(&c, sv.as_deref(), &i, &formations)?
            }
            Format::Gocad | Format::Obj | Format::Asc => {
                let (_, p) = path_of(&s.path, "path")?;
                let role_s = s.role.as_ref().ok_or_else(|| {
                    cx.missing(line, "role", format!("for a `{}` source", fmt_name(fmt)))
                })?;
                let role = *role_s.get_ref();
                let shapes = load_shapes(fmt, &p, s, &cx, line)?;
                let mut d = GeoData {
                    formations: formations.clone(),
                    ..GeoData::default()
                };
                build_observations(
                    &cx,
                    s,
                    role,
                    cx.at(role_s),
                    line,
                    &formations,
                    shapes,
                    uncertainty,
                    &mut d,
                )?;
                drape = s.drape.unwrap_or(true)
                    && matches!(role, Role::ContactTrace | Role::FaultTrace)
                    && s.support.as_ref().map(|x| *x.get_ref()) != Some(SupportKind::Section);
                d
            }
        };
        let id = SourceId(k as u32);
        stamp(&mut got, id);
        data.sources.push(SourceInfo {
            path: s
                .path
                .as_ref()
                .or(s.collars.as_ref())
                .map(|p| p.get_ref().clone())
                .unwrap_or_default(),
            format: fmt_name(fmt).to_string(),
            step,
            uncertainty,
            delta,
            adaptive: s.adaptive,
            k: k_nb,
            kappa,
            shift,
        });
        let before = data.traces.len();
        data.append(got);
        if drape {
            pending_drape.extend(before..data.traces.len());
        }
    }

    // Map traces sit on the topography: take their z from it where it
    // covers them, so a trace digitised on a flat map follows the relief.
    if let Some(topo) = data
        .surfaces
        .iter()
        .find(|s| s.kind == SurfaceKind::Topography)
        .map(|s| s.mesh.clone())
    {
        // A topography without triangles was refused by its reader.
        if let Ok(drape) = crate::terrain::Drape::new(&topo) {
            for &t in &pending_drape {
                if let Some(tr) = data.traces.get_mut(t) {
                    for line in tr.polylines.iter_mut() {
                        drape.drape(line);
                    }
                }
            }
        }
    }

    data.extent = extent(&cx, pf.extent.as_ref(), &data, crs.clone())?;
    let discretize = match &pf.discretize {
        None => crate::data::ProjectOptions::default(),
        Some(d) => {
            let d = d.get_ref();
            crate::data::ProjectOptions {
                step: cx.positive(&d.step, "step")?,
                delta: cx.positive(&d.delta, "delta")?,
                adaptive: d.adaptive,
                max_refinements: d.max_refinements,
                k: cx.neighbours(&d.k)?,
                conflict_tolerance: cx.positive(&d.conflict_tolerance, "conflict_tolerance")?,
                exterior_step: cx.positive(&d.exterior_step, "exterior_step")?,
                exterior: d.exterior,
                interpolate: d.interpolate,
                interpolation_nodes: cx.node_count(&d.interpolation_nodes)?,
                anisotropy: cx.anisotropy(&d.anisotropy)?,
            }
        }
    };
    Ok(Project {
        name,
        crs,
        units,
        data,
        discretize,
    })
}

fn fmt_name(f: Format) -> &'static str {
    match f {
        Format::Gempy => "gempy",
        Format::Loopstructural => "loopstructural",
        Format::Gocad => "gocad",
        Format::Obj => "obj",
        Format::Drillholes => "drillholes",
        Format::Asc => "asc",
    }
}

fn parse_color(v: &toml::Value) -> Option<Rgb> {
    match v {
        toml::Value::String(s) => Rgb::parse_hex(s),
        toml::Value::Array(a) if a.len() == 3 => {
            let mut c = [0u8; 3];
            for (slot, x) in c.iter_mut().zip(a) {
                *slot = u8::try_from(x.as_integer()?).ok()?;
            }
            Some(Rgb(c))
        }
        _ => None,
    }
}

fn stamp(d: &mut GeoData, id: SourceId) {
    let set = |p: &mut Provenance| p.source = Some(id);
    d.points.iter_mut().for_each(|x| set(&mut x.provenance));
    d.orientations
        .iter_mut()
        .for_each(|x| set(&mut x.provenance));
    d.tangents.iter_mut().for_each(|x| set(&mut x.provenance));
    for h in &mut d.drill_holes {
        set(&mut h.provenance);
        h.intervals.iter_mut().for_each(|x| set(&mut x.provenance));
    }
    d.traces.iter_mut().for_each(|x| set(&mut x.provenance));
    d.surfaces.iter_mut().for_each(|x| set(&mut x.provenance));
}

fn loop_config(
    cx: &Ctx,
    s: &SourceTable,
    formations: &FormationTable,
    line: u64,
) -> Result<LoopConfig, ProjectError> {
    let mut cfg = LoopConfig {
        feature: s.feature.clone(),
        faults: s.faults.clone().unwrap_or_default(),
        increasing_up: s.increasing.unwrap_or(Direction::Up) == Direction::Up,
        ..LoopConfig::default()
    };
    if let Some(h) = &s.horizons {
        for (name, &v) in h.get_ref() {
            let f = formations
                .resolve(name)
                .map_err(|e| cx.value(cx.at(h), &format!("horizons.{name}"), e))?;
            cfg.horizons.push((f, v));
        }
    }
    if let Some(h) = &s.interfaces {
        for (id, name) in h.get_ref() {
            let n: i64 = id.trim().parse().map_err(|_| {
                cx.invalid(
                    cx.at(h),
                    &format!("interfaces.{id}"),
                    "interface ids are integers",
                )
            })?;
            let f = formations
                .resolve(name)
                .map_err(|e| cx.value(cx.at(h), &format!("interfaces.{id}"), e))?;
            cfg.interfaces.push((n, f));
        }
    }
    cfg.validate(formations).map_err(|m| {
        cx.invalid(
            s.horizons.as_ref().map(|h| cx.at(h)).unwrap_or(line),
            "horizons",
            m,
        )
    })?;
    Ok(cfg)
}

/// Geometry read from a GOCAD, OBJ or ASC source, before roles apply.
enum Shape {
    Surface {
        name: String,
        mesh: TriSurface,
        line: Option<u64>,
    },
    Lines(crate::io::gocad::GocadObject),
    Points(crate::io::gocad::GocadObject),
}

fn load_shapes(
    fmt: Format,
    path: &Path,
    s: &SourceTable,
    cx: &Ctx,
    line: u64,
) -> Result<Vec<Shape>, ReadError> {
    let file = path.display().to_string();
    let wanted = |name: &str| {
        s.objects
            .as_ref()
            .is_none_or(|o| o.iter().any(|x| x == name))
    };
    let mut out = Vec::new();
    match fmt {
        Format::Gocad => {
            for o in super::gocad::read_gocad(path)? {
                if !wanted(&o.name) {
                    continue;
                }
                match o.kind {
                    super::gocad::GocadKind::TSurf => out.push(Shape::Surface {
                        name: o.name.clone(),
                        mesh: o.surface(),
                        line: Some(o.line),
                    }),
                    super::gocad::GocadKind::PLine => out.push(Shape::Lines(o)),
                    super::gocad::GocadKind::VSet => out.push(Shape::Points(o)),
                }
            }
        }
        Format::Obj => {
            for o in super::obj::read_obj(path)? {
                if wanted(&o.name) {
                    out.push(Shape::Surface {
                        name: o.name,
                        mesh: o.mesh,
                        line: None,
                    });
                }
            }
        }
        Format::Asc => {
            let grid = super::asc::read_asc(path)?;
            let mesh = grid
                .triangulate()
                .ok_or_else(|| super::error::GridError::NoTriangles { file: file.clone() })?;
            let tol = cx.positive(&s.tolerance, "tolerance")?;
            let choice = s.decimate.as_ref().map(|d| *d.get_ref());
            let backend = match choice {
                Some(DecimateChoice::None) => None,
                Some(DecimateChoice::Pure) => Some(Backend::Pure),
                Some(DecimateChoice::Native) => {
                    if !crate::NATIVE {
                        let d = s.decimate.as_ref().expect("set");
                        return Err(cx
                            .invalid(cx.at(d), "decimate", "this build has no native back end (built with `pure-rust`); use \"pure\"")
                            .into());
                    }
                    Some(Backend::preferred())
                }
                None => Some(Backend::preferred()),
            };
            let mesh = crate::terrain::simplified(&mesh, tol, backend).map_err(|source| {
                ReadError::Decimate {
                    file: file.clone(),
                    source,
                }
            })?;
            let name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| file.clone());
            out.push(Shape::Surface {
                name,
                mesh,
                line: None,
            });
        }
        _ => unreachable!("only geometry formats reach load_shapes"),
    }
    if out.is_empty() {
        if let Some(o) = &s.objects {
            return Err(cx
                .invalid(line, "objects", format!("none of {o:?} is in {file}"))
                .into());
        }
    }
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn build_observations(
    cx: &Ctx,
    s: &SourceTable,
    role: Role,
    role_line: u64,
    line: u64,
    formations: &FormationTable,
    shapes: Vec<Shape>,
    uncertainty: f64,
    d: &mut GeoData,
) -> Result<(), ReadError> {
    let contact = |what: &str| -> Result<Contact, ProjectError> {
        let a = s
            .above
            .as_ref()
            .ok_or_else(|| cx.missing(line, "above", format!("for role `{what}`")))?;
        let b = s
            .below
            .as_ref()
            .ok_or_else(|| cx.missing(line, "below", format!("for role `{what}`")))?;
        let (fa, fb) = (
            cx.formation(formations, a, "above")?,
            cx.formation(formations, b, "below")?,
        );
        Contact::checked(fa, fb, a.get_ref()).map_err(|e| cx.value(cx.at(b), "below", e))
    };
    let support = match s.support.as_ref().map(|x| *x.get_ref()) {
        None | Some(SupportKind::Map) => Support::Map,
        Some(SupportKind::Section) => {
            let sec = s
                .section
                .as_ref()
                .ok_or_else(|| cx.missing(line, "section", "when support = \"section\""))?;
            let [a, b] = *sec.get_ref();
            if a == b || !a.iter().chain(b.iter()).all(|v| v.is_finite()) {
                return Err(cx
                    .invalid(
                        cx.at(sec),
                        "section",
                        "the two end points must be distinct finite [x, y] pairs",
                    )
                    .into());
            }
            Support::Section {
                start: glam::DVec2::from(a),
                end: glam::DVec2::from(b),
            }
        }
    };
    let file_of = |_n: &str| cx.file.to_string();
    for shape in shapes {
        match (role, shape) {
            (
                Role::Interface | Role::Fault | Role::Topography,
                Shape::Surface {
                    name,
                    mesh,
                    line: l,
                },
            ) => {
                let kind = match role {
                    Role::Interface => SurfaceKind::Interface(contact("interface")?),
                    Role::Fault => SurfaceKind::Fault,
                    _ => SurfaceKind::Topography,
                };
                let src_file = s
                    .path
                    .as_ref()
                    .map(|p| p.get_ref().clone())
                    .unwrap_or_else(|| file_of(&name));
                d.surfaces.push(InterpretedSurface {
                    provenance: Provenance {
                        file: src_file,
                        line: l,
                        object: Some(name.clone()),
                        source: None,
                    },
                    name,
                    kind,
                    mesh,
                });
            }
            (Role::ContactTrace | Role::FaultTrace, Shape::Lines(o)) => {
                let kind = if role == Role::ContactTrace {
                    TraceKind::Contact(contact("contact-trace")?)
                } else {
                    TraceKind::Fault
                };
                let src_file = s
                    .path
                    .as_ref()
                    .map(|p| p.get_ref().clone())
                    .unwrap_or_default();
                let mut polylines = Vec::new();
                let mut dips = Vec::new();
                for chain in &o.polylines {
                    polylines.push(chain.iter().map(|&i| o.vertices[i as usize]).collect());
                    let mut row = Vec::new();
                    for &i in chain {
                        row.push(trace_dip(&o, i as usize, &src_file)?);
                    }
                    dips.push(row);
                }
                d.traces.push(Trace {
                    name: o.name.clone(),
                    kind,
                    support: support.clone(),
                    polylines,
                    dips,
                    uncertainty,
                    provenance: Provenance::object(src_file, o.name.clone(), o.line),
                });
            }
            (Role::Points | Role::Fault, Shape::Points(o)) => {
                let kind = if role == Role::Fault {
                    PointKind::Fault(o.name.clone())
                } else if let Some(f) = &s.formation {
                    PointKind::Inside(cx.formation(formations, f, "formation")?)
                } else if s.above.is_some() || s.below.is_some() {
                    PointKind::Contact(contact("points")?)
                } else {
                    return Err(cx
                        .missing(
                            line,
                            "formation",
                            "(or `above` and `below`) for role `points`",
                        )
                        .into());
                };
                let src_file = s
                    .path
                    .as_ref()
                    .map(|p| p.get_ref().clone())
                    .unwrap_or_default();
                for (i, &p) in o.vertices.iter().enumerate() {
                    d.points.push(PointObservation {
                        position: p,
                        kind: kind.clone(),
                        provenance: Provenance::object(
                            src_file.clone(),
                            o.name.clone(),
                            o.vertex_lines.get(i).copied().unwrap_or(o.line),
                        ),
                    });
                }
            }
            (_, shape) => {
                let what = match shape {
                    Shape::Surface { .. } => "a surface",
                    Shape::Lines(_) => "a polyline set",
                    Shape::Points(_) => "a point set",
                };
                return Err(cx
                    .invalid(
                        role_line,
                        "role",
                        format!(
                            "role `{}` does not apply to {what}; surfaces take interface/fault/topography, PLines contact-trace/fault-trace, VSets points/fault",
                            role_name(role)
                        ),
                    )
                    .into());
            }
        }
    }
    Ok(())
}

fn role_name(r: Role) -> &'static str {
    match r {
        Role::Interface => "interface",
        Role::Fault => "fault",
        Role::Topography => "topography",
        Role::ContactTrace => "contact-trace",
        Role::FaultTrace => "fault-trace",
        Role::Points => "points",
    }
}

/// The dip of trace vertex `i` from its `dip` and `dip_direction` (or
/// `azimuth`) properties, checked.
fn trace_dip(
    o: &crate::io::gocad::GocadObject,
    i: usize,
    file: &str,
) -> Result<Option<TraceDip>, GocadError> {
    let dip = o.property("dip", i);
    let az = o
        .property("dip_direction", i)
        .or_else(|| o.property("dipdir", i))
        .or_else(|| o.property("azimuth", i));
    let line = o.vertex_lines.get(i).copied().unwrap_or(o.line);
    let err = |field: &str, source| GocadError::Value {
        file: file.to_string(),
        object: o.name.clone(),
        line,
        field: field.to_string(),
        source,
    };
    match (dip, az) {
        (Some(d), Some(a)) => {
            if !(0.0..=90.0).contains(&d) {
                return Err(err("dip", ValueError::DipOutOfRange(d)));
            }
            let a = check_azimuth(a).map_err(|e| err("dip_direction", e))?;
            Ok(Some(TraceDip {
                dip: d,
                dip_direction: a,
            }))
        }
        _ => Ok(None),
    }
}

fn extent(
    cx: &Ctx,
    e: Option<&Spanned<ExtentTable>>,
    data: &GeoData,
    crs: Option<String>,
) -> Result<Option<ModelExtent>, ProjectError> {
    let margin = match e.and_then(|e| e.get_ref().margin.as_ref()) {
        Some(m) if *m.get_ref() >= 0.0 && m.get_ref().is_finite() => *m.get_ref(),
        Some(m) => return Err(cx.value(cx.at(m), "margin", ValueError::NotPositive(*m.get_ref()))),
        None => 0.1,
    };
    if let Some(e) = e {
        let t = e.get_ref();
        match (&t.min, &t.max) {
            (Some(lo), Some(hi)) => {
                let (a, b) = (
                    glam::DVec3::from(*lo.get_ref()),
                    glam::DVec3::from(*hi.get_ref()),
                );
                if !a.is_finite() || !b.is_finite() {
                    return Err(cx.value(cx.at(lo), "min", ValueError::NotFinite));
                }
                if !a.cmplt(b).all() {
                    return Err(cx.invalid(
                        cx.at(hi),
                        "max",
                        "every coordinate of `max` must exceed the one of `min`",
                    ));
                }
                return Ok(Some(ModelExtent {
                    bounds: Aabb { min: a, max: b },
                    crs,
                }));
            }
            (Some(lo), None) => return Err(cx.missing(cx.at(lo), "max", "when `min` is given")),
            (None, Some(hi)) => return Err(cx.missing(cx.at(hi), "min", "when `max` is given")),
            (None, None) => {}
        }
    }
    Ok(ModelExtent::around(&data.positions(), margin, crs))
}
