//! End-to-end tests of `railcurve creep-curve`, `railcurve kalker` and `railcurve creep --grid`:
//! the built binary is run on small exact grids (debug builds are slow) and its files and JSON
//! are checked against the physics (no force at pure rolling, saturation at μN) and Kalker's
//! table; bad input must exit with code 2 naming the flag, an unwritable `--out` with code 3.

mod cli_support;
use cli_support::{fails, json, run, scratch};

/// The patch of the docs' example (a/b = 0.5, 80 kN, μ = 0.3) with xi varied.
fn curve_args<'a>(out: &'a str, vary: &'a str) -> Vec<&'a str> {
    vec![
        "creep-curve",
        "--law",
        "she,polach,fastsim,fastsim-elliptic,exact",
        "--vary",
        vary,
        "--a-mm",
        "3",
        "--b-mm",
        "6",
        "--normal-n",
        "80000",
        "--mu",
        "0.3",
        "--grid",
        "8,8",
        "--out",
        out,
        "--json",
    ]
}

/// Pure rolling (ξ = η = φ = 0) transmits no tangential force under any law, and at
/// ξ = 0.05 — eleven times the saturation creepage μN/f33 ≈ 0.0044 of this patch — every
/// saturating law carries the full friction force μN within 2 % (the exact law's discrete
/// pressure carries N exactly, so its full-sliding force is μN to rounding). The report folder
/// holds the quoted CSV (creepage, then Fx, Fy, Mz, utilisation per law), the SVG and the
/// summary with units and the largest differences from the reference, the Richardson
/// extrapolation of the exact law from 8 × 8 and 4 × 4 (`--richardson`).
#[test]
fn creep_curve_is_zero_at_rolling_and_saturates_at_mu_n() {
    let dir = scratch("cc", "sat");
    let d = dir.to_string_lossy().to_string();
    let mut args = curve_args(&d, "xi=0:0.05:3");
    args.push("--richardson");
    let r = json(&args);
    let mu_n = r["mu_n"].as_f64().unwrap();
    assert!((mu_n - 24_000.0).abs() < 1e-6);
    let curves = r["curves"].as_array().unwrap();
    assert_eq!(
        curves.len(),
        6,
        "five laws and the extrapolated exact curve"
    );
    assert_eq!(
        curves[r["reference"].as_u64().unwrap() as usize]["law"],
        "exact-richardson"
    );
    for c in curves {
        let pts = c["points"].as_array().unwrap();
        assert_eq!(pts.len(), 3);
        for q in ["fx_n", "fy_n", "mz_nm"] {
            assert_eq!(
                pts[0][q].as_f64(),
                Some(0.0),
                "{} {q} at zero creepage",
                c["law"]
            );
        }
        let u = pts[2]["utilisation"].as_f64().unwrap();
        assert!(
            (u - 1.0).abs() < 0.02,
            "{}: |F|/μN = {u} at ξ = 0.05",
            c["law"]
        );
    }
    let csv = std::fs::read_to_string(dir.join("creep_curve.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("xi,she.fx_n,she.fy_n,she.mz_nm,she.utilisation,"));
    assert_eq!(header.split(',').count(), 1 + 6 * 4);
    assert_eq!(csv.lines().count(), 4);
    let svg = std::fs::read_to_string(dir.join("creep_curve.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("exact (8 × 8)"));
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(
        md.contains("Largest differences from `exact, Richardson 8 × 8 / 4 × 4`"),
        "{md}"
    );
    assert!(
        md.contains("in N") && md.contains("fastsim-elliptic"),
        "{md}"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Kalker's coefficients at a/b = 1, ν = 0.25 recomputed on a 12 × 12 / 6 × 6 grid pair and
/// extrapolated are within 2 % of his table (C11 = 4.12, C22 = 3.67, C23 = 1.47; Kalker 1990,
/// Table E.3); C33 converges more slowly and is not checked on so coarse a grid. The human
/// output names the Richardson extrapolation.
#[test]
fn kalker_recomputes_the_table_at_a_over_b_one() {
    let r = json(&[
        "kalker",
        "--a-over-b",
        "1",
        "--poisson",
        "0.25",
        "--grid",
        "12",
        "--json",
    ]);
    let rows = r["coefficients"].as_array().unwrap();
    for (row, name, table) in [(0, "C11", 4.12), (1, "C22", 3.67), (2, "C23", 1.47)] {
        assert_eq!(rows[row]["name"], name);
        let got = rows[row]["extrapolated"].as_f64().unwrap();
        assert!(
            (got / table - 1.0).abs() < 0.02,
            "{name} = {got}, table {table}"
        );
        let tab = rows[row]["table"].as_f64().unwrap();
        assert!((tab - table).abs() < 0.005, "{name} table value {tab}");
    }
    let out = run(&[
        "kalker",
        "--a-over-b",
        "1",
        "--poisson",
        "0.25",
        "--grid",
        "8",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("Richardson extrapolation") && text.contains("C33"),
        "{text}"
    );
}

/// Bad input exits with code 2 and names the flag; an `--out` that cannot be created (a path
/// under a regular file) exits with code 3.
#[test]
fn bad_inputs_exit_2_and_unwritable_output_exits_3() {
    let dir = scratch("cc", "bad");
    let d = dir.to_string_lossy().to_string();
    // The docs' patch with some flags set to other values (appended when absent).
    let with = |set: &[(&str, &str)], vary: &str| -> Vec<String> {
        let mut a: Vec<String> = curve_args(&d, vary).iter().map(|s| s.to_string()).collect();
        for (flag, value) in set {
            match a.iter().position(|x| x == flag) {
                Some(i) => a[i + 1] = value.to_string(),
                None => a.extend([flag.to_string(), value.to_string()]),
            }
        }
        a
    };
    let check = |set: &[(&str, &str)], vary: &str, flag: &str| {
        let a = with(set, vary);
        fails(
            &a.iter().map(String::as_str).collect::<Vec<_>>(),
            2,
            &[flag],
        );
    };
    check(&[], "xi=0:0.005", "--vary");
    check(&[], "zeta=0:0.005:5", "--vary");
    check(&[], "xi=0:2:5", "--vary");
    check(&[], "xi=0:0.005:1", "--vary");
    check(&[("--mu", "0")], "xi=0:0.005:5", "--mu");
    check(&[("--a-mm", "-3")], "xi=0:0.005:5", "--a-mm");
    check(&[("--eta", "3")], "xi=0:0.005:5", "--eta");
    check(&[("--grid", "8,x")], "xi=0:0.005:5", "--grid");
    check(&[("--grid", "1,8")], "xi=0:0.005:5", "--grid");
    check(&[("--law", "she,wrong")], "xi=0:0.005:5", "--law");
    check(&[("--law", "she,she")], "xi=0:0.005:5", "--law");
    // --richardson without the exact law, or with an odd grid.
    let mut a = with(&[("--law", "she")], "xi=0:0.005:5");
    a.retain(|s| s != "--grid" && s != "8,8");
    a.push("--richardson".into());
    fails(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        2,
        &["--richardson"],
    );
    let mut a = with(&[("--grid", "7,8")], "xi=0:0.005:5");
    a.push("--richardson".into());
    fails(
        &a.iter().map(String::as_str).collect::<Vec<_>>(),
        2,
        &["--richardson"],
    );
    // --grid without the exact law.
    check(&[("--law", "she,polach")], "xi=0:0.005:5", "--grid");
    let creep = [
        "creep",
        "--a-mm",
        "3",
        "--b-mm",
        "6",
        "--normal-n",
        "8e4",
        "--xi",
        "0.001",
        "--eta",
        "0",
        "--spin-per-m",
        "0",
        "--mu",
        "0.3",
    ];
    let mut c = creep.to_vec();
    c.extend(["--grid", "8,8"]);
    fails(&c, 2, &["--grid"]);
    let mut c = creep.to_vec();
    c.extend(["--law", "exact", "--grid", "0,8"]);
    fails(&c, 2, &["--grid"]);
    let mut c = creep.to_vec();
    c.extend(["--law", "exact", "--grid", "6,6", "--json"]);
    let r = json(&c);
    assert_eq!(r["law"], "exact");
    assert_eq!(r["exact_grid"], serde_json::json!([6, 6]));
    for (flag, value) in [("--a-over-b", "0"), ("--poisson", "0.5"), ("--grid", "7")] {
        let mut k = vec![
            "kalker",
            "--a-over-b",
            "1",
            "--poisson",
            "0.25",
            "--grid",
            "8",
        ];
        let at = k.iter().position(|x| *x == flag).unwrap();
        k[at + 1] = value;
        fails(&k, 2, &[flag]);
    }
    // An --out below a regular file cannot be created.
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("plain");
    std::fs::write(&file, "x").unwrap();
    let blocked = file.join("report").to_string_lossy().to_string();
    let mut a = curve_args(&blocked, "xi=0:0.005:3");
    a[2] = "she";
    a.retain(|s| *s != "--grid" && *s != "8,8");
    fails(&a, 3, &["--out"]);
    assert!(!file.join("report").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
