#!/usr/bin/env bash
# Robustness benchmark against RTAMT (issue 2): installs RTAMT with pip if needed, runs
# the riskstl benchmark (release mode) and the RTAMT script on identical traces, and
# prints the per-case speed ratio. Usage: scripts/bench-rtamt.sh [--sizes 10000,100000]
set -euo pipefail
cd "$(dirname "$0")/.."
if ! python3 -c "import rtamt" 2>/dev/null; then
  python3 -m pip install --quiet rtamt
fi
out="$(mktemp)"
trap 'rm -f "$out"' EXIT
cargo bench --bench robustness | tee "$out"
python3 scripts/bench-rtamt.py "$out" "$@"
