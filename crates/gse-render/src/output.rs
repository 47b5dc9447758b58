//! Image files: PNG (8-bit sRGB) and OpenEXR (linear RGBA, depth, normal, enclosure count,
//! uncertified hits).
//! Every file is written to a temporary name beside its target and renamed into place, so a
//! failed write never leaves half an image where a good one was.

use crate::framebuffer::Framebuffer;
use std::fmt;
use std::path::{Path, PathBuf};

/// An image could not be written.
#[derive(Debug)]
pub struct OutputError {
    /// The file that was being written.
    pub path: PathBuf,
    /// Why.
    pub message: String,
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: cannot be written: {}",
            self.path.display(),
            self.message
        )
    }
}

impl std::error::Error for OutputError {}

/// Writes with `write` to a temporary file beside `path`, then renames it over `path`.
pub fn atomic_write(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), OutputError> {
    let err = |message: String| OutputError {
        path: path.to_path_buf(),
        message,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        return Err(err(format!("the folder {} does not exist", dir.display())));
    }
    let tmp = gse_core::scene::temp_path(path);
    let result = write(&tmp).and_then(|_| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(err)
}

/// 8-bit sRGB pixels, `width × height × 3` bytes, as a PNG.
pub fn write_rgb8_png(rgb: &[u8], width: u32, height: u32, path: &Path) -> Result<(), OutputError> {
    atomic_write(path, |tmp| {
        image::save_buffer_with_format(
            tmp,
            rgb,
            width,
            height,
            image::ExtendedColorType::Rgb8,
            image::ImageFormat::Png,
        )
        .map_err(|e| e.to_string())
    })
}

/// The framebuffer as an 8-bit sRGB PNG.
pub fn write_png(fb: &Framebuffer, path: &Path) -> Result<(), OutputError> {
    write_rgb8_png(&fb.to_srgb8(), fb.width(), fb.height(), path)
}

/// The framebuffer as OpenEXR: channels R, G, B, A (linear), Z (distance along the ray; +∞ on
/// the background), N.X, N.Y, N.Z (world-space normal), enclosures (u32) and uncertified (u32: 1
/// where the hit is an uncertified tangent root, SPEC §3; 0 elsewhere).
pub fn write_exr(fb: &Framebuffer, path: &Path) -> Result<(), OutputError> {
    use exr::prelude::*;
    atomic_write(path, |tmp| {
        let w = fb.width() as usize;
        let channels = SpecificChannels::build()
            .with_channel("R")
            .with_channel("G")
            .with_channel("B")
            .with_channel("A")
            .with_channel("Z")
            .with_channel("N.X")
            .with_channel("N.Y")
            .with_channel("N.Z")
            .with_channel("enclosures")
            .with_channel("uncertified")
            .with_pixel_fn(|pos: Vec2<usize>| {
                let p = &fb.pixels()[pos.y() * w + pos.x()];
                (
                    p.rgba[0],
                    p.rgba[1],
                    p.rgba[2],
                    p.rgba[3],
                    p.depth,
                    p.normal[0],
                    p.normal[1],
                    p.normal[2],
                    p.enclosures,
                    u32::from(p.uncertified),
                )
            });
        let image = Image::from_channels((w, fb.height() as usize), channels);
        image.write().to_file(tmp).map_err(|e| e.to_string())
    })
}
