//! Helpers shared by the workspace-level tests: the bundled scenes and small renders of them,
//! the independent high-precision truth ([`truth`]), the judge that holds renders to it
//! ([`judge`]), POV-Ray's view of a scene's blobs ([`pov`]), and what the benchmarks share
//! ([`bench`](mod@bench)).

#[path = "bench.rs"]
pub mod bench;
#[path = "judge.rs"]
pub mod judge;
#[path = "pov.rs"]
pub mod pov;
#[path = "truth.rs"]
pub mod truth;

use gse_core::scene::Scene;
use gse_render::{Framebuffer, RenderOptions, Renderer, SolverKind};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The repository's `scenes/` folder.
pub fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

/// Every bundled scene, by file stem, sorted.
pub fn bundled_scenes() -> Vec<(String, Scene)> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(scenes_dir())
        .expect("scenes/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let scene = Scene::load(&p).unwrap_or_else(|e| panic!("{e}"));
            (p.file_stem().unwrap().to_string_lossy().into_owned(), scene)
        })
        .collect()
}

/// Options for a small render `width` pixels wide, keeping the scene's aspect.
pub fn small(scene: &Scene, width: u32, solver: SolverKind, shadows: bool) -> RenderOptions {
    let aspect = f64::from(scene.image.height()) / f64::from(scene.image.width());
    let height = ((f64::from(width) * aspect).round() as u32).max(1);
    RenderOptions {
        width,
        height,
        solver,
        shadows,
        threads: None,
        work_cap: RenderOptions::DEFAULT_WORK_CAP,
    }
}

/// Renders `scene` with `options`.
pub fn render(scene: &Scene, options: RenderOptions) -> Framebuffer {
    Renderer::new(scene, options)
        .render(&|_, _| {}, &AtomicBool::new(false))
        .expect("not cancelled")
        .0
}
