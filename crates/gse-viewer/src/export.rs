//! Exporting the view to PNG or OpenEXR at a chosen size, on a worker thread, with a progress bar
//! and a cancel button. It uses the same `Renderer` as the view and the `gse` command.

use eframe::egui;
use gse_core::scene::Scene;
use gse_render::output::{write_exr, write_png};
use gse_render::{RenderOptions, Renderer};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::thread::JoinHandle;

struct Running {
    done: Arc<AtomicUsize>,
    total: usize,
    cancel: Arc<AtomicBool>,
    handle: JoinHandle<Result<String, String>>,
}

/// The export controls and the export in flight.
pub struct Export {
    width: u32,
    height: u32,
    path: String,
    running: Option<Running>,
    result: Option<String>,
}

impl Default for Export {
    fn default() -> Export {
        Export {
            width: 1024,
            height: 1024,
            path: "export.png".into(),
            running: None,
            result: None,
        }
    }
}

impl Export {
    /// Whether an export is in flight.
    pub fn running(&self) -> bool {
        self.running.is_some()
    }

    /// Starts exporting `scene` to `path` (PNG, or OpenEXR when the name ends in `.exr`).
    pub fn start(&mut self, scene: &Scene, path: PathBuf) {
        let mut options = RenderOptions::for_scene(scene);
        (options.width, options.height) =
            (self.width.clamp(1, 16_384), self.height.clamp(1, 16_384));
        let renderer = Renderer::new(scene, options);
        let total = renderer.tiles().len();
        let done = Arc::new(AtomicUsize::new(0));
        let cancel = Arc::new(AtomicBool::new(false));
        let (d, c) = (done.clone(), cancel.clone());
        let handle = std::thread::spawn(move || {
            let (image, stats) = renderer
                .render(&|n, _| d.store(n, Ordering::Relaxed), &c)
                .map_err(|e| e.to_string())?;
            let exr = path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
            if exr {
                write_exr(&image, &path)
            } else {
                write_png(&image, &path)
            }
            .map_err(|e| e.to_string())?;
            Ok(format!(
                "exported {} in {:.2} s",
                path.display(),
                stats.time.as_secs_f64()
            ))
        });
        self.running = Some(Running {
            done,
            total,
            cancel,
            handle,
        });
        self.result = None;
    }

    /// The controls: size, file name, the button, and while running a progress bar and cancel.
    pub fn ui(&mut self, ui: &mut egui::Ui, scene: &Scene) {
        if self
            .running
            .as_ref()
            .is_some_and(|r| r.handle.is_finished())
        {
            let r = self.running.take().expect("checked above");
            self.result = Some(match r.handle.join() {
                Ok(Ok(m)) => m,
                Ok(Err(e)) => e,
                Err(_) => "the export thread failed".into(),
            });
        }
        let label = ui.label("Export:");
        ui.add(
            egui::DragValue::new(&mut self.width)
                .range(1..=16_384)
                .prefix("width ")
                .suffix(" px"),
        );
        ui.add(
            egui::DragValue::new(&mut self.height)
                .range(1..=16_384)
                .prefix("height ")
                .suffix(" px"),
        );
        ui.add(egui::TextEdit::singleline(&mut self.path).desired_width(140.0))
            .labelled_by(label.id);
        match &self.running {
            Some(r) => {
                let f = r.done.load(Ordering::Relaxed) as f32 / r.total.max(1) as f32;
                ui.add(
                    egui::ProgressBar::new(f)
                        .desired_width(120.0)
                        .show_percentage(),
                );
                if ui.button("Cancel export").clicked() {
                    r.cancel.store(true, Ordering::Relaxed);
                }
            }
            None => {
                if ui.button("Export").clicked() {
                    self.start(scene, PathBuf::from(&self.path));
                }
            }
        }
        if let Some(m) = &self.result {
            ui.label(m);
        }
    }
}
