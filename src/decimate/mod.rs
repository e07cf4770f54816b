//! Surface decimation to an error bound, with two back ends.
//!
//! * [`QuadricDecimator`] — pure Rust, always compiled: halfedge collapses
//!   in Garland–Heckbert quadric-error order, each vetoed unless every
//!   original vertex stays within the bound (see [`quadric`]).
//! * `OpenMeshDecimator` — OpenMesh's `DecimaterT` through
//!   `crate::native::openmesh`, in the default `native` build only.
//!
//! Both keep vertices at their input positions (halfedge collapses never
//! move a vertex) and honour the same bound, so a DEM decimated by either
//! keeps every grid node within the tolerance.
//!
//! ```
//! use terrane::data::TriSurface;
//! use terrane::decimate::{Backend, DecimateConfig};
//! use glam::DVec3;
//! // A flat 4 × 4 grid needs only two triangles.
//! let mut s = TriSurface::default();
//! for j in 0..4 { for i in 0..4 { s.vertices.push(DVec3::new(i as f64, j as f64, 1.0)); } }
//! for j in 0..3u32 { for i in 0..3u32 {
//!     let v = j * 4 + i;
//!     s.triangles.push([v, v + 1, v + 5]);
//!     s.triangles.push([v, v + 5, v + 4]);
//! }}
//! let out = Backend::Pure.decimate(&s, &DecimateConfig::vertical(0.01)).unwrap();
//! assert_eq!(out.triangles.len(), 2);
//! ```

pub mod quadric;

use thiserror::Error;

use crate::data::TriSurface;

pub use quadric::QuadricDecimator;

/// Decimation parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecimateConfig {
    /// The bound on the distance from every original vertex to the result.
    pub max_error: f64,
    /// Measure the distance vertically (height fields: DEMs, horizons);
    /// otherwise in 3D.
    pub vertical_only: bool,
}

impl Default for DecimateConfig {
    fn default() -> DecimateConfig {
        DecimateConfig {
            max_error: 0.0,
            vertical_only: true,
        }
    }
}

impl DecimateConfig {
    /// A vertical tolerance, for height fields.
    pub fn vertical(max_error: f64) -> DecimateConfig {
        DecimateConfig {
            max_error,
            vertical_only: true,
        }
    }
}

/// Why a decimation failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum DecimateError {
    /// The error bound is negative or not finite.
    #[error("the error bound must be finite and non-negative, got {0}")]
    InvalidTolerance(f64),
    /// The surface is malformed (index out of range, repeated vertex,
    /// non-finite coordinate, non-manifold edge).
    #[error("invalid surface: {0}")]
    InvalidSurface(String),
    /// With `vertical_only`, the surface folds over in plan view.
    #[error("not a height field: {0}; decimate with vertical_only = false")]
    NotHeightField(String),
    /// The native library failed.
    #[error("native decimation failed: {0}")]
    Native(String),
}

/// A surface decimation back end.
pub trait Decimator {
    /// Back-end name (`"pure"`, `"openmesh"`).
    fn name(&self) -> &'static str;
    /// Decimates `surface` as far as the bound allows.
    fn decimate(
        &self,
        surface: &TriSurface,
        config: &DecimateConfig,
    ) -> Result<TriSurface, DecimateError>;
}

/// The OpenMesh back end.
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
#[derive(Clone, Copy, Debug, Default)]
pub struct OpenMeshDecimator;

#[cfg(all(feature = "native", not(feature = "pure-rust")))]
impl Decimator for OpenMeshDecimator {
    fn name(&self) -> &'static str {
        "openmesh"
    }

    fn decimate(
        &self,
        surface: &TriSurface,
        config: &DecimateConfig,
    ) -> Result<TriSurface, DecimateError> {
        use crate::native::NativeError;
        check_tolerance(config.max_error)?;
        let (v, t) = crate::native::openmesh::decimate(
            &surface.flat_vertices(),
            &surface.flat_triangles(),
            config.max_error,
            config.vertical_only,
        )
        .map_err(|e| match e {
            NativeError::InvalidInput(m) => DecimateError::InvalidSurface(m),
            NativeError::Degenerate(m) if config.vertical_only => DecimateError::NotHeightField(m),
            NativeError::Degenerate(m) => DecimateError::InvalidSurface(m),
            other => DecimateError::Native(other.to_string()),
        })?;
        TriSurface::from_flat(&v, &t)
            .ok_or_else(|| DecimateError::Native("OpenMesh returned malformed arrays".into()))
    }
}

/// Rejects a negative or non-finite bound.
pub(crate) fn check_tolerance(max_error: f64) -> Result<(), DecimateError> {
    if max_error.is_finite() && max_error >= 0.0 {
        Ok(())
    } else {
        Err(DecimateError::InvalidTolerance(max_error))
    }
}

/// The available back ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Backend {
    /// Pure-Rust quadric edge collapse (always available).
    Pure,
    /// OpenMesh (default `native` build only).
    #[cfg(all(feature = "native", not(feature = "pure-rust")))]
    OpenMesh,
}

impl Backend {
    /// The native back end when compiled in, else the pure one.
    pub fn preferred() -> Backend {
        #[cfg(all(feature = "native", not(feature = "pure-rust")))]
        {
            Backend::OpenMesh
        }
        #[cfg(not(all(feature = "native", not(feature = "pure-rust"))))]
        {
            Backend::Pure
        }
    }

    /// Every back end of this build.
    pub fn all() -> Vec<Backend> {
        vec![
            Backend::Pure,
            #[cfg(all(feature = "native", not(feature = "pure-rust")))]
            Backend::OpenMesh,
        ]
    }

    /// The back end as a trait object.
    pub fn decimator(self) -> &'static dyn Decimator {
        match self {
            Backend::Pure => &QuadricDecimator,
            #[cfg(all(feature = "native", not(feature = "pure-rust")))]
            Backend::OpenMesh => &OpenMeshDecimator,
        }
    }

    /// Decimates with this back end.
    pub fn decimate(
        self,
        surface: &TriSurface,
        config: &DecimateConfig,
    ) -> Result<TriSurface, DecimateError> {
        self.decimator().decimate(surface, config)
    }
}

/// The largest distance from any point of `samples` to `surface`: vertical
/// (through the triangle covering it in plan view; infinite when none does)
/// or 3D. Tests and callers use it to check a decimation's bound.
///
/// ```
/// use terrane::data::TriSurface;
/// use terrane::decimate::max_deviation;
/// use glam::DVec3;
/// let s = TriSurface { vertices: vec![DVec3::ZERO, DVec3::X, DVec3::Y], triangles: vec![[0, 1, 2]] };
/// assert_eq!(max_deviation(&s, &[DVec3::new(0.25, 0.25, 0.5)], true), 0.5);
/// ```
pub fn max_deviation(surface: &TriSurface, samples: &[glam::DVec3], vertical: bool) -> f64 {
    let tris: Vec<[glam::DVec3; 3]> = surface
        .triangles
        .iter()
        .map(|t| t.map(|i| surface.vertices[i as usize]))
        .collect();
    samples
        .iter()
        .map(|&s| {
            tris.iter()
                .map(|t| {
                    if vertical {
                        quadric::vertical_error(s, t, None)
                    } else {
                        quadric::point_triangle_distance(s, t)
                    }
                })
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}
