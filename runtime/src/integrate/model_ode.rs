//! A [`Model`] in first-order form `x = (q, q̇)`, `ẋ = (q̇, M⁻¹ f(q, q̇, u(t)))`.

use super::{OdeError, OdeSystem};
use crate::track::TrackError;
use crate::{EvalError, Model};
use nalgebra::{DMatrix, Dyn, LU};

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
/// factorised once ([`OdeSystem::mass_factorisations`] counts factorisations).
pub struct ModelOde<'m, M: Model + ?Sized, U: FnMut(f64, &mut [f64]) -> Result<(), TrackError>> {
    model: &'m M,
    inputs: U,
    n: usize,
    u: Vec<f64>,
    mass: Vec<f64>,
    cached: Option<(Vec<f64>, LU<f64, Dyn, Dyn>)>,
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
            mass: vec![0.0; n * n],
            cached: None,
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
        let same = matches!(&self.cached, Some((m, _)) if m == &self.mass);
        if !same {
            let n = self.n;
            let m = DMatrix::from_row_slice(n, n, &self.mass);
            self.factorisations += 1;
            let lu = m.lu();
            let diag = lu.u().diagonal().map(f64::abs);
            if diag.min().is_nan() || diag.min() <= MASS_SINGULAR_RATIO * diag.max() {
                self.cached = None;
                return Err(OdeError::SingularMass);
            }
            self.cached = Some((self.mass.clone(), lu));
        }
        Ok(())
    }

    fn lu(&self) -> Result<&LU<f64, Dyn, Dyn>, OdeError> {
        self.cached
            .as_ref()
            .map(|(_, lu)| lu)
            .ok_or(OdeError::SingularMass)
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
        self.model.forces(q, qd, &self.u, &mut self.f)?;
        let rhs = nalgebra::DVector::from_column_slice(&self.f);
        let acc = self.lu()?.solve(&rhs).ok_or(OdeError::SingularMass)?;
        dxdt[..n].copy_from_slice(qd);
        dxdt[n..].copy_from_slice(acc.as_slice());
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
        let lu = self.lu()?;
        let rhs = nalgebra::DVector::from_column_slice(&self.f);
        let acc = lu.solve(&rhs).ok_or(OdeError::SingularMass)?;
        let kq = lu
            .solve(&DMatrix::from_row_slice(n, n, &self.dfdq))
            .ok_or(OdeError::SingularMass)?;
        let kv = lu
            .solve(&DMatrix::from_row_slice(n, n, &self.dfdqd))
            .ok_or(OdeError::SingularMass)?;
        dxdt[..n].copy_from_slice(qd);
        dxdt[n..].copy_from_slice(acc.as_slice());
        jac.fill(0.0);
        for i in 0..n {
            jac[(i, n + i)] = 1.0;
            for j in 0..n {
                jac[(n + i, j)] = kq[(i, j)];
                jac[(n + i, n + j)] = kv[(i, j)];
            }
        }
        Ok(())
    }

    fn mass_factorisations(&self) -> usize {
        self.factorisations
    }
}
