"""Per-call overhead of the Python package against the Rust work underneath.

Run: python python/bench/overhead.py   (after `maturin develop --release`)

For one steady-curving case (the conventional truck, 10°, 6 in, 45 ft/s) it times, as medians
of many calls in one process:
  rust     — the Rust side of the call: model set-up (tables cached), solve, JSON encoding,
             measured inside Rust;
  core     — the extension call `_core.steady` seen from Python (rust + argument passing and
             the GIL release/re-acquire);
  wrapper  — `Model.steady` (core + json.loads + the result object).
and reports the overheads core − rust and wrapper − rust in µs. Numbers are for this machine;
compare ratios, not absolute values, across machines.
"""

import json
import statistics
import time

import railcurve as rc
from railcurve import _core


def main(n=400):
    m = rc.Model("conventional", deck="transit-baseline")
    case = {"curve_deg": 10.0, "superelevation_in": 6.0, "speed_fps": 45.0}
    cj = json.dumps(case)
    m.steady(**case)  # warm the table cache
    rust, core, wrap, setup, solve, encode = [], [], [], [], [], []
    # Interleaved, so that the machine's drift affects the three alike.
    for _ in range(n):
        t = json.loads(_core.timed_steady(m._json, cj))
        setup.append(1e6 * t["setup_s"])
        solve.append(1e6 * t["solve_s"])
        encode.append(1e6 * t["encode_s"])
        rust.append(setup[-1] + solve[-1] + encode[-1])
        t0 = time.perf_counter()
        _core.steady(m._json, cj)
        t1 = time.perf_counter()
        m.steady(**case)
        t2 = time.perf_counter()
        core.append(1e6 * (t1 - t0))
        wrap.append(1e6 * (t2 - t1))
    med = statistics.median
    r, c, w = med(rust), med(core), med(wrap)
    print(f"steady, conventional, 10 deg, 6 in, 45 ft/s; medians of {n} interleaved calls")
    print(f"  rust side: {r:.0f} us (set-up {med(setup):.0f}, solve {med(solve):.0f}, encode {med(encode):.0f})")
    print(f"  _core.steady from Python: {c:.0f} us (overhead {c - r:.0f} us)")
    print(f"  Model.steady:             {w:.0f} us (overhead {w - r:.0f} us = {100 * (w - r) / r:.1f} % of the Rust work)")


if __name__ == "__main__":
    main()
