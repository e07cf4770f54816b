//! Typed `u32` handles of the Radial Edge entities.
//!
//! Every entity of the store is addressed by a newtype around its index in a
//! plain `Vec` (spade and lox do the same): a handle of one kind can never be
//! passed where another is expected, and `Debug` prints a short tag
//! (`V3`, `EU7`, `FU4`, `R1`) so that validator messages stay readable.

use std::fmt;

/// A typed index into one of the stores of a [`Topology`](super::Topology).
///
/// Implemented by every handle type; used by attribute columns
/// ([`Column`](super::Column)) and by the compaction remap.
///
/// ```
/// use terrane::topology::{Handle, VertexId};
/// assert_eq!(VertexId::from_index(4).index(), 4);
/// ```
pub trait Handle: Copy + Eq + Ord + std::hash::Hash + fmt::Debug {
    /// The short tag printed by `Debug` (`"V"`, `"EU"`, …).
    const TAG: &'static str;
    /// The handle as an index into its store.
    fn index(self) -> usize;
    /// The handle of index `i`.
    ///
    /// # Panics
    /// When `i` does not fit in a `u32`.
    fn from_index(i: usize) -> Self;
}

macro_rules! handle {
    ($(#[$meta:meta])* $name:ident, $tag:literal) => {
        $(#[$meta])*
        #[derive(
            Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
        )]
        #[serde(transparent)]
        pub struct $name(pub u32);

        impl $name {
            /// The handle as an index into its store.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }

            /// The handle of index `i`.
            ///
            /// # Panics
            /// When `i` does not fit in a `u32` (more than 4·10⁹ entities).
            #[inline]
            pub fn from_index(i: usize) -> Self {
                $name(u32::try_from(i).expect(concat!($tag, " store exceeds u32 handles")))
            }
        }

        impl Handle for $name {
            const TAG: &'static str = $tag;
            #[inline]
            fn index(self) -> usize {
                self.0 as usize
            }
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
    /// use terrane::topology::VertexId;
    /// assert_eq!(format!("{:?}", VertexId(3)), "V3");
    /// ```
    VertexId,
    "V"
);
handle!(
    /// An edge: the shared curve entity between two vertices, around which
    /// the radial cycle of its edge uses turns.
    ///
    /// ```
    /// use terrane::topology::EdgeId;
    /// assert_eq!(format!("{:?}", EdgeId(12)), "E12");
    /// ```
    EdgeId,
    "E"
);
handle!(
    /// An edge use: one side of one face's occurrence of an edge, inside a
    /// loop use. Its origin is the vertex use of Weiler's hierarchy.
    ///
    /// ```
    /// use terrane::topology::EdgeUseId;
    /// assert_eq!(format!("{:?}", EdgeUseId(7)), "EU7");
    /// ```
    EdgeUseId,
    "EU"
);
handle!(
    /// A loop: one boundary cycle of a face (the outer one or a hole).
    ///
    /// ```
    /// use terrane::topology::LoopId;
    /// assert_eq!(format!("{:?}", LoopId(2)), "L2");
    /// ```
    LoopId,
    "L"
);
handle!(
    /// A loop use: a loop seen from one face use; the two uses of a loop are
    /// mates and run in opposite directions.
    ///
    /// ```
    /// use terrane::topology::LoopUseId;
    /// assert_eq!(format!("{:?}", LoopUseId(5)), "LU5");
    /// ```
    LoopUseId,
    "LU"
);
handle!(
    /// A face: the shared surface entity; it has exactly two face uses.
    ///
    /// ```
    /// use terrane::topology::FaceId;
    /// assert_eq!(format!("{:?}", FaceId(9)), "F9");
    /// ```
    FaceId,
    "F"
);
handle!(
    /// A face use: one side of a face, belonging to the shell of the region
    /// on that side.
    ///
    /// ```
    /// use terrane::topology::FaceUseId;
    /// assert_eq!(format!("{:?}", FaceUseId(4)), "FU4");
    /// ```
    FaceUseId,
    "FU"
);
handle!(
    /// A shell: one connected boundary component of a region, made of face
    /// uses.
    ///
    /// ```
    /// use terrane::topology::ShellId;
    /// assert_eq!(format!("{:?}", ShellId(1)), "S1");
    /// ```
    ShellId,
    "S"
);
handle!(
    /// A region: a volume of the partition, bounded by its shells.
    /// [`RegionId::EXTERIOR`] (`R0`) is the unbounded outside of the model.
    ///
    /// ```
    /// use terrane::topology::RegionId;
    /// assert_eq!(format!("{:?}", RegionId(1)), "R1");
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
