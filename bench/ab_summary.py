#!/usr/bin/env python3
"""bench/ab_summary.py LOG CASE...: the summary of bench/ab_kernels.sh's and bench/ab_paired.sh's
rounds. LOG holds one line per run, `ROUND CASE V PATHS_PER_S` with V = A or B. Per case, in the
order given, it prints A's and B's median paths/s, the B / A of those medians (the figure of
ABBA rounds, ab_kernels.sh), the median and range of each round's own B / A (the figure of
paired rounds, ab_paired.sh, where A and B ran at the same moment), and the rounds B won."""

import collections
import statistics
import sys

runs = collections.defaultdict(dict)
for line in open(sys.argv[1]):
    i, c, v, r = line.split()
    runs[(c, i)][v] = float(r)
for c in sys.argv[2:]:
    pairs = [r for (case, _), r in runs.items() if case == c and len(r) == 2]
    if not pairs:
        print(f"{c}: no complete round")
        continue
    a = statistics.median(p["A"] for p in pairs)
    b = statistics.median(p["B"] for p in pairs)
    ratios = sorted(p["B"] / p["A"] for p in pairs)
    won = sum(p["B"] > p["A"] for p in pairs)
    print(f"{c}: A {a / 1e6:.3f} M paths/s, B {b / 1e6:.3f}, B / A {b / a:.3f}, median B / A per "
          f"round {statistics.median(ratios):.3f} (range {ratios[0]:.3f} - {ratios[-1]:.3f}), "
          f"B won {won} of {len(pairs)} rounds")
