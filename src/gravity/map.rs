//! PNG maps of an anomaly: a colour raster of the station grid, a colour
//! scale with its legend, station coordinates on the axes and a title.
//!
//! A geophysicist reads anomalies on maps, not in columns: the computed,
//! observed and residual anomalies are each drawn with [`write_png`].
//! Drawing uses [`crate::picture`] (a built-in bitmap font, no font file
//! or system library in either feature set).

use glam::DVec3;
use std::path::Path;

use super::stations::StationGrid;
use super::table::write_atomic;
use super::GravityError;
use crate::picture::{label, text_width, tick_step, ticks, Image, TEXT};

/// Colour scale of a map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Palette {
    /// Dark blue → green → yellow (viridis-like), from the minimum to the
    /// maximum: computed and observed anomalies.
    Sequential,
    /// Blue → white → red, symmetric about zero: residuals, where the sign
    /// matters more than the level.
    Diverging,
}

/// Values on the nodes of a station grid (NaN where there is no data).
#[derive(Clone, Debug, PartialEq)]
pub struct MapGrid {
    /// The grid.
    pub grid: StationGrid,
    /// One value per node, row by row (x fastest), as [`StationGrid::nodes`].
    pub values: Vec<f64>,
}

impl MapGrid {
    /// Values on a grid; fails when the counts differ.
    pub fn new(grid: StationGrid, values: Vec<f64>) -> Result<MapGrid, GravityError> {
        if values.len() != grid.len() {
            return Err(GravityError::LengthMismatch {
                what: "map values".into(),
                got: values.len(),
                expected: grid.len(),
            });
        }
        Ok(MapGrid { grid, values })
    }

    /// Scattered stations binned onto an `nx × ny` grid spanning them: each
    /// node holds the mean of the stations nearest to it, NaN when none.
    /// No interpolation is invented where there are no stations.
    ///
    /// ```
    /// use glam::DVec3;
    /// use terrane::gravity::map::MapGrid;
    /// let s = [DVec3::new(0.0, 0.0, 0.0), DVec3::new(10.0, 10.0, 0.0), DVec3::new(9.0, 9.0, 0.0)];
    /// let m = MapGrid::from_scattered(&s, &[1.0, 2.0, 4.0], [2, 2]).unwrap();
    /// assert_eq!(m.values[0], 1.0);
    /// assert_eq!(m.values[3], 3.0);
    /// assert!(m.values[1].is_nan());
    /// ```
    pub fn from_scattered(
        stations: &[DVec3],
        values: &[f64],
        counts: [usize; 2],
    ) -> Result<MapGrid, GravityError> {
        if stations.len() != values.len() || stations.is_empty() {
            return Err(GravityError::LengthMismatch {
                what: "map values".into(),
                got: values.len(),
                expected: stations.len(),
            });
        }
        let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in stations {
            for k in 0..2 {
                min[k] = min[k].min(p[k]);
                max[k] = max[k].max(p[k]);
            }
        }
        for k in 0..2 {
            if max[k] <= min[k] {
                max[k] = min[k] + 1.0;
            }
        }
        let grid = StationGrid::spanning(min, max, counts)?;
        let mut sum = vec![0.0; grid.len()];
        let mut n = vec![0u32; grid.len()];
        for (p, &v) in stations.iter().zip(values) {
            let idx = |k: usize| {
                (((p[k] - min[k]) / grid.spacing[k]).round().max(0.0) as usize).min(counts[k] - 1)
            };
            let c = idx(1) * counts[0] + idx(0);
            sum[c] += v;
            n[c] += 1;
        }
        let values = sum
            .iter()
            .zip(&n)
            .map(|(&s, &c)| if c > 0 { s / c as f64 } else { f64::NAN })
            .collect();
        Ok(MapGrid { grid, values })
    }
}

// Layout, pixels. Fixed margins keep the image size a function of the grid
// alone (see `map_size`).
const LEFT: u32 = 136;
const RIGHT: u32 = 160;
const TOP: u32 = 44;
const BOTTOM: u32 = 64;
const PLOT: f64 = 480.0;
const BAR: u32 = 22;

/// Pixel size of the plot area: the longer side of the grid's extent is
/// 480 px, the other keeps the map's aspect ratio (x and y equally scaled).
fn plot_size(g: &StationGrid) -> (u32, u32) {
    let w = g.counts[0] as f64 * g.spacing[0];
    let h = g.counts[1] as f64 * g.spacing[1];
    let s = PLOT / w.max(h);
    (
        ((w * s).round() as u32).max(16),
        ((h * s).round() as u32).max(16),
    )
}

/// Size `(width, height)` in pixels of the map [`render`] draws for `grid`.
///
/// ```
/// use terrane::gravity::stations::StationGrid;
/// use terrane::gravity::map::map_size;
/// let g = StationGrid::new([0.0, 0.0], [10.0, 10.0], [40, 20]).unwrap();
/// assert_eq!(map_size(&g), (136 + 480 + 160, 44 + 240 + 64));
/// ```
pub fn map_size(grid: &StationGrid) -> (u32, u32) {
    let (w, h) = plot_size(grid);
    (LEFT + w + RIGHT, TOP + h + BOTTOM)
}

/// Draws a map: raster, axes with station coordinates, colour scale with a
/// legend in `unit`, and `title`.
pub fn render(map: &MapGrid, title: &str, unit: &str, palette: Palette) -> Image {
    render_with_axes(
        map,
        title,
        unit,
        palette,
        ["X EASTING (M)", "Y NORTHING (M)"],
    )
}

/// [`render`] with other axis names (a vertical section's second axis is
/// the elevation).
pub fn render_with_axes(
    map: &MapGrid,
    title: &str,
    unit: &str,
    palette: Palette,
    axes: [&str; 2],
) -> Image {
    let (width, height) = map_size(&map.grid);
    let (pw, ph) = plot_size(&map.grid);
    let mut img = Image::new(width, height);
    let g = &map.grid;
    let finite = map.values.iter().copied().filter(|v| v.is_finite());
    let (mut lo, mut hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if palette == Palette::Diverging {
        let m = lo.abs().max(hi.abs());
        (lo, hi) = (-m, m);
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        (lo, hi) = (lo - 0.5 * lo.abs().max(1.0), hi + 0.5 * hi.abs().max(1.0));
    }
    let colour = |v: f64| -> [u8; 3] {
        if !v.is_finite() {
            return [200, 200, 200];
        }
        ramp(palette, ((v - lo) / (hi - lo)).clamp(0.0, 1.0))
    };
    // World extent of the plot: each node is the centre of a cell.
    let [nx, ny] = g.counts;
    let x0 = g.origin[0] - 0.5 * g.spacing[0];
    let y0 = g.origin[1] - 0.5 * g.spacing[1];
    let (xw, yw) = (nx as f64 * g.spacing[0], ny as f64 * g.spacing[1]);
    for py in 0..ph {
        for px in 0..pw {
            // Fractional node coordinates of the pixel centre.
            let fx = (px as f64 + 0.5) / pw as f64 * nx as f64 - 0.5;
            let fy = (1.0 - (py as f64 + 0.5) / ph as f64) * ny as f64 - 0.5;
            let v = sample(map, fx, fy);
            img.put(LEFT + px, TOP + py, colour(v));
        }
    }
    // Frame.
    let black = [0, 0, 0];
    img.rect(LEFT - 1, TOP - 1, pw + 2, 1, black);
    img.rect(LEFT - 1, TOP + ph, pw + 2, 1, black);
    img.rect(LEFT - 1, TOP - 1, 1, ph + 2, black);
    img.rect(LEFT + pw, TOP - 1, 1, ph + 2, black);
    // Axes: station coordinates, m.
    for t in ticks(x0, x0 + xw) {
        let px = LEFT + ((t - x0) / xw * pw as f64).round() as u32;
        img.rect(px, TOP + ph, 1, 6, black);
        let s = label(t, tick_step(x0, x0 + xw));
        img.text_centered(px, TOP + ph + 10, &s, black);
    }
    img.text_centered(LEFT + pw / 2, TOP + ph + 36, axes[0], black);
    for t in ticks(y0, y0 + yw) {
        let py = TOP + ph - ((t - y0) / yw * ph as f64).round() as u32;
        img.rect(LEFT - 7, py, 6, 1, black);
        let s = label(t, tick_step(y0, y0 + yw));
        let w = text_width(&s);
        img.text(
            LEFT.saturating_sub(10 + w),
            py.saturating_sub(7 * TEXT / 2),
            &s,
            black,
        );
    }
    img.text(4, 8, axes[1], black);
    // Title.
    img.text_centered(LEFT + pw / 2, 12, title, black);
    // Colour scale with its legend.
    let bx = LEFT + pw + 24;
    for py in 0..ph {
        let u = 1.0 - (py as f64 + 0.5) / ph as f64;
        img.rect(bx, TOP + py, BAR, 1, ramp(palette, u));
    }
    img.rect(bx - 1, TOP - 1, BAR + 2, 1, black);
    img.rect(bx - 1, TOP + ph, BAR + 2, 1, black);
    img.rect(bx - 1, TOP - 1, 1, ph + 2, black);
    img.rect(bx + BAR, TOP - 1, 1, ph + 2, black);
    let step = tick_step(lo, hi);
    for t in ticks(lo, hi) {
        let py = TOP + ph - ((t - lo) / (hi - lo) * ph as f64).round().min(ph as f64) as u32;
        img.rect(bx + BAR, py, 5, 1, black);
        img.text(
            bx + BAR + 8,
            py.saturating_sub(7 * TEXT / 2),
            &label(t, step),
            black,
        );
    }
    img.text(bx - 4, TOP - 8 - 7 * TEXT, unit, black);
    img
}

/// Renders `map` and writes it as a PNG file (atomically). Returns the
/// image size.
///
/// ```
/// use terrane::gravity::map::{write_png, MapGrid, Palette};
/// use terrane::gravity::stations::StationGrid;
/// let g = StationGrid::new([0.0, 0.0], [100.0, 100.0], [3, 3]).unwrap();
/// let m = MapGrid::new(g, (0..9).map(|i| i as f64).collect()).unwrap();
/// let path = std::env::temp_dir().join(format!("terrane-map-doc-{}.png", std::process::id()));
/// let (w, h) = write_png(&path, &m, "GZ", "MGAL", Palette::Sequential).unwrap();
/// assert_eq!((w, h), (136 + 480 + 160, 44 + 480 + 64));
/// std::fs::remove_file(&path).unwrap();
/// ```
pub fn write_png(
    path: &Path,
    map: &MapGrid,
    title: &str,
    unit: &str,
    palette: Palette,
) -> Result<(u32, u32), GravityError> {
    write_image(path, &render(map, title, unit, palette))
}

/// [`write_png`] with other axis names ([`render_with_axes`]).
pub fn write_png_with_axes(
    path: &Path,
    map: &MapGrid,
    title: &str,
    unit: &str,
    palette: Palette,
    axes: [&str; 2],
) -> Result<(u32, u32), GravityError> {
    write_image(path, &render_with_axes(map, title, unit, palette, axes))
}

fn write_image(path: &Path, img: &Image) -> Result<(u32, u32), GravityError> {
    let bytes = img.png().map_err(|e| GravityError::io(path, e))?;
    write_atomic(path, &bytes)?;
    Ok((img.width, img.height))
}

/// Bilinear interpolation between the four nodes around `(fx, fy)` when
/// they all hold data, else the nearest node.
fn sample(map: &MapGrid, fx: f64, fy: f64) -> f64 {
    let [nx, ny] = map.grid.counts;
    let fx = fx.clamp(0.0, (nx - 1) as f64);
    let fy = fy.clamp(0.0, (ny - 1) as f64);
    let (i0, j0) = (fx.floor() as usize, fy.floor() as usize);
    let (i1, j1) = ((i0 + 1).min(nx - 1), (j0 + 1).min(ny - 1));
    let (tx, ty) = (fx - i0 as f64, fy - j0 as f64);
    let v = |i: usize, j: usize| map.values[j * nx + i];
    let q = [v(i0, j0), v(i1, j0), v(i0, j1), v(i1, j1)];
    if q.iter().all(|x| x.is_finite()) {
        let a = q[0] + tx * (q[1] - q[0]);
        let b = q[2] + tx * (q[3] - q[2]);
        a + ty * (b - a)
    } else {
        v(fx.round() as usize, fy.round() as usize)
    }
}

/// The colour at `u ∈ [0, 1]` of a palette (piecewise linear).
fn ramp(p: Palette, u: f64) -> [u8; 3] {
    const SEQ: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    const DIV: [[f64; 3]; 5] = [
        [33.0, 102.0, 172.0],
        [146.0, 197.0, 222.0],
        [247.0, 247.0, 247.0],
        [244.0, 165.0, 130.0],
        [178.0, 24.0, 43.0],
    ];
    let stops = match p {
        Palette::Sequential => &SEQ,
        Palette::Diverging => &DIV,
    };
    let x = u.clamp(0.0, 1.0) * 4.0;
    let k = (x.floor() as usize).min(3);
    let t = x - k as f64;
    let c = |i: usize| (stops[k][i] + t * (stops[k + 1][i] - stops[k][i])).round() as u8;
    [c(0), c(1), c(2)]
}
