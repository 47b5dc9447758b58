//! GSE against POV-Ray on a real molecule, side by side in one run: the 1HVR protease's 1,560
//! heavy atoms as POV-Ray's `blob` (radius 2·r_vdW, strength 1, threshold 0.6), the camera and
//! light `gse render 1hvr.pdb` chooses, shadows on, no anti-aliasing. POV-Ray gets the same
//! scene as source (`tests/pov.rs`, `Look::Shaded`) and renders it as a child process; GSE
//! renders in this process. Both are timed in CPU seconds (every thread, from
//! `/proc/self/stat`), each the fastest of the rounds, interleaved so that a busy machine slows
//! both alike. The Blinn version of the molecule (r_vdW, blobbiness −2.3, threshold 1) is timed
//! too, once (its cut-off balls are wider than the blob's, so a primary ray's enclosures sum
//! about 170 terms against the blob's 15); POV-Ray has no Blinn field.
//!
//!     cargo bench -p gse-tests --bench povray_speed            # 512², 5 rounds
//!     GSE_BENCH_SIZE=256 GSE_BENCH_ROUNDS=5 cargo bench -p gse-tests --bench povray_speed
//!     GSE_BENCH_BLINN=0 cargo bench -p gse-tests --bench povray_speed   # without Blinn
//!
//! The images are written to `target/povray-speed/` to be looked at.

use gse_core::scene::Scene;
use gse_render::Renderer;
use gse_tests::bench::{cpu_seconds, env_or, square};
use gse_tests::pov::{Look, have_povray, pov_source, povray_render};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// Renders `scene` at `size`² with shadows; the CPU seconds it took.
fn gse(scene: &Scene, size: u32, out: &Path) -> f64 {
    let options = square(size, true);
    let before = cpu_seconds().0;
    let (fb, _) = Renderer::new(scene, options)
        .render(&|_, _| {}, &AtomicBool::new(false))
        .expect("not cancelled");
    let cpu = cpu_seconds().0 - before;
    gse_render::output::write_png(&fb, out).expect("PNG written");
    cpu
}

fn main() {
    // `cargo bench` passes `--bench`; nothing else is taken.
    let size = env_or::<u32>("GSE_BENCH_SIZE", 512);
    let rounds = env_or::<u32>("GSE_BENCH_ROUNDS", 5).max(1);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let molecules = root.join("../crates/gse-core/tests/molecules");
    let out = root.join("../target/povray-speed");
    std::fs::create_dir_all(&out).expect("output folder");
    let blob = Scene::load(&molecules.join("1hvr.pdb")).unwrap_or_else(|e| panic!("{e}"));
    // The Blinn version: the same file, camera and light, the family's defaults.
    let mut blinn = Scene::parse(
        "[[blinn]]\npdb = \"1hvr.pdb\"\n",
        &molecules.join("bench.toml"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    blinn.camera = blob.camera;
    blinn.lights = blob.lights.clone();
    let source = pov_source(&blob, size, size, Look::Shaded);
    let pov = have_povray();
    if !pov {
        eprintln!("povray is not installed (apt-get install povray): GSE is timed alone");
    }
    let (mut t_pov, mut t_blob, mut t_blinn) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    for round in 1..=rounds {
        if pov {
            let before = cpu_seconds().1;
            povray_render(&source, size, size, &out.join("1hvr-povray.png"))
                .unwrap_or_else(|e| panic!("{e}"));
            t_pov = t_pov.min(cpu_seconds().1 - before);
        }
        t_blob = t_blob.min(gse(&blob, size, &out.join("1hvr-gse-blob.png")));
        eprintln!("round {round}/{rounds} done");
    }
    // Once: it is the slower of the two, and not what POV-Ray is measured against.
    if env_or::<u32>("GSE_BENCH_BLINN", 1) != 0 {
        t_blinn = t_blinn.min(gse(&blinn, size, &out.join("1hvr-gse-blinn.png")));
    }
    println!("1HVR, 1,560 atoms, {size}x{size}, shadows (CPU s, fastest of {rounds}; Blinn once):");
    if pov {
        println!("  POV-Ray blob   {t_pov:.2}");
    }
    println!("  GSE blob       {t_blob:.2}");
    if t_blinn.is_finite() {
        println!("  GSE Blinn      {t_blinn:.2}");
    }
    if pov {
        println!("  GSE blob / POV-Ray blob = {:.2}", t_blob / t_pov);
    }
    println!("images in {}", out.display());
}
