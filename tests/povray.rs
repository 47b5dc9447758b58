//! GSE's `[[blob]]` family against POV-Ray 3.7's `blob`, the renderer it copies: hit masks of
//! the same components from the same rays must agree but for silhouette pixels, where two root
//! finders may disagree on a ray that grazes the surface. Two scenes: `scenes/pov-blob.toml`
//! (seven components, one negative) at 96², and the 1HVR protein (1,560 atoms, the molecule
//! family's defaults: radius 2·r_vdW, strength 1, threshold 0.6) at 64².
//!
//! POV-Ray's renders are kept in `tests/povray/` with the sources they were made from, so the
//! test runs on a machine without POV-Ray; where `povray` is on the PATH (`.ci/run` installs it)
//! the test renders each source again and holds the kept mask to it, and the kept source to the
//! one generated from the scene. After an intended change, `GSE_BLESS=1 cargo test -p gse-tests
//! --test povray` (with POV-Ray installed) writes both anew.

use gse_core::scene::Scene;
use gse_render::SolverKind;
use gse_tests::pov::{blob_source, compare, have_povray, povray_render, read_mask, write_mask};
use gse_tests::{bundled_scenes, render, small};
use std::path::Path;

/// Compares `scene`'s hit mask at `size` pixels wide with POV-Ray's, kept as `name`.
fn matches_pov_ray(name: &str, scene: &Scene, size: u32) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("povray");
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/povray");
    std::fs::create_dir_all(&out).unwrap();
    let options = small(scene, size, SolverKind::Interval, false);
    let (w, h) = (options.width, options.height);
    let source = blob_source(scene, w, h);
    let kept_source = dir.join(format!("{name}.pov"));
    let kept_mask = dir.join(format!("{name}-{w}.png"));

    if std::env::var_os("GSE_BLESS").is_some() {
        assert!(
            have_povray(),
            "blessing needs POV-Ray: apt-get install povray"
        );
        std::fs::write(&kept_source, &source).unwrap();
        povray_render(&source, w, h, &kept_mask).unwrap();
        std::fs::remove_file(kept_mask.with_extension("pov")).unwrap();
    }
    let kept = std::fs::read_to_string(&kept_source).unwrap();
    assert!(
        kept == source,
        "{} is not the scene's source: bless it",
        kept_source.display()
    );
    let (kw, kh, theirs) = read_mask(&kept_mask).unwrap();
    assert_eq!((kw, kh), (w, h));
    if have_povray() {
        let fresh = out.join(format!("{name}.png"));
        povray_render(&source, w, h, &fresh).unwrap();
        let (_, _, again) = read_mask(&fresh).unwrap();
        assert_eq!(
            again,
            theirs,
            "POV-Ray now renders {} differently",
            kept_mask.display()
        );
    } else {
        eprintln!("povray is not installed: {name} compared with the kept POV-Ray render only");
    }

    let ours = render(scene, options).hit_mask();
    write_mask(&ours, w, h, &out.join(format!("{name}-gse.png"))).unwrap();
    let d = compare(&ours, &theirs, w, h);
    println!(
        "{name} at {w}x{h}: {} pixels differ ({} hits here, {} in POV-Ray), {} off the silhouette",
        d.differing,
        d.hits.0,
        d.hits.1,
        d.off_silhouette.len()
    );
    assert!(d.hits.0 > (w * h / 8) as usize, "the blob covers the image");
    assert!(
        d.off_silhouette.is_empty(),
        "{name}: pixels off the silhouette differ from POV-Ray: {:?}",
        d.off_silhouette
    );
}

#[test]
fn a_handful_of_components_match_pov_rays_blob() {
    let (_, scene) = bundled_scenes()
        .into_iter()
        .find(|(n, _)| n == "pov-blob")
        .expect("scenes/pov-blob.toml");
    matches_pov_ray("pov-blob", &scene, 96);
}

#[test]
fn the_1hvr_protein_matches_pov_rays_blob() {
    let pdb =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/gse-core/tests/molecules/1hvr.pdb");
    let scene = Scene::load(&pdb).unwrap_or_else(|e| panic!("{e}"));
    matches_pov_ray("1hvr", &scene, 64);
}
