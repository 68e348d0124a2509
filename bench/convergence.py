#!/usr/bin/env python3
"""bench/convergence.py: RMSE against spp and against wall time, log-log, per method, for one case
of bench/cases.txt (default: the Cornell-box gold edit), on the references bench/quality.py caches.

    bench/convergence.py                         # spp 32 .. 512, 2 seeds
    bench/convergence.py --case veach-rough --spp 64 128 256 --seeds 3

Writes bench/results/convergence-<case>.dat (one row per method and spp: mean RMSE over seeds,
mean wall time) and, with gnuplot (apt install gnuplot-nox), bench/results/convergence-<case>.png
with two panels: RMSE x 10^2 vs spp, and vs seconds (the equal-time view). The H_M floor is drawn
as a line: the methods that add H_M (rjn16, rjn16-mlt, ours) flatten onto it."""

import os
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

METHODS = ["pt", "pssmlt", "rjn16", "rjn16-mlt", "ours"]


def options():
    ap = bl.parser(__doc__)
    ap.add_argument("--cases", default=os.path.join(bl.ROOT, "bench", "cases.txt"))
    ap.add_argument("--case", default="cornell-gold")
    ap.add_argument("--spp", type=int, nargs="+", default=[32, 64, 128, 256, 512])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--ref-spp", type=int, default=16384,
                    help="spp of the cached references (bench/quality.py's --ref-factor x --spp)")
    ap.add_argument("--diff-spp", type=int, default=1024)
    ap.add_argument("--cache", default=bl.CACHE)
    ap.add_argument("--out", default=os.path.join(bl.ROOT, "bench", "results"))
    return ap.parse_args()


def measure_all(m, case, H, R, spps, seeds):
    """[(method, spp, mean RMSE over the seeds, mean wall seconds)] for every method and spp."""
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "x.exr")
        for method in METHODS:
            for spp in spps:
                figs = [bl.measure(m, case, method, spp, H, R, seed, out)
                        for seed in range(1, seeds + 1)]
                rows.append((method, spp, bl.mean_std([f["rmse"] for f in figs])[0],
                             sum(f["seconds"] for f in figs) / len(figs)))
                print(f"convergence: {method} {spp} spp: RMSE x 10^2 {100 * rows[-1][2]:.4f} "
                      f"in {rows[-1][3]:.2f} s", file=sys.stderr)
    return rows


def write_dat(path, rows, header):
    """One gnuplot data block per method (index i of METHODS): spp, RMSE, seconds."""
    lines = [f"# {h}" for h in header] + ["# method spp rmse seconds"]
    for method in METHODS:
        lines += [f"{r[0]} {r[1]} {r[2]:.6g} {r[3]:.4f}" for r in rows if r[0] == method]
        lines += ["", ""]
    bl.write_lines(path, lines)
    print(f"convergence: wrote {path}", file=sys.stderr)


def plot(dat, png, case, floor):
    def curves(col):
        return ", ".join(
            f"'{dat}' index {i} using {col}:($3*100) with linespoints lw 2 pt 7 title '{meth}'"
            for i, meth in enumerate(METHODS)) + \
            f", {100 * floor} with lines dt 2 lc 'gray' title 'floor: RMSE(H_M)'"
    bl.gnuplot(png, f"{case.name} ({case.resolution}): RMSE vs samples and vs time",
               ["set key bottom left", "set ylabel 'RMSE x 10^2 (reference noise removed)'",
                "set xlabel 'samples per pixel'", f"plot {curves(2)}",
                "set xlabel 'wall seconds'", f"plot {curves(4)}"], "convergence")


def main():
    args = options()
    m = bl.Mltedit(os.path.join(args.build, "mltedit"))
    case = bl.read_cases(args.cases, [args.case])[0]
    refs = bl.References(m, args.cache, args.ref_spp, args.diff_spp)
    H, R = refs.source(case), refs.target(case)
    floor = m.diff(H, H)["noise"]
    rows = measure_all(m, case, H, R, args.spp, args.seeds)
    dat = os.path.join(args.out, f"convergence-{case.name}.dat")
    write_dat(dat, rows, [f"bench/convergence.py {' '.join(sys.argv[1:])}",
                          f"device: {m.device()}",
                          f"case {case.name} {case.resolution} maxdepth {case.maxdepth}; "
                          f"references {args.ref_spp} spp; {args.seeds} seeds; floor RMSE(H_M) "
                          f"{floor:.6g}"])
    plot(dat, os.path.join(args.out, f"convergence-{case.name}.png"), case, floor)
    return 0


if __name__ == "__main__":
    sys.exit(main())
