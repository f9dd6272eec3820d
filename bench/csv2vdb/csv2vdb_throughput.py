#!/usr/bin/python3
"""Whole-process benchmark of molten-csv2vdb against the baseline a user would otherwise write.

For each ball radius, generates a sparse "i,j,k,value" CSV (every cell of a ball in i-j-k
order; radius 73: 1.6 M rows, 30 MB; 136: 10.5 M rows, 199 MB), then times in the same run:
  * molten-csv2vdb INPUT OUTPUT.vdb --threads N   for N = 1 and 2 (default options: blosc)
  * numpy.loadtxt + pyopenvdb copyFromArray + pyopenvdb.write   (the Python baseline)
reporting wall time, MB/s, rows/s, CPU time and peak RSS (from wait4) of each, the output
grid's in-memory size, and the load average before and after (the machine may be shared).

Usage: bench/csv2vdb/csv2vdb_throughput.py [--build DIR] [--radius 73 136] [--runs 3]
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import moltenlib  # noqa: E402

BASELINE = r"""
import sys, numpy as np, pyopenvdb as vdb
rows = np.loadtxt(sys.argv[1], delimiter=',', skiprows=1, dtype=np.float64)
ijk = rows[:, :3].astype(np.int64)
lo = ijk.min(axis=0)
dense = np.zeros(tuple(ijk.max(axis=0) - lo + 1), dtype=np.float32)
dense[tuple((ijk - lo).T)] = rows[:, 3]
grid = vdb.FloatGrid()
grid.copyFromArray(dense, ijk=tuple(int(v) for v in lo))
grid.name = 'emission'
vdb.write(sys.argv[2], grids=[grid])
"""


def timed(cmd):
    """Runs cmd; returns (wall seconds, peak RSS in MiB, stdout, CPU seconds)."""
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    out = proc.stdout.read()
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    seconds = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{err}")
    return seconds, usage.ru_maxrss / 1024.0, out, usage.ru_utime + usage.ru_stime


def bench_ball(args, tmp, gen, tool, radius):
    csv = os.path.join(tmp, f"ball{radius}.csv")
    rows = int(subprocess.check_output([gen, csv, str(radius)], text=True))
    size_mb = os.path.getsize(csv) / 1e6
    print(f"input: radius {radius}, {rows} rows, {size_mb:.1f} MB")
    _, _, summary, _ = timed([tool, csv, "--summary", "--quiet"])
    grid_mib = float(re.search(r"memory\s+([\d.]+) MiB", summary).group(1))

    best = {}
    for threads in (1, 2):
        for _ in range(args.runs):
            s, rss, _, cpu = timed([tool, csv, os.path.join(tmp, "out.vdb"), "--quiet",
                                    "--threads", str(threads)])
            if threads not in best or s < best[threads][0]:
                best[threads] = (s, rss, cpu)
        s, rss, cpu = best[threads]
        print(f"  molten-csv2vdb --threads {threads}: {s:.3f} s, {size_mb / s:.0f} MB/s, "
              f"{rows / s / 1e6:.2f} Mrows/s, CPU {cpu:.2f} s, peak RSS {rss:.0f} MiB "
              f"(grid in memory {grid_mib:.1f} MiB; limit 2x grid + 64 = {2 * grid_mib + 64:.0f} MiB)")
    s = best[2][0]
    print(f"  2 threads vs 1: {best[1][0] / s:.2f}x; target >= 200 MB/s: "
          f"{'met' if size_mb / s >= 200 else 'MISSED'}; memory target: "
          f"{'met' if best[2][1] <= 2 * grid_mib + 64 else 'MISSED'}")
    if not args.skip_baseline:
        bs, brss, _, bcpu = timed(["/usr/bin/python3", "-c", BASELINE, csv, os.path.join(tmp, "py.vdb")])
        print(f"  python baseline (numpy.loadtxt + copyFromArray + write): {bs:.2f} s, "
              f"{size_mb / bs:.0f} MB/s, CPU {bcpu:.2f} s, peak RSS {brss:.0f} MiB")
        print(f"  speed-up {bs / s:.1f}x (target >= 5x: {'met' if bs / s >= 5 else 'MISSED'})")
    os.remove(csv)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    moltenlib.add_build_option(ap)
    ap.add_argument("--radius", type=int, nargs="+", default=[73, 136],
                    help="ball radii in voxels (73: 30 MB, 136: 199 MB)")
    ap.add_argument("--runs", type=int, default=3, help="runs of molten-csv2vdb per thread count (best is reported)")
    ap.add_argument("--skip-baseline", action="store_true")
    args = ap.parse_args()

    build = moltenlib.find_build(args.build, ["csv2vdb", "gen_sparse_csv"])
    gen, tool = moltenlib.tool_path(build, "gen_sparse_csv"), moltenlib.tool_path(build, "csv2vdb")
    print(f"load average before the run: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory(prefix="molten-bench-") as tmp:
        for radius in args.radius:
            bench_ball(args, tmp, gen, tool, radius)
    print(f"load average after the run: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
