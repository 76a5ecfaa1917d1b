"""The exported FMU checked by an independent FMI importer (FMPy).

* `validate_fmu` finds no problem in the archive and its modelDescription.xml;
* co-simulation of the conventional truck's curve entry (the seed's 10 m tangent, 150 ft
  spiral into a 10 degree curve with 6 in superelevation, at balance speed), driven through
  the FMU's per-body curvature and cant inputs by the table `railcurve simulate --fmu-inputs`
  writes, matches `railcurve simulate` of the same route: the flanging (leading outer)
  wheel's lateral (flange) force, vertical load and work histories within 1e-6 of their peak
  magnitudes, both integrated with Rodas3 at rtol 1e-9 (the simulate history is printed to 7
  significant digits, 5e-7 of a value at most);
* model exchange (FMPy's CVode on the FMU's derivatives) follows `railcurve simulate` on a
  constant 10 degree curve from the centred start within 5e-3 of the peak force, at CVode's
  rtol 1e-5 (FMPy holds model-exchange inputs constant between communication points, so a
  spiral, whose curvature changes continuously, is only followed by co-simulation, where the
  FMU extrapolates with the rate inputs; CVode at tighter tolerances stops at its step limit
  at the flange impact);
* the directional derivatives through `fmi3GetDirectionalDerivative` (exact Jacobians)
  agree with central differences of `fmi3GetContinuousStateDerivatives`;
* bad input (an unknown model, a deck error, a missing shared library) gives exit code 2 and
  no archive.

Run by `.ci/run` with RAILCURVE_CLI pointing at the release binary, after
`cargo build --release -p railcurve-fmu`.
"""

import csv
import os
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

ROOT = Path(__file__).resolve().parents[2]
CLI = os.environ.get("RAILCURVE_CLI", str(ROOT / "target" / "release" / "railcurve"))
TIGHT = ["--rtol", "1e-9", "--atol", "1e-11", "--atol-rate", "1e-8"]


def run(*args, **kw):
    return subprocess.run([CLI, *args], capture_output=True, text=True, **kw)


@pytest.fixture(scope="module")
def fmu_file(tmp_path_factory):
    """The conventional truck's FMU (both interfaces)."""
    fmu = tmp_path_factory.mktemp("fmu") / "conventional.fmu"
    r = run("export", "fmu", "conventional", "--out", str(fmu))
    assert r.returncode == 0, r.stderr
    return fmu


def drive(tmp_path_factory, fmu, *route):
    """`railcurve simulate` of `route` and the FMU input table of the same route."""
    d = tmp_path_factory.mktemp("run")
    sim = d / "sim"
    inputs = d / "inputs.csv"
    r = run("simulate", "conventional", *route, "--out", str(sim), "--fmu-inputs", str(inputs), *TIGHT)
    assert r.returncode == 0, r.stderr
    with open(inputs) as f:
        rows = list(csv.reader(f))
    names, data = rows[0], np.array(rows[1:], dtype=float)
    signals = np.zeros(len(data), dtype=[(n, np.float64) for n in names])
    for k, n in enumerate(names):
        signals[n] = data[:, k]
    with open(sim / "history.csv") as f:
        hist = list(csv.DictReader(f))
    return {"fmu": str(fmu), "signals": signals, "history": hist}


@pytest.fixture(scope="module")
def entry(tmp_path_factory, fmu_file):
    """The seed's curve entry (the default route of `railcurve simulate`)."""
    return drive(tmp_path_factory, fmu_file)


@pytest.fixture(scope="module")
def curve(tmp_path_factory, fmu_file):
    """A constant 10 degree curve from the centred start (inputs constant in time)."""
    return drive(tmp_path_factory, fmu_file, "--track", "curve:10deg:60m,superelevation:6in")


def history(entry, column):
    return np.array([float(h["t_s"]) for h in entry["history"]]), np.array(
        [float(h[column]) for h in entry["history"]]
    )


def test_fmpy_finds_no_problem(entry):
    """FMPy's validation of the archive and the model description reports nothing."""
    assert validate_fmu(entry["fmu"]) == []


OUTPUTS = {
    "flanging_wheel.lateral_force": "lead_outer_wheel_lateral_force_n",
    "flanging_wheel.work": "flanging_wheel_work_n",
    "flanging_wheel.vertical_load": "ws[lead].left.vertical_load_n",
}


def simulate(entry, fmi_type, **kw):
    _, s = history(entry, "s_m")
    signals = entry["signals"]
    # The output interval in time (the history's times are printed to 7 digits; its
    # distances, multiples of the interval, exactly).
    every = s[1] / signals["speed"][0]
    clock = time.perf_counter()
    res = simulate_fmu(
        entry["fmu"],
        fmi_type=fmi_type,
        start_time=0.0,
        stop_time=float(signals["time"][-1]),
        output_interval=every,
        input=signals,
        output=list(OUTPUTS),
        **kw,
    )
    return res, time.perf_counter() - clock


def compare(entry, res):
    """Largest difference of each output from the simulate history, relative to its peak."""
    errs = {}
    for out, col in OUTPUTS.items():
        t, ref = history(entry, col)
        # The history's samples on the output grid (its last row may be the route's end).
        t, ref = t[:-1], ref[:-1]
        got = []
        for tk in t:
            i = int(np.argmin(np.abs(res["time"] - tk)))
            assert abs(res["time"][i] - tk) <= 1e-6 * tk + 1e-12, (tk, res["time"][i])
            got.append(res[out][i])
        errs[out] = float(np.max(np.abs(np.array(got) - ref)) / np.max(np.abs(ref)))
    return errs


def test_co_simulation_matches_railcurve_simulate(entry):
    """Co-simulation through the route inputs reproduces the simulate history to 1e-6."""
    res, wall = simulate(entry, "CoSimulation", relative_tolerance=1e-9)
    errs = compare(entry, res)
    print(f"co-simulation: max relative differences {errs}, wall {wall:.2f} s for "
          f"{res['time'][-1]:.2f} s simulated")
    for out, e in errs.items():
        assert e < 1e-6, (out, e)


def test_model_exchange_follows_the_history(curve):
    """FMPy's own CVode on the FMU's derivatives follows simulate within 5e-3 on a curve."""
    res, wall = simulate(curve, "ModelExchange", relative_tolerance=1e-5)
    errs = compare(curve, res)
    print(f"model exchange: max relative differences {errs}, wall {wall:.2f} s")
    assert errs["flanging_wheel.lateral_force"] < 5e-3, errs
    assert errs["flanging_wheel.vertical_load"] < 1e-4, errs


def test_directional_derivatives_are_the_jacobian(fmu_file, tmp_path):
    """fmi3GetDirectionalDerivative (exact Jacobians M^-1 df/dq, M^-1 df/dqd) against central
    differences of fmi3GetContinuousStateDerivatives, on a curve, in flange contact."""
    from ctypes import c_double
    from fmpy import extract, read_model_description
    from fmpy.fmi3 import FMU3Model

    md = read_model_description(str(fmu_file))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    m = FMU3Model(guid=md.instantiationToken, unzipDirectory=extract(str(fmu_file), str(tmp_path)),
                  modelIdentifier=md.modelExchange.modelIdentifier, instanceName="dd")
    m.instantiate()
    m.enterInitializationMode()
    names = [v.name for v in md.modelVariables if v.name.startswith("track.curvature[")]
    m.setFloat64([vr[n] for n in names], [1 / 174.6] * len(names))
    m.setFloat64([vr["speed"]], [13.2])
    m.exitInitializationMode()
    m.enterContinuousTimeMode()
    states = [d.variable.derivative for d in md.derivatives]
    nx = len(states)
    x0 = np.zeros(nx)
    x0[[k for k, s in enumerate(states) if s.name == "ws[lead].y"][0]] = 6e-3
    x0[[k for k, s in enumerate(states) if s.name == "ws[lead].yaw"][0]] = 2e-3

    def deriv(x):
        m.setContinuousStates((c_double * nx)(*x), nx)
        dx = (c_double * nx)()
        m.getContinuousStateDerivatives(dx, nx)
        return np.array(dx)

    unknowns = [d.variable.valueReference for d in md.derivatives]
    knowns = [s.valueReference for s in states]
    worst = 0.0
    for j in range(nx):
        seed = np.zeros(nx)
        seed[j] = 1.0
        m.setContinuousStates((c_double * nx)(*x0), nx)
        exact = np.array(m.getDirectionalDerivative(unknowns, knowns, list(seed)))
        h = 1e-7 if j < nx // 2 else 1e-6
        fd = (deriv(x0 + h * seed) - deriv(x0 - h * seed)) / (2 * h)
        scale = max(np.max(np.abs(fd)), 1e-9)
        worst = max(worst, float(np.max(np.abs(exact - fd)) / scale))
    m.terminate()
    m.freeInstance()
    print(f"directional derivatives vs central differences: worst column {worst:.2e}")
    assert worst < 1e-4, worst


def test_bad_input_gives_exit_2_and_no_archive(tmp_path):
    """An unknown model, a bad deck value and a missing shared library are input errors."""
    out = tmp_path / "x.fmu"
    r = run("export", "fmu", "no-such-truck", "--out", str(out))
    assert r.returncode == 2 and "unknown model" in r.stderr, r.stderr
    r = run("export", "fmu", "conventional", "--set", "k_px=-1", "--out", str(out))
    assert r.returncode == 2, r.stderr
    env = dict(os.environ, RAILCURVE_FMU_LIBRARY=str(tmp_path / "missing.so"))
    r = run("export", "fmu", "conventional", "--out", str(out), env=env)
    assert r.returncode == 2 and "cargo build --release -p railcurve-fmu" in r.stderr, r.stderr
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []
