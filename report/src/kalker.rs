//! The text printed by `railcurve kalker`: Kalker's coefficients recomputed by the exact solver
//! on two grids and extrapolated, next to the table values.

use railcurve::kalker::KalkerReport;
use std::fmt::Write as _;

/// The human-readable table.
pub fn text(r: &KalkerReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Kalker's creep coefficients (dimensionless), a/b = {}, ν = {}",
        r.a_over_b, r.poisson
    );
    let _ = writeln!(
        s,
        "{:<5} {:>12} {:>12} {:>14} {:>10} {:>11}",
        "",
        format!("{0}×{0}", r.grid),
        format!("{0}×{0}", r.coarse_grid),
        "extrapolated",
        "table",
        "difference"
    );
    for c in &r.coefficients {
        let _ = writeln!(
            s,
            "{:<5} {:>12.4} {:>12.4} {:>14.4} {:>10.4} {:>10.2} %",
            c.name,
            c.fine,
            c.coarse,
            c.extrapolated,
            c.table,
            100.0 * c.relative_difference
        );
    }
    let _ = writeln!(
        s,
        "\nThe exact values solve Kalker's exact theory (full adhesion, unit creepages) on an \
         {0}×{0} and an {1}×{1} grid; both are first-order discretisations, and \"extrapolated\" \
         is their Richardson extrapolation 2 C({0}) − C({1}). \"table\" is Kalker (1990, \
         Table E.3); difference = extrapolated/table − 1. C23 by reciprocity on the {0}×{0} \
         grid: {2:.4}.",
        r.grid, r.coarse_grid, r.c23_reciprocal_fine
    );
    s
}
