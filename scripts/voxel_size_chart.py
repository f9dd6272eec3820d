#!/usr/bin/python3
"""Image error against voxel size for the glass snail: how coarse may the emission grid be?

For each pixels-per-voxel K the snail is voxelized with molten-voxelize --camera (the voxel is
K pixels wide at the mesh point nearest the camera of data/scenes/snail.pbrt at the chart's
resolution) through scripts/pipeline.py and rendered at equal spp. The reference is the finest
K, rendered twice (seeds 1 and 2). Error of K against the reference, relative to the
reference's mean square, three ways:
  - same seed:  render K (seed 1) vs reference (seed 1): the sample paths are the same, so most
                Monte Carlo noise cancels and what remains is the voxel-size error;
  - noise-subtracted: render K (seed 1) vs reference (seed 2), minus the noise floor
                MSE(reference seed 1, reference seed 2) (both terms hold two renders' noise);
  - the noise of one render at this spp, MSE(ref 1, ref 2)/2, for scale.

Usage (after building the tools with the preset release or ci):
    /usr/bin/python3 scripts/voxel_size_chart.py            # 240x160, 8 spp, 20K snail, ~15 min
                                                            # on the loaded 2-core machine
    /usr/bin/python3 scripts/voxel_size_chart.py --quick    # toy settings, seconds

Writes docs/charts/voxel_size.csv and docs/charts/voxel_size.png (or --out-dir); with --quick
voxel_size_quick.csv and voxel_size_quick.png, so a quick run never replaces the real chart.
"""

import argparse
import csv
import json
import os
import re
import shutil
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import NullFormatter, ScalarFormatter  # noqa: E402

import moltenlib  # noqa: E402
import pipeline  # noqa: E402

ROOT = moltenlib.ROOT
COLUMNS = ["pixels_per_voxel", "voxel_size", "active_voxels", "grid_mib", "voxelize_s",
           "setup_s", "render_s", "mse_same_seed", "relmse_same_seed", "mse_independent",
           "relmse_noise_subtracted", "relmse_noise_one_render", "ref_mean_square", "spp",
           "width", "height", "triangles", "reference_pixels_per_voxel"]


def mse(imgtool, a, b):
    out = moltenlib.run([imgtool, "diff", a, b], echo=True)
    return float(re.search(r"^MSE (\S+)", out, re.M).group(1))


def black_image(render, scene_copy, out):
    """An all-zero image with the scene's Film: the scene up to WorldBegin, and an empty world."""
    with open(scene_copy, encoding="utf-8") as f:
        text = f.read()
    empty = os.path.join(os.path.dirname(out), "empty.pbrt")
    moltenlib.write_text(empty, moltenlib.empty_world(text))
    moltenlib.run([render, empty, "--outfile", out, "--spp", "1", "--quiet"], echo=True)
    return out


def voxelize_figures(log_path):
    with open(log_path, encoding="utf-8") as f:
        log = f.read()
    size = float(re.search(r"voxel (\S+) \(camera", log).group(1))
    m = re.search(r"interior: (\d+) voxels .*?, (\S+) MiB", log)
    wall = float(re.search(r"\[\S+\] voxelize: .*?-> exit 0, wall (\S+) s", log, re.S).group(1))
    return size, int(m.group(1)), float(m.group(2)), wall


def measure(args, build):
    render, imgtool = moltenlib.tool(build, "render"), moltenlib.tool(build, "imgtool")
    ks = sorted(args.ppv)
    reference = ks[0]
    mesh = args.mesh
    runs = {}
    for k in ks:
        out = os.path.join(args.work, f"ppv_{k:g}")
        cmd = ["/usr/bin/python3", os.path.join(ROOT, "scripts/pipeline.py"), "mesh", "--build", build,
               "--out", out, "--resolution", str(args.resolution[0]), str(args.resolution[1]),
               "--spp", str(args.spp), "--seed", "1", "--pixels-per-voxel", str(k)]
        cmd += ["--mesh", mesh] if mesh else ["--triangles", str(args.triangles)]
        if args.threads:
            cmd += ["--threads", str(args.threads)]
        moltenlib.run(cmd, echo=True)
        if not mesh:
            mesh = os.path.join(out, "snail.ply")  # the others reuse the generated snail
        with open(os.path.join(out, "snail-stats.json"), encoding="utf-8") as f:
            stats = json.load(f)
        runs[k] = {"out": out, "exr": os.path.join(out, "snail.exr"), "stats": stats,
                   "voxelize": voxelize_figures(os.path.join(out, "pipeline.log"))}
    ref = runs[reference]
    ref2 = os.path.join(ref["out"], "snail-seed2.exr")
    cmd = [render, os.path.join(ref["out"], "snail.pbrt"), "--outfile", ref2, "--spp", str(args.spp),
           "--seed", "2", "--quiet"]
    if args.threads:
        cmd += ["--nthreads", str(args.threads)]
    moltenlib.run(cmd, echo=True)
    black = black_image(render, os.path.join(ref["out"], "snail.pbrt"),
                        os.path.join(args.work, "black.exr"))
    ref_square = mse(imgtool, ref["exr"], black)
    noise = mse(imgtool, ref["exr"], ref2)  # two renders' noise
    rows = []
    for k in ks:
        r = runs[k]
        same = mse(imgtool, r["exr"], ref["exr"])
        independent = mse(imgtool, r["exr"], ref2)
        size, voxels, mib, vox_s = r["voxelize"]
        phases = r["stats"]["phases_seconds"]
        rows.append({
            "pixels_per_voxel": k, "voxel_size": size, "active_voxels": voxels, "grid_mib": mib,
            "voxelize_s": vox_s, "setup_s": sum(phases.get(phase, 0) for phase in
                                                ("bvh_build", "light_power", "light_sampler")),
            "render_s": phases["render"],
            "mse_same_seed": same, "relmse_same_seed": same / ref_square,
            "mse_independent": independent,
            "relmse_noise_subtracted": (independent - noise) / ref_square,
            "relmse_noise_one_render": noise / 2 / ref_square, "ref_mean_square": ref_square,
            "spp": args.spp, "width": args.resolution[0], "height": args.resolution[1],
            "triangles": r["stats"]["triangles"], "reference_pixels_per_voxel": reference})
    return rows


def write_csv(rows, path):
    formatted = [{c: (f"{r[c]:.6g}" if isinstance(r[c], float) else r[c]) for c in COLUMNS}
                 for r in rows]
    moltenlib.write_rows(path, formatted, COLUMNS)


def plot(rows, path, default_ppv):
    ref = rows[0]
    rest = rows[1:]
    ks = [r["pixels_per_voxel"] for r in rest]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    ax.loglog(ks, [r["relmse_same_seed"] for r in rest], "o-", label="vs reference, same seed")
    positive = [(r["pixels_per_voxel"], r["relmse_noise_subtracted"]) for r in rest
                if r["relmse_noise_subtracted"] > 0]
    if positive:
        ax.loglog(*zip(*positive), "s--", label="vs reference, other seed, noise subtracted")
    ax.axhline(ref["relmse_noise_one_render"], color="gray", ls=":",
               label=f"noise of one render at {ref['spp']} spp")
    ax.axvline(default_ppv, color="tab:red", lw=0.8, label=f"pipeline default ({default_ppv:g} px/voxel)")
    ax.axvline(pipeline.HERO_PIXELS_PER_VOXEL, color="tab:purple", lw=0.8,
               label=f"render-hero.sh ({pipeline.HERO_PIXELS_PER_VOXEL:g} px/voxel)")
    ax.set_xlabel("pixels per voxel (voxel width at the nearest mesh point)")
    ax.set_ylabel("relative MSE  (MSE / mean(ref²))")
    ax.set_title(f"snail.pbrt {ref['width']}x{ref['height']}, {ref['spp']} spp, "
                 f"reference {ref['pixels_per_voxel']:g} px/voxel", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    allk = [r["pixels_per_voxel"] for r in rows]
    ax2.loglog(allk, [r["active_voxels"] for r in rows], "o-", label="active voxels")
    ax2.set_xlabel("pixels per voxel")
    ax2.set_ylabel("active voxels")
    ax2.grid(True, which="both", alpha=0.3)
    ax3 = ax2.twinx()
    ax3.semilogx(allk, [r["voxelize_s"] for r in rows], "^-", color="tab:green", label="voxelize wall s")
    ax3.semilogx(allk, [r["setup_s"] for r in rows], "v-", color="tab:orange",
                 label="render setup wall s (BVH + face power)")
    ax3.set_ylabel("seconds (machine shared: noisy)")
    ax2.axvline(default_ppv, color="tab:red", lw=0.8)
    lines = ax2.get_legend_handles_labels()[0] + ax3.get_legend_handles_labels()[0]
    labels = ax2.get_legend_handles_labels()[1] + ax3.get_legend_handles_labels()[1]
    ax2.legend(lines, labels, fontsize=8)
    ax2.set_title("grid size and cost", fontsize=10)
    for a in (ax, ax2):
        a.set_xticks(allk)
        a.xaxis.set_major_formatter(ScalarFormatter())
        a.xaxis.set_minor_formatter(NullFormatter())
    fig.tight_layout()
    moltenlib.save_figure(fig, path)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true",
                   help="toy settings: a 2000-triangle snail, 64x40, 2 spp, two voxel sizes (seconds)")
    p.add_argument("--out-dir", default=os.path.join(ROOT, "docs/charts"), help="where CSV and PNG go")
    p.add_argument("--work", help="folder for the renders (default: a temporary folder, removed)")
    moltenlib.add_build_option(p)
    p.add_argument("--resolution", type=int, nargs=2, metavar=("W", "H"))
    p.add_argument("--spp", type=int)
    p.add_argument("--triangles", type=int, default=20000, help="snail triangles (default 20000)")
    p.add_argument("--mesh", help="use this snail .ply instead of generating one")
    p.add_argument("--ppv", type=float, nargs="+",
                   help="pixels per voxel to try; the smallest is the reference")
    p.add_argument("--threads", type=int)
    p.add_argument("--replot", action="store_true",
                   help="only redraw the PNG from the CSV in --out-dir (no renders)")
    args = p.parse_args()
    name = "voxel_size_quick" if args.quick else "voxel_size"
    if args.replot:
        with open(os.path.join(args.out_dir, name + ".csv"), newline="") as f:
            rows = [{k: (int(v) if k in ("active_voxels", "spp", "width", "height", "triangles") else float(v))
                     for k, v in r.items()} for r in csv.DictReader(f)]
        plot(rows, os.path.join(args.out_dir, name + ".png"), pipeline.DEFAULT_PIXELS_PER_VOXEL)
        return
    if args.quick:
        args.resolution = args.resolution or [64, 40]
        args.spp = args.spp or 2
        args.ppv = args.ppv or [2, 8]
        args.triangles = 2000
    args.resolution = args.resolution or [240, 160]
    args.spp = args.spp or 8
    args.ppv = args.ppv or [0.5, 1, 2, 4, 8, 16]
    if len(args.ppv) < 2:
        sys.exit("voxel_size_chart: --ppv needs at least two values (the smallest is the reference)")
    build = moltenlib.find_build(args.build, ["render", "imgtool", "snail", "voxelize"])
    temporary = args.work is None
    args.work = args.work or tempfile.mkdtemp(prefix="voxel_size_chart.")
    os.makedirs(args.work, exist_ok=True)
    try:
        rows = measure(args, build)
    finally:
        if temporary:
            shutil.rmtree(args.work, ignore_errors=True)
    write_csv(rows, os.path.join(args.out_dir, name + ".csv"))
    plot(rows, os.path.join(args.out_dir, name + ".png"), pipeline.DEFAULT_PIXELS_PER_VOXEL)
    for r in rows:
        print(f"{r['pixels_per_voxel']:6g} px/voxel  voxel {r['voxel_size']:.4g}  "
              f"{r['active_voxels']:9d} voxels  relMSE same seed {r['relmse_same_seed']:.3g}  "
              f"noise-subtracted {r['relmse_noise_subtracted']:.3g}  "
              f"(one render's noise {r['relmse_noise_one_render']:.3g})")
    print(f"wrote {args.out_dir}/{name}.csv and {name}.png")


if __name__ == "__main__":
    main()
