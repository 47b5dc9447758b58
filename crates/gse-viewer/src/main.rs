//! `gse-viewer [SCENE]`: the GSE editor. Without a scene it opens the bundled default model.

use eframe::egui;
use gse_core::scene::Scene;
use gse_viewer::{DEFAULT_SCENE, GseApp};
use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let arg = std::env::args_os().nth(1).map(PathBuf::from);
    let loaded = match &arg {
        Some(p) => Scene::load(p),
        None => Scene::parse(DEFAULT_SCENE, "default.toml".as_ref()),
    };
    let scene = match loaded {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Glow,
        viewport: egui::ViewportBuilder::default()
            .with_inner_size([1280.0, 800.0])
            .with_title("GSE"),
        ..Default::default()
    };
    let result = eframe::run_native(
        "GSE",
        options,
        Box::new(move |cc| Ok(Box::new(GseApp::new(&cc.egui_ctx, scene, arg)))),
    );
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: the window could not be opened: {e}");
            ExitCode::FAILURE
        }
    }
}
