use super::*;
use crate::contact::profile::{shapes, Profile, ProfileError, ProfileKind};
use crate::BlockError;

const LAMBDA: f64 = 0.05;

fn table(wheel: &Profile, rail: &Profile, options: &TableOptions) -> ContactTable {
    ContactTable::build(
        wheel,
        rail,
        &TrackGeometry::default(),
        &WheelsetGeometryParams::default(),
        options,
    )
    .expect("table builds")
}

fn coarse() -> TableOptions {
    TableOptions {
        step: 1e-4,
        ..TableOptions::default()
    }
}

/// Cone of conicity λ on knife-edge rails under the taping lines: the exact rigid solution
/// (derived in the module docs; `b` taping-line half spacing, `r0` nominal radius, `φ` roll)
///
/// `y = sin φ (b cos φ / λ − r0 − λ b (1 − cos φ))`, `Δr = 2 b sin φ`,
/// `zc = (r0 + λ b (1 − cos φ) + y sin φ) / cos φ`, wheelset-frame contact angle `atan λ`,
///
/// holds at every sample to 1e-12 relative. Its small-`y` limit is `Δr = 2 λ* y` with
/// `λ* = λ b / (b − λ r0)`: the textbook `Δr = 2λy` (e.g. Wickens 2003, ch. 2) without the
/// roll-induced lateral shift of the contact points, which this rigid model includes.
#[test]
fn cone_on_knife_edge_matches_closed_form() {
    let ws = WheelsetGeometryParams::default();
    let (b, r0) = (ws.taping_line_half_spacing(), ws.nominal_radius);
    for flange in [None, Some(0.008)] {
        let wheel = shapes::cone(LAMBDA, flange).expect("valid cone");
        let t = table(
            &wheel,
            &shapes::knife_edge(),
            &TableOptions {
                y_min: -0.006,
                y_max: 0.006,
                ..coarse()
            },
        );
        let zc0 = r0;
        for s in t.samples() {
            let (sn, c) = s.roll.sin_cos();
            let y_closed = sn * (b * c / LAMBDA - r0 - LAMBDA * b * (1.0 - c));
            assert!(
                (y_closed - s.y).abs() <= 1e-12 * s.y.abs().max(1e-3),
                "y {} vs {}",
                s.y,
                y_closed
            );
            let dr = s.left.tread.rolling_radius - s.right.tread.rolling_radius;
            // 1e-12 relative, plus a few ulps of the 0.46 m radii whose difference Δr is.
            assert!(
                (dr - 2.0 * b * sn).abs() <= 1e-12 * dr.abs() + 4e-16,
                "Δr {dr}"
            );
            assert!((s.left.tread.contact_angle - s.roll - LAMBDA.atan()).abs() < 1e-12);
            assert!((s.right.tread.contact_angle + s.roll - LAMBDA.atan()).abs() < 1e-12);
            let zc = (r0 + LAMBDA * b * (1.0 - c) + s.y * sn) / c;
            assert!(
                (s.rise - (zc - zc0)).abs() < 1e-12,
                "rise {} vs {}",
                s.rise,
                zc - zc0
            );
            assert!(s.left.flange.is_none() && s.right.flange.is_none());
            assert!(
                (s.left.tread.contact_y - (b - s.y)).abs() < 1e-12
                    && (s.right.tread.contact_y + b + s.y).abs() < 1e-12
            );
            assert!(
                (s.left.tread.rail_lateral_curvature
                    - 1.0 / shapes::KNIFE_EDGE_NOMINAL_CROWN_RADIUS)
                    .abs()
                    < 1e-12
            );
            // Straight tread: the spline's response to the flange-root curvature jump has decayed
            // to far below the rail's 3.3 1/m.
            assert!(s.left.tread.wheel_lateral_curvature.abs() < 1e-6);
        }
        // Linear limit.
        let lam_star = LAMBDA * b / (b - LAMBDA * r0);
        let (dr, ddr) = t.delta_r(1e-5).expect("inside");
        assert!((dr / (2.0 * 1e-5) - lam_star).abs() < 1e-6 * lam_star);
        assert!((ddr / 2.0 - lam_star).abs() < 1e-6 * lam_star);
    }
}

/// EN 15302 equivalent conicity of the coned wheelset on knife edges equals its (effective)
/// conicity `λ* = λ b/(b − λ r0)` at every amplitude from 1 to 7.5 mm to 1e-6 relative:
/// `Δr` is linear to O(φ²) ≈ 3e-7, so the Klingel wavelength `2π √(b r0 / λ*)` (with EN 15302's
/// nominal `e = b`) is amplitude independent.
#[test]
fn cone_equivalent_conicity_is_its_conicity() {
    let ws = WheelsetGeometryParams::default();
    let (b, r0) = (ws.taping_line_half_spacing(), ws.nominal_radius);
    let t = table(
        &shapes::cone(LAMBDA, None).expect("valid"),
        &shapes::knife_edge(),
        &TableOptions {
            y_min: -0.009,
            y_max: 0.009,
            ..coarse()
        },
    );
    let lam_star = LAMBDA * b / (b - LAMBDA * r0);
    let points = equivalent_conicity(&t, &ConicityOptions::default()).expect("conicity");
    assert_eq!(points.len(), 14);
    for p in &points {
        assert!(
            (p.conicity - lam_star).abs() < 1e-6 * lam_star,
            "A = {}: {} vs {}",
            p.amplitude,
            p.conicity,
            lam_star
        );
        let klingel = 2.0 * std::f64::consts::PI * (b * r0 / lam_star).sqrt();
        assert!((p.wavelength - klingel).abs() < 1e-5 * klingel);
        assert!(p.centre.abs() < 1e-9);
    }
    assert!(
        (points[0].amplitude - 1e-3).abs() < 1e-15 && (points[13].amplitude - 7.5e-3).abs() < 1e-15
    );
}

/// A symmetric wheelset on a symmetric track: `Δr(y)` and roll are odd, rise even, and
/// `γ_L(y) = γ_R(−y)`, `r_L(y) = r_R(−y)` (mirror symmetry of the assembly; both halves of the
/// table are computed by independent marches, so this checks the side conventions). Tolerance
/// 1e-9 (m, rad), well above rounding.
#[test]
fn symmetric_pairs_give_odd_delta_r() {
    let pairs = [
        (shapes::s1002(), shapes::uic60()),
        (shapes::aar_1in20(), shapes::worn_aar_rail()),
        (shapes::heumann(), shapes::worn_aar_rail()),
    ];
    for (w, r) in &pairs {
        let t = table(
            w,
            r,
            &TableOptions {
                step: 2e-4,
                ..TableOptions::default()
            },
        );
        let s = t.samples();
        let n = s.len();
        for k in 0..n {
            let (a, m) = (&s[k], &s[n - 1 - k]);
            assert!((a.y + m.y).abs() < 1e-12);
            let dra = a.left.tread.rolling_radius - a.right.tread.rolling_radius;
            let drm = m.left.tread.rolling_radius - m.right.tread.rolling_radius;
            assert!(
                (dra + drm).abs() < 1e-9,
                "{} y = {}: {dra} vs {drm}",
                w.label(),
                a.y
            );
            assert!((a.left.tread.contact_angle - m.right.tread.contact_angle).abs() < 1e-9);
            assert!((a.left.tread.rolling_radius - m.right.tread.rolling_radius).abs() < 1e-9);
            assert!((a.roll + m.roll).abs() < 1e-9 && (a.rise - m.rise).abs() < 1e-9);
            match (a.left.flange, m.right.flange) {
                (Some(f), Some(g)) => assert!((f.gap - g.gap).abs() < 1e-9),
                (None, None) => {}
                other => panic!("{} y = {}: flange asymmetry {other:?}", w.label(), a.y),
            }
        }
    }
}

/// The flange contact angle reaches the flank angle: S1002's section E is a 70.0° straight flank
/// (EN 13715, slope 2.7475), so the largest wheelset-frame contact angle on the S1002/UIC60 tread
/// branch is 70.0° (within 0.05°); the AAR-style flange patch touches (gap → 0) at the 75° flank
/// angle (within 0.05°).
#[test]
fn flange_contact_angle_approaches_flank_angle() {
    let t = table(
        &shapes::s1002(),
        &shapes::uic60(),
        &TableOptions {
            y_min: 0.0,
            ..coarse()
        },
    );
    let max = t
        .samples()
        .iter()
        .map(|s| (s.left.tread.contact_angle - s.roll).to_degrees())
        .fold(0.0, f64::max);
    assert!((max - 70.0).abs() < 0.05, "S1002 max contact angle {max}°");

    let t = table(
        &shapes::aar_1in20(),
        &shapes::worn_aar_rail(),
        &TableOptions {
            y_min: 0.0,
            y_max: 0.008,
            ..coarse()
        },
    );
    let touch = t
        .samples()
        .windows(2)
        .find(|w| {
            w[0].left.flange.is_some_and(|f| f.gap > 0.0)
                && w[1].left.flange.is_some_and(|f| f.gap <= 0.0)
        })
        .expect("flange touches");
    let f = touch[1].left.flange.expect("flange");
    assert!(
        ((f.contact_angle - touch[1].roll).to_degrees() - 75.0).abs() < 0.05,
        "{}",
        f.contact_angle.to_degrees()
    );
}

/// Nagurka (1983) contrasts the new AAR 1:20 wheel on worn rail (two-point contact in
/// flanging) with the Heumann wheel (single-point contact). The representative AAR pair has
/// tread and flange minima both touching at about y = 5.9 mm and a penetrating flange beyond;
/// the Heumann pair has a single contact point (no flange patch over ±15 mm) that moves
/// continuously (no jump within ±12 mm).
#[test]
fn aar_pair_has_two_point_contact_and_heumann_does_not() {
    let t = table(&shapes::aar_1in20(), &shapes::worn_aar_rail(), &coarse());
    let two: Vec<f64> = t
        .samples()
        .iter()
        .filter(|s| s.two_point(0.0))
        .map(|s| s.y)
        .collect();
    assert!(!two.is_empty());
    let onset = two
        .iter()
        .copied()
        .filter(|&y| y > 0.0)
        .fold(f64::INFINITY, f64::min);
    assert!((onset - 0.0059).abs() < 5e-4, "two-point onset at {onset}");
    // Separated tread and flange points: > 30 mm apart at onset.
    let s = t.samples().iter().find(|s| s.y == onset).expect("sample");
    let f = s.left.flange.expect("flange patch");
    assert!(f.wheel_y - s.left.tread.wheel_y > 0.03);
    let sep = s.patch_separation();
    assert!(
        sep[0].is_some_and(|d| d > 0.03) && sep[1].is_none(),
        "{sep:?}"
    );
    let ranges = t.two_point_ranges(0.0);
    assert_eq!(ranges.len(), 2, "{ranges:?}");
    assert!((ranges[1].0 - onset).abs() < 1e-12 && (ranges[1].1 - 0.015).abs() < 1e-9);
    // Interpolated flange gap is consistent and reported only where tabulated.
    let c = t.evaluate(onset - 0.5e-4).expect("inside");
    assert!(c.left.flange.is_some() && c.right.flange.is_none());
    assert!(c.left.flange.is_some_and(|f| f.d_gap < 0.0));

    let t = table(&shapes::heumann(), &shapes::worn_aar_rail(), &coarse());
    assert!(t
        .samples()
        .iter()
        .all(|s| s.left.flange.is_none() && s.right.flange.is_none()));
    // No jump of the contact point while |y| ≤ 12 mm. (Beyond ≈ 12.7 mm the rigid wheelset has
    // climbed the flange by more than 3 mm and the contact jumps over the flange tip: rigid
    // derailment geometry, not a two-point contact.)
    assert!(t
        .samples()
        .iter()
        .filter(|s| s.y.abs() <= 0.012)
        .all(|s| !s.branch_switch));
    // …and its contact runs continuously up to the flange root (contact angle > 40°).
    let max = t
        .samples()
        .iter()
        .map(|s| s.left.tread.contact_angle)
        .fold(0.0, f64::max);
    assert!(max.to_degrees() > 40.0, "{}", max.to_degrees());
}

/// Equivalent conicity of new S1002 on UIC60 1:40, gauge 1435 mm, flange-back spacing 1360 mm,
/// r0 = 0.46 m. This is a plausibility check, not a validation: the project brief quotes "about
/// 0.1–0.2 at 3 mm amplitude" for this nominal pair, and no primary table for exactly this
/// combination could be found with the available search tools. Accepted range 0.10–0.25 at
/// ŷ = 3 mm (measured: 0.184). The contact-point jump of this pair at |y| ≈ 0.25 mm (see the
/// module docs) makes the conicity larger at small amplitude (measured 0.37 at 1 mm), which is
/// checked qualitatively.
#[test]
fn s1002_uic60_equivalent_conicity_is_plausible() {
    let t = table(
        &shapes::s1002(),
        &shapes::uic60(),
        &TableOptions {
            y_min: -0.009,
            y_max: 0.009,
            ..TableOptions::default()
        },
    );
    let opts = ConicityOptions {
        amplitudes: vec![1e-3, 3e-3],
        ..ConicityOptions::default()
    };
    let c = equivalent_conicity(&t, &opts).expect("conicity");
    assert!(
        c[1].conicity > 0.10 && c[1].conicity < 0.25,
        "λe(3 mm) = {}",
        c[1].conicity
    );
    assert!(c[0].conicity > c[1].conicity);
}

/// The interpolant's reported derivatives are the exact derivatives of its values: central
/// differences (h = 1e-7 m) of `evaluate` agree with the `d_*` fields to 1e-5 relative inside
/// cells, and values are continuous across grid nodes (Hermite C¹).
#[test]
fn interpolant_derivatives_are_consistent() {
    let t = table(
        &shapes::s1002(),
        &shapes::uic60(),
        &TableOptions {
            y_min: -0.004,
            y_max: 0.004,
            ..coarse()
        },
    );
    let step = t.step();
    for k in [3.3, 10.5, 27.25, 41.7, 60.9] {
        let y = -0.004 + k * step;
        let c = t.evaluate(y).expect("inside");
        let h = 1e-7 * step / 1e-4;
        let p = t.evaluate(y + h).expect("inside");
        let m = t.evaluate(y - h).expect("inside");
        let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
        let close = |d: f64, f: f64| (d - f).abs() <= 1e-5 * d.abs().max(f.abs()).max(1e-6);
        assert!(close(c.d_roll, fd(p.roll, m.roll)));
        assert!(close(c.d_rise, fd(p.rise, m.rise)));
        for (a, b, cc) in [(&p.left, &m.left, &c.left), (&p.right, &m.right, &c.right)] {
            assert!(close(
                cc.tread.d_rolling_radius,
                fd(a.tread.rolling_radius, b.tread.rolling_radius)
            ));
            assert!(close(
                cc.tread.d_contact_angle,
                fd(a.tread.contact_angle, b.tread.contact_angle)
            ));
            assert!(close(
                cc.tread.d_contact_y,
                fd(a.tread.contact_y, b.tread.contact_y)
            ));
        }
    }
    // At a node the interpolant reproduces the sample.
    let s = t.samples()[17];
    let c = t.evaluate(s.y).expect("node");
    assert!(
        (c.roll - s.roll).abs() < 1e-15
            && (c.left.tread.rolling_radius - s.left.tread.rolling_radius).abs() < 1e-15
    );
}

/// Bad input gives typed errors naming the offending thing.
#[test]
fn bad_input_gives_typed_errors() {
    let (w, r) = (shapes::s1002(), shapes::uic60());
    let ws = WheelsetGeometryParams::default();
    let bad_track = TrackGeometry {
        gauge: f64::NAN,
        ..TrackGeometry::default()
    };
    assert!(matches!(
        ContactTable::build(&w, &r, &bad_track, &ws, &coarse()),
        Err(GeometryError::InvalidParameter { name: "gauge", .. })
    ));
    let bad = TableOptions {
        step: 0.0,
        ..coarse()
    };
    assert!(matches!(
        ContactTable::build(&w, &r, &TrackGeometry::default(), &ws, &bad),
        Err(GeometryError::InvalidParameter { name: "step", .. })
    ));
    assert!(matches!(
        ContactTable::build(&r, &w, &TrackGeometry::default(), &ws, &coarse()),
        Err(GeometryError::Profile(ProfileError::WrongKind {
            expected: ProfileKind::Wheel,
            ..
        }))
    ));
    let spec = |s: &str| {
        s.parse::<crate::contact::profile::ProfileSpec>()
            .expect("known")
    };
    let t = ContactTable::build_from_specs(
        &spec("cone:0.1"),
        &spec("knife-edge"),
        &TrackGeometry::default(),
        &ws,
        &TableOptions {
            y_min: -0.002,
            y_max: 0.002,
            ..coarse()
        },
    )
    .expect("builds");
    assert_eq!(t.y_range(), (-0.002, 0.002));
    match t.evaluate(0.003) {
        Err(BlockError::OutOfRange {
            input: "y",
            value,
            min,
            max,
            ..
        }) => {
            assert_eq!((value, min, max), (0.003, -0.002, 0.002));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        t.evaluate(f64::NAN),
        Err(BlockError::NotFinite { input: "y", .. })
    ));
    let opts = ConicityOptions {
        amplitudes: vec![3e-3],
        ..ConicityOptions::default()
    };
    assert!(matches!(
        equivalent_conicity(&t, &opts),
        Err(GeometryError::AmplitudeOutOfRange { .. })
    ));
}

/// Fast path against an independent one: the S1002 generated from the EN 13715 polynomials and
/// the 399-point benchmark file give the same contact table on UIC60 (rolling radius difference
/// within 2e-6 m, roll within 1e-7 rad) at samples away from the two contact jumps of this
/// pair; and the tread's lateral curvature at the centred contact point equals the polynomial's
/// `−F''(S)/(1+F'²)^{3/2}` (section B of EN 13715) within 1 %.
#[test]
fn s1002_polynomial_and_benchmark_tables_agree() {
    let opts = TableOptions {
        y_min: -0.004,
        y_max: 0.004,
        step: 2e-4,
        ..TableOptions::default()
    };
    let a = table(&shapes::s1002(), &shapes::uic60(), &opts);
    let b = table(&shapes::s1002_benchmark(), &shapes::uic60(), &opts);
    let mut compared = 0;
    for (sa, sb) in a.samples().iter().zip(b.samples()) {
        if (sa.y.abs() - 2.5e-4).abs() < 3e-4
            || (sa.left.tread.wheel_y - sb.left.tread.wheel_y).abs() > 1e-3
        {
            continue;
        }
        compared += 1;
        let da = sa.left.tread.rolling_radius - sa.right.tread.rolling_radius;
        let db = sb.left.tread.rolling_radius - sb.right.tread.rolling_radius;
        assert!((da - db).abs() < 2e-6, "y = {}: {da} vs {db}", sa.y);
        assert!((sa.roll - sb.roll).abs() < 1e-7);
    }
    assert!(compared > 30, "{compared}");
    let c = a
        .samples()
        .iter()
        .find(|s| s.y == 0.0)
        .expect("centre")
        .left
        .tread;
    let s = -c.wheel_y * 1e3;
    let h = 1e-3;
    let f = |s: f64| shapes::s1002_radius_increment_mm(s).expect("inside");
    let f1 = (f(s + h) - f(s - h)) / (2.0 * h);
    let f2 = (f(s + h) - 2.0 * f(s) + f(s - h)) / (h * h) * 1e3; // 1/m
    let kappa = -f2 / (1.0 + f1 * f1).powf(1.5);
    assert!(
        (c.wheel_lateral_curvature - kappa).abs() < 0.01 * kappa.abs(),
        "{} vs {kappa}",
        c.wheel_lateral_curvature
    );
    assert!(c.rail_lateral_curvature > 0.0);
}

/// With [`RollKinematics::NoLateralShift`] (roll changes heights only) the cone on knife edges is
/// the textbook pair exactly (Wickens 2003, ch. 2): `Δr = 2λy` to 1e-12 relative (plus a few
/// ulps of the radii), `tan φ = λy/b`, `zc = r0 cos φ + y sin φ`, track-frame contact angle
/// `atan(λ cos φ + sin φ)` on the left wheel; and the EN 15302 equivalent conicity is `λ` to 1e-6
/// at all amplitudes 1–7.5 mm.
#[test]
fn textbook_kinematics_give_exactly_two_lambda_y() {
    let ws = WheelsetGeometryParams::default();
    let (b, r0) = (ws.taping_line_half_spacing(), ws.nominal_radius);
    let opts = TableOptions {
        y_min: -0.009,
        y_max: 0.009,
        kinematics: RollKinematics::NoLateralShift,
        ..coarse()
    };
    for flange in [None, Some(0.012)] {
        let wheel = shapes::cone(LAMBDA, flange).expect("valid cone");
        let t = table(&wheel, &shapes::knife_edge(), &opts);
        for s in t.samples() {
            let dr = s.left.tread.rolling_radius - s.right.tread.rolling_radius;
            assert!(
                (dr - 2.0 * LAMBDA * s.y).abs() <= 1e-12 * dr.abs() + 4e-16,
                "y = {}: {dr}",
                s.y
            );
            assert!((s.roll.tan() - LAMBDA * s.y / b).abs() < 1e-15);
            let (sn, c) = s.roll.sin_cos();
            assert!((s.rise - (r0 * c + s.y * sn - r0)).abs() < 1e-15);
            assert!((s.left.tread.contact_angle - (LAMBDA * c + sn).atan()).abs() < 1e-12);
        }
        if flange.is_none() {
            let c = equivalent_conicity(&t, &ConicityOptions::default()).expect("conicity");
            assert!(
                c.iter()
                    .all(|p| (p.conicity - LAMBDA).abs() < 1e-6 * LAMBDA),
                "{c:?}"
            );
        }
    }
}

/// Options deserialise with defaults for missing fields (parameter decks).
#[test]
fn options_deserialise_with_defaults() {
    let o: TableOptions =
        serde_json::from_str(r#"{"step": 1e-4, "kinematics": "no_lateral_shift"}"#).expect("valid");
    assert_eq!(o.step, 1e-4);
    assert_eq!(o.kinematics, RollKinematics::NoLateralShift);
    assert_eq!(o.y_max, TableOptions::default().y_max);
    let t: TrackGeometry = serde_json::from_str(r#"{"gauge": 1.43}"#).expect("valid");
    assert_eq!((t.gauge, t.gauge_depth), (1.43, 0.014));
}

/// FNV-1a digest of every field of every sample of a table (bit patterns).
fn digest(t: &ContactTable) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut put = |x: f64| {
        for b in x.to_bits().to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for s in t.samples() {
        put(s.y);
        put(s.roll);
        put(s.rise);
        put(f64::from(u8::from(s.branch_switch)));
        for w in [s.left, s.right] {
            for p in std::iter::once(w.tread).chain(w.flange) {
                for v in [
                    p.rolling_radius,
                    p.contact_angle,
                    p.contact_y,
                    p.gap,
                    p.wheel_lateral_curvature,
                    p.rail_lateral_curvature,
                    p.wheel_y,
                    p.rail_y,
                ] {
                    put(v);
                }
            }
        }
    }
    h
}

/// Build time (best of 5) and sample digest of the default tables of the built-in pairs:
/// `cargo test --release -p railcurve-runtime --lib table_build_timing -- --ignored --nocapture`.
#[test]
#[ignore = "a measurement, not a check"]
fn table_build_timing() {
    let pairs = [
        ("aar-1in20", "worn-aar"),
        ("s1002", "uic60"),
        ("heumann", "worn-aar"),
        ("cone:0.05", "knife-edge"),
    ];
    for (w, r) in pairs {
        let wheel: crate::contact::profile::ProfileSpec = w.parse().expect("spec");
        let rail: crate::contact::profile::ProfileSpec = r.parse().expect("spec");
        let options = TableOptions {
            kinematics: if r == "knife-edge" {
                RollKinematics::NoLateralShift
            } else {
                RollKinematics::Rigid
            },
            ..TableOptions::default()
        };
        let mut best = f64::INFINITY;
        let mut d = 0;
        for _ in 0..5 {
            let t0 = std::time::Instant::now();
            let t = ContactTable::build_from_specs(
                &wheel,
                &rail,
                &TrackGeometry::default(),
                &WheelsetGeometryParams::default(),
                &options,
            )
            .expect("builds");
            best = best.min(t0.elapsed().as_secs_f64());
            d = digest(&t);
        }
        let t0 = std::time::Instant::now();
        let _ = (
            wheel.build(crate::contact::profile::ProfileKind::Wheel),
            rail.build(crate::contact::profile::ProfileKind::Rail),
        );
        let profiles = t0.elapsed().as_secs_f64();
        println!(
            "{w} on {r}: {:.2} ms (profiles {:.2} ms), digest {d:016x}",
            best * 1e3,
            profiles * 1e3
        );
    }
}

/// The builder's scan of the gap (wheel heights tabulated once, one `sin_cos` a scan, the rail
/// interval walked) finds the same minima, bit for bit, as the plain evaluation of the gap at
/// every scan point, on both sides, both kinematics, at excursions and rolls across the table.
#[test]
fn prepared_scan_is_bit_identical_to_plain_scan() {
    let wheel = shapes::aar_1in20();
    let rail = shapes::worn_aar_rail()
        .rotated((1.0_f64 / 40.0).atan())
        .expect("rotates");
    for kinematics in [RollKinematics::Rigid, RollKinematics::NoLateralShift] {
        let plain = super::solve::Assembly {
            wheel: wheel.spline().expect("curve").clone(),
            rail: rail.spline().cloned(),
            knife_curvature: 0.0,
            b: 0.75,
            r0: 0.46,
            y_ref: 0.7175,
            scan_step: 2.5e-4,
            kinematics,
            scan_z: Vec::new(),
        };
        let prepared = plain.clone().prepare_scan();
        assert!(!prepared.scan_z.is_empty());
        let mut found = 0;
        for y in [-0.012, -3e-3, 0.0, 2.5e-4, 4.9e-3, 0.011] {
            for phi in [-2e-3, 0.0, 1e-3] {
                for s in [1.0, -1.0] {
                    let m = prepared.scan_minima(s, y, phi);
                    found += m.len();
                    assert_eq!(
                        plain.scan_minima(s, y, phi),
                        m,
                        "y = {y}, φ = {phi}, side {s}"
                    );
                }
            }
        }
        assert!(found >= 36, "{found} minima: the profiles must overlap");
    }
}

/// The binary encoding round-trips: the decoded table has the same samples and gives
/// bit-identical lookups (values and derivatives, flange patches included) everywhere in its
/// range; every truncation and a wrong version or count are typed errors, never a panic or
/// another table.
#[test]
fn binary_encoding_round_trips_and_rejects_damage() {
    let pairs = [
        (
            shapes::aar_1in20(),
            shapes::worn_aar_rail(),
            RollKinematics::Rigid,
        ),
        (
            shapes::cone(LAMBDA, Some(0.008)).expect("cone"),
            shapes::knife_edge(),
            RollKinematics::NoLateralShift,
        ),
    ];
    for (wheel, rail, kinematics) in pairs {
        let options = TableOptions {
            kinematics,
            ..coarse()
        };
        let t = table(&wheel, &rail, &options);
        let bytes = t.to_bytes();
        let back = ContactTable::from_bytes(&bytes, t.name()).expect("decodes");
        assert_eq!(back.samples(), t.samples());
        assert_eq!(back.y_range(), t.y_range());
        assert_eq!(back.left_rail_reference(), t.left_rail_reference());
        assert_eq!(back.gauge_point(), t.gauge_point());
        assert_eq!((back.track(), back.wheelset()), (t.track(), t.wheelset()));
        let (lo, hi) = t.y_range();
        for k in 0..=1000 {
            let y = lo + (hi - lo) * k as f64 / 1000.0;
            assert_eq!(back.evaluate(y), t.evaluate(y), "y = {y}");
        }
        assert_eq!(back.to_bytes(), bytes);
        assert_eq!(
            ContactTable::from_bytes(&bytes, "other")
                .expect("decodes")
                .name(),
            "other"
        );
        for cut in (0..bytes.len()).step_by(97).chain([bytes.len() - 1]) {
            assert!(
                ContactTable::from_bytes(&bytes[..cut], "t").is_err(),
                "cut {cut}"
            );
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(
            ContactTable::from_bytes(&longer, "t").err(),
            Some(TableDecodeError::Invalid("trailing bytes"))
        );
        let mut version = bytes.clone();
        version[0] ^= 0x40;
        assert!(matches!(
            ContactTable::from_bytes(&version, "t"),
            Err(TableDecodeError::Version { .. })
        ));
        let mut count = bytes.clone();
        count[4 + 15 * 8..4 + 16 * 8].copy_from_slice(&u64::MAX.to_le_bytes());
        assert!(ContactTable::from_bytes(&count, "t").is_err());
        let mut step = bytes.clone();
        step[4 + 8..4 + 16].copy_from_slice(&(-1.0f64).to_le_bytes());
        assert!(ContactTable::from_bytes(&step, "t").is_err());
        // The gauge reference kind (word 9) must be 0, 1 or 2.
        let mut reference = bytes.clone();
        reference[4 + 9 * 8..4 + 10 * 8].copy_from_slice(&7.0f64.to_le_bytes());
        assert_eq!(
            ContactTable::from_bytes(&reference, "t").err(),
            Some(TableDecodeError::Invalid("gauge reference or gauge point"))
        );
    }
}

/// An upright rail head of known geometry: a crown arc of radius [`CROWN_R`] with its top at
/// the origin, from `y = −20 mm` to `y = +20 mm`, then straight faces falling at
/// [`FACE_ANGLE`] from the horizontal down to `z = −40 mm` on both sides (the gauge face at
/// `+y`); knots every 0.25 mm.
fn crown_and_face_rail() -> Profile {
    let (r, kink, m) = (CROWN_R, 0.020, FACE_ANGLE.tan());
    let crown = |y: f64| -(r - (r * r - y * y).sqrt());
    let zk = crown(kink);
    // Both faces fall at the same angle from the ends of the crown, to 40 mm below the top.
    let end = kink + (0.040 + zk) / m;
    // Knots on multiples of 0.25 mm, so that one lies within 0.02 mm of the inclined crown's
    // top at 1:20 and 1:40 (at y = −R sin α before the rotation: −14.98 mm, −7.50 mm).
    let n = (end / 2.5e-4).ceil() as i64;
    let pts: Vec<(f64, f64)> = (-n..=n)
        .map(|k| {
            let y = 2.5e-4 * k as f64;
            let z = if y.abs() <= kink {
                crown(y)
            } else {
                zk - m * (y.abs() - kink)
            };
            (y, z)
        })
        .collect();
    Profile::from_points("crown-and-face", ProfileKind::Rail, &pts, None).expect("valid rail")
}

/// Crown radius of [`crown_and_face_rail`], m (the UIC60 crown, EN 13674-1).
const CROWN_R: f64 = 0.300;
/// Gauge-face angle of [`crown_and_face_rail`] from the horizontal, rad.
const FACE_ANGLE: f64 = std::f64::consts::FRAC_PI_3;

/// Where the gauge is measured moves the rails by the amount the geometry says.
///
/// The crown-and-face rail, upright, is laid at 1:20 (`α = atan(1/20)`): rotated about its
/// origin, its crown's highest point rises to `R (1 − cos α) = 0.3743 mm` above the origin, and
/// its gauge face falls at `60° + α` from the horizontal. The gauge point 14 mm below the
/// origin is therefore `R (1 − cos α)` lower on the face than the one 14 mm below the top, and
/// `Δy = R (1 − cos α) / tan(60° + α) = 0.1918 mm` farther toward the gauge side; the rail is
/// placed with its gauge point at half the gauge, so each rail moves outward by `Δy` (to
/// 1e-6 mm: the face is straight between knots, so the spline is exact there, and a knot lies
/// within 0.02 mm of the crown's top). At 1:40 the same
/// head moves by 0.0510 mm. An explicit gauge point equal to the origin one (given in the
/// profile's own, unrotated coordinates) reproduces the origin placement; a point outside the
/// profile is a typed error.
#[test]
fn gauge_reference_moves_the_rails_by_the_hand_computed_amount() {
    let (wheel, rail) = (
        shapes::cone(0.05, None).expect("cone"),
        crown_and_face_rail(),
    );
    let ws = WheelsetGeometryParams::default();
    let opts = TableOptions {
        y_min: -0.002,
        y_max: 0.002,
        step: 1e-3,
        ..TableOptions::default()
    };
    for (n, expected_mm) in [(20.0_f64, 0.1918), (40.0, 0.0510)] {
        let alpha = (1.0 / n).atan();
        let build = |reference: GaugeReference| {
            let track = TrackGeometry {
                rail_inclination: alpha,
                gauge_reference: reference,
                ..TrackGeometry::default()
            };
            ContactTable::build(&wheel, &rail, &track, &ws, &opts)
                .unwrap_or_else(|e| panic!("1:{n} {reference:?}: {e}"))
        };
        let (top, origin) = (build(GaugeReference::Top), build(GaugeReference::Origin));
        let rise = CROWN_R * (1.0 - alpha.cos());
        let shift = rise / (FACE_ANGLE + alpha).tan();
        assert!((shift * 1e3 - expected_mm).abs() < 1e-4, "1:{n}: {shift}");
        let moved = origin.left_rail_reference() - top.left_rail_reference();
        assert!(
            (moved - shift).abs() < 1e-9,
            "1:{n}: moved {moved} m, expected {shift} m"
        );
        let (gt, go) = (
            top.gauge_point().expect("curve rail"),
            origin.gauge_point().expect("curve rail"),
        );
        assert!((go.rail_z + 0.014).abs() < 1e-15);
        assert!((gt.rail_z - (rise - 0.014)).abs() < 1e-8, "{gt:?}");
        // The same point given explicitly, in the profile's own (unrotated) coordinates.
        let (s, c) = alpha.sin_cos();
        let (y, z) = (go.rail_y * c - go.rail_z * s, go.rail_y * s + go.rail_z * c);
        let explicit = build(GaugeReference::Point { y, z });
        assert!((explicit.left_rail_reference() - origin.left_rail_reference()).abs() < 1e-12);
        assert_eq!(explicit.samples().len(), origin.samples().len());
    }
    let track = TrackGeometry {
        gauge_reference: GaugeReference::Point { y: 0.09, z: 0.0 },
        ..TrackGeometry::default()
    };
    assert!(matches!(
        ContactTable::build(&wheel, &rail, &track, &ws, &opts),
        Err(GeometryError::GaugePointOutside { .. })
    ));
    let track = TrackGeometry {
        gauge_reference: GaugeReference::Point { y: 1e300, z: 0.0 },
        ..TrackGeometry::default()
    };
    assert!(matches!(
        ContactTable::build(&wheel, &rail, &track, &ws, &opts),
        Err(GeometryError::InvalidParameter {
            name: "gauge_point.y",
            ..
        })
    ));
}
