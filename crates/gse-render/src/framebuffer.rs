//! The framebuffer: linear RGBA plus the per-pixel layers the EXR output carries (depth, normal,
//! enclosure count, uncertified hits).

/// What one pixel holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pixel {
    /// Linear RGBA; alpha is 1 where a surface was hit, 0 on the background.
    pub rgba: [f32; 4],
    /// Distance from the eye along the pixel's ray; +∞ on the background.
    pub depth: f32,
    /// The unit normal (world space) at the hit, 0 on the background.
    pub normal: [f32; 3],
    /// Enclosures evaluated for this pixel (primary and shadow rays).
    pub enclosures: u32,
    /// Whether the hit is uncertified (a tangent root accepted at the tolerance, SPEC §3).
    pub uncertified: bool,
}

impl Pixel {
    /// A background pixel of colour `bg`.
    pub fn background(bg: [f64; 3]) -> Pixel {
        Pixel {
            rgba: [bg[0] as f32, bg[1] as f32, bg[2] as f32, 0.0],
            depth: f32::INFINITY,
            normal: [0.0; 3],
            enclosures: 0,
            uncertified: false,
        }
    }

    /// Whether a surface was hit.
    pub fn is_hit(&self) -> bool {
        self.depth.is_finite()
    }
}

/// A width × height grid of pixels, row-major from the top-left.
#[derive(Clone, Debug, PartialEq)]
pub struct Framebuffer {
    width: u32,
    height: u32,
    pixels: Vec<Pixel>,
}

impl Framebuffer {
    /// A framebuffer filled with `fill`.
    pub fn new(width: u32, height: u32, fill: Pixel) -> Framebuffer {
        Framebuffer {
            width,
            height,
            pixels: vec![fill; width as usize * height as usize],
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixel at (`x`, `y`).
    pub fn get(&self, x: u32, y: u32) -> &Pixel {
        &self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// The pixel at (`x`, `y`), mutable.
    pub fn get_mut(&mut self, x: u32, y: u32) -> &mut Pixel {
        &mut self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// All pixels, row-major.
    pub fn pixels(&self) -> &[Pixel] {
        &self.pixels
    }

    /// 8-bit sRGB RGB bytes, row-major (what PNG output and the viewer's texture take).
    pub fn to_srgb8(&self) -> Vec<u8> {
        // Neighbouring pixels mostly share each channel's value (the background: 90 % of
        // `grid64`'s), so each channel's last conversion is kept — the transfer function's
        // power was 7 % of that render's instructions.
        let mut last = [(f32::NAN.to_bits(), 0u8); 3];
        let mut out = Vec::with_capacity(3 * self.pixels.len());
        for p in &self.pixels {
            for (k, last) in last.iter_mut().enumerate() {
                let x = p.rgba[k];
                if x.to_bits() != last.0 {
                    *last = (x.to_bits(), crate::shade::linear_to_srgb8(x));
                }
                out.push(last.1);
            }
        }
        out
    }

    /// The hit mask, row-major.
    pub fn hit_mask(&self) -> Vec<bool> {
        self.pixels.iter().map(Pixel::is_hit).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shade::linear_to_srgb8;

    /// The bytes are each channel's own conversion, for runs of equal values, values that
    /// change every pixel, and values that differ only in a channel or in their last bit.
    #[test]
    fn srgb_bytes_are_each_channels_conversion() {
        let mut fb = Framebuffer::new(16, 8, Pixel::background([0.02, 0.5, 0.9]));
        let mut x = 0.001f32;
        for i in 0..fb.width() {
            for j in 0..fb.height() {
                if (i + j) % 3 == 0 {
                    continue;
                }
                x = f32::from_bits(x.to_bits() + 1 + (i * j) % 2) * 1.07 % 1.2;
                let p = fb.get_mut(i, j);
                p.rgba[(i as usize + j as usize) % 3] = x;
                p.rgba[1] = if j % 2 == 0 { x } else { -x };
            }
        }
        let bytes = fb.to_srgb8();
        let want: Vec<u8> = fb
            .pixels()
            .iter()
            .flat_map(|p| [0, 1, 2].map(|k| linear_to_srgb8(p.rgba[k])))
            .collect();
        assert_eq!(bytes, want);
    }
}
