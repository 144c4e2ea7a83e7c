#!/usr/bin/env python3
"""Scaling of our MILP engine against HiGHS and Gurobi (issue 4, "Performance", last bullet).

Generates paper-like scenarios with N agents (1..4) and an MPC horizon of K control steps
(control period 0.2 s, so len(phi) = K), exports the first MPC step's MILP of each
(scenario, encoding, kind) with `riskstl milp export`, solves the identical MPS file with
`riskstl milp solve` (ours), HiGHS (highspy) and Gurobi (gurobipy, if it imports), checks
that the objectives agree, and prints a markdown table (also target/scaling/results.json).

The scenario family (N agents, K steps, T = 0.2 K s), everything else from the paper preset:
  * agent i: 2-D double integrator at rest at (-1.5, -0.25) - (i-1) (0.5, 0.75), i.e. the
    paper's (-1.5, -0.25) and (-2, -1) for N = 2, continued along the same diagonal;
  * G[0,T] (avoid1 & ... & avoidN)  (unit-square obstacle at (0, 0));
  * F[Tr,T] reach                   (agent 1 in the unit square at (2, 0)), Tr = round(2K/3)*0.2;
  * G[Tf,T] (formation_12 & ...)    (|p_i - p_{i+1}|_inf <= 1), Tf = round(K/3)*0.2 (N >= 2);
  * dynamics, input/state bounds, noise per velocity state, deltas, tightening, cost and
    solver settings copied from `riskstl scenario show paper`.
For N = 2, K = 15 this is the paper preset: the script checks that the exported MPS files
are byte-identical to `riskstl milp export paper` (both kinds) and stops otherwise.

Encodings: big-m and trajectory-hull (full grid); also convex-hull with --quick or
--encodings (it is trajectory-hull plus a local hull at one-step disjunctions: larger,
slower in every quick cell, same optimum).

Solver settings: ours `--time-limit 60` (default gaps: rel 1e-4, abs 1e-6); HiGHS threads=1,
time_limit=60 (default mip_rel_gap 1e-4); Gurobi Threads=1, TimeLimit=60 (default MIPGap
1e-4). A time-out at (N, K) skips that solver on every cell with N' >= N and K' >= K of the
same encoding and kind (reported "> 60 s"). `--budget S` stops starting new solves after S s
of wall time (reported "not run").

Usage: scripts/bench-scaling.sh [--quick]   (builds, installs highspy, then this)
       python3 scripts/bench-scaling.py [--quick] [--budget S] [--time-limit S]
                                        [--agents 1,2] [--steps 10,20] [--encodings big-m]
                                        [--kinds nominal] [--solvers highs,gurobi]
                                        [--no-gurobi] [--out DIR]
       python3 scripts/bench-scaling.py --table-from A/results.json B/results.json
                                        (merge earlier runs into one table)
Exit status 1 if any two solvers disagree (objective or feasibility).
"""
import argparse
import json
import os
import subprocess
import sys
import time

import highspy

try:
    import gurobipy
except ImportError:  # gurobipy is optional
    gurobipy = None

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
RISKSTL = os.path.join(ROOT, "target", "release", "riskstl")
PERIOD = 0.2
ENCODINGS = ["big-m", "trajectory-hull", "convex-hull"]
# convex-hull = trajectory-hull plus the local hull at one-step disjunctions: larger and
# slower in every cell of the quick grid, same optimum; left out of the full grid for time.
FULL_ENCODINGS = ["big-m", "trajectory-hull"]
KINDS = ["nominal", "tightened"]
FULL_AGENTS = [1, 2, 3, 4]
FULL_STEPS = [10, 20, 30, 40, 60]
QUICK_AGENTS = [1, 2]
QUICK_STEPS = [10, 15, 20]
REL_TOL = 1e-3


def run_cli(*args, timeout=None):
    """Run riskstl with args; return stdout (raises on a non-zero exit)."""
    p = subprocess.run([RISKSTL, *args], capture_output=True, text=True, timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError(f"riskstl {' '.join(args)} failed: {p.stderr.strip()}")
    return p.stdout


def seconds(steps):
    """Time in seconds of a step count, written exactly (steps * 0.2 = steps / 5)."""
    return f"{steps / 5:g}"


# ---------------------------------------------------------------- scenario generator


def formula_text(n, k):
    """The STL text for n agents over k steps (the paper's eq. ex_formula for n=2, k=15)."""
    t_end = seconds(k)
    t_reach = seconds(round(2 * k / 3))
    t_form = seconds(round(k / 3))
    lines = [f"# {n} agent(s), {k} steps of {PERIOD} s: avoid the unit square at (0,0),",
             "# agent 1 reaches the unit square at (2,0), consecutive agents within inf-distance 1."]
    for i in range(1, n + 1):
        lines.append(f"let avoid{i} = x{i} <= -0.5 | x{i} >= 0.5 | y{i} <= -0.5 | y{i} >= 0.5;")
    lines.append("let reach = x1 >= 1.5 & x1 <= 2.5 & y1 >= -0.5 & y1 <= 0.5;")
    for i in range(1, n):
        a, b = i, i + 1
        lines.append(f"let {formation_name(i)} = x{a} - x{b} <= 1 & x{a} - x{b} >= -1"
                     f" & y{a} - y{b} <= 1 & y{a} - y{b} >= -1;")
    avoids = " & ".join(f"avoid{i}" for i in range(1, n + 1))
    lines.append(f"let safety = G[0,{t_end}]({avoids});")
    lines.append(f"let goal = F[{t_reach},{t_end}] reach;")
    top = ["safety", "goal"]
    if n >= 2:
        forms = " & ".join(formation_name(i) for i in range(1, n))
        if n > 2:
            forms = f"({forms})"
        lines.append(f"let keep_formation = G[{t_form},{t_end}] {forms};")
        top.append("keep_formation")
    lines.append(" & ".join(top))
    return "\n".join(lines) + "\n"


def formation_name(i):
    """Definition name of the formation of agents i and i+1 (the paper's name for 1-2)."""
    return "formation" if i == 1 else f"formation{i}{i + 1}"


def scenario(paper, n, k, encoding):
    """Scenario dict with n agents and k steps, everything else as in the paper preset."""
    template = paper["agents"][0]
    agents = []
    for i in range(n):
        a = json.loads(json.dumps(template))
        a["name"] = str(i + 1)
        a["initial_state"] = [-1.5 - 0.5 * i, -0.25 - 0.75 * i, 0.0, 0.0]
        agents.append(a)
    dist = json.loads(json.dumps(paper["disturbance"]))
    dist["states"] = [f"v{c}{i}" for i in range(1, n + 1) for c in "xy"]
    rb = paper["risk_bounds"]["definitions"]
    defs = {f"avoid{i}": rb["avoid1"] for i in range(1, n + 1)}
    defs["reach"] = rb["reach"]
    for i in range(1, n):
        defs[formation_name(i)] = rb["formation"]
    s = json.loads(json.dumps(paper))
    s.update({
        "name": f"scaling-n{n}-k{k}",
        "description": f"Paper-like scaling scenario: {n} agent(s), {k} control steps "
                       f"(generated by scripts/bench-scaling.py).",
        "agents": agents,
        "disturbance": dist,
        "formula": formula_text(n, k),
        "risk_bounds": {"default": paper["risk_bounds"]["default"], "definitions": defs},
    })
    s["mpc"] = dict(paper["mpc"], encoding=encoding)
    return s


def write_scenario(out, paper, n, k, encoding):
    path = os.path.join(out, "scenarios", f"n{n}-k{k}-{encoding}.json")
    with open(path, "w") as f:
        json.dump(scenario(paper, n, k, encoding), f, indent=1)
    return path


def sanity_check(out, paper):
    """N=2, K=15, big-M must give the paper preset's MPS files byte for byte."""
    path = write_scenario(out, paper, 2, 15, "big-m")
    run_cli("scenario", "check", path)
    for kind in KINDS:
        ours = run_cli("milp", "export", path, "--kind", kind)
        ref = run_cli("milp", "export", "paper", "--kind", kind)
        if ours != ref:
            sys.exit(f"SANITY CHECK FAILED: n=2 k=15 {kind} MPS differs from the paper preset's")
    print("sanity check: n=2, k=15, big-M gives the paper preset's MPS (nominal and tightened)")


# ---------------------------------------------------------------- solvers


def solve_ours(mps, limit):
    t0 = time.perf_counter()
    out = run_cli("milp", "solve", mps, "--time-limit", str(limit), timeout=2 * limit + 60)
    wall = time.perf_counter() - t0
    r = json.loads(out)
    status = {"Optimal": "optimal", "Infeasible": "infeasible", "Unbounded": "unbounded",
              "LimitReached": "limit", "NumericalTrouble": "error"}.get(r["status"], r["status"])
    return {"status": status, "objective": r.get("objective"), "bound": r.get("best_bound"),
            "nodes": r.get("nodes"), "seconds": r["time_ms"] / 1000.0, "wall": wall}


def solve_highs(mps, limit):
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("threads", 1)
    h.setOptionValue("time_limit", float(limit))
    h.readModel(mps)
    t0 = time.perf_counter()
    h.run()
    dt = time.perf_counter() - t0
    info = h.getInfo()
    st = h.modelStatusToString(h.getModelStatus())
    status = {"Optimal": "optimal", "Infeasible": "infeasible", "Time limit reached": "limit",
              "Unbounded": "unbounded"}.get(st, st)
    has = info.primal_solution_status != 0
    return {"status": status, "objective": info.objective_function_value if has else None,
            "bound": info.mip_dual_bound, "nodes": info.mip_node_count, "seconds": dt,
            "wall": dt}


def solve_gurobi(mps, limit):
    env = gurobipy.Env(empty=True)
    env.setParam("OutputFlag", 0)
    env.start()
    try:
        m = gurobipy.read(mps, env)
        m.Params.Threads = 1
        m.Params.TimeLimit = float(limit)
        m.optimize()
    except gurobipy.GurobiError as e:
        if "size-limited" in str(e) or getattr(e, "errno", None) == 10010:
            return {"status": "size limit"}
        return {"status": f"error: {e}"}
    g = gurobipy.GRB
    status = {g.OPTIMAL: "optimal", g.INFEASIBLE: "infeasible", g.TIME_LIMIT: "limit",
              g.UNBOUNDED: "unbounded", g.INF_OR_UNBD: "infeasible"}.get(m.Status, str(m.Status))
    obj = m.ObjVal if m.SolCount > 0 else None
    bound = m.ObjBound if status in ("optimal", "limit") else None
    r = {"status": status, "objective": obj, "bound": bound, "nodes": int(m.NodeCount),
         "seconds": m.Runtime, "wall": m.Runtime}
    m.dispose()
    env.dispose()
    return r


def best_of(fn, mps, limit):
    """Solve once; repeat fast solves (< 0.3 s) up to three times and keep the fastest."""
    best = fn(mps, limit)
    spent = best.get("wall", 0.0)
    for _ in range(2):
        if best.get("status") != "optimal" or spent > 0.3:
            break
        r = fn(mps, limit)
        spent += r["wall"]
        if r["seconds"] < best["seconds"]:
            best = r
    return best


# ---------------------------------------------------------------- agreement


def close(a, b):
    return abs(a - b) <= REL_TOL * max(1.0, abs(a), abs(b))


def disagreements(res):
    """Pairwise checks: feasibility statuses and objectives (bounds against incumbents)."""
    done = {s: r for s, r in res.items() if r.get("status") in
            ("optimal", "infeasible", "limit", "unbounded")}
    msgs = []
    names = sorted(done)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            ra, rb = done[a], done[b]
            sa, sb = ra["status"], rb["status"]
            if {sa, sb} == {"optimal", "infeasible"}:
                msgs.append(f"{a} says {sa}, {b} says {sb}")
            elif sa == sb == "optimal":
                if not close(ra["objective"], rb["objective"]):
                    msgs.append(f"objective {a} {ra['objective']:.6g} vs {b} {rb['objective']:.6g}")
            else:
                # an incumbent may not beat the other solver's proven bound
                for x, y in ((ra, rb), (rb, ra)):
                    if x.get("objective") is not None and y.get("bound") is not None and \
                            x["objective"] < y["bound"] - REL_TOL * max(1.0, abs(y["bound"])):
                        msgs.append(f"incumbent {x['objective']:.6g} below a proven bound "
                                    f"{y['bound']:.6g} ({a}/{b})")
    return msgs


# ---------------------------------------------------------------- grid


def dominated(timeouts, n, k):
    return any(n0 <= n and k0 <= k for n0, k0 in timeouts)


def run_grid(args, paper, solvers):
    cells = []
    timeouts = {}  # (encoding, kind, solver) -> [(n, k)]
    t_start = time.perf_counter()
    # horizon outer, agents inner: a cell comes after every cell that can skip it, and the
    # budget, if it binds, cuts the longest horizons for every N alike
    for k in args.steps:
        for n in args.agents:
            for enc in args.encodings:
                path = write_scenario(args.out, paper, n, k, enc)
                for kind in args.kinds:
                    mps = os.path.join(args.out, "mps", f"n{n}-k{k}-{enc}-{kind}.mps")
                    size = json.loads(run_cli("milp", "export", path, "--kind", kind,
                                              "--out", mps))
                    cell = {"agents": n, "steps": k, "encoding": enc, "kind": kind,
                            "columns": size["columns"], "rows": size["rows"],
                            "binaries": size["binaries"], "results": {}}
                    for name, fn in solvers.items():
                        key = (enc, kind, name)
                        if dominated(timeouts.get(key, []), n, k):
                            r = {"status": "skipped (> limit)"}
                        elif time.perf_counter() - t_start > args.budget:
                            r = {"status": "not run (budget)"}
                        else:
                            r = best_of(fn, mps, args.time_limit)
                            if r["status"] == "limit":
                                timeouts.setdefault(key, []).append((n, k))
                        cell["results"][name] = r
                    cell["disagreements"] = disagreements(cell["results"])
                    for m in cell["disagreements"]:
                        print(f"!!!!! DISAGREEMENT n={n} k={k} {enc} {kind}: {m}", flush=True)
                    print(progress_line(cell), flush=True)
                    cells.append(cell)
    return cells, time.perf_counter() - t_start


def fmt_time(r, limit):
    st = r.get("status", "-")
    if st in ("limit", "skipped (> limit)"):
        return f"> {limit:g} s"
    if st == "optimal":
        return f"{r['seconds']:.3f}"
    if st == "infeasible":
        return f"{r['seconds']:.3f} (infeas.)"
    return st


def ratio(cell, a, b, limit):
    ra, rb = cell["results"].get(a), cell["results"].get(b)
    if not ra or not rb or ra.get("status") != "optimal" or rb.get("status") != "optimal":
        if ra and rb and ra.get("status") in ("limit", "skipped (> limit)") and \
                rb.get("status") == "optimal":
            return f"> {limit / max(rb['seconds'], 1e-6):.1f}"
        return "-"
    return f"{ra['seconds'] / max(rb['seconds'], 1e-6):.2f}"


def progress_line(c):
    rs = c["results"]
    parts = [f"n={c['agents']} k={c['steps']:>2} {c['encoding']:<15} {c['kind']:<9}"
             f" {c['columns']}x{c['rows']} ({c['binaries']} bin)"]
    for name, r in rs.items():
        text = f"{name}: {r.get('status')} {r.get('seconds', 0):.3f}s"
        if r.get("objective") is not None:
            text += f" obj {r['objective']:.6g}"
        if r.get("nodes") is not None:
            text += f" {r['nodes']} nodes"
        parts.append(text)
    return " | ".join(parts)


def table(cells, limit, solvers):
    g = "gurobi" in solvers
    head = ["N", "K", "encoding", "kind", "cols/rows/bin", "objective", "ours s", "ours nodes",
            "HiGHS s"] + (["Gurobi s"] if g else []) + ["ours/HiGHS"] + \
           (["ours/Gurobi"] if g else [])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for c in cells:
        rs = c["results"]
        obj = next((r["objective"] for r in rs.values()
                    if r.get("status") == "optimal" and r.get("objective") is not None), None)
        if obj is None:
            obj_s = "infeasible" if any(r.get("status") == "infeasible" for r in rs.values()) \
                else "-"
        else:
            obj_s = f"{obj:.4f}"
        if c["disagreements"]:
            obj_s += " **DISAGREE**"
        ours = rs.get("ours", {})
        nodes = ours.get("nodes")
        row = [str(c["agents"]), str(c["steps"]), c["encoding"], c["kind"],
               f"{c['columns']}/{c['rows']}/{c['binaries']}", obj_s, fmt_time(ours, limit),
               "-" if nodes is None else str(nodes), fmt_time(rs.get("highs", {}), limit)]
        if g:
            row.append(fmt_time(rs.get("gurobi", {}), limit))
        row.append(ratio(c, "ours", "highs", limit))
        if g:
            row.append(ratio(c, "ours", "gurobi", limit))
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def sort_cells(cells):
    cells.sort(key=lambda c: (c["agents"], c["steps"], ENCODINGS.index(c["encoding"])
                              if c["encoding"] in ENCODINGS else 9, c["kind"]))


def print_saved(paths):
    """Merge the cells of earlier runs (a later file's result of a solver replaces an earlier)."""
    merged, limit = {}, None
    for path in paths:
        with open(path) as f:
            data = json.load(f)
        limit = data["time_limit"]
        for c in data["cells"]:
            key = (c["agents"], c["steps"], c["encoding"], c["kind"])
            if key in merged:
                merged[key]["results"].update(c["results"])
            else:
                merged[key] = c
    cells = list(merged.values())
    for c in cells:
        c["disagreements"] = disagreements(c["results"])
    sort_cells(cells)
    solvers = {name for c in cells for name in c["results"]}
    print(table(cells, limit, solvers))
    bad = [c for c in cells if c["disagreements"]]
    print(f"\n{len(cells)} cells; {len(bad)} with disagreements")
    return 1 if bad else 0


def int_list(text):
    return [int(v) for v in text.split(",") if v]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true", help="N in {1,2}, K in {10,15,20}")
    p.add_argument("--agents", type=int_list)
    p.add_argument("--steps", type=int_list)
    p.add_argument("--encodings", type=lambda t: t.split(","),
                   help=f"default {','.join(FULL_ENCODINGS)} ({','.join(ENCODINGS)} with --quick)")
    p.add_argument("--kinds", type=lambda t: t.split(","), default=KINDS)
    p.add_argument("--time-limit", type=float, default=60.0)
    p.add_argument("--budget", type=float, default=1500.0,
                   help="wall seconds after which no new solve is started")
    p.add_argument("--no-gurobi", action="store_true")
    p.add_argument("--solvers", type=lambda t: t.split(","), default=["ours", "highs", "gurobi"],
                   help="subset of ours,highs,gurobi (default all)")
    p.add_argument("--out", default=os.path.join(ROOT, "target", "scaling"))
    p.add_argument("--table-from", nargs="+", metavar="JSON",
                   help="only print the table of earlier results.json files (merged)")
    args = p.parse_args()
    if args.table_from:
        return print_saved(args.table_from)
    args.agents = args.agents or (QUICK_AGENTS if args.quick else FULL_AGENTS)
    args.steps = args.steps or (QUICK_STEPS if args.quick else FULL_STEPS)
    args.encodings = args.encodings or (ENCODINGS if args.quick else FULL_ENCODINGS)
    for d in ("scenarios", "mps"):
        os.makedirs(os.path.join(args.out, d), exist_ok=True)

    paper = json.loads(run_cli("scenario", "show", "paper"))
    sanity_check(args.out, paper)
    solvers = {"ours": solve_ours, "highs": solve_highs}
    if gurobipy is not None and not args.no_gurobi:
        solvers["gurobi"] = solve_gurobi
    else:
        print("gurobipy not available: Gurobi column left out")
    solvers = {k: v for k, v in solvers.items() if k in args.solvers}
    cells, wall = run_grid(args, paper, solvers)
    sort_cells(cells)
    md = table(cells, args.time_limit, solvers)
    print()
    print(md)
    bad = [c for c in cells if c["disagreements"]]
    print(f"\n{len(cells)} cells in {wall:.0f} s wall; {len(bad)} with disagreements")
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump({"time_limit": args.time_limit, "wall_seconds": wall,
                   "highs_version": highspy.Highs().version(),
                   "gurobi_version": ".".join(map(str, gurobipy.gurobi.version()))
                   if "gurobi" in solvers else None,
                   "cells": cells}, f, indent=1)
    with open(os.path.join(args.out, "table.md"), "w") as f:
        f.write(md + "\n")
    print(f"wrote {os.path.join(args.out, 'results.json')} and table.md")
    if bad:
        for c in bad:
            print(f"!!!!! DISAGREEMENT n={c['agents']} k={c['steps']} {c['encoding']} "
                  f"{c['kind']}: {'; '.join(c['disagreements'])}")
        sys.exit(1)


if __name__ == "__main__":
    sys.exit(main())
