#!/usr/bin/env python3
"""bench/ab_options.py: one rerender method under several option sets (or builds), interleaved
seed by seed in one sitting, on cases of bench/cases.txt, against bench/quality.py's cached
references: how a single change was measured (README "Chains", the issue notes).

    bench/ab_options.py --variants NAME=[BINARY][::OPTIONS] ... [--cases cornell-gold ...]
                        [--seeds 4] [--spp 64] [--method ours] [--build build]

A variant is a name, an mltedit binary (empty: the build's) and extra rerender options after
`::`, e.g. `uniform=::--large-step-pixels uniform` or `old=/tmp/old/mltedit`. For each case and
seed every variant renders in turn, so a load change hits all of them alike; then per variant it
prints the mean relMSE, the region RMSE (root of the mean square over seeds), the median wall
time, and relMSE x time and region RMSE^2 x time (lower is better at equal time). The references
are bench/quality.py's (4096-spp T and S, 1024-spp D for the edited region), rendered first if
they are not cached yet."""
import os
import statistics
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402


def main():
    ap = bl.parser(__doc__)
    ap.add_argument("--variants", nargs="+", required=True, help="NAME=[BINARY][::OPTIONS]")
    ap.add_argument("--cases", nargs="+", default=["cornell-gold", "cornell-blue"])
    ap.add_argument("--case-list", default=os.path.join(bl.ROOT, "bench", "cases.txt"))
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--ref-factor", type=int, default=64, help="reference spp / --spp")
    ap.add_argument("--method", default="ours")
    ap.add_argument("--cache", default=bl.CACHE)
    args = ap.parse_args()
    default = os.path.join(args.build, "mltedit")
    refs = bl.References(bl.Mltedit(default), args.cache, args.ref_factor * args.spp, 1024)
    variants = []
    for v in args.variants:
        name, sep, rest = v.partition("=")
        if not sep or not name:
            sys.exit(f"--variants: expected NAME=[BINARY][::OPTIONS], got '{v}'")
        binary, _, extra = rest.partition("::")
        variants.append((name, bl.Mltedit(binary or default), extra.split()))
    print(f"ab_options: {args.method} at {args.spp} spp, {args.seeds} seeds, device "
          f"{bl.Mltedit(default).device()}, {bl.utc_now()}")
    with tempfile.TemporaryDirectory() as tmp:
        for case in bl.read_cases(args.case_list, args.cases):
            H, R, D = refs.source(case), refs.target(case), refs.difference(case)
            rows = {name: [] for name, _, _ in variants}
            for seed in range(1, args.seeds + 1):
                for name, m, extra in variants:
                    out = os.path.join(tmp, f"{name}.exr")
                    rendered = m.run(bl.method_args(case, args.method, args.spp, H, seed) + extra +
                                     ["-o", out, "-q"])
                    f = m.diff(out, R, region=D)
                    rows[name].append((f["relmse"], f["region_rmse"], rendered.seconds))
            for name, _, _ in variants:
                r = rows[name]
                rel = statistics.fmean(x[0] for x in r)
                region = statistics.fmean(x[1] ** 2 for x in r) ** 0.5
                t = statistics.median(x[2] for x in r)
                print(f"{case.name} {name}: relMSE {rel:.4g}  region RMSE {region:.4g}  "
                      f"time {t:.2f} s  relMSE*t {rel * t:.4g}  region^2*t {region ** 2 * t:.4g}  "
                      f"per seed relMSE {' '.join(f'{x[0]:.4g}' for x in r)}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
