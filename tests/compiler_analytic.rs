//! Models derived by the compiler reproduce textbook closed forms: the compiler's equations of
//! motion, integrated by the runtime, give the analytic response of a mass–spring–damper, and
//! the two-DOF chain has the natural frequencies of its characteristic polynomial.

use railcurve::runtime::integrate::{dopri5, AdaptiveSettings, ModelOde, Output};
use railcurve::runtime::stability::{linearise, modes, EigenSettings};
use railcurve::runtime::Model;
use railcurve_models as models;

/// Free response of `m ÿ + c ẏ + k y = 0`, `y(0) = y0`, `ẏ(0) = 0` (underdamped):
/// `y = e^{−ζωt} (y0 cos ω_d t + ζω y0/ω_d sin ω_d t)` with `ω = √(k/m)`, `ζ = c/(2√(km))`,
/// `ω_d = ω√(1−ζ²)` (e.g. Meirovitch, *Elements of Vibration Analysis*, §2.3). The compiled
/// oscillator (m = 2 kg, k = 800 N/m, c = 4 N·s/m: ω = 20 rad/s, ζ = 0.05) integrated with
/// Dormand–Prince at rtol 1e-11 matches it to 1e-8 of y0 over two seconds.
#[test]
fn oscillator_free_response_matches_closed_form() {
    let m = models::oscillator::Model::default();
    let (mass, k, c) = (m.params.m, m.params.k, m.params.c);
    let w = (k / mass).sqrt();
    let z = c / (2.0 * (k * mass).sqrt());
    let wd = w * (1.0 - z * z).sqrt();
    let y0 = 0.01;
    let n_in = m.info().n_inputs();
    let mut ode = ModelOde::new(&m, move |_t, u: &mut [f64]| {
        u.iter_mut().for_each(|x| *x = 0.0);
        u[0] = 10.0;
        assert_eq!(u.len(), n_in);
        Ok(())
    });
    let times: Vec<f64> = (0..=40).map(|k| k as f64 * 0.05).collect();
    let settings = AdaptiveSettings {
        rtol: 1e-11,
        atol: 1e-14,
        ..AdaptiveSettings::default()
    };
    let sol = dopri5(
        &mut ode,
        0.0,
        2.0,
        &[y0, 0.0],
        &settings,
        &Output::Times(times.clone()),
    )
    .unwrap();
    assert_eq!(sol.t.len(), times.len());
    for (t, x) in sol.t.iter().zip(&sol.x) {
        let exact = (-z * w * t).exp() * (y0 * (wd * t).cos() + z * w * y0 / wd * (wd * t).sin());
        assert!(
            (x[0] - exact).abs() < 1e-8 * y0,
            "t = {t}: {} vs {exact}",
            x[0]
        );
    }
}

/// A constant applied force `F` gives the static deflection `F/k` as the steady state.
#[test]
fn oscillator_steady_state_is_static_deflection() {
    let m = models::oscillator::Model::default();
    let mut u = vec![0.0; m.info().n_inputs()];
    let push = m
        .info()
        .inputs
        .iter()
        .position(
            |s| matches!(s, railcurve::runtime::InputSlot::User { name, .. } if name == "push"),
        )
        .unwrap();
    u[push] = 12.0;
    let (mut r, mut j) = (vec![0.0; 1], vec![0.0; 1]);
    m.steady_jacobian(&[0.0], &u, &mut r, &mut j).unwrap();
    // One Newton step is exact for a linear residual.
    let y = -r[0] / j[0];
    assert!((y - 12.0 / 800.0).abs() < 1e-15);
}

/// Undamped two-DOF chain `track —k1— m1 —k2— m2`: ω² are the roots of
/// `m1 m2 ω⁴ − (m1 k2 + m2 (k1 + k2)) ω² + k1 k2 = 0` (Den Hartog, *Mechanical Vibrations*, §4.2).
/// The eigenvalues of the compiled model's linearisation are ±iω to 1e-10 relative.
#[test]
fn two_mass_natural_frequencies_match_characteristic_polynomial() {
    let mut m = models::two_mass::Model::default();
    m.params.c1 = 0.0;
    m.params.c2 = 0.0;
    let p = m.params.clone();
    let a = p.m1 * p.m2;
    let b = -(p.m1 * p.k2 + p.m2 * (p.k1 + p.k2));
    let c = p.k1 * p.k2;
    let disc = (b * b - 4.0 * a * c).sqrt();
    let mut w = [
        ((-b - disc) / (2.0 * a)).sqrt(),
        ((-b + disc) / (2.0 * a)).sqrt(),
    ];
    w.sort_by(f64::total_cmp);
    let u = vec![0.0; m.info().n_inputs()];
    let sys = linearise(&m, &[0.0, 0.0], &[0.0, 0.0], &u).unwrap();
    let an = modes(&sys, &EigenSettings::default()).unwrap();
    let mut got: Vec<f64> = an.modes.iter().map(|md| md.eigenvalue.im).collect();
    got.sort_by(f64::total_cmp);
    assert_eq!(got.len(), 2);
    for (g, e) in got.iter().zip(&w) {
        assert!(((g - e) / e).abs() < 1e-10, "{g} vs {e}");
    }
    for md in &an.modes {
        assert!(
            md.eigenvalue.re.abs() < 1e-9,
            "undamped: Re λ = {}",
            md.eigenvalue.re
        );
    }
}
