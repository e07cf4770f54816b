//! Errors of the topology: broken invariants found by the validator, and
//! operator calls that cannot be carried out.

use super::handles::*;
use std::fmt;

/// Any entity of the store, for error messages.
///
/// ```
/// use terrane::topology::{Entity, Topology};
/// let mut t = Topology::new();
/// let v = t.make_vertex();
/// assert_eq!(format!("{:?}", Entity::Vertex(v)), "V0");
/// ```
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum Entity {
    Vertex(VertexId),
    Edge(EdgeId),
    EdgeUse(EdgeUseId),
    Loop(LoopId),
    LoopUse(LoopUseId),
    Face(FaceId),
    FaceUse(FaceUseId),
    Shell(ShellId),
    Region(RegionId),
}

impl fmt::Debug for Entity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Entity::Vertex(x) => x.fmt(f),
            Entity::Edge(x) => x.fmt(f),
            Entity::EdgeUse(x) => x.fmt(f),
            Entity::Loop(x) => x.fmt(f),
            Entity::LoopUse(x) => x.fmt(f),
            Entity::Face(x) => x.fmt(f),
            Entity::FaceUse(x) => x.fmt(f),
            Entity::Shell(x) => x.fmt(f),
            Entity::Region(x) => x.fmt(f),
        }
    }
}

impl fmt::Display for Entity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

macro_rules! entity_from {
    ($($t:ident => $v:ident),*) => {$(
        impl From<$t> for Entity {
            fn from(x: $t) -> Entity { Entity::$v(x) }
        }
    )*};
}
entity_from!(VertexId => Vertex, EdgeId => Edge, EdgeUseId => EdgeUse, LoopId => Loop,
    LoopUseId => LoopUse, FaceId => Face, FaceUseId => FaceUse, ShellId => Shell,
    RegionId => Region);

/// The first broken invariant found by [`Topology::validate`](super::Topology::validate),
/// named after the invariant (Weiler 1988; BRL-CAD NMG `ck.c`).
///
/// Invariants are checked in the order of the variants: links before
/// lists, lists before mates, mates before radial cycles, all of them
/// before shells and the Euler–Poincaré counts, so the error names the
/// most local cause.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TopologyError {
    /// The exterior region `R0` is missing.
    #[error("the exterior region R0 is dead; it must never be killed")]
    MissingExterior,
    /// A link points at a dead or out-of-range entity.
    #[error(
        "{from}.{link} points at {to}, which is dead: an operator freed it without unlinking it"
    )]
    DeadLink {
        /// The entity holding the link.
        from: Entity,
        /// The field.
        link: &'static str,
        /// The dead target.
        to: Entity,
    },
    /// A child's parent link and the parent's child list disagree.
    #[error("parent/child: {child} says its parent is {parent}, but {parent} does not list it (or lists it twice)")]
    ParentChild {
        /// The child.
        child: Entity,
        /// The parent it names.
        parent: Entity,
    },
    /// A cyclic list has `x.next.prev != x`, or its recorded length is wrong.
    #[error("next/prev: the list of {owner} is broken at {at}")]
    NextPrev {
        /// The list's owner.
        owner: Entity,
        /// The element where `next.prev` is not itself.
        at: Entity,
    },
    /// A loop use, shell or edge without children.
    #[error("{0} is empty: kill it instead of leaving it without uses")]
    Empty(Entity),
    /// A vertex used by no edge use.
    #[error("{0} is isolated: use it in a face or kill it with Topology::kill_vertex")]
    IsolatedVertex(VertexId),
    /// `mate(mate(x)) != x`, or `mate(x) == x`.
    #[error("mate involution: mate(mate({0})) is not {0}")]
    MateInvolution(Entity),
    /// Mates are not on the two sides of the same face / loop, or have the
    /// same orientation.
    #[error("mate: {0} and its mate are not the two opposite uses of one face or loop")]
    MateParent(Entity),
    /// An edge use and its mate do not join the same two vertices in
    /// opposite directions.
    #[error("mate: {eu} and its mate {mate} do not run between the same vertices in opposite directions")]
    MateVertices {
        /// The edge use.
        eu: EdgeUseId,
        /// Its mate.
        mate: EdgeUseId,
    },
    /// An edge use's origin is not an end of its edge.
    #[error("{eu} starts at {origin}, which is not an end of {edge}")]
    EdgeEnds {
        /// The edge use.
        eu: EdgeUseId,
        /// Its origin.
        origin: VertexId,
        /// Its edge.
        edge: EdgeId,
    },
    /// `radial(radial(eu)) != eu`.
    #[error("radial involution: radial(radial({0})) is not {0}")]
    RadialInvolution(EdgeUseId),
    /// An edge use's radial neighbour lies on another edge, or does not
    /// join the same two vertices.
    #[error("radial: {eu} and its radial neighbour {radial} do not join the same two vertices")]
    RadialVertices {
        /// The edge use.
        eu: EdgeUseId,
        /// Its radial neighbour.
        radial: EdgeUseId,
    },
    /// Walking `mate, radial, mate, …` from an edge's entry point does not
    /// visit every use of the edge once.
    #[error("radial cycle of {edge}: the walk visits {visited} of its {total} edge uses")]
    RadialCycle {
        /// The edge.
        edge: EdgeId,
        /// Uses reached by the walk.
        visited: usize,
        /// Uses that name the edge.
        total: usize,
    },
    /// An edge use does not end where the next one in its loop starts.
    #[error("loop continuity: in {lu}, {eu} does not end where the next edge use starts")]
    LoopContinuity {
        /// The loop use.
        lu: LoopUseId,
        /// The edge use.
        eu: EdgeUseId,
    },
    /// A loop use's mate does not run the same edges backwards.
    #[error(
        "mate: loop use {lu} and its mate do not run the same edges in reverse order (at {eu})"
    )]
    MateLoopOrder {
        /// The loop use.
        lu: LoopUseId,
        /// Where the orders differ.
        eu: EdgeUseId,
    },
    /// Face-use orientation parity: radially adjacent edge uses must run in
    /// opposite directions (adjacent face uses of one shell traverse a
    /// shared edge in opposite directions, Weiler 1988), so directions
    /// alternate around the edge.
    #[error("orientation parity: {eu} and its radial neighbour {radial} run the same way along the edge; one of the faces is flipped")]
    OrientationParity {
        /// The edge use.
        eu: EdgeUseId,
        /// Its radial neighbour.
        radial: EdgeUseId,
    },
    /// A face use's shell is not that of its radial neighbour: the shell is
    /// open (a face is missing, or the radial order is wrong).
    #[error("closed shell: {eu} (in {shell}) is radially adjacent to a face use of {other} (region {other_region:?}); a face is missing around {edge}, or the radial order is wrong (Topology::set_radial_order)")]
    ShellNotClosed {
        /// The edge use.
        eu: EdgeUseId,
        /// Its edge.
        edge: EdgeId,
        /// Its shell.
        shell: ShellId,
        /// The radial neighbour's shell.
        other: ShellId,
        /// The radial neighbour's region.
        other_region: RegionId,
    },
    /// A shell's face uses are not connected through radial adjacency.
    #[error("shell {shell} is disconnected: {reached} of its {total} face uses are reachable")]
    ShellDisconnected {
        /// The shell.
        shell: ShellId,
        /// Face uses reached from the first.
        reached: usize,
        /// Face uses in the shell.
        total: usize,
    },
    /// Euler–Poincaré per shell: on the closed surface a shell bounds,
    /// `V − E + F − H = 2 − 2G` with genus `G ≥ 0`.
    #[error("Euler–Poincaré of {shell}: V − E + F − H = {v} − {e} + {f} − {h} = {chi}, not 2 − 2G for a genus G ≥ 0")]
    EulerShell {
        /// The shell.
        shell: ShellId,
        /// Vertices of the shell's surface (vertex cones).
        v: usize,
        /// Edges of the shell's surface (radial pairs).
        e: usize,
        /// Face uses.
        f: usize,
        /// Inner loops (holes) of the face uses.
        h: usize,
        /// The characteristic found.
        chi: i64,
    },
    /// The link of a vertex has fewer shell-surface cones than domains:
    /// some region's corners at the vertex close up across two different
    /// wedges, which no embedding does.
    #[error("vertex link of {vertex}: {cones} corner cycles for {domains} domains; the radial order around an edge at {vertex} is not the angular one (Model::sort_radial)")]
    VertexLink {
        /// The vertex.
        vertex: VertexId,
        /// Cones found.
        cones: usize,
        /// Domains of the link sphere.
        domains: i64,
    },
    /// Euler–Poincaré of the whole partition:
    /// `V − E + F − H = Σ over shells (1 − G) − pinches`.
    #[error("Euler–Poincaré of the partition: V − E + F − H = {v} − {e} + {f} − {h} = {found}, but the shells give {expected} (one per genus-0 shell, less {pinches} vertex pinches; a box cut into C ball regions has V − E + F − C = 1); the radial order around some edge is not the angular one (Model::sort_radial)")]
    EulerModel {
        /// Vertices.
        v: usize,
        /// Edges.
        e: usize,
        /// Faces.
        f: usize,
        /// Holes (inner loops).
        h: usize,
        /// `V − E + F − H`.
        found: i64,
        /// `Σ (1 − G)` over shells, less the vertex pinches.
        expected: i64,
        /// Vertex pinches (see `Topology::vertex_link`).
        pinches: i64,
    },
    /// A vertex of a [`Model`](super::Model) has no position.
    #[error("{0} has no position in the geometry table (Model::add_vertex sets it)")]
    MissingPosition(VertexId),
}

/// Why an operator refused to edit the topology. The topology is left
/// unchanged when an operator returns an error.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EditError {
    /// A handle passed in is dead or out of range.
    #[error("{0} is dead or out of range")]
    Dead(Entity),
    /// A fault id not in the model's fault table.
    #[error("{0} is not in the model's fault table")]
    UnknownFault(super::fault::FaultId),
    /// A face loop needs at least three vertices.
    #[error("a face loop needs at least 3 vertices, got {0}")]
    LoopTooShort(usize),
    /// Two consecutive loop vertices are equal.
    #[error("the face loop visits {0} twice in a row; drop the repeated vertex")]
    RepeatedVertex(VertexId),
    /// A vertex is not on the loop, or is on it several times.
    #[error("{vertex} is not exactly once on one loop of {face}")]
    NotOnLoop {
        /// The face.
        face: FaceId,
        /// The vertex.
        vertex: VertexId,
    },
    /// The two vertices of a face split are neighbours on the loop.
    #[error(
        "{a} and {b} are neighbours on a loop of {face}: split an edge first, a face needs 3 edges"
    )]
    AdjacentVertices {
        /// The face.
        face: FaceId,
        /// First vertex.
        a: VertexId,
        /// Second vertex.
        b: VertexId,
    },
    /// The inverse of an edge split does not apply at this vertex.
    #[error("cannot join the edges at {vertex}: {reason}")]
    NotJoinable {
        /// The vertex.
        vertex: VertexId,
        /// Why.
        reason: &'static str,
    },
    /// The inverse of a face split does not apply at this edge.
    #[error("cannot merge the faces across {edge}: {reason}")]
    NotMergeable {
        /// The edge.
        edge: EdgeId,
        /// Why.
        reason: &'static str,
    },
    /// A region still bounded by faces.
    #[error("{region} is still bounded by {face_uses} face uses; kill its faces or merge it into a neighbour first")]
    RegionNotEmpty {
        /// The region.
        region: RegionId,
        /// Face uses left.
        face_uses: usize,
    },
    /// The exterior region cannot be killed or merged away.
    #[error("the exterior region R0 cannot be killed or merged away")]
    Exterior,
    /// A vertex still used by edges.
    #[error("{0} is still used by edges; kill its faces first")]
    VertexInUse(VertexId),
    /// Sorting sheets by angle needs positions of the edge and its faces.
    #[error("cannot sort the faces around {0} by angle: a position is missing or the edge or a face is degenerate")]
    NoGeometry(EdgeId),
    /// A radial order that is not a permutation of the edge's sheets.
    #[error(
        "the order given for {0} is not a permutation of its sheets (Topology::radial_sheets)"
    )]
    NotASheetPermutation(EdgeId),
}
