//! The check cases of SPEC §1: the sphere, the ellipsoid, the bounding volume, and the gradient
//! against central differences.

mod common;

use common::*;
use glam::DVec3;
use gse_core::{AnyField, BumpFn, Field, GravityPoint, GseModel, ShapeFamily, ShapeFn};
use proptest::prelude::*;
use proptest::test_runner::Config;

fn unit(a: f64, b: f64) -> DVec3 {
    DVec3::new(a.cos() * b.sin(), a.sin() * b.sin(), b.cos())
}

#[test]
fn one_point_is_a_sphere_of_radius_d_for_any_shape_and_bump() {
    let centre = DVec3::new(0.3, -0.2, 0.7);
    let shapes = [
        ShapeFn::CONSTANT,
        ShapeFn::default_for(ShapeFamily::InversePower),
        ShapeFn::default_for(ShapeFamily::Exponential),
        ShapeFn::default_for(ShapeFamily::Gaussian),
    ];
    let bumps = [
        BumpFn::None,
        BumpFn::Ripple(gse_core::Ripple::new(0.2, 0.3, 0.1).unwrap()),
    ];
    for shape in shapes {
        for bump in bumps {
            let d = 0.8;
            let m = GseModel::new(
                vec![GravityPoint::new(centre, 1.0).unwrap()],
                d,
                shape,
                bump,
            )
            .unwrap();
            for k in 0..500 {
                let x = centre + unit(k as f64 * 0.37, k as f64 * 0.11) * d;
                // Relative to the field's scale near the surface (|∇F| · d).
                let rel = m.value(x).abs() / (m.gradient(x).length() * d);
                assert!(
                    rel < 1e-12,
                    "{shape:?} {bump:?}: F = {} on the sphere",
                    m.value(x)
                );
                assert!(m.value(centre + (x - centre) * 0.9) < 0.0);
                assert!(m.value(centre + (x - centre) * 1.1) > 0.0);
            }
        }
    }
}

#[test]
fn two_points_with_f_one_are_an_ellipsoid_with_those_foci() {
    let (p0, p1) = (DVec3::new(-0.5, 0.1, 0.0), DVec3::new(0.4, -0.2, 0.3));
    let d = 0.9;
    let pts = vec![
        GravityPoint::new(p0, 1.0).unwrap(),
        GravityPoint::new(p1, 1.0).unwrap(),
    ];
    let m = GseModel::new(pts, d, ShapeFn::CONSTANT, BumpFn::None).unwrap();
    let centre = 0.5 * (p0 + p1);
    for k in 0..500 {
        let dir = unit(k as f64 * 0.53, k as f64 * 0.29);
        // Bisect along the ray from the centre for d0 + d1 = 2d, independently of F.
        let (mut lo, mut hi) = (0.0, 2.0 * d);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            let x = centre + dir * mid;
            if (x - p0).length() + (x - p1).length() < 2.0 * d {
                lo = mid
            } else {
                hi = mid
            }
        }
        let x = centre + dir * lo;
        assert!(
            m.value(x).abs() < 1e-12,
            "F = {} on the ellipsoid",
            m.value(x)
        );
    }
    // Empty when the foci are further apart than 2d.
    let far = vec![
        GravityPoint::new(DVec3::ZERO, 1.0).unwrap(),
        GravityPoint::new(DVec3::new(2.0, 0.0, 0.0), 1.0).unwrap(),
    ];
    let m = GseModel::new(far, 0.9, ShapeFn::CONSTANT, BumpFn::None).unwrap();
    for k in 0..2000 {
        let x = DVec3::new(-1.0 + k as f64 * 0.002, 0.3 * (k as f64).sin(), 0.0);
        assert!(m.value(x) > 0.0);
    }
}

/// A root of F on the segment from `a` to `b` where F changes sign, by bisection.
fn root_between(field: &AnyField, a: DVec3, b: DVec3) -> Option<DVec3> {
    let (fa, fb) = (field.value(a), field.value(b));
    if !(fa.is_finite() && fb.is_finite()) || fa.signum() == fb.signum() {
        return None;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if field.value(a.lerp(b, mid)).signum() == fa.signum() {
            lo = mid
        } else {
            hi = mid
        }
    }
    Some(a.lerp(b, 0.5 * (lo + hi)))
}

proptest! {
    #![proptest_config(Config { cases: 300, failure_persistence: None, ..Config::default() })]

    #[test]
    fn the_bounding_volume_holds_every_sampled_surface_point(field in any_field(), seeds in prop::collection::vec((vec3(4.0), vec3(4.0)), 40)) {
        let Some(bounds) = field.bounds() else { return Ok(()) };
        for (a, b) in seeds {
            // Walk the line in 64 steps, then bisect each sign change.
            for k in 0..64 {
                let (s0, s1) = (a.lerp(b, k as f64 / 64.0), a.lerp(b, (k + 1) as f64 / 64.0));
                if let Some(x) = root_between(&field, s0, s1) {
                    prop_assert!(bounds.contains(x) || bounds.balls().iter().any(|ball|
                        (x - ball.centre).length() <= ball.radius * (1.0 + 1e-9) + 1e-12),
                        "surface point {x} outside the bounds");
                }
            }
        }
    }

    #[test]
    fn the_gradient_matches_central_differences(field in any_field(), x in vec3(2.0)) {
        let g = field.gradient(x);
        let h = 1e-6;
        let fd = DVec3::new(
            field.value(x + DVec3::X * h) - field.value(x - DVec3::X * h),
            field.value(x + DVec3::Y * h) - field.value(x - DVec3::Y * h),
            field.value(x + DVec3::Z * h) - field.value(x - DVec3::Z * h),
        ) / (2.0 * h);
        // Away from kinks (d_max switching point, a soft atom's rim) the two must agree.
        let f = field.value(x).abs();
        prop_assume!(fd.is_finite() && g.is_finite());
        let err = (fd - g).length();
        let scale = 1.0 + g.length() + f;
        if err > 1e-5 * scale {
            // Only a kink within h can explain a mismatch: the one-sided differences differ.
            let (l, r) = (
                (field.value(x) - field.value(x - DVec3::X * h)) / h,
                (field.value(x + DVec3::X * h) - field.value(x)) / h,
            );
            prop_assert!((l - r).abs() > 1e-3 * scale, "gradient {g} vs differences {fd}");
        }
    }
}
