//! Root isolation by interval bisection (SPEC §3, after Moore and Mitchell).
//!
//! A stack of segments, nearest on top. For each: if the enclosure F(T) excludes 0, there is no
//! root; if F'(T) excludes 0, F is monotone, so there is exactly one root iff F changes sign
//! between the ends — certified with point enclosures, not rounded values — and it is refined;
//! otherwise the segment is split and the nearer half searched first. A segment narrower than
//! the tolerance ([`Resolution`]) whose F and F' enclosures both hold 0 is a tangent or double
//! root and is reported at its midpoint as an *uncertified* hit: that is what keeps grazing rays
//! and thin features from leaving holes.
//!
//! Segments are halved, or split at the geometric mean of their ends when they span many
//! orders of magnitude (see [`split`]).
//!
//! A primary ray's search may be given a *guess* — where the ray before it in its tile hit the
//! same object, which its neighbour's surface is usually near. A segment [a, b] that holds the
//! guess g inside is first cut in three, [a, g − 2δ], [g − 2δ, g + δ] and [g + δ, b] with δ a
//! sixteenth of its width ([`GUESS_SHARE`], [`around`]), each then searched as any other
//! segment, nearest first. They cover the segment, so the first root found is still the
//! first; only the points where the segment is split have moved. Where the guess is good the
//! first part is decided empty at once, and the middle one monotone with the root inside, a
//! bracket narrower than two halvings would have reached. A bumpy model's pieces (below)
//! ignore it (`fig5-bumps` at 256²: 719.0 M instructions with it, 703.2 M without), and so
//! does the certified reference.
//!
//! An empty enclosure (F undefined on the segment: only exactly at a gravity point) decides
//! nothing, at a segment's ends as over the segment: the segment is split like an undecided one.

use super::{EndMemo, Query, Resolution, Root, Solver, refine, refine_near};
use crate::counters::Counters;
use gse_core::{Ray, RootFn};
use gse_interval::Interval;

/// Segments deeper than this are accepted as tangent roots: 2^-96 of a segment is far below
/// any tolerance, so only a degenerate input gets here, and the stack stays a fixed array.
const MAX_DEPTH: usize = 96;

/// The interval solver. See the module docs.
#[derive(Clone, Copy, Debug)]
pub struct IntervalSolver {
    /// Segments narrower than this fraction of the object's feature size, with 0 in both
    /// enclosures, count as a (tangent) root.
    pub tolerance: f64,
    /// Refinement stops when the bracket is narrower than this fraction of the feature size.
    pub refine_tolerance: f64,
    /// Whether a monotone segment is refined directly (false for the certified reference).
    pub monotone_shortcut: bool,
    /// Whether a search first splits a segment around its guess (false for the certified
    /// reference, which halves only).
    pub follows_guesses: bool,
    /// The most enclosures and refinement steps one search may take.
    pub work_cap: u64,
}

/// The root function a restriction searched with stands for, and the memo of its end values.
#[derive(Clone, Copy)]
struct Whole<'a> {
    root: &'a RootFn,
    ends: &'a EndMemo,
}

/// What the ends of a monotone segment say.
enum Ends {
    /// F changes sign (or vanishes at an end): a root, certified or not.
    Root(Root),
    /// Both ends have the same certified sign: no root.
    None,
    /// An end's enclosure is empty: nothing is decided.
    Undecided,
}

impl IntervalSolver {
    /// The default solver: isolation to `tolerance` of the feature size, refinement 10⁻³ finer
    /// (10⁻¹⁰ of it at the default 10⁻⁷: a hit's depth to 10⁻¹⁰ of the blob's size, where the
    /// last steps to 10⁻¹³ were Newton's and Illinois' rounding noise, a third of the steps).
    pub fn new(tolerance: f64, work_cap: u64) -> IntervalSolver {
        IntervalSolver {
            tolerance,
            refine_tolerance: tolerance * 1e-3,
            monotone_shortcut: true,
            follows_guesses: true,
            work_cap,
        }
    }

    /// The certified reference: dense subdivision to `tolerance`, no shortcut.
    pub fn reference(tolerance: f64, work_cap: u64) -> IntervalSolver {
        IntervalSolver {
            tolerance,
            refine_tolerance: tolerance,
            monotone_shortcut: false,
            follows_guesses: false,
            work_cap,
        }
    }

    /// The first root in `segment`, searched with `field`; where `whole` is given, `field` is
    /// its restriction ([`Solver::find_near`]): each segment `field` leaves undecided, and each
    /// monotone one whose ends' signs it cannot tell, is enclosed again with `whole`, and roots
    /// are refined with `whole`. Then the terms of every enclosure are counted here. A `guess`
    /// inside the segment cuts it in three first (see the module docs).
    #[allow(clippy::too_many_arguments)]
    fn isolate(
        &self,
        field: &RootFn,
        whole: Option<Whole>,
        ray: &Ray,
        segment: Interval,
        guess: Option<f64>,
        res: (Resolution, Option<Resolution>),
        work: &mut u64,
        c: &mut Counters,
    ) -> Option<Root> {
        let (isolation, refinement) = res;
        // At most one far half waits per level from the second down, beside the segment being
        // decided, and a guess's cut leaves two more parts waiting at the first level.
        let mut stack = [(Interval::EMPTY, 0usize); MAX_DEPTH + 3];
        let mut len = 0;
        // For `Any` (no refinement), the certified sign of F somewhere on the segment, once
        // one split point has one: see [`Probe`].
        let mut probe = refinement.is_none().then_some(Probe::Unknown);
        for part in around(segment, guess).into_iter().rev().flatten() {
            stack[len] = (part, usize::from(part != segment));
            len += 1;
        }
        while len > 0 {
            len -= 1;
            let (t, depth) = stack[len];
            if *work >= self.work_cap {
                c.capped += 1;
                return Some(Root {
                    t: t.mid(),
                    certified: false,
                });
            }
            let mut step = self.decide(field, whole, None, ray, t, refinement, work, c);
            let bottom = t.width() <= isolation.at(t.hi()) || depth >= MAX_DEPTH;
            if let (Step::Split { open, .. }, Some(whole)) = (&step, whole) {
                // Where the restriction's enclosures hold 0 even without its bound's width,
                // or mostly through their own width, the whole's would too: split without
                // asking it, except at the bottom, where only the whole may report a
                // tangent root.
                if !*open || bottom {
                    let near = Some(field);
                    step = self.decide(whole.root, None, near, ray, t, refinement, work, c);
                    c.term_visits += whole.root.centres().len() as u64;
                }
            }
            if whole.is_some() {
                c.term_visits += field.centres().len() as u64;
            }
            let straddles = match step {
                Step::Empty => continue,
                Step::Root(root) => return Some(root),
                Step::Split { straddles, .. } => straddles,
            };
            if bottom {
                return Some(Root {
                    t: t.mid(),
                    certified: false,
                });
            }
            let (near, far) = split(t, isolation.at(0.0));
            if let Some(probe) = probe.as_mut().filter(|_| straddles)
                && let Some(root) = probe.at(field, ray, near.hi(), work, c)
            {
                return Some(root);
            }
            stack[len] = (far, depth + 1);
            stack[len + 1] = (near, depth + 1);
            len += 2;
        }
        None
    }

    /// What one enclosure of `field` over `t` decides: no root, a root (refined to
    /// `refinement` with `whole` where given, else with `field` — helped by `near`, a
    /// restriction of it, where given: [`refine_near`]; without `refinement`, as [`Query::Any`]
    /// asks, not refined), or nothing.
    #[allow(clippy::too_many_arguments)]
    fn decide(
        &self,
        field: &RootFn,
        whole: Option<Whole>,
        near: Option<&RootFn>,
        ray: &Ray,
        t: Interval,
        refinement: Option<Resolution>,
        work: &mut u64,
        c: &mut Counters,
    ) -> Step {
        *work += 1;
        c.enclosures += 1;
        let e = field.search_enclose(ray, t);
        // An empty enclosure means F is undefined somewhere on T (a singular point, which
        // only a degenerate segment can be): treat it as undecided, never as "no root".
        if !e.f.is_empty() && !e.f.contains(0.0) {
            return Step::Empty;
        }
        if self.monotone_shortcut && !e.df.is_empty() && !e.df.contains(0.0) {
            match self.monotone(field, (whole, near), ray, t, e.ends, refinement, work, c) {
                Ends::Root(root) => return Step::Root(root),
                Ends::None => return Step::Empty,
                Ends::Undecided => {
                    return Step::Split {
                        open: false,
                        straddles: straddles(e.f),
                    };
                }
            }
        }
        // Whether the whole sum would decide nothing either: F and F' would hold 0 with the
        // left-out terms' bound shrunk to a point, or the bound is the lesser part of both
        // enclosures' widths (see [`BOUND_SHARE`]).
        let open = field.leaves_out().is_some_and(|l| {
            let (w, wd) = (l.hi - l.lo, 2.0 * l.gradient * ray.dir.length());
            let held = e.f.lo() + w < 0.0
                && e.f.hi() - w > 0.0
                && e.df.lo() + wd < 0.0
                && e.df.hi() - wd > 0.0;
            held || (w < BOUND_SHARE * e.f.width() && wd < BOUND_SHARE * e.df.width())
        });
        Step::Split {
            open,
            straddles: straddles(e.f),
        }
    }

    /// On a segment where F is monotone: the root, if the ends' signs differ. The ends' values
    /// are taken from the segment's enclosure when it computed them. With `whole` (`field` a
    /// restriction of it), an end whose sign `field` cannot tell decides nothing, and the root
    /// is refined with `whole`; with `near` (a restriction of `field`), the root is refined
    /// with `field` helped by `near`. Without `res` (a shadow ray's [`Query::Any`], which asks
    /// only whether there is a root) a certified sign change is the answer, unrefined: the
    /// bracket's midpoint.
    #[allow(clippy::too_many_arguments)]
    fn monotone(
        &self,
        field: &RootFn,
        (whole, near): (Option<Whole>, Option<&RootFn>),
        ray: &Ray,
        t: Interval,
        ends: Option<(Interval, Interval)>,
        res: Option<Resolution>,
        work: &mut u64,
        c: &mut Counters,
    ) -> Ends {
        let (a, b) = (t.lo(), t.hi());
        let (ea, eb) =
            ends.unwrap_or_else(|| (field.value_enclosure(ray, a), field.value_enclosure(ray, b)));
        if ea.is_empty() || eb.is_empty() {
            return Ends::Undecided;
        }
        // A restriction's end enclosure that holds 0 may do so only through its bound (a shadow
        // ray starts on the surface, where F is about 0): that end's sign is taken from `whole`.
        let (ea, eb) = match whole {
            Some(whole) => {
                let mut certain = |e: Interval, t: f64| {
                    if !e.contains(0.0) {
                        return e;
                    }
                    whole.ends.at(whole.root, ray, t, || {
                        c.term_visits += whole.root.centres().len() as u64;
                        whole.root.value_enclosure(ray, t)
                    })
                };
                (certain(ea, a), certain(eb, b))
            }
            None => (ea, eb),
        };
        if ea.is_empty() || eb.is_empty() {
            return Ends::Undecided;
        }
        let sign = |e: Interval| {
            if e.contains(0.0) {
                0
            } else if e.lo() > 0.0 {
                1
            } else {
                -1
            }
        };
        // An end where F's enclosure holds 0 is a point where F may vanish: a root within the
        // rounding of that end, but not a certified sign change.
        let at = |t: f64| {
            Ends::Root(Root {
                t,
                certified: false,
            })
        };
        match (sign(ea), sign(eb)) {
            // A restriction's enclosure holds 0 also where only its bound does.
            (0, _) => at(a),
            (_, 0) => at(b),
            (sa, sb) if sa != sb => {
                let Some(res) = res else {
                    return Ends::Root(Root {
                        t: 0.5 * (a + b),
                        certified: true,
                    });
                };
                // The ends' enclosures exclude 0, so their midpoints carry the certified signs;
                // the engine's are a few ulps wide, so the midpoints are also the values
                // refinement's first regula falsi step needs (a wider one only moves that step).
                let (fa, fb) = (ea.mid(), eb.mid());
                let budget = self.work_cap.saturating_sub(*work);
                let before = c.refinement_steps;
                let t = match (whole, near) {
                    (Some(w), _) => {
                        refine_near(field, w.root, ray, (a, fa), (b, fb), res, budget, c)
                    }
                    (None, Some(n)) => refine_near(n, field, ray, (a, fa), (b, fb), res, budget, c),
                    (None, None) => refine(field, ray, (a, fa), (b, fb), res, budget, c),
                };
                *work += c.refinement_steps - before;
                Ends::Root(Root { t, certified: true })
            }
            _ => Ends::None,
        }
    }
}

/// Below this share of a restriction's enclosure widths (of F's and of F''s), the bound on
/// the terms it leaves out is not what keeps it from deciding: its own overestimation is the
/// larger part, and the whole sum's enclosure, which has that overestimation too (and its
/// frozen terms' as well), would mostly not decide either. Such a segment is split without
/// asking the whole; its halves ask it where by then the bound is the larger part (the
/// restriction's own width shrinks with the segment, the bound's does not). On `grid64`'s
/// orthographic view at 512² the rule without this share asked the whole sum 22,003 times,
/// and 13,304 of those split all the same (nearly all one split below a ball's chord, where
/// the restriction decides one level down); with it, 601: 1,336 M → 987 M instructions, the
/// image byte-identical. Only when the whole is asked changes, never what an answer means:
/// at the bottom it is asked always.
const BOUND_SHARE: f64 = 0.5;

/// Whether F's enclosure over a segment reaches well to both sides of 0 — at least
/// [`PROBE_SHARE`] of its width each way — so that a point inside may have either sign.
fn straddles(f: Interval) -> bool {
    let w = f.width();
    !f.is_empty() && -f.lo() >= PROBE_SHARE * w && f.hi() >= PROBE_SHARE * w
}

/// The share of an enclosure's width that must lie on each side of 0 for an "any" search to
/// probe the segment's split point ([`Probe`]). Enclosures that barely reach across 0 are
/// mostly of segments near a surface the ray passes by, whose points all have one sign; a
/// probe there is a point enclosure spent for nothing. Instructions at 256² (0 / 0.1 / 0.25 /
/// 0.35 / 0.45): `soft-objects` 511.1 / 509.3 / 508.1 / 506.9 / 518.3 M, `pov-blob` 432.3 /
/// 428.4 / 425.0 / 423.0 / 423.2 M, `blinn-molecule` 552.6 / 549.2 / 546.7 / 546.6 /
/// 550.0 M, `fig5-bumps` 715.7 / 712.9 / 707.3 / 705.2 / 709.4 M (without probes 531.8,
/// 423.2, 551.0 and 707.4 M).
const PROBE_SHARE: f64 = 1.0 / 3.0;

/// The signs of F an "any" search has seen at the points where it split its segment. Two
/// certified opposite signs at points of one segment, over which F is continuous, bracket a
/// root between them (the intermediate value theorem), which is all [`Query::Any`] asks: a
/// shadow ray through a blocker is answered where a split point first falls inside the blocker,
/// instead of once the blocker's near side has been isolated in a monotone segment. Each probe
/// is one point enclosure ([`Counters::sign_probes`]), counted in the search's work.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Probe {
    /// No split point's sign was certified yet.
    Unknown,
    /// The first certified sign, at that parameter.
    Seen { t: f64, positive: bool },
}

impl Probe {
    /// Takes F's sign at `t`: the root bracketed, where it is certified and opposite to the one
    /// seen before (reported at the nearer of the two points).
    fn at(
        &mut self,
        field: &RootFn,
        ray: &Ray,
        t: f64,
        work: &mut u64,
        c: &mut Counters,
    ) -> Option<Root> {
        *work += 1;
        c.sign_probes += 1;
        let e = field.value_enclosure(ray, t);
        if e.is_empty() || e.contains(0.0) {
            return None;
        }
        let positive = e.lo() > 0.0;
        match *self {
            Probe::Unknown => {
                *self = Probe::Seen { t, positive };
                None
            }
            Probe::Seen {
                t: seen,
                positive: p,
            } => (p != positive).then_some(Root {
                t: seen.min(t),
                certified: true,
            }),
        }
    }
}

/// What one enclosure decides about a segment.
enum Step {
    /// No root in it.
    Empty,
    /// Its first root.
    Root(Root),
    /// Nothing: split it. `open`: the enclosures of a restriction hold 0 even without the
    /// width of what it leaves out, or that width is the lesser part of theirs
    /// ([`BOUND_SHARE`]), so the whole sum would decide nothing either (as a rule: it is
    /// asked at the bottom all the same).
    Split { open: bool, straddles: bool },
}

/// A segment whose end is more than this many times its start is split geometrically: 2⁴⁰,
/// so that ordinary segments (a shadow ray's [0, 1] at a tolerance of 10⁻⁸) are halved as
/// always, and only spans no halving could cover in MAX_DEPTH levels are not.
const SPAN: f64 = 1_099_511_627_776.0;

/// δ of a guess's cut, as a share of the segment's width. On `grid64`'s orthographic view at
/// 512² (instructions, one thread; the middle part [g − δ, g + δ] then): no guess 644.9 M; a
/// sixteenth 563.5 M; an eighth 564.2 M; a 32nd 580.2 M; a 128th 609.0 M; twice the distance
/// between the last two guesses, clamped to a 100th to an eighth, 562.5 M. Its middle part
/// [g − 2δ, g + δ]: 559.3 M ([g − δ, g + 2δ] 572.7 M).
const GUESS_SHARE: f64 = 1.0 / 16.0;

/// `t` cut around `guess` (see the module docs): its parts front to back, or `t` alone where
/// the guess is not strictly inside it or `t` is unbounded. The middle part is [g − 2δ,
/// g + δ], g at two thirds of it, where no halving of it splits: a guess that is exactly this
/// ray's root (a neighbour's in a symmetric view) is never a segment end, where the end's
/// enclosure would hold 0 and the hit would be uncertified.
fn around(t: Interval, guess: Option<f64>) -> [Option<Interval>; 3] {
    let (a, b) = (t.lo(), t.hi());
    let d = GUESS_SHARE * t.width();
    let Some(g) = guess.filter(|&g| g > a && g < b && d.is_finite()) else {
        return [Some(t), None, None];
    };
    let (lo, hi) = ((g - 2.0 * d).max(a), (g + d).min(b));
    // Empty parts (a guess within δ of an end) are left out; the rest still cover [a, b].
    let part = |x: f64, y: f64| {
        if x < y {
            Interval::new(x, y).ok()
        } else {
            None
        }
    };
    [part(a, lo), part(lo, hi), part(hi, b)]
}

/// Halves a segment, nearer half first. A segment that spans many orders of magnitude (a
/// blob's reach can be 10³⁰ times its radius, and the surface sits near the start) is split at
/// the geometric mean of its ends instead, so that each split halves the *exponent* range and
/// MAX_DEPTH splits reach any f64 scale: halving [0, 10¹⁵⁰] would need 500 levels to get to 1.
/// `floor` (> 0) stands in for a start at or below zero.
fn split(t: Interval, floor: f64) -> (Interval, Interval) {
    let (a, b) = (t.lo(), t.hi());
    let start = a.max(floor);
    if a >= 0.0 && b.is_finite() && b > SPAN * start {
        let m = start.sqrt() * b.sqrt();
        if m > a && m < b {
            return (
                Interval::new(a, m).unwrap_or(t),
                Interval::new(m, b).unwrap_or(t),
            );
        }
    }
    t.bisect()
}

impl IntervalSolver {
    /// The first root in `segments` (sorted), searched with `field` — a restriction of
    /// `whole`, where given (see [`IntervalSolver::isolate`]). Nearest first, so the first root
    /// found is the first along the ray; a shadow ray's "any" is satisfied by the same search.
    /// The guess is followed for [`Query::First`] only: an "any" search stops at its first
    /// certified sign change, unrefined, and its segments mostly decide at once.
    #[allow(clippy::too_many_arguments)]
    fn search(
        &self,
        field: &RootFn,
        whole: Option<Whole>,
        ray: &Ray,
        segments: &[Interval],
        query: Query,
        guess: Option<f64>,
        c: &mut Counters,
    ) -> Option<Root> {
        // The whole's feature size and tolerances: a restriction has the same. Any root will
        // do for `Any`: its certified sign changes are not refined.
        let sized = whole.map_or(field, |w| w.root);
        let res = (
            Resolution::new(sized, ray, self.tolerance),
            (query == Query::First).then(|| Resolution::new(sized, ray, self.refine_tolerance)),
        );
        let mut work = 0;
        // A bump's enclosures decide nothing over a phase range wider than a few radians:
        // such a segment is searched in pieces narrower than that, front to back (they cover
        // it, each starting where the one before ends, so the first root found is the first).
        let piece = sized
            .phase_rate()
            .map(|rate| PIECE_PHASE / (rate * ray.dir.length()));
        let guess =
            guess.filter(|_| self.follows_guesses && query == Query::First && piece.is_none());
        segments.iter().find_map(|&s| {
            let pieces = piece.map_or(1.0, |p| (s.width() / p).ceil().clamp(1.0, MAX_PIECES));
            // NaN (a zero or infinite width over a zero or infinite piece): one piece.
            let pieces = if pieces >= 1.0 { pieces } else { 1.0 };
            let n = pieces as usize;
            let at = |j: usize| match j {
                0 => s.lo(),
                _ if j == n => s.hi(),
                _ => s.lo() + s.width() * j as f64 / pieces,
            };
            (0..n).find_map(|k| {
                let t = Interval::new(at(k), at(k + 1)).unwrap_or(s);
                // A bumpy segment from the ray's origin (a shadow ray's, which starts on the
                // surface, where F is about 0): its first piece is never decided whole, so it
                // is searched as its two halves without the enclosure of the whole.
                if k == 0 && t.lo() == 0.0 && piece.is_some() {
                    let (near, far) = t.bisect();
                    return self
                        .isolate(field, whole, ray, near, guess, res, &mut work, c)
                        .or_else(|| {
                            self.isolate(field, whole, ray, far, guess, res, &mut work, c)
                        });
                }
                self.isolate(field, whole, ray, t, guess, res, &mut work, c)
            })
        })
    }
}

/// The widest phase range a piece of a bumpy model's segment spans, in radians: wider, the
/// ripple's sin and cos over a piece are [−1, 1] (beyond 5.9) and the top levels of its split
/// decide nothing; narrower, the pieces in front of a hit cost more than the split saved.
/// `fig5-bumps` at 256², instructions: none 1,084 M, 1.5 1,272 M, 2 1,083 M, 3 926 M, 4.5
/// 881 M, 5 877 M, 8 910 M, 12 961 M, 20 1,011 M.
const PIECE_PHASE: f64 = 5.0;
/// The most pieces a segment is cut into (NaN or huge counts included).
const MAX_PIECES: f64 = 64.0;

impl Solver for IntervalSolver {
    fn find(
        &self,
        field: &RootFn,
        ray: &Ray,
        segments: &[Interval],
        query: Query,
        guess: Option<f64>,
        c: &mut Counters,
    ) -> Option<Root> {
        self.search(field, None, ray, segments, query, guess, c)
    }

    fn find_near(
        &self,
        near: &RootFn,
        whole: &RootFn,
        ray: &Ray,
        segments: &[Interval],
        query: Query,
        guess: Option<f64>,
        ends: &EndMemo,
        c: &mut Counters,
    ) -> Option<Root> {
        let whole = Some(Whole { root: whole, ends });
        self.search(near, whole, ray, segments, query, guess, c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use gse_core::engine::LeftOut;
    use gse_core::{AnyField, BumpFn, GravityPoint, GseModel, Ripple, ShapeFamily, ShapeFn};

    /// A blob around the origin with a far point and a faint ripple, searched through F's
    /// generic formula (the reference root function), whose value exactly at a gravity point
    /// is empty (d_max / 0).
    fn blob() -> RootFn {
        let pts = vec![
            GravityPoint::new(DVec3::ZERO, 1.0).unwrap(),
            GravityPoint::new(DVec3::new(100.0, 0.0, 0.0), 1e-6).unwrap(),
        ];
        let shape = ShapeFn::new(ShapeFamily::InversePower, 2.0).unwrap();
        let faint = BumpFn::Ripple(Ripple::new(1e-9, 1.0, 0.0).unwrap());
        RootFn::reference(&AnyField::Gse(
            GseModel::new(pts, 0.4, shape, faint).unwrap(),
        ))
    }

    #[test]
    fn an_empty_end_enclosure_decides_nothing() {
        let field = blob();
        // The ray passes exactly through the gravity point at t = 2.
        let ray = Ray::new(DVec3::new(-2.0, 0.0, 0.0), DVec3::X);
        let at = field.value_enclosure(&ray, 2.0);
        assert!(at.is_empty(), "{at}");
        let solver = IntervalSolver::new(1e-7, 1_000_000);
        let res = Resolution::new(&field, &ray, solver.refine_tolerance);
        let (mut work, mut c) = (0, Counters::default());
        let seg = Interval::new(2.0, 2.6).unwrap();
        assert!(matches!(
            solver.monotone(
                &field,
                (None, None),
                &ray,
                seg,
                None,
                Some(res),
                &mut work,
                &mut c
            ),
            Ends::Undecided
        ));
        // The search goes on past the point to where the ray leaves the blob (F < 0 inside,
        // F(2.6) > 0), a certified root — not the gravity point itself.
        assert!(field.value(ray.at(2.6)) > 0.0);
        let root = solver
            .find(&field, &ray, &[seg], Query::First, None, &mut c)
            .expect("the exit");
        assert!(root.certified && root.t > 2.2, "{root:?}");
        assert!(field.value(ray.at(root.t)).abs() < 1e-6);
    }

    /// A soft object whose second atom, a larger one of negative strength on the first,
    /// carves it all away: F < 0 everywhere, so no ray has a root. An "any" search with only
    /// the first atom and a wide bound for the other (the cells' searches are such) sees point
    /// enclosures at its split points that hold 0 with the first atom's sign at their middle —
    /// which says "inside" near the centre: a probe that took that sign would report a root.
    /// It finds none.
    #[test]
    fn a_probe_takes_only_certified_signs() {
        use gse_core::{CompactAtom, SoftObjects};
        let atoms = vec![
            CompactAtom::new(DVec3::ZERO, 1.0, 1.0).unwrap(),
            CompactAtom::new(DVec3::ZERO, 1.5, -1.01).unwrap(),
        ];
        // The second atom's falloff is wider and stronger everywhere: F < 0. A low threshold
        // makes the whole sum's enclosures reach far to both sides of 0, where the search
        // probes.
        let whole = RootFn::of(&AnyField::Soft(SoftObjects::new(atoms, 0.05).unwrap()));
        // Far wider than anything the second atom adds to S (its strength over the
        // threshold, about 20, and a gradient of at most 2 · 20 · 2.7 / 1.5).
        let near = whole.restricted_leaving(&[0], Some(LeftOut::constant(-100.0, 100.0, 1e3)));
        let solver = IntervalSolver::new(1e-7, 1_000_000);
        let ends = EndMemo::default();
        let mut probes = 0;
        for k in 0..100 {
            let y = -1.0 + 2.0 * f64::from(k) / 99.0;
            let ray = Ray::new(DVec3::new(-3.0, y, 0.1), DVec3::new(1.0, 0.02, 0.0));
            let seg = [Interval::new(0.0, 6.0).unwrap()];
            let mut c = Counters::default();
            let any = solver.find_near(&near, &whole, &ray, &seg, Query::Any, None, &ends, &mut c);
            assert!(any.is_none(), "ray {k}: {any:?}");
            probes += c.sign_probes;
        }
        assert!(probes > 100, "{probes} probes");
    }

    /// A shadow ray's `Any` finds a root exactly where `First` does, certified where First's
    /// is, without refinement steps — with sign probes at its split points, which grazing rays
    /// (whose points near the blob have F about 0) would fool if an uncertain sign were taken.
    #[test]
    fn any_root_is_found_where_the_first_is_and_is_not_refined() {
        let field = blob();
        let solver = IntervalSolver::new(1e-7, 1_000_000);
        let seg = [Interval::new(0.0, 4.0).unwrap()];
        let (mut met, mut probed) = (0, 0);
        for k in 0..200 {
            // Rays across the blob, some missing it, some grazing it.
            let y = -1.2 + 2.4 * f64::from(k) / 199.0;
            let ray = Ray::new(DVec3::new(-2.0, y, 0.3 * y), DVec3::new(1.0, 0.05, 0.0));
            let (mut first_c, mut any_c) = (Counters::default(), Counters::default());
            let first = solver.find(&field, &ray, &seg, Query::First, None, &mut first_c);
            let any = solver.find(&field, &ray, &seg, Query::Any, None, &mut any_c);
            assert_eq!(
                first.is_some(),
                any.is_some(),
                "ray {k}: {first:?} against {any:?}"
            );
            if let (Some(f), Some(a)) = (first, any) {
                met += 1;
                assert_eq!(f.certified, a.certified, "ray {k}");
                assert!(f.certified, "ray {k} through the blob is decided");
                assert!(
                    first_c.refinement_steps > 0 && any_c.refinement_steps == 0,
                    "ray {k}"
                );
                assert!(a.t >= 0.0 && a.t <= 4.0, "ray {k}: {a:?}");
            }
            probed += usize::from(any_c.sign_probes > 0);
        }
        // Both kinds of ray are asked: about a third of them meet the blob; and the "any"
        // search probes the points where it splits (fails if it never does).
        assert!(met > 40 && met < 160, "{met} rays met the blob");
        assert!(probed > 20, "{probed} rays probed");
    }

    #[test]
    fn a_search_stops_at_the_work_cap_and_says_so() {
        let field = blob();
        let ray = Ray::new(DVec3::new(-2.0, 0.3, 0.0), DVec3::X);
        let solver = IntervalSolver::new(1e-7, 3);
        let mut c = Counters::default();
        let seg = [Interval::new(0.0, 4.0).unwrap()];
        let root = solver.find(&field, &ray, &seg, Query::First, None, &mut c);
        assert_eq!(c.capped, 1);
        assert!(c.enclosures <= 3);
        assert!(
            root.is_some_and(|r| !r.certified),
            "undecided space is not reported empty"
        );
    }

    /// A guess's cut covers the segment in order, whatever the guess: inside, within δ of an
    /// end, at or beyond an end, NaN, infinite; and an unbounded segment is left whole.
    #[test]
    fn a_guess_cuts_a_segment_into_parts_that_cover_it_in_order() {
        let t = Interval::new(1.0, 3.0).unwrap();
        let tiny = 1e-300;
        for g in [
            1.5,
            2.0,
            1.0 + 1e-9,
            3.0 - 1e-9,
            1.0 + tiny,
            1.0,
            3.0,
            0.0,
            7.0,
            f64::NAN,
            f64::INFINITY,
        ] {
            let parts: Vec<Interval> = around(t, Some(g)).into_iter().flatten().collect();
            assert_eq!(parts.first().map(|p| p.lo()), Some(1.0), "guess {g}");
            assert_eq!(parts.last().map(|p| p.hi()), Some(3.0), "guess {g}");
            for w in parts.windows(2) {
                assert_eq!(w[0].hi(), w[1].lo(), "guess {g}: {parts:?}");
            }
            let inside = g > 1.0 && g < 3.0;
            assert_eq!(parts.len() > 1, inside, "guess {g}: {parts:?}");
            if g == 2.0 {
                assert_eq!(parts[1], Interval::new(1.75, 2.125).unwrap());
            }
        }
        let open = Interval::new(0.0, f64::INFINITY).unwrap();
        assert_eq!(around(open, Some(5.0)), [Some(open), None, None]);
        assert_eq!(around(t, None), [Some(t), None, None]);
    }

    /// Two blobs along a fan of rays, each crossing the surface four times: whatever the guess
    /// — at any of the four roots, between them, at the segment's ends — the search finds the
    /// first root the guessless one finds (fails if the middle part is searched first, or a
    /// part is skipped). Guesses from the ray before, as a tile gives them, save enclosures
    /// (fails if the guess is ignored); the reference ignores them.
    #[test]
    fn a_guess_moves_the_splits_never_the_first_root() {
        let pts = vec![
            GravityPoint::new(DVec3::ZERO, 1.0).unwrap(),
            GravityPoint::new(DVec3::new(3.0, 0.0, 0.0), 1.0).unwrap(),
        ];
        let shape = ShapeFn::new(ShapeFamily::InversePower, 2.0).unwrap();
        let field = RootFn::of(&AnyField::Gse(
            GseModel::new(pts, 0.5, shape, BumpFn::None).unwrap(),
        ));
        let solver = IntervalSolver::new(1e-7, 1_000_000);
        let seg = [Interval::new(0.0, 8.0).unwrap()];
        let (mut guessed, mut plain) = (Counters::default(), Counters::default());
        let mut last = None;
        let mut met = 0;
        for k in 0..100 {
            let y = -0.4 + 0.8 * f64::from(k) / 99.0;
            let ray = Ray::new(DVec3::new(-2.0, y, 0.1), DVec3::X);
            let mut c = Counters::default();
            let first = solver.find(&field, &ray, &seg, Query::First, None, &mut plain);
            let Some(first) = first else {
                continue;
            };
            met += 1;
            // The roots along the ray: the first, then the others from just past each.
            let mut roots = vec![first.t];
            while let Some(r) = solver.find(
                &field,
                &ray,
                &[Interval::new(roots.last().unwrap() + 1e-3, 8.0).unwrap()],
                Query::First,
                None,
                &mut c,
            ) {
                roots.push(r.t);
            }
            assert_eq!(roots.len(), 4, "ray {k}: {roots:?}");
            let mut guesses = roots.clone();
            guesses.extend(roots.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            guesses.extend([0.0, 1e-9, 8.0 - 1e-9, 8.0, -1.0, 9.0]);
            for g in guesses {
                let found = solver.find(&field, &ray, &seg, Query::First, Some(g), &mut c);
                let found = found.unwrap_or_else(|| panic!("ray {k}, guess {g}: no root"));
                assert!(
                    found.certified,
                    "ray {k}, guess {g}: {found:?}, roots {roots:?}, first {first:?}"
                );
                assert!(
                    (found.t - first.t).abs() < 1e-9,
                    "ray {k}, guess {g}: {} against {}",
                    found.t,
                    first.t
                );
            }
            let found = solver.find(&field, &ray, &seg, Query::First, last, &mut guessed);
            assert!(
                found.is_some_and(|f| (f.t - first.t).abs() < 1e-9),
                "ray {k}"
            );
            last = Some(first.t);
            let reference = IntervalSolver::reference(1e-7, 1_000_000);
            let (mut with, mut without) = (Counters::default(), Counters::default());
            let a = reference.find(&field, &ray, &seg, Query::First, Some(first.t), &mut with);
            let b = reference.find(&field, &ray, &seg, Query::First, None, &mut without);
            assert_eq!((a, with.enclosures), (b, without.enclosures), "ray {k}");
        }
        assert!(met > 50, "{met} rays met the blobs");
        assert!(
            guessed.enclosures < plain.enclosures,
            "{} enclosures with the last ray's guess, {} without",
            guessed.enclosures,
            plain.enclosures
        );
    }

    #[test]
    fn huge_spans_split_geometrically() {
        let t = Interval::new(0.0, 1e150).unwrap();
        let (near, far) = split(t, 1e-8);
        assert!(near.hi() < 1e72 && near.hi() > 1e70, "{near}");
        assert_eq!((near.lo(), far.hi()), (0.0, 1e150));
        let (a, _) = split(Interval::new(1.0, 3.0).unwrap(), 1e-8);
        assert_eq!(a.hi(), 2.0);
    }

    /// A bumpy model's segments are searched in pieces (`PIECE_PHASE`), its reference root
    /// function's whole: both find the same first hit on every ray of a fan through the blob,
    /// on a segment that ends just past that root (fails if the last piece is skipped or the
    /// pieces are searched out of order), and from just in front of it, where the first piece
    /// is searched in halves.
    #[test]
    fn a_bumpy_model_searched_in_pieces_finds_the_first_root() {
        let pts = vec![
            GravityPoint::new(DVec3::ZERO, 1.0).unwrap(),
            GravityPoint::new(DVec3::new(0.9, 0.2, 0.0), 1.0).unwrap(),
        ];
        let shape = ShapeFn::new(ShapeFamily::InversePower, 2.0).unwrap();
        let ripple = BumpFn::Ripple(Ripple::new(0.3, 0.15, 0.0).unwrap());
        let field = AnyField::Gse(GseModel::new(pts, 0.7, shape, ripple).unwrap());
        let (fast, reference) = (RootFn::of(&field), RootFn::reference(&field));
        assert!(fast.phase_rate().is_some() && reference.phase_rate().is_none());
        let solver = IntervalSolver::new(1e-7, 1_000_000);
        let (mut hits, mut near_half, mut far_half) = (0, 0, 0);
        for i in 0..200 {
            let y = -1.0 + 2.0 * f64::from(i) / 199.0;
            let ray = Ray::new(DVec3::new(-3.0, y, 0.3), DVec3::new(1.0, -0.1 * y, 0.0));
            let segments = [Interval::new(0.0, 8.0).unwrap()];
            let mut c = Counters::default();
            let a = solver.find(&fast, &ray, &segments, Query::First, None, &mut c);
            let b = solver.find(&reference, &ray, &segments, Query::First, None, &mut c);
            match (a, b) {
                (Some(a), Some(b)) => {
                    hits += 1;
                    assert!((a.t - b.t).abs() < 1e-6, "ray {i}: {} against {}", a.t, b.t);
                    // A segment ending just past the root: it lies in the last piece.
                    let short = [Interval::new(0.0, b.t + 0.01).unwrap()];
                    let a = solver.find(&fast, &ray, &short, Query::First, None, &mut c);
                    assert!(
                        a.is_some_and(|a| (a.t - b.t).abs() < 1e-6),
                        "ray {i}: {a:?}"
                    );
                    // From just in front of the root, as a shadow ray starts: the root in the
                    // first piece's near half or its far one (fails if either is skipped or
                    // they are searched out of order).
                    for lead in [0.01, 0.03, 0.05, 0.07, 0.09, 0.11] {
                        let from = Ray::new(ray.at(b.t - lead), ray.dir);
                        let span = [Interval::new(0.0, lead + 0.3).unwrap()];
                        let a = solver.find(&fast, &from, &span, Query::First, None, &mut c);
                        let r = solver.find(&reference, &from, &span, Query::First, None, &mut c);
                        let (Some(a), Some(r)) = (a, r) else {
                            panic!("ray {i} from {lead} before: {a:?} against {r:?}")
                        };
                        assert!(
                            (a.t - r.t).abs() < 1e-6,
                            "ray {i}, {lead}: {a:?} against {r:?}"
                        );
                        near_half += usize::from(r.t < 0.05);
                        far_half += usize::from(r.t > 0.07 && r.t < 0.11);
                    }
                }
                (None, None) => {}
                _ => panic!("ray {i}: {a:?} against {b:?}"),
            }
        }
        assert!(hits > 100, "{hits} hits");
        assert!(near_half > 100 && far_half > 100, "{near_half}, {far_half}");
    }
}
