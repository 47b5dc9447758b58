//! Adversarial scenes, each class of failure an outside review found (issue 9), judged against
//! an independent truth: the analytic sphere in 128-bit interval arithmetic, or the
//! high-precision bisection of [`gse_tests::truth`], never the engine's own reference solver.

use glam::DVec3;
use gse_core::scene::Scene;
use gse_render::{Camera, Counters, Query, RenderOptions, SolverKind, world::World};
use gse_tests::judge::{Verdict, delta, judge};
use gse_tests::truth::Hp;
use std::path::Path;

fn scene(text: &str) -> Scene {
    Scene::parse(text, Path::new("adversarial.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn report(name: &str, v: &Verdict) {
    println!(
        "{name:<40} {:>5} px {:>5} hits {:>4} uncertified {:>3} holes {:>3} false {:>4} undecided",
        v.pixels,
        v.hits,
        v.uncertified,
        v.holes.len(),
        v.false_hits.len(),
        v.undecided
    );
}

/// A unit sphere (one gravity point, d = 1) seen from `distance` away with a field of view that
/// makes it fill about 60 % of the image height.
fn far_sphere(distance: f64) -> Scene {
    let fov = 2.0 * (1.6 / distance).atan().to_degrees();
    scene(&format!(
        "[camera]\nposition = [0.3, 0.2, {distance:e}]\nlook_at = [0.0, 0.0, 0.0]\nfov = {fov:e}\n\
         [[gse]]\nsize = 1.0\npoints = [ {{ position = [0.0, 0.0, 0.0], weight = 1.0 }} ]\n"
    ))
}

/// The analytic answer for the unit sphere at the origin along `ray`, in 128-bit intervals:
/// `Some(Some(t))` a certain hit nearest at t, `Some(None)` a certain miss, `None` too close to
/// tangent to say.
fn analytic_sphere(ray: &gse_core::Ray) -> Option<Option<Hp>> {
    let w: Vec<Hp> = ray
        .origin
        .to_array()
        .iter()
        .map(|&x| Hp::point(x))
        .collect();
    let v: Vec<Hp> = ray.dir.to_array().iter().map(|&x| Hp::point(x)).collect();
    let dot = |a: &[Hp], b: &[Hp]| a[0].mul(&b[0]).add(&a[1].mul(&b[1])).add(&a[2].mul(&b[2]));
    let vv = dot(&v, &v);
    let wv = dot(&w, &v);
    let cx = [
        w[1].mul(&v[2]).sub(&w[2].mul(&v[1])),
        w[2].mul(&v[0]).sub(&w[0].mul(&v[2])),
        w[0].mul(&v[1]).sub(&w[1].mul(&v[0])),
    ];
    let cross = dot(&cx, &cx);
    // disc = |v|² r² − |w × v|², r = 1.
    let disc = vv.sub(&cross);
    match disc.sign() {
        1 => Some(Some(wv.neg().sub(&disc.sqrt()).div_pos(&vv))),
        -1 => Some(None),
        _ => None,
    }
}

#[test]
fn far_cameras_see_the_whole_sphere() {
    let (w, h) = (48, 48);
    let mut failures = Vec::new();
    for exp in [2, 4, 5, 6, 8, 10, 12] {
        let distance = 10f64.powi(exp);
        let scene = far_sphere(distance);
        let world = World::new(&scene);
        let solver = SolverKind::Interval.build(world.scale(), RenderOptions::DEFAULT_WORK_CAP);
        let camera = Camera::new(&scene.camera, w, h);
        let (mut holes, mut false_hits, mut ambiguous, mut hits, mut uncertified) = (0, 0, 0, 0, 0);
        for j in 0..h {
            for i in 0..w {
                let ray = camera.pixel_ray(i, j);
                let whole = gse_interval::Interval::new(0.0, f64::INFINITY).unwrap();
                let mut c = Counters::default();
                let hit = world.trace(
                    solver.as_ref(),
                    &ray,
                    whole,
                    Query::First,
                    &mut c,
                    &mut gse_render::world::Scratch::default(),
                );
                hits += usize::from(hit.is_some());
                uncertified += usize::from(hit.is_some_and(|h| !h.certified));
                match (analytic_sphere(&ray), hit) {
                    (None, _) => ambiguous += 1,
                    (Some(Some(_)), None) => holes += 1,
                    (Some(None), Some(h)) => {
                        // A miss that the solver calls a hit must at least be an uncertified
                        // tangent within δ of the sphere.
                        let x = ray.at(h.t);
                        if h.certified || x.length() - 1.0 > delta(&ray, 1.0, h.t) {
                            false_hits += 1;
                        }
                    }
                    (Some(Some(t)), Some(h)) => {
                        let d = delta(&ray, 1.0, h.t);
                        let lo = t.sub(&Hp::point(d));
                        let hi = t.add(&Hp::point(d));
                        let at = Hp::point(h.t);
                        if at.sub(&lo).sign() < 0 || hi.sub(&at).sign() < 0 {
                            false_hits += 1;
                        }
                    }
                    (Some(None), None) => {}
                }
            }
        }
        println!(
            "camera at 1e{exp:<3} {hits:>5} hits {uncertified:>3} uncertified {holes:>4} holes \
             {false_hits:>4} false {ambiguous:>4} too close to tangent to judge"
        );
        assert!(hits > w as usize * h as usize / 5, "the sphere is in view");
        assert!(
            ambiguous * 50 < hits,
            "the analytic judge decides almost every pixel"
        );
        if holes + false_hits > 0 {
            failures.push(format!("1e{exp}: {holes} holes, {false_hits} false hits"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// Three gravity points (and a fourth of negative weight when `negative`) scaled by `scale`,
/// with the camera scaled alike: power-of-two scales give exactly scaled rays.
fn three_points(scale: f64, k: u32, negative: bool) -> Scene {
    let p = |x: f64, y: f64, z: f64, w: f64| {
        format!(
            "{{ position = [{:e}, {:e}, {:e}], weight = {w} }}",
            x * scale,
            y * scale,
            z * scale
        )
    };
    let mut pts = vec![
        p(-0.4, 0.0, 0.0, 1.0),
        p(0.4, 0.0, 0.0, 0.7),
        p(0.0, 0.45, 0.1, 0.5),
    ];
    if negative {
        pts.push(p(0.05, -0.1, 0.4, -0.3));
    }
    scene(&format!(
        "[camera]\nposition = [{:e}, {:e}, {:e}]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40\n\
         [[gse]]\nsize = {:e}\nk = {k}\npoints = [ {} ]\n",
        0.3 * scale,
        0.4 * scale,
        3.0 * scale,
        0.5 * scale,
        pts.join(", ")
    ))
}

fn mask(scene: &Scene, width: u32) -> Vec<bool> {
    let options = gse_tests::small(scene, width, SolverKind::Interval, false);
    gse_tests::render(scene, options).hit_mask()
}

#[test]
fn every_power_of_two_scale_renders_the_same_mask() {
    let mut failures = Vec::new();
    for negative in [false, true] {
        for k in [2, 5, 10, 20, 40, 60] {
            let base = mask(&three_points(1.0, k, negative), 35);
            let hits = base.iter().filter(|h| **h).count();
            assert!(hits > 100, "k = {k}: the model is in view ({hits} hits)");
            for m in [-40, -30, -20, -10, 10, 20, 30, 40] {
                let scaled = mask(&three_points(2f64.powi(m), k, negative), 35);
                let differ = scaled.iter().zip(&base).filter(|(a, b)| a != b).count();
                if differ > 0 {
                    failures.push(format!(
                        "k = {k}, negative weight {negative}, scale 2^{m}: {differ} of {hits} \
                         pixels differ"
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn the_extreme_scales_are_right_not_only_alike() {
    for (m, k) in [(-40, 60), (40, 60), (40, 2), (-40, 2)] {
        let s = 2f64.powi(m);
        let scene = three_points(s, k, false);
        let balls: Vec<(DVec3, f64)> = [(-0.4, 0.0, 0.0), (0.4, 0.0, 0.0), (0.0, 0.45, 0.1)]
            .iter()
            .map(|&(x, y, z)| (DVec3::new(x, y, z) * s, 0.5 * s))
            .collect();
        let v = judge(&scene, 24, 24, &[balls]);
        report(&format!("three points at 2^{m}, k = {k}"), &v);
        assert!(v.hits > 50);
        assert!(v.clean(), "{v:?}");
    }
}

/// The three-point model (k = 2) and, in the same object, one more point `far` away.
fn with_far_point(far: f64) -> Scene {
    scene(&format!(
        "[camera]\nposition = [0.3, 0.4, 3.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40\n\
         [[gse]]\nsize = 0.5\npoints = [ {{ position = [-0.4, 0.0, 0.0], weight = 1.0 }}, \
         {{ position = [0.4, 0.0, 0.0], weight = 0.7 }}, {{ position = [0.0, 0.45, 0.1], weight = 0.5 }}, \
         {{ position = [{far:e}, 0.0, 0.0], weight = 1.0 }} ]\n"
    ))
}

#[test]
fn a_far_point_or_object_does_not_coarsen_the_tolerance() {
    let near_balls = |far: f64| {
        vec![
            (DVec3::new(-0.4, 0.0, 0.0), 0.5),
            (DVec3::new(0.4, 0.0, 0.0), 0.5),
            (DVec3::new(0.0, 0.45, 0.1), 0.5),
            (DVec3::new(far, 0.0, 0.0), 0.5),
        ]
    };
    let v = judge(&with_far_point(1e8), 35, 35, &[near_balls(1e8)]);
    report("three points + one 1e8 away", &v);
    assert!(v.hits > 100 && v.clean(), "{v:?}");

    // The same model beside a soft atom 3e7 away, off screen, in an object of its own.
    let text = format!(
        "{}\n[[soft]]\natoms = [ {{ centre = [3e7, 0.0, 0.0], radius = 1.0, strength = 1.0 }} ]\n",
        "[camera]\nposition = [0.3, 0.4, 3.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40\n\
         [[gse]]\nsize = 0.5\npoints = [ { position = [-0.4, 0.0, 0.0], weight = 1.0 }, \
         { position = [0.4, 0.0, 0.0], weight = 0.7 }, { position = [0.0, 0.45, 0.1], weight = 0.5 } ]"
    );
    let soft_region = vec![(DVec3::new(3e7, 0.0, 0.0), 1.0)];
    let v = judge(
        &scene(&text),
        35,
        35,
        &[near_balls(0.0)[..3].to_vec(), soft_region],
    );
    report("three points + a soft atom 3e7 away", &v);
    assert!(v.hits > 100 && v.clean(), "{v:?}");
}

#[test]
fn blinn_atoms_with_blobbiness_near_zero_are_spheres() {
    for b in [-1e-16, -1e-8, -1e-3] {
        let text = format!(
            "[camera]\nposition = [0.0, 0.3, 4.0]\nlook_at = [0.0, 0.0, 0.0]\n\
             [[blinn]]\nthreshold = 1.0\natoms = [ {{ centre = [0.0, 0.0, 0.0], radius = 1.0, \
             blobbiness = {b:e} }} ]\n"
        );
        // One atom: F = T − T e^{B(r²/R² − 1)} vanishes exactly at r = R.
        let v = judge(&scene(&text), 32, 32, &[vec![(DVec3::ZERO, 1.5)]]);
        report(&format!("one Blinn atom, B = {b:e}"), &v);
        assert!(
            v.hits > 200 && v.hits < 1024,
            "a sphere, not every pixel: {v:?}"
        );
        assert!(v.clean(), "{v:?}");
    }
    let refused = "[camera]\nposition = [0.0, 0.3, 4.0]\nlook_at = [0.0, 0.0, 0.0]\n\
        [[blinn]]\nthreshold = 1.0\natoms = [ { centre = [0.0, 0.0, 0.0], radius = 1.0, \
        blobbiness = -1e-300 } ]\n";
    let err = Scene::parse(refused, Path::new("b.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("b.toml:6:") && err.contains("blobbiness -1e-300 is too close to 0"),
        "{err}"
    );
}

#[test]
fn a_far_object_does_not_move_the_shadows() {
    let model = "[camera]\nposition = [0.3, 0.4, 3.0]\nlook_at = [0.0, 0.0, 0.0]\nfov = 40\n\
        [[light]]\ntype = \"point\"\nposition = [4.0, 0.6, 1.0]\n\
        [[gse]]\nsize = 0.5\npoints = [ { position = [-0.4, 0.0, 0.0], weight = 1.0 }, \
        { position = [0.4, 0.0, 0.0], weight = 0.7 }, { position = [0.0, 0.45, 0.1], weight = 0.5 } ]\n";
    let far = format!(
        "{model}[[soft]]\natoms = [ {{ centre = [3e7, -3e7, 0.0], radius = 1.0, strength = 1.0 }} ]\n"
    );
    let (alone, beside) = (scene(model), scene(&far));
    let options = gse_tests::small(&alone, 48, SolverKind::Interval, true);
    let unshadowed = gse_tests::render(
        &alone,
        gse_tests::small(&alone, 48, SolverKind::Interval, false),
    );
    let (a, b) = (
        gse_tests::render(&alone, options),
        gse_tests::render(&beside, options),
    );
    // Pixels in a cast shadow: lit without shadow rays, darker with them.
    let in_shadow = |img: &gse_render::Framebuffer| {
        img.pixels()
            .iter()
            .zip(unshadowed.pixels())
            .filter(|(s, u)| s.is_hit() && u.rgba[0] - s.rgba[0] > 0.05)
            .count()
    };
    assert!(
        in_shadow(&a) > 10,
        "the model shadows itself: {}",
        in_shadow(&a)
    );
    let differ = a
        .pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(x, y)| x.rgba != y.rgba || x.depth != y.depth)
        .count();
    assert_eq!(
        differ, 0,
        "{differ} pixels change when an object 4e7 away is added"
    );
}

#[test]
fn a_far_camera_shades_like_a_near_one() {
    // A hit 10¹² away is only known to ~10⁻⁴: a shadow ray lifted less than that starts inside
    // the surface and shadows its own pixel (acne all over the disc).
    let near = far_sphere(1e4);
    let far = far_sphere(1e12);
    let options = gse_tests::small(&near, 48, SolverKind::Interval, true);
    let (a, b) = (
        gse_tests::render(&near, options),
        gse_tests::render(&far, options),
    );
    let both: Vec<_> = a
        .pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(x, y)| x.is_hit() && y.is_hit())
        .collect();
    assert!(both.len() > 400);
    let differ = both
        .iter()
        .filter(|(x, y)| (x.rgba[0] - y.rgba[0]).abs() > 0.05)
        .count();
    assert!(
        differ * 50 < both.len(),
        "{differ} of {} pixels shade differently from 1e12 away",
        both.len()
    );
}

/// Past the GSE models' 10,000 points: a Blinn molecule of 12,000 atoms (a 20 × 20 × 30 lattice
/// of spacing 1, radius 0.45, so neighbours fuse) is accepted and rendered, its rays summing only
/// the atoms whose cut-off balls they pass: a full view, no uncertified hit, and the lattice's
/// near face as the nearest depth.
#[test]
fn a_blinn_molecule_of_more_than_ten_thousand_atoms_renders() {
    use gse_core::{AnyField, BlinnAtom, BlinnBlobs};
    let atoms: Vec<BlinnAtom> = (0..12_000)
        .map(|i| {
            let c = DVec3::new(
                f64::from(i % 20),
                f64::from(i / 20 % 20),
                f64::from(i / 400),
            );
            BlinnAtom::new(c, 0.45, -2.3).expect("a valid atom")
        })
        .collect();
    let mut scene = scene(
        "[camera]\nposition = [9.5, 9.5, 60.0]\nlook_at = [9.5, 9.5, 0.0]\nfov = 20\n\
         [[blinn]]\natoms = [ { centre = [0.0, 0.0, 0.0], radius = 1.0, blobbiness = -2.3 } ]\n",
    );
    scene.objects[0].field = AnyField::Blinn(BlinnBlobs::new(atoms, 1.0).expect("12,000 atoms"));
    let options = gse_tests::small(&scene, 32, SolverKind::Interval, false);
    let (fb, stats) = gse_render::Renderer::new(&scene, options)
        .render(&|_, _| {}, &std::sync::atomic::AtomicBool::new(false))
        .expect("not cancelled");
    let hits = fb.hit_mask().iter().filter(|h| **h).count();
    assert!(
        hits > 32 * 32 / 2,
        "the lattice fills the view: {hits} hits"
    );
    assert_eq!(stats.counters.uncertified, 0, "{:?}", stats.counters);
    // The near face's atoms are at z = 29, 31 from the eye: every first hit is about there.
    let nearest = (0..32)
        .flat_map(|y| (0..32).map(move |x| (x, y)))
        .map(|(x, y)| fb.get(x, y).depth)
        .fold(f32::INFINITY, f32::min);
    assert!(nearest > 29.0 && nearest < 31.0, "nearest depth {nearest}");
}
