//! The `Renderer`: camera rays per tile, scheduled over threads with rayon, shaded, counted.
//! One path for every use: the `gse` command, the viewer and the tests all call this.
//!
//! Each pixel depends only on the scene, so tiles may finish in any order and on any thread:
//! the image is the same whatever the thread count, and so are the counters (each tile counts
//! on its own and tiles are summed in order).

use crate::camera::Camera;
use crate::counters::{Counters, RenderStats};
use crate::framebuffer::{Framebuffer, Pixel};
use crate::shade::{Surface, shade, shadow_ray};
use crate::solver::{Query, Solver, SolverKind};
use crate::world::{Hit, Scratch, World};
use gse_core::beam::Cone;
use gse_core::scene::{Light, Scene};
use gse_core::{Pencil, Ray};
use gse_interval::Interval;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width (defaults to the scene's).
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The root finder.
    pub solver: SolverKind,
    /// Whether to trace shadow rays.
    pub shadows: bool,
    /// Worker threads (`None`: all cores).
    pub threads: Option<usize>,
    /// The most enclosures and refinement steps one search along one ray may take (see
    /// [`crate::solver`]); searches that reach it are counted in [`Counters::capped`].
    pub work_cap: u64,
}

impl RenderOptions {
    /// The default work cap: far above what any ray of the bundled scenes takes (a few hundred
    /// at most), low enough that a pathological ray costs a fraction of a second.
    pub const DEFAULT_WORK_CAP: u64 = 200_000;

    /// The scene's own image size, the interval solver, shadows on, all cores.
    pub fn for_scene(scene: &Scene) -> RenderOptions {
        RenderOptions {
            width: scene.image.width(),
            height: scene.image.height(),
            solver: SolverKind::Interval,
            shadows: true,
            threads: None,
            work_cap: RenderOptions::DEFAULT_WORK_CAP,
        }
    }
}

/// A render was stopped before it finished.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cancelled;

impl std::fmt::Display for Cancelled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the render was cancelled")
    }
}

impl std::error::Error for Cancelled {}

/// A rectangle of pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width.
    pub w: u32,
    /// Height.
    pub h: u32,
}

/// The side of a tile.
pub const TILE: u32 = 16;

/// The side in pixels of the parts of a tile whose primary rays' depths are cut apart
/// ([`World::cut_depths`]).
const PART: u32 = 8;

/// The part of `tile` that holds its pixel (`bx`, `by`), row by row.
fn part_of(tile: Tile, bx: u32, by: u32) -> usize {
    ((by / PART) * tile.w.div_ceil(PART) + bx / PART) as usize
}

/// The pixels of one tile, rendered.
#[derive(Clone, Debug)]
pub struct TileResult {
    /// Which tile.
    pub tile: Tile,
    /// Its pixels, row-major within the tile.
    pub pixels: Vec<Pixel>,
    /// The work it took.
    pub counters: Counters,
}

/// A traced primary ray, before it is shaded: its hit and the surface there, and the
/// enclosures it took.
struct Primary {
    hit: Option<(Hit, Surface)>,
    enclosures: u64,
}

/// Renders a scene. See the module docs.
pub struct Renderer {
    world: World,
    lights: Vec<Light>,
    background: [f64; 3],
    camera: Camera,
    solver: Box<dyn Solver>,
    options: RenderOptions,
}

impl Renderer {
    /// A renderer for `scene` with `options`.
    pub fn new(scene: &Scene, options: RenderOptions) -> Renderer {
        let world = World::for_solver(scene, options.solver);
        let solver = options.solver.build(world.scale(), options.work_cap);
        Renderer {
            camera: Camera::new(&scene.camera, options.width, options.height),
            lights: scene.lights.clone(),
            background: scene.image.background(),
            world,
            solver,
            options,
        }
    }

    /// This renderer with shadow rays on or off, reusing its resolved objects and bounds (which
    /// take a while to prove for models with many points): what coarse passes use.
    pub fn with_shadows(&self, shadows: bool) -> Renderer {
        Renderer {
            camera: self.camera,
            lights: self.lights.clone(),
            background: self.background,
            world: self.world.clone(),
            solver: self
                .options
                .solver
                .build(self.world.scale(), self.options.work_cap),
            options: RenderOptions {
                shadows,
                ..self.options
            },
        }
    }

    /// The camera rays come from.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The options.
    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    /// The scene as traced.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The tiles covering the image, in reading order.
    pub fn tiles(&self) -> Vec<Tile> {
        let (w, h) = (self.options.width, self.options.height);
        (0..h.div_ceil(TILE))
            .flat_map(|ty| {
                (0..w.div_ceil(TILE)).map(move |tx| {
                    let (x, y) = (tx * TILE, ty * TILE);
                    Tile {
                        x,
                        y,
                        w: TILE.min(w - x),
                        h: TILE.min(h - y),
                    }
                })
            })
            .collect()
    }

    /// Traces and shades the ray through image position (`x`, `y`) (pixel units).
    pub fn sample(&self, x: f64, y: f64, c: &mut Counters, scratch: &mut Scratch) -> Pixel {
        let primary = self.primary(&self.camera.ray(x, y), c, scratch);
        self.finish(&primary, c, scratch)
    }

    /// Traces a primary ray: where it meets a surface, with the normal there.
    fn primary(&self, ray: &Ray, c: &mut Counters, scratch: &mut Scratch) -> Primary {
        c.primary_rays += 1;
        let before = c.enclosures;
        let range = Interval::new(0.0, f64::INFINITY).unwrap_or(Interval::ENTIRE);
        let hit = self
            .world
            .trace(self.solver.as_ref(), ray, range, Query::First, c, scratch)
            .map(|hit| {
                c.hits += 1;
                c.uncertified += u64::from(!hit.certified);
                let n = self.world.normal(hit.object, ray.at(hit.t), -ray.dir);
                (hit, Surface::on_ray(hit.object, ray, hit.t, n))
            });
        Primary {
            hit,
            enclosures: c.enclosures - before,
        }
    }

    /// Shades a traced primary ray into its pixel.
    fn finish(&self, primary: &Primary, c: &mut Counters, scratch: &mut Scratch) -> Pixel {
        let before = c.enclosures;
        let Some((hit, surface)) = primary.hit else {
            let mut p = Pixel::background(self.background);
            p.enclosures = primary.enclosures.min(u64::from(u32::MAX)) as u32;
            return p;
        };
        let rgb = shade(
            &self.world,
            self.solver.as_ref(),
            &self.lights,
            self.options.shadows,
            &surface,
            c,
            scratch,
        );
        let enclosures = primary.enclosures + (c.enclosures - before);
        Pixel {
            rgba: [rgb[0] as f32, rgb[1] as f32, rgb[2] as f32, 1.0],
            depth: hit.t as f32,
            normal: surface.normal.as_vec3().to_array(),
            enclosures: enclosures.min(u64::from(u32::MAX)) as u32,
            uncertified: !hit.certified,
        }
    }

    /// The cones of a tile's shadow rays, one per light that some of its hits face. (Their
    /// depths are not cut by slabs ([`World::cut_depths`]): the rays' origins spread over the
    /// tile's hits, so the slabs are wide, and with them `blinn-molecule`, `soft-objects` and
    /// `default` took 1 to 3 % more instructions, `pov-blob` 2 % fewer.)
    fn shadow_cones(&self, hits: &[(usize, Primary)]) -> Vec<Cone> {
        let (mut origins, mut dirs) = (Vec::new(), Vec::new());
        self.lights
            .iter()
            .filter_map(|light| {
                origins.clear();
                dirs.clear();
                for (_, s) in hits.iter().filter_map(|(_, p)| p.hit.as_ref()) {
                    if let Some((ray, _)) = shadow_ray(&self.world, light, s) {
                        origins.push(ray.origin);
                        dirs.push(ray.dir);
                    }
                }
                Cone::around_rays(&origins, &dirs)
            })
            .collect()
    }

    /// The pencils of a tile's primary rays `rays` (one a block of `blocks`) for
    /// [`World::cut_depths`]: the whole tile's around its centre ray, then its parts' of
    /// [`PART`] × [`PART`] pixels around theirs, row by row ([`part_of`]).
    fn primary_pencils(&self, tile: Tile, blocks: &[(u32, u32)], rays: &[Ray]) -> Vec<Pencil> {
        let (x0, y0) = (f64::from(tile.x), f64::from(tile.y));
        let centre = |px: u32, py: u32, w: u32, h: u32| {
            let (u0, v0) = (x0 + f64::from(px), y0 + f64::from(py));
            let (u1, v1) = (
                x0 + f64::from((px + w).min(tile.w)),
                y0 + f64::from((py + h).min(tile.h)),
            );
            Pencil::of(self.camera.ray(0.5 * (u0 + u1), 0.5 * (v0 + v1)))
        };
        let across = tile.w.div_ceil(PART);
        let parts = across * tile.h.div_ceil(PART);
        let mut pencils: Vec<Pencil> = std::iter::once(centre(0, 0, tile.w, tile.h))
            .chain((0..parts).map(|j| centre((j % across) * PART, (j / across) * PART, PART, PART)))
            .collect();
        for (&(bx, by), ray) in blocks.iter().zip(rays) {
            pencils[0].take(ray);
            pencils[1 + part_of(tile, bx, by)].take(ray);
        }
        pencils
    }

    /// The cone of `tile`'s primary rays.
    fn tile_cone(&self, tile: Tile) -> Option<Cone> {
        let (x0, y0) = (f64::from(tile.x), f64::from(tile.y));
        self.camera
            .cone(x0, y0, x0 + f64::from(tile.w), y0 + f64::from(tile.h))
    }

    /// The blocks of `step` × `step` pixels of `tile` (their corners, relative to the tile's,
    /// row by row) and the primary ray of each, through its centre.
    fn tile_rays(&self, tile: Tile, step: u32) -> (Vec<(u32, u32)>, Vec<Ray>) {
        let blocks: Vec<(u32, u32)> = (0..tile.h)
            .step_by(step as usize)
            .flat_map(|by| (0..tile.w).step_by(step as usize).map(move |bx| (bx, by)))
            .collect();
        let rays = blocks
            .iter()
            .map(|&(bx, by)| {
                let (bw, bh) = (step.min(tile.w - bx), step.min(tile.h - by));
                let cx = f64::from(tile.x + bx) + 0.5 * f64::from(bw);
                let cy = f64::from(tile.y + by) + 0.5 * f64::from(bh);
                self.camera.ray(cx, cy)
            })
            .collect();
        (blocks, rays)
    }

    /// Renders one tile at full resolution, or with one sample per `step × step` block (the
    /// sample at the block's centre fills the block) for a quick progressive pass.
    ///
    /// The tile's primary rays are traced first, with only the atoms their cone may meet
    /// ([`World::focus`]) and within the depths their slabs' enclosures leave — the tile's and
    /// its parts' —, a miss filling its block at once; then the hits' shadow rays, with only the
    /// atoms that the cone of the shadow rays towards each light may meet.
    pub fn render_tile(
        &self,
        tile: Tile,
        step: u32,
        cancel: &AtomicBool,
    ) -> Result<TileResult, Cancelled> {
        let step = step.max(1);
        let mut c = Counters::default();
        let mut scratch = Scratch::default();
        let (blocks, rays) = self.tile_rays(tile, step);
        self.world
            .focus(self.tile_cone(tile).as_slice(), &mut scratch);
        if self.world.may_cut_depths(&scratch, 0) {
            let pencils = self.primary_pencils(tile, &blocks, &rays);
            self.world.cut_depths(0, &pencils, &mut scratch, &mut c);
        }
        let mut pixels = vec![Pixel::background(self.background); (tile.w * tile.h) as usize];
        // Fills block `k` with `p`.
        let fill = |pixels: &mut [Pixel], k: usize, p: Pixel| {
            let (bx, by) = blocks[k];
            let (bw, bh) = (step.min(tile.w - bx), step.min(tile.h - by));
            for yy in by..by + bh {
                let row = (yy * tile.w) as usize;
                pixels[row + bx as usize..row + (bx + bw) as usize].fill(p);
            }
        };
        let mut hits = Vec::new();
        for (k, &(bx, by)) in blocks.iter().enumerate() {
            if bx == 0 && cancel.load(Ordering::Relaxed) {
                return Err(Cancelled);
            }
            scratch.set_part(Some(part_of(tile, bx, by)));
            let primary = self.primary(&rays[k], &mut c, &mut scratch);
            if primary.hit.is_some() {
                hits.push((k, primary));
            } else if primary.enclosures > 0 {
                fill(&mut pixels, k, self.finish(&primary, &mut c, &mut scratch));
            }
        }
        let shadow_cones = if self.options.shadows {
            self.shadow_cones(&hits)
        } else {
            Vec::new()
        };
        scratch.set_part(None);
        self.world.focus(&shadow_cones, &mut scratch);
        for (k, primary) in &hits {
            if cancel.load(Ordering::Relaxed) {
                return Err(Cancelled);
            }
            fill(&mut pixels, *k, self.finish(primary, &mut c, &mut scratch));
        }
        Ok(TileResult {
            tile,
            pixels,
            counters: c,
        })
    }

    /// Renders the whole image. `progress(done, total)` is called as tiles finish (from worker
    /// threads); setting `cancel` stops the render within a tile row.
    pub fn render(
        &self,
        progress: &(dyn Fn(usize, usize) + Sync),
        cancel: &AtomicBool,
    ) -> Result<(Framebuffer, RenderStats), Cancelled> {
        let start = Instant::now();
        let tiles = self.tiles();
        let done = AtomicUsize::new(0);
        let total = tiles.len();
        let work = || {
            tiles
                .par_iter()
                .map(|&t| {
                    let r = self.render_tile(t, 1, cancel)?;
                    progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
                    Ok(r)
                })
                .collect::<Result<Vec<TileResult>, Cancelled>>()
        };
        let results = match self.options.threads {
            Some(n) => match rayon::ThreadPoolBuilder::new()
                .num_threads(n.max(1))
                .build()
            {
                Ok(pool) => pool.install(work),
                Err(_) => work(),
            },
            None => work(),
        }?;
        let mut fb = Framebuffer::new(
            self.options.width,
            self.options.height,
            Pixel::background(self.background),
        );
        let mut counters = Counters::default();
        for r in results {
            counters += r.counters;
            blit(&mut fb, &r);
        }
        Ok((
            fb,
            RenderStats {
                counters,
                time: start.elapsed(),
            },
        ))
    }
}

/// Copies a tile's pixels into the framebuffer.
pub fn blit(fb: &mut Framebuffer, r: &TileResult) {
    for yy in 0..r.tile.h {
        for xx in 0..r.tile.w {
            *fb.get_mut(r.tile.x + xx, r.tile.y + yy) = r.pixels[(yy * r.tile.w + xx) as usize];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid_scene() -> Scene {
        crate::test_scenes::bundled("grid64")
    }

    /// The primary rays of every tile at 96² of each bundled scene whose depths the slabs
    /// cut, their tiles' cones and pencils made as `render_tile` makes them: each ray's first hit, found
    /// by the certified reference (the generic enclosure over the whole ray, with neither
    /// cones nor slabs), lies within the depths its tile or its part keeps for the object hit
    /// (up to the refinement's resolution); a ray traced with the bundle finds the hit it finds
    /// without it, also when told the wrong part (whose pencil does not hold it); and the rays
    /// take fewer enclosures with the cut depths (fails where nothing is cut; the slabs' own
    /// are more than they spare on `blinn-molecule` at this size).
    #[test]
    fn a_tiles_kept_depths_hold_every_hit_of_its_rays() {
        for name in ["soft-objects", "pov-blob", "blinn-molecule", "default"] {
            let scene = crate::test_scenes::bundled(name);
            let options = RenderOptions {
                width: 96,
                height: 96,
                solver: SolverKind::Interval,
                shadows: false,
                threads: Some(1),
                work_cap: RenderOptions::DEFAULT_WORK_CAP,
            };
            let renderer = Renderer::new(&scene, options);
            let reference = Renderer::new(
                &scene,
                RenderOptions {
                    solver: SolverKind::Reference,
                    ..options
                },
            );
            let range = Interval::new(0.0, f64::INFINITY).unwrap();
            let (mut cut, mut slabs_taken, mut uncut, mut hits, mut narrowed) = (0, 0, 0, 0, 0);
            for tile in renderer.tiles() {
                let (blocks, rays) = renderer.tile_rays(tile, 1);
                let cone = renderer.tile_cone(tile).unwrap();
                let (mut with, mut plain) = (Scratch::default(), Scratch::default());
                renderer.world.focus(&[cone], &mut with);
                renderer.world.focus(&[cone], &mut plain);
                let pencils = renderer.primary_pencils(tile, &blocks, &rays);
                let mut slabs = Counters::default();
                renderer
                    .world
                    .cut_depths(0, &pencils, &mut with, &mut slabs);
                slabs_taken += slabs.slab_enclosures;
                for (k, (&(bx, by), ray)) in blocks.iter().zip(&rays).enumerate() {
                    let part = part_of(tile, bx, by);
                    let truth = reference.world.trace(
                        reference.solver.as_ref(),
                        ray,
                        range,
                        Query::First,
                        &mut Counters::default(),
                        &mut Scratch::default(),
                    );
                    with.set_part(Some(part));
                    if let Some(h) = truth {
                        hits += 1;
                        let kept = with.kept_depths(ray, h.object);
                        let slack = 1e-6 * renderer.world.scale();
                        assert!(
                            kept.lo() - slack <= h.t && h.t <= kept.hi() + slack,
                            "{name}: {h:?} outside {kept} ({tile:?}, ray {k})"
                        );
                        narrowed += usize::from(kept != Interval::ENTIRE);
                    }
                    let mut counted = [Counters::default(), Counters::default()];
                    let trace = |s: &mut Scratch, c: &mut Counters| {
                        renderer.world.trace(
                            renderer.solver.as_ref(),
                            ray,
                            range,
                            Query::First,
                            c,
                            s,
                        )
                    };
                    let a = trace(&mut with, &mut counted[0]);
                    let b = trace(&mut plain, &mut counted[1]);
                    // Told a part that is not its own (the tile's other parts' pencils do
                    // not hold it: the whole tile's does).
                    with.set_part(Some(part + 1));
                    let wrong = trace(&mut with, &mut Counters::default());
                    for found in [a, wrong] {
                        assert_eq!(found.is_some(), b.is_some(), "{name}: {tile:?}, ray {k}");
                        if let (Some(x), Some(y)) = (found, b) {
                            assert!((x.t - y.t).abs() < 1e-9, "{name}: {x:?} {y:?}");
                        }
                    }
                    cut += counted[0].enclosures;
                    uncut += counted[1].enclosures;
                }
            }
            assert!(
                hits > 500 && narrowed > hits / 2 && cut < uncut,
                "{name}: {hits} hits, {narrowed} with depths cut; {cut} enclosures with the \
                 cut depths (and {slabs_taken} of slabs) against {uncut}"
            );
        }
    }

    /// A tile rendered at full resolution and in coarse passes (blocks of 3 and 4, which do
    /// not divide the tile: partial blocks at its edges), with shadows: each block holds the
    /// pixel its centre's sample gives on its own, traced without the tile's cones, misses and
    /// hits alike.
    #[test]
    fn each_block_of_a_tile_is_the_sample_at_its_centre() {
        let scene = grid_scene();
        let renderer = Renderer::new(
            &scene,
            RenderOptions {
                width: 64,
                height: 60,
                solver: SolverKind::Interval,
                shadows: true,
                threads: Some(1),
                work_cap: RenderOptions::DEFAULT_WORK_CAP,
            },
        );
        let never = AtomicBool::new(false);
        let (mut hits, mut misses) = (0, 0);
        for step in [1, 3, 4] {
            for t in renderer.tiles() {
                let r = renderer.render_tile(t, step, &never).unwrap();
                for yy in 0..t.h {
                    for xx in 0..t.w {
                        let (bx, by) = (xx / step * step, yy / step * step);
                        let (bw, bh) = (step.min(t.w - bx), step.min(t.h - by));
                        let cx = f64::from(t.x + bx) + 0.5 * f64::from(bw);
                        let cy = f64::from(t.y + by) + 0.5 * f64::from(bh);
                        let alone = renderer.sample(
                            cx,
                            cy,
                            &mut Counters::default(),
                            &mut Scratch::default(),
                        );
                        // The enclosures a pixel took depend on where its neighbour in the
                        // tile hit (the search's guess); what it shows does not.
                        let got = Pixel {
                            enclosures: alone.enclosures,
                            ..r.pixels[(yy * t.w + xx) as usize]
                        };
                        assert_eq!(got, alone, "step {step}, pixel ({xx}, {yy}) of {t:?}");
                        if got.is_hit() {
                            hits += 1;
                        } else {
                            misses += 1;
                        }
                    }
                }
            }
        }
        assert!(hits > 300 && misses > 300, "{hits} hits, {misses} misses");
    }

    #[test]
    fn with_shadows_renders_what_a_new_renderer_with_those_options_does() {
        let scene = grid_scene();
        let options = |shadows| RenderOptions {
            width: 48,
            height: 40,
            solver: SolverKind::Interval,
            shadows,
            threads: Some(1),
            work_cap: RenderOptions::DEFAULT_WORK_CAP,
        };
        let full = Renderer::new(&scene, options(true));
        let quick = full.with_shadows(false);
        let fresh = Renderer::new(&scene, options(false));
        let never = AtomicBool::new(false);
        let tiles = full.tiles();
        for &t in &tiles {
            let (a, b) = (
                quick.render_tile(t, 1, &never).unwrap(),
                fresh.render_tile(t, 1, &never).unwrap(),
            );
            assert_eq!(a.pixels, b.pixels);
            assert_eq!(a.counters, b.counters);
            assert_eq!(a.counters.shadow_rays, 0);
        }
        // And the original keeps its shadows.
        let shadowed: u64 = tiles
            .iter()
            .map(|&t| full.render_tile(t, 1, &never).unwrap().counters.shadow_rays)
            .sum();
        assert!(shadowed > 0);
    }
}
