//! Rodas3: a linearly implicit (Rosenbrock) method of order 3 with step control, for stiff
//! contact dynamics, using the exact Jacobian.
//!
//! # Method
//!
//! An `s`-stage Rosenbrock method for `ẋ = F(t, x)` (Hairer & Wanner, *Solving ODEs II*, 2nd ed.,
//! §IV.7, eq. 7.4') is
//!
//! ```text
//!   kᵢ = h F(t + αᵢh, x + Σⱼ<ᵢ αᵢⱼ kⱼ) + h J Σⱼ≤ᵢ γᵢⱼ kⱼ + γᵢ h² ∂F/∂t,   x₁ = x + Σ bᵢ kᵢ,
//! ```
//!
//! with `J = ∂F/∂x(t, x)`, `γᵢᵢ = γ`, `αᵢ = Σⱼ αᵢⱼ`, `γᵢ = Σⱼ≤ᵢ γᵢⱼ`. It is implemented in the
//! transformed variables `uᵢ = Σⱼ≤ᵢ γᵢⱼ kⱼ` (ibid., eq. 7.25), which need no products with `J`:
//!
//! ```text
//!   (I/(hγ) − J) uᵢ = F(t + αᵢh, x + Σⱼ<ᵢ aᵢⱼ uⱼ) + Σⱼ<ᵢ (cᵢⱼ/h) uⱼ + γᵢ h ∂F/∂t,
//!   x₁ = x + Σ mᵢ uᵢ,   (aᵢⱼ) = (αᵢⱼ) Γ⁻¹,  (cᵢⱼ) = diag(γ⁻¹) − Γ⁻¹,  mᵀ = bᵀ Γ⁻¹.
//! ```
//!
//! The transformed coefficients are computed from the published ones at run time, so the
//! constants below are exactly those of the paper.
//!
//! # Coefficients
//!
//! Rodas3 of Sandu, Verwer, Blom, Spee, Carmichael & Potra (1997), *Benchmarking stiff ODE
//! solvers for atmospheric chemistry problems II: Rosenbrock solvers*, Atmos. Environ. 31,
//! 3459–3472: four stages, `γ = 1/2`, order 3 with an embedded order-2 solution; both are
//! stiffly accurate (`bᵢ = β₄ᵢ`, `b̂ᵢ = β₃ᵢ` with `β = α + Γ`), hence L-stable. The order
//! conditions are verified in this file's tests.
//!
//! `∂F/∂t` is approximated by a forward difference with step `√ε · max(1, |t|)`
//! ([`OdeSystem::time_derivative`]): one extra evaluation per step, none where the system
//! knows it is locally autonomous (a [`super::ModelOde`] whose inputs do not change over the
//! difference step, as on tangent track and in the constant curve).
//!
//! # Step control
//!
//! Error estimate `x₁ − x̂₁ = Σ (mᵢ − m̂ᵢ) uᵢ`, weighted RMS norm, new step
//! `h · clamp(0.9 err^{−1/3}, 0.2, 5)` (or Gustafsson's predictive controller,
//! [`super::StepController`]). A singular iteration matrix, a non-finite stage or a stage at
//! which the system cannot be evaluated (a trial point beyond a contact table, an input beyond
//! the route) halves the step; the integration stops with the failure only when the step falls
//! below `min_step`. The Jacobian is evaluated once per accepted state and reused when a step
//! from that state is rejected and retried with a smaller `h`.

use super::common::{
    all_finite, check_adaptive, check_common, error_norm, eval_status, hermite, initial_step, Next,
    Recorder, StepControl,
};
use super::linalg::StageSolver;
use super::{
    AdaptiveSettings, IntegrateError, IntegrationStatistics, IntegrationStatus, LinearSolve,
    OdeSystem, Output, Solution,
};

/// Number of stages.
const S: usize = 4;
/// Diagonal coefficient `γ` (Sandu et al. 1997, Rodas3).
const GAMMA: f64 = 0.5;
/// `αᵢⱼ` (Sandu et al. 1997, Rodas3), strictly lower triangular.
const ALPHA: [[f64; S]; S] = [
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0],
    [0.75, -0.25, 0.5, 0.0],
];
/// `γᵢⱼ` below the diagonal (Sandu et al. 1997, Rodas3); the diagonal is [`GAMMA`].
const GAMMA_OFF: [[f64; S]; S] = [
    [0.0, 0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0],
    [-0.25, -0.25, 0.0, 0.0],
    [1.0 / 12.0, 1.0 / 12.0, -2.0 / 3.0, 0.0],
];
/// 3rd-order weights.
const B: [f64; S] = [5.0 / 6.0, -1.0 / 6.0, -1.0 / 6.0, 0.5];
/// Embedded 2nd-order weights.
const BHAT: [f64; S] = [0.75, -0.25, 0.5, 0.0];

/// Transformed coefficients (Hairer & Wanner II, eq. 7.25).
struct Tableau {
    a: [[f64; S]; S],
    c: [[f64; S]; S],
    m: [f64; S],
    e: [f64; S],
    alpha: [f64; S],
    gamma_sum: [f64; S],
}

// Index loops mirror the matrix formulas of Hairer & Wanner eq. (7.25) one to one.
#[allow(clippy::needless_range_loop)]
fn tableau() -> Tableau {
    // Γ (lower triangular) and its inverse by forward substitution.
    let mut g = [[0.0; S]; S];
    for i in 0..S {
        g[i] = GAMMA_OFF[i];
        g[i][i] = GAMMA;
    }
    let mut gi = [[0.0; S]; S];
    for col in 0..S {
        for i in 0..S {
            let mut v = if i == col { 1.0 } else { 0.0 };
            for (j, gij) in g[i].iter().enumerate().take(i) {
                v -= gij * gi[j][col];
            }
            gi[i][col] = v / g[i][i];
        }
    }
    let mut t = Tableau {
        a: [[0.0; S]; S],
        c: [[0.0; S]; S],
        m: [0.0; S],
        e: [0.0; S],
        alpha: [0.0; S],
        gamma_sum: [0.0; S],
    };
    for i in 0..S {
        for j in 0..S {
            t.a[i][j] = (0..S).map(|k| ALPHA[i][k] * gi[k][j]).sum();
            t.c[i][j] = if i == j {
                1.0 / GAMMA - gi[i][j]
            } else {
                -gi[i][j]
            };
        }
        t.m[i] = (0..S).map(|k| B[k] * gi[k][i]).sum();
        let mhat: f64 = (0..S).map(|k| BHAT[k] * gi[k][i]).sum();
        t.e[i] = t.m[i] - mhat;
        t.alpha[i] = ALPHA[i].iter().sum();
        t.gamma_sum[i] = GAMMA_OFF[i].iter().sum::<f64>() + GAMMA;
    }
    t
}

/// An accepted step whose output waits for `F` at its end point (which the next Jacobian
/// evaluation supplies, so that interpolated output costs no extra evaluation).
struct PendingOutput {
    active: bool,
    t0: f64,
    h: f64,
    x0: Vec<f64>,
    f0: Vec<f64>,
}

impl PendingOutput {
    fn new(n: usize) -> Self {
        Self {
            active: false,
            t0: 0.0,
            h: 0.0,
            x0: vec![0.0; n],
            f0: vec![0.0; n],
        }
    }

    /// Hold the step `[t0, t0 + h]` from `(x0, f0)`.
    fn hold(&mut self, t0: f64, h: f64, x0: &[f64], f0: &[f64]) {
        self.active = true;
        self.t0 = t0;
        self.h = h;
        self.x0.copy_from_slice(x0);
        self.f0.copy_from_slice(f0);
    }

    /// Record the held step, ending at `(t1, x1)` with slope `f1`.
    fn flush(&mut self, rec: &mut Recorder<'_>, t1: f64, x1: &[f64], f1: &[f64]) {
        self.active = false;
        let (t0, h, x0, f0) = (self.t0, self.h, &self.x0, &self.f0);
        rec.step(t1, x1, |tt, out| hermite(tt, t0, h, [x0, f0, x1, f1], out));
    }
}

/// Integrate `system` from `(t0, x0)` to `t_end` with adaptive Rodas3.
pub fn rosenbrock<S: OdeSystem + ?Sized>(
    system: &mut S,
    t0: f64,
    t_end: f64,
    x0: &[f64],
    settings: &AdaptiveSettings,
    output: &Output,
) -> Result<Solution, IntegrateError> {
    let n = system.dim();
    check_common(n, t0, t_end, x0, output)?;
    let atol = check_adaptive(settings, n)?;
    let rtol = settings.rtol;
    let tab = tableau();

    let mut stats = IntegrationStatistics::default();
    let mut rec = Recorder::new(output, t0, x0);
    let mut t = t0;
    let mut x = x0.to_vec();
    let mut f0 = vec![0.0; n];
    let mut solver =
        StageSolver::for_system(system, settings.linear_solve == LinearSolve::Structured);
    let mut ft = vec![0.0; n];
    let mut fs = vec![0.0; n];
    let mut xs = vec![0.0; n];
    let mut x1 = vec![0.0; n];
    let mut pending = PendingOutput::new(n);
    let mut err = vec![0.0; n];
    let mut u: Vec<Vec<f64>> = vec![vec![0.0; n]; S];

    stats.rhs_evals += 1;
    if let Err(e) = system.rhs(t, &x, &mut f0) {
        return Ok(rec.finish(eval_status(t, e), t, x, stats, system));
    }
    let h = match settings.initial_step {
        Some(h) => h,
        None => match initial_step(system, t, &x, &f0, 3, &atol, rtol, &mut stats) {
            Ok(h) => h,
            Err(e) => return Ok(rec.finish(eval_status(t, e), t, x, stats, system)),
        },
    };
    // The embedded 2nd-order estimate controls the step: exponent 1/3.
    let mut ctl = StepControl::new(h, 3.0, settings);
    let mut jac_fresh = false;

    'steps: loop {
        let (h, t1) = match ctl.next(t, t_end) {
            Next::Step { h, t1 } => (h, t1),
            Next::Stop(status) => {
                if pending.active {
                    stats.rhs_evals += 1;
                    if system.rhs(t, &x, &mut f0).is_ok() {
                        pending.flush(&mut rec, t, &x, &f0);
                    }
                }
                return Ok(rec.finish(status, t, x, stats, system));
            }
        };

        // Jacobian and time derivative at (t, x), once per accepted state.
        if !jac_fresh {
            stats.jacobian_evals += 1;
            let jac_finite = match solver.evaluate(system, t, &x, &mut f0) {
                Ok(finite) => finite,
                Err(e) => return Ok(rec.finish(eval_status(t, e), t, x, stats, system)),
            };
            // The evaluation gave F at the end of the last step: its pending output.
            if pending.active && all_finite(&f0) {
                pending.flush(&mut rec, t, &x, &f0);
            }
            let dt = f64::EPSILON.sqrt() * t.abs().max(1.0);
            match system.time_derivative(t, &x, &f0, dt, &mut ft) {
                Ok(evals) => stats.rhs_evals += evals,
                Err(e) => return Ok(rec.finish(eval_status(t, e), t, x, stats, system)),
            }
            if !all_finite(&f0) || !jac_finite || !all_finite(&ft) {
                return Ok(rec.finish(IntegrationStatus::NonFinite { t }, t, x, stats, system));
            }
            jac_fresh = true;
        }

        // Iteration matrix W = I/(hγ) − J.
        stats.lu_factorisations += 1;
        let mut ok = solver.factor(1.0 / (h * GAMMA));
        for i in 0..S {
            if !ok {
                break;
            }
            let reuse = tab.alpha[i] == 0.0 && tab.a[i].iter().take(i).all(|&a| a == 0.0);
            if reuse {
                fs.copy_from_slice(&f0);
            } else {
                for (l, xl) in xs.iter_mut().enumerate() {
                    let mut acc = x[l];
                    for (j, uj) in u.iter().enumerate().take(i) {
                        acc += tab.a[i][j] * uj[l];
                    }
                    *xl = acc;
                }
                stats.rhs_evals += 1;
                if let Err(e) = system.rhs(t + tab.alpha[i] * h, &xs, &mut fs) {
                    // A stage is a trial point, not the solution: a step too long for the
                    // model (a wheelset thrown beyond its contact table) is retried shorter;
                    // only when even the minimum step fails is the failure the outcome.
                    stats.rejected_steps += 1;
                    if ctl.reject_non_finite(0.5) {
                        continue 'steps;
                    }
                    return Ok(rec.finish(eval_status(t, e), t, x, stats, system));
                }
            }
            let (done, rest) = u.split_at_mut(i);
            let ui = &mut rest[0];
            for l in 0..n {
                let mut acc = fs[l] + tab.gamma_sum[i] * h * ft[l];
                for (j, uj) in done.iter().enumerate() {
                    acc += tab.c[i][j] / h * uj[l];
                }
                ui[l] = acc;
            }
            solver.solve(ui);
            ok = all_finite(ui);
        }
        if ok {
            for l in 0..n {
                let (mut y, mut e) = (x[l], 0.0);
                for (i, ui) in u.iter().enumerate() {
                    y += tab.m[i] * ui[l];
                    e += tab.e[i] * ui[l];
                }
                x1[l] = y;
                err[l] = e;
            }
            ok = all_finite(&x1);
        }
        if !ok {
            stats.rejected_steps += 1;
            if !ctl.reject_non_finite(0.5) {
                return Ok(rec.finish(IntegrationStatus::NonFinite { t }, t, x, stats, system));
            }
            continue;
        }
        let en = error_norm(&err, &x, &x1, &atol, rtol);
        if en <= 1.0 {
            stats.steps += 1;
            if rec.wants(t1) {
                // The Hermite end slope F(t₁, x₁) comes with the next Jacobian evaluation.
                pending.hold(t, h, &x, &f0);
            } else {
                rec.step(t1, &x1, |_, _| {});
            }
            t = t1;
            std::mem::swap(&mut x, &mut x1);
            jac_fresh = false;
            ctl.accept(en);
        } else {
            stats.rejected_steps += 1;
            ctl.reject(en);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock order conditions up to order 3 (Hairer & Wanner II, Table IV.7.1), with
    /// `βᵢⱼ = αᵢⱼ + γᵢⱼ`, `βᵢ' = Σⱼ<ᵢ βᵢⱼ`:
    /// `Σbᵢ = 1`, `Σbᵢβᵢ' = ½ − γ`, `Σbᵢαᵢ² = ⅓`, `Σbᵢβᵢₖβₖ' = ⅙ − γ + γ²`;
    /// the embedded weights satisfy the first two (order 2) and not the third. Exact rational
    /// coefficients, so the tolerance is rounding (1e-14).
    #[test]
    fn rodas3_order_conditions() {
        let beta = |i: usize, j: usize| ALPHA[i][j] + GAMMA_OFF[i][j];
        let bp: Vec<f64> = (0..S).map(|i| (0..i).map(|j| beta(i, j)).sum()).collect();
        let al: Vec<f64> = (0..S).map(|i| ALPHA[i].iter().sum()).collect();
        let g = GAMMA;
        let cond = |b: &[f64; S]| {
            let c1: f64 = b.iter().sum();
            let c2: f64 = (0..S).map(|i| b[i] * bp[i]).sum();
            let c3: f64 = (0..S).map(|i| b[i] * al[i] * al[i]).sum();
            let c4: f64 = (0..S)
                .map(|i| b[i] * (0..i).map(|k| beta(i, k) * bp[k]).sum::<f64>())
                .sum();
            (c1, c2, c3, c4)
        };
        let (c1, c2, c3, c4) = cond(&B);
        assert!((c1 - 1.0).abs() < 1e-14);
        assert!((c2 - (0.5 - g)).abs() < 1e-14);
        assert!((c3 - 1.0 / 3.0).abs() < 1e-14);
        assert!((c4 - (1.0 / 6.0 - g + g * g)).abs() < 1e-14);
        let (e1, e2, e3, _) = cond(&BHAT);
        assert!((e1 - 1.0).abs() < 1e-14 && (e2 - (0.5 - g)).abs() < 1e-14);
        assert!((e3 - 1.0 / 3.0).abs() > 0.1);
        // Stiff accuracy: b is the last row of β (with γ on the diagonal).
        for (j, bj) in B.iter().enumerate() {
            let bij = if j == 3 { g } else { beta(3, j) };
            assert!((bij - bj).abs() < 1e-14);
        }
    }

    /// The transformed weights reproduce the untransformed method: for the scalar test
    /// equation `ẋ = λx` one step gives the stability function `R(z)`; Rodas3 is L-stable,
    /// so `R(z) → 0` as `z → −∞` and `R(z) = eᶻ + O(z⁴)` for small `z` (checked at
    /// `z = −10⁸` to 1e-7 and at `z = 10⁻²` to `2·10⁻⁸ ≈ z⁴`).
    #[test]
    fn stability_function_is_l_stable_and_third_order() {
        let tab = tableau();
        let r = |z: f64| {
            // h = 1, J = λ = z, F(x) = z x, x₀ = 1.
            let mut u = [0.0; S];
            for i in 0..S {
                let xs = 1.0 + (0..i).map(|j| tab.a[i][j] * u[j]).sum::<f64>();
                let rhs = z * xs + (0..i).map(|j| tab.c[i][j] * u[j]).sum::<f64>();
                u[i] = rhs / (1.0 / GAMMA - z);
            }
            1.0 + (0..S).map(|i| tab.m[i] * u[i]).sum::<f64>()
        };
        assert!(r(-1e8).abs() < 1e-7);
        let z: f64 = 1e-2;
        assert!((r(z) - z.exp()).abs() < 2e-8);
    }
}
