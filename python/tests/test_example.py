"""The notebook-style example reproduces the baseline study of the command line."""

import csv
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_baseline_example_matches_the_cli_study(cli, tmp_path):
    pytest.importorskip("matplotlib")
    ex = ROOT / "examples" / "python" / "baseline_work_vs_curvature.py"
    p = subprocess.run([sys.executable, str(ex), str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "baseline_work_vs_curvature.png").stat().st_size > 10_000
    ours = list(csv.DictReader(open(tmp_path / "baseline_work_vs_curvature.csv")))
    assert len(ours) == 24  # 3 designs × 2 wheels × 4 curves
    report = tmp_path / "report"
    p = subprocess.run([cli, "study", "baseline", "--out", str(report)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    ref = {
        (r["design"], r["profile"], float(r["curve_deg"])): float(r["flanging_wheel_work_n"])
        for r in csv.DictReader(open(report / "baseline.csv"))
    }
    for r in ours:
        want = ref[(r["design"], r["profile"], float(r["curve_deg"]))]
        # baseline.csv carries 7 significant digits.
        assert float(r["flanging_wheel_work_n"]) == pytest.approx(want, rel=1e-6), r
