"""The CasADi peer of railcurve's generated code (benches/peers/README.md).

Reads the files `railcurve_side.rs` exported (`DIR/MODEL.json`: the compiler's IR of the force
vector and the steady residual, the inputs, the frozen contact blocks and railcurve's outputs and
timings), translates the IR node by node into CasADi SX, lets CasADi differentiate it
(`jacobian`), generates C, compiles it at -O3, evaluates and times it with `harness.c` on the same
inputs, checks the values against railcurve's to 1e-9, and prints (and writes `DIR/results.md`
and `DIR/results.json`) the times and the ratios.

    python casadi_peer.py DIR [MODEL ...]
    python casadi_peer.py --summary OUT ROUND_DIR ...   (medians over rounds -> OUT/results.md)
"""

import json
import os
import subprocess
import sys
import time
import timeit
from functools import reduce

import casadi as ca
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPS = int(os.environ.get("PEER_REPS", "51"))
CC = os.environ.get("CC", "gcc")
CFLAGS = ["-O3", "-fPIC", "-shared"]
TOL = 1e-9


def piecewise(x, xs, ys, slope):
    """railcurve's piecewise-linear table (linear extrapolation), or its slope, in SX."""
    n = len(xs)
    if n == 1:
        return ca.SX(0.0 if slope else ys[0])
    seg = []
    for k in range(n - 1):
        s = (ys[k + 1] - ys[k]) / (xs[k + 1] - xs[k])
        seg.append(ca.SX(s) if slope else ys[k] + s * (x - xs[k]))
    e = seg[n - 2]
    for k in range(n - 3, -1, -1):
        e = ca.if_else(x < xs[k + 1], seg[k], e)
    return e


FUNCS = {
    "sin": ca.sin,
    "cos": ca.cos,
    "tan": ca.tan,
    "exp": ca.exp,
    "ln": ca.log,
    "sqrt": ca.sqrt,
    "abs": ca.fabs,
    "tanh": ca.tanh,
    "atan": ca.atan,
    "sign": ca.sign,
    "step": lambda x: ca.if_else(x > 0, 1.0, 0.0),
}


def translate(d):
    """SX of the model's force vector and steady residual from the exported IR.

    The contact blocks are the affine functions `y = y0 + J0 (x - x0)` of the numbers railcurve
    installed, with `x0`, `y0`, `J0` *inputs* of the CasADi functions (as they are run-time data
    of railcurve's generated code), so nothing is constant-folded that railcurve cannot fold.
    """
    n, nu, npar = d["n_dof"], d["n_inputs"], d["n_params"]
    q = ca.SX.sym("q", n)
    qd = ca.SX.sym("qd", n)
    u = ca.SX.sym("u", nu)
    p = ca.SX.sym("p", npar)
    blocks = []
    e_syms, e_vals = [], []
    for k, s in enumerate(d["slots"]):
        ni, no = len(s["x0"]), len(s["y0"])
        x0 = ca.SX.sym(f"x0_{k}", ni)
        y0 = ca.SX.sym(f"y0_{k}", no)
        j0 = ca.SX.sym(f"j0_{k}", no * ni)
        e_syms += [x0, y0, j0]
        e_vals += [s["x0"], s["y0"], s["j0"]]
        # row-major J0: column-major reshape to ni x no, transposed.
        blocks.append((x0, y0, ca.reshape(j0, ni, no).T))
    e = ca.vertcat(*e_syms)
    e_val = np.concatenate([np.asarray(v, float) for v in e_vals])

    ir = d["ir"]
    calls = ir["calls"]
    tables = ir["tables"]
    leaves = {"p": p, "u": u, "q": q, "qd": qd}
    val = {}
    neg_pow = {}  # negative-power nodes: id -> (base, -exponent)
    call_y = {}
    kinds = {}
    for row in ir["nodes"]:
        i, kind = row[0], row[1]
        kinds[kind] = kinds.get(kind, 0) + 1
        if kind == "c":
            v = ca.SX(row[2])
        elif kind in leaves:
            v = leaves[kind][row[2]]
        elif kind == "add":
            v = reduce(lambda a, b: a + b, (val[t] for t in row[2]))
        elif kind == "mul":
            # As railcurve's emitter writes a product: negative powers into one denominator.
            num, den = [], []
            for t in row[2]:
                if t in neg_pow:
                    b, m = neg_pow[t]
                    den.append(val[b] if m == 1 else val[b] ** m)
                else:
                    num.append(val[t])
            v = reduce(lambda a, b: a * b, num) if num else ca.SX(1.0)
            if den:
                v = v / reduce(lambda a, b: a * b, den)
        elif kind == "pow":
            b, m = row[2], row[3]
            if m < 0:
                neg_pow[i] = (b, -m)
            v = 1.0 / val[b] if m == -1 else (val[b] * val[b] if m == 2 else val[b] ** m)
        elif kind == "fn":
            v = FUNCS[row[2]](val[row[3]])
        elif kind == "sel":
            v = ca.if_else(val[row[2]] > 0, val[row[3]], val[row[4]])
        elif kind == "ext":
            c, o = row[2], row[3]
            if c not in call_y:
                x0, y0, j0 = blocks[calls[c]["slot"]]
                x = ca.vertcat(*[val[a] for a in calls[c]["args"]])
                call_y[c] = y0 + ca.mtimes(j0, x - x0)
            v = call_y[c][o]
        elif kind in ("tab", "tabs"):
            t = tables[row[2]]
            v = piecewise(val[row[3]], t["x"], t["y"], kind == "tabs")
        else:
            raise ValueError(f"unknown node kind {kind}")
        val[i] = v
    f = ca.vertcat(*[val[i] for i in ir["forces"]])
    r = ca.vertcat(*[val[i] for i in ir["steady"]])
    assert not ca.depends_on(r, qd), "the steady residual reads q-dot"
    return dict(q=q, qd=qd, u=u, p=p, e=e, e_val=e_val, f=f, r=r, kinds=kinds)


def rel_err(a, b):
    a, b = np.asarray(a, float).ravel(), np.asarray(b, float).ravel()
    scale = max(1.0, float(np.max(np.abs(b)))) if b.size else 1.0
    return float(np.max(np.abs(a - b))) / scale if b.size else 0.0


def dense(fun, k, nz):
    return np.array(ca.DM(fun.sparsity_out(k), nz).full())


def harness(so, fname, inputs, work, reps):
    inp = os.path.join(work, f"{fname}.in")
    out = os.path.join(work, f"{fname}.out")
    with open(inp, "w") as fh:
        for v in inputs:
            fh.write(" ".join(repr(float(x)) for x in np.asarray(v, float).ravel()) + "\n")
    exe = os.path.join(work, "harness")
    t = subprocess.run(
        [exe, so, fname, inp, out, str(reps)], check=True, capture_output=True, text=True
    )
    vals = np.loadtxt(out, ndmin=1)
    return float(t.stdout.strip()), vals


def split(fun, vals):
    res, k = [], 0
    for i in range(fun.n_out()):
        m = fun.sparsity_out(i).nnz()
        res.append(dense(fun, i, vals[k : k + m]))
        k += m
    return res


def peer(d, work):
    model = d["model"]
    n = d["n_dof"]
    s = translate(d)
    q, qd, u, p, e, f, r = (s[k] for k in ("q", "qd", "u", "p", "e", "f", "r"))
    rc = d["railcurve"]
    pv, uv, ev = np.asarray(d["p"]), np.asarray(d["u"]), s["e_val"]
    qv, qdv = np.asarray(d["q"]), np.asarray(d["qd"])

    F = ca.Function("rc_forces", [q, qd, u, p, e], [f])
    dfdq, dfdqd = ca.jacobian(f, q), ca.jacobian(f, qd)
    J = ca.Function("rc_jac", [q, qd, u, p, e], [f, dfdq, dfdqd])
    drdz = ca.jacobian(r, q)
    S = ca.Function("rc_steady_jac", [q, u, p, e], [r, drdz])
    par = ca.vertcat(u, p, e)
    G = ca.Function("rc_g", [q, par], [r])
    opts = {"abstol": 1e-6, "abstolStep": 1e-14, "max_iter": 50}
    RF = ca.rootfinder("rc_newton", "fast_newton", G, opts)
    parv = np.concatenate([uv, pv, ev])

    cfile = os.path.join(work, f"peer_{model.replace('-', '_')}.c")
    cg = ca.CodeGenerator(os.path.basename(cfile))
    for fun in (F, J, S, RF):
        cg.add(fun)
    cwd = os.getcwd()
    os.chdir(work)
    try:
        cg.generate()
    finally:
        os.chdir(cwd)
    so = cfile[:-2] + ".so"
    subprocess.run([CC, *CFLAGS, cfile, "-o", so, "-lm"], check=True)

    res = {"model": model, "n_dof": n, "ir_nodes": len(d["ir"]["nodes"]), "kinds": s["kinds"]}
    res["casadi_ops"] = {
        "rc_forces": F.n_instructions(),
        "rc_jac": J.n_instructions(),
        "rc_steady_jac": S.n_instructions(),
    }
    res["jac_nnz"] = [dfdq.nnz(), dfdqd.nnz()]
    errs = {}
    t = {}
    # Forces.
    t["forces"], vals = harness(so, "rc_forces", [qv, qdv, uv, pv, ev], work, REPS)
    (fc,) = split(F, vals)
    errs["forces"] = rel_err(fc, rc["f"])
    # Forces and Jacobians.
    t["jacobians"], vals = harness(so, "rc_jac", [qv, qdv, uv, pv, ev], work, REPS)
    fc, jq, jqd = split(J, vals)
    errs["jac_f"] = rel_err(fc, rc["f"])
    errs["jac_dfdq"] = rel_err(jq, np.reshape(rc["dfdq"], (n, n)))
    errs["jac_dfdqd"] = rel_err(jqd, np.reshape(rc["dfdqd"], (n, n)))
    # Steady residual and Jacobian at the equilibrium.
    zs = np.asarray(d["z_star"])
    t["steady_jacobian"], vals = harness(so, "rc_steady_jac", [zs, uv, pv, ev], work, REPS)
    rr, jj = split(S, vals)
    errs["steady_r"] = rel_err(rr, rc["r_star"])
    errs["steady_drdz"] = rel_err(jj, np.reshape(rc["drdz_star"], (n, n)))
    # The interpreted SX (CasADi's virtual machine) against the compiled C: same numbers.
    fi = np.array(F(qv, qdv, uv, pv, ev).full()).ravel()
    errs["sx_vm_vs_c"] = rel_err(fi, fc)
    # Newton: CasADi's `rootfinder` (fast_newton plugin, generated C) from the same starts.
    newton = {}
    for label in ("cold", "warm"):
        rn = rc["newton"][label]
        tn, vals = harness(so, "rc_newton", [rn["z0"], parv], work, REPS)
        (zc,) = split(RF, vals)
        zc = zc.ravel()
        # Iterations: rerun in CasADi's own evaluation for its statistics.
        RF(rn["z0"], parv)
        st = RF.stats()
        newton[label] = {
            "ns": tn,
            "iterations": st.get("iter_count"),
            "z_diff": float(np.max(np.abs(zc - np.asarray(rn["z"])))),
            "residual_inf": float(np.max(np.abs(G(zc, parv).full()))),
        }
        errs[f"newton_{label}_z"] = newton[label]["z_diff"]
    # CasADi's default `newton` plugin called from Python (the SX virtual machine, no codegen)
    # for context, with the cost of calling a trivial CasADi function from Python.
    RFN = ca.rootfinder("rc_newton_vm", "newton", G, opts)
    z0 = np.asarray(rc["newton"]["cold"]["z0"])
    zn = np.array(RFN(z0, parv).full()).ravel()
    errs["newton_vm_cold_z"] = float(np.max(np.abs(zn - np.asarray(rc["newton"]["cold"]["z"]))))
    reps = max(5, REPS // 5)
    num = 20
    tv = min(timeit.repeat(lambda: RFN(z0, parv), number=num, repeat=reps, timer=time.thread_time)) / num * 1e9
    triv = ca.Function("triv", [q, par], [q])
    tt = min(timeit.repeat(lambda: triv(z0, parv), number=200, repeat=reps, timer=time.thread_time)) / 200 * 1e9
    newton["cold_vm_python"] = {"ns": tv, "python_call_ns": tt}
    res["ns"] = t
    res["newton"] = newton
    res["errors"] = errs
    res["ok"] = all(v <= TOL for v in errs.values())
    return res


def table(results, sides):
    lines = []
    lines.append(
        "| model | DOFs | function | railcurve (ns) | CasADi C -O3 (ns) | railcurve / CasADi |"
    )
    lines.append("|---|---:|---|---:|---:|---:|")
    for res in results:
        d = sides[res["model"]]
        rc = d["railcurve"]["ns"]
        for k, name in (
            ("forces", "f"),
            ("jacobians", "f, ∂f/∂q, ∂f/∂q̇"),
            ("steady_jacobian", "steady r, ∂r/∂z"),
        ):
            a, b = rc[k], res["ns"][k]
            lines.append(
                f"| {res['model']} | {res['n_dof']} | {name} | {a:.0f} | {b:.0f} | {a / b:.2f} |"
            )
        for label in ("cold", "warm"):
            rn = d["railcurve"]["newton"][label]
            cn = res["newton"][label]
            a, b = rn["ns"], cn["ns"]
            lines.append(
                f"| {res['model']} | {res['n_dof']} | Newton, {label} start "
                f"({rn['iterations']} / {cn['iterations']} iterations) | {a:.0f} | {b:.0f} | {a / b:.2f} |"
            )
    return "\n".join(lines)


def summary(out, rounds):
    """Median of every figure over the rounds (each round: railcurve's side, then CasADi's)."""
    per = [json.load(open(os.path.join(r, "results.json"))) for r in rounds]
    sides = [
        {m["model"]: json.load(open(os.path.join(r, f"{m['model']}.json"))) for m in res}
        for r, res in zip(rounds, per)
    ]
    med = lambda xs: float(np.median(xs))
    lines = [
        f"Medians over {len(rounds)} rounds (each round: railcurve's side, then CasADi's; "
        "each figure itself the median of its batches) of the times; "
        "ratio = median of the per-round ratios (railcurve / CasADi, each pair measured "
        "a few seconds apart), with their range.",
        "",
        "| model | DOFs | function | railcurve (ns) | CasADi C -O3 (ns) | ratio | per-round ratios |",
        "|---|---:|---|---:|---:|---:|---|",
    ]
    rows = []
    for i, res in enumerate(per[0]):
        m, n = res["model"], res["n_dof"]
        items = [
            ("f", lambda s, r: (s["railcurve"]["ns"]["forces"], r["ns"]["forces"])),
            (
                "f, ∂f/∂q, ∂f/∂q̇",
                lambda s, r: (s["railcurve"]["ns"]["jacobians"], r["ns"]["jacobians"]),
            ),
            (
                "steady r, ∂r/∂z",
                lambda s, r: (s["railcurve"]["ns"]["steady_jacobian"], r["ns"]["steady_jacobian"]),
            ),
        ]
        for label in ("cold", "warm"):
            rn = sides[0][m]["railcurve"]["newton"][label]
            cn = res["newton"][label]
            items.append(
                (
                    f"Newton, {label} start ({rn['iterations']} / {cn['iterations']} iterations)",
                    lambda s, r, label=label: (
                        s["railcurve"]["newton"][label]["ns"],
                        r["newton"][label]["ns"],
                    ),
                )
            )
        for name, get in items:
            pairs = [get(sides[k][m], per[k][i]) for k in range(len(rounds))]
            a, b = med([x for x, _ in pairs]), med([y for _, y in pairs])
            rr = [x / y for x, y in pairs]
            lines.append(
                f"| {m} | {n} | {name} | {a:.0f} | {b:.0f} | {med(rr):.2f} | "
                f"{min(rr):.2f}–{max(rr):.2f} |"
            )
            rows.append(
                {"model": m, "function": name, "railcurve_ns": a, "casadi_ns": b, "ratio": med(rr)}
            )
    lines.append("")
    for i, res in enumerate(per[0]):
        m = res["model"]
        s0 = sides[0][m]
        ops = s0["ir"]["ops"]
        real = med([sides[k][m]["railcurve"]["ns"]["jacobians_real_contact"] for k in range(len(rounds))])
        blocks = med([sides[k][m]["railcurve"]["ns"]["affine_blocks_only"] for k in range(len(rounds))])
        vm = med([per[k][i]["newton"]["cold_vm_python"]["ns"] for k in range(len(rounds))])
        call = med([per[k][i]["newton"]["cold_vm_python"]["python_call_ns"] for k in range(len(rounds))])
        nw = []
        for label in ("cold", "warm"):
            ev = []
            for k in range(len(rounds)):
                rc = sides[k][m]["railcurve"]
                st = rc["newton"][label]
                # Every Jacobian call, also those the iterations did not use (the last trial
                # point's, evaluated with its Jacobian).
                jacobians = st["jacobian_evals"] + st.get("unused_jacobians", 0)
                model_ns = (
                    st["residual_evals"] * rc["ns"]["steady_residual"]
                    + jacobians * rc["ns"]["steady_jacobian"]
                )
                ev.append((model_ns, st["ns"]))
            st = s0["railcurve"]["newton"][label]
            jacobians = st["jacobian_evals"] + st.get("unused_jacobians", 0)
            nw.append(
                f"{label}: {st['residual_evals']} residuals + {jacobians} Jacobians = "
                f"{med([x for x, _ in ev]):.0f} ns of {med([y for _, y in ev]):.0f} ns"
            )
        worst = max(max(per[k][i]["errors"].values()) for k in range(len(rounds)))
        ok = all(per[k][i]["ok"] for k in range(len(rounds)))
        lines.append(
            f"- {m}: agreement {'OK' if ok else 'FAILED'} (largest difference {worst:.1e}); "
            f"operations railcurve f {ops['forces_as_emitted']}, f+J {ops['jacobians_as_emitted']} as emitted "
            f"({ops['jacobians_one_schedule']} in one schedule), CasADi instructions f "
            f"{res['casadi_ops']['rc_forces']}, f+J {res['casadi_ops']['rc_jac']} (railcurve's count is the IR's mechanics without the blocks, CasADi's includes the affine contact and input/output copies); "
            f"Jacobian non-zeros {res['jac_nnz'][0]} + {res['jac_nnz'][1]} of 2 × {res['n_dof']}²; "
            f"railcurve's affine blocks alone {blocks:.0f} ns; railcurve's Jacobians with the real contact {real:.0f} ns; "
            f"CasADi `newton` plugin from Python (SX virtual machine) cold {vm:.0f} ns "
            f"(a trivial CasADi call from Python {call:.0f} ns); railcurve's Newton: model "
            f"evaluations {'; '.join(nw)}; one full-pivoting LU of the {res['n_dof']} × {res['n_dof']} "
            f"Jacobian {med([sides[k][m]['railcurve']['ns']['full_piv_lu'] for k in range(len(rounds))]):.0f} ns "
            f"(partial pivoting {med([sides[k][m]['railcurve']['ns']['partial_piv_lu'] for k in range(len(rounds))]):.0f} ns)"
        )
    text = "\n".join(lines) + "\n"
    print(text)
    with open(os.path.join(out, "results.md"), "w") as fh:
        fh.write(text)
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(rows, fh, indent=1)


def main():
    if len(sys.argv) > 2 and sys.argv[1] == "--summary":
        summary(sys.argv[2], sys.argv[3:])
        return
    if len(sys.argv) < 2:
        print(__doc__)
        sys.exit(2)
    out = sys.argv[1]
    models = sys.argv[2:] or sorted(
        f[:-5] for f in os.listdir(out) if f.endswith(".json") and f != "results.json"
    )
    work = os.path.join(out, "casadi")
    os.makedirs(work, exist_ok=True)
    subprocess.run(
        [CC, "-O2", os.path.join(HERE, "harness.c"), "-o", os.path.join(work, "harness"), "-ldl"],
        check=True,
    )
    results, sides = [], {}
    for m in models:
        with open(os.path.join(out, f"{m}.json")) as fh:
            d = json.load(fh)
        sides[m] = d
        res = peer(d, work)
        results.append(res)
        print(f"{m}: errors {json.dumps(res['errors'])}", file=sys.stderr)
    md = table(results, sides)
    extra = []
    for res in results:
        d = sides[res["model"]]
        rc = d["railcurve"]["ns"]
        vm = res["newton"]["cold_vm_python"]
        extra.append(
            f"- {res['model']}: agreement {'OK' if res['ok'] else 'FAILED'} (largest relative "
            f"difference {max(res['errors'].values()):.1e}); CasADi instructions f {res['casadi_ops']['rc_forces']}, "
            f"f+J {res['casadi_ops']['rc_jac']}; railcurve's affine blocks alone {rc['affine_blocks_only']:.0f} ns; "
            f"railcurve's Jacobians with the real contact {rc['jacobians_real_contact']:.0f} ns; "
            f"CasADi `newton` plugin from Python (SX virtual machine) cold {vm['ns']:.0f} ns "
            f"(a trivial CasADi call from Python costs {vm['python_call_ns']:.0f} ns)"
        )
    text = md + "\n\n" + "\n".join(extra) + "\n"
    print(text)
    with open(os.path.join(out, "results.md"), "w") as fh:
        fh.write(text)
    with open(os.path.join(out, "results.json"), "w") as fh:
        json.dump(results, fh, indent=1)
    if not all(r["ok"] for r in results):
        print("AGREEMENT FAILED (tolerance 1e-9)", file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
