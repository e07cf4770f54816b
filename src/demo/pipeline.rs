//! The whole pipeline on the built-in Cadomian-style data set
//! ([`super::cadomian`]): observations → sites → Voronoi
//! reconstruction → validated Radial Edge model → point-location check →
//! smoothed boundaries (unless switched off) → remeshed boundaries
//! (unless switched off: [`Remeshing`]) → gravity anomaly → files (native
//! model, VTU boundary, GOCAD TSurfs, gravity CSV and PNG map, overview
//! PNG of the geological map and a section).
//!
//! ```no_run
//! use terrane::delaunay::Backend;
//! use terrane::demo::pipeline::{run, Options};
//! let out = std::env::temp_dir().join("terrane-demo");
//! use terrane::demo::pipeline::Remeshing;
//! let opts = Options {
//!     resolution: 4000.0,
//!     backend: Backend::Pure,
//!     smooth: Some(20),
//!     remesh: Remeshing::FromResolution,
//! };
//! let report = run(&out, &opts).unwrap();
//! assert_eq!(report.sites_honoured, 1.0);
//! println!("{report}");
//! ```

use super::cadomian;
use crate::delaunay::Backend;
use crate::gravity::map::{write_png, MapGrid, Palette};
use crate::gravity::model::model_field;
use crate::gravity::observed::write_table;
use crate::gravity::stations::StationGrid;
use crate::gravity::GravityError;
use crate::io::export::{ExportError, SurfaceExport};
use crate::model_file::{save_model_dir, ModelFile, NativeError, NativeFormat};
use crate::reconstruct::Reconstruction;
use crate::smooth::SmoothStep;
use crate::topology::TopologyError;
use crate::workflow::{BuildOptions, Project, SmoothingPolicy, Stage};
use std::fmt;
use std::path::{Path, PathBuf};
use std::time::Instant;
use thiserror::Error;

/// Reference density of the gravity anomaly (kg/m³).
pub const REFERENCE_DENSITY: f64 = crate::gravity::DEFAULT_REFERENCE_DENSITY;

/// Options of a demo run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Sampling step of the synthetic observations (m).
    pub resolution: f64,
    /// Delaunay back end.
    pub backend: Backend,
    /// Smooth the formation boundaries before gravity and exports
    /// ([`crate::smooth`]) with at most this many sweeps (default
    /// [`DEMO_SWEEPS`]); `None` keeps the raw Voronoi boundaries.
    pub smooth: Option<usize>,
    /// Remesh every face before gravity and exports ([`crate::remesh`]):
    /// a clean boundary for meshers and exports (default
    /// [`Remeshing::FromResolution`]).
    pub remesh: Remeshing,
}

/// Whether and to what edge length the demo remeshes its boundary.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Remeshing {
    /// Keep the smoothed (or raw) triangles.
    Off,
    /// Edges of [`Remeshing::edge`]: the sampling step, at most a
    /// fortieth of the box diagonal.
    FromResolution,
    /// Edges of this length (m).
    Edge(f64),
}

impl Remeshing {
    /// The target edge length for a demo at `resolution` in `bounds`, if
    /// any. From the resolution: the data resolve nothing finer than
    /// their sampling step, and no coarser edge keeps thin units: the
    /// 4000 m demo remeshed to 4000 m edges had 42% of its edges in the
    /// target's band and lost 48% of a formation's volume; at a fortieth
    /// of its diagonal (1 175 m) it keeps them.
    ///
    /// ```
    /// use terrane::demo::pipeline::Remeshing;
    /// use terrane::geom::Aabb;
    /// use glam::DVec3;
    /// let b = Aabb { min: DVec3::ZERO, max: DVec3::new(40_000.0, 30_000.0, 0.0) };
    /// assert_eq!(Remeshing::FromResolution.edge(500.0, &b), Some(500.0));
    /// assert_eq!(Remeshing::FromResolution.edge(4000.0, &b), Some(1250.0));
    /// assert_eq!(Remeshing::Off.edge(500.0, &b), None);
    /// ```
    pub fn edge(&self, resolution: f64, bounds: &crate::geom::Aabb) -> Option<f64> {
        match *self {
            Remeshing::Off => None,
            Remeshing::FromResolution => {
                Some(resolution.min((bounds.max - bounds.min).length() / 40.0))
            }
            Remeshing::Edge(l) => Some(l),
        }
    }
}

/// The demo's sweep limit. The total displacement of a sweep falls about
/// tenfold within the first ten sweeps and then decays slowly (long-wave
/// diffusion), so 30 sweeps give most of the smoothing in about ten
/// seconds at the default resolution, where the library default (200)
/// takes a minute or more.
pub const DEMO_SWEEPS: usize = 30;

impl Default for Options {
    fn default() -> Options {
        Options {
            resolution: cadomian::DEFAULT_RESOLUTION,
            backend: Backend::Pure,
            smooth: Some(DEMO_SWEEPS),
            remesh: Remeshing::FromResolution,
        }
    }
}

/// Why a demo run failed.
#[derive(Debug, Error)]
pub enum PipelineError {
    /// The model does not validate.
    #[error("the demo model is invalid: {0}")]
    Invalid(#[from] TopologyError),
    /// Saving the model.
    #[error(transparent)]
    Save(#[from] NativeError),
    /// Exports.
    #[error(transparent)]
    Export(#[from] ExportError),
    /// Gravity.
    #[error(transparent)]
    Gravity(#[from] GravityError),
    /// Building the model (sites, reconstruction, smoothing).
    #[error(transparent)]
    Build(Box<crate::workflow::Error>),
    /// Pictures.
    #[error(transparent)]
    Picture(#[from] crate::section::SectionError),
    /// The model's faces cannot be prepared for point location.
    #[error(transparent)]
    Query(#[from] crate::query::QueryError),
    /// The output directory.
    #[error("{dir}: cannot create the output directory: {source}")]
    Dir {
        /// The directory.
        dir: String,
        /// Why.
        source: std::io::Error,
    },
}

impl From<crate::workflow::Error> for PipelineError {
    fn from(e: crate::workflow::Error) -> PipelineError {
        PipelineError::Build(Box::new(e))
    }
}

/// What a demo run produced.
pub struct PipelineReport {
    /// The model and its summary.
    pub reconstruction: std::sync::Arc<Reconstruction>,
    /// Number of sites.
    pub sites: usize,
    /// Of which generated between the data by the interpolation rule.
    pub interpolated: usize,
    /// Fraction of the sites inside the box whose point location gives
    /// back their own formation (1 = all).
    pub sites_honoured: f64,
    /// Gravity stations and the range of g_z (mGal).
    pub stations: usize,
    /// Minimum and maximum computed g_z (mGal).
    pub gz_range: [f64; 2],
    /// Files written.
    pub files: Vec<PathBuf>,
    /// (stage, seconds).
    pub timings: Vec<(&'static str, f64)>,
    /// The smoothing report, when smoothing ran.
    pub smoothing: Option<crate::smooth::SmoothReport>,
    /// Whether the written model is the smoothed one. A smoothing that
    /// leaves a self-intersection or a site outside its region (which the
    /// untangling is meant to prevent) is not used: the raw boundaries,
    /// which are valid, are written instead and the report says why.
    pub smoothed: bool,
    /// The target edge length of the remeshing, when one was asked for.
    pub remesh_edge: Option<f64>,
    /// The remeshing report, when the written model is remeshed.
    pub remeshing: Option<crate::remesh::RemeshReport>,
    /// Why the remeshing asked for was not used (it failed its checks):
    /// the model is written as it was before it.
    pub remesh_failed: Option<String>,
}

/// Where a demo run is, for a progress display: the stage (`"sites"`,
/// `"model"`, `"locate"`, `"smooth"`, `"remesh"`, `"gravity"`, `"write"`, as in
/// [`PipelineReport::timings`]) and, for stages of known length, the steps
/// done of `total` (sweeps, gravity stations); `total == 0` for the others.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    /// The stage.
    pub stage: &'static str,
    /// Steps done.
    pub done: u64,
    /// Steps in the stage, 0 when unknown.
    pub total: u64,
}

/// The pipeline's rule for a smoothed model: it is used only when it has
/// no self-intersection and every site lies inside its own smoothed
/// region; otherwise the raw boundaries, which are valid, are kept.
pub fn smoothing_usable(rep: &crate::smooth::SmoothReport) -> bool {
    rep.guarantees_hold()
}

/// The model the demo builds from `data`: discretised with `sites`,
/// reconstructed on `opts.backend` in the data's box (the demo box when it
/// has none) and, with `opts.smooth`, smoothed under the same failure rule
/// as [`run`] ([`smoothing_usable`]); not remeshed ([`Options::remesh`]
/// is [`run`]'s). No file is written. This is what the truth measures
/// ([`crate::demo::truth`]) build each variant with.
///
/// ```
/// use terrane::demo::{cadomian, pipeline};
/// let data = cadomian::data(cadomian::SMALL_RESOLUTION);
/// let opts = pipeline::Options { smooth: None, ..pipeline::Options::default() };
/// let m = pipeline::build_model(&data, &cadomian::config(cadomian::SMALL_RESOLUTION), &opts).unwrap();
/// m.validate().unwrap();
/// ```
pub fn build_model(
    data: &crate::data::GeoData,
    sites: &crate::discretize::Config,
    opts: &Options,
) -> Result<crate::topology::Model, PipelineError> {
    Ok(build(data, sites, opts)?.into_file().model)
}

/// [`build_model`] as the saved model, which says whether the smoothing
/// asked for was used ([`crate::workflow::Model::is_smoothed`]: the demo's
/// policy keeps the raw model when smoothing breaks its guarantees).
pub fn build(
    data: &crate::data::GeoData,
    sites: &crate::discretize::Config,
    opts: &Options,
) -> Result<crate::workflow::Model, PipelineError> {
    Ok(project(data, sites).build(&opts.build())?)
}

/// The demo's data as a [`Project`] in its box (the data's, else the
/// demo's), named and referenced like the demo.
fn project(data: &crate::data::GeoData, sites: &crate::discretize::Config) -> Project {
    let bounds = data
        .extent
        .as_ref()
        .map(|e| e.bounds)
        .unwrap_or(cadomian::extent().bounds);
    Project::from_data("Cadomian demo", data.clone(), sites.clone())
        .with_bounds(bounds)
        .with_crs("EPSG:32630")
}

impl Options {
    /// The build options of these demo options: the pipeline's failure
    /// rule for smoothing is [`SmoothingPolicy::KeepRaw`] (the report says
    /// when the raw model was kept, see [`smoothing_usable`]).
    pub fn build(&self) -> BuildOptions {
        BuildOptions {
            backend: self.backend,
            smoothing: self.smooth.map(|sweeps| crate::smooth::SmoothConfig {
                max_sweeps: sweeps,
                // The demo's faults and sections make dense saddles: no
                // fold for the remeshing and the mesher to meet.
                keep_positive: true,
                ..crate::smooth::SmoothConfig::default()
            }),
            policy: SmoothingPolicy::KeepRaw,
        }
    }
}

/// Runs the whole pipeline and writes its outputs into `out`.
pub fn run(out: &Path, opts: &Options) -> Result<PipelineReport, PipelineError> {
    run_with_progress(out, opts, &mut |_| {})
}

/// [`run`], telling `progress` when each stage starts and how far the
/// long ones (smoothing sweeps, gravity stations) are.
pub fn run_with_progress(
    out: &Path,
    opts: &Options,
    progress: &mut dyn FnMut(Step),
) -> Result<PipelineReport, PipelineError> {
    let mut stage =
        |stage: &'static str, done: u64, total: u64| progress(Step { stage, done, total });
    let mut timings = Vec::new();
    let mut clock = Instant::now();
    let mut lap = |name: &'static str, timings: &mut Vec<(&'static str, f64)>| {
        timings.push((name, clock.elapsed().as_secs_f64()));
        clock = Instant::now();
    };
    std::fs::create_dir_all(out).map_err(|source| PipelineError::Dir {
        dir: out.display().to_string(),
        source,
    })?;
    let data = cadomian::data(opts.resolution);
    let project = project(&data, &cadomian::config(opts.resolution));
    let bounds = project.bounds()?;
    let built = project.build_with_progress(&opts.build(), &mut |s| match s {
        Stage::Sites => stage("sites", 0, 0),
        Stage::Reconstruct { .. } => {
            lap("sites", &mut timings);
            stage("model", 0, 0);
        }
        Stage::Smooth(SmoothStep::Sweep { done, limit, .. }) => {
            if done == 1 {
                lap("model", &mut timings);
            }
            stage("smooth", done as u64, limit as u64)
        }
        Stage::Smooth(_) => {}
    })?;
    lap(
        if opts.smooth.is_some() {
            "smooth"
        } else {
            "model"
        },
        &mut timings,
    );
    let r = built.shared_reconstruction().ok_or_else(|| {
        PipelineError::from(crate::workflow::Error::NotRebuildable {
            model: "Cadomian demo".into(),
            why: "the built model kept no reconstruction".into(),
        })
    })?;
    let (smoothing, smoothed) = (built.smoothing().cloned(), built.is_smoothed());
    let (mut remeshing, mut remesh_failed) = (None, None);
    let remesh_edge = opts.remesh.edge(opts.resolution, &bounds);
    let built = match remesh_edge {
        None => built,
        Some(edge) => {
            stage("remesh", 0, 0);
            let done = match built.remesh(&crate::remesh::RemeshConfig::new(edge)) {
                Ok((m, rep)) => {
                    remeshing = Some(rep);
                    m
                }
                // Like a smoothing that breaks its guarantees: the model
                // as it was is valid, and the report says why.
                Err(e) => {
                    remesh_failed = Some(e.to_string());
                    built
                }
            };
            lap("remesh", &mut timings);
            done
        }
    };
    let model = built.into_file().model;

    // Point location of the sites on the raw cells (the model written may
    // be the smoothed one; its own check is the smoothing report's).
    stage("locate", 0, 0);
    let used: Vec<usize> = (0..r.sites.len())
        .filter(|&i| r.site_region[i].is_some())
        .collect();
    let pts: Vec<_> = used.iter().map(|&i| r.sites[i].position).collect();
    let found = r.locate_many(&pts);
    let ok = used
        .iter()
        .zip(&found)
        .filter(|(&i, l)| l.map(|l| Some(l.formation)) == Some(r.site_formation[i]))
        .count();
    let sites_honoured = if used.is_empty() {
        1.0
    } else {
        ok as f64 / used.len() as f64
    };
    lap("locate", &mut timings);

    // Gravity on a grid 100 m above the highest point of the box.
    let b = &bounds;
    let grid = StationGrid::spanning([b.min.x, b.min.y], [b.max.x, b.max.y], [41, 25])?;
    let stations = grid.at_height(b.max.z + 100.0);
    // Direct evaluation: the per-face cache of `ModelGravity` (for edits)
    // would hold one vector per face and station, gigabytes once smoothed.
    stage("gravity", 0, stations.len() as u64);
    let gz: Vec<f64> = model_field(
        &model,
        &r.formations,
        REFERENCE_DENSITY,
        &stations,
        &mut |done, total| stage("gravity", done as u64, total as u64),
    )?
    .iter()
    .map(crate::gravity::Field::gz)
    .collect();
    lap("gravity", &mut timings);

    stage("write", 0, 0);
    let mut files = Vec::new();
    let mut file = ModelFile::new("Cadomian demo", bounds, r.formations.clone(), model);
    file.crs = Some("EPSG:32630".into());
    file.sites = r.sites.clone();
    files.push(save_model_dir(out, &file, NativeFormat::Binary)?);
    let surfaces = SurfaceExport::from_model(&file.model, &r.formations)?;
    files.push(crate::io::vtk_xml::write_vtu_surfaces(
        &out.join("boundary.vtu"),
        &surfaces,
    )?);
    files.extend(crate::io::gocad::write_gocad_surfaces(
        &out.join("interfaces.ts"),
        &surfaces,
        false,
    )?);
    let csv = out.join("gravity.csv");
    write_table(&csv, &stations, &gz, None)?;
    files.push(csv);
    let png = out.join("gravity.png");
    let map = MapGrid::new(grid, gz.clone())?;
    write_png(
        &png,
        &map,
        "Computed gravity anomaly",
        "mGal",
        Palette::Sequential,
    )?;
    files.push(png);
    let overview = out.join("overview.png");
    // The picture of the model written (smoothed when it was smoothed).
    let loc = crate::query::ModelLocator::new(&file.model, &r.formations, &bounds)?;
    crate::section::write_png(
        &overview,
        &crate::section::overview(&loc, &file.model, 640)?,
    )?;
    files.push(overview);
    lap("write", &mut timings);
    let lo = gz.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = gz.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok(PipelineReport {
        sites: r.sites.len(),
        interpolated: r
            .sites
            .iter()
            .filter(|s| s.rule == crate::discretize::Rule::Interpolated)
            .count(),
        reconstruction: r,
        sites_honoured,
        stations: stations.len(),
        gz_range: [lo, hi],
        files,
        timings,
        smoothing,
        smoothed,
        remesh_edge,
        remeshing,
        remesh_failed,
    })
}

impl fmt::Display for PipelineReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let r = &self.reconstruction;
        writeln!(
            f,
            "Cadomian demo: {} sites ({} interpolated between the data), back end {}",
            self.sites,
            self.interpolated,
            r.backend.name()
        )?;
        writeln!(
            f,
            "{:<32} {:>8} {:>14} {:>7}",
            "formation", "regions", "volume (km³)", "%"
        )?;
        for (id, fm) in r.formations.iter() {
            let regs: Vec<_> = r
                .report
                .regions
                .iter()
                .filter(|x| x.formation == id)
                .collect();
            if regs.is_empty() {
                continue;
            }
            let v: f64 = regs.iter().map(|x| x.volume).sum();
            writeln!(
                f,
                "{:<32} {:>8} {:>14.3} {:>6.2}%",
                fm.name,
                regs.len(),
                v / 1e9,
                100.0 * v / r.report.box_volume
            )?;
        }
        let e = &r.report.euler;
        writeln!(
            f,
            "faces: {} contacts, {} fault ({} dangling), {} box; V - E + F - C = {}; topology valid",
            r.report.contact_faces,
            r.report.fault_faces,
            r.report.dangling_faces,
            r.report.box_faces,
            e.box_characteristic()
        )?;
        writeln!(
            f,
            "sites honoured by point location: {:.2}%",
            100.0 * self.sites_honoured
        )?;
        if let Some(s) = &self.smoothing {
            writeln!(
                f,
                "smoothed: {} sweeps, sites inside their smoothed region {}/{}, {} self-intersections, {} folds, curvature deviation {:.3e} -> {:.3e}",
                s.sweeps,
                s.sites_honoured,
                s.sites_tested,
                s.self_intersections,
                s.folds,
                s.before.curvature_deviation,
                s.after.curvature_deviation
            )?;
            writeln!(
                f,
                "roughness: mean dihedral {:.2}° -> {:.2}°, largest region volume change {:.2}%",
                s.before.mean_dihedral.to_degrees(),
                s.after.mean_dihedral.to_degrees(),
                100.0 * s.max_volume_change()
            )?;
            if !self.smoothed {
                writeln!(
                    f,
                    "the smoothed boundaries are not used (self-intersections or sites outside): the files hold the raw ones"
                )?;
            }
        }
        if let (Some(r), Some(edge)) = (&self.remeshing, self.remesh_edge) {
            writeln!(
                f,
                "remeshed to {:.0} m edges: {} -> {} triangles, {:.1}% of edges within [4/5, 4/3] of the target, distance to the input {:.1} m (tolerance {:.1} m), sites inside {}/{}",
                edge,
                r.input_triangles,
                r.triangles,
                100.0 * r.in_band,
                r.hausdorff,
                r.tolerance,
                r.sites_tested - r.sites_outside,
                r.sites_tested
            )?;
        }
        if let Some(why) = &self.remesh_failed {
            writeln!(
                f,
                "not remeshed (the files hold the boundary before it): {why}"
            )?;
        }
        writeln!(
            f,
            "gravity: {} stations, g_z from {:.3} to {:.3} mGal (reference {REFERENCE_DENSITY} kg/m³)",
            self.stations, self.gz_range[0], self.gz_range[1]
        )?;
        let t: Vec<String> = self
            .timings
            .iter()
            .map(|(n, s)| format!("{n} {s:.2} s"))
            .collect();
        writeln!(f, "timings: {}", t.join(", "))?;
        for p in &self.files {
            writeln!(f, "wrote {}", p.display())?;
        }
        Ok(())
    }
}
