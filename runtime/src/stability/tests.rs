//! Stability tests against closed forms: oscillator eigenvalues, integrated free response,
//! Routh–Hurwitz critical speed of a restrained wheelset, Wickens' and Klingel's limits.

use super::*;
use crate::integrate::test_models::LinearModel;
use crate::integrate::{dopri5, AdaptiveSettings, IntegrationStatus, ModelOde, Output};
use nalgebra::Complex;
use std::f64::consts::PI;

/// Representative single-wheelset data: mass and yaw inertia of the Manchester benchmark
/// wheelset (1813 kg, 1120 kg·m²), half gauge `l₀ = 0.75 m`, rolling radius `r₀ = 0.46 m`,
/// conicity `λ = 0.15`, restraints `k_y = k_ψ = 1 MN/m, 1 MN·m/rad`.
const WS_M: f64 = 1813.0;
const WS_I: f64 = 1120.0;
const L0: f64 = 0.75;
const R0: f64 = 0.46;
const LAMBDA: f64 = 0.15;
const KY: f64 = 1.0e6;
const KPSI: f64 = 1.0e6;

/// Linearised oscillator `m ẍ + c ẋ + k x = 0` with `m = 2`, `k = 800` (`ω = 20 rad/s`), `ζ`.
fn oscillator(zeta: f64) -> (LinearModel, f64) {
    let (m, k): (f64, f64) = (2.0, 800.0);
    (
        LinearModel::oscillator(m, 2.0 * zeta * (k * m).sqrt(), k, 0.0),
        (k / m).sqrt(),
    )
}

/// Uniform pseudo-random numbers in [−0.5, 0.5) from `seed` (a 64-bit linear congruential
/// generator, Knuth's MMIX constants): reproducible test matrices for the stability tests.
pub(super) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    }
}

/// The eigenvalues of `m ẍ + c ẋ + k x = 0` are the roots of `m s² + c s + k`:
/// `λ = −ζω ± iω√(1−ζ²)` with `ω = √(k/m)`, `ζ = c/(2√(km))`. Checked to 1e-10 relative, with
/// `ζ = −Re λ/|λ|` and `f = Im λ/2π` to the same tolerance.
#[test]
fn oscillator_eigenvalues_match_closed_form() {
    let zeta = 0.05;
    let (model, w) = oscillator(zeta);
    let sys = linearise(&model, &[0.0], &[0.0], &[0.0]).unwrap();
    let an = modes(&sys, &EigenSettings::default()).unwrap();
    assert_eq!(an.eigenvalues.len(), 2);
    assert_eq!(an.modes.len(), 1);
    let exact = Complex::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
    let mode = &an.modes[0];
    assert!(
        (mode.eigenvalue - exact).norm() < 1e-10 * w,
        "{} vs {exact}",
        mode.eigenvalue
    );
    assert!(((mode.damping_ratio - zeta) / zeta).abs() < 1e-10);
    assert!((mode.frequency_hz - exact.im / (2.0 * PI)).abs() < 1e-10 * mode.frequency_hz);
    assert!(
        mode.residual < 1e-12,
        "eigenvector residual {}",
        mode.residual
    );
    assert_eq!(mode.shape[0].name, "mass.y");
    assert_eq!(mode.shape[0].magnitude, 1.0);
}

/// The eigenvalue's imaginary part must equal the damped frequency, and its real part the decay
/// rate, of the *simulated* free response (Dormand–Prince, `rtol = 1e-12`). Fit: zeros of
/// `x(t) = A e^{σt} cos(ω_d t − φ)` are exactly `π/ω_d` apart, found from a 0.1 ms dense-output
/// grid by linear interpolation (error `≈ dt² ζω/4 ≈ 3·10⁻¹⁰ s`), so
/// `ω_d = π (N−1)/(z_N − z_1)`; and `x(t + T_d)/x(t) = e^{σT_d}` exactly, so
/// `σ = ln(x(5T_d)/x(0))/(5T_d)`. Agreement required: 1e-7 relative.
#[test]
fn eigenvalues_agree_with_integrated_response() {
    let zeta = 0.05;
    let (model, _) = oscillator(zeta);
    let sys = linearise(&model, &[0.0], &[0.0], &[0.0]).unwrap();
    let lambda = modes(&sys, &EigenSettings::default()).unwrap().modes[0].eigenvalue;

    let mut ode = ModelOde::new(&model, |_, u: &mut [f64]| {
        u[0] = 0.0;
        Ok(())
    });
    let x0 = [0.01, 0.0];
    let tight = AdaptiveSettings {
        rtol: 1e-12,
        atol: 1e-16,
        ..Default::default()
    };
    let dt = 1e-4;
    let times: Vec<f64> = (0..=15_000).map(|i| i as f64 * dt).collect();
    let sol = dopri5(&mut ode, 0.0, 1.5, &x0, &tight, &Output::Times(times)).unwrap();
    assert_eq!(sol.status, IntegrationStatus::Completed);
    let zeros: Vec<f64> = sol
        .t
        .windows(2)
        .zip(sol.x.windows(2))
        .filter(|(_, x)| x[0][0] * x[1][0] < 0.0)
        .map(|(t, x)| t[0] - x[0][0] * (t[1] - t[0]) / (x[1][0] - x[0][0]))
        .collect();
    assert!(zeros.len() >= 8, "{} zero crossings", zeros.len());
    let wd = PI * (zeros.len() - 1) as f64 / (zeros[zeros.len() - 1] - zeros[0]);
    assert!(
        ((wd - lambda.im) / lambda.im).abs() < 1e-7,
        "ω_d fit {wd} vs {}",
        lambda.im
    );

    let td = 2.0 * PI / wd;
    let sol = dopri5(
        &mut ode,
        0.0,
        5.0 * td,
        &x0,
        &tight,
        &Output::Times(vec![5.0 * td]),
    )
    .unwrap();
    let sigma = (sol.x[0][0] / x0[0]).ln() / (5.0 * td);
    assert!(
        ((sigma - lambda.re) / lambda.re).abs() < 1e-7,
        "σ fit {sigma} vs {}",
        lambda.re
    );
}

/// Two equal masses tied to ground by `k` and to each other by `k_c`: undamped modes at
/// `ω₁ = √(k/m)` with shape `(1, 1)` and `ω₂ = √((k+2k_c)/m)` with shape `(1, −1)`, i.e.
/// relative phase 0 and π. Frequencies to 1e-10 relative, shapes to 1e-9.
#[test]
fn coupled_oscillator_modes_match_modal_closed_form() {
    let (m, k, kc) = (1.0f64, 100.0f64, 20.0f64);
    let sys = linearise(&LinearModel::coupled(m, k, kc), &[0.0; 2], &[0.0; 2], &[]).unwrap();
    let an = modes(&sys, &EigenSettings::default()).unwrap();
    assert_eq!(an.modes.len(), 2);
    let expect = [((k / m).sqrt(), 0.0), (((k + 2.0 * kc) / m).sqrt(), PI)];
    for (mode, (w, phase)) in an.modes.iter().zip(expect) {
        assert!((mode.eigenvalue.im - w).abs() < 1e-10 * w);
        assert!(mode.eigenvalue.re.abs() < 1e-10 * w);
        assert!(mode.damping_ratio.abs() < 1e-10);
        for c in &mode.shape {
            assert!((c.magnitude - 1.0).abs() < 1e-9, "{:?}", mode.shape);
        }
        assert_eq!(mode.shape[0].phase_rad, 0.0);
        let dphi = (mode.shape[1].phase_rad.abs() - phase).abs();
        assert!(dphi < 1e-9, "{:?}", mode.shape);
    }
}

/// Coefficients of the characteristic quartic `a₄s⁴ + a₃s³ + a₂s² + a₁s + a₀` of the wheelset
/// `m ÿ + (2f/V) ẏ − 2f ψ + k_y y = 0`, `I ψ̈ + (2f l₀²/V) ψ̇ + (2f l₀λ/r₀) y + k_ψ ψ = 0`:
/// `det [[m s² + a s + k_y, −2f], [2f l₀λ/r₀, I s² + b s + k_ψ]] = 0` with `a = 2f/V`,
/// `b = 2f l₀²/V`, giving `a₄ = mI`, `a₃ = m b + I a`, `a₂ = m k_ψ + I k_y + ab`,
/// `a₁ = a k_ψ + b k_y`, `a₀ = k_y k_ψ + 4f² l₀λ/r₀`.
///
/// Routh–Hurwitz for a quartic with positive coefficients: stable iff
/// `Δ₃ = a₃a₂a₁ − a₁²a₄ − a₃²a₀ > 0`; the Hopf boundary is `Δ₃ = 0`, where the crossing pair
/// is `s = ±iω` with `ω² = a₁/a₃`. With `w = 1/V`: `a₃ = w A₃`, `a₁ = w A₁`,
/// `a₂ = P + Q w²`, `A₃ = 2f(m l₀² + I)`, `A₁ = 2f(k_ψ + l₀² k_y)`, `P = m k_ψ + I k_y`,
/// `Q = 4f² l₀²`; dividing `Δ₃ = 0` by `w²` gives
/// `w² = (A₁² mI + A₃² a₀ − A₃A₁P) / (A₃A₁Q)`, `V_c = 1/w` (stable below `V_c`, since
/// `Δ₃ → +∞` as `V → 0`). Returns `(V_c, ω_c)`.
fn routh_hurwitz(f: f64, ky: f64, kpsi: f64) -> (f64, f64) {
    let a3 = 2.0 * f * (WS_M * L0 * L0 + WS_I);
    let a1 = 2.0 * f * (kpsi + L0 * L0 * ky);
    let p = WS_M * kpsi + WS_I * ky;
    let q = 4.0 * f * f * L0 * L0;
    let a0 = ky * kpsi + 4.0 * f * f * L0 * LAMBDA / R0;
    let w2 = (a1 * a1 * WS_M * WS_I + a3 * a3 * a0 - a3 * a1 * p) / (a3 * a1 * q);
    // ω² = a₁/a₃ does not depend on V (both scale with 1/V).
    (1.0 / w2.sqrt(), (a1 / a3).sqrt())
}

/// Wickens' large-creep limit (Wickens 2003, ch. 3; also Wickens 1965):
/// `V² = (r₀ l₀/λ)(k_ψ + k_y l₀²)/(I + m l₀²)`.
fn wickens() -> f64 {
    (R0 * L0 / LAMBDA * (KPSI + KY * L0 * L0) / (WS_I + WS_M * L0 * L0)).sqrt()
}

fn wheelset_critical(f: f64, free_dof: bool) -> CriticalSpeedReport {
    let model = if free_dof {
        LinearModel::wheelset_with_free_dof(WS_M, WS_I, f, L0, R0, LAMBDA, KY, KPSI)
    } else {
        LinearModel::wheelset(WS_M, WS_I, f, L0, R0, LAMBDA, KY, KPSI)
    };
    let n = model.info().n_dof();
    let at = speed_closure(&model, &vec![0.0; n], &vec![0.0; n], &[0.0]).unwrap();
    critical_speed(at, 5.0, 100.0, &CriticalSpeedSettings::default()).unwrap()
}

/// Critical speed of the restrained wheelset with creep coefficient `f = 10 MN` against the
/// Routh–Hurwitz closed form [`routh_hurwitz`]: speed and crossing frequency to 1e-6
/// relative; the crossing mode is a coupled lateral–yaw mode.
#[test]
fn restrained_wheelset_critical_speed_matches_routh_hurwitz() {
    let f = 1.0e7;
    let (vc, wc) = routh_hurwitz(f, KY, KPSI);
    let rep = wheelset_critical(f, false);
    assert_eq!(rep.status, CriticalSpeedStatus::Found);
    let v = rep.critical_speed_mps.unwrap();
    assert!(((v - vc) / vc).abs() < 1e-6, "V_c = {v}, closed form {vc}");
    let fr = rep.frequency_hz.unwrap();
    assert!(
        ((fr - wc / (2.0 * PI)) / fr).abs() < 1e-6,
        "f_c = {fr} Hz vs {}",
        wc / (2.0 * PI)
    );
    assert!(rep.stable_up_to_mps.unwrap() <= v && rep.stable_up_to_mps.unwrap() > v - 1e-6);
    assert_eq!(rep.mode_shape.len(), 2);
    assert!(rep.mode_shape.iter().all(|c| c.magnitude > 0.0));
    // The scan stops at the first unstable speed, at most one step (9.5 m/s over 5…100 m/s
    // with the default 11 points) past the crossing; every Brent speed was tracked by Newton
    // on the quadratic eigenproblem, without a fallback to the full spectrum.
    let last = rep.scan.last().unwrap();
    assert!(last.max_real_part.unwrap() >= 0.0 && last.speed_mps >= v && last.speed_mps < v + 9.5);
    assert!(rep.statistics.brent_iterations > 0 && rep.statistics.brent_iterations < 60);
    assert_eq!(rep.statistics.tracking_fallbacks, 0);
    assert_eq!(rep.statistics.eigen_solves, rep.scan.len());
}

/// A third, unrestrained DOF adds a double zero eigenvalue (rigid-body translation), which the
/// oscillatory-mode filter must ignore: the critical speed equals the 2-DOF one to 1e-9.
#[test]
fn rigid_body_zero_eigenvalues_are_ignored() {
    let a = wheelset_critical(1.0e7, false).critical_speed_mps.unwrap();
    let rep = wheelset_critical(1.0e7, true);
    assert_eq!(rep.status, CriticalSpeedStatus::Found);
    let b = rep.critical_speed_mps.unwrap();
    assert!(((a - b) / a).abs() < 1e-9, "{a} vs {b}");
    assert!(rep
        .mode_shape
        .iter()
        .any(|c| c.name == "ws.x" && c.magnitude < 1e-8));
}

/// In the large-creep limit the closed form tends to Wickens' speed [`wickens`]: by
/// [`routh_hurwitz`], `w² − w_W² = (A₁² mI − A₃A₁P + A₃² k_y k_ψ)/(A₃A₁Q) = O(f⁻²)`
/// (for these data the closed form gives relative deviations 3.0e-4, 3.0e-6, 3.0e-8 at
/// `f = 10⁷, 10⁸, 10⁹ N`). Required: the computed deviation shrinks by 100 ± 5 % from
/// `f = 10⁷` to `10⁸ N`, and is below 1e-7 at `f = 10⁹ N`, where the eigenvalues' rounding
/// error (`ε‖A‖`, `‖A‖ ≈ 2f l₀²/(IV) ≈ 2·10⁴ s⁻¹`) limits the root to about 1e-8.
#[test]
fn large_creep_limit_approaches_wickens() {
    let vw = wickens();
    let dev = |f: f64| (wheelset_critical(f, false).critical_speed_mps.unwrap() - vw) / vw;
    let (d7, d8, d9) = (dev(1e7), dev(1e8), dev(1e9));
    assert!(d7 > 0.0 && d8 > 0.0, "deviations {d7:e}, {d8:e}");
    let ratio = d7 / d8;
    assert!((95.0..105.0).contains(&ratio), "ratio {ratio}");
    assert!(d9.abs() < 1e-7, "deviation at 1e9 N: {d9:e}");
}

/// Klingel (1883): a free coned wheelset rolling without slip oscillates kinematically at
/// `ω = V √(λ/(r₀ l₀))`. With linear creep this is the large-creep limit: dividing the
/// `k_y = k_ψ = 0` characteristic equation by `f²` and letting `f → ∞` leaves
/// `(2s/V)(2 l₀² s/V) + 4 l₀λ/r₀ = 0`, i.e. `s² = −V² λ/(r₀ l₀)`; the corrections are of
/// relative order `(m + I/l₀²) V ω / (2f) ≈ 10⁻⁵` for `f = 10¹¹ N` at 30 m/s, so the mode's
/// frequency must agree to 1e-4. The free wheelset is unstable at every speed (Wickens 2003),
/// so the critical-speed search reports `UnstableAtMinimum`.
#[test]
fn free_wheelset_kinematic_frequency_is_klingels() {
    let (f, v) = (1.0e11, 30.0);
    let model = LinearModel::wheelset(WS_M, WS_I, f, L0, R0, LAMBDA, 0.0, 0.0);
    let sys = linearise(&model, &[0.0; 2], &[0.0; 2], &[v]).unwrap();
    let an = modes(&sys, &EigenSettings::default()).unwrap();
    let klingel = v * (LAMBDA / (R0 * L0)).sqrt();
    let osc = an
        .modes
        .iter()
        .find(|m| m.frequency_hz > 1e-3)
        .expect("an oscillatory mode");
    assert!(
        ((osc.eigenvalue.im - klingel) / klingel).abs() < 1e-4,
        "{} vs {klingel}",
        osc.eigenvalue
    );
    assert!(
        osc.eigenvalue.re > 0.0,
        "free wheelset hunting mode should be unstable"
    );

    let at = speed_closure(&model, &[0.0; 2], &[0.0; 2], &[v]).unwrap();
    let rep = critical_speed(at, 5.0, 50.0, &CriticalSpeedSettings::default()).unwrap();
    assert_eq!(rep.status, CriticalSpeedStatus::UnstableAtMinimum);
    assert_eq!(rep.critical_speed_mps, None);
    assert_eq!(rep.stable_up_to_mps, None);
}

/// Lowest crossing with several unstable modes in one scan interval: two independent
/// wheelsets, restraints 1 MN/m, 1 MN·m/rad and 1.5 MN/m, 1.5 MN·m/rad, closed-form critical
/// speeds [`routh_hurwitz`] ≈ 41.0 and ≈ 50.2 m/s. With a deliberately coarse three-point scan
/// (5, 52.5, 100 m/s) both hunting modes are unstable at 52.5 m/s, and the softer wheelset's
/// mode is not necessarily the least stable there; tracking each unstable mode back and taking
/// the lowest Brent root must give the softer wheelset's speed to 1e-6 relative, with its
/// DOFs (`a.*`) dominating the mode shape.
#[test]
fn lowest_of_several_crossings_is_found() {
    let f = 1.0e7;
    let ws = |k: f64| LinearModel::wheelset(WS_M, WS_I, f, L0, R0, LAMBDA, k, k);
    let model = LinearModel::side_by_side(ws(KY), ws(1.5 * KY));
    let (va, _) = routh_hurwitz(f, KY, KPSI);
    let (vb, _) = routh_hurwitz(f, 1.5 * KY, 1.5 * KPSI);
    assert!(va < vb && vb < 52.5, "closed forms {va}, {vb}");
    let at = speed_closure(&model, &[0.0; 4], &[0.0; 4], &[0.0]).unwrap();
    let settings = CriticalSpeedSettings {
        scan_points: 3,
        ..Default::default()
    };
    let rep = critical_speed(at, 5.0, 100.0, &settings).unwrap();
    assert_eq!(rep.status, CriticalSpeedStatus::Found);
    let v = rep.critical_speed_mps.unwrap();
    assert!(
        ((v - va) / va).abs() < 1e-6,
        "V_c = {v}, expected {va} (other mode {vb})"
    );
    assert!(
        rep.mode_shape[0].name.starts_with("a."),
        "{:?}",
        rep.mode_shape
    );
    assert!(rep
        .mode_shape
        .iter()
        .filter(|c| c.name.starts_with("b."))
        .all(|c| c.magnitude < 1e-6));
}

/// Below the critical speed the search reports `StableThroughout` with `stable_up_to = v_max`;
/// bad input is a typed error.
#[test]
fn stable_range_and_invalid_input() {
    let model = LinearModel::wheelset(WS_M, WS_I, 1e7, L0, R0, LAMBDA, KY, KPSI);
    let at = speed_closure(&model, &[0.0; 2], &[0.0; 2], &[0.0]).unwrap();
    let rep = critical_speed(at, 5.0, 30.0, &CriticalSpeedSettings::default()).unwrap();
    assert_eq!(rep.status, CriticalSpeedStatus::StableThroughout);
    assert_eq!(rep.stable_up_to_mps, Some(30.0));

    let at = speed_closure(&model, &[0.0; 2], &[0.0; 2], &[0.0]).unwrap();
    assert!(matches!(
        critical_speed(at, 30.0, 5.0, &CriticalSpeedSettings::default()),
        Err(StabilityError::InvalidSetting { name: "v_max", .. })
    ));
    let (msd, _) = oscillator(0.1);
    assert!(matches!(
        speed_closure(&msd, &[0.0], &[0.0], &[0.0]).err(),
        Some(StabilityError::NoSpeedInput { .. })
    ));
    assert_eq!(
        linearise(&model, &[0.0], &[0.0; 2], &[1.0]).err(),
        Some(StabilityError::Dimension {
            what: "q",
            expected: 2,
            found: 1
        })
    );
    let singular = LinearSystem::new(
        nalgebra::DMatrix::zeros(1, 1),
        nalgebra::DMatrix::zeros(1, 1),
        nalgebra::DMatrix::zeros(1, 1),
        Vec::new(),
    )
    .unwrap();
    assert!(matches!(
        modes(&singular, &EigenSettings::default()),
        Err(StabilityError::SingularMass { .. })
    ));
}

/// A one-DOF oscillator `ẍ + c(V) ẋ + k x = 0` (`k = 100 s⁻²`) whose damping is negative only
/// in a narrow speed band: `c(V) = 0.5 (1 − 1.2 e^{−((V − 50)/10)²}) s⁻¹`, so `Re λ = −c/2`
/// and the mode is unstable for `|V − 50| < 10 √(ln 1.2) ≈ 4.27 m/s`; the critical speed is
/// `V_c = 50 − 10 √(ln 1.2) ≈ 45.73 m/s`, the frequency `√(k − c²/4)/2π = 10/2π Hz` there.
/// Scanning 5…105 m/s with 11 points, the uniform scan (5, 15, …, 45, 55, …) steps over the
/// band and reports `StableThroughout`; the adaptive scan sees the damping fall from 35 to
/// 45 m/s, shortens the step and must find `V_c` to 1e-9 relative.
#[test]
fn adaptive_scan_catches_a_narrow_instability_band() {
    let damping = |v: f64| 0.5 * (1.0 - 1.2 * (-((v - 50.0) / 10.0).powi(2)).exp());
    let system = |v: f64| {
        LinearSystem::new(
            nalgebra::DMatrix::from_element(1, 1, 1.0),
            nalgebra::DMatrix::from_element(1, 1, -100.0),
            nalgebra::DMatrix::from_element(1, 1, -damping(v)),
            vec!["x".into()],
        )
    };
    let vc = 50.0 - 10.0 * 1.2f64.ln().sqrt();
    let uniform = CriticalSpeedSettings {
        adaptive_scan: false,
        ..Default::default()
    };
    let rep = critical_speed(system, 5.0, 105.0, &uniform).unwrap();
    assert_eq!(rep.status, CriticalSpeedStatus::StableThroughout);
    assert_eq!(rep.scan.len(), 11);

    let rep = critical_speed(system, 5.0, 105.0, &CriticalSpeedSettings::default()).unwrap();
    assert_eq!(rep.status, CriticalSpeedStatus::Found);
    let v = rep.critical_speed_mps.unwrap();
    assert!(((v - vc) / vc).abs() < 1e-9, "V_c = {v}, closed form {vc}");
    let f = rep.frequency_hz.unwrap();
    assert!((f - 10.0 / (2.0 * PI)).abs() < 1e-9, "f = {f}");
    assert!(rep.scan.len() < 11, "{} scan points", rep.scan.len());
}

/// Newton refinement on the quadratic eigenproblem: for the oscillator `2ẍ + cẋ + 800x = 0`
/// (ζ = 0.05) started 5 % off the eigenvalue `λ = −ζω + iω√(1−ζ²)`, it must return the
/// eigenvalue to 1e-13 relative with a residual below 1e-14 (quadratic convergence).
#[test]
fn quadratic_newton_refines_an_eigenpair() {
    let zeta = 0.05;
    let (model, w) = oscillator(zeta);
    let sys = linearise(&model, &[0.0], &[0.0], &[0.0]).unwrap();
    let exact = Complex::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
    let start = exact * 1.05;
    let phi0 = nalgebra::DVector::from_element(1, Complex::new(1.0, 0.0));
    let r = modes::refine_quadratic(&sys, start, &phi0, 8).unwrap();
    assert!(
        (r.lambda - exact).norm() / exact.norm() < 1e-13,
        "{} vs {exact}",
        r.lambda
    );
    assert!(r.residual < 1e-14, "residual {:e}", r.residual);
}

/// The caller's closure error comes back as itself in the status: a closure of the restrained
/// wheelset that fails above 30 m/s with its own error type (an equilibrium that could not be
/// solved, say) ends the scan with `SystemFailed` carrying that error and the failing speed,
/// after the scan speeds below 30 m/s — it is not turned into a stability error.
#[test]
fn closure_errors_keep_their_type() {
    #[derive(Debug, Clone, PartialEq)]
    struct NoEquilibrium(f64);
    let model = LinearModel::wheelset(WS_M, WS_I, 1e7, L0, R0, LAMBDA, KY, KPSI);
    let n = model.info().n_dof();
    let mut inner = speed_closure(&model, &vec![0.0; n], &vec![0.0; n], &[0.0]).unwrap();
    let at = |v: f64| {
        if v > 30.0 {
            Err(NoEquilibrium(v))
        } else {
            Ok(inner(v).unwrap())
        }
    };
    let rep = critical_speed(at, 5.0, 100.0, &CriticalSpeedSettings::default()).unwrap();
    assert!(!rep.status.is_result());
    match rep.status {
        CriticalSpeedStatus::SystemFailed { speed_mps, error } => {
            assert_eq!(error, NoEquilibrium(speed_mps));
            assert!(speed_mps > 30.0);
        }
        other => panic!("expected SystemFailed, got {other:?}"),
    }
    assert!(rep.scan.iter().all(|p| p.speed_mps <= 30.0));
}

/// The in-place complex LU of the eigenpair refinement solves `A x = b` like nalgebra's LU, on
/// random complex matrices of sizes 1–12 (including one that needs row interchanges at every
/// step: a zero leading diagonal), to 1e-12 relative.
#[test]
fn complex_lu_matches_nalgebra() {
    use nalgebra::{DMatrix, DVector};
    let mut next = uniform(5);
    for n in 1..=12 {
        let mut a = DMatrix::from_fn(n, n, |_, _| Complex::new(next(), next()));
        if n > 1 {
            for i in 0..n {
                a[(i, i)] = Complex::new(0.0, 0.0);
            }
        }
        let b = DVector::from_fn(n, |_, _| Complex::new(next(), next()));
        let reference = a.clone().lu().solve(&b).unwrap();
        let mut factors: Vec<Complex<f64>> = a.as_slice().to_vec();
        let mut perm = vec![0; n];
        let mut x = b.clone();
        assert!(super::modes::complex_lu_solve(
            &mut factors,
            &mut perm,
            n,
            x.as_mut_slice()
        ));
        let err = (&x - &reference).norm() / reference.norm();
        assert!(err < 1e-12, "n = {n}: relative difference {err:e}");
    }
    // An exactly singular matrix is refused.
    let mut z = vec![Complex::new(0.0, 0.0); 4];
    let mut b = vec![Complex::new(1.0, 0.0); 2];
    assert!(!super::modes::complex_lu_solve(
        &mut z,
        &mut [0; 2],
        2,
        &mut b
    ));
}

/// The state matrix's own LU (partial pivoting, sparse triangular solves) against nalgebra's
/// LU solve of `M X = ∂f/∂q` and `M X = ∂f/∂q̇`: a dense mass matrix whose first pivot is tiny
/// (rows must be swapped), a block-diagonal one, a diagonal one (bit-identical: the solve is
/// one division per entry) — to 1e-13 of each block's largest entry; the `[0, I]` top half
/// exact; a mass matrix whose pivots span more than 10¹⁴ is refused as singular.
#[test]
fn state_matrix_matches_nalgebra_lu() {
    let mut rnd = uniform(5);
    let n = 7;
    let k = DMatrix::from_fn(n, n, |_, _| 1e6 * rnd());
    let c = DMatrix::from_fn(n, n, |_, _| 1e3 * rnd());
    let dense = DMatrix::from_fn(n, n, |i, j| {
        let x = rnd();
        if i == 0 && j == 0 {
            1e-9
        } else if i == j {
            10.0 + x
        } else {
            x
        }
    });
    let block = DMatrix::from_fn(n, n, |i, j| {
        if i / 3 == j / 3 {
            if i == j {
                500.0 + rnd()
            } else {
                20.0 * rnd()
            }
        } else {
            0.0
        }
    });
    let diagonal = DMatrix::from_fn(n, n, |i, j| if i == j { 10f64.powi(i as i32) } else { 0.0 });
    for (name, m) in [("dense", dense), ("block", block), ("diagonal", diagonal)] {
        let sys = LinearSystem::new(m.clone(), k.clone(), c.clone(), Vec::new()).unwrap();
        let a = sys.state_matrix().unwrap();
        let lu = m.clone().lu();
        for (col0, rhs) in [(0, &k), (n, &c)] {
            let x = lu.solve(rhs).unwrap();
            let ours = a.view((n, col0), (n, n));
            let scale = x.amax();
            let err = (ours - &x).amax();
            if name == "diagonal" {
                assert_eq!(err, 0.0, "{name}");
            }
            assert!(err <= 1e-13 * scale, "{name}: {err:e} of {scale:e}");
        }
        for i in 0..n {
            for j in 0..2 * n {
                assert_eq!(a[(i, j)], if j == n + i { 1.0 } else { 0.0 });
            }
        }
    }
    let nearly = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0, 1e-15, 2.0]));
    let z = DMatrix::zeros(3, 3);
    let sys = LinearSystem::new(nearly, z.clone(), z, Vec::new()).unwrap();
    assert!(matches!(
        sys.state_matrix(),
        Err(StabilityError::SingularMass { ratio }) if (ratio - 0.5e-15).abs() < 1e-30
    ));
}

/// `first_step` outside (0, 1] (or NaN) is a setting error naming the field, not a scan.
#[test]
fn first_step_outside_its_range_is_refused() {
    let model = LinearModel::wheelset(WS_M, WS_I, 1.0e7, L0, R0, LAMBDA, KY, KPSI);
    for bad in [0.0, -0.5, 1.5, f64::NAN] {
        let at = speed_closure(&model, &[0.0; 2], &[0.0; 2], &[0.0]).unwrap();
        let settings = CriticalSpeedSettings {
            first_step: bad,
            ..Default::default()
        };
        match critical_speed(at, 1.0, 100.0, &settings) {
            Err(StabilityError::InvalidSetting { name, .. }) => assert_eq!(name, "first_step"),
            other => panic!("first_step {bad}: {other:?}"),
        }
    }
}

/// The lane check finds the first non-finite entry wherever it is (each position of slices of
/// length 0–13, NaN, +∞ and −∞, alone and after another), and none in finite slices that
/// include ±0, subnormals and ±f64::MAX.
#[test]
fn first_non_finite_is_the_first_non_finite_entry() {
    let finite = [
        0.0,
        -0.0,
        1.0,
        -3.5,
        f64::MIN_POSITIVE / 4.0,
        f64::MAX,
        -f64::MAX,
    ];
    for len in 0..=13 {
        let base: Vec<f64> = (0..len).map(|k| finite[k % finite.len()]).collect();
        assert_eq!(super::first_non_finite(&base), None, "len {len}");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for k in 0..len {
                let mut v = base.clone();
                v[k] = bad;
                assert_eq!(super::first_non_finite(&v), Some(k), "len {len}, at {k}");
                if k + 1 < len {
                    v[k + 1] = f64::NAN;
                    assert_eq!(super::first_non_finite(&v), Some(k));
                }
            }
        }
    }
}
