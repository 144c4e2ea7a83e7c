#!/usr/bin/env python3
"""RTAMT side of the robustness benchmark (issue 2).

Regenerates the traces of benches/robustness.rs bit for bit (AR(1) signals driven by
splitmix64, seeds 1 and 2), evaluates the same formulas with RTAMT's discrete-time
offline monitor, checks that the robustness at t = 0 agrees with riskstl, and prints the
speed ratio riskstl / RTAMT per case.

Usage: bench-rtamt.py RISKSTL_OUTPUT [--sizes 10000,100000,1000000] [--until-max N]
where RISKSTL_OUTPUT holds the lines printed by `cargo bench --bench robustness`.
RTAMT's bounded until costs O(n * window) in Python (about 6 s for n = 1e4 here), so the
until formula is only run on RTAMT for n <= --until-max (default 10000).
"""
import argparse
import sys
import time

MASK = (1 << 64) - 1

# Same formulas as benches/robustness.rs. riskstl's until requires phi on [t, t'],
# including t'; RTAMT's discrete-time until requires it on [t, t'), so the RTAMT form
# adds phi to the right operand.
FORMULAS = [
    "always[0,100]((eventually[0,10](x >= 0)) or (y <= 1))",
    "(x >= -1) until[0,50] ((y >= 1.2) and (x >= -1))",
]


def splitmix(seed):
    state = seed
    while True:
        state = (state + 0x9E3779B97F4A7C15) & MASK
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        yield z ^ (z >> 31)


def ar1(seed, n):
    rng = splitmix(seed)
    v = 0.0
    out = []
    for _ in range(n):
        u = (next(rng) >> 11) / 9007199254740992.0 * 4.0 - 2.0
        v = 0.95 * v + 0.3 * u
        out.append(v)
    return out


def rtamt_robustness(formula, xs, ys):
    import rtamt

    spec = rtamt.StlDiscreteTimeSpecification()
    spec.declare_var("x", "float")
    spec.declare_var("y", "float")
    spec.declare_var("out", "float")
    spec.spec = "out = " + formula
    spec.parse()
    data = {"time": list(range(len(xs))), "x": xs, "y": ys}
    start = time.perf_counter()
    rob = spec.evaluate(data)
    return time.perf_counter() - start, rob[0][1]


def read_riskstl(path):
    cases = {}
    with open(path) as f:
        for line in f:
            if not line.startswith("riskstl "):
                continue
            kv = dict(item.split("=", 1) for item in line.split()[1:])
            cases[(int(kv["formula"]), int(kv["n"]))] = (float(kv["seconds"]), float(kv["rho0"]))
    return cases


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("riskstl_output")
    ap.add_argument("--sizes", default="10000,100000,1000000")
    ap.add_argument("--until-max", type=int, default=10000)
    args = ap.parse_args()
    ours = read_riskstl(args.riskstl_output)
    print(f"{'formula':>7} {'n':>8} {'riskstl s':>11} {'RTAMT s':>10} {'ratio':>8}  rho(0) agree")
    ok = True
    for n in [int(s) for s in args.sizes.split(",")]:
        xs, ys = ar1(1, n), ar1(2, n)
        for k, formula in enumerate(FORMULAS):
            if (k, n) not in ours:
                print(f"missing riskstl case formula={k} n={n}", file=sys.stderr)
                return 1
            secs, rho0 = ours[(k, n)]
            if k == 1 and n > args.until_max:
                print(f"{k:>7} {n:>8} {secs:>11.3e} {'skipped':>10} (n > --until-max)")
                continue
            theirs, their_rho0 = rtamt_robustness(formula, xs, ys)
            agree = abs(their_rho0 - rho0) <= 1e-12 * max(1.0, abs(rho0))
            ok = ok and agree
            print(f"{k:>7} {n:>8} {secs:>11.3e} {theirs:>10.3e} {theirs / secs:>8.0f}x  "
                  f"{rho0:.6g} vs {their_rho0:.6g} {'yes' if agree else 'NO'}")
    return 0 if ok else 2


if __name__ == "__main__":
    sys.exit(main())
