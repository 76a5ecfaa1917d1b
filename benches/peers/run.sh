#!/usr/bin/env bash
# The CasADi peer, side by side with railcurve's generated code (benches/peers/README.md).
#
#   benches/peers/run.sh [MODEL ...]      (default: wheelset conventional vehicle-conventional)
#
# 1. railcurve's side (release bench build): exports the IR, inputs and outputs and times the
#    generated code and the runtime's Newton -> target/peer/MODEL.json;
# 2. the CasADi side (venv target/peer-venv with casadi and numpy, created if missing):
#    translates the IR into SX, generates C, compiles it at -O3, times it with harness.c,
#    checks agreement to 1e-9 and writes target/peer/results.{md,json}.
# PEER_REPS (default 51) sets the number of timed batches on both sides.
set -euo pipefail
cd "$(dirname "$0")/../.."
out="target/peer"
venv="target/peer-venv"
mkdir -p "$out"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check casadi numpy
fi
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)" | tee "$out/load.txt"
cargo bench --quiet -p railcurve --bench peer_casadi -- "$PWD/$out" "$@"
"$venv/bin/python" benches/peers/casadi_peer.py "$out" "$@"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/load.txt"
