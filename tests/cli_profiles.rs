//! End-to-end: profile import conventions and the gauge point on the command line. The flags
//! are parsed by the binary and applied by the library; `geometry` reports where it measured
//! the gauge (text, JSON, `summary.md`) and warns on stderr about a profile in another
//! convention; every bad value exits 2 naming the flag and the fix.

use serde_json::Value;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_railcurve"))
        .args(args)
        .env("RAILCURVE_TABLE_CACHE", "off")
        .output()
        .expect("the railcurve binary runs")
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!(
        "railcurve-cli-profiles-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn json(args: &[&str]) -> (Value, String) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "railcurve {args:?} failed: {err}");
    (
        serde_json::from_slice(&out.stdout).expect("stdout is JSON"),
        err,
    )
}

/// The S1002 wheel written in the EN 15302 convention (y toward the field side, z up), from
/// the built-in's JSON-free source: the geometry command's own table of the built-in profile
/// is not needed, the points come from the library.
fn s1002_en15302(dir: &std::path::Path) -> String {
    use railcurve::runtime::contact::profile::shapes;
    let text: String = shapes::s1002()
        .points()
        .iter()
        .map(|(y, z)| format!("{} {}\n", -y * 1e3, -z * 1e3))
        .collect();
    let p = dir.join("s1002-en15302.txt");
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// `--profile-convention en15302` reads the EN 15302 copy of S1002 into the built-in's table
/// (Δr and contact angles to 1e-9), without warnings; read as railcurve's convention it warns
/// on stderr naming `--wheel-mirror-y` and `--wheel-flip-z`, and the JSON carries the warning.
#[test]
fn convention_flag_reads_an_en15302_wheel_and_the_unconverted_file_warns() {
    let dir = temp_dir("convention");
    let wheel = s1002_en15302(&dir);
    let base = [
        "geometry",
        "--rail",
        "worn-aar",
        "--json",
        "--step-mm",
        "0.5",
    ];
    let with = |extra: &[&str]| -> Vec<String> {
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let (reference, _) = json(&strs(&with(&["--wheel", "s1002"])));
    let (read, err) = json(&strs(&with(&[
        "--wheel",
        &wheel,
        "--profile-convention",
        "EN15302",
    ])));
    // The rail is a built-in: the rail switch of the convention does not apply, and the one
    // warning says so.
    assert_eq!(err.matches("warning:").count(), 1, "{err}");
    assert!(
        err.contains("rail_mirror_y applies only to plain-text profile files"),
        "{err}"
    );
    assert_eq!(
        read["profile_import"],
        serde_json::json!(["wheel_mirror_y", "wheel_flip_z", "rail_mirror_y"])
    );
    assert!(
        read["warnings"][0]
            .as_str()
            .unwrap_or("")
            .contains("rail_mirror_y"),
        "{}",
        read["warnings"]
    );
    let (a, b) = (
        reference["samples"].as_array().unwrap(),
        read["samples"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        for k in [
            "delta_r_m",
            "contact_angle_left_rad",
            "contact_angle_right_rad",
            "roll_rad",
        ] {
            let (p, q) = (x[k].as_f64().unwrap(), y[k].as_f64().unwrap());
            assert!((p - q).abs() < 1e-9, "{k}: {p} vs {q}");
        }
    }
    let (_, err) = json(&strs(&with(&["--wheel", &wheel])));
    assert!(
        err.contains("warning:")
            && err.contains("--wheel-mirror-y")
            && err.contains("--wheel-flip-z"),
        "{err}"
    );
    let (_, err) = json(&strs(&with(&[
        "--wheel",
        &wheel,
        "--wheel-mirror-y",
        "--wheel-flip-z=true",
    ])));
    assert!(!err.contains("warning"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `geometry` says where it measured the gauge: in its JSON (reference, gauge point on the
/// rail, rail positions), its text and its `summary.md`; `--gauge-reference origin` puts the
/// gauge point exactly 14 mm below the origin and moves the rails outward.
#[test]
fn geometry_reports_where_it_measured_the_gauge() {
    let base = [
        "geometry",
        "--wheel",
        "s1002",
        "--rail",
        "worn-aar",
        "--step-mm",
        "0.5",
    ];
    let j = |extra: &[&str]| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend_from_slice(extra);
        a.push("--json");
        json(&a).0
    };
    let top = j(&[]);
    let origin = j(&["--gauge-reference", "origin"]);
    assert_eq!(top["gauge"]["reference"]["kind"], "top");
    assert_eq!(origin["gauge"]["reference"]["kind"], "origin");
    let g = |d: &Value, k: &str| d["gauge"][k].as_f64().unwrap_or_else(|| panic!("{k}: {d}"));
    assert!((g(&origin, "rail_z_m") + 0.014).abs() < 1e-12);
    assert!((g(&top, "left_gauge_point_y_m") - 0.7175).abs() < 1e-12);
    let moved = g(&origin, "left_rail_reference_y_m") - g(&top, "left_rail_reference_y_m");
    assert!(moved > 0.03e-3 && moved < 0.1e-3, "{moved}");
    let (py, pz) = (
        g(&origin, "profile_y_m") * 1e3,
        g(&origin, "profile_z_m") * 1e3,
    );
    let point = format!("{py:.12},{pz:.12}");
    let explicit = j(&["--gauge-point-mm", &point]);
    assert_eq!(explicit["gauge"]["reference"]["kind"], "point");
    assert!(
        (g(&explicit, "left_rail_reference_y_m") - g(&origin, "left_rail_reference_y_m")).abs()
            < 1e-12
    );

    let dir = temp_dir("report");
    let mut a: Vec<&str> = base.to_vec();
    let out = dir.join("geo");
    let out_s = out.display().to_string();
    a.extend_from_slice(&["--gauge-reference", "origin", "--out", &out_s]);
    let o = run(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("gauge measured 14.0 mm below the rail profile's origin"),
        "{text}"
    );
    assert!(
        text.contains("rail positions (profile origins): left y = "),
        "{text}"
    );
    let summary = std::fs::read_to_string(out.join("summary.md")).expect("summary.md");
    assert!(
        summary.contains("## Gauge") && summary.contains("gauge point on the rail profile"),
        "{summary}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every new flag's bad value exits 2 with a message naming the flag and the fix, in
/// `geometry` and in an analysis command alike.
#[test]
fn bad_import_and_gauge_flags_exit_2_naming_the_flag() {
    let geometry = ["geometry", "--wheel", "s1002", "--rail", "worn-aar"];
    let steady = [
        "steady",
        "conventional",
        "--curve-deg",
        "5",
        "--speed-mps",
        "10",
    ];
    for prefix in [&geometry[..], &steady[..]] {
        for (extra, needles) in [
            (
                vec!["--gauge-point-mm", "1e300,0"],
                vec!["--gauge-point-mm", "1e300", "within ±100 mm"],
            ),
            (
                vec!["--gauge-point-mm", "30"],
                vec!["--gauge-point-mm", "Y,Z"],
            ),
            (
                vec!["--profile-convention", "nosuch"],
                vec![
                    "--profile-convention",
                    "nosuch",
                    "railcurve",
                    "en15302",
                    "uic519",
                ],
            ),
            (
                vec!["--gauge-reference", "middle"],
                vec!["--gauge-reference", "top", "origin"],
            ),
            (
                vec!["--wheel-mirror-y=maybe"],
                vec!["--wheel-mirror-y", "true", "false"],
            ),
        ] {
            let mut a: Vec<&str> = prefix.to_vec();
            a.extend(extra.iter().copied());
            let o = run(&a);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
            for n in needles {
                assert!(err.contains(n), "{a:?}: expected `{n}` in: {err}");
            }
            assert!(!err.contains("panicked"), "{err}");
        }
    }
    // A gauge point off the rail profile is a geometry error naming the flag.
    let mut a: Vec<&str> = geometry.to_vec();
    a.extend(["--gauge-point-mm", "95,0"]);
    let o = run(&a);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("outside the rail profile") && err.contains("--gauge-point-mm"),
        "{err}"
    );
}
