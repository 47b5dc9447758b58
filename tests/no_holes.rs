//! No holes: for every bundled scene at a small size, the interval solver's hit mask equals the
//! certified reference's (dense interval subdivision to a much finer tolerance, no monotonicity
//! shortcut). The same comparison is reported for Blinn's isolation and fixed-step marching,
//! which are expected to get some pixels wrong.

use gse_render::SolverKind;
use gse_tests::{bundled_scenes, render, small};

fn mismatches(a: &[bool], b: &[bool]) -> usize {
    a.iter().zip(b).filter(|(x, y)| x != y).count()
}

#[test]
fn the_interval_solver_matches_the_certified_reference_on_every_scene() {
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for (name, scene) in bundled_scenes() {
        let width = 96;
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
            "{name:<16} {:>6} px {hits:>6} hits   interval {i:>4}   blinn {b:>5}   march {m:>5}",
            reference.len()
        ));
        if i != 0 {
            failures.push(format!("{name}: {i} pixels differ from the reference"));
        }
    }
    println!("wrong pixels against the certified reference (96 px wide, no shadows)");
    for line in &report {
        println!("{line}");
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
