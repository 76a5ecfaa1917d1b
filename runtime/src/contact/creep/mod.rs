//! Creepages, creep-force laws, contact work and wear indices.
//!
//! ## Frames and signs
//!
//! Track frame of the wheelset: `x` forward, `y` left, `z` up; `κ > 0` is a right-hand curve, so
//! the left wheel is the outer one and the track frame yaws at `−Vκ` about `z`. The wheelset yaw
//! `ψ` is relative to the radial direction (angle of attack), positive nose toward `+y`; its
//! absolute yaw rate is `ψ̇ − Vκ`. The wheelset spins about its axle (`+y`) at `ω = V/r0 + β̇`.
//!
//! Each contact patch `i` (wheel `L`/`R`, side sign `s_L = +1`, `s_R = −1`) has rolling radius
//! `r_i`, contact angle `γ_i` (positive when the normal force on the wheel points toward the
//! track centre, so both are positive on coned treads) and lateral position `l_i` of the contact
//! point relative to the wheelset centre. Its contact frame is the right-handed triad
//!
//! ```text
//!   x̂ = (1, 0, 0),  t̂_i = (0, cos γ_i, s_i sin γ_i),  n̂_i = x̂ × t̂_i = (0, −s_i sin γ_i, cos γ_i)
//! ```
//!
//! with the normal `n̂_i` pointing into the wheel: the normal force on the wheel is `N_i n̂_i` and
//! the creep forces act along `x̂` and `t̂_i`, the spin moment about `n̂_i`.
//!
//! ## Creepages (rigid slip of the wheel relative to the rail, divided by `V`; small angles)
//!
//! ```text
//!   ξ_i = 1 + l_i (κ − ψ̇/V) − r_i (1/r0 + β̇/V)
//!   η_i = ((ẏ − ẏ_rail,i)/V − ψ) / cos γ_i
//!   φ_i = cos γ_i (ψ̇/V − κ) − s_i sin γ_i (1/r0 + β̇/V)          (1/m)
//! ```
//!
//! `ξ`: the wheel's contact point travels `(1 + l_i κ)` times as far as the wheelset centre
//! (`1 + l0 κ` for the outer wheel, `1 − l0 κ` for the inner one), less the yaw-rate term and the
//! circumferential speed `r_i ω`. The second-order term `κ y` (the centre itself being off the
//! centreline) is neglected. `η`: the lateral slip `ẏ − ẏ_rail − Vψ` lies in the track's lateral
//! direction; since rigid contact keeps the slip in the tangent plane, its component along `t̂_i`
//! is the lateral slip divided by `cos γ_i`. `φ`: the component along `n̂_i` of the wheel's
//! absolute angular velocity `(0, ω, ψ̇ − Vκ)`, divided by `V`. On coned wheels the conicity spin
//! is `−sin γ/r0` on the left wheel and `+sin γ/r0` on the right.
//!
//! These signs make Kalker's linear law hold as written (forces *on the wheel*):
//! `Fx = −f33 ξ`, `Fy = −f11 η − f12 φ`, `Mz = f12 η − f22 φ` (see [`crate::contact::kalker`]).
//!
//! ## Laws
//!
//! One law per file: [`linear`], [`she`] (Shen–Hedrick–Elkins), [`polach`], [`fastsim`]
//! (Kalker's simplified theory) and [`exact`] (Kalker's exact theory on a grid, a slow
//! reference), selected by [`CreepLaw`]. All are generic over [`Real`]; the first four give
//! exact first derivatives through [`dual::Dual`] numbers (for FASTSIM, the exact derivative of
//! the discrete algorithm), the exact law finite differences of its converged solution. [`CreepLaw::evaluate`] returns the forces with their
//! 3×3 Jacobian in `(ξ, η, φ)`; it is the unit to benchmark (≈ one patch per call).
//!
//! ## Contact work and wear
//!
//! See [`work`]: `W = −(Fx ξ + Fy η + Mz φ) ≥ 0` (N, i.e. J per metre run) and the wear indices
//! of the seed's Table 2.1.

pub mod creepage;
pub mod dual;
pub mod exact;
pub mod fastsim;
pub mod linear;
pub mod polach;
pub mod she;
pub mod work;

pub use creepage::{creepage_jacobian, creepages, CreepageJacobian, PatchPoint, WheelsetMotion};
pub use exact::Exact;
pub use fastsim::Fastsim;
pub use polach::Polach;
pub use work::{contact_work, WearIndices};

use crate::contact::kalker::CreepCoefficients;
use dual::{Dual, Real};
use std::fmt;
use std::str::FromStr;

/// Which wheel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Left wheel (outer for `κ > 0`).
    Left,
    /// Right wheel.
    Right,
}

impl Side {
    /// `+1` for the left wheel, `−1` for the right.
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// Why a creepage or creep force could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CreepError {
    /// An argument was out of range.
    #[error("`{what}` = {value}: {reason}")]
    Argument {
        /// Argument name.
        what: &'static str,
        /// Offending value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// An input was NaN or infinite.
    #[error("`{what}` is not finite ({value})")]
    NotFinite {
        /// Argument name.
        what: &'static str,
        /// Offending value.
        value: f64,
    },
    /// A law could not evaluate the patch (the exact law's solver failed).
    #[error("creep law `{law}` failed: {message}")]
    Failed {
        /// The law.
        law: &'static str,
        /// Why.
        message: String,
    },
    /// A creep-law name did not parse.
    #[error(
        "unknown creep law `{token}`; expected one of: linear, she, polach, fastsim, fastsim-elliptic, exact"
    )]
    UnknownLaw {
        /// The token given.
        token: String,
    },
}

/// Longitudinal, lateral and spin creepage of one patch.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Creepages<T = f64> {
    /// Longitudinal creepage `ξ`.
    pub xi: T,
    /// Lateral creepage `η` (in the contact plane).
    pub eta: T,
    /// Spin creepage `φ`, 1/m.
    pub phi: T,
}

/// Everything a creep law needs to know about a patch besides the creepages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PatchInput<T = f64> {
    /// Normal force `N ≥ 0`, N.
    pub normal_force: T,
    /// Semi-axis in the rolling direction, m.
    pub a: T,
    /// Lateral semi-axis, m.
    pub b: T,
    /// Linear creep coefficients (already multiplied by any "fraction of Kalker").
    pub coefficients: CreepCoefficients<T>,
    /// Coefficient of friction `μ ≥ 0`.
    pub friction: f64,
    /// Poisson's ratio of the (quasi-identical) bodies, used by the exact law.
    pub poisson_ratio: f64,
}

/// Creep forces on the wheel in the contact frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CreepForces<T = f64> {
    /// Longitudinal force, N.
    pub fx: T,
    /// Lateral force in the contact plane, N.
    pub fy: T,
    /// Spin moment about the contact normal, N·m.
    pub mz: T,
}

impl<T: Real> CreepForces<T> {
    /// All zero.
    pub fn zero() -> Self {
        Self {
            fx: T::cst(0.0),
            fy: T::cst(0.0),
            mz: T::cst(0.0),
        }
    }
}

/// Result of [`CreepLaw::evaluate`]: forces and their Jacobian in the creepages.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CreepOutput {
    /// Longitudinal force on the wheel, N.
    pub fx: f64,
    /// Lateral force on the wheel in the contact plane, N.
    pub fy: f64,
    /// Spin moment on the wheel about the contact normal, N·m.
    pub mz: f64,
    /// `jacobian[k][j] = ∂(fx, fy, mz)_k / ∂(ξ, η, φ)_j`.
    pub jacobian: [[f64; 3]; 3],
}

/// A selectable creep-force law.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CreepLaw {
    /// Kalker's linear law, no saturation.
    Linear,
    /// Shen, Hedrick & Elkins (1983) heuristic saturation, the seed's law.
    #[default]
    ShenHedrickElkins,
    /// Polach (2000, 2005).
    Polach(Polach),
    /// Kalker's FASTSIM (simplified theory), with the parabolic (Kalker's) or the elliptic
    /// traction bound.
    Fastsim(Fastsim),
    /// Kalker's exact theory solved on a grid (slow: a reference).
    Exact(Exact),
}

impl FromStr for CreepLaw {
    type Err = CreepError;
    /// `linear`, `she`, `polach`, `fastsim` (parabolic bound), `fastsim-elliptic` or `exact`
    /// (default parameters), case-insensitive.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "linear" => Ok(CreepLaw::Linear),
            "she" => Ok(CreepLaw::ShenHedrickElkins),
            "polach" => Ok(CreepLaw::Polach(Polach::default())),
            "fastsim" => Ok(CreepLaw::Fastsim(Fastsim::default())),
            "fastsim-elliptic" => Ok(CreepLaw::Fastsim(Fastsim::elliptic())),
            "exact" => Ok(CreepLaw::Exact(Exact::default())),
            _ => Err(CreepError::UnknownLaw {
                token: s.to_string(),
            }),
        }
    }
}

impl fmt::Display for CreepLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CreepLaw::Linear => "linear",
            CreepLaw::ShenHedrickElkins => "she",
            CreepLaw::Polach(_) => "polach",
            CreepLaw::Fastsim(f) if f.bound == fastsim::TractionBound::Elliptic => {
                "fastsim-elliptic"
            }
            CreepLaw::Fastsim(_) => "fastsim",
            CreepLaw::Exact(_) => "exact",
        })
    }
}

fn check_patch<T: Real>(
    c: &Creepages<T>,
    p: &PatchInput<T>,
    needs_axes: bool,
) -> Result<(), CreepError> {
    for (what, v) in [
        ("xi", c.xi.val()),
        ("eta", c.eta.val()),
        ("phi", c.phi.val()),
    ] {
        if !v.is_finite() {
            return Err(CreepError::NotFinite { what, value: v });
        }
    }
    let n = p.normal_force.val();
    if !(n.is_finite() && n >= 0.0) {
        return Err(CreepError::Argument {
            what: "normal_force",
            value: n,
            reason: "must be non-negative",
        });
    }
    if !(p.friction.is_finite() && p.friction >= 0.0) {
        return Err(CreepError::Argument {
            what: "friction",
            value: p.friction,
            reason: "must be non-negative",
        });
    }
    let k = &p.coefficients;
    for (what, v) in [
        ("f11", k.f11.val()),
        ("f12", k.f12.val()),
        ("f22", k.f22.val()),
        ("f33", k.f33.val()),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(CreepError::Argument {
                what,
                value: v,
                reason: "creep coefficient must be non-negative",
            });
        }
    }
    if needs_axes && n > 0.0 {
        for (what, v) in [("a", p.a.val()), ("b", p.b.val())] {
            if !(v.is_finite() && v > 0.0) {
                return Err(CreepError::Argument {
                    what,
                    value: v,
                    reason: "semi-axis must be positive",
                });
            }
        }
    }
    Ok(())
}

impl CreepLaw {
    /// Creep forces on the wheel (generic: pass [`Dual`] numbers for derivatives).
    pub fn forces<T: Real>(
        &self,
        c: &Creepages<T>,
        p: &PatchInput<T>,
    ) -> Result<CreepForces<T>, CreepError> {
        check_patch(
            c,
            p,
            matches!(
                self,
                CreepLaw::Polach(_) | CreepLaw::Fastsim(_) | CreepLaw::Exact(_)
            ),
        )?;
        Ok(match self {
            CreepLaw::Linear => linear::forces(c, p),
            CreepLaw::ShenHedrickElkins => she::forces(c, p),
            CreepLaw::Polach(law) => law.forces(c, p),
            CreepLaw::Fastsim(law) => law.forces(c, p)?,
            CreepLaw::Exact(law) => law.forces(c, p)?,
        })
    }

    /// Forces and their exact Jacobian in `(ξ, η, φ)` for one patch.
    pub fn evaluate(
        &self,
        c: &Creepages<f64>,
        p: &PatchInput<f64>,
    ) -> Result<CreepOutput, CreepError> {
        type D = Dual<3>;
        let cd = Creepages {
            xi: D::var(c.xi, 0),
            eta: D::var(c.eta, 1),
            phi: D::var(c.phi, 2),
        };
        let pd = PatchInput {
            normal_force: D::cst(p.normal_force),
            a: D::cst(p.a),
            b: D::cst(p.b),
            coefficients: CreepCoefficients::constant(&p.coefficients),
            friction: p.friction,
            poisson_ratio: p.poisson_ratio,
        };
        let f = self.forces(&cd, &pd)?;
        Ok(CreepOutput {
            fx: f.fx.v,
            fy: f.fy.v,
            mz: f.mz.v,
            jacobian: [f.fx.d, f.fy.d, f.mz.d],
        })
    }
}

#[cfg(test)]
pub(crate) mod test_support {
    use super::*;
    use crate::contact::hertz::{hertz, Material};
    use crate::contact::kalker::creep_coefficients;

    /// A realistic tread patch: 60 kN on a 0.46 m wheel and a 0.3 m crowned rail, steel.
    pub fn tread_patch(mu: f64) -> PatchInput<f64> {
        let mat = Material::default();
        let n = 60e3;
        let h = hertz(0.5 / 0.46, 0.5 / 0.3, n, &mat).expect("valid");
        let f =
            creep_coefficients(h.a, h.b, mat.shear_modulus(), mat.poisson_ratio).expect("valid");
        PatchInput {
            normal_force: n,
            a: h.a,
            b: h.b,
            coefficients: f,
            friction: mu,
            poisson_ratio: mat.poisson_ratio,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The law names parse (any case), and an unknown token is an error naming it.
    #[test]
    fn law_names_parse() {
        assert_eq!("Linear".parse::<CreepLaw>(), Ok(CreepLaw::Linear));
        assert_eq!("she".parse::<CreepLaw>(), Ok(CreepLaw::ShenHedrickElkins));
        assert!(matches!(
            "polach".parse::<CreepLaw>(),
            Ok(CreepLaw::Polach(_))
        ));
        assert!(matches!(
            "fastsim".parse::<CreepLaw>(),
            Ok(CreepLaw::Fastsim(_))
        ));
        assert_eq!(
            "kalker".parse::<CreepLaw>(),
            Err(CreepError::UnknownLaw {
                token: "kalker".to_string()
            })
        );
        assert_eq!(CreepLaw::Polach(Polach::default()).to_string(), "polach");
    }

    /// Every law gives zero force and moment at pure rolling (ξ = η = φ = 0), and its Jacobian
    /// there equals Kalker's linear coefficients for the laws built on them (Linear, SHE, Polach
    /// with k_A = k_S = 1; 1e-12 relative). FASTSIM's small-creep stiffnesses equal f33, f11 and
    /// f12 by construction of its discrete flexibilities (1e-12 relative).
    #[test]
    fn zero_force_at_pure_rolling() {
        let p = test_support::tread_patch(0.3);
        let zero = Creepages {
            xi: 0.0,
            eta: 0.0,
            phi: 0.0,
        };
        for law in ["linear", "she", "polach", "fastsim", "fastsim-elliptic"] {
            let law: CreepLaw = law.parse().expect("known");
            let o = law.evaluate(&zero, &p).expect("valid");
            assert_eq!((o.fx, o.fy, o.mz), (0.0, 0.0, 0.0), "{law}");
            let k = &p.coefficients;
            let tol = 1e-12 * k.f33;
            assert!(
                (o.jacobian[0][0] + k.f33).abs() < tol,
                "{law}: {}",
                o.jacobian[0][0]
            );
            assert!((o.jacobian[1][1] + k.f11).abs() < tol, "{law}");
            assert!(
                (o.jacobian[1][2] + k.f12).abs() < 1e-12 * k.f12,
                "{law} {} {}",
                o.jacobian[1][2],
                k.f12
            );
        }
    }

    /// Saturation: at a creepage far beyond the adhesion limit the resultant tangential force of
    /// every saturating law equals μN (SHE, Polach: 1e-3 relative at |ξ| = 1, where the
    /// remaining terms are O(1/β); FASTSIM: 1e-9, as every element slides and the discrete
    /// pressure is normalised to N).
    #[test]
    fn saturation_at_mu_n() {
        let mu = 0.35;
        let p = test_support::tread_patch(mu);
        for (law, tol) in [
            ("she", 1e-3),
            ("polach", 1e-3),
            ("fastsim", 1e-9),
            ("fastsim-elliptic", 1e-9),
        ] {
            let law: CreepLaw = law.parse().expect("known");
            for (xi, eta) in [(1.0, 0.0), (0.0, -1.0), (0.6, 0.8)] {
                let c = Creepages { xi, eta, phi: 0.0 };
                let o = law.evaluate(&c, &p).expect("valid");
                let r = o.fx.hypot(o.fy);
                let limit = mu * p.normal_force;
                assert!(
                    (r - limit).abs() < tol * limit,
                    "{law} ({xi},{eta}): {r} vs {limit}"
                );
                assert!(
                    o.fx * xi <= 0.0 && o.fy * eta <= 0.0,
                    "forces oppose the creep"
                );
            }
        }
    }

    /// The 3×3 Jacobian of every law equals central differences at a partly sliding state
    /// (1e-6 relative to the largest entry of the row).
    #[test]
    fn law_jacobians_match_central_differences() {
        let p = test_support::tread_patch(0.3);
        let c0 = Creepages {
            xi: 1.1e-3,
            eta: -0.8e-3,
            phi: 0.05,
        };
        for law in ["linear", "she", "polach", "fastsim", "fastsim-elliptic"] {
            let law: CreepLaw = law.parse().expect("known");
            let o = law.evaluate(&c0, &p).expect("valid");
            for j in 0..3 {
                let h = [1e-8, 1e-8, 1e-6][j];
                let shift = |s: f64| {
                    let mut c = c0;
                    match j {
                        0 => c.xi += s,
                        1 => c.eta += s,
                        _ => c.phi += s,
                    }
                    law.evaluate(&c, &p).expect("valid")
                };
                let (fp, fm) = (shift(h), shift(-h));
                let fd = [
                    (fp.fx - fm.fx) / (2.0 * h),
                    (fp.fy - fm.fy) / (2.0 * h),
                    (fp.mz - fm.mz) / (2.0 * h),
                ];
                for (k, (row, fdk)) in o.jacobian.iter().zip(fd).enumerate() {
                    let scale = row.iter().fold(1e-300_f64, |s, v| s.max(v.abs()));
                    assert!(
                        (fdk - row[j]).abs() < 1e-6 * scale,
                        "{law} d{k}/d{j}: {} vs {fdk}",
                        row[j]
                    );
                }
            }
        }
    }

    /// Bad patch data are typed errors naming the field.
    #[test]
    fn bad_patch_is_rejected() {
        let mut p = test_support::tread_patch(0.3);
        p.normal_force = -1.0;
        let c = Creepages {
            xi: 0.0,
            eta: 0.0,
            phi: 0.0,
        };
        assert!(matches!(
            CreepLaw::Linear.evaluate(&c, &p),
            Err(CreepError::Argument {
                what: "normal_force",
                ..
            })
        ));
        let p = test_support::tread_patch(f64::NAN);
        assert!(matches!(
            CreepLaw::ShenHedrickElkins.evaluate(&c, &p),
            Err(CreepError::Argument {
                what: "friction",
                ..
            })
        ));
    }
}
