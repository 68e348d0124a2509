#!/usr/bin/env python3
"""bench/quality.py: the paper's Tables 1 and 2 on our scenes (ALGORITHM.md §6), and the crop
figure.

    bench/quality.py                     # every case of bench/cases.txt, 10 seeds (about an hour
                                         # on 2 cores once the references are cached)
    bench/quality.py --cases-only cornell-gold --seeds 3
    bench/quality.py --quick             # the CI regression guard (a few minutes)

For each case (scene, edit, resolution, maxdepth): H_M and the reference T by path tracing at
--ref-factor x the test's spp, and a long difference render for the edited-region mask, all cached
in --cache with the commands that made them. Then per seed: pssmlt and path tracing of T, rjn16,
rjn16-mlt at --spp, ours at half and half, and the split sweep. Metrics: RMSE x 10^2 with the
reference's noise removed, relMSE, RMSE inside the edited region (mean +- std over seeds), wall
time per stage, and each method's RMSE extrapolated to the wall time ours took (equal time). The
methods render in turn seed by seed (the order reversed every second seed), so a drift of the
machine's speed hits them alike, and the times are medians over the seeds.

--quick runs the Cornell-box gold edit at 64x64 on the committed references of bench/refs/ (see
its README) and exits 1 unless ours' RMSE is below 0.9 x the best of --baselines (default pssmlt,
rjn16 and rjn16-mlt; mean of 3 seeds, equal spp): a check of the methods' ordering, not of
timing. .ci/run runs it with the defaults, the bound issue 5 asked for (bench/README.md gives the
figures). With --baselines that leave rjn16 out, ours / rjn16 is bounded by --quick-rjn16."""

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

METHODS = ["pssmlt", "pt", "rjn16", "rjn16-mlt", "ours"]
SPLIT_FRACTIONS = [(1, 8), (1, 4), (1, 2), (1, 1)]  # N1 / N: the paper's (32,224) .. (256,0)


def splits(spp):
    return [f"{spp * a // b}:{spp - spp * a // b}" for a, b in SPLIT_FRACTIONS]


def run_case(m, refs, case, spp, seeds, methods, sweep, tmp, keep):
    """Renders every method and seed of one case; returns {method: [per-seed figures]}."""
    H, R, D = refs.source(case), refs.target(case), refs.difference(case)
    todo = list(methods) + [f"ours {s}" for s in (splits(spp) if sweep else [])
                            if s != f"{spp // 2}:{spp - spp // 2}"]
    runs = {method: [] for method in todo}
    # Seed by seed, every method in turn, the order reversed every second seed: this VM's speed
    # drifts within minutes, so methods timed minutes apart (all seeds of one, then the next)
    # compared the drift as much as the methods. The errors do not depend on the order.
    for seed in range(1, seeds + 1):
        for method in (todo if seed % 2 else todo[::-1]):
            out = os.path.join(tmp, f"{case.name}-{method.replace(' ', '-')}-{seed}.exr")
            runs[method].append(bl.measure(m, case, method, spp, H, R, seed, out, region=D,
                                           quiet=False))
            if seed == 1 and keep:
                shutil.copy(out.replace(".exr", ".png"),
                            os.path.join(keep, f"{case.name}-{method.replace(' ', '-')}.png"))
            os.remove(out)
    for method in todo:
        print(f"quality: {case.name} {method}: RMSE x 10^2 "
              f"{100 * bl.mean_std([f['rmse'] for f in runs[method]])[0]:.4f}", file=sys.stderr)
    floor = m.diff(H, H)["noise"]
    return {"runs": runs, "floor": floor, "H": H, "R": R, "D": D}


def summarise(case_result, spp):
    """Rows of Table 1 and 2: mean +- std of each figure, and equal-time RMSE."""
    runs, floor = case_result["runs"], case_result["floor"]
    rows = {}
    for method, figs in runs.items():
        row = {}
        for key in ("rmse", "relmse", "region_rmse", "seconds"):
            row[key] = bl.mean_std([f.get(key) for f in figs])
        # The median wall time: one slow run (a burst of load on the VM) moves the mean.
        row["seconds_median"] = statistics.median(f["seconds"] for f in figs)
        # Each seed's figures too, in seed order: the outlier ratios (worst seed / median).
        row["per_seed"] = {k: [f.get(k) for f in figs] for k in ("relmse", "region_rmse", "seconds")}
        stages = {}
        for f in figs:
            for k, v in f["stages"].items():
                stages.setdefault(k, []).append(v)
        row["stages"] = {k: sum(v) / len(v) for k, v in stages.items()}
        rows[method] = row
    ours = rows.get("ours")
    if ours:
        t_ours = ours["seconds_median"]
        for method, row in rows.items():
            f = floor if method.split()[0] in bl.USES_SOURCE else 0.0
            row["equal_time"] = bl.equal_time_rmse(row["rmse"][0], row["seconds_median"], t_ours,
                                                   f)
    return rows


def fmt(ms, scale=100.0, digits=4):
    m, s = ms
    if m is None:
        return "-"
    return f"{scale * m:.{digits}f} ± {scale * s:.{digits}f}"


def crop_figure(keep, case, box, out_png):
    """The paper's Figure 3: reference / pssmlt / rjn16 / ours, the same crop of the edited
    region (its bounding box `box` = x0 y0 x1 y1, squared), side by side (ImageMagick's
    montage, nearest-neighbour upscaling)."""
    names = [("reference", f"{case.name}-reference.png"), ("PSSMLT", f"{case.name}-pssmlt.png"),
             ("RJN16", f"{case.name}-rjn16.png"), ("ours", f"{case.name}-ours.png")]
    paths = [os.path.join(keep, n) for _, n in names]
    if not all(os.path.isfile(p) for p in paths) or not shutil.which("montage"):
        print("quality: crop figure skipped (needs ImageMagick's montage: apt install imagemagick)",
              file=sys.stderr)
        return False
    w, h = (int(x) for x in case.resolution.split("x"))
    x0, y0, x1, y1 = box if box else (0, 0, w - 1, h - 1)
    side = min(max(x1 - x0, y1 - y0) + 1, w, h)
    x0 = min(max(0, (x0 + x1 + 1 - side) // 2), w - side)
    y0 = min(max(0, (y0 + y1 + 1 - side) // 2), h - side)
    cw = ch = side
    args = ["montage"]
    for (label, _), p in zip(names, paths):
        args += ["-label", label, f"{p}[{cw}x{ch}+{x0}+{y0}]"]
    args += ["-filter", "point", "-resize", f"{max(1, 256 // cw) * 100}%", "-tile",
             f"{len(names)}x1", "-geometry", "+4+4", "-pointsize", "14", "-background", "white",
             out_png]
    subprocess.run(args, check=True)
    return True


def write_report(path, results, meta):
    lines = ["# Quality: the paper's Tables 1 and 2 on our scenes (bench/quality.py)", ""]
    lines += [bl.date_line(meta["date"], meta["wall"]),
              f"- device: {meta['device']}",
              f"- {meta['spp']} spp on average per method (ours: {meta['spp'] // 2}:"
              f"{meta['spp'] - meta['spp'] // 2}); {meta['seeds']} seeds; H_M and the references "
              f"by path tracing at {meta['ref_spp']} spp (the reference's variance removed from "
              f"every RMSE); edited region from a {meta['diff_spp']}-spp difference render "
              f"(Y|D| > 5% of the reference)",
              f"- command: `{meta['command']}`",
              "- equal time: each method's RMSE extrapolated to the wall time ours took, "
              "sqrt(f² + (RMSE² − f²)·t/t_ours), f = the H_M floor for the methods that add H_M, "
              "0 otherwise",
              "- time s: each method's median wall time over the seeds; the methods render in turn "
              "seed by seed, in the reverse order every second seed (the machine's speed drifts)",
              ""]
    lines += table1(results) + table2(results, meta["spp"])
    lines += ["## References", "", f"Cached in `{meta['cache']}`, made by:", ""]
    lines += [f"    {c}" for c in meta["ref_commands"]]
    bl.write_lines(path, lines)


def table1(results):
    """Per case: each method's RMSE, relMSE, region RMSE, time and stages, ours' ratios."""
    lines = ["## Table 1: RMSE ×10² at equal spp, and at equal time", ""]
    for name, res in results.items():
        rows = res["rows"]
        lines += [f"### {name} ({res['resolution']}, maxdepth {res['maxdepth']})", "",
                  f"floor: RMSE(H_M) = {100 * res['floor']:.4f} ×10⁻²; edited region: "
                  f"{res['region_pixels']:.0f} of {res['pixels']} pixels", "",
                  *bl.table_head("method", "RMSE ×10²", "relMSE ×10³", "region RMSE ×10²",
                                 "time s", "stages s", "ours / method", "RMSE ×10² at ours' time",
                                 "ours / method, equal time")]
        ours = rows.get("ours")
        for method in METHODS:
            if method not in rows:
                continue
            r = rows[method]
            stages = ", ".join(f"{k} {v:.2f}" for k, v in r["stages"].items() if k != "total")
            ratio = ratio_eq = "-"
            if ours and r["rmse"][0] > 0:
                ratio = f"{ours['rmse'][0] / r['rmse'][0]:.2f}"
            if ours and r.get("equal_time", 0) > 0:
                ratio_eq = f"{ours['equal_time'] / r['equal_time']:.2f}"
            eq = f"{100 * r['equal_time']:.4f}" if "equal_time" in r else "-"
            lines.append(bl.table_row(method, fmt(r["rmse"]), fmt(r["relmse"], 1000, 3),
                                      fmt(r["region_rmse"]), f"{r['seconds_median']:.2f}", stages,
                                      ratio, eq, ratio_eq))
        lines.append("")
    return lines


def table2(results, spp):
    """The split sweep: ours' RMSE at each (N1, N2), for the cases that ran it."""
    lines = []
    sweep = [n for n, r in results.items() if any(k.startswith("ours ") for k in r["rows"])]
    if sweep:
        cols = splits(spp)
        lines += ["## Table 2: ours for (N1, N2), N1 + N2 = " + str(spp), "",
                  "RMSE ×10² over the image / inside the edited region.", "",
                  *bl.table_head("case", *(f"({c.replace(':', ', ')})" for c in cols))]
        for name in sweep:
            rows = results[name]["rows"]
            cells = []
            for c in cols:
                r = rows["ours"] if c == f"{spp // 2}:{spp - spp // 2}" else rows.get(f"ours {c}")
                cells.append("-" if r is None else
                             f"{100 * r['rmse'][0]:.3f} / {100 * r['region_rmse'][0]:.3f}")
            lines.append(bl.table_row(name, *cells))
        lines.append("")
    return lines


def quick(args, m):
    """The CI guard: the gold edit at 64x64 on the committed references (bench/refs/README.md).

    Passes iff ours' mean RMSE over 3 seeds is below --quick-ratio x the best of the --baselines
    and, when rjn16 is not among them, below --quick-rjn16 x rjn16's (a regression bound: at
    64x64 ours only matches RJN16, see bench/README.md)."""
    case, H, R = bl.guard_case()
    baselines = args.baselines.split(",")
    methods = sorted(set(baselines) | {"rjn16"}) + ["ours"]
    means = {}
    with tempfile.TemporaryDirectory() as tmp:
        for method in methods:
            errs = []
            for seed in range(1, 4):
                out = os.path.join(tmp, f"{method}-{seed}.exr")
                errs.append(bl.measure(m, case, method, args.quick_spp, H, R, seed, out)["rmse"])
            means[method] = sum(errs) / len(errs)
            print(f"quality --quick: {method}: RMSE x 10^2 = {100 * means[method]:.4f}")
    best = min(means[k] for k in baselines)
    ok = means["ours"] < args.quick_ratio * best
    print(f"quality --quick: ours / best of {', '.join(baselines)} = {means['ours'] / best:.3f} "
          f"(must be below {args.quick_ratio})")
    r = means["ours"] / means["rjn16"]
    if "rjn16" not in baselines:
        ok_rjn = r < args.quick_rjn16
        print(f"quality --quick: ours / rjn16 = {r:.3f} (regression bound: below "
              f"{args.quick_rjn16}; the issue's target 0.9 is not met at 64x64)")
        ok = ok and ok_rjn
    print(f"quality --quick: {'pass' if ok else 'FAIL'}")
    return 0 if ok else 1


def options():
    ap = bl.parser(__doc__)
    ap.add_argument("--cases", default=os.path.join(bl.ROOT, "bench", "cases.txt"))
    ap.add_argument("--cases-only", nargs="+", help="run only these case names")
    ap.add_argument("--spp", type=int, default=256)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--ref-factor", type=int, default=64, help="reference spp / test spp")
    ap.add_argument("--diff-spp", type=int, default=1024, help="spp of the region's D render")
    ap.add_argument("--no-sweep", action="store_true", help="skip the split sweep (Table 2)")
    ap.add_argument("--cache", default=bl.CACHE)
    ap.add_argument("--output", default=os.path.join(bl.ROOT, "bench", "results", "quality.md"))
    ap.add_argument("--figures", default=os.path.join(bl.ROOT, "bench", "results"),
                    help="where the crop figures go")
    ap.add_argument("--quick", action="store_true", help="the CI regression guard")
    ap.add_argument("--quick-spp", type=int, default=256)
    ap.add_argument("--baselines", default="pssmlt,rjn16,rjn16-mlt",
                    help="--quick: the methods ours must beat by --quick-ratio")
    ap.add_argument("--quick-ratio", type=float, default=0.9)
    ap.add_argument("--quick-rjn16", type=float, default=1.15,
                    help="--quick without rjn16 in --baselines: bound on ours / rjn16")
    return ap.parse_args()


def tables(args, m):
    """Every case and method of the list: the report, its figures as JSON, the crop figures."""
    start = time.time()
    refs = bl.References(m, args.cache, args.ref_factor * args.spp, args.diff_spp)
    results = {}
    keep = os.path.join(args.cache, "previews")
    os.makedirs(keep, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for case in bl.read_cases(args.cases, args.cases_only):
            res = run_case(m, refs, case, args.spp, args.seeds, METHODS, not args.no_sweep, tmp,
                           keep)
            shutil.copy(res["R"].replace(".exr", ".png"),
                        os.path.join(keep, f"{case.name}-reference.png"))
            w, h = (int(x) for x in case.resolution.split("x"))
            rfig = m.diff(res["R"], res["R"], region=res["D"])
            region = rfig.get("region_pixels", 0)
            results[case.name] = {"rows": summarise(res, args.spp), "floor": res["floor"],
                                  "resolution": case.resolution, "maxdepth": case.maxdepth,
                                  "pixels": w * h, "region_pixels": region,
                                  "runs": res["runs"]}
            crop_figure(keep, case, rfig.get("region_box"),
                        os.path.join(args.figures, f"crop-{case.name}.png"))
    meta = {"date": bl.utc_now(),
            "wall": time.time() - start, "device": m.device(), "spp": args.spp,
            "seeds": args.seeds, "ref_spp": args.ref_factor * args.spp,
            "diff_spp": args.diff_spp, "cache": args.cache, "ref_commands": refs.commands,
            "command": "bench/quality.py " + " ".join(sys.argv[1:])}
    write_report(args.output, results, meta)
    with open(os.path.splitext(args.output)[0] + ".json", "w") as f:
        json.dump({"meta": meta, "results": results}, f, indent=1, default=str)
    print(f"quality: wrote {args.output}", file=sys.stderr)
    return 0


def main():
    args = options()
    m = bl.Mltedit(os.path.join(args.build, "mltedit"))
    return quick(args, m) if args.quick else tables(args, m)


if __name__ == "__main__":
    sys.exit(main())
