//! Typed `u32` handles of the Radial Edge entities.
//!
//! Every entity of the store is addressed by a newtype around its index in a
//! plain `Vec` (spade and lox do the same): a handle of one kind can never be
//! passed where another is expected, and `Debug` prints a short tag
//! (`V3`, `EU7`, `FU4`, `R1`) so that validator messages stay readable.

use std::fmt;

/// Making a handle from an index is the store's business: the trait that
/// does it is in a private module, so code outside the crate can read a
/// handle's index but never forge one (a handle comes from the store that
/// made its entity, or from a model file that loading validated).
pub(crate) mod sealed {
    /// The handle of an index.
    pub trait FromIndex {
        /// The handle of index `i`.
        ///
        /// # Panics
        /// When `i` does not fit in a `u32`.
        fn from_index(i: usize) -> Self;
    }
}

/// A typed index into one of the stores of a [`Topology`](super::Topology).
///
/// Implemented by every handle type; used by attribute columns
/// ([`Column`](super::Column)) and by the compaction remap. Handles are
/// made only by the store (see the private `FromIndex`).
///
/// ```
/// use terrane::topology::{Handle, Topology};
/// let mut t = Topology::new();
/// let v = t.make_vertex();
/// assert_eq!(v.index(), 0);
/// ```
pub trait Handle: Copy + Eq + Ord + std::hash::Hash + fmt::Debug + sealed::FromIndex {
    /// The short tag printed by `Debug` (`"V"`, `"EU"`, …).
    const TAG: &'static str;
    /// The handle as an index into its store.
    fn index(self) -> usize;
}

macro_rules! handle {
    ($(#[$meta:meta])* $name:ident, $tag:literal) => {
        $(#[$meta])*
        #[derive(
            Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
        )]
        #[serde(transparent)]
        pub struct $name(pub(crate) u32);

        impl $name {
            /// The handle as an index into its store.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }

            /// The handle of index `i` (the store's and the loader's).
            ///
            /// # Panics
            /// When `i` does not fit in a `u32` (more than 4·10⁹ entities).
            #[inline]
            pub(crate) fn from_index(i: usize) -> Self {
                $name(u32::try_from(i).expect(concat!($tag, " store exceeds u32 handles")))
            }
        }

        impl Handle for $name {
            const TAG: &'static str = $tag;
            #[inline]
            fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl sealed::FromIndex for $name {
            #[inline]
            fn from_index(i: usize) -> Self {
                $name::from_index(i)
            }
        }

        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, concat!($tag, "{}"), self.0)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Debug::fmt(self, f)
            }
        }
    };
}

handle!(
    /// A vertex: the shared point entity (position in
    /// [`Geometry`](super::Geometry), never in the topology).
    ///
    /// ```
    /// use terrane::topology::Topology;
    /// let mut t = Topology::new();
    /// let (_, v) = (t.make_vertex(), t.make_vertex());
    /// assert_eq!(format!("{v:?}"), "V1");
    /// ```
    VertexId,
    "V"
);
handle!(
    /// An edge: the shared curve entity between two vertices, around which
    /// the radial cycle of its edge uses turns.
    EdgeId,
    "E"
);
handle!(
    /// An edge use: one side of one face's occurrence of an edge, inside a
    /// loop use. Its origin is the vertex use of Weiler's hierarchy.
    EdgeUseId,
    "EU"
);
handle!(
    /// A loop: one boundary cycle of a face (the outer one or a hole).
    LoopId,
    "L"
);
handle!(
    /// A loop use: a loop seen from one face use; the two uses of a loop are
    /// mates and run in opposite directions.
    LoopUseId,
    "LU"
);
handle!(
    /// A face: the shared surface entity; it has exactly two face uses.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v = [t.make_vertex(), t.make_vertex(), t.make_vertex()];
    /// let f = t.add_face(&v, RegionId::EXTERIOR, r).unwrap();
    /// assert_eq!(format!("{f:?}"), "F0");
    /// ```
    FaceId,
    "F"
);
handle!(
    /// A face use: one side of a face, belonging to the shell of the region
    /// on that side.
    FaceUseId,
    "FU"
);
handle!(
    /// A shell: one connected boundary component of a region, made of face
    /// uses.
    ShellId,
    "S"
);
handle!(
    /// A region: a volume of the partition, bounded by its shells.
    /// [`RegionId::EXTERIOR`] (`R0`) is the unbounded outside of the model.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// assert_eq!(format!("{:?} {:?}", RegionId::EXTERIOR, t.make_region()), "R0 R1");
    /// ```
    RegionId,
    "R"
);

impl RegionId {
    /// The unbounded region outside the model box. Every [`Topology`](super::Topology)
    /// has it, it is never killed, and compaction keeps its id.
    pub const EXTERIOR: RegionId = RegionId(0);
}

/// Which side of its face a face use is on.
///
/// The `Same` use runs the face's loops in the order they were given, so
/// its normal (right-hand rule) is the face normal; the `Opposite` use runs
/// them backwards. Weiler (1988) calls this the face use orientation.
///
/// ```
/// use terrane::topology::Orientation;
/// assert_eq!(Orientation::Same.flip(), Orientation::Opposite);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Orientation {
    /// Same as the face (normal = face normal).
    Same,
    /// Opposite to the face.
    Opposite,
}

impl Orientation {
    /// The other orientation.
    pub fn flip(self) -> Orientation {
        match self {
            Orientation::Same => Orientation::Opposite,
            Orientation::Opposite => Orientation::Same,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn debug_tags_are_short() {
        assert_eq!(format!("{:?}", EdgeUseId(7)), "EU7");
        assert_eq!(format!("{}", FaceUseId(4)), "FU4");
        assert_eq!(format!("{:?}", RegionId::EXTERIOR), "R0");
        assert_eq!(<ShellId as Handle>::TAG, "S");
        assert_eq!(LoopUseId::from_index(3), LoopUseId(3));
    }
}
