//! POV-Ray's view of a scene's `[[blob]]` objects, to hold GSE's POV-Ray blob family to the
//! renderer it copies: the scene as POV-Ray 3.7 source (the same pinhole rays, the components as
//! `blob { threshold … sphere { <c>, R, s } … }`, flat white on black), POV-Ray's render of it
//! as a hit mask, and the comparison of two masks that lets only silhouette pixels differ.
//!
//! The camera is written with explicit `direction`, `right` and `up` vectors: POV-Ray shoots the
//! ray direction + x·right + y·up through each pixel's centre, x from −½ (left) to ½, y from ½
//! (top) to −½ — GSE's pinhole rays exactly, checked with boxes whose edges fall between pixel
//! centres and pixel corners.

use gse_core::AnyField;
use gse_core::scene::{LightKind, Scene};
use std::path::Path;
use std::process::Command;

/// How POV-Ray is to draw the blobs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Look {
    /// Flat white on black, no lights: a hit mask.
    Mask,
    /// The scene's lights (with POV-Ray's shadows) and each object's material: the same work
    /// as `gse render`, for timing the two side by side.
    Shaded,
}

/// The `[[blob]]` objects of `scene` as POV-Ray 3.7 source for a `width × height` image.
pub fn blob_source(scene: &Scene, width: u32, height: u32) -> String {
    pov_source(scene, width, height, Look::Mask)
}

/// The `[[blob]]` objects of `scene` as POV-Ray 3.7 source, drawn as `look` says.
pub fn pov_source(scene: &Scene, width: u32, height: u32, look: Look) -> String {
    let c = &scene.camera;
    // GSE's pinhole camera (gse-render's `Camera::new`).
    let forward = (c.look_at() - c.position()).normalize();
    let right = forward.cross(c.up()).normalize();
    let up = right.cross(forward);
    let half_height = (c.fov_deg().to_radians() * 0.5).tan();
    let half_width = half_height * f64::from(width) / f64::from(height);
    let v = |x: glam::DVec3| format!("<{:e}, {:e}, {:e}>", x.x, x.y, x.z);
    let mut out = String::from(
        "// Generated from a GSE scene by tests/pov.rs: its [[blob]] objects as POV-Ray sees them.\n\
         #version 3.7;\n\
         global_settings { assumed_gamma 1.0 }\n",
    );
    out += &match look {
        Look::Mask => "background { rgb 0 }\n".to_string(),
        Look::Shaded => {
            let b = scene.image.background();
            format!("background {{ rgb <{}, {}, {}> }}\n", b[0], b[1], b[2])
        }
    };
    out += &format!(
        "camera {{ perspective location {} direction {} right {} up {} }}\n",
        v(c.position()),
        v(forward),
        v(right * (2.0 * half_width)),
        v(up * (2.0 * half_height)),
    );
    if look == Look::Shaded {
        let centre = c.look_at();
        for l in &scene.lights {
            let colour = l.colour().map(|x| x * l.intensity());
            let rgb = format!("rgb <{}, {}, {}>", colour[0], colour[1], colour[2]);
            out += &match l.kind() {
                LightKind::Point(p) => format!("light_source {{ {} color {rgb} }}\n", v(p)),
                LightKind::Directional(d) => format!(
                    "light_source {{ {} color {rgb} parallel point_at {} }}\n",
                    v(centre + d * 1e4),
                    v(centre)
                ),
            };
        }
    }
    for o in &scene.objects {
        if let AnyField::Blob(b) = &o.field {
            out += &format!("blob {{\n  threshold {:e}\n", b.threshold());
            for a in b.atoms() {
                out += &format!(
                    "  sphere {{ {}, {:e}, strength {:e} }}\n",
                    v(a.centre_pos()),
                    a.radius(),
                    a.strength()
                );
            }
            out += &match look {
                Look::Mask => "  pigment { rgb 1 } finish { ambient 1 diffuse 0 }\n}\n".into(),
                Look::Shaded => {
                    let m = scene.material_of(o);
                    let c = m.colour();
                    format!(
                        "  pigment {{ rgb <{}, {}, {}> }} finish {{ ambient {} diffuse {} phong {} phong_size {} }}\n}}\n",
                        c[0],
                        c[1],
                        c[2],
                        m.ambient(),
                        m.diffuse(),
                        m.specular(),
                        m.shininess()
                    )
                }
            };
        }
    }
    out
}

/// Whether POV-Ray is on the PATH (`.ci/run` installs it; `apt-get install povray`).
pub fn have_povray() -> bool {
    Command::new("povray")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success() || !o.stderr.is_empty())
}

/// Renders `source` with POV-Ray (no anti-aliasing, linear output) into the PNG `out`.
pub fn povray_render(source: &str, width: u32, height: u32, out: &Path) -> Result<(), String> {
    let pov = out.with_extension("pov");
    std::fs::write(&pov, source).map_err(|e| format!("{}: {e}", pov.display()))?;
    let result = Command::new("povray")
        .arg(format!("+I{}", pov.display()))
        .arg(format!("+O{}", out.display()))
        .args([&format!("+W{width}"), &format!("+H{height}")])
        .args(["-A", "+FN", "-D", "-GA", "-P", "File_Gamma=1.0"])
        .output()
        .map_err(|e| format!("povray: {e}"))?;
    if !result.status.success() {
        return Err(format!(
            "povray failed: {}",
            String::from_utf8_lossy(&result.stderr)
        ));
    }
    Ok(())
}

/// A PNG's hit mask: pixels brighter than half.
pub fn read_mask(path: &Path) -> Result<(u32, u32, Vec<bool>), String> {
    let img = image::open(path)
        .map_err(|e| format!("{}: {e}", path.display()))?
        .to_luma8();
    let (w, h) = img.dimensions();
    Ok((w, h, img.pixels().map(|p| p.0[0] > 127).collect()))
}

/// Writes a hit mask as a black-and-white PNG.
pub fn write_mask(mask: &[bool], width: u32, height: u32, path: &Path) -> Result<(), String> {
    let px: Vec<u8> = mask.iter().map(|&m| if m { 255 } else { 0 }).collect();
    image::GrayImage::from_raw(width, height, px)
        .ok_or("mask size")?
        .save(path)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// How two hit masks differ.
#[derive(Debug, Default, PartialEq)]
pub struct MaskDiff {
    /// Pixels hit in one mask and not the other.
    pub differing: usize,
    /// Of those, the ones on neither mask's silhouette (no 8-neighbour of the other kind in
    /// either mask): what a different root finder cannot explain.
    pub off_silhouette: Vec<(u32, u32)>,
    /// Hits in each mask.
    pub hits: (usize, usize),
}

/// Compares two `width × height` hit masks.
pub fn compare(a: &[bool], b: &[bool], width: u32, height: u32) -> MaskDiff {
    let at = |m: &[bool], x: i64, y: i64| -> Option<bool> {
        (x >= 0 && y >= 0 && x < i64::from(width) && y < i64::from(height))
            .then(|| m[(y * i64::from(width) + x) as usize])
    };
    let on_edge = |m: &[bool], x: i64, y: i64| {
        let me = at(m, x, y);
        (-1..=1).any(|dy| (-1..=1).any(|dx| at(m, x + dx, y + dy).is_some_and(|n| Some(n) != me)))
    };
    let mut d = MaskDiff {
        hits: (
            a.iter().filter(|&&x| x).count(),
            b.iter().filter(|&&x| x).count(),
        ),
        ..MaskDiff::default()
    };
    for y in 0..height {
        for x in 0..width {
            let i = (y * width + x) as usize;
            if a[i] != b[i] {
                d.differing += 1;
                let (xi, yi) = (i64::from(x), i64::from(y));
                if !on_edge(a, xi, yi) && !on_edge(b, xi, yi) {
                    d.off_silhouette.push((x, y));
                }
            }
        }
    }
    d
}
