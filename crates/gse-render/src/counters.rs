//! Counters of the work a render does, so that a change in the algorithm shows up as a number.
//! Each tile counts into its own `Counters`; tiles are summed in a fixed order, so the totals do
//! not depend on the thread count.

use std::ops::AddAssign;
use std::time::Duration;

/// Work done by a render (or a part of one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Rays from the camera.
    pub primary_rays: u64,
    /// Rays towards lights.
    pub shadow_rays: u64,
    /// Segment enclosures evaluated (F and F' over a segment).
    pub enclosures: u64,
    /// Terms those enclosures summed: each enclosure counts the terms (gravity points or
    /// atoms) of the root function it was taken of — all of an object's, or the few of a
    /// restricted search.
    pub term_visits: u64,
    /// Enclosures over a bundle's frustum slabs (tile culling, `depth_cull`); their terms
    /// count in `term_visits`.
    pub slab_enclosures: u64,
    /// Point enclosures an "any" search (a shadow ray's) took at the points where it split a
    /// segment, to find a sign change without isolating a root.
    pub sign_probes: u64,
    /// Point evaluations during root refinement (Newton and regula falsi steps).
    pub refinement_steps: u64,
    /// Primary rays that hit a surface.
    pub hits: u64,
    /// Primary hits that are *uncertified* (SPEC §3): tangent or double roots accepted at the
    /// tolerance with 0 in both enclosures, no certified sign change.
    pub uncertified: u64,
    /// Searches stopped at the work cap (each reports an uncertified hit where it stopped).
    pub capped: u64,
}

impl AddAssign for Counters {
    fn add_assign(&mut self, o: Counters) {
        self.primary_rays += o.primary_rays;
        self.shadow_rays += o.shadow_rays;
        self.enclosures += o.enclosures;
        self.slab_enclosures += o.slab_enclosures;
        self.sign_probes += o.sign_probes;
        self.term_visits += o.term_visits;
        self.refinement_steps += o.refinement_steps;
        self.hits += o.hits;
        self.uncertified += o.uncertified;
        self.capped += o.capped;
    }
}

/// Counters with the wall time they took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RenderStats {
    /// The work.
    pub counters: Counters,
    /// Wall-clock time of the render.
    pub time: Duration,
}

impl RenderStats {
    /// Mean enclosures per primary ray (shadow rays' enclosures included, as they are work the
    /// primary ray caused).
    pub fn enclosures_per_primary_ray(&self) -> f64 {
        self.counters.enclosures as f64 / self.counters.primary_rays.max(1) as f64
    }

    /// Mean terms summed per primary ray (shadow rays' included).
    pub fn term_visits_per_primary_ray(&self) -> f64 {
        self.counters.term_visits as f64 / self.counters.primary_rays.max(1) as f64
    }

    /// Primary plus shadow rays per second of wall time.
    pub fn rays_per_second(&self) -> f64 {
        let rays = (self.counters.primary_rays + self.counters.shadow_rays) as f64;
        rays / self.time.as_secs_f64().max(1e-9)
    }

    /// A multi-line summary for `gse render --stats`.
    pub fn report(&self) -> String {
        let c = &self.counters;
        format!(
            "time              {:.3} s\nprimary rays      {}\nshadow rays       {}\nhits              {}\nuncertified hits  {}\ncapped searches   {}\nenclosures        {}\nslab enclosures   {}\nsign probes       {}\nrefinement steps  {}\nenclosures/ray    {:.2}\nterms summed      {}\nterms/ray         {:.1}\nrays/s            {:.0}",
            self.time.as_secs_f64(),
            c.primary_rays,
            c.shadow_rays,
            c.hits,
            c.uncertified,
            c.capped,
            c.enclosures,
            c.slab_enclosures,
            c.sign_probes,
            c.refinement_steps,
            self.enclosures_per_primary_ray(),
            c.term_visits,
            self.term_visits_per_primary_ray(),
            self.rays_per_second()
        )
    }
}
