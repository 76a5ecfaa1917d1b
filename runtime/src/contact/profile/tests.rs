use super::*;

/// EN 13715's S1002 section polynomials reproduce the 399 points of the Manchester benchmark v3
/// wheel file (Shackleton & Iwnicki 2008; file written with 8 significant digits, i.e. ≤ 5e-7 mm
/// rounding at the flange) within 1e-5 mm. Also checks the `.prw` reader's conventions: after
/// `mirror.y` and `inversion` the benchmark's numbers are already railcurve's (flange at +y,
/// `z(0) = 0`).
#[test]
fn s1002_polynomial_matches_benchmark_points() {
    let bench = shapes::s1002_benchmark();
    assert_eq!(bench.kind(), ProfileKind::Wheel);
    let pts = bench.points();
    assert_eq!(pts.len(), 399);
    let mut worst: f64 = 0.0;
    for &(y, z) in &pts {
        let f = shapes::s1002_radius_increment_mm(-y * 1e3).expect("inside [-70, 60]");
        worst = worst.max((f - z * 1e3).abs());
    }
    assert!(worst < 1e-5, "worst deviation {worst} mm");
    // Flange tip near y = +55 mm with z ≈ +28 mm, field side at y = −60 mm.
    let tip = bench.top();
    assert!(
        (tip.0 * 1e3 - 55.0).abs() < 2.0 && (tip.1 * 1e3 - 28.0).abs() < 0.5,
        "{tip:?}"
    );
    assert!(bench.eval(0.0).expect("taping line").z.abs() < 1e-8);
    // The generated S1002 agrees with the benchmark's spline between the knots too.
    let gen = shapes::s1002();
    for k in 0..120 {
        let y = -0.0595 + k as f64 * 1e-3;
        let a = gen.eval(y).expect("inside").z;
        let b = bench.eval(y).expect("inside").z;
        assert!((a - b).abs() < 2e-6, "y = {y}: {a} vs {b}");
    }
    // Section E is the 70.0° flank: slope 2.7475.
    let flank = gen.eval(0.039).expect("inside");
    assert!((flank.slope - 2.747477419).abs() < 1e-3, "{}", flank.slope);
}

/// The benchmark UIC60 `.prr` (z down, gauge side at −y in the file) comes out with its top at
/// `z = 0`, `y = 0`, the gauge face at positive `y`, and the head 38.5 mm deep at the gauge-side
/// end (first point of the file: y = −43.70 mm, z = 38.51 mm down).
#[test]
fn uic60_reader_conventions() {
    let r = shapes::uic60();
    assert_eq!(r.kind(), ProfileKind::Rail);
    let top = r.top();
    assert!(top.0.abs() < 1e-3 && top.1.abs() < 1e-6, "{top:?}");
    let (lo, hi) = r.y_range();
    assert!((hi * 1e3 - 43.704898).abs() < 1e-6 && (lo * 1e3 + 30.595912).abs() < 1e-6);
    assert!((r.eval(hi).expect("end").z * 1e3 + 38.510726).abs() < 1e-6);
    assert!((r.built_in_inclination() - (1.0f64 / 40.0).atan()).abs() < 1e-15);
    // Crown radius of UIC60 is 300 mm (EN 13674-1); near the top the spline curvature must be
    // close to 1/0.3 (the profile is inclined 1:40, so take the point of zero slope).
    let k = r.curvature(top.0).expect("top");
    assert!((1.0 / k - 0.3).abs() < 0.03, "crown radius {}", 1.0 / k);
}

/// Reader errors name the source and the line (plain text and SIMPACK).
#[test]
fn bad_profiles_give_typed_errors() {
    let w = ProfileKind::Wheel;
    let o = ImportOptions::default();
    assert_eq!(
        read_text("# nothing\n\n", "a.txt", w, o),
        Err(ProfileError::Empty {
            file: "a.txt".into()
        })
    );
    assert_eq!(
        read_text("0 0\n1 1\n", "b.txt", w, o),
        Err(ProfileError::TooFewPoints {
            file: "b.txt".into(),
            found: 2,
            min: MIN_POINTS
        })
    );
    let e = read_text("0 0\n1, 1\n2 2\n1.5 3\n4 4\n", "c.txt", w, o).unwrap_err();
    assert_eq!(
        e,
        ProfileError::NonMonotonic {
            file: "c.txt".into(),
            line: Some(4),
            y: 1.5,
            previous: 2.0
        }
    );
    assert!(e.to_string().contains("c.txt line 4"), "{e}");
    match read_text("0 0\n1 nan\n2 2\n3 3\n", "d.txt", w, o) {
        Err(ProfileError::NotFinite {
            file,
            line: Some(2),
            ..
        }) => assert_eq!(file, "d.txt"),
        other => panic!("expected NotFinite, got {other:?}"),
    }
    // A polyline that folds back across itself.
    let e = read_text("0 0\n2 0\n2 2\n1 -1\n3 -2\n", "e.txt", w, o).unwrap_err();
    assert_eq!(
        e,
        ProfileError::SelfIntersection {
            file: "e.txt".into(),
            line: Some(4),
            other_line: Some(2)
        }
    );
    assert_eq!(
        read_text("0 0\n1 x1\n", "f.txt", w, o),
        Err(ProfileError::Unparsable {
            file: "f.txt".into(),
            line: 2,
            token: "x1".into()
        })
    );
    assert!(matches!(
        read_text("0 0 0\n", "g.txt", w, o),
        Err(ProfileError::Columns {
            line: 1,
            found: 3,
            ..
        })
    ));
    // SIMPACK: bad number inside the point block, and an unsupported rotation.
    let bad = shapes::MBENCH_S1002_PRW.replacen("6.9225256E+01", "6.92x5256E+01", 1);
    match read_simpack(&bad, "w.prw") {
        Err(ProfileError::Unparsable { file, line, token }) => {
            assert_eq!((file.as_str(), token.as_str()), ("w.prw", "6.92x5256E+01"));
            assert_eq!(
                line,
                1 + shapes::MBENCH_S1002_PRW
                    .lines()
                    .position(|l| l.contains("6.9225256E+01"))
                    .expect("present")
            );
        }
        other => panic!("expected Unparsable, got {other:?}"),
    }
    let rot = shapes::MBENCH_S1002_PRW.replacen(
        "rotate         = +0.000000000000000e+00",
        "rotate         = +1.000000000000000e-02",
        1,
    );
    assert!(
        matches!(read_simpack(&rot, "r.prw"), Err(ProfileError::Unsupported { field, .. }) if field == "rotate")
    );
    let missing = std::path::Path::new("/nonexistent/railcurve/profile.txt");
    assert!(matches!(
        read_file(missing, w, o),
        Err(ProfileError::Io { .. })
    ));
}

/// Mirroring and flipping are exact involutions on the knots; decreasing input is reversed.
#[test]
fn mirror_and_flip() {
    let p = read_text(
        "3 1\n2 0.5\n1 0.2\n0 0\n",
        "m.txt",
        ProfileKind::Rail,
        ImportOptions::default(),
    )
    .expect("valid");
    assert_eq!(p.points()[0], (0.0, 0.0));
    let m = p.mirrored_y();
    assert_eq!(m.points()[0], (-3e-3, 1e-3));
    assert_eq!(m.mirrored_y().points(), p.points());
    assert_eq!(p.flipped_z().points()[3], (3e-3, -1e-3));
    let o = ImportOptions {
        mirror_y: true,
        flip_z: true,
    };
    let q = read_text("3 1\n2 0.5\n1 0.2\n0 0\n", "m.txt", ProfileKind::Rail, o).expect("valid");
    assert_eq!(q.points(), p.mirrored_y().flipped_z().points());
}

/// Spec strings parse to the right profiles; unknown tokens are named in the error.
#[test]
fn profile_specs() {
    assert_eq!("s1002".parse::<ProfileSpec>(), Ok(ProfileSpec::S1002));
    assert_eq!("UIC60".parse::<ProfileSpec>(), Ok(ProfileSpec::Uic60));
    assert_eq!(
        "cone:0.05".parse::<ProfileSpec>(),
        Ok(ProfileSpec::Cone {
            conicity: 0.05,
            flange_clearance: None
        })
    );
    match "cone:0.05:flange-clearance-mm=8".parse::<ProfileSpec>() {
        Ok(ProfileSpec::Cone {
            conicity,
            flange_clearance: Some(c),
        }) => {
            assert_eq!(conicity, 0.05);
            assert!((c - 0.008).abs() < 1e-15);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        "data/x.prw".parse::<ProfileSpec>(),
        Ok(ProfileSpec::File(std::path::PathBuf::from("data/x.prw")))
    );
    match "s1003".parse::<ProfileSpec>() {
        Err(ProfileError::UnknownSpec { token, .. }) => assert_eq!(token, "s1003"),
        other => panic!("s1003: {other:?}"),
    }
    // A cone with a value out of range says which value and the range, not "unknown".
    for (bad, says) in [
        ("cone:abc", "conicity `abc` is not a number"),
        ("cone:0.05:clearance=3", "unknown cone option `clearance`"),
        ("cone:0", "0 < conicity ≤ 0.5"),
        ("cone:-0.05", "0 < conicity ≤ 0.5"),
        ("cone:0.05:flange-clearance-mm=0", "0 < clearance ≤ 50 mm"),
    ] {
        match bad.parse::<ProfileSpec>() {
            Err(e @ ProfileError::BadConeSpec { .. }) => {
                let m = e.to_string();
                assert!(m.contains(bad) && m.contains(says), "{bad}: {m}");
            }
            other => panic!("{bad}: {other:?}"),
        }
    }
    for (s, kind) in [
        ("aar-1in20", ProfileKind::Wheel),
        ("heumann", ProfileKind::Wheel),
        ("cone:0.1:flange-clearance-mm=6", ProfileKind::Wheel),
        ("worn-aar", ProfileKind::Rail),
        ("knife-edge", ProfileKind::Rail),
        ("s1002-benchmark", ProfileKind::Wheel),
    ] {
        let spec: ProfileSpec = s.parse().expect("known");
        let p = spec.build(kind).expect("builds");
        assert_eq!(p.kind(), kind);
        assert_eq!(spec.to_string().parse::<ProfileSpec>(), Ok(spec.clone()));
    }
    assert!(matches!(
        ProfileSpec::Uic60.build(ProfileKind::Wheel),
        Err(ProfileError::WrongKind {
            expected: ProfileKind::Wheel,
            found: ProfileKind::Rail,
            ..
        })
    ));
}

/// The generated representative profiles have the stated features: AAR tread slope 1:20 and
/// 75° flank; Heumann 70° flank (steepest slope); both cross 10 mm height at y = 38 mm; z(0) = 0; the cone is
/// exactly z = λy on the tread.
#[test]
fn generated_profiles_have_stated_features() {
    let a = shapes::aar_1in20();
    assert!(a.eval(0.0).expect("taping").z.abs() < 1e-12);
    assert!((a.eval(-0.03).expect("tread").slope - 0.05).abs() < 1e-9);
    let fl = a.eval(0.038).expect("flank");
    assert!((fl.z - 0.010).abs() < 1e-6, "{}", fl.z);
    assert!((fl.slope.atan().to_degrees() - 75.0).abs() < 1e-3);
    assert!((a.top().1 - shapes::aar::FLANGE_HEIGHT).abs() < 1e-6);

    let h = shapes::heumann();
    assert!(h.eval(0.0).expect("taping").z.abs() < 1e-9);
    let fl = h.eval(0.038).expect("flank");
    assert!((fl.z - 0.010).abs() < 2e-5, "{}", fl.z);
    let steepest = h
        .points()
        .iter()
        .filter_map(|p| h.eval(p.0).map(|q| q.slope))
        .fold(0.0_f64, f64::max);
    assert!(
        (steepest.atan().to_degrees() - 70.0).abs() < 0.05,
        "{}",
        steepest.atan().to_degrees()
    );
    assert!(h.y_range().0 < -0.045);
    assert!((h.top().1 - 0.0322).abs() < 1e-4, "{:?}", h.top());
    assert!(h.y_range().1 < 0.070);

    let c = shapes::cone(0.05, None).expect("valid");
    for k in 0..100 {
        let y = -0.055 + k as f64 * 1.1e-3;
        assert!((c.eval(y).expect("inside").z - 0.05 * y).abs() < 1e-15);
    }
    let cf = shapes::cone(0.05, Some(0.008)).expect("valid");
    // Away from the flange (4 mm before its root) the tread is still z = λy to 1e-12 m.
    for k in 0..60 {
        let y = -0.058 + k as f64 * 1e-3;
        assert!(
            (cf.eval(y).expect("tread").z - 0.05 * y).abs() < 1e-12,
            "y = {y}"
        );
    }
    assert!(cf.top().1 > 0.027);
    assert!(matches!(
        shapes::cone(-0.1, None),
        Err(ProfileError::InvalidParameter {
            name: "conicity",
            ..
        })
    ));

    let r = shapes::worn_aar_rail();
    assert_eq!(r.top(), (0.0, 0.0));
    assert!((r.curvature(0.0).expect("top") - 1.0 / 0.3).abs() < 0.05);
}

/// `read_file` and `ProfileSpec::File` dispatch on the extension and read the project's own copy
/// of the benchmark files (not `/work/shared`), giving the same points as the embedded text.
#[test]
fn file_reader_matches_embedded_data() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/profiles");
    let rail = read_file(
        &dir.join("MBench_UIC60_v3.prr"),
        ProfileKind::Rail,
        ImportOptions::default(),
    )
    .expect("readable");
    assert_eq!(rail.points(), shapes::uic60().points());
    let spec: ProfileSpec = dir
        .join("MBench_S1002_v3.prw")
        .display()
        .to_string()
        .parse()
        .expect("path");
    let wheel = spec.build(ProfileKind::Wheel).expect("readable");
    assert_eq!(wheel.points(), shapes::s1002_benchmark().points());
    assert!(matches!(
        spec.build(ProfileKind::Rail),
        Err(ProfileError::WrongKind {
            expected: ProfileKind::Rail,
            found: ProfileKind::Wheel,
            ..
        })
    ));
}

/// Specs serialise as their string form (for parameter decks) and unknown names are rejected
/// on deserialisation with the spec error.
#[test]
fn specs_serialise_as_strings() {
    let spec = ProfileSpec::Cone {
        conicity: 0.05,
        flange_clearance: None,
    };
    let json = serde_json::to_string(&spec).expect("serialises");
    assert_eq!(json, "\"cone:0.05\"");
    assert_eq!(
        serde_json::from_str::<ProfileSpec>(&json).expect("parses"),
        spec
    );
    let err = serde_json::from_str::<ProfileSpec>("\"s1003\"").unwrap_err();
    assert!(
        err.to_string()
            .contains("unknown profile specification `s1003`"),
        "{err}"
    );
}
