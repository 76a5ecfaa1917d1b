//! Hand-coded [`Model`]s for the unit tests of `solve`, `integrate` and `stability`.
//!
//! [`LinearModel`] has equations of motion
//!
//! ```text
//!     M q̈ = p(u) − K(u) q − C(u) q̇ − k₃ ⊙ q³
//! ```
//!
//! (element-wise cubic hardening `k₃`), with exact Jacobians `∂f/∂q = −K − diag(3 k₃ q²)` and
//! `∂f/∂q̇ = −C`. The constructors build the mass–spring–damper, the 2-DOF coupled oscillator and
//! the linear single wheelset used by the tests.

use crate::{DofInfo, DofKind, EvalError, ExternalBlock, InputSlot, Model, ModelInfo};

type MatFn = Box<dyn Fn(&[f64]) -> Vec<f64> + Send + Sync>;

/// `M q̈ = p(u) − K(u) q − C(u) q̇ − k₃ ⊙ q³` with constant `M` (row-major matrices).
pub(crate) struct LinearModel {
    info: ModelInfo,
    mass: Vec<f64>,
    stiffness: MatFn,
    damping: MatFn,
    load: MatFn,
    cubic: Vec<f64>,
}

fn info(name: &str, dofs: &[(&str, DofKind)], inputs: Vec<InputSlot>) -> ModelInfo {
    let n = dofs.len();
    let all: Vec<(usize, usize)> = (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).collect();
    ModelInfo {
        name: name.into(),
        doc: "unit-test model".into(),
        bodies: Vec::new(),
        dofs: dofs
            .iter()
            .map(|(name, kind)| DofInfo {
                name: (*name).into(),
                body: 0,
                kind: *kind,
            })
            .collect(),
        inputs,
        params: Vec::new(),
        externals: Vec::new(),
        dfdq_pattern: all.clone(),
        dfdqd_pattern: all,
        breakaways: Vec::new(),
    }
}

impl LinearModel {
    /// Single DOF `m ẍ + c ẋ + k x + k₃ x³ = p`, input `u = [p]` (a user force, N).
    pub(crate) fn oscillator(m: f64, c: f64, k: f64, k3: f64) -> Self {
        let force = InputSlot::User {
            name: "p".into(),
            dim: [1, 1, -2],
        };
        Self {
            info: info("msd", &[("mass.y", DofKind::Lateral)], vec![force]),
            mass: vec![m],
            stiffness: Box::new(move |_| vec![k]),
            damping: Box::new(move |_| vec![c]),
            load: Box::new(|u| vec![u[0]]),
            cubic: vec![k3],
        }
    }

    /// Two equal masses `m`, each tied to ground by `k`, coupled by `kc`; no damping, no input.
    pub(crate) fn coupled(m: f64, k: f64, kc: f64) -> Self {
        let dofs = [("m1.y", DofKind::Lateral), ("m2.y", DofKind::Lateral)];
        Self {
            info: info("coupled", &dofs, Vec::new()),
            mass: vec![m, 0.0, 0.0, m],
            stiffness: Box::new(move |_| vec![k + kc, -kc, -kc, k + kc]),
            damping: Box::new(|_| vec![0.0; 4]),
            load: Box::new(|_| vec![0.0; 2]),
            cubic: vec![0.0; 2],
        }
    }

    /// Linear single wheelset with DOFs `(y, ψ)`, input `u = [V]`:
    /// `m ÿ + (2f/V) ẏ − 2f ψ + k_y y = 0`,
    /// `I ψ̈ + (2f l₀²/V) ψ̇ + (2f l₀ λ/r₀) y + k_ψ ψ = 0`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn wheelset(
        m: f64,
        inertia: f64,
        f: f64,
        l0: f64,
        r0: f64,
        conicity: f64,
        ky: f64,
        kpsi: f64,
    ) -> Self {
        let dofs = [("ws.y", DofKind::Lateral), ("ws.yaw", DofKind::Yaw)];
        Self {
            info: info("wheelset", &dofs, vec![InputSlot::Speed]),
            mass: vec![m, 0.0, 0.0, inertia],
            stiffness: Box::new(move |_| vec![ky, -2.0 * f, 2.0 * f * l0 * conicity / r0, kpsi]),
            damping: Box::new(move |u| {
                let v = u[0];
                vec![2.0 * f / v, 0.0, 0.0, 2.0 * f * l0 * l0 / v]
            }),
            load: Box::new(|_| vec![0.0; 2]),
            cubic: vec![0.0; 2],
        }
    }

    /// The same model with inertial coupling: every off-diagonal mass entry set to
    /// `c √(mᵢᵢ mⱼⱼ)` (`|c| < 1/(n−1)` keeps `M` positive definite).
    pub(crate) fn with_mass_coupling(mut self, c: f64) -> Self {
        let n = self.info.dofs.len();
        for i in 0..n {
            for j in 0..n {
                if i != j {
                    self.mass[i * n + j] = c * (self.mass[i * n + i] * self.mass[j * n + j]).sqrt();
                }
            }
        }
        self
    }

    /// The wheelset of [`LinearModel::wheelset`] plus a third, unrestrained longitudinal DOF
    /// `m ẍ = 0` (a rigid-body mode with a double zero eigenvalue).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn wheelset_with_free_dof(
        m: f64,
        inertia: f64,
        f: f64,
        l0: f64,
        r0: f64,
        conicity: f64,
        ky: f64,
        kpsi: f64,
    ) -> Self {
        let base = Self::wheelset(m, inertia, f, l0, r0, conicity, ky, kpsi);
        let embed = |v: Vec<f64>| {
            let mut out = vec![0.0; 9];
            for i in 0..2 {
                for j in 0..2 {
                    out[i * 3 + j] = v[i * 2 + j];
                }
            }
            out
        };
        let dofs = [
            ("ws.y", DofKind::Lateral),
            ("ws.yaw", DofKind::Yaw),
            ("ws.x", DofKind::Longitudinal),
        ];
        let (k, c) = (base.stiffness, base.damping);
        let mut mass = embed(base.mass);
        mass[8] = m;
        Self {
            info: info("wheelset_free_x", &dofs, vec![InputSlot::Speed]),
            mass,
            stiffness: Box::new(move |u| embed(k(u))),
            damping: Box::new(move |u| embed(c(u))),
            load: Box::new(|_| vec![0.0; 3]),
            cubic: vec![0.0; 3],
        }
    }

    /// Two independent models side by side (block-diagonal matrices, inputs shared: both
    /// must have the same input layout); DOF names get the prefixes `a.` and `b.`.
    pub(crate) fn side_by_side(a: Self, b: Self) -> Self {
        let (na, nb) = (a.n(), b.n());
        let n = na + nb;
        let blocks = move |ma: Vec<f64>, mb: Vec<f64>| {
            let mut out = vec![0.0; n * n];
            for i in 0..na {
                out[i * n..i * n + na].copy_from_slice(&ma[i * na..(i + 1) * na]);
            }
            for i in 0..nb {
                let row = (na + i) * n + na;
                out[row..row + nb].copy_from_slice(&mb[i * nb..(i + 1) * nb]);
            }
            out
        };
        let dofs: Vec<(String, DofKind)> = a
            .info
            .dofs
            .iter()
            .map(|d| (format!("a.{}", d.name), d.kind))
            .chain(
                b.info
                    .dofs
                    .iter()
                    .map(|d| (format!("b.{}", d.name), d.kind)),
            )
            .collect();
        let dof_refs: Vec<(&str, DofKind)> = dofs.iter().map(|(s, k)| (s.as_str(), *k)).collect();
        let mass = blocks(a.mass, b.mass);
        let (ka, kb, ca, cb, pa, pb) = (
            a.stiffness,
            b.stiffness,
            a.damping,
            b.damping,
            a.load,
            b.load,
        );
        Self {
            info: info("side_by_side", &dof_refs, a.info.inputs.clone()),
            mass,
            stiffness: Box::new(move |u| blocks(ka(u), kb(u))),
            damping: Box::new(move |u| blocks(ca(u), cb(u))),
            load: Box::new(move |u| pa(u).into_iter().chain(pb(u)).collect()),
            cubic: a.cubic.into_iter().chain(b.cubic).collect(),
        }
    }

    fn n(&self) -> usize {
        self.info.dofs.len()
    }

    fn check(&self, what: &'static str, v: &[f64], expected: usize) -> Result<(), EvalError> {
        if v.len() == expected {
            Ok(())
        } else {
            Err(EvalError::Dimension {
                what,
                expected,
                found: v.len(),
            })
        }
    }
}

impl Model for LinearModel {
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn param_values(&self) -> Vec<f64> {
        Vec::new()
    }
    fn set_param_values(&mut self, values: &[f64]) -> Result<(), EvalError> {
        self.check("params", values, 0)
    }
    fn set_external(&mut self, _: usize, _: Box<dyn ExternalBlock>) -> Result<(), EvalError> {
        Err(EvalError::MissingBlock {
            slot: "none".into(),
        })
    }
    fn body_positions(&self) -> Vec<f64> {
        Vec::new()
    }
    fn mass_matrix(&self, q: &[f64], u: &[f64], m: &mut [f64]) -> Result<(), EvalError> {
        let n = self.n();
        self.check("q", q, n)?;
        self.check("u", u, self.info.inputs.len())?;
        m.copy_from_slice(&self.mass);
        Ok(())
    }
    fn forces(&self, q: &[f64], qd: &[f64], u: &[f64], f: &mut [f64]) -> Result<(), EvalError> {
        let n = self.n();
        self.check("q", q, n)?;
        self.check("qd", qd, n)?;
        self.check("u", u, self.info.inputs.len())?;
        let (k, c, p) = ((self.stiffness)(u), (self.damping)(u), (self.load)(u));
        for i in 0..n {
            let mut s = p[i] - self.cubic[i] * q[i].powi(3);
            for j in 0..n {
                s -= k[i * n + j] * q[j] + c[i * n + j] * qd[j];
            }
            f[i] = s;
        }
        if let Some(index) = f.iter().position(|v| !v.is_finite()) {
            return Err(EvalError::NotFinite {
                what: "forces",
                index,
            });
        }
        Ok(())
    }
    fn jacobians(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        f: &mut [f64],
        dfdq: &mut [f64],
        dfdqd: &mut [f64],
    ) -> Result<(), EvalError> {
        self.forces(q, qd, u, f)?;
        let n = self.n();
        let (k, c) = ((self.stiffness)(u), (self.damping)(u));
        for i in 0..n {
            for j in 0..n {
                dfdq[i * n + j] = -k[i * n + j];
                dfdqd[i * n + j] = -c[i * n + j];
            }
            dfdq[i * n + i] -= 3.0 * self.cubic[i] * q[i] * q[i];
        }
        Ok(())
    }
}
