//! Edit latency of the editor in a 1280×800 window: the time from an edit to the first coarse
//! pass being shown, and to the full-resolution frame. Runs the real app headless through
//! egui_kittest; prints the numbers the README quotes. Three edits, 8 times each:
//!
//! - `grid64` (default): a weight change through point 5's slider
//!   (`GSE_EDIT_SCENE=default GSE_EDIT_POINT=1` for another scene and point);
//! - `GSE_EDIT_SCENE=1hvr`: the 1HVR molecule (1,560 atoms as POV-Ray's blob, with shadows),
//!   first its threshold changed through the panel (a global parameter: the world and its atom
//!   hierarchies are built anew), then the camera turned by a drag across the view.

use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gse_core::scene::Scene;
use gse_viewer::GseApp;
use std::path::Path;
use std::time::{Duration, Instant};

type H = Harness<'static, GseApp>;

/// Steps the UI until `done`; how long that took.
fn wait(h: &mut H, done: &dyn Fn(&GseApp) -> bool) -> Duration {
    let t = Instant::now();
    while !done(h.state()) {
        h.step();
        assert!(t.elapsed() < Duration::from_secs(60), "no frame in 60 s");
        std::thread::sleep(Duration::from_millis(1));
    }
    t.elapsed()
}

/// Median and worst, in ms.
fn ms(v: &[Duration]) -> (f64, f64) {
    let mut v: Vec<f64> = v.iter().map(|d| d.as_secs_f64() * 1e3).collect();
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[v.len() - 1])
}

/// Makes edit `k` 8 times (`edit` returns once the edit is in, the clock started before it),
/// and prints the latencies.
fn measure(h: &mut H, what: &str, edit: &mut dyn FnMut(&mut H, usize)) {
    wait(h, &|a| a.settled());
    let (mut first, mut full, mut worker_first, mut worker_full) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..8 {
        let start = Instant::now();
        edit(h, k);
        wait(h, &|a| a.timings().0.is_some());
        first.push(start.elapsed());
        wait(h, &|a| a.settled());
        full.push(start.elapsed());
        let (f, l) = h.state().timings();
        worker_first.push(f.unwrap_or_default());
        worker_full.push(l.unwrap_or_default());
    }
    let (fm, fx) = ms(&first);
    let (lm, lx) = ms(&full);
    let (wf, _) = ms(&worker_first);
    let (wl, _) = ms(&worker_full);
    println!("{what}, {} times:", first.len());
    println!("  -> first coarse pass on screen: median {fm:.1} ms, worst {fx:.1} ms");
    println!("  -> full-resolution frame:       median {lm:.0} ms, worst {lx:.0} ms");
    println!(
        "  of which the render worker took: first pass {wf:.1} ms, full frame {wl:.0} ms (median)"
    );
}

fn harness(scene: Scene) -> H {
    Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(move |cc| GseApp::new(&cc.egui_ctx, scene, None))
}

fn main() {
    let name = std::env::var("GSE_EDIT_SCENE").unwrap_or_else(|_| "grid64".into());
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let molecule = name == "1hvr";
    let path = if molecule {
        root.join("crates/gse-core/tests/molecules/1hvr.pdb")
    } else {
        root.join("scenes").join(format!("{name}.toml"))
    };
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut h = harness(scene);
    h.step();
    let size = h.state().view_image().size;
    println!("{name}, 1280x800 window ({}x{} px view)", size[0], size[1]);
    if !molecule {
        let point = std::env::var("GSE_EDIT_POINT").unwrap_or_else(|_| "5".into());
        let slider = format!("weight of point {point}");
        measure(&mut h, "weight changed by its slider", &mut |h, k| {
            let w = if k % 2 == 0 { 0.8 } else { 1.0 };
            h.get_by_role_and_label(Role::Slider, &slider)
                .set_value_accesskit(w);
            h.step();
        });
        return;
    }
    measure(&mut h, "threshold changed in the panel", &mut |h, k| {
        let t = if k % 2 == 0 { 0.62 } else { 0.6 };
        h.get_by_role_and_label(Role::SpinButton, "threshold")
            .set_value_accesskit(t);
        h.step();
    });
    // A drag across the middle of the view turns the orbit; the clock runs from the press.
    let centre = egui::pos2(1280.0 - 0.5 * size[0] as f32, 400.0);
    measure(&mut h, "camera turned by a drag", &mut |h, k| {
        let before = h.state().view_scene().camera;
        let step = if k % 2 == 0 { 12.0 } else { -12.0 };
        h.drag_at(centre);
        h.step();
        h.hover_at(centre + egui::vec2(step, 0.0));
        h.step();
        h.drop_at(centre + egui::vec2(step, 0.0));
        // The view submits the new orbit's job at the start of its next frame.
        h.step();
        assert_ne!(
            h.state().view_scene().camera,
            before,
            "the drag turned nothing"
        );
    });
}
