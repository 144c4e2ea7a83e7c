#!/bin/sh
# Scaling report: solve time and nodes of our branch and bound against HiGHS (and Gurobi,
# if gurobipy imports) versus the horizon K and the number of agents N, for every
# disjunction encoding and both controller kinds (issue 4, "Performance").
# Builds the release CLI once, installs highspy (PyPI) if missing, then runs
# scripts/bench-scaling.py with the given arguments (e.g. --quick for a smoke test).
# Output: a markdown table on stdout, target/scaling/results.json and target/scaling/table.md.
set -e
cd "$(dirname "$0")/.."
cargo build --release --bin riskstl
python3 -c "import highspy" 2>/dev/null || python3 -m pip install --quiet highspy
python3 -c "import gurobipy" 2>/dev/null || python3 -m pip install --quiet gurobipy \
    || echo "gurobipy not installable: Gurobi column left out"
exec python3 scripts/bench-scaling.py "$@"
