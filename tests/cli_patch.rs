//! End-to-end tests of `railcurve patch`: the built binary is run, its JSON checked against
//! Hertz on a near-Hertzian pair and its report folder against its contents; bad input must give
//! exit code 2 with a message naming the offending flag.

mod cli_support;
use cli_support::run;

use serde_json::Value;

/// A cone (λ = 0.05) on knife edges at y = 0 on a 21 × 21 grid: each wheel's single tread patch
/// carries the vertical load (60 kN) to 1e-9, with the exact peak pressure within 1.5 % of the
/// Hertz value reported beside it (Johnson 1985, §4.2; measured 0.04 % on 31 × 31); with
/// `--out` the folder holds the maps, the CSV, the summary and the index.
#[test]
fn cone_on_knife_edge_patch_is_hertzian() {
    let dir = std::env::temp_dir().join(format!("railcurve-cli-patch-{}", std::process::id()));
    let out = run(&[
        "patch",
        "--wheel",
        "cone:0.05",
        "--rail",
        "knife-edge",
        "--y-mm",
        "0",
        "--grid",
        "21,21",
        "--xi",
        "1e-4",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    for w in v["wheels"].as_array().unwrap() {
        let p = &w["patches"][0];
        let vertical = p["vertical_force_n"].as_f64().unwrap();
        assert!((vertical - 60e3).abs() < 1e-9 * 60e3, "{vertical}");
        let (p0, h0) = (
            p["max_pressure_pa"].as_f64().unwrap(),
            p["hertz"]["max_pressure_pa"].as_f64().unwrap(),
        );
        assert!((p0 / h0 - 1.0).abs() < 0.015, "{p0} vs {h0}");
        assert!(p["tangential"]["fx_n"].as_f64().unwrap() < 0.0);
    }
    for f in [
        "pressure-left-tread.svg",
        "pressure-right-tread.svg",
        "traction-left-tread.svg",
        "elements.csv",
        "summary.md",
        "index.html",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bad input is exit 2 and the message names the flag.
#[test]
fn bad_patch_input_names_the_flag() {
    let base = ["patch", "--wheel", "s1002", "--rail", "uic60"];
    for (extra, flag) in [
        (&["--y-mm", "30"][..], "--y-mm"),
        (&["--y-mm", "0", "--grid", "80,80"][..], "--grid"),
        (&["--y-mm", "0", "--grid", "7"][..], "--grid"),
        (&["--y-mm", "0", "--load-kn", "-1"][..], "--load-kn"),
        (&["--y-mm", "0", "--wheels", "middle"][..], "--wheels"),
        (&["--y-mm", "0", "--xi", "1e-3", "--mu", "-0.1"][..], "--mu"),
        (&["--y-mm", "0", "--poisson", "0.7"][..], "--poisson"),
    ] {
        let args: Vec<&str> = base.iter().chain(extra).copied().collect();
        let out = run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
    }
}
