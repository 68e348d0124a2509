#!/usr/bin/env python3
"""bench/peers.py: path-tracing throughput of mltedit against Mitsuba 3 on the shared Cornell box,
interleaved in one sitting, at 2 threads and at 1; writes bench/results/peers.md. Not part of CI.

    bench/peers.py [--build build] [--venv DIR] [--rounds 3] [--spp 64] [--threads 2,1]

Mitsuba is a benchmark peer, never a dependency of the product: on the first run this script
makes a virtual environment (--venv, default ~/.cache/mltedit/peers-venv) and installs
mitsuba==3.9.1 into it from PyPI, as ../shared/peers/README.md describes; LLVM 19 for its llvm
variant is used where Debian's libllvm19 is installed (else that variant is reported as not run).

Both render ../shared/peers' scene: the same camera, geometry, materials and light at 256x256,
pbrt maxdepth 5 (Mitsuba's max_depth 6), Russian roulette off in both (Mitsuba rr_depth 1000,
mltedit --rr off; mltedit's default, --rr on, is a second row, and --lanes off, the kernel
without SIMD lanes, a third). Each renderer's own render time,
without start-up, scene load or compile (Mitsuba: after a warm-up render that JIT-compiles;
mltedit: its "render S" figure, kernels from the program cache after the first round). Threads:
dr.set_thread_count for Mitsuba, POCL_MAX_PTHREAD_COUNT for mltedit. Medians over the rounds;
this machine is noisy, so read ratios within one report only."""

import os
import re
import statistics
import subprocess
import sys
import time

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

PEERS = os.path.join(os.path.dirname(bl.SHARED), "peers")
MITSUBA = "mitsuba==3.9.1"
LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"


def options():
    ap = bl.parser(__doc__)
    ap.add_argument("--venv", default=os.path.join(os.path.expanduser("~"), ".cache", "mltedit",
                                                   "peers-venv"),
                    help="the virtual environment for Mitsuba [~/.cache/mltedit/peers-venv]")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds [3]")
    ap.add_argument("--spp", type=int, default=64, help="samples per pixel [64]")
    ap.add_argument("--threads", default="2,1", help="thread counts [2,1]")
    ap.add_argument("--output", default=os.path.join(bl.ROOT, "bench", "results", "peers.md"))
    return ap.parse_args()


def ensure_mitsuba(venv):
    python = os.path.join(venv, "bin", "python")
    have = os.path.exists(python) and subprocess.run(
        [python, "-c", "import mitsuba"], capture_output=True).returncode == 0
    if not have:
        subprocess.run([sys.executable, "-m", "venv", venv], check=True)
        subprocess.run([os.path.join(venv, "bin", "pip"), "install", "-q", MITSUBA], check=True)
    return python


def mitsuba_seconds(python, variant, spp, threads):
    env = dict(os.environ)
    if variant.startswith("llvm"):
        if not os.path.exists(LLVM):
            return None
        env["DRJIT_LIBLLVM_PATH"] = LLVM
    out = subprocess.run([python, os.path.join(PEERS, "run_mitsuba.py"), variant,
                          os.path.join(PEERS, "cornell-box", "scene.xml"), "/tmp/peers-mitsuba.exr",
                          str(spp), str(threads), "6", "1000", "1"],
                         capture_output=True, text=True, env=env)
    m = re.search(r"^time ([0-9.]+)", out.stdout, re.M)
    if not m:
        sys.stderr.write(out.stdout + out.stderr)
        return None
    return float(m.group(1))


def mltedit_seconds(build, spp, threads, rr, lanes="on"):
    env = dict(os.environ, POCL_MAX_PTHREAD_COUNT=str(threads))
    scene = os.path.join(bl.SHARED, "cornell-box", "scene-v4.pbrt")
    out = subprocess.run([os.path.join(build, "mltedit"), "render", scene, "--spp", str(spp),
                          "--resolution", "256x256", "--maxdepth", "5", "--rr", rr,
                          "--lanes", lanes, "-o",
                          "/tmp/peers-mltedit.exr"], capture_output=True, text=True, env=env)
    m = re.search(r"render ([0-9.]+) s", out.stderr)
    if not m:
        sys.exit(f"peers.py: mltedit failed:\n{out.stderr}")
    return float(m.group(1))


def main():
    args = options()
    python = ensure_mitsuba(args.venv)
    threads = [int(t) for t in args.threads.split(",")]
    paths = 256 * 256 * args.spp
    runners = [("Mitsuba 3.9.1 `llvm_ad_rgb`", lambda t: mitsuba_seconds(python, "llvm_ad_rgb",
                                                                         args.spp, t)),
               ("Mitsuba 3.9.1 `scalar_rgb`", lambda t: mitsuba_seconds(python, "scalar_rgb",
                                                                        args.spp, t)),
               ("mltedit `render --integrator path --rr off`",
                lambda t: mltedit_seconds(args.build, args.spp, t, "off")),
               ("mltedit `render --integrator path` (--rr on, the default)",
                lambda t: mltedit_seconds(args.build, args.spp, t, "on")),
               ("mltedit `--rr off --lanes off` (render_pt, one path per work-item)",
                lambda t: mltedit_seconds(args.build, args.spp, t, "off", "off"))]
    t0, start = bl.utc_now(), time.monotonic()
    times = bl.interleaved_rounds(args.rounds, threads, runners, lambda s: f"seconds={s}")
    rate = {k: paths / statistics.median(v) / 1e6 for k, v in times.items() if v}
    llvm = runners[0][0]
    lines = ["# Peers: path tracing against Mitsuba 3 (bench/peers.py)", "",
             bl.date_line(t0, time.monotonic() - start),
             f"- scene: ../shared/peers/cornell-box (Mitsuba) and ../shared/scenes/cornell-box "
             f"(mltedit), 256x256, {args.spp} spp, pbrt maxdepth 5; medians of {args.rounds} "
             "interleaved rounds, each renderer's own render time",
             f"- command: `bench/peers.py --rounds {args.rounds} --spp {args.spp} "
             f"--threads {args.threads}`", "",
             *bl.table_head("renderer", *[f"M paths/s, {t} thread{'s' if t > 1 else ''}"
                                          for t in threads],
                            *[f"÷ llvm_ad_rgb, {t}" for t in threads])]
    for name, _ in runners:
        cells = [f"{rate[(name, t)]:.2f}" if (name, t) in rate else "not run" for t in threads]
        ratios = [f"{rate[(name, t)] / rate[(llvm, t)]:.2f}"
                  if (name, t) in rate and (llvm, t) in rate else "" for t in threads]
        lines.append(bl.table_row(name, *cells, *ratios))
    lines += ["", "Raw seconds: " + "; ".join(f"{n} x{t}: {v}" for (n, t), v in times.items()),
              ""]
    bl.write_lines(args.output, lines)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
