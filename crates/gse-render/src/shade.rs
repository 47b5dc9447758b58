//! Shading: Lambert plus Blinn-Phong for every light, hard shadows through the same solver,
//! accumulated in linear light.

use crate::counters::Counters;
use crate::solver::{Query, Solver};
use crate::world::{Scratch, World};
use glam::DVec3;
use gse_core::Ray;
use gse_core::scene::{Light, LightKind};
use gse_interval::Interval;

/// How far (in units of the object's feature size) a shadow ray's origin is lifted off the
/// surface along the normal, so that it does not find its own starting point as a hit: 100
/// times the isolation tolerance, which bounds how far the hit may lie from the surface.
const SHADOW_OFFSET: f64 = 1e-5;

/// A hit to shade.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    /// Which object.
    pub object: usize,
    /// The hit point.
    pub x: DVec3,
    /// The unit normal, facing the viewer.
    pub normal: DVec3,
    /// The direction the viewer looks along (towards `x`).
    pub view: DVec3,
    /// How far the computed `x` may lie from the ray's true root point: the ray's own resolution
    /// (a few ulps of its origin and of t·|v|), which a distant camera makes large.
    pub position_error: f64,
}

impl Surface {
    /// The hit of `ray` at `t` on `object` with unit normal `normal`.
    pub fn on_ray(object: usize, ray: &Ray, t: f64, normal: DVec3) -> Surface {
        let scale = ray.origin.abs().max_element() + t.abs() * ray.dir.abs().max_element();
        Surface {
            object,
            x: ray.at(t),
            normal,
            view: ray.dir,
            position_error: 16.0 * f64::EPSILON * scale,
        }
    }
}

/// The lift off the surface for an object of feature size `feature` at `s`: the offset above,
/// four times the hit's position error, and at least a few ulps of x's own coordinates.
pub fn shadow_offset(feature: f64, s: &Surface) -> f64 {
    (SHADOW_OFFSET * feature)
        .max(4.0 * s.position_error)
        .max(64.0 * f64::EPSILON * s.x.abs().max_element())
}

/// The shadow ray from the hit `s` towards `light`, and the part of it where a blocker would
/// cast its shadow: lifted off the surface by [`shadow_offset`], its unit direction towards
/// the light. `None` where the surface faces away from the light, which leaves it dark there
/// without a shadow ray.
pub fn shadow_ray(world: &World, light: &Light, s: &Surface) -> Option<(Ray, Interval)> {
    let (to_light, distance) = match light.kind() {
        LightKind::Point(p) => {
            let d = p - s.x;
            (d.normalize_or_zero(), d.length())
        }
        LightKind::Directional(d) => (d, f64::INFINITY),
    };
    if s.normal.dot(to_light) <= 0.0 {
        return None;
    }
    // The root function's feature size: the field's own is worked out anew from every atom.
    let feature = world.objects()[s.object].root.feature_size();
    let origin = s.x + s.normal * shadow_offset(feature, s);
    let range = Interval::new(0.0, distance).unwrap_or(Interval::ENTIRE);
    Some((Ray::new(origin, to_light), range))
}

/// Shades the hit `s` in linear RGB.
pub fn shade(
    world: &World,
    solver: &dyn Solver,
    lights: &[Light],
    shadows: bool,
    s: &Surface,
    c: &mut Counters,
    scratch: &mut Scratch,
) -> [f64; 3] {
    let n = s.normal;
    let object = &world.objects()[s.object];
    let m = &object.material;
    let albedo = object.albedo(s.x);
    let mut colour = albedo * m.ambient();
    let eye = -s.view.normalize();
    for light in lights {
        let Some((ray, range)) = shadow_ray(world, light, s) else {
            continue;
        };
        let to_light = ray.dir;
        if shadows {
            c.shadow_rays += 1;
            if world
                .trace(solver, &ray, range, Query::Any, c, scratch)
                .is_some()
            {
                continue;
            }
        }
        let lambert = n.dot(to_light);
        let half = (to_light + eye).normalize_or_zero();
        let spec = n.dot(half).max(0.0).powf(m.shininess());
        let radiance = DVec3::from_array(light.colour()) * light.intensity();
        colour += radiance * (albedo * (m.diffuse() * lambert) + DVec3::splat(m.specular() * spec));
    }
    colour.to_array()
}

/// Linear light to 8-bit sRGB (IEC 61966-2-1 transfer function), clamping to [0, 1].
pub fn linear_to_srgb8(x: f32) -> u8 {
    let x = x.clamp(0.0, 1.0);
    let s = if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_transfer_endpoints_and_midtone() {
        assert_eq!(linear_to_srgb8(0.0), 0);
        assert_eq!(linear_to_srgb8(1.0), 255);
        assert_eq!(linear_to_srgb8(0.22), 129); // sRGB 0.5065: mid-tones are lifted
        assert_eq!(linear_to_srgb8(-1.0), 0);
    }
}
