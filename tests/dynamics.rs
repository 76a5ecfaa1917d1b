//! The fast paths of dynamic curve entry against the reference ones, on the seed's baseline
//! entry at 45 ft/s (`tests/support/curve_entry.rs`): the `n × n` Schur-complement stage solve
//! of Rodas3 against the dense `2n × 2n` one on the full vehicle, and the error weights proposed
//! for the driver against the driver's own.

#[path = "support/curve_entry.rs"]
mod curve_entry;

use curve_entry::{case, driver, recommended, run};
use railcurve::runtime::integrate::{AdaptiveSettings, LinearSolve};

/// The Schur complement `α² M − α ∂f/∂q̇ − ∂f/∂q` solves the same linear system as the dense
/// iteration matrix `I/(hγ) − J`, so on the full vehicle (21 DOFs, four wheel/rail contacts,
/// secondary-yaw breakaway, flange contact) the two paths differ by rounding only (the stage
/// solves agree to 1e-12, `runtime/src/integrate/linalg.rs`). Rounding can tip an
/// accept/reject decision, and the step sequences then part by about the local error: the
/// peaks must agree to the task's 1e-4 relative (measured 1.5e-5, the size of either run's
/// error against an `rtol 1e-9` reference) and the step counts to 5 %.
#[test]
fn schur_stage_solve_matches_the_dense_one_on_the_vehicle() {
    let c = case("vehicle-conventional");
    let fast = run(&c, &recommended(&c));
    let dense = run(
        &c,
        &AdaptiveSettings {
            linear_solve: LinearSolve::Dense,
            ..recommended(&c)
        },
    );
    assert!(fast.status.is_completed(), "{}", fast.status);
    assert!(dense.status.is_completed(), "{}", dense.status);
    let e = fast.peak_error(&dense);
    assert!(
        e < 1e-4,
        "peaks {} / {} N vs {} / {} N",
        fast.peak_force_n,
        fast.peak_work_n,
        dense.peak_force_n,
        dense.peak_work_n
    );
    let (a, b) = (fast.statistics.steps as f64, dense.statistics.steps as f64);
    assert!((a - b).abs() <= 0.05 * b, "{a} vs {b} steps");
}

/// The proposed error weights (`atol` 1e-7 on positions, 1e-4 on rates, `max_step` 0.05 s)
/// against the driver's (1e-8 on everything, 0.02 s) on the truck with half carbody: the peak
/// leading-outer-wheel force and flanging-wheel work agree to 1e-4 relative (measured 5e-6;
/// against an `rtol 1e-9` reference both are within 1.3e-5, `benches/dynamics.rs`), with a
/// quarter of the steps or fewer (measured 307 against 2192).
#[test]
fn proposed_error_weights_keep_the_peaks_with_far_fewer_steps() {
    let c = case("conventional");
    let fast = run(&c, &recommended(&c));
    let slow = run(&c, &driver());
    assert!(fast.status.is_completed(), "{}", fast.status);
    assert!(slow.status.is_completed(), "{}", slow.status);
    let e = fast.peak_error(&slow);
    assert!(e < 1e-4, "peak deviation {e:e}");
    assert!(
        4 * fast.statistics.steps <= slow.statistics.steps,
        "{} vs {}",
        fast.statistics,
        slow.statistics
    );
}
