//! Runs every line of the ITF1788 test vectors in `tests/data/vectors.tsv` (Apache-2.0, see
//! `tests/data/LICENSE` and `NOTICE`) and prints a per-op tally.
//!
//! Every result must contain the expected (tightest) interval; for the ops this crate promises to
//! be tight it must equal it. A line that cannot be parsed or names an unknown op is a failure,
//! never a skip.

use gse_interval::Interval;
use std::collections::BTreeMap;
use std::process::ExitCode;

/// Ops whose result must be the tightest interval.
const TIGHT: &[&str] = &[
    "add",
    "sub",
    "mul",
    "div",
    "sqr",
    "sqrt",
    "abs",
    "min",
    "max",
    "convexHull",
    "intersection",
    "mulRevToPair",
];

fn parse_bound(s: &str) -> Result<f64, String> {
    match s {
        "inf" => Ok(f64::INFINITY),
        "-inf" => Ok(f64::NEG_INFINITY),
        _ => s
            .parse::<f64>()
            .map_err(|e| format!("bad bound {s:?}: {e}")),
    }
}

fn parse_interval(s: &str) -> Result<Interval, String> {
    match s {
        "[empty]" => return Ok(Interval::EMPTY),
        "[entire]" => return Ok(Interval::ENTIRE),
        _ => {}
    }
    let inner = s
        .strip_prefix('[')
        .and_then(|r| r.strip_suffix(']'))
        .ok_or_else(|| format!("not an interval: {s:?}"))?;
    let (lo, hi) = inner
        .split_once(',')
        .ok_or_else(|| format!("no comma in {s:?}"))?;
    Interval::new(parse_bound(lo)?, parse_bound(hi)?).map_err(|e| format!("{s}: {e}"))
}

/// Set equality: +0 equals −0, empty equals empty.
fn same(a: Interval, b: Interval) -> bool {
    (a.is_empty() && b.is_empty()) || (a.lo() == b.lo() && a.hi() == b.hi())
}

struct Outcome {
    sound: bool,
    tight: bool,
    got: String,
}

fn run(op: &str, x: &str, y: &str, e1: Interval, e2: &str) -> Result<Outcome, String> {
    let x = parse_interval(x)?;
    let unary = |r: Interval| (r, None);
    let (r, r2) = match op {
        "add" | "sub" | "mul" | "div" | "min" | "max" | "convexHull" | "intersection" => {
            let y = parse_interval(y)?;
            unary(match op {
                "add" => x + y,
                "sub" => x - y,
                "mul" => x * y,
                "div" => x / y,
                "min" => x.min(y),
                "max" => x.max(y),
                "convexHull" => x.hull(y),
                _ => x.intersection(y),
            })
        }
        "sqr" => unary(x.sqr()),
        "sqrt" => unary(x.sqrt()),
        "abs" => unary(x.abs()),
        "exp" => unary(x.exp()),
        "log" => unary(x.ln()),
        "sin" => unary(x.sin()),
        "cos" => unary(x.cos()),
        "pown" => {
            let n: i32 = y.parse().map_err(|e| format!("bad exponent {y:?}: {e}"))?;
            unary(x.powi(n))
        }
        "mulRevToPair" => {
            // x is the divisor, y the numerator.
            let (a, b) = parse_interval(y)?.div_ext(x);
            (a, Some(b))
        }
        _ => return Err(format!("unknown op {op:?}")),
    };
    Ok(match r2 {
        None => Outcome {
            sound: e1.subset(r),
            tight: same(r, e1),
            got: r.to_string(),
        },
        Some(r2) => {
            let e2 = parse_interval(e2)?;
            let covered = |e: Interval| e.subset(r) || e.subset(r2);
            Outcome {
                sound: covered(e1) && covered(e2),
                tight: same(r, e1) && same(r2, e2),
                got: format!("{r} {r2}"),
            }
        }
    })
}

#[derive(Default)]
struct Tally {
    cases: usize,
    sound: usize,
    tight: usize,
}

fn main() -> ExitCode {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/vectors.tsv");
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{path}: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut tally: BTreeMap<String, Tally> = BTreeMap::new();
    let mut failures = Vec::new();
    let mut cases = 0;
    for (n, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.trim().is_empty() {
            continue;
        }
        cases += 1;
        let f: Vec<&str> = line.split('\t').collect();
        if f.len() != 6 {
            failures.push(format!(
                "line {}: expected 6 fields, found {}",
                n + 1,
                f.len()
            ));
            continue;
        }
        let (op, x, y, e1, e2) = (f[0], f[1], f[2], f[3], f[4]);
        let t = tally.entry(op.to_string()).or_default();
        t.cases += 1;
        let outcome = parse_interval(e1).and_then(|e| run(op, x, y, e, e2));
        match outcome {
            Ok(o) => {
                t.sound += o.sound as usize;
                t.tight += o.tight as usize;
                let must_be_tight = TIGHT.contains(&op);
                if !o.sound || (must_be_tight && !o.tight) {
                    let what = if o.sound { "not tight" } else { "NOT SOUND" };
                    failures.push(format!(
                        "line {}: {what}: {op} {x} {y} = {} expected {e1} {e2}",
                        n + 1,
                        o.got
                    ));
                }
            }
            Err(e) => failures.push(format!("line {}: {e}", n + 1)),
        }
    }
    println!("ITF1788 vectors: {cases} cases");
    println!(
        "{:<14} {:>6} {:>6} {:>6}  required",
        "op", "cases", "sound", "tight"
    );
    for (op, t) in &tally {
        let req = if TIGHT.contains(&op.as_str()) {
            "tight"
        } else {
            "sound"
        };
        println!(
            "{op:<14} {:>6} {:>6} {:>6}  {req}",
            t.cases, t.sound, t.tight
        );
    }
    for f in &failures {
        println!("{f}");
    }
    println!(
        "itf1788: {} passed, {} failed",
        cases - failures.len(),
        failures.len()
    );
    if failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
