//! `railcurve simulate` end to end: a general route from a spec string or file, the JSON
//! summary with its documented keys, and bad run settings refused with the flag named (exit 2).

mod cli_support;
use cli_support::{fails_with, run};

fn out_dir(name: &str) -> String {
    std::env::temp_dir()
        .join(format!("railcurve-cli-sim-{}-{name}", std::process::id()))
        .display()
        .to_string()
}

/// A route with an exit spiral and a left-hand reverse curve, from a TOML file, at 30 ft/s on
/// the wheelset-free conventional truck: `--json` prints every documented key, with SI values,
/// the events located inside the route, and the history CSV and events CSV written.
#[test]
fn json_summary_of_a_reverse_curve_route_from_a_file() {
    let dir = out_dir("reverse");
    let file = std::env::temp_dir().join(format!("railcurve-{}-route.toml", std::process::id()));
    std::fs::write(
        &file,
        "superelevation = \"2 in\"\n\
         [[segment]]\nkind = \"tangent\"\nlength = \"5 m\"\n\
         [[segment]]\nkind = \"spiral\"\nlength = \"10 m\"\n\
         [[segment]]\nkind = \"curve\"\nlength = \"10 m\"\ncurve = \"4deg\"\n\
         [[segment]]\nkind = \"spiral\"\nlength = \"20 m\"\n\
         [[segment]]\nkind = \"curve\"\nlength = \"10 m\"\ncurve = \"4deg\"\ndirection = \"left\"\n",
    )
    .unwrap();
    let o = run(&[
        "simulate",
        "conventional",
        "--track-file",
        &file.display().to_string(),
        "--speed-fps",
        "30",
        "--json",
        "--out",
        &dir,
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "peak_flange_force_n",
        "peak_l_over_v",
        "max_flanging_work_n",
        "final_state_matches_steady",
        "events",
        "stats",
        "route",
        "history",
    ] {
        assert!(v.get(key).is_some(), "no `{key}` in {stdout}");
    }
    for key in [
        "steps",
        "rejected_steps",
        "rhs_evals",
        "jacobian_evals",
        "lu_factorisations",
        "wall_time_s",
        "real_time_factor",
    ] {
        assert!(v["stats"][key].is_number(), "no stats.{key} in {stdout}");
    }
    assert_eq!(v["completed"], true);
    assert!(
        v["route"].as_str().unwrap().contains("left curve"),
        "{}",
        v["route"]
    );
    for e in v["events"].as_array().unwrap() {
        let s = e["s_m"].as_f64().unwrap();
        assert!((0.0..=55.0).contains(&s), "{e}");
    }
    let history = std::fs::read_to_string(format!("{dir}/history.csv")).unwrap();
    assert!(history
        .lines()
        .next()
        .unwrap()
        .contains("ws[lead].left.regime"));
    assert!(std::path::Path::new(&format!("{dir}/events.csv")).exists());
    assert!(!stdout.contains("NaN"));
    // The summary (also the page's table) carries the JSON's peak work, to its 4 decimals.
    let md = std::fs::read_to_string(format!("{dir}/summary.md")).unwrap();
    let work = v["max_flanging_work_n"].as_f64().unwrap();
    assert!(
        md.contains(&format!("| work at the flanging wheel | N | {work:.4} |")),
        "{md}"
    );
    let page = std::fs::read_to_string(format!("{dir}/index.html")).unwrap();
    assert!(page.contains("<table") && page.contains(&format!("{work:.4}")));
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&file);
}

/// Human output is in words: the status, the peaks and the event list, no Rust debug syntax.
#[test]
fn words_not_debug_structs() {
    let dir = out_dir("words");
    let o = run(&[
        "simulate",
        "conventional",
        "--track",
        "tangent:5m,spiral:10m,curve:10deg:5m",
        "--speed-fps",
        "45",
        "--out",
        &dir,
    ]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for n in [
        "completed (rodas3)",
        "peak flange force",
        "events:",
        "flange contact begins",
    ] {
        assert!(s.contains(n), "`{n}` in {s}");
    }
    for bad in ["{", "Some(", "None", "Completed"] {
        assert!(!s.contains(bad), "`{bad}` in {s}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad run settings: each refused, naming the flag or spec item and the fix.
#[test]
fn bad_run_settings_name_the_flag() {
    let d = out_dir("bad");
    let d = d.as_str();
    for (args, needles) in [
        (vec!["--track", "tangent:50"], vec!["--track", "no unit"]),
        (
            vec!["--track", "curve:10deg:5m:up"],
            vec!["unknown curve option `up`"],
        ),
        (
            vec!["--track", "tangent:5m", "--curve-deg", "3"],
            vec!["cannot be used with"],
        ),
        (vec!["--track", "tangent:5m"], vec!["give the speed"]),
        (vec!["--rtol", "-1"], vec!["--rtol -1", "positive"]),
        (
            vec!["--integrator", "euler"],
            vec!["unknown integrator `euler`", "rodas3"],
        ),
        (vec!["--initial", "moving"], vec!["unknown initial state"]),
        (
            vec!["--perturb", "ws[lead].q=1mm"],
            vec!["no DOF `ws[lead].q`", "ws[lead].y"],
        ),
        (vec!["--perturb", "ws[lead].y"], vec!["DOF=VALUE"]),
        (
            vec!["--distance-m", "1e4"],
            vec!["--distance-m", "longer than the route"],
        ),
        (
            vec!["--duration-s", "100"],
            vec!["--duration-s", "past the end"],
        ),
        (
            vec!["--integrator", "rk4", "--dt", "1e-9"],
            vec!["--dt", "2e7"],
        ),
        (
            vec!["--event-resolution-m", "0"],
            vec!["--event-resolution-m", "positive"],
        ),
        (
            vec!["--unload-fraction", "1.5"],
            vec!["--unload-fraction", "below 1"],
        ),
    ] {
        let mut a = vec!["simulate", "conventional", "--out", d];
        a.extend(args);
        fails_with(&a, &needles);
    }
    assert!(
        !std::path::Path::new(d).exists(),
        "nothing written on bad input"
    );
}

/// `--rails flexible` runs the model's flexible-rail variant (the seed's §2.3.1 rail masses on
/// springs and dampers under every wheelset): the same entry completes with the flange force
/// peak below the rigid-rail one (a rail in series with the contact can only soften it);
/// `--rails` names its choices, and a model without wheelsets has no such variant.
#[test]
fn flexible_rails_flag_selects_the_variant() {
    let dir = out_dir("rails");
    let run = |rails: &str| {
        let o = run(&[
            "simulate",
            "conventional",
            "--rails",
            rails,
            "--track",
            "tangent:5m,spiral:20m,curve:10deg:10m",
            "--speed-fps",
            "45",
            "--json",
            "--out",
            &dir,
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let (rigid, flexible) = (run("rigid"), run("flexible"));
    assert_eq!(flexible["model"], "conventional_flexible_rails");
    let (fr, ff) = (
        rigid["peak_flange_force_n"].as_f64().unwrap(),
        flexible["peak_flange_force_n"].as_f64().unwrap(),
    );
    assert!(ff < fr && ff > 0.8 * fr, "flexible {ff} vs rigid {fr}");
    fails_with(
        &["simulate", "conventional", "--rails", "soft", "--out", &dir],
        &["--rails soft", "`rigid` or `flexible`"],
    );
    fails_with(
        &[
            "simulate",
            "oscillator",
            "--rails",
            "flexible",
            "--track",
            "tangent:5m",
            "--speed-fps",
            "10",
            "--out",
            &dir,
        ],
        &["no flexible-rail variant"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}
