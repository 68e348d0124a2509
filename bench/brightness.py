#!/usr/bin/env python3
"""bench/brightness.py: PSSMLT's whole-image brightness against path tracing (issue 11's target:
within 0.5 % on each of 6 seeds at 64 spp, default settings).

    bench/brightness.py [--build build] [--seeds 6] [--spp 64] [--ref-spp 512] [-- extra options]

On the public Cornell box (../shared/scenes/cornell-box, 256x256, maxdepth 5) it path traces one
reference at --ref-spp (seed 77), then renders `render --integrator pssmlt` at --spp for seeds 1
to --seeds, with any options after `--`. It prints each seed's luminance mean relative to the
reference's, in percent, and the largest deviation. The reference's own noise in its mean is far
below these deviations at 512 spp (a mean over 65 536 pixels)."""
import os
import re
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

SCENE = os.path.join(bl.ROOT, "..", "shared", "scenes", "cornell-box", "scene-v4.pbrt")


def luminance_mean(m, image):
    """The Rec. 709 luminance of an image's per-channel means, as `mltedit diff` prints them."""
    out = m.run(["diff", image, image]).output
    r, g, b = (float(x) for x in re.search(r"mean \(([^,]+), ([^,]+), ([^)]+)\)", out).groups())
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def main():
    argv = sys.argv[1:]
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    ap = bl.parser(__doc__)
    ap.add_argument("--seeds", type=int, default=6)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--ref-spp", type=int, default=512)
    args = ap.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    m = bl.Mltedit(os.path.join(args.build, "mltedit"))
    common = [SCENE, "--resolution", "256x256", "--maxdepth", "5", "-q"]
    with tempfile.TemporaryDirectory() as tmp:
        ref = os.path.join(tmp, "pt.exr")
        m.run(["render"] + common + ["--spp", args.ref_spp, "--seed", 77, "-o", ref])
        mean_ref = luminance_mean(m, ref)
        deviations = []
        for seed in range(1, args.seeds + 1):
            out = os.path.join(tmp, f"pssmlt-{seed}.exr")
            m.run(["render"] + common + ["--integrator", "pssmlt", "--spp", args.spp,
                                         "--seed", seed, "-o", out] + extra)
            deviations.append(100 * (luminance_mean(m, out) / mean_ref - 1))
    print(f"brightness: pssmlt {args.spp} spp against path tracing {args.ref_spp} spp, Cornell "
          f"box 256x256, {m.device()}, options: {' '.join(extra) or 'default'}")
    print("  per seed: " + " ".join(f"{d:+.2f}" for d in deviations) + " %; largest |deviation| "
          f"{max(abs(d) for d in deviations):.2f} %")


if __name__ == "__main__":
    main()
