//! Linear stability of compiled DSL models with real contact blocks (`railcurve::linear`)
//! against closed forms of linear wheelset and truck theory (Routh–Hurwitz, Wickens, Klingel),
//! against time integration of the model itself, and a design trend of the conventional truck;
//! plus the `critical-speed` / `eigen` command line.
//!
//! The linear contact used by the closed-form checks: a cone of conicity λ on knife-edge rails
//! (textbook kinematics, Δr = 2λy exactly), Kalker's linear law with fixed coefficients
//! f11 = f33 = f (longitudinal and lateral; f12 = f22 = 0), no gravitational stiffness, no spin
//! creep. The knife edges sit under the taping lines, l0 = 1.360 m / 2 + 0.070 m = 0.75 m, and
//! the block's nominal radius is the model's `r0`.

use railcurve::linear::{
    self, ContactLinearisation, CriticalSpeedResult, EigenEntry, EigenStatus, Equilibrium,
    LinearContact, LinearSettings, ModeKind,
};
use railcurve::runtime::integrate::{integrate, AdaptiveSettings, Method, ModelOde, Output};
use railcurve::runtime::stability::CriticalSpeedStatus;
use railcurve::runtime::Model;
use railcurve::setup::TableCache;
use std::f64::consts::PI;

mod common;

use common::linear_truck;

const LAMBDA: f64 = 0.05;
const L0: f64 = 0.75;

fn linear_contact(f: f64, r0: f64) -> LinearContact {
    LinearContact::new(
        &common::linear_config(f, LAMBDA, r0),
        &TableCache::new(),
        ContactLinearisation::LocalGradients,
    )
    .unwrap()
}

/// A built-in model on its default deck with overrides and contact overrides, with the
/// local-gradient contact installed.
fn on_deck(
    model: &str,
    overrides: &[&str],
    contact: &[(&str, &str)],
) -> (Box<dyn Model>, LinearContact) {
    let c = common::configured(model, overrides, contact);
    let lc = LinearContact::new(
        &c.contact_config().unwrap(),
        &TableCache::new(),
        ContactLinearisation::LocalGradients,
    )
    .unwrap();
    let mut m = c.model;
    lc.install(m.as_mut()).unwrap();
    (m, lc)
}

fn restrained(f: f64) -> (railcurve::models::restrained_wheelset::Model, LinearContact) {
    let mut m = railcurve::models::restrained_wheelset::Model::default();
    let lc = linear_contact(f, m.params.r0);
    lc.install(&mut m).unwrap();
    (m, lc)
}

fn crit(m: &dyn Model, lc: &LinearContact, v_max: f64) -> CriticalSpeedResult {
    let r = linear::critical_speed(
        m,
        lc,
        Equilibrium::Tangent,
        1.0,
        v_max,
        &LinearSettings::default(),
    )
    .unwrap();
    assert_eq!(r.status, CriticalSpeedStatus::Found, "{r:?}");
    r
}

/// Parameters of the two-DOF restrained wheelset.
struct Ws {
    m: f64,
    i: f64,
    k_y: f64,
    k_psi: f64,
    r0: f64,
    f: f64,
}

impl Ws {
    /// Routh–Hurwitz critical speed of
    ///
    /// ```text
    ///   m ÿ + (2f/V) ẏ + k_y y − 2f ψ = 0
    ///   I ψ̈ + (2f l0²/V) ψ̇ + k_ψ ψ + (2f l0 λ/r0) y = 0
    /// ```
    ///
    /// With `y, ψ ∝ e^{st}` the characteristic polynomial is
    /// `(m s² + c1 s + k_y)(I s² + c2 s + k_ψ) + 4f² l0 λ/r0 = a4 s⁴ + a3 s³ + a2 s² + a1 s + a0`,
    /// `c1 = 2f/V`, `c2 = 2f l0²/V`:
    /// `a4 = mI`, `a3 = m c2 + I c1 = (2f/V) Q`, `a2 = m k_ψ + I k_y + c1 c2`,
    /// `a1 = c1 k_ψ + c2 k_y = (2f/V) P`, `a0 = k_y k_ψ + 4f² l0 λ/r0`, with
    /// `P = k_ψ + l0² k_y`, `Q = I + m l0²`. All `a_i > 0`, so by Routh–Hurwitz a pair of roots
    /// crosses the imaginary axis where `H = a1 a2 a3 − a4 a1² − a0 a3² = 0`. Dividing by
    /// `(2f/V)²` and solving for `1/V²` (the only place `V` remains is `c1 c2 = 4f² l0²/V²`):
    ///
    /// ```text
    ///   V_c² = 4 f² l0² P Q / (a0 Q² + m I P² − P Q (m k_ψ + I k_y)),
    /// ```
    ///
    /// stable below. For `f → ∞`, `a0 → 4f² l0 λ/r0` dominates and
    /// `V_c² → (r0 l0/λ) P/Q` (Wickens, *Fundamentals of Rail Vehicle Dynamics*, 2003, §3.3).
    fn routh_hurwitz(&self) -> f64 {
        let (p, q) = (self.k_psi + L0 * L0 * self.k_y, self.i + self.m * L0 * L0);
        let a0 = self.k_y * self.k_psi + 4.0 * self.f * self.f * L0 * LAMBDA / self.r0;
        let den = a0 * q * q + self.m * self.i * p * p
            - p * q * (self.m * self.k_psi + self.i * self.k_y);
        (4.0 * self.f * self.f * L0 * L0 * p * q / den).sqrt()
    }

    /// Wickens' large-creep limit `V² = (r0 l0/λ)(k_ψ + k_y l0²)/(I + m l0²)`, and the
    /// relative first-order distance of the finite-creep result from it,
    /// `½ |C| r0 / (4 f² l0 λ Q²)` with `C = k_y k_ψ Q² + m I P² − P Q (m k_ψ + I k_y)`.
    fn wickens(&self) -> (f64, f64) {
        let (p, q) = (self.k_psi + L0 * L0 * self.k_y, self.i + self.m * L0 * L0);
        let c = self.k_y * self.k_psi * q * q + self.m * self.i * p * p
            - p * q * (self.m * self.k_psi + self.i * self.k_y);
        let v = (self.r0 * L0 / LAMBDA * p / q).sqrt();
        (
            v,
            0.5 * c.abs() * self.r0 / (4.0 * self.f * self.f * L0 * LAMBDA * q * q),
        )
    }
}

fn ws_of(m: &railcurve::models::restrained_wheelset::Model, f: f64) -> Ws {
    let p = &m.params;
    Ws {
        m: p.m_w,
        i: p.i_wz,
        k_y: p.k_y,
        k_psi: p.k_yaw,
        r0: p.r0,
        f,
    }
}

/// The compiled `restrained-wheelset` (lateral spring k_y; two longitudinal springs
/// k_yaw/(2d²) at ±d, i.e. k_ψ = k_yaw) on the linear contact: the eigenvalue critical speed
/// equals the Routh–Hurwitz closed form ([`Ws::routh_hurwitz`]) to 1e-8 relative (measured
/// ~1e-11; Brent tolerance 1e-9 m/s; the block's creepages are exactly linear at the centred state, so the
/// only other error is rounding in the eigenvalues), for a realistic and a stiff creep
/// coefficient and for a second restraint setting.
#[test]
fn restrained_wheelset_matches_routh_hurwitz() {
    for (f, k_y, k_yaw) in [
        (1.0e7, 1.0e6, 5.0e6),
        (3.0e6, 2.0e6, 1.0e6),
        (1.0e8, 1.0e6, 5.0e6),
    ] {
        let (mut m, lc) = restrained(f);
        m.params.k_y = k_y;
        m.params.k_yaw = k_yaw;
        let expected = ws_of(&m, f).routh_hurwitz();
        let r = crit(&m, &lc, 3.0 * expected);
        let v = r.critical_speed_mps.unwrap();
        assert!(
            (v / expected - 1.0).abs() < 1e-8,
            "f = {f}: {v} vs Routh–Hurwitz {expected}"
        );
        // The crossing mode is the coupled lateral/yaw hunting mode.
        let names: Vec<&str> = r.mode.iter().map(|c| c.dof.as_str()).collect();
        assert!(
            names.contains(&"ws.y") && names.contains(&"ws.yaw"),
            "{names:?}"
        );
    }
}

/// Large creep: with f = 1e10 N the critical speed approaches Wickens' limit
/// `V² = (r0 l0/λ)(k_ψ + k_y l0²)/(I + m l0²)` within the first-order finite-creep distance
/// ([`Ws::wickens`]: 1.2e-3 at f = 1e8, 1.2e-7 at f = 1e10; measured 1.2e-3 and 1.9e-7),
/// doubled, plus 1e-6 for the eigenvalue rounding (ε‖A‖ ≈ 1e-11 1/s with ‖A‖ ≈ 2f/(mV)) divided
/// by the slope d(Re λ)/dV, which is O(1/f); and the distance shrinks as f grows.
#[test]
fn restrained_wheelset_large_creep_limit_is_wickens() {
    let mut last = f64::INFINITY;
    for f in [1.0e8, 1.0e10] {
        let (m, lc) = restrained(f);
        let (vw, bound) = ws_of(&m, f).wickens();
        let v = crit(&m, &lc, 3.0 * vw).critical_speed_mps.unwrap();
        let rel = (v / vw - 1.0).abs();
        assert!(
            rel <= 2.0 * bound + 1e-6,
            "f = {f}: {v} vs Wickens {vw} (rel {rel:e}, bound {bound:e})"
        );
        assert!(rel < last, "f = {f}: distance {rel:e} did not shrink");
        last = rel;
    }
}

/// The built-in `wheelset` model has a spin-perturbation DOF (cyclic): its angle gives a zero
/// eigenvalue and its rate a fast real creep mode `λ = −2 f33 r0² / (I_wy V)` (f33 the
/// longitudinal creep coefficient; the spin
/// perturbation decouples from lateral/yaw on a cone: the rolling-radius difference is
/// antisymmetric, the spin creepage symmetric). Restrained like the `restrained-wheelset`
/// (torsional k_yaw instead of the spring pair), its critical speed must be the same
/// Routh–Hurwitz value to 1e-8: the real modes must not disturb the crossing search. The
/// spin mode's eigenvalue is checked against the formula to 1e-6 as well.
#[test]
fn spin_dof_does_not_disturb_critical_speed() {
    let f = 1.0e7;
    let mut m = railcurve::models::wheelset::Model::default();
    m.params.k_y = 1.0e6;
    m.params.k_yaw = 5.0e6;
    let lc = linear_contact(f, m.params.r0);
    lc.install(&mut m).unwrap();
    let p = &m.params;
    let ws = Ws {
        m: p.m_w,
        i: p.i_wz,
        k_y: p.k_y,
        k_psi: p.k_yaw,
        r0: p.r0,
        f,
    };
    let expected = ws.routh_hurwitz();
    let v = crit(&m, &lc, 3.0 * expected).critical_speed_mps.unwrap();
    assert!(
        (v / expected - 1.0).abs() < 1e-8,
        "{v} vs Routh–Hurwitz {expected}"
    );

    let speed = 20.0;
    let e = linear::eigen_at(
        &m,
        &lc,
        Equilibrium::Tangent,
        speed,
        &LinearSettings::default(),
    )
    .unwrap();
    assert_eq!(e.status, EigenStatus::Found);
    let spin_rate = -2.0 * f * p.r0 * p.r0 / (p.i_wy * speed);
    let real: Vec<&EigenEntry> = e.modes.iter().filter(|x| x.im == 0.0).collect();
    assert!(
        real.iter()
            .any(|x| x.re.abs() < 1e-9 && x.kind == ModeKind::Zero && x.damping_ratio.is_none()),
        "no zero eigenvalue: {real:?}"
    );
    assert!(
        real.iter().any(|x| (x.re / spin_rate - 1.0).abs() < 1e-6),
        "no spin creep mode at {spin_rate}: {real:?}"
    );
}

/// Klingel's kinematic oscillation of a free coned wheelset: with rolling without slip
/// (f → ∞) `ÿ = −(V² λ/(r0 l0)) y`, so `ω = V √(λ/(r0 l0))` (Klingel 1883; Wickens 2003 §2.2).
/// The built-in `wheelset` model (k_y = k_yaw = 0, with its spin DOF) at f = 1e10 N: the one
/// oscillatory mode has this frequency to 1e-6 relative at 10 and 40 m/s (the inertia
/// correction is second order in ε = m V ω / (2f) ≲ 5e-5 here; measured 4e-9); it is unstable (the free wheelset hunts at every
/// speed), so `critical-speed` reports it unstable at the lowest speed.
#[test]
fn free_wheelset_kinematic_frequency_is_klingel() {
    let f = 1.0e10;
    let mut m = railcurve::models::wheelset::Model::default();
    m.params.k_y = 0.0;
    m.params.k_yaw = 0.0;
    let lc = linear_contact(f, m.params.r0);
    lc.install(&mut m).unwrap();
    for speed in [10.0, 40.0] {
        let e = linear::eigen_at(
            &m,
            &lc,
            Equilibrium::Tangent,
            speed,
            &LinearSettings::default(),
        )
        .unwrap();
        let osc: Vec<&EigenEntry> = e.modes.iter().filter(|x| x.frequency_hz > 1e-3).collect();
        assert_eq!(osc.len(), 1, "{osc:?}");
        let w = speed * (LAMBDA / (m.params.r0 * L0)).sqrt();
        assert!(
            (osc[0].im / w - 1.0).abs() < 1e-6,
            "V = {speed}: {} vs Klingel {w}",
            osc[0].im
        );
        assert!(
            osc[0].re > 0.0,
            "free wheelset should be unstable: {:?}",
            osc[0]
        );
    }
    let r = linear::critical_speed(
        &m,
        &lc,
        Equilibrium::Tangent,
        1.0,
        50.0,
        &LinearSettings::default(),
    )
    .unwrap();
    assert_eq!(r.status, CriticalSpeedStatus::UnstableAtMinimum);
    assert_eq!(r.critical_speed_mps, None);
}

/// Kinematic oscillation of a rigid two-axle truck (Wickens 2003, §2.3): the wheelsets cannot
/// yaw relative to the frame, so rolling without slip at both axles gives
/// `ÿ (1 + a²/l0²) = −(V² λ/(r0 l0)) y`: the wavelength is `√(1 + a²/l0²)` times the
/// wheelset's, `ω_t = V √(λ/(r0 l0)) / √(1 + a²/l0²)`. The inline model with very stiff primary
/// springs (1e12 N/m) and large creep (f = 1e9 N) at V = 10 m/s: the lowest-frequency
/// oscillatory mode has this frequency to 1e-5 relative (measured 1.1e-8). The error sources are the inertia
/// correction, ε = m V ω/(2f) ≈ 1e-5 (second order in ε, as in the Klingel test), and the
/// suspension flexibility, f/k = 1e-3: the frequency's sensitivity to it is at most of the
/// same order as to ε, second order, ≲ (f/k)² = 1e-6.
#[test]
fn rigid_truck_kinematic_wavelength() {
    let f = 1.0e9;
    let k = 1.0e12;
    let mut m = linear_truck::linear_truck::Model::default();
    m.params.k_px = k;
    m.params.k_py = k;
    let r0 = 0.46;
    let lc = linear_contact(f, r0);
    lc.install(&mut m).unwrap();
    let speed = 10.0;
    let e = linear::eigen_at(
        &m,
        &lc,
        Equilibrium::Tangent,
        speed,
        &LinearSettings::default(),
    )
    .unwrap();
    let lowest = e
        .modes
        .iter()
        .filter(|x| x.frequency_hz > 1e-3)
        .min_by(|a, b| a.im.total_cmp(&b.im))
        .unwrap();
    let a = m.params.a;
    let w_ws = speed * (LAMBDA / (r0 * L0)).sqrt();
    let w = w_ws / (1.0 + a * a / (L0 * L0)).sqrt();
    assert!(
        (lowest.im / w - 1.0).abs() < 1e-5,
        "{} vs rigid truck {w}",
        lowest.im
    );
}

/// Eigenvalues against time integration: the compiled `restrained-wheelset` model itself (not
/// its linearisation) is integrated by Dormand–Prince (rtol 1e-11) from the real part of the
/// least-damped mode's eigenvector, scaled to 10 µm, at 0.8 and 1.2 times the critical speed
/// (one decaying, one growing case). For a linear system the response is then
/// `y = A e^{σt} cos(ωt + φ)`; at successive upward zero crossings of y (linear interpolation
/// between samples 1/400 period apart) the spacing is 2π/ω and ẏ grows like e^{σt}. The fitted
/// ω and σ agree with the eigenvalue to 1e-7 |λ| (measured ≲ 1.4e-9; sampling/interpolation
/// error of the crossings and of ẏ ~1e-8, the contact's geometric non-linearity at 10 µm
/// ~1e-8, integration error ~1e-10).
#[test]
fn eigenvalues_match_integrated_response() {
    let f = 1.0e7;
    let (m, lc) = restrained(f);
    let vc = ws_of(&m, f).routh_hurwitz();
    for speed in [0.8 * vc, 1.2 * vc] {
        let settings = LinearSettings {
            dominant_threshold: 0.0,
            ..LinearSettings::default()
        };
        let e = linear::eigen_at(&m, &lc, Equilibrium::Tangent, speed, &settings).unwrap();
        let mode = e
            .modes
            .iter()
            .filter(|x| x.frequency_hz > 1e-3)
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .unwrap()
            .clone();
        let info = m.info();
        let n = info.n_dof();
        let (lr, li) = (mode.re, mode.im);
        let mut x0 = vec![0.0; 2 * n];
        for c in &mode.dominant {
            let i = info.dof_index(&c.dof).unwrap();
            let (vr, vi) = (
                c.magnitude * c.phase_rad.cos(),
                c.magnitude * c.phase_rad.sin(),
            );
            x0[i] = 1e-5 * vr;
            x0[n + i] = 1e-5 * (lr * vr - li * vi);
        }
        let u: Vec<f64> = railcurve::steady::inputs(
            &m,
            &railcurve::steady::CurveCase {
                curvature: 0.0,
                cant: 0.0,
                speed,
            },
        )
        .unwrap();
        let mut ode = ModelOde::new(&m, |_t, uu: &mut [f64]| {
            uu.copy_from_slice(&u);
            Ok(())
        });
        let period = 2.0 * PI / li;
        let t_end = 6.0 * period;
        let samples = 2400;
        let times: Vec<f64> = (0..=samples)
            .map(|k| t_end * k as f64 / samples as f64)
            .collect();
        let method = Method::DormandPrince(AdaptiveSettings {
            rtol: 1e-11,
            atol: 1e-18,
            ..AdaptiveSettings::default()
        });
        let sol = integrate(&mut ode, 0.0, t_end, &x0, &method, &Output::Times(times)).unwrap();
        assert_eq!(sol.t.len(), samples + 1, "{:?}", sol.status);
        let iy = info.dof_index("ws.y").unwrap();
        let mut crossings = Vec::new();
        for k in 0..samples {
            let (y0, y1) = (sol.x[k][iy], sol.x[k + 1][iy]);
            if y0 < 0.0 && y1 >= 0.0 {
                let s = y0 / (y0 - y1);
                let t = sol.t[k] + s * (sol.t[k + 1] - sol.t[k]);
                let yd = sol.x[k][n + iy] + s * (sol.x[k + 1][n + iy] - sol.x[k][n + iy]);
                crossings.push((t, yd));
            }
        }
        assert!(crossings.len() >= 5, "{crossings:?}");
        let (first, last) = (crossings[0], crossings[crossings.len() - 1]);
        let cycles = (crossings.len() - 1) as f64;
        let omega = 2.0 * PI * cycles / (last.0 - first.0);
        let sigma = (last.1 / first.1).ln() / (last.0 - first.0);
        let mag = lr.hypot(li);
        assert!(
            (omega - li).abs() < 1e-7 * mag,
            "V = {speed}: ω {omega} vs {li}"
        );
        assert!(
            (sigma - lr).abs() < 1e-7 * mag,
            "V = {speed}: σ {sigma} vs {lr}"
        );
    }
}

/// The equivalent-conicity linearisation of a cone on knife edges is the cone itself: the
/// EN 15302 conicity of cone:0.05 is 0.05 (to 1e-9: on a cone Δr = 2λy is exactly linear, so the
/// EN 15302 RK4 integration is exact up to its period location, measured 1e-14) and the
/// critical speed equals the local-gradient one to 1e-9 relative (measured 1e-12).
#[test]
fn equivalent_conicity_of_a_cone_reproduces_local_gradients() {
    let f = 1.0e7;
    let (m0, lc0) = restrained(f);
    let v0 = crit(&m0, &lc0, 300.0).critical_speed_mps.unwrap();
    let mut m = railcurve::models::restrained_wheelset::Model::default();
    let lc = LinearContact::new(
        &common::linear_config(f, LAMBDA, m.params.r0),
        &TableCache::new(),
        ContactLinearisation::EquivalentConicity { amplitude_m: 3e-3 },
    )
    .unwrap();
    lc.install(&mut m).unwrap();
    let lam = lc.equivalent_conicity.unwrap();
    assert!((lam / LAMBDA - 1.0).abs() < 1e-9, "{lam}");
    let v = crit(&m, &lc, 300.0).critical_speed_mps.unwrap();
    assert!((v / v0 - 1.0).abs() < 1e-9, "{v} vs {v0}");
}

fn conventional_critical(k_py_lbf_ft: f64) -> f64 {
    let (m, lc) = on_deck(
        "conventional",
        &[&format!("k_py={k_py_lbf_ft} lbf/ft")],
        &[],
    );
    crit(m.as_ref(), &lc, 200.0).critical_speed_mps.unwrap()
}

/// Design trend (Wickens 2003, §5.3; Nagurka 1983, ch. 4): in a conventional truck the primary
/// lateral stiffness supplies the interaxle shear stiffness that couples the wheelsets' lateral
/// motion through the frame; below its optimum, stiffer shear restraint raises the critical
/// speed. The built-in `conventional` truck on the transit-baseline deck with its default
/// profiles (AAR 1:20 on worn AAR, Shen–Hedrick–Elkins law linearised at zero creep): the
/// critical speed increases by more than 5 % per step as k_py goes 2e4 → 5e4 → 1e5 → 2e5
/// lbf/ft (measured 53.1, 67.6, 82.3, 93.0 m/s). Beyond that the shear stiffness saturates
/// (it acts in series with the longitudinal springs, k_px = 5e5 lbf/ft) and the critical speed
/// levels off near 94–95 m/s at 5e5 lbf/ft, so the trend is asserted only in the rising range.
#[test]
fn primary_lateral_stiffness_raises_conventional_critical_speed() {
    let ks = [2e4, 5e4, 1e5, 2e5];
    let v: Vec<f64> = ks.iter().map(|&k| conventional_critical(k)).collect();
    for w in v.windows(2) {
        assert!(
            w[1] > 1.05 * w[0],
            "critical speeds {v:?} for k_py {ks:?} lbf/ft"
        );
    }
}

/// The FSR II truck with the narrow 0.5 Hz instability band (see the next test's docs).
fn fsr_narrow_band_truck() -> (Box<dyn Model>, LinearContact) {
    on_deck(
        "forced-steered-ii",
        &[
            "k_px=5e4 lbf/ft",
            "k_s2=5e5 lbf/ft",
            "g_b=0.14",
            "k_b2=3.727594e7",
        ],
        &[("wheel", "heumann"), ("rail", "worn-aar")],
    )
}

/// A narrow instability band on a real model. The FSR II truck of `study chapter4` with the
/// Heumann-style wheel on worn AAR rail and a stiff steering linkage (k_px = 5e4 lbf/ft,
/// k_s2 = 5e5 lbf/ft, g_b = 0.14, k_b2 = 3.727594e7 N/m) has a lightly damped 0.5 Hz mode
/// whose real part dips, then rises through zero near 11.74 m/s and falls back below zero near
/// 15.1 m/s; the kinematic mode crosses again near 21.2 m/s. A dense uniform scan (0.125 m/s
/// steps over 5…40 m/s) gives the reference for the lowest crossing. The default adaptive
/// scan over 5…150 m/s must find the same speed to 1e-6 relative, although its largest step
/// (14.5 m/s) is four times the band, with the crossing frequency to 1e-6; a uniform scan with
/// that step (11 points) steps over the band and reports the higher crossing. The premise, a
/// band narrower than 10 m/s, is checked by eigen analysis above the crossing (the band's
/// edges quoted here were measured with `railcurve eigen`; they are not asserted).
#[test]
fn adaptive_scan_finds_a_narrow_band_of_the_fsr_truck() {
    let (m, lc) = fsr_narrow_band_truck();
    let run = |v_max: f64, points: usize, adaptive: bool| {
        let mut s = LinearSettings::default();
        s.critical.scan_points = points;
        s.critical.adaptive_scan = adaptive;
        linear::critical_speed(m.as_ref(), &lc, Equilibrium::Tangent, 5.0, v_max, &s).unwrap()
    };
    let dense = run(40.0, 281, false);
    let vd = dense.critical_speed_mps.unwrap();
    // Premise: the band is narrower than the adaptive scan's largest step (14.5 m/s): the truck
    // is stable again at some speed within 10 m/s above the crossing (0.25 m/s search).
    let restabilised = (1..=40).map(|k| vd + 0.25 * k as f64).any(|v| {
        linear::eigen_at(
            m.as_ref(),
            &lc,
            Equilibrium::Tangent,
            v,
            &LinearSettings::default(),
        )
        .unwrap()
        .max_oscillatory_real_part
        .is_some_and(|g| g < 0.0)
    });
    assert!(
        restabilised,
        "dense-scan reference {vd}: no re-stabilisation within 10 m/s"
    );
    let adaptive = run(150.0, 11, true);
    assert_eq!(adaptive.status, CriticalSpeedStatus::Found);
    let va = adaptive.critical_speed_mps.unwrap();
    assert!((va / vd - 1.0).abs() < 1e-6, "adaptive {va} vs dense {vd}");
    let (fa, fd) = (adaptive.frequency_hz.unwrap(), dense.frequency_hz.unwrap());
    assert!((fa / fd - 1.0).abs() < 1e-6, "frequency {fa} vs dense {fd}");
    let coarse = run(150.0, 11, false).critical_speed_mps.unwrap();
    assert!(coarse > vd + 5.0, "uniform coarse scan {coarse} vs {vd}");
}

/// The critical-speed search linearises about exact equilibria. On tangent track the search
/// solves the equilibrium once, at the first speed (from the start `linear::equilibrium`
/// predicts, which for this symmetric truck is the root: no Newton iteration), and predicts the
/// others: with one speed
/// solved, by scaling the spin rates with speed (they are the only part of the equilibrium that
/// moves with speed there), then by the secant through the two nearest; a prediction that meets
/// the steady tolerance is linearised without a solve. The conventional truck with the AAR 1:20
/// wheel on worn AAR rail (the stability suite's case), 1…150 m/s: the library's critical speed
/// equals, to 1e-10 m/s, the same runtime search on a closure that solves every equilibrium
/// cold with the residual tolerance tightened from 1e-9 to 1e-13 (before the spin rates were
/// scaled, the two differed by 1.9e-8 m/s: the second speed's solve, started from the first
/// speed's state, stopped within the default tolerance with spin rates 1.7e-8 relative off,
/// which the secant carried to every later speed); and the library's Newton iterations are
/// those of the first speed's cold solve alone.
#[test]
fn critical_speed_equilibria_are_exact_on_tangent_track() {
    let (m, lc) = on_deck(
        "conventional",
        &[],
        &[("wheel", "aar-1in20"), ("rail", "worn-aar")],
    );
    let settings = LinearSettings::default();
    let r = linear::critical_speed(m.as_ref(), &lc, Equilibrium::Tangent, 1.0, 150.0, &settings)
        .unwrap();
    assert_eq!(r.status, CriticalSpeedStatus::Found);
    let v = r.critical_speed_mps.unwrap();
    let mut tight = settings.steady.clone();
    tight.newton.residual_tol = 1e-13;
    let first = linear::equilibrium(
        m.as_ref(),
        &lc.setup,
        Equilibrium::Tangent,
        1.0,
        None,
        &tight,
    )
    .unwrap();
    let cold = |speed: f64| -> Result<railcurve::runtime::stability::LinearSystem, String> {
        let st = linear::equilibrium(
            m.as_ref(),
            &lc.setup,
            Equilibrium::Tangent,
            speed,
            None,
            &tight,
        )
        .map_err(|e| format!("{e:?}"))?;
        railcurve::runtime::stability::linearise(m.as_ref(), &st.q, &st.qd, &st.u)
            .map_err(|e| e.to_string())
    };
    let reference =
        railcurve::runtime::stability::critical_speed(cold, 1.0, 150.0, &settings.critical)
            .unwrap();
    assert_eq!(reference.status, CriticalSpeedStatus::Found);
    let vr = reference.critical_speed_mps.unwrap();
    assert!((v - vr).abs() <= 1e-10, "library {v} vs cold solves {vr}");
    let first_default = linear::equilibrium(
        m.as_ref(),
        &lc.setup,
        Equilibrium::Tangent,
        1.0,
        None,
        &settings.steady,
    )
    .unwrap();
    assert!(first.iterations >= first_default.iterations);
    assert_eq!(
        r.equilibrium_iterations, first_default.iterations,
        "Newton iterations of the search vs the first speed's cold solve"
    );
}

/// Without a warm start the tangent-track equilibrium starts from the centred state with the
/// spin rates of zero longitudinal creepage, `β̇ = V (1/r(0) − 1/r0)` from the contact table
/// (`linear::equilibrium`'s prediction). The reference is the steady solve started from the
/// centred state with zero spin rates (an explicit zero warm start, the start before the
/// prediction), with the residual tolerance tightened to 1e-13. The conventional truck (AAR 1:20
/// on worn AAR rail, symmetric, no drive torque) at 1, 37 and 150 m/s: the prediction is the
/// equilibrium (no Newton iteration, against 3 from zero spin rates), every unknown within
/// 1e-12 of the reference's (spin rates in rad/s, about 5e-4 V); with a drive torque of
/// 2 kN·m on the leading axle the prediction is only a start, and the solve from it takes
/// Newton iterations and converges to the reference within 1e-8 (the default tolerance).
#[test]
fn tangent_equilibrium_start_is_the_zero_creepage_spin() {
    for (overrides, exact) in [(&[][..], true), (&["t_lead=2000 N*m"][..], false)] {
        let (m, lc) = on_deck(
            "conventional",
            overrides,
            &[("wheel", "aar-1in20"), ("rail", "worn-aar")],
        );
        let settings = LinearSettings::default();
        let mut tight = settings.steady.clone();
        tight.newton.residual_tol = 1e-13;
        let n = m.info().n_dof();
        for v in [1.0, 37.0, 150.0] {
            let at = |warm: Option<&[f64]>, s: &railcurve::steady::SteadySettings| {
                linear::equilibrium(m.as_ref(), &lc.setup, Equilibrium::Tangent, v, warm, s)
                    .unwrap()
            };
            let reference = at(Some(&vec![0.0; n]), &tight);
            let from_zero = at(Some(&vec![0.0; n]), &settings.steady);
            let predicted = at(None, &settings.steady);
            // The solve from a mere start stops at the default residual tolerance (1e-9 of the
            // wheel load), which leaves the spin rates up to ~1e-10 V off the tight solve.
            let tol = if exact { 1e-12 } else { 1e-8 };
            for (a, b) in predicted.z.iter().zip(&reference.z) {
                assert!(
                    (a - b).abs() <= tol,
                    "{overrides:?} at {v} m/s: {:?} vs {:?}",
                    predicted.z,
                    reference.z
                );
            }
            if exact {
                assert_eq!(predicted.iterations, 0, "at {v} m/s");
                assert!(
                    from_zero.iterations >= 2,
                    "at {v} m/s: {}",
                    from_zero.iterations
                );
                assert!(reference.z.iter().any(|&x| x != 0.0));
            } else {
                assert!(predicted.iterations >= 1, "at {v} m/s");
            }
        }
    }
}

fn cli(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_railcurve"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `railcurve critical-speed --json` gives the documented keys (speed in m/s and mph, frequency,
/// stable-up-to, mode list of {dof, magnitude, phase_rad}), the mph figure is the m/s one over
/// 0.44704, and the m/s figure equals the library's result for the same model and deck; bad
/// input exits with 2 and names the flag.
#[test]
fn critical_speed_cli_json_and_errors() {
    let (code, out, err) = cli(&[
        "critical-speed",
        "restrained-wheelset",
        "--v-max-mps",
        "300",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let v = j["critical_speed_mps"].as_f64().unwrap();
    let mph = j["critical_speed_mph"].as_f64().unwrap();
    assert!((mph * 0.44704 - v).abs() < 1e-9 * v);
    assert!(j["frequency_hz"].as_f64().unwrap() > 0.0);
    assert!(j["stable_up_to_mps"].as_f64().unwrap() <= v);
    let mode = j["mode"].as_array().unwrap();
    assert_eq!(mode[0]["dof"].as_str().unwrap(), "ws.y");
    assert_eq!(mode[0]["magnitude"].as_f64().unwrap(), 1.0);
    assert!(mode[0]["phase_rad"].as_f64().is_some());

    let (m, lc) = on_deck("restrained-wheelset", &[], &[]);
    let lib = crit(m.as_ref(), &lc, 300.0).critical_speed_mps.unwrap();
    assert!((lib - v).abs() < 1e-9 * v, "{lib} vs {v}");

    for (args, flag) in [
        (
            vec!["critical-speed", "restrained-wheelset", "--v-max-mps=-1"],
            "--v-max-mps",
        ),
        (
            vec![
                "critical-speed",
                "restrained-wheelset",
                "--v-min-mps",
                "50",
                "--v-max-mps",
                "10",
            ],
            "--v-max-mps",
        ),
        (
            vec![
                "critical-speed",
                "restrained-wheelset",
                "--conicity-amplitude-mm=0",
            ],
            "--conicity-amplitude-mm",
        ),
        (
            vec!["eigen", "restrained-wheelset", "--speed-mps", "0"],
            "--speed-mps",
        ),
    ] {
        let (code, _, err) = cli(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(flag), "{args:?}: {err}");
    }
}

/// `railcurve eigen --json` lists each mode with re, im, frequency (= im/2π) and damping ratio
/// (= −re/|λ|), and the restrained wheelset below its critical speed has all oscillatory modes
/// damped.
#[test]
fn eigen_cli_json() {
    let (code, out, err) = cli(&[
        "eigen",
        "restrained-wheelset",
        "--speed-mps",
        "30",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let modes = j["modes"].as_array().unwrap();
    // One entry per real eigenvalue and per conjugate pair: 2n = 4 eigenvalues in all.
    let count: usize = modes
        .iter()
        .map(|x| if x["im"].as_f64() == Some(0.0) { 1 } else { 2 })
        .sum();
    assert_eq!(count, 4);
    let mut osc = 0;
    for mo in modes {
        let (re, im) = (mo["re"].as_f64().unwrap(), mo["im"].as_f64().unwrap());
        let f = mo["frequency_hz"].as_f64().unwrap();
        assert!((f - im / (2.0 * PI)).abs() <= 1e-12 * (1.0 + f));
        // No zero eigenvalue here (no spin DOF, both motions restrained).
        assert_ne!(mo["kind"].as_str(), Some("zero"), "{mo}");
        let z = mo["damping_ratio"].as_f64().unwrap();
        assert!((z + re / re.hypot(im)).abs() <= 1e-12);
        if f > 1e-3 {
            assert_eq!(mo["kind"].as_str(), Some("oscillatory"), "{mo}");
            osc += 1;
            assert!(re < 0.0, "{mo}");
        }
    }
    assert!(osc >= 1);
    assert!(j["max_oscillatory_real_part"].as_f64().unwrap() < 0.0);
}

/// A failed equilibrium is a status, not numbers: the conventional truck on a 500 m curve with
/// 100 mm superelevation, scanned to 200 m/s, unloads its inner wheels (the quasi-static load
/// transfer, about 1e5 N per rad of cant deficiency per wheel against a 55.6 kN static wheel
/// load, exceeds the load beyond roughly 55–58 m/s), so the steady solve fails there.
/// `critical-speed` exits with 1, reports `system_failed` (the equilibrium, with the steady
/// solver's status) at a speed above 40 m/s (where
/// the transfer is still well below the wheel load), no critical speed or frequency, and the
/// scanned speeds below the failure as stable.
#[test]
fn failed_equilibrium_is_a_status() {
    let (code, out, err) = cli(&[
        "critical-speed",
        "conventional",
        "--radius-m",
        "500",
        "--superelevation-mm",
        "100",
        "--v-max-mps",
        "200",
        "--json",
    ]);
    assert_eq!(code, 1, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["status"]["kind"].as_str(), Some("system_failed"), "{j}");
    assert_eq!(
        j["status"]["error"]["kind"].as_str(),
        Some("not_converged"),
        "{j}"
    );
    let at = j["status"]["speed_mps"].as_f64().unwrap();
    assert!(at > 40.0 && at < 200.0, "{at}");
    assert!(j["critical_speed_mps"].is_null() && j["frequency_hz"].is_null());
    let stable = j["stable_up_to_mps"].as_f64().unwrap();
    assert!(stable < at, "{stable} vs {at}");
}

/// Linearising about the steady curving state (re-solved at every speed, warm-started): the
/// restrained wheelset on the linear contact. Mirror symmetry makes the critical speed an even
/// function of the curvature, so a left-hand curve gives the right-hand value (to 1e-9) and the
/// departure from the tangent-track value is O(κ²): going from R = 1e4 m to 1e5 m divides it by
/// 100 (within 5 %; measured 2.65e-6 and 2.65e-8), and it is below 1e-7 at R = 1e5 m.
#[test]
fn curving_equilibrium_is_even_in_curvature() {
    let f = 1.0e7;
    let (m, lc) = restrained(f);
    let v0 = crit(&m, &lc, 300.0).critical_speed_mps.unwrap();
    let at = |curvature: f64| {
        let r = linear::critical_speed(
            &m,
            &lc,
            Equilibrium::Curve {
                curvature,
                cant: 0.0,
            },
            1.0,
            300.0,
            &LinearSettings::default(),
        )
        .unwrap();
        assert_eq!(r.status, CriticalSpeedStatus::Found, "{r:?}");
        assert!(r.equilibrium_solves >= r.scan.len());
        r.critical_speed_mps.unwrap()
    };
    let (right, left) = (at(1e-3), at(-1e-3));
    assert!((right / left - 1.0).abs() < 1e-9, "{right} vs {left}");
    let d4 = at(1e-4) / v0 - 1.0;
    let d5 = at(1e-5) / v0 - 1.0;
    assert!(d5.abs() < 1e-7, "{d5:e}");
    let ratio = d4 / d5;
    assert!(
        (ratio / 100.0 - 1.0).abs() < 0.05,
        "{d4:e} / {d5:e} = {ratio}"
    );
}

/// `railcurve tradeoff --vary2`: a 4 × 3 grid of generic-truck designs (interaxle bending ×
/// shear stiffness, soft primary suspension). Every grid design is one row of `regions.csv`;
/// its `stable` flag is exactly `V_cr ≥ 120 mph` (or no crossing found), its `curves_well` flag
/// `W 10° ≤ --work-limit-n`; the region plot and index are written. Bad input exits 2 naming
/// the flag: the same key twice, a non-positive work limit, an unknown second parameter.
#[test]
fn tradeoff_region_map_cli() {
    let out = std::env::temp_dir().join(format!("railcurve-regions-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let o = out.to_str().unwrap();
    let (code, stdout, stderr) = cli(&[
        "tradeoff",
        "generic",
        "--vary",
        "k_b2=1e4:1e7:4",
        "--log",
        "--vary2",
        "k_s2=1e5:1e8:3",
        "--log2",
        "--set",
        "k_px=1e4 lbf/ft",
        "--set",
        "k_py=1e4 lbf/ft",
        "--work-limit-n",
        "558",
        "--out",
        o,
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    assert!(stdout.contains("12 designs"), "{stdout}");
    let csv = std::fs::read_to_string(out.join("regions.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 12, "{csv}");
    let target = 120.0 * 0.44704;
    let (mut stable, mut unstable) = (0, 0);
    for r in &rows {
        assert_eq!(r.len(), header.len(), "{r:?}");
        let v: f64 = r[col("critical_speed_mps")].parse().unwrap_or(f64::NAN);
        let w: f64 = r[col("work_n")].parse().unwrap_or(f64::NAN);
        // No crossing in the range (stable throughout) counts as stable; a failed analysis
        // would be undetermined (an empty `stable` cell) and fail this check.
        let is_stable = if v.is_nan() {
            assert_eq!(r[col("stability")], "stable throughout", "{r:?}");
            true
        } else {
            v >= target
        };
        assert_eq!(r[col("stable")], is_stable.to_string(), "{r:?}");
        assert_eq!(r[col("curves_well")], (w <= 558.0).to_string(), "{r:?}");
        if is_stable {
            stable += 1;
        } else {
            unstable += 1;
        }
    }
    // Bending stiffness stabilises this truck: both classes occur on the grid.
    assert!(stable > 0 && unstable > 0, "{csv}");
    assert!(out.join("regions.svg").is_file() && out.join("index.html").is_file());
    let _ = std::fs::remove_dir_all(&out);

    for (args, flag) in [
        (vec!["--vary2", "k_b2=1:2:3"], "--vary2"),
        (
            vec!["--vary2", "k_s2=1:2:3", "--work-limit-n=-3"],
            "--work-limit-n",
        ),
        (vec!["--vary2", "k_zz=1:2:3"], "--vary2"),
    ] {
        let mut a = vec![
            "tradeoff",
            "generic",
            "--vary",
            "k_b2=1e4:1e7:3",
            "--out",
            o,
        ];
        a.extend(args);
        let (code, _, stderr) = cli(&a);
        assert_eq!(code, 2, "{stderr}");
        assert!(stderr.contains(flag), "{stderr}");
        assert!(!out.exists(), "nothing written on bad input");
    }
}

/// Root locus of the restrained wheelset (f = 1e7 N, k_y = 1 MN/m, k_ψ = 5 MN·m/rad) on 40
/// speeds from 0.2 V_c to 1.8 V_c, V_c the Routh–Hurwitz critical speed ([`Ws::routh_hurwitz`]):
/// the hunting track's real part changes sign between the two grid speeds that bracket V_c,
/// and linear interpolation of Re λ between them lands within 1 % of V_c; each grid point's
/// eigenvalue equals `eigen_at` at that speed (1e-9 relative), so the tracking only relabels.
/// Then the `root-locus` command writes the CSV and the three plots and exits 0.
#[test]
fn root_locus_brackets_the_routh_hurwitz_speed() {
    let f = 1.0e7;
    let (mut m, lc) = restrained(f);
    m.params.k_y = 1.0e6;
    m.params.k_yaw = 5.0e6;
    let vc = ws_of(&m, f).routh_hurwitz();
    let speeds: Vec<f64> = (0..40)
        .map(|k| vc * (0.2 + 1.6 * k as f64 / 39.0))
        .collect();
    let settings = LinearSettings::default();
    let locus =
        railcurve::locus::root_locus(&m, &lc, Equilibrium::Tangent, &speeds, &settings).unwrap();
    assert!(locus.speeds.iter().all(|s| s.status.is_found()));
    // The track that becomes unstable.
    let k = locus
        .speeds
        .last()
        .unwrap()
        .modes
        .iter()
        .find(|m| m.re > 0.0)
        .expect("unstable at 1.8 V_c")
        .track;
    let track = locus.track(k);
    let i = track
        .windows(2)
        .position(|w| w[0].1.re < 0.0 && w[1].1.re >= 0.0)
        .expect("a sign change");
    let ((va, a), (vb, b)) = (track[i], track[i + 1]);
    assert!(va < vc && vc <= vb, "bracket [{va}, {vb}] vs V_c = {vc}");
    let v_lin = va + (vb - va) * (-a.re) / (b.re - a.re);
    assert!((v_lin / vc - 1.0).abs() < 0.01, "{v_lin} vs {vc}");
    // Same numbers as the single-speed eigen analysis.
    let e = linear::eigen_at(&m, &lc, Equilibrium::Tangent, vb, &settings).unwrap();
    let z = e
        .modes
        .iter()
        .filter(|x| x.kind == ModeKind::Oscillatory)
        .min_by(|x, y| {
            ((x.re - b.re).abs() + (x.im - b.im).abs())
                .total_cmp(&((y.re - b.re).abs() + (y.im - b.im).abs()))
        })
        .unwrap();
    assert!(((z.re - b.re).abs() + (z.im - b.im).abs()) < 1e-9 * b.im.abs());
    assert_eq!(locus.first_unstable_speed(), Some(vb));

    let out = std::env::temp_dir().join(format!("railcurve-locus-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (code, stdout, stderr) = cli(&[
        "root-locus",
        "conventional",
        "--v-max-mps",
        "60",
        "--points",
        "7",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{stderr}");
    for f in [
        "locus.csv",
        "damping.svg",
        "frequency.svg",
        "locus.svg",
        "index.html",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(out.join("locus.csv")).unwrap();
    // One row per oscillatory mode at each of the 7 speeds (the truck has 8 oscillatory
    // modes at 30 m/s, `railcurve eigen`), all solved.
    let rows: Vec<&str> = csv
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    let speeds: std::collections::BTreeSet<&str> =
        rows.iter().map(|r| r.split(',').next().unwrap()).collect();
    assert_eq!(speeds.len(), 7, "{csv}");
    assert!(rows.iter().all(|r| r.ends_with(",ok")), "{csv}");
    assert!(rows.len() >= 7 * 6, "{csv}");
    let (code, _, stderr) = cli(&[
        "root-locus",
        "conventional",
        "--points",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--points"), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}

/// Experiment (not part of the suite): the adaptive scan's first step against the FSR II
/// truck's narrow band of `adaptive_scan_finds_a_narrow_band_of_the_fsr_truck`, over 40 scan
/// ranges (`v_min` 1…10 m/s × `v_max` 100…200 m/s, 11 points): which find the dense scan's
/// crossing (to 1e-6) with `first_step` 0.25 (the default) and 0.5. Measured 2026-12-17: 10
/// and 20 misses of 40 (`runtime/src/stability/critical.rs` docs).
/// `cargo test --release -p railcurve-cli --test stability experiment_first -- --ignored --nocapture`.
#[test]
#[ignore]
fn experiment_first_step_against_a_narrow_band() {
    let (m, lc) = fsr_narrow_band_truck();
    let run = |v_min: f64, v_max: f64, points: usize, adaptive: bool, first: f64| {
        let mut s = LinearSettings::default();
        s.critical.scan_points = points;
        s.critical.adaptive_scan = adaptive;
        s.critical.first_step = first;
        linear::critical_speed(m.as_ref(), &lc, Equilibrium::Tangent, v_min, v_max, &s).unwrap()
    };
    let vd = run(5.0, 40.0, 281, false, 0.25).critical_speed_mps.unwrap();
    for first in [0.25, 0.5] {
        let mut misses = 0;
        println!("first_step {first}:");
        for v_min in 1..=10 {
            let mut line = format!("  v_min {v_min:>2}:");
            for v_max in [100.0, 120.0, 150.0, 200.0] {
                let r = run(v_min as f64, v_max, 11, true, first);
                let hit = r
                    .critical_speed_mps
                    .is_some_and(|v| (v / vd - 1.0).abs() < 1e-6);
                misses += usize::from(!hit);
                line += &format!(" {v_max}:{}", if hit { "found" } else { "MISSED" });
            }
            println!("{line}");
        }
        println!("  {misses} of 40 missed");
    }
}
