#!/usr/bin/env python3
"""bench/convergence.py: RMSE against spp and against wall time, log-log, per method, for one case
of bench/cases.txt (default: the Cornell-box gold edit), on the references bench/quality.py caches.

    bench/convergence.py                         # spp 32 .. 512, 2 seeds
    bench/convergence.py --case veach-rough --spp 64 128 256 --seeds 3

Writes bench/results/convergence-<case>.dat (one row per method and spp: mean RMSE over seeds,
mean wall time) and, with gnuplot (apt install gnuplot-nox), bench/results/convergence-<case>.png
with two panels: RMSE x 10^2 vs spp, and vs seconds (the equal-time view). The H_M floor is drawn
as a line: the methods that add H_M (rjn16, rjn16-mlt, ours) flatten onto it."""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

METHODS = ["pt", "pssmlt", "rjn16", "rjn16-mlt", "ours"]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(bl.ROOT, "build"))
    ap.add_argument("--cases", default=os.path.join(bl.ROOT, "bench", "cases.txt"))
    ap.add_argument("--case", default="cornell-gold")
    ap.add_argument("--spp", type=int, nargs="+", default=[32, 64, 128, 256, 512])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--ref-spp", type=int, default=16384,
                    help="spp of the cached references (bench/quality.py's --ref-factor x --spp)")
    ap.add_argument("--diff-spp", type=int, default=1024)
    ap.add_argument("--cache", default=os.path.join(os.path.expanduser("~"), ".cache", "mltedit",
                                                    "bench-quality"))
    ap.add_argument("--out", default=os.path.join(bl.ROOT, "bench", "results"))
    args = ap.parse_args()
    m = bl.Mltedit(os.path.join(args.build, "mltedit"))
    case = bl.read_cases(args.cases, [args.case])[0]
    refs = bl.References(m, args.cache, args.ref_spp, args.diff_spp)
    H, R = refs.source(case), refs.target(case)
    floor = m.diff(H, H)["noise"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for method in METHODS:
            for spp in args.spp:
                errs, walls = [], []
                for seed in range(1, args.seeds + 1):
                    out = os.path.join(tmp, "x.exr")
                    _, wall = m.run(bl.method_args(case, method, spp, H, seed) + ["-o", out, "-q"])
                    errs.append(m.diff(out, R)["rmse"])
                    walls.append(wall)
                rows.append((method, spp, bl.mean_std(errs)[0], sum(walls) / len(walls)))
                print(f"convergence: {method} {spp} spp: RMSE x 10^2 {100 * rows[-1][2]:.4f} "
                      f"in {rows[-1][3]:.2f} s", file=sys.stderr)
    os.makedirs(args.out, exist_ok=True)
    dat = os.path.join(args.out, f"convergence-{case.name}.dat")
    with open(dat, "w") as f:
        f.write(f"# bench/convergence.py {' '.join(sys.argv[1:])}\n# device: {m.device()}\n"
                f"# case {case.name} {case.resolution} maxdepth {case.maxdepth}; references "
                f"{args.ref_spp} spp; {args.seeds} seeds; floor RMSE(H_M) {floor:.6g}\n"
                "# method spp rmse seconds\n")
        for method in METHODS:
            for r in rows:
                if r[0] == method:
                    f.write(f"{r[0]} {r[1]} {r[2]:.6g} {r[3]:.4f}\n")
            f.write("\n\n")  # gnuplot data blocks, one per method (index i)
    print(f"convergence: wrote {dat}", file=sys.stderr)
    if not shutil.which("gnuplot"):
        print("convergence: no plot (needs gnuplot: apt install gnuplot-nox)", file=sys.stderr)
        return 0
    png = os.path.join(args.out, f"convergence-{case.name}.png")
    plots = lambda col: ", ".join(  # noqa: E731
        f"'{dat}' index {i} using {col}:($3*100) with linespoints lw 2 pt 7 title '{meth}'"
        for i, meth in enumerate(METHODS)) + f", {100 * floor} with lines dt 2 lc 'gray' " \
        "title 'floor: RMSE(H_M)'"
    script = f"""
set terminal pngcairo size 1100,420 font ',10'
set output '{png}'
set multiplot layout 1,2 title '{case.name} ({case.resolution}): RMSE vs samples and vs time'
set logscale xy
set grid
set key bottom left
set ylabel 'RMSE x 10^2 (reference noise removed)'
set xlabel 'samples per pixel'
plot {plots(2)}
set xlabel 'wall seconds'
plot {plots(4)}
unset multiplot
"""
    subprocess.run(["gnuplot"], input=script, text=True, check=True)
    print(f"convergence: wrote {png}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
