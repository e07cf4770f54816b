//! 3D Delaunay tetrahedralisation and its Voronoi dual, with two back ends.
//!
//! * [`pure`] — incremental Bowyer–Watson with exact predicates, symbolic
//!   perturbation, BRIO + Hilbert ordering and a compact cell store. Always
//!   compiled.
//! * `native` — CGAL's `Delaunay_triangulation_3` (Epick kernel) through a
//!   `cxx` bridge; only in the default `native` build.
//!
//! Both implement [`Triangulation`] and both number vertices by the index of
//! the input point, so their results can be compared directly. A
//! [`Tetrahedralization`] is a back-end-neutral snapshot (finite cells,
//! neighbours, hull) from which the [`voronoi`] dual is derived.
//!
//! ```
//! use terrane::delaunay::{Backend, DVec3, Location};
//! let mut pts = Vec::new();
//! for i in 0..4 { for j in 0..4 { for k in 0..4 {
//!     pts.push(DVec3::new(i as f64, j as f64, k as f64));
//! }}}
//! let mut tri = Backend::Pure.build(&pts).unwrap();
//! let added = tri.insert(DVec3::splat(1.5)).unwrap();
//! assert_eq!(added.vertex, 64);
//! assert!(matches!(tri.locate(DVec3::splat(0.2)).unwrap(), Location::InCell(_)));
//! let mesh = tri.snapshot().unwrap();
//! mesh.check_delaunay().unwrap();
//! ```

pub mod error;
pub mod input;
pub mod mesh;
#[cfg(all(feature = "native", not(feature = "pure-rust")))]
pub mod native;
pub mod pure;
pub mod voronoi;

pub use error::DelaunayError;
pub use glam::DVec3;
pub use mesh::{Tetrahedralization, NO_NEIGHBOR};
pub use voronoi::VoronoiDiagram;

/// Where a query point lies relative to a tetrahedralisation. Vertex
/// indices are input point indices; a cell is given by its vertex quadruple
/// so that answers from different back ends can be compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// Strictly inside the cell with these vertices.
    InCell([u32; 4]),
    /// In the relative interior of this triangular facet.
    OnFacet([u32; 3]),
    /// In the relative interior of this edge.
    OnEdge([u32; 2]),
    /// Exactly on this vertex.
    OnVertex(u32),
    /// Outside the convex hull; `visible_facet` is a hull facet whose plane
    /// separates the query from the hull.
    OutsideHull {
        /// A hull facet seen by the query from outside.
        visible_facet: [u32; 3],
    },
}

impl Location {
    /// The location with vertex lists sorted, for comparisons between back
    /// ends (which may list a cell's vertices in another order).
    pub fn canonical(self) -> Location {
        match self {
            Location::InCell(mut c) => {
                c.sort_unstable();
                Location::InCell(c)
            }
            Location::OnFacet(mut f) => {
                f.sort_unstable();
                Location::OnFacet(f)
            }
            Location::OnEdge(mut e) => {
                e.sort_unstable();
                Location::OnEdge(e)
            }
            other => other,
        }
    }
}

/// What an insertion did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Inserted {
    /// The input index given to the new point (points are numbered in the
    /// order they were given: bulk points first, then each insertion).
    pub index: u32,
    /// The vertex that represents it: `index` itself, or the earlier point
    /// with exactly the same coordinates.
    pub vertex: u32,
}

impl Inserted {
    /// True when the point duplicated an existing vertex.
    pub fn is_duplicate(&self) -> bool {
        self.index != self.vertex
    }
}

/// A 3D Delaunay tetrahedralisation that can grow and answer queries.
pub trait Triangulation: Send {
    /// Name of the back end (`"pure"`, `"cgal"`).
    fn backend(&self) -> &'static str;
    /// Number of input points given so far (duplicates included).
    fn num_points(&self) -> usize;
    /// Insert one more point. Its input index is [`Self::num_points`] before
    /// the call.
    fn insert(&mut self, p: DVec3) -> Result<Inserted, DelaunayError>;
    /// Locate a query point (exact predicates). Fails for a non-finite
    /// point, or when a native back end fails (out of memory).
    fn locate(&self, q: DVec3) -> Result<Location, DelaunayError>;
    /// Move the vertex of input point `index` to `p`, keeping its index;
    /// afterwards the tetrahedralisation is the one a fresh build of the
    /// moved points gives. Refused ([`DelaunayError::CannotMove`], nothing
    /// changed) for an unknown index, a point that duplicates another or is
    /// duplicated, and a position where another point lies.
    ///
    /// ```
    /// use terrane::delaunay::{Backend, DVec3};
    /// let pts: Vec<DVec3> = (0..27)
    ///     .map(|i| DVec3::new((i % 3) as f64, (i / 3 % 3) as f64, (i / 9) as f64))
    ///     .collect();
    /// let mut tri = Backend::Pure.build(&pts).unwrap();
    /// tri.move_point(13, DVec3::new(0.5, 0.5, 0.5)).unwrap();
    /// tri.snapshot().unwrap().check_delaunay().unwrap();
    /// assert!(tri.move_point(13, DVec3::ZERO).is_err()); // point 0 is there
    /// ```
    fn move_point(&mut self, index: u32, p: DVec3) -> Result<(), DelaunayError>;
    /// A back-end-neutral snapshot of the current tetrahedralisation.
    /// Fails only when a native back end fails (out of memory).
    fn snapshot(&self) -> Result<Tetrahedralization, DelaunayError>;
}

/// The available back ends (default: [`Backend::Pure`], in every build).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Backend {
    /// The pure-Rust triangulator (always available).
    #[default]
    Pure,
    /// The pure-Rust triangulator with rayon-parallel bulk insertion
    /// (same result as [`Backend::Pure`]).
    PureParallel,
    /// CGAL's `Delaunay_triangulation_3` (default `native` build only).
    #[cfg(all(feature = "native", not(feature = "pure-rust")))]
    Cgal,
}

impl Backend {
    /// Every back end compiled into this build.
    pub fn all() -> Vec<Backend> {
        vec![
            Backend::Pure,
            Backend::PureParallel,
            #[cfg(all(feature = "native", not(feature = "pure-rust")))]
            Backend::Cgal,
        ]
    }

    /// Short name, as used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Pure => "pure",
            Backend::PureParallel => "pure-par",
            #[cfg(all(feature = "native", not(feature = "pure-rust")))]
            Backend::Cgal => "cgal",
        }
    }

    /// Parse a back-end name (`pure`, `cgal`).
    pub fn from_name(name: &str) -> Option<Backend> {
        Backend::all().into_iter().find(|b| b.name() == name)
    }

    /// Build the Delaunay tetrahedralisation of `points` (bulk insertion).
    pub fn build(self, points: &[DVec3]) -> Result<Box<dyn Triangulation>, DelaunayError> {
        match self {
            Backend::Pure => Ok(Box::new(pure::PureTriangulation::new(points)?)),
            Backend::PureParallel => Ok(Box::new(pure::PureTriangulation::new_parallel(points)?)),
            #[cfg(all(feature = "native", not(feature = "pure-rust")))]
            Backend::Cgal => Ok(Box::new(native::CgalTriangulation::new(points)?)),
        }
    }
}
