//! External blocks: runtime functions, with supplied derivatives, that generated equations call.
//!
//! The compiler treats an external block as an opaque vector function `y = f(x)` with a fixed
//! number of inputs and outputs. Generated code gathers the inputs (expressions of the DOFs, their
//! rates, parameters and track inputs), calls [`ExternalBlock::eval`] once per evaluation, and uses
//! the outputs as ordinary sub-expressions. Jacobians of the equations of motion are assembled by
//! the chain rule from the block's own Jacobian `∂y/∂x`, so a block that supplies exact derivatives
//! yields exact model Jacobians.
//!
//! The wheel/rail contact is the main block; its input and output layout is fixed in
//! [`crate::contact::block`] and mirrored by the compiler's `contact` construct.

use std::fmt;

/// Why an external block could not be evaluated. Solvers turn this into a status, never a panic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BlockError {
    /// An input lies outside the range the block was prepared for (for example a lateral
    /// excursion beyond the contact table).
    #[error("{block}: input `{input}` = {value} is outside the valid range [{min}, {max}]")]
    OutOfRange {
        /// Block name.
        block: String,
        /// Input name.
        input: &'static str,
        /// Offending value.
        value: f64,
        /// Lower bound of the valid range.
        min: f64,
        /// Upper bound of the valid range.
        max: f64,
    },
    /// A wheel's vertical load came out negative: the case is well posed, but that wheel would
    /// lift (the load transfer from cant deficiency, lateral forces or traction exceeds its
    /// static share).
    #[error(
        "{block}: the {side} wheel is unloaded (its vertical load would be negative, {kn:.2} kN): the load transfer from cant deficiency or lateral forces exceeds its share of the axle load; lower the speed (or the cant deficiency) or raise the superelevation",
        kn = load / 1e3
    )]
    WheelUnloaded {
        /// Block name.
        block: String,
        /// `left` or `right`.
        side: &'static str,
        /// The (negative) vertical load, N.
        load: f64,
    },
    /// An input was NaN or infinite.
    #[error("{block}: input `{input}` is not finite ({value})")]
    NotFinite {
        /// Block name.
        block: String,
        /// Input name.
        input: &'static str,
        /// Offending value.
        value: f64,
    },
    /// The block could not produce a result for another reason.
    #[error("{block}: {reason}")]
    Failed {
        /// Block name.
        block: String,
        /// Human-readable reason.
        reason: String,
    },
}

/// A vector function with supplied derivatives, called from generated model code.
pub trait ExternalBlock: Send + Sync {
    /// Short name used in messages (e.g. `wheel_rail[lead]`).
    fn name(&self) -> &str;
    /// Number of inputs.
    fn n_inputs(&self) -> usize;
    /// Number of outputs.
    fn n_outputs(&self) -> usize;
    /// Evaluate the outputs `y` (length `n_outputs`) at the inputs `x` (length `n_inputs`), and,
    /// when `jac` is given, the Jacobian `∂y_k/∂x_j` stored row-major at `jac[k * n_inputs + j]`.
    fn eval(&self, x: &[f64], y: &mut [f64], jac: Option<&mut [f64]>) -> Result<(), BlockError>;

    /// As [`ExternalBlock::eval`] with the Jacobian, for a caller that reads only the Jacobian
    /// columns `j` with `columns[j]` set (`columns.len() == n_inputs`): generated code passes the
    /// inputs whose derivatives its chain rule uses (those that depend on the unknowns being
    /// differentiated), so a block can skip the others' derivatives. The outputs and the
    /// requested columns must equal those of `eval`; the other columns may hold anything (the
    /// wheel/rail block writes zeros). The default computes the whole Jacobian.
    fn eval_columns(
        &self,
        x: &[f64],
        y: &mut [f64],
        jac: &mut [f64],
        columns: &[bool],
    ) -> Result<(), BlockError> {
        let _ = columns;
        self.eval(x, y, Some(jac))
    }
}

impl fmt::Debug for dyn ExternalBlock {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "ExternalBlock({})", self.name())
    }
}

/// A block given by closures, for tests and simple user-supplied functions.
pub struct FnBlock<F>
where
    F: Fn(&[f64], &mut [f64], Option<&mut [f64]>) -> Result<(), BlockError> + Send + Sync,
{
    name: String,
    n_in: usize,
    n_out: usize,
    f: F,
}

impl<F> FnBlock<F>
where
    F: Fn(&[f64], &mut [f64], Option<&mut [f64]>) -> Result<(), BlockError> + Send + Sync,
{
    /// Wrap a closure as a block with `n_in` inputs and `n_out` outputs.
    pub fn new(name: impl Into<String>, n_in: usize, n_out: usize, f: F) -> Self {
        Self {
            name: name.into(),
            n_in,
            n_out,
            f,
        }
    }
}

impl<F> ExternalBlock for FnBlock<F>
where
    F: Fn(&[f64], &mut [f64], Option<&mut [f64]>) -> Result<(), BlockError> + Send + Sync,
{
    fn name(&self) -> &str {
        &self.name
    }
    fn n_inputs(&self) -> usize {
        self.n_in
    }
    fn n_outputs(&self) -> usize {
        self.n_out
    }
    fn eval(&self, x: &[f64], y: &mut [f64], jac: Option<&mut [f64]>) -> Result<(), BlockError> {
        (self.f)(x, y, jac)
    }
}
