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

/// A positive `inverse-power` model: the case whose balls `bounds` shrinks.
fn positive_inverse_power() -> impl Strategy<Value = GseModel> {
    (
        prop::collection::vec((vec3(1.0), 0.05..1.0f64), 2..24),
        0.1..0.9f64,
        0.5..4.0f64,
    )
        .prop_filter_map("coincident points", |(pts, d, k)| {
            let pts = pts
                .into_iter()
                .map(|(p, w)| GravityPoint::new(p, w).unwrap())
                .collect();
            let shape = ShapeFn::new(ShapeFamily::InversePower, k).ok()?;
            GseModel::new(pts, d, shape, BumpFn::None).ok()
        })
}

proptest! {
    #![proptest_config(Config { cases: 64, failure_persistence: None, ..Config::default() })]

    /// Along rays out of each gravity point the last sign change of F before distance d is a
    /// surface point at the edge of that point's part of the surface: where a too-small ball
    /// would cut it off.
    #[test]
    fn the_shrunk_balls_hold_the_surface_where_it_reaches_furthest(model in positive_inverse_power(), angles in prop::collection::vec((0.0..6.3f64, 0.0..3.15f64), 16)) {
        let d = model.size();
        let field = AnyField::Gse(model.clone());
        let bounds = field.bounds().expect("positive weights are bounded");
        prop_assert_eq!(bounds.balls().len(), model.points().len());
        for p in model.points() {
            for &(a, b) in &angles {
                let dir = unit(a, b);
                // Scan outwards from the point (F = −∞ there) for the last crossing.
                let steps = 64;
                let at = |s: usize| p.position() + dir * (d * s as f64 / steps as f64);
                let mut last = None;
                let mut f0 = field.value(at(1));
                for s in 1..steps {
                    let f1 = field.value(at(s + 1));
                    if f0.signum() != f1.signum() {
                        last = root_between(&field, at(s), at(s + 1));
                    }
                    f0 = f1;
                }
                if let Some(x) = last {
                    prop_assert!(bounds.balls().iter().any(|ball|
                        (x - ball.centre).length() <= ball.radius * (1.0 + 1e-9) + 1e-12),
                        "surface point {x} outside the shrunk balls");
                }
            }
        }
    }
}

#[test]
fn the_balls_of_a_grid_of_positive_points_are_shrunk_well_inside_d() {
    let mut pts = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                let p = DVec3::new(i as f64, j as f64, k as f64) * (2.0 / 3.0) - 1.0;
                pts.push(GravityPoint::new(p, 1.0).unwrap());
            }
        }
    }
    let shape = ShapeFn::new(ShapeFamily::InversePower, 2.0).unwrap();
    let m = GseModel::new(pts, 0.35, shape, BumpFn::None).unwrap();
    let bounds = m.bounds().unwrap();
    let largest = bounds.balls().iter().map(|b| b.radius).fold(0.0, f64::max);
    // The blobs of this model have radius about 0.1; the balls B(p_i, d = 0.35) overlap.
    assert!(largest < 0.15, "largest radius {largest}");
}

proptest! {
    #![proptest_config(Config { cases: 100, failure_persistence: None, ..Config::default() })]

    /// Normals come from the root function's gradient: on the surface it must point along ∇F.
    #[test]
    fn the_root_gradient_points_along_the_gradient_on_the_surface(model in positive_inverse_power(), a in vec3(2.0), b in vec3(2.0)) {
        let field = AnyField::Gse(model);
        let root = gse_core::RootFn::of(&field);
        for k in 0..64 {
            let (s0, s1) = (a.lerp(b, k as f64 / 64.0), a.lerp(b, (k + 1) as f64 / 64.0));
            if let Some(x) = root_between(&field, s0, s1) {
                let (g, s) = (field.gradient(x), root.gradient(x));
                prop_assert!(g.normalize().dot(s.normalize()) > 1.0 - 1e-9,
                    "at {x}: gradient {g}, root gradient {s}");
            }
        }
    }
}

proptest! {
    #![proptest_config(Config { cases: 300, failure_persistence: None, ..Config::default() })]

    /// Slices draw the root function's sign: it must be F's.
    #[test]
    fn the_root_value_has_the_sign_of_f(model in gse_model(), xs in prop::collection::vec(vec3(2.0), 32)) {
        let root = gse_core::RootFn::of(&AnyField::Gse(model.clone()));
        for x in xs {
            let (f, s) = (model.value(x), root.value(x));
            // Far from the surface, where rounding cannot flip a sign.
            if f.abs() > 1e-9 * (1.0 + model.gradient(x).length()) {
                prop_assert_eq!(f.signum(), s.signum(), "at {}: F = {}, S = {}", x, f, s);
            }
        }
    }
}

#[test]
fn the_root_function_is_not_nan_at_a_zero_weight_gravity_point() {
    let at = DVec3::new(0.2, 0.1, 0.0);
    let pts = vec![
        GravityPoint::new(DVec3::ZERO, 1.0).unwrap(),
        GravityPoint::new(at, 0.0).unwrap(),
        GravityPoint::new(DVec3::new(-0.5, 0.0, 0.0), 0.7).unwrap(),
    ];
    let shape = ShapeFn::new(ShapeFamily::InversePower, 2.0).unwrap();
    let m = GseModel::new(pts, 0.4, shape, BumpFn::None).unwrap();
    let root = gse_core::RootFn::of(&AnyField::Gse(m.clone()));
    // A zero weight contributes nothing, even where its own distance is 0.
    assert!(root.value(at).is_finite(), "S = {}", root.value(at));
    let g = root.gradient(at);
    assert!(g.is_finite() && g.length() > 0.0, "∇S = {g}");
    assert_eq!(root.value(at).signum(), m.value(at).signum());
}

/// Models with negative weights for the shell bounds: a few points, k > 1, no bumps.
fn mixed_inverse_power() -> impl Strategy<Value = GseModel> {
    (
        prop::collection::vec((vec3(0.6), 0.5..1.0f64), 2..8),
        prop::collection::vec((vec3(0.6), -0.5..-0.05f64), 1..3),
        0.4..1.2f64,
        1.5..3.0f64,
    )
        .prop_filter_map("degenerate model", |(pos, neg, d, k)| {
            let pts = pos
                .into_iter()
                .chain(neg)
                .map(|(p, w)| GravityPoint::new(p, w).ok())
                .collect::<Option<Vec<_>>>()?;
            let shape = ShapeFn::new(ShapeFamily::InversePower, k).ok()?;
            GseModel::new(pts, d, shape, BumpFn::None).ok()
        })
}

proptest! {
    #![proptest_config(Config { cases: 200, failure_persistence: None, ..Config::default() })]

    /// Outside the shell bounds but inside their outer (far-field) ball, F is never certified
    /// ≤ 0: no surface point lies outside the bound. Points are sampled densely near the
    /// balls' edges, where a radius that is too small would show first.
    #[test]
    fn no_surface_lies_outside_the_shell_bounds(model in mixed_inverse_power(), seed in 0u64..1000) {
        let bounds = model.bounds();
        // Only the models that get shell bounds test them (proptest fails if too few do).
        prop_assume!(bounds.as_ref().is_some_and(|b| b.outer().is_some()));
        let bounds = bounds.unwrap();
        let outer = bounds.outer().unwrap();
        let mut rng = gse_core::rng::SplitMix64::new(seed);
        let ray = |x: DVec3| gse_core::Ray::new(x, DVec3::X);
        let mut outside = 0;
        for i in 0..3000 {
            let x = if i % 2 == 0 {
                // Just outside one of the balls.
                let b = bounds.balls()[i / 2 % bounds.balls().len()];
                let dir = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
                    .normalize_or(DVec3::X);
                b.centre + dir * b.radius * (1.0 + 1e-3 * rng.next_f64())
            } else {
                let dir = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
                outer.centre + dir * outer.radius / 3f64.sqrt()
            };
            if bounds.contains(x) || !outer.contains(x) {
                continue;
            }
            outside += 1;
            let f = model.value_enclosure(&ray(x), 0.0);
            prop_assert!(f.is_empty() || f.hi() > 0.0, "F({x}) ∈ {f} outside the bounds");
        }
        // Shells that fill the far-field ball leave nothing outside them to test: such a draw
        // is rejected, not passed (proptest fails if too many are).
        prop_assume!(outside > 0);
    }
}

/// Models of positive weights, every family, with a ripple of amplitude on both sides of the
/// weights' least value φ·f_min (where a weight can turn negative) or, one in four, none.
fn bumpy_positive() -> impl Strategy<Value = GseModel> {
    (
        prop::collection::vec((vec3(0.6), 0.3..1.0f64), 1..6),
        0.4..1.0f64,
        0usize..4,
        0.0..0.6f64,
        0.1..0.5f64,
    )
        .prop_filter_map("degenerate model", |(pts, d, family, a, wavelength)| {
            let pts = pts
                .into_iter()
                .map(|(p, w)| GravityPoint::new(p, w).ok())
                .collect::<Option<Vec<_>>>()?;
            let family = ShapeFamily::ALL[family];
            let bump = if a < 0.15 {
                BumpFn::None
            } else {
                BumpFn::Ripple(gse_core::Ripple::new(a - 0.14, wavelength, 0.3).ok()?)
            };
            GseModel::new(pts, d, ShapeFn::default_for(family), bump).ok()
        })
}

proptest! {
    #![proptest_config(Config { cases: 300, failure_persistence: None, ..Config::default() })]

    /// A model whose weights never turn negative, bump or not, is bounded by its tight balls
    /// (`tight_balls`: within B(p_i, d), shrunk where the other points' terms allow): outside
    /// them F is never certified ≤ 0, sampled just outside each ball and around them. Fails
    /// if either bracket weight ψ^± is taken on the wrong side of φ.
    #[test]
    fn no_surface_lies_outside_the_tight_balls(model in bumpy_positive(), seed in 0u64..1000) {
        prop_assume!(model.weights_never_flip());
        let bounds = model.bounds().expect("bounded");
        // Within d (to the rounding of d = 1/(1/d) that the term sums keep).
        prop_assert!(bounds.balls().iter().all(|b| b.radius <= model.size() * (1.0 + 1e-15)));
        let mut rng = gse_core::rng::SplitMix64::new(seed);
        let ray = |x: DVec3| gse_core::Ray::new(x, DVec3::X);
        let mut outside = 0;
        for i in 0..2000 {
            let dir = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
                .normalize_or(DVec3::X);
            let x = if i % 2 == 0 {
                let b = bounds.balls()[i / 2 % bounds.balls().len()];
                b.centre + dir * b.radius * (1.0 + 1e-3 * rng.next_f64())
            } else {
                dir * rng.range(0.0, 2.0)
            };
            if bounds.contains(x) {
                continue;
            }
            outside += 1;
            let f = model.value_enclosure(&ray(x), 0.0);
            prop_assert!(f.is_empty() || f.hi() > 0.0, "F({x}) ∈ {f} outside the bounds");
        }
        prop_assert!(outside > 0);
    }
}

#[test]
fn the_default_scene_gets_shell_bounds_inside_its_far_field_ball() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/default.toml");
    let scene = gse_core::scene::Scene::load(&path).unwrap();
    let AnyField::Gse(m) = &scene.objects[0].field else {
        panic!("default is a GSE model")
    };
    let bounds = m.bounds().expect("bounded");
    let far = gse_core::far_field_ball(m).expect("a far-field ball");
    assert_eq!(bounds.outer(), Some(far));
    assert!(
        bounds.balls().iter().all(|b| b.radius < 0.5 * far.radius),
        "{bounds:?}"
    );
}

/// Models for the cell bounds: 64 to 120 points scattered through a box, a fifth to a third of
/// them negative, blobs from a tenth to a third of the box across.
fn scattered_mixed() -> impl Strategy<Value = GseModel> {
    (
        64usize..120,
        0u64..10_000,
        0.12..0.3f64,
        1.0..3.0f64,
        -0.5..-0.2f64,
    )
        .prop_filter_map("degenerate model", |(n, seed, d, k, least)| {
            let mut rng = gse_core::rng::SplitMix64::new(seed);
            let pts = (0..n)
                .map(|_| {
                    let p = DVec3::new(
                        rng.range(-1.5, 1.5),
                        rng.range(-1.5, 1.5),
                        rng.range(-1.5, 1.5),
                    );
                    GravityPoint::new(p, rng.range(least, 1.0)).ok()
                })
                .collect::<Option<Vec<_>>>()?;
            let shape = ShapeFn::new(ShapeFamily::InversePower, k).ok()?;
            GseModel::new(pts, d, shape, BumpFn::None).ok()
        })
}

/// Whether some ball of `bounds`, grown by 10⁻⁶ of its radius, holds `x`.
fn near_bounds(bounds: &gse_core::Bounds, x: DVec3) -> bool {
    bounds
        .balls()
        .iter()
        .any(|b| (x - b.centre).length() <= b.radius * (1.0 + 1e-6))
}

proptest! {
    #![proptest_config(Config { cases: 10, failure_persistence: None, ..Config::default() })]

    /// The cell bounds of a model of many mixed weights hold its surface: every root found
    /// along rays through the positive points (a certified sign change, bisected to 10⁻⁹ d)
    /// lies in a kept cell's ball; and just outside each kept ball, where a cell wrongly
    /// cleared would show first, F's enclosure never holds 0.
    #[test]
    fn no_surface_lies_outside_the_cell_bounds(model in scattered_mixed(), seed in 0u64..1000) {
        let bounds = model.bounds().expect("bounded");
        let outer = bounds.outer().expect("cells lie inside the far-field ball");
        // Cells, not shells: only cells keep per-cell sums. (Not "more balls than points":
        // near k = 1 the blobs merge into one wide surface that fewer cells than points hold.)
        prop_assert!(bounds.cell_sums().is_some(), "not cell bounds");
        let mut rng = gse_core::rng::SplitMix64::new(seed);
        let d = model.size();
        let f_at = |x: DVec3| model.value_enclosure(&gse_core::Ray::new(x, DVec3::X), 0.0);
        let sign = |x: DVec3| {
            let f = f_at(x);
            if f.is_empty() || f.contains(0.0) { 0 } else if f.lo() > 0.0 { 1 } else { -1 }
        };
        let mut roots = 0;
        let positive: Vec<DVec3> = model.points().iter().filter(|p| p.weight() > 0.0).map(|p| p.position()).collect();
        for r in 0..12 {
            let p = positive[r % positive.len()];
            let dir = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
                .normalize_or(DVec3::X);
            // Through the blob, off its centre.
            let miss = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)) * 0.02 * d;
            let at = |t: f64| p + miss + dir * t;
            let steps = 200;
            let t_at = |i: usize| -2.0 * d + 4.0 * d * i as f64 / steps as f64;
            let mut last = (t_at(0), sign(at(t_at(0))));
            for i in 1..=steps {
                let t = t_at(i);
                let s = sign(at(t));
                if s != 0 && last.1 != 0 && s != last.1 {
                    let (mut a, mut b, sa) = (last.0, t, last.1);
                    while b - a > 1e-9 * d {
                        let m = 0.5 * (a + b);
                        match sign(at(m)) {
                            0 => break,
                            x if x == sa => a = m,
                            _ => b = m,
                        }
                    }
                    let x = at(0.5 * (a + b));
                    roots += 1;
                    prop_assert!(near_bounds(&bounds, x), "a root at {x} outside the cell bounds");
                }
                if s != 0 {
                    last = (t, s);
                }
            }
        }
        prop_assert!(roots > 0, "the rays found no surface");
        for i in 0..800 {
            let b = bounds.balls()[i % bounds.balls().len()];
            let dir = DVec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
                .normalize_or(DVec3::X);
            let x = b.centre + dir * b.radius * (1.0 + 1e-3 * rng.next_f64() + 1e-6);
            if bounds.contains(x) || near_bounds(&bounds, x) || !outer.contains(x) {
                continue;
            }
            let f = f_at(x);
            prop_assert!(!f.is_empty() && !f.contains(0.0), "F({x}) ∈ {f} outside the cell bounds");
        }
    }
}
