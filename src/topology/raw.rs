//! Unchecked link edits, for testing the validator only.

use super::handles::*;
use super::store::Topology;

/// Writes single links without keeping any invariant — what a buggy
/// operator would do. It exists so that tests can check that
/// [`Topology::validate`] names each broken invariant; model code must use
/// the Euler operators.
#[doc(hidden)]
pub struct RawLinks<'a>(pub(crate) &'a mut Topology);

impl Topology {
    /// Unchecked access to single links (validator tests only).
    #[doc(hidden)]
    pub fn raw_links(&mut self) -> RawLinks<'_> {
        RawLinks(self)
    }
}

#[doc(hidden)]
#[allow(missing_docs)]
impl RawLinks<'_> {
    pub fn set_eu_mate(&mut self, eu: EdgeUseId, to: EdgeUseId) {
        self.0.eus[eu].mate = to;
    }
    pub fn set_eu_radial(&mut self, eu: EdgeUseId, to: EdgeUseId) {
        self.0.eus[eu].radial = to;
    }
    pub fn set_eu_next(&mut self, eu: EdgeUseId, to: EdgeUseId) {
        self.0.eus[eu].next = to;
    }
    pub fn set_eu_origin(&mut self, eu: EdgeUseId, to: VertexId) {
        self.0.eus[eu].origin = to;
    }
    pub fn set_lu_mate(&mut self, lu: LoopUseId, to: LoopUseId) {
        self.0.lus[lu].mate = to;
    }
    pub fn set_fu_orientation(&mut self, fu: FaceUseId, to: Orientation) {
        self.0.fus[fu].orientation = to;
    }
    pub fn set_fu_shell(&mut self, fu: FaceUseId, to: ShellId) {
        self.0.fus[fu].shell = to;
    }
    pub fn set_shell_region(&mut self, s: ShellId, to: RegionId) {
        self.0.shells[s].region = to;
    }
    /// Tombstones an edge use without unlinking it.
    pub fn kill_eu(&mut self, eu: EdgeUseId) {
        self.0.eus.kill(eu);
    }
    /// Moves face use `fu` to shell `to` with correct list links, leaving
    /// every radial link as it is (so the shell invariants break, not the
    /// lists).
    pub fn move_face_use(&mut self, fu: FaceUseId, to: ShellId) {
        self.0.slist_remove(fu);
        self.0.slist_insert(to, fu);
    }
    /// Makes an empty shell of `r`.
    pub fn new_shell(&mut self, r: RegionId) -> ShellId {
        self.0.new_shell(r)
    }
}
