//! The bad-input suite: every case in `tests/bad_inputs/cases.txt` runs the `railcurve` binary on
//! one bad (or borderline) input — a command-line value, a deck, a profile file, a DSL model, an
//! irregularity or track file, an output path — and checks the promise of the README's
//! "Bad input" section:
//!
//! * the process ends by itself within [`CASE_LIMIT`] (no hang), with an exit code (no abort, no
//!   signal) that is the case's expected one: 2 for bad input, 1 for a solver that did not
//!   converge, 3 for an output that could not be written, 0 where the input is borderline but
//!   valid;
//! * no panic (`panicked`, exit 101) and no Rust debug text (`Some(`, `Err(`, `Foo { .. }`) in the
//!   message;
//! * the message names the field: every `;`-separated needle of the case occurs in stderr
//!   (stdout for exit 0);
//! * no non-finite number (`NaN`, `inf`) anywhere in stdout or in any file written — and none in
//!   stderr either unless the user typed one;
//! * a failed run leaves no half-written output (no temporary files in its output folder).
//!
//! Fixture files are written by [`fixtures`] into a temporary folder (`{f}` in the case file);
//! `{t}` is the case's own temporary folder and `{reg}` a regular file in it (for "`--out` under
//! a regular file"). A trailing `>/dev/full` sends stdout to the full device.
//!
//! Set `RAILCURVE_BIN` to test another binary (for example the release build), and
//! `BAD_INPUT_FILTER` to run only the cases whose line contains that text.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Longest a case may run in a debug build before it counts as a hang.
const CASE_LIMIT: Duration = Duration::from_secs(90);

struct Case {
    line: usize,
    text: String,
    code: i32,
    needles: Vec<String>,
    args: Vec<String>,
    stdout_to_full: bool,
}

fn binary() -> PathBuf {
    std::env::var_os("RAILCURVE_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_railcurve")))
}

/// Split a case's argument text on whitespace, with `'…'` grouping words.
fn split_args(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut any = false;
    for ch in s.chars() {
        match ch {
            '\'' => {
                quoted = !quoted;
                any = true;
            }
            c if c.is_whitespace() && !quoted => {
                if any {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            c => {
                cur.push(c);
                any = true;
            }
        }
    }
    if any {
        out.push(cur);
    }
    out
}

fn parse_cases(text: &str) -> Vec<Case> {
    let mut cases = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let parts: Vec<&str> = line.splitn(3, '|').collect();
        assert_eq!(
            parts.len(),
            3,
            "cases.txt:{}: want `CODE | NEEDLES | ARGS`",
            i + 1
        );
        let code: i32 = parts[0].trim().parse().expect("exit code");
        let needles = parts[1]
            .split(';')
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect();
        let mut args = split_args(parts[2]);
        let stdout_to_full = args.last().map(|a| a == ">/dev/full").unwrap_or(false);
        if stdout_to_full {
            args.pop();
        }
        cases.push(Case {
            line: i + 1,
            text: line.to_string(),
            code,
            needles,
            args,
            stdout_to_full,
        });
    }
    cases
}

/// A DSL model of the oscillator's shape with `expr` as its applied force.
fn oscillator_with(expr: &str) -> String {
    format!(
        "model deep {{\n    param m = 2 kg;\n    param k = 800 N/m;\n    body mass {{ mass = m; dofs = [y]; }}\n    spring s between track and mass along y {{ k = k; }}\n    force f on mass.y = {expr};\n}}\n"
    )
}

/// The fixture files of the cases, by name.
fn fixtures() -> Vec<(&'static str, Vec<u8>)> {
    let t = |s: &str| s.as_bytes().to_vec();
    let binary: Vec<u8> = (0..=255u8).cycle().take(2048).collect();
    let deep_parens = oscillator_with(&format!("{}1 N{}", "(".repeat(10_000), ")".repeat(10_000)));
    let minus = oscillator_with(&format!("{}1 N", "-".repeat(10_000)));
    let flat_sum = oscillator_with(&vec!["1 N"; 10_000].join(" + "));
    let mut lets = String::from(
        "model lets {\n    param m = 2 kg;\n    param k = 800 N/m;\n    let x0 = 1 N;\n",
    );
    for i in 1..10_000 {
        lets.push_str(&format!("    let x{i} = x{} + 0 N;\n", i - 1));
    }
    lets.push_str("    body mass { mass = m; dofs = [y]; }\n    spring s between track and mass along y { k = k; }\n    force f on mass.y = x9999;\n}\n");
    let mut big_loop = String::from("model big {\n");
    big_loop.push_str("    param m = 2 kg;\n    param k = 800 N/m;\n");
    let labels: Vec<String> = (0..100_000).map(|i| format!("c{i} = {i}")).collect();
    big_loop.push_str(&format!(
        "    for i in [{}] {{\n        body b[i] {{ mass = m; dofs = [y]; }}\n        spring s[i] between track and b[i] along y {{ k = k; }}\n    }}\n}}\n",
        labels.join(", ")
    ));
    vec![
        // Decks.
        ("deck_syntax.toml", t("name = \"x\"\n[params\nk_px = 1\n")),
        ("deck_unknown.toml", t("[params]\nk_pxx = \"5e5 lbf/ft\"\n")),
        ("deck_type.toml", t("[params]\nk_px = true\n")),
        ("deck_array.toml", t("[params]\nk_px = [1, 2]\n")),
        ("deck_unit.toml", t("[params]\nk_px = \"5e5 furlong\"\n")),
        ("deck_dim.toml", t("[params]\nk_px = \"5 kg\"\n")),
        ("deck_nan.toml", t("[params]\nk_px = \"nan\"\n")),
        ("deck_inf.toml", t("[params]\nk_px = inf\n")),
        ("deck_negmass.toml", t("[params]\nm_w = -1500\n")),
        ("deck_negdamp.toml", t("[params]\nc_py = \"-3 N*s/m\"\n")),
        ("deck_table.toml", t("[nosuch]\nx = 1\n")),
        ("deck_law.toml", t("[contact]\nlaw = \"nosuch\"\n")),
        ("deck_mu.toml", t("[contact]\nmu = -1\n")),
        ("deck_mu_text.toml", t("[contact]\nmu = \"lots\"\n")),
        ("deck_ckey.toml", t("[contact]\nwhel = \"s1002\"\n")),
        ("deck_ymax.toml", t("[contact]\ntable_y_max_mm = 1e9\n")),
        ("deck_wheel_missing.toml", t("[contact]\nwheel = \"/nonexistent/w.txt\"\n")),
        ("deck_rail_as_wheel.toml", t("[contact]\nwheel = \"uic60\"\n")),
        ("deck_grid.toml", t("[contact]\nexact_grid = \"0,0\"\n")),
        ("deck_binary.toml", binary.clone()),
        ("deck_empty_value.toml", t("[params]\nk_px = \"\"\n")),
        // Profiles (plain text, mm).
        ("prof_empty.txt", t("")),
        ("prof_comments.txt", t("# only a comment\n! and another\n")),
        ("prof_one.txt", t("0 0\n")),
        ("prof_nan.txt", t("-30 0\n0 nan\n30 1\n")),
        ("prof_inf.txt", t("-30 0\n0 inf\n30 1\n")),
        ("prof_unsorted.txt", t("0 0\n-10 0.5\n10 0.5\n20 1\n")),
        ("prof_dup.txt", t("-10 0\n0 0\n0 1\n10 2\n")),
        ("prof_text.txt", t("hello world\nfoo bar\n")),
        ("prof_binary.txt", binary.clone()),
        ("prof_huge.txt", t("-1e300 0\n0 0\n1e300 1e300\n")),
        ("prof_onecol.txt", t("1\n2\n3\n")),
        ("prw_nopoints.prw", t("type = 1\npoint.begin\npoint.end\n")),
        ("prw_rotate.prw", t("type = 1\nspline.begin\nrotate = 5\nspline.end\npoint.begin\n-10 0\n0 0\n10 1\npoint.end\n")),
        // DSL model files.
        ("dsl_empty.rcm", t("")),
        ("dsl_syntax.rcm", t("model x {\n    param a = ;\n}\n")),
        ("dsl_unclosed.rcm", t("model x {\n    param m = 2 kg;\n    body b { mass = m; dofs = [y]; }\n")),
        ("dsl_ident.rcm", t("model x {\n    param m = 2 kg;\n    body b { mass = mm; dofs = [y]; }\n}\n")),
        ("dsl_unit.rcm", t("model x {\n    param m = 2 furlong;\n    body b { mass = m; dofs = [y]; }\n}\n")),
        ("dsl_dim.rcm", t("model x {\n    param m = 2 kg;\n    param k = 800 N/m;\n    body b { mass = k; dofs = [y]; }\n}\n")),
        ("dsl_dup.rcm", t("model x {\n    param m = 2 kg;\n    param m = 3 kg;\n    body b { mass = m; dofs = [y]; }\n}\n")),
        ("dsl_dof.rcm", t("model x {\n    param m = 2 kg;\n    body b { mass = m; dofs = [q]; }\n}\n")),
        ("dsl_between.rcm", t("model x {\n    param m = 2 kg;\n    param k = 1 N/m;\n    body b { mass = m; dofs = [y]; }\n    spring s between track and nobody along y { k = k; }\n}\n")),
        ("dsl_binary.rcm", binary.clone()),
        ("dsl_comment.rcm", t("model x {\n    /* never closed\n    param m = 2 kg;\n}\n")),
        ("dsl_deep_parens.rcm", t(&deep_parens)),
        ("dsl_minus.rcm", t(&minus)),
        ("dsl_flat_sum.rcm", t(&flat_sum)),
        ("dsl_lets.rcm", t(&lets)),
        ("dsl_big_loop.rcm", t(&big_loop)),
        ("dsl_nan_param.rcm", t("model x {\n    param m = 1e999 kg;\n    body b { mass = m; dofs = [y]; }\n}\n")),
        // Irregularity files (s, left, right in m).
        ("irr_empty.txt", t("")),
        ("irr_one.txt", t("0 0 0\n")),
        ("irr_cols.txt", t("0 0\n1 0\n")),
        ("irr_nan.txt", t("0 0 0\n1 nan 0\n2 0 0\n")),
        ("irr_unsorted.txt", t("0 0 0\n2 0 0\n1 0 0\n")),
        ("irr_huge.txt", t("0 0 0\n10 1e6 0\n20 0 0\n")),
        ("irr_text.txt", t("a b c\nd e f\n")),
        ("irr_binary.txt", binary.clone()),
        // Track files.
        ("track_bare.csv", t("kind,length,curve,direction,superelevation\ntangent,50,,,\n")),
        ("track_kind.csv", t("kind,length,curve,direction,superelevation\nloop,50 m,,,\n")),
        ("track_empty.csv", t("")),
        ("track_bad.toml", t("[[segment]]\nkind = \"curve\"\n")),
    ]
}

fn write_fixtures(dir: &Path) {
    for (name, bytes) in fixtures() {
        std::fs::write(dir.join(name), bytes).expect("write fixture");
    }
}

/// Whether `text` holds a non-finite number as a word: `NaN`, `nan`, `inf`, `-inf`, `Infinity`.
fn non_finite_word(text: &str) -> Option<String> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .find(|w| {
            matches!(
                *w,
                "NaN" | "nan" | "inf" | "Inf" | "INF" | "Infinity" | "infinity"
            )
        })
        .map(str::to_string)
}

/// Debug formatting leaking into a user message.
fn debug_text(text: &str) -> Option<&'static str> {
    [
        "Some(",
        "None)",
        "Err(",
        "Ok(",
        "panicked",
        "RUST_BACKTRACE",
        " { .. }",
    ]
    .into_iter()
    .find(|p| text.contains(p))
}

/// Every file under `dir`, recursively.
fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                files_under(&p, out);
            } else {
                out.push(p);
            }
        }
    }
}

fn run_case(case: &Case, fixtures: &Path, root: &Path) -> Result<(), String> {
    let tmp = root.join(format!("case{}", case.line));
    std::fs::create_dir_all(&tmp).map_err(|e| e.to_string())?;
    let reg = tmp.join("regular-file");
    std::fs::write(&reg, "not a folder").map_err(|e| e.to_string())?;
    let subst = |s: &str| {
        s.replace("{f}", &fixtures.display().to_string())
            .replace("{t}", &tmp.display().to_string())
            .replace("{reg}", &reg.display().to_string())
    };
    let args: Vec<String> = case.args.iter().map(|a| subst(a)).collect();
    let typed_non_finite = args.iter().any(|a| non_finite_word(a).is_some());
    let out_path = tmp.join("stdout");
    let stdout = if case.stdout_to_full {
        Stdio::from(
            std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .map_err(|e| e.to_string())?,
        )
    } else {
        Stdio::from(std::fs::File::create(&out_path).map_err(|e| e.to_string())?)
    };
    let err_path = tmp.join("stderr");
    let stderr = Stdio::from(std::fs::File::create(&err_path).map_err(|e| e.to_string())?);
    let start = Instant::now();
    let mut child = Command::new(binary())
        .args(&args)
        .current_dir(&tmp)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr)
        .spawn()
        .map_err(|e| format!("cannot start: {e}"))?;
    let status = loop {
        if let Some(st) = child.try_wait().map_err(|e| e.to_string())? {
            break st;
        }
        if start.elapsed() > CASE_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!(
                "hung: still running after {} s",
                CASE_LIMIT.as_secs()
            ));
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let out = std::fs::read(&out_path).unwrap_or_default();
    let out = String::from_utf8_lossy(&out).to_string();
    let err = String::from_utf8_lossy(&std::fs::read(&err_path).unwrap_or_default()).to_string();
    let shown = |what: &str| {
        format!(
            "{what}\n--- stderr:\n{err}\n--- stdout (first 600 chars):\n{}",
            &out.chars().take(600).collect::<String>()
        )
    };
    let code = match status.code() {
        Some(c) => c,
        None => return Err(shown("killed by a signal (abort or crash)")),
    };
    if code == 101 || err.contains("panicked") {
        return Err(shown("panicked"));
    }
    if code != case.code {
        return Err(shown(&format!("exit code {code}, expected {}", case.code)));
    }
    let message = if code == 0 { &out } else { &err };
    for n in &case.needles {
        if !message.contains(n.as_str()) {
            return Err(shown(&format!("the message does not contain `{n}`")));
        }
    }
    // A case must fail for its own reason, not because the command line is incomplete or
    // misspelt (clap's usage text names every flag and would satisfy any needle).
    for clap_says in [
        "required arguments were not provided",
        "unexpected argument",
    ] {
        if err.contains(clap_says) && !case.needles.iter().any(|n| clap_says.contains(n.as_str())) {
            return Err(shown(&format!("refused by the argument parser (`{clap_says}`), not by the check the case is about")));
        }
    }
    if code == 2 && !err.trim_start().starts_with("error") {
        return Err(shown("exit 2 without an `error:` message"));
    }
    if let Some(p) = debug_text(&err) {
        return Err(shown(&format!("debug text `{p}` in the message")));
    }
    if let Some(w) = non_finite_word(&out) {
        return Err(shown(&format!("non-finite `{w}` in stdout")));
    }
    // A refusal may quote the bad value it refuses (`line 2: non-finite coordinate (0, NaN)`);
    // anything else printing a non-finite number prints it as a result.
    if !typed_non_finite && code != 2 {
        if let Some(w) = non_finite_word(&err) {
            return Err(shown(&format!("non-finite `{w}` in stderr")));
        }
    }
    let mut written = Vec::new();
    files_under(&tmp, &mut written);
    for f in written {
        let name = f
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        if name == "stdout" || name == "stderr" || name == "regular-file" {
            continue;
        }
        if code != 0 && (name.contains(".tmp") || name.starts_with('.')) {
            return Err(shown(&format!(
                "half-written file {} left behind",
                f.display()
            )));
        }
        if let Ok(text) = std::fs::read_to_string(&f) {
            if let Some(w) = non_finite_word(&text) {
                return Err(shown(&format!(
                    "non-finite `{w}` in output file {}",
                    f.display()
                )));
            }
        }
    }
    Ok(())
}

#[test]
fn bad_inputs_are_refused_clearly() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/bad_inputs/cases.txt"
    ))
    .expect("tests/bad_inputs/cases.txt");
    let mut cases = parse_cases(&text);
    assert!(
        cases.len() >= 150,
        "the suite has {} cases; the issue asks for at least 150",
        cases.len()
    );
    if let Ok(f) = std::env::var("BAD_INPUT_FILTER") {
        cases.retain(|c| c.text.contains(&f));
    }
    let root = std::env::temp_dir().join(format!("railcurve-bad-inputs-{}", std::process::id()));
    let fixtures = root.join("fixtures");
    std::fs::create_dir_all(&fixtures).unwrap();
    write_fixtures(&fixtures);
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    let slowest = Mutex::new((Duration::ZERO, 0usize));
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(case) = cases.get(i) else { break };
                let t0 = Instant::now();
                let r = run_case(case, &fixtures, &root);
                let dt = t0.elapsed();
                {
                    let mut sl = slowest.lock().unwrap();
                    if dt > sl.0 {
                        *sl = (dt, case.line);
                    }
                }
                if let Err(why) = r {
                    failures.lock().unwrap().push(format!(
                        "cases.txt:{}: {}\n  {}\n",
                        case.line, case.text, why
                    ));
                }
            });
        }
    });
    let _ = std::fs::remove_dir_all(&root);
    let failures = failures.into_inner().unwrap();
    let (dt, line) = *slowest.lock().unwrap();
    eprintln!(
        "{} cases, slowest cases.txt:{line} in {:.1} s",
        cases.len(),
        dt.as_secs_f64()
    );
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}
