//! The nonlinear (ramp-down) critical speed against the linear one. For a model that is linear
//! (coned wheels on knife edges, Kalker's linear law, no gravitational stiffness, no spin), no
//! oscillation can persist below the eigenvalue critical speed and every oscillation grows above
//! it, so a slow ramp-down loses its hunting just below the linear critical speed: within the
//! lag of the decay (here 5 %) and never above it.

use railcurve::hunting::{ramp_down, RampDown, RampDownStatus};
use railcurve::linear::{
    critical_speed, ContactLinearisation, Equilibrium, LinearContact, LinearSettings,
};
use railcurve::setup::TableCache;

mod common;

#[test]
fn ramp_down_of_a_linear_wheelset_stops_hunting_at_the_linear_critical_speed() {
    let mut m = railcurve::models::restrained_wheelset::Model::default();
    let lc = LinearContact::new(
        &common::linear_config(1e7, 0.05, m.params.r0),
        &TableCache::new(),
        ContactLinearisation::LocalGradients,
    )
    .unwrap();
    lc.install(&mut m).unwrap();
    let lin = critical_speed(
        &m,
        &lc,
        Equilibrium::Tangent,
        5.0,
        400.0,
        &LinearSettings::default(),
    )
    .unwrap();
    let v_lin = lin.critical_speed_mps.expect("a linear critical speed");
    let r = ramp_down(
        &m,
        &RampDown {
            v_start: 1.02 * v_lin,
            v_end: 0.9 * v_lin,
            deceleration: 0.01 * v_lin,
            initial_y: 1e-4,
            threshold: 2e-5,
            ..RampDown::default()
        },
    )
    .unwrap();
    assert_eq!(r.status, RampDownStatus::Found, "{:?}", r.status);
    let v_nl = r.critical_speed_mps.unwrap();
    assert!(
        v_nl <= v_lin * 1.01,
        "hunting persisted above the linear critical speed: {v_nl} vs {v_lin}"
    );
    assert!(v_nl >= 0.95 * v_lin, "{v_nl} vs {v_lin}");
    // The envelope's windows are two periods of the hunting oscillation (once a fixed 0.5 s):
    // while the wheelset hunts, within 5 % of 2 / f at the linear critical speed (the speed
    // changes by under 12 % over the run, the kinematic frequency with it).
    let f = lin.frequency_hz.unwrap();
    let mut w: Vec<f64> = r
        .envelope
        .iter()
        .filter(|e| e.amplitude_m >= 2e-5)
        .map(|e| e.window_s)
        .collect();
    w.sort_by(f64::total_cmp);
    let median = w[w.len() / 2];
    assert!(
        (median * f / 2.0 - 1.0).abs() < 0.05,
        "median window {median} s vs two periods {} s",
        2.0 / f
    );
}
