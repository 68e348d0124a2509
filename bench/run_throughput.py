#!/usr/bin/env python3
"""bench/run_throughput.py: the standard throughput cases of bench/README.md. Runs bench_pathtrace,
bench_mlt and bench_postprocess and writes bench/results/throughput.md (a markdown table with the
figures, the date, the device and the exact commands; the raw key=value lines are kept at its
end).

    bench/run_throughput.py                          # uses build/ next to this folder
    bench/run_throughput.py --build build-release --spp 64
    BUILD_DIR=build-release SPP=64 bench/run_throughput.py     # the same, by environment

Every option defaults to the environment variable named in its help, then to the value in
brackets: --build (BUILD_DIR) [<repo>/build], --scenes (SCENES_DIR) [<repo>/../shared/scenes],
--spp (SPP) [32] samples (PT) and mutations (MLT) per pixel of every run, --sweep (SWEEP)
[1024,4096,16384,65536] chain counts of the sweep on the Cornell box, --veach-res (VEACH_RES)
[320x180] veach-mis's 1280x720 scaled by 1/4, --output (OUTPUT) [<repo>/bench/results/
throughput.md], --device (DEVICE) [all]: the OpenCL device passed as --device, or "all": every
device `mltedit devices` lists, one report each (throughput-<index>.md when there are several).

Cost: about 1.45 M traced paths per unit of SPP plus ~40 s of fixed cost (bootstraps, warm-ups,
scene loads): SPP=32 takes about 5 minutes on 2 PoCL CPU cores at ~0.2 M paths/s."""

import collections
import os
import tempfile
import platform
import re
import shlex
import sys
import time

sys.dont_write_bytecode = True  # no __pycache__ beside the scripts
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import benchlib as bl  # noqa: E402
import gen_mesh  # noqa: E402

MAXDEPTH = 5
CORNELL = bl.CORNELL
CORNELL_EDITS = [bl.cornell_edit(name) for name in ("tallbox-gold", "shortbox-glass")]
VEACH_EDIT = os.path.join(bl.ROOT, "scenes", "veach-mis", "edit-glossy-rough.pbrt")


def options():
    env = os.environ.get
    ap = bl.parser(__doc__)
    ap.add_argument("--scenes", default=bl.SHARED,
                    help="the shared scenes (veach-mis) [$SCENES_DIR, else ../shared/scenes]")
    ap.add_argument("--spp", type=int, default=env("SPP", "32"),
                    help="samples / mutations per pixel [$SPP, else 32]")
    ap.add_argument("--sweep", default=env("SWEEP", "1024,4096,16384,65536"),
                    help="chain counts of the sweep [$SWEEP, else 1024,4096,16384,65536]")
    ap.add_argument("--veach-res", default=env("VEACH_RES", "320x180"),
                    help="veach-mis resolution [$VEACH_RES, else 320x180]")
    ap.add_argument("--output", default=env("OUTPUT", os.path.join(bl.ROOT, "bench", "results",
                                                                   "throughput.md")),
                    help="the report [$OUTPUT, else bench/results/throughput.md]")
    ap.add_argument("--device", default=env("DEVICE") or "all",
                    help="an OpenCL device index, or all [$DEVICE, else all]")
    return ap.parse_args()


def die(message):
    sys.exit(f"run_throughput.py: error: {message}")


def devices(args):
    """The device indices to measure: --device, or each one that mltedit lists."""
    if args.device != "all":
        return [args.device]
    indices = [index for index, _, _ in bl.Mltedit(os.path.join(args.build, "mltedit")).devices()]
    if not indices:
        die("no OpenCL device")
    return indices


def programs(args):
    """The three bench_* binaries and the scene files, or an error naming what is missing."""
    bins = {name: os.path.join(args.build, f"bench_{name}")
            for name in ("pathtrace", "mlt", "postprocess")}
    for path in bins.values():
        if not os.access(path, os.X_OK):
            die(f"{path} is missing: build it with\n"
                f"    cmake -S {bl.ROOT} -B {args.build} -DCMAKE_BUILD_TYPE=Release &&\n"
                f"    cmake --build {args.build} --target bench_pathtrace bench_mlt "
                "bench_postprocess")
    for path in [CORNELL] + CORNELL_EDITS + [veach(args), VEACH_EDIT]:
        if not os.path.isfile(path):
            die(f"scene file {path} is missing")
    return bins


def veach(args):
    return os.path.join(args.scenes, "veach-mis", "scene-v4.pbrt")


class Benchmarks:
    """Runs the bench programs; keeps every command as run and every key=value line it printed,
    with the case it belongs to."""

    def __init__(self, device):
        self.dev = ["--device", device]
        self.commands, self.lines = [], []  # lines: (case, line)

    def run(self, case, cmd):
        cmd = [str(c) for c in cmd + self.dev]
        self.commands.append(" ".join(quote(c) for c in cmd))
        output = bl.run(cmd, merge_stderr=False).output.rstrip("\n")
        if not output:
            die(f"'{self.commands[-1]}' printed nothing")
        for line in output.split("\n"):
            print(line, file=sys.stderr)
            self.lines.append((case, line))


def quote(arg):
    """An argument as the shell would need it (only unusual ones are quoted)."""
    return arg if re.fullmatch(r"[A-Za-z0-9_./,:=+-]+", arg) else shlex.quote(arg)


def measure(args, bins, device):
    """Runs every standard case on `device`; returns its Benchmarks."""
    b = Benchmarks(device)
    cornell = ["--resolution", "256x256", "--spp", args.spp, "--maxdepth", MAXDEPTH]
    veach_opts = ["--resolution", args.veach_res, "--spp", args.spp, "--maxdepth", MAXDEPTH]
    # Path tracing without Russian roulette (as the peers were timed), then with it (the
    # product's default); the large meshes without, at maxdepth 5 like the rest.
    for rr in ("off", "on"):
        b.run("cornell", [bins["pathtrace"], CORNELL] + cornell + ["--repeat", 3, "--rr", rr])
        b.run("veach-mis", [bins["pathtrace"], veach(args)] + veach_opts +
              ["--repeat", 3, "--rr", rr])
    coffee = os.path.join(args.scenes, "coffee", "scene-v4.pbrt")
    if os.path.isfile(coffee):
        b.run("coffee", [bins["pathtrace"], coffee, "--lenient", "--resolution", "200x250",
                         "--spp", args.spp, "--maxdepth", MAXDEPTH, "--repeat", 3, "--rr", "off"])
    with tempfile.TemporaryDirectory(prefix="mltedit-terrain-") as tmp:
        b.run("terrain (generated)", [bins["pathtrace"], gen_mesh.write_scene(tmp)] +
              cornell + ["--repeat", 3, "--rr", "off"])
    # The chains' runs are the best of 5 (bench_mlt interleaves them with PT's): on a shared
    # virtual machine, single runs one after another gave the same single-scene chain 0.68 and
    # 1.24 x PT in one report (2026-12-22).
    for edit in CORNELL_EDITS:
        name = os.path.splitext(os.path.basename(edit))[0]
        b.run(f"cornell/{name}", [bins["mlt"], CORNELL, "--edit", edit] + cornell +
              ["--repeat", 5])
    b.run("veach-mis/glossy-rough", [bins["mlt"], veach(args), "--edit", VEACH_EDIT] + veach_opts +
          ["--repeat", 5])
    b.run("cornell/sweep", [bins["mlt"], CORNELL] + cornell + ["--chains-sweep", args.sweep])
    for res in ("256x256", "1024x1024"):
        b.run("postprocess", [bins["postprocess"], "--resolution", res, "--repeat", 3])
    return b


# ------------------------------------------------------------------------------------ the report
def fields(line):
    """The key=value pairs of a bench line; a quoted value may hold spaces (quotes removed)."""
    return {m.group(1): m.group(2).replace('"', "")
            for m in re.finditer(r'(?:^| )([^ =]+)=("[^"]*"|[^ ]*)', line)}


def number(text):
    """`text` as a number the way awk reads it: 0 when it is none (a missing key, n/a)."""
    try:
        return float(text)
    except ValueError:
        return 0.0


def mega(value, divisor=""):
    """value / divisor in millions, 3 decimals (no divisor: 1)."""
    return f"{number(value) / (number(divisor) if divisor else 1) / 1e6:.3f} M"


def rows(lines, keep):
    """(case, fields) of the lines for which keep(case, line, fields) holds; a missing key reads
    as ''."""
    parsed = ((case, line, collections.defaultdict(str, fields(line))) for case, line in lines)
    return [(case, f) for case, line, f in parsed if keep(case, line, f)]


def header(first, args, elapsed, command):
    return [
        "# Throughput (bench/run_throughput.py)", "",
        bl.date_line(bl.utc_now(), elapsed),
        f"- device: {first['device']}; compute units {first['compute_units']}, host threads "
        f"{first['host_threads']}, POCL_MAX_PTHREAD_COUNT {first['pocl_max_threads']}",
        f"- host: {host()}",
        f"- settings: spp {args.spp} (PT samples = MLT mutations per pixel), maxdepth {MAXDEPTH}, "
        f"Cornell box 256x256, veach-mis {args.veach_res}",
        f"- command: `{command}`", "",
        "Per core = divided by the device's compute units. Ratios: PSSMLT mutations/s over PT",
        "paths/s at the same spp (target >= 0.9); two-scene seconds per ray over single-scene",
        "(target <= 1.15, issue 12's measure; per mutation too, as the chains trace different",
        'paths). Chain figures are the chain phase; "with bootstrap" adds the bootstrap.',
        "bench_mlt interleaves its runs of a case (PT, PSSMLT, difference, pair, best of 5 each),",
        "so its peak RSS is the case's process peak over all of them, in every row.",
        ""]


def host():
    """'kernel release machine; CPU model', as uname -srm and /proc/cpuinfo give them."""
    u = platform.uname()
    model = ""
    try:
        with open("/proc/cpuinfo") as f:
            model = next((l.rstrip("\n").rsplit(": ", 1)[-1] for l in f
                          if "model name" in l), "")
    except OSError:
        pass
    return f"{u.system} {u.release} {u.machine}; {model}"


def path_tracing(lines):
    out = ["## Path tracing (bench_pathtrace, best of 3)", "",
           *bl.table_head("case", "triangles", "roulette", "resolution", "spp", "paths/s",
                          "paths/s/core", "rays/s", "rays/s/core", "rays/path", "peak RSS MiB",
                          "compile cold / cached s")]
    for c, f in rows(lines, lambda c, line, f: line.startswith("scene=")):
        cu = f["compute_units"]
        out.append(bl.table_row(c, f["triangles+spheres"], f.get("rr", "off"), f["resolution"],
                                f["spp"], mega(f["paths_per_s"]),
                                mega(f["paths_per_s"], cu), mega(f["rays_per_s"]),
                                mega(f["rays_per_s"], cu), f["rays_per_path"], f["peak_rss_mib"],
                                f"{f['compile_cold_s']} / {f['compile_cached_s']}"))
    return out + ["| *pbrt-v3, Cornell box (issue)* | | | | | | *0.22 M* | | *1.4 M* | | | |",
                  "| *Embree, incoherent rays (issue)* | | | | | | | | *6 M* | | | |", ""]


def markov_chains(lines):
    out = ["## Markov chains (bench_mlt)", "",
           *bl.table_head("case", "run", "chains", "mutations", "mutations/s", "per core",
                          "with bootstrap", "accept large / small / flip", "state bytes",
                          "B/chain/dim", "peak RSS MiB", "ratio")]
    runs = ("pssmlt", "difference", "pair", "pt")
    for c, f in rows(lines, lambda c, line, f: f["run"] in runs and not c.endswith("/sweep")):
        cu = f["compute_units"]
        if f["run"] == "pt":
            out.append(bl.table_row(c, "pt (paths/s)", None, f["paths"], mega(f["paths_per_s"]),
                                    mega(f["paths_per_s"], cu), None, None, None, None,
                                    f["peak_rss_mib"], None))
            continue
        if f["run"] == "pssmlt":
            ratio = f"PSSMLT/PT {f['mlt_over_pt']}"
        else:
            ratio = f"cost {f['two_scene_cost']}"
        out.append(bl.table_row(c, f["run"], f["chains"], f["mutations"],
                                mega(f["mutations_per_s"]), mega(f["mutations_per_s"], cu),
                                mega(f["mutations_per_s_with_bootstrap"]), acceptance(f, True),
                                f["state_bytes"], f["bytes_per_chain_dim"], f["peak_rss_mib"],
                                ratio))
    return out + [""]


def acceptance(f, flips):
    kinds = ("large", "small", "flip") if flips else ("large", "small")
    return " / ".join(f["acceptance_" + k] for k in kinds)


def targets(lines):
    out = ["## Targets", "",
           *bl.table_head("case", "PSSMLT / PT (>= 0.9)",
                          "two-scene cost per ray (<= 1.15, worse of difference and pair)",
                          "the same per mutation")]
    for c, f in rows(lines, lambda c, line, f: f["run"] == "summary"):
        out.append(bl.table_row(c, f"{f['mlt_over_pt']} ({f['mlt_over_pt_ok']})",
                                f"{f['two_scene_cost_per_ray']} "
                                f"({f['two_scene_cost_per_ray_ok']})",
                                f"{f['two_scene_cost']} ({f['two_scene_cost_ok']})"))
    return out + [""]


def chain_sweep(lines):
    out = ["## Chain-count sweep (Cornell box 256x256, single-scene PSSMLT, fixed total "
           "mutations)", "",
           *bl.table_head("chains", "mutations", "mutations/s", "with bootstrap", "PSSMLT/PT",
                          "state bytes", "accept large / small", "peak RSS MiB")]
    for _, f in rows(lines, lambda c, line, f: f["run"] == "sweep"):
        out.append(bl.table_row(f["chains"], f["mutations"], mega(f["mutations_per_s"]),
                                mega(f["mutations_per_s_with_bootstrap"]), f["mlt_over_pt"],
                                f["state_bytes"], acceptance(f, False), f["peak_rss_mib"]))
    return out + [""]


def postprocess(lines):
    out = ["## NL-means and blend (bench_postprocess, best of 3)", "",
           "The NL-means filter of the 6 unique 3x3 covariance entries per pixel (OpenCL, 7x7 "
           "window,", "3x3 patch) and the host blend (assemble Σ, Cholesky solve, weights; one "
           "host thread).", "",
           *bl.table_head("resolution", "NL-means s", "NL-means pixels/s", "blend s",
                          "blend pixels/s")]
    for _, f in rows(lines, lambda c, line, f: f["run"] == "postprocess"):
        out.append(bl.table_row(f["resolution"], f["nlm_seconds"], mega(f["nlm_pixels_per_s"]),
                                f["blend_seconds"], mega(f["blend_pixels_per_s"])))
    return out + [""]


def report(lines, commands, args, elapsed, command):
    """throughput.md: the settings, one table per program and kind of run, then the commands and
    every raw line."""
    first = collections.defaultdict(str, fields(lines[0][1]))
    return (header(first, args, elapsed, command) + path_tracing(lines) + markov_chains(lines)
            + targets(lines) + chain_sweep(lines) + postprocess(lines)
            + ["## Commands and raw output", "", "```"] + commands + [""]
            + [line for _, line in lines] + ["```"])


def main():
    args = options()
    indices = devices(args)
    for device in indices:
        output = args.output
        if len(indices) > 1:
            output = f"{output.removesuffix('.md')}-{device}.md"
        bins = programs(args)
        start = time.time()
        print(f"run_throughput.py: SPP={args.spp} (samples / mutations per pixel), maxdepth "
              f"{MAXDEPTH}; expect about {args.spp * 7 + 40} s at 0.2 M paths/s", file=sys.stderr)
        b = measure(args, bins, device)
        elapsed = time.time() - start
        command = " ".join([f"BUILD_DIR={args.build}", f"SPP={args.spp}", f"SWEEP={args.sweep}",
                            f"VEACH_RES={args.veach_res}", f"DEVICE={device}", sys.argv[0]])
        bl.write_lines(output, report(b.lines, b.commands, args, elapsed, command))
        print(f"run_throughput.py: wrote {output} ({elapsed:.0f} s)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
