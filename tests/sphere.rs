//! The sphere scene against the analytic ray–sphere intersection: every pixel's hit or miss,
//! the depth to 1e-9 relative, the normal to 1e-6.

use glam::DVec3;
use gse_core::AnyField;
use gse_render::{Camera, SolverKind};
use gse_tests::{render, scenes_dir, small};

#[test]
fn every_pixel_agrees_with_the_analytic_sphere() {
    let scene = gse_core::scene::Scene::load(&scenes_dir().join("sphere.toml")).unwrap();
    let AnyField::Gse(m) = &scene.objects[0].field else {
        panic!("sphere.toml holds a GSE model")
    };
    let (centre, radius) = (m.points()[0].position(), m.size());
    let options = small(&scene, 96, SolverKind::Interval, false);
    let image = render(&scene, options);
    let camera = Camera::new(&scene.camera, options.width, options.height);
    let (mut hits, mut worst_depth, mut worst_normal) = (0, 0.0f64, 0.0f64);
    for j in 0..options.height {
        for i in 0..options.width {
            let ray = camera.pixel_ray(i, j);
            let oc = ray.origin - centre;
            let b = oc.dot(ray.dir);
            let disc = b * b - (oc.length_squared() - radius * radius);
            let p = image.get(i, j);
            assert_eq!(
                p.is_hit(),
                disc >= 0.0,
                "pixel ({i}, {j}): hit {} but discriminant {disc}",
                p.is_hit()
            );
            if disc >= 0.0 {
                hits += 1;
                let t = -b - disc.sqrt();
                // Depth is stored as f32; compare the solver's f64 root through the renderer's
                // own sample of that pixel.
                let mut c = Default::default();
                let world = gse_render::world::World::new(&scene);
                let solver = SolverKind::Interval
                    .build(world.scale(), gse_render::RenderOptions::DEFAULT_WORK_CAP);
                let hit = world
                    .trace(
                        solver.as_ref(),
                        &ray,
                        gse_interval::Interval::new(0.0, f64::INFINITY).unwrap(),
                        gse_render::Query::First,
                        &mut c,
                        &mut gse_render::world::Scratch::default(),
                    )
                    .expect("a hit");
                worst_depth = worst_depth.max((hit.t - t).abs() / t);
                let exact_n = (ray.at(t) - centre).normalize();
                let n = DVec3::from_array(p.normal.map(f64::from));
                worst_normal = worst_normal.max((n - exact_n).length());
                assert!(
                    ((p.depth as f64) - t).abs() <= 1e-6 * t,
                    "stored depth {} vs {t}",
                    p.depth
                );
            }
        }
    }
    println!(
        "{hits} hits; worst relative depth error {worst_depth:e}, worst normal error {worst_normal:e}"
    );
    assert!(hits > 1000);
    assert!(worst_depth <= 1e-9, "depth error {worst_depth}");
    // The stored normal is f32: its rounding (6e-8) is well inside the bound.
    assert!(worst_normal <= 1e-6, "normal error {worst_normal}");
}
