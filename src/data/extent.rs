//! The model extent: an axis-aligned box in user coordinates and a CRS label.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::geom::Aabb;

/// Length unit of the user's coordinates. Coordinates are never converted;
/// the unit only labels outputs and scales defaults.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LengthUnit {
    /// Metres.
    #[default]
    M,
    /// Kilometres (Lambert sections are often drawn in km).
    Km,
    /// International feet.
    Ft,
}

impl LengthUnit {
    /// The unit's symbol.
    pub fn symbol(self) -> &'static str {
        match self {
            LengthUnit::M => "m",
            LengthUnit::Km => "km",
            LengthUnit::Ft => "ft",
        }
    }
}

/// The box the model fills, and the coordinate reference it is expressed in.
///
/// ```
/// use terrane::data::ModelExtent;
/// use glam::DVec3;
/// let e = ModelExtent::around(&[DVec3::ZERO, DVec3::new(10.0, 20.0, 5.0)], 0.1, None).unwrap();
/// assert_eq!(e.bounds.min, DVec3::new(-1.0, -2.0, -0.5));
/// assert!(e.contains(DVec3::new(5.0, 5.0, 5.0)));
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelExtent {
    /// The box, in user units.
    pub bounds: Aabb,
    /// Coordinate reference label, e.g. `EPSG:2154`; never interpreted.
    pub crs: Option<String>,
}

impl ModelExtent {
    /// The bounding box of `points` grown by `margin` times its size on each
    /// side (per axis). A flat axis (all points at one z, say) is grown by
    /// `margin` times the largest size instead, so the box never has zero
    /// thickness. `None` when there are no points.
    pub fn around(points: &[DVec3], margin: f64, crs: Option<String>) -> Option<ModelExtent> {
        let b = Aabb::from_points(points)?;
        let size = b.size();
        let largest = size.max_element().max(1.0);
        let grow = DVec3::new(
            if size.x > 0.0 { size.x } else { largest },
            if size.y > 0.0 { size.y } else { largest },
            if size.z > 0.0 { size.z } else { largest },
        ) * margin;
        Some(ModelExtent {
            bounds: Aabb {
                min: b.min - grow,
                max: b.max + grow,
            },
            crs,
        })
    }

    /// True when `p` is inside or on the box.
    pub fn contains(&self, p: DVec3) -> bool {
        p.cmpge(self.bounds.min).all() && p.cmple(self.bounds.max).all()
    }
}
