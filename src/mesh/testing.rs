//! Small hand-built models for tests, examples and benchmarks: prisms of
//! a polygonal footprint cut by planar surfaces into layers (a unit cube,
//! two stacked boxes, a box cut by a slanted interface, an L-shaped block,
//! a multi-layer block with tilted interfaces).
//!
//! ```
//! use terrane::mesh::testing::slanted_box;
//! let (model, [lower, upper]) = slanted_box();
//! model.validate().unwrap();
//! assert!((model.region_volume(lower).unwrap() - 1.0).abs() < 1e-12);
//! assert!((model.region_volume(upper).unwrap() - 1.0).abs() < 1e-12);
//! ```

use crate::data::FormationId;
use crate::topology::{Model, RegionId};
use glam::{DVec2, DVec3};

/// A plane `z = a + b·x + c·y`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Height at the origin.
    pub a: f64,
    /// Slope along x.
    pub b: f64,
    /// Slope along y.
    pub c: f64,
}

impl Surface {
    /// The horizontal plane `z = h`.
    pub fn flat(h: f64) -> Surface {
        Surface {
            a: h,
            b: 0.0,
            c: 0.0,
        }
    }

    fn at(&self, p: DVec2) -> DVec3 {
        DVec3::new(p.x, p.y, self.a + self.b * p.x + self.c * p.y)
    }
}

/// The prism over `footprint` (a simple polygon, counter-clockwise seen
/// from above) between consecutive `surfaces` (bottom first; they must
/// not cross over the footprint): one region per layer, formation k for
/// layer k, validated and radially sorted.
///
/// # Panics
/// If the surfaces cross (the model would be invalid); these are fixtures.
pub fn prism_stack(footprint: &[DVec2], surfaces: &[Surface]) -> (Model, Vec<RegionId>) {
    let mut m = Model::new();
    let ext = RegionId::EXTERIOR;
    let n = footprint.len();
    let layers: Vec<RegionId> = (0..surfaces.len() - 1)
        .map(|k| m.add_region(Some(FormationId(k as u32))))
        .collect();
    let rings: Vec<Vec<_>> = surfaces
        .iter()
        .map(|s| footprint.iter().map(|&p| m.add_vertex(s.at(p))).collect())
        .collect();
    let bottom: Vec<_> = rings[0].iter().rev().copied().collect();
    m.add_face(&bottom, ext, layers[0]).expect("bottom");
    for (k, ring) in rings.iter().enumerate().skip(1) {
        // Normal up: the layer above is in front.
        let front = layers.get(k).copied().unwrap_or(ext);
        m.add_face(ring, front, layers[k - 1]).expect("surface");
    }
    for (k, &layer) in layers.iter().enumerate() {
        for i in 0..n {
            let j = (i + 1) % n;
            let (b, t) = (&rings[k], &rings[k + 1]);
            m.add_face(&[b[i], b[j], t[j], t[i]], ext, layer)
                .expect("side");
        }
    }
    m.sort_radial_all().expect("radial order");
    m.validate().expect("a valid prism stack");
    (m, layers)
}

/// The square [0, size]², counter-clockwise.
pub fn square(size: f64) -> Vec<DVec2> {
    vec![
        DVec2::new(0.0, 0.0),
        DVec2::new(size, 0.0),
        DVec2::new(size, size),
        DVec2::new(0.0, size),
    ]
}

/// The unit cube, one region.
pub fn unit_cube() -> (Model, RegionId) {
    let (m, r) = prism_stack(&square(1.0), &[Surface::flat(0.0), Surface::flat(1.0)]);
    (m, r[0])
}

/// Two unit boxes stacked along z, sharing the face z = 1.
pub fn stacked_boxes() -> (Model, [RegionId; 2]) {
    let (m, r) = prism_stack(
        &square(1.0),
        &[Surface::flat(0.0), Surface::flat(1.0), Surface::flat(2.0)],
    );
    (m, [r[0], r[1]])
}

/// The box \[0,1\]² × \[0,2\] cut by the slanted plane z = 0.75 + 0.5·x
/// (dyadic, so midpoints of its points stay exactly on it); both parts
/// have volume 1.
pub fn slanted_box() -> (Model, [RegionId; 2]) {
    let cut = Surface {
        a: 0.75,
        b: 0.5,
        c: 0.0,
    };
    let (m, r) = prism_stack(&square(1.0), &[Surface::flat(0.0), cut, Surface::flat(2.0)]);
    (m, [r[0], r[1]])
}

/// An L-shaped block (three unit cubes) of height 1: a non-convex region.
pub fn l_shape() -> (Model, RegionId) {
    let l = [
        (0.0, 0.0),
        (2.0, 0.0),
        (2.0, 1.0),
        (1.0, 1.0),
        (1.0, 2.0),
        (0.0, 2.0),
    ]
    .map(|(x, y)| DVec2::new(x, y));
    let (m, r) = prism_stack(&l, &[Surface::flat(0.0), Surface::flat(1.0)]);
    (m, r[0])
}

/// A 4 × 4 × 3 block cut into `layers` layers by tilted planar contacts
/// (alternating dips along x and y), the benchmark model.
pub fn layered_block(layers: usize) -> (Model, Vec<RegionId>) {
    let h = 3.0 / layers as f64;
    let mut surfaces = vec![Surface::flat(0.0)];
    for k in 1..layers {
        let (b, c) = if k % 2 == 1 {
            (0.0625, 0.0)
        } else {
            (0.0, -0.0625)
        };
        // Centred on the layer boundary k·h: the contact rises 0.25 across
        // the block, much less than a layer, so contacts never cross.
        let a = if k % 2 == 1 {
            k as f64 * h - 0.125
        } else {
            k as f64 * h + 0.125
        };
        surfaces.push(Surface { a, b, c });
    }
    surfaces.push(Surface::flat(3.0));
    prism_stack(&square(4.0), &surfaces)
}

/// The first region of `plc` whose volume in `mesh` differs from the
/// PLC's by more than 1e-9 relative, as a message, or `None` when every
/// region matches (the volume check of the mesh tests and benchmarks).
///
/// ```
/// use terrane::mesh::testing::{region_volume_mismatch, unit_cube};
/// use terrane::mesh::{mesh_model, MeshBackend, MeshConfig, Plc};
/// let (model, _) = unit_cube();
/// let plc = Plc::from_model(&model).unwrap();
/// let cfg = MeshConfig { backend: MeshBackend::Pure, ..MeshConfig::default() };
/// let (mesh, _) = mesh_model(&model, &cfg).unwrap();
/// assert_eq!(region_volume_mismatch(&plc, &mesh), None);
/// ```
pub fn region_volume_mismatch(plc: &super::Plc, mesh: &super::TetMesh) -> Option<String> {
    plc.seeds.iter().find_map(|s| {
        let want = plc.region_volume(s.region);
        let got = mesh.region_volume(s.region);
        ((got - want).abs() > 1e-9 * want)
            .then(|| format!("region {:?}: {got} vs {want}", s.region))
    })
}
