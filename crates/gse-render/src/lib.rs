//! # gse-render
//!
//! Everything from a scene to pixels: the pinhole [`Camera`], the root finders behind one
//! [`Solver`] trait, shading with hard shadows, tiles over threads, the [`Framebuffer`] and its
//! writers (PNG, OpenEXR with depth, normal and enclosure-count layers), cross-section images, and
//! the `gse` command. It sits on `gse-core` and under `gse-viewer`; the viewer and the command
//! call the same [`Renderer`].
//!
//! ```no_run
//! use gse_core::scene::Scene;
//! use gse_render::{RenderOptions, Renderer};
//! use std::sync::atomic::AtomicBool;
//!
//! let scene = Scene::load("scenes/default.toml".as_ref())?;
//! let renderer = Renderer::new(&scene, RenderOptions::for_scene(&scene));
//! let (image, stats) = renderer.render(&|_, _| {}, &AtomicBool::new(false))?;
//! gse_render::output::write_png(&image, "default.png".as_ref())?;
//! println!("{}", stats.report());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod camera;
pub mod counters;
pub mod depth_cull;
pub mod framebuffer;
pub mod output;
pub mod renderer;
pub mod shade;
pub mod slice;
pub mod solver;
#[cfg(test)]
mod test_scenes;
pub mod world;

pub use camera::Camera;
pub use counters::{Counters, RenderStats};
pub use framebuffer::{Framebuffer, Pixel};
pub use renderer::{Cancelled, RenderOptions, Renderer, Tile, TileResult};
pub use solver::{EndMemo, Query, Solver, SolverKind};
