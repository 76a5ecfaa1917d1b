//! Creep-force curves of several creep laws on one patch: one creepage (ξ, η or φ) varied over
//! a range with the other two fixed, every law evaluated at every point, and the largest
//! difference of each law from a reference law.
//!
//! # What is compared
//!
//! The patch is the one of [`crate::contact_tools::creep`] (semi-axes `a`, `b`, normal force
//! `N`, friction `μ`, Poisson's ratio `ν`, shear modulus `G`; Kalker's coefficients from the
//! table), so every law sees the same linear creep coefficients. At each creepage the report
//! holds `Fx`, `Fy` (N), `Mz` (N·m) on the wheel and the adhesion utilisation
//! `√(Fx² + Fy²)/(μN)`.
//!
//! The reference is `exact` when it is among the laws (Kalker's exact theory on its grid,
//! [`railcurve_runtime::contact::creep::Exact`]), else the first law. The difference of a law
//! from it at one creepage is the tangential force difference
//! `|ΔF| = √((Fx − Fx_ref)² + (Fy − Fy_ref)²)`, reported as `|ΔF|/(μN)` with the creepage where
//! it is largest; the spin moment is tabulated but not part of that measure.
//!
//! # The reference's own error
//!
//! The exact law is first order in the element size: on 20 × 20 its forces at partial slip are
//! a few per cent of μN above the converged values, as large as the differences between the fast
//! laws. [`CreepCurveRequest::richardson`] adds the curve `exact-richardson`, the first-order
//! Richardson extrapolation `2 F(nx, ny) − F(nx/2, ny/2)` of the exact forces (the exact law
//! solved once more on the halved grid), and makes it the reference.
//!
//! # Cost
//!
//! The fast laws take microseconds per point; `exact` solves a dense problem of about
//! `1.6 nx ny` unknowns per point (no derivatives are asked for), tens of milliseconds on
//! 20 × 20 in a release build.

use crate::contact_tools::{creep as creep_check, ContactToolError, CreepRequest};
use railcurve_runtime::contact::creep::{CreepLaw, Creepages, Exact, PatchInput};
use railcurve_runtime::contact::kalker::creep_coefficients;
use serde::Serialize;
use std::fmt;

/// Largest number of points of a creep curve.
pub const MAX_POINTS: usize = 2_001;

/// Largest number of laws of one creep-curve request.
pub const MAX_LAWS: usize = 8;

/// Which creepage is varied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Creepage {
    /// Longitudinal creepage ξ (dimensionless).
    Xi,
    /// Lateral creepage η (dimensionless).
    Eta,
    /// Spin creepage φ, 1/m.
    SpinPerM,
}

impl Creepage {
    /// The name used on the command line and in the CSV header (`xi`, `eta`, `spin_per_m`).
    pub fn key(self) -> &'static str {
        match self {
            Creepage::Xi => "xi",
            Creepage::Eta => "eta",
            Creepage::SpinPerM => "spin_per_m",
        }
    }

    /// The symbol with its unit, for labels (`ξ (-)`, `η (-)`, `φ (1/m)`).
    pub fn label(self) -> &'static str {
        match self {
            Creepage::Xi => "longitudinal creepage ξ (-)",
            Creepage::Eta => "lateral creepage η (-)",
            Creepage::SpinPerM => "spin creepage φ (1/m)",
        }
    }
}

impl std::str::FromStr for Creepage {
    type Err = String;

    /// `xi`, `eta` or `spin-per-m` (`spin_per_m`, `spin`, `phi` too), any case.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "xi" => Ok(Creepage::Xi),
            "eta" => Ok(Creepage::Eta),
            "spin-per-m" | "spin_per_m" | "spin" | "phi" => Ok(Creepage::SpinPerM),
            other => Err(format!(
                "`{other}` is not a creepage: vary xi, eta or spin-per-m"
            )),
        }
    }
}

impl fmt::Display for Creepage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key())
    }
}

/// A creep-curve request (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct CreepCurveRequest {
    /// Semi-axis in the rolling direction, m.
    pub a_m: f64,
    /// Semi-axis in the lateral direction, m.
    pub b_m: f64,
    /// Normal force, N (> 0).
    pub normal_n: f64,
    /// Longitudinal creepage (when not varied).
    pub xi: f64,
    /// Lateral creepage (when not varied).
    pub eta: f64,
    /// Spin creepage, 1/m (when not varied).
    pub spin_per_m: f64,
    /// Coefficient of friction (> 0: the curves are normalised by μN).
    pub mu: f64,
    /// Poisson's ratio, [0, 0.5].
    pub poisson: f64,
    /// Combined shear modulus, Pa.
    pub shear_modulus_pa: f64,
    /// The laws, in order (at most [`MAX_LAWS`], no law twice).
    pub laws: Vec<CreepLaw>,
    /// The varied creepage.
    pub vary: Creepage,
    /// First value of the varied creepage (its unit: - or 1/m).
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of points, 2..=[`MAX_POINTS`], evenly spaced from `start` to `stop`.
    pub count: usize,
    /// Add the Richardson extrapolation of the exact law from its grid and the halved one
    /// (curve `exact-richardson`, then the reference; needs `exact` with an even grid of at
    /// least 4 × 4). Module docs.
    pub richardson: bool,
}

/// The name of the extrapolated exact curve.
pub const RICHARDSON: &str = "exact-richardson";

/// Why a creep curve could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CreepCurveError {
    /// A patch input is out of range (the checks of the `creep` tool).
    #[error(transparent)]
    Patch(#[from] ContactToolError),
    /// The range of the varied creepage is bad.
    #[error("vary {creepage}: {reason}")]
    Vary {
        /// The varied creepage.
        creepage: Creepage,
        /// What is wrong and the fix.
        reason: String,
    },
    /// The list of laws is bad.
    #[error("laws: {reason}")]
    Laws {
        /// What is wrong and the fix.
        reason: String,
    },
    /// The Richardson extrapolation cannot be formed.
    #[error("richardson: {reason}")]
    Richardson {
        /// What is wrong and the fix.
        reason: String,
    },
    /// A law failed at one point.
    #[error("creep law `{law}` at {creepage} = {value}: {message}")]
    Law {
        /// The law.
        law: String,
        /// The varied creepage.
        creepage: Creepage,
        /// Its value.
        value: f64,
        /// Why.
        message: String,
    },
    /// A law returned a non-finite force: refused, never reported.
    #[error("creep law `{law}` at {creepage} = {value}: {quantity} is not finite; bring the inputs into their physical range")]
    NonFinite {
        /// The law.
        law: String,
        /// The varied creepage.
        creepage: Creepage,
        /// Its value.
        value: f64,
        /// Which quantity.
        quantity: &'static str,
    },
}

/// One point of one law's curve (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurvePoint {
    /// Longitudinal force on the wheel, N.
    pub fx_n: f64,
    /// Lateral force on the wheel, N.
    pub fy_n: f64,
    /// Spin moment on the wheel, N·m.
    pub mz_nm: f64,
    /// `√(Fx² + Fy²)/(μN)`.
    pub utilisation: f64,
}

/// One law's curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LawCurve {
    /// The law (`she`, `exact`, ...).
    pub law: String,
    /// One point per creepage of [`CreepCurveReport::creepage`].
    pub points: Vec<CurvePoint>,
}

/// The largest difference of one law from the reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LawDifference {
    /// Index of the law in [`CreepCurveReport::curves`].
    pub law_index: usize,
    /// `max |ΔF|/(μN)` over the curve (module docs).
    pub max_force_difference_over_mu_n: f64,
    /// The varied creepage where it is largest.
    pub at_creepage: f64,
    /// The law's utilisation there.
    pub utilisation: f64,
    /// The reference's utilisation there.
    pub reference_utilisation: f64,
}

/// Everything [`creep_curve`] computes (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CreepCurveReport {
    /// Semi-axis (rolling), m.
    pub a_m: f64,
    /// Semi-axis (lateral), m.
    pub b_m: f64,
    /// Normal force, N.
    pub normal_n: f64,
    /// Fixed longitudinal creepage (ignored when it is the varied one).
    pub xi: f64,
    /// Fixed lateral creepage (ignored when varied).
    pub eta: f64,
    /// Fixed spin creepage, 1/m (ignored when varied).
    pub spin_per_m: f64,
    /// Friction coefficient.
    pub mu: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Shear modulus, Pa.
    pub shear_modulus_pa: f64,
    /// `μN`, N.
    pub mu_n: f64,
    /// The exact law's grid `(nx, ny)`, when `exact` is among the laws.
    pub exact_grid: Option<(usize, usize)>,
    /// The halved grid of the curve `exact-richardson`, when asked for.
    pub richardson_grid: Option<(usize, usize)>,
    /// The varied creepage.
    pub varied: Creepage,
    /// Its values (- or 1/m).
    pub creepage: Vec<f64>,
    /// One curve per law, in the order asked.
    pub curves: Vec<LawCurve>,
    /// Index of the reference law in `curves` (`exact-richardson`, else `exact` when present,
    /// else the first law).
    pub reference: usize,
    /// The largest difference of every other law from the reference.
    pub differences: Vec<LawDifference>,
}

impl CreepCurveReport {
    /// The name of the reference law.
    pub fn reference_law(&self) -> &str {
        &self.curves[self.reference].law
    }
}

/// The request's patch as a `creep` request at one set of creepages (for its checks).
fn patch_request(req: &CreepCurveRequest, c: &Creepages) -> CreepRequest {
    CreepRequest {
        a_m: req.a_m,
        b_m: req.b_m,
        normal_n: req.normal_n,
        xi: c.xi,
        eta: c.eta,
        spin_per_m: c.phi,
        mu: req.mu,
        law: CreepLaw::Linear,
        poisson: req.poisson,
        shear_modulus_pa: req.shear_modulus_pa,
    }
}

fn creepages_at(req: &CreepCurveRequest, v: f64) -> Creepages {
    let mut c = Creepages {
        xi: req.xi,
        eta: req.eta,
        phi: req.spin_per_m,
    };
    match req.vary {
        Creepage::Xi => c.xi = v,
        Creepage::Eta => c.eta = v,
        Creepage::SpinPerM => c.phi = v,
    }
    c
}

/// Creep curves of every law of `req` (module docs).
pub fn creep_curve(req: &CreepCurveRequest) -> Result<CreepCurveReport, CreepCurveError> {
    let vary_err = |reason: String| CreepCurveError::Vary {
        creepage: req.vary,
        reason,
    };
    if !(2..=MAX_POINTS).contains(&req.count) {
        return Err(vary_err(format!(
            "{} point(s): give 2 to {MAX_POINTS} (START:STOP:COUNT)",
            req.count
        )));
    }
    if !(req.start.is_finite() && req.stop.is_finite()) || req.start == req.stop {
        return Err(vary_err(format!(
            "from {} to {}: give two different finite values (START:STOP:COUNT)",
            req.start, req.stop
        )));
    }
    if req.laws.is_empty() || req.laws.len() > MAX_LAWS {
        return Err(CreepCurveError::Laws {
            reason: format!(
                "{} law(s): give 1 to {MAX_LAWS} of linear, she, polach, fastsim, fastsim-elliptic, exact",
                req.laws.len()
            ),
        });
    }
    let names: Vec<String> = req.laws.iter().map(ToString::to_string).collect();
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(CreepCurveError::Laws {
                reason: format!("`{n}` is given twice: give each law once"),
            });
        }
    }
    let mut exact_grid = None;
    for law in &req.laws {
        if let CreepLaw::Exact(e) = law {
            e.validate().map_err(|e| CreepCurveError::Laws {
                reason: format!("exact: {e}"),
            })?;
            exact_grid = Some((e.nx, e.ny));
        }
    }
    let richardson_grid = match (req.richardson, exact_grid) {
        (false, _) => None,
        (true, None) => {
            return Err(CreepCurveError::Richardson {
                reason: "the Richardson extrapolation is the exact law's: add exact to the laws"
                    .into(),
            })
        }
        (true, Some((nx, ny))) => {
            let coarse = Exact {
                nx: nx / 2,
                ny: ny / 2,
            };
            if nx % 2 == 1 || ny % 2 == 1 || coarse.validate().is_err() {
                return Err(CreepCurveError::Richardson {
                    reason: format!(
                        "the Richardson extrapolation halves the exact grid {nx} × {ny}: give an even grid of at least 4 × 4"
                    ),
                });
            }
            Some(coarse)
        }
    };
    // Both ends of the range pass the `creep` tool's checks, hence every point between them.
    let first = creep_check(&patch_request(req, &creepages_at(req, req.start)))?;
    creep_check(&patch_request(req, &creepages_at(req, req.stop)))?;
    // μ and N are finite and non-negative here (checked above), so μN is too.
    let mu_n = req.mu * req.normal_n;
    if mu_n <= 0.0 {
        return Err(ContactToolError::Invalid {
            field: "mu*normal_n",
            value: mu_n,
            reason: "the curves are normalised by μN: give a positive friction coefficient and normal force".into(),
        }
        .into());
    }
    // The same axis-ratio bound as `creep` (its warning between 10 and 100 is `creep`'s).
    crate::contact_tools::axis_ratio_warnings(first.a_m / first.b_m).map_err(|reason| {
        ContactToolError::Invalid {
            field: "a_m/b_m",
            value: first.a_m / first.b_m,
            reason,
        }
    })?;
    let coefficients =
        creep_coefficients(first.a_m, first.b_m, first.shear_modulus_pa, req.poisson).map_err(
            |e| ContactToolError::Invalid {
                field: "a_m/b_m",
                value: first.a_m / first.b_m,
                reason: e.to_string(),
            },
        )?;
    let patch = PatchInput {
        normal_force: first.normal_n,
        a: first.a_m,
        b: first.b_m,
        coefficients,
        friction: first.mu,
        poisson_ratio: req.poisson,
    };
    let step = (req.stop - req.start) / (req.count - 1) as f64;
    let creepage: Vec<f64> = (0..req.count)
        .map(|k| {
            if k + 1 == req.count {
                req.stop
            } else {
                req.start + step * k as f64
            }
        })
        .collect();
    let point = |name: &str, fx: f64, fy: f64, mz: f64, v: f64| {
        for (quantity, x) in [("Fx", fx), ("Fy", fy), ("Mz", mz)] {
            if !x.is_finite() {
                return Err(CreepCurveError::NonFinite {
                    law: name.to_string(),
                    creepage: req.vary,
                    value: v,
                    quantity,
                });
            }
        }
        // `+ 0.0` turns a negative zero into zero (a zero force has no sign).
        Ok(CurvePoint {
            fx_n: fx + 0.0,
            fy_n: fy + 0.0,
            mz_nm: mz + 0.0,
            utilisation: fx.hypot(fy) / mu_n,
        })
    };
    let curve = |law: &CreepLaw, name: &str| -> Result<Vec<CurvePoint>, CreepCurveError> {
        creepage
            .iter()
            .map(|&v| {
                let f = law
                    .forces::<f64>(&creepages_at(req, v), &patch)
                    .map_err(|e| CreepCurveError::Law {
                        law: name.to_string(),
                        creepage: req.vary,
                        value: v,
                        message: e.to_string(),
                    })?;
                point(name, f.fx, f.fy, f.mz, v)
            })
            .collect()
    };
    let mut curves = Vec::with_capacity(req.laws.len() + 1);
    for (law, name) in req.laws.iter().zip(&names) {
        curves.push(LawCurve {
            law: name.clone(),
            points: curve(law, name)?,
        });
    }
    let exact_index = req
        .laws
        .iter()
        .position(|l| matches!(l, CreepLaw::Exact(_)));
    let mut reference = exact_index.unwrap_or(0);
    if let (Some(coarse), Some(i)) = (richardson_grid, exact_index) {
        let half = curve(&CreepLaw::Exact(coarse), "exact")?;
        let points = curves[i]
            .points
            .iter()
            .zip(&half)
            .zip(&creepage)
            .map(|((f, c), &v)| {
                let ex = |a: f64, b: f64| 2.0 * a - b;
                point(
                    RICHARDSON,
                    ex(f.fx_n, c.fx_n),
                    ex(f.fy_n, c.fy_n),
                    ex(f.mz_nm, c.mz_nm),
                    v,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        curves.push(LawCurve {
            law: RICHARDSON.into(),
            points,
        });
        reference = curves.len() - 1;
    }
    let differences = (0..curves.len())
        .filter(|&i| i != reference)
        .map(|i| {
            let (law, refc) = (&curves[i].points, &curves[reference].points);
            let mut best = LawDifference {
                law_index: i,
                max_force_difference_over_mu_n: 0.0,
                at_creepage: creepage[0],
                utilisation: law[0].utilisation,
                reference_utilisation: refc[0].utilisation,
            };
            for (k, (p, r)) in law.iter().zip(refc).enumerate() {
                let d = (p.fx_n - r.fx_n).hypot(p.fy_n - r.fy_n) / mu_n;
                if d > best.max_force_difference_over_mu_n {
                    best = LawDifference {
                        law_index: i,
                        max_force_difference_over_mu_n: d,
                        at_creepage: creepage[k],
                        utilisation: p.utilisation,
                        reference_utilisation: r.utilisation,
                    };
                }
            }
            best
        })
        .collect();
    Ok(CreepCurveReport {
        a_m: first.a_m,
        b_m: first.b_m,
        normal_n: first.normal_n,
        xi: req.xi,
        eta: req.eta,
        spin_per_m: req.spin_per_m,
        mu: req.mu,
        poisson: req.poisson,
        shear_modulus_pa: first.shear_modulus_pa,
        mu_n,
        exact_grid,
        richardson_grid: richardson_grid.map(|g| (g.nx, g.ny)),
        varied: req.vary,
        creepage,
        curves,
        reference,
        differences,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(laws: Vec<CreepLaw>) -> CreepCurveRequest {
        CreepCurveRequest {
            a_m: 3e-3,
            b_m: 6e-3,
            normal_n: 80e3,
            xi: 0.0,
            eta: 0.0,
            spin_per_m: 0.0,
            mu: 0.3,
            poisson: 0.28,
            shear_modulus_pa: 8.2e10,
            laws,
            vary: Creepage::Xi,
            start: 0.0,
            stop: 0.05,
            count: 6,
            richardson: false,
        }
    }

    /// Pure rolling gives no force under any law, and at ξ = 0.05 (about eleven times the
    /// saturation creepage μN/f33 ≈ 0.0044 of this patch) every saturating law carries μN within 2 %,
    /// the exact one on an 8 × 8 grid included (its pressure carries N exactly).
    #[test]
    fn curves_start_at_zero_and_saturate_at_mu_n() {
        let laws = vec![
            CreepLaw::ShenHedrickElkins,
            "polach".parse().unwrap(),
            "fastsim".parse().unwrap(),
            "fastsim-elliptic".parse().unwrap(),
            CreepLaw::Exact(Exact { nx: 8, ny: 8 }),
        ];
        let mut req = request(laws);
        let r = creep_curve(&req).unwrap();
        assert_eq!(r.reference_law(), "exact");
        assert_eq!(r.differences.len(), 4);
        req.richardson = true;
        let r = creep_curve(&req).unwrap();
        assert_eq!(r.reference_law(), RICHARDSON);
        assert_eq!((r.curves.len(), r.differences.len()), (6, 5));
        assert_eq!(r.richardson_grid, Some((4, 4)));
        for c in &r.curves {
            let p0 = c.points[0];
            assert_eq!((p0.fx_n, p0.fy_n, p0.mz_nm), (0.0, 0.0, 0.0), "{}", c.law);
            let u = c.points.last().unwrap().utilisation;
            assert!((u - 1.0).abs() < 0.02, "{}: utilisation {u}", c.law);
        }
    }

    /// Bad ranges and law lists are refused with the creepage or the law named.
    #[test]
    fn bad_requests_are_refused() {
        let mut r = request(vec![CreepLaw::ShenHedrickElkins]);
        r.count = 1;
        assert!(matches!(creep_curve(&r), Err(CreepCurveError::Vary { .. })));
        let mut r = request(vec![CreepLaw::ShenHedrickElkins]);
        r.stop = 2.0;
        assert!(matches!(
            creep_curve(&r),
            Err(CreepCurveError::Patch(ContactToolError::Invalid {
                field: "xi",
                ..
            }))
        ));
        let r = request(vec![CreepLaw::Linear, CreepLaw::Linear]);
        assert!(matches!(creep_curve(&r), Err(CreepCurveError::Laws { .. })));
        let mut r = request(vec![CreepLaw::Linear]);
        r.richardson = true;
        assert!(matches!(
            creep_curve(&r),
            Err(CreepCurveError::Richardson { .. })
        ));
        let mut r = request(vec![CreepLaw::Exact(Exact { nx: 6, ny: 3 })]);
        r.richardson = true;
        assert!(matches!(
            creep_curve(&r),
            Err(CreepCurveError::Richardson { .. })
        ));
        let mut r = request(vec![CreepLaw::Linear]);
        r.mu = 0.0;
        assert!(matches!(creep_curve(&r), Err(CreepCurveError::Patch(_))));
    }
}
