//! The model space of an inversion: what a move may change, and its prior.
//!
//! * **Contact groups**: the contact sites of one uncertain observation
//!   (one contact point's pair, one trace's pairs, one surface's pairs:
//!   rules `trace`, `oriented`, `surface`, `pointcloud`) move
//!   together by one vertical offset θ, whose prior is `N(0, e²)` with `e`
//!   the observation's uncertainty (its source's `uncertainty`, or a
//!   trace's own when larger, as in the ensembles). Only sites at or below
//!   `deeper_than` take part when it is given: the deep, poorly known part
//!   of a section moves, its outcrop stays.
//! * **Densities**: a formation with a density and a `density_sd` has
//!   prior `N(density, density_sd²)`.
//!
//! Why vertical offsets: the gravity constrains depths, a group keeps its
//! shape (a contact pair stays a pair straddling its contact), and the
//! monitored quantity, the depth of a contact, is the parameter itself.

use std::collections::BTreeMap;

use glam::DVec3;

use super::InvertError;
use crate::data::{FormationId, FormationKind, FormationTable, GeoData};
use crate::discretize::{Rule, Site};

/// One contact group: sites that move together by a vertical offset.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// The observation, as its provenance reads (file, line, object).
    pub name: String,
    /// Indices of its sites.
    pub sites: Vec<usize>,
    /// Prior standard deviation of the offset (m).
    pub sigma: f64,
    /// Mean elevation of its sites before any move (m): the monitored
    /// depth is this plus the offset.
    pub depth: f64,
}

/// One density parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct DensityParam {
    /// The formation.
    pub formation: FormationId,
    /// Its name.
    pub name: String,
    /// Prior mean (kg/m³).
    pub mean: f64,
    /// Prior standard deviation (kg/m³).
    pub sd: f64,
}

/// What the chains walk through.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModelSpace {
    /// Contact groups.
    pub groups: Vec<Group>,
    /// Densities.
    pub densities: Vec<DensityParam>,
}

impl ModelSpace {
    /// The space of `sites` made from `data`: a group per observation with
    /// an uncertainty, of its contact pairs (drill-hole, map, point,
    /// exterior, fault and interpolated sites stay fixed: moving them
    /// vertically would break a hole, lift a map off its DEM or move what
    /// has no uncertainty of its own), a density parameter per formation
    /// with a `density_sd`. Refused when nothing can move.
    ///
    /// ```
    /// use terrane::invert::ModelSpace;
    /// let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ensemble/project.toml");
    /// let p = terrane::Project::open(&path).unwrap();
    /// let d = p.sites().unwrap();
    /// let space = ModelSpace::from_data(p.data(), &d.sites, &d.formations, None).unwrap();
    /// // A drill hole stays; the density of Lower (2700 ± 50) can move.
    /// assert!(space.groups.is_empty());
    /// assert_eq!((space.densities[0].mean, space.densities[0].sd), (2700.0, 50.0));
    /// ```
    pub fn from_data(
        data: &GeoData,
        sites: &[Site],
        formations: &FormationTable,
        deeper_than: Option<f64>,
    ) -> Result<ModelSpace, InvertError> {
        let mut by_obs: BTreeMap<String, Group> = BTreeMap::new();
        for (i, s) in sites.iter().enumerate() {
            let kind = formations.get(s.formation).map(|f| f.kind);
            let contact = matches!(
                s.rule,
                Rule::Trace | Rule::Oriented | Rule::Surface | Rule::PointCloud
            );
            if kind != Some(FormationKind::Formation) || !contact {
                continue;
            }
            if deeper_than.is_some_and(|z| s.position.z > z) {
                continue;
            }
            let source = s
                .observation
                .source
                .and_then(|k| data.sources.get(k.0 as usize));
            let mut e = source.map_or(0.0, |x| x.uncertainty);
            if let Some(t) = data.traces.iter().find(|t| t.provenance == s.observation) {
                e = e.max(t.uncertainty);
            }
            if e <= 0.0 {
                continue;
            }
            let name = describe(&s.observation);
            let g = by_obs.entry(name.clone()).or_insert(Group {
                name,
                sites: Vec::new(),
                sigma: e,
                depth: 0.0,
            });
            g.sites.push(i);
        }
        let mut groups: Vec<Group> = by_obs.into_values().collect();
        for g in &mut groups {
            g.depth =
                g.sites.iter().map(|&i| sites[i].position.z).sum::<f64>() / g.sites.len() as f64;
        }
        let mut densities = Vec::new();
        for (id, f) in formations.iter() {
            if let (Some(mean), Some(sd)) = (f.density, f.density_sd) {
                if sd > 0.0 {
                    densities.push(DensityParam {
                        formation: id,
                        name: f.name.clone(),
                        mean,
                        sd,
                    });
                }
            }
        }
        let space = ModelSpace { groups, densities };
        if space.is_empty() {
            return Err(InvertError::EmptySpace);
        }
        Ok(space)
    }

    /// Number of parameters.
    pub fn len(&self) -> usize {
        self.groups.len() + self.densities.len()
    }

    /// True when nothing can move.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The positions of group `g`'s sites at offset `theta`, from the
    /// positions `base` they had at offset 0.
    pub fn moved(&self, g: usize, base: &[DVec3], theta: f64) -> Vec<(usize, DVec3)> {
        self.groups[g]
            .sites
            .iter()
            .map(|&i| (i, base[i] + DVec3::Z * theta))
            .collect()
    }
}

/// `file:line object` of a provenance, the group's key and name.
fn describe(p: &crate::data::Provenance) -> String {
    let mut s = p.file.clone();
    if let Some(l) = p.line {
        s.push_str(&format!(":{l}"));
    }
    if let Some(o) = &p.object {
        s.push(' ');
        s.push_str(o);
    }
    s
}
