//! Dynamic curving is consistent with steady curving: after a curve entry through a spiral the
//! integrated motion settles on the steady-state equilibrium of the curve (the seed's Table 5.1
//! compares the two), and the integration reports its status.

use railcurve::runtime::Model;
use railcurve::setup::{Assembly, SetupSpec, TableCache};
use railcurve::simulate::{curve_entry, CurveEntry};
use railcurve::studies::balanced_case;

/// A built-in model on its default deck with overrides, AAR 1:20 wheels on worn AAR rail.
fn build(model: &str, overrides: &[&str]) -> Assembly {
    let mut s = SetupSpec::builtin(model)
        .contact("wheel", "aar-1in20")
        .contact("rail", "worn-aar");
    for o in overrides {
        let (k, v) = o.split_once('=').unwrap();
        s = s.set(k, v);
    }
    s.build(&TableCache::new()).unwrap()
}

/// Conventional truck with half carbody entering a 10° curve (6 in superelevation, balance
/// speed) through a 150 ft spiral: at the end of 80 m of curve the leading outer wheel's lateral
/// force and the flanging-wheel work equal the steady-state values within 2 %.
#[test]
fn curve_entry_settles_on_the_steady_state() {
    let a = build("conventional", &[]);
    let (m, setup) = (&a.model, &a.contact);
    let case = balanced_case(10.0).unwrap();
    let run = CurveEntry {
        tangent_m: 5.0,
        spiral_m: 150.0 * 0.3048,
        curve_m: 80.0,
        curvature: case.curvature,
        cant: case.cant,
        speed: case.speed,
        output_every_m: 1.0,
    };
    let r = curve_entry(m.as_ref(), setup, &run).unwrap();
    assert!(r.completed(), "{}", r.status);
    assert!(r.steady.converged, "{}", r.steady.status);
    let w = r.steady.flanging_wheel_work_n.unwrap();
    let f = r.steady.lead().unwrap().outer_wheel_lateral_n;
    let last = r.samples.last().unwrap();
    let (lf, lw) = (
        last.lead_outer_force_n.unwrap(),
        last.flanging_work_n.unwrap(),
    );
    assert!((lf - f).abs() < 0.02 * f.abs(), "{lf} vs steady {f}");
    assert!((lw - w).abs() < 0.02 * w.abs(), "{lw} vs steady {w}");
    // On the tangent, before the spiral, the truck runs centred and does no work.
    assert!(
        r.samples[1].wheelsets[0].0.abs() < 1e-4,
        "{:?}",
        r.samples[1].wheelsets[0]
    );
    let w1 = r.samples[1].flanging_work_n.unwrap();
    assert!(w1 < 1.0, "{w1}");
    // Curve entry loads the flange more than the steady state does, or at least as much (the
    // seed's chapter 5: dynamic forces exceed steady ones).
    let peak = r.peak_lead_outer_force_n().unwrap();
    assert!(peak >= 0.99 * f, "peak {peak} vs steady {f}");
}

/// 250 m of (nearly: curvature 1e-9 1/m) tangent track at 15 m/s, output every metre.
fn tangent_run() -> CurveEntry {
    CurveEntry {
        tangent_m: 250.0,
        spiral_m: 1.0,
        curve_m: 1.0,
        curvature: 1e-9,
        cant: 0.0,
        speed: 15.0,
        output_every_m: 1.0,
    }
}

/// Both rails shifted laterally by `d` everywhere (a pure alignment offset).
fn offset_rails(d: f64) -> railcurve::runtime::track::irregularity::IrregularityTable {
    railcurve::runtime::track::irregularity::IrregularityTable::from_columns(
        vec![-100.0, 1000.0],
        vec![d, d],
        vec![d, d],
    )
    .unwrap()
}

/// The same for the single wheelset (inputs `irr_left`, `irr_right` at `ws`), held only in yaw
/// (k_yaw = 5 MN·m/rad, stable at 15 m/s: Wickens' speed √((r0 l0/λ) k_ψ/(I + m l0²)) is
/// above 100 m/s for these data): with both rails offset by d it runs to y = d within 1 %, since
/// nothing else holds it laterally; on the wheelset on flexible rails, where the offset is the
/// unstressed rail position, likewise.
#[test]
fn alignment_offset_moves_the_single_wheelset_with_the_rails() {
    let d = 2e-3;
    let table = offset_rails(d);
    let run = tangent_run();
    for model in ["wheelset", "wheelset-flexible-rails"] {
        let a = build(model, &["k_yaw=5e6"]);
        let (m, setup) = (&a.model, &a.contact);
        let r = railcurve::simulate::curve_entry_on(m.as_ref(), setup, &run, Some(&table)).unwrap();
        assert!(r.completed(), "{model}: {}", r.status);
        let (y, _) = r.samples.last().unwrap().wheelsets[0];
        assert!(
            (y - d).abs() < 0.01 * d,
            "{model}: wheelset at {y}, rails at {d}"
        );
        // Without the irregularity it stays centred.
        let r0 = railcurve::simulate::curve_entry_on(m.as_ref(), setup, &run, None).unwrap();
        let (y0, _) = r0.samples.last().unwrap().wheelsets[0];
        assert!(y0.abs() < 1e-6, "{model}: {y0}");
    }
}

/// Track irregularities enter through the models' rail inputs: with both rails shifted
/// laterally by d everywhere (a pure alignment offset), the truck on (nearly) tangent track
/// settles centred on the shifted rails, its wheelsets at y = d within 1 %.
#[test]
fn alignment_offset_moves_the_wheelsets_with_the_rails() {
    let a = build("conventional", &[]);
    let d = 2e-3;
    let table = offset_rails(d);
    let run = tangent_run();
    let r = railcurve::simulate::curve_entry_on(a.model.as_ref(), &a.contact, &run, Some(&table))
        .unwrap();
    assert!(r.completed(), "{}", r.status);
    let last = r.samples.last().unwrap();
    for (y, _) in &last.wheelsets {
        assert!((y - d).abs() < 0.01 * d, "wheelset at {y}, rails at {d}");
    }
}

/// An input that cannot be computed stops the integration and says so (track-input errors were
/// once replaced by zero): an irregularity table that covers only the first 20 m of a 250 m run
/// ends it with `InputFailed` near 20 m of travel, the error naming the irregularity position.
#[test]
fn irregularity_beyond_its_table_stops_the_run() {
    use railcurve::runtime::integrate::IntegrationStatus;
    let a = build("wheelset", &["k_yaw=5e6"]);
    let short = railcurve::runtime::track::irregularity::IrregularityTable::from_columns(
        vec![-100.0, 20.0],
        vec![1e-3, 1e-3],
        vec![1e-3, 1e-3],
    )
    .unwrap();
    let run = tangent_run();
    let r = railcurve::simulate::curve_entry_on(a.model.as_ref(), &a.contact, &run, Some(&short))
        .unwrap();
    match &r.status {
        IntegrationStatus::InputFailed { t, error } => {
            let s = t * run.speed;
            assert!(s > 18.0 && s <= 20.0 + 1e-9, "stopped at {s} m");
            assert!(
                error.to_string().contains("irregularity position"),
                "{error}"
            );
        }
        other => panic!("expected InputFailed, got {other}"),
    }
    assert!(!r.completed());
}

/// A drive of `model` along a route spec at `speed_fps`, with further spec fields set by `f`.
fn drive_of(
    route: &str,
    speed_fps: f64,
    f: impl FnOnce(&mut railcurve::simulate::DriveSpec),
) -> railcurve::simulate::Drive {
    let mut spec = railcurve::simulate::DriveSpec {
        track: Some(route.into()),
        ..Default::default()
    };
    spec.entry.speed_fps = Some(speed_fps);
    f(&mut spec);
    spec.resolve().unwrap()
}

/// On a long constant curve the dynamic solution settles onto the steady solution: the
/// conventional truck with half carbody through a 150 ft spiral into 450 m of a 10° curve at
/// balance speed (45 ft/s), integrated at rtol 1e-8, ends within 1e-6 (relative, per kind of
/// coordinate) of the steady equilibrium in every DOF and in the leading outer wheel's lateral
/// force. (The slowest transient is the carbody roll: 9e-5 after 300 m, 5e-7 after 450 m.)
#[test]
fn long_curve_settles_onto_the_steady_solution_to_1e_6() {
    let a = build("conventional", &[]);
    let d = drive_of(
        "tangent:5m,spiral:150ft,curve:10deg:450m,superelevation:6in",
        45.0,
        |s| {
            s.rtol = Some(1e-8);
            s.atol = Some(1e-11);
            s.atol_rate = Some(1e-10);
            s.entry.every_m = Some(5.0);
        },
    );
    let r = railcurve::simulate::drive(a.model.as_ref(), &a.contact, &d).unwrap();
    assert!(r.completed(), "{}", r.status);
    let c = r.final_check.as_ref().expect("ends on a constant curve");
    assert!(c.settled_over_m > 400.0, "{c:?}");
    assert!(c.relative_state_difference < 1e-6, "{c:?}");
    assert!(c.relative_force_difference.unwrap() < 1e-6, "{c:?}");
    assert!(c.matches);
}

/// Rodas3 (rtol 1e-6), Dormand–Prince (rtol 1e-6) and RK4 at 1e-4 s agree on a short curve entry
/// (conventional truck, 2 m tangent, 10 m spiral, 5 m of 10° curve at 45 ft/s) with a Rodas3
/// reference at rtol 1e-9: peak leading outer wheel force and peak flanging-wheel work within
/// 2e-5 relative (observed in release: ≤ 5e-6), and the final lateral displacement of the
/// leading wheelset within 2e-5 of its value.
#[test]
fn the_three_integrators_agree_on_a_curve_entry() {
    use railcurve::simulate::Integrator;
    let a = build("conventional", &[]);
    let route = "tangent:2m,spiral:10m,curve:10deg:5m,superelevation:6in";
    let run = |m: Integrator, rtol: f64| {
        let d = drive_of(route, 45.0, |s| {
            s.integrator = Some(m.to_string());
            s.rtol = Some(rtol);
            s.atol = Some(rtol * 1e-3);
            s.atol_rate = Some(rtol * 1e-3);
            s.dt = Some(1e-4);
        });
        let r = railcurve::simulate::drive(a.model.as_ref(), &a.contact, &d).unwrap();
        assert!(r.completed(), "{m}: {}", r.status);
        assert_eq!(r.integrator, m);
        r
    };
    let reference = run(Integrator::Rodas3, 1e-9);
    let (f0, w0) = (
        reference.peak_lead_outer_force_n().unwrap(),
        reference.peak_flanging_work_n().unwrap(),
    );
    let y0 = reference.samples.last().unwrap().wheelsets[0].0;
    for (m, rtol) in [
        (Integrator::Rodas3, 1e-6),
        (Integrator::Dopri5, 1e-6),
        (Integrator::Rk4, 0.0),
    ] {
        let r = run(m, if rtol > 0.0 { rtol } else { 1e-6 });
        let f = r.peak_lead_outer_force_n().unwrap();
        let w = r.peak_flanging_work_n().unwrap();
        let y = r.samples.last().unwrap().wheelsets[0].0;
        assert!((f - f0).abs() < 2e-5 * f0, "{m}: force {f} vs {f0}");
        assert!((w - w0).abs() < 2e-5 * w0, "{m}: work {w} vs {w0}");
        assert!((y - y0).abs() < 2e-5 * y0.abs(), "{m}: y {y} vs {y0}");
    }
}

/// Hunting on tangent track (the seed's figure 5.1): the conventional truck, linearly stable up
/// to V_cr (its `critical_speed`, about 95 m/s), perturbed 3 mm laterally at the leading axle.
/// At 0.8 V_cr the perturbation decays (below 3e-4 m over the last 100 m of 500 m); at 1.2 V_cr it
/// grows into a limit cycle bounded by the flanges: over the last 100 m the amplitude exceeds
/// 80 % of the flange clearance (the smallest lateral position of two-point contact in the
/// geometry table) and never passes it by more than 1 mm, with flange contact events.
#[test]
fn perturbation_decays_below_the_critical_speed_and_hunts_above_it() {
    use railcurve::linear::Equilibrium;
    let a = build("conventional", &[]);
    let vcr = a
        .critical_speed(Equilibrium::Tangent, 1.0, 150.0)
        .unwrap()
        .critical_speed_mps
        .expect("a critical speed");
    assert!(vcr > 50.0 && vcr < 150.0, "{vcr}");
    let clearance = a
        .contact
        .table()
        .unwrap()
        .two_point_ranges(1e-5)
        .iter()
        .map(|r| r.0.abs().min(r.1.abs()))
        .fold(f64::INFINITY, f64::min);
    assert!(clearance > 2e-3 && clearance < 2e-2, "{clearance}");
    let amplitude = |factor: f64| {
        let d = drive_of("tangent:500m", factor * vcr / 0.3048, |s| {
            s.perturb = vec!["ws[lead].y=3mm".into()];
            s.entry.every_m = Some(1.0);
        });
        let r = railcurve::simulate::drive(a.model.as_ref(), &a.contact, &d).unwrap();
        assert!(r.completed(), "{factor}: {}", r.status);
        let y: Vec<f64> = r.samples.iter().map(|s| s.wheelsets[0].0.abs()).collect();
        let tail = y[y.len() - 100..].iter().fold(0.0f64, |m, v| m.max(*v));
        let max = y.iter().fold(0.0f64, |m, v| m.max(*v));
        (tail, max, r)
    };
    let (tail, _, below) = amplitude(0.8);
    assert!(tail < 3e-4, "0.8 Vcr: {tail}");
    assert!(below.events.is_empty(), "{:?}", below.events);
    let (tail, max, above) = amplitude(1.2);
    assert!(
        tail > 0.8 * clearance,
        "1.2 Vcr: {tail} vs clearance {clearance}"
    );
    assert!(
        max < clearance + 1e-3,
        "1.2 Vcr: {max} vs clearance {clearance}"
    );
    assert!(above
        .events
        .iter()
        .any(|e| e.kind == railcurve::simulate::EventKind::FlangeContactOnset));
}

/// The curve-entry shorthand and the same route as a spec string give the same run, and the
/// events of the baseline entry are where the seed's chapter 5 has them: the leading outer
/// (left, for this right-hand curve) wheel comes into flange contact in the spiral, once, and
/// stays there.
#[test]
fn spec_route_equals_the_shorthand_and_flange_contact_begins_in_the_spiral() {
    use railcurve::simulate::{EntrySpec, EventKind};
    let a = build("conventional", &[]);
    let e = EntrySpec {
        speed_fps: Some(45.0),
        ..Default::default()
    };
    let short =
        railcurve::simulate::curve_entry(a.model.as_ref(), &a.contact, &e.resolve().unwrap())
            .unwrap();
    let d = drive_of(
        "tangent:10m,spiral:150ft,curve:10deg:60m,superelevation:6in",
        45.0,
        |_| {},
    );
    let spec = railcurve::simulate::drive(a.model.as_ref(), &a.contact, &d).unwrap();
    assert_eq!(short.samples.len(), spec.samples.len());
    for (x, y) in short.samples.iter().zip(&spec.samples) {
        assert_eq!(x.lead_outer_force_n, y.lead_outer_force_n);
    }
    let onsets: Vec<_> = spec
        .events
        .iter()
        .filter(|e| e.kind == EventKind::FlangeContactOnset)
        .collect();
    assert_eq!(onsets.len(), 1, "{:?}", spec.events);
    assert_eq!(onsets[0].wheel, "ws[lead] left");
    let spiral = 150.0 * 0.3048;
    assert!(
        onsets[0].wheel_s_m > 10.0 && onsets[0].wheel_s_m < 10.0 + spiral,
        "{:?}",
        onsets[0]
    );
    assert!(!spec
        .events
        .iter()
        .any(|e| e.kind == EventKind::FlangeContactLoss));
    // The secondary yaw friction (T0 = 5000 lbf·ft) breaks away once, in the spiral, as the
    // truck yaws against the carbody, and stays slipping on the curve.
    let slips: Vec<_> = spec
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Breakaway | EventKind::Restick))
        .collect();
    assert_eq!(slips.len(), 1, "{slips:?}");
    assert_eq!(
        (slips[0].kind, slips[0].wheel.as_str()),
        (EventKind::Breakaway, "syaw")
    );
    assert!(
        slips[0].s_m > 10.0 && slips[0].s_m < 10.0 + spiral,
        "{:?}",
        slips[0]
    );
    let s = spec.summary();
    assert!(s.peak_flange_force_n.is_some() && s.completed);
}

/// `Initial::Steady` on a constant curve starts on the equilibrium: with no perturbation the
/// run stays there (the leading outer wheel force within 1e-6 relative of steady all along).
#[test]
fn a_run_started_on_the_steady_state_stays_there() {
    let a = build("conventional", &[]);
    let d = drive_of("curve:10deg:20m,superelevation:6in", 45.0, |s| {
        s.initial = Some("steady".into());
    });
    let r = railcurve::simulate::drive(a.model.as_ref(), &a.contact, &d).unwrap();
    assert!(r.completed(), "{}", r.status);
    let f = r.steady.lead().unwrap().outer_wheel_lateral_n;
    for s in &r.samples {
        let x = s.lead_outer_force_n.unwrap();
        assert!((x - f).abs() < 1e-6 * f, "at {} m: {x} vs {f}", s.s);
    }
}

/// The breakaway states of the generated full vehicle equal the interpreter's (the reference
/// evaluator) at random states to 1e-12 relative, name for name; the demand is k·δ of the
/// secondary yaw friction: zero when centred, k_syaw × the truck-bolster relative yaw otherwise.
#[test]
fn breakaway_states_generated_equal_interpreted() {
    let b = railcurve::models::find("vehicle-conventional").unwrap();
    let generated = (b.build)();
    let interpreted =
        railcurve::interp::InterpretedModel::from_source(b.source, "vehicle_conventional.rcm")
            .unwrap();
    let info = generated.info();
    assert_eq!(info.breakaways, vec!["syaw[front]", "syaw[rear]"]);
    assert_eq!(interpreted.info().breakaways, info.breakaways);
    let n = info.n_dof();
    let u = vec![0.0; info.n_inputs()];
    let zero = generated
        .breakaway_states(&vec![0.0; n], &vec![0.0; n], &u)
        .unwrap();
    assert!(zero.iter().all(|(d, l)| *d == 0.0 && *l > 0.0), "{zero:?}");
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.02
    };
    for _ in 0..5 {
        let q: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let qd: Vec<f64> = (0..n).map(|_| rnd()).collect();
        let a = generated.breakaway_states(&q, &qd, &u).unwrap();
        let c = interpreted.breakaway_states(&q, &qd, &u).unwrap();
        for ((d1, l1), (d2, l2)) in a.iter().zip(&c) {
            assert!((d1 - d2).abs() <= 1e-12 * d1.abs().max(1.0), "{d1} vs {d2}");
            assert_eq!(l1, l2);
        }
        assert!(a.iter().any(|(d, _)| d.abs() > 0.0));
    }
}

/// Over track irregularities the rates are held tighter by default (`ROUGH_ATOL_RATE`, 1e-6
/// m/s, rad/s): the conventional truck through a 30 ft spiral into 5 m of 10° curve over FRA
/// class 6 alignment (seed 10451216379200822465, μ = 0.449), whose leading wheel impacts its
/// flange, gives a peak lateral force within 5e-4 of a run with every tolerance at 1e-8
/// (measured 1.6e-4; with the smooth-track rate tolerance 1e-4 it was 1 % off).
#[test]
fn rough_track_peaks_are_held_to_their_tolerance() {
    use railcurve::runtime::track::spectrum::{FraClass, SyntheticIrregularity};
    let a = SetupSpec::builtin("conventional")
        .contact("wheel", "aar-1in20")
        .contact("rail", "worn-aar")
        .contact("mu", "0.4491564")
        .build(&TableCache::new())
        .unwrap();
    let irr = SyntheticIrregularity::fra_alignment(
        FraClass::Class6,
        1.5,
        150.0,
        200,
        10451216379200822465,
    )
    .unwrap();
    let run = |tight: bool| {
        let mut spec = railcurve::simulate::DriveSpec::default();
        spec.entry.tangent_m = Some(5.0);
        spec.entry.spiral_ft = Some(30.0);
        spec.entry.curve_m = Some(5.0);
        spec.entry.every_m = Some(1.0);
        if tight {
            spec.atol = Some(1e-8);
            spec.atol_rate = Some(1e-8);
            spec.max_step_s = Some(0.02);
        }
        let d = spec.resolve().unwrap();
        let r =
            railcurve::simulate::drive_on(a.model.as_ref(), &a.contact, &d, Some(&irr)).unwrap();
        assert!(r.completed(), "{}", r.status);
        r.peak_lead_outer_force_n().unwrap()
    };
    let (f, f0) = (run(false), run(true));
    assert!((f - f0).abs() < 5e-4 * f0, "{f} vs {f0}");
}
