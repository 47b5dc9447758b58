//! Each bundled scene rendered small and compared with its reference image in
//! `tests/reference/`, per pixel with a tolerance. A failing comparison writes the render and a
//! diff image (differences amplified ×8) under `target/image-diffs/`.
//!
//! After an intended change of the look, regenerate the references with
//! `GSE_BLESS=1 cargo test -p gse-tests --test images` and look at them before committing.

use gse_render::SolverKind;
use gse_render::output::write_rgb8_png;
use gse_tests::{bundled_scenes, render, small};
use std::path::Path;

/// A channel may differ by this much (of 255) …
const TOLERANCE: u8 = 8;
/// … and at most this fraction of pixels may exceed it (silhouette pixels whose hit flips under a
/// different libm or FMA contraction).
const MAX_BAD_FRACTION: f64 = 0.002;

#[test]
fn renders_match_their_reference_images() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference");
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/image-diffs");
    let bless = std::env::var_os("GSE_BLESS").is_some();
    let mut failures = Vec::new();
    for (name, scene) in bundled_scenes() {
        let options = small(&scene, 96, SolverKind::Interval, true);
        let image = render(&scene, options);
        let rgb = image.to_srgb8();
        let path = dir.join(format!("{name}.png"));
        if bless {
            write_rgb8_png(&rgb, options.width, options.height, &path).unwrap();
            continue;
        }
        let reference = match image::open(&path) {
            Ok(r) => r.to_rgb8(),
            Err(e) => {
                failures.push(format!(
                    "{}: {e} (run with GSE_BLESS=1 to create it)",
                    path.display()
                ));
                continue;
            }
        };
        if reference.dimensions() != (options.width, options.height) {
            failures.push(format!(
                "{name}: reference is {:?}, render is {}x{}",
                reference.dimensions(),
                options.width,
                options.height
            ));
            continue;
        }
        let diff: Vec<u8> = rgb
            .iter()
            .zip(reference.as_raw())
            .map(|(a, b)| a.abs_diff(*b))
            .collect();
        let bad = diff
            .chunks(3)
            .filter(|px| px.iter().any(|d| *d > TOLERANCE))
            .count();
        let fraction = bad as f64 / (options.width * options.height) as f64;
        println!(
            "{name:<16} {bad:>4} pixels beyond tolerance ({:.3} %)",
            fraction * 100.0
        );
        if fraction > MAX_BAD_FRACTION {
            std::fs::create_dir_all(&out).unwrap();
            let amplified: Vec<u8> = diff.iter().map(|d| d.saturating_mul(8)).collect();
            write_rgb8_png(
                &rgb,
                options.width,
                options.height,
                &out.join(format!("{name}.png")),
            )
            .unwrap();
            write_rgb8_png(
                &amplified,
                options.width,
                options.height,
                &out.join(format!("{name}-diff.png")),
            )
            .unwrap();
            failures.push(format!(
                "{name}: {bad} pixels differ by more than {TOLERANCE}; see {}",
                out.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
