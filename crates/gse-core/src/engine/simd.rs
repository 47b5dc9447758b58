//! Runs the engine's inner loops with the widest vector instructions the CPU has.
//!
//! The term loops are written so that the compiler can vectorise them (four terms' argument
//! ranges at a time, branch-free). Compiled for the baseline x86-64 (SSE2), a vector holds
//! two f64; with AVX2 it holds four (callgrind, `constant` with 64 terms, when this was
//! introduced: 319 → 230 instructions a term for the same source). The build stays portable:
//! [`widest`] checks the CPU at each call (a cached flag) and runs the code compiled for AVX2
//! only where the CPU has it.
//!
//! AVX-512 for the two-argument terms of larger models. `GseSum` (exponential, gaussian, every
//! bump) runs a model of more than four points eight lanes at a time on *every* CPU — so that
//! its bits do not depend on the machine — and [`avx512_copy`] compiles that for AVX-512 where
//! the CPU has it (eight f64 a register, 32 registers for a chunk's many ranges). Measured on
//! the 2-core Xeon that has it, 64 terms, four lanes (AVX2) → eight (AVX-512), µs, three runs:
//! exponential 2.87 → 1.92–2.93, gaussian 3.42 → 2.11–3.07, inverse-power + ripple 4.59 →
//! 2.64–3.60 (the machine is shared, and the wide copy's times varied most). Without AVX-512 the
//! eight lanes take two AVX2 registers an operation, a few percent more instructions (callgrind:
//! exponential 276 → 288 a term) and about the same time.
//!
//! Not everywhere: with four lanes the AVX-512 copy was slower than AVX2's (exponential, 64
//! terms: 2.9 → 3.8 µs), and eight lanes for every family and model made the renders of the
//! bundled scenes, whose models have 1–9 points, slower (`fig5-bumps` 1.27 CPU s against 1.05
//! for the version before, where four lanes take 0.95 against 1.08). Models of at most four
//! points keep four lanes and AVX2.
//!
//! Every copy computes the same bits: the engine uses only IEEE operations that are
//! correctly rounded whatever the instruction (+, −, ×, ÷, √, comparisons, min and max of
//! non-NaN numbers, and the fused multiply-adds it asks for by `f64::mul_add`) and never lets
//! the compiler fuse or reorder others, so an image and its counters do not depend on the
//! machine (the tests run every copy the CPU can and compare). The AVX2 copy is compiled with
//! FMA too, so that `mul_add` is one instruction (the engine's exp, sin and cos are chains of
//! them); the baseline copy gets it from libm's `fma`, correctly rounded and slow, on the rare
//! CPU without AVX2.

/// Runs `f`, compiled with AVX2 when the CPU has it. `f` is inlined into the AVX2 copy, so
/// everything it inlines is compiled for AVX2 too.
#[inline(always)]
pub(super) fn widest<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        #[allow(unsafe_code)]
        // SAFETY: `avx2` only needs the CPU to have AVX2 and FMA, which was checked just above.
        return unsafe { avx2(f) };
    }
    f()
}

/// Whether the CPU has what [`widest`]'s copy is compiled for: AVX2 and FMA (a cached check).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// Whether the CPU has the AVX-512 subsets [`avx512_copy`] is compiled for (a cached check).
#[inline(always)]
pub(super) fn has_avx512() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        has_avx2()
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Runs `f` compiled with AVX-512 where [`has_avx512`], else as [`widest`] does.
#[inline(always)]
pub(super) fn avx512_copy<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if has_avx512() {
        #[allow(unsafe_code)]
        // SAFETY: `avx512` needs AVX-512 F, DQ and VL, AVX2 and FMA, checked by `has_avx512`
        // just above.
        return unsafe { avx512(f) };
    }
    widest(f)
}

/// `f()` compiled with AVX-512.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
fn avx512<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// `f()` compiled with AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

/// `f()` in every copy this CPU can run, the baseline first (for the tests that hold them
/// equal).
#[cfg(test)]
pub(super) fn every_build<R>(f: impl Fn() -> R) -> Vec<R> {
    let mut out = vec![f()];
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx2() {
            #[allow(unsafe_code)]
            // SAFETY: checked just above.
            out.push(unsafe { avx2(&f) });
        }
        if has_avx512() {
            #[allow(unsafe_code)]
            // SAFETY: checked just above.
            out.push(unsafe { avx512(&f) });
        }
    }
    out
}
