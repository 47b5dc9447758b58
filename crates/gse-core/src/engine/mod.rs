//! The enclosure engine: one fast, sound root function for every field made of per-point terms.
//!
//! Every field family GSE renders is, up to a positive factor, a sum of one term per gravity
//! point or atom, each a function of one distance:
//!
//! | field | root function S (S = c·F, c > 0) | term shape |
//! |---|---|---|
//! | GSE `inverse-power` k, no bumps | F / (d_max^k d^(1−k)) = Σ φ_i h(d_i/d) | [`InversePower`] |
//! | GSE `constant`, no bumps; any one-point model | F / d = Σ φ_i (d_i/d − 1) | [`Linear`] |
//! | Blinn | F / T = 1 − Σ e^{B_i (r_i²/R_i² − 1)} | [`BlinnTerm`] |
//! | Wyvill | F = T − Σ s_i C(r_i²/R_i²) | [`WyvillTerm`] |
//! | POV-Ray's blob | F = T − Σ s_i (1 − r_i²/R_i²)² | [`PovBlobTerm`] |
//!
//! A family states its term's facts once, as a [`TermShape`]: where h and h' are monotone and
//! where they peak, hence their exact ranges over a range of the argument, in plain f64 with
//! outward rounding bounds derived in [`shapes`]. [`TermSum`] does the rest for all of them —
//! the argument's range over a region (a ray segment; an axis-aligned box for meshing; a
//! tile's [`FrustumSlab`] for tile culling), the sum, its rounding, the point values a search
//! needs — in a few flops per term where the generic `Dual<Interval>` formula takes dozens of
//! directed-rounding interval operations.
//!
//! [`RootFn`] chooses an object's root function once, when it is built: the engine's sum when
//! the family has a shape ([`GseSum`] for the GSE terms of two arguments, d_i and d_max), else F
//! itself through the field's own enclosure (only a non-integer k with a bump). The model types
//! know nothing of the engine; the engine reads them.
//!
//! The term loops run [`LANES`] terms at a time in branch-free code the compiler vectorises,
//! compiled for the baseline CPU, for AVX2 and (the two-argument terms of models of more than
//! four points, eight at a time) for AVX-512, chosen at run time (`simd.rs`, the workspace's
//! only `unsafe` calls, each after its CPU check) — and computing the same bits every way.
//! The two-argument terms run in lanes too (`wide_lanes.rs`), with the engine's own e^x, sin and
//! cos ([`exp`], [`trig`]): plain f64 with proven error bounds, where libm's calls would keep
//! the lanes scalar and rest on a measured bound.
//! [`RootFn::reference`] is the independent second opinion: F itself in the generic
//! `Dual<Interval>` enclosure, sharing no code with the engine.

pub mod dd;
pub mod exp;
mod gse_sum;
pub mod shape;
pub mod shapes;
mod simd;
mod slab;
mod sum;
pub mod trig;
mod wide;
mod wide_lanes;

pub use gse_sum::GseSum;
pub use shape::{Arg, LANES, LaneRanges, Lanes, Span, TermShape};
pub use shapes::{BlinnTerm, InversePower, Linear, PovBlobTerm, WyvillTerm};
pub use slab::{FrustumSlab, Pencil};
pub use sum::{LeftOut, Term, TermSum};
pub(crate) use sum::{finite_mag, ray_point, sum_interval};

use crate::BlinnBlobs;
use crate::ball_tree::{BallTree, Gathered};
use crate::beam::Cone;
use crate::blob_balls::surface_balls;
use crate::bounds::Ball;
use crate::compact::{CompactBlobs, Falloff};
use crate::field::{Enclosure, Field};
use crate::model::{BumpFn, GseModel, ShapeFamily};
use crate::object::AnyField;
use crate::ray::Ray;
use glam::DVec3;
use gse_interval::Interval;

/// An object's root function, chosen once (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct RootFn {
    kind: Kind,
    feature_size: f64,
    centres: Vec<DVec3>,
    /// For a family whose terms are exactly 0 (Wyvill's, POV-Ray's) or bounded and tiny
    /// (Blinn's) outside their atoms' balls: the hierarchy of those balls, term i's ball i,
    /// and what the terms of the atoms whose balls a ray misses add. See
    /// [`RootFn::local_chords`].
    local: Option<Local>,
}

/// The atoms' balls a ray search restricts to, and what every atom outside its ball adds.
#[derive(Clone, Debug, PartialEq)]
struct Local {
    tree: BallTree,
    /// `None` where a term is exactly 0 outside its ball.
    left_out: Option<LeftOut>,
    /// Each atom's surface ball ([`crate::blob_balls`]), inside its ball in `tree`: the
    /// surface lies in their union. `None` for an atom whose term is never positive.
    surface: Vec<Option<Ball>>,
    /// Where a ray search looks within each atom's chord (see [`Search`]).
    search: Vec<Search>,
    /// The surface balls' hierarchy, where they are far smaller than the atoms' balls (so that
    /// a ray can be told it misses the surface at the cost of a walk).
    surface_tree: Option<BallTree>,
}

/// Which part of an atom's chord a ray search looks in.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Search {
    /// None: the atom's term is never positive, so the surface is not in its ball.
    Nothing,
    /// The whole chord: the surface ball is nearly the atom's ball, and clipping it would cost
    /// more than it saves.
    Whole,
    /// The chord of this surface ball.
    Within(Ball),
}

/// A surface ball is clipped when its radius is below this share of the atom's ball's.
const CLIP_BELOW: f64 = crate::blob_balls::WORTH;
/// The surface balls get their own hierarchy, walked before an atom's chords, when their
/// volume is below this share of the atoms' balls'.
const WALK_BELOW: f64 = 0.5;

impl Local {
    /// The atoms' balls' hierarchy, what those outside their balls add, and the surface balls
    /// (`surface`, in atom order; `reach` the atoms' balls in atom order).
    fn new(
        tree: BallTree,
        left_out: Option<LeftOut>,
        surface: Vec<Option<Ball>>,
        reach: &[Ball],
    ) -> Local {
        let search = surface
            .iter()
            .zip(reach)
            .map(|(s, r)| match s {
                None => Search::Nothing,
                Some(b) if b.radius < CLIP_BELOW * r.radius => Search::Within(*b),
                Some(_) => Search::Whole,
            })
            .collect();
        let volume = |r: f64| r * r * r;
        let inner: f64 = surface.iter().flatten().map(|b| volume(b.radius)).sum();
        let outer: f64 = reach.iter().map(|b| volume(b.radius)).sum();
        let surface_tree = (inner < WALK_BELOW * outer)
            .then(|| BallTree::new(&surface.iter().flatten().copied().collect::<Vec<_>>()));
        Local {
            tree,
            left_out,
            surface,
            search,
            surface_tree,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Kind {
    InversePower(TermSum<InversePower>),
    Linear(TermSum<Linear>),
    Blinn(TermSum<BlinnTerm>),
    Wyvill(TermSum<WyvillTerm>),
    PovBlob(TermSum<PovBlobTerm>),
    Gse(GseSum),
    /// F itself, through the field's tightest enclosure.
    Field(AnyField),
    /// F itself, through the generic `Dual<Interval>` enclosure.
    Reference(AnyField),
}

/// How a root function is computed, as `gse check` reports it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RootKind {
    /// The engine's term sum, with this shape.
    Terms(&'static str),
    /// F itself, through the field's own enclosure.
    Field,
    /// F itself, through the generic `Dual<Interval>` enclosure (the reference).
    Reference,
}

impl std::fmt::Display for RootKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RootKind::Terms(shape) => write!(f, "the engine's {shape} terms"),
            RootKind::Field => f.write_str("F's own enclosure"),
            RootKind::Reference => f.write_str("F's generic Dual<Interval> enclosure"),
        }
    }
}

/// `$body` for whichever [`TermSum`] `kind` holds — the one-argument shapes, each its own
/// monomorphic code — and the remaining arms as given.
macro_rules! on_term_sum {
    ($kind:expr, $s:ident => $body:expr, $($rest:tt)*) => {
        match $kind {
            Kind::InversePower($s) => $body,
            Kind::Linear($s) => $body,
            Kind::Blinn($s) => $body,
            Kind::Wyvill($s) => $body,
            Kind::PovBlob($s) => $body,
            $($rest)*
        }
    };
}

/// `$body` with the lane count `$n` a [`GseSum`] `$s` is enclosed at: for more than one chunk
/// eight lanes, on every CPU (so that the bits do not depend on it), compiled for AVX-512
/// where there is one (`simd.rs`); else four, in the widest build.
macro_rules! on_gse_lanes {
    ($s:expr, $n:ident => $body:expr) => {
        if $s.len() > LANES {
            const $n: usize = 2 * LANES;
            simd::avx512_copy(
                #[inline(always)]
                || $body,
            )
        } else {
            const $n: usize = LANES;
            simd::widest(
                #[inline(always)]
                || $body,
            )
        }
    };
}

impl RootFn {
    /// The fastest sound root function of `field`.
    pub fn of(field: &AnyField) -> RootFn {
        let kind = match field {
            AnyField::Gse(m) => gse_terms(m).unwrap_or_else(|| Kind::Field(field.clone())),
            AnyField::Blinn(m) => Kind::Blinn(blinn_terms(m)),
            AnyField::Soft(m) => Kind::Wyvill(compact_terms(m, WyvillTerm)),
            AnyField::Blob(m) => Kind::PovBlob(compact_terms(m, PovBlobTerm)),
        };
        RootFn::with(kind, field)
    }

    /// F itself in the generic `Dual<Interval>` enclosure: shares no code with the engine or
    /// with the tightened enclosures, so a reference search with it is an independent check.
    pub fn reference(field: &AnyField) -> RootFn {
        RootFn::with(Kind::Reference(field.clone()), field)
    }

    fn with(kind: Kind, field: &AnyField) -> RootFn {
        let local = match (&kind, field) {
            (Kind::Wyvill(_), AnyField::Soft(m)) => Some(support_balls(m)),
            (Kind::PovBlob(_), AnyField::Blob(m)) => Some(support_balls(m)),
            (Kind::Blinn(_), AnyField::Blinn(m)) => blinn_balls(m),
            _ => None,
        };
        RootFn {
            kind,
            feature_size: field.feature_size(),
            centres: field.centres(),
            local,
        }
    }

    /// Which atoms can matter along a ray, and where — for a family whose terms are exactly 0
    /// (Wyvill's, POV-Ray's) or bounded (Blinn's) outside their atoms' balls: each atom whose
    /// ball meets `range`, with its chord cut to `range`, into `chords` sorted by where the
    /// chords start; `false` (nothing written) for any other root function.
    ///
    /// Sound because the hierarchy reports every ball whose exact chord meets `range`
    /// ([`BallTree::for_each_chord`]): an atom not reported is farther than its radius from
    /// every point of the ray in `range`, where K(r²/R²) = 0 exactly — or, for Blinn's atoms,
    /// beyond its cut-off radius for a total share of 10⁻¹² ([`BLINN_LEFT_OUT`]), where its
    /// term is bounded ([`crate::BlinnAtom::cut_off`]). So on any part P of `range` only the
    /// atoms whose chords meet P can matter, and a search of P may
    /// [restrict](RootFn::restrict_into) to them — the same function on P, in k terms instead
    /// of n, or for Blinn's within the interval every left-out atom's bounds add up to
    /// ([`LeftOut`]), which the restricted sum adds to every enclosure. The renderer takes a
    /// ray through a large molecule that way, a few atoms at a time, front to back.
    ///
    /// With `among`, the hierarchy of the atoms [gathered](RootFn::gather_in_cone) for a cone
    /// that holds `ray`, only those are walked: the same chords, from a far smaller tree.
    pub fn local_chords(
        &self,
        ray: &Ray,
        range: Interval,
        among: Option<&BallTree>,
        chords: &mut Vec<(u32, Interval)>,
    ) -> bool {
        let Some(tree) = &self.local else {
            return false;
        };
        chords.clear();
        among
            .unwrap_or(&tree.tree)
            .for_each_chord(ray, range, |i, chord| chords.push((i, chord)));
        sort_chords(chords);
        true
    }

    /// For a root function with [`RootFn::local_chords`], the part of atom `i`'s `chord` along
    /// `ray` that a search must look in: the surface lies in the union of the atoms' surface
    /// balls ([`crate::blob_balls`]), so a search of the atoms' chords may keep to their
    /// chords of those. `None` where that part is empty; the whole chord where the root
    /// function has no atoms' balls.
    pub fn search_part(&self, i: u32, ray: &Ray, chord: Interval) -> Option<Interval> {
        let Some(local) = &self.local else {
            return Some(chord);
        };
        match local.search.get(i as usize)? {
            Search::Nothing => None,
            Search::Whole => Some(chord),
            Search::Within(b) => {
                let (a, z) = b.clip(ray)?;
                let part = chord.intersection(Interval::new(a, z).ok()?);
                (!part.is_empty()).then_some(part)
            }
        }
    }

    /// For a root function with [`RootFn::local_chords`], the ball within which atom `i`'s
    /// part of the surface lies, given the atom's own ball `atom` (the union of these holds the
    /// surface: [`crate::blob_balls`]); `None` where it has none. `atom` for any other.
    pub fn surface_ball(&self, i: u32, atom: Ball) -> Option<Ball> {
        let Some(local) = &self.local else {
            return Some(atom);
        };
        match local.search.get(i as usize)? {
            Search::Nothing => None,
            Search::Whole => Some(atom),
            Search::Within(b) => Some(*b),
        }
    }

    /// Whether `ray` may meet the surface within `range`: false only for a root function with
    /// [`RootFn::local_chords`] whose atoms' surface balls ([`crate::blob_balls`]) the ray
    /// misses there, when those are far smaller than the atoms' balls (else the walk is not
    /// made, and the answer is true).
    pub fn may_hold_surface(&self, ray: &Ray, range: Interval) -> bool {
        self.local
            .as_ref()
            .and_then(|l| l.surface_tree.as_ref())
            .is_none_or(|t| t.meets_any(ray, range))
    }

    /// Whether no ray `cone` holds passes any of the atoms' surface balls, and so none can meet
    /// the surface: [`RootFn::may_hold_surface`] for a whole bundle of rays, from one walk of
    /// the surface balls' hierarchy ([`BallTree::gather_in_cone`] keeps every ball a held ray
    /// meets). False where the root function has no surface balls' hierarchy to tell by.
    pub fn misses_surface_in(&self, cone: &Cone) -> bool {
        self.local
            .as_ref()
            .and_then(|l| l.surface_tree.as_ref())
            .is_some_and(|t| t.gather_in_cone(cone, 1).meets_nothing())
    }

    /// Whether rays are searched with only the atoms whose balls they pass
    /// ([`RootFn::local_chords`]).
    pub fn is_local(&self) -> bool {
        self.local.is_some()
    }

    /// What the atoms whose balls a ray misses add to S where they are left out
    /// ([`RootFn::restrict_into`]): `None` where that is exactly 0 (the compact families) or
    /// nothing is left out.
    pub fn left_out(&self) -> Option<LeftOut> {
        self.local.as_ref().and_then(|l| l.left_out)
    }

    /// What this root function's enclosures add for the terms it leaves out, for a
    /// restriction ([`RootFn::restricted_leaving`]); `None` for the whole sum.
    pub fn leaves_out(&self) -> Option<LeftOut> {
        on_term_sum!(&self.kind, s => s.left_out(), _ => None)
    }

    /// Makes a restriction's enclosures add `left_out` from now on, in place of what they
    /// added ([`RootFn::restrict_leaving_into`] with the same terms, without gathering them
    /// again); nothing for a root function without per-atom terms.
    pub fn set_leaves_out(&mut self, left_out: Option<LeftOut>) {
        on_term_sum!(&mut self.kind, s => s.set_left_out(left_out), _ => {})
    }

    /// For a root function with [`RootFn::local_chords`], the hierarchy of the atoms some ray
    /// of `cone` may pass through, front to back, about `most` of them
    /// ([`BallTree::gather_in_cone`]); `None` for any other.
    pub fn gather_in_cone(&self, cone: &Cone, most: usize) -> Option<Gathered> {
        Some(self.local.as_ref()?.tree.gather_in_cone(cone, most))
    }

    /// This root function with only the terms `active` (ascending indices, as
    /// the atoms of [`RootFn::local_chords`]), into `out`, whose memory is reused when it holds
    /// the same family; with what the others add outside their balls ([`LeftOut`]) where that
    /// is not 0. A root function without per-atom terms is copied whole.
    pub fn restrict_into(&self, active: &[u32], out: &mut RootFn) {
        self.restrict_leaving_into(active, self.left_out(), out);
    }

    /// [`RootFn::restrict_into`], the terms left out adding `left_out` (a cell's, from
    /// [`crate::cell_sums`]) instead of what the atoms' balls leave out.
    pub fn restrict_leaving_into(
        &self,
        active: &[u32],
        left_out: Option<LeftOut>,
        out: &mut RootFn,
    ) {
        fn into<S: TermShape>(s: &TermSum<S>, a: &[u32], l: Option<LeftOut>, o: &mut TermSum<S>) {
            s.restrict_into(a, o);
            o.set_left_out(l);
        }
        match (&self.kind, &mut out.kind) {
            (Kind::InversePower(s), Kind::InversePower(o)) => into(s, active, left_out, o),
            (Kind::Linear(s), Kind::Linear(o)) => into(s, active, left_out, o),
            (Kind::Blinn(s), Kind::Blinn(o)) => into(s, active, left_out, o),
            (Kind::Wyvill(s), Kind::Wyvill(o)) => into(s, active, left_out, o),
            (Kind::PovBlob(s), Kind::PovBlob(o)) => into(s, active, left_out, o),
            _ => {
                *out = self.restricted_leaving(active, left_out);
                return;
            }
        }
        out.feature_size = self.feature_size;
        out.centres.clear();
        out.centres
            .extend(active.iter().map(|&i| self.centres[i as usize]));
        out.local = None;
    }

    /// [`RootFn::restrict_into`] a new root function.
    pub fn restricted(&self, active: &[u32]) -> RootFn {
        self.restricted_leaving(active, self.left_out())
    }

    /// [`RootFn::restrict_leaving_into`] a new root function.
    pub fn restricted_leaving(&self, active: &[u32], left_out: Option<LeftOut>) -> RootFn {
        fn only<S: TermShape>(s: &TermSum<S>, active: &[u32], l: Option<LeftOut>) -> TermSum<S> {
            let mut out = s.restricted(active);
            out.set_left_out(l);
            out
        }
        let kind = match &self.kind {
            Kind::InversePower(s) => Kind::InversePower(only(s, active, left_out)),
            Kind::Linear(s) => Kind::Linear(only(s, active, left_out)),
            Kind::Wyvill(s) => Kind::Wyvill(only(s, active, left_out)),
            Kind::PovBlob(s) => Kind::PovBlob(only(s, active, left_out)),
            Kind::Blinn(s) => Kind::Blinn(only(s, active, left_out)),
            _ => return self.clone(),
        };
        RootFn {
            kind,
            feature_size: self.feature_size,
            centres: active.iter().map(|&i| self.centres[i as usize]).collect(),
            local: None,
        }
    }

    /// How this root function is computed.
    pub fn kind(&self) -> RootKind {
        match &self.kind {
            Kind::InversePower(_) => RootKind::Terms("inverse-power"),
            Kind::Linear(_) => RootKind::Terms("linear"),
            Kind::Blinn(_) => RootKind::Terms("blinn"),
            Kind::Wyvill(_) => RootKind::Terms("wyvill"),
            Kind::PovBlob(_) => RootKind::Terms("pov-blob"),
            Kind::Gse(_) => RootKind::Terms("gse"),
            Kind::Field(_) => RootKind::Field,
            Kind::Reference(_) => RootKind::Reference,
        }
    }

    /// How fast a bump's phase may turn along a ray, in radians per unit of distance
    /// travelled (2π / λ for a ripple of wavelength λ); `None` without a bump.
    pub fn phase_rate(&self) -> Option<f64> {
        match &self.kind {
            Kind::Gse(s) => s.phase_rate(),
            _ => None,
        }
    }

    /// The field's feature size (see [`Field::feature_size`]).
    pub fn feature_size(&self) -> f64 {
        self.feature_size
    }

    /// The field's gravity points or atom centres.
    pub fn centres(&self) -> &[DVec3] {
        &self.centres
    }

    /// Encloses S and S' over the segment `t` of `ray`.
    pub fn enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        on_term_sum!(&self.kind, s => simd::widest(
                #[inline(always)]
                || s.enclose(ray, t),
            ),
            Kind::Gse(s) => on_gse_lanes!(s, N => s.enclose_in::<N>(ray, t)),
            Kind::Field(f) => f.enclose(ray, t),
            Kind::Reference(f) => f.enclose_generic(ray, t),
        )
    }

    /// [`RootFn::enclose`] for a root search, which needs S' only where S's enclosure holds
    /// 0: the same enclosure, except that where S's excludes 0, S''s may be the whole line (the
    /// two-argument sums of small bumpy models, [`GseSum`], stop there; the others take
    /// the search enclosure's fallback to the whole enclosure, which ran 0.6 % fewer
    /// instructions on `fig4-shapes` than routing them to [`RootFn::enclose`] here).
    pub fn search_enclose(&self, ray: &Ray, t: Interval) -> Enclosure {
        match &self.kind {
            Kind::Gse(s) => on_gse_lanes!(s, N => s.search_enclose_in::<N>(ray, t)),
            _ => self.enclose(ray, t),
        }
    }

    /// S and dS/dt at `t` (plain f64: what refinement steps on).
    pub fn along(&self, ray: &Ray, t: f64) -> (f64, f64) {
        on_term_sum!(&self.kind, s => simd::widest(
                #[inline(always)]
                || s.value_along(ray, t),
            ),
            Kind::Gse(s) => simd::widest(
                #[inline(always)]
                || s.value_along(ray, t),
            ),
            Kind::Field(f) | Kind::Reference(f) => f.value_along(ray, t),
        )
    }

    /// S enclosed at the exact parameter `t`: certifies a segment end's sign.
    pub fn value_enclosure(&self, ray: &Ray, t: f64) -> Interval {
        on_term_sum!(&self.kind, s => simd::widest(
                #[inline(always)]
                || s.value_enclosure(ray, t),
            ),
            Kind::Gse(s) => simd::widest(
                #[inline(always)]
                || s.value_enclosure(ray, t),
            ),
            Kind::Field(f) | Kind::Reference(f) => f.value_enclosure(ray, t),
        )
    }

    /// S enclosed over the axis-aligned box [lo, hi], where the engine handles the family;
    /// `None` for F itself (the field has no box enclosure of its own yet).
    pub fn enclose_cell(&self, lo: DVec3, hi: DVec3) -> Option<Interval> {
        on_term_sum!(&self.kind, s => Some(simd::widest(
                #[inline(always)]
                || s.enclose_cell(lo, hi),
            )),
            Kind::Gse(_) | Kind::Field(_) | Kind::Reference(_) => None,
        )
    }

    /// Whether its terms are functions of d_max as well as of their own distance
    /// (`exponential`, `gaussian`, every bump: [`GseSum`]), each enclosure dearer.
    pub fn terms_take_d_max(&self) -> bool {
        matches!(self.kind, Kind::Gse(_))
    }

    /// Whether [`RootFn::enclose_slab`] gives enclosures (the engine's term sums).
    pub fn encloses_slabs(&self) -> bool {
        !matches!(self.kind, Kind::Field(_) | Kind::Reference(_))
    }

    /// S enclosed over a tile's frustum slab, where the engine handles the family (every
    /// term sum, `GseSum`'s too); `None` for F itself.
    pub fn enclose_slab(&self, slab: &FrustumSlab) -> Option<Interval> {
        on_term_sum!(&self.kind, s => Some(simd::widest(
                #[inline(always)]
                || s.enclose_slab(slab),
            )),
            Kind::Gse(s) => Some(on_gse_lanes!(s, N => s.enclose_slab_in::<N>(slab))),
            Kind::Field(_) | Kind::Reference(_) => None,
        )
    }

    /// S at `x`: F's sign, for pictures that need only that.
    pub fn value(&self, x: DVec3) -> f64 {
        if let Kind::Blinn(s) = &self.kind {
            // As for the gradient.
            return simd::widest(
                #[inline(always)]
                || s.value(x),
            );
        }
        on_term_sum!(&self.kind, s => s.value(x),
            Kind::Gse(s) => simd::widest(
                #[inline(always)]
                || s.value(x),
            ),
            Kind::Field(f) | Kind::Reference(f) => f.value(x),
        )
    }

    /// ∇S at `x`. On the surface ∇S = c·∇F (F = 0 there): the same direction, so normals can
    /// be taken from it.
    pub fn gradient(&self, x: DVec3) -> DVec3 {
        // Outside its ball a compact term is 0 with its gradient, and the Blinn terms' gradients
        // together within the left-out bound, about 10⁻¹² of one term's (for a normal, which
        // is not certified): only the balls holding x.
        if let Some(local) = &self.local {
            let near = |term: &mut dyn FnMut(usize)| {
                local.tree.for_each_containing(x, |i| term(i as usize))
            };
            match &self.kind {
                Kind::Wyvill(s) => return s.gradient_of(x, near),
                Kind::PovBlob(s) => return s.gradient_of(x, near),
                Kind::Blinn(s) => {
                    return simd::widest(
                        #[inline(always)]
                        || s.gradient_of(x, near),
                    );
                }
                _ => {}
            }
        }
        // In the widest build: the term sums' gradients go lane by lane, and Blinn's exps are
        // the engine's, whose fused multiply-adds want the vector copy.
        on_term_sum!(&self.kind, s => simd::widest(
                #[inline(always)]
                || s.gradient(x),
            ),
            Kind::Gse(s) => simd::widest(
                #[inline(always)]
                || s.gradient(x),
            ),
            Kind::Field(f) | Kind::Reference(f) => f.gradient(x),
        )
    }
}

/// Sorts chords by where they start (ties by atom): by insertion, as they come nearly sorted
/// from a tile's gathered atoms (front to back) and then take about one comparison each; by a
/// general sort once insertion has moved them more than a few places each.
fn sort_chords(chords: &mut [(u32, Interval)]) {
    let order = |a: &(u32, Interval), b: &(u32, Interval)| {
        a.1.lo().total_cmp(&b.1.lo()).then(a.0.cmp(&b.0))
    };
    let budget = 8 * chords.len();
    let mut moves = 0;
    for i in 1..chords.len() {
        let mut j = i;
        while j > 0 && order(&chords[j], &chords[j - 1]).is_lt() {
            chords.swap(j, j - 1);
            j -= 1;
        }
        moves += i - j;
        if moves > budget {
            chords.sort_unstable_by(order);
            return;
        }
    }
}

/// The term sum of a GSE model whose family has a shape; `None` otherwise. Zero-weight points
/// are left out (d_max, which counts every point, is only in the positive factor), which keeps
/// 0 · h(0) = NaN out of every sum.
fn gse_terms(m: &GseModel) -> Option<Kind> {
    if m.bump() != BumpFn::None {
        return GseSum::of(m).map(Kind::Gse);
    }
    let one_point = m.points().len() == 1;
    match m.shape().family() {
        // One point: d_max = d_0, f = 1 for every family (SPEC §1).
        _ if one_point => Some(Kind::Linear(TermSum::new(Linear, 0.0, weighted_points(m)))),
        ShapeFamily::Constant => Some(Kind::Linear(TermSum::new(Linear, 0.0, weighted_points(m)))),
        ShapeFamily::InversePower => Some(Kind::InversePower(inverse_power_sum(m)?)),
        ShapeFamily::Exponential | ShapeFamily::Gaussian => GseSum::of(m).map(Kind::Gse),
    }
}

/// The `inverse-power` term sum G of a model without bumps (also what [`crate::tight_balls`]
/// proves its radii with).
pub(crate) fn inverse_power_sum(m: &GseModel) -> Option<TermSum<InversePower>> {
    if m.bump() != BumpFn::None {
        return None;
    }
    inverse_power_terms(m)
}

/// Σ φ_i h(s_i) with the `inverse-power` shape h = s^−k (s − 1) over an `inverse-power`
/// model's points of non-zero weight, bump or not (what [`crate::tight_balls`] bounds a
/// bumpy model's terms by).
pub(crate) fn inverse_power_terms(m: &GseModel) -> Option<TermSum<InversePower>> {
    let k = m.shape().param()?;
    if m.shape().family() != ShapeFamily::InversePower {
        return None;
    }
    Some(TermSum::new(InversePower::new(k), 0.0, weighted_points(m)))
}

/// Σ φ_i (s_i − 1) over a model's points of non-zero weight (what [`crate::tight_balls`]
/// bounds the ratio families' terms by).
pub(crate) fn linear_terms(m: &GseModel) -> TermSum<Linear> {
    TermSum::new(Linear, 0.0, weighted_points(m))
}

/// The terms of a model's points of non-zero weight, in units of d.
fn weighted_points(m: &GseModel) -> impl Iterator<Item = Term<()>> + '_ {
    m.points()
        .iter()
        .filter(|p| p.weight() != 0.0)
        .map(|p| Term {
            centre: p.position(),
            weight: p.weight(),
            unit: m.size(),
            param: (),
        })
}

/// Blinn's F / T = 1 − Σ e^{B_i (r_i²/R_i² − 1)}.
fn blinn_terms(m: &BlinnBlobs) -> TermSum<BlinnTerm> {
    let terms = m.atoms().iter().map(|a| Term {
        centre: a.centre_pos(),
        weight: -1.0,
        unit: a.radius() * a.radius(),
        param: a.blobbiness(),
    });
    TermSum::new(BlinnTerm, 1.0, terms)
}

/// A compact-support field's F = T − Σ s_i K(r_i²/R_i²) (Wyvill's, POV-Ray's), its falloff
/// K as the term `shape`. Term i is atom i — one of strength 0 included, adding an exact 0 — so
/// that the terms line up with [`support_balls`].
fn compact_terms<K: Falloff, S: TermShape<Param = ()>>(
    m: &CompactBlobs<K>,
    shape: S,
) -> TermSum<S> {
    let terms = m.atoms().iter().map(|a| Term {
        centre: a.centre_pos(),
        weight: -a.strength(),
        unit: a.radius() * a.radius(),
        param: (),
    });
    TermSum::new(shape, m.threshold(), terms)
}

/// The hierarchy of a compact family's atom balls: a compact atom's reach is its radius R, and
/// outside ball i term i is 0.
fn support_balls<K: Falloff>(m: &CompactBlobs<K>) -> Local {
    let balls = crate::atoms::reach_balls(m.atoms());
    let tree = BallTree::new(&balls);
    let surface = surface_balls(m.atoms(), m.threshold(), &balls, &tree, 0.0);
    Local::new(tree, None, surface, &balls)
}

/// The share of S = F/T that all the atoms a Blinn ray search leaves out may add together,
/// times the least |B_i| where that is below 1: each atom's ball is its cut-off for that
/// share over n ([`crate::BlinnAtom::cut_off`]).
///
/// Near the surface S changes at about |B|/R a unit length (one atom: S = −expm1(B(r²/R² − 1))
/// ≈ |B| (r²/R² − 1)), so a bound of ε on the left-out atoms leaves a sign open within about
/// ε R / |B| of a root, and moves a refined root by as much. ε = 10⁻¹² min(1, |B|) keeps that
/// below 10⁻¹² R: the sign of a segment's end is as certain as without it (S's own rounding
/// is about 10⁻¹⁶ n |S|-sized terms), and a blobbiness near 0 (where S itself is tiny) keeps
/// every atom in every search.
pub const BLINN_LEFT_OUT: f64 = 1e-12;

/// The hierarchy of a Blinn molecule's cut-off balls for [`BLINN_LEFT_OUT`] (its share over n
/// each), and what every atom outside its ball adds to S = 1 − Σ e^{B_i (r_i²/R_i² − 1)}:
/// −[0, Σ tails], its gradient at most Σ of the tails' gradients (sums rounded up). `None` where a ball would not
/// be finite (a blobbiness so near 0 that its cut-off is beyond every length GSE computes
/// in): such a molecule is searched whole.
fn blinn_balls(m: &BlinnBlobs) -> Option<Local> {
    let least = m
        .atoms()
        .iter()
        .map(|a| -a.blobbiness())
        .fold(1.0, f64::min);
    let share = BLINN_LEFT_OUT * least / m.atoms().len() as f64;
    let (mut value, mut gradient) = (Interval::ZERO, Interval::ZERO);
    let mut balls = Vec::with_capacity(m.atoms().len());
    for a in m.atoms() {
        let cut = a.cut_off(1.0, share);
        value = value + Interval::point(cut.value);
        gradient = gradient + Interval::point(cut.gradient);
        // Rounded up: outside the ball r > radius ≥ √radius_sq.
        let radius = cut.radius_sq.sqrt().next_up();
        if radius.is_nan() || radius > crate::error::MAX_LENGTH {
            return None;
        }
        balls.push(crate::Ball {
            centre: a.centre_pos(),
            radius,
        });
    }
    let tree = BallTree::new(&balls);
    // The tails are shares of T (each cut-off is for the scale 1).
    let surface = surface_balls(m.atoms(), m.threshold(), &balls, &tree, value.hi());
    Some(Local::new(
        tree,
        Some(LeftOut::constant(-value.hi(), 0.0, gradient.hi())),
        surface,
        &balls,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// Nearly sorted (insertion finishes), shuffled (it gives up for the general sort), with
    /// ties: always the order of a plain sort by start, then atom.
    #[test]
    fn chords_sort_by_start_then_atom_however_they_come() {
        let mut rng = SplitMix64::new(3);
        for n in [0, 1, 2, 5, 40, 300] {
            for jitter in [0.0, 0.5, 3.0, 1e6] {
                let mut chords: Vec<(u32, Interval)> = (0..n)
                    .map(|i| {
                        let t = (f64::from(i) + rng.range(-jitter, jitter)).round();
                        ((i * 7919) % 1000, Interval::new(t, t + 1.0).unwrap())
                    })
                    .collect();
                let mut want = chords.clone();
                want.sort_by(|a, b| a.1.lo().total_cmp(&b.1.lo()).then(a.0.cmp(&b.0)));
                sort_chords(&mut chords);
                assert_eq!(chords, want, "n = {n}, jitter = {jitter}");
            }
        }
    }

    /// Blob fields whose atoms crowd (so that many atoms' balls meet), with negative
    /// strengths among the compact ones, and the bundled Blinn molecule.
    fn crowded_blobs() -> Vec<(&'static str, AnyField)> {
        use crate::{BlinnAtom, BlobAtom, PovBlob, SoftAtom, SoftObjects};
        let mut rng = SplitMix64::new(17);
        let mut at = |side: f64| {
            DVec3::new(
                rng.range(-side, side),
                rng.range(-side, side),
                rng.range(-side, side),
            )
        };
        let molecule = [
            (DVec3::ZERO, 0.9, -2.5),
            (DVec3::new(0.0, 1.05, 0.0), 0.55, -2.0),
            (DVec3::new(0.99, -0.35, 0.0), 0.55, -2.0),
            (DVec3::new(-0.495, -0.35, 0.857), 0.55, -2.0),
            (DVec3::new(-0.495, -0.35, -0.857), 0.55, -2.0),
        ];
        let blinn = |atoms: Vec<BlinnAtom>| AnyField::Blinn(BlinnBlobs::new(atoms, 1.0).unwrap());
        let cluster: Vec<_> = (0..40)
            .map(|i| {
                let b = [-0.5, -1.3, -2.3, -4.0][i % 4];
                BlinnAtom::new(at(1.5), 0.4 + 0.1 * (i % 6) as f64, b).unwrap()
            })
            .collect();
        let soft: Vec<_> = (0..30)
            .map(|i| SoftAtom::new(at(1.2), 0.8 + 0.1 * (i % 5) as f64, [1.0, 0.7, -0.6][i % 3]))
            .collect::<Result<_, _>>()
            .unwrap();
        let pov: Vec<_> = (0..30)
            .map(|i| BlobAtom::new(at(1.2), 0.9 + 0.1 * (i % 4) as f64, [1.0, 2.0, -1.5][i % 3]))
            .collect::<Result<_, _>>()
            .unwrap();
        vec![
            (
                "blinn-molecule",
                blinn(
                    molecule
                        .iter()
                        .map(|&(c, r, b)| BlinnAtom::new(c, r, b).unwrap())
                        .collect(),
                ),
            ),
            ("blinn cluster", blinn(cluster)),
            ("soft", AnyField::Soft(SoftObjects::new(soft, 0.5).unwrap())),
            ("pov-blob", AnyField::Blob(PovBlob::new(pov, 0.6).unwrap())),
        ]
    }

    /// Outside every surface ball F ≥ 0 (to rounding), at points crowded just outside them and
    /// spread over the atoms' balls: fails if a ball's share is not divided among the atoms
    /// whose balls meet it (F then falls to about −T between two atoms).
    #[test]
    fn the_surface_lies_in_the_surface_balls() {
        for (name, field) in crowded_blobs() {
            let root = RootFn::of(&field);
            let local = root.local.as_ref().unwrap();
            let balls: Vec<Ball> = local.surface.iter().flatten().copied().collect();
            assert!(!balls.is_empty(), "{name}");
            let outside = |x: DVec3| balls.iter().all(|b| (x - b.centre).length() > b.radius);
            let mut rng = SplitMix64::new(5);
            let (mut checked, mut least) = (0, f64::INFINITY);
            for k in 0..60_000 {
                // A point just outside a surface ball, or anywhere in an atom's reach ball.
                let b = if k % 2 == 0 {
                    let b = balls[k / 2 % balls.len()];
                    Ball {
                        radius: b.radius * rng.range(1.0, 1.3),
                        ..b
                    }
                } else {
                    let i = k / 2 % local.surface.len();
                    Ball {
                        centre: root.centres()[i],
                        radius: 3.0 * rng.next_f64(),
                    }
                };
                let dir = DVec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                );
                let x = b.centre + dir.normalize() * b.radius;
                if !x.is_finite() || !outside(x) {
                    continue;
                }
                let f = field.value(x);
                least = least.min(f);
                checked += 1;
                assert!(
                    f >= -1e-9,
                    "{name}: F({x}) = {f} outside every surface ball"
                );
            }
            assert!(checked > 10_000, "{name}: {checked} points checked");
            println!("{name}: least F outside the surface balls {least:.3}");
        }
    }

    /// The bundled Blinn molecule's surface balls are less than half its reach balls (a
    /// 10⁻¹² share cut-off, 3.5–4 radii), and each atom of positive strength has one.
    #[test]
    fn surface_balls_are_far_inside_the_reach_balls() {
        let (_, field) = crowded_blobs().remove(0);
        let root = RootFn::of(&field);
        let local = root.local.as_ref().unwrap();
        let AnyField::Blinn(m) = &field else {
            unreachable!()
        };
        let share = BLINN_LEFT_OUT / m.atoms().len() as f64;
        for (i, (s, a)) in local.surface.iter().zip(m.atoms()).enumerate() {
            let s = s.expect("every Blinn atom is positive");
            let reach = a.cut_off(1.0, share).radius_sq.sqrt();
            assert!(s.radius < 0.5 * reach, "atom {i}: {} of {reach}", s.radius);
        }
        // The soft and POV-Ray fields' negative atoms have none.
        for (name, field) in crowded_blobs().into_iter().skip(2) {
            let root = RootFn::of(&field);
            let none = root
                .local
                .as_ref()
                .unwrap()
                .surface
                .iter()
                .filter(|s| s.is_none())
                .count();
            assert_eq!(none, 10, "{name}");
        }
    }
}
