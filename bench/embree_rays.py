#!/usr/bin/env python3
"""bench/embree_rays.py: rays/s of Embree 3's single-ray incoherent traversal against mltedit's
path tracing on the shared Cornell box, interleaved in one sitting, at 2 threads and at 1; writes
bench/results/peers-embree.md. Not part of CI; Embree is a benchmark peer, never a dependency.
    bench/embree_rays.py [--build build] [--rounds 3] [--spp 16] [--threads 2,1]
On request it installs Debian's libembree-dev (apt-get, as root) and compiles bench/peers/embree_rays.cpp
against it (g++ -O2, into a temporary folder). Both cast a diffuse path tracer's rays, 256x256,
maxdepth 5, no roulette: a camera ray, then per bounce a shadow ray and a continuation
(bench/peers/embree_rays.cpp says how Embree's are chosen; mltedit's are its own path tracer's, with all its
shading: bench_pathtrace --rr off). Threads: Embree's own pool, POCL_MAX_PTHREAD_COUNT for PoCL.
Medians over the rounds; this machine is noisy, so read ratios within one report only."""
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

SCENE = os.path.join(bl.SHARED, "cornell-box", "scene-v4.pbrt")
SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "peers", "embree_rays.cpp")
HEADER = "/usr/include/embree3/rtcore.h"


def options():
    ap = bl.parser(__doc__)
    ap.add_argument("--rounds", type=int, default=3, help="interleaved rounds [3]")
    ap.add_argument("--spp", type=int, default=16, help="samples per pixel [16]")
    ap.add_argument("--threads", default="2,1", help="thread counts [2,1]")
    ap.add_argument("--output", default=os.path.join(bl.ROOT, "bench", "results",
                                                     "peers-embree.md"))
    return ap.parse_args()


def cornell_triangles(path):
    """World-space triangles of the shared Cornell box (its meshes carry no transforms inside
    the world block) as (is_light, 9 floats); light = a shape inside an AreaLightSource block."""
    tokens = re.findall(r'"[^"]*"|\[|\]|[^\s\[\]"]+', re.sub(r"#[^\n]*", "", open(path).read()))
    tris, i, light_depth, depth = [], 0, None, 0

    def array(j):  # the bracketed numbers after token j
        k = tokens.index("[", j) + 1
        end = tokens.index("]", k)
        return [float(t) for t in tokens[k:end]]
    while i < len(tokens):
        t = tokens[i]
        if t == "AttributeBegin":
            depth += 1
        elif t == "AttributeEnd":
            if light_depth == depth:
                light_depth = None
            depth -= 1
        elif t == "AreaLightSource":
            light_depth = depth
        elif t in ("Translate", "Rotate", "Scale", "ConcatTransform") and "WorldBegin" in \
                tokens[:i]:
            sys.exit("embree_rays.py: the scene has transforms in its world block")
        elif t == "Shape" and tokens[i + 1] == '"trianglemesh"':
            j = i + 2
            while j < len(tokens) and not re.fullmatch(r"[A-Z][A-Za-z]*", tokens[j]):
                j += 1
            body = tokens[i:j]
            p = array(i + body.index('"point3 P"'))
            idx = [int(x) for x in array(i + body.index('"integer indices"'))]
            for a in range(0, len(idx), 3):
                tris.append((1 if light_depth is not None else 0,
                             [c for v in idx[a:a + 3] for c in p[3 * v:3 * v + 3]]))
            i = j
            continue
        i += 1
    return tris


def build_embree(tmp):
    if not os.path.exists(HEADER):
        subprocess.run(["apt-get", "install", "-y", "-q", "libembree-dev"], check=True)
    exe = os.path.join(tmp, "embree_rays")
    subprocess.run(["g++", "-O2", "-std=c++17", SOURCE, "-o", exe, "-lembree3", "-pthread"],
                   check=True)
    return exe


def embree_rate(exe, tris, spp, threads):
    # The scene file's camera: at (0, 1, 6.8) looking down -z, y up, fov 19.5 (its Transform).
    lines = [f"256 256 {spp} 5 {threads}", "0 1 6.8  0 0 -1  0 1 0  19.5", str(len(tris))]
    lines += [f"{light} " + " ".join(repr(c) for c in p) for light, p in tris]
    out = subprocess.run([exe], input="\n".join(lines) + "\n", capture_output=True, text=True,
                         check=True)
    f = dict(kv.split("=", 1) for kv in out.stdout.split())
    return float(f["rays_per_s"]), float(f["rays_per_path"]), f["embree"]


def mltedit_rate(build, spp, threads):
    env = dict(os.environ, POCL_MAX_PTHREAD_COUNT=str(threads))
    out = subprocess.run([os.path.join(build, "bench_pathtrace"), SCENE, "--resolution",
                          "256x256", "--spp", str(spp), "--maxdepth", "5", "--repeat", "1",
                          "--rr", "off"], capture_output=True, text=True, env=env, check=True)
    f = dict(re.findall(r"(\w+)=([^\s\"]+)", out.stdout + out.stderr))
    return float(f["rays_per_s"]), float(f["rays_per_path"]), None


def main():
    args = options()
    threads = [int(t) for t in args.threads.split(",")]
    tris = cornell_triangles(SCENE)
    tmp = tempfile.mkdtemp(prefix="mltedit-embree-")
    try:
        exe = build_embree(tmp)
        t0, start = bl.utc_now(), time.monotonic()
        runs = bl.interleaved_rounds(
            args.rounds, threads,
            [("embree", lambda t: embree_rate(exe, tris, args.spp, t)),
             ("mltedit", lambda t: mltedit_rate(args.build, args.spp, t))],
            lambda r: f"rays_per_s={r[0]:.4g}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    rates = {k: [r[0] for r in v] for k, v in runs.items()}
    med = {k: statistics.median(v) for k, v in rates.items()}
    # rays per path and Embree's version: the same in every run of a renderer
    per_path = {name: runs[(name, threads[0])][-1][1] for name in ("embree", "mltedit")}
    version = runs[("embree", threads[0])][-1][2]
    lines = ["# Peers: rays/s against Embree (bench/embree_rays.py)", "",
             bl.date_line(t0, time.monotonic() - start),
             f"- scene: ../shared/scenes/cornell-box ({len(tris)} triangles), 256x256, "
             f"{args.spp} spp, maxdepth 5, no roulette; medians of {args.rounds} interleaved "
             "rounds",
             f"- command: `bench/embree_rays.py --rounds {args.rounds} --spp {args.spp} "
             f"--threads {args.threads}`", "",
             *bl.table_head("renderer", "rays/path",
                            *[f"M rays/s per thread, {t}" for t in threads],
                            *[f"÷ Embree, {t}" for t in threads])]
    for name, label in (("embree", f"Embree {version} rtcIntersect1 / rtcOccluded1 "
                                   "(bench/peers/embree_rays.cpp)"),
                        ("mltedit", "mltedit path tracing (bench_pathtrace --rr off)")):
        cells = [f"{med[(name, t)] / t / 1e6:.2f}" for t in threads]
        ratios = [f"{med[(name, t)] / med[('embree', t)]:.2f}" for t in threads]
        lines.append(bl.table_row(label, f"{per_path[name]:.2f}", *cells, *ratios))
    lines += ["", "Raw rays/s: " + "; ".join(f"{n} x{t}: {[round(x) for x in v]}"
                                              for (n, t), v in rates.items()), "",
              "Embree's figure is its traversal with the least shading that chooses the rays; "
              "mltedit's includes all of its path tracing (materials, MIS, film), so the ratio "
              "is a lower bound on mltedit's traversal against Embree's.", ""]
    bl.write_lines(args.output, lines)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
