//! Run-time models: a DSL file compiled by `railcurve-codegen` and evaluated by its reference
//! interpreter, behind the same [`railcurve_runtime::Model`] trait as generated code.

use railcurve_codegen::eval::{Env, Tapes};
use railcurve_codegen::program::{DofKind as CgDofKind, InputKind};
use railcurve_codegen::{CompileError, Program};
use railcurve_runtime::{
    BlockError, BodyInfo, DofInfo, DofKind, EvalError, ExternalBlock, ExternalSlot, InputSlot,
    Model, ModelInfo, ParamInfo,
};
use std::sync::Arc;

/// A model compiled at run time and evaluated by the IR interpreter.
pub struct InterpretedModel {
    program: Arc<Program>,
    tapes: Arc<Tapes>,
    params: Vec<f64>,
    blocks: Vec<Option<Box<dyn ExternalBlock>>>,
    info: ModelInfo,
}

fn dof_kind(k: CgDofKind) -> DofKind {
    match k {
        CgDofKind::Longitudinal => DofKind::Longitudinal,
        CgDofKind::Lateral => DofKind::Lateral,
        CgDofKind::Vertical => DofKind::Vertical,
        CgDofKind::Roll => DofKind::Roll,
        CgDofKind::Pitch => DofKind::Pitch,
        CgDofKind::Yaw => DofKind::Yaw,
        CgDofKind::Spin => DofKind::Spin,
    }
}

/// The runtime form of a parameter's bounds.
pub fn runtime_bounds(b: &railcurve_codegen::program::Bounds) -> railcurve_runtime::ParamBounds {
    let end = |e: &Option<railcurve_codegen::program::Bound>| {
        e.as_ref().map(|e| railcurve_runtime::ParamBound {
            value: e.value,
            inclusive: e.inclusive,
            text: e.text.clone(),
        })
    };
    railcurve_runtime::ParamBounds {
        lower: end(&b.lower),
        upper: end(&b.upper),
    }
}

/// Build the runtime description of a compiled program.
pub fn model_info(p: &Program) -> ModelInfo {
    ModelInfo {
        name: p.name.clone(),
        doc: p.doc.clone(),
        bodies: p
            .bodies
            .iter()
            .map(|b| BodyInfo {
                name: b.name.clone(),
                x: 0.0,
                wheelset: b.wheelset,
            })
            .collect(),
        dofs: p
            .dofs
            .iter()
            .map(|d| DofInfo {
                name: d.name.clone(),
                body: d.body,
                kind: dof_kind(d.kind),
            })
            .collect(),
        inputs: p
            .inputs
            .iter()
            .map(|i| match i {
                InputKind::Speed => InputSlot::Speed,
                InputKind::Acceleration => InputSlot::Acceleration,
                InputKind::Curvature(b) => InputSlot::Curvature { body: *b },
                InputKind::CurvatureRate(b) => InputSlot::CurvatureRate { body: *b },
                InputKind::Cant(b) => InputSlot::Cant { body: *b },
                InputKind::CantRate(b) => InputSlot::CantRate { body: *b },
                InputKind::User { name, dim, rate } => InputSlot::User {
                    name: if *rate {
                        format!("{name}_rate")
                    } else {
                        name.clone()
                    },
                    dim: dim.0,
                },
            })
            .collect(),
        params: p
            .params
            .iter()
            .map(|q| ParamInfo {
                name: q.name.clone(),
                dim: q.dim.0,
                default: q.default,
                doc: q.doc.clone(),
                bounds: runtime_bounds(&q.bounds),
            })
            .collect(),
        externals: p.externals[..p.n_slots]
            .iter()
            .map(|e| ExternalSlot {
                kind: e.kind.clone(),
                name: e.name.clone(),
                body: e.body,
                profile: e.profile.clone(),
                n_inputs: e.args.len(),
                n_outputs: e.n_outputs,
            })
            .collect(),
        dfdq_pattern: p.pattern(&p.dfdq),
        dfdqd_pattern: p.pattern(&p.dfdqd),
        breakaways: p.breakaways.iter().map(|b| b.name.clone()).collect(),
    }
}

impl InterpretedModel {
    /// Compile model source text (`file` names it in diagnostics and locates its `use
    /// "file.rcm";` includes: beside it on the file system, else in the built-in component
    /// library, [`railcurve_models::LIBRARY`]).
    pub fn from_source(src: &str, file: &str) -> Result<Self, CompileError> {
        let program = railcurve_models::compile(src, file, railcurve_models::Rails::Rigid)?;
        Ok(Self::from_program(program))
    }

    /// Wrap an already compiled program.
    pub fn from_program(program: Program) -> Self {
        let tapes = Tapes::new(&program);
        let params = program
            .params
            .iter()
            .map(|p| p.default.unwrap_or(f64::NAN))
            .collect();
        let info = model_info(&program);
        let blocks = (0..program.n_slots).map(|_| None).collect();
        let mut m = Self {
            program: Arc::new(program),
            tapes: Arc::new(tapes),
            params,
            blocks,
            info,
        };
        m.refresh_positions();
        m
    }

    /// The compiled program.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// The compiled program, shared (no copy).
    pub fn shared_program(&self) -> Arc<Program> {
        Arc::clone(&self.program)
    }

    fn refresh_positions(&mut self) {
        let x = self.body_positions();
        for (b, xi) in self.info.bodies.iter_mut().zip(x) {
            b.x = xi;
        }
    }

    fn run(
        &self,
        tape: &railcurve_codegen::eval::Tape,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        out: &mut [f64],
    ) -> Result<(), EvalError> {
        let env = Env {
            p: &self.params,
            q,
            qd,
            u,
        };
        let mut failure: Option<EvalError> = None;
        let mut ext =
            |slot: usize, x: &[f64], y: &mut [f64], j: Option<&mut [f64]>| -> Result<(), String> {
                match self.blocks.get(slot).and_then(|b| b.as_ref()) {
                    Some(b) => b.eval(x, y, j).map_err(|e: BlockError| {
                        let s = e.to_string();
                        failure = Some(EvalError::Block(e));
                        s
                    }),
                    None => {
                        failure = Some(EvalError::MissingBlock {
                            slot: self.info.externals[slot].name.clone(),
                        });
                        Err("missing block".into())
                    }
                }
            };
        match tape.eval(&self.program, &env, &mut ext, out) {
            Ok(()) => Ok(()),
            Err(_) => Err(failure.unwrap_or(EvalError::MissingBlock { slot: "?".into() })),
        }
    }

    fn check(what: &'static str, s: &[f64], n: usize) -> Result<(), EvalError> {
        if s.len() != n {
            Err(EvalError::Dimension {
                what,
                expected: n,
                found: s.len(),
            })
        } else {
            Ok(())
        }
    }
}

impl Model for InterpretedModel {
    fn info(&self) -> &ModelInfo {
        &self.info
    }
    fn param_values(&self) -> Vec<f64> {
        self.params.clone()
    }
    fn set_param_values(&mut self, values: &[f64]) -> Result<(), EvalError> {
        Self::check("params", values, self.params.len())?;
        self.params.copy_from_slice(values);
        self.refresh_positions();
        Ok(())
    }
    fn set_external(
        &mut self,
        slot: usize,
        block: Box<dyn ExternalBlock>,
    ) -> Result<(), EvalError> {
        if slot >= self.blocks.len() {
            return Err(EvalError::Dimension {
                what: "external slot",
                expected: self.blocks.len(),
                found: slot,
            });
        }
        self.blocks[slot] = Some(block);
        Ok(())
    }
    fn body_positions(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.program.bodies.len()];
        let _ = self.run(&self.tapes.body_x, &[], &[], &[], &mut out);
        out
    }
    fn param_violations(&self) -> Vec<String> {
        let mut out = vec![0.0; self.program.checks.len()];
        let _ = self.run(&self.tapes.checks, &[], &[], &[], &mut out);
        let mut v = Vec::new();
        for (c, x) in self.program.checks.iter().zip(out) {
            let ok = if c.strict { x > 0.0 } else { x >= 0.0 };
            let bad = !ok;
            if bad {
                v.push(format!(
                    "{} is {}, but must be {}",
                    c.what,
                    x,
                    if c.strict { "positive" } else { "non-negative" }
                ));
            }
        }
        v
    }
    fn breakaway_states(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
    ) -> Result<Vec<(f64, f64)>, EvalError> {
        let n = self.info.n_dof();
        Self::check("q", q, n)?;
        Self::check("qd", qd, n)?;
        Self::check("u", u, self.info.n_inputs())?;
        let mut flat = vec![0.0; 2 * self.program.breakaways.len()];
        self.run(&self.tapes.breakaways, q, qd, u, &mut flat)?;
        Ok(flat.chunks(2).map(|c| (c[0], c[1])).collect())
    }
    fn external_inputs(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
    ) -> Result<Vec<Vec<f64>>, EvalError> {
        let n = self.info.n_dof();
        Self::check("q", q, n)?;
        Self::check("qd", qd, n)?;
        Self::check("u", u, self.info.n_inputs())?;
        let total: usize = self.info.externals.iter().map(|e| e.n_inputs).sum();
        let mut flat = vec![0.0; total];
        self.run(&self.tapes.external_args, q, qd, u, &mut flat)?;
        let mut out = Vec::new();
        let mut k = 0;
        for e in &self.info.externals {
            out.push(flat[k..k + e.n_inputs].to_vec());
            k += e.n_inputs;
        }
        Ok(out)
    }
    fn external_inputs_into(
        &self,
        q: &[f64],
        qd: &[f64],
        u: &[f64],
        out: &mut [f64],
    ) -> Result<(), EvalError> {
        let n = self.info.n_dof();
        Self::check("q", q, n)?;
        Self::check("qd", qd, n)?;
        Self::check("u", u, self.info.n_inputs())?;
        let total: usize = self.info.externals.iter().map(|e| e.n_inputs).sum();
        Self::check("external inputs", out, total)?;
        self.run(&self.tapes.external_args, q, qd, u, out)
    }
    fn mass_matrix(&self, q: &[f64], u: &[f64], m: &mut [f64]) -> Result<(), EvalError> {
        let n = self.info.n_dof();
        Self::check("q", q, n)?;
        Self::check("u", u, self.info.n_inputs())?;
        Self::check("mass matrix", m, n * n)?;
        self.run(&self.tapes.mass, q, &[], u, m)
    }
    fn forces(&self, q: &[f64], qd: &[f64], u: &[f64], f: &mut [f64]) -> Result<(), EvalError> {
        let n = self.info.n_dof();
        Self::check("q", q, n)?;
        Self::check("qd", qd, n)?;
        Self::check("u", u, self.info.n_inputs())?;
        Self::check("f", f, n)?;
        self.run(&self.tapes.forces, q, qd, u, f)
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
        let n = self.info.n_dof();
        Self::check("q", q, n)?;
        Self::check("qd", qd, n)?;
        Self::check("u", u, self.info.n_inputs())?;
        Self::check("f", f, n)?;
        Self::check("dfdq", dfdq, n * n)?;
        Self::check("dfdqd", dfdqd, n * n)?;
        let mut buf = vec![0.0; n + 2 * n * n];
        self.run(&self.tapes.jacobians, q, qd, u, &mut buf)?;
        f.copy_from_slice(&buf[..n]);
        dfdq.copy_from_slice(&buf[n..n + n * n]);
        dfdqd.copy_from_slice(&buf[n + n * n..]);
        Ok(())
    }
    fn steady_residual(&self, z: &[f64], u: &[f64], r: &mut [f64]) -> Result<(), EvalError> {
        let n = self.info.n_dof();
        Self::check("z", z, n)?;
        Self::check("u", u, self.info.n_inputs())?;
        Self::check("r", r, n)?;
        self.run(&self.tapes.steady, z, &[], u, r)
    }
    fn steady_jacobian(
        &self,
        z: &[f64],
        u: &[f64],
        r: &mut [f64],
        drdz: &mut [f64],
    ) -> Result<(), EvalError> {
        let n = self.info.n_dof();
        Self::check("z", z, n)?;
        Self::check("u", u, self.info.n_inputs())?;
        Self::check("r", r, n)?;
        Self::check("drdz", drdz, n * n)?;
        let mut buf = vec![0.0; n + n * n];
        self.run(&self.tapes.steady_jacobian, z, &[], u, &mut buf)?;
        r.copy_from_slice(&buf[..n]);
        drdz.copy_from_slice(&buf[n..]);
        Ok(())
    }
}
