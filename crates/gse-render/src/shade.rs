//! Shading: Lambert plus Blinn-Phong for every light, hard shadows through the same solver,
//! accumulated in linear light.

use crate::counters::Counters;
use crate::solver::{Query, Solver};
use crate::world::World;
use glam::DVec3;
use gse_core::Ray;
use gse_core::scene::{Light, LightKind};
use gse_interval::Interval;

/// How far (in units of the object's feature size) a shadow ray's origin is lifted off the
/// surface along the normal, so that it does not find its own starting point as a hit: 100
/// times the isolation tolerance, which bounds how far the hit may lie from the surface.
const SHADOW_OFFSET: f64 = 1e-5;

/// The lift off the surface at `x` for an object of feature size `feature`: the offset above,
/// and at least a few ulps of x's coordinates (a hit far from the origin is only known to those).
pub fn shadow_offset(feature: f64, x: DVec3) -> f64 {
    (SHADOW_OFFSET * feature).max(64.0 * f64::EPSILON * x.abs().max_element())
}

/// Shades a hit of object `object` at `x` with unit normal `n` (facing the viewer along `-view`)
/// in linear RGB.
#[allow(clippy::too_many_arguments)]
pub fn shade(
    world: &World,
    solver: &dyn Solver,
    lights: &[Light],
    shadows: bool,
    object: usize,
    x: DVec3,
    n: DVec3,
    view: DVec3,
    c: &mut Counters,
    scratch: &mut Vec<Interval>,
) -> [f64; 3] {
    use gse_core::Field;
    let m = &world.objects()[object].material;
    let albedo = DVec3::from_array(m.colour());
    let mut colour = albedo * m.ambient();
    let eye = -view.normalize();
    let origin = x + n * shadow_offset(world.objects()[object].field.feature_size(), x);
    for light in lights {
        let (to_light, distance) = match light.kind() {
            LightKind::Point(p) => {
                let d = p - x;
                (d.normalize_or_zero(), d.length())
            }
            LightKind::Directional(d) => (d, f64::INFINITY),
        };
        let lambert = n.dot(to_light);
        if lambert <= 0.0 {
            continue;
        }
        if shadows {
            c.shadow_rays += 1;
            let ray = Ray::new(origin, to_light);
            let range = Interval::new(0.0, distance).unwrap_or(Interval::ENTIRE);
            if world
                .trace(solver, &ray, range, Query::Any, c, scratch)
                .is_some()
            {
                continue;
            }
        }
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
