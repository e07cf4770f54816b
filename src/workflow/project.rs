//! A project — observations, formations, discretisation options and the
//! model box — and the one way to build its model
//! ([`Project::build`]): sites → Voronoi reconstruction → validation →
//! optional smoothing under a stated failure policy.

use std::path::Path;

use super::error::Error;
use super::model::Model;
use crate::data::{GeoData, LengthUnit};
use crate::delaunay::Backend;
use crate::discretize::{self, discretize, Discretization};
use crate::geom::Aabb;
use crate::model_file::ModelFile;
use crate::reconstruct::{reconstruct, Config};
use crate::smooth::{SmoothConfig, SmoothStep};

/// What to do when smoothing ends with a site outside its own region or
/// a self-intersection (the ball rule guarantees neither happens, so it
/// is a defect, but the raw model is still valid).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SmoothingPolicy {
    /// Fail with [`Error::SmoothingRefused`] (the default: a result that
    /// breaks the guarantees is never given silently).
    #[default]
    Refuse,
    /// Keep the valid raw model, with the smoothing report attached
    /// ([`Model::smoothing`], [`Model::is_smoothed`] false).
    KeepRaw,
}

/// Options of [`Project::build`].
///
/// ```
/// let opts = terrane::BuildOptions {
///     smoothing: Some(terrane::smooth::SmoothConfig::default()),
///     ..terrane::BuildOptions::default()
/// };
/// assert_eq!(opts.policy, terrane::SmoothingPolicy::Refuse);
/// ```
#[derive(Clone, Debug, Default)]
pub struct BuildOptions {
    /// Delaunay back end (default: pure Rust).
    pub backend: Backend,
    /// Smooth the formation boundaries with these options (default: no).
    pub smoothing: Option<SmoothConfig>,
    /// What a failed smoothing does.
    pub policy: SmoothingPolicy,
}

/// A stage of [`Project::build_with_progress`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stage {
    /// Discretising the observations into sites.
    Sites,
    /// Reconstructing from `sites` sites.
    Reconstruct {
        /// Sites made.
        sites: usize,
    },
    /// Smoothing (its own steps).
    Smooth(SmoothStep),
}

/// A project: the data, how to discretise them and the model box.
///
/// ```
/// use terrane::{BuildOptions, Project};
/// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/project.toml");
/// let project = Project::open(&path).unwrap();
/// let model = project.build(&BuildOptions::default()).unwrap();
/// assert!(model.topology().topology().num_regions() > 2);
/// ```
#[derive(Clone, Debug)]
pub struct Project {
    name: String,
    crs: Option<String>,
    units: LengthUnit,
    data: GeoData,
    sites: discretize::Config,
    bounds: Option<Aabb>,
    source: String,
}

impl Project {
    /// Reads a project file (`project.toml`) and every data file it names.
    pub fn open(path: &Path) -> Result<Project, Error> {
        let p = crate::io::read_project(path)?;
        Ok(Project {
            name: p.name,
            crs: p.crs,
            units: p.units,
            sites: discretize::Config::from_options(&p.discretize),
            data: p.data,
            bounds: None,
            source: path.display().to_string(),
        })
    }

    /// A project of data in memory, discretised with `sites`.
    pub fn from_data(name: impl Into<String>, data: GeoData, sites: discretize::Config) -> Project {
        let name = name.into();
        Project {
            source: name.clone(),
            name,
            crs: None,
            units: LengthUnit::default(),
            data,
            sites,
            bounds: None,
        }
    }

    /// The same project with the model box `b` (instead of the data's
    /// `[extent]` or the box around the data).
    pub fn with_bounds(mut self, b: Aabb) -> Project {
        self.bounds = Some(b);
        self
    }

    /// The same project with other observations (a realisation of an
    /// ensemble): name, options and box kept.
    pub fn with_data(&self, data: GeoData) -> Project {
        Project {
            name: self.name.clone(),
            crs: self.crs.clone(),
            units: self.units,
            data,
            sites: self.sites.clone(),
            bounds: self.bounds,
            source: self.source.clone(),
        }
    }

    /// The same project with a coordinate reference label.
    pub fn with_crs(mut self, crs: impl Into<String>) -> Project {
        self.crs = Some(crs.into());
        self
    }

    /// The project's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The observations and formations.
    pub fn data(&self) -> &GeoData {
        &self.data
    }

    /// The discretisation options.
    pub fn site_options(&self) -> &discretize::Config {
        &self.sites
    }

    /// The model box: the one given, else the data's `[extent]`, else a
    /// box around the data.
    pub fn bounds(&self) -> Result<Aabb, Error> {
        self.bounds
            .or_else(|| discretize::model_box(&self.data).map(|e| e.bounds))
            .ok_or_else(|| Error::NoBox {
                project: self.source.clone(),
            })
    }

    /// The observations discretised into coloured sites (with the
    /// quality and interpolation reports).
    pub fn sites(&self) -> Result<Discretization, Error> {
        Ok(discretize(&self.data, &self.sites)?)
    }

    /// Builds the model (see the [module docs](self)).
    pub fn build(&self, opts: &BuildOptions) -> Result<Model, Error> {
        self.build_with_progress(opts, &mut |_| {})
    }

    /// [`Project::build`], telling `progress` as each stage starts.
    pub fn build_with_progress(
        &self,
        opts: &BuildOptions,
        progress: &mut dyn FnMut(Stage),
    ) -> Result<Model, Error> {
        let bounds = self.bounds()?;
        let metric = self.sites.metric()?;
        progress(Stage::Sites);
        let d = self.sites()?;
        progress(Stage::Reconstruct {
            sites: d.sites.len(),
        });
        let r = reconstruct(
            &d.sites,
            &d.formations,
            &bounds,
            &Config {
                backend: opts.backend,
                metric,
            },
        )?;
        r.model.validate()?;
        let mut file = ModelFile::new(
            self.name.clone(),
            bounds,
            r.formations.clone(),
            r.model.clone(),
        );
        file.crs = self.crs.clone();
        file.units = self.units;
        file.sites = r.sites.clone();
        file.metric = metric;
        let model = Model::built(file, r, d);
        match &opts.smoothing {
            None => Ok(model),
            Some(cfg) => {
                model.smooth_with_progress(cfg, opts.policy, &mut |s| progress(Stage::Smooth(s)))
            }
        }
    }
}
