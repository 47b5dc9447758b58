//! Edit latency of the editor in a 1280×800 window: the time from an edit (a weight change
//! through its slider) to the first coarse pass being shown, and to the full-resolution frame.
//! Runs the real app headless through egui_kittest; prints the numbers the README quotes.
//! `grid64` and its point 5 by default; `GSE_EDIT_SCENE=default GSE_EDIT_POINT=1` for another.

use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gse_core::scene::Scene;
use gse_viewer::GseApp;
use std::path::Path;
use std::time::{Duration, Instant};

fn main() {
    let name = std::env::var("GSE_EDIT_SCENE").unwrap_or_else(|_| "grid64".into());
    let point = std::env::var("GSE_EDIT_POINT").unwrap_or_else(|_| "5".into());
    let slider = format!("weight of point {point}");
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenes")
        .join(format!("{name}.toml"));
    let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut h = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_eframe(move |cc| GseApp::new(&cc.egui_ctx, scene, None));
    let wait = |h: &mut Harness<'_, GseApp>, done: &dyn Fn(&GseApp) -> bool| {
        let t = Instant::now();
        while !done(h.state()) {
            h.step();
            assert!(t.elapsed() < Duration::from_secs(60), "no frame in 60 s");
            std::thread::sleep(Duration::from_millis(1));
        }
        t.elapsed()
    };
    wait(&mut h, &|a| a.settled());
    let (mut first, mut full, mut worker_first, mut worker_full) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..8 {
        let w = if k % 2 == 0 { 0.8 } else { 1.0 };
        let start = Instant::now();
        h.get_by_role_and_label(Role::Slider, &slider)
            .set_value_accesskit(w);
        h.step();
        wait(&mut h, &|a| a.timings().0.is_some());
        first.push(start.elapsed());
        wait(&mut h, &|a| a.settled());
        full.push(start.elapsed());
        let (f, l) = h.state().timings();
        worker_first.push(f.unwrap_or_default());
        worker_full.push(l.unwrap_or_default());
    }
    let ms = |v: &[Duration]| {
        let mut v: Vec<f64> = v.iter().map(|d| d.as_secs_f64() * 1e3).collect();
        v.sort_by(f64::total_cmp);
        (v[v.len() / 2], v[v.len() - 1])
    };
    let (fm, fx) = ms(&first);
    let (lm, lx) = ms(&full);
    let (wf, _) = ms(&worker_first);
    let (wl, _) = ms(&worker_full);
    let size = h.state().view_image().size;
    println!(
        "{name}, 1280x800 window ({}x{} px view), {} edits",
        size[0],
        size[1],
        first.len()
    );
    println!("edit -> first coarse pass on screen: median {fm:.1} ms, worst {fx:.1} ms");
    println!("edit -> full-resolution frame:       median {lm:.0} ms, worst {lx:.0} ms");
    println!(
        "of which the render worker took: first pass {wf:.1} ms, full frame {wl:.0} ms (median)"
    );
}
