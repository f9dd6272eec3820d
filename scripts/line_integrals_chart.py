#!/usr/bin/python3
"""Runs bench_line_integrals, writes its figures as CSV and plots error versus time per segment.

Usage (after building bench_line_integrals with the preset release or ci):
    /usr/bin/python3 scripts/line_integrals_chart.py            # full run, a few minutes
    /usr/bin/python3 scripts/line_integrals_chart.py --quick    # toy settings, seconds

Writes docs/charts/line_integrals.csv and docs/charts/line_integrals.png (or --out-dir).
Time is CPU time per segment, the best of --repetitions runs (the machine may be shared); error
is relative to the exact integral (for stratified: the standard deviation of one segment's
estimate, and the pooled bias, over many random numbers).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import moltenlib  # noqa: E402

COLUMNS = ["field", "voxels_per_unit", "method", "steps", "ns_per_segment", "real_ns_per_segment",
           "cells_per_segment", "ns_per_cell", "rel_error", "stratified_bias",
           "stratified_bias_stderr", "stratified_std"]


def run_benchmark(exe, quick, min_time, repetitions):
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as tmp:
        out = tmp.name
    try:
        cmd = [exe, f"--benchmark_out={out}", "--benchmark_out_format=json",
               f"--benchmark_min_time={min_time}", f"--benchmark_repetitions={repetitions}"]
        if quick:
            cmd.append("--quick")
        print("running:", " ".join(cmd), file=sys.stderr)
        subprocess.run(cmd, check=True, stdout=sys.stderr)
        with open(out) as f:
            return json.load(f)
    finally:
        os.unlink(out)


def to_ns(value, unit):
    return value * {"ns": 1, "us": 1e3, "ms": 1e6, "s": 1e9}[unit]


def rows_from(report):
    """One row per benchmark, from its repetition with the least CPU time."""
    best = {}
    for b in report["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration":
            continue  # Google Benchmark's mean/median/stddev rows
        if b["name"] not in best or b["cpu_time"] < best[b["name"]]["cpu_time"]:
            best[b["name"]] = b
    rows = []
    for b in best.values():
        parts = b["name"].split("/")  # line/<field>/<voxels>/<method>[/<steps>]
        if parts[0] != "line":
            continue
        cpu = to_ns(b["cpu_time"], b["time_unit"])
        cells = b.get("cells_per_segment", 0)
        rows.append({
            "field": parts[1], "voxels_per_unit": int(parts[2]), "method": parts[3],
            "steps": int(parts[4]) if len(parts) > 4 else 0,
            "ns_per_segment": cpu, "real_ns_per_segment": to_ns(b["real_time"], b["time_unit"]),
            "cells_per_segment": cells, "ns_per_cell": cpu / cells if cells else 0,
            "rel_error": b.get("rel_error", 0), "stratified_bias": b.get("stratified_bias", 0),
            "stratified_bias_stderr": b.get("stratified_bias_stderr", 0),
            "stratified_std": b.get("stratified_std", 0)})
    return rows


def plot(rows, path, floor=1e-8):
    fields = sorted({r["field"] for r in rows}, reverse=True)  # smooth, noise
    voxels = sorted({r["voxels_per_unit"] for r in rows})
    fig, axes = plt.subplots(1, len(fields), figsize=(6.5 * len(fields), 5.2), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, field in zip(axes[0], fields):
        for vi, v in enumerate(voxels):
            c = colours[vi % len(colours)]
            sel = [r for r in rows if r["field"] == field and r["voxels_per_unit"] == v]
            mid = sorted((r for r in sel if r["method"] == "midpoint"), key=lambda r: r["steps"])
            strat = sorted((r for r in sel if r["method"] == "stratified"), key=lambda r: r["steps"])
            ax.plot([r["ns_per_segment"] for r in mid], [max(r["rel_error"], floor) for r in mid],
                    "o-", color=c, label=f"midpoint N=1..{mid[-1]['steps']}, voxel 1/{v}")
            ax.plot([r["ns_per_segment"] for r in strat], [max(r["stratified_std"], floor) for r in strat],
                    "s--", color=c, label=f"stratified (std of one segment), voxel 1/{v}")
            ax.plot([r["ns_per_segment"] for r in strat],
                    [max(abs(r["stratified_bias"]), floor) for r in strat], ":", color=c, alpha=0.6,
                    label=f"stratified |pooled bias| (noise floor), voxel 1/{v}")
            for r in sel:
                if r["method"] == "exact":
                    ax.plot(r["ns_per_segment"], max(r["rel_error"], floor), "*", color=c, markersize=16,
                            markeredgecolor="k",
                            label=f"exact ({r['cells_per_segment']:.0f} cells, {r['ns_per_cell']:.0f} ns/cell)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{field} field in a unit sphere")
        ax.set_xlabel("CPU time per segment [ns]")
        ax.set_ylabel("relative error vs exact (exact: vs 65536-step midpoint)")
        ax.axhline(floor, color="grey", lw=0.5)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Line integrals of a trilinear emission field: error versus time "
                 f"(points at {floor:g} are at or below float round-off)", fontsize=10)
    fig.tight_layout()
    moltenlib.save_figure(fig, path)


def markdown_table(rows):
    """The rows docs/BENCHMARKS.md quotes: exact, midpoint/stratified at N = 1, 16, 64, 256."""
    lines = ["| field | voxel | method | N | ns/segment | ns/cell | relative error |",
             "|---|---|---|---|---|---|---|"]
    for field in sorted({r["field"] for r in rows}, reverse=True):
        for v in sorted({r["voxels_per_unit"] for r in rows}):
            sel = [r for r in rows if r["field"] == field and r["voxels_per_unit"] == v]
            for r in sel:
                if r["method"] == "exact":
                    lines.append(f"| {field} | 1/{v} | exact | – | {r['ns_per_segment']:.0f} | "
                                 f"{r['ns_per_cell']:.0f} | {r['rel_error']:.1e} (vs 65536-step midpoint) |")
            for n in (1, 16, 64, 256):
                for r in sel:
                    if r["steps"] != n:
                        continue
                    if r["method"] == "midpoint":
                        lines.append(f"| {field} | 1/{v} | midpoint | {n} | {r['ns_per_segment']:.0f} | | "
                                     f"{r['rel_error']:.1e} |")
                    elif r["method"] == "stratified":
                        lines.append(f"| {field} | 1/{v} | stratified | {n} | {r['ns_per_segment']:.0f} | | "
                                     f"std {r['stratified_std']:.1e}; bias {r['stratified_bias']:+.1e} "
                                     f"± {r['stratified_bias_stderr']:.1e} |")
                    elif r["method"] == "boxsampler_midpoint":
                        lines.append(f"| {field} | 1/{v} | BoxSampler midpoint | {n} | "
                                     f"{r['ns_per_segment']:.0f} | | as midpoint {n} |")
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="toy settings: coarse voxels, few chords (seconds)")
    moltenlib.add_build_option(p)
    p.add_argument("--bench", help="the benchmark executable (default: the build folder's)")
    p.add_argument("--out-dir", default=os.path.join(moltenlib.ROOT, "docs/charts"),
                   help="where CSV and PNG go")
    p.add_argument("--min-time", type=float, default=None,
                   help="Google Benchmark min time per benchmark in s (default 0.5, quick 0.01)")
    p.add_argument("--repetitions", type=int, default=3,
                   help="runs of each benchmark; the least CPU time counts (default %(default)s)")
    args = p.parse_args()
    if args.bench and not os.access(args.bench, os.X_OK):
        moltenlib.fail(f"--bench {args.bench}: no such executable")
    bench = args.bench or moltenlib.tool(moltenlib.find_build(args.build, ["line_integrals"]),
                                         "line_integrals")
    min_time = args.min_time if args.min_time is not None else (0.01 if args.quick else 0.5)
    rows = rows_from(run_benchmark(bench, args.quick, min_time, max(1, args.repetitions)))
    if not rows:
        sys.exit("the benchmark reported no line/ results")
    suffix = "_quick" if args.quick else ""
    csv_path = os.path.join(args.out_dir, f"line_integrals{suffix}.csv")
    png_path = os.path.join(args.out_dir, f"line_integrals{suffix}.png")
    moltenlib.write_rows(csv_path, rows, COLUMNS)
    plot(rows, png_path)
    print(markdown_table(rows))
    print(f"wrote {csv_path} and {png_path}", file=sys.stderr)


if __name__ == "__main__":
    main()
