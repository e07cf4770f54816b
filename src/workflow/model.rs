//! A model as saved: its boundary representation (raw Voronoi or
//! smoothed), formation table, sites, box and metric, and every query on
//! it — point location, sections and the map, gravity — answered from
//! that boundary, so that what is asked of a model is what is saved.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use glam::DVec3;

use super::error::Error;
use super::project::SmoothingPolicy;
use crate::data::FormationTable;
use crate::discretize::Discretization;
use crate::geom::Aabb;
use crate::gravity::Field;
use crate::io::export::SurfaceExport;
use crate::model_file::{self, ModelFile, NativeFormat};
use crate::picture::Image;
use crate::query::{Location, ModelLocator};
use crate::reconstruct::{reconstruct, Config, Reconstruction};
use crate::section::{SectionOptions, SectionPlane};
use crate::smooth::{SmoothConfig, SmoothReport, SmoothStep};

/// A geological model: what [`crate::Project::build`] makes, what
/// [`Model::save`] writes and [`Model::load`] reads back.
///
/// ```
/// use glam::DVec3;
/// use terrane::{BuildOptions, Model, Project};
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/project.toml");
/// let model = Project::open(&path).unwrap().build(&BuildOptions::default()).unwrap();
/// let c = model.bounds().center();
/// let found = model.locate(&[c, c + DVec3::splat(1e7)]).unwrap();
/// assert!(found[0].is_some() && found[1].is_none());
/// # let dir = std::env::temp_dir().join(format!("terrane-doc-model-{}", std::process::id()));
/// let saved = model.save(&dir, terrane::model_file::NativeFormat::Binary).unwrap();
/// let back = Model::load(&saved).unwrap();
/// assert_eq!(back.locate(&[c]).unwrap(), found[..1]);
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub struct Model {
    file: ModelFile,
    /// The raw reconstruction, when this model was built (not loaded)
    /// here: smoothing starts from it without a rebuild.
    raw: Option<Arc<Reconstruction>>,
    /// The discretisation's reports, when built here.
    sites: Option<Arc<Discretization>>,
    smoothing: Option<SmoothReport>,
    smoothed: bool,
    locator: OnceLock<ModelLocator>,
    /// What the queries see when a fault is switched off
    /// ([`crate::ops::activation::active_view`]); `None` when every fault
    /// is active and the stored model is the view.
    view: OnceLock<Option<crate::topology::Model>>,
}

impl Model {
    /// A freshly built raw model.
    pub(crate) fn built(file: ModelFile, raw: Reconstruction, sites: Discretization) -> Model {
        Model {
            file,
            raw: Some(Arc::new(raw)),
            sites: Some(Arc::new(sites)),
            smoothing: None,
            smoothed: false,
            locator: OnceLock::new(),
            view: OnceLock::new(),
        }
    }

    /// A model of a model file's contents.
    pub fn from_file(file: ModelFile) -> Model {
        Model {
            file,
            raw: None,
            sites: None,
            smoothing: None,
            smoothed: false,
            locator: OnceLock::new(),
            view: OnceLock::new(),
        }
    }

    /// Reads a model directory (holding `model.json` or `model.bin`) or a
    /// model file.
    pub fn load(path: &Path) -> Result<Model, Error> {
        Ok(Model::from_file(model_file::load_model_dir(path)?))
    }

    /// Writes the model file into the directory `dir` (made if needed)
    /// in `format`, atomically; returns its path.
    pub fn save(&self, dir: &Path, format: NativeFormat) -> Result<PathBuf, Error> {
        Ok(model_file::save_model_dir(dir, &self.file, format)?)
    }

    /// Writes the boundary's faces as a VTK XML unstructured grid (cell
    /// data: regions, formations, kinds) at `path`.
    pub fn write_vtu(&self, path: &Path) -> Result<PathBuf, Error> {
        let s = SurfaceExport::from_model(&self.file.model, &self.file.formations)?;
        Ok(crate::io::vtk_xml::write_vtu_surfaces(path, &s)?)
    }

    /// The model file's contents (read only: the locator, the raw
    /// reconstruction and the reports stay those of this model).
    pub fn file(&self) -> &ModelFile {
        &self.file
    }

    /// The model file, given up (to edit it, then [`Model::from_file`]).
    pub fn into_file(self) -> ModelFile {
        self.file
    }

    /// The boundary representation.
    pub fn topology(&self) -> &crate::topology::Model {
        &self.file.model
    }

    /// The formation table.
    pub fn formations(&self) -> &FormationTable {
        &self.file.formations
    }

    /// The model box.
    pub fn bounds(&self) -> Aabb {
        self.file.bounds
    }

    /// The raw reconstruction, when the model was built in this process.
    pub fn reconstruction(&self) -> Option<&Reconstruction> {
        self.raw.as_deref()
    }

    /// The raw reconstruction, shared (for the demo's report).
    pub(crate) fn shared_reconstruction(&self) -> Option<Arc<Reconstruction>> {
        self.raw.clone()
    }

    /// The sites and their reports, when the model was built here.
    pub fn discretization(&self) -> Option<&Discretization> {
        self.sites.as_deref()
    }

    /// The report of the smoothing that made (or was refused for) this
    /// model.
    pub fn smoothing(&self) -> Option<&SmoothReport> {
        self.smoothing.as_ref()
    }

    /// Whether the boundary is the smoothed one.
    pub fn is_smoothed(&self) -> bool {
        self.smoothed
    }

    /// The raw reconstruction: kept, or rebuilt from the saved sites on
    /// the pure back end.
    fn raw_reconstruction(&self) -> Result<Arc<Reconstruction>, Error> {
        match &self.raw {
            Some(r) => Ok(r.clone()),
            None => Ok(Arc::new(self.rebuild(crate::delaunay::Backend::Pure)?)),
        }
    }

    /// The same model keeping its raw reconstruction rebuilt from the
    /// saved sites on `backend` (smoothing needs it; a model built in this
    /// process has it already). Fails when the file holds no sites or the
    /// rebuilt partition is not the saved one (an edited model).
    pub fn rebuilt(mut self, backend: crate::delaunay::Backend) -> Result<Model, Error> {
        if self.raw.is_none() {
            self.raw = Some(Arc::new(self.rebuild(backend)?));
        }
        Ok(self)
    }

    fn rebuild(&self, backend: crate::delaunay::Backend) -> Result<Reconstruction, Error> {
        let f = &self.file;
        let not = |why: &str| Error::NotRebuildable {
            model: f.name.clone(),
            why: why.to_string(),
        };
        if f.sites.is_empty() {
            return Err(not("the model file holds no sites"));
        }
        if let Some(last) = f.edits.last() {
            return Err(not(&format!(
                "it was edited since it was built (last: `{last}`), and a rebuild from its sites would drop the edits; smooth before editing"
            )));
        }
        let r = reconstruct(
            &f.sites,
            &f.formations,
            &f.bounds,
            &Config {
                backend,
                metric: f.metric,
            },
        )?;
        let same = r.model.topology.num_regions() == f.model.topology.num_regions()
            && r.model
                .topology
                .regions()
                .all(|g| r.model.formation(g) == f.model.formation(g));
        if !same {
            return Err(not(
                "its regions are not those of its sites' Voronoi reconstruction (edited model?)",
            ));
        }
        Ok(r)
    }

    /// The model with its formation boundaries smoothed inside the
    /// Delaunay balls (Courrioux et al. 2001, §3.3), always from the raw
    /// reconstruction (kept, or rebuilt from the saved sites). A result
    /// with a site outside its region or a self-intersection is refused
    /// or replaced by the raw model, as `policy` says.
    pub fn smooth(&self, cfg: &SmoothConfig, policy: SmoothingPolicy) -> Result<Model, Error> {
        self.smooth_with_progress(cfg, policy, &mut |_| {})
    }

    /// [`Model::smooth`], telling `progress` after every sweep and stage.
    pub fn smooth_with_progress(
        &self,
        cfg: &SmoothConfig,
        policy: SmoothingPolicy,
        progress: &mut dyn FnMut(SmoothStep),
    ) -> Result<Model, Error> {
        let r = self.raw_reconstruction()?;
        let (m, rep) = crate::smooth::smooth_with_progress(&r, cfg, progress)?;
        let usable = rep.guarantees_hold();
        if !usable && policy == SmoothingPolicy::Refuse {
            return Err(Error::SmoothingRefused {
                honoured: rep.sites_honoured,
                tested: rep.sites_tested,
                self_intersections: rep.self_intersections,
            });
        }
        let mut file = self.file.clone();
        file.model = if usable { m } else { r.model.clone() };
        Ok(Model {
            file,
            raw: self.raw.clone(),
            sites: self.sites.clone(),
            smoothing: Some(rep),
            smoothed: usable,
            locator: OnceLock::new(),
            view: OnceLock::new(),
        })
    }

    /// The model with every face remeshed to edges of `cfg.edge`
    /// ([`crate::remesh`]), every site that is inside its formation here
    /// still inside it; recorded as an edit (`remesh L`), so the result is
    /// no longer rebuilt from its sites. Meshes are dropped.
    ///
    /// ```
    /// use terrane::{BuildOptions, Project};
    /// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/project.toml");
    /// let model = Project::open(&path).unwrap().build(&BuildOptions::default()).unwrap();
    /// let edge = (model.bounds().max - model.bounds().min).length() / 10.0;
    /// let mut cfg = terrane::remesh::RemeshConfig::new(edge);
    /// (cfg.rounds, cfg.refinements) = (2, 0);
    /// match model.remesh(&cfg) {
    ///     Ok((remeshed, report)) => {
    ///         assert_eq!(remeshed.file().edits().len(), 1);
    ///         assert_eq!(report.sites_outside, 0);
    ///     }
    ///     // A raw Voronoi boundary may be too rough for so few rounds.
    ///     Err(e) => assert!(e.to_string().contains("not faithful")),
    /// }
    /// ```
    pub fn remesh(
        &self,
        cfg: &crate::remesh::RemeshConfig,
    ) -> Result<(Model, crate::remesh::RemeshReport), Error> {
        let m = &self.file.model;
        let o = m.geometry().origin;
        let sites: Vec<(DVec3, crate::data::FormationId)> = self
            .file
            .sites
            .iter()
            .map(|s| (s.position - o, s.formation))
            .collect();
        let mut cfg = cfg.clone();
        if cfg.air.is_none() {
            cfg.air = self.formations().exterior();
        }
        let (out, report) = crate::remesh::remesh(m, &sites, &cfg)?;
        let file = self
            .file
            .clone()
            .edited(out, format!("remesh {}", cfg.edge))?;
        Ok((Model::from_file(file), report))
    }

    /// The model the queries answer on: the stored boundary, or, when a
    /// fault is switched off, the view in which it no longer separates
    /// regions of one formation (computed once).
    pub fn active(&self) -> Result<&crate::topology::Model, Error> {
        if let Some(v) = self.view.get() {
            return Ok(v.as_ref().unwrap_or(&self.file.model));
        }
        let v = match crate::ops::activation::active_view(&self.file.model)? {
            std::borrow::Cow::Borrowed(_) => None,
            std::borrow::Cow::Owned(m) => Some(m),
        };
        Ok(self
            .view
            .get_or_init(|| v)
            .as_ref()
            .unwrap_or(&self.file.model))
    }

    /// Point location on the model's faces, prepared once.
    pub fn locator(&self) -> Result<&ModelLocator, Error> {
        if let Some(l) = self.locator.get() {
            return Ok(l);
        }
        let l = ModelLocator::new(self.active()?, &self.file.formations, &self.file.bounds)?;
        Ok(self.locator.get_or_init(|| l))
    }

    /// The region and formation at each point (world coordinates; `None`
    /// outside the box): exact, on the faces of this model.
    pub fn locate(&self, points: &[DVec3]) -> Result<Vec<Option<Location>>, Error> {
        Ok(self.locator()?.locate(points))
    }

    /// The grid `spec` labelled from this model's faces (region and
    /// formation at each cell centre, optionally volume fractions): one
    /// vertical ray per column of cells.
    pub fn grid(
        &self,
        spec: &crate::grid::GridSpec,
        opts: &crate::grid::LabelOptions,
    ) -> Result<crate::grid::Grid, Error> {
        Ok(crate::grid::label(self.locator()?, spec, opts)?)
    }

    /// The exact section of this model's faces by `plane`: region
    /// polygons (with holes) and contact segments in the section's own
    /// coordinates.
    pub fn cut(&self, plane: &SectionPlane) -> Result<crate::section::Section, Error> {
        Ok(plane.cut(self.active()?, self.locator()?)?)
    }

    /// A picture of a vertical section or horizontal slice.
    pub fn section(&self, plane: &SectionPlane, opts: &SectionOptions) -> Result<Image, Error> {
        Ok(crate::section::render(
            self.locator()?,
            self.active()?,
            plane,
            opts,
        )?)
    }

    /// The geological map (the formation at the top of the rock).
    pub fn map(&self, opts: &SectionOptions) -> Result<Image, Error> {
        Ok(crate::section::geological_map(self.locator()?, opts)?)
    }

    /// The overview picture: the map above a section through the centre.
    pub fn overview(&self, width: u32) -> Result<Image, Error> {
        Ok(crate::section::overview(
            self.locator()?,
            self.active()?,
            width,
        )?)
    }

    /// The stations of a layout over the model's box; a `ground:` layout
    /// stands on this model's exact top of rock.
    pub fn stations(
        &self,
        spec: &crate::gravity::stations::StationSpec,
        default_z: f64,
    ) -> Result<(Vec<DVec3>, Option<crate::gravity::stations::StationGrid>), Error> {
        let loc = self.locator()?;
        let ground = |xy: &[glam::DVec2]| {
            Some(
                loc.top_of_rock(xy)
                    .into_iter()
                    .map(|t| t.map(|(z, _)| z))
                    .collect(),
            )
        };
        Ok(spec.stations_on(&self.file.bounds, default_z, &ground)?)
    }

    /// The gravity field of the model's density contrasts against
    /// `reference` (kg/m³) at `stations` (world coordinates), exact for
    /// its polyhedral regions.
    pub fn gravity(&self, reference: f64, stations: &[DVec3]) -> Result<Vec<Field>, Error> {
        Ok(crate::gravity::model::model_field(
            self.active()?,
            &self.file.formations,
            reference,
            stations,
            &mut |_, _| {},
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gravity::stations::StationSpec;
    use crate::query::locate::tests::layered;

    #[test]
    fn ground_stations_stand_on_the_top_of_the_rock() {
        for with_air in [true, false] {
            let (r, _, z0) = layered(with_air);
            let file = ModelFile::new("layers", r.bounds, r.formations.clone(), r.model.clone());
            let model = Model::from_file(file);
            let spec = StationSpec::Ground {
                counts: [6, 5],
                clearance: 2.0,
            };
            let (st, grid) = model.stations(&spec, 0.0).unwrap();
            assert_eq!(st.len(), 30);
            assert!(grid.is_some());
            // With air the ground is the flat air contact at z0 + 100;
            // without, the rock reaches the box top.
            let want = if with_air { z0 + 100.0 } else { r.bounds.max.z } + 2.0;
            for s in &st {
                assert!((s.z - want).abs() < 1e-9, "{s} (want z = {want})");
            }
        }
        // Without the model the layout is refused with a clear message.
        let (r, _, _) = layered(true);
        let e = StationSpec::Ground {
            counts: [2, 2],
            clearance: 1.0,
        }
        .stations(&r.bounds, 0.0)
        .unwrap_err();
        assert!(e.to_string().contains("need the model"), "{e}");
    }
}
