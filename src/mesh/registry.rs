//! Meshes as attributes of regions (MMT, "Mesh Generation and Management"):
//! a [`MeshSet`] is what a model file carries — several meshes, each a
//! possible realisation of a set of regions, knowing which regions and
//! faces it realises.

use super::{MeshConfig, TetMesh};
use crate::topology::{FaceId, RegionId};
use serde::{Deserialize, Serialize};

/// One registered mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeshEntry {
    /// A name unique in its set (`"coarse"`, `"tetgen-q1.4"` …).
    pub name: String,
    /// Regions (`RegionId.0`) the mesh fills, in id order.
    pub regions: Vec<u32>,
    /// Model faces (`FaceId.0`) the mesh conforms to, in id order.
    pub faces: Vec<u32>,
    /// How it was made.
    pub config: MeshConfig,
    /// The mesh.
    pub mesh: TetMesh,
}

impl MeshEntry {
    /// An entry for `mesh`, deriving the regions and faces it realises.
    pub fn new(name: &str, config: MeshConfig, mesh: TetMesh) -> MeshEntry {
        let regions = mesh.regions().into_iter().map(|r| r.0).collect();
        let mut faces: Vec<u32> = mesh
            .boundary
            .iter()
            .filter_map(|f| mesh.facet_faces.get(f.facet as usize).copied().flatten())
            .collect();
        faces.sort_unstable();
        faces.dedup();
        MeshEntry {
            name: name.to_string(),
            regions,
            faces,
            config,
            mesh,
        }
    }

    /// Does this mesh realise region `r`?
    pub fn realises_region(&self, r: RegionId) -> bool {
        self.regions.binary_search(&r.0).is_ok()
    }

    /// Does this mesh conform to model face `f`?
    pub fn realises_face(&self, f: FaceId) -> bool {
        self.faces.binary_search(&f.0).is_ok()
    }
}

/// The meshes of a model, serialised with it.
///
/// ```
/// use terrane::mesh::{mesh_model, MeshBackend, MeshConfig, MeshSet};
/// use terrane::mesh::testing::unit_cube;
/// let (model, r) = unit_cube();
/// let cfg = MeshConfig { backend: MeshBackend::Pure, ..MeshConfig::default() };
/// let (mesh, _) = mesh_model(&model, &cfg).unwrap();
/// let mut set = MeshSet::default();
/// set.insert("coarse", cfg, mesh);
/// assert_eq!(set.for_region(r).count(), 1);
/// assert!(set.get("coarse").unwrap().faces.len() == 6);
/// ```
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeshSet {
    /// Registered meshes, in insertion order.
    pub meshes: Vec<MeshEntry>,
}

impl MeshSet {
    /// Register `mesh` under `name`, replacing a mesh of that name;
    /// returns its index.
    pub fn insert(&mut self, name: &str, config: MeshConfig, mesh: TetMesh) -> usize {
        self.insert_entry(MeshEntry::new(name, config, mesh))
    }

    /// Register `entry`, replacing a mesh of its name; returns its index.
    pub fn insert_entry(&mut self, entry: MeshEntry) -> usize {
        if let Some(i) = self.meshes.iter().position(|m| m.name == entry.name) {
            self.meshes[i] = entry;
            i
        } else {
            self.meshes.push(entry);
            self.meshes.len() - 1
        }
    }

    /// The mesh called `name`.
    pub fn get(&self, name: &str) -> Option<&MeshEntry> {
        self.meshes.iter().find(|m| m.name == name)
    }

    /// Remove and return the mesh called `name`.
    pub fn remove(&mut self, name: &str) -> Option<MeshEntry> {
        let i = self.meshes.iter().position(|m| m.name == name)?;
        Some(self.meshes.remove(i))
    }

    /// Every mesh that realises region `r`.
    pub fn for_region(&self, r: RegionId) -> impl Iterator<Item = &MeshEntry> + '_ {
        self.meshes.iter().filter(move |m| m.realises_region(r))
    }

    /// Drop every mesh that realises one of `regions` (after an operator
    /// changed their geometry, the meshes no longer realise them).
    pub fn invalidate(&mut self, regions: &[RegionId]) -> usize {
        let before = self.meshes.len();
        self.meshes
            .retain(|m| !regions.iter().any(|&r| m.realises_region(r)));
        before - self.meshes.len()
    }

    /// True when no mesh is registered.
    pub fn is_empty(&self) -> bool {
        self.meshes.is_empty()
    }
}
