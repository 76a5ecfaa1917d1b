//! Property-based fuzzing of the deck reader (stable Rust, proptest): random text and mutations
//! of the built-in decks (lines deleted, doubled or swapped; values replaced by non-finite,
//! huge, negative, unit-less, wrong-unit or non-numeric text; random characters inserted) go
//! through `Deck::parse` and, when they parse, through the whole configuration of the model
//! they are laid over (parameters and contact settings validated). Every case must end in
//! `Ok` or a typed error with a message — never a panic — within a bounded time.
//!
//! `PROPTEST_CASES` sets the number of cases per property (default 1000: about 0.6 s in a
//! debug build on the 2-core development machine; 3000 took 1.6 s).

use proptest::prelude::*;
use railcurve::setup::{Deck, DeckSource, SetupSpec};
use std::time::{Duration, Instant};

const DECKS: [&str; 5] = [
    include_str!("../models/decks/transit-baseline.toml"),
    include_str!("../models/decks/transit-self-steered.toml"),
    include_str!("../models/decks/transit-forced-steered-i.toml"),
    include_str!("../models/decks/transit-forced-steered-ii.toml"),
    include_str!("../models/decks/manchester-vehicle-1.toml"),
];

/// The model a deck is laid over (the decks' own designs).
const MODELS: [&str; 5] = [
    "conventional",
    "self-steered",
    "forced-steered-i",
    "forced-steered-ii",
    "vehicle-conventional",
];

/// Longest one case may take (parsing and configuring a deck is milliseconds).
const CASE_LIMIT: Duration = Duration::from_secs(5);

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1000)
}

/// Values a deck might hold by mistake.
fn bad_value() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("\"nan\"".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e400".to_string()),
        Just("\"1e308 lbf/ft\"".to_string()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("\"\"".to_string()),
        Just("\"5 kg\"".to_string()),
        Just("\"3 furlong\"".to_string()),
        Just("true".to_string()),
        Just("[1, 2]".to_string()),
        Just("{ value = 3 }".to_string()),
        Just("{ source = \"x\" }".to_string()),
        Just("\"☃\"".to_string()),
        Just("\"s1002\"".to_string()),
        Just("\"uic60\"".to_string()),
        Just("\"cone:-1\"".to_string()),
        any::<f64>().prop_map(|x| format!("{x:e}")),
        "[a-z0-9 ./*^-]{0,12}".prop_map(|s| format!("\"{s}\"")),
    ]
}

#[derive(Debug, Clone)]
enum Edit {
    Delete(usize),
    Duplicate(usize),
    Swap(usize, usize),
    ReplaceValue(usize, String),
    Insert(usize, String),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::Delete),
        any::<usize>().prop_map(Edit::Duplicate),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::Swap(a, b)),
        (any::<usize>(), bad_value()).prop_map(|(a, v)| Edit::ReplaceValue(a, v)),
        (any::<usize>(), "\\PC{0,8}").prop_map(|(a, s)| Edit::Insert(a, s)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for e in edits {
        if lines.is_empty() {
            break;
        }
        let n = lines.len();
        match e {
            Edit::Delete(i) => {
                lines.remove(i % n);
            }
            Edit::Duplicate(i) => {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            Edit::Swap(a, b) => lines.swap(a % n, b % n),
            Edit::ReplaceValue(i, v) => {
                let l = &mut lines[i % n];
                if let Some((k, _)) = l.split_once('=') {
                    *l = format!("{k}= {v}");
                }
            }
            Edit::Insert(i, s) => {
                let l = &mut lines[i % n];
                let at = l
                    .char_indices()
                    .map(|(p, _)| p)
                    .nth(i % (l.chars().count() + 1))
                    .unwrap_or(l.len());
                l.insert_str(at, s);
            }
            Edit::Truncate(i) => {
                let l = &mut lines[i % n];
                let keep = l
                    .char_indices()
                    .map(|(p, _)| p)
                    .nth(i % (l.chars().count() + 1))
                    .unwrap_or(l.len());
                l.truncate(keep);
            }
        }
    }
    lines.join("\n")
}

/// Parse `text` as a deck and, if it parses, configure `model` with it over no other deck.
/// Returns the error message, if any; panics (caught by the caller) are the bug being hunted.
fn exercise(model: &str, text: &str) -> Option<String> {
    if let Err(e) = Deck::parse(text, "fuzz.toml") {
        return Some(e.to_string());
    }
    let spec = SetupSpec::builtin(model)
        .deck(DeckSource::Builtin("none".into()))
        .extra_deck(DeckSource::Text {
            name: "fuzz.toml".into(),
            text: text.to_string(),
        });
    match spec.configure() {
        Err(e) => Some(e.to_string()),
        Ok(c) => c.contact_config().err().map(|e| e.to_string()),
    }
}

fn check(model: &str, text: &str) -> Result<(), TestCaseError> {
    let t0 = Instant::now();
    let r = std::panic::catch_unwind(|| exercise(model, text));
    let dt = t0.elapsed();
    match r {
        Err(_) => return Err(TestCaseError::fail(format!("panic on deck:\n{text}"))),
        Ok(Some(msg)) => prop_assert!(!msg.trim().is_empty(), "empty message for:\n{text}"),
        Ok(None) => {}
    }
    prop_assert!(dt < CASE_LIMIT, "took {dt:?} on:\n{text}");
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_builtin_decks_never_panic(
        which in 0..DECKS.len(),
        edits in proptest::collection::vec(edit(), 1..6),
    ) {
        check(MODELS[which], &mutate(DECKS[which], &edits))?;
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}", model in 0..MODELS.len()) {
        check(MODELS[model], &text)?;
    }

    #[test]
    fn random_tables_of_keys_never_panic(
        keys in proptest::collection::vec(("[a-z_]{1,10}", bad_value()), 0..8),
        table in prop_oneof![Just("params"), Just("contact"), Just("contact.pairs.x"), Just("nosuch")],
    ) {
        let mut text = format!("name = \"fuzz\"\n[{table}]\n");
        for (k, v) in keys {
            text.push_str(&format!("{k} = {v}\n"));
        }
        check("conventional", &text)?;
    }
}

/// The mutations above do reach the validation: a deck with a non-finite stiffness is refused
/// with the key named (so that the fuzzer is not only exercising the TOML parser).
#[test]
fn a_mutated_value_is_refused_by_name() {
    let text = DECKS[0].replace(
        "k_px = { value = \"5e5 lbf/ft\"",
        "k_px = { value = \"nan\"",
    );
    assert_ne!(text, DECKS[0]);
    let msg = exercise("conventional", &text).expect("a NaN stiffness must be refused");
    assert!(msg.contains("k_px"), "{msg}");
}
