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

/// Runs gse, failing the test (and killing the process) if it takes longer than `limit`: how a
/// hang shows up as a failure instead of a stuck CI run.
fn gse_within(args: &[&str], limit: std::time::Duration) -> Output {
    use std::time::Instant;
    let mut child = Command::new(env!("CARGO_BIN_EXE_gse"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("gse runs");
    let start = Instant::now();
    while child.try_wait().expect("gse can be waited for").is_none() {
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("gse {args:?} took longer than {limit:?}: a hang");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().expect("gse's output")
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
        "uncertified hits  0",
        "capped searches   0",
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
    for n in [
        "R",
        "G",
        "B",
        "A",
        "Z",
        "N.X",
        "N.Y",
        "N.Z",
        "enclosures",
        "uncertified",
    ] {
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
            "--threads 0 must lie in 1..=1024",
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

#[test]
fn the_march_solver_always_returns() {
    let dir = temp_dir("march");
    let png = dir.join("m.png");
    let limit = std::time::Duration::from_secs(120);
    // A step far below the ulp of t: t + step == t.
    let o = gse_within(
        &[
            "render",
            &scene("sphere.toml"),
            "--solver",
            "march",
            "--march-step",
            "1e-20",
            "--size",
            "16x16",
            "-o",
            png.to_str().unwrap(),
        ],
        limit,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // A hit 1e5 scene sizes away, where an absolute bisection tolerance is below ulp(t).
    let far = dir.join("far.toml");
    std::fs::write(
        &far,
        "[camera]\nposition = [0.0, 0.0, 1e5]\nlook_at = [0.0, 0.0, 0.0]\nfov = 0.002\n\
         [[gse]]\nsize = 1.0\npoints = [ { position = [0.0, 0.0, 0.0], weight = 1.0 } ]\n",
    )
    .unwrap();
    let o = gse_within(
        &[
            "render",
            far.to_str().unwrap(),
            "--solver",
            "march",
            "--size",
            "16x16",
            "--stats",
            "-o",
            png.to_str().unwrap(),
        ],
        limit,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let hits: u64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("hits"))
        .and_then(|v| v.trim().parse().ok())
        .expect("a hits line");
    assert!(hits > 50, "the far sphere is found: {stdout}");
}

#[test]
fn a_search_at_the_work_cap_is_counted_and_warned_of() {
    let dir = temp_dir("cap");
    let png = dir.join("c.png");
    let o = gse(&[
        "render",
        &scene("sphere.toml"),
        "--size",
        "8x8",
        "--work-cap",
        "1",
        "--stats",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("reached the work cap of 1"),
        "{}",
        stderr(&o)
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(!stdout.contains("capped searches   0"), "{stdout}");
    let zero = gse(&["render", &scene("sphere.toml"), "--work-cap", "0"]);
    assert!(stderr(&zero).contains("--work-cap must be at least 1"));
}

#[test]
fn an_object_without_a_proven_bound_is_said_to_be_searched_only_in_a_ball() {
    let dir = temp_dir("unbounded");
    let path = dir.join("balanced.toml");
    // Two points of opposite weight with f = 1: F's sign far away is not settled.
    std::fs::write(
        &path,
        "[camera]\nposition = [0.0, 0.0, 4.0]\nlook_at = [0.0, 0.0, 0.0]\n[[gse]]\nsize = 0.5\n\
         shape = \"constant\"\npoints = [ { position = [0.0, 0.0, 0.0], weight = 1.0 }, \
         { position = [1.0, 0.0, 0.0], weight = -1.0 } ]\n",
    )
    .unwrap();
    let check = gse(&["check", path.to_str().unwrap()]);
    assert!(check.status.success(), "{}", stderr(&check));
    let out = String::from_utf8_lossy(&check.stdout);
    assert!(
        out.contains("no provable bound") && out.contains("searched only within"),
        "{out}"
    );
    let png = dir.join("b.png");
    let render = gse(&[
        "render",
        path.to_str().unwrap(),
        "--size",
        "8x8",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(render.status.success(), "{}", stderr(&render));
    assert!(stderr(&render).contains("warning: object 0: no provable bound"));
}

#[test]
fn random_flag_values_give_a_picture_or_one_clear_error() {
    let dir = temp_dir("flag-fuzz");
    let png = dir.join("f.png");
    let s = scene("sphere.toml");
    let values = [
        "0",
        "-0",
        "1",
        "-1",
        "1.5",
        "nan",
        "NaN",
        "inf",
        "-inf",
        "1e309",
        "1e-320",
        "",
        " ",
        "abc",
        "8x8",
        "0x0",
        "8x",
        "x8",
        "99999999x1",
        "3",
        "0.001",
        "-1e-20",
        "1e20",
        "18446744073709551616",
        "z",
        "interval",
        "march",
        "reference",
    ];
    let flags = ["--size", "--march-step", "--threads", "--solver"];
    let mut cases = 0;
    for flag in flags {
        for value in values {
            let mut args = vec!["render", &s, "-o", png.to_str().unwrap()];
            // Keep renders tiny unless the size itself is what is fuzzed.
            if flag != "--size" {
                args.extend(["--size", "8x8"]);
            } else if value.contains('x') && value.len() > 6 {
                continue; // a valid but huge image is a long render, not a fuzz case
            }
            if flag == "--march-step" {
                args.extend(["--solver", "march"]);
            }
            args.extend([flag, value]);
            let o = gse_within(&args, std::time::Duration::from_secs(60));
            cases += 1;
            let err = stderr(&o);
            assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
            if !o.status.success() {
                assert!(
                    err.starts_with("error:") && err.trim_end().lines().count() <= 8,
                    "{args:?}: {err}"
                );
            }
        }
    }
    assert!(cases > 90);
}
