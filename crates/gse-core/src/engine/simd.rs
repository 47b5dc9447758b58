//! Runs the engine's inner loops with the widest vector instructions the CPU has.
//!
//! The term loops are written so that the compiler can vectorise them (four terms' argument
//! ranges at a time, branch-free). Compiled for the baseline x86-64 (SSE2), a vector holds
//! two f64; with AVX2 it holds four (callgrind, `constant` with 64 terms, when this was
//! introduced: 319 → 230 instructions a term for the same source). The build stays portable:
//! [`widest`] checks the CPU at each call (a cached flag) and runs the code compiled for AVX2
//! only where the CPU has it.
//!
//! Not AVX-512 (measured on the 2-core Xeon that has it). With four lanes its copy was slower
//! than AVX2's (exponential, 64 terms: 2.9 → 3.8 µs). With eight lanes (one AVX-512 register)
//! the 64-term enclosures were much faster (exponential 3.0 → 1.8 µs, gaussian 3.4 → 2.2 µs,
//! inverse-power + ripple 4.7 → 2.4 µs), but the bundled scenes' models have 1–9 points, and
//! padded to eight lanes their renders were slower: `fig5-bumps` took 1.27 CPU s against 1.05
//! for the version before (four lanes: 0.95 against 1.08), `default` 0.31 against 0.26. A lane
//! count chosen per model, when it is built, would take both.
//!
//! Both versions compute the same bits: the engine uses only IEEE operations that are
//! correctly rounded whatever the instruction (+, −, ×, ÷, √, comparisons, min and max of
//! non-NaN numbers) and never asks the compiler to fuse or reorder them, so an image and its
//! counters do not depend on the machine (the tests run both and compare).

/// Runs `f`, compiled with AVX2 when the CPU has it. `f` is inlined into the AVX2 copy, so
/// everything it inlines is compiled for AVX2 too.
#[inline(always)]
pub(super) fn widest<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: `avx2` only needs the CPU to have AVX2, which was checked just above.
        return unsafe { avx2(f) };
    }
    f()
}

/// `f()` compiled with AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// `f()` in every copy this CPU can run, the baseline first (for the tests that hold them
/// equal).
#[cfg(test)]
pub(super) fn every_build<R>(f: impl Fn() -> R) -> Vec<R> {
    let mut out = vec![f()];
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: checked just above.
        out.push(unsafe { avx2(&f) });
    }
    out
}
