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
use std::path::Path;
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
    assert_ne!(
        first.pixels,
        h.state().view_image().pixels,
        "the view did not change after the edit"
    );

    assert_view_is_the_renderers_image(&h);
}

/// The view's image against the same scene and size through the Renderer directly.
fn assert_view_is_the_renderers_image(h: &Harness<'static, GseApp>) {
    let shown = h.state().view_image();
    let scene = h.state().view_scene();
    let [w, hgt] = shown.size;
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
    let bad = shown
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
fn a_pdb_file_opened_by_path_shows_its_atoms_and_takes_the_familys_parameters() {
    let dir = std::env::temp_dir().join(format!("gse-viewer-pdb-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let pdb = dir.join("mixed.pdb");
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../gse-core/tests/molecules/mixed.pdb");
    std::fs::copy(&fixture, &pdb).unwrap();

    let mut h = harness();
    h.step();
    h.get_by_role_and_label(Role::TextInput, "File:")
        .set_text_value_accesskit(pdb.to_str().unwrap());
    h.step();
    h.get_by_label("Open").click();
    h.step();
    h.step();
    let object = h.state().editor.object().clone();
    assert!(object.source.is_some(), "the molecule was not opened");
    assert_eq!(object.field.kind(), "blob");
    // Model 1 without its hydrogen and waters, altloc B: N, CA, C, O, CB, OG and the ligand's
    // C1, O1.
    h.get_by_label("mixed.pdb — 8 atoms");
    h.get_by_label("C 4 · N 1 · O 3");

    h.get_by_role_and_label(Role::SpinButton, "threshold")
        .set_value_accesskit(0.5);
    h.step();
    h.get_by_role_and_label(Role::SpinButton, "strength of every atom")
        .set_value_accesskit(1.5);
    h.step();
    h.get_by_label("material").click();
    h.step();
    let field = |h: &Harness<'static, GseApp>| h.state().editor.object().field.clone();
    let by_element = |h: &Harness<'static, GseApp>| {
        h.state()
            .editor
            .object()
            .source
            .as_ref()
            .unwrap()
            .by_element
    };
    assert_eq!(field(&h).threshold(), Some(0.5));
    assert_eq!(field(&h).shared_atom_parameter(), Some(("strength", 1.5)));
    assert!(!by_element(&h));
    // Each is an undo step.
    h.state_mut().editor.undo();
    assert!(by_element(&h));
    h.state_mut().editor.undo();
    assert_eq!(field(&h).shared_atom_parameter(), Some(("strength", 1.0)));
    h.state_mut().editor.redo();
    h.state_mut().editor.redo();
    assert!(!by_element(&h));

    // Saved beside the file, the scene refers to it and keeps the parameters.
    h.get_by_label("Save").click();
    h.step();
    let saved = dir.join("mixed.toml");
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("pdb = \"mixed.pdb\""), "{text}");
    let reread = Scene::load(&saved).unwrap_or_else(|e| panic!("{e}"));
    let o = &reread.objects[0];
    assert_eq!(o.field.threshold(), Some(0.5));
    assert_eq!(o.field.shared_atom_parameter(), Some(("strength", 1.5)));
    assert!(!o.source.as_ref().unwrap().by_element);
    assert!(!h.state().editor.is_dirty());

    settle(&mut h);
    assert_view_is_the_renderers_image(&h);
    // The file field shows the temporary folder, the status bar measured times.
    let file = h.get_by_role_and_label(Role::TextInput, "File:").rect();
    h.mask(file);
    h.mask(egui::Rect::from_min_max(
        egui::pos2(0.0, 570.0),
        egui::pos2(960.0, 600.0),
    ));
    h.snapshot("editor_molecule");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_object_chooser_picks_which_model_the_panel_edits() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/fig4-shapes.toml");
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut h = Harness::builder()
        .with_size(egui::vec2(960.0, 600.0))
        .build_eframe(move |cc| GseApp::new(&cc.egui_ctx, scene, None));
    h.step();
    assert_eq!(h.state().editor.object_index(), 0);
    h.get_by_role_and_label(Role::ComboBox, "object").click();
    h.step();
    h.step(); // the popup opens on the next frame
    h.get_by_label("gaussian (gse)").click();
    h.step();
    assert_eq!(h.state().editor.object_index(), 2);
    // The panel now edits the third model: its weight slider changes that model only.
    h.get_by_role_and_label(Role::Slider, "weight of point 0")
        .set_value_accesskit(-0.5);
    h.step();
    let objects = &h.state().editor.scene().objects;
    let weight = |i: usize| match &objects[i].field {
        gse_core::AnyField::Gse(m) => m.points()[0].weight(),
        _ => unreachable!("fig4 is three GSE models"),
    };
    assert_eq!(weight(2), -0.5);
    assert_ne!(weight(0), -0.5);
    assert_ne!(weight(1), -0.5);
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

#[test]
fn the_orthographic_switch_renders_parallel_rays_of_the_same_size() {
    let mut h = harness();
    settle(&mut h);
    let perspective = h.state().view_image().clone();
    let fov = h.state().view_scene().camera.fov_deg();
    h.get_by_label("orthographic").click();
    settle(&mut h);
    let camera = h.state().view_scene().camera;
    assert!(matches!(
        camera.projection(),
        gse_core::scene::Projection::Orthographic { .. }
    ));
    // The same target at the same size, seen along parallel rays: a different image.
    assert!((camera.fov_deg() - fov).abs() < 1e-9);
    assert_ne!(h.state().view_image().pixels, perspective.pixels);
    assert_view_is_the_renderers_image(&h);
}
