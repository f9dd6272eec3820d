#!/usr/bin/python3
"""Compares builds of bench_line_integrals back to back: the least CPU time per dual cell.

Usage (from the repository root):
    /usr/bin/python3 bench/grid/ab_compare.py BEFORE AFTER [MORE...] [--filter REGEX] [--rounds N]

Each round runs every binary once, one after the other, so that a shared machine's load falls
on all of them alike; the least CPU time over the rounds counts. Prints one row per benchmark
with ns per dual cell (CPU time per segment / cells_per_segment) for each binary.
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import moltenlib  # noqa: E402


def run(exe, regex, min_time):
    out = moltenlib.run([exe, f"--benchmark_filter={regex}", "--benchmark_format=json",
                         f"--benchmark_min_time={min_time}"])
    return json.loads(out)["benchmarks"]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("binaries", nargs="+", help="bench_line_integrals executables to compare")
    p.add_argument("--filter", default=".*/exact", help="Google Benchmark filter (default %(default)s)")
    p.add_argument("--rounds", type=int, default=5, help="runs of each binary (default %(default)s)")
    p.add_argument("--min-time", type=float, default=0.3, help="seconds per benchmark and run")
    args = p.parse_args()
    best = {}
    for _ in range(max(1, args.rounds)):
        for i, exe in enumerate(args.binaries):
            for b in run(exe, args.filter, args.min_time):
                key = (b["name"], i)
                per_cell = b["cpu_time"] / max(b.get("cells_per_segment", 1), 1e-9)
                best[key] = min(best.get(key, float("inf")), per_cell)
    names = sorted({name for name, _ in best})
    if not names:
        sys.exit(f"no benchmark matched {args.filter}")
    print("benchmark".ljust(40) + "".join(f"{i:>10}" for i in range(len(args.binaries))) +
          f"   (ns per dual cell, least of {args.rounds} rounds)")
    for name in names:
        print(name.ljust(40) + "".join(f"{best.get((name, i), float('nan')):10.1f}"
                                       for i in range(len(args.binaries))))


if __name__ == "__main__":
    main()
