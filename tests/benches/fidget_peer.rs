//! GSE beside Fidget, the fastest peer (Matt Keeter's implicit-surface library, whose JIT
//! evaluates an expression tree over tiles in interval arithmetic and simplifies it per tile),
//! on `grid64`'s field: 64 gravity points on a 4 × 4 × 4 grid in [−1, 1]³, weight 1, d = 0.35,
//! `inverse-power` k = 2. Its surface is the zero set of Σ_i (d_i − d) / d_i² (SPEC §1: F with
//! d_max^k factored out; negative inside, as Fidget reads it), which Fidget gets as a tree.
//!
//! One orthographic view for both: grid64's camera direction, a square of side 2·2.1 around the
//! origin (every blob inside), 512² (`GSE_BENCH_SIZE`), no shadows. Fidget renders a voxel
//! image of 512 depth steps (depth and normal a pixel; no sub-voxel roots, no outward
//! rounding), shaded here by the normal's Lambert term; `gse render` finds each pixel's first
//! root to 10⁻¹⁰ of the feature size with certified sign changes and shades it. CPU time of
//! every thread (both use all cores) a render, from `GSE_BENCH_REPEAT` (10) renders timed
//! together (/proc counts in 10 ms ticks), fastest of `GSE_BENCH_ROUNDS` (5) rounds each,
//! alternating; the pixels each covers, and how many differ, are printed. Images land in
//! `target/fidget-peer/`.
//!
//!     cargo bench -p gse-tests --bench fidget_peer --features fidget-peer

use fidget::context::Tree;
use fidget::jit::JitShape;
use fidget::raster::VoxelRenderConfig;
use fidget::render::VoxelSize;
use glam::DVec3;
use gse_core::scene::{Camera, Scene};
use gse_render::Renderer;
use gse_tests::bench::{cpu_seconds, env_or, square};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// Half the side of the square both renderers see, in model units.
const HALF: f64 = 2.1;

/// The field as a Fidget tree: Σ_i (d_i − d) / d_i² over the scene's gravity points.
fn tree(points: &[DVec3], d: f64) -> Tree {
    let (x, y, z) = (Tree::x(), Tree::y(), Tree::z());
    let terms = points.iter().map(|p| {
        let r2 =
            (x.clone() - p.x).square() + (y.clone() - p.y).square() + (z.clone() - p.z).square();
        (r2.sqrt() - d) / r2
    });
    // A balanced sum keeps the tree shallow.
    fn sum(mut v: Vec<Tree>) -> Tree {
        while v.len() > 1 {
            v = v
                .chunks(2)
                .map(|c| {
                    if c.len() == 2 {
                        c[0].clone() + c[1].clone()
                    } else {
                        c[0].clone()
                    }
                })
                .collect();
        }
        v.pop().expect("at least one point")
    }
    sum(terms.collect())
}

/// The view's axes: right, up and towards the eye, from grid64's camera.
fn axes(camera: &Camera) -> (DVec3, DVec3, DVec3) {
    let w = (camera.position() - camera.look_at()).normalize();
    let u = camera.up().cross(w).normalize();
    (u, w.cross(u), w)
}

fn main() {
    let size = env_or::<u32>("GSE_BENCH_SIZE", 512);
    let rounds = env_or::<u32>("GSE_BENCH_ROUNDS", 5).max(1);
    // Renders per timing: /proc counts CPU time in 10 ms ticks, an eighth of one render here.
    let repeat = env_or::<u32>("GSE_BENCH_REPEAT", 10).max(1);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = root.join("../target/fidget-peer");
    std::fs::create_dir_all(&out).expect("output folder");
    let mut scene =
        Scene::load(&root.join("../scenes/grid64.toml")).unwrap_or_else(|e| panic!("{e}"));
    let gse_core::AnyField::Gse(model) = &scene.objects[0].field else {
        panic!("grid64 is a GSE model")
    };
    let points: Vec<DVec3> = model.points().iter().map(|p| p.position()).collect();
    let d = model.size();
    let (u, v, w) = axes(&scene.camera);
    scene.camera = Camera::orthographic(w * 10.0, DVec3::ZERO, v, 2.0 * HALF).expect("a camera");

    // Fidget's screen is [−1, 1]³ (y up, z towards the eye); the model is HALF times that,
    // turned to the view's axes.
    let m = |a: DVec3| {
        [
            a.x as f32 * HALF as f32,
            a.y as f32 * HALF as f32,
            a.z as f32 * HALF as f32,
        ]
    };
    let (mu, mv, mw) = (m(u), m(v), m(w));
    let world_to_model = nalgebra::Matrix4::new(
        mu[0], mv[0], mw[0], 0.0, //
        mu[1], mv[1], mw[1], 0.0, //
        mu[2], mv[2], mw[2], 0.0, //
        0.0, 0.0, 0.0, 1.0,
    );
    let shape = JitShape::from(tree(&points, d));
    let config = VoxelRenderConfig {
        image_size: VoxelSize::from(size),
        world_to_model,
        ..Default::default()
    };

    let options = square(size, false);
    let (mut t_gse, mut t_fidget) = (f64::INFINITY, f64::INFINITY);
    let (mut gse_image, mut fidget_image) = (None, None);
    for _ in 0..rounds {
        let start = cpu_seconds().0;
        for _ in 0..repeat {
            let (fb, _) = Renderer::new(&scene, options)
                .render(&|_, _| {}, &AtomicBool::new(false))
                .expect("not cancelled");
            gse_image = Some(fb);
        }
        t_gse = t_gse.min((cpu_seconds().0 - start) / f64::from(repeat));

        let start = cpu_seconds().0;
        let (mut geometry, mut shaded) = (None, Vec::new());
        for _ in 0..repeat {
            let g = config.run(shape.clone()).expect("not cancelled");
            // Shading: the normal's Lambert term towards a light over the viewer's shoulder.
            let light = nalgebra::Vector3::new(-0.4f32, 0.6, 0.7).normalize();
            shaded = g
                .iter()
                .map(|p| {
                    if p.depth == 0.0 {
                        return 0;
                    }
                    let n = nalgebra::Vector3::from(p.normal);
                    let len = n.norm();
                    if len > 0.0 {
                        (255.0 * (n.dot(&light) / len).max(0.0)) as u8
                    } else {
                        0
                    }
                })
                .collect();
            geometry = Some(g);
        }
        t_fidget = t_fidget.min((cpu_seconds().0 - start) / f64::from(repeat));
        let geometry = geometry.expect("one render");
        fidget_image = Some((
            geometry
                .iter()
                .map(|p| p.depth > 0.0)
                .collect::<Vec<bool>>(),
            shaded,
        ));
    }
    let fb = gse_image.expect("one round");
    let (fidget_hits, shaded) = fidget_image.expect("one round");
    gse_render::output::write_png(&fb, &out.join("grid64-gse.png")).expect("PNG");
    image::GrayImage::from_raw(size, size, shaded)
        .expect("a whole image")
        .save(out.join("grid64-fidget.png"))
        .expect("PNG");
    let gse_hits: Vec<bool> = (0..size)
        .flat_map(|y| (0..size).map(move |x| (x, y)))
        .map(|(x, y)| fb.get(x, y).is_hit())
        .collect();
    let count = |m: &[bool]| m.iter().filter(|h| **h).count();
    let differ = gse_hits
        .iter()
        .zip(&fidget_hits)
        .filter(|(a, b)| a != b)
        .count();
    println!(
        "grid64, orthographic, {size}x{size}, no shadows (CPU s a render, fastest of {rounds} rounds of {repeat}):"
    );
    println!("  GSE     {t_gse:.3}   {} pixels covered", count(&gse_hits));
    println!(
        "  Fidget  {t_fidget:.3}   {} pixels covered ({size} depth steps)",
        count(&fidget_hits)
    );
    println!(
        "  GSE / Fidget = {:.2}; {differ} pixels differ",
        t_gse / t_fidget
    );
    println!("images in {}", out.display());
}
