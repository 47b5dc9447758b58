//! GSE's `[[blob]]` family against POV-Ray 3.7's `blob`, the renderer it copies: the hit mask of
//! `scenes/pov-blob.toml` (seven components, one negative) must match POV-Ray's render of the
//! same components from the same rays, but for silhouette pixels, where two root finders may
//! disagree on a ray that grazes the surface.
//!
//! POV-Ray's render is kept in `tests/povray/` with the source it was made from, so the test
//! runs on a machine without POV-Ray; where `povray` is on the PATH (`.ci/run` installs it) the
//! test renders the source again and holds the kept mask to it, and the kept source to the one
//! generated from the scene. After an intended change, `GSE_BLESS=1 cargo test -p gse-tests
//! --test povray` (with POV-Ray installed) writes both anew.

use gse_render::SolverKind;
use gse_tests::pov::{blob_source, compare, have_povray, povray_render, read_mask, write_mask};
use gse_tests::{bundled_scenes, render, small};
use std::path::Path;

/// The masks' width (the scene is square).
const SIZE: u32 = 96;

#[test]
fn the_blob_family_matches_pov_rays_blob_but_for_silhouette_pixels() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("povray");
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/povray");
    std::fs::create_dir_all(&out).unwrap();
    let (_, scene) = bundled_scenes()
        .into_iter()
        .find(|(n, _)| n == "pov-blob")
        .expect("scenes/pov-blob.toml");
    let options = small(&scene, SIZE, SolverKind::Interval, false);
    let (w, h) = (options.width, options.height);
    let source = blob_source(&scene, w, h);
    let (kept_source, kept_mask) = (dir.join("pov-blob.pov"), dir.join("pov-blob-96.png"));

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
    assert_eq!(
        kept,
        source,
        "{} is not the scene's source: bless it",
        kept_source.display()
    );
    let (kw, kh, theirs) = read_mask(&kept_mask).unwrap();
    assert_eq!((kw, kh), (w, h));
    if have_povray() {
        let fresh = out.join("pov-blob.png");
        povray_render(&source, w, h, &fresh).unwrap();
        let (_, _, again) = read_mask(&fresh).unwrap();
        assert_eq!(
            again,
            theirs,
            "POV-Ray now renders {} differently",
            kept_mask.display()
        );
    } else {
        eprintln!("povray is not installed: compared with the kept POV-Ray render only");
    }

    let ours = render(&scene, options).hit_mask();
    write_mask(&ours, w, h, &out.join("gse-blob.png")).unwrap();
    let d = compare(&ours, &theirs, w, h);
    println!(
        "pov-blob at {w}x{h}: {} pixels differ ({} hits here, {} in POV-Ray), {} off the silhouette",
        d.differing,
        d.hits.0,
        d.hits.1,
        d.off_silhouette.len()
    );
    assert!(d.hits.0 > (w * h / 8) as usize, "the blob covers the image");
    assert!(
        d.off_silhouette.is_empty(),
        "pixels off the silhouette differ from POV-Ray: {:?}",
        d.off_silhouette
    );
}
