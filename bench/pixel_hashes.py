#!/usr/bin/env python3
"""pixel_hashes.py: SHA-256 of the pixel data of small renders of every integrator and rerender
method, so a refactoring can show that it changed no pixel, bit for bit.

    bench/pixel_hashes.py [--build build] [--check bench/results/pixel-hashes.txt]

Renders, on the bundled Cornell box (32x32) and the shared veach-mis (48x27): path and pssmlt
(each with and without `--lanes off`), and difference (`render --integrator`), and the rerender methods ours, rjn16, rjn16-mlt and pssmlt
(with a 16-spp source of S, path traced into a scratch cache). Each line is
`name sha256`, where the hash covers every layer's name and float data (bench_exr_pixels), not the
metadata, whose timings differ between runs. With --check, the lines must equal the file's, and
the script exits 1 naming the renders that differ. Same device, same bits: the hashes hold on one
OpenCL device (PoCL's CPU device here), not across devices."""

import hashlib
import os
import subprocess
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

ROOT, SHARED = bl.ROOT, bl.SHARED

SCENES = [
    # name, scene, edit, resolution, maxdepth
    ("cornell", "scenes/cornell-box/scene.pbrt", "scenes/cornell-box/edits/tallbox-gold.pbrt",
     "32x32", "5"),
    ("veach", os.path.join(SHARED, "veach-mis/scene-v4.pbrt"),
     "scenes/veach-mis/edit-glossy-rough.pbrt", "48x27", "3"),
]


def renders(scene, edit, resolution, maxdepth):
    common = ["--resolution", resolution, "--maxdepth", maxdepth, "--seed", "7", "-q"]
    yield "path", ["render", scene, "--spp", "8", "--integrator", "path"] + common
    # render_pt, where "path" took a lane kernel (the same bits as "path" elsewhere).
    yield "path-scalar", ["render", scene, "--spp", "8", "--integrator", "path",
                          "--lanes", "off"] + common
    yield "pssmlt", ["render", scene, "--spp", "8", "--integrator", "pssmlt"] + common
    # mlt_step, where "pssmlt" took a lane kernel (mlt_step_lanes*).
    yield "pssmlt-scalar", ["render", scene, "--spp", "8", "--integrator", "pssmlt",
                            "--lanes", "off"] + common
    yield "difference", ["render", scene, "--edit", edit, "--spp", "8", "--integrator",
                         "difference"] + common
    for method in ("ours", "rjn16", "rjn16-mlt", "pssmlt"):
        yield f"rerender-{method}", ["rerender", scene, "--edit", edit, "--spp", "16",
                                     "--source-spp", "16", "--method", method] + common


def pixel_hash(dump_tool, exr):
    data = subprocess.run([dump_tool, exr], check=True, stdout=subprocess.PIPE).stdout
    return hashlib.sha256(data).hexdigest()


def main():
    ap = bl.parser(__doc__)
    ap.add_argument("--check", help="file of recorded hashes that every line must match")
    args = ap.parse_args()
    mltedit = bl.Mltedit(os.path.join(args.build, "mltedit"))
    dump = bl.Mltedit(os.path.join(args.build, "bench_exr_pixels")).binary
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, MLTEDIT_CACHE_DIR=os.path.join(tmp, "cache"),
                   POCL_CACHE_DIR=os.path.join(tmp, "pocl"))
        for name, scene, edit, resolution, maxdepth in SCENES:
            scene = scene if os.path.isabs(scene) else os.path.join(ROOT, scene)
            edit = os.path.join(ROOT, edit)
            if not os.path.isfile(scene):
                sys.exit(f"{scene} is missing (the shared scenes sit beside the repository)")
            for kind, cmd in renders(scene, edit, resolution, maxdepth):
                out = os.path.join(tmp, f"{name}-{kind}.exr")
                mltedit.run(cmd + ["-o", out], env=env)
                line = f"{name}-{kind} {pixel_hash(dump, out)}"
                print(line, flush=True)
                lines.append(line)
    if args.check:
        with open(args.check) as f:
            recorded = dict(l.split() for l in f if l.strip() and not l.startswith("#"))
        differ = [l.split()[0] for l in lines if recorded.get(l.split()[0]) != l.split()[1]]
        missing = set(recorded) - {l.split()[0] for l in lines}
        if differ or missing:
            sys.exit(f"pixels differ from {args.check}: {', '.join(differ + sorted(missing))}")
        print(f"all {len(lines)} renders match {args.check}")


if __name__ == "__main__":
    main()
