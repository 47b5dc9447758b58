//! The editor driven headless through egui_kittest: select a gravity point by clicking its
//! handle, drag it, change a weight with its slider, add and delete points, undo and redo, change
//! the shape family — each checked on the model — and the view's image changes after an edit and
//! settles to the image the `Renderer` (what the `gse` command uses) makes of the same scene.

use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gse_core::ShapeFamily;
use gse_core::scene::Scene;
use gse_render::{RenderOptions, Renderer, SolverKind};
use gse_viewer::{DEFAULT_SCENE, GseApp};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

fn harness() -> Harness<'static, GseApp> {
    let scene = Scene::parse(DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
    Harness::builder()
        .with_size(egui::vec2(960.0, 600.0))
        .build_eframe(move |cc| GseApp::new(&cc.egui_ctx, scene, None))
}

/// Steps the UI until the view shows the finished render of the current state.
fn settle(h: &mut Harness<'static, GseApp>) {
    let start = Instant::now();
    loop {
        h.step();
        if h.state().settled() && h.state().slice_ready() {
            h.step();
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the render never settled"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn point(h: &Harness<'static, GseApp>, i: usize) -> gse_core::GravityPoint {
    h.state().editor.model().unwrap().points()[i]
}

#[test]
fn click_selects_and_drag_moves_a_gravity_point() {
    let mut h = harness();
    settle(&mut h);
    h.get_by_label("gravity point 1").click();
    h.step();
    assert_eq!(h.state().editor.selected, Some(1));
    let before = point(&h, 1).position();
    let centre = h.get_by_label("gravity point 1").rect().center();
    h.drag_at(centre);
    h.step();
    for k in 1..=10 {
        h.hover_at(centre + egui::vec2(4.0 * k as f32, -2.0 * k as f32));
        h.step();
    }
    h.drop_at(centre + egui::vec2(40.0, -20.0));
    h.step();
    let after = point(&h, 1).position();
    assert!(
        (after - before).length() > 0.05,
        "moved from {before} to {after}"
    );
    // One drag is one undo step.
    h.state_mut().editor.undo();
    assert_eq!(point(&h, 1).position(), before);
}

#[test]
fn weight_slider_add_delete_undo_redo_and_shape() {
    let mut h = harness();
    h.step();
    h.get_by_role_and_label(Role::Slider, "weight of point 0")
        .set_value_accesskit(-0.25);
    h.step();
    assert_eq!(point(&h, 0).weight(), -0.25);

    let n = h.state().editor.model().unwrap().points().len();
    h.get_by_label("Add point").click();
    h.step();
    h.step();
    assert_eq!(h.state().editor.model().unwrap().points().len(), n + 1);
    h.get_by_label("Delete").click();
    h.step();
    assert_eq!(h.state().editor.model().unwrap().points().len(), n);

    h.get_by_label("Undo").click();
    h.step();
    assert_eq!(h.state().editor.model().unwrap().points().len(), n + 1);
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Z,
    );
    h.step();
    assert_eq!(h.state().editor.model().unwrap().points().len(), n);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.step();
    assert_eq!(h.state().editor.model().unwrap().points().len(), n + 1);

    h.get_by_label("gaussian").click();
    h.step();
    assert_eq!(
        h.state().editor.model().unwrap().shape().family(),
        ShapeFamily::Gaussian
    );
    assert!(h.state().editor.is_dirty());
}

#[test]
fn the_view_changes_after_an_edit_and_settles_to_the_renderers_image() {
    let mut h = harness();
    settle(&mut h);
    let first = h.state().view_image().clone();
    h.get_by_role_and_label(Role::Slider, "weight of point 2")
        .set_value_accesskit(0.2);
    h.step();
    settle(&mut h);
    let edited = h.state().view_image().clone();
    assert_ne!(
        first.pixels, edited.pixels,
        "the view did not change after the edit"
    );

    // The same scene and size through the Renderer directly.
    let scene = h.state().view_scene();
    let [w, hgt] = edited.size;
    let options = RenderOptions {
        width: w as u32,
        height: hgt as u32,
        solver: SolverKind::Interval,
        shadows: true,
        threads: None,
        work_cap: RenderOptions::DEFAULT_WORK_CAP,
    };
    let (fb, _) = Renderer::new(&scene, options)
        .render(&|_, _| {}, &AtomicBool::new(false))
        .unwrap();
    let reference = fb.to_srgb8();
    let bad = edited
        .pixels
        .iter()
        .zip(reference.chunks(3))
        .filter(|(a, b)| {
            a.r().abs_diff(b[0]) > 2 || a.g().abs_diff(b[1]) > 2 || a.b().abs_diff(b[2]) > 2
        })
        .count();
    assert_eq!(bad, 0, "{bad} pixels differ from the renderer's image");
}

#[test]
fn snapshot_of_the_settled_editor() {
    let mut h = harness();
    settle(&mut h);
    // The status bar shows measured times, which differ from run to run.
    h.mask(egui::Rect::from_min_max(
        egui::pos2(0.0, 570.0),
        egui::pos2(960.0, 600.0),
    ));
    h.snapshot("editor_default_scene");
}
