//! Bad input reaches the user as a clear message naming the field and the fix, with exit code 2
//! and no panic; good input gives the documented JSON.

mod cli_support;
use cli_support::{fails_with, run, scratch};

fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("railcurve-{}-{name}", std::process::id()));
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn parameter_errors_name_the_key() {
    fails_with(
        &["params", "conventional", "--set", "kpx=1"],
        &["kpx", "did you mean `k_px`"],
    );
    fails_with(
        &["params", "conventional", "--set", "m_w=-3"],
        &[
            "--set: parameter `m_w` = -3",
            "outside its physical bounds (0 kg, 1e5 kg]",
            "> 0 kg",
        ],
    );
    fails_with(
        &["params", "conventional", "--set", "m_w=NaN"],
        &["m_w", "finite"],
    );
    fails_with(
        &["params", "conventional", "--set", "k_px=3 kg"],
        &["k_px", "dimension"],
    );
    fails_with(
        &["params", "conventional", "--set", "c_py=-1 N*s/m"],
        &["parameter `c_py` = -1 N*s/m", ">= 0 N*s/m"],
    );
    fails_with(
        &["params", "conventional", "--deck", "nosuch"],
        &["unknown deck `nosuch`", "transit-baseline"],
    );
    fails_with(&["params", "nosuch"], &["unknown model `nosuch`"]);
}

/// Values outside the physical bounds a built-in model declares (`param a = 3.5 ft in (0 m,
/// 10 m)`) are refused before any solver runs, from `--set` and from a deck alike, with the
/// parameter, the value as given and in SI, the bound and the fix. A zero or negative half
/// wheelbase was once accepted, and a 10¹² kg carbody reached the steady-state solver.
#[test]
fn values_outside_declared_bounds_are_refused() {
    let steady = |set: &str| {
        vec![
            "steady".to_string(),
            "conventional".into(),
            "--curve-deg".into(),
            "2".into(),
            "--speed-fps".into(),
            "60".into(),
            "--set".into(),
            set.into(),
        ]
    };
    for (set, needles) in [
        (
            "a=0",
            vec!["parameter `a` = 0 (0 m in SI)", "(0 m, 10 m)", "> 0 m"],
        ),
        ("a=-1", vec!["parameter `a` = -1 (-1 m in SI)", "> 0 m"]),
        ("a=40 ft", vec!["parameter `a` = 40 ft (12.19", "< 10 m"]),
        (
            "m_c=1e12",
            vec![
                "parameter `m_c` = 1e12 (1000000000000 kg in SI)",
                "<= 2e5 kg",
            ],
        ),
    ] {
        let args = steady(set);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let mut needles = needles;
        needles.push("give a value inside the bounds");
        needles.push("railcurve params conventional");
        fails_with(&args, &needles);
    }
    // Inside the bounds, the same command runs.
    let o = run(&[
        "steady",
        "conventional",
        "--curve-deg",
        "2",
        "--speed-fps",
        "60",
        "--set",
        "a=1.2 m",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // A deck layer is checked the same way and named.
    let deck = temp_file(
        "bounds.toml",
        "name = \"too-long\"\n[params]\na = \"11 m\"\n",
    );
    fails_with(
        &["params", "conventional", "--params", deck.to_str().unwrap()],
        &["deck `too-long`: parameter `a` = 11 m", "< 10 m"],
    );
}

/// `railcurve params` lists each parameter's declared bounds, and `--json` gives them with SI
/// values and the ends as written.
#[test]
fn params_show_the_bounds() {
    let o = run(&["params", "conventional"]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8_lossy(&o.stdout);
    let row = text
        .lines()
        .find(|l| l.starts_with("a "))
        .expect("a row for `a`");
    assert!(row.contains("(0 m, 10 m)"), "{row}");
    let o = run(&["params", "conventional", "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m_c = j["params"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "m_c")
        .unwrap();
    assert_eq!(m_c["bounds"]["upper"]["value"], 2e5);
    assert_eq!(m_c["bounds"]["upper"]["inclusive"], true);
    assert_eq!(m_c["bounds"]["lower"]["text"], "0 kg");
    assert_eq!(m_c["bounds"]["lower"]["inclusive"], false);
}

#[test]
fn deck_file_errors_name_file_and_key() {
    let p = temp_file(
        "bad.toml",
        "name = \"x\"\n[params]\nk_pxx = \"5e5 lbf/ft\"\n",
    );
    fails_with(
        &["params", "conventional", "--params", p.to_str().unwrap()],
        &["k_pxx", "did you mean `k_px`"],
    );
    let p2 = temp_file("bad2.toml", "name = \"x\"\n[params\nk_px = 1\n");
    fails_with(
        &["params", "conventional", "--params", p2.to_str().unwrap()],
        &["bad2.toml"],
    );
    let p3 = temp_file("bad3.toml", "name = \"x\"\n[contact]\nwhel = \"s1002\"\n");
    fails_with(
        &["params", "conventional", "--params", p3.to_str().unwrap()],
        &["contact.whel", "did you mean `wheel`"],
    );
    for p in [p, p2, p3] {
        let _ = std::fs::remove_file(p);
    }
}

#[test]
fn model_file_errors_have_file_line_column() {
    let p = temp_file(
        "bad.rcm",
        "model x {\n    body b { mass = 1 kilo; dofs = [y]; }\n}\n",
    );
    fails_with(
        &["check", "--model-file", p.to_str().unwrap()],
        &["bad.rcm:2:", "unknown unit `kilo`"],
    );
    let _ = std::fs::remove_file(p);
}

#[test]
fn case_errors_name_the_flag() {
    fails_with(&["steady", "conventional", "--curve-deg", "10"], &["speed"]);
    fails_with(&["steady", "conventional", "--speed-mps", "10"], &["curve"]);
    fails_with(
        &[
            "steady",
            "conventional",
            "--curve-deg",
            "10",
            "--speed-mps",
            "-3",
        ],
        &["speed-mps"],
    );
    fails_with(
        &[
            "steady",
            "conventional",
            "--curve-deg",
            "10",
            "--speed-mps",
            "10",
            "--speed-fps",
            "30",
        ],
        &["only one speed"],
    );
    fails_with(
        &[
            "steady",
            "conventional",
            "--curve-deg",
            "10",
            "--speed-mps",
            "10",
            "--wheel",
            "nosuch",
        ],
        &["wheel"],
    );
    fails_with(
        &[
            "steady",
            "conventional",
            "--curve-deg",
            "10",
            "--speed-mps",
            "10",
            "--law",
            "magic",
        ],
        &["law", "magic"],
    );
    fails_with(
        &[
            "sweep",
            "conventional",
            "--vary",
            "k_px=1:2",
            "--out",
            "/tmp/never",
        ],
        &["--vary", "START:STOP:N"],
    );
    let case = [
        "steady",
        "conventional",
        "--curve-deg",
        "10",
        "--speed-mps",
        "10",
    ];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        case.iter().chain(extra).copied().collect()
    };
    fails_with(
        &with(&["--table-y-max-mm", "-5"]),
        &["table_y_max_mm", "positive"],
    );
    fails_with(
        &with(&["--table-y-max-mm", "500"]),
        &["table_y_max_mm", "100 mm"],
    );
    fails_with(&with(&["--mu", "-1"]), &["`mu`", "non-negative"]);
    fails_with(
        &with(&["--deck", "transit-basline"]),
        &["unknown deck", "did you mean `transit-baseline`"],
    );
    fails_with(
        &[
            "steady",
            "conventional",
            "--curve-deg",
            "10",
            "--speed-fps",
            "30",
            "--speed-mph",
            "20",
        ],
        &["--speed-fps and --speed-mph"],
    );
}

/// A negative number is a value, not a flag, for every option of every command: it reaches the
/// option's validation, which names the option, instead of clap's "unexpected argument '-3'".
#[test]
fn negative_values_reach_the_validation_of_every_command() {
    fails_with(
        &["critical-speed", "conventional", "--v-max-mps", "-3"],
        &["--v-max-mps", "positive"],
    );
    fails_with(
        &["eigen", "conventional", "--speed-mps", "-5"],
        &["--speed-mps", "positive"],
    );
    fails_with(
        &["root-locus", "conventional", "--points", "-3"],
        &["--points", "'-3'"],
    );
    fails_with(
        &["simulate", "conventional", "--curve-deg", "-2"],
        &["curve", "-2"],
    );
}

/// `steady --json` gives the fields the issue lists; the seed's 10° / 6 in case balanced.
#[test]
fn steady_json_has_the_documented_fields() {
    let o = run(&[
        "steady",
        "conventional",
        "--curve-deg",
        "10",
        "--superelevation-in",
        "6",
        "--cant-deficiency-in",
        "0",
        "--json",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "converged",
        "iterations",
        "residual_norm",
        "speed_mps",
        "radius_m",
        "cant_deficiency_rad",
        "wheelsets",
        "flanging_wheel_work_n",
        "total_work_n",
        "power_w",
    ] {
        assert!(j.get(k).is_some(), "missing {k}");
    }
    assert_eq!(j["converged"], true);
    assert!(j["residual_norm"].as_f64().unwrap() <= 1e-9);
    assert!((j["radius_m"].as_f64().unwrap() - 174.86).abs() < 0.01);
    assert!(j["cant_deficiency_rad"].as_f64().unwrap().abs() < 1e-12);
    let w = &j["wheelsets"][0];
    for k in [
        "name",
        "lateral_m",
        "angle_of_attack_rad",
        "l_over_v_max",
        "contacts",
    ] {
        assert!(w.get(k).is_some(), "missing wheelset.{k}");
    }
    let c = &w["contacts"][0];
    for k in [
        "wheel",
        "patch",
        "normal_n",
        "lateral_n",
        "longitudinal_n",
        "spin_moment_nm",
        "creepage_long",
        "creepage_lat",
        "spin_per_m",
        "work_n",
    ] {
        assert!(c.get(k).is_some(), "missing contact.{k}");
    }
}

/// Both built-in decks load and apply to every model they serve.
#[test]
fn both_decks_load() {
    for deck in ["transit-baseline", "manchester-vehicle-1"] {
        for model in ["conventional", "vehicle-conventional", "wheelset"] {
            let o = run(&["params", model, "--deck", deck]);
            assert_eq!(
                o.status.code(),
                Some(0),
                "{deck}/{model}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            assert!(String::from_utf8_lossy(&o.stdout).contains("provenance"));
        }
    }
}

/// Every row of a CSV parses (RFC 4180) into as many fields as its header.
fn assert_rectangular(path: &std::path::Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let n = fields(lines.next().unwrap()).len();
    for l in lines {
        assert_eq!(fields(l).len(), n, "{}: {l}", path.display());
    }
}

/// Minimal RFC 4180 field splitter (quoted fields may hold commas and doubled quotes).
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// The full vehicle's history has one field per header name although its wheelset names hold
/// commas (`ws[front, lead]`): once the header had 20 fields and the rows 12. The summary is in
/// plain words, never Rust debug output (`IntegrationStatistics { steps: … }`).
#[test]
fn simulate_output_is_plain_and_its_csv_rectangular() {
    let out = scratch("cli", "sim");
    let o = run(&[
        "simulate",
        "vehicle-conventional",
        "--tangent-m",
        "1",
        "--spiral-ft",
        "10",
        "--curve-m",
        "2",
        "--every-m",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        !stdout.contains('{') && !stdout.contains("Statistics"),
        "{stdout}"
    );
    assert!(
        stdout.contains("completed") && stdout.contains("steps ("),
        "{stdout}"
    );
    let csv = out.join("history.csv");
    assert!(std::fs::read_to_string(&csv)
        .unwrap()
        .starts_with("t_s,s_m,\"ws[front, lead].y_m\""));
    assert_rectangular(&csv);
    let _ = std::fs::remove_dir_all(&out);
}

/// A study with cases that do not converge writes its report and exits with 1, saying how many
/// (the parametric study has one case without equilibrium); once it exited with 0.
#[test]
fn study_with_failed_cases_exits_with_one() {
    let out = scratch("cli", "study");
    let o = run(&["study", "chapter3", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("1 cases did not converge"), "{err}");
    assert!(out.join("summary.md").is_file() && out.join("index.html").is_file());
    for f in std::fs::read_dir(&out).unwrap() {
        let p = f.unwrap().path();
        if p.extension().is_some_and(|e| e == "csv") {
            assert_rectangular(&p);
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// `params` lists the contact keys with unit and meaning, states both creep-coefficient index
/// conventions, aligns its columns on long names, and `--json` gives every parameter and
/// contact setting with value, unit, meaning and source.
#[test]
fn params_lists_contact_keys_and_json() {
    let o = run(&["params", "forced-steered-i", "--mu", "0.3"]);
    assert_eq!(o.status.code(), Some(0));
    let text = String::from_utf8_lossy(&o.stdout);
    for needle in [
        "table_y_max_mm",
        "f12_nm",
        "N*m^2",
        "Kalker's C11 is longitudinal",
        "deck `transit-forced-steered-i`",
    ] {
        assert!(text.contains(needle), "missing {needle}: {text}");
    }
    // Alignment: every parameter row ends its (right-aligned) value where the header's
    // `value (SI)` ends, however long the names (once a 13-character name shifted its row).
    let header = text.lines().find(|l| l.starts_with("parameter")).unwrap();
    let end = header.find("value (SI)").unwrap() + "value (SI)".len();
    let rows: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("parameter"))
        .skip(1)
        .take_while(|l| !l.is_empty())
        .collect();
    assert!(rows.len() > 30);
    for r in &rows {
        let b = r.as_bytes();
        assert!(
            b[end - 1].is_ascii_digit() && b[end] == b' ',
            "misaligned: {r}"
        );
    }
    let o = run(&["params", "forced-steered-i", "--mu", "0.3", "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let params = j["params"].as_array().unwrap();
    let k_fs = params.iter().find(|p| p["name"] == "k_fs").unwrap();
    assert_eq!(k_fs["unit"], "N*m");
    assert!(k_fs["value"].as_f64().unwrap() > 0.0);
    assert_eq!(k_fs["origin"]["deck"], "transit-forced-steered-i");
    let mu = j["contact"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["key"] == "mu")
        .unwrap();
    assert_eq!(
        (mu["value"].as_str(), mu["source"].as_str()),
        (Some("0.3"), Some("override"))
    );
}

/// A radial truck on the transit-baseline deck has its steering elements at zero: the command
/// says so (it once gave the conventional truck's answer silently).
#[test]
fn idle_steering_is_reported() {
    let o = run(&["params", "forced-steered-i", "--deck", "transit-baseline"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("behaves as a conventional truck") && err.contains("transit-forced-steered-i"),
        "{err}"
    );
}

/// The full vehicle's root locus names its modes by DOFs such as `ws[front, lead].y`: every row
/// of `locus.csv` still has as many fields as the header (once 10 under a 9-field header).
#[test]
fn locus_csv_of_a_vehicle_is_rectangular() {
    let out = scratch("cli", "locus");
    let o = run(&[
        "root-locus",
        "vehicle-conventional",
        "--v-min-mps",
        "10",
        "--v-max-mps",
        "30",
        "--points",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = out.join("locus.csv");
    assert!(std::fs::read_to_string(&csv).unwrap().contains("\"ws["));
    assert_rectangular(&csv);
    let _ = std::fs::remove_dir_all(&out);
}

/// A curve entry above any rail vehicle's speed is refused naming the flag (exit 2); one that
/// stops on the way (600 ft/s on the 10° curve: the inner wheel lifts) reports its status in
/// words and no peak numbers (exit 1).
#[test]
fn simulate_refuses_absurd_speeds_and_prints_no_numbers_for_a_failed_run() {
    fails_with(
        &["simulate", "conventional", "--speed-fps", "100000"],
        &["--speed-fps 100000", "above 200 m/s"],
    );
    let out = std::env::temp_dir().join(format!("railcurve-{}-fast", std::process::id()));
    let o = run(&[
        "simulate",
        "conventional",
        "--speed-fps",
        "600",
        "--curve-m",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{text}");
    assert!(
        text.contains("no results: the run did not reach the end"),
        "{text}"
    );
    // No result numbers: no peak, and a force only inside the stop's explanation (which wheel
    // unloaded, by how much).
    assert!(!text.contains("peak"), "{text}");
    assert!(
        text.lines()
            .all(|l| !l.contains("kN") || l.contains("unloaded")),
        "{text}"
    );
    assert!(
        !text.contains("Stopped {") && !text.contains("InputFailed"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(out);
}

/// One flag must not buy unbounded work: a ten-million-point critical-speed scan, a route of a
/// million kilometres and a billion output samples are refused with their limits (exit 2, at
/// once) instead of running for minutes or exhausting memory.
#[test]
fn unbounded_work_from_one_flag_is_refused() {
    fails_with(
        &[
            "critical-speed",
            "conventional",
            "--scan-points",
            "10000000",
            "--uniform-scan",
        ],
        &["--scan-points 10000000", "2 to 10000"],
    );
    fails_with(
        &[
            "simulate",
            "conventional",
            "--curve-m",
            "1e9",
            "--every-m",
            "1e5",
        ],
        &["--curve-m 1e9", "100 km"],
    );
    fails_with(
        &["simulate", "conventional", "--every-m", "1e-9"],
        &["--every-m", "1e6 samples"],
    );
    fails_with(
        &[
            "roughness",
            "conventional",
            "--curve-m",
            "1e9",
            "--every-m",
            "1e5",
        ],
        &["--curve-m", "100 km"],
    );
}

/// Pathologically deep or long DSL expressions never crash the tool (they aborted with a stack
/// overflow, exit 134): 10,000 nested parentheses and a chain of 10,000 `let`s are refused with
/// the limit named (`MAX_NESTING` = 256 brackets, `MAX_LET_CHAIN` = 1000), exit 2; 10,000 unary
/// minus signs and a flat sum of 10,000 terms compile (exit 0).
#[test]
fn deep_and_long_expressions_are_refused_or_compiled_never_crash() {
    let n = 10_000;
    let head = "model deep { ";
    let tail =
        " body b { mass = 1 kg; dofs = [y]; } spring s between track and b along y { k = k; } }";
    let cases = [
        (
            "paren",
            format!(
                "{head}param k = {}1{} N/m \"k\";{tail}",
                "(".repeat(n),
                ")".repeat(n)
            ),
            Some("brackets nested more than 256 levels"),
        ),
        (
            "lets",
            format!(
                "{head}param k0 = 1 N/m \"k0\"; let l0 = k0; {} let k = l{};{tail}",
                (1..n)
                    .map(|i| format!("let l{i} = l{} + k0;", i - 1))
                    .collect::<Vec<_>>()
                    .join(" "),
                n - 1
            ),
            Some("chain of more than 1000 `let`s"),
        ),
        (
            "neg",
            format!(
                "{head}param k0 = 1 N/m \"k0\"; let k = {}k0;{tail}",
                "-".repeat(n)
            ),
            None,
        ),
        (
            "sum",
            format!(
                "{head}param k0 = 1 N/m \"k0\"; let k = {};{tail}",
                vec!["k0"; n].join(" + ")
            ),
            None,
        ),
    ];
    for (name, text, refused) in cases {
        let f = temp_file(&format!("deep-{name}.rcm"), &text);
        let o = run(&["check", "--model-file", &f.display().to_string()]);
        let err = String::from_utf8_lossy(&o.stderr);
        match refused {
            Some(needle) => {
                assert_eq!(o.status.code(), Some(2), "{name}: {err}");
                assert!(err.contains(needle), "{name}: {err}");
            }
            None => assert_eq!(o.status.code(), Some(0), "{name}: {err}"),
        }
        assert!(
            !err.contains("overflow") && !err.contains("panicked"),
            "{name}: {err}"
        );
        let _ = std::fs::remove_file(&f);
    }
}

/// An output folder that cannot be created (under a regular file) is a write failure: exit 3,
/// the message names the path, and nothing is left behind — for every command with `--out`
/// (issue 16: the older commands exited 2 for it).
#[test]
fn unwritable_out_exits_3_naming_the_path() {
    let file = temp_file("not-a-dir", "x");
    let out = file.join("report");
    let out = out.to_str().unwrap();
    for args in [
        vec!["sweep", "wheelset", "--vary", "k_y=1e6:2e6:2", "--out", out],
        vec![
            "root-locus",
            "conventional",
            "--v-max-mps",
            "20",
            "--out",
            out,
        ],
        vec![
            "simulate",
            "wheelset",
            "--track",
            "tangent:5m",
            "--speed-fps",
            "30",
            "--out",
            out,
        ],
        vec![
            "geometry",
            "--wheel",
            "cone:0.05",
            "--rail",
            "knife-edge",
            "--out",
            out,
        ],
    ] {
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{args:?}: {err}");
        assert!(err.contains(out), "{args:?}: the path is not named: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(std::fs::read(&file).unwrap() == b"x");
    std::fs::remove_file(&file).unwrap();
}

/// Physically absurd cases are refused naming the flag and the bound (exit 2): speeds of 1e5
/// and 1e308 ft/s, a 1e-9 m radius, 50 in of cant deficiency, 30 in of superelevation.
#[test]
fn absurd_cases_are_refused_with_their_bound() {
    for (args, needles) in [
        (
            vec!["--curve-deg", "1", "--speed-fps", "1e5"],
            vec!["--speed-fps", "above 200 m/s"],
        ),
        (
            vec!["--curve-deg", "0", "--speed-fps", "1e308"],
            vec!["--speed-fps", "above 200 m/s"],
        ),
        (
            vec!["--radius-m", "1e-9", "--speed-fps", "10"],
            vec!["--radius-m", "below 10 m"],
        ),
        (
            vec!["--curve-deg", "10", "--cant-deficiency-in", "50"],
            vec!["--cant-deficiency-in", "beyond 0.35 rad"],
        ),
        (
            vec!["--curve-deg", "10", "--speed-fps", "150"],
            vec!["--speed-fps", "cant deficiency", "lower the speed"],
        ),
        (
            vec![
                "--curve-deg",
                "1",
                "--superelevation-in",
                "30",
                "--speed-fps",
                "10",
            ],
            vec!["--superelevation-in", "above 0.2 rad"],
        ),
    ] {
        let mut a = vec!["steady", "conventional"];
        a.extend(args);
        fails_with(&a, &needles);
    }
}

/// A valid case whose wheel would lift is reported in words (which wheel, its load, what to
/// change), with exit 1 and no numbers — not as an input range of the contact block.
#[test]
fn an_unloaded_wheel_is_said_in_words() {
    // 12 in of cant deficiency is within bounds; a carbody centre of mass 3.5 m high unloads
    // the inner wheels.
    let o = run(&[
        "steady",
        "conventional",
        "--curve-deg",
        "10",
        "--cant-deficiency-in",
        "12",
        "--set",
        "h_c=3.5",
    ]);
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(o.status.code(), Some(1), "{text}");
    assert!(text.contains("right wheel is unloaded"), "{text}");
    assert!(text.contains("lower the speed"), "{text}");
    assert!(
        !text.contains("load_right") && !text.contains("panicked"),
        "{text}"
    );
}
