"""benchlib.py: what the bench/ scripts share: running a program (echoed, timed, its peak
memory), mltedit and its devices, reading its figures, the case list, cached references, the
statistics over seeds (ALGORITHM.md §6), and the pieces of every report (options, date, text
files, gnuplot figures).

Python 3 standard library only. Every command a script runs is echoed to stderr, and every
reference is rendered once and cached (outside the repository) under a name that encodes what
made it, with the command kept in the report."""

import argparse
import collections
import math
import os
import re
import shlex
import shutil
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The shared scenes ($SHARED in a case list): ../shared/scenes beside the repository, or
# $SCENES_DIR.
SHARED = os.environ.get("SCENES_DIR", os.path.join(os.path.dirname(ROOT), "shared", "scenes"))
# The bundled Cornell box, the scene of most figures, and its edits.
CORNELL = os.path.join(ROOT, "scenes", "cornell-box", "scene.pbrt")


def cornell_edit(name):
    return os.path.join(ROOT, "scenes", "cornell-box", "edits", f"{name}.pbrt")


# Where bench/quality.py and bench/convergence.py cache their references.
CACHE = os.path.join(os.path.expanduser("~"), ".cache", "mltedit", "bench-quality")

# Methods that add H_M (and so carry its noise): their RMSE cannot fall below the floor.
USES_SOURCE = ("rjn16", "rjn16-mlt", "ours")

# What one command did: its output, wall seconds, and its peak resident set in MiB.
Run = collections.namedtuple("Run", "output seconds peak_mib")


def run(cmd, env=None, merge_stderr=True):
    """Runs cmd, echoed to stderr first; returns its Run. Exits with the command (and what it
    printed) when it fails. With merge_stderr=False the output is stdout alone and the program's
    stderr goes straight to ours. The peak memory is that process's own (wait4's ru_maxrss)."""
    cmd = [str(c) for c in cmd]
    print("+ " + shlex.join(cmd), file=sys.stderr, flush=True)
    t0 = time.monotonic()
    stderr = subprocess.STDOUT if merge_stderr else None
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=stderr, text=True, env=env)
    with p.stdout:
        output = p.stdout.read()
    _, status, usage = os.wait4(p.pid, 0)
    p.returncode = os.waitstatus_to_exitcode(status)  # so that Popen does not wait again
    seconds = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {shlex.join(cmd)}\n{output}")
    return Run(output, seconds, usage.ru_maxrss / 1024.0)


def parser(doc):
    """An option parser whose --help prints the script's docstring, with --build: the build
    folder, $BUILD_DIR or build/ at the repository root."""
    ap = argparse.ArgumentParser(description=doc,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.environ.get("BUILD_DIR", os.path.join(ROOT, "build")),
                    help="build folder [$BUILD_DIR, else build/ at the repository root]")
    return ap


def utc_now():
    return time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())


def date_line(date, wall):
    """A report's first line: when it was made and how long the script took."""
    return f"- date: {date}; script wall time {wall:.0f} s"


def table_row(*cells):
    """A markdown table row. A cell None (the column does not apply) is written '| |', an empty
    value '|  |', as the reports have always spelled them."""
    return "|" + "|".join(" " if c is None else f" {c} " for c in cells) + "|"


def table_head(*columns):
    """A markdown table's header row and rule."""
    return [table_row(*columns), "|" + "---|" * len(columns)]


def write_lines(path, lines):
    """Writes a report, one string a line, making its folder if need be."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def gnuplot(png, title, panels, who):
    """Draws `png`: two log-log panels side by side under `title`, each a block of gnuplot
    commands ending in its plot. Without gnuplot it says so and returns False."""
    if not shutil.which("gnuplot"):
        print(f"{who}: no plot (needs gnuplot: apt install gnuplot-nox)", file=sys.stderr)
        return False
    script = "\n".join([
        "set terminal pngcairo size 1100,420 font ',10'", f"set output '{png}'",
        f"set multiplot layout 1,2 title '{title}'", "set logscale xy", "set grid",
        *panels, "unset multiplot", ""])
    subprocess.run(["gnuplot"], input=script, text=True, check=True)
    print(f"{who}: wrote {png}", file=sys.stderr)
    return True


class Case:
    def __init__(self, name, scene, edit, resolution, maxdepth):
        self.name, self.resolution, self.maxdepth = name, resolution, int(maxdepth)
        self.scene, self.edit = expand(scene), expand(edit)


def expand(path):
    path = path.replace("$SHARED", SHARED)
    return path if os.path.isabs(path) else os.path.join(ROOT, path)


def read_cases(path, only=None):
    cases = []
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            cols = line.split()
            if len(cols) != 5:
                sys.exit(f"{path}:{lineno}: expected 'name scene edit WxH maxdepth', got {line!r}")
            case = Case(*cols)
            if only is not None and case.name not in only:
                continue
            for p in (case.scene, case.edit):
                if not os.path.isfile(p):
                    sys.exit(f"{path}:{lineno}: {p} does not exist")
            cases.append(case)
    if only:
        missing = set(only) - {c.name for c in cases}
        if missing:
            sys.exit(f"{path}: no case named {', '.join(sorted(missing))}")
    return cases


class Mltedit:
    def __init__(self, binary):
        if not os.access(binary, os.X_OK):
            sys.exit(f"{binary} is missing: build first (cmake --build build)")
        self.binary = binary

    def run(self, args, env=None):
        """Runs mltedit ARGS; returns its Run (stdout and stderr together). Exits on failure."""
        return run([self.binary] + list(args), env=env)

    def devices(self):
        """[(index, name, is the default)] of the OpenCL devices `mltedit devices` lists."""
        found = []
        for line in self.run(["devices"]).output.splitlines():
            m = re.match(r"^\[(\d+)\] (.*?)(  \(default\))?$", line)
            if m:
                found.append((m.group(1), m.group(2), m.group(3) is not None))
        return found

    def device(self):
        """The default device's name, or 'unknown'."""
        return next((name for _, name, default in self.devices() if default), "unknown")

    def diff(self, image, reference, layer=None, region=None):
        """The figures of `mltedit diff`: rmse (reference noise removed), relmse, noise (of the
        reference), region_rmse (with `region`, a difference image)."""
        args = ["diff", image, reference]
        if layer:
            args += ["--layer", layer]
        if region:
            args += ["--region", region]
        out = self.run(args).output
        figures = {}
        for key, pattern in (
            ("rmse", r"^RMSE with the reference's noise removed (\S+)"),
            ("relmse", r"^MSE \S+  RMSE \S+  relMSE (\S+)"),
            ("noise", r"^reference noise (\S+)"),
            ("region_rmse", r"^region RMSE with the reference's noise removed (\S+)"),
            ("region_pixels", r"^region pixels (\d+)"),
        ):
            m = re.search(pattern, out, re.M)
            if m:
                figures[key] = float(m.group(1))
        m = re.search(r"^region box (\d+) (\d+) (\d+) (\d+)", out, re.M)
        if m:
            figures["region_box"] = tuple(int(x) for x in m.groups())
        return figures


def stage_times(output):
    """Stage seconds from mltedit's summary line: '... (..., step 1 4.55 s, step 2 3.73 s,
    total 8.56 s)' -> {'step 1': 4.55, 'step 2': 3.73, 'total': 8.56}."""
    line = [l for l in output.splitlines() if l.startswith("wrote ")]
    if not line:
        return {}
    inner = line[-1][line[-1].rfind("(") + 1 :]
    return {m.group(1).strip(): float(m.group(2))
            for m in re.finditer(r"([a-z][a-z 0-9]*?) ([0-9.]+) s\b", inner)}


class References:
    """H_M (S by path tracing), the reference T (path tracing, with its variance) and a long
    difference render D (for the edited-region mask) per case, cached in `cache`."""

    def __init__(self, mltedit, cache, ref_spp, diff_spp):
        self.m, self.cache, self.ref_spp, self.diff_spp = mltedit, cache, ref_spp, diff_spp
        self.commands = []
        os.makedirs(cache, exist_ok=True)

    def _render(self, name, args):
        path = os.path.join(self.cache, name)
        cmd = ["render"] + args + ["-o", path]
        self.commands.append(shlex.join(["mltedit"] + [str(a) for a in cmd]))
        if not os.path.isfile(path):
            self.m.run(cmd + ["-q"])
        return path

    def source(self, case):
        base = os.path.basename(os.path.dirname(case.scene))
        return self._render(
            f"H-{base}-{case.resolution}-d{case.maxdepth}-{self.ref_spp}.exr",
            [case.scene, "--resolution", case.resolution, "--maxdepth", case.maxdepth,
             "--spp", self.ref_spp, "--seed", 1000])

    def target(self, case):
        return self._render(
            f"R-{case.name}-{case.resolution}-d{case.maxdepth}-{self.ref_spp}.exr",
            [case.scene, "--edit", case.edit, "--resolution", case.resolution, "--maxdepth",
             case.maxdepth, "--spp", self.ref_spp, "--seed", 2000])

    def difference(self, case):
        return self._render(
            f"D-{case.name}-{case.resolution}-d{case.maxdepth}-{self.diff_spp}.exr",
            [case.scene, "--edit", case.edit, "--integrator", "difference", "--resolution",
             case.resolution, "--maxdepth", case.maxdepth, "--spp", self.diff_spp, "--seed", 3000])


def guard_case():
    """The CI guard's case: the Cornell box's gold edit at 64x64, maxdepth 5, with its committed
    source H and reference R (bench/refs/README.md). Returns (case, H path, R path)."""
    refs = os.path.join(ROOT, "bench", "refs")
    case = Case("cornell-gold", "scenes/cornell-box/scene.pbrt",
                "scenes/cornell-box/edits/tallbox-gold.pbrt", "64x64", 5)
    return (case, os.path.join(refs, "H-cornell-64x64.exr"),
            os.path.join(refs, "R-cornell-gold-64x64.exr"))


def method_args(case, method, spp, source, seed):
    """mltedit arguments that render `method` ('pt', 'pssmlt', 'rjn16', 'rjn16-mlt', 'ours' or
    'ours N1:N2') of a case at `spp`."""
    common = ["--resolution", case.resolution, "--maxdepth", case.maxdepth, "--seed", seed]
    if method == "pt":
        return ["render", case.scene, "--edit", case.edit, "--spp", spp] + common
    args = ["rerender", case.scene, "--edit", case.edit, "--source", source, "--spp", spp]
    if method.startswith("ours "):
        args += ["--method", "ours", "--split", method.split()[1]]
    else:
        args += ["--method", method]
    return args + common


def measure(m, case, method, spp, source, reference, seed, out, region=None, quiet=True):
    """Renders `method` of a case at `spp` and `seed` into `out` and compares it with
    `reference`: the figures of Mltedit.diff (inside `region` too, when given), plus the wall
    `seconds` and the `stages` of the render."""
    args = method_args(case, method, spp, source, seed) + ["-o", out] + (["-q"] if quiet else [])
    rendered = m.run(args)
    figures = m.diff(out, reference, region=region)
    figures["seconds"] = rendered.seconds
    figures["stages"] = stage_times(rendered.output)
    return figures


def interleaved_rounds(rounds, threads, runners, label):
    """Runs every (name, run) of `runners` at every thread count in turn, round after round, so
    that a burst of load on a shared machine hits them alike; returns {(name, threads): [result of
    run(threads) per round]}, a None result (the runner could not run) left out. Each run is
    logged to stderr as 'name threads=T ' + label(result)."""
    results = {(name, t): [] for name, _ in runners for t in threads}
    for _ in range(rounds):
        for t in threads:
            for name, run in runners:
                r = run(t)
                if r is not None:
                    results[(name, t)].append(r)
                print(f"{name} threads={t} {label(r)}", file=sys.stderr, flush=True)
    return results


def mean_std(xs):
    xs = [x for x in xs if x is not None]
    if not xs:
        return None, None
    return statistics.fmean(xs), (statistics.stdev(xs) if len(xs) > 1 else 0.0)


def equal_time_rmse(rmse, seconds, target_seconds, floor):
    """The RMSE a method would reach in `target_seconds`, extrapolated from its RMSE in `seconds`
    assuming the error variance above the floor falls as 1/time (independent work; the H_M floor,
    for the methods that add H_M, does not fall): sqrt(f^2 + (rmse^2 - f^2) * seconds / target)."""
    f2 = floor * floor
    return math.sqrt(f2 + max(0.0, rmse * rmse - f2) * seconds / target_seconds)
