//! Scene files: every bundled scene parses (and survives a write/read round trip); every
//! malformed scene in `tests/malformed/` fails with the message its first line expects, placed
//! at a line and column.

use gse_core::scene::Scene;
use std::path::{Path, PathBuf};

fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_bundled_scene_parses_and_round_trips() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let files = toml_files(&dir);
    assert!(
        files.len() >= 10,
        "expected the bundled scenes in {}",
        dir.display()
    );
    // The benchmark scenes too large for the render tests' tour of `scenes/`.
    let bench = toml_files(&dir.join("bench"));
    assert!(
        !bench.is_empty(),
        "expected the benchmark scenes in scenes/bench"
    );
    for path in files.into_iter().chain(bench) {
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let text = scene.to_toml(&path).unwrap();
        let again = Scene::parse(&text, &path).unwrap_or_else(|e| panic!("re-reading: {e}"));
        assert_eq!(scene, again, "{} does not round-trip", path.display());
    }
}

#[test]
fn benchmark_scenes_have_the_promised_points() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let grid = Scene::load(&dir.join("grid64.toml")).unwrap();
    assert_eq!(grid.objects[0].field.len(), 64);
    let random = Scene::load(&dir.join("random1000.toml")).unwrap();
    let gse_core::AnyField::Gse(m) = &random.objects[0].field else {
        panic!("not a GSE model")
    };
    assert_eq!(m.points().len(), 1000);
    assert!(
        m.points().iter().any(|p| p.weight() < 0.0) && m.points().iter().any(|p| p.weight() > 0.0)
    );
    // `random1000`'s recipe at its density: ten times the points in a box 10^(1/3) as wide.
    let big = Scene::load(&dir.join("bench/random10k.toml")).unwrap();
    let gse_core::AnyField::Gse(b) = &big.objects[0].field else {
        panic!("not a GSE model")
    };
    assert_eq!(b.points().len(), 10_000);
    let extent = |m: &gse_core::GseModel| {
        m.points()
            .iter()
            .map(|p| p.position().abs().max_element())
            .fold(0.0, f64::max)
    };
    let ratio = extent(b) / extent(m);
    assert!(
        (ratio - 10f64.cbrt()).abs() < 0.02,
        "the 10,000 points span {ratio} times random1000's box"
    );
    assert_eq!(b.size(), m.size());
}

#[test]
fn malformed_scenes_give_their_expected_messages() {
    let dir = Path::new("tests/malformed");
    let files = toml_files(dir);
    assert!(files.len() >= 15);
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{}: first line must be '# expect: …'", path.display()));
        let err = Scene::parse(&text, &path)
            .expect_err(&path.display().to_string())
            .to_string();
        if std::env::var_os("GSE_SHOW_ERRORS").is_some() {
            println!("{err}");
            continue;
        }
        let prefix = format!("{}:", path.display());
        assert!(err.starts_with(&prefix), "{err}");
        assert!(
            err.contains(expect),
            "{}: expected {expect:?}, got {err:?}",
            path.display()
        );
        let located = err[prefix.len()..]
            .split(':')
            .take(2)
            .all(|n| n.trim().parse::<usize>().is_ok());
        let whole_file = expect.starts_with("has no objects");
        assert!(located || whole_file, "no line:column in {err:?}");
    }
}

#[test]
fn save_is_atomic_and_reads_back() {
    let dir = std::env::temp_dir().join(format!("gse-save-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/fig2-weights.toml");
    let scene = Scene::load(&src).unwrap();
    let out = dir.join("saved.toml");
    scene.save(&out).unwrap();
    assert_eq!(Scene::load(&out).unwrap(), scene);
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        leftovers.len(),
        1,
        "temporary files left behind: {leftovers:?}"
    );
    // Saving into a folder that does not exist fails cleanly, naming the file.
    let err = scene
        .save(&dir.join("missing/x.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("missing/x.toml") && err.contains("cannot be written"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_orthographic_camera_parses_with_its_default_height_and_round_trips() {
    use gse_core::scene::Projection;
    let path = Path::new("ortho.toml");
    let text = "[camera]\nposition = [0.0, 0.0, 4.0]\nlook_at = [0.0, 0.0, 0.0]\n\
                projection = \"orthographic\"\n\n[[gse]]\nsize = 0.5\n\
                points = [ { position = [0.0, 0.0, 0.0], weight = 1.0 } ]\n";
    let scene = Scene::parse(text, path).unwrap_or_else(|e| panic!("{e}"));
    let Projection::Orthographic { view_height } = scene.camera.projection() else {
        panic!("not orthographic: {:?}", scene.camera.projection())
    };
    // The height the default 40° pinhole sees at the look-at point, 4 away.
    assert!((view_height - 8.0 * 20f64.to_radians().tan()).abs() < 1e-12);
    assert!((scene.camera.fov_deg() - 40.0).abs() < 1e-9);
    let again = Scene::parse(&scene.to_toml(path).unwrap(), path).unwrap();
    assert_eq!(scene.camera, again.camera);
    let explicit = Scene::parse(
        &text.replace(
            "\"orthographic\"\n",
            "\"orthographic\"\nview_height = 2.5\n",
        ),
        path,
    )
    .unwrap();
    assert_eq!(
        explicit.camera.projection(),
        Projection::Orthographic { view_height: 2.5 }
    );
}
