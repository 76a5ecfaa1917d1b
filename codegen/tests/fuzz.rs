//! Property-based fuzzing of the DSL front end on stable Rust: random token soups and mutations
//! of the shipped model files (`models/rcm/*.rcm`) go through the compile entry point that
//! `railcurve check --model-file` uses (parse, include resolution, loop expansion, lowering,
//! differentiation, and emission when it succeeds). Every input must
//!
//! - not panic,
//! - give a program or a typed error whose every diagnostic renders as `file:LINE:COL: error:
//!   MESSAGE` with a non-empty message, and
//! - finish within [`TIME_LIMIT`].
//!
//! Each case runs on its own thread with the 256 MiB stack the `railcurve` binary uses (so a
//! model within the documented nesting limits compiles in a debug build too); a case that
//! outlives the time limit fails the test instead of hanging it.
//!
//! The number of cases per property is `PROPTEST_CASES` (default [`DEFAULT_CASES`], 2,000: the
//! whole file runs in about 3 s in a debug test build on a 2-core machine shared with other
//! builds, 28 s with `PROPTEST_CASES=10000`); `PROPTEST_CASES=100000 cargo test -p
//! railcurve-codegen --release --test fuzz` fuzzes longer.

use proptest::prelude::*;
use railcurve_codegen::{compile_str_with, emit, EmitOptions, Options, RailsComponent, Sources};
use std::path::Path;
use std::sync::mpsc;
use std::time::Duration;

/// Cases per property unless `PROPTEST_CASES` says otherwise.
const DEFAULT_CASES: u32 = 2000;

/// Longest a single case may take (a debug build on a loaded machine; real models compile in
/// well under a second).
const TIME_LIMIT: Duration = Duration::from_secs(20);

/// The stack of the `railcurve` binary's main thread (see `cli/src/main.rs`).
const STACK: usize = 256 << 20;

/// The shipped model files: the corpus mutated below, and the include library.
const CORPUS: &[(&str, &str)] = &[
    (
        "conventional.rcm",
        include_str!("../../models/rcm/conventional.rcm"),
    ),
    (
        "flexible_rails.rcm",
        include_str!("../../models/rcm/flexible_rails.rcm"),
    ),
    (
        "forced_steered_i.rcm",
        include_str!("../../models/rcm/forced_steered_i.rcm"),
    ),
    (
        "forced_steered_ii.rcm",
        include_str!("../../models/rcm/forced_steered_ii.rcm"),
    ),
    ("generic.rcm", include_str!("../../models/rcm/generic.rcm")),
    (
        "oscillator.rcm",
        include_str!("../../models/rcm/oscillator.rcm"),
    ),
    (
        "restrained_wheelset.rcm",
        include_str!("../../models/rcm/restrained_wheelset.rcm"),
    ),
    (
        "self_steered.rcm",
        include_str!("../../models/rcm/self_steered.rcm"),
    ),
    ("trucks.rcm", include_str!("../../models/rcm/trucks.rcm")),
    (
        "two_mass.rcm",
        include_str!("../../models/rcm/two_mass.rcm"),
    ),
    (
        "vehicle_conventional.rcm",
        include_str!("../../models/rcm/vehicle_conventional.rcm"),
    ),
    (
        "vehicle_forced_steered.rcm",
        include_str!("../../models/rcm/vehicle_forced_steered.rcm"),
    ),
    (
        "vehicle_self_steered.rcm",
        include_str!("../../models/rcm/vehicle_self_steered.rcm"),
    ),
    (
        "wheelset.rcm",
        include_str!("../../models/rcm/wheelset.rcm"),
    ),
];

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(DEFAULT_CASES)
}

/// Includes come from the corpus by file name, as the CLI finds them in the built-in library.
struct Corpus;

impl Sources for Corpus {
    fn read(&self, path: &Path) -> Result<String, String> {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        CORPUS
            .iter()
            .find(|(f, _)| *f == name)
            .map(|(_, t)| t.to_string())
            .ok_or_else(|| format!("no file `{name}` in the fuzz corpus"))
    }
}

/// What a compile gave: a program, or diagnostics from the parser or from a later stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Compiled,
    SyntaxError,
    ModelError,
}

/// What one compile gave, or why it failed the properties.
fn check_one(src: String, flexible: bool) -> Result<Outcome, String> {
    let (tx, rx) = mpsc::channel();
    let spawned = std::thread::Builder::new()
        .stack_size(STACK)
        .spawn(move || {
            let r = std::panic::catch_unwind(|| {
                let opts = Options {
                    sources: &Corpus,
                    rails: flexible.then_some(RailsComponent {
                        file: "flexible_rails.rcm",
                        component: "flexible_rails",
                    }),
                };
                match compile_str_with(&src, "fuzz.rcm", &opts) {
                    Ok(p) => {
                        let _ = emit(&p, EmitOptions::default());
                        Ok(Outcome::Compiled)
                    }
                    Err(e) => {
                        if e.diagnostics.is_empty() {
                            return Err("an error without diagnostics".to_string());
                        }
                        if e.diagnostics.iter().any(|d| d.message.trim().is_empty()) {
                            return Err(format!("an empty message in:\n{e}"));
                        }
                        let text = e.to_string();
                        for line in text.lines() {
                            if !has_location(line) {
                                return Err(format!("a diagnostic without `file:line:col: error: message`: {line:?}"));
                            }
                        }
                        if text.lines().count() < e.diagnostics.len() {
                            return Err(format!("fewer lines than diagnostics:\n{text}"));
                        }
                        // Only the parser stops at its first error; the later stages collect.
                        let syntax = railcurve_codegen::parse::parse_str(&src).is_err();
                        Ok(if syntax { Outcome::SyntaxError } else { Outcome::ModelError })
                    }
                }
            });
            let _ = tx.send(r.unwrap_or_else(|p| {
                let what = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                Err(format!("panic: {what}"))
            }));
        });
    if let Err(e) = spawned {
        return Err(format!("cannot start the compile thread: {e}"));
    }
    match rx.recv_timeout(TIME_LIMIT) {
        Ok(r) => r,
        Err(_) => Err(format!("no answer within {TIME_LIMIT:?}")),
    }
}

/// `fuzz.rcm:12:5: error: ...` or an included file's name in place of `fuzz.rcm`, with a
/// message after the location.
fn has_location(line: &str) -> bool {
    let mut parts = line.splitn(4, ':');
    let (Some(file), Some(l), Some(c), Some(rest)) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return false;
    };
    !file.is_empty()
        && l.parse::<usize>().is_ok_and(|l| l >= 1)
        && c.parse::<usize>().is_ok_and(|c| c >= 1)
        && rest
            .strip_prefix(" error: ")
            .is_some_and(|m| !m.trim().is_empty())
}

/// Split source text into rough tokens (words, numbers, strings, comments, punctuation and
/// whitespace runs), so that mutations act on tokens as well as on characters.
fn tokens(src: &str) -> Vec<String> {
    let cs: Vec<char> = src.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < cs.len() {
        let c = cs[i];
        let start = i;
        if c.is_alphanumeric() || c == '_' || c == '.' {
            while i < cs.len() && (cs[i].is_alphanumeric() || cs[i] == '_' || cs[i] == '.') {
                i += 1;
            }
        } else if c.is_whitespace() {
            while i < cs.len() && cs[i].is_whitespace() {
                i += 1;
            }
        } else if c == '"' {
            i += 1;
            while i < cs.len() && cs[i] != '"' {
                i += 1;
            }
            i = (i + 1).min(cs.len());
        } else if c == '/' && cs.get(i + 1) == Some(&'/') {
            while i < cs.len() && cs[i] != '\n' {
                i += 1;
            }
        } else {
            i += 1;
        }
        out.push(cs[start..i].iter().collect());
    }
    out
}

/// Replacement tokens: keywords, units, numbers at the edges of `f64` and integer parsing,
/// punctuation, and characters from outside ASCII.
const VOCABULARY: &[&str] = &[
    "model",
    "param",
    "input",
    "let",
    "body",
    "wheelset",
    "spring",
    "element",
    "contact",
    "force",
    "for",
    "in",
    "use",
    "component",
    "between",
    "and",
    "along",
    "about",
    "on",
    "track",
    "dofs",
    "mass",
    "x",
    "y",
    "yaw",
    "spin",
    "k",
    "c",
    "kappa",
    "cant",
    "V",
    "g",
    "pi",
    "inf",
    "-inf",
    "m",
    "kg",
    "ft",
    "lbf/ft",
    "N*m/rad",
    "deg",
    "0",
    "1",
    "-1",
    "0.0",
    "1e308",
    "1e309",
    "-1e309",
    "1e-400",
    "18446744073709551616",
    "340282366920938463463374607431768211456",
    "9999999999999999999999999999999999999 kg",
    "0x10",
    "1_000",
    "1e",
    "2^",
    "^-2147483648",
    "^2147483647",
    "^100",
    "^127",
    "^-128",
    "m^100",
    "m^-100",
    "^1000",
    ";",
    ",",
    ":",
    "=",
    "@",
    ".",
    "+",
    "-",
    "*",
    "/",
    "^",
    "<",
    "<=",
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    "\"",
    "\"doc\"",
    "//",
    "/*",
    "*/",
    "'",
    "#",
    "$",
    "\\",
    "é",
    "∂",
    "𝛼",
    "\u{200b}",
    "\u{202e}",
    "\u{0}",
    "🚆",
    "ｍ",
    "\n",
];

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Swap(usize, usize),
    Replace(usize, usize),
    InsertChar(usize, char),
    InsertToken(usize, usize),
    /// Wrap the token at `at` in `depth` parentheses.
    Nest(usize, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1usize..6).prop_map(|(a, n)| Mutation::Delete(a, n)),
        (any::<usize>(), 1usize..30).prop_map(|(a, n)| Mutation::Duplicate(a, n)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::Swap(a, b)),
        (any::<usize>(), 0..VOCABULARY.len()).prop_map(|(a, v)| Mutation::Replace(a, v)),
        (any::<usize>(), any::<char>()).prop_map(|(a, c)| Mutation::InsertChar(a, c)),
        (any::<usize>(), 0..VOCABULARY.len()).prop_map(|(a, v)| Mutation::InsertToken(a, v)),
        (any::<usize>(), 1usize..400).prop_map(|(a, d)| Mutation::Nest(a, d)),
    ]
}

fn apply(toks: &mut Vec<String>, m: &Mutation) {
    let n = toks.len();
    if n == 0 {
        return;
    }
    match *m {
        Mutation::Delete(a, k) => {
            let a = a % n;
            toks.drain(a..(a + k).min(n));
        }
        Mutation::Duplicate(a, k) => {
            let a = a % n;
            let seg: Vec<String> = toks[a..(a + k).min(n)].to_vec();
            let at = (a + k).min(n);
            toks.splice(at..at, seg);
        }
        Mutation::Swap(a, b) => toks.swap(a % n, b % n),
        Mutation::Replace(a, v) => toks[a % n] = VOCABULARY[v].to_string(),
        Mutation::InsertChar(a, c) => toks.insert(a % (n + 1), c.to_string()),
        Mutation::InsertToken(a, v) => toks.insert(a % (n + 1), format!(" {} ", VOCABULARY[v])),
        Mutation::Nest(a, d) => {
            let a = a % n;
            toks[a] = format!("{}{}{}", "(".repeat(d), toks[a], ")".repeat(d));
        }
    }
}

fn mutate(file: usize, ms: &[Mutation]) -> String {
    let mut toks = tokens(CORPUS[file].1);
    for m in ms {
        apply(&mut toks, m);
    }
    toks.concat()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    /// One to eight token mutations of a shipped model file (deleted, duplicated, swapped or
    /// replaced tokens, inserted characters and tokens, deep nesting), compiled with its rigid
    /// rails or with flexible rails under every wheelset.
    #[test]
    fn mutated_models_compile_or_report(
        file in 0..CORPUS.len(),
        ms in prop::collection::vec(mutation(), 1..8),
        flexible in any::<bool>(),
    ) {
        let src = mutate(file, &ms);
        if let Err(why) = check_one(src.clone(), flexible) {
            prop_assert!(false, "{why}\n--- mutations of {}: {ms:?}\n--- source:\n{src}", CORPUS[file].0);
        }
    }

    /// Token soup inside a model block: words from the vocabulary in any order.
    #[test]
    fn token_soup_compiles_or_reports(words in prop::collection::vec(0..VOCABULARY.len(), 0..120)) {
        let body: Vec<&str> = words.iter().map(|&w| VOCABULARY[w]).collect();
        let src = format!("model m {{ {} }}", body.join(" "));
        if let Err(why) = check_one(src.clone(), false) {
            prop_assert!(false, "{why}\n--- source:\n{src}");
        }
    }

    /// Arbitrary text, including any Unicode, as a whole file and inside a model block.
    #[test]
    fn arbitrary_text_compiles_or_reports(text in "\\PC{0,200}", wrap in any::<bool>()) {
        let src = if wrap { format!("model m {{ {text} }}") } else { text };
        if let Err(why) = check_one(src.clone(), false) {
            prop_assert!(false, "{why}\n--- source:\n{src}");
        }
    }
}

/// The mutations reach every stage: among a fixed sample of them, some still compile, some
/// are refused by the parser and some by the later stages (names, dimensions, mechanics). A
/// fuzzer whose inputs all died in the tokenizer would test little.
#[test]
fn mutations_reach_every_stage() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut runner = TestRunner::deterministic();
    let strategy = (0..CORPUS.len(), prop::collection::vec(mutation(), 1..3));
    let mut seen = Vec::new();
    for _ in 0..150 {
        let (file, ms) = strategy.new_tree(&mut runner).unwrap().current();
        let outcome = check_one(mutate(file, &ms), false).unwrap();
        if !seen.contains(&outcome) {
            seen.push(outcome);
        }
    }
    for o in [Outcome::Compiled, Outcome::SyntaxError, Outcome::ModelError] {
        assert!(seen.contains(&o), "no mutation gave {o:?} (saw {seen:?})");
    }
}

/// Fixed inputs at the edges the random ones reach only by luck: nesting at and past the limit,
/// numbers that overflow, loops over the limit, deep `let` chains, empty and odd files.
#[test]
fn edge_inputs_compile_or_report() {
    let osc = |default: &str| {
        format!("model m {{ param k = {default}; body b {{ mass = 1 kg; dofs = [y]; }} spring s between track and b along y {{ k = k; }} }}")
    };
    let mut inputs: Vec<String> = vec![
        String::new(),
        "model".into(),
        "model m".into(),
        "model m {".into(),
        "model m { } model n { }".into(),
        "}".into(),
        "\u{feff}model m { }".into(),
        "model m { param a = 1 m in (0 m, 2 m]; }".into(),
        "model m { param a = 1 m in (; }".into(),
        "model m { param a = 1 m in 0 m < a < ; }".into(),
        "model m { param a = 1 m in inf; }".into(),
        "model m { param a = 1 in in in; }".into(),
        "model m { for i in [] { } }".into(),
        "model m { for i in [a = 1e309] { body b[i] { mass = 1 kg; x = i * 1 m; dofs = [y]; } } }".into(),
        osc("1e309 N/m"),
        osc("-1e309 N/m"),
        osc("1e-400 N/m"),
        osc("18446744073709551616 N/m"),
        osc("340282366920938463463374607431768211456 N/m"),
        osc("1 N/m^2147483647"),
        osc("1 N/m^-2147483648"),
        osc("(1 N/m)^2147483647"),
        osc("(1 N/m)^-2147483648 * 0"),
        osc("0 N/m / 0"),
        osc("sqrt(-1) N/m"),
        // Dimension exponents beyond an `i8` (they once overflowed: a panic in debug builds,
        // a wrong dimension accepted in release).
        osc("(1 N/m^100)^2"),
        osc("1 m^100 * 1 m^100 / 1 kg"),
        osc("1 m^-100 / (1 m^100) * 1 N/m"),
        osc("(1 m)^128 * 1 N/m"),
        osc("1 N/m^2147483647"),
        // Exponents at and past the limit on a dimensionless base, in a damped deflection
        // (three derivatives take the exponent down by three).
        "model m { body b { mass = 1 kg; dofs = [y]; } element e { deflection = (b.y / 1 m)^-1000 * 1 m; k = 1 N/m; c = 1 N*s/m; } }".into(),
        "model m { body b { mass = 1 kg; dofs = [y]; } element e { deflection = (b.y / 1 m)^-2147483647 * 1 m; k = 1 N/m; c = 1 N*s/m; } }".into(),
    ];
    for depth in [255, 256, 257, 1000, 100_000] {
        inputs.push(osc(&format!(
            "{}800 N/m{}",
            "(".repeat(depth),
            ")".repeat(depth)
        )));
        inputs.push(format!(
            "model m {}{}",
            "{".repeat(depth),
            "}".repeat(depth)
        ));
        inputs.push(osc(&format!("{}800 N/m", "-".repeat(depth))));
    }
    let chain = |n: usize| {
        let lets: Vec<String> = (0..n).map(|i| format!("let l{i} = l{} ;", i + 1)).collect();
        format!("model m {{ {} let l{n} = 1 N/m; body b {{ mass = 1 kg; dofs = [y]; }} spring s between track and b along y {{ k = l0; }} }}", lets.join(" "))
    };
    inputs.push(chain(999));
    inputs.push(chain(5000));
    let cases: Vec<String> = (0..20_000).map(|i| format!("c{i} = {i}")).collect();
    inputs.push(format!(
        "model m {{ for i in [{}] {{ body b[i] {{ mass = 1 kg; dofs = [y]; }} }} }}",
        cases.join(", ")
    ));
    for src in inputs {
        let shown: String = src.chars().take(200).collect();
        if let Err(why) = check_one(src, false) {
            panic!("{why}\n--- source (first 200 characters):\n{shown}");
        }
    }
}
