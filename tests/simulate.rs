//! Dynamic curving is consistent with steady curving: after a curve entry through a spiral the
//! integrated motion settles on the steady-state equilibrium of the curve (the seed's Table 5.1
//! compares the two), and the integration reports its status.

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
