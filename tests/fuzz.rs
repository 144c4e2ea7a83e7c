//! Fuzz harness (issue 12): a seeded random-bytes and structured-mutation loop over the
//! entry points that read user input. The property, for every input: no panic, no
//! allocator abort (the global allocator below refuses to hold more than [`MEMORY_CAP`],
//! which turns a runaway allocation into a visible abort), and every error renders as a
//! non-empty, short message.
//!
//! Targets (the code a cargo-fuzz target would call; cargo-fuzz itself needs a nightly
//! toolchain and libFuzzer, which these machines do not have):
//! * `stl_text`: `stl::parse` → NNF, print, re-parse, `eval`, `tighten`, `risk`;
//! * `stl_json`: a JSON-AST `Formula` → `horizon`, `eval`, `tighten`, print;
//! * `scenario`: `Scenario::from_json` → `prepare`;
//! * `mps`: `milp::mps::read_mps` → branch and bound with 20 nodes and 0.2 s;
//! * `csv`: `Trace::from_csv` → `eval`.
//!
//! (The wasm facade's argument conversion is fuzzed in `tests/fuzz_wasm.rs` under
//! wasm-bindgen-test.)
//!
//! Each test runs `RISKSTL_FUZZ_ITERS` executions (default [`SHORT`], about a minute for
//! all targets in CI) from seed `RISKSTL_FUZZ_SEED` (default 0) and prints its counts.
//! A failing input is written to `target/fuzz-failures/` and named in the failure.
//! The long run: `scripts/fuzz` (docs/fuzzing.md).

use riskstl::milp::mps::read_mps;
use riskstl::milp::{BnbSettings, BranchAndBound, MilpSolver};
use riskstl::risk::semantics::risk_of_violation;
use riskstl::risk::{tighten, RiskMeasure, TighteningMethod, TighteningSettings};
use riskstl::scenario::Scenario;
use riskstl::stl::{self, parse, Formula, ParseOptions, Trace};
use riskstl::system::{Disturbance, LinearSystem, NoiseModel};
use std::alloc::{GlobalAlloc, Layout, System};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

// ---------------------------------------------------------------------------------------
// Memory cap

/// Most bytes live at once in this test binary (all test threads together).
const MEMORY_CAP: usize = 3 << 30;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

/// The system allocator, refusing to go beyond [`MEMORY_CAP`] (the refusal aborts the
/// process through `handle_alloc_error`, as an over-large allocation would on a machine
/// with less memory).
struct Capped;

impl Capped {
    fn reserve(size: usize) -> bool {
        let before = LIVE.fetch_add(size, Ordering::Relaxed);
        if before + size > MEMORY_CAP {
            LIVE.fetch_sub(size, Ordering::Relaxed);
            return false;
        }
        PEAK.fetch_max(before + size, Ordering::Relaxed);
        true
    }
}

// SAFETY: every call forwards to `System` with the same layout; only the accounting is
// added.
unsafe impl GlobalAlloc for Capped {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !Self::reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        let p = System.alloc(layout);
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !Self::reserve(layout.size()) {
            return std::ptr::null_mut();
        }
        let p = System.alloc_zeroed(layout);
        if p.is_null() {
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let old = layout.size();
        if new_size > old && !Self::reserve(new_size - old) {
            return std::ptr::null_mut();
        }
        let p = System.realloc(ptr, layout, new_size);
        if p.is_null() {
            if new_size > old {
                LIVE.fetch_sub(new_size - old, Ordering::Relaxed);
            }
        } else if new_size < old {
            LIVE.fetch_sub(old - new_size, Ordering::Relaxed);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Capped = Capped;

// ---------------------------------------------------------------------------------------
// Mutation engine

/// Executions per target in the short (CI) pass.
const SHORT: usize = 50_000;

/// splitmix64: small, seeded, the same on every platform.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }

    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
}

/// Numbers that find edges: zero, signs, powers of two around integer widths, the f64
/// range, non-finite spellings.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "0.5",
    "1e-320",
    "1e308",
    "1e309",
    "-1e308",
    "NaN",
    "inf",
    "-inf",
    "255",
    "256",
    "65536",
    "4294967295",
    "4294967296",
    "2147483648",
    "9007199254740993",
    "18446744073709551615",
    "18446744073709551616",
    "1e6",
    "1000000",
    "100000000",
    "0.1",
    "3.0000000000000004",
    "1e-9",
    "-2",
    "99999999999999999999",
];

/// One input being built: bytes plus a size cap.
struct Mutator<'a> {
    rng: Rng,
    dict: &'a [&'a str],
    max_len: usize,
    /// Inputs are JSON: half of the mutations edit the parsed document (a leaf value, an
    /// array element, an object key) instead of its bytes, so that most inputs stay JSON
    /// and reach the code behind the reader.
    json: bool,
}

impl Mutator<'_> {
    /// A byte mutation, or for JSON inputs sometimes a structural one.
    fn next_input(&mut self, seed: &[u8], other: &[u8]) -> Vec<u8> {
        if self.json && self.rng.chance(50) {
            if let Ok(mut v) = serde_json::from_slice::<serde_json::Value>(seed) {
                let edits = 1 + self.rng.below(4);
                for _ in 0..edits {
                    mutate_json(&mut self.rng, &mut v, self.dict);
                }
                let mut out = serde_json::to_vec(&v).unwrap_or_default();
                out.truncate(self.max_len);
                return out;
            }
        }
        self.mutate(seed, other)
    }

    /// Up to eight edits of `seed`, sometimes spliced with `other`; one input in twenty is
    /// random bytes.
    fn mutate(&mut self, seed: &[u8], other: &[u8]) -> Vec<u8> {
        let rng = &mut self.rng;
        if rng.chance(5) {
            let n = rng.below(64);
            return (0..n).map(|_| rng.next() as u8).collect();
        }
        let mut v = seed.to_vec();
        let edits = 1 + rng.below(8);
        for _ in 0..edits {
            let at = rng.below(v.len() + 1);
            match rng.below(10) {
                0 if !v.is_empty() => {
                    let i = rng.below(v.len());
                    v[i] ^= 1 << rng.below(8);
                }
                1 if !v.is_empty() => {
                    let i = rng.below(v.len());
                    v[i] = rng.next() as u8;
                }
                2 => v.insert(at, rng.next() as u8),
                3 if !v.is_empty() => {
                    let i = rng.below(v.len());
                    let len = 1 + rng.below(16.min(v.len() - i));
                    v.drain(i..i + len);
                }
                4 if !v.is_empty() => {
                    let i = rng.below(v.len());
                    let len = 1 + rng.below(32.min(v.len() - i));
                    let piece = v[i..i + len].to_vec();
                    let times = 1 + rng.below(4);
                    for _ in 0..times {
                        v.splice(at..at, piece.iter().copied());
                    }
                }
                5 | 6 => {
                    let word = self.dict[rng.below(self.dict.len())];
                    v.splice(at..at, word.bytes());
                }
                7 => replace_number(rng, &mut v),
                8 if !other.is_empty() => {
                    let i = rng.below(other.len());
                    let len = 1 + rng.below(64.min(other.len() - i));
                    v.splice(at..at, other[i..i + len].iter().copied());
                }
                _ => {
                    let n = NUMBERS[rng.below(NUMBERS.len())];
                    v.splice(at..at, n.bytes());
                }
            }
        }
        v.truncate(self.max_len);
        v
    }
}

/// Edit one random node of a JSON document: a number becomes an edge number, a string
/// is cut, doubled or replaced by a dictionary word, an array loses, doubles or swaps an
/// element, an object loses a key or gets one of a sibling's values.
fn mutate_json(rng: &mut Rng, v: &mut serde_json::Value, dict: &[&str]) {
    use serde_json::Value;
    // walk down to a random node
    let mut node = v;
    loop {
        let go_deeper = rng.chance(70);
        let next = match node {
            Value::Array(a) if !a.is_empty() && go_deeper => {
                let i = rng.below(a.len());
                Some(i)
            }
            Value::Object(m) if !m.is_empty() && go_deeper => Some(rng.below(m.len())),
            _ => None,
        };
        match (next, node) {
            (Some(i), Value::Array(a)) => node = &mut a[i],
            (Some(i), Value::Object(m)) => node = m.values_mut().nth(i).expect("in range"),
            (_, n) => {
                node = n;
                break;
            }
        }
    }
    match node {
        Value::Number(_) | Value::Null | Value::Bool(_) => {
            let n = NUMBERS[rng.below(NUMBERS.len())];
            *node = match rng.below(6) {
                0 => Value::Null,
                1 => Value::Bool(rng.chance(50)),
                2 => Value::String(n.to_string()),
                _ => serde_json::from_str(n).unwrap_or(Value::Null),
            };
        }
        Value::String(s) => match rng.below(4) {
            0 => s.truncate(rng.below(s.len() + 1)),
            1 => *s = s.repeat(2),
            2 => s.push_str(dict[rng.below(dict.len())]),
            _ => *s = dict[rng.below(dict.len())].trim_matches('"').to_string(),
        },
        Value::Array(a) => {
            if a.is_empty() || rng.chance(30) {
                a.push(Value::Null);
            } else {
                let i = rng.below(a.len());
                match rng.below(3) {
                    0 => {
                        a.remove(i);
                    }
                    1 => {
                        let x = a[i].clone();
                        a.insert(i, x);
                    }
                    _ => {
                        let j = rng.below(a.len());
                        a.swap(i, j);
                    }
                }
            }
        }
        Value::Object(m) => {
            if !m.is_empty() {
                let keys: Vec<String> = m.keys().cloned().collect();
                let k = &keys[rng.below(keys.len())];
                if rng.chance(50) {
                    m.remove(k);
                } else {
                    let other = m[&keys[rng.below(keys.len())]].clone();
                    m.insert(k.clone(), other);
                }
            }
        }
    }
}

/// Replace one run of digits (with `.`, `e`, `-`) by an edge number.
fn replace_number(rng: &mut Rng, v: &mut Vec<u8>) {
    let starts: Vec<usize> = (0..v.len())
        .filter(|&i| v[i].is_ascii_digit() && (i == 0 || !v[i - 1].is_ascii_digit()))
        .collect();
    if starts.is_empty() {
        return;
    }
    let s = starts[rng.below(starts.len())];
    let mut e = s;
    while e < v.len() && (v[e].is_ascii_digit() || matches!(v[e], b'.' | b'e' | b'E' | b'-')) {
        e += 1;
    }
    let n = NUMBERS[rng.below(NUMBERS.len())];
    v.splice(s..e, n.bytes());
}

/// What one execution did.
#[derive(Clone, Copy, PartialEq)]
enum Outcome {
    /// The input was accepted (it joins the corpus, a cheap proxy for new behaviour).
    Accepted,
    /// The input was rejected with a rendered error.
    Rejected,
}

/// Run `target` on `iters` mutated inputs. Panics are caught, the inputs saved, and the
/// test fails at the end listing them.
fn run(
    name: &str,
    seeds: Vec<Vec<u8>>,
    dict: &[&str],
    max_len: usize,
    json: bool,
    target: fn(&[u8]) -> Outcome,
) {
    let iters: usize = std::env::var("RISKSTL_FUZZ_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(SHORT);
    let seed: u64 = std::env::var("RISKSTL_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    assert!(!seeds.is_empty(), "{name}: no seeds");
    if std::env::var_os("RISKSTL_FUZZ_REPLAY").is_some() {
        return replay(name, target);
    }
    let mut m = Mutator {
        rng: Rng(seed ^ fnv(name)),
        dict,
        max_len,
        json,
    };
    let mut corpus = seeds;
    let (mut accepted, mut rejected) = (0usize, 0usize);
    let mut failures: Vec<PathBuf> = Vec::new();
    let mut slowest = (Duration::ZERO, 0usize);
    let started = Instant::now();
    // Caught panics are reported below with their inputs, not by the default hook.
    static QUIET: std::sync::Once = std::sync::Once::new();
    QUIET.call_once(|| std::panic::set_hook(Box::new(|_| {})));
    for i in 0..iters {
        if i > 0 && i % 100_000 == 0 {
            // progress of long runs (the counts so far are a result of their own)
            eprintln!(
                "fuzz {name}: {i} execs, {} failures, {:.0} s",
                failures.len(),
                started.elapsed().as_secs_f64()
            );
        }
        let a = m.rng.below(corpus.len());
        let b = m.rng.below(corpus.len());
        let input = m.next_input(&corpus[a], &corpus[b]);
        let t = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| target(&input)));
        let took = t.elapsed();
        if took > slowest.0 {
            slowest = (took, input.len());
        }
        match result {
            Ok(Outcome::Accepted) => {
                accepted += 1;
                if corpus.len() < 512 && input.len() < max_len {
                    corpus.push(input);
                } else if !corpus.is_empty() {
                    let k = m.rng.below(corpus.len());
                    corpus[k] = input;
                }
            }
            Ok(Outcome::Rejected) => rejected += 1,
            Err(payload) => {
                let why = payload
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                let path = save_failure(name, i, &input);
                eprintln!(
                    "fuzz {name}: exec {i} panicked: {why} (input {})",
                    path.display()
                );
                failures.push(path);
            }
        }
    }
    eprintln!(
        "fuzz {name}: {iters} execs (seed {seed}) in {:.1} s: {accepted} accepted, {rejected} \
         rejected, {} failures; slowest exec {:.1} ms ({} bytes); peak live memory {} MB",
        started.elapsed().as_secs_f64(),
        failures.len(),
        slowest.0.as_secs_f64() * 1e3,
        slowest.1,
        PEAK.load(Ordering::Relaxed) >> 20,
    );
    if !failures.is_empty() {
        panic!(
            "{name}: {} inputs panicked, saved as {failures:?}",
            failures.len()
        );
    }
}

/// `RISKSTL_FUZZ_REPLAY=1`: run the target on every saved failure of this target
/// (`target/fuzz-failures/NAME-*.bin`) with the panic hook in place, to check a fix.
fn replay(name: &str, target: fn(&[u8]) -> Outcome) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-failures");
    let prefix = format!("{name}-");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if file.starts_with(&prefix) && file.ends_with(".bin") {
            let input = std::fs::read(entry.path()).unwrap_or_default();
            eprintln!("fuzz {name}: replay {file}");
            target(&input);
            n += 1;
        }
    }
    eprintln!("fuzz {name}: {n} saved failures replayed clean");
}

fn fnv(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

fn save_failure(name: &str, i: usize, input: &[u8]) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-failures");
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join(format!("{name}-{i}.bin"));
    let _ = std::fs::write(&path, input);
    path
}

/// Files under `dir` (relative to the crate) ending in `ext`, as seeds.
fn files(dir: &str, ext: &str) -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut out: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(&root)
        .unwrap_or_else(|e| panic!("{}: {e}", root.display()))
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.to_string_lossy().ends_with(ext))
        .filter_map(|p| std::fs::read(&p).ok().map(|b| (p, b)))
        .collect();
    out.sort();
    out.into_iter().map(|(_, b)| b).collect()
}

/// An error message must be non-empty and short (no input echoed whole).
fn rendered(message: &str) -> Outcome {
    assert!(!message.is_empty(), "empty error message");
    assert!(
        message.len() < 4096,
        "error message of {} bytes",
        message.len()
    );
    Outcome::Rejected
}

// ---------------------------------------------------------------------------------------
// Downstream checks shared by the formula targets

/// A system of `n` integrator states with unit noise, for `tighten`.
fn system(n: usize) -> (LinearSystem, Disturbance) {
    let names = (0..n).map(|i| format!("x{i}")).collect();
    let sys = LinearSystem::new(
        names,
        vec!["u".into()],
        nalgebra::DMatrix::identity(n, n),
        nalgebra::DMatrix::zeros(n, 1),
        1.0,
    )
    .expect("valid system");
    let w = Disturbance::new(
        nalgebra::DVector::zeros(n),
        nalgebra::DMatrix::identity(n, n),
        NoiseModel::Gaussian,
    )
    .expect("valid disturbance");
    (sys, w)
}

/// Evaluate, tighten and take the risk of a formula over `n` variables (only when small
/// enough that each call is fast: the limits themselves are covered by hostile_limits).
fn downstream(f: &Formula, n: usize) {
    let len = f.horizon();
    if len > 64 || n == 0 || n > 8 || f.size() > 2000 {
        return;
    }
    let steps = len + 2;
    let names: Vec<String> = (0..n).map(|i| format!("x{i}")).collect();
    let data: Vec<f64> = (0..steps * n).map(|k| (k % 7) as f64 - 3.0).collect();
    let trace = Trace::new(names, data).expect("valid trace");
    let _ = stl::robustness_signal(f, &trace);
    let g = f.nnf();
    let _ = stl::satisfied_signal(&g, &trace);
    let (sys, w) = system(n);
    for method in [TighteningMethod::DrVar, TighteningMethod::Empirical] {
        let s = TighteningSettings {
            method,
            samples: 50,
            ..Default::default()
        };
        if let Err(e) = tighten(&g, &sys, &w, &s, 0) {
            rendered(&e.to_string());
        }
    }
    let runs = vec![trace.clone(), trace];
    if let Err(e) = risk_of_violation(&g, &runs, &RiskMeasure::Cvar { delta: 0.2 }, 0) {
        rendered(&e.to_string());
    }
}

// ---------------------------------------------------------------------------------------
// Targets

const STL_WORDS: &[&str] = &[
    "G",
    "F",
    "U",
    "R",
    "G[0,1]",
    "F[0, 2]",
    "U[1,3]",
    "[",
    "]",
    "(",
    ")",
    "&",
    "|",
    "!",
    "->",
    "<->",
    ">=",
    "<=",
    ">",
    "<",
    "==",
    "+",
    "-",
    "*",
    "/",
    "let ",
    " = ",
    ";",
    "true",
    "false",
    "x",
    "y",
    "x[0]",
    "x[1]",
    "x[4096]",
    "x[1000001]",
    "margin[",
    "margin[0.1, 0.2]",
    "[delta = 0.1]",
    "δ",
    "∧",
    "□",
    "◇",
    "¬",
    "\n",
    "#",
    " ",
    "\t",
    "\u{feff}",
    "1e999",
];

/// `stl_text`: parse (dt 1 or 0.1), render errors; a parsed formula goes through NNF,
/// printing, re-parsing (which must give the same formula) and downstream.
fn stl_text(bytes: &[u8]) -> Outcome {
    let src = String::from_utf8_lossy(bytes);
    let dt = if bytes.first().is_some_and(|b| b % 2 == 0) {
        0.1
    } else {
        1.0
    };
    let opts = ParseOptions {
        dt,
        ..ParseOptions::default()
    };
    let spec = match parse(&src, &opts) {
        Ok(s) => s,
        Err(e) => {
            assert!(e.span.start <= e.span.end && e.span.end <= src.len());
            return rendered(&e.render(&src));
        }
    };
    let f = &spec.formula;
    // Reprint with the names and re-parse with them fixed; with thousands of positional
    // variables (`x[1000000]` names 10⁶) the positional reprint checks the same round
    // trip without copying the name list three more times.
    let (named, fixed) = if spec.variables.len() <= 4096 {
        let named = f.display_with(&spec.variables, spec.dt).to_string();
        (named, Some(spec.variables.clone()))
    } else {
        (f.display_with(&[], spec.dt).to_string(), None)
    };
    let back = parse(
        &named,
        &ParseOptions {
            variables: fixed,
            ..opts
        },
    );
    let mut plain = f.clone();
    plain.for_each_predicate_mut(|p| {
        p.delta = None;
        p.origin = None;
    });
    match back {
        Ok(b) => assert_eq!(b.formula, plain, "reprint {named:?}"),
        Err(e) => panic!("reprint {named:?} fails: {}", e.render(&named)),
    }
    downstream(f, spec.variables.len());
    Outcome::Accepted
}

const JSON_WORDS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "null",
    "true",
    "false",
    "\"Pred\"",
    "\"NotPred\"",
    "\"And\"",
    "\"Or\"",
    "\"Not\"",
    "\"Implies\"",
    "\"Until\"",
    "\"Release\"",
    "\"Always\"",
    "\"Eventually\"",
    "\"True\"",
    "\"False\"",
    "\"coeffs\"",
    "\"constant\"",
    "\"margin\"",
    "\"delta\"",
    "\"origin\"",
    "\"a\"",
    "\"b\"",
    "[[0,1.0]]",
    "{\"a\":0,\"b\":18446744073709551615}",
];

/// `stl_json`: a JSON-AST formula, then its horizon, print and downstream.
fn stl_json(bytes: &[u8]) -> Outcome {
    let f: Formula = match serde_json::from_slice(bytes) {
        Ok(f) => f,
        Err(e) => return rendered(&e.to_string()),
    };
    let n = f.variable_count();
    let _ = f.to_string();
    let _ = f.depth();
    downstream(&f, n);
    Outcome::Accepted
}

/// Seeds for the JSON target: the parsed fixtures as JSON.
fn json_seeds() -> Vec<Vec<u8>> {
    files("tests/fixtures/valid", ".stl")
        .iter()
        .filter_map(|b| parse(&String::from_utf8_lossy(b), &ParseOptions::default()).ok())
        .map(|s| serde_json::to_vec(&s.formula).expect("serialisable"))
        .collect()
}

const SCENARIO_WORDS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "null",
    "true",
    "false",
    "\"empirical\"",
    "\"student-t\"",
    "\"gaussian\"",
    "\"horizon_steps\"",
    "\"samples\"",
    "\"formula\"",
    "\"agents\"",
    "\"states\"",
    "\"variance\"",
    "\"covariance\"",
    "\"initial_state\"",
    "\"G[0,1] x >= 0\"",
    "\"model_step\"",
    "\"control_period\"",
    "\"runs\"",
];

/// `scenario`: read and prepare. The empirical method's sample count is capped at 2000
/// for speed (its limits are tested in hostile_limits).
fn scenario(bytes: &[u8]) -> Outcome {
    let text = String::from_utf8_lossy(bytes);
    let mut s = match Scenario::from_json(&text) {
        Ok(s) => s,
        Err(e) => return rendered(&e.to_string()),
    };
    s.tightening.samples = s.tightening.samples.min(2000);
    match s.prepare() {
        Ok(_) => Outcome::Accepted,
        Err(e) => rendered(&e.to_string()),
    }
}

const MPS_WORDS: &[&str] = &[
    "NAME", "ROWS", "COLUMNS", "RHS", "BOUNDS", "RANGES", "ENDATA", "OBJSENSE", "MAX", " N ",
    " E ", " L ", " G ", " UP ", " LO ", " FX ", " FR ", " MI ", " PL ", " BV ", " LI ", " UI ",
    "'MARKER'", "'INTORG'", "'INTEND'", "\n", "    ", "OBJ", "C1", "R1", "BND",
];

/// `mps`: read, then solve small models with 20 nodes and 0.2 s.
fn mps(bytes: &[u8]) -> Outcome {
    let text = String::from_utf8_lossy(bytes);
    let p = match read_mps(&text) {
        Ok(p) => p,
        Err(e) => return rendered(&e.to_string()),
    };
    let settings = BnbSettings {
        node_limit: 20,
        time_limit: 0.2,
        ..BnbSettings::default()
    };
    if let Err(e) = BranchAndBound::new(settings).solve(&p, None) {
        rendered(&e.to_string());
    }
    Outcome::Accepted
}

const CSV_WORDS: &[&str] = &[
    ",", "\n", "\r\n", "#", "x", "y", "t", "x,y", "\u{feff}", " ", "1e308", "NaN", "inf", "\"",
    "-", ".", "0",
];

/// `csv`: read with the variables `x` (and `y`), then evaluate `G[0,1] x >= 0`.
fn csv(bytes: &[u8]) -> Outcome {
    let text = String::from_utf8_lossy(bytes);
    let vars: Vec<String> = if bytes.len().is_multiple_of(2) {
        vec!["x".into()]
    } else {
        vec!["x".into(), "y".into()]
    };
    let trace = match Trace::from_csv(&text, &vars) {
        Ok(t) => t,
        Err(e) => return rendered(&e.to_string()),
    };
    let spec = parse(
        "G[0,1] x >= 0",
        &ParseOptions {
            variables: Some(vars),
            ..ParseOptions::default()
        },
    )
    .expect("fixed formula");
    if let Err(e) = stl::robustness(&spec.formula, &trace, 0) {
        rendered(&e.to_string());
    }
    Outcome::Accepted
}

// ---------------------------------------------------------------------------------------

#[test]
fn fuzz_stl_text() {
    let mut seeds = files("tests/fixtures/valid", ".stl");
    seeds.extend(files("tests/fixtures/invalid", ".stl"));
    seeds.extend(files("examples", ".stl"));
    run("stl_text", seeds, STL_WORDS, 2048, false, stl_text);
}

#[test]
fn fuzz_stl_json() {
    run("stl_json", json_seeds(), JSON_WORDS, 4096, true, stl_json);
}

#[test]
fn fuzz_scenario() {
    let mut seeds = files("src/scenario/presets", ".json");
    seeds.extend(files("examples", "scenario.json"));
    run("scenario", seeds, SCENARIO_WORDS, 16384, true, scenario);
}

#[test]
fn fuzz_mps() {
    let mut seeds = files("tests/fixtures/mps", ".mps");
    seeds.extend(files("examples", ".mps"));
    run("mps", seeds, MPS_WORDS, 8192, false, mps);
}

#[test]
fn fuzz_csv() {
    let mut seeds = files("examples", ".csv");
    seeds.push(b"t,x,y\n0,1,2\n1,3,4\n2,-1,0\n".to_vec());
    run("csv", seeds, CSV_WORDS, 4096, false, csv);
}
