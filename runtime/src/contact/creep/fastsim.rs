//! Kalker's FASTSIM: the simplified theory of rolling contact (Kalker 1982, *VSD* 11, 1–13;
//! Kalker 1990, ch. 3).
//!
//! ## Model
//!
//! The surface displacement difference is proportional to the local traction, `u = L p`, with
//! one flexibility per creepage. In steady rolling a particle enters the ellipse
//! `x²/a² + y²/b² ≤ 1` at its leading edge `x = a(y)` traction-free and travels backward; while
//! it adheres, `∂p/∂x` balances the rigid slip:
//!
//! ```text
//!   ∂px/∂x = ξ/L1 − φ y/L3,     ∂py/∂x = η/L2 + φ x/L3      (traction on the wheel, p = u/L)
//! ```
//!
//! and wherever `|p|` would exceed the traction bound `μ p_n(x, y)`, it slides and `p` is
//! projected back onto the bound. Forces `Fx = ∬px`, `Fy = ∬py`, spin moment
//! `Mz = ∬(x py − y px)`.
//!
//! ## The traction bound
//!
//! * [`TractionBound::Parabolic`] (`fastsim`, the default): `p_n = 2N/(πab) (1 − x²/a² − y²/b²)`.
//!   This is the bound of Kalker's FASTSIM (Kalker 1982, *A fast algorithm for the simplified
//!   theory of rolling contact*, VSD 11, 1–13; Kalker 1990, §3.3): the simplified theory with one
//!   flexibility is too stiff in the transition from adhesion to slip, and the parabolic
//!   pressure, which saturates the leading part of the patch sooner, compensates it. It is what
//!   Kalker's own codes, CONTACT (Vollebregt's "original FASTSIM") and the seed-era vehicle
//!   codes call FASTSIM, and what a user comparing against "FASTSIM" expects.
//! * [`TractionBound::Elliptic`] (`fastsim-elliptic`): the Hertzian pressure
//!   `p_n = 3N/(2πab) √(1 − x²/a² − y²/b²)` as the bound. It saturates more slowly in
//!   longitudinal creep (several per cent, up to about 10 %, above the exact theory in the
//!   transition); kept for comparison.
//!
//! ## Discretisation
//!
//! `ny` strips of equal width across `y` (midpoints), each cut into `nx` equal elements; `p` is
//! marched node by node from the leading edge (the rigid slip integrated by the midpoint rule,
//! exact for its linear `x`-dependence) and the tractions are integrated by the trapezoidal
//! rule. The discrete pressure is normalised so that it integrates to `N` on the same rule, so
//! that full sliding gives exactly `|F| = μN`. The flexibilities are Kalker's,
//! `L1 = 8a/(3 C11 G)`, `L2 = 8a/(3 C22 G)`, `L3 = π a √(a/b)/(4 C23 G)`, written in terms of the
//! creep coefficients (`L1 = 8a²b/(3 f33)`, `L2 = 8a²b/(3 f11)`, `L3 = π a³ b/(4 f12)`) with the
//! continuous integrals `∬(a(y) − x) = 8a²b/3` and `½∬(a(y)² − x²) = π a³ b/8` replaced by their
//! discrete counterparts, so that the *discrete* small-creep stiffnesses equal `f33`, `f11` and
//! `f12` exactly (the flexibilities converge to Kalker's as the grid is refined).
//!
//! ## Derivatives
//!
//! The algorithm is written generically over [`Real`]; with forward-mode dual numbers it returns
//! the exact derivative of the discrete algorithm (piecewise smooth: the slide/stick switch of an
//! element makes it one-sided where an element is exactly on its bound).

use super::dual::Real;
use super::{CreepError, CreepForces, Creepages, PatchInput};

/// The pressure distribution whose `μ` multiple bounds the tractions (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TractionBound {
    /// Parabolic, `2N/(πab) (1 − x²/a² − y²/b²)`: Kalker's FASTSIM.
    #[default]
    Parabolic,
    /// Hertzian (ellipsoidal), `3N/(2πab) √(1 − x²/a² − y²/b²)`.
    Elliptic,
}

impl TractionBound {
    /// The bound's shape at `r² = x²/a² + y²/b²` (zero outside the ellipse).
    fn shape(self, r2: f64) -> f64 {
        let s = (1.0 - r2).max(0.0);
        match self {
            TractionBound::Parabolic => s,
            TractionBound::Elliptic => s.sqrt(),
        }
    }
}

/// Grid and traction bound of the FASTSIM discretisation.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fastsim {
    /// Elements per strip in the rolling direction (at least 2).
    pub nx: usize,
    /// Number of strips across the patch.
    pub ny: usize,
    /// The traction bound.
    #[serde(default)]
    pub bound: TractionBound,
}

impl Default for Fastsim {
    /// 20 × 20, parabolic bound (Kalker's FASTSIM).
    fn default() -> Self {
        Self {
            nx: 20,
            ny: 20,
            bound: TractionBound::Parabolic,
        }
    }
}

impl Fastsim {
    /// The default grid with the Hertzian (elliptic) bound.
    pub fn elliptic() -> Self {
        Self {
            bound: TractionBound::Elliptic,
            ..Self::default()
        }
    }
}

/// Largest grid dimension accepted (keeps one evaluation bounded in time).
pub const MAX_GRID: usize = 400;

impl Fastsim {
    /// Creep forces on the wheel.
    pub fn forces<T: Real>(
        &self,
        c: &Creepages<T>,
        p: &PatchInput<T>,
    ) -> Result<CreepForces<T>, CreepError> {
        for (what, n, min) in [("fastsim.nx", self.nx, 2), ("fastsim.ny", self.ny, 1)] {
            if n < min || n > MAX_GRID {
                return Err(CreepError::Argument {
                    what,
                    value: n as f64,
                    reason: "grid dimension must lie in 2..=400 (nx) or 1..=400 (ny)",
                });
            }
        }
        let mu_n = p.normal_force * p.friction;
        if mu_n.val() <= 0.0 {
            return Ok(CreepForces::zero());
        }
        let (nx, ny) = (self.nx as f64, self.ny as f64);
        // Dimensionless geometry: y_j = b η_j, a_j = a c_j, x_k = a c_j (1 − 2k/nx).
        let strips: Vec<(f64, f64)> = (0..self.ny)
            .map(|j| {
                let eta = -1.0 + (2.0 * j as f64 + 1.0) / ny;
                (eta, (1.0 - eta * eta).max(0.0).sqrt())
            })
            .collect();
        // The trailing-edge node has a zero traction bound (the Hertzian pressure vanishes there),
        // so its traction is always zero: the discrete small-creep sums run over the other nodes.
        let mut s1 = 0.0; // Σ_j (2/ny) · 2 c_j² (1 − 1/nx)   (× a² b)
        let mut s3 = 0.0; // Σ_j (2/ny) · (2/3) c_j³ (1 − 1/nx²)   (× a³ b)
        let mut pn = 0.0; // Σ_j (2/ny) · trapz_k √(…) (2 c_j/nx)  (× a b)
        for &(eta, cj) in &strips {
            s1 += 2.0 / ny * 2.0 * cj * cj * (1.0 - 1.0 / nx);
            s3 += 2.0 / ny * (2.0 / 3.0) * cj.powi(3) * (1.0 - 1.0 / (nx * nx));
            let mut t = 0.0;
            for k in 0..=self.nx {
                let xr = cj * (1.0 - 2.0 * k as f64 / nx);
                let w = if k == 0 || k == self.nx { 0.5 } else { 1.0 };
                t += w * self.bound.shape(xr * xr + eta * eta);
            }
            pn += 2.0 / ny * t * 2.0 * cj / nx;
        }
        let k = &p.coefficients;
        let (a, b) = (p.a, p.b);
        let a2b = a.sq() * b;
        let k1 = k.f33 / (a2b * s1);
        let k2 = k.f11 / (a2b * s1);
        let k3 = k.f12 / (a2b * a * s3);
        let gmax = mu_n / (a * b * pn);
        let (mut fx, mut fy, mut mz) = (T::cst(0.0), T::cst(0.0), T::cst(0.0));
        for &(eta, cj) in &strips {
            if cj <= 0.0 {
                continue;
            }
            let yj = b * eta;
            let dx = a * (2.0 * cj / nx);
            let dy = b * (2.0 / ny);
            let wx = k1 * c.xi - k3 * c.phi * yj;
            let (mut px, mut py) = (T::cst(0.0), T::cst(0.0));
            let (mut sx, mut sy, mut sm) = (T::cst(0.0), T::cst(0.0), T::cst(0.0));
            for kk in 1..=self.nx {
                let xr = cj * (1.0 - 2.0 * kk as f64 / nx);
                let xm = a * (cj * (1.0 - (2.0 * kk as f64 - 1.0) / nx));
                px = px - wx * dx;
                py = py - (k2 * c.eta + k3 * c.phi * xm) * dx;
                let bound = gmax * self.bound.shape(xr * xr + eta * eta);
                let mag2 = px.sq() + py.sq();
                if mag2.val() > bound.val() * bound.val() {
                    let f = bound / mag2.sqrt();
                    px = px * f;
                    py = py * f;
                }
                // The trailing-edge node carries no traction (zero bound), also at zero creepage.
                let w = if kk == self.nx { 0.0 } else { 1.0 };
                sx = sx + px * w;
                sy = sy + py * w;
                sm = sm + (py * (a * xr) - px * yj) * w;
            }
            let area = dx * dy;
            fx = fx + sx * area;
            fy = fy + sy * area;
            mz = mz + sm * area;
        }
        Ok(CreepForces { fx, fy, mz })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::creep::test_support::tread_patch;
    use crate::contact::creep::CreepLaw;

    /// FASTSIM against the SHE cubic in pure longitudinal creep: Kalker's simplified theory with
    /// a single flexibility reproduces Johnson–Vermeulen-like saturation; at β = F'/(μN) = 1 the
    /// two differ by less than 8 % (Kalker 1982 reports differences of several per cent between
    /// FASTSIM and the exact theory in the transition region; SHE is fitted to the exact theory),
    /// and a finer grid (60×60) changes the force by less than 2 %.
    #[test]
    fn agrees_with_heuristic_saturation_and_converges() {
        let p = tread_patch(0.3);
        let mu_n = 0.3 * p.normal_force;
        let xi = mu_n / p.coefficients.f33;
        let c = Creepages {
            xi,
            eta: 0.0,
            phi: 0.0,
        };
        let fs = Fastsim::default().forces(&c, &p).expect("valid");
        let she = CreepLaw::ShenHedrickElkins.forces(&c, &p).expect("valid");
        assert!(
            (fs.fx - she.fx).abs() < 0.08 * she.fx.abs(),
            "{} vs {}",
            fs.fx,
            she.fx
        );
        let fine = Fastsim {
            nx: 60,
            ny: 60,
            ..Fastsim::default()
        }
        .forces(&c, &p)
        .expect("valid");
        // In the small-creep limit the discrete stiffnesses are Kalker's f33 and f11 exactly
        // (the flexibilities are normalised on the discrete grid; the module docs).
        let tiny = 1e-6 * xi;
        let lin = Fastsim::default()
            .forces(
                &Creepages {
                    xi: tiny,
                    eta: tiny,
                    phi: 0.0,
                },
                &p,
            )
            .expect("valid");
        assert!(
            (lin.fx / (-p.coefficients.f33 * tiny) - 1.0).abs() < 1e-6,
            "{}",
            lin.fx / (-p.coefficients.f33 * tiny)
        );
        assert!(
            (lin.fy / (-p.coefficients.f11 * tiny) - 1.0).abs() < 1e-6,
            "{}",
            lin.fy / (-p.coefficients.f11 * tiny)
        );
        assert!(
            (fine.fx - fs.fx).abs() < 0.02 * fs.fx.abs(),
            "{} vs {}",
            fine.fx,
            fs.fx
        );
        assert!(matches!(
            Fastsim {
                nx: 0,
                ny: 5,
                ..Fastsim::default()
            }
            .forces(&c, &p),
            Err(CreepError::Argument {
                what: "fastsim.nx",
                ..
            })
        ));
    }

    /// Kalker's simplified theory with the parabolic bound has a closed form in pure
    /// longitudinal creep, strip by strip: with the flexibility `L = 8a²b/(3 f33)`,
    /// `p0 = 2N/(πab)` and a strip of half-length `c = a√(1 − y²/b²)`, the traction
    /// `(ξ/L)(c − x)` adheres from the leading edge down to `x_s = u − c`, `u = ξa²/(Lμp0)`, where
    /// it meets the bound `μp0(c² − x²)/a²`, and slides behind it (whole strip sliding for
    /// `u ≥ 2c`):
    /// `F(y) = (ξ/L)(c − x_s)²/2 + μp0/a² (c² x_s − x_s³/3 + 2c³/3)`.
    /// FASTSIM on a 200 × 200 grid reproduces `∫F(y) dy` (2,000-point midpoint rule) within
    /// 0.5 % from 10 % to 95 % of μN (the discrete flexibility differs from Kalker's by the grid's
    /// O(1/n) terms).
    #[test]
    fn parabolic_bound_matches_the_closed_form_of_the_simplified_theory() {
        let p = tread_patch(0.3);
        let (a, b, n, mu) = (p.a, p.b, p.normal_force, p.friction);
        let f33 = p.coefficients.f33;
        let l = 8.0 * a * a * b / (3.0 * f33);
        let p0 = 2.0 * n / (std::f64::consts::PI * a * b);
        let closed = |xi: f64| {
            let m = 2000;
            let dy = 2.0 * b / m as f64;
            (0..m)
                .map(|j| {
                    let y = -b + (j as f64 + 0.5) * dy;
                    let c = a * (1.0 - (y / b).powi(2)).max(0.0).sqrt();
                    let u = xi * a * a / (l * mu * p0);
                    let f = if u >= 2.0 * c {
                        mu * p0 / (a * a) * 4.0 * c.powi(3) / 3.0
                    } else {
                        let xs = u - c;
                        xi / l * (c - xs).powi(2) / 2.0
                            + mu * p0 / (a * a)
                                * (c * c * xs - xs.powi(3) / 3.0 + 2.0 * c.powi(3) / 3.0)
                    };
                    f * dy
                })
                .sum::<f64>()
        };
        let fine = Fastsim {
            nx: 200,
            ny: 200,
            bound: TractionBound::Parabolic,
        };
        let xi_sat = mu * n / f33;
        for beta in [0.1, 0.25, 0.5, 1.0, 2.0] {
            let xi = beta * xi_sat;
            let c = Creepages {
                xi,
                eta: 0.0,
                phi: 0.0,
            };
            let fs = -fine.forces(&c, &p).expect("valid").fx;
            let cf = closed(xi);
            assert!(
                (fs - cf).abs() < 5e-3 * cf,
                "ξ = {beta} μN/f33: FASTSIM {fs} vs closed form {cf}"
            );
            assert!(
                cf / (mu * n) > 0.09 && cf / (mu * n) < 0.97,
                "{}",
                cf / (mu * n)
            );
        }
    }

    /// The two bounds agree where they must and differ where the issue says: both give Kalker's
    /// linear stiffness at vanishing creepage (1e-6) and exactly μN in full sliding (ξ = 100 ×
    /// μN/f33, to 1e-3); in the transition the elliptic bound saturates more slowly, its force
    /// several per cent (3–15 %) above the parabolic one at half of the saturation creepage.
    #[test]
    fn parabolic_and_elliptic_bounds() {
        let p = tread_patch(0.3);
        let mu_n = p.friction * p.normal_force;
        let xi_sat = mu_n / p.coefficients.f33;
        let f = |law: Fastsim, xi: f64| {
            -law.forces(
                &Creepages {
                    xi,
                    eta: 0.0,
                    phi: 0.0,
                },
                &p,
            )
            .expect("valid")
            .fx
        };
        for law in [Fastsim::default(), Fastsim::elliptic()] {
            let tiny = 1e-6 * xi_sat;
            assert!((f(law, tiny) / (p.coefficients.f33 * tiny) - 1.0).abs() < 1e-6);
            assert!((f(law, 100.0 * xi_sat) / mu_n - 1.0).abs() < 1e-3);
        }
        let (par, ell) = (
            f(Fastsim::default(), 0.5 * xi_sat),
            f(Fastsim::elliptic(), 0.5 * xi_sat),
        );
        let ratio = ell / par;
        assert!(ratio > 1.03 && ratio < 1.15, "elliptic/parabolic = {ratio}");
        assert_eq!(
            "fastsim-elliptic".parse::<CreepLaw>(),
            Ok(CreepLaw::Fastsim(Fastsim::elliptic()))
        );
        assert_eq!(
            CreepLaw::Fastsim(Fastsim::elliptic()).to_string(),
            "fastsim-elliptic"
        );
        assert_eq!(CreepLaw::Fastsim(Fastsim::default()).to_string(), "fastsim");
    }
}
