//! The exact theory as a creep law (`--law exact`): Kalker's three-dimensional steady rolling
//! contact of elastic half-spaces solved on a grid for each evaluation
//! ([`crate::contact::exact::rolling`]), for a Hertzian patch.
//!
//! ## What it takes from the patch
//!
//! * the semi-axes `a`, `b` and the normal force `N`: the pressure is Hertz's,
//!   `p0 √(1 − x²/a² − y²/b²)` at the element centres of an `nx × ny` grid over `[−a, a] ×
//!   [−b, b]`, scaled so that it carries `N` exactly (full sliding then gives `|F| = μN`);
//! * Poisson's ratio from [`PatchInput::poisson_ratio`];
//! * the shear modulus as the one that reproduces the patch's `f33` with Kalker's table,
//!   `G = f33 / (a b C11(a/b, ν))`, so that a "fraction of Kalker" applied to the coefficients
//!   acts on the exact law as a reduced shear modulus, as it does on the other laws.
//!
//! ## Accuracy and cost
//!
//! First order in the element size: on the default 16 × 16 grid the small-creepage stiffness is
//! about 1–3 % above Kalker's coefficients (the exact module's tests and grid study); use a finer
//! `--grid` for a reference value. One evaluation is a dense solve of `2m` unknowns (`m` ≈ 0.8
//! `nx ny` loaded elements), milliseconds on 16 × 16.
//!
//! ## Derivatives
//!
//! Not by dual numbers: the forces are differentiated by one-sided finite differences of the
//! converged discrete solution in `ξ, η, φ, N, a, b` (each a warm-started re-solve), done only
//! when the caller asks for derivatives ([`Real::has_derivatives`]). They are accurate to about
//! 1e-5 relative, and one-sided where an element changes between adhesion and slip.

use super::dual::Real;
use super::{CreepError, CreepForces, Creepages, PatchInput};
use crate::contact::exact::rolling::{
    hertz_pressure, solve_steady_with, RollingSettings, RollingSolution, TangentialInfluence,
};
use crate::contact::exact::{ExactError, Grid};
use crate::contact::hertz::Material;
use crate::contact::kalker::kalker_coefficients;

/// Grid of the exact law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Exact {
    /// Elements in the rolling direction.
    pub nx: usize,
    /// Elements across.
    pub ny: usize,
}

impl Default for Exact {
    /// 16 × 16.
    fn default() -> Self {
        Self { nx: 16, ny: 16 }
    }
}

/// Largest grid of the exact law (its dense solve grows like `(nx ny)³`).
pub const MAX_ELEMENTS: usize = 2_500;

fn exact_error(e: ExactError) -> CreepError {
    match e {
        ExactError::Argument {
            what,
            value,
            reason,
        } => CreepError::Argument {
            what,
            value,
            reason,
        },
        other => CreepError::Failed {
            law: "exact",
            message: other.to_string(),
        },
    }
}

impl Exact {
    /// Check the grid.
    pub fn validate(&self) -> Result<(), CreepError> {
        if self.nx < 2 || self.ny < 2 || self.nx * self.ny > MAX_ELEMENTS {
            return Err(CreepError::Argument {
                what: "exact grid",
                value: (self.nx * self.ny) as f64,
                reason: "needs at least 2 × 2 and at most 2,500 elements (e.g. --grid 16,16)",
            });
        }
        Ok(())
    }

    /// Solve one patch in SI values (`shear` in Pa), optionally warm-started.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        c: &Creepages,
        n: f64,
        a: f64,
        b: f64,
        mu: f64,
        shear: f64,
        poisson: f64,
        start: Option<&RollingSolution>,
    ) -> Result<RollingSolution, CreepError> {
        let material =
            Material::new(2.0 * shear * (1.0 + poisson), poisson.min(0.4999)).map_err(|_| {
                CreepError::Argument {
                    what: "poisson_ratio",
                    value: poisson,
                    reason: "Poisson's ratio must lie in [0, 0.5)",
                }
            })?;
        let grid = Grid::around(a, b, self.nx, self.ny, 1.0).map_err(exact_error)?;
        let pressure = hertz_pressure(&grid, a, b, n);
        let influence = TangentialInfluence::new(&grid, &material);
        solve_steady_with(
            &influence,
            &grid,
            &pressure,
            c,
            mu,
            &RollingSettings::default(),
            start,
            &material,
        )
        .map_err(exact_error)
    }

    /// Creep forces on the wheel (module docs).
    pub fn forces<T: Real>(
        &self,
        c: &Creepages<T>,
        p: &PatchInput<T>,
    ) -> Result<CreepForces<T>, CreepError> {
        self.validate()?;
        let (n, a, b, mu) = (p.normal_force.val(), p.a.val(), p.b.val(), p.friction);
        if n * mu <= 0.0 {
            return Ok(CreepForces::zero());
        }
        let nu = p.poisson_ratio;
        let k = kalker_coefficients(a / b, nu).map_err(|e| CreepError::Failed {
            law: "exact",
            message: e.to_string(),
        })?;
        let shear = p.coefficients.f33.val() / (a * b * k.c11.val());
        if !(shear.is_finite() && shear > 0.0) {
            return Err(CreepError::Argument {
                what: "f33",
                value: p.coefficients.f33.val(),
                reason: "the exact law needs a positive longitudinal creep coefficient",
            });
        }
        let cv = Creepages {
            xi: c.xi.val(),
            eta: c.eta.val(),
            phi: c.phi.val(),
        };
        let base = self.solve(&cv, n, a, b, mu, shear, nu, None)?;
        let value = |s: &RollingSolution| [s.fx, s.fy, s.mz];
        let f0 = value(&base);
        let mut out = [T::cst(f0[0]), T::cst(f0[1]), T::cst(f0[2])];
        if T::has_derivatives() {
            // Steps: a small fraction of the saturation creepage μN/f33 (and of its spin
            // counterpart), of N, of the semi-axes.
            let c_sat = mu * n / p.coefficients.f33.val();
            let h_creep = 1e-5 * c_sat;
            let h_spin = h_creep / (a * b).sqrt();
            let inputs: [(T, f64); 6] = [
                (c.xi, h_creep),
                (c.eta, h_creep),
                (c.phi, h_spin),
                (p.normal_force, 1e-6 * n),
                (p.a, 1e-6 * a),
                (p.b, 1e-6 * b),
            ];
            for (idx, (x, h)) in inputs.iter().enumerate() {
                let (mut cc, mut nn, mut aa, mut bb) = (cv, n, a, b);
                match idx {
                    0 => cc.xi += h,
                    1 => cc.eta += h,
                    2 => cc.phi += h,
                    3 => nn += h,
                    4 => aa += h,
                    _ => bb += h,
                }
                let s = self.solve(&cc, nn, aa, bb, mu, shear, nu, Some(&base))?;
                let f1 = value(&s);
                for j in 0..3 {
                    out[j] = out[j] + (*x - x.val()) * ((f1[j] - f0[j]) / h);
                }
            }
        }
        Ok(CreepForces {
            fx: out[0],
            fy: out[1],
            mz: out[2],
        })
    }
}
