#!/usr/bin/python3
"""Image error of each pixel sampler against samples per pixel, on one small scene: how pbrt
users choose a sampler.

The scene is a small closed box lit by a square area light in its ceiling (soft shadows and
diffuse interreflection, maxdepth 5), with a diffuse sphere and a rough metal sphere. Each
sampler renders it at 1, 2, 4, ... spp (seed 1, or the mean error over --seeds); the reference is the average of two renders
with the independent sampler at half the reference spp each (seeds 1001 and 1002), whose
difference gives the reference's own noise, MSE of the average = mean((A − B)²)/4, which is
subtracted from every error (it is independent of them). Errors are relative MSE: the MSE over
pixels and R, G, B divided by the reference's mean square.

Usage (after building the tools with the preset release or ci):
    /usr/bin/python3 scripts/sampler_chart.py            # 128x128, 1..64 spp, reference 1024
    /usr/bin/python3 scripts/sampler_chart.py --quick    # toy settings (CI), seconds

Writes docs/charts/samplers.{csv,png} (or --out-dir; samplers_quick.* with --quick, so a quick
run never replaces the real chart).
"""

import argparse
import os
import shutil
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import NullFormatter, ScalarFormatter  # noqa: E402

import chartlib  # noqa: E402
import moltenlib  # noqa: E402

SCENE = """# sampler_chart.py: a closed box, a ceiling light, a diffuse and a rough metal sphere
LookAt 0 1 -3.4  0 1 0  0 1 0
Camera "perspective" "float fov" 40
Film "rgb" "integer xresolution" @W@ "integer yresolution" @H@ "string filename" "samplers.exr"
Sampler @SAMPLER@
Integrator "path" "integer maxdepth" 5
WorldBegin
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [12 11 9]
  Shape "trianglemesh" "integer indices" [0 1 2 0 2 3]
    "point3 P" [-0.3 1.99 -0.3  0.3 1.99 -0.3  0.3 1.99 0.3  -0.3 1.99 0.3]
AttributeEnd
Material "diffuse" "rgb reflectance" [0.7 0.7 0.7]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3  4 5 6 4 6 7  8 9 10 8 10 11]
  "point3 P" [-1 0 -1  1 0 -1  1 0 1  -1 0 1
              -1 2 -1  -1 2 1  1 2 1  1 2 -1
              -1 0 1  1 0 1  1 2 1  -1 2 1]
Material "diffuse" "rgb reflectance" [0.65 0.15 0.1]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point3 P" [-1 0 -1  -1 0 1  -1 2 1  -1 2 -1]
Material "diffuse" "rgb reflectance" [0.15 0.45 0.15]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point3 P" [1 0 -1  1 2 -1  1 2 1  1 0 1]
AttributeBegin
  Material "diffuse" "rgb reflectance" [0.6 0.6 0.5]
  Translate -0.4 0.35 0.3
  Shape "sphere" "float radius" 0.35
AttributeEnd
AttributeBegin
  Material "conductor" "spectrum eta" "metal-Cu-eta" "spectrum k" "metal-Cu-k" "float roughness" 0.2
  Translate 0.45 0.3 -0.2
  Shape "sphere" "float radius" 0.3
AttributeEnd
"""

# name in the chart: the Sampler directive's arguments (the spp comes from --spp).
SAMPLERS = {
    "independent": '"independent"',
    "paddedsobol": '"paddedsobol"',
    "zsobol": '"zsobol"',
    "halton": '"halton"',
    "sobol": '"sobol"',
    "stratified": '"stratified"',
    "pmj02bn": '"pmj02bn"',
    "paddedsobol owen": '"paddedsobol" "string randomization" "owen"',
    "zsobol owen": '"zsobol" "string randomization" "owen"',
}
COLUMNS = ["sampler", "spp", "relmse", "mse", "render_cpu_s", "reference_relmse_noise",
           "reference_spp", "width", "height", "seeds"]


def scene_text(sampler, width, height):
    return (SCENE.replace("@SAMPLER@", SAMPLERS[sampler]).replace("@W@", str(width))
            .replace("@H@", str(height)))


def measure(args, work):
    def render(sampler, spp, seed, name):
        scene = os.path.join(work, name + ".pbrt")
        moltenlib.write_text(scene, scene_text(sampler, *args.resolution))
        exr = os.path.join(work, name + ".exr")
        stats = chartlib.render(args.build, scene, exr, spp, seed, args.threads)
        return chartlib.rgb(*chartlib.read_exr(args.build, exr)), stats["cpu_seconds"]

    half = args.reference_spp // 2
    a, _ = render("independent", half, 1001, "reference_a")
    b, _ = render("independent", half, 1002, "reference_b")
    reference = (a + b) / 2
    square = float((reference ** 2).mean())
    noise = chartlib.mse(a, b) / 4
    rows = []
    for sampler in args.samplers:
        for spp in args.spp:
            errors, cpu = [], 0
            for seed in args.seeds:
                image, seconds = render(sampler, spp, seed, f"{sampler.replace(' ', '_')}_{spp}")
                errors.append(chartlib.mse(image, reference) - noise)
                cpu += seconds / len(args.seeds)
            error = sum(errors) / len(errors)
            rows.append({"sampler": sampler, "spp": spp, "relmse": f"{error / square:.6g}",
                         "mse": f"{error:.6g}", "render_cpu_s": f"{cpu:.4g}",
                         "reference_relmse_noise": f"{noise / square:.6g}",
                         "reference_spp": args.reference_spp, "width": args.resolution[0],
                         "height": args.resolution[1], "seeds": len(args.seeds)})
            print(f"  {sampler:18s} {spp:5d} spp  relMSE {error / square:.4g}", file=sys.stderr)
    return rows


def plot(rows, path):
    fig, ax = plt.subplots(figsize=(7.5, 5))
    for sampler in dict.fromkeys(r["sampler"] for r in rows):
        mine = [r for r in rows if r["sampler"] == sampler]
        style = "--" if " " in sampler else "-"
        ax.loglog([r["spp"] for r in mine], [max(float(r["relmse"]), 1e-12) for r in mine],
                  style, marker="o", ms=3, label=sampler)
    first = rows[0]
    ax.axhline(float(first["reference_relmse_noise"]), color="gray", ls=":",
               label=f"reference noise ({first['reference_spp']} spp, subtracted)")
    ax.set_xticks(sorted({r["spp"] for r in rows}))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("samples per pixel")
    ax.set_ylabel("relative MSE  (MSE / mean(ref²))")
    seeds = "seed 1" if first["seeds"] == 1 else f"mean of {first['seeds']} seeds"
    ax.set_title(f"box with a ceiling light, {first['width']}x{first['height']}, maxdepth 5, "
                 f"{seeds}", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    moltenlib.save_figure(fig, path)


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true",
                   help="toy settings: 32x32, 1..8 spp, reference 64 spp (seconds)")
    p.add_argument("--out-dir", default=os.path.join(moltenlib.ROOT, "docs/charts"))
    moltenlib.add_build_option(p)
    p.add_argument("--resolution", type=int, nargs=2, metavar=("W", "H"))
    p.add_argument("--spp", type=int, nargs="+", help="sample counts (default 1 2 4 ... 64)")
    p.add_argument("--reference-spp", type=int)
    p.add_argument("--samplers", nargs="+", choices=list(SAMPLERS), default=list(SAMPLERS))
    p.add_argument("--seeds", type=int, nargs="+", default=[1],
                   help="seeds of each sampler's renders; the chart shows their mean error")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--work", help="folder for the renders (default: a temporary one, removed)")
    args = p.parse_args()
    args.build = moltenlib.find_build(args.build, ["render", "exr2npy"])
    args.resolution = args.resolution or ([32, 32] if args.quick else [128, 128])
    args.spp = args.spp or ([1, 2, 4, 8] if args.quick else [1, 2, 4, 8, 16, 32, 64])
    args.reference_spp = args.reference_spp or (64 if args.quick else 1024)
    work = args.work or tempfile.mkdtemp(prefix="molten_samplers_")
    os.makedirs(work, exist_ok=True)
    try:
        rows = measure(args, work)
    finally:
        if not args.work:
            shutil.rmtree(work, ignore_errors=True)
    suffix = "_quick" if args.quick else ""
    os.makedirs(args.out_dir, exist_ok=True)
    moltenlib.write_rows(os.path.join(args.out_dir, f"samplers{suffix}.csv"), rows, COLUMNS)
    plot(rows, os.path.join(args.out_dir, f"samplers{suffix}.png"))
    print(f"sampler_chart: wrote samplers{suffix}.csv and .png in {args.out_dir}", file=sys.stderr)


if __name__ == "__main__":
    main()
