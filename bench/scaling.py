#!/usr/bin/env python3
"""bench/scaling.py: how time and peak memory grow with resolution and with spp, for path tracing
(`mltedit render`) and the re-render (`mltedit rerender`, ours), on the Cornell-box gold edit.

    bench/scaling.py                               # 128^2 .. 1024^2 at 8 spp; 256^2 at 8 .. 64 spp
    bench/scaling.py --resolutions 128 256 --spp 16 32 --device 1

Writes bench/results/scaling.md (tables, the commands) and, with gnuplot (apt install
gnuplot-nox), bench/results/scaling.png (log-log: seconds and peak MiB against pixels and spp).
Each point is the faster of two runs. Re-render times are its stages (step 1 + step 2 + blend) from its summary line, without the
source render (H_M at --source-spp, cached in a scratch folder) and process start; peak memory is
the whole process's (wait4's ru_maxrss), so it includes H_M's render. The chain-count sweep is in
bench/run_throughput.sh."""

import argparse
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

SCENE = os.path.join(bl.ROOT, "scenes", "cornell-box", "scene.pbrt")
EDIT = os.path.join(bl.ROOT, "scenes", "cornell-box", "edits", "tallbox-gold.pbrt")


def run(cmd, env):
    """Runs cmd; returns (combined output, wall seconds, peak RSS MiB of that process)."""
    cmd = [str(c) for c in cmd]
    print("+ " + shlex.join(cmd), file=sys.stderr, flush=True)
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    out = p.stdout.read()
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.monotonic() - t0
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"failed: {shlex.join(cmd)}\n{out}")
    return out, wall, ru.ru_maxrss / 1024.0


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(bl.ROOT, "build"))
    ap.add_argument("--resolutions", type=int, nargs="+", default=[128, 256, 512, 1024],
                    help="square image sides")
    ap.add_argument("--res-spp", type=int, default=8, help="spp of the resolution sweep")
    ap.add_argument("--spp", type=int, nargs="+", default=[8, 16, 32, 64],
                    help="spp of the spp sweep (at --spp-res)")
    ap.add_argument("--spp-res", type=int, default=256)
    ap.add_argument("--source-spp", type=int, default=8)
    ap.add_argument("--device", default="")
    ap.add_argument("--out", default=os.path.join(bl.ROOT, "bench", "results"))
    args = ap.parse_args()
    m = bl.Mltedit(os.path.join(args.build, "mltedit"))
    dev = ["--device", args.device] if args.device else []
    rows = []  # (sweep, method, side, spp, seconds, peak MiB)
    start = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, MLTEDIT_CACHE_DIR=os.path.join(tmp, "cache"))
        out_exr = os.path.join(tmp, "x.exr")
        # A warm-up so that the first point does not pay the kernel compile.
        run([m.binary, "render", SCENE, "--resolution", "16x16", "--spp", "1", "-q", "-o",
             out_exr] + dev, env)

        def best_of_2(cmd, seconds_of):
            # PoCL specialises kernels for each new launch size on first use (about a second):
            # the faster of two runs keeps that out of the figure.
            runs = [run(cmd, env) for _ in range(2)]
            secs = min(seconds_of(bl.stage_times(log), wall) for log, wall, _ in runs)
            return secs, max(rss for _, _, rss in runs)

        def point(sweep, side, spp):
            res = f"{side}x{side}"
            secs, rss = best_of_2([m.binary, "render", SCENE, "--edit", EDIT, "--resolution", res,
                                   "--spp", spp, "-o", out_exr] + dev,
                                  lambda st, wall: st.get("render", wall))
            rows.append((sweep, "pt", side, spp, secs, rss))
            secs, rss = best_of_2([m.binary, "rerender", SCENE, "--edit", EDIT, "--resolution",
                                   res, "--spp", spp, "--source-spp", args.source_spp, "-o",
                                   out_exr] + dev,
                                  lambda st, wall: sum(v for k, v in st.items()
                                                       if k in ("step 1", "step 2", "blend")))
            rows.append((sweep, "ours", side, spp, secs, rss))
            print(f"scaling: {sweep} {res} {spp} spp: pt {rows[-2][4]:.2f} s {rows[-2][5]:.0f} MiB, "
                  f"ours {secs:.2f} s {rss:.0f} MiB", file=sys.stderr)

        for side in args.resolutions:
            point("resolution", side, args.res_spp)
        for spp in args.spp:
            point("spp", args.spp_res, spp)
    device = m.device() if not args.device else args.device
    os.makedirs(args.out, exist_ok=True)
    md = os.path.join(args.out, "scaling.md")
    lines = ["# Scaling (bench/scaling.py)", "",
             f"- date: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; script wall time "
             f"{time.time() - start:.0f} s",
             f"- device: {device}; host threads {os.cpu_count()}",
             f"- Cornell box, gold edit, maxdepth 5; ours at half and half, H_M at "
             f"{args.source_spp} spp (its render not in ours' seconds)",
             f"- command: `bench/scaling.py {' '.join(sys.argv[1:])}`", ""]
    for sweep, what in (("resolution", f"resolution sweep at {args.res_spp} spp"),
                        ("spp", f"spp sweep at {args.spp_res}x{args.spp_res}")):
        lines += [f"## {what}", "",
                  "| pixels | spp | PT s | PT µs / sample | PT peak MiB | ours s | ours µs / sample "
                  "| ours peak MiB | ours / PT time |", "|---|---|---|---|---|---|---|---|---|"]
        pts = [r for r in rows if r[0] == sweep]
        for pt, ours in zip(pts[0::2], pts[1::2]):
            n = pt[2] * pt[2] * pt[3]
            lines.append(f"| {pt[2]}² | {pt[3]} | {pt[4]:.2f} | {1e6 * pt[4] / n:.3f} | "
                         f"{pt[5]:.0f} | {ours[4]:.2f} | {1e6 * ours[4] / n:.3f} | {ours[5]:.0f} | "
                         f"{ours[4] / pt[4]:.2f} |")
        lines.append("")
    dat = os.path.join(args.out, "scaling.dat")
    with open(dat, "w") as f:
        f.write("# sweep method side spp seconds peak_mib\n")
        for sweep in ("resolution", "spp"):
            for method in ("pt", "ours"):
                for r in rows:
                    if r[0] == sweep and r[1] == method:
                        f.write(f"{r[2]} {r[3]} {r[4]:.4f} {r[5]:.1f}\n")
                f.write("\n\n")
    if shutil.which("gnuplot"):
        png = os.path.join(args.out, "scaling.png")
        script = f"""
set terminal pngcairo size 1100,420 font ',10'
set output '{png}'
set multiplot layout 1,2 title 'Cornell box, gold edit: cost growth ({device})'
set logscale xy
set grid
set key top left
set xlabel 'pixels (at {args.res_spp} spp)'
set ylabel 'seconds / peak MiB'
plot '{dat}' index 0 using ($1*$1):3 with linespoints lw 2 pt 7 title 'PT seconds', \\
     '{dat}' index 1 using ($1*$1):3 with linespoints lw 2 pt 7 title 'ours seconds', \\
     '{dat}' index 0 using ($1*$1):4 with linespoints lw 2 dt 2 pt 6 title 'PT peak MiB', \\
     '{dat}' index 1 using ($1*$1):4 with linespoints lw 2 dt 2 pt 6 title 'ours peak MiB'
set xlabel 'spp (at {args.spp_res}x{args.spp_res})'
plot '{dat}' index 2 using 2:3 with linespoints lw 2 pt 7 title 'PT seconds', \\
     '{dat}' index 3 using 2:3 with linespoints lw 2 pt 7 title 'ours seconds', \\
     '{dat}' index 2 using 2:4 with linespoints lw 2 dt 2 pt 6 title 'PT peak MiB', \\
     '{dat}' index 3 using 2:4 with linespoints lw 2 dt 2 pt 6 title 'ours peak MiB'
unset multiplot
"""
        subprocess.run(["gnuplot"], input=script, text=True, check=True)
        lines += [f"![scaling](scaling.png)", ""]
    with open(md, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"scaling: wrote {md}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
