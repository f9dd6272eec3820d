#!/usr/bin/python3
"""Whole-process benchmark of molten-csv2vdb against the baseline a user would otherwise write.

Generates a sparse "i,j,k,value" CSV (every cell of a ball, ~10 million rows by default), then
times in the same run:
  * molten-csv2vdb INPUT OUTPUT.vdb            (default options: blosc compression)
  * numpy.loadtxt + pyopenvdb copyFromArray + pyopenvdb.write   (the Python baseline)
reporting wall time, MB/s, rows/s and peak RSS (from wait4) of each, and the output grid's
in-memory size, against the targets of the csv2vdb issue.

Usage: bench/csv2vdb/csv2vdb_throughput.py [--build-dir build/release] [--radius 134] [--runs 3]
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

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


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build-dir", default="build/release")
    ap.add_argument("--radius", type=int, default=134, help="ball radius in voxels (134: ~10M rows)")
    ap.add_argument("--runs", type=int, default=3, help="runs of molten-csv2vdb (best is reported)")
    ap.add_argument("--skip-baseline", action="store_true")
    args = ap.parse_args()

    gen = os.path.join(args.build_dir, "bench/csv2vdb/molten-bench-gen-sparse-csv")
    tool = os.path.join(args.build_dir, "apps/csv2vdb/molten-csv2vdb")
    with tempfile.TemporaryDirectory(prefix="molten-bench-") as tmp:
        csv = os.path.join(tmp, "ball.csv")
        rows = int(subprocess.check_output([gen, csv, str(args.radius)], text=True))
        size_mb = os.path.getsize(csv) / 1e6
        print(f"load average before the run: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"input: {rows} rows, {size_mb:.1f} MB ({csv})")

        _, _, summary, _ = timed([tool, csv, "--summary", "--quiet"])
        grid_mib = float(re.search(r"memory\s+([\d.]+) MiB", summary).group(1))

        best = None
        for _ in range(args.runs):
            s, rss, _, cpu = timed([tool, csv, os.path.join(tmp, "out.vdb"), "--quiet"])
            if best is None or s < best[0]:
                best = (s, rss, cpu)
        s, rss, cpu = best
        print(f"molten-csv2vdb: {s:.2f} s, {size_mb / s:.0f} MB/s, {rows / s / 1e6:.2f} Mrows/s, "
              f"CPU {cpu:.2f} s, peak RSS {rss:.0f} MiB (grid in memory {grid_mib:.1f} MiB; "
              f"limit 2x grid + 64 = {2 * grid_mib + 64:.0f} MiB)")
        print(f"  target >= 200 MB/s: {'met' if size_mb / s >= 200 else 'MISSED'}; "
              f"memory target: {'met' if rss <= 2 * grid_mib + 64 else 'MISSED'}")

        if not args.skip_baseline:
            bs, brss, _, bcpu = timed(["/usr/bin/python3", "-c", BASELINE, csv, os.path.join(tmp, "py.vdb")])
            print(f"python baseline (numpy.loadtxt + copyFromArray + write): {bs:.2f} s, "
                  f"{size_mb / bs:.0f} MB/s, CPU {bcpu:.2f} s, peak RSS {brss:.0f} MiB")
            print(f"  speed-up {bs / s:.1f}x (target >= 5x: {'met' if bs / s >= 5 else 'MISSED'})")


if __name__ == "__main__":
    main()
