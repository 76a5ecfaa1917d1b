//! Steady-state (constant speed, curvature and cant) equilibrium of a [`Model`].
//!
//! The unknown `z` holds the positions of the ordinary DOFs and the *rates* of the cyclic spin
//! DOFs (see [`Model::steady_residual`]); the residual is `r(z) = f(q, q̇, u)` in the model's
//! force and moment units, and its exact Jacobian is [`Model::steady_jacobian`]. Supply
//! characteristic forces in [`NewtonSettings::residual_scale`] and characteristic displacements
//! in [`NewtonSettings::unknown_scale`] so that the scaled tolerance means the same for every
//! equation.

use super::{newton, NewtonReport, NewtonSettings, NewtonWorkspace, Problem, SolveError};
use crate::{EvalError, Model};

/// A [`Model`]'s steady-state equations at fixed inputs `u`, as a [`Problem`].
pub struct SteadyProblem<'m, M: Model + ?Sized> {
    model: &'m M,
    u: Vec<f64>,
}

impl<'m, M: Model + ?Sized> SteadyProblem<'m, M> {
    /// The steady problem of `model` at inputs `u` (length `info().n_inputs()`).
    pub fn new(model: &'m M, u: &[f64]) -> Result<Self, SolveError> {
        let expected = model.info().n_inputs();
        if u.len() != expected {
            return Err(SolveError::Dimension {
                what: "u",
                expected,
                found: u.len(),
            });
        }
        if let Some(index) = u.iter().position(|v| !v.is_finite()) {
            return Err(SolveError::InvalidSetting {
                name: "u",
                value: u[index],
                reason: "inputs must be finite",
            });
        }
        Ok(Self {
            model,
            u: u.to_vec(),
        })
    }

    /// Replace the inputs (same length).
    pub fn set_inputs(&mut self, u: &[f64]) -> Result<(), SolveError> {
        if u.len() != self.u.len() {
            return Err(SolveError::Dimension {
                what: "u",
                expected: self.u.len(),
                found: u.len(),
            });
        }
        self.u.copy_from_slice(u);
        Ok(())
    }
}

impl<M: Model + ?Sized> Problem for SteadyProblem<'_, M> {
    fn dim(&self) -> usize {
        self.model.info().n_dof()
    }

    fn residual(&mut self, x: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        self.model.steady_residual(x, &self.u, r)
    }

    /// The model's row-major `∂r/∂z`, written straight into the solver's storage.
    fn jacobian(&mut self, x: &[f64], r: &mut [f64], jac: &mut [f64]) -> Result<(), EvalError> {
        self.model.steady_jacobian(x, &self.u, r, jac)
    }

    /// The pattern of `∂r/∂z`: column `j` is that of `∂f/∂q̇` for a cyclic (spin) DOF, whose
    /// unknown is its rate, and of `∂f/∂q` otherwise ([`crate::ModelInfo::dfdq_pattern`],
    /// [`crate::ModelInfo::dfdqd_pattern`]).
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        let info = self.model.info();
        let cyclic = |j: usize| info.dofs.get(j).is_some_and(|d| d.kind.is_cyclic());
        let pattern = info
            .dfdq_pattern
            .iter()
            .filter(|&&(_, j)| !cyclic(j))
            .chain(info.dfdqd_pattern.iter().filter(|&&(_, j)| cyclic(j)))
            .copied()
            .collect();
        Some(pattern)
    }
}

/// Solve the steady-state equations of `model` at inputs `u` from the guess `z0` (in this
/// thread's [`NewtonWorkspace`], see [`newton::solve`]).
pub fn steady<M: Model + ?Sized>(
    model: &M,
    z0: &[f64],
    u: &[f64],
    settings: &NewtonSettings,
) -> Result<NewtonReport, SolveError> {
    let mut problem = SteadyProblem::new(model, u)?;
    newton::solve(&mut problem, z0, settings)
}

/// [`steady()`] in the caller's workspace ([`newton::solve_with`]).
pub fn steady_with<M: Model + ?Sized>(
    model: &M,
    z0: &[f64],
    u: &[f64],
    settings: &NewtonSettings,
    ws: &mut NewtonWorkspace,
) -> Result<NewtonReport, SolveError> {
    let mut problem = SteadyProblem::new(model, u)?;
    newton::solve_with(&mut problem, z0, settings, ws)
}
