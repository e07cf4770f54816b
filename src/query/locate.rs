//! The formation and region at points of a saved model, answered from its
//! boundary representation: [`ModelLocator`] wraps the exact vertical ray
//! shooting of [`ColumnLocator`] with the model's formation table, so that
//! every query (`terrane locate`, sections, the geological map, grids)
//! answers for the model actually given — raw Voronoi polygons or smoothed
//! triangles — and not for the nearest site it was built from.

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::columns::{ColumnLocator, QueryError};
use crate::data::{FormationId, FormationKind, FormationTable};
use crate::geom::Aabb;
use crate::topology::{Model, RegionId};

/// Where a point is: its region and that region's formation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Location {
    /// The region ([`RegionId::EXTERIOR`] for the air inside the box).
    pub region: RegionId,
    /// Its formation: the region's, or for the exterior the table's first
    /// exterior formation (air); `None` when the model names none.
    pub formation: Option<FormationId>,
}

/// Point location in a model's regions and formations (see the
/// [module docs](self)).
///
/// ```
/// use glam::DVec3;
/// use terrane::data::{Formation, FormationTable};
/// use terrane::geom::Aabb;
/// use terrane::query::ModelLocator;
/// use terrane::topology::{Model, RegionId};
/// let mut t = FormationTable::new();
/// let granite = t.insert(Formation::new("Granite")).unwrap();
/// // A unit tetrahedron of granite in a unit box of air.
/// let mut m = Model::new();
/// let r = m.add_region(Some(granite));
/// let p = [DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
/// let v: Vec<_> = p.iter().map(|&x| m.add_vertex(x)).collect();
/// for f in [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]] {
///     m.add_face(&[v[f[0]], v[f[1]], v[f[2]]], RegionId::EXTERIOR, r).unwrap();
/// }
/// let b = Aabb { min: DVec3::ZERO, max: DVec3::ONE };
/// let loc = ModelLocator::new(&m, &t, &b).unwrap();
/// let found = loc.locate(&[DVec3::splat(0.1), DVec3::splat(0.9), DVec3::splat(2.0)]);
/// assert_eq!(found[0].unwrap().formation, Some(granite));
/// assert_eq!(found[1].unwrap().region, RegionId::EXTERIOR);
/// assert_eq!(found[2], None); // outside the box
/// // The top of the rock in the column at (0.25, 0.25): the slanted face.
/// let top = loc.top_of_rock(&[glam::DVec2::new(0.25, 0.25)]);
/// assert!((top[0].unwrap().0 - 0.5).abs() < 1e-12);
/// ```
pub struct ModelLocator {
    columns: ColumnLocator,
    formations: FormationTable,
    /// Formation of each region, by region index.
    region_formation: Vec<Option<FormationId>>,
    bounds: Aabb,
}

impl ModelLocator {
    /// Prepares `model` (with its formation table and box, world
    /// coordinates) for point location.
    pub fn new(
        model: &Model,
        formations: &FormationTable,
        bounds: &Aabb,
    ) -> Result<ModelLocator, QueryError> {
        let columns = ColumnLocator::new(model, bounds)?;
        let air = formations.exterior();
        let n = model
            .topology
            .regions()
            .map(|r| r.index() + 1)
            .max()
            .unwrap_or(1);
        let mut region_formation = vec![None; n];
        for r in model.topology.regions() {
            region_formation[r.index()] = model.formation(r);
        }
        // The exterior has no formation of its own in the model; inside
        // the box it is the air.
        if region_formation[RegionId::EXTERIOR.index()].is_none() {
            region_formation[RegionId::EXTERIOR.index()] = air;
        }
        Ok(ModelLocator {
            columns,
            formations: formations.clone(),
            region_formation,
            bounds: *bounds,
        })
    }

    /// The model box (world coordinates).
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The formation table.
    pub fn formations(&self) -> &FormationTable {
        &self.formations
    }

    /// The ray shooter underneath.
    pub fn columns(&self) -> &ColumnLocator {
        &self.columns
    }

    /// The location of a region: the region with its formation (the
    /// air for the exterior, when the table has one).
    pub fn location(&self, region: RegionId) -> Location {
        Location {
            region,
            formation: self.region_formation.get(region.index()).copied().flatten(),
        }
    }

    /// Is `region` rock (neither the exterior nor an exterior formation)?
    pub fn is_rock(&self, region: RegionId) -> bool {
        region != RegionId::EXTERIOR
            && self
                .location(region)
                .formation
                .and_then(|f| self.formations.get(f))
                .is_none_or(|f| f.kind != FormationKind::Exterior)
    }

    /// The location of each point (world coordinates), `None` outside
    /// the box; batched by column, in parallel, answers in the order
    /// given. A point exactly on a face takes the region above it.
    pub fn locate(&self, points: &[DVec3]) -> Vec<Option<Location>> {
        self.columns
            .locate(points)
            .into_iter()
            .map(|r| r.map(|r| self.location(r)))
            .collect()
    }

    /// The top of the rock in each map column (world x, y): the highest
    /// point of the column inside the box below which the model is rock,
    /// with the location just below it — exactly the crossing of the
    /// column with the topographic surface of the model, or the box top
    /// where rock reaches it. `None` outside the box's plan or where the
    /// column holds no rock.
    pub fn top_of_rock(&self, columns: &[DVec2]) -> Vec<Option<(f64, Location)>> {
        let b = self.bounds;
        columns
            .par_iter()
            .map(|q| {
                if !(q.x >= b.min.x && q.x <= b.max.x && q.y >= b.min.y && q.y <= b.max.y) {
                    return None;
                }
                let hits = self.columns.crossings(q.x, q.y);
                // Walk down from the box top: the region there, then the
                // region below each crossing.
                let inside: Vec<_> = hits
                    .iter()
                    .filter(|h| h.z >= b.min.z && h.z <= b.max.z)
                    .collect();
                let top = match inside.last() {
                    Some(h) if h.z < b.max.z => h.above,
                    Some(h) => h.below,
                    // No face in the column: all air.
                    None => RegionId::EXTERIOR,
                };
                if self.is_rock(top) {
                    return Some((b.max.z, self.location(top)));
                }
                inside
                    .iter()
                    .rev()
                    .find(|h| self.is_rock(h.below))
                    .map(|h| (h.z, self.location(h.below)))
            })
            .collect()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::data::{Formation, Provenance, Rgb};
    use crate::discretize::{Rule, Site};
    use crate::reconstruct::{reconstruct, Config, Reconstruction};

    /// Sites on a 50 m lattice in a 400 m box at a UTM-like origin: air
    /// above z0 + 100 (`Top` there too without `air`), `Top` between z0
    /// and z0 + 100, `Base` below.
    pub(crate) fn layered(with_air: bool) -> (Reconstruction, [FormationId; 3], f64) {
        let mut t = FormationTable::new();
        let air = t
            .insert(Formation::new("Air").with_kind(FormationKind::Exterior))
            .unwrap();
        let top = t
            .insert(Formation::new("Top").with_color(Rgb([200, 60, 40])))
            .unwrap();
        let base = t
            .insert(Formation::new("Base").with_color(Rgb([40, 90, 200])))
            .unwrap();
        let o = DVec3::new(350_000.0, 5_400_000.0, 200.0);
        let mut sites = Vec::new();
        for i in 0..8 {
            for j in 0..8 {
                for k in 0..8 {
                    let p = DVec3::new(i as f64, j as f64, k as f64) * 50.0 - 175.0;
                    let f = match p.z {
                        z if z > 100.0 && with_air => air,
                        z if z > 0.0 => top,
                        _ => base,
                    };
                    sites.push(Site {
                        position: o + p,
                        formation: f,
                        rule: Rule::Point,
                        observation: Provenance::line("lattice.csv", 1),
                        side: None,
                    });
                }
            }
        }
        let b = Aabb {
            min: o - DVec3::splat(200.0),
            max: o + DVec3::splat(200.0),
        };
        let r = reconstruct(&sites, &t, &b, &Config::default()).unwrap();
        (r, [air, top, base], o.z)
    }

    /// Moves the Top/Base contact of [`layered`] up by `lift` (its
    /// vertices on the box sides too, which keeps the box faces planar):
    /// the boundary representation then disagrees with the nearest site
    /// between z0 and z0 + lift, as a smoothed model does.
    pub(crate) fn lift_contact(r: &mut Reconstruction, z0: f64, lift: f64) {
        let verts: Vec<_> = r.model.topology.vertices().collect();
        for v in verts {
            let p = r.model.position(v).unwrap();
            if (p.z + r.model.geometry.origin.z - z0).abs() < 1e-6 {
                r.model.geometry.positions.set(v, Some(p + DVec3::Z * lift));
            }
        }
    }

    /// Uniform points in `b`, reproducible.
    fn points(b: &Aabb, n: usize) -> Vec<DVec3> {
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let mut u = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| b.min + b.size() * DVec3::new(u(), u(), u()))
            .collect()
    }

    #[test]
    fn formations_and_top_of_rock_are_those_of_the_faces() {
        let (mut r, [air, top, base], z0) = layered(true);
        let b = r.bounds;
        let truth = |z: f64, lift: f64| {
            if z > z0 + 100.0 {
                air
            } else if z > z0 + lift {
                top
            } else {
                base
            }
        };
        let pts = points(&b, 4000);
        let near: Vec<_> = r.locate_many(&pts);
        for lift in [0.0, 30.0] {
            if lift > 0.0 {
                lift_contact(&mut r, z0, lift);
                r.model.validate().unwrap();
            }
            let loc = ModelLocator::new(&r.model, &r.formations, &b).unwrap();
            let found = loc.locate(&pts);
            let mut moved = 0;
            for ((p, l), n) in pts.iter().zip(&found).zip(&near) {
                let l = l.unwrap();
                assert_eq!(l.formation, Some(truth(p.z, lift)), "{p}, lift {lift}");
                assert_eq!(l.region == RegionId::EXTERIOR, l.formation == Some(air));
                if n.unwrap().formation != l.formation.unwrap() {
                    moved += 1;
                    assert!(p.z > z0 && p.z < z0 + lift, "{p}");
                }
            }
            if lift > 0.0 {
                // 30 m of a 400 m box: about 7.5% of the points.
                assert!(moved > 200, "{moved}");
            } else {
                assert_eq!(moved, 0);
            }
            // The top of the rock is the air contact, exactly.
            let cols: Vec<DVec2> = pts.iter().map(|p| p.truncate()).collect();
            for (c, t) in cols.iter().zip(loc.top_of_rock(&cols)) {
                let (z, l) = t.unwrap();
                assert!((z - (z0 + 100.0)).abs() < 1e-9, "{c}: {z}");
                assert_eq!(l.formation, Some(top));
            }
            let far = [b.max.truncate() + DVec2::ONE];
            assert_eq!(loc.top_of_rock(&far), vec![None]);
            assert_eq!(loc.locate(&[b.max + DVec3::ONE]), vec![None]);
        }
    }

    #[test]
    fn rock_up_to_the_box_top_has_its_top_there() {
        let (r, [_, top, _], _) = layered(false);
        let loc = ModelLocator::new(&r.model, &r.formations, &r.bounds).unwrap();
        let cols = [r.bounds.center().truncate(), r.bounds.min.truncate()];
        for got in loc.top_of_rock(&cols) {
            let (z, l) = got.unwrap();
            assert_eq!(z, r.bounds.max.z);
            assert_eq!(l.formation, Some(top));
            assert_ne!(l.region, RegionId::EXTERIOR);
        }
    }
}
