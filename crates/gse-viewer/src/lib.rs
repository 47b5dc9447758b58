//! # gse-viewer
//!
//! The GSE desktop editor (eframe/egui, glow backend): open a scene or a molecule file, move,
//! add and reweight gravity points or change a molecule's threshold, strength and colouring, and
//! watch the image refine tile by tile; look at a cross-section as the paper does; save the
//! scene and export images. It sits on top of `gse-render` and uses its
//! `Renderer` for every pixel it shows — there is no second ray tracer.
//!
//! - [`editor`]: the editing state (scene, selection, undo history, unsaved changes), validated
//!   by the model types' own constructors.
//! - [`render_job`]: progressive rendering on worker threads, cancelled by every change.
//! - [`orbit`]: the orbit camera.
//! - [`app`]: the eframe app that lays it all out (its side panel in `app/object_panel.rs`).

pub mod app;
pub mod editor;
pub mod export;
pub mod history;
pub mod orbit;
pub mod render_job;

pub use app::GseApp;

/// The model shown when the viewer starts without a scene: `scenes/default.toml`, built in.
pub const DEFAULT_SCENE: &str = include_str!("../../../scenes/default.toml");
