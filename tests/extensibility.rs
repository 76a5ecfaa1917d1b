//! A topology none of the built-ins has — a three-axle truck (`models/examples/three_axle.rcm`) —
//! compiles through the macro, loads at run time, and is solved by the steady-state solver with
//! identical results on both paths, with no change to codegen or runtime.

use railcurve::runtime::Model;
use railcurve::setup::{ContactConfig, ContactSettings, ContactSetup, TableCache};
use railcurve::steady::{solve, CurveCase, SteadySettings};
use railcurve::InterpretedModel;

fn solve_on(m: &mut dyn Model) -> railcurve::steady::SteadyResult {
    let r0 = m.param_values()[m.info().param_index("r0").unwrap()];
    let config = ContactConfig::resolve(&ContactSettings::default(), Some(r0)).unwrap();
    let setup = ContactSetup::new(config, &TableCache::new()).unwrap();
    setup.install(m).unwrap();
    let case = CurveCase {
        curvature: 1.0 / 349.39,
        cant: 0.05,
        speed: 18.0,
    };
    solve(m, &setup, &case, None, &SteadySettings::default()).unwrap()
}

/// The generated and the interpreted three-axle truck reach the same equilibrium (1e-9
/// relative); the leading axle flanges (outward, positive angle of attack) and the work at the
/// flanging wheel is positive.
#[test]
fn three_axle_truck_solves_on_both_paths() {
    let mut generated = railcurve_models::three_axle::Model::default();
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../models/examples/three_axle.rcm"
    ))
    .unwrap();
    let mut interpreted = InterpretedModel::from_source(&src, "three_axle.rcm").unwrap();
    let a = solve_on(&mut generated);
    let b = solve_on(&mut interpreted);
    assert!(a.converged && b.converged, "{} / {}", a.status, b.status);
    assert_eq!(a.wheelsets.len(), 3);
    for ((n, x), (_, y)) in a.state.iter().zip(&b.state) {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-9), "{n}: {x} vs {y}");
    }
    let lead = &a.wheelsets[0];
    assert_eq!(lead.name, "ws[front]");
    assert!(lead.lateral_m > 0.0 && lead.angle_of_attack_rad > 0.0);
    let (wa, wb) = (
        a.flanging_wheel_work_n.unwrap(),
        b.flanging_wheel_work_n.unwrap(),
    );
    assert!(wa > 0.0);
    assert!((wa - wb).abs() <= 1e-9 * wa);
}
