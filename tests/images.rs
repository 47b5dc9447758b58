//! Each bundled scene rendered small and compared with its reference image in
//! `tests/reference/`, per pixel with a tolerance. A failing comparison writes the render and a
//! diff image (differences amplified ×8) under `target/image-diffs/`.
//!
//! After an intended change of the look, regenerate the references with
//! `GSE_BLESS=1 cargo test -p gse-tests --test images` and look at them before committing.

use gse_core::AnyField;
use gse_core::molecule::Element;
use gse_core::scene::Scene;
use gse_render::output::write_rgb8_png;
use gse_render::{RenderOptions, SolverKind};
use gse_tests::{bundled_scenes, render, small};
use std::path::Path;

/// A channel may differ by this much (of 255) …
const TOLERANCE: u8 = 8;
/// … and at most this fraction of pixels may exceed it (silhouette pixels whose hit flips under a
/// different libm or FMA contraction).
const MAX_BAD_FRACTION: f64 = 0.002;

/// Renders `scene` with `options` and compares it with `reference/{name}.png` (or, blessing,
/// writes it): an error message when too many pixels differ.
fn matches_reference(name: &str, scene: &Scene, options: RenderOptions) -> Result<(), String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference");
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/image-diffs");
    let image = render(scene, options);
    let rgb = image.to_srgb8();
    let path = dir.join(format!("{name}.png"));
    if std::env::var_os("GSE_BLESS").is_some() {
        write_rgb8_png(&rgb, options.width, options.height, &path).unwrap();
        return Ok(());
    }
    let reference = image::open(&path)
        .map_err(|e| {
            format!(
                "{}: {e} (run with GSE_BLESS=1 to create it)",
                path.display()
            )
        })?
        .to_rgb8();
    if reference.dimensions() != (options.width, options.height) {
        return Err(format!(
            "{name}: reference is {:?}, render is {}x{}",
            reference.dimensions(),
            options.width,
            options.height
        ));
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
        let (w, h) = (options.width, options.height);
        write_rgb8_png(&rgb, w, h, &out.join(format!("{name}.png"))).unwrap();
        write_rgb8_png(&amplified, w, h, &out.join(format!("{name}-diff.png"))).unwrap();
        return Err(format!(
            "{name}: {bad} pixels differ by more than {TOLERANCE}; see {}",
            out.display()
        ));
    }
    Ok(())
}

#[test]
fn renders_match_their_reference_images() {
    let failures: Vec<String> = bundled_scenes()
        .iter()
        .filter_map(|(name, scene)| {
            let options = small(scene, 96, SolverKind::Interval, true);
            matches_reference(name, scene, options).err()
        })
        .collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A small molecule coloured by element (the fixture `mixed.pdb`'s eight heavy atoms as
/// POV-Ray's blob): carbon grey, nitrogen blue, oxygen red, blended where atoms fuse.
#[test]
fn a_molecule_coloured_by_element_matches_its_reference_image() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/gse-core/tests/molecules");
    let text = "[camera]\nposition = [3.4, 3.0, 9.5]\nlook_at = [3.4, 0.6, 0.0]\n\
                [[blob]]\npdb = \"mixed.pdb\"\n";
    let scene = Scene::parse(text, &dir.join("coloured.toml")).unwrap_or_else(|e| panic!("{e}"));
    let options = RenderOptions {
        width: 96,
        height: 64,
        ..small(&scene, 96, SolverKind::Interval, true)
    };
    matches_reference("molecule-elements", &scene, options).unwrap();
}

/// The blend: at an atom's centre its own colour dominates, and between two fused atoms of
/// different elements the colour lies between theirs.
#[test]
fn element_colours_blend_by_the_field() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/gse-core/tests/molecules");
    let text = "[camera]\nposition = [0.0, 0.0, 14.0]\nlook_at = [0.0, 0.0, 0.0]\n\
                [[blob]]\npdb = \"small.cif\"\n";
    let scene = Scene::parse(text, &dir.join("coloured.toml")).unwrap_or_else(|e| panic!("{e}"));
    let world = gse_render::world::World::new(&scene);
    let object = &world.objects()[0];
    let AnyField::Blob(b) = &object.field else {
        panic!("a blob")
    };
    // small.cif: N at the origin, then CA 1.45 Å along x.
    let (n, ca) = (b.atoms()[0].centre_pos(), b.atoms()[1].centre_pos());
    let blue = object.albedo(n - glam::DVec3::X * 2.0);
    assert!(
        blue.z > blue.x && blue.z > blue.y,
        "beyond N, nitrogen blue: {blue:?}"
    );
    let mid = object.albedo((n + ca) * 0.5);
    let (nc, cc) = (
        Element::from_symbol("N").unwrap(),
        Element::from_symbol("C").unwrap(),
    );
    for k in 0..3 {
        let (a, c) = (nc.cpk_colour()[k], cc.cpk_colour()[k]);
        assert!(
            mid[k] >= a.min(c) - 1e-12 && mid[k] <= a.max(c) + 1e-12,
            "{mid:?}"
        );
    }
    // colour = "material" keeps the material's.
    let plain = Scene::parse(
        &text.replace(
            "pdb = \"small.cif\"",
            "pdb = \"small.cif\"\ncolour = \"material\"",
        ),
        &dir.join("plain.toml"),
    )
    .unwrap();
    let world = gse_render::world::World::new(&plain);
    let o = &world.objects()[0];
    assert_eq!(o.albedo(n), glam::DVec3::from_array(o.material.colour()));
}
