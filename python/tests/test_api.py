"""The Python package against the command line and the library's own checks."""

import json
import pathlib
import pickle
import subprocess
import threading

import numpy as np
import pytest

import railcurve as rc

ROOT = pathlib.Path(__file__).resolve().parents[2]


def run_cli(cli, *args):
    p = subprocess.run([cli, *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def test_models_and_parameters_with_provenance():
    names = [m["name"] for m in rc.models()]
    assert {"conventional", "self-steered", "forced-steered-i", "vehicle-conventional"} <= set(names)
    m = rc.Model("conventional", deck="transit-baseline", set={"k_px": "5e5 lbf/ft"})
    k = m.params["k_px"]
    # 5e5 lbf/ft in N/m: 5e5 × 4.4482216152605 N / 0.3048 m.
    assert k.value == pytest.approx(5e5 * 4.4482216152605 / 0.3048, rel=1e-12)
    assert k.unit == "N/m" and k.origin["kind"] == "set"
    assert m.params["m_w"].origin["kind"] == "deck"
    m2 = m.with_params(k_px=2e6)
    assert m2.params["k_px"].value == 2e6 and m.params["k_px"].value != 2e6, "with_params is a new model"
    assert m2.fingerprint != m.fingerprint
    assert pickle.loads(pickle.dumps(m2)).params["k_px"].value == 2e6


def test_steady_matches_the_cli_json(cli):
    """The done-when case of the issue: the same number as `railcurve steady --json`, exactly
    (the JSON carries the shortest round-trip decimal of the same f64)."""
    m = rc.Model("conventional", deck="transit-baseline")
    r = m.steady(curve_deg=10, superelevation_in=6, speed_fps=45)
    code, out, err = run_cli(
        cli, "steady", "conventional", "--deck", "transit-baseline", "--curve-deg", "10",
        "--superelevation-in", "6", "--speed-fps", "45", "--json",
    )
    assert code == 0, err
    ref = json.loads(out)
    assert r.flanging_wheel_work_n == ref["flanging_wheel_work_n"]
    assert r.total_work_n == ref["total_work_n"]
    assert r.to_dict()["wheelsets"] == ref["wheelsets"]
    df = r.to_pandas()
    assert list(df["name"]) == ["ws[lead]", "ws[trail]"]
    assert r.contacts()["work_n"].sum() == pytest.approx(r.total_work_n, rel=1e-12)
    # The seed's 10° curve at balance speed: the conventional truck flanges (positive work at
    # the leading outer wheel, two-point contact on the worn AAR rail).
    assert r.wheelsets[0]["two_point"] and r.flanging_wheel_work_n > 0


def test_critical_speed_and_eigen_match_the_cli(cli):
    m = rc.Model("conventional")
    c = m.critical_speed(v_max_mps=150)
    code, out, err = run_cli(cli, "critical-speed", "conventional", "--v-max-mps", "150", "--json")
    assert code == 0, err
    assert c.critical_speed_mps == json.loads(out)["critical_speed_mps"]
    e = m.eigen(speed_mps=30)
    code, out, err = run_cli(cli, "eigen", "conventional", "--speed-mps", "30", "--json")
    assert code == 0, err
    ref = json.loads(out)
    assert [x["re"] for x in e.modes] == [x["re"] for x in ref["modes"]]
    assert e.eigenvalues.dtype == np.complex128 and len(e.to_pandas()) == len(e.modes)


def test_model_files_geometry_and_creep(cli):
    m = rc.Model.from_file(ROOT / "models" / "examples" / "three_axle.rcm")
    r = m.steady(curve_deg=5, speed_fps=60)
    code, out, err = run_cli(
        cli, "steady", "--model-file", str(ROOT / "models" / "examples" / "three_axle.rcm"),
        "--curve-deg", "5", "--speed-fps", "60", "--json",
    )
    assert code == 0, err
    assert r.flanging_wheel_work_n == json.loads(out)["flanging_wheel_work_n"]
    assert len(r.wheelsets) == 3
    g = rc.geometry(wheel="cone:0.05", rail="knife-edge")
    # A 1:20 cone on knife-edge rails: equivalent conicity 0.05 at every amplitude.
    eq = [c["conicity"] for c in g.equivalent_conicity if c["conicity"] is not None]
    assert eq and all(abs(x - 0.05) < 1e-6 for x in eq)
    df = g.to_pandas()
    assert len(df) == len(g.samples)
    # The gauge point and the profile conventions are keywords, as the `[contact]` keys of a
    # deck: 14 mm below the profile's origin moves the rails (as `railcurve geometry
    # --gauge-reference origin` does, the same figure to the last digit).
    top = rc.geometry(wheel="s1002", rail="worn-aar", step_mm=0.5)
    origin = rc.geometry(wheel="s1002", rail="worn-aar", step_mm=0.5, gauge_reference="origin")
    assert top.gauge["reference"]["kind"] == "top" and origin.gauge["reference"]["kind"] == "origin"
    assert origin.gauge["rail_z_m"] == pytest.approx(-0.014, abs=1e-12)
    moved = origin.gauge["left_rail_reference_y_m"] - top.gauge["left_rail_reference_y_m"]
    assert 0.03e-3 < moved < 0.1e-3
    with pytest.raises(rc.InputError, match="profile_convention"):
        rc.geometry(wheel="s1002", rail="uic60", profile_convention="nosuch")
    with pytest.raises(rc.InputError, match="gauge_point_mm"):
        rc.geometry(wheel="s1002", rail="uic60", gauge_point_mm=(1e300, 0))
    cr = rc.creep(a_mm=6, b_mm=5, normal_n=60000, xi=1e-5, eta=0, spin_per_m=0, mu=0.4, law="linear")
    # Linear law in the seed's notation (f33 longitudinal, f11 lateral): Fx = −f33 ξ, with
    # f33 = G (ab) c11 from Kalker's table.
    assert cr.fx_n == pytest.approx(-cr.f33_n * 1e-5, rel=1e-12)
    assert cr.f33_n == pytest.approx(8.2e10 * 0.006 * 0.005 * cr.c11, rel=1e-12)


def test_simulate_histories_are_arrays():
    m = rc.Model("conventional")
    s = m.simulate(every_m=1.0)  # the seed's baseline entry: 150 ft spiral into 10°, 6 in
    assert s.completed and s.t.shape == s.s.shape == s.lead_outer_force_n.shape
    assert s.y.shape == (len(s.t), 2) and s.angle_of_attack.shape == s.y.shape
    assert np.all(np.diff(s.t) > 0)
    df = s.to_pandas()
    assert "ws[lead].y_m" in df and "lead_outer_wheel_l_over_v" in df
    # 60 m into the curve the force has settled to the curve's steady state (the seed's Table
    # 5.1 comparison; within 1 %).
    assert s.lead_outer_force_n[-1] == pytest.approx(s.steady["wheelsets"][0]["outer_wheel_lateral_n"], rel=0.01)


def test_simulate_a_route_spec_with_events_and_the_cli_summary(cli, tmp_path):
    """A route spec, the integrator and the summary: the same numbers as `railcurve simulate
    --json` (to 1e-9 relative: the same library call), and the flange-contact event in the
    spiral."""
    m = rc.Model("conventional")
    route = "tangent:5m,spiral:20m,curve:10deg:10m,superelevation:6in"
    s = m.simulate(track=route, speed_fps=45, integrator="dopri5", rtol=1e-7)
    assert s.completed and s.summary["integrator"] == "dopri5"
    kinds = [e["kind"] for e in s.events]
    assert "flange_contact_onset" in kinds
    code, out, err = run_cli(
        cli, "simulate", "conventional", "--track", route, "--speed-fps", "45",
        "--integrator", "dopri5", "--rtol", "1e-7", "--json", "--out", str(tmp_path / "sim"),
    )
    assert code == 0, err
    j = json.loads(out)
    for k in ("peak_flange_force_n", "peak_l_over_v", "max_flanging_work_n"):
        assert s.summary[k] == pytest.approx(j[k], rel=1e-9)
    assert len(j["events"]) == len(s.events)
    with pytest.raises(rc.InputError, match="unknown integrator"):
        m.simulate(track=route, speed_fps=45, integrator="euler")
    with pytest.raises(rc.InputError, match="no DOF"):
        m.simulate(track=route, speed_fps=45, perturb="ws[lead].q=1mm")


def test_sweep_table():
    m = rc.Model("conventional")
    sw = m.sweep("k_px=1e4 lbf/ft:1e7 lbf/ft:20", log=True, curve_deg=[5, 10])
    df = sw.to_pandas()
    assert len(df) == 40 and df["converged"].all()
    assert list(df["curve"].unique()) == ["5°", "10°"]
    a = sw.array("flanging_work_n")
    assert a.shape == (2, 20)
    # Sharper curve, more work at the flanging wheel, at every stiffness.
    assert np.all(a[1] > a[0])


def test_bad_input_raises_with_the_cli_message(cli):
    with pytest.raises(rc.InputError) as e:
        rc.Model("conventionl")
    code, _, err = run_cli(cli, "params", "conventionl")
    assert code == 2 and str(e.value) in err
    with pytest.raises(rc.InputError, match="kpx.*did you mean `k_px`"):
        rc.Model("conventional", set={"kpx": 1})
    with pytest.raises(rc.InputError, match="k_px.*unknown unit `fx`"):
        rc.Model("conventional", set={"k_px": "5e5 lbf/fx"})
    m = rc.Model("conventional")
    with pytest.raises(rc.InputError):
        m.steady(curve_deg=10, speed_fps=45, speed_mps=13)
    with pytest.raises(TypeError, match="sped_fps"):
        m.steady(curve_deg=10, sped_fps=45)
    with pytest.raises(rc.InputError, match="unknown case keyword.*sped_fps"):
        m.critical_speed(curve={"curve_deg": 5, "sped_fps": 45})
    with pytest.raises(rc.InputError, match="--vary"):
        m.sweep("k_px=1:2")
    with pytest.raises(rc.InputError, match="FRA track classes"):
        m.simulate(fra_class=9)
    with pytest.raises(rc.InputError, match="every_m"):
        m.simulate(every_m=1e-9)
    with pytest.raises(rc.InputError):
        rc.creep(a_mm=-1, b_mm=5, normal_n=1, xi=0, eta=0, spin_per_m=0, mu=0.3)
    with pytest.raises(rc.InputError, match="model file"):
        rc.Model.from_file("/nonexistent/truck.rcm")
    # Physically absurd cases are refused by the library itself, with the bound named.
    with pytest.raises(rc.InputError, match="200 m/s"):
        m.steady(curve_deg=10, speed_fps=1e5)
    with pytest.raises(rc.InputError, match="1000 m/s"):
        m.eigen(speed_mps=1e308)
    with pytest.raises(rc.InputError, match="radius"):
        m.steady(radius_m=1e-9, speed_mps=10)
    assert issubclass(rc.InputError, ValueError)


def test_non_convergence_is_an_exception_with_status_or_a_flagged_result():
    # Within the physical bounds, but a carbody centre of mass 3.5 m high unloads the inner
    # wheels at 12 in of cant deficiency.
    m = rc.Model("conventional").with_params(h_c=3.5)
    case = dict(curve_deg=10, cant_deficiency_in=12, superelevation_in=0)
    with pytest.raises(rc.NotConverged) as e:
        m.steady(**case)
    assert e.value.status["kind"] == "not_converged"
    assert e.value.statistics["iterations"] > 0
    r = m.steady(check=False, **case)
    assert not r.converged and r.flanging_wheel_work_n is None


def test_panics_do_not_cross_the_boundary():
    with pytest.raises(rc.InternalError, match="deliberate test panic"):
        rc._core._panic_for_tests()
    # The module still works afterwards.
    assert rc.models()


def test_threads_run_in_parallel_and_agree():
    """Eight solves on four threads give the sequential numbers, and the GIL is released while
    Rust computes: the main thread keeps running Python during a long call."""
    base = rc.Model("conventional")
    ks = [1e6 * (i + 1) for i in range(8)]
    seq = [base.with_params(k_px=k).steady(curve_deg=10, superelevation_in=6, cant_deficiency_in=0).flanging_wheel_work_n for k in ks]
    out = [None] * len(ks)

    def work(i):
        out[i] = base.with_params(k_px=ks[i]).steady(curve_deg=10, superelevation_in=6, cant_deficiency_in=0).flanging_wheel_work_n

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(ks))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == seq
    inside = threading.Event()
    done = threading.Event()

    def long_call():
        inside.set()
        base.sweep("k_px=1e4 lbf/ft:1e7 lbf/ft:400", log=True, curve_deg=[2.5, 5, 10, 20])
        done.set()

    t = threading.Thread(target=long_call)
    t.start()
    inside.wait()
    ticks = 0
    while not done.is_set():
        ticks += 1
    t.join()
    assert ticks > 1000, f"the main thread ran only {ticks} loop iterations during the call"


def test_roughness_percentiles_are_numpys():
    m = rc.Model("conventional")
    r = m.roughness(realisations=4, fra_class=6, mu_range=(0.3, 0.5), tangent_m=5, spiral_ft=30, curve_m=5, every_m=1.0)
    df = r.to_pandas()
    assert r.completed == 4 and len(df) == 4
    assert df["mu"].between(0.3, 0.5).all()
    for metric in r.metrics:
        x = df[metric["name"]].to_numpy()
        for p in (50, 90, 95, 99):
            assert metric["percentiles"][f"p{p}"] == pytest.approx(np.percentile(x, p), rel=1e-12)
        assert metric["mean"] == pytest.approx(x.mean(), rel=1e-12)
        assert metric["std"] == pytest.approx(x.std(ddof=1), rel=1e-9)
    # Friction drives the work at the flanging wheel: the highest μ gives the most work. (The
    # peak lateral force over FRA class 6 alignment is set by flange impacts, not by μ.)
    assert df["peak_flanging_work_n"].idxmax() == df["mu"].idxmax()
