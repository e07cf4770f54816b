//! Merge regions (MMT "Processing Operators"): two adjacent regions become
//! one; the faces between them go, except fault faces, which stay as
//! dangling faces of the merged region (a fault that ends inside it).
//!
//! ```
//! use terrane::mesh::testing::stacked_boxes;
//! use terrane::ops::merge::{merge_regions, Rule};
//! let (mut m, [lower, upper]) = stacked_boxes();
//! // Different formations: refused unless forced.
//! assert!(merge_regions(&mut m, lower, upper, Rule::SameFormation).is_err());
//! let r = merge_regions(&mut m, lower, upper, Rule::Force).unwrap();
//! assert_eq!((r.faces_removed, r.faults_kept), (1, 0));
//! assert!((m.region_volume(lower).unwrap() - 2.0).abs() < 1e-12);
//! m.validate().unwrap();
//! ```

use super::OpsError;
use crate::topology::{FaceId, FaceKind, Model, RegionId};

/// When two regions may be merged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// Only regions of one formation (the usual case: a formation split
    /// by a fault that is then removed, or by a Voronoi artefact).
    SameFormation,
    /// Any two neighbours; the merged region keeps the formation of the
    /// one kept.
    Force,
}

/// What a merge did.
#[derive(Clone, Debug, PartialEq)]
pub struct Merged {
    /// The region that remains.
    pub kept: RegionId,
    /// The region that is gone.
    pub gone: RegionId,
    /// Faces removed from between them.
    pub faces_removed: usize,
    /// Fault faces between them, kept as dangling faces.
    pub faults_kept: usize,
    /// The volume of the merged region.
    pub volume: f64,
}

/// Merges region `gone` into `keep` (see the module docs); `keep` keeps
/// its formation.
pub fn merge_regions(
    model: &mut Model,
    keep: RegionId,
    gone: RegionId,
    rule: Rule,
) -> Result<Merged, OpsError> {
    let t = model.topology();
    for r in [keep, gone] {
        if !t.has_region(r) {
            return Err(OpsError::NoRegion(r.0));
        }
        if r == RegionId::EXTERIOR {
            return Err(OpsError::Exterior("merged"));
        }
    }
    if keep == gone {
        return Err(OpsError::Option(format!(
            "region {} cannot be merged with itself",
            keep.0
        )));
    }
    let between = t.interface(keep, gone);
    if between.is_empty() {
        return Err(OpsError::NotAdjacent {
            a: keep.0,
            b: gone.0,
        });
    }
    if between
        .iter()
        .all(|&f| *model.attributes().face_kind.get(f) == FaceKind::Fault)
    {
        return Err(OpsError::Option(format!(
            "regions {} and {} are separated by fault faces only: deactivate or remove the fault first",
            keep.0, gone.0
        )));
    }
    let (fa, fb) = (model.formation(keep), model.formation(gone));
    if rule == Rule::SameFormation && fa != fb {
        let name = |f: Option<crate::data::FormationId>| {
            f.map_or("no formation".into(), |f| format!("formation {}", f.0))
        };
        return Err(OpsError::DifferentFormations {
            a: keep.0,
            fa: name(fa),
            b: gone.0,
            fb: name(fb),
        });
    }
    Ok(absorb(model, keep, gone)?)
}

/// Merges `gone` into `keep` without checks: the faces between them are
/// removed except fault faces. Shared by [`merge_regions`] and
/// aggregation.
pub(crate) fn absorb(
    model: &mut Model,
    keep: RegionId,
    gone: RegionId,
) -> Result<Merged, crate::topology::EditError> {
    let between = model.topology().interface(keep, gone);
    let (faults, others): (Vec<FaceId>, Vec<FaceId>) = between
        .iter()
        .partition(|&&f| *model.attributes().face_kind.get(f) == FaceKind::Fault);
    model.bulk(|model| -> Result<(), crate::topology::EditError> {
        model.merge_regions(keep, gone)?;
        model.kill_faces(&others)
    })?;
    let volume = model.region_volume(keep).unwrap_or(f64::NAN);
    Ok(Merged {
        kept: keep,
        gone,
        faces_removed: others.len(),
        faults_kept: faults.len(),
        volume,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::FormationId;
    use crate::mesh::testing::layered_block;
    use crate::ops::Change;

    #[test]
    fn merging_two_layers_of_a_block_keeps_the_volume_and_the_euler_count() {
        let (mut m, r) = layered_block(4);
        let v0: f64 = r.iter().map(|&x| m.region_volume(x).unwrap()).sum();
        let before = Change::snapshot(&m);
        let v12 = m.region_volume(r[1]).unwrap() + m.region_volume(r[2]).unwrap();
        let got = merge_regions(&mut m, r[1], r[2], Rule::Force).unwrap();
        m.validate().unwrap();
        let c = before.to(&m);
        assert_eq!(c.regions, (4, 3));
        assert_eq!(c.box_characteristic, 1);
        assert!(c.euler_ok);
        assert!((got.volume - v12).abs() < 1e-9);
        let v1: f64 = m
            .topology()
            .regions()
            .filter(|&x| x != RegionId::EXTERIOR)
            .map(|x| m.region_volume(x).unwrap())
            .sum();
        assert!((v1 - v0).abs() < 1e-9);
        assert_eq!(m.formation(r[1]), Some(FormationId(1)));
        // The four side faces of each layer stay: 1 + 4 + 4 + 1 top and
        // bottom of the two; only the contact between them went.
        assert_eq!(got.faces_removed, 1);
        // Not neighbours any more (r[0] and r[3] never were).
        assert!(matches!(
            merge_regions(&mut m, r[0], r[3], Rule::Force),
            Err(OpsError::NotAdjacent { .. })
        ));
        assert!(matches!(
            merge_regions(&mut m, r[0], r[2], Rule::Force),
            Err(OpsError::NoRegion(_))
        ));
    }

    #[test]
    fn a_fault_between_merged_regions_stays_as_a_dangling_face() {
        let (mut m, [a, b]) = crate::mesh::testing::stacked_boxes();
        m.set_formation(b, m.formation(a)).unwrap();
        let f = m.topology().interface(a, b)[0];
        let id = m.add_fault("F");
        m.set_face_fault(f, Some(id)).unwrap();
        // A fault across the whole contact separates them: refused.
        assert!(merge_regions(&mut m, a, b, Rule::SameFormation).is_err());
        // Half of the contact is the fault: it stays, dangling, its
        // diagonal a lamina edge (the fault's tip).
        let vs = m.topology().face_vertices(f);
        let (_, g) = m.split_face(f, vs[0], vs[2]).unwrap();
        m.set_face_fault(g, None).unwrap();
        m.set_face_kind(g, FaceKind::Contact).unwrap();
        let before = Change::snapshot(&m);
        let got = merge_regions(&mut m, a, b, Rule::SameFormation).unwrap();
        m.validate().unwrap();
        assert_eq!((got.faces_removed, got.faults_kept), (1, 1));
        assert!(m.topology().is_dangling(f));
        let c = before.to(&m);
        assert_eq!(
            (c.regions, c.dangling, c.box_characteristic),
            ((2, 1), (0, 1), 1)
        );
        assert!(c.euler_ok);
        assert_eq!(m.topology().lamina_edges().len(), 1);
        assert!((got.volume - 2.0).abs() < 1e-12);
    }
}
