//! # railcurve-runtime
//!
//! The numeric half of railcurve. Generated models (from `railcurve-codegen`, through the
//! `railcurve-model-dsl` proc-macro or the run-time interpreter) implement [`Model`]; everything
//! here works on any `Model`:
//!
//! * [`external`]: the *external block* interface through which generated equations call runtime
//!   functions with supplied derivatives (the wheel/rail contact is one);
//! * [`contact`]: wheel/rail contact mechanics (profiles, contact geometry tables, Hertz, Kalker,
//!   creep laws, contact work);
//! * [`solve`]: Newton–Raphson with steepest-descent blending (dogleg trust region) and
//!   continuation;
//! * [`integrate`]: ODE integrators for dynamic curving;
//! * [`stability`]: linearisation, eigen analysis and critical speed.
//!
//! ## Conventions (used everywhere in railcurve)
//!
//! SI units inside. Axes of every track frame: `x` forward along the track, `y` lateral, positive
//! to the **left**, `z` up. Curvature `κ > 0` is a curve to the **right**, so for `κ > 0` the
//! outer rail is the left rail and `+y` points outward. Yaw `ψ` is positive when the nose turns
//! toward `+y` (outward for `κ > 0`); roll is positive about `+x` (left side up); superelevation
//! `φ_se > 0` raises the left (outer, for `κ > 0`) rail. Each body is described in the track frame
//! at its own longitudinal position (see `docs/formulation.md` and `docs/dsl.md`).
//!
//! This crate never depends on `railcurve-codegen`.

pub mod contact;
pub mod external;
pub mod integrate;
pub mod model;
pub mod solve;
pub mod stability;
pub mod track;

pub use external::{BlockError, ExternalBlock};
pub use model::{
    BodyInfo, BoundSide, DofInfo, DofKind, EvalError, ExternalSlot, InputSlot, Model, ModelInfo,
    ParamBound, ParamBounds, ParamInfo,
};

/// Standard gravity, m/s² (CGPM 1901).
pub const GRAVITY: f64 = 9.80665;

/// Serialise a value by its `Display` text (for error fields of serialisable statuses).
pub fn serialize_display<T: std::fmt::Display, S: serde::Serializer>(
    value: &T,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    serializer.collect_str(value)
}

/// Items used by generated code; not part of the public API.
#[doc(hidden)]
pub mod __private {
    pub use serde;

    /// `sign(x)`: −1, 0 or 1.
    #[inline]
    pub fn sign(x: f64) -> f64 {
        if x > 0.0 {
            1.0
        } else if x < 0.0 {
            -1.0
        } else {
            0.0
        }
    }

    /// Heaviside step: 1 for `x > 0`, else 0.
    #[inline]
    pub fn step(x: f64) -> f64 {
        if x > 0.0 {
            1.0
        } else {
            0.0
        }
    }

    fn segment(xs: &[f64], v: f64) -> usize {
        let n = xs.len();
        match xs.partition_point(|&xi| xi <= v) {
            0 => 0,
            k if k >= n => n - 2,
            k => k - 1,
        }
    }

    /// Piecewise-linear table value with linear extrapolation (`xs` strictly increasing, ≥ 2
    /// points; checked by the compiler).
    #[inline]
    pub fn table_value(xs: &[f64], ys: &[f64], v: f64) -> f64 {
        let k = segment(xs, v);
        ys[k] + table_slope(xs, ys, v) * (v - xs[k])
    }

    /// Slope of the piecewise-linear table at `v`.
    #[inline]
    pub fn table_slope(xs: &[f64], ys: &[f64], v: f64) -> f64 {
        let k = segment(xs, v);
        (ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k])
    }
}
