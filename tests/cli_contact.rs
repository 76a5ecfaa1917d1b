//! End-to-end tests of `railcurve geometry`, `railcurve creep` and `railcurve hertz`: the built
//! binary is run and its JSON output is checked against closed forms and published tables;
//! bad input must give exit code 2 with a message naming the offending flag.

mod cli_support;
use cli_support::{json, run};

use serde_json::Value;

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is a number in {v}"))
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs(),
        "{what}: got {got:e}, want {want:e} (relative tolerance {rel:e})"
    );
}

/// Cone of conicity λ = 0.05 on knife-edge rails. With the textbook roll kinematics (no lateral
/// shift of the contact points, which the CLI selects for knife edges) the rigid solution is
/// closed-form: Δr = 2λy exactly (Wickens, *Fundamentals of Rail Vehicle Dynamics*, 2003,
/// ch. 2). The table is solved by Newton iteration to ~1e-12, so Δr must match to 1e-9
/// relative at every sample. Δr is linear, so the EN 15302 equivalent conicity is λ at every
/// amplitude and the Klingel wavelength is L = 2π √(b r0/λ) with b = 0.75 m, r0 = 0.46 m
/// (RK4 with 4000 steps per wavelength: error ~1e-13, tolerance 1e-9).
#[test]
fn cone_on_knife_edge_is_the_textbook_pair() {
    let lambda = 0.05;
    let d = json(&[
        "geometry",
        "--wheel",
        "cone:0.05",
        "--rail",
        "knife-edge",
        "--json",
    ]);
    assert_eq!(d["roll_kinematics"], "no_lateral_shift");
    let samples = d["samples"].as_array().expect("samples array");
    assert_eq!(samples.len(), 601, "default table ±15 mm at 0.05 mm");
    for s in samples {
        let y = f(s, "y_m");
        let dr = f(s, "delta_r_m");
        assert!(
            (dr - 2.0 * lambda * y).abs() <= 1e-9 * (2.0 * lambda * y).abs() + 1e-15,
            "Δr({y}) = {dr}, want {}",
            2.0 * lambda * y
        );
        for key in ["two_point_left", "two_point_right"] {
            assert_eq!(s[key], false, "a flangeless cone has no two-point contact");
        }
    }
    let con = d["equivalent_conicity"].as_array().expect("conicity array");
    assert_eq!(con.len(), 14, "amplitudes 1.0, 1.5, …, 7.5 mm");
    let wavelength = 2.0 * std::f64::consts::PI * (0.75 * 0.46 / lambda).sqrt();
    for (k, c) in con.iter().enumerate() {
        close(
            f(c, "amplitude_m"),
            1e-3 + 0.5e-3 * k as f64,
            1e-12,
            "amplitude",
        );
        close(f(c, "conicity"), lambda, 1e-9, "equivalent conicity");
        close(f(c, "wavelength_m"), wavelength, 1e-9, "Klingel wavelength");
    }
}

/// S1002 on the benchmark UIC60 (already inclined 1:40, so `--rail-inclination 0`): the pair is
/// left/right symmetric, so on the symmetric grid Δr(−y) = −Δr(y), roll(−y) = −roll(y) and
/// γ_L(y) = γ_R(−y). The sample pairs are solved independently, so the symmetry holds to the
/// solver tolerance: 1e-9 of the largest |Δr| (measured 4e-12). `0` applies no rotation to the
/// already-inclined profile: the track inclination reported is the profile's own 1:40.
#[test]
fn s1002_on_uic60_delta_r_is_odd() {
    let d = json(&[
        "geometry",
        "--wheel",
        "s1002",
        "--rail",
        "uic60",
        "--rail-inclination",
        "0",
        "--json",
    ]);
    close(f(&d, "rail_rotation_applied_rad"), 0.0, 0.0, "rotation");
    close(
        f(&d, "track_rail_inclination_rad"),
        (1.0_f64 / 40.0).atan(),
        1e-12,
        "track inclination",
    );
    let s = d["samples"].as_array().expect("samples array");
    let n = s.len();
    let scale = s
        .iter()
        .map(|x| f(x, "delta_r_m").abs())
        .fold(0.0, f64::max);
    assert!(
        scale > 0.01,
        "S1002/UIC60 reaches |Δr| > 10 mm at 15 mm (flange root), got {scale}"
    );
    for k in 0..n {
        let (p, m) = (&s[k], &s[n - 1 - k]);
        close(f(m, "y_m"), -f(p, "y_m"), 1e-12, "symmetric grid");
        let odd = f(p, "delta_r_m") + f(m, "delta_r_m");
        assert!(
            odd.abs() <= 1e-9 * scale,
            "Δr not odd at y = {}: {odd:e}",
            f(p, "y_m")
        );
        assert!((f(p, "roll_rad") + f(m, "roll_rad")).abs() <= 1e-9);
        assert!((f(p, "contact_angle_left_rad") - f(m, "contact_angle_right_rad")).abs() <= 1e-9);
    }
    // Conicities exist at the small amplitudes and are in the range of a new S1002 on UIC60
    // 1:40 at 1435 mm gauge (well above the 0.05 of a plain cone, below 0.5).
    let c3 = &d["equivalent_conicity"][4];
    close(f(c3, "amplitude_m"), 3e-3, 1e-12, "amplitude");
    let k = f(c3, "conicity");
    assert!(k > 0.1 && k < 0.5, "tan γe(3 mm) = {k}");
}

/// The rail-inclination semantics: `--rail-inclination 0` uses a rail profile file as it is,
/// so the Manchester benchmark files (`runtime/data/profiles/MBench_*_v3`, UIC60 already
/// inclined 1:40 in its coordinates) must give the same table as the built-in `s1002-benchmark`
/// on `uic60` (which records its 1:40) on the default 1:40 track. Same profile data, same
/// solver: identical to 1e-12 m.
#[test]
fn rail_inclination_zero_uses_an_inclined_file_as_is() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../runtime/data/profiles");
    let wheel = format!("{dir}/MBench_S1002_v3.prw");
    let rail = format!("{dir}/MBench_UIC60_v3.prr");
    let files = json(&[
        "geometry",
        "--wheel",
        &wheel,
        "--rail",
        &rail,
        "--rail-inclination",
        "0",
        "--y-max-mm",
        "8",
        "--json",
    ]);
    let builtin = json(&[
        "geometry",
        "--wheel",
        "s1002-benchmark",
        "--rail",
        "uic60",
        "--y-max-mm",
        "8",
        "--json",
    ]);
    close(
        f(&builtin, "rail_built_in_inclination_rad"),
        (1.0_f64 / 40.0).atan(),
        1e-12,
        "uic60 records 1:40",
    );
    close(
        f(&builtin, "rail_rotation_applied_rad"),
        0.0,
        0.0,
        "default on uic60",
    );
    let (a, b) = (
        files["samples"].as_array().expect("samples"),
        builtin["samples"].as_array().expect("samples"),
    );
    assert_eq!(a.len(), b.len());
    for (p, q) in a.iter().zip(b) {
        for key in ["delta_r_m", "roll_rad", "rolling_radius_left_m"] {
            assert!(
                (f(p, key) - f(q, key)).abs() <= 1e-12,
                "{key} at y = {}: file {} vs built-in {}",
                f(p, "y_m"),
                f(p, key),
                f(q, key)
            );
        }
    }
}

/// Kalker's linear law at a circular patch, ν = 0.25, against the node values of Kalker (1990),
/// *Three-dimensional elastic bodies in rolling contact*, Table E.3 at a/b = 1: C11 = 4.12,
/// C22 = 3.67, C23 = 1.47. The interpolation reproduces nodes exactly, so the coefficients are
/// checked to 1e-12 and the forces Fx = −f33 ξ, Fy = −f11 η − f12 φ, Mz = f12 η − f22 φ with
/// f33 = G a b C11, f11 = G a b C22, f12 = G (ab)^{3/2} C23, f22 = G (ab)² C33 to 1e-9 relative
/// (C33 taken from the output). Contact work
/// W = −(Fx ξ + Fy η + Mz φ).
#[test]
fn linear_creep_matches_kalker_table() {
    let (a, b, g): (f64, f64, f64) = (5e-3, 5e-3, 8.2e10);
    let (xi, eta, phi) = (1e-3, -2e-3, 0.3);
    let d = json(&[
        "creep",
        "--a-mm",
        "5",
        "--b-mm",
        "5",
        "--normal-n",
        "60000",
        "--xi",
        "1e-3",
        "--eta",
        "-2e-3",
        "--spin-per-m",
        "0.3",
        "--mu",
        "0.3",
        "--law",
        "linear",
        "--poisson",
        "0.25",
        "--json",
    ]);
    close(f(&d, "c11"), 4.12, 1e-12, "C11");
    close(f(&d, "c22"), 3.67, 1e-12, "C22");
    close(f(&d, "c23"), 1.47, 1e-12, "C23");
    let ab = a * b;
    let f33 = g * ab * 4.12;
    let f11 = g * ab * 3.67;
    let f12 = g * ab.powf(1.5) * 1.47;
    let f22 = g * ab * ab * f(&d, "c33");
    close(f(&d, "f33_n"), f33, 1e-9, "f33");
    close(f(&d, "f11_n"), f11, 1e-9, "f11");
    close(f(&d, "f12_nm"), f12, 1e-9, "f12");
    close(f(&d, "f22_nm2"), f22, 1e-9, "f22");
    let (fx, fy, mz) = (-f33 * xi, -f11 * eta - f12 * phi, f12 * eta - f22 * phi);
    close(f(&d, "fx_n"), fx, 1e-9, "Fx = −f33 ξ");
    close(f(&d, "fy_n"), fy, 1e-9, "Fy = −f11 η − f12 φ");
    close(f(&d, "mz_nm"), mz, 1e-9, "Mz = f12 η − f22 φ");
    close(
        f(&d, "work_n"),
        -(fx * xi + fy * eta + mz * phi),
        1e-9,
        "work",
    );
}

/// Shen–Hedrick–Elkins law (Shen, Hedrick & Elkins 1983): the linear resultant
/// F'_R = f33 |ξ| (pure longitudinal creepage) is scaled to μN(β − β²/3 + β³/27) with
/// β = F'_R/(μN) for β < 3, and saturates at exactly μN for β ≥ 3. Checked at ξ = 3e-3
/// (β ≈ 1.5) and ξ = 0.5 (β ≫ 3) to 1e-9 relative.
#[test]
fn she_law_cubic_and_saturation() {
    let (a, b, g, n, mu): (f64, f64, f64, f64, f64) = (6e-3, 4e-3, 8.2e10, 50e3, 0.35);
    let args = |xi: &str| {
        vec![
            "creep".to_string(),
            "--a-mm".into(),
            "6".into(),
            "--b-mm".into(),
            "4".into(),
            "--normal-n".into(),
            "50000".into(),
            format!("--xi={xi}"),
            "--eta".into(),
            "0".into(),
            "--spin-per-m".into(),
            "0".into(),
            "--mu".into(),
            "0.35".into(),
            "--law".into(),
            "she".into(),
            "--json".into(),
        ]
    };
    let get = |xi: &str| {
        let a = args(xi);
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        json(&refs)
    };
    let big = get("-0.5");
    close(
        f(&big, "fx_n"),
        mu * n,
        1e-9,
        "saturated Fx = +μN for ξ < 0",
    );
    close(
        f(&big, "fy_n").abs() + 1.0,
        1.0,
        1e-12,
        "Fy = 0 without η, φ",
    );
    close(f(&big, "adhesion_utilisation"), 1.0, 1e-9, "|F|/(μN)");
    let small = get("3e-3");
    let f33 = f(&small, "f33_n");
    assert!(
        (f33 - g * a * b * f(&small, "c11")).abs() <= 1e-9 * f33,
        "f33 = G a b C11"
    );
    let beta = f33 * 3e-3 / (mu * n);
    assert!(beta > 0.5 && beta < 3.0, "β = {beta} in the cubic branch");
    let want = -mu * n * (beta - beta * beta / 3.0 + beta.powi(3) / 27.0);
    close(f(&small, "fx_n"), want, 1e-9, "SHE cubic");
}

/// Polach's law (Polach 2000, *Wear* 258; with the default k_A = k_S = 1) reduces to Kalker's
/// linear law at vanishing creepage: F = (2μN/π)(k_A ε/(1 + k_A² ε²) + atan(k_S ε)) with
/// ε ∝ creepage, whose first-order term is −f33 ξ, −f11 η. At ξ = 1e-7, η = 2e-7 the relative
/// deviation is O(ε²) ~ 1e-8 here; tolerance 1e-6.
#[test]
fn polach_reduces_to_kalker_at_small_creepage() {
    let d = json(&[
        "creep",
        "--a-mm",
        "6",
        "--b-mm",
        "4",
        "--normal-n",
        "50000",
        "--xi",
        "1e-7",
        "--eta",
        "2e-7",
        "--spin-per-m",
        "0",
        "--mu",
        "0.3",
        "--law",
        "polach",
        "--json",
    ]);
    assert_eq!(d["law"], "polach");
    close(f(&d, "fx_n"), -f(&d, "f33_n") * 1e-7, 1e-6, "Fx → −f33 ξ");
    close(f(&d, "fy_n"), -f(&d, "f11_n") * 2e-7, 1e-6, "Fy → −f11 η");
}

/// Hertz with equal relative curvatures A = B: two spheres of radii 0.5 m and 1/3 m
/// (curvatures 2 and 3 1/m in both directions), effective radius R = 1/(2 + 3) = 0.2 m. The
/// contact is a circle of radius a = (3NR/(4E*))^{1/3} with 1/E* = 2(1 − ν²)/E, central pressure
/// p0 = 3N/(2πa²) and approach δ = a²/R (Johnson, *Contact Mechanics*, 1985, §4.2). The
/// library's elliptic-integral evaluation has no cancellation at the circle, so 1e-9 relative.
#[test]
fn hertz_equal_curvatures_give_a_circle() {
    let (n, e, nu, r): (f64, f64, f64, f64) = (80e3, 2.1e11, 0.3, 0.2);
    let d = json(&[
        "hertz",
        "--normal-n",
        "80000",
        "--curvatures",
        "2,3,2,3",
        "--youngs-modulus-pa",
        "2.1e11",
        "--poisson",
        "0.3",
        "--json",
    ]);
    let e_star = e / (2.0 * (1.0 - nu * nu));
    let radius = (3.0 * n * r / (4.0 * e_star)).powf(1.0 / 3.0);
    close(f(&d, "a_m"), radius, 1e-9, "a");
    close(f(&d, "b_m"), radius, 1e-9, "b");
    close(f(&d, "a_mm"), radius * 1e3, 1e-9, "a in mm");
    close(
        f(&d, "max_pressure_pa"),
        3.0 * n / (2.0 * std::f64::consts::PI * radius * radius),
        1e-9,
        "p0",
    );
    close(f(&d, "approach_m"), radius * radius / r, 1e-9, "approach");
    close(f(&d, "relative_curvature_a_per_m"), 2.5, 1e-12, "A");
}

/// `hertz` also reports Kalker's coefficients of its ellipse. For a circle (equal curvatures)
/// and ν = 0.25 they are Kalker's (1990) Table E.3 nodes at a/b = 1 (C11 = 4.12, C22 = 3.67,
/// C23 = 1.47), and f33 = G a b C11 with G = E/(2(1 + ν)) and a = b from the closed form
/// a = (3NR/(4E*))^{1/3}; 1e-9 relative.
#[test]
fn hertz_circle_kalker_coefficients() {
    let (n, e, nu, r): (f64, f64, f64, f64) = (60e3, 2.1e11, 0.25, 0.25);
    let d = json(&[
        "hertz",
        "--normal-n",
        "60000",
        "--curvatures",
        "2,2,2,2",
        "--poisson",
        "0.25",
        "--json",
    ]);
    let k = &d["kalker"];
    close(f(k, "c11"), 4.12, 1e-12, "C11");
    close(f(k, "c22"), 3.67, 1e-12, "C22");
    close(f(k, "c23"), 1.47, 1e-12, "C23");
    let e_star = e / (2.0 * (1.0 - nu * nu));
    let radius = (3.0 * n * r / (4.0 * e_star)).powf(1.0 / 3.0);
    let g = e / (2.0 * (1.0 + nu));
    close(f(k, "shear_modulus_pa"), g, 1e-12, "G");
    close(
        f(k, "f33_n"),
        g * radius * radius * 4.12,
        1e-9,
        "f33 = G a b C11",
    );
}

/// Bad input exits with code 2 and a message on stderr naming the flag to fix.
#[test]
fn bad_inputs_name_the_flag() {
    let cases: &[(&[&str], &str)] = &[
        (
            &["geometry", "--wheel", "bogus", "--rail", "uic60"],
            "--wheel",
        ),
        (
            &["geometry", "--wheel", "uic60", "--rail", "uic60"],
            "--wheel",
        ),
        (
            &[
                "geometry",
                "--wheel",
                "s1002",
                "--rail",
                "/nonexistent/rail.prr",
            ],
            "--rail",
        ),
        (
            &[
                "geometry",
                "--wheel",
                "s1002",
                "--rail",
                "uic60",
                "--rail-inclination",
                "1:x",
            ],
            "--rail-inclination",
        ),
        (
            &[
                "geometry",
                "--wheel",
                "s1002",
                "--rail",
                "uic60",
                "--gauge-mm",
                "NaN",
            ],
            "--gauge-mm",
        ),
        (
            &[
                "creep",
                "--a-mm",
                "5",
                "--b-mm",
                "5",
                "--normal-n",
                "-100",
                "--xi",
                "0",
                "--eta",
                "0",
                "--spin-per-m",
                "0",
                "--mu",
                "0.3",
            ],
            "--normal-n",
        ),
        (
            &[
                "creep",
                "--a-mm",
                "0",
                "--b-mm",
                "5",
                "--normal-n",
                "100",
                "--xi",
                "0",
                "--eta",
                "0",
                "--spin-per-m",
                "0",
                "--mu",
                "0.3",
            ],
            "--a-mm",
        ),
        (
            &[
                "creep",
                "--a-mm",
                "5",
                "--b-mm",
                "5",
                "--normal-n",
                "100",
                "--xi",
                "NaN",
                "--eta",
                "0",
                "--spin-per-m",
                "0",
                "--mu",
                "0.3",
            ],
            "--xi",
        ),
        (
            &[
                "creep",
                "--a-mm",
                "5",
                "--b-mm",
                "5",
                "--normal-n",
                "100",
                "--xi",
                "0",
                "--eta",
                "0",
                "--spin-per-m",
                "0",
                "--mu",
                "0.3",
                "--law",
                "magic",
            ],
            "--law",
        ),
        (
            &["hertz", "--normal-n", "100", "--curvatures", "1,2,3"],
            "--curvatures",
        ),
        (
            &["hertz", "--normal-n", "100", "--curvatures", "2,0,-3,1"],
            "--curvatures",
        ),
        (
            &["hertz", "--normal-n", "-1", "--curvatures", "2,0,0,3"],
            "--normal-n",
        ),
    ];
    for (args, flag) in cases {
        let out = run(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "railcurve {args:?}: {err}");
        assert!(
            err.contains(flag),
            "railcurve {args:?}: message should name {flag}: {err}"
        );
    }
}

/// `--out DIR` writes the plots, CSV, summary and index (into a unique temporary folder,
/// removed afterwards).
#[test]
fn geometry_out_writes_the_report() {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let dir = std::env::temp_dir().join(format!(
        "railcurve-cli-contact-{}-{nanos}",
        std::process::id()
    ));
    let dir_s = dir.to_string_lossy().to_string();
    let out = run(&[
        "geometry",
        "--wheel",
        "cone:0.05:flange-clearance-mm=8",
        "--rail",
        "uic60",
        "--out",
        &dir_s,
    ]);
    let result = (|| -> Result<(), String> {
        if !out.status.success() {
            return Err(String::from_utf8_lossy(&out.stderr).to_string());
        }
        for name in [
            "delta_r.svg",
            "contact_angles.svg",
            "contact_points.svg",
            "conicity.svg",
        ] {
            let s = std::fs::read_to_string(dir.join(name)).map_err(|e| format!("{name}: {e}"))?;
            if !s.contains("<svg") || s.len() < 1000 {
                return Err(format!("{name} is not a plot"));
            }
        }
        let csv = std::fs::read_to_string(dir.join("geometry.csv")).map_err(|e| e.to_string())?;
        let mut lines = csv.lines();
        let header = lines.next().unwrap_or("");
        if !header.starts_with("y_mm,delta_r_mm") || lines.count() != 601 {
            return Err(format!(
                "geometry.csv: header `{header}` or row count wrong"
            ));
        }
        let html = std::fs::read_to_string(dir.join("index.html")).map_err(|e| e.to_string())?;
        for name in [
            "delta_r.svg",
            "contact_points.svg",
            "geometry.csv",
            "summary.md",
        ] {
            if !html.contains(name) {
                return Err(format!("index.html does not link {name}"));
            }
        }
        let summary = std::fs::read_to_string(dir.join("summary.md")).map_err(|e| e.to_string())?;
        if !summary.contains("Equivalent conicity") {
            return Err("summary.md has no conicity table".into());
        }
        let leftovers: Vec<String> = std::fs::read_dir(&dir)
            .map_err(|e| e.to_string())?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().to_string())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        if !leftovers.is_empty() {
            return Err(format!("temporary files left: {leftovers:?}"));
        }
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(e) = result {
        panic!("railcurve geometry --out: {e}");
    }
}

/// Extreme but finite inputs of the contact tools are refused by name with their physical range
/// (exit 2), never printed as NaN, inf or a signless −0 force; at the edge of the range a
/// creep law saturates at μN.
#[test]
fn contact_tools_refuse_inputs_beyond_their_physical_range() {
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_railcurve"))
            .args(args)
            .output()
            .unwrap()
    };
    let patch = [
        "creep",
        "--a-mm",
        "6",
        "--b-mm",
        "5",
        "--normal-n",
        "60000",
        "--mu",
        "0.4",
    ];
    for (extra, needle) in [
        (
            ["--xi", "1e300", "--eta", "1e300", "--spin-per-m", "1e300"],
            "--xi: xi = 1e300",
        ),
        (
            ["--xi", "0", "--eta", "-2", "--spin-per-m", "0"],
            "|eta| ≤ 1",
        ),
        (
            ["--xi", "0", "--eta", "0", "--spin-per-m", "1e4"],
            "|spin_per_m| ≤ 100",
        ),
    ] {
        for law in ["linear", "she", "polach", "fastsim", "fastsim-elliptic"] {
            let mut a: Vec<&str> = patch.to_vec();
            a.extend_from_slice(&extra);
            a.extend_from_slice(&["--law", law]);
            let o = run(&a);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
            assert!(err.contains(needle), "{a:?}: expected `{needle}` in {err}");
        }
    }
    let o = run(&[
        "hertz",
        "--normal-n",
        "1e300",
        "--curvatures",
        "2.17,0,0,3.33",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--normal-n: normal_n = 1e300") && err.contains("≤ 1e8"),
        "{err}"
    );
    // At ξ = 1 (the edge of the range) every law saturates: |Fx| = μN = 24 kN, Fy = +0.
    for law in ["she", "polach", "fastsim", "fastsim-elliptic"] {
        let mut a: Vec<&str> = patch.to_vec();
        a.extend_from_slice(&[
            "--xi",
            "1",
            "--eta",
            "0",
            "--spin-per-m",
            "0",
            "--law",
            law,
            "--json",
        ]);
        let o = run(&a);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{law}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let fx = v["fx_n"].as_f64().unwrap();
        assert!(
            (fx.abs() - 24_000.0).abs() <= 0.01 * 24_000.0,
            "{law}: Fx = {fx}"
        );
        assert_eq!(
            v["fy_n"].as_f64().unwrap().to_bits(),
            0.0f64.to_bits(),
            "{law}"
        );
    }
}
