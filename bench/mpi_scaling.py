#!/usr/bin/env python3
"""bench/mpi_scaling.py: render and rerender on Open MPI ranks (issue 16). On this machine it
times one process with 2 threads against 2 ranks with 1 thread each (the same 2 cores, so the
ratio shows the cost of splitting, not a speed-up), interleaved, medians of --repeat runs, and
records the bytes each rank reduces per image (mltedit:reduced_bytes). From those figures it
extrapolates the N-node efficiency of a 1024x1024 rerender (model and assumptions in the
report). Writes bench/results/mpi-scaling.md.

    bench/mpi_scaling.py [--build build] [--repeat 3]

Python 3 standard library only; needs mpirun (openmpi-bin) and an MPI build.
"""

import os
import shutil
import statistics
import tempfile
import time

import benchlib

MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "OMPI_MCA_rmaps_base_oversubscribe": "1"}


def metadata(exr):
    """Two mltedit:* string attributes of an EXR, read from its header (name, type name, size,
    value)."""
    with open(exr, "rb") as f:
        head = f.read(1 << 16)
    found = {}
    for key in (b"mltedit:reduced_bytes", b"mltedit:ranks"):
        i = head.find(key + b"\0")
        if i >= 0:
            j = i + len(key) + 1
            j = head.index(b"\0", j) + 1  # the attribute type name ("string")
            size = int.from_bytes(head[j:j + 4], "little")
            found[key.decode()] = head[j + 4:j + 4 + size].decode()
    return found


def main():
    ap = benchlib.parser(__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    m = benchlib.Mltedit(os.path.join(args.build, "mltedit"))
    if not shutil.which("mpirun"):
        raise SystemExit("mpirun is missing: apt-get install openmpi-bin")
    t_start = time.monotonic()
    work = tempfile.mkdtemp(prefix="mltedit-mpi-")
    res = "256x256"
    common = [benchlib.CORNELL, "--resolution", res, "--maxdepth", "5"]
    source = os.path.join(work, "h.exr")
    m.run(["render"] + common + ["--spp", "256", "-q", "-o", source])
    cases = [
        ("render path, 64 spp", ["render"] + common + ["--spp", "64"]),
        ("render pssmlt, 64 spp", ["render"] + common + ["--spp", "64", "--integrator",
                                                          "pssmlt"]),
        ("rerender ours, 64 spp", ["rerender"] + common +
         ["--spp", "64", "--edit", benchlib.cornell_edit("tallbox-gold"), "--source", source]),
    ]
    configs = [("1 process x 2 threads", 1, "2"), ("2 ranks x 1 thread", 2, "1"),
               ("1 process x 1 thread", 1, "1")]
    times = {(c, k): [] for c, _ in cases for k, _, _ in configs}
    reduced = {}
    stages = []  # the rerender's stage times, one process x 2 threads
    for _ in range(args.repeat):
        for cname, cargs in cases:
            for kname, ranks, threads in configs:
                env = dict(os.environ, POCL_MAX_PTHREAD_COUNT=threads, **MPI_ENV)
                out = os.path.join(work, "x.exr")
                cmd = [m.binary] + cargs + ["-o", out]
                if ranks > 1:
                    cmd = ["mpirun", "-np", str(ranks)] + cmd
                run = benchlib.run(cmd, env=env)
                times[(cname, kname)].append(run.seconds)
                if cname.startswith("rerender") and ranks == 1 and threads == "2":
                    stages.append(benchlib.stage_times(run.output))
                if ranks > 1:
                    reduced[cname] = int(metadata(out).get("mltedit:reduced_bytes", "0"))
    shutil.rmtree(work, ignore_errors=True)

    med = {k: statistics.median(v) for k, v in times.items()}
    lines = ["# Open MPI ranks (issue 16)", "",
             benchlib.date_line(benchlib.utc_now(), time.monotonic() - t_start), "",
             f"Device: {m.device()}; this machine has {os.cpu_count()} cores. Bundled Cornell box "
             f"{res}, maxdepth 5. Wall time of the whole command (start-up, load, kernels from the "
             f"cache, sampling, reduction, write), median of {args.repeat} interleaved runs. "
             "POCL_MAX_PTHREAD_COUNT sets the threads per rank. Noisy 2-core machine.", "",
             "Reproduce: `bench/mpi_scaling.py`.", "",
             *benchlib.table_head("case", *[k for k, _, _ in configs],
                                  "2 ranks ÷ 1 process (same 2 cores)", "bytes reduced per rank"),
             ]
    for cname, _ in cases:
        a, b, c = (med[(cname, k)] for k, _, _ in configs)
        lines.append(benchlib.table_row(cname, f"{a:.2f} s", f"{b:.2f} s", f"{c:.2f} s",
                                        f"{b / a:.2f}", f"{reduced.get(cname, 0) / 2**20:.1f} MiB"))
    # Extrapolation for a 1024x1024 rerender (ours, 256 spp) on N nodes like this one, from the
    # 256² rerender's stage times: sampling scales with pixels x mutations and splits over the
    # ranks; the blend scales with pixels and runs on every rank; start-up and load stay.
    cname = "rerender ours, 64 spp"
    st = {k: statistics.median(s[k] for s in stages) for k in ("step 1", "step 2", "blend")}
    wall = med[(cname, "1 process x 2 threads")]
    startup = max(0.0, wall - st["step 1"] - st["step 2"] - st["blend"])
    pixels = (1024 * 1024) / (256 * 256)
    sampling = (st["step 1"] + st["step 2"]) * pixels * (256 / 64)
    serial = st["blend"] * pixels + startup
    bytes_1024 = reduced.get(cname, 0) * pixels
    link = 1.25e9  # bytes/s: a 10 Gbit/s link
    T1 = sampling + serial
    lines += ["", "## Extrapolated N-node efficiency, 1024×1024 rerender (ours, 256 spp)", "",
              "A model from the figures above, stated so it can be checked:",
              f"- sampling (steps 1 and 2) measured {st['step 1'] + st['step 2']:.1f} s at 256², "
              f"64 spp; ×16 pixels ×4 mutations = {sampling:.0f} s on one node, split over N "
              "ranks (the chains and the bootstrap pool are);",
              f"- serial on every rank: the blend ({st['blend']:.2f} s at 256², ×16 = "
              f"{st['blend'] * pixels:.1f} s; computed redundantly so that every rank holds "
              f"step 1's importance) and start-up and load ({startup:.1f} s);",
              f"- reduction: {bytes_1024 / 2**20:.0f} MiB per rank (the measured bytes ×16 "
              "pixels) over a 10 Gbit/s link as a ring all-reduce, 2 (N − 1) / N × bytes / "
              "bandwidth;",
              "- T(N) = serial + sampling / N + reduction; efficiency E(N) = T(1) / (N T(N)).", "",
              *benchlib.table_head("nodes N", "T(N)", "efficiency")]
    for n in (1, 2, 4, 8, 16, 64):
        comm = 0 if n == 1 else 2 * (n - 1) / n * bytes_1024 / link
        tn = serial + sampling / n + comm
        lines.append(benchlib.table_row(str(n), f"{tn:.0f} s", f"{T1 / (n * tn):.2f}"))
    path = os.path.join(benchlib.ROOT, "bench", "results", "mpi-scaling.md")
    benchlib.write_lines(path, lines)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
