//! The eframe app: the 3D view with gravity-point handles, the side panel, the cross-section,
//! files, export and the status bar. Editing state lives in [`Editor`], rendering in
//! [`RenderService`]; this module only lays out and routes input.

mod object_panel;

use crate::editor::Editor;
use crate::export::Export;
use crate::orbit::Orbit;
use crate::render_job::{Job, Message, PASSES, RenderService};
use eframe::egui::{
    self, Color32, ColorImage, Pos2, Rect, Sense, TextureHandle, TextureOptions, Vec2,
};
use glam::DVec3;
use gse_core::scene::Scene;
use gse_render::renderer::TILE;
use gse_render::slice::{Axis, SlicePlane, draw};
use gse_render::{Camera, Tile};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The side of the cross-section image.
const SLICE_SIZE: u32 = 160;

/// What a cross-section image shows: the editor generation, the axis, the offset's bits.
type SliceKey = (u64, Axis, u64);

/// What a confirmation dialog is about.
#[derive(Clone, Debug, PartialEq)]
enum Confirm {
    Quit,
    Open(PathBuf),
}

/// The state of the 3D view's image.
struct View {
    image: ColorImage,
    texture: Option<TextureHandle>,
    /// The pixels changed since the texture was last uploaded, as [x0, y0, x1, y1): uploading
    /// only those keeps each repaint cheap on a software OpenGL while tiles stream in.
    dirty: Option<[usize; 4]>,
    /// The generation shown (and being rendered).
    generation: u64,
    /// What the current job was made from: editor generation, orbit, size.
    submitted: Option<(u64, Orbit, [usize; 2])>,
    pass: Option<usize>,
    tiles_done: usize,
    tiles_total: usize,
    last_frame: Option<Duration>,
    rays_per_second: f64,
    first_pass: Option<Duration>,
}

impl View {
    /// Copies a finished tile's pixels into the image and marks them for upload.
    fn paint_tile(&mut self, tile: Tile, rgb: &[Color32]) {
        let w = self.image.size[0];
        for yy in 0..tile.h {
            let row = (tile.y + yy) as usize * w + tile.x as usize;
            let src = &rgb[(yy * tile.w) as usize..((yy + 1) * tile.w) as usize];
            if let Some(dst) = self.image.pixels.get_mut(row..row + tile.w as usize) {
                dst.copy_from_slice(src);
            }
        }
        let (x, y) = (tile.x as usize, tile.y as usize);
        let rect = [x, y, x + tile.w as usize, y + tile.h as usize];
        self.dirty = Some(match self.dirty {
            Some(d) => [
                d[0].min(rect[0]),
                d[1].min(rect[1]),
                d[2].max(rect[2]),
                d[3].max(rect[3]),
            ],
            None => rect,
        });
    }

    /// Brings the texture up to date: the dirty rectangle only, or the whole image when the
    /// texture is new or of another size.
    fn upload(&mut self, ctx: &egui::Context) {
        let image = &self.image;
        match (&mut self.texture, self.dirty.take()) {
            (Some(t), Some([x0, y0, x1, y1])) if t.size() == image.size => {
                let (x1, y1) = (x1.min(image.size[0]), y1.min(image.size[1]));
                if x0 < x1 && y0 < y1 {
                    let w = image.size[0];
                    let pixels = (y0..y1)
                        .flat_map(|y| image.pixels[y * w + x0..y * w + x1].iter().copied())
                        .collect();
                    let part = ColorImage::new([x1 - x0, y1 - y0], pixels);
                    t.set_partial([x0, y0], part, TextureOptions::NEAREST);
                }
            }
            (Some(t), _) if t.size() != image.size => t.set(image.clone(), TextureOptions::NEAREST),
            (Some(_), _) => {}
            (None, _) => {
                self.texture =
                    Some(ctx.load_texture("render", image.clone(), TextureOptions::NEAREST))
            }
        }
    }
}

/// The GSE editor.
pub struct GseApp {
    /// The editing state (public for tests).
    pub editor: Editor,
    orbit: Orbit,
    service: RenderService,
    view: View,
    slice_axis: Axis,
    slice_at: f64,
    slice_texture: Option<(SliceKey, TextureHandle)>,
    /// The cross-section being drawn on a worker thread, and what it is of.
    slice_job: Option<(SliceKey, std::thread::JoinHandle<Vec<u8>>)>,
    path_text: String,
    export: Export,
    confirm: Option<Confirm>,
    allow_close: bool,
    title: String,
    message: Option<String>,
    /// Print a line per finished frame to stderr (`GSE_VIEWER_LOG=1`), for scripts.
    log: bool,
}

impl GseApp {
    /// The app editing `scene` (from `path`, if it came from a file).
    pub fn new(ctx: &egui::Context, scene: Scene, path: Option<PathBuf>) -> GseApp {
        let repaint = ctx.clone();
        let orbit = Orbit::from_camera(&scene.camera);
        GseApp {
            path_text: path.as_deref().map_or("scene.toml".into(), save_path),
            editor: Editor::new(scene, path),
            orbit,
            service: RenderService::new(move || repaint.request_repaint()),
            view: View {
                image: ColorImage::filled([1, 1], Color32::BLACK),
                texture: None,
                dirty: None,
                generation: 0,
                submitted: None,
                pass: None,
                tiles_done: 0,
                tiles_total: 0,
                last_frame: None,
                rays_per_second: 0.0,
                first_pass: None,
            },
            slice_axis: Axis::Z,
            slice_at: f64::NAN, // the middle of the scene (see `slice_panel`)
            slice_texture: None,
            slice_job: None,
            export: Export::default(),
            confirm: None,
            allow_close: false,
            title: String::new(),
            message: None,
            log: std::env::var_os("GSE_VIEWER_LOG").is_some(),
        }
    }

    /// Whether the image shown is the finished full-resolution render of the current state.
    pub fn settled(&self) -> bool {
        self.view
            .submitted
            .is_some_and(|(g, o, _)| g == self.editor.generation() && o == self.orbit)
            && self.view.pass == Some(PASSES.len() - 1)
    }

    /// Whether the cross-section shown is of the current state.
    pub fn slice_ready(&self) -> bool {
        self.slice_job.is_none()
            && self.slice_texture.as_ref().is_some_and(|(k, _)| {
                *k == (
                    self.editor.generation(),
                    self.slice_axis,
                    self.slice_at.to_bits(),
                )
            })
    }

    /// The image shown in the 3D view (sRGB).
    pub fn view_image(&self) -> &ColorImage {
        &self.view.image
    }

    /// Time from the last change to the first coarse pass, and to the full frame.
    pub fn timings(&self) -> (Option<Duration>, Option<Duration>) {
        (self.view.first_pass, self.view.last_frame)
    }

    /// The scene as the view renders it: the edited scene with the orbit's camera.
    pub fn view_scene(&self) -> Scene {
        let mut s = self.editor.scene().clone();
        s.camera = self.orbit.camera();
        s
    }

    fn submit_if_changed(&mut self, size: [usize; 2]) {
        let key = (self.editor.generation(), self.orbit, size);
        if self.view.submitted == Some(key) || size[0] == 0 || size[1] == 0 {
            return;
        }
        self.view.generation += 1;
        self.view.submitted = Some(key);
        self.view.pass = None;
        self.view.tiles_done = 0;
        self.view.first_pass = None;
        if self.view.image.size != size {
            self.view.image = ColorImage::filled(size, Color32::from_gray(20));
        }
        self.service.submit(Job {
            generation: self.view.generation,
            scene: self.view_scene(),
            width: size[0] as u32,
            height: size[1] as u32,
        });
    }

    fn receive(&mut self) {
        for m in self.service.poll() {
            match m {
                Message::Tile {
                    generation,
                    pass,
                    tile,
                    rgb,
                } if generation == self.view.generation => {
                    self.view.paint_tile(tile, &rgb);
                    if self.view.pass != Some(pass) && pass > self.view.pass.map_or(0, |p| p + 1) {
                        self.view.tiles_done = 0;
                    }
                    self.view.tiles_done += 1;
                }
                Message::PassDone {
                    generation,
                    pass,
                    elapsed,
                    counters,
                } if generation == self.view.generation => {
                    self.view.pass = Some(pass);
                    self.view.tiles_done = if pass + 1 == PASSES.len() {
                        self.view.tiles_total
                    } else {
                        0
                    };
                    if pass == 0 {
                        self.view.first_pass = Some(elapsed);
                    }
                    if pass + 1 == PASSES.len() {
                        self.view.last_frame = Some(elapsed);
                        let rays = (counters.primary_rays + counters.shadow_rays) as f64;
                        self.view.rays_per_second = rays / elapsed.as_secs_f64().max(1e-9);
                        if self.log {
                            let first = self.view.first_pass.unwrap_or_default();
                            eprintln!(
                                "gse-viewer: frame {}x{} done: first pass {:.1} ms, full frame {:.3} s",
                                self.view.image.size[0],
                                self.view.image.size[1],
                                first.as_secs_f64() * 1e3,
                                elapsed.as_secs_f64()
                            );
                        }
                    }
                }
                _ => {} // a stale generation: never shown
            }
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        let (undo, redo) = ctx.input_mut(|i| {
            let redo = i.consume_key(
                egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
                egui::Key::Z,
            );
            let undo = i.consume_key(egui::Modifiers::COMMAND, egui::Key::Z);
            (undo, redo)
        });
        if redo {
            self.editor.redo();
        } else if undo {
            self.editor.undo();
        }
    }

    fn top_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal_wrapped(|ui| {
            let label = ui.label("File:");
            ui.add(egui::TextEdit::singleline(&mut self.path_text).desired_width(220.0))
                .labelled_by(label.id);
            if ui.button("Open").clicked() {
                let path = PathBuf::from(&self.path_text);
                if self.editor.is_dirty() {
                    self.confirm = Some(Confirm::Open(path));
                } else {
                    self.open(path);
                }
            }
            if ui.button("Save").clicked() {
                let path = PathBuf::from(&self.path_text);
                self.message = Some(match self.editor.save(&path) {
                    Ok(()) => format!("saved {}", path.display()),
                    Err(e) => e.to_string(),
                });
            }
            ui.separator();
            if ui
                .add_enabled(self.editor.can_undo(), egui::Button::new("Undo"))
                .clicked()
            {
                self.editor.undo();
            }
            if ui
                .add_enabled(self.editor.can_redo(), egui::Button::new("Redo"))
                .clicked()
            {
                self.editor.redo();
            }
            if ui.button("Reset view").clicked() {
                self.orbit = Orbit::from_camera(&self.editor.scene().camera);
            }
            ui.checkbox(&mut self.orbit.orthographic, "orthographic");
            ui.separator();
            self.export.ui(ui, &self.view_scene());
        });
    }

    fn open(&mut self, path: PathBuf) {
        match self.editor.open(&path) {
            Ok(()) => {
                self.orbit = Orbit::from_camera(&self.editor.scene().camera);
                self.message = Some(format!("opened {}", path.display()));
                self.path_text = save_path(&path);
                self.slice_at = f64::NAN; // the middle of the new scene
            }
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    fn slice_panel(&mut self, ui: &mut egui::Ui) {
        ui.heading("Cross-section");
        ui.horizontal(|ui| {
            for (axis, name) in [(Axis::X, "x"), (Axis::Y, "y"), (Axis::Z, "z")] {
                ui.radio_value(&mut self.slice_axis, axis, name);
            }
        });
        // The offset runs across the window the cross-section shows (it follows the scene: a
        // molecule sits wherever its file put it); outside it, as after opening another
        // scene, it starts again at the middle.
        let window = SlicePlane::around(self.editor.scene(), self.slice_axis, 0.0);
        let middle = match self.slice_axis {
            Axis::X => window.centre.x,
            Axis::Y => window.centre.y,
            Axis::Z => window.centre.z,
        };
        let range = middle - window.half..=middle + window.half;
        if !range.contains(&self.slice_at) {
            self.slice_at = middle;
        }
        ui.add(egui::Slider::new(&mut self.slice_at, range).text("offset"));
        let key = (
            self.editor.generation(),
            self.slice_axis,
            self.slice_at.to_bits(),
        );
        // Drawn off the UI thread (it evaluates F at every pixel); the last one stays shown
        // until the new one is ready.
        if self
            .slice_job
            .as_ref()
            .is_some_and(|(_, j)| j.is_finished())
        {
            let (k, job) = self.slice_job.take().expect("checked above");
            if let Ok(rgb) = job.join() {
                let image = ColorImage::from_rgb([SLICE_SIZE as usize; 2], &rgb);
                self.slice_texture = Some((
                    k,
                    ui.ctx()
                        .load_texture("slice", image, TextureOptions::LINEAR),
                ));
            }
        }
        let shown = self.slice_texture.as_ref().map(|(k, _)| *k);
        if shown != Some(key) && self.slice_job.is_none() {
            let scene = self.editor.scene().clone();
            let (axis, at) = (self.slice_axis, self.slice_at);
            let ctx = ui.ctx().clone();
            self.slice_job = Some((
                key,
                std::thread::spawn(move || {
                    let plane = SlicePlane::around(&scene, axis, at);
                    let rgb = draw(&scene, &plane, SLICE_SIZE);
                    ctx.request_repaint();
                    rgb
                }),
            ));
        }
        if let Some((_, tex)) = &self.slice_texture {
            let side = ui.available_width().min(320.0);
            ui.image((tex.id(), Vec2::splat(side)));
        }
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let pass = match self.view.pass {
                Some(p) if p + 1 == PASSES.len() => "done".to_string(),
                Some(p) => format!("pass {}/{}", p + 2, PASSES.len()),
                None => format!("pass 1/{}", PASSES.len()),
            };
            ui.label(pass);
            ui.separator();
            ui.label(format!(
                "tiles {}/{}",
                self.view.tiles_done, self.view.tiles_total
            ));
            ui.separator();
            if let Some(t) = self.view.first_pass {
                ui.label(format!("first pass {:.0} ms", t.as_secs_f64() * 1e3));
                ui.separator();
            }
            if let Some(t) = self.view.last_frame {
                ui.label(format!("last full frame {:.2} s", t.as_secs_f64()));
                ui.separator();
            }
            ui.label(format!("{:.0} rays/s", self.view.rays_per_second));
            if let Some(m) = &self.message {
                ui.separator();
                ui.label(m);
            }
        });
    }

    fn view_3d(&mut self, ui: &mut egui::Ui) {
        let ppp = ui.ctx().pixels_per_point();
        let size = ui.available_size();
        let px = [
            (size.x * ppp).round().max(1.0) as usize,
            (size.y * ppp).round().max(1.0) as usize,
        ];
        self.submit_if_changed(px);
        self.view.tiles_total = px[0].div_ceil(TILE as usize) * px[1].div_ceil(TILE as usize);
        let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
        self.view.upload(ui.ctx());
        if let Some(t) = &self.view.texture {
            ui.painter().image(
                t.id(),
                rect,
                Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                Color32::WHITE,
            );
        }
        // Orbit, pan, zoom on the background.
        let shift = ui.input(|i| i.modifiers.shift);
        if response.dragged_by(egui::PointerButton::Middle)
            || (shift && response.dragged_by(egui::PointerButton::Primary))
        {
            let d = response.drag_delta() * ppp;
            self.orbit.pan(f64::from(d.x), f64::from(d.y), px[1] as f64);
        } else if response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta();
            self.orbit.rotate(f64::from(d.x), f64::from(d.y));
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.orbit.zoom(f64::from(scroll));
            }
        }
        if response.clicked() {
            self.editor.selected = None;
        }
        self.handles(ui, rect, px, ppp);
    }

    /// Gravity points as handles: area ∝ |φ|, red for φ > 0, blue for φ < 0 (the paper's fig. 2).
    fn handles(&mut self, ui: &mut egui::Ui, rect: Rect, px: [usize; 2], ppp: f32) {
        let Some(model) = self.editor.model().cloned() else {
            return;
        };
        let camera = Camera::new(&self.orbit.camera(), px[0] as u32, px[1] as u32);
        let forward = camera.forward();
        let right = forward.cross(DVec3::Y).normalize_or(DVec3::X);
        let up = right.cross(forward);
        for (i, p) in model.points().iter().enumerate() {
            let Some((x, y)) = camera.project(p.position()) else {
                continue;
            };
            let centre = rect.min + Vec2::new(x as f32 / ppp, y as f32 / ppp);
            if !rect.expand(20.0).contains(centre) {
                continue;
            }
            let radius = 3.0 + 7.0 * (p.weight().abs() as f32).sqrt();
            let id = ui.scope_id().with(("gravity point", i));
            let r = ui.interact(
                Rect::from_center_size(centre, Vec2::splat(2.0 * radius + 4.0)),
                id,
                Sense::click_and_drag(),
            );
            r.widget_info(|| {
                egui::WidgetInfo::labeled(egui::Role::Button, true, format!("gravity point {i}"))
            });
            if r.clicked() || r.drag_started() {
                self.editor.selected = Some(i);
            }
            if r.drag_started() {
                self.editor.begin_drag();
            }
            if r.dragged() {
                // Move in the plane facing the camera, so the point stays under the cursor.
                let per_pixel = if self.orbit.orthographic {
                    self.orbit.world_per_pixel(px[1] as f64)
                } else {
                    let depth = (p.position() - camera.eye()).dot(forward);
                    2.0 * depth * (self.orbit.fov.to_radians() * 0.5).tan() / px[1] as f64
                };
                let d = r.drag_delta() * ppp;
                let pos = p.position() + (right * f64::from(d.x) - up * f64::from(d.y)) * per_pixel;
                self.editor.move_point(i, pos, false);
            }
            let colour = if p.weight() >= 0.0 {
                Color32::from_rgb(220, 30, 30)
            } else {
                Color32::from_rgb(40, 70, 230)
            };
            let selected = self.editor.selected == Some(i);
            ui.painter().circle(
                centre,
                radius,
                colour,
                egui::Stroke::new(if selected { 2.5 } else { 1.0 }, Color32::WHITE),
            );
        }
    }

    fn dialogs(&mut self, ctx: &egui::Context) {
        let Some(c) = self.confirm.clone() else {
            return;
        };
        let text = match &c {
            Confirm::Quit => "Quit and lose the unsaved changes?",
            Confirm::Open(_) => "Open another scene and lose the unsaved changes?",
        };
        egui::Modal::new(egui::Id::unique("confirm")).show(ctx, |ui| {
            ui.label(text);
            ui.horizontal(|ui| {
                if ui.button("Discard changes").clicked() {
                    self.confirm = None;
                    match c {
                        Confirm::Quit => {
                            self.allow_close = true;
                            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
                        }
                        Confirm::Open(p) => self.open(p),
                    }
                }
                if ui.button("Cancel").clicked() {
                    self.confirm = None;
                }
            });
        });
    }
}

/// Where saving a scene opened from `path` goes: the file itself, or for a molecule file a new
/// scene beside it that refers to it.
fn save_path(path: &Path) -> String {
    if gse_core::scene::is_molecule_file(path) {
        path.with_extension("toml").display().to_string()
    } else {
        path.display().to_string()
    }
}

impl eframe::App for GseApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.receive();
        self.shortcuts(&ctx);
        if ctx.input(|i| i.viewport().close_requested())
            && self.editor.is_dirty()
            && !self.allow_close
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.confirm = Some(Confirm::Quit);
        }
        egui::Panel::top("files").show(ui, |ui| self.top_bar(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::left("model")
            .default_size(330.0)
            .show(ui, |ui| self.side_panel(ui));
        egui::Panel::right("slice")
            .exact_size(250.0)
            .show(ui, |ui| self.slice_panel(ui));
        egui::CentralPanel::default().show(ui, |ui| self.view_3d(ui));
        self.dialogs(&ctx);
        let title = self.editor.title();
        if title != self.title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
        if !self.settled() || self.export.running() || self.slice_job.is_some() {
            ctx.request_repaint_after(Duration::from_millis(30));
        }
    }
}
