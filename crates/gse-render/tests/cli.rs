//! The `gse` command run as a process: render, slice, check, and each kind of bad input, which
//! must give one clear message, a non-zero exit and no output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn gse(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gse"))
        .args(args)
        .output()
        .expect("gse runs")
}

fn scene(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(name)
        .display()
        .to_string()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gse-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn render_writes_png_and_exr_and_prints_stats() {
    let dir = temp_dir("render");
    let (png, exr) = (dir.join("s.png"), dir.join("s.exr"));
    let o = gse(&[
        "render",
        &scene("sphere.toml"),
        "-o",
        png.to_str().unwrap(),
        "--exr",
        exr.to_str().unwrap(),
        "--size",
        "40x30",
        "--stats",
        "--threads",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    for key in [
        "primary rays      1200",
        "shadow rays",
        "enclosures/ray",
        "rays/s",
        "refinement steps",
        "hits",
    ] {
        assert!(stdout.contains(key), "missing {key:?} in {stdout}");
    }
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (40, 30));
    // The EXR carries colour, depth, normal and enclosure count.
    let layer = exr::prelude::read_first_flat_layer_from_file(&exr).unwrap();
    let names: Vec<String> = layer
        .layer_data
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    for n in ["R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "enclosures"] {
        assert!(
            names.iter().any(|x| x == n),
            "EXR lacks channel {n}: {names:?}"
        );
    }
    // No temporary files are left beside the outputs.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
}

#[test]
fn every_solver_renders() {
    let dir = temp_dir("solvers");
    for solver in ["interval", "blinn", "march", "reference"] {
        let png = dir.join(format!("{solver}.png"));
        let o = gse(&[
            "render",
            &scene("ellipsoid.toml"),
            "-o",
            png.to_str().unwrap(),
            "--size",
            "24x24",
            "--solver",
            solver,
            "--no-shadows",
        ]);
        assert!(o.status.success(), "{solver}: {}", stderr(&o));
        assert!(png.exists());
    }
}

#[test]
fn slice_draws_a_cross_section() {
    let dir = temp_dir("slice");
    let png = dir.join("slice.png");
    let o = gse(&[
        "slice",
        &scene("fig2-weights.toml"),
        "--axis",
        "z",
        "--at",
        "0",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "200",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (200, 200));
    let count = |c: [u8; 3]| img.pixels().filter(|p| p.0 == c).count();
    assert!(count([200, 200, 200]) > 200, "inside is filled");
    assert!(count([0, 0, 0]) > 50, "the contour is drawn");
    assert!(
        count([220, 0, 0]) > 20 && count([0, 0, 220]) > 5,
        "red and blue gravity points"
    );
}

#[test]
fn check_prints_a_summary() {
    let o = gse(&["check", &scene("random1000.toml")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains(": ok") && out.contains("1000 gravity points"),
        "{out}"
    );
}

#[test]
fn a_bad_scene_gives_one_located_message_and_no_output() {
    let dir = temp_dir("bad");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[camera]\nposition = [0.0, 0.0, 4.0]\nlook_at = [0.0, 0.0, 0.0]\n\n[[gse]]\nsize = 0.5\npoints = [ { position = [0.0, 0.0, 0.0], weight = 1.5 } ]\n").unwrap();
    let png = dir.join("out.png");
    for args in [
        vec!["render", bad.to_str().unwrap(), "-o", png.to_str().unwrap()],
        vec!["check", bad.to_str().unwrap()],
        vec!["slice", bad.to_str().unwrap(), "-o", png.to_str().unwrap()],
    ] {
        let o = gse(&args);
        assert!(!o.status.success());
        let err = stderr(&o);
        assert!(
            err.contains("bad.toml:7:51: weight 1.5 is outside [-1, 1]"),
            "{err}"
        );
        assert_eq!(err.lines().count(), 1, "one message: {err}");
    }
    assert!(!png.exists());
    let missing = gse(&["check", dir.join("nope.toml").to_str().unwrap()]);
    assert!(!missing.status.success() && stderr(&missing).contains("nope.toml: cannot be read"));
}

#[test]
fn bad_flags_are_refused() {
    let dir = temp_dir("flags");
    let png = dir.join("x.png");
    let s = scene("sphere.toml");
    for (args, expect) in [
        (vec!["render", &s, "--size", "0x10"], "not a side"),
        (vec!["render", &s, "--size", "big"], "not WIDTHxHEIGHT"),
        (vec!["render", &s, "--solver", "magic"], "unknown solver"),
        (
            vec!["render", &s, "--threads", "0", "-o", png.to_str().unwrap()],
            "--threads must be at least 1",
        ),
        (
            vec![
                "render",
                &s,
                "--solver",
                "march",
                "--march-step",
                "-1",
                "-o",
                png.to_str().unwrap(),
            ],
            "--march-step",
        ),
        (
            vec!["slice", &s, "--axis", "w", "-o", png.to_str().unwrap()],
            "unknown axis",
        ),
    ] {
        let o = gse(&args);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(stderr(&o).contains(expect), "{args:?}: {}", stderr(&o));
    }
    assert!(!png.exists());
}

#[test]
fn an_unwritable_output_fails_cleanly() {
    let dir = temp_dir("unwritable");
    let png = dir.join("no/such/folder/x.png");
    let o = gse(&[
        "render",
        &scene("sphere.toml"),
        "-o",
        png.to_str().unwrap(),
        "--size",
        "8x8",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing half-written"
    );
}
