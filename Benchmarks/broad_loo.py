# SPDX-License-Identifier: BSD-3-Clause
"""Benchmark (not a test): leave-one-out choice of a fusion method's parameters
over the BROAD trials, so that a default chosen on these trials is reported
with the error it has on a trial it was not chosen on.

For every grid point the Core tool broad_eval (Benchmarks/broad_eval.cpp)
gives each trial's total orientation RMSE. In-sample: the grid point with the
lowest mean over all trials. Leave-one-out: for each trial, the grid point best
on the other trials, evaluated on the held-out one; the mean of those errors
is what the choice is worth on unseen trials of the same kind.

Run (BIDSDIR: the BROAD trials converted by Benchmarks/bench_broad.py, which
caches them in <build>/broad-bids):
  g++ -O2 -std=c++17 -ICore/include -I/usr/include/eigen3 Benchmarks/broad_eval.cpp \\
    build/Core/libimu_io.a build/Core/libimu_fusion.a build/Core/libimu_conditioning.a \\
    build/Core/libimu_base.a -o /tmp/broad_eval
  python3 Benchmarks/broad_loo.py /tmp/broad_eval build/broad-bids vqf magDipTh=5,6,7,8,10,12,15
  python3 Benchmarks/broad_loo.py /tmp/broad_eval build/broad-bids mahony kp=0.1,0.3,0.7,1 ki=0,0.003,0.03

Instead of a product grid, an explicit list of parameter sets (e.g. those that a
second criterion allows, such as not being worse on the virtual subject,
Benchmarks/fusion_virtual_subject.cpp):
  python3 Benchmarks/broad_loo.py /tmp/broad_eval build/broad-bids mahony "kp,ki=0.5,0.3;0.7,0.1;0.7,0.3"
"""
import itertools
import subprocess
import sys


def evaluate(tool, bids, method, params):
    """{trial: total RMSE (deg)} for one parameter set."""
    args = [tool, bids, method] + ["%s=%g" % kv for kv in params]
    out = subprocess.run(args, capture_output=True, text=True, check=True).stdout.splitlines()
    per = {}
    for line in out:
        f = line.split()
        if len(f) == 4 and f[0] not in ("trial", "MEAN", "speed:"):
            per[f[0]] = float(f[1])
    if not per:
        sys.exit("broad_loo: no trial figures from %s" % " ".join(args))
    return per


def mean(values):
    return sum(values) / len(values)


def main(argv):
    if len(argv) < 5:
        sys.stderr.write(__doc__)
        return 2
    tool, bids, method = argv[1:4]
    grid = []
    combos = None
    for kv in argv[4:]:
        key, values = kv.split("=", 1)
        if "," in key:  # an explicit list of sets: "k1,k2=v1,v2;v1,v2"
            keys = key.split(",")
            combos = [tuple(float(v) for v in c.split(",")) for c in values.split(";")]
            break
        grid.append((key, [float(v) for v in values.split(",")]))
    if combos is None:
        keys = [k for k, _ in grid]
        combos = list(itertools.product(*[v for _, v in grid]))
    results = {}
    for combo in combos:
        results[combo] = evaluate(tool, bids, method, zip(keys, combo))
    trials = sorted(next(iter(results.values())))
    print("command: python3 " + " ".join(argv))
    best = min(results, key=lambda c: mean([results[c][t] for t in trials]))
    print("in-sample best %s: mean %.2f deg" % (dict(zip(keys, best)), mean([results[best][t] for t in trials])))
    held = []
    for t in trials:
        chosen = min(results, key=lambda c: mean([results[c][u] for u in trials if u != t]))
        held.append(results[chosen][t])
        print("  held out %-32s chosen %s -> %.2f" % (t, dict(zip(keys, chosen)), held[-1]))
    print("leave-one-out mean %.2f deg" % mean(held))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
