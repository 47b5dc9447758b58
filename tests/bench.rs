//! What the benchmarks share: CPU time read from `/proc`, settings from the environment, and
//! the render options they time.

use gse_render::{RenderOptions, SolverKind};

/// A `size`² render with the interval solver on every core and the default work cap.
pub fn square(size: u32, shadows: bool) -> RenderOptions {
    RenderOptions {
        width: size,
        height: size,
        solver: SolverKind::Interval,
        shadows,
        threads: None,
        work_cap: RenderOptions::DEFAULT_WORK_CAP,
    }
}

/// CPU seconds so far of this process (every thread) and of its finished children: utime +
/// stime and cutime + cstime from `/proc/self/stat`, in USER_HZ ticks, which Linux fixes at 100
/// a second for /proc.
pub fn cpu_seconds() -> (f64, f64) {
    let stat = std::fs::read_to_string("/proc/self/stat").expect("/proc/self/stat");
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = &stat[stat.rfind(')').expect("stat format") + 2..];
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    // utime, stime, cutime, cstime are fields 14–17, here 11–14 (from field 3).
    let tick = 0.01;
    ((f[11] + f[12]) * tick, (f[13] + f[14]) * tick)
}

/// The environment variable `name` read as a `T`, or `default` where it is unset or unreadable.
pub fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}
