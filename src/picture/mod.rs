//! Raster pictures without a graphics library: an RGB [`Image`], a
//! built-in 5×7 bitmap font (upper case), "nice" axis ticks and PNG
//! encoding. Gravity maps ([`crate::gravity::map`]) and geological
//! sections ([`crate::section`]) draw with it, in either feature set.
//!
//! ```
//! use terrane::picture::{ticks, Image};
//! let mut img = Image::new(64, 32);
//! img.rect(2, 2, 10, 10, [200, 40, 30]);
//! img.text(16, 4, "N 12", [0, 0, 0]);
//! assert_eq!(img.pixel(5, 5), [200, 40, 30]);
//! assert_eq!(ticks(0.0, 10.0), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
//! let png = img.png().unwrap();
//! assert_eq!(&png[1..4], b"PNG");
//! ```

/// Font scale: each font pixel is `TEXT × TEXT` image pixels.
pub const TEXT: u32 = 2;

/// Height in pixels of a line of text at scale [`TEXT`].
pub const TEXT_HEIGHT: u32 = 7 * TEXT;

/// An RGB image, 8 bits per channel, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width × height × 3` bytes.
    pub rgb: Vec<u8>,
}

/// A "nice" tick step (1, 2 or 5 × 10^k) giving about five ticks.
pub fn tick_step(lo: f64, hi: f64) -> f64 {
    let raw = (hi - lo).abs().max(f64::MIN_POSITIVE) / 5.0;
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    p * if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    }
}

/// Tick positions inside `[lo, hi]`.
pub fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let s = tick_step(lo, hi);
    let mut t = (lo / s).ceil() * s;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * s && out.len() < 20 {
        out.push(if t.abs() < 1e-9 * s { 0.0 } else { t });
        t += s;
    }
    out
}

/// A tick label with as many decimals as the step needs.
pub fn label(t: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10()).ceil() as usize
    };
    format!("{t:.decimals$}")
}

/// Width in pixels of `s` in the built-in font at scale [`TEXT`].
pub fn text_width(s: &str) -> u32 {
    s.chars().count() as u32 * 6 * TEXT
}

impl Image {
    /// A white image.
    pub fn new(width: u32, height: u32) -> Image {
        Image {
            width,
            height,
            rgb: vec![255; (width as usize) * (height as usize) * 3],
        }
    }

    /// The colour of one pixel.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = ((y * self.width + x) * 3) as usize;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// A one-pixel black frame around the rectangle `(x, y, w, h)`.
    pub fn frame(&mut self, x: u32, y: u32, w: u32, h: u32) {
        let black = [0, 0, 0];
        self.rect(x - 1, y - 1, w + 2, 1, black);
        self.rect(x - 1, y + h, w + 2, 1, black);
        self.rect(x - 1, y - 1, 1, h + 2, black);
        self.rect(x + w, y - 1, 1, h + 2, black);
    }

    /// Copies `other` into this image with its top-left corner at `(x, y)`
    /// (clipped).
    pub fn blit(&mut self, other: &Image, x: u32, y: u32) {
        for oy in 0..other.height {
            for ox in 0..other.width {
                self.put(x + ox, y + oy, other.pixel(ox, oy));
            }
        }
    }

    /// The PNG encoding of the image (8-bit RGB).
    pub fn png(&self) -> Result<Vec<u8>, png::EncodingError> {
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header()?;
            w.write_image_data(&self.rgb)?;
        }
        Ok(bytes)
    }

    /// Sets one pixel (ignored outside the image).
    pub fn put(&mut self, x: u32, y: u32, c: [u8; 3]) {
        if x < self.width && y < self.height {
            let i = ((y * self.width + x) * 3) as usize;
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Fills a rectangle (clipped to the image).
    pub fn rect(&mut self, x: u32, y: u32, w: u32, h: u32, c: [u8; 3]) {
        for yy in y..y + h {
            for xx in x..x + w {
                self.put(xx, yy, c);
            }
        }
    }

    /// Draws `s` with its top-left corner at `(x, y)`.
    pub fn text(&mut self, x: u32, y: u32, s: &str, c: [u8; 3]) {
        for (k, ch) in s.chars().enumerate() {
            let rows = glyph(ch);
            let gx = x + k as u32 * 6 * TEXT;
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0b10000 >> col) != 0 {
                        self.rect(gx + col * TEXT, y + r as u32 * TEXT, TEXT, TEXT, c);
                    }
                }
            }
        }
    }

    /// Draws `s` centred on `cx`.
    pub fn text_centered(&mut self, cx: u32, y: u32, s: &str, c: [u8; 3]) {
        let w = text_width(s);
        self.text(cx.saturating_sub(w / 2), y, s, c);
    }
}

/// 5×7 bitmap glyphs, one row per byte (bit 4 is the left column); lower
/// case is drawn as upper case, unknown characters as a blank.
fn glyph(c: char) -> [u8; 7] {
    match c.to_ascii_uppercase() {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        '-' => [0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00],
        '+' => [0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00],
        '.' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C],
        ',' => [0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08],
        ':' => [0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00],
        '(' => [0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02],
        ')' => [0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08],
        '/' => [0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00],
        '=' => [0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00],
        '_' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F],
        'A' => [0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'B' => [0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E],
        'C' => [0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E],
        'D' => [0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C],
        'E' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F],
        'F' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10],
        'G' => [0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F],
        'H' => [0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11],
        'I' => [0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'J' => [0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C],
        'K' => [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11],
        'L' => [0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F],
        'M' => [0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11],
        'N' => [0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11],
        'O' => [0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'P' => [0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10],
        'Q' => [0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D],
        'R' => [0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11],
        'S' => [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E],
        'T' => [0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04],
        'U' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E],
        'V' => [0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04],
        'W' => [0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A],
        'X' => [0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11],
        'Y' => [0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04],
        'Z' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F],
        _ => [0; 7],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_inside() {
        assert_eq!(ticks(0.0, 10.0), vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]);
        assert_eq!(label(0.25, 0.05), "0.25");
        assert_eq!(label(512_000.0, 500.0), "512000");
        let t = ticks(-1.3, 0.7);
        assert!(t.iter().all(|&x| (-1.3..=0.7).contains(&x)));
    }

    #[test]
    fn text_is_drawn_inside_its_box() {
        let mut img = Image::new(40, 20);
        img.text(1, 1, "A", [0, 0, 0]);
        let dark: Vec<(u32, u32)> = (0..20)
            .flat_map(|y| (0..40).map(move |x| (x, y)))
            .filter(|&(x, y)| img.pixel(x, y) == [0, 0, 0])
            .collect();
        assert!(!dark.is_empty());
        assert!(dark
            .iter()
            .all(|&(x, y)| (1..1 + text_width("A")).contains(&x)
                && (1..1 + TEXT_HEIGHT).contains(&y)));
    }
}
