#!/usr/bin/env python3
"""bench/bootstrap_sweep.py: ours' error and wall time against the bootstrap pool's size, on the
CI guard's case (the Cornell box's gold edit, 64x64, maxdepth 5, the committed references of
bench/refs/), so that the default --bootstrap is chosen by error^2 x time, not by guess.

    bench/bootstrap_sweep.py [--build build] [--sizes default,25000,50000,200000,400000]
                             [--seeds 6] [--spp 256]

Per size and seed it runs `rerender --method ours` (interleaved: every size for seed 1, then
seed 2, ...), measures the RMSE against the reference with `mltedit diff`, and prints one line
per size: mean RMSE x 10^2 +- its standard error over the seeds, the median wall time and their
product error^2 x time (lower is better at equal time). `default` runs without --bootstrap. The
pool actually used (each batch's share rounded up to whole strata grids) is in the EXR as
mltedit:step1_bootstrap and mltedit:step2_bootstrap."""
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402


def main():
    ap = bl.parser(__doc__)
    ap.add_argument("--sizes", default="default,25000,50000,200000,400000")
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--spp", type=int, default=256)
    args = ap.parse_args()
    m = bl.Mltedit(os.path.join(args.build, "mltedit"))
    case, source, reference = bl.guard_case()
    sizes = args.sizes.split(",")
    results = {s: [] for s in sizes}
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(1, args.seeds + 1):
            for size in sizes:
                out = os.path.join(tmp, f"{size}-{seed}.exr")
                extra = [] if size == "default" else ["--bootstrap", size]
                rendered = m.run(bl.method_args(case, "ours", args.spp, source, seed) + extra +
                                 ["-o", out, "-q"])
                results[size].append((m.diff(out, reference)["rmse"], rendered.seconds))
    print(f"bootstrap_sweep: ours, {case.name} {case.resolution}, {args.spp} spp, "
          f"{args.seeds} seeds, {m.binary}")
    for size in sizes:
        errors = [e for e, _ in results[size]]
        seconds = statistics.median(t for _, t in results[size])
        mean = statistics.fmean(errors)
        se = statistics.stdev(errors) / len(errors) ** 0.5 if len(errors) > 1 else 0.0
        print(f"  --bootstrap {size:>8}: RMSE x 10^2 = {100 * mean:.4f} +- {100 * se:.4f}, "
              f"time {seconds:.2f} s, error^2 x time = {1e4 * mean * mean * seconds:.3f}")


if __name__ == "__main__":
    main()
