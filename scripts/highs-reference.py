#!/usr/bin/env python3
"""Reference statuses and optima from HiGHS (highspy) for the MPS files in a directory.

Usage: python3 scripts/highs-reference.py DIR
Writes DIR/highs.json: {file name: {"status": ..., "objective": ...}} with the status one
of Optimal, Infeasible, Unbounded (other HiGHS outcomes are passed through by name).

HiGHS may answer "Primal infeasible or unbounded" (from presolve or the MIP solver); the
script then decides it exactly: it re-solves without presolve and, if still undecided,
solves the feasibility problem (zero objective): feasible means Unbounded.
Gaps are set to 1e-9 so that MILP optima are proven, not within HiGHS's default 1e-4.
tests/milp_highs_crosscheck.rs runs this script; scripts/test installs highspy.
"""
import json
import os
import sys

import highspy

NAMES = {
    "Optimal": "Optimal",
    "Infeasible": "Infeasible",
    "Unbounded": "Unbounded",
}


def run(path, presolve=True, zero_objective=False):
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("threads", 1)
    h.setOptionValue("mip_rel_gap", 1e-9)
    h.setOptionValue("mip_abs_gap", 1e-9)
    h.setOptionValue("time_limit", 60.0)
    if not presolve:
        h.setOptionValue("presolve", "off")
    h.readModel(path)
    if zero_objective:
        lp = h.getLp()
        n = lp.num_col_
        h.changeColsCost(n, list(range(n)), [0.0] * n)
        h.changeObjectiveOffset(0.0)
    h.run()
    status = h.modelStatusToString(h.getModelStatus())
    return status, h.getInfo().objective_function_value


def reference(path):
    undecided = "Primal infeasible or unbounded"
    status, obj = run(path)
    if status == undecided:
        status, obj = run(path, presolve=False)
    if status == undecided:
        fstatus, _ = run(path, presolve=False, zero_objective=True)
        status = "Unbounded" if fstatus == "Optimal" else fstatus
    name = NAMES.get(status, status)
    return {"status": name, "objective": obj if name == "Optimal" else None}


def main():
    d = sys.argv[1]
    out = {}
    for name in sorted(os.listdir(d)):
        if name.endswith(".mps"):
            out[name] = reference(os.path.join(d, name))
    with open(os.path.join(d, "highs.json"), "w") as f:
        json.dump(out, f, indent=0)


if __name__ == "__main__":
    main()
