//! Cross-sections (SPEC §4): the field on an axis-aligned plane, inside filled, the F = 0 contour
//! drawn, and the gravity points marked as in the paper's figures — dot area proportional to
//! |φ|, red for φ > 0, blue for φ < 0.

use glam::DVec3;
use gse_core::scene::Scene;
use gse_core::{AnyField, RootFn};

/// The plane's normal axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// The plane x = c (image: z right, y up).
    X,
    /// The plane y = c (image: x right, z down).
    Y,
    /// The plane z = c (image: x right, y up).
    Z,
}

impl std::str::FromStr for Axis {
    type Err = String;
    fn from_str(s: &str) -> Result<Axis, String> {
        match s {
            "x" => Ok(Axis::X),
            "y" => Ok(Axis::Y),
            "z" => Ok(Axis::Z),
            _ => Err(format!("unknown axis {s:?}: choose x, y or z")),
        }
    }
}

/// A square window on a plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlicePlane {
    /// The plane's normal axis.
    pub axis: Axis,
    /// Its offset along the axis.
    pub at: f64,
    /// The window's centre (the axis coordinate is ignored).
    pub centre: DVec3,
    /// Half the window's side.
    pub half: f64,
}

impl SlicePlane {
    /// A window around every gravity point and atom of the scene, with a margin.
    pub fn around(scene: &Scene, axis: Axis, at: f64) -> SlicePlane {
        let pts: Vec<DVec3> = scene
            .objects
            .iter()
            .flat_map(|o| o.field.centres())
            .collect();
        let (lo, hi) = pts.iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(l, h), p| (l.min(*p), h.max(*p)),
        );
        let centre = 0.5 * (lo + hi);
        let reach = scene
            .objects
            .iter()
            .map(|o| reach(&o.field))
            .fold(0.0, f64::max);
        let half = 0.5 * (hi - lo).max_element() + reach * 1.6 + 0.2;
        SlicePlane {
            axis,
            at,
            centre,
            half,
        }
    }

    /// The world point at image position (`u`, `v`) ∈ [0, 1]², `v` downwards.
    pub fn point(&self, u: f64, v: f64) -> DVec3 {
        let a = self.centre.to_array();
        let (s, t) = ((2.0 * u - 1.0) * self.half, (1.0 - 2.0 * v) * self.half);
        match self.axis {
            Axis::X => DVec3::new(self.at, a[1] + t, a[2] + s),
            Axis::Y => DVec3::new(a[0] + s, self.at, a[2] - t),
            Axis::Z => DVec3::new(a[0] + s, a[1] + t, self.at),
        }
    }

    /// Where a world point falls on the image, in [0, 1]² (ignoring the axis coordinate).
    pub fn project(&self, p: DVec3) -> (f64, f64) {
        let d = p - self.centre;
        let (s, t) = match self.axis {
            Axis::X => (d.z, d.y),
            Axis::Y => (d.x, -d.z),
            Axis::Z => (d.x, d.y),
        };
        ((s / self.half + 1.0) * 0.5, (1.0 - t / self.half) * 0.5)
    }
}

/// A field's typical reach from its points: d for GSE, the radius for atoms.
fn reach(f: &AnyField) -> f64 {
    match f {
        AnyField::Gse(m) => m.size(),
        AnyField::Blinn(m) => m.atoms().iter().map(|a| a.radius()).fold(0.0, f64::max),
        AnyField::Soft(m) => m.atoms().iter().map(|a| a.radius()).fold(0.0, f64::max),
        AnyField::Blob(m) => m.atoms().iter().map(|a| a.radius()).fold(0.0, f64::max),
    }
}

/// Whether `x` is inside object `f`, and whether the weights sum to ≤ 0 there. Inside is F < 0
/// where the weights sum positive, F > 0 where they sum negative (there the weighted average
/// has flipped sign, SPEC §1 and `spec/slices.py`). Only signs matter, so F's cheaper root
/// function stands in for it; the weight sum is only computed where `may_flip` says it can be
/// ≤ 0.
fn classify(f: &AnyField, root: &RootFn, may_flip: bool, x: DVec3) -> (bool, bool, f64) {
    let v = root.value(x);
    match f {
        AnyField::Gse(m) if may_flip => {
            let sum = m.weight_sum(x);
            (if sum < 0.0 { v > 0.0 } else { v < 0.0 }, sum <= 0.0, v)
        }
        _ => (v < 0.0, false, v),
    }
}

/// Draws the slice as `size × size` sRGB bytes.
pub fn draw(scene: &Scene, plane: &SlicePlane, size: u32) -> Vec<u8> {
    let n = size as usize;
    let may_flip: Vec<bool> = scene
        .objects
        .iter()
        .map(|o| matches!(&o.field, AnyField::Gse(m) if !m.weights_never_flip()))
        .collect();
    let roots: Vec<RootFn> = scene.objects.iter().map(|o| RootFn::of(&o.field)).collect();
    let mut sign = vec![0i8; n * n];
    let mut filled = vec![false; n * n];
    let mut negative_sum = vec![false; n * n];
    for j in 0..n {
        for i in 0..n {
            let x = plane.point((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            let k = j * n + i;
            // The first object whose value decides the pixel: union of objects.
            let mut s = 1i8;
            for ((o, root), &flips) in scene.objects.iter().zip(&roots).zip(&may_flip) {
                let (inside, flipped, v) = classify(&o.field, root, flips, x);
                filled[k] |= inside;
                negative_sum[k] |= flipped;
                s = s.min(if v < 0.0 { -1 } else { 1 });
            }
            sign[k] = s;
        }
    }
    let mut rgb = vec![255u8; n * n * 3];
    for j in 0..n {
        for i in 0..n {
            let k = j * n + i;
            let edge =
                (i + 1 < n && sign[k] != sign[k + 1]) || (j + 1 < n && sign[k] != sign[k + n]);
            let mut c = if edge {
                [0, 0, 0]
            } else if filled[k] {
                [200, 200, 200]
            } else {
                [255, 255, 255]
            };
            if negative_sum[k] {
                // Where Σw ≤ 0 the average is no distance: tinted green, as in SPEC §4.
                c = [c[0] / 2, c[1] / 2 + 60, c[2] / 2];
            }
            rgb[k * 3..k * 3 + 3].copy_from_slice(&c);
        }
    }
    for o in &scene.objects {
        if let AnyField::Gse(m) = &o.field {
            for p in m.points() {
                let (u, v) = plane.project(p.position());
                let r = (2.0 + 5.0 * p.weight().abs()) * size as f64 / 400.0;
                let colour = if p.weight() >= 0.0 {
                    [220, 0, 0]
                } else {
                    [0, 0, 220]
                };
                dot(&mut rgb, n, u * n as f64, v * n as f64, r, colour);
            }
        }
    }
    rgb
}

fn dot(rgb: &mut [u8], n: usize, cx: f64, cy: f64, r: f64, colour: [u8; 3]) {
    let (x0, x1) = (
        (cx - r).floor().max(0.0) as usize,
        ((cx + r).ceil() as usize).min(n),
    );
    let (y0, y1) = (
        (cy - r).floor().max(0.0) as usize,
        ((cy + r).ceil() as usize).min(n),
    );
    for y in y0..y1 {
        for x in x0..x1 {
            let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
            if dx * dx + dy * dy <= r * r {
                rgb[(y * n + x) * 3..(y * n + x) * 3 + 3].copy_from_slice(&colour);
            }
        }
    }
}
