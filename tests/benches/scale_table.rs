//! How a compact-support object's cost grows with its size: n = 64 … 1M atoms of POV-Ray's blob
//! (radius 3.4, strength 1, threshold 0.6 — 1HVR's carbon) at one density (0.05 atoms per unit
//! volume, about a protein's) in a box that grows with n, seen obliquely by a camera that
//! frames the box, one light with shadows. Per n: the CPU seconds of the render (every thread),
//! the part of it that built the renderer (bounds and hierarchies), enclosures and terms summed per primary ray (shadow rays' included), and the memory the
//! object takes (resident set before the atoms are made and after the renderer is built).
//!
//! A GSE model's terms never vanish — its far field grows with n — so its table keeps n fixed
//! and grows the extent instead: `random1000`'s recipe (1,000 points, `inverse-power` k = 2,
//! d = 0.12, weights in [−0.3, 1]) in a box of side 3·s, s = 1, 2, 4, 8, framed the same way.
//!
//!     cargo bench -p gse-tests --bench scale_table                 # 256², up to 1M atoms
//!     GSE_BENCH_SIZE=512 GSE_BENCH_MAX=100000 cargo bench -p gse-tests --bench scale_table
//!     GSE_BENCH_GSE=0 cargo bench -p gse-tests --bench scale_table   # the blob table alone

use glam::DVec3;
use gse_core::rng::SplitMix64;
use gse_core::scene::{Camera, Scene};
use gse_core::{AnyField, BlobAtom, PovBlob};
use gse_render::{Framebuffer, RenderStats, Renderer};
use gse_tests::bench::{cpu_seconds, env_or, square};
use std::path::Path;
use std::sync::atomic::AtomicBool;

const DENSITY: f64 = 0.05;
const RADIUS: f64 = 3.4;

/// The resident set, bytes.
fn resident() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<f64>().ok())
        .map_or(0.0, |kb| kb * 1024.0)
}

/// `scene`'s camera moved to frame the ball of radius `reach` around `centre`, obliquely.
fn frame(scene: &mut Scene, centre: DVec3, reach: f64) {
    let distance = 1.1 * reach / (0.5 * Camera::DEFAULT_FOV.to_radians()).sin();
    let eye = centre + DVec3::new(0.3, 0.4, 1.0).normalize() * distance;
    scene.camera = Camera::new(eye, centre, DVec3::Y, Camera::DEFAULT_FOV).expect("a camera");
}

/// A scene of `n` random blob atoms in a box of `n / DENSITY` volume, framed obliquely.
fn scene(template: &Scene, n: usize) -> Scene {
    let side = (n as f64 / DENSITY).cbrt();
    let mut rng = SplitMix64::new(n as u64);
    let atoms: Vec<BlobAtom> = (0..n)
        .map(|_| {
            let c = DVec3::new(
                rng.range(0.0, side),
                rng.range(0.0, side),
                rng.range(0.0, side),
            );
            BlobAtom::new(c, RADIUS, 1.0).expect("a valid atom")
        })
        .collect();
    let mut scene = template.clone();
    scene.objects[0].field = AnyField::Blob(PovBlob::new(atoms, 0.6).expect("a valid blob"));
    let reach = 0.5 * (side + 2.0 * RADIUS) * 3f64.sqrt();
    frame(&mut scene, DVec3::splat(0.5 * side), reach);
    scene
}

/// `random1000`'s recipe in a box of side 3·`s` around the origin, framed like the blobs.
fn gse_scene(s: f64) -> Scene {
    let h = 1.5 * s;
    let mut scene = Scene::parse(
        &format!(
            "[camera]\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]\n\
             [[gse]]\nsize = 0.12\nshape = \"inverse-power\"\nk = 2.0\n\
             random = {{ count = 1000, seed = 1000, min = [-{h}, -{h}, -{h}], max = [{h}, {h}, {h}], weights = [-0.3, 1.0] }}\n\
             [[light]]\ntype = \"directional\"\ndirection = [-0.4, 0.6, 0.7]\n"
        ),
        Path::new("scale-gse.toml"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    frame(&mut scene, DVec3::ZERO, h * 3f64.sqrt() + 0.12);
    scene
}

/// Renders `scene`: its CPU seconds (every thread), the part that built the renderer, the
/// resident set it added, and the image and counters.
fn timed(scene: &Scene, size: u32) -> (f64, f64, f64, Framebuffer, RenderStats) {
    let before = resident();
    let options = square(size, true);
    let start = cpu_seconds().0;
    let renderer = Renderer::new(scene, options);
    let memory = resident() - before;
    let setup = cpu_seconds().0 - start;
    let (fb, stats) = renderer
        .render(&|_, _| {}, &AtomicBool::new(false))
        .expect("not cancelled");
    (cpu_seconds().0 - start, setup, memory, fb, stats)
}

fn main() {
    let size = env_or::<usize>("GSE_BENCH_SIZE", 256) as u32;
    let most = env_or::<usize>("GSE_BENCH_MAX", 1_000_000);
    let template = Scene::parse(
        "[camera]\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]\n\
         [[blob]]\nthreshold = 0.6\natoms = [ { centre = [0.0, 0.0, 0.0], radius = 3.4, strength = 1.0 } ]\n\
         [[light]]\ntype = \"directional\"\ndirection = [-0.4, 0.6, 0.7]\n",
        Path::new("scale.toml"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/scale-table");
    std::fs::create_dir_all(&out).expect("output folder");
    println!(
        "POV-Ray blob atoms at density {DENSITY}, radius {RADIUS}, {size}x{size}, shadows, all threads"
    );
    println!(
        "{:>9} {:>8} {:>8} {:>9} {:>10} {:>9} {:>12}",
        "atoms", "CPU s", "setup s", "enc/ray", "terms/ray", "hits", "bytes/atom"
    );
    for n in [64, 1_000, 10_000, 100_000, 1_000_000] {
        if n > most {
            break;
        }
        let before = resident();
        let scene = scene(&template, n);
        let made = resident() - before;
        let (cpu, setup, memory, fb, stats) = timed(&scene, size);
        let memory = (made + memory) / n as f64;
        gse_render::output::write_png(&fb, &out.join(format!("blob-{n}.png"))).expect("PNG");
        println!(
            "{n:>9} {cpu:>8.2} {setup:>8.2} {:>9.2} {:>10.1} {:>9} {memory:>12.0}",
            stats.enclosures_per_primary_ray(),
            stats.term_visits_per_primary_ray(),
            stats.counters.hits
        );
    }
    if env_or::<u32>("GSE_BENCH_GSE", 1) != 0 {
        println!(
            "\nGSE, random1000's recipe (1,000 points) in a box of side 3·s, {size}x{size}, shadows"
        );
        println!(
            "{:>5} {:>8} {:>8} {:>9} {:>10} {:>9}",
            "s", "CPU s", "setup s", "enc/ray", "terms/ray", "hits"
        );
        for s in [1.0, 2.0, 4.0, 8.0] {
            let (cpu, setup, _, fb, stats) = timed(&gse_scene(s), size);
            gse_render::output::write_png(&fb, &out.join(format!("gse-{s}.png"))).expect("PNG");
            println!(
                "{s:>5} {cpu:>8.2} {setup:>8.2} {:>9.2} {:>10.1} {:>9}",
                stats.enclosures_per_primary_ray(),
                stats.term_visits_per_primary_ray(),
                stats.counters.hits
            );
        }
    }
    println!("images in {}", out.display());
}
