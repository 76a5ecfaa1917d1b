//! Polach's creep-force method (Polach 2000, *Vehicle System Dynamics* 33 Suppl. 728–739;
//! extension with reduction factors: Polach 2005, *Wear* 258, 992–1000).
//!
//! ## Formulas (forces on the wheel)
//!
//! Translational part. With the Kalker (linear) forces `F'x = −f33 ξ`, `F'y = −f11 η`, their
//! resultant `F'_R`, and the gradient of the tangential stress
//! `ε = π F'_R / (4 μ N)` (Polach's `ε = (2/3) C π a² b s/(μN)` with `C = (3/8) G c_jj / a`,
//! `c_jj` the direction-weighted Kalker coefficient),
//!
//! ```text
//!   F  = (2 μN/π) [ k_A ε / (1 + (k_A ε)²) + atan(k_S ε) ]
//!   Fx = ρ F'x,  Fy,t = ρ F'y,   ρ = F / F'_R = ½ [ k_A / (1 + k_A² ε²) + atan(k_S ε)/ε ]
//! ```
//!
//! `k_A`, `k_S` (Polach 2005) reduce the initial slope in the areas of adhesion and slip; the
//! original method is `k_A = k_S = 1` (the default), for which the small-creep slope is exactly
//! Kalker's. `ρ` is a smooth function of `ε²`, so the law is differentiable at pure rolling.
//! **Choice:** the force is directed along the linear (Kalker) force rather than along the
//! creepage; the two coincide when `f11 = f33` (Kalker's C11 = C22 at ν = 0) and this keeps
//! the small-creep limit equal to Kalker's linear law in every direction.
//!
//! Spin part (Polach 2000). With `η_C = η + a φ` if `|η + a φ| > |η|`, else `η`, the creepage
//! `s_C = √(ξ² + η_C²)`, `h = 1 + 6.3 (1 − e^{−a/b})` and
//! `ε_M = (8/3) f12 s_C / (a μN h)` (Polach's `(8/3)(G b √(ab)/(μN)) c23 s_C / h`),
//!
//! ```text
//!   δ   = (ε_M² − 1)/(ε_M² + 1),   K_M = |ε_M| (δ³/3 − δ²/2 + 1/6) − (1/3) √((1 − δ²)³)
//!   Fy,s = −(9/16) a μN K_M h φ / s_C = (3/2) f12 φ [ δ³/3 − δ²/2 + 1/6 − (8/3) ε_M²/(1 + ε_M²)³ ]
//! ```
//!
//! (the second form, from `√((1 − δ²)³) = 8|ε_M|³/(1 + ε_M²)³`, depends on `ε_M²` only and tends
//! to `−f12 φ` as `ε_M → 0`: Kalker's coupling term). `Fy = Fy,t + Fy,s`.
//!
//! **Choice:** Polach gives no spin moment; we use `Mz = σ f12 η − ρ f22 φ`, the linear
//! `M'z = f12 η − f22 φ` with its spin term scaled by the translational reduction `ρ` and its
//! coupling term by the spin term's own saturation `σ = −Fy,s/(f12 φ)` (`→ 1` at small creep).
//! Then the coupling terms cancel in the contact work as they do in Kalker's linear law, and
//! `W = −(Fx ξ + Fy η + Mz φ) = ρ (f33 ξ² + f11 η² + f22 φ²) ≥ 0` for every creepage and axis
//! ratio. (Scaling the coupling term by `ρ` too, as railcurve did before, gave negative work
//! for slender ellipses with spin, e.g. −291 N at a/b = 100.) The velocity-dependent friction of
//! Polach (2005) is not included (μ is constant here).

use super::dual::Real;
use super::{CreepForces, Creepages, PatchInput};
use std::f64::consts::PI;

/// Parameters of Polach's method.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Polach {
    /// Reduction factor in the area of adhesion `k_A` (1 = Polach 2000).
    pub k_a: f64,
    /// Reduction factor in the area of slip `k_S ≤ k_A` (1 = Polach 2000).
    pub k_s: f64,
}

impl Default for Polach {
    /// `k_A = k_S = 1`: the original method, with Kalker's initial slope.
    fn default() -> Self {
        Self { k_a: 1.0, k_s: 1.0 }
    }
}

/// `atan(√q)/√q`, smooth in `q ≥ 0`.
fn atan_sqrt_ratio<T: Real>(q: T) -> T {
    if q.val() < 1e-8 {
        T::cst(1.0) - q / 3.0 + q.sq() / 5.0
    } else {
        let s = q.sqrt();
        s.atan() / s
    }
}

impl Polach {
    /// Creep forces on the wheel.
    pub fn forces<T: Real>(&self, c: &Creepages<T>, p: &PatchInput<T>) -> CreepForces<T> {
        let mu_n = p.normal_force * p.friction;
        if mu_n.val() <= 0.0 {
            return CreepForces::zero();
        }
        let k = &p.coefficients;
        let flx = -(k.f33 * c.xi);
        let fly = -(k.f11 * c.eta);
        let scale = T::cst(PI / 4.0) / mu_n;
        let eps2 = (flx.sq() + fly.sq()) * scale.sq();
        let (ka, ks) = (self.k_a, self.k_s);
        let rho =
            ((eps2 * (ka * ka) + 1.0).recip() * ka + atan_sqrt_ratio(eps2 * (ks * ks)) * ks) * 0.5;
        // Spin.
        let eta_spin = c.eta + p.a * c.phi;
        let eta_c = if eta_spin.val().abs() > c.eta.val().abs() {
            eta_spin
        } else {
            c.eta
        };
        let s_c2 = c.xi.sq() + eta_c.sq();
        let h = (T::cst(1.0) - (-(p.a / p.b)).exp()) * 6.3 + 1.0;
        let em = k.f12 * (8.0 / 3.0) / (p.a * mu_n * h);
        let q = em.sq() * s_c2;
        let delta = (q - 1.0) / (q + 1.0);
        let bracket = delta.sq() * delta / 3.0 - delta.sq() / 2.0 + 1.0 / 6.0
            - q * (8.0 / 3.0) / (q + 1.0).sq() / (q + 1.0);
        // σ = −Fy,s/(f12 φ): the spin term's saturation, which also scales the moment's
        // coupling term so that the work's coupling terms cancel (module docs).
        let sigma = -(bracket * 1.5);
        let fy_spin = -(k.f12 * c.phi * sigma);
        CreepForces {
            fx: rho * flx,
            fy: rho * fly + fy_spin,
            mz: sigma * k.f12 * c.eta - rho * k.f22 * c.phi,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::creep::test_support::tread_patch;

    /// Polach's resultant for pure longitudinal creep equals the closed form
    /// `(2μN/π)(ε/(1+ε²) + atan ε)` with `ε = π f33 |ξ|/(4μN)` (1e-12 relative), and with
    /// reduction factors `k_A = 0.5, k_S = 0.2` the small-creep slope is `(k_A + k_S)/2 · f33`.
    #[test]
    fn closed_form_and_reduction_factors() {
        let p = tread_patch(0.3);
        let mu_n = 0.3 * p.normal_force;
        let law = Polach::default();
        for xi in [1e-4, 1e-3, 1e-2] {
            let f = law.forces(
                &Creepages {
                    xi,
                    eta: 0.0,
                    phi: 0.0,
                },
                &p,
            );
            let e = PI * p.coefficients.f33 * xi / (4.0 * mu_n);
            let want = 2.0 * mu_n / PI * (e / (1.0 + e * e) + e.atan());
            assert!((f.fx + want).abs() < 1e-12 * want);
        }
        let red = Polach { k_a: 0.5, k_s: 0.2 };
        let xi = 1e-9;
        let f = red.forces(
            &Creepages {
                xi,
                eta: 0.0,
                phi: 0.0,
            },
            &p,
        );
        assert!((f.fx / xi + 0.35 * p.coefficients.f33).abs() < 1e-6 * p.coefficients.f33);
    }

    /// At large spin alone the spin force decays (Polach's K_M → 0 as ε_M → ∞): the lateral
    /// force at φ = 50 1/m is below 2 % of μN, while at φ = 1e-4 1/m it is Kalker's −f12 φ
    /// (1e-6 relative).
    #[test]
    fn spin_force_limits() {
        let p = tread_patch(0.3);
        let law = Polach::default();
        let f = law.forces(
            &Creepages {
                xi: 0.0,
                eta: 0.0,
                phi: 1e-4,
            },
            &p,
        );
        assert!((f.fy + p.coefficients.f12 * 1e-4).abs() < 1e-6 * p.coefficients.f12 * 1e-4);
        let f = law.forces(
            &Creepages {
                xi: 0.0,
                eta: 0.0,
                phi: 50.0,
            },
            &p,
        );
        assert!(f.fy.abs() < 0.02 * 0.3 * p.normal_force, "{}", f.fy);
    }

    /// The contact work is never negative: over axis ratios a/b from 0.01 to 1000 and
    /// combinations of longitudinal, lateral and spin creepage of either sign, from small to
    /// saturated, `W = −(Fx ξ + Fy η + Mz φ) ≥ 0`, and equals `ρ (f33 ξ² + f11 η² + f22 φ²)`
    /// to 1e-9 relative (the coupling terms cancel; module docs). The issue's case (a/b = 100,
    /// ξ = η = 1e-3, φ = 0.5 1/m) gave −291 N before.
    #[test]
    fn contact_work_is_never_negative() {
        use crate::contact::kalker::creep_coefficients;
        let (g, nu) = (8.2e10, 0.28);
        let law = Polach::default();
        for ab in [0.01, 0.1, 0.5, 1.0, 3.0, 10.0, 100.0, 1000.0] {
            let b = 1e-3 * (6.0f64 / ab).sqrt().min(50.0);
            let a = ab * b;
            let p = PatchInput {
                normal_force: 60e3,
                a,
                b,
                coefficients: creep_coefficients(a, b, g, nu).expect("valid"),
                friction: 0.4,
                poisson_ratio: nu,
            };
            for (xi, eta, phi) in [
                (1e-3, 1e-3, 0.5),
                (-1e-3, 1e-3, -0.5),
                (0.0, 5e-3, 2.0),
                (1e-4, -1e-4, 0.05),
                (0.0, 0.0, 5.0),
                (3e-2, 0.0, -1.0),
            ] {
                let c = Creepages { xi, eta, phi };
                let f = law.forces(&c, &p);
                let w = -(f.fx * xi + f.fy * eta + f.mz * phi);
                assert!(w >= 0.0, "a/b {ab}, ({xi}, {eta}, {phi}): W = {w}");
                let k = &p.coefficients;
                let flx = k.f33 * xi;
                let fly = k.f11 * eta;
                let eps = std::f64::consts::PI / 4.0 * flx.hypot(fly) / (0.4 * 60e3);
                let rho = 0.5
                    * (1.0 / (1.0 + eps * eps) + if eps > 0.0 { eps.atan() / eps } else { 1.0 });
                let expect = rho * (k.f33 * xi * xi + k.f11 * eta * eta + k.f22 * phi * phi);
                assert!(
                    (w - expect).abs() <= 1e-9 * expect.max(1e-12),
                    "a/b {ab}: {w} vs {expect}"
                );
            }
        }
    }
}
