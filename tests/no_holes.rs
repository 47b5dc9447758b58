//! No holes: for every bundled scene at a small size, the interval solver's hit mask equals the
//! certified reference's (dense interval subdivision to a much finer tolerance, no monotonicity
//! shortcut). The same comparison is reported for Blinn's isolation and fixed-step marching,
//! which are expected to get some pixels wrong.
//!
//! The reference shares the enclosures with the solver, so it cannot catch their faults; the
//! second test judges every bundled scene the independent truth covers (no bumps) against it:
//! 128-bit interval bisection along each pixel's exact ray (see `truth.rs`).

use gse_render::SolverKind;
use gse_tests::judge::{independent_regions, judge};
use gse_tests::{bundled_scenes, render, small};

/// The most gravity points or atoms of any object in `scene`.
fn most_points(scene: &gse_core::scene::Scene) -> usize {
    scene
        .objects
        .iter()
        .map(|o| o.field.len())
        .max()
        .unwrap_or(1)
}

fn mismatches(a: &[bool], b: &[bool]) -> usize {
    a.iter().zip(b).filter(|(x, y)| x != y).count()
}

#[test]
fn the_interval_solver_matches_the_certified_reference_on_every_scene() {
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for (name, scene) in bundled_scenes() {
        // The reference evaluates F's generic formula over the whole extent: for random1000's
        // thousand points that is about 3 ms an enclosure, so it is compared at 24 px.
        let points = most_points(&scene);
        let width = if points > 100 { 24 } else { 96 };
        let start = std::time::Instant::now();
        let reference =
            render(&scene, small(&scene, width, SolverKind::Reference, false)).hit_mask();
        let interval = render(&scene, small(&scene, width, SolverKind::Interval, false)).hit_mask();
        let blinn = render(&scene, small(&scene, width, SolverKind::Blinn, false)).hit_mask();
        let march = render(
            &scene,
            small(
                &scene,
                width,
                SolverKind::March {
                    step: SolverKind::DEFAULT_MARCH_STEP,
                },
                false,
            ),
        )
        .hit_mask();
        let hits = reference.iter().filter(|h| **h).count();
        let (i, b, m) = (
            mismatches(&interval, &reference),
            mismatches(&blinn, &reference),
            mismatches(&march, &reference),
        );
        report.push(format!(
            "{name:<16} {:>6} px {hits:>6} hits   interval {i:>4}   blinn {b:>5}   march {m:>5}   ({:.1} s)",
            reference.len(),
            start.elapsed().as_secs_f64()
        ));
        if i != 0 {
            failures.push(format!("{name}: {i} pixels differ from the reference"));
        }
    }
    println!(
        "wrong pixels against the certified reference (96 px wide, random1000 24 px; no shadows)"
    );
    for line in &report {
        println!("{line}");
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn the_interval_solver_has_no_holes_or_false_hits_against_the_independent_truth() {
    let mut failures = Vec::new();
    let mut judged = 0;
    println!("against the 128-bit truth (no shadows)");
    for (name, scene) in bundled_scenes() {
        let Some(regions) = independent_regions(&scene) else {
            println!("{name:<16} has bumps: not covered by the truth");
            continue;
        };
        let points = most_points(&scene);
        if points > 100 {
            println!("{name:<16} {points} points: too many for the truth in CI");
            continue;
        }
        // The truth costs about points × pixels (and more for the loose ball of a model with
        // negative weights); keep each scene to a few seconds.
        let negative = matches!(&scene.objects[0].field,
            gse_core::AnyField::Gse(m) if m.points().iter().any(|p| p.weight() < 0.0));
        let width = if points > 8 {
            16
        } else if negative {
            24
        } else {
            40
        };
        let options = small(&scene, width, SolverKind::Interval, false);
        let start = std::time::Instant::now();
        let v = judge(&scene, options.width, options.height, &regions);
        println!("{name:<16} {v:?} ({:.1} s)", start.elapsed().as_secs_f64());
        judged += 1;
        if !v.clean() {
            failures.push(format!("{name}: {v:?}"));
        }
    }
    assert!(judged >= 7, "the truth judged {judged} scenes");
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The same comparison at 256 px for three scenes that exercise the engine's three kinds of
/// terms and the cases the truth cannot judge: bumps (fig5-bumps, two-argument terms), a
/// negative weight (default), and Blinn's complement (blinn-molecule).
#[test]
fn at_256_px_the_interval_solver_matches_the_reference() {
    let mut failures = Vec::new();
    for (name, scene) in bundled_scenes() {
        if !matches!(name.as_str(), "fig5-bumps" | "default" | "blinn-molecule") {
            continue;
        }
        let start = std::time::Instant::now();
        let reference = render(&scene, small(&scene, 256, SolverKind::Reference, false)).hit_mask();
        let interval = render(&scene, small(&scene, 256, SolverKind::Interval, false)).hit_mask();
        let wrong = mismatches(&interval, &reference);
        let hits = reference.iter().filter(|h| **h).count();
        println!(
            "{name:<16} {:>6} px {hits:>6} hits   interval {wrong:>4} wrong ({:.1} s)",
            reference.len(),
            start.elapsed().as_secs_f64()
        );
        if wrong != 0 {
            failures.push(format!("{name}: {wrong} pixels differ from the reference"));
        }
    }
    assert_eq!(failures.len(), 0, "{failures:#?}");
}

/// The shell bounds of a model with a negative weight (`gse_core`'s `shells.rs`) at least halve
/// the ray length searched per primary ray on the default scene, against the far-field ball
/// that bounded it before; the comparisons above (and at 256 px) judge them against the
/// reference, which searches the whole far-field ball.
#[test]
fn shell_bounds_halve_the_searched_length_on_the_default_scene() {
    use gse_core::{AnyField, Bounds, Field};
    let (_, scene) = bundled_scenes()
        .into_iter()
        .find(|(n, _)| n == "default")
        .expect("default.toml");
    let AnyField::Gse(m) = &scene.objects[0].field else {
        panic!("default is a GSE model")
    };
    let shells = m.bounds().expect("bounded");
    let far = Bounds::new(vec![gse_core::far_field_ball(m).expect("a far-field ball")]);
    let camera = gse_render::camera::Camera::new(&scene.camera, 128, 128);
    let whole = gse_interval::Interval::new(0.0, f64::INFINITY).unwrap();
    let (mut before, mut after, mut out) = (0.0, 0.0, Vec::new());
    for j in 0..128 {
        for i in 0..128 {
            let ray = camera.pixel_ray(i, j);
            let len = |b: &Bounds, out: &mut Vec<gse_interval::Interval>| {
                b.clip_into(&ray, whole, out);
                out.iter().map(|s| s.width()).sum::<f64>() * ray.dir.length()
            };
            before += len(&far, &mut out);
            after += len(&shells, &mut out);
        }
    }
    let n = 128.0 * 128.0;
    println!(
        "mean searched length per primary ray on default: far-field ball {:.3}, shell bounds {:.3} ({:.0} %)",
        before / n,
        after / n,
        100.0 * after / before
    );
    assert!(after <= 0.5 * before, "{after} vs {before}");
}

/// The bundled scenes' two-argument models have at most four points, so none takes the engine's
/// eight-lane path (models of more than four points, `gse_core`'s `simd.rs`): `grid64`'s 64
/// points as `exponential` (A = −30, so that each point's blob stands out of its neighbours'
/// sum), plain and with a ripple, against the certified reference, and the plain one against
/// the independent truth.
#[test]
fn two_argument_models_of_many_points_match_the_reference() {
    use gse_core::{AnyField, BumpFn, GseModel, Ripple, ShapeFamily, ShapeFn};
    let (_, grid) = bundled_scenes()
        .into_iter()
        .find(|(name, _)| name == "grid64")
        .expect("grid64.toml");
    let AnyField::Gse(m) = &grid.objects[0].field else {
        panic!("grid64 is a GSE model");
    };
    let ripple = BumpFn::Ripple(Ripple::new(0.0005, 0.3, 0.0).unwrap());
    let mut failures = Vec::new();
    // The ripple, unweighted by f, puts islands all through the extent: every ray hits, and
    // the reference subdivides each densely, so that case is compared at fewer pixels.
    for (label, bump, width) in [
        ("exponential", BumpFn::None, 32),
        ("exponential ripple", ripple, 20),
    ] {
        let mut scene = grid.clone();
        let shape = ShapeFn::new(ShapeFamily::Exponential, -30.0).unwrap();
        let model = GseModel::new(m.points().to_vec(), m.size(), shape, bump).unwrap();
        scene.objects[0].field = AnyField::Gse(model);
        let start = std::time::Instant::now();
        let reference =
            render(&scene, small(&scene, width, SolverKind::Reference, false)).hit_mask();
        let interval = render(&scene, small(&scene, width, SolverKind::Interval, false)).hit_mask();
        let wrong = mismatches(&interval, &reference);
        let hits = reference.iter().filter(|h| **h).count();
        println!(
            "{label:<20} {:>6} px {hits:>6} hits   interval {wrong:>4} wrong ({:.1} s)",
            reference.len(),
            start.elapsed().as_secs_f64()
        );
        assert!(hits > 0, "{label}: the model is in view");
        if wrong != 0 {
            failures.push(format!("{label}: {wrong} pixels differ from the reference"));
        }
        if let Some(regions) = independent_regions(&scene) {
            let options = small(&scene, 16, SolverKind::Interval, false);
            let v = judge(&scene, options.width, options.height, &regions);
            println!("{label:<20} against the truth: {v:?}");
            if !v.clean() {
                failures.push(format!("{label}: {v:?}"));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The interval solver against the reference on `scene` at `px` pixels across: no pixel
/// differs, and the molecule fills a fifth of the view.
fn molecule_matches_the_reference(name: &str, scene: &gse_core::scene::Scene, px: u32) {
    let start = std::time::Instant::now();
    let reference = render(scene, small(scene, px, SolverKind::Reference, false)).hit_mask();
    let interval = render(scene, small(scene, px, SolverKind::Interval, false)).hit_mask();
    let wrong = mismatches(&interval, &reference);
    let hits = reference.iter().filter(|h| **h).count();
    println!(
        "{name} {} px {hits} hits   interval {wrong} wrong ({:.1} s)",
        reference.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(hits > reference.len() / 5, "the molecule fills the view");
    assert_eq!(wrong, 0, "pixels that differ from the reference");
}

/// The bundled 1HVR file (1,560 heavy atoms).
fn molecule_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../crates/gse-core/tests/molecules/1hvr.pdb")
}

/// A real molecule (1HVR, 1,560 atoms as POV-Ray's blob, `gse render`'s camera) at 64 px: the
/// interval solver — with the atom hierarchies and the tiles' cones that keep only the atoms
/// each ray may meet — against the reference, which uses neither (F's generic enclosure over
/// every atom, along the whole ray inside the world's extent).
#[test]
fn the_molecule_has_no_holes_at_64_px_against_the_reference() {
    let scene = gse_core::scene::Scene::load(&molecule_path()).unwrap_or_else(|e| panic!("{e}"));
    molecule_matches_the_reference("1hvr", &scene, 64);
}

/// The same molecule as Blinn's atoms (blobbiness −2.3, threshold 1, the blob version's camera)
/// at 32 px: the interval solver searches each ray with only the atoms whose cut-off balls it
/// passes, the others' terms bounded together (`RootFn::left_out`); the reference, with every
/// atom's term over the whole ray.
#[test]
fn the_blinn_molecule_has_no_holes_at_32_px_against_the_reference() {
    let path = molecule_path();
    let blob = gse_core::scene::Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut scene = gse_core::scene::Scene::parse(
        "[[blinn]]\npdb = \"1hvr.pdb\"\n",
        &path.with_file_name("blinn.toml"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    scene.camera = blob.camera;
    scene.lights = blob.lights;
    molecule_matches_the_reference("1hvr blinn", &scene, 32);
}

/// An orthographic camera (parallel rays, tiles culled by a cone with a spread of origins) on a
/// compact-support scene and a GSE one, at 96 px: no pixel differs from the reference.
#[test]
fn orthographic_views_match_the_reference() {
    use gse_core::scene::Projection;
    let mut failures = Vec::new();
    for (name, mut scene) in bundled_scenes() {
        if !matches!(name.as_str(), "pov-blob" | "fig4-shapes" | "soft-objects") {
            continue;
        }
        let view_height = scene.camera.view_height();
        scene.camera = scene
            .camera
            .with_projection(Projection::Orthographic { view_height })
            .expect("a valid camera");
        let reference = render(&scene, small(&scene, 96, SolverKind::Reference, false)).hit_mask();
        let interval = render(&scene, small(&scene, 96, SolverKind::Interval, false)).hit_mask();
        let wrong = mismatches(&interval, &reference);
        let hits = reference.iter().filter(|h| **h).count();
        println!("{name:<16} orthographic {hits:>6} hits   interval {wrong:>4} wrong");
        assert!(hits > 0, "{name}: nothing in view");
        if wrong != 0 {
            failures.push(format!("{name}: {wrong} pixels differ from the reference"));
        }
    }
    assert_eq!(failures.len(), 0, "{failures:#?}");
}

/// A model bounded by the octree's cells (`cell_bounds`: 96 of random1000's points, with a
/// larger d so that its blobs show at 48 px): the interval solver, which searches only the
/// kept cells, each with its active set and what the other terms add (`gse_core::cell_sums`,
/// `Solver::find_near`), against the reference, which searches the whole ray inside the
/// world's extent with F's generic enclosure: independent of the bounds, the cells' sums and
/// the engine.
#[test]
fn a_model_bounded_by_cells_matches_the_reference() {
    use gse_core::{AnyField, Field, GseModel};
    let (_, mut scene) = bundled_scenes()
        .into_iter()
        .find(|(name, _)| name == "random1000")
        .expect("random1000.toml");
    let AnyField::Gse(m) = &scene.objects[0].field else {
        panic!("random1000 is a GSE model");
    };
    let model = GseModel::new(m.points()[..96].to_vec(), 0.25, m.shape(), m.bump()).unwrap();
    let bounds = model.bounds().expect("bounded");
    assert!(
        bounds.outer().is_some() && bounds.balls().len() > 96 && bounds.cell_sums().is_some(),
        "the model is bounded by cells, with their active sets"
    );
    scene.objects[0].field = AnyField::Gse(model);
    let start = std::time::Instant::now();
    let reference = render(&scene, small(&scene, 48, SolverKind::Reference, false)).hit_mask();
    let interval = render(&scene, small(&scene, 48, SolverKind::Interval, false)).hit_mask();
    let wrong = mismatches(&interval, &reference);
    let hits = reference.iter().filter(|h| **h).count();
    println!(
        "cells {} px {hits} hits   interval {wrong} wrong ({:.1} s)",
        reference.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(hits > 20, "the blobs are in view: {hits} hits");
    assert_eq!(wrong, 0, "pixels that differ from the reference");
}
