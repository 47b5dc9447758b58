//! The conformance suite every field kind runs, through its root function as the solver sees
//! it (`RootFn::of`): each GSE shape × bump, with positive and mixed weights and one point,
//! Blinn (blobbiness ordinary and near 0), Wyvill and POV-Ray's blob (mixed strengths).
//!
//! The independent reference is F itself in the generic `Dual<Interval>` formula (which shares
//! no code with the engine), divided by the root function's positive factor c — computed here,
//! in interval arithmetic, from the definitions: d_max^k d^(1−k) for `inverse-power` (with or
//! without bumps), d for the other GSE families, T for Blinn, 1 for Wyvill, POV-Ray's blob and where the root
//! function is F. At a point it is a few ulps wide,
//! and the engine's enclosures must meet it (each shape's own rounding bounds are held against
//! tighter references in `engine::shapes`' unit tests). Checked, from near and far (10⁶)
//! cameras:
//! 1. segment enclosures meet the reference value and slope at 33 points of the segment;
//! 2. point enclosures meet the reference value;
//! 3. box enclosures (for meshing and tile culling) meet the reference at sampled points;
//! 4. enclosures shrink with the segment;
//! 5. the engine is no wider than the generic enclosure of the same root function (F's and c's
//!    `Dual<Interval>` formulas over the segment, divided): geometric mean ≤ 1.0, worst ≤ 2×,
//!    printed per family (segments where the generic width is at rounding level are left out);
//! 6. the per-ray restriction to the atoms a ray meets (the compact families', and Blinn's with
//!    the bound on what the atoms left out add) holds the whole field's reference on every
//!    segment it keeps, and off them the field is T (Blinn: within the left-out bound of it).

use glam::DVec3;
use gse_core::bounds::merge_sorted;
use gse_core::rng::SplitMix64;
use gse_core::{
    AnyField, BlinnAtom, BlinnBlobs, BlobAtom, BumpFn, Field, FrustumSlab, GravityPoint, GseModel,
    PovBlob, Ray, Ripple, RootFn, RootKind, ShapeFamily, ShapeFn, SoftAtom, SoftObjects,
};
use gse_interval::{Dual, Interval, Real};

/// A named field kind.
struct Kind {
    name: &'static str,
    field: AnyField,
}

fn gse(rng: &mut SplitMix64, n: usize, shape: ShapeFn, bump: BumpFn, mixed: bool) -> AnyField {
    let points = (0..n)
        .map(|i| {
            let p = uniform(rng, 1.0);
            let w = if mixed && i % 3 == 1 {
                -rng.range(0.1, 0.6)
            } else {
                rng.range(0.4, 1.0)
            };
            GravityPoint::new(p, w).unwrap()
        })
        .collect();
    AnyField::Gse(GseModel::new(points, 0.7, shape, bump).unwrap())
}

fn kinds() -> Vec<Kind> {
    let mut rng = SplitMix64::new(10);
    let ripple = BumpFn::Ripple(Ripple::new(0.1, 0.3, 0.4).unwrap());
    let mut out = Vec::new();
    for family in ShapeFamily::ALL {
        let shape = ShapeFn::default_for(family);
        for (label, bump, mixed) in [
            ("", BumpFn::None, false),
            (" mixed", BumpFn::None, true),
            (" ripple", ripple, false),
        ] {
            out.push(Kind {
                name: Box::leak(format!("{}{label}", family.name()).into_boxed_str()),
                field: gse(&mut rng, 6, shape, bump, mixed),
            });
        }
    }
    out.push(Kind {
        name: "one point",
        field: gse(
            &mut rng,
            1,
            ShapeFn::default_for(ShapeFamily::Gaussian),
            BumpFn::None,
            false,
        ),
    });
    out.push(Kind {
        name: "inverse-power k=7.5",
        field: gse(
            &mut rng,
            6,
            ShapeFn::new(ShapeFamily::InversePower, 7.5).unwrap(),
            BumpFn::None,
            true,
        ),
    });
    let blinn = |rng: &mut SplitMix64, b: f64| {
        let atoms = (0..6)
            .map(|_| {
                let c = uniform(rng, 1.0);
                BlinnAtom::new(c, rng.range(0.3, 0.8), b * rng.range(0.5, 1.5)).unwrap()
            })
            .collect();
        AnyField::Blinn(BlinnBlobs::new(atoms, 1.0).unwrap())
    };
    out.push(Kind {
        name: "blinn",
        field: blinn(&mut rng, -2.0),
    });
    out.push(Kind {
        name: "blinn near 0",
        field: blinn(&mut rng, -1e-9),
    });
    // Centre, radius and strength (one in three negative) of six compact-support atoms.
    let mut compact = || -> Vec<(DVec3, f64, f64)> {
        (0..6)
            .map(|i| {
                let c = uniform(&mut rng, 1.0);
                let s = if i % 3 == 1 {
                    -0.4
                } else {
                    rng.range(0.5, 1.5)
                };
                (c, rng.range(0.5, 1.2), s)
            })
            .collect()
    };
    let soft = compact()
        .into_iter()
        .map(|(c, r, s)| SoftAtom::new(c, r, s).unwrap())
        .collect();
    out.push(Kind {
        name: "wyvill mixed",
        field: AnyField::Soft(SoftObjects::new(soft, 0.5).unwrap()),
    });
    let blob = compact()
        .into_iter()
        .map(|(c, r, s)| BlobAtom::new(c, r, s).unwrap())
        .collect();
    out.push(Kind {
        name: "pov-blob mixed",
        field: AnyField::Blob(PovBlob::new(blob, 0.6).unwrap()),
    });
    out
}

/// The root function's positive factor c (S = F / c) at `x`, from the definitions.
fn factor(field: &AnyField, root: &RootFn, x: [Dual<Interval>; 3]) -> Dual<Interval> {
    let one = Dual::constant(Interval::ONE);
    match (root.kind(), field) {
        (RootKind::Terms("inverse-power" | "gse"), AnyField::Gse(m))
            if m.shape().family() == ShapeFamily::InversePower && m.points().len() > 1 =>
        {
            let k = m.shape().param().unwrap();
            let dmax = m
                .points()
                .iter()
                .map(|p| {
                    let c = p.position().to_array();
                    ((x[0] - c[0]).sqr() + (x[1] - c[1]).sqr() + (x[2] - c[2]).sqr()).sqrt()
                })
                .reduce(|a, b| a.max(b))
                .unwrap();
            let d = Interval::point(m.size());
            dmax.powf(k) * Dual::constant(d.powf(1.0 - k))
        }
        (RootKind::Terms("linear" | "gse"), AnyField::Gse(m)) => one * m.size(),
        (RootKind::Terms("blinn"), AnyField::Blinn(m)) => one * m.threshold(),
        (RootKind::Terms("wyvill" | "pov-blob"), _) => one,
        (RootKind::Terms(other), _) => panic!("no reference factor for {other}"),
        (RootKind::Field | RootKind::Reference, _) => one,
    }
}

/// The reference S and S' at the exact parameter `s`.
fn reference(field: &AnyField, root: &RootFn, ray: &Ray, s: f64) -> Dual<Interval> {
    generic(field, root, ray, Interval::point(s))
}

/// The generic enclosure of S over `t`: F's and c's `Dual<Interval>` formulas, divided.
fn generic(field: &AnyField, root: &RootFn, ray: &Ray, t: Interval) -> Dual<Interval> {
    let x = ray.at_real(Dual::var(t));
    let f = field.enclose_generic(ray, t);
    Dual::new(f.f, f.df) / factor(field, root, x)
}

/// Fails with the first few failures, if there are any.
fn assert_none_failed(failures: &[String]) {
    assert!(
        failures.is_empty(),
        "{} failures, first: {:#?}",
        failures.len(),
        &failures[..failures.len().min(8)]
    );
}

/// A point with coordinates uniform in [−r, r].
fn uniform(rng: &mut SplitMix64, r: f64) -> DVec3 {
    DVec3::new(rng.range(-r, r), rng.range(-r, r), rng.range(-r, r))
}

/// Narrow enough that containing it is a test of the bound, not of luck.
fn narrow(x: Interval) -> bool {
    x.is_bounded() && x.width() <= 1e-9 * (1.0 + x.mag())
}

/// What the enclosures must do with the reference, which holds the exact value but is itself
/// a few ulps wide: meet it. (Both hold the truth; either may be the tighter. Whether each
/// shape's rounding bound holds is checked where the reference is far tighter than the bound:
/// at exact arguments, against double-double and interval evaluations, in `engine::shapes`.)
fn agrees(_root: &RootFn) -> fn(Interval, Interval) -> bool {
    |a: Interval, b: Interval| !a.intersection(b).is_empty()
}

/// Rays that pass through the cluster, from near or far.
fn rays(rng: &mut SplitMix64, count: usize, distance: f64) -> Vec<Ray> {
    (0..count)
        .map(|_| {
            let dir = uniform(rng, 1.0).normalize_or(DVec3::X);
            let aim = uniform(rng, 1.0);
            Ray::new(aim - dir * distance, dir)
        })
        .collect()
}

/// Segments of a ray through the cluster: lengths from 3 down to 1e-9, around the cluster.
fn segments(rng: &mut SplitMix64, distance: f64) -> Vec<Interval> {
    (0..6)
        .map(|_| {
            let len = 10f64.powf(rng.range(-9.0, 0.5));
            let a = distance + rng.range(-1.8, 1.8);
            Interval::new(a, a + len).unwrap()
        })
        .collect()
}

/// Short segments around the first sign change of S along the ray near `distance` (where the
/// solver asks for the ends' values), from 10⁻² down to 10⁻⁹ long.
fn root_segments(root: &RootFn, ray: &Ray, distance: f64) -> Vec<Interval> {
    let at = |i: usize| distance - 2.0 + 4.0 * i as f64 / 400.0;
    let change = (0..400).find(|&i| {
        let (fa, fb) = (root.along(ray, at(i)).0, root.along(ray, at(i + 1)).0);
        fa.is_finite() && fb.is_finite() && (fa < 0.0) != (fb < 0.0)
    });
    let Some(i) = change else { return Vec::new() };
    let (mut a, mut b) = (at(i), at(i + 1));
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if (root.along(ray, m).0 < 0.0) == (root.along(ray, a).0 < 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    (2..=9)
        .map(|e| {
            let half = 0.5 * 10f64.powi(-e);
            Interval::new(a - half * 0.7, a + half * 1.3).unwrap()
        })
        .collect()
}

fn parameters(t: Interval, n: usize) -> impl Iterator<Item = f64> {
    (0..n)
        .map(move |i| t.lo() + t.width() * i as f64 / (n - 1) as f64)
        .map(move |s| s.min(t.hi()))
}

/// What checks found: samples the reference decided, segments that gave their ends' values,
/// failures.
#[derive(Default)]
struct Tally {
    checked: usize,
    ends_checked: usize,
    failures: Vec<String>,
}

/// Checks `root`'s enclosure of segment `t` of `ray`, its point values at 33 parameters and its
/// ends' values against the reference of `kind`'s whole field (`full` its root function).
fn check_segment(
    kind: &Kind,
    full: &RootFn,
    root: &RootFn,
    ray: &Ray,
    t: Interval,
    tally: &mut Tally,
) {
    let Tally {
        checked,
        ends_checked,
        failures,
    } = tally;
    let contains = agrees(root);
    let e = root.enclose(ray, t);
    for s in parameters(t, 33) {
        let r = reference(&kind.field, full, ray, s);
        if !narrow(r.v) {
            continue;
        }
        *checked += 1;
        let at = root.value_enclosure(ray, s);
        if !contains(e.f, r.v) {
            failures.push(format!(
                "{}: S({s}) = {} outside {} over {t} ({ray:?})",
                kind.name, r.v, e.f
            ));
        }
        if r.d.is_bounded() && !contains(e.df, r.d) {
            failures.push(format!(
                "{}: S'({s}) = {} outside {} over {t} ({ray:?})",
                kind.name, r.d, e.df
            ));
        }
        if !contains(at, r.v) {
            failures.push(format!(
                "{}: point S({s}) = {} outside {at} ({ray:?})",
                kind.name, r.v
            ));
        }
    }
    // The ends' values, which the solver certifies a monotone segment's root by.
    let Some((fa, fb)) = e.ends else { return };
    *ends_checked += 1;
    for (s, end) in [(t.lo(), fa), (t.hi(), fb)] {
        let r = reference(&kind.field, full, ray, s);
        if narrow(r.v) && !contains(end, r.v) {
            failures.push(format!(
                "{}: end S({s}) = {} outside {end} over {t} ({ray:?})",
                kind.name, r.v
            ));
        }
    }
}

#[test]
fn every_kind_holds_the_independent_reference() {
    let mut tally = Tally::default();
    for kind in kinds() {
        let root = RootFn::of(&kind.field);
        let (ends_before, mut crossings) = (tally.ends_checked, 0);
        let mut rng = SplitMix64::new(7);
        for distance in [3.0, 1e6] {
            for ray in rays(&mut rng, 60, distance) {
                let near_root = root_segments(&root, &ray, distance);
                crossings += near_root.len();
                for t in segments(&mut rng, distance).into_iter().chain(near_root) {
                    check_segment(&kind, &root, &root, &ray, t, &mut tally);
                }
            }
        }
        assert!(
            crossings == 0 || tally.ends_checked > ends_before,
            "{}: no segment gave its ends' values",
            kind.name
        );
    }
    println!("{} reference values checked", tally.checked);
    assert!(
        tally.checked > 100_000,
        "the reference decides most samples: {}",
        tally.checked
    );
    assert_none_failed(&tally.failures);
}

/// Atoms spread thinly, so that a ray meets only a few of them: compact-support ones, and
/// small Blinn atoms.
fn sparse_kinds() -> Vec<Kind> {
    let mut rng = SplitMix64::new(21);
    let mut atoms = || -> Vec<(DVec3, f64, f64)> {
        (0..80)
            .map(|i| {
                let s = if i % 4 == 1 {
                    -0.5
                } else {
                    rng.range(0.5, 1.5)
                };
                (uniform(&mut rng, 3.0), rng.range(0.4, 1.0), s)
            })
            .collect()
    };
    let soft = atoms()
        .into_iter()
        .map(|(c, r, s)| SoftAtom::new(c, r, s).unwrap())
        .collect();
    let blob = atoms()
        .into_iter()
        .map(|(c, r, s)| BlobAtom::new(c, r, s).unwrap())
        .collect();
    let blinn = atoms()
        .into_iter()
        .map(|(c, r, _)| BlinnAtom::new(c, 0.3 * r, -2.3).unwrap())
        .collect();
    vec![
        Kind {
            name: "blinn sparse",
            field: AnyField::Blinn(BlinnBlobs::new(blinn, 1.0).unwrap()),
        },
        Kind {
            name: "wyvill sparse",
            field: AnyField::Soft(SoftObjects::new(soft, 0.5).unwrap()),
        },
        Kind {
            name: "pov-blob sparse",
            field: AnyField::Blob(PovBlob::new(blob, 0.6).unwrap()),
        },
    ]
}

/// The per-ray restriction (`RootFn::local_chords`, `restrict_into`): over every segment it
/// keeps, the root function of only the atoms the ray meets holds the whole field's reference
/// — segment, point and end values — and outside them the whole field is its threshold (no
/// compact atom reaches there; Blinn's add at most their left-out bound). Fails if an atom
/// that reaches a segment is left out (a support ball shrunk by 1 % is enough; a Blinn
/// cut-off ball by 10 %, as the left-out bound counts every atom), or if the Blinn
/// restriction drops its left-out bound or that bound's slope.
#[test]
fn the_atoms_a_ray_meets_give_the_whole_field_where_it_is_searched() {
    let mut tally = Tally::default();
    let (mut kept, mut total) = (0usize, 0usize);
    let (mut chords, mut segments_out, mut active) = (Vec::new(), Vec::new(), Vec::new());
    for kind in kinds().into_iter().chain(sparse_kinds()) {
        let root = RootFn::of(&kind.field);
        let range = Interval::new(0.0, f64::INFINITY).unwrap();
        if !root.local_chords(
            &rays(&mut SplitMix64::new(1), 1, 3.0)[0],
            range,
            None,
            &mut chords,
        ) {
            continue;
        }
        // S with no atom's term: T, or 1 for Blinn's S = F/T; and what the atoms off the
        // segments may add to it.
        let (empty, left_out) = match root.left_out() {
            Some(l) => (1.0, Interval::new(1.0 + l.lo, 1.0 + l.hi).unwrap()),
            None => {
                let t = kind.field.threshold().unwrap();
                (t, Interval::point(t))
            }
        };
        assert!(left_out.contains(empty));
        let mut rng = SplitMix64::new(8);
        let mut local = root.restricted(&[0]);
        for distance in [5.0, 1e6] {
            for ray in rays(&mut rng, 80, distance) {
                let range = Interval::new(0.0, distance + 6.0).unwrap();
                assert!(root.local_chords(&ray, range, None, &mut chords));
                // The atoms the ray meets, and the union of their chords: what is searched.
                active.clear();
                active.extend(chords.iter().map(|&(i, _)| i));
                active.sort_unstable();
                segments_out.clear();
                segments_out.extend(chords.iter().map(|&(_, t)| t));
                merge_sorted(&mut segments_out);
                kept += active.len();
                total += kind.field.len();
                root.restrict_into(&active, &mut local);
                assert_eq!(local.centres().len(), active.len());
                for &t in &segments_out {
                    check_segment(&kind, &root, &local, &ray, t, &mut tally);
                    // Short pieces too, as the solver's bisection makes them.
                    let mid = t.lo() + 0.37 * t.width();
                    let piece = Interval::new(mid, (mid + 1e-4 * t.width()).min(t.hi())).unwrap();
                    check_segment(&kind, &root, &local, &ray, piece, &mut tally);
                }
                // Between and beyond the segments no atom reaches: F is T there.
                let mut gaps = vec![range.lo()];
                for t in &segments_out {
                    gaps.push(t.lo());
                    gaps.push(t.hi());
                }
                gaps.push(range.hi());
                for g in gaps.chunks(2) {
                    if g[1] - g[0] > 1e-6 * distance {
                        let s = 0.5 * (g[0] + g[1]);
                        let r = reference(&kind.field, &root, &ray, s);
                        if r.v.intersection(left_out).is_empty() {
                            tally.failures.push(format!(
                                "{}: S({s}) = {} off the segments, not T",
                                kind.name, r.v
                            ));
                        }
                    }
                }
            }
        }
    }
    let checked = tally.checked;
    println!("{checked} reference values checked; rays kept {kept} of {total} atom visits");
    assert!(
        checked > 50_000,
        "the reference decides most samples: {checked}"
    );
    assert!(
        kept * 3 < total,
        "the sparse models should leave most atoms out: {kept} of {total}"
    );
    assert_none_failed(&tally.failures);
}

/// A model bounded by the octree's cells (`cell_bounds`), whose rays are searched cell by cell
/// with each cell's active set (`gse_core::cell_sums`): 150 points in [−1, 1]³, a fifth of
/// them negative, as `random1000` at about half its density.
fn cell_model() -> Kind {
    let mut rng = SplitMix64::new(150);
    let points = (0..150)
        .map(|i| {
            let w = if i % 5 == 2 {
                -0.3
            } else {
                rng.range(0.2, 1.0)
            };
            GravityPoint::new(uniform(&mut rng, 1.0), w).unwrap()
        })
        .collect();
    let shape = ShapeFn::new(ShapeFamily::InversePower, 2.0).unwrap();
    Kind {
        name: "gse cells",
        field: AnyField::Gse(GseModel::new(points, 0.15, shape, BumpFn::None).unwrap()),
    }
}

/// A model bounded by the balls of `tight_balls`, whose rays are searched ball by ball with
/// each ball's active set and its frozen terms' first-order expansion
/// (`cell_bounds::ball_sums`): 64 points of weights in [0.5, 1] near a 4 × 4 × 4 grid in
/// [−1, 1]³, as `grid64` with its points moved by up to 0.05, k = 3.
fn ball_model() -> Kind {
    let mut rng = SplitMix64::new(64);
    let mut points = Vec::new();
    for i in 0..64 {
        let at = |j: usize| -1.0 + 2.0 * j as f64 / 3.0;
        let grid = DVec3::new(at(i % 4), at(i / 4 % 4), at(i / 16));
        points
            .push(GravityPoint::new(grid + uniform(&mut rng, 0.05), rng.range(0.5, 1.0)).unwrap());
    }
    let shape = ShapeFn::new(ShapeFamily::InversePower, 3.0).unwrap();
    Kind {
        name: "gse balls",
        field: AnyField::Gse(GseModel::new(points, 0.35, shape, BumpFn::None).unwrap()),
    }
}

/// Rays from `distance` away aimed within 0.15 of the model's points, so that most pass
/// through their balls.
fn rays_at_points(rng: &mut SplitMix64, kind: &Kind, count: usize, distance: f64) -> Vec<Ray> {
    let centres = kind.field.centres();
    (0..count)
        .map(|i| {
            let dir = uniform(rng, 1.0).normalize_or(DVec3::X);
            let aim = centres[i % centres.len()] + uniform(rng, 0.15);
            Ray::new(aim - dir * distance, dir)
        })
        .collect()
}

/// An active set (`CellSums::group`) with its left-out bound for the chord searched
/// ([`gse_core::cell_sums::Frozen::along`]), over the chord of every ray through the cell
/// (or ball) that is certified inside the cell's grown box, holds the whole field's
/// reference — segment, slope, point and end values — on the chord and on short pieces of it
/// (each with its own, smaller bound where it is first order). Fails if the restriction drops
/// its left-out bound (the frozen terms' range, or their first-order remainder) or that
/// bound's slope.
fn check_active_sets(kind: &Kind, rays: &[(Ray, f64)], min_checked: usize) {
    let root = RootFn::of(&kind.field);
    let bounds = kind.field.bounds().expect("bounded");
    let sums = bounds.cell_sums().expect("with active sets");
    let mut tally = Tally::default();
    let (mut chords, mut certified, mut kept, mut total) = (0usize, 0usize, 0usize, 0usize);
    let mut local = root.restricted(&[0]);
    for (ray, distance) in rays {
        let range = Interval::new(0.0, distance + 4.0).unwrap();
        let mut cells = Vec::new();
        bounds.for_each_chord(ray, range, |i, ball| {
            cells.extend(sums.chord(i, ray, range).map(|c| (c, ball)));
        });
        for (cell, ball) in cells {
            chords += 1;
            let Some(group) = cell.group else { continue };
            // As the renderer searches it: inside the ball and the cell's cube.
            let t = cell.chord.intersection(ball);
            if t.is_empty() {
                continue;
            }
            certified += 1;
            let (active, frozen) = sums.group(group);
            kept += active.len();
            total += kind.field.len();
            root.restrict_leaving_into(active, Some(frozen.along(ray, &[t])), &mut local);
            check_segment(kind, &root, &local, ray, t, &mut tally);
            let mid = t.lo() + 0.37 * t.width();
            let piece = Interval::new(mid, (mid + 1e-3 * t.width()).min(t.hi())).unwrap();
            root.restrict_leaving_into(active, Some(frozen.along(ray, &[piece])), &mut local);
            check_segment(kind, &root, &local, ray, piece, &mut tally);
        }
    }
    let checked = tally.checked;
    println!(
        "{}: {checked} reference values checked on {certified} of {chords} chords; \
         active terms {kept} of {total}",
        kind.name
    );
    assert!(
        checked > min_checked,
        "the reference decides most samples: {checked}"
    );
    assert!(
        certified * 10 > chords * 9,
        "rays near the model are certified inside their cells' grown boxes: {certified} of {chords}"
    );
    assert!(
        kept * 5 < total,
        "an active set leaves most terms out: {kept} of {total}"
    );
    assert_none_failed(&tally.failures);
}

/// [`check_active_sets`] on the octree's cells (constant bounds).
#[test]
fn a_cells_active_set_gives_the_whole_field_inside_the_cell() {
    let kind = cell_model();
    let mut rng = SplitMix64::new(9);
    let rays: Vec<(Ray, f64)> = [4.0, 1e3]
        .into_iter()
        .flat_map(|d| rays(&mut rng, 150, d).into_iter().map(move |r| (r, d)))
        .collect();
    check_active_sets(&kind, &rays, 20_000);
}

/// [`check_active_sets`] on the balls of a model of positive weights (first-order bounds).
#[test]
fn a_balls_active_set_gives_the_whole_field_inside_the_ball() {
    let kind = ball_model();
    let mut rng = SplitMix64::new(10);
    let rays: Vec<(Ray, f64)> = [4.0, 1e3]
        .into_iter()
        .flat_map(|d| {
            rays_at_points(&mut rng, &kind, 300, d)
                .into_iter()
                .map(move |r| (r, d))
        })
        .collect();
    check_active_sets(&kind, &rays, 20_000);
}

#[test]
fn box_enclosures_hold_the_reference_inside_the_box() {
    let mut failures = Vec::new();
    for kind in kinds() {
        let root = RootFn::of(&kind.field);
        let mut rng = SplitMix64::new(8);
        for _ in 0..200 {
            let c = uniform(&mut rng, 1.5);
            let half = DVec3::splat(10f64.powf(rng.range(-6.0, 0.0)));
            let Some(cell) = root.enclose_cell(c - half, c + half) else {
                continue;
            };
            for _ in 0..16 {
                let x = c + half * uniform(&mut rng, 1.0);
                let ray = Ray::new(x, DVec3::X);
                let r = reference(&kind.field, &root, &ray, 0.0);
                if narrow(r.v) && cell.intersection(r.v).is_empty() {
                    failures.push(format!(
                        "{}: S at {x} = {} outside box {cell}",
                        kind.name, r.v
                    ));
                }
            }
        }
    }
    assert_none_failed(&failures);
}

/// A tile's corner rays and a ray through it at (u, w) ∈ [0, 1]², for a pinhole camera at
/// `eye` (one origin) or an orthographic one (one direction).
struct Tile {
    corners: [Ray; 4],
    pinhole: bool,
}

impl Tile {
    fn random(rng: &mut SplitMix64, eye: DVec3, pinhole: bool) -> Tile {
        let size = 10f64.powf(rng.range(-3.0, -0.5));
        let (u0, w0) = (rng.range(-0.4, 0.4), rng.range(-0.4, 0.4));
        let forward = (uniform(rng, 0.3) - eye).normalize();
        let right = forward.cross(DVec3::Y).normalize();
        let up = right.cross(forward);
        let corner = |du: f64, dw: f64| {
            let (u, w) = (u0 + du * size, w0 + dw * size);
            if pinhole {
                Ray::new(eye, forward + right * u + up * w)
            } else {
                Ray::new(eye + (right * u + up * w) * 3.0, forward)
            }
        };
        Tile {
            corners: [
                corner(0.0, 0.0),
                corner(1.0, 0.0),
                corner(0.0, 1.0),
                corner(1.0, 1.0),
            ],
            pinhole,
        }
    }

    /// The ray at (u, w), bilinear in the corners (affine: one of origin and direction is
    /// common).
    fn ray(&self, u: f64, w: f64) -> Ray {
        let [a, b, c, d] = self.corners;
        let mix = |p: DVec3, q: DVec3, r: DVec3, s: DVec3| {
            (p * (1.0 - u) + q * u) * (1.0 - w) + (r * (1.0 - u) + s * u) * w
        };
        if self.pinhole {
            Ray::new(a.origin, mix(a.dir, b.dir, c.dir, d.dir))
        } else {
            Ray::new(mix(a.origin, b.origin, c.origin, d.origin), a.dir)
        }
    }
}

#[test]
fn slab_enclosures_hold_the_reference_inside_the_slab() {
    let mut failures = Vec::new();
    let mut checked = 0;
    for kind in kinds() {
        let root = RootFn::of(&kind.field);
        let mut rng = SplitMix64::new(11);
        for i in 0..120 {
            let eye = uniform(&mut rng, 1.0).normalize_or(DVec3::Z) * 3.0;
            let tile = Tile::random(&mut rng, eye, i % 2 == 0);
            let a = rng.range(1.0, 4.5);
            let t = Interval::new(a, a + 10f64.powf(rng.range(-4.0, 0.0))).unwrap();
            let Some(slab) = root.enclose_slab(&FrustumSlab::new(tile.corners, t)) else {
                continue;
            };
            for _ in 0..16 {
                let ray = tile.ray(rng.next_f64(), rng.next_f64());
                let s = t.lo() + t.width() * rng.next_f64();
                let r = reference(&kind.field, &root, &ray, s.min(t.hi()));
                if !narrow(r.v) {
                    continue;
                }
                checked += 1;
                if slab.intersection(r.v).is_empty() {
                    failures.push(format!(
                        "{}: S at {} = {} outside slab {slab}",
                        kind.name,
                        ray.at(s),
                        r.v
                    ));
                }
            }
        }
    }
    assert!(checked > 10_000, "{checked} checked");
    assert_none_failed(&failures);
}

#[test]
fn enclosures_shrink_with_the_segment() {
    let mut failures = Vec::new();
    for kind in kinds() {
        let root = RootFn::of(&kind.field);
        let mut rng = SplitMix64::new(9);
        for ray in rays(&mut rng, 100, 3.0) {
            let m = 3.0 + rng.range(-1.5, 1.5);
            let x = ray.at(m);
            if root.centres().iter().any(|c| (x - *c).length() < 0.05) {
                continue;
            }
            let width = |len: f64| {
                root.enclose(&ray, Interval::new(m - len, m + len).unwrap())
                    .f
                    .width()
            };
            let (wide, fine) = (width(0.1), width(0.1 / 4096.0));
            let point = root.value_enclosure(&ray, m).width();
            // The mean-value form's width is |S'|·len to first order: 4096× shorter, at least
            // 64× narrower unless it is down at the point enclosure's own width.
            if fine.is_nan() || fine > wide / 64.0 + 4.0 * point {
                failures.push(format!(
                    "{}: width {wide} at 0.1, {fine} at 0.1/4096 (point {point})",
                    kind.name
                ));
            }
        }
    }
    assert_none_failed(&failures);
}

#[test]
fn the_engine_is_no_wider_than_the_generic_enclosure() {
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for kind in kinds() {
        let root = RootFn::of(&kind.field);
        let mut rng = SplitMix64::new(11);
        let mut logs = Vec::new();
        for ray in rays(&mut rng, 120, 3.0) {
            for len in [1e-3, 1e-2, 0.1] {
                let a = 3.0 + rng.range(-1.5, 1.5);
                let t = Interval::new(a, a + len).unwrap();
                let fast = root.enclose(&ray, t).f.width();
                let generic = generic(&kind.field, &root, &ray, t).v.width();
                let ratio = fast / generic;
                // Where S hardly varies, rounding and not the enclosure's form sets the width.
                let at = root.value_enclosure(&ray, a).mag();
                if ratio.is_finite() && ratio > 0.0 && generic > 1e-10 * (1.0 + at) {
                    logs.push(ratio.ln());
                }
            }
        }
        let mean = (logs.iter().sum::<f64>() / logs.len() as f64).exp();
        let worst = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max).exp();
        report.push(format!(
            "{:<22} {:>8} {:>7.3} {:>7.3}",
            kind.name,
            format!("{:?}", root.kind()).replace("Terms", ""),
            mean,
            worst
        ));
        if mean.is_nan() || mean > 1.0 || worst > 2.0 {
            failures.push(format!(
                "{}: geometric mean {mean:.3}, worst {worst:.3}",
                kind.name
            ));
        }
    }
    println!("engine ÷ generic enclosure width of the root function, per family");
    println!(
        "{:<22} {:>8} {:>7} {:>7}",
        "family", "root", "gmean", "worst"
    );
    for line in &report {
        println!("{line}");
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
