#!/usr/bin/env python3
"""bench/session.py: how an edit session feels (issue 15). On the bundled Cornell box at 256x256
with a given source H, `mltedit session` runs while this script saves edits into its edit file:

- save -> first refreshed preview: from the rename of the edit file into place to the first new
  OUT.exr (the session writes it atomically, so a new inode), for three edits;
- save -> the RMSE that `mltedit rerender --spp 256` reaches on the same edit (rough gold): every
  refinement of that edit is copied as it appears and compared with a path-traced reference
  afterwards.

Writes bench/results/session.md. Python 3 standard library only; references are cached like
bench/quality.py's. Timings are of one run on a noisy machine: run it alone.

    bench/session.py [--build build] [--spp 256] [--ref-spp 1024]
"""

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import benchlib

RESOLUTION = "256x256"
MAXDEPTH = 5


def save(path, text):
    """Writes the edit beside its file and renames it into place, as editors do; returns the
    time of the rename."""
    with open(path + ".new", "w") as f:
        f.write(text)
    os.replace(path + ".new", path)
    return time.monotonic()


def stamp(path):
    try:
        st = os.stat(path)
        return (st.st_ino, st.st_mtime_ns)
    except FileNotFoundError:
        return None


def main():
    ap = benchlib.parser(__doc__)
    ap.add_argument("--spp", type=int, default=256, help="mutations per pixel of each re-render")
    ap.add_argument("--ref-spp", type=int, default=1024, help="spp of H and the reference")
    args = ap.parse_args()
    m = benchlib.Mltedit(os.path.join(args.build, "mltedit"))
    t_start = time.monotonic()
    gold = benchlib.Case("cornell-gold", benchlib.CORNELL, benchlib.cornell_edit("tallbox-gold"),
                         RESOLUTION, MAXDEPTH)
    refs = benchlib.References(m, benchlib.CACHE, args.ref_spp, args.ref_spp)
    source = refs.source(gold)
    reference = refs.target(gold)
    common = [benchlib.CORNELL, "--source", source, "--resolution", RESOLUTION, "--maxdepth",
              str(MAXDEPTH), "--spp", str(args.spp)]
    work = tempfile.mkdtemp(prefix="mltedit-session-")
    try:
        # The batch job to beat: a rerender command from scratch (load, kernels, source check).
        batch = m.run(["rerender", "--edit", gold.edit, "-o", os.path.join(work, "batch.exr")] +
                      common)
        batch_rmse = m.diff(os.path.join(work, "batch.exr"), reference)["rmse"]

        edit = os.path.join(work, "edit.pbrt")
        out = os.path.join(work, "out.exr")
        log = os.path.join(work, "session.log")
        with open(benchlib.cornell_edit("no-change")) as f:
            save(edit, f.read())
        cmd = [m.binary, "session", "--edit", edit, "-o", out] + common
        print("+ " + " ".join(cmd), file=sys.stderr, flush=True)
        with open(log, "w") as logf:
            proc = subprocess.Popen(cmd, stdout=logf, stderr=subprocess.STDOUT)

        def log_text():
            with open(log) as f:
                return f.read()

        def wait_log(text, count, seconds):
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                if log_text().count(text) >= count:
                    return True
                time.sleep(0.01)
            sys.exit(f"session: no '{text}' x{count} in {seconds} s:\n{log_text()}")

        wait_log("refinement 1:", 1, 300)  # the no-change edit: the source image written
        latencies = []
        snapshots = []
        for name in ("shortbox-glass", "leftwall-blue", "tallbox-gold"):
            with open(benchlib.cornell_edit(name)) as f:
                text = f.read()
            before = stamp(out)
            done_before = log_text().count("(done)")
            t0 = save(edit, text)
            last = before
            while True:
                now = stamp(out)
                if now != last and now is not None:
                    t = time.monotonic() - t0
                    if last == before:
                        latencies.append((name, t))
                    last = now
                    if name != "tallbox-gold":
                        break
                    copy = os.path.join(work, f"snap-{len(snapshots):03d}.exr")
                    shutil.copyfile(out, copy)
                    snapshots.append((t, copy))
                if name == "tallbox-gold" and log_text().count("(done)") > done_before and \
                        stamp(out) == last:
                    break
                time.sleep(0.005)
        proc.send_signal(signal.SIGINT)
        status = proc.wait(timeout=60)
        session_log = log_text()
        rows = []
        for t, path in snapshots:
            rmse = m.diff(path, reference)["rmse"]
            rows.append((t, rmse))
        reached = next((t for t, r in rows if r <= batch_rmse), None)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    device = m.device()
    lines = ["# Edit session latency (issue 15)", "",
             benchlib.date_line(benchlib.utc_now(), time.monotonic() - t_start), "",
             f"Device: {device}, {os.cpu_count()} threads. Bundled Cornell box, {RESOLUTION}, "
             f"maxdepth {MAXDEPTH}, source H at {args.ref_spp} spp, every re-render "
             f"`--spp {args.spp}` (ours, half and half). One run on a 2-core machine: noisy.", "",
             "Reproduce: `bench/session.py` (references cached in ~/.cache/mltedit).", "",
             "## Save -> first refreshed preview", "",
             *benchlib.table_head("edit", "seconds")]
    for name, t in latencies:
        lines.append(benchlib.table_row(name, f"{t:.2f}"))
    lines += ["", "## Convergence after saving the rough-gold edit", "",
              f"`mltedit rerender --spp {args.spp}` as one command: {batch.seconds:.1f} s from "
              f"start to file, RMSE {batch_rmse:.4g} (against a {args.ref_spp}-spp reference, "
              "its noise removed).", "",
              (f"The session reached that RMSE {reached:.1f} s after the save." if reached
               is not None else "The session did not reach that RMSE before its re-render "
               "ended."), "",
              *benchlib.table_head("seconds after save", "RMSE")]
    for t, rmse in rows:
        lines.append(benchlib.table_row(f"{t:.2f}", f"{rmse:.4g}"))
    lines += ["", f"Session exit status after SIGINT: {status}.", "", "Session output:", "",
              "```"] + session_log.strip().splitlines() + ["```"]
    path = os.path.join(benchlib.ROOT, "bench", "results", "session.md")
    benchlib.write_lines(path, lines)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
