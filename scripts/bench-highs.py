#!/usr/bin/env python3
"""Solve the MPS files written by `cargo bench --bench milp` with HiGHS (highspy) and
print HiGHS's time next to ours (target/milp-bench/riskstl.json) with the ratio.

Usage: scripts/bench-highs.sh   (installs highspy, runs the Rust bench, then this)
       python3 scripts/bench-highs.py [DIR]   (default target/milp-bench)
"""
import json
import os
import sys
import time

import highspy


def solve(path, threads=1, time_limit=60.0):
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("threads", threads)
    h.setOptionValue("time_limit", time_limit)
    h.readModel(path)
    t0 = time.perf_counter()
    h.run()
    dt = time.perf_counter() - t0
    info = h.getInfo()
    status = h.modelStatusToString(h.getModelStatus())
    return dt, status, info.objective_function_value, info.mip_node_count


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "target/milp-bench"
    ours = {}
    jp = os.path.join(d, "riskstl.json")
    if os.path.exists(jp):
        with open(jp) as f:
            ours = json.load(f)
    print(f"{'problem':<22} {'HiGHS s':>9} {'status':<10} {'objective':>12} {'nodes':>7}"
          f" {'riskstl s':>10} {'riskstl obj':>12} {'ratio':>7}")
    for name in sorted(os.listdir(d)):
        if not name.endswith(".mps"):
            continue
        stem = name[:-4]
        best = None
        for _ in range(3):
            r = solve(os.path.join(d, name))
            if best is None or r[0] < best[0]:
                best = r
            if r[0] > 2.0:
                break
        dt, status, obj, nodes = best
        o = ours.get(stem, {})
        ts = o.get("seconds")
        ratio = f"{ts / dt:7.2f}" if ts else "      -"
        tss = f"{ts:10.4f}" if ts else "         -"
        oo = o.get("objective")
        oos = f"{oo:12.6f}" if oo is not None else "           -"
        print(f"{stem:<22} {dt:9.4f} {status:<10} {obj:12.6f} {nodes:7d} {tss} {oos} {ratio}")


if __name__ == "__main__":
    main()
