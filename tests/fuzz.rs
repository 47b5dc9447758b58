//! Fuzzed scene files: random edits of the bundled scenes — numbers out of range, huge and tiny
//! values, NaN and infinity spellings, missing, duplicated and swapped lines, truncated files,
//! stray text — must each give either a located error or a scene, never a panic; and the
//! scenes that come out valid must render at 8×8 within a per-ray work cap. Reaching the cap
//! fails the test: that is how "never a hang" is checked. Extreme but valid scenes (cameras
//! inside the surface, a field of view near 0° and near 180°) are rendered the same way.
//!
//! The edits come from a seeded SplitMix64 stream, so every run tries the same cases and a
//! failure names the case that reproduces it.

use gse_core::rng::SplitMix64;
use gse_core::scene::Scene;
use gse_render::{RenderOptions, Renderer, SolverKind};
use gse_tests::{bundled_scenes, scenes_dir};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// How many mutated files are parsed, and how many of the valid ones are rendered at most.
const PARSE_CASES: usize = 10_000;
const RENDER_CASES: usize = 240;
/// The work cap of the fuzz renders: far above what a ray of these 8×8 images needs.
const WORK_CAP: u64 = 50_000;

/// Replacement spellings for a number.
const NUMBERS: [&str; 26] = [
    "0",
    "-0.0",
    "1",
    "-1",
    "2",
    "0.5",
    "-0.5",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "1e30",
    "1e31",
    "1e-31",
    "1e-300",
    "nan",
    "+nan",
    "-nan",
    "inf",
    "-inf",
    "+inf",
    "1e400",
    "0x10",
    "1_000",
    "99999999999999999999",
    "64.5",
];

/// Lines that are not part of any scene.
const STRAY: [&str; 6] = [
    "x = [",
    "[camera]",
    "[[gse]]",
    "size = \"big\"",
    "points = []",
    "= 1",
];

fn pick<'a>(rng: &mut SplitMix64, items: &[&'a str]) -> &'a str {
    items[(rng.next_u64() % items.len() as u64) as usize]
}

/// The byte ranges of the numbers in `text` (a digit run with sign, point and exponent).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || (matches!(b[i], b'-' | b'+') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !after_word {
            let mut j = i + 1;
            while j < b.len() && (b[j].is_ascii_alphanumeric() || matches!(b[j], b'.' | b'_'))
                || (j < b.len() && matches!(b[j], b'-' | b'+') && matches!(b[j - 1], b'e' | b'E'))
            {
                j += 1;
            }
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// One random edit of `text`.
fn mutate(text: &str, rng: &mut SplitMix64) -> String {
    let lines: Vec<&str> = text.lines().collect();
    if lines.is_empty() {
        return pick(rng, &STRAY).to_string();
    }
    let line = (rng.next_u64() % lines.len() as u64) as usize;
    match rng.next_u64() % 8 {
        0..=2 => {
            let spots = numbers(text);
            if spots.is_empty() {
                return text.to_string();
            }
            let (a, b) = spots[(rng.next_u64() % spots.len() as u64) as usize];
            format!("{}{}{}", &text[..a], pick(rng, &NUMBERS), &text[b..])
        }
        3 => {
            let mut l = lines.clone();
            l.remove(line);
            l.join("\n")
        }
        4 => {
            let mut l = lines.clone();
            l.insert(line, lines[line]);
            l.join("\n")
        }
        5 => {
            let mut cut = (rng.next_u64() % (text.len() as u64 + 1)) as usize;
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
        6 => {
            let mut l = lines.clone();
            let other = (rng.next_u64() % lines.len() as u64) as usize;
            l.swap(line, other);
            l.join("\n")
        }
        _ => {
            let mut l = lines.clone();
            l.insert(line, pick(rng, &STRAY));
            l.join("\n")
        }
    }
}

/// Renders `scene` at 8×8 with the fuzz work cap; the error names the capped searches.
fn render_small(scene: &Scene) -> Result<(), String> {
    let options = RenderOptions {
        width: 8,
        height: 8,
        solver: SolverKind::Interval,
        shadows: true,
        threads: Some(1),
        work_cap: WORK_CAP,
    };
    let (_, stats) = Renderer::new(scene, options)
        .render(&|_, _| {}, &AtomicBool::new(false))
        .map_err(|e| e.to_string())?;
    if stats.counters.capped > 0 {
        return Err(format!(
            "{} searches reached the work cap of {WORK_CAP}",
            stats.counters.capped
        ));
    }
    Ok(())
}

#[test]
fn mutated_scene_files_give_a_located_error_or_a_picture() {
    let mut sources: Vec<(String, String)> = std::fs::read_dir(scenes_dir())
        .expect("scenes/")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).expect("readable");
            (p.file_name().unwrap().to_string_lossy().into_owned(), text)
        })
        .collect();
    sources.sort();
    let mut rng = SplitMix64::new(0x5eed_0009);
    let (mut valid, mut rendered, mut located) = (0, 0, 0);
    let mut failures = Vec::new();
    for case in 0..PARSE_CASES {
        let (name, text) = &sources[case % sources.len()];
        // One to three edits on top of each other.
        let mut mutated = text.clone();
        for _ in 0..=(rng.next_u64() % 3) {
            mutated = mutate(&mutated, &mut rng);
        }
        let file = format!("fuzz-{case}-{name}");
        let parsed = std::panic::catch_unwind(|| Scene::parse(&mutated, Path::new(&file)));
        match parsed {
            Err(_) => failures.push(format!("case {case} ({name}): the parser panicked")),
            Ok(Err(e)) => {
                let msg = e.to_string();
                if !msg.starts_with(&format!("{file}:")) || e.message.is_empty() {
                    failures.push(format!("case {case}: an unplaced error: {msg}"));
                }
                located += usize::from(e.location.is_some());
            }
            Ok(Ok(scene)) => {
                valid += 1;
                // Render every few valid cases, spread over the run.
                if rendered < RENDER_CASES && valid % 4 == 1 {
                    rendered += 1;
                    let result = std::panic::catch_unwind(|| render_small(&scene));
                    match result {
                        Err(_) => failures.push(format!("case {case} ({name}): render panicked")),
                        Ok(Err(e)) => failures.push(format!("case {case} ({name}): {e}")),
                        Ok(Ok(())) => {}
                    }
                }
            }
        }
    }
    println!(
        "{PARSE_CASES} mutated files: {valid} valid ({rendered} rendered at 8×8), {} refused \
         ({located} with a line and column)",
        PARSE_CASES - valid
    );
    assert!(failures.is_empty(), "{failures:#?}");
    assert!(rendered >= 200, "only {rendered} valid cases were rendered");
    assert!(
        located * 10 >= (PARSE_CASES - valid) * 9,
        "most refusals point at a line"
    );
}

#[test]
fn extreme_but_valid_scenes_render_within_the_cap() {
    let mut failures = Vec::new();
    let mut cases = 0;
    for (name, scene) in bundled_scenes() {
        // Cameras inside the surface: at a gravity point or atom centre, looking at another.
        let centres = scene.objects[0].field.centres();
        let inside = centres[0];
        let target = centres
            .iter()
            .copied()
            .find(|c| *c != inside)
            .unwrap_or(inside + glam::DVec3::X);
        let mut variants = Vec::new();
        if let Ok(cam) =
            gse_core::scene::Camera::new(inside, target, glam::DVec3::new(0.3, 1.0, 0.1), 60.0)
        {
            variants.push(("camera inside", cam));
        }
        for fov in [1e-9, 1e-3, 179.0, 179.999_999] {
            let c = scene.camera;
            variants.push((
                if fov < 1.0 {
                    "fov near 0"
                } else {
                    "fov near 180"
                },
                gse_core::scene::Camera::new(c.position(), c.look_at(), c.up(), fov)
                    .expect("a valid camera"),
            ));
        }
        for (what, camera) in variants {
            cases += 1;
            let mut s = scene.clone();
            s.camera = camera;
            if let Err(e) = render_small(&s) {
                failures.push(format!("{name}, {what} ({}°): {e}", camera.fov_deg()));
            }
        }
    }
    assert!(cases >= 50);
    assert!(failures.is_empty(), "{failures:#?}");
}
