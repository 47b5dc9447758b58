//! The image and the work counters do not depend on the thread count.

use gse_render::{RenderOptions, Renderer, SolverKind};
use std::sync::atomic::AtomicBool;

/// Renders the bundled scene `name` at `width` × `height`, with shadows, on 1 and on 2 threads:
/// the framebuffers and the counters must be equal, and something must be hit.
fn same_on_one_and_two_threads(name: &str, width: u32, height: u32) {
    let scene = gse_core::scene::Scene::load(&gse_tests::scenes_dir().join(name)).unwrap();
    let render = |threads| {
        let options = RenderOptions {
            width,
            height,
            solver: SolverKind::Interval,
            shadows: true,
            threads: Some(threads),
            work_cap: RenderOptions::DEFAULT_WORK_CAP,
        };
        Renderer::new(&scene, options)
            .render(&|_, _| {}, &AtomicBool::new(false))
            .unwrap()
    };
    let (a, sa) = render(1);
    let (b, sb) = render(2);
    assert_eq!(a, b, "{name}: the framebuffers differ");
    assert_eq!(sa.counters, sb.counters, "{name}");
    assert!(sa.counters.hits > 0, "{name}");
}

#[test]
fn one_thread_and_two_threads_give_the_same_image_and_counters() {
    same_on_one_and_two_threads("fig2-weights.toml", 120, 40);
}

/// `random1000`'s octree is built on all threads and its rays are searched cell by cell with
/// each cell's active set: the same cells, sets, image and counters on one thread as on two.
#[test]
fn a_model_bounded_by_cells_renders_the_same_on_any_thread_count() {
    same_on_one_and_two_threads("random1000.toml", 64, 64);
}
