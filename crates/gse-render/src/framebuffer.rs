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
        self.pixels
            .iter()
            .flat_map(|p| [0, 1, 2].map(|k| crate::shade::linear_to_srgb8(p.rgba[k])))
            .collect()
    }

    /// The hit mask, row-major.
    pub fn hit_mask(&self) -> Vec<bool> {
        self.pixels.iter().map(Pixel::is_hit).collect()
    }
}
