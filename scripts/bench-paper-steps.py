#!/usr/bin/env python3
"""Our branch and bound against HiGHS (highspy) and, when it imports, Gurobi (gurobipy,
its size-limited pip licence) on the paper's MPC step problems, in the same run.

`riskstl milp export paper --kind K --step T` writes each problem as MPS; every solver
gets the identical file, one thread, its default relative gap (1e-4 for all three) and
no time limit. Times are the best of 3 solves, without reading the file. Objectives must
agree within 1e-3 (relative), otherwise the script stops with an error.

Usage: scripts/bench-paper-steps.sh  (builds riskstl, installs highspy/gurobipy if missing)
       python3 scripts/bench-paper-steps.py RISKSTL_BINARY OUT_DIR [STEPS...]
"""
import json
import os
import subprocess
import sys
import time

import highspy

try:
    import gurobipy as gp
except ImportError:  # the comparison then runs without Gurobi
    gp = None

REPEAT = 3


def best_of(f):
    best = None
    for _ in range(REPEAT):
        r = f()
        if best is None or r[0] < best[0]:
            best = r
    return best


def highs(path):
    def once():
        h = highspy.Highs()
        h.setOptionValue("output_flag", False)
        h.setOptionValue("threads", 1)
        h.readModel(path)
        t = time.perf_counter()
        h.run()
        dt = time.perf_counter() - t
        return dt, h.getInfo().objective_function_value, h.getInfo().mip_node_count
    return best_of(once)


def gurobi(path):
    if gp is None:
        return None

    def once():
        env = gp.Env(empty=True)
        env.setParam("OutputFlag", 0)
        env.start()
        m = gp.read(path, env=env)
        m.Params.Threads = 1
        t = time.perf_counter()
        m.optimize()
        dt = time.perf_counter() - t
        return dt, m.ObjVal, int(m.NodeCount)
    try:
        return best_of(once)
    except gp.GurobiError as e:  # e.g. over the size-limited licence
        print(f"gurobi: {e}", file=sys.stderr)
        return None


def ours(binary, path):
    def once():
        out = subprocess.check_output([binary, "milp", "solve", path])
        o = json.loads(out)
        return o["time_ms"] / 1000.0, o["objective"], o["nodes"]
    return best_of(once)


def main():
    binary, out_dir = sys.argv[1], sys.argv[2]
    steps = [int(s) for s in sys.argv[3:]] or [0, 1, 3, 5]
    os.makedirs(out_dir, exist_ok=True)
    print("| problem | riskstl s (nodes) | HiGHS s (nodes) | Gurobi s (nodes) "
          "| riskstl/HiGHS | riskstl/Gurobi |")
    print("|---|---|---|---|---|---|")
    for step in steps:
        for kind in ["nominal", "tightened"]:
            path = os.path.join(out_dir, f"paper_step{step}_{kind}.mps")
            subprocess.check_output([binary, "milp", "export", "paper", "--kind", kind,
                                     "--step", str(step), "--out", path])
            a, b, c = ours(binary, path), highs(path), gurobi(path)
            for other in [b, c]:
                if other and abs(a[1] - other[1]) > 1e-3 * (1 + abs(other[1])):
                    sys.exit(f"{path}: objective {a[1]} vs {other[1]}")
            gs = f"{c[0]:.3f} ({c[2]})" if c else "-"
            gr = f"{a[0] / c[0]:.2f}" if c else "-"
            print(f"| step {step} {kind} | {a[0]:.3f} ({a[2]}) | {b[0]:.3f} ({b[2]}) | {gs} "
                  f"| {a[0] / b[0]:.2f} | {gr} |", flush=True)


if __name__ == "__main__":
    main()
