//! Format version 2 of the binary model file: the model as named columns.
//!
//! The header (magic, version) is followed by one MessagePack map with
//! named fields, as in version 1, so the file stays self-describing: the
//! small tables (formations, faults, meshes, edits, metric) are ordinary
//! serde values, and the bulk — the Radial Edge stores, positions, planes,
//! attribute columns and the sites — is a map from column name to bytes
//! (`crate::codec`: integers as predicted, zigzagged varints, floats bit
//! for bit). Links are kept slot for slot, so the loaded model equals the
//! saved one; `topology::pack` leaves out what the other columns
//! determine. Sites share their formation, rule, provenance and side
//! through a table of the distinct combinations, one index per site.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;

use super::ModelFile;
use crate::codec::{to_u32, Columns, PackError};
use crate::data::{FormationId, FormationTable, LengthUnit, Provenance, Rule, Side, Site};
use crate::geom::Aabb;
use crate::topology::{Fault, Model, UnpackError};

/// What sites share: everything but the position.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
struct SiteKind {
    formation: FormationId,
    rule: Rule,
    observation: Provenance,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    side: Option<Side>,
}

/// The body of a version-2 binary file.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct PackedFile {
    version: u32,
    #[serde(default)]
    name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    crs: Option<String>,
    #[serde(default)]
    units: LengthUnit,
    bounds: Aabb,
    formations: FormationTable,
    #[serde(default, skip_serializing_if = "crate::mesh::MeshSet::is_empty")]
    meshes: crate::mesh::MeshSet,
    #[serde(default, skip_serializing_if = "crate::geom::Metric::is_isotropic")]
    metric: crate::geom::Metric,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    edits: Vec<String>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    faults: Vec<Fault>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    site_kinds: Vec<SiteKind>,
    columns: Columns,
}

impl PackedFile {
    /// The columns of `file`.
    pub(super) fn pack(file: &ModelFile) -> PackedFile {
        let mut columns = Columns::default();
        file.model.pack(&mut columns);
        let mut kinds: Vec<SiteKind> = Vec::new();
        let mut index: HashMap<SiteKind, u64> = HashMap::new();
        let mut site_kind = Vec::with_capacity(file.sites.len());
        for s in &file.sites {
            let k = SiteKind {
                formation: s.formation,
                rule: s.rule,
                observation: s.observation.clone(),
                side: s.side,
            };
            let i = *index.entry(k.clone()).or_insert_with(|| {
                kinds.push(k);
                kinds.len() as u64 - 1
            });
            site_kind.push(i);
        }
        columns.put_ints("site.kind", &site_kind);
        for (k, name) in ["site.x", "site.y", "site.z"].into_iter().enumerate() {
            let c: Vec<f64> = file.sites.iter().map(|s| s.position[k]).collect();
            columns.put_f64s(name, &c);
        }
        columns.deflate_all();
        PackedFile {
            version: super::FORMAT_VERSION,
            name: file.name.clone(),
            crs: file.crs.clone(),
            units: file.units,
            bounds: file.bounds,
            formations: file.formations.clone(),
            meshes: file.meshes.clone(),
            metric: file.metric,
            edits: file.edits.clone(),
            faults: file.model.attributes().faults.clone(),
            site_kinds: kinds,
            columns,
        }
    }

    /// The body's version field.
    pub(super) fn version(&self) -> u32 {
        self.version
    }

    /// The model file these columns hold; its topology is validated.
    pub(super) fn unpack(self) -> Result<ModelFile, UnpackError> {
        let c = &self.columns.decode()?;
        let model = Model::unpack(c, self.faults)?;
        let kind = c.ints("site.kind")?;
        let xyz = ["site.x", "site.y", "site.z"].map(|n| c.f64s_n(n, kind.len()));
        let [x, y, z] = xyz;
        let (x, y, z) = (x?, y?, z?);
        let sites = kind
            .iter()
            .enumerate()
            .map(|(i, &k)| {
                let k = self
                    .site_kinds
                    .get(to_u32("site.kind", k)? as usize)
                    .ok_or_else(|| {
                        PackError::bad(
                            "site.kind",
                            format!("site {i} has kind {k} of {}", self.site_kinds.len()),
                        )
                    })?;
                Ok(Site {
                    position: glam::DVec3::new(x[i], y[i], z[i]),
                    formation: k.formation,
                    rule: k.rule,
                    observation: k.observation.clone(),
                    side: k.side,
                })
            })
            .collect::<Result<Vec<_>, PackError>>()?;
        Ok(ModelFile {
            version: self.version,
            name: self.name,
            crs: self.crs,
            units: self.units,
            bounds: self.bounds,
            formations: self.formations,
            sites,
            model,
            meshes: self.meshes,
            metric: self.metric,
            edits: self.edits,
        })
    }

    /// Bytes per column, largest first.
    pub(super) fn column_sizes(&self) -> Vec<(String, usize)> {
        self.columns.sizes()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{decode, encode, ModelFile, NativeFormat, BINARY_MAGIC};
    use crate::data::{Formation, FormationTable};

    fn file() -> ModelFile {
        let (m, _) = crate::mesh::testing::stacked_boxes();
        let mut t = FormationTable::new();
        for n in ["A", "B"] {
            t.insert(Formation::new(n)).unwrap();
        }
        let b = crate::geom::Aabb {
            min: glam::DVec3::ZERO,
            max: glam::DVec3::new(1.0, 1.0, 2.0),
        };
        ModelFile::new("two", b, t, m)
    }

    /// Files written before the columnar layout (version 1: the serde
    /// schema of `ModelFile` in MessagePack) still load, to the same model.
    #[test]
    fn version_1_binary_files_still_load() {
        let mut f = file();
        f.version = 1;
        let mut bytes = BINARY_MAGIC.to_vec();
        bytes.extend_from_slice(&1u32.to_le_bytes());
        rmp_serde::encode::write_named(&mut bytes, &f).unwrap();
        let back = decode("old.bin", &bytes).unwrap();
        assert_eq!(back, f);
        assert_eq!(back.version(), 1);
        // Saved again, it is a version-2 file of the same model.
        let again = decode("new.bin", &encode(&back, NativeFormat::Binary).unwrap()).unwrap();
        assert_eq!(again.version(), super::super::FORMAT_VERSION);
        assert_eq!(again.model(), f.model());
    }

    /// The layout is self-describing: a column the reader needs and does
    /// not find is named.
    #[test]
    fn a_missing_column_is_named() {
        let mut p = super::PackedFile::pack(&file());
        assert!(p.column_sizes().iter().any(|(n, _)| n == "edge_use.radial"));
        p.columns.remove("edge_use.radial");
        let e = p.unpack().unwrap_err().to_string();
        assert_eq!(e, "column `edge_use.radial` is missing");
    }
}
