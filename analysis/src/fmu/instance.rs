//! One FMU instance: a set-up model with its values (parameters, inputs, states, time), the
//! evaluation of its outputs and derivatives (model exchange) and the co-simulation step with
//! Rodas3. The shared library (`fmu/`, crate `railcurve-fmu`) is the C ABI over this type.

use super::layout::{FrictionKind, Layout, VarKind, WheelQuantity};
use super::{FmuError, FmuSetup};
use crate::setup::{Assembly, ContactSetup, TableCache};
use crate::simulate::{wheel_samples, IntegratorSettings};
use railcurve_runtime::contact::block::PatchKind;
use railcurve_runtime::integrate::{
    integrate, AdaptiveSettings, IntegrationStatistics, Method, ModelOde, Output,
};
use railcurve_runtime::track::TrackError;
use railcurve_runtime::Model;
use std::path::Path;

/// Relative step of the central differences used for directional derivatives with respect to
/// inputs and for those of the wheel outputs (the exact Jacobians cover states → state
/// derivatives only): `h = FD_STEP · max(|x|, 1e-3)`, about the cube root of the machine
/// precision for a central difference.
const FD_STEP: f64 = 6e-6;

/// One instance (see the module docs).
pub struct Instance {
    /// The FMI instantiation token of the set-up ([`super::instantiation_token`]).
    pub token: String,
    /// The variable table.
    pub layout: Layout,
    assembly: Assembly,
    cache: TableCache,
    /// `true` once `contact.flange_mu` has been given (otherwise it follows `contact.mu`).
    flange_mu_set: bool,
    time: f64,
    /// States `(q, q̇)`, length `2n`.
    x: Vec<f64>,
    u: Vec<f64>,
    /// Integrator tolerance (relative); absolute tolerances scale with it as railcurve's
    /// defaults do (positions 1e-2 · rtol, rates 10 · rtol).
    rtol: f64,
    /// Largest Rodas3 step, s.
    max_step: f64,
    /// Work of all co-simulation steps so far.
    pub statistics: IntegrationStatistics,
    /// Co-simulation steps done (communication intervals).
    pub communication_steps: usize,
    /// Cached values of the calculated variables (by value reference), when up to date.
    cached: Option<Vec<f64>>,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("model", &self.assembly.name())
            .field("time", &self.time)
            .finish()
    }
}

impl Instance {
    /// An instance of the FMU whose resources are in `dir` (`resources/setup.json`).
    pub fn from_resources(dir: &Path) -> Result<Self, FmuError> {
        let path = dir.join(super::SETUP_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| FmuError::Resources {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        let setup: FmuSetup = serde_json::from_str(&text).map_err(|e| FmuError::Resources {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::new(&setup)
    }

    /// An instance of `setup`.
    pub fn new(setup: &FmuSetup) -> Result<Self, FmuError> {
        let cache = TableCache::new();
        let assembly = setup.spec.build(&cache)?;
        let layout = Layout::new(assembly.model.as_ref(), &setup.starts(&assembly));
        let n = layout.n_dof;
        let mut inst = Self {
            token: super::instantiation_token(setup),
            u: vec![0.0; assembly.model.info().n_inputs()],
            layout,
            assembly,
            cache,
            flange_mu_set: false,
            time: 0.0,
            x: vec![0.0; 2 * n],
            rtol: setup.tolerance,
            max_step: IntegratorSettings::default().max_step,
            statistics: IntegrationStatistics::default(),
            communication_steps: 0,
            cached: None,
        };
        inst.reset()?;
        Ok(inst)
    }

    /// Back to the start values (FMI `Reset`).
    pub fn reset(&mut self) -> Result<(), FmuError> {
        let starts: Vec<(u32, f64)> = self
            .layout
            .vars
            .iter()
            .filter(|v| !matches!(v.kind, VarKind::Param(_) | VarKind::Friction(_)))
            .filter_map(|v| v.start.map(|s| (v.vr, s)))
            .collect();
        for (vr, s) in starts {
            self.set(vr, s)?;
        }
        self.time = 0.0;
        self.statistics = IntegrationStatistics::default();
        self.communication_steps = 0;
        Ok(())
    }

    /// The model.
    pub fn model(&self) -> &dyn Model {
        self.assembly.model.as_ref()
    }

    /// Current time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Set the time (model exchange).
    pub fn set_time(&mut self, t: f64) -> Result<(), FmuError> {
        if !t.is_finite() {
            return Err(FmuError::NotFinite {
                name: "time".into(),
            });
        }
        self.time = t;
        self.cached = None;
        Ok(())
    }

    /// Set the integrator's relative tolerance (FMI `EnterInitializationMode`).
    pub fn set_tolerance(&mut self, rtol: f64) -> Result<(), FmuError> {
        if !(rtol.is_finite() && rtol > 0.0 && rtol < 1.0) {
            return Err(FmuError::Setting {
                name: "tolerance".into(),
                value: rtol,
                reason: "must lie in (0, 1)",
            });
        }
        self.rtol = rtol;
        Ok(())
    }

    /// The integrator's relative tolerance.
    pub fn tolerance(&self) -> f64 {
        self.rtol
    }

    /// The continuous states `(q, q̇)`.
    pub fn states(&self) -> &[f64] {
        &self.x
    }

    /// Set the continuous states (length `2n`).
    pub fn set_states(&mut self, x: &[f64]) -> Result<(), FmuError> {
        if x.len() != self.x.len() {
            return Err(FmuError::Dimension {
                what: "continuous states",
                expected: self.x.len(),
                found: x.len(),
            });
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(FmuError::NotFinite {
                name: "continuous states".into(),
            });
        }
        self.x.copy_from_slice(x);
        self.cached = None;
        Ok(())
    }

    /// Set variable `vr` to `value`.
    pub fn set(&mut self, vr: u32, value: f64) -> Result<(), FmuError> {
        let var = self
            .layout
            .var(vr)
            .ok_or(FmuError::UnknownVariable { vr })?
            .clone();
        if !value.is_finite() {
            return Err(FmuError::NotFinite { name: var.name });
        }
        let n = self.layout.n_dof;
        match var.kind {
            VarKind::Time => self.time = value,
            VarKind::Param(i) => {
                let name = self.assembly.model.info().params[i].name.clone();
                self.assembly
                    .set_param(&name, value)
                    .map_err(|e| FmuError::Parameter {
                        name: var.name.clone(),
                        message: e.to_string(),
                    })?;
            }
            VarKind::Friction(kind) => self.set_friction(kind, value)?,
            VarKind::Input(k) => self.u[k] = value,
            VarKind::Position(i) => self.x[i] = value,
            VarKind::Rate(i) => self.x[n + i] = value,
            VarKind::Acceleration(_) | VarKind::Wheel(..) | VarKind::Flanging(_) => {
                return Err(FmuError::NotSettable { name: var.name })
            }
        }
        self.cached = None;
        Ok(())
    }

    fn set_friction(&mut self, kind: FrictionKind, value: f64) -> Result<(), FmuError> {
        if value <= 0.0 {
            return Err(FmuError::Setting {
                name: "contact friction coefficient".into(),
                value,
                reason: "must be positive",
            });
        }
        let mut config = self.assembly.contact.config.clone();
        match kind {
            FrictionKind::Tread => {
                config.options.friction = value;
                if !self.flange_mu_set {
                    config.options.flange_friction = None;
                }
            }
            FrictionKind::Flange => {
                config.options.flange_friction = Some(value);
                self.flange_mu_set = true;
            }
        }
        let contact =
            ContactSetup::new(config, &self.cache).map_err(crate::setup::SetupError::from)?;
        contact
            .install(self.assembly.model.as_mut())
            .map_err(crate::setup::SetupError::from)?;
        self.assembly.contact = contact;
        Ok(())
    }

    /// The value of variable `vr`.
    pub fn get(&mut self, vr: u32) -> Result<f64, FmuError> {
        let var = self
            .layout
            .var(vr)
            .ok_or(FmuError::UnknownVariable { vr })?;
        let n = self.layout.n_dof;
        Ok(match var.kind {
            VarKind::Time => self.time,
            VarKind::Param(i) => self.assembly.model.param_values()[i],
            VarKind::Friction(FrictionKind::Tread) => self.assembly.contact.options().friction,
            VarKind::Friction(FrictionKind::Flange) => {
                let o = self.assembly.contact.options();
                o.flange_friction.unwrap_or(o.friction)
            }
            VarKind::Input(k) => self.u[k],
            VarKind::Position(i) => self.x[i],
            VarKind::Rate(i) => self.x[n + i],
            VarKind::Acceleration(_) | VarKind::Wheel(..) | VarKind::Flanging(_) => {
                if self.cached.is_none() {
                    self.cached = Some(self.calculate()?);
                }
                self.cached.as_ref().map_or(0.0, |c| c[vr as usize])
            }
        })
    }

    /// `ẋ = (q̇, M⁻¹ f)` at the current time, states and inputs.
    pub fn derivatives(&self, dx: &mut [f64]) -> Result<(), FmuError> {
        let n = self.layout.n_dof;
        if dx.len() != 2 * n {
            return Err(FmuError::Dimension {
                what: "state derivatives",
                expected: 2 * n,
                found: dx.len(),
            });
        }
        let acc = self.accelerations(&self.x, &self.u)?;
        dx[..n].copy_from_slice(&self.x[n..]);
        dx[n..].copy_from_slice(&acc);
        Ok(())
    }

    fn accelerations(&self, x: &[f64], u: &[f64]) -> Result<Vec<f64>, FmuError> {
        let n = self.layout.n_dof;
        let (q, qd) = x.split_at(n);
        let model = self.model();
        let mut m = vec![0.0; n * n];
        let mut f = vec![0.0; n];
        model.mass_matrix(q, u, &mut m)?;
        model.forces(q, qd, u, &mut f)?;
        let lu = nalgebra::DMatrix::from_row_slice(n, n, &m).lu();
        let acc = lu
            .solve(&nalgebra::DVector::from_vec(f))
            .ok_or(FmuError::SingularMass)?;
        if let Some(i) = acc.iter().position(|v| !v.is_finite()) {
            return Err(FmuError::NotFinite {
                name: format!("der(der({}))", model.info().dofs[i].name),
            });
        }
        Ok(acc.as_slice().to_vec())
    }

    /// Every calculated variable (accelerations, wheel and flanging-wheel outputs), indexed by
    /// value reference (others 0).
    fn calculate(&self) -> Result<Vec<f64>, FmuError> {
        self.calculate_at(&self.x, &self.u)
    }

    fn calculate_at(&self, x: &[f64], u: &[f64]) -> Result<Vec<f64>, FmuError> {
        let n = self.layout.n_dof;
        let acc = self.accelerations(x, u)?;
        let (q, qd) = x.split_at(n);
        let model = self.model();
        let xs = model.external_inputs(q, qd, u)?;
        let info = model.info();
        // Per wheel: the quantities in WheelQuantity::ALL order.
        let mut wheel_values: Vec<[f64; 10]> = Vec::with_capacity(self.layout.wheels.len());
        let mut reports = std::collections::BTreeMap::new();
        for w in &self.layout.wheels {
            if let std::collections::btree_map::Entry::Vacant(e) = reports.entry(w.slot) {
                let block = self
                    .assembly
                    .contact
                    .block_for(&info.externals[w.slot])
                    .map_err(crate::setup::SetupError::from)?;
                e.insert(
                    block
                        .evaluate_patches(&xs[w.slot])
                        .map_err(|e| FmuError::Eval(e.to_string()))?,
                );
            }
            let rep = &reports[&w.slot];
            let side = if w.left {
                railcurve_runtime::contact::creep::Side::Left
            } else {
                railcurve_runtime::contact::creep::Side::Right
            };
            let sample = wheel_samples(rep)[if w.left { 0 } else { 1 }];
            let patches = || {
                rep.patches
                    .iter()
                    .filter(move |p| p.side == side && p.normal_force > 0.0 && !p.lifted)
            };
            let normal = |k: PatchKind| {
                patches()
                    .filter(|p| p.patch == k)
                    .map(|p| p.normal_force)
                    .sum::<f64>()
            };
            let main = patches().max_by(|a, b| a.normal_force.total_cmp(&b.normal_force));
            let (cx, cy, sp) = main.map_or((0.0, 0.0, 0.0), |p| {
                (p.creepages.xi, p.creepages.eta, p.creepages.phi)
            });
            wheel_values.push([
                sample.lateral_n,
                sample.vertical_n,
                normal(PatchKind::Tread),
                normal(PatchKind::Flange),
                cx,
                cy,
                sp,
                sample.work_n,
                sample.l_over_v.unwrap_or(0.0),
                sample.contact_angle_rad,
            ]);
        }
        let outer_left = self.layout.lead_curvature.is_none_or(|k| u[k] >= 0.0);
        let flanging = wheel_values
            .get(if outer_left { 0 } else { 1 })
            .copied()
            .unwrap_or([0.0; 10]);
        let index = |q: WheelQuantity| WheelQuantity::ALL.iter().position(|a| *a == q).unwrap_or(0);
        let mut out = vec![0.0; self.layout.vars.len()];
        for v in &self.layout.vars {
            let value = match v.kind {
                VarKind::Acceleration(i) => acc[i],
                VarKind::Wheel(w, q) => wheel_values[w][index(q)],
                VarKind::Flanging(q) => flanging[index(q)],
                _ => continue,
            };
            if !value.is_finite() {
                return Err(FmuError::NotFinite {
                    name: v.name.clone(),
                });
            }
            out[v.vr as usize] = value;
        }
        Ok(out)
    }

    /// One co-simulation step from `t` over `h` with Rodas3: inputs extrapolated linearly in
    /// time with their rate inputs (curvature with its rate, cant with its rate, speed with the
    /// acceleration, an irregularity with `NAME_rate`), so a spiral is followed exactly when the
    /// communication points fall on its ends. The states are left unchanged on failure.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<IntegrationStatistics, FmuError> {
        if !(t.is_finite() && h.is_finite() && h > 0.0) {
            return Err(FmuError::Setting {
                name: "communication step".into(),
                value: h,
                reason: "must be positive and finite",
            });
        }
        let n = self.layout.n_dof;
        let defaults = IntegratorSettings::default();
        let atol = self.rtol * defaults.atol / defaults.rtol;
        let atol_rate = self.rtol * defaults.atol_rate / defaults.rtol;
        let settings = AdaptiveSettings {
            rtol: self.rtol,
            atol,
            atol_components: (0..2 * n)
                .map(|i| if i < n { atol } else { atol_rate })
                .collect(),
            max_step: Some(self.max_step.min(h)),
            ..AdaptiveSettings::default()
        };
        let u0 = self.u.clone();
        let rate_of = self.layout.rate_of.clone();
        let fill = move |tt: f64, u: &mut [f64]| -> Result<(), TrackError> {
            let dt = tt - t;
            for (k, r) in rate_of.iter().enumerate() {
                u[k] = match r {
                    Some(r) => u0[k] + dt * u0[*r],
                    None => u0[k],
                };
            }
            Ok(())
        };
        let model = self.assembly.model.as_ref();
        let mut ode = ModelOde::new(model, fill);
        let sol = integrate(
            &mut ode,
            t,
            t + h,
            &self.x,
            &Method::Rosenbrock(settings),
            &Output::Times(Vec::new()),
        )
        .map_err(|e| FmuError::Step {
            t,
            message: e.to_string(),
        })?;
        let s = sol.statistics;
        let total = &mut self.statistics;
        total.steps += s.steps;
        total.rejected_steps += s.rejected_steps;
        total.rhs_evals += s.rhs_evals;
        total.jacobian_evals += s.jacobian_evals;
        total.lu_factorisations += s.lu_factorisations;
        total.mass_factorisations += s.mass_factorisations;
        if !sol.status.is_completed() {
            return Err(FmuError::Step {
                t,
                message: sol.status.to_string(),
            });
        }
        self.communication_steps += 1;
        self.x = sol.x_last;
        // The inputs at the end of the step, as extrapolated (the importer sets them anew).
        for (k, r) in self.layout.rate_of.clone().iter().enumerate() {
            if let Some(r) = r {
                self.u[k] += h * self.u[*r];
            }
        }
        self.time = t + h;
        self.cached = None;
        Ok(s)
    }

    /// The directional derivative `Σ_j ∂unknown_i/∂known_j · seed_j` (FMI
    /// `GetDirectionalDerivative`). State derivatives with respect to states come from the exact
    /// Jacobians, `∂q̈/∂q = M⁻¹ ∂f/∂q`, `∂q̈/∂q̇ = M⁻¹ ∂f/∂q̇` (the term `−M⁻¹ (∂M/∂q) q̈` is
    /// neglected, as in the integrator; it vanishes where `M` does not depend on `q`); every
    /// other combination (inputs as knowns, wheel outputs as unknowns) by central differences.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> Result<Vec<f64>, FmuError> {
        if seed.len() != knowns.len() {
            return Err(FmuError::Dimension {
                what: "seed",
                expected: knowns.len(),
                found: seed.len(),
            });
        }
        let n = self.layout.n_dof;
        let kind = |vr: u32| {
            self.layout
                .var(vr)
                .map(|v| v.kind)
                .ok_or(FmuError::UnknownVariable { vr })
        };
        let knowns_kind: Vec<VarKind> =
            knowns.iter().map(|&k| kind(k)).collect::<Result<_, _>>()?;
        let unknowns_kind: Vec<VarKind> = unknowns
            .iter()
            .map(|&k| kind(k))
            .collect::<Result<_, _>>()?;
        let state_known = |k: &VarKind| matches!(k, VarKind::Position(_) | VarKind::Rate(_));
        let exact = knowns_kind.iter().all(state_known)
            && unknowns_kind.iter().all(|k| {
                matches!(
                    k,
                    VarKind::Acceleration(_) | VarKind::Rate(_) | VarKind::Position(_)
                )
            });
        if exact {
            // Seed direction in state space.
            let mut dx = vec![0.0; 2 * n];
            for (k, s) in knowns_kind.iter().zip(seed) {
                match k {
                    VarKind::Position(i) => dx[*i] += s,
                    VarKind::Rate(i) => dx[n + i] += s,
                    _ => {}
                }
            }
            let (q, qd) = self.x.split_at(n);
            let model = self.model();
            let mut m = vec![0.0; n * n];
            let mut f = vec![0.0; n];
            let mut dfdq = vec![0.0; n * n];
            let mut dfdqd = vec![0.0; n * n];
            model.mass_matrix(q, &self.u, &mut m)?;
            model.jacobians(q, qd, &self.u, &mut f, &mut dfdq, &mut dfdqd)?;
            let mut df = nalgebra::DVector::zeros(n);
            for i in 0..n {
                df[i] = (0..n)
                    .map(|j| dfdq[i * n + j] * dx[j] + dfdqd[i * n + j] * dx[n + j])
                    .sum();
            }
            let dacc = nalgebra::DMatrix::from_row_slice(n, n, &m)
                .lu()
                .solve(&df)
                .ok_or(FmuError::SingularMass)?;
            return unknowns_kind
                .iter()
                .zip(unknowns)
                .map(|(k, vr)| {
                    let v = match k {
                        VarKind::Acceleration(i) => dacc[*i],
                        VarKind::Rate(i) => dx[n + i],
                        VarKind::Position(i) => dx[*i],
                        _ => 0.0,
                    };
                    if v.is_finite() {
                        Ok(v)
                    } else {
                        Err(FmuError::NotFinite {
                            name: self.layout.vars[*vr as usize].name.clone(),
                        })
                    }
                })
                .collect();
        }
        // Central differences along the seed direction.
        let mut scale = 0.0f64;
        for (k, s) in knowns_kind.iter().zip(seed) {
            let v = match k {
                VarKind::Position(i) => self.x[*i],
                VarKind::Rate(i) => self.x[n + i],
                VarKind::Input(j) => self.u[*j],
                _ => {
                    return Err(FmuError::NotSettable {
                        name: "a directional derivative's known (only states and inputs)".into(),
                    })
                }
            };
            scale = scale.max(v.abs().max(1e-3) / s.abs().max(1e-300));
            if *s == 0.0 {
                continue;
            }
        }
        let eps = FD_STEP * scale.min(1e6);
        let shifted = |sign: f64| -> (Vec<f64>, Vec<f64>) {
            let mut x = self.x.clone();
            let mut u = self.u.clone();
            for (k, s) in knowns_kind.iter().zip(seed) {
                match k {
                    VarKind::Position(i) => x[*i] += sign * eps * s,
                    VarKind::Rate(i) => x[n + i] += sign * eps * s,
                    VarKind::Input(j) => u[*j] += sign * eps * s,
                    _ => {}
                }
            }
            (x, u)
        };
        let value = |x: &[f64], k: &VarKind, vr: u32, all: &[f64]| -> f64 {
            match k {
                VarKind::Position(i) => x[*i],
                VarKind::Rate(i) => x[n + i],
                _ => all[vr as usize],
            }
        };
        let (xp, up) = shifted(1.0);
        let (xm, um) = shifted(-1.0);
        let cp = self.calculate_at(&xp, &up)?;
        let cm = self.calculate_at(&xm, &um)?;
        Ok(unknowns_kind
            .iter()
            .zip(unknowns)
            .map(|(k, vr)| (value(&xp, k, *vr, &cp) - value(&xm, k, *vr, &cm)) / (2.0 * eps))
            .collect())
    }
}
