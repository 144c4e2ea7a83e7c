#!/bin/sh
# LP speed at scale (issue 10): our branch and bound (dual simplex + basis LU) against
# HiGHS on the same large LPs, in the same run.
#
# Installs highspy (PyPI) if missing, runs `cargo bench --bench lp_scale` (writes
# target/lp-scale/*.mps and our times to target/lp-scale/riskstl.json), then solves the
# same MPS files with HiGHS (threads=1; default settings, again with presolve off,
# since our LP has no presolve, and with its interior-point method, solver=ipm, the
# reference for our default engine, which gives these LPs to Clarabel) and prints a
# table with the ratios and whether the objectives agree (relative 1e-6). HiGHS, like
# ours, keeps the best of LP_SCALE_REPEATS solves. Wall and CPU seconds are both shown (the machine may
# be shared; the CPU ratio is the fairer one then).
#
# Usage: scripts/bench-lp-scale.sh            (all instances)
#        LP_SCALE_ONLY=rand_1000 scripts/bench-lp-scale.sh
#        LP_SCALE_STEPS=100,300 scripts/bench-lp-scale.sh
#        LP_SCALE_SKIP_RUST=1 scripts/bench-lp-scale.sh   (HiGHS on the files already there)
#        LP_SCALE_ENGINE=simplex scripts/bench-lp-scale.sh   (our dual simplex alone)
# Other variables: see benches/lp_scale.rs. Table also in target/lp-scale/table.md.
set -e
cd "$(dirname "$0")/.."
python3 -c "import highspy" 2>/dev/null || python3 -m pip install --quiet highspy
if [ -z "$LP_SCALE_SKIP_RUST" ]; then
    cargo bench --bench lp_scale
fi
exec python3 - target/lp-scale <<'EOF'
import json
import os
import sys
import time

import highspy


REPEATS = max(1, int(os.environ.get("LP_SCALE_REPEATS", "1")))


def solve(path, presolve, solver="choose"):
    """Best of LP_SCALE_REPEATS solves (as for ours): (wall, cpu, status, obj, iters)."""
    runs = [solve_once(path, presolve, solver) for _ in range(REPEATS)]
    return min(runs, key=lambda r: r[1])


def solve_once(path, presolve, solver):
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("threads", 1)
    h.setOptionValue("time_limit", 600.0)
    h.setOptionValue("solver", solver)
    if not presolve:
        h.setOptionValue("presolve", "off")
    h.readModel(path)
    t0, c0 = time.perf_counter(), time.process_time()
    h.run()
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    info = h.getInfo()
    status = h.modelStatusToString(h.getModelStatus())
    return dt, dc, status, info.objective_function_value, info.simplex_iteration_count


d = sys.argv[1]
ours = {}
jp = os.path.join(d, "riskstl.json")
if os.path.exists(jp):
    with open(jp) as f:
        ours = json.load(f)
names = [n[:-4] for n in sorted(os.listdir(d)) if n.endswith(".mps")]
if ours:
    names = [n for n in names if n in ours]
lines = [
    "| problem | rows | cols | nnz | ours s (cpu) | ours iters | HiGHS s (cpu) | HiGHS iters |"
    " ratio (cpu) | HiGHS no-presolve s (cpu) | ratio (cpu) | HiGHS ipm s (cpu) | ratio (cpu) |"
    " objectives |",
    "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
]
print(lines[0])
print(lines[1])
for stem in names:
    path = os.path.join(d, stem + ".mps")
    dt, dc, st, obj, it = solve(path, True)
    dn, dnc, stn, objn, itn = solve(path, False)
    di, dic, sti, obji, iti = solve(path, True, "ipm")
    o = ours.get(stem, {})
    ts = o.get("seconds")
    tc = o.get("cpu_seconds") or ts
    oo = o.get("objective")
    if oo is None:
        agree = f"ours {o.get('status', '-')}, HiGHS {st}"
    else:
        rel = abs(oo - obj) / max(1.0, abs(obj))
        agree = ("agree" if rel <= 1e-6 else "DIFFER") + f" ({rel:.1e})"

    def ratio(a, b):
        return f"{a / b:.2f}" if a and b > 0 else "-"

    r1 = f"{ratio(ts, dt)} ({ratio(tc, dc)})"
    r2 = f"{ratio(ts, dn)} ({ratio(tc, dnc)})"
    r3 = f"{ratio(ts, di)} ({ratio(tc, dic)})"
    tss = f"{ts:.3f} ({tc:.2f})" if ts else "-"
    line = (
        f"| {stem} | {o.get('rows', '-')} | {o.get('cols', '-')} | {o.get('nnz', '-')} | "
        f"{tss} | {o.get('iterations', '-')} | {dt:.3f} ({dc:.2f}) | {it} | {r1} | "
        f"{dn:.3f} ({dnc:.2f}) | {r2} | {di:.3f} ({dic:.2f}) | {r3} | {agree} |"
    )
    lines.append(line)
    print(line, flush=True)
with open(os.path.join(d, "table.md"), "w") as f:
    f.write("\n".join(lines) + "\n")
EOF
