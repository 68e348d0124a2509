#!/usr/bin/env python3
"""bench/gallery.py: renders the README's pictures into bench/results/ (PNG previews; the EXRs
stay in a temporary folder) and prints each command's wall time: the bundled Cornell box (source,
a gold re-render, its difference, PSSMLT), and each shared scene (veach-mis, Bitterli's Cornell
box, coffee, and a re-render of coffee with its orange plastic turned to copper).

    bench/gallery.py --build build
    bench/gallery.py --only coffee coffee-copper-ours
    BUILD_DIR=build ONLY="coffee coffee-copper-ours" bench/gallery.py    # the same, by environment

A re-render reads its source's picture, so --only must name that too. The shared scenes are
found through --scenes ($SCENES_DIR, else ../shared/scenes)."""

import os
import shlex
import shutil
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402

CORNELL, GOLD = bl.CORNELL, bl.cornell_edit("tallbox-gold")
COPPER = os.path.join(bl.ROOT, "scenes", "coffee", "edit-orange-to-copper.pbrt")


def pictures(scenes, exr):
    """[(name, mltedit arguments)] in rendering order; exr(name) is where that picture's EXR
    goes, which a re-render reads as its source."""
    veach = os.path.join(scenes, "veach-mis", "scene-v4.pbrt")
    coffee = os.path.join(scenes, "coffee", "scene-v4.pbrt")
    cornell_v4 = os.path.join(scenes, "cornell-box", "scene-v4.pbrt")
    return [
        ("cornell-source", ["render", CORNELL, "--spp", 1024]),
        ("cornell-gold-ours", ["rerender", CORNELL, "--edit", GOLD, "--source",
                               exr("cornell-source")]),
        ("cornell-gold-difference", ["render", CORNELL, "--edit", GOLD, "--integrator",
                                     "difference", "--spp", 128]),
        ("cornell-gold-pssmlt", ["render", CORNELL, "--edit", GOLD, "--integrator", "pssmlt",
                                 "--spp", 256]),
        ("veach-mis", ["render", veach, "--resolution", "640x360", "--spp", 256]),
        ("cornell-box-v4", ["render", cornell_v4, "--resolution", "256x256", "--spp", 256]),
        ("coffee", ["render", coffee, "--resolution", "320x400", "--spp", 256]),
        ("coffee-copper-ours", ["rerender", coffee, "--edit", COPPER, "--resolution", "320x400",
                                "--spp", 256, "--source", exr("coffee")]),
    ]


def options():
    ap = bl.parser(__doc__)
    ap.add_argument("--only", nargs="+", default=os.environ.get("ONLY", "").split() or None,
                    metavar="NAME", help="render just these pictures [$ONLY, else all]")
    ap.add_argument("--scenes", default=bl.SHARED,
                    help="the shared scenes [$SCENES_DIR, else ../shared/scenes]")
    ap.add_argument("--out", default=os.path.join(bl.ROOT, "bench", "results"),
                    help="where the PNGs go [bench/results]")
    return ap.parse_args()


def main():
    args = options()
    m = bl.Mltedit(os.path.join(args.build, "mltedit"))
    with tempfile.TemporaryDirectory() as tmp:
        def exr(name):
            return os.path.join(tmp, f"{name}.exr")

        todo = pictures(args.scenes, exr)
        unknown = set(args.only or []) - {name for name, _ in todo}
        if unknown:
            sys.exit(f"gallery.py: no picture named {', '.join(sorted(unknown))}; the pictures: "
                     f"{' '.join(name for name, _ in todo)}")
        os.makedirs(args.out, exist_ok=True)
        for name, mltedit_args in todo:
            if args.only and name not in args.only:
                continue
            seconds = m.run(mltedit_args + ["-q", "-o", exr(name)]).seconds
            shutil.copy(os.path.join(tmp, f"{name}.png"), os.path.join(args.out, f"{name}.png"))
            print(f"{name}: {seconds:.0f} s: mltedit {shlex.join(str(a) for a in mltedit_args)}",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
