//! The profile readers never panic, never hang and never hand on a profile that is not one:
//! random bytes, random numeric text and mutations of the built-in profile files (NaN, inf,
//! duplicate or unsorted `y`, too few points, huge values, CSV/whitespace mixes, a BOM, CRLF)
//! give either a profile with strictly increasing, finite knots whose spline evaluates to
//! finite values, or a typed [`ProfileError`] that names the file and, where it has one, a
//! line that exists.
//!
//! Cases per property: `PROPTEST_CASES` (default [`DEFAULT_CASES`], which finishes in well under
//! 30 s in a debug test build: `cargo test -p railcurve-runtime --test profile_reader_fuzz`).

use proptest::prelude::*;
use railcurve_runtime::contact::geometry::{
    ContactTable, TableOptions, TrackGeometry, WheelsetGeometryParams,
};
use railcurve_runtime::contact::profile::{
    check_convention, read_file, read_simpack, read_text, shapes, ImportOptions, Profile,
    ProfileError, ProfileKind,
};
use std::time::{Duration, Instant};

/// Cases per property without `PROPTEST_CASES`.
const DEFAULT_CASES: u32 = 200;

/// Longest one read may take in a debug build (a 400-point file takes about a millisecond).
const TIME_LIMIT: Duration = Duration::from_secs(2);

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(DEFAULT_CASES);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// A coarse contact table of a fuzzed profile on the built-in partner: the profile goes on
/// into the geometry builder, which must give a table or a typed error, never panic or hang.
fn table_of(p: &Profile) -> Result<(), String> {
    let (wheel, rail) = match p.kind() {
        ProfileKind::Wheel => (p.clone(), shapes::uic60()),
        ProfileKind::Rail => (shapes::s1002(), p.clone()),
    };
    let options = TableOptions {
        y_min: -0.004,
        y_max: 0.004,
        step: 0.002,
        ..TableOptions::default()
    };
    let t0 = Instant::now();
    let r = std::panic::catch_unwind(|| {
        ContactTable::build(
            &wheel,
            &rail,
            &TrackGeometry::default(),
            &WheelsetGeometryParams::default(),
            &options,
        )
    })
    .map_err(|_| format!("table build panicked on {p:?}"))?;
    if t0.elapsed() > 4 * TIME_LIMIT {
        return Err(format!("table build took {:?}", t0.elapsed()));
    }
    if let Ok(t) = r {
        if t.samples()
            .iter()
            .any(|s| !(s.roll.is_finite() && s.rise.is_finite()))
        {
            return Err("non-finite table sample".into());
        }
    }
    Ok(())
}

/// Plain-text renderings of the built-in curve profiles (`y z` in mm), and the two SIMPACK
/// benchmark files as shipped.
fn seeds() -> Vec<(String, bool)> {
    let mut out: Vec<(String, bool)> = [
        shapes::s1002(),
        shapes::aar_1in20(),
        shapes::heumann(),
        shapes::uic60(),
        shapes::worn_aar_rail(),
    ]
    .iter()
    .map(|p| {
        let text = p
            .points()
            .iter()
            .map(|(y, z)| format!("{} {}\n", y * 1e3, z * 1e3))
            .collect();
        (text, false)
    })
    .collect();
    out.push((shapes::MBENCH_S1002_PRW.to_string(), true));
    out.push((shapes::MBENCH_UIC60_PRR.to_string(), true));
    out
}

/// What one read must satisfy (module docs); `Err` with the reason otherwise.
fn check_result(
    r: &Result<Profile, ProfileError>,
    label: &str,
    n_lines: usize,
) -> Result<(), String> {
    match r {
        Ok(p) => {
            let pts = p.points();
            if pts.len() < 4 {
                return Err(format!("{} points accepted", pts.len()));
            }
            if pts.iter().any(|(y, z)| !(y.is_finite() && z.is_finite())) {
                return Err("non-finite knot accepted".into());
            }
            if pts.windows(2).any(|w| w[1].0 <= w[0].0) {
                return Err("knots not strictly increasing".into());
            }
            let (lo, hi) = p.y_range();
            for k in 0..=64 {
                let y = lo + (hi - lo) * f64::from(k) / 64.0;
                match p.eval(y.clamp(lo, hi)) {
                    Some(s) if s.z.is_finite() && s.slope.is_finite() && s.second.is_finite() => {}
                    other => return Err(format!("spline at y = {y}: {other:?}")),
                }
            }
            let _ = check_convention(p);
            let _ = p.rotated((1.0_f64 / 40.0).atan());
            Ok(())
        }
        Err(e) => {
            let m = e.to_string();
            if !m.contains(label) {
                return Err(format!("error does not name the file: {m}"));
            }
            let line = match e {
                ProfileError::NonMonotonic { line, .. }
                | ProfileError::NotFinite { line, .. }
                | ProfileError::OutOfRange { line, .. }
                | ProfileError::SelfIntersection { line, .. } => *line,
                ProfileError::Unparsable { line, .. }
                | ProfileError::Columns { line, .. }
                | ProfileError::Unsupported { line, .. } => Some(*line),
                _ => None,
            };
            if let Some(l) = line {
                if l == 0 || l > n_lines.max(1) || !m.contains(&format!("line {l}")) {
                    return Err(format!("bad line {l} of {n_lines} in: {m}"));
                }
            }
            Ok(())
        }
    }
}

/// Read `text` every way a user can (plain text as wheel and rail, with and without the
/// import switches; SIMPACK), each under `catch_unwind` and a time limit.
fn read_all_ways(text: &str) -> Result<(), String> {
    let n_lines = text.lines().count();
    let switches = [
        ImportOptions::default(),
        ImportOptions {
            mirror_y: true,
            flip_z: true,
        },
    ];
    for kind in [ProfileKind::Wheel, ProfileKind::Rail] {
        for o in switches {
            let t0 = Instant::now();
            let r = std::panic::catch_unwind(|| read_text(text, "fuzz.txt", kind, o))
                .map_err(|_| format!("read_text panicked ({kind}, {o:?})"))?;
            if t0.elapsed() > TIME_LIMIT {
                return Err(format!("read_text took {:?}", t0.elapsed()));
            }
            check_result(&r, "fuzz.txt", n_lines)?;
        }
    }
    let t0 = Instant::now();
    let r = std::panic::catch_unwind(|| read_simpack(text, "fuzz.prw"))
        .map_err(|_| "read_simpack panicked".to_string())?;
    if t0.elapsed() > TIME_LIMIT {
        return Err(format!("read_simpack took {:?}", t0.elapsed()));
    }
    check_result(&r, "fuzz.prw", n_lines)
}

/// Numbers as a profile file might hold them, and as it should not.
fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => (-80.0f64..80.0).prop_map(|x| format!("{x}")),
        2 => (-80i32..80).prop_map(|x| x.to_string()),
        1 => (-1e6f64..1e6).prop_map(|x| format!("{x:e}")),
        1 => prop::sample::select(vec![
            "nan", "NaN", "inf", "-inf", "infinity", "1e300", "-1e300", "1e-320", "0", "-0",
            "1e308", "+5", ".5", "5.", "1,5", "0x10", "", "--1", "1e", "∞",
        ])
        .prop_map(str::to_string),
    ]
}

fn separator() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![" ", "\t", ",", ";", ", ", " ; ", "  "])
}

fn line_end() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec!["\n", "\r\n", "\n", "\r\n", "\r", " # note\n", "\n\n"])
}

/// A mutation of a seed file (by line, token or byte).
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the `k`-th number token with `with`.
    Token(usize, String),
    /// Duplicate line `k`.
    Duplicate(usize),
    /// Swap lines `a` and `b` (unsorted `y`).
    Swap(usize, usize),
    /// Keep only the first `n` lines.
    Truncate(usize),
    /// Delete lines `a..a + n`.
    Delete(usize, usize),
    /// Prefix a UTF-8 byte-order mark.
    Bom,
    /// CRLF line ends.
    Crlf,
    /// Every space a comma (or a tab).
    Separators(bool),
    /// Insert `c` at byte fraction `at`.
    Insert(f64, char),
    /// Scale every number on line `k` by `f` (huge values).
    Scale(usize, f64),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0usize..2000, number()).prop_map(|(k, n)| Mutation::Token(k, n)),
        (0usize..500).prop_map(Mutation::Duplicate),
        (0usize..500, 0usize..500).prop_map(|(a, b)| Mutation::Swap(a, b)),
        (0usize..8).prop_map(Mutation::Truncate),
        (0usize..500, 0usize..400).prop_map(|(a, n)| Mutation::Delete(a, n)),
        Just(Mutation::Bom),
        Just(Mutation::Crlf),
        any::<bool>().prop_map(Mutation::Separators),
        (0.0f64..1.0, any::<char>()).prop_map(|(a, c)| Mutation::Insert(a, c)),
        (
            0usize..500,
            prop::sample::select(vec![1e100, -1e100, 1e300, 1e-300, 1e6, -1.0])
        )
            .prop_map(|(k, f)| Mutation::Scale(k, f)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let n = lines.len().max(1);
    match m {
        Mutation::Token(k, with) => {
            let mut seen = 0usize;
            let target = k % text.split_whitespace().count().max(1);
            for l in &mut lines {
                let toks: Vec<&str> = l.split_whitespace().collect();
                if seen + toks.len() > target {
                    let mut t: Vec<String> = toks.iter().map(|s| s.to_string()).collect();
                    t[target - seen] = with.clone();
                    *l = t.join(" ");
                    break;
                }
                seen += toks.len();
            }
        }
        Mutation::Duplicate(k) => {
            if !lines.is_empty() {
                let l = lines[k % n].clone();
                lines.insert(k % n, l);
            }
        }
        Mutation::Swap(a, b) => {
            if !lines.is_empty() {
                lines.swap(a % n, b % n);
            }
        }
        Mutation::Truncate(keep) => lines.truncate(*keep),
        Mutation::Delete(a, len) => {
            let a = a % n;
            let b = (a + len).min(lines.len());
            if a < b {
                lines.drain(a..b);
            }
        }
        Mutation::Bom => return format!("\u{feff}{text}"),
        Mutation::Crlf => return lines.join("\r\n"),
        Mutation::Separators(comma) => {
            return text.replace(' ', if *comma { "," } else { "\t" });
        }
        Mutation::Insert(at, c) => {
            let mut i = ((text.len() as f64) * at) as usize;
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            return format!("{}{c}{}", &text[..i], &text[i..]);
        }
        Mutation::Scale(k, f) => {
            if !lines.is_empty() {
                let l = &mut lines[k % n];
                *l = l
                    .split_whitespace()
                    .map(|t| {
                        t.parse::<f64>()
                            .map_or(t.to_string(), |x| format!("{}", x * f))
                    })
                    .collect::<Vec<_>>()
                    .join(" ");
            }
        }
    }
    lines.join("\n")
}

proptest! {
    #![proptest_config(config())]

    /// Arbitrary bytes, read as text (lossily, as a file would be after a failed decode) and
    /// from a file (where invalid UTF-8 is a typed I/O error naming the path).
    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..1500)) {
        let text = String::from_utf8_lossy(&bytes).into_owned();
        prop_assert_eq!(read_all_ways(&text), Ok(()));
        let dir = std::env::temp_dir().join(format!("railcurve-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        for ext in ["txt", "prr"] {
            let path = dir.join(format!("bytes.{ext}"));
            std::fs::write(&path, &bytes).expect("write");
            let label = path.display().to_string();
            let r = std::panic::catch_unwind(|| read_file(&path, ProfileKind::Rail, ImportOptions::default()));
            prop_assert!(r.is_ok(), "read_file panicked");
            let r = r.expect("no panic");
            if let Err(e) = &r {
                prop_assert!(e.to_string().contains(&label), "{}", e);
            }
            prop_assert_eq!(check_result(&r, &label, text.lines().count()), Ok(()));
        }
    }

    /// Lines of random numbers with mixed separators, line ends and comments.
    #[test]
    fn random_numeric_text_never_panics(
        rows in prop::collection::vec(
            (prop::collection::vec(number(), 0..4), prop::collection::vec(separator(), 3), line_end()),
            0..60,
        )
    ) {
        let mut text = String::new();
        for (nums, seps, end) in rows {
            for (i, n) in nums.iter().enumerate() {
                if i > 0 {
                    text.push_str(seps[i - 1]);
                }
                text.push_str(n);
            }
            text.push_str(end);
        }
        prop_assert_eq!(read_all_ways(&text), Ok(()));
    }

    /// Monotonic-looking numeric files with occasional bad values: the reader's happy path
    /// with one thing wrong.
    #[test]
    fn nearly_valid_files_never_panic(
        n in 0usize..40,
        step in prop::sample::select(vec![1.0, 0.5, 1e-9, 1e-300, -1.0, 0.0, 1e100]),
        bad in prop::option::of((0usize..40, number())),
        crlf in any::<bool>(),
    ) {
        let end = if crlf { "\r\n" } else { "\n" };
        let mut rows: Vec<String> = (0..n)
            .map(|k| {
                let y = -20.0 + step * k as f64;
                format!("{y}, {}", 0.05 * y * y)
            })
            .collect();
        if let Some((k, v)) = bad {
            if !rows.is_empty() {
                let k = k % rows.len();
                rows[k] = format!("{v} 0");
            }
        }
        prop_assert_eq!(read_all_ways(&rows.join(end)), Ok(()));
    }

    /// Mutations of the built-in profile files (plain-text renderings of the built-in curves
    /// and the two SIMPACK benchmark files).
    #[test]
    fn mutated_built_in_files_never_panic(
        seed in 0usize..7,
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let seeds = seeds();
        let (mut text, _simpack) = seeds[seed % seeds.len()].clone();
        for m in &mutations {
            text = apply(&text, m);
        }
        prop_assert_eq!(read_all_ways(&text), Ok(()));
    }

    /// Random profiles that read (monotonic `y`, random `z`) go on into a coarse contact table
    /// against the built-in partner, as a wheel and as a rail.
    #[test]
    fn random_valid_profiles_build_tables_or_typed_errors(
        steps in prop::collection::vec((1e-3f64..5.0, -40.0f64..40.0), 4..60),
        start in -80.0f64..0.0,
        rail in any::<bool>(),
    ) {
        let mut y = start;
        let text: String = steps
            .iter()
            .map(|&(dy, z)| {
                y += dy;
                format!("{y} {z}\n")
            })
            .collect();
        let kind = if rail { ProfileKind::Rail } else { ProfileKind::Wheel };
        if let Ok(p) = read_text(&text, "fuzz.txt", kind, ImportOptions::default()) {
            prop_assert_eq!(table_of(&p), Ok(()));
        }
    }

    /// Built-in profiles with random smooth bumps (worn or damaged shapes: up to ±3 mm over
    /// 0.5–15 mm) go on into a coarse contact table: the builder's deeper paths (several gap
    /// minima, jumps, flange patches) on shapes no test wrote by hand.
    #[test]
    fn bumped_built_in_profiles_build_tables_or_typed_errors(
        seed in 0usize..5,
        bumps in prop::collection::vec((-70.0f64..70.0, -3.0f64..3.0, 0.5f64..15.0), 1..4),
    ) {
        let base = [
            shapes::s1002(),
            shapes::aar_1in20(),
            shapes::heumann(),
            shapes::uic60(),
            shapes::worn_aar_rail(),
        ][seed].clone();
        let text: String = base
            .points()
            .iter()
            .map(|&(y, z)| {
                let (y, z) = (y * 1e3, z * 1e3);
                let dz: f64 = bumps
                    .iter()
                    .map(|&(c, a, w)| a * (-((y - c) / w).powi(2)).exp())
                    .sum();
                format!("{y} {}\n", z + dz)
            })
            .collect();
        if let Ok(p) = read_text(&text, "fuzz.txt", base.kind(), ImportOptions::default()) {
            let p = p.with_built_in_inclination(base.built_in_inclination());
            prop_assert_eq!(table_of(&p), Ok(()));
        }
    }

    /// Mutated built-in files that still read go on into a coarse contact table.
    #[test]
    fn mutated_profiles_that_read_build_tables_or_typed_errors(
        seed in 0usize..5,
        mutations in prop::collection::vec(mutation(), 1..3),
    ) {
        let seeds = seeds();
        let (mut text, _) = seeds[seed % 5].clone();
        for m in &mutations {
            text = apply(&text, m);
        }
        let kind = if seed < 3 { ProfileKind::Wheel } else { ProfileKind::Rail };
        for o in [ImportOptions::default(), ImportOptions { mirror_y: true, flip_z: false }] {
            if let Ok(p) = read_text(&text, "fuzz.txt", kind, o) {
                prop_assert_eq!(table_of(&p), Ok(()));
            }
        }
    }
}

/// The seeds themselves read back cleanly (the mutations start from valid files), and a BOM
/// or CRLF line ends do not change what a file means.
#[test]
fn seeds_read_and_bom_and_crlf_are_harmless() {
    for (text, simpack) in seeds() {
        let read = |t: &str| {
            if simpack {
                read_simpack(t, "seed")
            } else {
                read_text(t, "seed", ProfileKind::Wheel, ImportOptions::default())
            }
        };
        let plain = read(&text).expect("seed reads");
        let bom = read(&format!("\u{feff}{text}")).expect("a BOM is skipped");
        let crlf = read(&text.replace('\n', "\r\n")).expect("CRLF reads");
        assert_eq!(plain.points(), bom.points());
        assert_eq!(plain.points(), crlf.points());
    }
}
