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
# The criterion suites (the CasADi peer, `peer_casadi`, has its own runner: benches/peers/run.sh).
suites=()
for s in models contact_wheel contact steady stability dynamics compile; do
    suites+=(--bench "$s")
done
cargo bench -p railcurve "${suites[@]}" --no-run --quiet
since="$(date +%s)"
RAILCURVE_BENCH_QUICK=1 RAILCURVE_BENCH_CLOCK="${RAILCURVE_BENCH_CLOCK:-cpu}" cargo bench -p railcurve "${suites[@]}" 2>&1 | tee "$log"
python3 benches/summary.py --since "$since" | tee -a "$log"
# The scaling suite, short (criterion's `--quick` and a short median budget), on the same clock.
RAILCURVE_BENCH_QUICK=1 RAILCURVE_BENCH_CLOCK="${RAILCURVE_BENCH_CLOCK:-cpu}" cargo bench -p railcurve --bench scaling -- --quick 2>&1 | tee -a "$log"
echo "whole set: $(( $(date +%s) - since )) s of measurement (build excluded)" | tee -a "$log"
