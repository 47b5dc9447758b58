//! `gse`: render GSE scenes headless, draw cross-sections, check scene files.

use clap::{Parser, Subcommand};
use gse_core::AnyField;
use gse_core::scene::Scene;
use gse_render::output::{write_exr, write_png, write_rgb8_png};
use gse_render::slice::{Axis, SlicePlane, draw};
use gse_render::world::Region;
use gse_render::{RenderOptions, Renderer, SolverKind};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

#[derive(Parser)]
#[command(
    name = "gse",
    version,
    about = "Robust interval ray tracing of Generalized Sphere Equation models"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to PNG (and optionally OpenEXR with depth, normal and enclosure layers).
    Render {
        /// The scene file (TOML).
        scene: PathBuf,
        /// The PNG to write (default: the scene's name with .png, in the current folder).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Also write an OpenEXR file.
        #[arg(long)]
        exr: Option<PathBuf>,
        /// Image size as WIDTHxHEIGHT (default: the scene's).
        #[arg(long, value_parser = parse_size)]
        size: Option<(u32, u32)>,
        /// The root finder: interval (robust, the default), blinn or march (for comparison).
        #[arg(long, default_value = "interval")]
        solver: SolverKind,
        /// The march solver's step, as a fraction of the scene's bounding radius.
        #[arg(long, default_value_t = SolverKind::DEFAULT_MARCH_STEP, allow_negative_numbers = true)]
        march_step: f64,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Skip shadow rays.
        #[arg(long)]
        no_shadows: bool,
        /// Print the work counters: rays, enclosures, refinement steps, time, rays per second.
        #[arg(long)]
        stats: bool,
        /// The most enclosures and refinement steps one search along one ray may take; a search
        /// that reaches it is counted and drawn as an uncertified hit.
        #[arg(long, default_value_t = RenderOptions::DEFAULT_WORK_CAP)]
        work_cap: u64,
    },
    /// Draw a cross-section: inside filled, the F = 0 contour, gravity points as red/blue dots.
    Slice {
        /// The scene file (TOML).
        scene: PathBuf,
        /// The plane's normal axis.
        #[arg(long, default_value = "z")]
        axis: Axis,
        /// The plane's offset along the axis.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        at: f64,
        /// The PNG to write.
        #[arg(short, long)]
        output: PathBuf,
        /// The image side in pixels.
        #[arg(long, default_value_t = 512)]
        size: u32,
    },
    /// Validate a scene and print a summary.
    Check {
        /// The scene file (TOML).
        scene: PathBuf,
    },
}

/// The most worker threads `--threads` may ask for.
const MAX_THREADS: usize = 1024;

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s:?} is not WIDTHxHEIGHT (e.g. 640x480)"))?;
    let side = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| (1..=gse_core::scene::MAX_IMAGE_SIDE).contains(&n))
            .ok_or_else(|| {
                format!(
                    "{v:?} is not a side in 1..={}",
                    gse_core::scene::MAX_IMAGE_SIDE
                )
            })
    };
    let (w, h) = (side(w)?, side(h)?);
    if u64::from(w) * u64::from(h) > gse_core::scene::MAX_IMAGE_PIXELS {
        return Err(format!(
            "{w}x{h} is more than the {} pixels allowed",
            gse_core::scene::MAX_IMAGE_PIXELS
        ));
    }
    Ok((w, h))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render {
            scene,
            output,
            exr,
            size,
            solver,
            march_step,
            threads,
            no_shadows,
            stats,
            work_cap,
        } => {
            let solver = match solver {
                SolverKind::March { .. } => SolverKind::March { step: march_step },
                s => s,
            };
            render(
                &scene,
                output,
                exr,
                size,
                solver,
                threads,
                !no_shadows,
                stats,
                work_cap,
            )
        }
        Command::Slice {
            scene,
            axis,
            at,
            output,
            size,
        } => slice(&scene, axis, at, &output, size),
        Command::Check { scene } => check(&scene),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn render(
    path: &Path,
    output: Option<PathBuf>,
    exr: Option<PathBuf>,
    size: Option<(u32, u32)>,
    solver: SolverKind,
    threads: Option<usize>,
    shadows: bool,
    stats: bool,
    work_cap: u64,
) -> Result<(), String> {
    if work_cap == 0 {
        return Err("--work-cap must be at least 1".into());
    }
    if let SolverKind::March { step } = solver
        && !(step.is_finite() && step > 0.0)
    {
        return Err(format!("--march-step {step} must be a positive number"));
    }
    if let Some(n) = threads
        && !(1..=MAX_THREADS).contains(&n)
    {
        return Err(format!("--threads {n} must lie in 1..={MAX_THREADS}"));
    }
    let scene = Scene::load(path).map_err(|e| e.to_string())?;
    let mut options = RenderOptions::for_scene(&scene);
    if let Some((w, h)) = size {
        (options.width, options.height) = (w, h);
    }
    options.solver = solver;
    options.threads = threads;
    options.shadows = shadows;
    options.work_cap = work_cap;
    let png = output.unwrap_or_else(|| {
        let stem = path
            .file_stem()
            .map_or("render".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from(format!("{stem}.png"))
    });
    let renderer = Renderer::new(&scene, options);
    for (i, o) in renderer.world().objects().iter().enumerate() {
        if let Region::Assumed(ball) = &o.region {
            eprintln!("warning: object {i}: {}", assumed_warning(ball));
        }
    }
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::new(renderer.tiles().len() as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} tiles, {eta} left",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar
    });
    let progress = |done: usize, _total: usize| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    };
    let (image, render_stats) = renderer
        .render(&progress, &AtomicBool::new(false))
        .map_err(|e| e.to_string())?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    write_png(&image, &png).map_err(|e| e.to_string())?;
    if let Some(exr) = &exr {
        write_exr(&image, exr).map_err(|e| e.to_string())?;
    }
    let capped = render_stats.counters.capped;
    if capped > 0 {
        eprintln!(
            "warning: {capped} searches reached the work cap of {} enclosures and refinement \
             steps; their pixels are drawn as uncertified hits",
            options.work_cap
        );
    }
    if stats {
        println!(
            "scene             {}\nsize              {}x{}\nsolver            {}\nthreads           {}",
            path.display(),
            options.width,
            options.height,
            solver,
            threads.map_or("all".into(), |n| n.to_string())
        );
        println!("{}", render_stats.report());
    }
    Ok(())
}

/// What `gse check` and `gse render` say of an object whose surface has no proven bound.
fn assumed_warning(ball: &gse_core::Ball) -> String {
    format!(
        "no provable bound (the weights balance far away): its surface is searched only within \
         radius {:.3} of {:?}, and nothing outside that ball is drawn",
        ball.radius,
        ball.centre.to_array()
    )
}

fn slice(path: &Path, axis: Axis, at: f64, output: &Path, size: u32) -> Result<(), String> {
    if !(16..=8192).contains(&size) {
        return Err(format!("--size {size} must lie in 16..=8192"));
    }
    if !at.is_finite() {
        return Err(format!("--at {at} must be a finite number"));
    }
    let scene = Scene::load(path).map_err(|e| e.to_string())?;
    let plane = SlicePlane::around(&scene, axis, at);
    let rgb = draw(&scene, &plane, size);
    write_rgb8_png(&rgb, size, size, output).map_err(|e| e.to_string())
}

fn check(path: &Path) -> Result<(), String> {
    let scene = Scene::load(path).map_err(|e| e.to_string())?;
    println!("{}: ok", path.display());
    println!(
        "  image {}x{}, {} light(s), {} material(s)",
        scene.image.width(),
        scene.image.height(),
        scene.lights.len(),
        scene.materials.len()
    );
    for (i, o) in scene.objects.iter().enumerate() {
        let name = o.name.as_deref().unwrap_or("-");
        let what = match &o.field {
            AnyField::Gse(m) => {
                let neg = m.points().iter().filter(|p| p.weight() < 0.0).count();
                format!(
                    "gse, {} gravity points ({neg} negative), d = {}, shape {}{}, bump {}",
                    m.points().len(),
                    m.size(),
                    m.shape().family().name(),
                    m.shape()
                        .param()
                        .map_or(String::new(), |p| format!(" ({p})")),
                    match m.bump() {
                        gse_core::BumpFn::None => "none".to_string(),
                        gse_core::BumpFn::Ripple(r) =>
                            format!("ripple a = {}, λ = {}", r.amplitude(), r.wavelength()),
                    }
                )
            }
            AnyField::Blinn(m) => format!(
                "blinn, {} atoms, threshold {}",
                m.atoms().len(),
                m.threshold()
            ),
            AnyField::Soft(m) => format!(
                "soft, {} atoms, threshold {}",
                m.atoms().len(),
                m.threshold()
            ),
            AnyField::Blob(m) => format!(
                "blob (POV-Ray's), {} atoms, threshold {}",
                m.atoms().len(),
                m.threshold()
            ),
        };
        let bound = match Region::of(&o.field) {
            Region::Proven(b) => {
                let ball = b.enclosing_ball();
                let (least, most) = b.balls().iter().fold((f64::INFINITY, 0.0f64), |(l, m), b| {
                    (l.min(b.radius), m.max(b.radius))
                });
                let sums = b.cell_sums().map_or(String::new(), |s| {
                    format!(
                        " (cells: {} active set(s) of {:.1} terms on average, {:.1} MB)",
                        s.groups(),
                        s.active_terms() as f64 / s.groups().max(1) as f64,
                        s.bytes() as f64 / 1e6
                    )
                });
                format!(
                    "bounded by {} ball(s) of radius {least:.3} to {most:.3}{sums}, within radius \
                     {:.3} of {:?}",
                    b.balls().len(),
                    ball.radius,
                    ball.centre.to_array()
                )
            }
            Region::Assumed(ball) => assumed_warning(&ball),
        };
        let root = gse_core::RootFn::of(&o.field).kind();
        println!("  object {i} ({name}): {what}; {bound}; searched through {root}");
        if let Some(m) = &o.source {
            let counts: Vec<String> = m.counts.iter().map(|(e, n)| format!("{e} {n}")).collect();
            let sel = &m.selection;
            let left_out: Vec<&str> = [
                (!sel.hydrogens, "hydrogens"),
                (!sel.waters, "waters"),
                (!sel.ligands, "ligands"),
            ]
            .into_iter()
            .filter_map(|(out, what)| out.then_some(what))
            .collect();
            println!(
                "    from {} ({} records, model {}; left out: {}): {} atoms: {}",
                m.pdb,
                m.records,
                sel.model.map_or("first".to_string(), |n| n.to_string()),
                if left_out.is_empty() {
                    "none".to_string()
                } else {
                    left_out.join(", ")
                },
                o.field.len(),
                counts.join(", ")
            );
        }
    }
    Ok(())
}
