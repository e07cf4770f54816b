//! The fault table of a model: which fault each fault face belongs to, the
//! faults' names, and whether each is active.
//!
//! A fault is one surface of the geology (one fault observation, or one
//! inserted surface), made of many faces. Naming it lets the geologic
//! operators answer "which fault bounds which block" and lets a modeller
//! switch a fault off (MMT's constructive non-regularised geometry): an
//! inactive fault keeps its faces, so switching it back on restores the
//! model bit for bit, but the queries built on
//! [`crate::ops::activation::active_view`] no longer see it where it
//! separates two regions of one formation.

use super::error::{EditError, Entity};
use super::handles::FaceId;
use super::model::{FaceKind, Model};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A fault of a model: an index into its fault table
/// ([`Model::faults`]).
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(transparent)]
pub struct FaultId(pub u32);

impl fmt::Debug for FaultId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Ft{}", self.0)
    }
}

impl fmt::Display for FaultId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "fault {}", self.0)
    }
}

/// One row of the fault table.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fault {
    /// The fault's name (its observation's object or file name).
    pub name: String,
    /// Whether the fault separates regions (true unless deactivated).
    pub active: bool,
}

impl Model {
    /// The fault table, indexed by [`FaultId`].
    pub fn faults(&self) -> &[Fault] {
        &self.attributes.faults
    }

    /// The fault named `name`, if any.
    pub fn fault_named(&self, name: &str) -> Option<FaultId> {
        self.attributes
            .faults
            .iter()
            .position(|f| f.name == name)
            .map(|i| FaultId(i as u32))
    }

    /// Adds a fault to the table (active) and returns its id; a fault of
    /// that name already there is returned as it is.
    ///
    /// ```
    /// let mut m = terrane::topology::Model::new();
    /// let f = m.add_fault("F1");
    /// assert_eq!(m.add_fault("F1"), f);
    /// assert!(m.faults()[f.0 as usize].active);
    /// ```
    pub fn add_fault(&mut self, name: &str) -> FaultId {
        if let Some(id) = self.fault_named(name) {
            return id;
        }
        self.attributes.faults.push(Fault {
            name: name.to_string(),
            active: true,
        });
        FaultId(self.attributes.faults.len() as u32 - 1)
    }

    /// The fault face `f` belongs to (`None` for other faces).
    pub fn face_fault(&self, f: FaceId) -> Option<FaultId> {
        *self.attributes.face_fault.get(f)
    }

    /// Marks face `f` as part of fault `fault` (and of kind
    /// [`FaceKind::Fault`]), or as no fault's.
    pub fn set_face_fault(&mut self, f: FaceId, fault: Option<FaultId>) -> Result<(), EditError> {
        if !self.topology.has_face(f) {
            return Err(EditError::Dead(Entity::Face(f)));
        }
        if let Some(id) = fault {
            if id.0 as usize >= self.attributes.faults.len() {
                return Err(EditError::UnknownFault(id));
            }
            self.attributes.face_kind.set(f, FaceKind::Fault);
        }
        self.attributes.face_fault.set(f, fault);
        Ok(())
    }

    /// Switches fault `fault` on or off; returns whether it was active.
    pub fn set_fault_active(&mut self, fault: FaultId, active: bool) -> Result<bool, EditError> {
        let row = self
            .attributes
            .faults
            .get_mut(fault.0 as usize)
            .ok_or(EditError::UnknownFault(fault))?;
        Ok(std::mem::replace(&mut row.active, active))
    }

    /// Whether fault face `f` belongs to an active fault (faces of no
    /// named fault count as active).
    pub fn is_active_fault_face(&self, f: FaceId) -> bool {
        match self.face_fault(f) {
            Some(id) => self
                .attributes
                .faults
                .get(id.0 as usize)
                .is_none_or(|r| r.active),
            None => true,
        }
    }

    /// The faces of fault `fault`.
    pub fn fault_faces(&self, fault: FaultId) -> Vec<FaceId> {
        self.topology
            .faces()
            .filter(|&f| self.face_fault(f) == Some(fault))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn fault_faces_keep_their_fault_through_splits_and_compaction() {
        let mut m = Model::new();
        let r = m.add_region(None);
        let p = [DVec3::ZERO, DVec3::X, DVec3::new(1.0, 1.0, 0.0), DVec3::Y];
        let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x)).collect();
        let dead = m.add_face(&[v[0], v[1], v[3]], r, r).unwrap();
        let f = m.add_face(&v, r, r).unwrap();
        let id = m.add_fault("F");
        m.set_face_fault(f, Some(id)).unwrap();
        assert_eq!(*m.attributes().face_kind.get(f), FaceKind::Fault);
        let (_, g) = m.split_face(f, v[0], v[2]).unwrap();
        assert_eq!(m.face_fault(g), Some(id));
        m.kill_faces(&[dead]).unwrap();
        let remap = m.compact();
        let (f2, g2) = (remap.faces.get(f).unwrap(), remap.faces.get(g).unwrap());
        assert_eq!((m.face_fault(f2), m.face_fault(g2)), (Some(id), Some(id)));
        assert_eq!(m.fault_faces(id).len(), 2);
        assert!(m.set_face_fault(f2, Some(FaultId(9))).is_err());
        assert!(m.set_fault_active(id, false).unwrap());
        assert!(!m.is_active_fault_face(f2));
        assert_eq!(m.fault_named("F"), Some(id));
    }
}
