//! Progressive rendering on worker threads. The UI submits a job for every change (scene, view,
//! size); the worker renders it in passes — one sample per 16×16 block, then per 4×4 block (both
//! without shadows), then every pixel with shadows — sending tiles back as they finish. A new job cancels the one in flight at once
//! (its flag is checked every tile row), and every tile carries its job's generation so that the
//! UI never shows a tile of a stale image. The UI thread never waits on a render.

use eframe::egui::Color32;
use gse_core::scene::Scene;
use gse_render::shade::linear_to_srgb8;
use gse_render::{Counters, RenderOptions, Renderer, SolverKind, Tile, TileResult};
use rayon::prelude::*;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::time::{Duration, Instant};

/// The block sizes of the passes, coarse to full resolution.
pub const PASSES: [u32; 3] = [16, 4, 1];

/// What to render.
#[derive(Clone)]
pub struct Job {
    /// Tags everything sent back for this job.
    pub generation: u64,
    /// The scene, with the view's camera.
    pub scene: Scene,
    /// Size in pixels.
    pub width: u32,
    /// Size in pixels.
    pub height: u32,
}

/// What the worker sends back.
pub enum Message {
    /// A finished tile of pass `pass` (an index into [`PASSES`]), already in sRGB.
    Tile {
        /// The job.
        generation: u64,
        /// The pass.
        pass: usize,
        /// Where it goes.
        tile: Tile,
        /// Its pixels, row-major within the tile.
        rgb: Vec<Color32>,
    },
    /// Pass `pass` is complete.
    PassDone {
        /// The job.
        generation: u64,
        /// The pass.
        pass: usize,
        /// Time since the job was taken up.
        elapsed: Duration,
        /// The pass's work.
        counters: Counters,
    },
}

/// The handle the UI keeps: submit jobs, poll messages.
pub struct RenderService {
    jobs: Sender<(Job, Arc<AtomicBool>)>,
    messages: Receiver<Message>,
    cancel: Arc<AtomicBool>,
}

impl RenderService {
    /// Starts the worker; `wake` is called whenever a message is ready (to request a repaint).
    pub fn new(wake: impl Fn() + Send + Sync + 'static) -> RenderService {
        let (jobs, job_rx) = channel::<(Job, Arc<AtomicBool>)>();
        let (msg_tx, messages) = channel();
        let wake = Arc::new(wake);
        std::thread::Builder::new()
            .name("gse-render".into())
            .spawn(move || worker(job_rx, msg_tx, wake))
            .expect("the render thread starts");
        RenderService {
            jobs,
            messages,
            cancel: Arc::new(AtomicBool::new(false)),
        }
    }

    /// Renders `job`, cancelling the job in flight.
    pub fn submit(&mut self, job: Job) {
        self.cancel.store(true, Ordering::Relaxed);
        self.cancel = Arc::new(AtomicBool::new(false));
        // The worker outlives the service only if sending fails, which means it is gone.
        let _ = self.jobs.send((job, self.cancel.clone()));
    }

    /// The messages that have arrived.
    pub fn poll(&self) -> Vec<Message> {
        self.messages.try_iter().collect()
    }
}

impl Drop for RenderService {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

/// A tile's pixels in sRGB, converted here on the worker rather than on the UI thread; a coarse
/// pass repeats each sample over its block, so equal neighbours reuse one conversion.
fn to_srgb(r: &TileResult) -> Vec<Color32> {
    let mut last: Option<([f32; 4], Color32)> = None;
    r.pixels
        .iter()
        .map(|p| match last {
            Some((rgba, c)) if rgba == p.rgba => c,
            _ => {
                let [red, green, blue] = [0, 1, 2].map(|k| linear_to_srgb8(p.rgba[k]));
                let c = Color32::from_rgb(red, green, blue);
                last = Some((p.rgba, c));
                c
            }
        })
        .collect()
}

/// Wakes the UI, at most every few milliseconds for tiles: a wake takes the UI context's lock,
/// and one per tile would make the workers wait on the UI thread's frame.
struct Waker {
    wake: Arc<dyn Fn() + Send + Sync>,
    start: Instant,
    last: AtomicU64,
}

impl Waker {
    const INTERVAL_MICROS: u64 = 16_000;

    fn wake(&self) {
        (self.wake)();
    }

    fn maybe_wake(&self) {
        let now = self.start.elapsed().as_micros() as u64;
        let last = self.last.load(Ordering::Relaxed);
        if now.saturating_sub(last) >= Self::INTERVAL_MICROS
            && self
                .last
                .compare_exchange(last, now, Ordering::Relaxed, Ordering::Relaxed)
                .is_ok()
        {
            (self.wake)();
        }
    }
}

fn worker(
    jobs: Receiver<(Job, Arc<AtomicBool>)>,
    out: Sender<Message>,
    wake: Arc<dyn Fn() + Send + Sync>,
) {
    let waker = Waker {
        wake,
        start: Instant::now(),
        last: AtomicU64::new(0),
    };
    while let Ok(mut next) = jobs.recv() {
        // Only the newest job matters.
        while let Ok(newer) = jobs.try_recv() {
            next = newer;
        }
        let (job, cancel) = next;
        let start = Instant::now();
        // The coarse passes skip shadow rays: they are there to follow the edit at once; the
        // full-resolution pass is the finished image.
        let full = Renderer::new(
            &job.scene,
            RenderOptions {
                width: job.width,
                height: job.height,
                solver: SolverKind::Interval,
                shadows: true,
                threads: None,
                work_cap: RenderOptions::DEFAULT_WORK_CAP,
            },
        );
        let quick = full.with_shadows(false);
        let tiles = full.tiles();
        for (pass, &step) in PASSES.iter().enumerate() {
            let renderer = if step == 1 { &full } else { &quick };
            let results: Vec<Option<Counters>> = tiles
                .par_iter()
                .map(|&t| {
                    let r = renderer.render_tile(t, step, &cancel).ok()?;
                    let counters = r.counters;
                    let rgb = to_srgb(&r);
                    out.send(Message::Tile {
                        generation: job.generation,
                        pass,
                        tile: r.tile,
                        rgb,
                    })
                    .ok()?;
                    waker.maybe_wake();
                    Some(counters)
                })
                .collect();
            if cancel.load(Ordering::Relaxed) || results.iter().any(Option::is_none) {
                break;
            }
            let mut counters = Counters::default();
            for c in results.into_iter().flatten() {
                counters += c;
            }
            if out
                .send(Message::PassDone {
                    generation: job.generation,
                    pass,
                    elapsed: start.elapsed(),
                    counters,
                })
                .is_err()
            {
                return;
            }
            waker.wake();
        }
    }
}
