#!/usr/bin/env bash
# The CasADi peer, side by side with railcurve's generated code (benches/peers/README.md).
#
#   benches/peers/run.sh [MODEL ...]      (default: wheelset conventional vehicle-conventional)
#
# Per round (PEER_ROUNDS, default 3):
# 1. railcurve's side (release bench build): exports the IR, inputs and outputs and times the
#    generated code and the runtime's Newton -> target/peer/round-R/MODEL.json;
# 2. the CasADi side (venv target/peer-venv with casadi and numpy, created if missing):
#    translates the IR into SX, generates C, compiles it at -O3, times it with harness.c,
#    checks agreement to 1e-9 -> target/peer/round-R/results.{md,json}.
# Then the medians over the rounds -> target/peer/results.md.
# PEER_REPS (default 51) sets the number of timed batches of every figure on both sides.
set -euo pipefail
cd "$(dirname "$0")/../.."
out="target/peer"
venv="target/peer-venv"
rounds="${PEER_ROUNDS:-3}"
mkdir -p "$out"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --disable-pip-version-check casadi numpy
fi
cargo bench --no-run --quiet -p railcurve --bench peer_casadi
echo "$(date -u) load before: $(cut -d' ' -f1-3 /proc/loadavg)" | tee "$out/load.txt"
dirs=()
for r in $(seq 1 "$rounds"); do
    d="$out/round-$r"
    mkdir -p "$d"
    cargo bench --quiet -p railcurve --bench peer_casadi -- "$PWD/$d" "$@"
    "$venv/bin/python" benches/peers/casadi_peer.py "$d" "$@" > /dev/null
    dirs+=("$d")
done
echo "$(date -u) load after: $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$out/load.txt"
"$venv/bin/python" benches/peers/casadi_peer.py --summary "$out" "${dirs[@]}"
