#!/usr/bin/env bash
# The incremental `cargo build --release` after touching one model file (issue 14, suite 7):
# one build to start from, then N times: touch FILE, time the rebuild, and list what cargo
# recompiled. Every model of the models crate is one `include_model!` of that crate, so
# touching any of its files re-expands all of them (rigid and flexible-rail variants) and
# recompiles the crate and every crate above it (analysis, report, cli); the proc-macro's own
# share is `cargo bench --bench compile`'s `macro_expansion`.
#
# Usage: benches/incremental.sh [FILE] [N]     (default models/rcm/conventional.rcm, 3)
set -euo pipefail
cd "$(dirname "$0")/.."
file="${1:-models/rcm/conventional.rcm}"
n="${2:-3}"
test -f "$file" || { echo "no such file: $file" >&2; exit 2; }
cargo build --release --quiet
for i in $(seq "$n"); do
    touch "$file"
    start="$(date +%s.%N)"
    out="$(cargo build --release 2>&1)"
    end="$(date +%s.%N)"
    crates="$(printf '%s\n' "$out" | awk '/Compiling/ {print $2}' | paste -sd, -)"
    awk -v s="$start" -v e="$end" -v i="$i" -v c="$crates" -v f="$file" \
        'BEGIN { printf "run %d: touch %s -> cargo build --release %.1f s (recompiled: %s)\n", i, f, e - s, c }'
done
