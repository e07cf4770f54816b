//! A labelled [`Grid`] as the writers' neutral record
//! ([`crate::io::grid_export::GridExport`]).

use super::label::Grid;
use super::GridError;
use crate::io::export::Legend;
use crate::io::grid_export::{GridArray, GridExport, GridValues};

/// Optional properties written beside the codes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExportOptions {
    /// Each formation's volume fraction (`fraction_<name>`), when the
    /// grid was labelled with fractions.
    pub fractions: bool,
    /// The cell density (kg/m³, [`Grid::density`]).
    pub density: bool,
}

impl Grid {
    /// The grid's properties for a writer: `formation` (codes of the
    /// legend), `region`, then the fractions and the density asked for.
    ///
    /// ```
    /// # use glam::{DVec2, DVec3};
    /// # use terrane::data::{Formation, FormationTable};
    /// # use terrane::grid::{label, ExportOptions, GridSpec, LabelOptions};
    /// # use terrane::mesh::testing::{prism_stack, Surface};
    /// # use terrane::query::ModelLocator;
    /// # let foot = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)].map(|(x, y)| DVec2::new(x, y));
    /// # let (m, _) = prism_stack(&foot, &[Surface::flat(0.0), Surface::flat(10.0)]);
    /// # let mut t = FormationTable::new();
    /// # t.insert(Formation::new("Rock").with_density(2700.0)).unwrap();
    /// # let b = terrane::geom::Aabb { min: DVec3::ZERO, max: DVec3::splat(10.0) };
    /// # let loc = ModelLocator::new(&m, &t, &b).unwrap();
    /// let g = label(&loc, &GridSpec::regular(&b, [2, 2, 2]).unwrap(), &LabelOptions::default()).unwrap();
    /// let e = g.export("rock", &ExportOptions { density: true, ..Default::default() }).unwrap();
    /// let names: Vec<_> = e.arrays.iter().map(|a| a.name.as_str()).collect();
    /// assert_eq!(names, ["formation", "region", "density"]);
    /// ```
    pub fn export(&self, name: &str, opts: &ExportOptions) -> Result<GridExport, GridError> {
        let spec = self.spec();
        let mut arrays = vec![
            GridArray {
                name: "formation".into(),
                values: GridValues::I32(self.formation().to_vec()),
            },
            GridArray {
                name: "region".into(),
                values: GridValues::I32(self.region().to_vec()),
            },
        ];
        if opts.fractions {
            let fr = self.fractions().ok_or_else(|| {
                GridError::Spec("fractions asked for a grid labelled without them".into())
            })?;
            for (f, v) in fr.values.iter().enumerate() {
                let n = &self.formations().formations()[f].name;
                arrays.push(GridArray {
                    name: format!("fraction_{n}"),
                    values: GridValues::F32(v.clone()),
                });
            }
        }
        if opts.density {
            arrays.push(GridArray {
                name: "density".into(),
                values: GridValues::F32(self.density()?),
            });
        }
        Ok(GridExport {
            name: name.to_string(),
            edges: [0, 1, 2].map(|a| spec.edges(a).to_vec()),
            spacing: spec.spacing(),
            arrays,
            legend: Legend::from_table(self.formations()),
            densities: self
                .formations()
                .formations()
                .iter()
                .map(|f| f.density)
                .collect(),
        })
    }
}
