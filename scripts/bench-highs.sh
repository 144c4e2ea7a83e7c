#!/bin/sh
# Benchmark our branch and bound against HiGHS on the same MPS files.
# Installs highspy (PyPI) if missing, runs the Rust bench (writes target/milp-bench/*.mps
# and riskstl.json), then solves the files with HiGHS and prints the time ratio.
set -e
cd "$(dirname "$0")/.."
python3 -c "import highspy" 2>/dev/null || python3 -m pip install --quiet highspy
cargo bench --bench milp
python3 scripts/bench-highs.py target/milp-bench
