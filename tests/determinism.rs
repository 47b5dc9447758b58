//! The image and the work counters do not depend on the thread count.

use gse_render::{RenderOptions, Renderer, SolverKind};
use std::sync::atomic::AtomicBool;

#[test]
fn one_thread_and_two_threads_give_the_same_image_and_counters() {
    let scene =
        gse_core::scene::Scene::load(&gse_tests::scenes_dir().join("fig2-weights.toml")).unwrap();
    let render = |threads| {
        let options = RenderOptions {
            width: 120,
            height: 40,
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
    assert_eq!(a, b, "the framebuffers differ");
    assert_eq!(sa.counters, sb.counters);
    assert!(sa.counters.hits > 0);
}
