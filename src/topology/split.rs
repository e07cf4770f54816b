//! Splitting a region by its shells: when a new face closes off part of a
//! region (a paved hole, an inserted surface), the region's face uses fall
//! into shells that bound separate volumes, and each volume becomes a
//! region of its own.

use super::error::{EditError, Entity};
use super::handles::{RegionId, ShellId};
use super::model::Model;
use super::store::Topology;

impl Topology {
    /// Makes a new region and moves the shells `shells` of region `r` to
    /// it (the shells stay as they are: the caller has decided they bound
    /// a volume of their own). Returns the new region.
    ///
    /// ```
    /// use terrane::topology::{RegionId, Topology};
    /// let mut t = Topology::new();
    /// let r = t.make_region();
    /// let v: Vec<_> = (0..4).map(|_| t.make_vertex()).collect();
    /// // Two separate triangles, each its own shell of r.
    /// t.add_face(&v[..3], RegionId::EXTERIOR, r).unwrap();
    /// let w: Vec<_> = (0..3).map(|_| t.make_vertex()).collect();
    /// t.add_face(&w, RegionId::EXTERIOR, r).unwrap();
    /// let s = t.region_shells(r)[1];
    /// let n = t.split_region(r, &[s]).unwrap();
    /// assert_eq!((t.region_shells(r).len(), t.region_shells(n).len()), (1, 1));
    /// ```
    pub fn split_region(&mut self, r: RegionId, shells: &[ShellId]) -> Result<RegionId, EditError> {
        if !self.has_region(r) {
            return Err(EditError::Dead(Entity::Region(r)));
        }
        if r == RegionId::EXTERIOR {
            return Err(EditError::Exterior);
        }
        for &s in shells {
            if !self.has_shell(s) || self.shell_region(s) != r {
                return Err(EditError::Dead(Entity::Shell(s)));
            }
        }
        let n = self.make_region();
        for &s in shells {
            self.detach_shell(s);
            self.attach_shell(n, s);
        }
        Ok(n)
    }
}

impl Model {
    /// [`Topology::split_region`]; the new region takes `r`'s formation.
    pub fn split_region(&mut self, r: RegionId, shells: &[ShellId]) -> Result<RegionId, EditError> {
        let n = self.topology.split_region(r, shells)?;
        let f = self.formation(r);
        self.attributes.region_formation.set(n, f);
        Ok(n)
    }
}
