#!/usr/bin/env bash
# Every criterion suite of the library in the quick mode (RAILCURVE_BENCH_QUICK=1: 10 samples
# of about 0.6 s per benchmark, the slowest cases left out; see benches/support/mod.rs), one
# after another in one `cargo bench` run, then a table of the medians of this run
# (benches/summary.py). The suites' own printed lines (operation counts, ratios measured side by
# side, real-time factors, critical speeds) are in the log. The clock is the measuring thread's CPU
# time unless RAILCURVE_BENCH_CLOCK says otherwise (`RAILCURVE_BENCH_CLOCK=wall`): on a shared,
# busy machine wall-clock time counts the time other processes run.
#
# Usage: benches/quick.sh [LOG]        (default target/bench-quick.log)
set -euo pipefail
cd "$(dirname "$0")/.."
log="${1:-target/bench-quick.log}"
mkdir -p "$(dirname "$log")"
cargo bench -p railcurve --benches --no-run --quiet
since="$(date +%s)"
RAILCURVE_BENCH_QUICK=1 RAILCURVE_BENCH_CLOCK="${RAILCURVE_BENCH_CLOCK:-cpu}" cargo bench -p railcurve --benches 2>&1 | tee "$log"
echo "whole set: $(( $(date +%s) - since )) s of measurement (build excluded)" | tee -a "$log"
python3 benches/summary.py --since "$since" | tee -a "$log"
