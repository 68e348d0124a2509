#!/usr/bin/env python3
"""bench/difference.py: the difference image D = F - H from the two-scene chain (`render
--integrator difference`) against a correlated pair of path-traced renders (S and T with the same
seed, so that their primary samples match; D = T - S), at equal time (issue 11, item 7).

    bench/difference.py                                  # every Cornell-box case, 64 spp, 3 seeds
    bench/difference.py --cases-only cornell-gold --spp 64 --seeds 2 --resolution 256x256

The reference D is a correlated pair at --ref-spp, cached beside bench/quality.py's references.
Per case, method and seed: the per-pixel RMSE (RGB, the reference's noise not removed: it has
--ref-spp / --spp times fewer samples' variance), and the relative error of 16x16 and 32x32 block
means, sqrt(sum_b |mean_b(X) - mean_b(D)|^2 / sum_b |mean_b(D)|^2) over RGB. Times are the
renders' own ("render X s" of the summary line: kernels, bootstrap included, no start-up). The
efficiency of the chain relative to the pair is (err_pair^2 t_pair) / (err_chain^2 t_chain) per
metric: above 1 the chain reaches a given error sooner. Writes --output (markdown)."""

import array
import os
import re
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

BLOCKS = (16, 32)


def options():
    ap = bl.parser(__doc__)
    ap.add_argument("--cases", default=os.path.join(bl.ROOT, "bench", "cases.txt"))
    ap.add_argument("--cases-only", nargs="+",
                    default=["cornell-gold", "cornell-glass", "cornell-blue", "cornell-copper",
                             "cornell-checker"])
    ap.add_argument("--spp", type=int, default=64, help="the chain's mutations per pixel and the "
                    "pair's samples per pixel (each of S and T)")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--resolution", help="instead of each case's own")
    ap.add_argument("--ref-spp", type=int, default=4096)
    ap.add_argument("--chain-args", default="", help="extra options for the chain, e.g. "
                    "'--large-steps plain --b-from bootstrap'")
    ap.add_argument("--cache", default=bl.CACHE)
    ap.add_argument("--output", default=os.path.join(bl.ROOT, "bench", "results", "difference.md"))
    return ap.parse_args()


def pixels(exr_pixels, path):
    """(width, height, the main layer's floats) of an EXR, via bench_exr_pixels."""
    raw = subprocess.run([exr_pixels, path], capture_output=True, check=True).stdout
    nl = raw.index(b"\n")
    w, h = map(int, raw[:nl].split(b"x"))
    name_end = raw.index(b"\n", nl + 1)  # the first layer is the main image
    data = array.array("f")
    data.frombytes(raw[name_end + 1:name_end + 1 + 4 * w * h * 3])
    return w, h, data


def render_seconds(output):
    m = re.search(r"render ([0-9.]+) s", output)
    return float(m.group(1))


def errors(w, h, x, ref):
    """Per-pixel RMSE and the relative error of each block size's means."""
    n = w * h * 3
    out = {"pixel": (sum((x[i] - ref[i]) ** 2 for i in range(n)) / n) ** 0.5}
    for b in BLOCKS:
        num = den = 0.0
        for by in range(0, h - b + 1, b):
            for bx in range(0, w - b + 1, b):
                for c in range(3):
                    sx = sr = 0.0
                    for y in range(by, by + b):
                        row = (y * w + bx) * 3 + c
                        for i in range(row, row + 3 * b, 3):
                            sx += x[i]
                            sr += ref[i]
                    num += (sx - sr) ** 2
                    den += sr ** 2
        out[f"block{b}"] = (num / den) ** 0.5 if den > 0 else float("nan")
    return out


def subtract(a, b):
    return array.array("f", (p - q for p, q in zip(a, b)))


def main():
    args = options()
    m = bl.Mltedit(os.path.join(args.build, "mltedit"))
    exr_pixels = os.path.join(args.build, "bench_exr_pixels")
    device = m.device()
    cases = bl.read_cases(args.cases, args.cases_only)
    lines = ["# Difference image: the two-scene chain against a correlated pair (bench/difference)",
             "",
             f"- date: {bl.utc_now()}",
             f"- device: {device}",
             f"- {args.spp} spp (the chain: mutations per pixel; the pair: samples per pixel of "
             f"each of S and T), {args.seeds} seeds; reference D: a correlated pair at "
             f"{args.ref_spp} spp",
             f"- chain options: `{args.chain_args or '(defaults)'}`",
             f"- command: `bench/difference.py {' '.join(sys.argv[1:])}`",
             "- efficiency = (err² · t of the pair) / (err² · t of the chain), from the means over "
             "seeds; above 1 the chain wins at equal time",
             ""]
    lines += bl.table_head("case", "resolution", "chain RMSE ×10²", "pair RMSE ×10²",
                           *[f"chain / pair {b}×{b} block error" for b in BLOCKS],
                           "chain s", "pair s",
                           "efficiency per pixel", *[f"efficiency {b}×{b}" for b in BLOCKS])
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases:
            res = args.resolution or case.resolution
            common = ["--resolution", res, "--maxdepth", case.maxdepth]

            def rendered(name, extra, seed, spp, cached=False):
                path = (os.path.join(args.cache, name) if cached
                        else os.path.join(tmp, name))
                if cached and os.path.isfile(path):
                    return path, 0.0
                out = m.run(["render", case.scene] + extra + common +
                            ["--spp", spp, "--seed", seed, "-o", path]).output
                return path, render_seconds(out)

            ref_s, _ = rendered(f"Dpair-S-{case.name}-{res}-d{case.maxdepth}-{args.ref_spp}.exr",
                                [], 5000, args.ref_spp, cached=True)
            ref_t, _ = rendered(f"Dpair-T-{case.name}-{res}-d{case.maxdepth}-{args.ref_spp}.exr",
                                ["--edit", case.edit], 5000, args.ref_spp, cached=True)
            w, h, rs = pixels(exr_pixels, ref_s)
            _, _, rt = pixels(exr_pixels, ref_t)
            ref = subtract(rt, rs)
            fig = {"chain": [], "pair": []}
            for seed in range(1, args.seeds + 1):
                path, t = rendered("chain.exr", ["--edit", case.edit, "--integrator",
                                                 "difference"] + args.chain_args.split(),
                                   seed, args.spp)
                e = errors(w, h, pixels(exr_pixels, path)[2], ref)
                fig["chain"].append((e, t))
                ps, t_s = rendered("pair-s.exr", [], seed, args.spp)
                pt, t_t = rendered("pair-t.exr", ["--edit", case.edit], seed, args.spp)
                d = subtract(pixels(exr_pixels, pt)[2], pixels(exr_pixels, ps)[2])
                fig["pair"].append((errors(w, h, d, ref), t_s + t_t))
                print(f"difference: {case.name} seed {seed}: chain {fig['chain'][-1]}, "
                      f"pair {fig['pair'][-1]}", file=sys.stderr)

            def mean(method, key):
                return sum(e[key] for e, _ in fig[method]) / len(fig[method])

            def seconds(method):
                return sum(t for _, t in fig[method]) / len(fig[method])

            def eff(key):
                return (mean("pair", key) ** 2 * seconds("pair")) / \
                    (mean("chain", key) ** 2 * seconds("chain"))
            lines.append(bl.table_row(
                case.name, res, f"{100 * mean('chain', 'pixel'):.3f}",
                f"{100 * mean('pair', 'pixel'):.3f}",
                *[f"{mean('chain', f'block{b}'):.3f} / {mean('pair', f'block{b}'):.3f}"
                  for b in BLOCKS],
                f"{seconds('chain'):.2f}", f"{seconds('pair'):.2f}",
                f"{eff('pixel'):.2f}", *[f"{eff(f'block{b}'):.2f}" for b in BLOCKS]))
            print(lines[-1], file=sys.stderr)
    bl.write_lines(args.output, lines)
    print(f"difference: wrote {args.output}", file=sys.stderr)


if __name__ == "__main__":
    main()
