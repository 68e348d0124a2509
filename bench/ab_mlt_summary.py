#!/usr/bin/env python3
"""bench/ab_mlt_summary.py LOG: medians of bench/ab_mlt.sh's output, per case and run.

    bench/ab_mlt.sh 6 A/bench_mlt B/bench_mlt > ab.log; bench/ab_mlt_summary.py ab.log

Per case and run (pt, pssmlt, difference, pair) it prints A's and B's median M paths (mutations)
per second, B / A and the rounds in which B was faster."""

import collections
import re
import statistics
import sys

runs = collections.defaultdict(dict)
for line in open(sys.argv[1]):
    f = dict(re.findall(r'(\w+)=("[^"]*"|\S+)', line))
    if f.get("run") not in ("pt", "pssmlt", "difference", "pair"):
        continue
    rate = float(f.get("mutations_per_s", f.get("paths_per_s")))
    runs[(f["case"], f["run"], f["round"])][f["v"]] = rate
keys = sorted({(c, r) for c, r, _ in runs}, key=lambda k: (k[0], ["pt", "pssmlt", "difference",
                                                                  "pair"].index(k[1])))
for case, run in keys:
    pairs = [v for (c, r, _), v in runs.items() if (c, r) == (case, run) and len(v) == 2]
    a = statistics.median(p["A"] for p in pairs)
    b = statistics.median(p["B"] for p in pairs)
    won = sum(p["B"] > p["A"] for p in pairs)
    print(f"{case} {run}: A {a / 1e6:.3f} M/s, B {b / 1e6:.3f}, B / A {b / a:.3f}, "
          f"B won {won} of {len(pairs)} rounds")
