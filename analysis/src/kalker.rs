//! Kalker's creep coefficients recomputed by the exact rolling-contact solver next to the
//! table values railcurve uses.
//!
//! The exact values are those of
//! [`railcurve_runtime::contact::exact::rolling::linear_coefficients`]: the full-adhesion
//! (`μ = ∞`) steady rolling problem of a Hertzian patch of axis ratio `a/b` for unit
//! creepages, solved on an `n × n` grid over the ellipse's bounding box ("fine") and on an
//! `n/2 × n/2` one ("coarse"). Both are first-order accurate in the element size, so the
//! Richardson extrapolation `2 C(n) − C(n/2)` ("extrapolated") is the recomputed value; the
//! table values are Kalker's (1990, Table E.3) as transcribed in
//! [`railcurve_runtime::contact::kalker::kalker_coefficients`]. The relative difference is
//! `extrapolated / table − 1`.

use railcurve_runtime::contact::exact::rolling::linear_coefficients;
use railcurve_runtime::contact::kalker::{kalker_coefficients, G_MIN};
use serde::Serialize;

/// Default elements per side of the fine grid.
pub const DEFAULT_GRID: usize = 20;

/// Smallest axis ratio `a/b` accepted (the table's range; its reciprocal is the largest).
pub const MIN_A_OVER_B: f64 = G_MIN;

/// What to recompute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalkerRequest {
    /// Axis ratio `a/b` (`a` rolling, `b` lateral), in [0.1, 10].
    pub a_over_b: f64,
    /// Poisson's ratio, [0, 0.5).
    pub poisson: f64,
    /// Elements per side of the fine grid: even, 4 to 60 (the coarse grid has half).
    pub grid: usize,
}

/// Why the coefficients could not be recomputed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KalkerError {
    /// An input is out of range.
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// Field name (`a_over_b`, `poisson`, `grid`).
        field: &'static str,
        /// Offending value.
        value: f64,
        /// What it must be.
        reason: String,
    },
    /// The exact solver or the table failed.
    #[error("{0}")]
    Solver(String),
    /// A coefficient came out non-finite: refused, never reported.
    #[error("{coefficient} ({which}) = {value} is not finite at a/b = {a_over_b}, ν = {poisson}")]
    NonFinite {
        /// `C11`, `C22`, `C23` or `C33`.
        coefficient: &'static str,
        /// `fine`, `coarse`, `extrapolated` or `table`.
        which: &'static str,
        /// The value.
        value: f64,
        /// Axis ratio.
        a_over_b: f64,
        /// Poisson's ratio.
        poisson: f64,
    },
}

/// One coefficient, recomputed and tabulated (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CoefficientRow {
    /// `C11`, `C22`, `C23` or `C33`.
    pub name: &'static str,
    /// On the `n × n` grid.
    pub fine: f64,
    /// On the `n/2 × n/2` grid.
    pub coarse: f64,
    /// Richardson's extrapolation `2 fine − coarse`.
    pub extrapolated: f64,
    /// Kalker's table value.
    pub table: f64,
    /// `extrapolated / table − 1`.
    pub relative_difference: f64,
}

/// Everything [`kalker`] computes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KalkerReport {
    /// Axis ratio `a/b`.
    pub a_over_b: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Elements per side of the fine grid.
    pub grid: usize,
    /// Elements per side of the coarse grid.
    pub coarse_grid: usize,
    /// `C11`, `C22`, `C23`, `C33`, in that order.
    pub coefficients: Vec<CoefficientRow>,
    /// `C23` computed from the spin problem's lateral force instead (on the fine grid): it
    /// equals `C23` of the lateral problem's spin moment by reciprocity.
    pub c23_reciprocal_fine: f64,
}

/// Kalker's coefficients recomputed (module docs).
pub fn kalker(req: &KalkerRequest) -> Result<KalkerReport, KalkerError> {
    let g = req.a_over_b;
    if !(g.is_finite() && (MIN_A_OVER_B..=1.0 / MIN_A_OVER_B).contains(&g)) {
        return Err(KalkerError::Invalid {
            field: "a_over_b",
            value: g,
            reason: format!(
                "the axis ratio must lie in [{MIN_A_OVER_B}, {}] (the range of Kalker's table)",
                1.0 / MIN_A_OVER_B
            ),
        });
    }
    if !(req.poisson.is_finite() && (0.0..0.5).contains(&req.poisson)) {
        return Err(KalkerError::Invalid {
            field: "poisson",
            value: req.poisson,
            reason: "Poisson's ratio must lie in [0, 0.5) (steel: 0.28–0.30)".into(),
        });
    }
    if !(4..=60).contains(&req.grid) || req.grid % 2 == 1 {
        return Err(KalkerError::Invalid {
            field: "grid",
            value: req.grid as f64,
            reason: "give an even number of elements per side from 4 to 60 (default 20)".into(),
        });
    }
    let lc = linear_coefficients(g, req.poisson, req.grid)
        .map_err(|e| KalkerError::Solver(format!("exact solver: {e}")))?;
    let table = kalker_coefficients(g, req.poisson)
        .map_err(|e| KalkerError::Solver(format!("Kalker's table: {e}")))?;
    let (f, c, e) = (lc.fine, lc.coarse, lc.extrapolated);
    let rows = [
        ("C11", f.c11, c.c11, e.c11, table.c11),
        ("C22", f.c22, c.c22, e.c22, table.c22),
        ("C23", f.c23, c.c23, e.c23, table.c23),
        ("C33", f.c33, c.c33, e.c33, table.c33),
    ];
    let mut coefficients = Vec::with_capacity(4);
    for (name, fine, coarse, extrapolated, tab) in rows {
        for (which, value) in [
            ("fine", fine),
            ("coarse", coarse),
            ("extrapolated", extrapolated),
            ("table", tab),
        ] {
            if !value.is_finite() {
                return Err(KalkerError::NonFinite {
                    coefficient: name,
                    which,
                    value,
                    a_over_b: g,
                    poisson: req.poisson,
                });
            }
        }
        coefficients.push(CoefficientRow {
            name,
            fine,
            coarse,
            extrapolated,
            table: tab,
            relative_difference: extrapolated / tab - 1.0,
        });
    }
    Ok(KalkerReport {
        a_over_b: g,
        poisson: req.poisson,
        grid: req.grid,
        coarse_grid: req.grid / 2,
        coefficients,
        c23_reciprocal_fine: f.c23_reciprocal,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a small grid pair (8 and 4 elements per side) at a/b = 1, ν = 0.25 the extrapolated
    /// coefficients are already within 10 % of Kalker's table (the 1 % agreement needs 20 × 20,
    /// see the exact module's tests), and the rows come in the order C11, C22, C23, C33.
    #[test]
    fn small_grid_is_near_the_table() {
        let r = kalker(&KalkerRequest {
            a_over_b: 1.0,
            poisson: 0.25,
            grid: 8,
        })
        .unwrap();
        let names: Vec<_> = r.coefficients.iter().map(|c| c.name).collect();
        assert_eq!(names, ["C11", "C22", "C23", "C33"]);
        for c in &r.coefficients {
            assert!(c.relative_difference.abs() < 0.1, "{c:?}");
        }
    }

    /// Inputs outside the table, Poisson's ratio 0.5 and odd grids are refused by field.
    #[test]
    fn bad_inputs_are_refused() {
        let bad = |a_over_b, poisson, grid| match kalker(&KalkerRequest {
            a_over_b,
            poisson,
            grid,
        }) {
            Err(KalkerError::Invalid { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        assert_eq!(bad(0.05, 0.25, 8), "a_over_b");
        assert_eq!(bad(f64::NAN, 0.25, 8), "a_over_b");
        assert_eq!(bad(1.0, 0.5, 8), "poisson");
        assert_eq!(bad(1.0, 0.25, 7), "grid");
        assert_eq!(bad(1.0, 0.25, 62), "grid");
    }
}
