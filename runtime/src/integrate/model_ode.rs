//! A [`Model`] in first-order form `x = (q, q̇)`, `ẋ = (q̇, M⁻¹ f(q, q̇, u(t)))`.

use super::linalg::DenseLu;
use super::{OdeError, OdeSystem, SecondOrderJacobian};
use crate::track::TrackError;
use crate::{EvalError, Model};
use nalgebra::DMatrix;

/// Pivot-ratio threshold below which the mass matrix counts as singular: a rigid-body mass
/// matrix is symmetric positive definite, so a ratio near machine precision means a missing
/// inertia, not a legitimately ill-conditioned model.
const MASS_SINGULAR_RATIO: f64 = 1e-14;

/// A model driven by inputs `u(t)` from a closure, as an [`OdeSystem`] of dimension `2n`.
///
/// The closure may fail (a body beyond the end of the route, an irregularity queried outside
/// its range): the error ends the integration with [`super::IntegrationStatus::InputFailed`].
///
/// The mass matrix is recomputed at every evaluation and compared bit for bit with the last
/// factorised one; the LU factors are reused when it is unchanged, so constant mass matrices are
/// factorised once ([`OdeSystem::mass_factorisations`] counts factorisations). Evaluations
/// allocate nothing: the factors and work vectors are kept.
///
/// It is a second-order system ([`OdeSystem::second_order`]): the Rosenbrock methods receive
/// `M`, `∂f/∂q`, `∂f/∂q̇` and solve their stage equations on `n × n` matrices.
pub struct ModelOde<'m, M: Model + ?Sized, U: FnMut(f64, &mut [f64]) -> Result<(), TrackError>> {
    model: &'m M,
    inputs: U,
    n: usize,
    u: Vec<f64>,
    u_later: Vec<f64>,
    mass: Vec<f64>,
    /// The mass matrix whose factors are in `lu` (valid when `factored`).
    factored_mass: Vec<f64>,
    factored: bool,
    lu: DenseLu,
    work: Vec<f64>,
    factorisations: usize,
    f: Vec<f64>,
    dfdq: Vec<f64>,
    dfdqd: Vec<f64>,
}

impl<'m, M: Model + ?Sized, U: FnMut(f64, &mut [f64]) -> Result<(), TrackError>>
    ModelOde<'m, M, U>
{
    /// Wrap `model`; `inputs(t, u)` must fill the input vector `u` (length
    /// `model.info().n_inputs()`) at time `t`, or say why it cannot.
    pub fn new(model: &'m M, inputs: U) -> Self {
        let n = model.info().n_dof();
        Self {
            model,
            inputs,
            n,
            u: vec![0.0; model.info().n_inputs()],
            u_later: vec![0.0; model.info().n_inputs()],
            mass: vec![0.0; n * n],
            factored_mass: vec![0.0; n * n],
            factored: false,
            lu: DenseLu::new(n),
            work: vec![0.0; n],
            factorisations: 0,
            f: vec![0.0; n],
            dfdq: vec![0.0; n * n],
            dfdqd: vec![0.0; n * n],
        }
    }

    /// The first-order state `(q, q̇)` from positions and rates (each of length `n`).
    pub fn state(&self, q: &[f64], qd: &[f64]) -> Result<Vec<f64>, EvalError> {
        for (what, v) in [("q", q), ("qd", qd)] {
            if v.len() != self.n {
                return Err(EvalError::Dimension {
                    what,
                    expected: self.n,
                    found: v.len(),
                });
            }
        }
        Ok(q.iter().chain(qd).copied().collect())
    }

    fn check_len(&self, x: &[f64]) -> Result<(), OdeError> {
        if x.len() == 2 * self.n {
            Ok(())
        } else {
            Err(EvalError::Dimension {
                what: "x",
                expected: 2 * self.n,
                found: x.len(),
            }
            .into())
        }
    }

    /// Inputs at `t`, and the LU factors of `M(q, u(t))` (reused if `M` is unchanged).
    fn prepare(&mut self, t: f64, q: &[f64]) -> Result<(), OdeError> {
        (self.inputs)(t, &mut self.u).map_err(|error| OdeError::Inputs { t, error })?;
        self.model.mass_matrix(q, &self.u, &mut self.mass)?;
        if let Some(index) = self.mass.iter().position(|v| !v.is_finite()) {
            return Err(EvalError::NotFinite {
                what: "mass_matrix",
                index,
            }
            .into());
        }
        let same = self.factored && self.factored_mass == self.mass;
        if !same {
            self.factorisations += 1;
            self.lu.matrix_mut().copy_from_slice(&self.mass);
            let ratio = self.lu.factor();
            if ratio.is_nan() || ratio <= MASS_SINGULAR_RATIO {
                self.factored = false;
                return Err(OdeError::SingularMass);
            }
            self.factored_mass.copy_from_slice(&self.mass);
            self.factored = true;
        }
        Ok(())
    }

    /// `M⁻¹ v` in place with the factors of [`Self::prepare`].
    fn mass_solve(&mut self, v: &mut [f64]) {
        self.lu.solve(v, &mut self.work);
    }
}

impl<M: Model + ?Sized, U: FnMut(f64, &mut [f64]) -> Result<(), TrackError>> OdeSystem
    for ModelOde<'_, M, U>
{
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn rhs(&mut self, t: f64, x: &[f64], dxdt: &mut [f64]) -> Result<(), OdeError> {
        self.check_len(x)?;
        let n = self.n;
        let (q, qd) = x.split_at(n);
        self.prepare(t, q)?;
        let (vel, acc) = dxdt.split_at_mut(n);
        self.model.forces(q, qd, &self.u, acc)?;
        self.mass_solve(acc);
        vel.copy_from_slice(qd);
        Ok(())
    }

    fn jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dxdt: &mut [f64],
        jac: &mut DMatrix<f64>,
    ) -> Result<(), OdeError> {
        self.check_len(x)?;
        let n = self.n;
        let (q, qd) = x.split_at(n);
        self.prepare(t, q)?;
        self.model
            .jacobians(q, qd, &self.u, &mut self.f, &mut self.dfdq, &mut self.dfdqd)?;
        let (vel, acc) = dxdt.split_at_mut(n);
        acc.copy_from_slice(&self.f);
        self.mass_solve(acc);
        vel.copy_from_slice(qd);
        jac.fill(0.0);
        // The lower blocks M⁻¹ ∂f/∂q and M⁻¹ ∂f/∂q̇, one column at a time.
        let mut col = vec![0.0; n];
        for (src, off) in [(0, 0), (1, n)] {
            for j in 0..n {
                let d = if src == 0 { &self.dfdq } else { &self.dfdqd };
                for i in 0..n {
                    col[i] = d[i * n + j];
                }
                self.mass_solve(&mut col);
                for i in 0..n {
                    jac[(n + i, off + j)] = col[i];
                }
            }
        }
        for i in 0..n {
            jac[(i, n + i)] = 1.0;
        }
        Ok(())
    }

    /// `∂F/∂t = 0` without evaluating the model when the inputs at `t + dt` equal those at `t`
    /// bit for bit (the model depends on time only through them); the forward difference
    /// otherwise.
    fn time_derivative(
        &mut self,
        t: f64,
        x: &[f64],
        f: &[f64],
        dt: f64,
        ft: &mut [f64],
    ) -> Result<usize, OdeError> {
        (self.inputs)(t, &mut self.u).map_err(|error| OdeError::Inputs { t, error })?;
        let later = t + dt;
        (self.inputs)(later, &mut self.u_later)
            .map_err(|error| OdeError::Inputs { t: later, error })?;
        if self.u == self.u_later {
            ft.fill(0.0);
            return Ok(0);
        }
        self.rhs(later, x, ft)?;
        for (d, f) in ft.iter_mut().zip(f) {
            *d = (*d - f) / dt;
        }
        Ok(1)
    }

    fn second_order(&self) -> Option<usize> {
        Some(self.n)
    }

    fn second_order_jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dxdt: &mut [f64],
        blocks: &mut SecondOrderJacobian,
    ) -> Result<(), OdeError> {
        self.check_len(x)?;
        let n = self.n;
        let (q, qd) = x.split_at(n);
        self.prepare(t, q)?;
        let (vel, acc) = dxdt.split_at_mut(n);
        self.model
            .jacobians(q, qd, &self.u, acc, &mut blocks.dfdq, &mut blocks.dfdqd)?;
        self.mass_solve(acc);
        vel.copy_from_slice(qd);
        blocks.mass.copy_from_slice(&self.mass);
        Ok(())
    }

    fn mass_factorisations(&self) -> usize {
        self.factorisations
    }
}
