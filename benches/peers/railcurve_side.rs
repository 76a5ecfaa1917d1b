//! railcurve's side of the CasADi peer (`benches/peers/README.md`); not part of the test suite.
//!
//! For each model it
//!
//! 1. builds the model on its default deck (AAR 1:20 wheel on worn AAR rail), solves the steady
//!    10° balanced curve with the real contact and takes the wheel/rail blocks' inputs `x0`,
//!    outputs `y0` and Jacobian `J0` at that equilibrium;
//! 2. installs, in a fresh copy of the *generated* model, one affine block per slot,
//!    `y = y0 + J0 (x − x0)`, `∂y/∂x = J0` — the contact frozen at its linearisation, which the
//!    CasADi peer writes in SX from the same numbers, so that both sides evaluate exactly the
//!    same function;
//! 3. exports the compiler's IR (the force vector and the steady residual, with the external
//!    calls' argument expressions), the inputs and railcurve's outputs to `DIR/MODEL.json`;
//! 4. times, on the same inputs, the generated `forces`, `jacobians` (f, ∂f/∂q, ∂f/∂q̇),
//!    `steady_jacobian` and the runtime's steady Newton solve (cold from `z = 0` and from a 1 %
//!    perturbed equilibrium), medians over repeated batches.
//!
//! Run through `benches/peers/run.sh`, or
//! `cargo bench -p railcurve --bench peer_casadi -- OUT_DIR [MODEL ...]`.

use railcurve::codegen::cse::Schedule;
use railcurve::codegen::sym::{ExprId, Func, Node};
use railcurve::codegen::Program;
use railcurve::runtime::solve::{steady as newton_steady, NewtonSettings};
use railcurve::runtime::{BlockError, ExternalBlock, Model};
use railcurve::setup::{SetupSpec, TableCache};
use railcurve::steady::{inputs, solve, SteadySettings};
use railcurve::studies::balanced_case;
use serde_json::{json, Value};
use std::hint::black_box;

/// Inputs and outputs of the wheel/rail block (`runtime::contact::block`'s fixed layout).
const NI: usize = 13;
const NO: usize = 7;

/// The contact block frozen at its linearisation: `y = y0 + J0 (x − x0)`, written for the
/// wheel/rail block's fixed 13 inputs and 7 outputs so that the compiler unrolls it as a C
/// compiler does CasADi's straight-line code.
struct Affine {
    name: String,
    x0: [f64; NI],
    y0: [f64; NO],
    /// `J0`, row-major (what `eval` returns).
    j0: Vec<f64>,
    /// `J0` column by column (for `y`).
    j0t: [[f64; NO]; NI],
}

impl Affine {
    fn new(name: String, x0: Vec<f64>, y0: Vec<f64>, j0: Vec<f64>) -> Affine {
        assert_eq!((x0.len(), y0.len()), (NI, NO), "not a wheel/rail block");
        let mut j0t = [[0.0; NO]; NI];
        for (j, col) in j0t.iter_mut().enumerate() {
            for (k, c) in col.iter_mut().enumerate() {
                *c = j0[k * NI + j];
            }
        }
        Affine {
            name,
            x0: x0.try_into().unwrap(),
            y0: y0.try_into().unwrap(),
            j0,
            j0t,
        }
    }
}

impl ExternalBlock for Affine {
    fn name(&self) -> &str {
        &self.name
    }
    fn n_inputs(&self) -> usize {
        NI
    }
    fn n_outputs(&self) -> usize {
        NO
    }
    fn eval(&self, x: &[f64], y: &mut [f64], jac: Option<&mut [f64]>) -> Result<(), BlockError> {
        // As the CasADi side writes it: dx = x - x0 once, then y0 + J0 dx, each row summed in
        // order (the rows accumulated side by side, as a C compiler schedules CasADi's
        // straight-line code).
        let x: &[f64; NI] = x.try_into().unwrap();
        let mut acc = self.y0;
        for ((xj, x0j), col) in x.iter().zip(&self.x0).zip(&self.j0t) {
            let d = xj - x0j;
            for (a, c) in acc.iter_mut().zip(col) {
                *a += c * d;
            }
        }
        y.copy_from_slice(&acc);
        if let Some(jac) = jac {
            jac.copy_from_slice(&self.j0);
        }
        Ok(())
    }
}

/// This thread's CPU time, s (`CLOCK_THREAD_CPUTIME_ID`): the machine is shared, and CPU time
/// leaves out the time other processes hold the core. The C harness uses the same clock.
fn cpu_time() -> f64 {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, t: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut t = Timespec { sec: 0, nsec: 0 };
    // SAFETY: `t` is a valid, writable `struct timespec` (two 64-bit fields on x86-64 Linux).
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(rc, 0, "clock_gettime");
    t.sec as f64 + 1e-9 * t.nsec as f64
}

/// Median CPU time per call, ns: batches of about 2 ms, `reps` of them.
fn median_ns(reps: usize, mut f: impl FnMut()) -> f64 {
    // Calibrate the batch length.
    let mut batch = 1usize;
    loop {
        let t = cpu_time();
        for _ in 0..batch {
            f();
        }
        if cpu_time() - t > 2e-3 || batch >= 1 << 24 {
            break;
        }
        batch *= 2;
    }
    let mut v: Vec<f64> = (0..reps)
        .map(|_| {
            let t = cpu_time();
            for _ in 0..batch {
                f();
            }
            (cpu_time() - t) * 1e9 / batch as f64
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Arithmetic operations of one evaluation of a schedule (an `Add`/`Mul` of `k` terms counts
/// `k - 1`, every other non-leaf node one), each shared node once.
fn ops(prog: &Program, outs: &[ExprId]) -> usize {
    let sched = Schedule::new(&prog.arena, &prog.externals, outs);
    sched
        .order
        .iter()
        .map(|&id| match prog.arena.node(id) {
            Node::Add(t) | Node::Mul(t) => t.len() - 1,
            Node::Pow(..) | Node::Func(..) | Node::Select(..) => 1,
            Node::Table { .. } | Node::TableSlope { .. } => 1,
            _ => 0,
        })
        .sum()
}

/// The operation count of `outs` as one schedule, and as the emitter evaluates it: the
/// external calls' arguments once, then each chunk of `chunk` outputs with its own schedule.
fn ops_chunked(prog: &Program, outs: &[ExprId], chunk: usize) -> (usize, usize) {
    let full = Schedule::new(&prog.arena, &prog.externals, outs);
    let args: Vec<ExprId> = full
        .calls
        .iter()
        .flat_map(|&c| prog.externals[c].args.iter().copied())
        .collect();
    // A chunk's own schedule does not re-evaluate the calls' arguments (it reads `ey`, `ej`).
    let no_ext: Vec<_> = prog
        .externals
        .iter()
        .map(|e| railcurve::codegen::program::ExtCall {
            args: Vec::new(),
            ..e.clone()
        })
        .collect();
    let in_chunks: usize = outs
        .chunks(chunk)
        .map(|c| {
            let sched = Schedule::new(&prog.arena, &no_ext, c);
            sched
                .order
                .iter()
                .map(|&id| match prog.arena.node(id) {
                    Node::Add(t) | Node::Mul(t) => t.len() - 1,
                    Node::Pow(..) | Node::Func(..) | Node::Select(..) => 1,
                    Node::Table { .. } | Node::TableSlope { .. } => 1,
                    _ => 0,
                })
                .sum::<usize>()
        })
        .sum();
    (ops(prog, outs), ops(prog, &args) + in_chunks)
}

fn func_name(f: Func) -> &'static str {
    f.name()
}

/// The nodes the force vector and the steady residual need (with the external calls'
/// arguments), in dependency order, as JSON rows `[id, kind, ...]`.
fn ir(prog: &Program) -> Value {
    let mut outs: Vec<ExprId> = prog.forces.clone();
    outs.extend(&prog.steady);
    let sched = Schedule::new(&prog.arena, &prog.externals, &outs);
    let a = &prog.arena;
    let ids = |v: &[ExprId]| -> Vec<u32> { v.iter().map(|e| e.0).collect() };
    let nodes: Vec<Value> = sched
        .order
        .iter()
        .map(|&id| {
            let i = id.0;
            match a.node(id) {
                Node::Const(b) => {
                    let c = f64::from_bits(*b);
                    assert!(c.is_finite(), "non-finite constant");
                    json!([i, "c", c])
                }
                Node::Param(k) => json!([i, "p", k]),
                Node::Input(k) => json!([i, "u", k]),
                Node::Q(k) => json!([i, "q", k]),
                Node::Qd(k) => json!([i, "qd", k]),
                Node::Add(ts) => json!([i, "add", ids(ts)]),
                Node::Mul(fs) => json!([i, "mul", ids(fs)]),
                Node::Pow(b, n) => json!([i, "pow", b.0, n]),
                Node::Func(f, x) => json!([i, "fn", func_name(*f), x.0]),
                Node::Select(c, x, y) => json!([i, "sel", c.0, x.0, y.0]),
                Node::Ext { call, out } => json!([i, "ext", call, out]),
                Node::ExtJac { .. } => panic!("ExtJac in forces"),
                Node::Table { table, arg } => json!([i, "tab", table, arg.0]),
                Node::TableSlope { table, arg } => json!([i, "tabs", table, arg.0]),
            }
        })
        .collect();
    let calls: Vec<Value> = prog
        .externals
        .iter()
        .map(|e| json!({"slot": e.slot, "args": ids(&e.args), "n_outputs": e.n_outputs}))
        .collect();
    let tables: Vec<Value> = a
        .tables
        .iter()
        .map(|t| json!({"x": t.x, "y": t.y}))
        .collect();
    let jac_outs = [&prog.forces[..], &prog.dfdq[..], &prog.dfdqd[..]].concat();
    let chunk = railcurve::codegen::EmitOptions::default().chunk;
    let (jac_once, jac_chunked) = ops_chunked(prog, &jac_outs, chunk);
    let (f_once, f_chunked) = ops_chunked(prog, &prog.forces, chunk);
    json!({
        "ops": {
            "forces_one_schedule": f_once,
            "forces_as_emitted": f_chunked,
            "jacobians_one_schedule": jac_once,
            "jacobians_as_emitted": jac_chunked,
            "chunk": chunk,
        },
        "nodes": nodes,
        "calls": calls,
        "tables": tables,
        "forces": ids(&prog.forces),
        "steady": ids(&prog.steady),
        "n_temporaries_jacobians": Schedule::new(
            &prog.arena,
            &prog.externals,
            &[&prog.forces[..], &prog.dfdq[..], &prog.dfdqd[..]].concat()
        )
        .n_temporaries(&prog.arena),
        "dag_nodes": prog.arena.len(),
    })
}

fn run(model: &str, dir: &str, reps: usize) -> Value {
    let cache = TableCache::new();
    let a = SetupSpec::builtin(model)
        .contact("wheel", "aar-1in20")
        .contact("rail", "worn-aar")
        .build(&cache)
        .expect("set-up");
    let case = balanced_case(10.0).expect("case");
    let real = solve(
        a.model.as_ref(),
        &a.contact,
        &case,
        None,
        &SteadySettings::default(),
    )
    .expect("steady");
    assert!(
        real.converged,
        "{model}: the real steady solve did not converge"
    );
    let zstar = real.z();
    let info = a.model.info().clone();
    let n = info.n_dof();
    let u = inputs(a.model.as_ref(), &case).expect("inputs");
    let (qs, qds) = a.model.split_steady(&zstar);

    // The contact blocks' linearisation at the equilibrium.
    let xs = a
        .model
        .external_inputs(&qs, &qds, &u)
        .expect("external inputs");
    let mut slots = Vec::new();
    let mut affine = Vec::new();
    for (k, slot) in info.externals.iter().enumerate() {
        let block = a.contact.block_for(slot).expect("block");
        let x0 = xs[k].clone();
        let mut y0 = vec![0.0; slot.n_outputs];
        let mut j0 = vec![0.0; slot.n_outputs * slot.n_inputs];
        block.eval(&x0, &mut y0, Some(&mut j0)).expect("block eval");
        slots.push(json!({"name": slot.name, "x0": x0, "y0": y0, "j0": j0}));
        affine.push(Affine::new(format!("affine[{}]", slot.name), x0, y0, j0));
    }
    let builtin = railcurve::models::find(model).expect("built-in");
    let mut m: Box<dyn Model> = (builtin.build)();
    m.set_param_values(&a.model.param_values()).unwrap();
    for (k, b) in affine.into_iter().enumerate() {
        m.set_external(k, Box::new(b)).unwrap();
    }
    let prog = builtin.program().expect("program");
    assert_eq!(prog.n_dof(), n);

    // The dynamic evaluation point: the equilibrium with small velocities on every DOF.
    let q = qs.clone();
    let qd: Vec<f64> = (0..n)
        .map(|i| qds[i] + 1e-2 * ((i as f64) * 0.7 + 0.3).sin())
        .collect();
    let mut f = vec![0.0; n];
    let mut dq = vec![0.0; n * n];
    let mut dqd = vec![0.0; n * n];
    m.jacobians(&q, &qd, &u, &mut f, &mut dq, &mut dqd).unwrap();
    let mut r = vec![0.0; n];
    let mut drdz = vec![0.0; n * n];
    m.steady_jacobian(&zstar, &u, &mut r, &mut drdz).unwrap();

    // Newton: the runtime's dogleg Newton on the generated steady residual and Jacobian,
    // unscaled, converged when max |r| <= 1e-6 N (N m).
    let ns = NewtonSettings {
        residual_tol: 1e-6,
        max_iterations: 50,
        ..NewtonSettings::default()
    };
    let cold = vec![0.0; n];
    let warm: Vec<f64> = zstar.iter().map(|v| 1.01 * v).collect();
    let mut newton = serde_json::Map::new();
    for (label, z0) in [("cold", &cold), ("warm", &warm)] {
        let rep = newton_steady(m.as_ref(), z0, &u, &ns).unwrap();
        assert!(rep.status.is_converged(), "{model}: affine Newton {label}");
        let t = median_ns(reps, || {
            black_box(newton_steady(m.as_ref(), black_box(z0), &u, &ns).unwrap());
        });
        let s = rep.statistics;
        newton.insert(
            label.into(),
            json!({
                "z0": z0,
                "z": rep.x.as_slice(),
                "iterations": s.iterations,
                "residual_evals": s.residual_evals,
                "jacobian_evals": s.jacobian_evals,
                "unused_jacobians": s.unused_jacobians,
                "residual_norm": rep.residual_norm,
                "ns": t,
            }),
        );
    }

    let t_forces = median_ns(reps, || {
        m.forces(black_box(&q), black_box(&qd), &u, &mut f).unwrap();
        black_box(&f);
    });
    let t_jac = median_ns(reps, || {
        m.jacobians(black_box(&q), black_box(&qd), &u, &mut f, &mut dq, &mut dqd)
            .unwrap();
        black_box((&f, &dq, &dqd));
    });
    let t_sjac = median_ns(reps, || {
        m.steady_jacobian(black_box(&zstar), &u, &mut r, &mut drdz)
            .unwrap();
        black_box((&r, &drdz));
    });
    let t_sres = median_ns(reps, || {
        m.steady_residual(black_box(&zstar), &u, &mut r).unwrap();
        black_box(&r);
    });
    // The dense factorisations on the steady Jacobian at the equilibrium: the Newton's
    // full-pivoting LU, and partial pivoting for comparison.
    let jm = nalgebra::DMatrix::from_row_slice(n, n, &drdz);
    let t_full_lu = median_ns(reps, || {
        black_box(black_box(&jm).clone().full_piv_lu());
    });
    let t_lu = median_ns(reps, || {
        black_box(black_box(&jm).clone().lu());
    });
    // The affine blocks alone (what the contact costs inside the timings above).
    let t_blocks = {
        let mut y = [0.0; 16];
        let mut jb = [0.0; 256];
        let aff: Vec<Affine> = slots
            .iter()
            .map(|s| {
                Affine::new(
                    String::new(),
                    serde_json::from_value(s["x0"].clone()).unwrap(),
                    serde_json::from_value(s["y0"].clone()).unwrap(),
                    serde_json::from_value(s["j0"].clone()).unwrap(),
                )
            })
            .collect();
        median_ns(reps, || {
            for b in &aff {
                b.eval(black_box(&b.x0), &mut y[..NO], Some(&mut jb[..NO * NI]))
                    .unwrap();
            }
            black_box((&y, &jb));
        })
    };
    // Context: the same Jacobian call with the real contact blocks.
    let (mut f2, mut dq2, mut dqd2) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; n * n]);
    let t_jac_real = median_ns(reps, || {
        a.model
            .jacobians(
                black_box(&q),
                black_box(&qd),
                &u,
                &mut f2,
                &mut dq2,
                &mut dqd2,
            )
            .unwrap();
        black_box((&f2, &dq2, &dqd2));
    });

    let out = json!({
        "model": model,
        "n_dof": n,
        "dofs": info.dofs.iter().map(|d| &d.name).collect::<Vec<_>>(),
        "n_inputs": u.len(),
        "n_params": prog.params.len(),
        "p": m.param_values(),
        "u": u,
        "q": q,
        "qd": qd,
        "z_star": zstar,
        "slots": slots,
        "ir": ir(&prog),
        "railcurve": {
            "f": f,
            "dfdq": dq,
            "dfdqd": dqd,
            "r_star": r,
            "drdz_star": drdz,
            "newton": newton,
            "ns": {
                "forces": t_forces,
                "jacobians": t_jac,
                "steady_jacobian": t_sjac,
                "steady_residual": t_sres,
                "full_piv_lu": t_full_lu,
                "partial_piv_lu": t_lu,
                "affine_blocks_only": t_blocks,
                "jacobians_real_contact": t_jac_real,
            },
        },
    });
    // The generated code itself, for reading (what `railcurve expand MODEL` prints).
    let emitted = railcurve::codegen::pretty(&railcurve::codegen::emit(
        &prog,
        railcurve::codegen::EmitOptions::default(),
    ));
    std::fs::write(format!("{dir}/{model}.rs"), emitted).expect("write");
    let path = format!("{dir}/{model}.json");
    std::fs::write(&path, serde_json::to_string(&out).unwrap()).expect("write");
    eprintln!(
        "{model}: n = {n}; forces {t_forces:.0} ns, jacobians {t_jac:.0} ns, steady_jacobian {t_sjac:.0} ns, newton cold {:.0} ns; wrote {path}",
        out["railcurve"]["newton"]["cold"]["ns"].as_f64().unwrap()
    );
    out
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let Some(dir) = args.first() else {
        eprintln!("usage: peer_casadi OUT_DIR [MODEL ...]");
        std::process::exit(2);
    };
    std::fs::create_dir_all(dir).expect("out dir");
    let reps: usize = std::env::var("PEER_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(51);
    let models: Vec<String> = if args.len() > 1 {
        args[1..].to_vec()
    } else {
        ["wheelset", "conventional", "vehicle-conventional"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    };
    for model in &models {
        run(model, dir, reps);
    }
}
