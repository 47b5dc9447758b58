//! The judge of the no-holes tests: every pixel's hit or miss from the engine, held against the
//! independent truth of [`crate::truth`] — holes (a certified sign change in front of the hit,
//! or on a ray reported empty) and false hits (a certified hit with no possible zero within δ
//! along the ray, an uncertified one farther than δ from the surface) — and the regions the
//! truth searches, found without the engine's bounds code.

use crate::truth::{FirstRoot, Truth};
use glam::DVec3;
use gse_core::{AnyField, Ray};

/// ε of SPEC §3: a hit is judged within δ(t) = ε·ℓ + 64u·(|o|_∞ + |t|·|v|_∞) of the truth, ℓ the
/// object's feature size: a millionth of it, or the few ulps at which the ray's points are
/// known at all, whichever is coarser.
pub const EPSILON: f64 = 1e-6;

/// δ(t) for `ray` and feature size `feature` (see [`EPSILON`]).
pub fn delta(ray: &Ray, feature: f64, t: f64) -> f64 {
    EPSILON * feature
        + 64.0
            * f64::EPSILON
            * 0.5
            * (ray.origin.abs().max_element() + t.abs() * ray.dir.abs().max_element())
}

/// The parameter ranges where `ray` is inside some ball of `balls` (chords widened
/// generously, overlapping ones merged), sorted: where the truth searches. Outside them F has
/// no zero, so a certified sign change can only lie within one.
pub fn search_ranges(ray: &Ray, balls: &[(DVec3, f64)]) -> Vec<(f64, f64)> {
    let vv = ray.dir.length_squared();
    let mut chords = Vec::new();
    for &(c, r) in balls {
        let w = ray.origin - c;
        let cross = w.cross(ray.dir).length_squared() / vv;
        let r = r * 1.001;
        if cross > r * r {
            continue;
        }
        let mid = -w.dot(ray.dir) / vv;
        let half = ((r * r - cross) / vv).sqrt();
        let slack = 1e-9 * (mid.abs() + half) + r * 1e-3;
        let (a, b) = ((mid - half - slack).max(0.0), mid + half + slack);
        if b > 0.0 {
            chords.push((a, b));
        }
    }
    chords.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for (a, b) in chords {
        match merged.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    merged
}

/// What the truth says of one render: holes and false hits (must be 0), with counts. Its
/// `Debug` form is a one-line summary with the first few bad pixels.
#[derive(Clone, Default, PartialEq)]
pub struct Verdict {
    /// Pixels judged.
    pub pixels: usize,
    /// Pixels the solver hit.
    pub hits: usize,
    /// Of those, uncertified.
    pub uncertified: usize,
    /// Certified sign changes in front of the solver's hit, or where it found none.
    pub holes: Vec<(u32, u32)>,
    /// Certified hits with no possible zero within δ along the ray; uncertified hits farther
    /// than δ from the surface.
    pub false_hits: Vec<(u32, u32)>,
    /// Pixels on which the truth left a piece undecided (excluded from nothing: holes and false
    /// hits need a certificate, so undecided pieces can only hide a verdict, and are counted).
    pub undecided: usize,
}

impl std::fmt::Debug for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let first = |v: &[(u32, u32)]| v.iter().take(5).copied().collect::<Vec<_>>();
        write!(
            f,
            "{} px, {} hits ({} uncertified), {} holes {:?}…, {} false hits {:?}…, {} undecided",
            self.pixels,
            self.hits,
            self.uncertified,
            self.holes.len(),
            first(&self.holes),
            self.false_hits.len(),
            first(&self.false_hits),
            self.undecided
        )
    }
}

impl Verdict {
    /// Whether there is neither a hole nor a false hit.
    pub fn clean(&self) -> bool {
        self.holes.is_empty() && self.false_hits.is_empty()
    }
}

/// Regions holding each object's surface, found without the engine's bounds code: SPEC §1's
/// union of the balls B(p_i, d) for a GSE model with weights ≥ 0; for other GSE models a ball
/// four times as large as the points' extent plus d (no proof, but far larger than any bound
/// the engine proves); for Blinn atoms the radius where the term drops below T/n,
/// R·√(1 + ln n / |B|); for soft objects and POV-Ray's blob the radius of influence. `None` when an object has
/// bumps (the truth has no sin).
pub fn independent_regions(scene: &gse_core::scene::Scene) -> Option<Vec<Vec<(DVec3, f64)>>> {
    scene
        .objects
        .iter()
        .map(|o| match &o.field {
            AnyField::Gse(m) => {
                if m.bump() != gse_core::BumpFn::None {
                    return None;
                }
                let pts = m.points();
                if pts.iter().all(|p| p.weight() >= 0.0) {
                    return Some(
                        pts.iter()
                            .filter(|p| p.weight() > 0.0)
                            .map(|p| (p.position(), m.size()))
                            .collect(),
                    );
                }
                let c = pts.iter().map(|p| p.position()).sum::<DVec3>() / pts.len() as f64;
                let r = pts
                    .iter()
                    .map(|p| (p.position() - c).length())
                    .fold(0.0, f64::max);
                Some(vec![(c, 4.0 * (r + m.size()))])
            }
            AnyField::Blinn(b) => {
                let n = b.atoms().len() as f64;
                Some(
                    b.atoms()
                        .iter()
                        .map(|a| {
                            let reach = a.radius() * (1.0 + n.ln() / -a.blobbiness()).sqrt();
                            (a.centre_pos(), reach * (1.0 + 1e-6))
                        })
                        .collect(),
                )
            }
            AnyField::Soft(s) => Some(
                s.atoms()
                    .iter()
                    .map(|a| (a.centre_pos(), a.radius()))
                    .collect(),
            ),
            AnyField::Blob(s) => Some(
                s.atoms()
                    .iter()
                    .map(|a| (a.centre_pos(), a.radius()))
                    .collect(),
            ),
        })
        .collect()
}

/// Judges every pixel of `scene` at `width × height` (no shadows) against the truth of each
/// object, whose surface lies in the union of `regions[object]`.
pub fn judge(
    scene: &gse_core::scene::Scene,
    width: u32,
    height: u32,
    regions: &[Vec<(DVec3, f64)>],
) -> Verdict {
    use gse_render::{Camera, RenderOptions, SolverKind, world::World};
    use rayon::prelude::*;
    let world = World::new(scene);
    let solver = SolverKind::Interval.build(world.scale(), RenderOptions::DEFAULT_WORK_CAP);
    let camera = Camera::new(&scene.camera, width, height);
    let objects = world.objects();
    // Rows in parallel, each with truths of its own (astro-float's constant cache is mutable);
    // the verdicts are merged in row order, so the result does not depend on the threads.
    let rows: Vec<Verdict> = (0..height)
        .into_par_iter()
        .map(|j| {
            let mut truths: Vec<Truth> = objects
                .iter()
                .map(|o| Truth::new(&o.field, 1.0).expect("a field the truth covers"))
                .collect();
            let mut v = Verdict::default();
            let mut scratch = gse_render::world::Scratch::default();
            for i in 0..width {
                judge_pixel(
                    &world,
                    solver.as_ref(),
                    camera.pixel_ray(i, j),
                    (i, j),
                    regions,
                    &mut truths,
                    &mut scratch,
                    &mut v,
                );
            }
            v
        })
        .collect();
    let mut v = Verdict::default();
    for r in rows {
        v.pixels += r.pixels;
        v.hits += r.hits;
        v.uncertified += r.uncertified;
        v.holes.extend(r.holes);
        v.false_hits.extend(r.false_hits);
        v.undecided += r.undecided;
    }
    v
}

/// Judges the pixel `at` (see [`judge`]), adding to `v`.
#[allow(clippy::too_many_arguments)]
fn judge_pixel(
    world: &gse_render::world::World,
    solver: &dyn gse_render::Solver,
    ray: Ray,
    (i, j): (u32, u32),
    regions: &[Vec<(DVec3, f64)>],
    truths: &mut [Truth],
    scratch: &mut gse_render::world::Scratch,
    v: &mut Verdict,
) {
    use gse_core::Field;
    use gse_render::{Counters, Query};
    let objects = world.objects();
    v.pixels += 1;
    let before: u64 = truths.iter().map(|t| t.undecided).sum();
    let mut c = Counters::default();
    let whole = gse_interval::Interval::new(0.0, f64::INFINITY).expect("a range");
    let hit = world.trace(solver, &ray, whole, Query::First, &mut c, scratch);
    // A hole: some object's certified sign change in front of the hit (or anywhere).
    let mut hole = false;
    for (o, truth) in truths.iter_mut().enumerate() {
        let feature = objects[o].field.feature_size();
        for (t0, t1) in search_ranges(&ray, &regions[o]) {
            let end = match hit {
                Some(h) => (h.t - delta(&ray, feature, h.t)).min(t1),
                None => t1,
            };
            if end <= t0 {
                break;
            }
            truth.resolution = delta(&ray, feature, end) / 4.0;
            if matches!(
                truth.first_sign_change(&ray, t0, end),
                FirstRoot::Bracket { after, .. } if after <= end
            ) {
                hole = true;
                break;
            }
        }
    }
    if hole {
        v.holes.push((i, j));
    }
    if let Some(h) = hit {
        v.hits += 1;
        let field = &objects[h.object].field;
        let truth = &mut truths[h.object];
        let d = delta(&ray, field.feature_size(), h.t);
        truth.resolution = d / 4.0;
        let near_along_ray = !truth.proves_no_root(&ray, h.t - d, h.t + d);
        if h.certified {
            if !near_along_ray {
                v.false_hits.push((i, j));
            }
        } else {
            v.uncertified += 1;
            let x = ray.at(h.t);
            let g = field.gradient(x);
            let near_in_space = g.length_squared() > 0.0 && g.is_finite() && {
                let n = g.normalize() * d;
                let (a, b) = (truth.sign_at_point(x - n), truth.sign_at_point(x + n));
                a * b <= 0
            };
            if !(near_along_ray || near_in_space) {
                v.false_hits.push((i, j));
            }
        }
    }
    if truths.iter().map(|t| t.undecided).sum::<u64>() > before {
        v.undecided += 1;
    }
}
