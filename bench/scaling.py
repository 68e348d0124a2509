#!/usr/bin/env python3
"""bench/scaling.py: how time and peak memory grow with resolution and with spp, for path tracing
(`mltedit render`) and the re-render (`mltedit rerender`, ours), on the Cornell-box gold edit.

    bench/scaling.py                               # 128^2 .. 1024^2 at 8 spp; 256^2 at 8 .. 64 spp
    bench/scaling.py --resolutions 128 256 --spp 16 32 --device 1

Writes bench/results/scaling.md (tables, the commands) and, with gnuplot (apt install
gnuplot-nox), bench/results/scaling.png (log-log: seconds and peak MiB against pixels and spp).
Each point is the faster of two runs. Re-render times are its stages (step 1 + step 2 + blend)
from its summary line, without the source render (H_M at --source-spp, cached in a scratch
folder) and process start; peak memory is the whole process's (wait4's ru_maxrss), so it
includes H_M's render. The chain-count sweep is in bench/run_throughput.py."""

import os
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

SCENE, EDIT = bl.CORNELL, bl.cornell_edit("tallbox-gold")
SWEEPS = ("resolution", "spp")


def options():
    ap = bl.parser(__doc__)
    ap.add_argument("--resolutions", type=int, nargs="+", default=[128, 256, 512, 1024],
                    help="square image sides")
    ap.add_argument("--res-spp", type=int, default=8, help="spp of the resolution sweep")
    ap.add_argument("--spp", type=int, nargs="+", default=[8, 16, 32, 64],
                    help="spp of the spp sweep (at --spp-res)")
    ap.add_argument("--spp-res", type=int, default=256)
    ap.add_argument("--source-spp", type=int, default=8)
    ap.add_argument("--device", default="")
    ap.add_argument("--out", default=os.path.join(bl.ROOT, "bench", "results"))
    return ap.parse_args()


class Sweeps:
    """Renders the points of both sweeps, each with kernel and source caches of its own (a scratch
    folder), and keeps rows (sweep, method, side, spp, seconds, peak MiB)."""

    def __init__(self, m, tmp, device, source_spp):
        self.m, self.source_spp, self.rows = m, source_spp, []
        self.env = dict(os.environ, MLTEDIT_CACHE_DIR=os.path.join(tmp, "cache"))
        self.out = os.path.join(tmp, "x.exr")
        self.dev = ["--device", device] if device else []
        # A warm-up so that the first point does not pay the kernel compile.
        m.run(["render", SCENE, "--resolution", "16x16", "--spp", "1", "-q", "-o", self.out]
              + self.dev, env=self.env)

    def best_of_2(self, args, seconds_of):
        # PoCL specialises kernels for each new launch size on first use (about a second): the
        # faster of two runs keeps that out of the figure.
        runs = [self.m.run(args + ["-o", self.out] + self.dev, env=self.env) for _ in range(2)]
        seconds = min(seconds_of(bl.stage_times(r.output), r.seconds) for r in runs)
        return seconds, max(r.peak_mib for r in runs)

    def point(self, sweep, side, spp):
        res = f"{side}x{side}"
        common = [SCENE, "--edit", EDIT, "--resolution", res, "--spp", spp]
        secs, rss = self.best_of_2(["render"] + common, lambda st, wall: st.get("render", wall))
        self.rows.append((sweep, "pt", side, spp, secs, rss))
        secs, rss = self.best_of_2(
            ["rerender"] + common + ["--source-spp", self.source_spp],
            lambda st, wall: sum(v for k, v in st.items() if k in ("step 1", "step 2", "blend")))
        self.rows.append((sweep, "ours", side, spp, secs, rss))
        pt = self.rows[-2]
        print(f"scaling: {sweep} {res} {spp} spp: pt {pt[4]:.2f} s {pt[5]:.0f} MiB, "
              f"ours {secs:.2f} s {rss:.0f} MiB", file=sys.stderr)


def table(rows, sweep, what):
    lines = [f"## {what}", "",
             *bl.table_head("pixels", "spp", "PT s", "PT µs / sample", "PT peak MiB", "ours s",
                            "ours µs / sample", "ours peak MiB", "ours / PT time")]
    pts = [r for r in rows if r[0] == sweep]
    for pt, ours in zip(pts[0::2], pts[1::2]):
        n = pt[2] * pt[2] * pt[3]
        lines.append(bl.table_row(f"{pt[2]}²", pt[3], f"{pt[4]:.2f}", f"{1e6 * pt[4] / n:.3f}",
                                  f"{pt[5]:.0f}", f"{ours[4]:.2f}", f"{1e6 * ours[4] / n:.3f}",
                                  f"{ours[5]:.0f}", f"{ours[4] / pt[4]:.2f}" if pt[4] else "-"))
    return lines + [""]


def write_dat(path, rows):
    """gnuplot data blocks: index 0, 1 the resolution sweep of pt, ours; 2, 3 the spp sweep."""
    lines = ["# sweep method side spp seconds peak_mib"]
    for sweep in SWEEPS:
        for method in ("pt", "ours"):
            lines += [f"{r[2]} {r[3]} {r[4]:.4f} {r[5]:.1f}" for r in rows
                      if r[0] == sweep and r[1] == method]
            lines += ["", ""]
    bl.write_lines(path, lines)


def plot(dat, png, args, device):
    def curves(x, first):
        return ", ".join(
            f"'{dat}' index {first + i} using {x}:{col} with linespoints lw 2 {style} "
            f"title '{method} {what}'"
            for col, what, style in ((3, "seconds", "pt 7"), (4, "peak MiB", "dt 2 pt 6"))
            for i, method in enumerate(("PT", "ours")))
    return bl.gnuplot(png, f"Cornell box, gold edit: cost growth ({device})",
                      ["set key top left", f"set xlabel 'pixels (at {args.res_spp} spp)'",
                       "set ylabel 'seconds / peak MiB'", f"plot {curves('($1*$1)', 0)}",
                       f"set xlabel 'spp (at {args.spp_res}x{args.spp_res})'",
                       f"plot {curves('2', 2)}"], "scaling")


def main():
    args = options()
    m = bl.Mltedit(os.path.join(args.build, "mltedit"))
    start = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        sweeps = Sweeps(m, tmp, args.device, args.source_spp)
        for side in args.resolutions:
            sweeps.point("resolution", side, args.res_spp)
        for spp in args.spp:
            sweeps.point("spp", args.spp_res, spp)
    device = m.device() if not args.device else args.device
    lines = ["# Scaling (bench/scaling.py)", "", bl.date_line(bl.utc_now(), time.time() - start),
             f"- device: {device}; host threads {os.cpu_count()}",
             f"- Cornell box, gold edit, maxdepth 5; ours at half and half, H_M at "
             f"{args.source_spp} spp (its render not in ours' seconds)",
             f"- command: `bench/scaling.py {' '.join(sys.argv[1:])}`", ""]
    lines += table(sweeps.rows, "resolution", f"resolution sweep at {args.res_spp} spp")
    lines += table(sweeps.rows, "spp", f"spp sweep at {args.spp_res}x{args.spp_res}")
    dat = os.path.join(args.out, "scaling.dat")
    write_dat(dat, sweeps.rows)
    if plot(dat, os.path.join(args.out, "scaling.png"), args, device):
        lines += ["![scaling](scaling.png)", ""]
    md = os.path.join(args.out, "scaling.md")
    bl.write_lines(md, lines)
    print(f"scaling: wrote {md}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
