//! A [`Section`]'s polygons and contact lines drawn into a picture: each
//! pixel row is cut by the rings' edges (even–odd, per polygon) and the
//! spans between crossings painted in the polygon's colour; the contact
//! segments are drawn on top as exact lines, not where pixels change.

use glam::DVec2;

use super::cut::Section;
use super::{colour, in_table_order, CONTACT, LEFT, OUTSIDE, TOP};
use crate::data::FormationId;
use crate::picture::Image;
use crate::query::{Location, ModelLocator};

/// Formations with a polygon in the section, in table order.
pub(super) fn present(r: &ModelLocator, s: &Section) -> Vec<FormationId> {
    in_table_order(r, s.polygons.iter().filter_map(|p| p.formation))
}

/// Paints `s` into the `pw × ph` plot at (LEFT, TOP) showing the section
/// coordinates `extent` (`[[u_min, u_max], [v_min, v_max]]`, v upwards).
pub(super) fn draw(
    img: &mut Image,
    r: &ModelLocator,
    s: &Section,
    (pw, ph): (u32, u32),
    extent: [[f64; 2]; 2],
) {
    let [eu, ev] = extent;
    let sx = pw as f64 / (eu[1] - eu[0]);
    let sy = ph as f64 / (ev[1] - ev[0]);
    // Pixel coordinates (continuous, y down) of a section point.
    let px = |p: DVec2| DVec2::new((p.x - eu[0]) * sx, (ev[1] - p.y) * sy);
    let mut rows = vec![OUTSIDE; (pw * ph) as usize];
    for poly in &s.polygons {
        let c = colour(
            r,
            Some(Location {
                region: poly.region,
                formation: poly.formation,
            }),
        );
        let rings: Vec<Vec<DVec2>> = poly
            .rings
            .iter()
            .map(|ring| ring.iter().map(|&p| px(p)).collect())
            .collect();
        let (lo, hi) = rings
            .iter()
            .flatten()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.y), b.max(p.y))
            });
        let first = (lo - 0.5).ceil().max(0.0) as u32;
        let last = ((hi - 0.5).floor().min(ph as f64 - 1.0)).max(-1.0);
        if last < first as f64 {
            continue;
        }
        let mut xs = Vec::new();
        for row in first..=last as u32 {
            let y = row as f64 + 0.5;
            xs.clear();
            for ring in &rings {
                let n = ring.len();
                for i in 0..n {
                    let (a, b) = (ring[i], ring[(i + 1) % n]);
                    if (a.y > y) != (b.y > y) {
                        xs.push(a.x + (y - a.y) / (b.y - a.y) * (b.x - a.x));
                    }
                }
            }
            xs.sort_by(f64::total_cmp);
            for span in xs.chunks_exact(2) {
                // Pixels whose centre lies in [x0, x1).
                let x0 = (span[0] - 0.5).ceil().max(0.0) as u32;
                let x1 = ((span[1] - 0.5).ceil().min(pw as f64)).max(0.0) as u32;
                for x in x0..x1 {
                    rows[(row * pw + x) as usize] = c;
                }
            }
        }
    }
    for (i, c) in rows.iter().enumerate() {
        img.put(LEFT + i as u32 % pw, TOP + i as u32 / pw, *c);
    }
    for seg in &s.contacts {
        line(img, px(seg.a), px(seg.b), (pw, ph));
    }
    img.frame(LEFT, TOP, pw, ph);
}

/// A one-pixel line from `a` to `b` (plot pixel coordinates), clipped to
/// the plot.
fn line(img: &mut Image, a: DVec2, b: DVec2, (pw, ph): (u32, u32)) {
    let steps = (b - a).abs().max_element().ceil().max(1.0) as u32;
    for k in 0..=steps {
        let p = a + (b - a) * (k as f64 / steps as f64);
        let (x, y) = (p.x.floor(), p.y.floor());
        if x >= 0.0 && y >= 0.0 && x < pw as f64 && y < ph as f64 {
            img.put(LEFT + x as u32, TOP + y as u32, CONTACT);
        }
    }
}
