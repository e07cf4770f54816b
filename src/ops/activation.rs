//! Fault activation (MMT "Constructive Nonregularized Geometry
//! Operators"): a fault can be switched off and on without touching the
//! model's faces.
//!
//! The stored model keeps every face of a deactivated fault (it is
//! non-regularised geometry: faces that, for the time being, bound
//! nothing), so reactivating restores it bit for bit: only the fault
//! table's flag changes. What the queries see is [`active_view`]: a copy
//! in which the regions of one formation that an inactive fault separated
//! are one region (the smallest id of them), the inactive fault's faces
//! inside them are gone, and its faces between different formations are
//! plain contacts. Point location, sections, grids, meshing and gravity
//! are answered on that view.
//!
//! ```
//! use terrane::mesh::testing::stacked_boxes;
//! use terrane::ops::activation::{active_view, set_active};
//! let (mut m, [a, b]) = stacked_boxes();
//! m.set_formation(b, m.formation(a)).unwrap();
//! let f = m.topology().interface(a, b)[0];
//! let fault = m.add_fault("F1");
//! m.set_face_fault(f, Some(fault)).unwrap();
//! let saved = m.clone();
//! set_active(&mut m, "F1", false).unwrap();
//! let view = active_view(&m).unwrap();
//! assert_eq!(view.topology().num_regions(), 2); // the exterior and one
//! set_active(&mut m, "F1", true).unwrap();
//! assert_eq!(m, saved);
//! ```

use std::borrow::Cow;

use super::OpsError;
use crate::geom::UnionFind;
use crate::topology::{FaceId, FaceKind, FaultId, Model, RegionId};

/// What switching a fault did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Switched {
    /// The fault.
    pub fault: FaultId,
    /// Whether it was active before.
    pub was_active: bool,
    /// Whether it is active now.
    pub active: bool,
    /// Its faces.
    pub faces: usize,
}

/// The fault named `name`, or an error listing the faults there are.
pub fn fault_by_name(model: &Model, name: &str) -> Result<FaultId, OpsError> {
    model.fault_named(name).ok_or_else(|| OpsError::NoFault {
        name: name.to_string(),
        known: known_faults(model),
    })
}

/// The fault names of `model`, comma separated (`none` when it has none).
pub(crate) fn known_faults(model: &Model) -> String {
    let names: Vec<&str> = model.faults().iter().map(|f| f.name.as_str()).collect();
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// Switches the fault named `name` on (`active`) or off.
pub fn set_active(model: &mut Model, name: &str, active: bool) -> Result<Switched, OpsError> {
    let fault = fault_by_name(model, name)?;
    let was_active = model.set_fault_active(fault, active)?;
    Ok(Switched {
        fault,
        was_active,
        active,
        faces: model.fault_faces(fault).len(),
    })
}

/// The model the queries see: `model` itself when every fault is active,
/// else the copy described in the module docs.
pub fn active_view(model: &Model) -> Result<Cow<'_, Model>, OpsError> {
    if model.faults().iter().all(|f| f.active) {
        return Ok(Cow::Borrowed(model));
    }
    let t = model.topology();
    let inactive: Vec<FaceId> = t
        .faces()
        .filter(|&f| !model.is_active_fault_face(f))
        .collect();
    // Regions of one formation joined across an inactive fault face.
    let mut groups = UnionFind::new(t.region_slots());
    for &f in &inactive {
        let (a, b) = t.face_regions(f);
        if a != b && model.formation(a) == model.formation(b) && a != RegionId::EXTERIOR {
            groups.union(a.index(), b.index());
        }
    }
    let mut view = model.clone();
    let regions: Vec<RegionId> = t.regions().collect();
    // One bulk edit: the shells of the joined regions are rebuilt once.
    view.bulk(|view| -> Result<(), OpsError> {
        for &r in &regions {
            let keep = groups.find(r.index());
            if keep != r.index() {
                let keep = t.region_at(keep).ok_or(OpsError::NoRegion(keep as u32))?;
                view.merge_regions(keep, r)?;
            }
        }
        let vt = view.topology();
        let (gone, contacts): (Vec<FaceId>, Vec<FaceId>) = inactive.iter().partition(|&&f| {
            let (a, b) = vt.face_regions(f);
            a == b
        });
        view.kill_faces(&gone)?;
        for f in contacts {
            view.set_face_fault(f, None)?;
            view.set_face_kind(f, FaceKind::Contact)?;
        }
        Ok(())
    })?;
    Ok(Cow::Owned(view))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::FormationId;
    use crate::mesh::testing::layered_block;

    /// Three layers; the middle contact is a fault between layers 0 and 1
    /// re-labelled as one formation, and layer 2 another formation.
    #[test]
    fn an_inactive_fault_joins_one_formation_and_stays_a_contact_between_two() {
        let (mut m, r) = layered_block(3);
        m.set_formation(r[1], Some(FormationId(0))).unwrap();
        let low = m.topology().interface(r[0], r[1]);
        let high = m.topology().interface(r[1], r[2]);
        let id = m.add_fault("F");
        for &f in low.iter().chain(&high) {
            m.set_face_fault(f, Some(id)).unwrap();
        }
        let saved = m.clone();
        let s = set_active(&mut m, "F", false).unwrap();
        assert_eq!((s.was_active, s.active, s.faces), (true, false, 2));
        let view = active_view(&m).unwrap();
        view.validate().unwrap();
        let vt = view.topology();
        assert_eq!(vt.num_regions(), 3);
        assert!(!vt.has_region(r[1]));
        let v: f64 = [r[0]].iter().map(|&x| view.region_volume(x).unwrap()).sum();
        let want = m.region_volume(r[0]).unwrap() + m.region_volume(r[1]).unwrap();
        assert!((v - want).abs() < 1e-9);
        assert!(!vt.has_face(low[0]));
        assert_eq!(*view.attributes().face_kind.get(high[0]), FaceKind::Contact);
        assert_eq!(
            vt.face_regions(high[0]).0.min(vt.face_regions(high[0]).1),
            r[0]
        );
        // The stored model is untouched; switching back restores it.
        set_active(&mut m, "F", true).unwrap();
        assert_eq!(m, saved);
        assert!(matches!(active_view(&m).unwrap(), Cow::Borrowed(_)));
        assert!(matches!(
            set_active(&mut m, "G", false),
            Err(OpsError::NoFault { .. })
        ));
    }
}
