#!/bin/sh
# Our branch and bound vs HiGHS and Gurobi on the paper's MPC steps (same MPS files, same
# run); see scripts/bench-paper-steps.py. Installs highspy and gurobipy (PyPI) if missing.
set -e
cd "$(dirname "$0")/.."
python3 -c "import highspy" 2>/dev/null || python3 -m pip install --quiet highspy
python3 -c "import gurobipy" 2>/dev/null || python3 -m pip install --quiet gurobipy || true
cargo build --release --bin riskstl
python3 scripts/bench-paper-steps.py target/release/riskstl target/paper-steps "$@"
