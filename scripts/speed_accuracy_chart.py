#!/usr/bin/python3
"""Speed versus accuracy of the VolumeLight methods: image RMSE against a high-spp reference
versus render CPU time, on (a) a glowing glass sphere over a diffuse floor and (b) the glass snail.

Usage (from the repository root, after `cmake --preset release && cmake --build --preset release`):
    /usr/bin/python3 scripts/speed_accuracy_chart.py            # full run, tens of minutes
    /usr/bin/python3 scripts/speed_accuracy_chart.py --quick    # toy settings (CI), about a minute

Methods: reference mode (Integrator "path" "string volumemode" "reference": the glass is an
emissive medium, not a light); VolumeLight with lightsampler uniform, power, bvh (exact
integration); with the best sampler: integration midpoint 16 and 64, stratified 4 and 16, and
exact without internal emission ("bool internalemission" false, the single-segment
approximation, whose bias shows as an RMSE floor). Each is rendered at several spp with seeds
independent of the reference's; the reference is VolumeLight + the best sampler + exact at many
spp, as the average of two independent halves, whose difference gives its own noise
(MSE of the average ≈ mean((A − B)²)/4, drawn as a dashed line and subtracted in the ratios).

Time is the render phase's CPU time (all threads, "render_cpu_seconds" of molten-render --stats;
scene setup, the per-face power estimate and process start are excluded): the machine's cores
are shared with other jobs, and wall time would mostly measure them.

Writes docs/charts/speed_accuracy_{sphere,snail}.{csv,png} (or --out-dir; "_quick" names with
--quick) and prints the equal-time MSE ratios and the integration winner as Markdown.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import chartlib  # noqa: E402
import moltenlib  # noqa: E402

INTEGRATOR = 'Integrator "path"'
VOLUME = 'AreaLightSource "volume"'

# The glowing glass sphere (radius 0.6, a UV-sphere mesh so that the light samplers differ) just
# above a grey diffuse floor, a dim sky; emission brighter at the bottom of the sphere.
SPHERE_SCENE = """# speed_accuracy_chart.py: a glowing glass sphere over a diffuse floor
LookAt 0 2.2 -4.2  0 0.45 0  0 1 0
Camera "perspective" "float fov" 40
Film "rgb" "integer xresolution" 160 "integer yresolution" 120 "string filename" "sphere.exr"
Sampler "paddedsobol" "integer pixelsamples" 16
Integrator "path" "integer maxdepth" 8
WorldBegin
LightSource "infinite" "rgb L" [0.02 0.02 0.025]
Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-6 0 -6  6 0 -6  6 0 6  -6 0 6] "integer indices" [0 2 1  0 3 2]
AttributeBegin
  Material "dielectric" "float eta" 1.5
  AreaLightSource "volume" "string filename" "sphere_emission.vdb" "rgb L" [1 0.45 0.12] "float scale" 3
  Translate 0 @HEIGHT@ 0
  Scale @RADIUS@ @RADIUS@ @RADIUS@
  @SPHERE@AttributeEnd
"""


def configs(best):
    """(name, Integrator parameters, AreaLightSource "volume" parameters) of every method."""
    light = {"string volumemode": '"light"'}
    exact = {"string integration": '"exact"', "bool internalemission": "true"}
    out = [("reference mode", {"string volumemode": '"reference"', "string lightsampler": f'"{best}"'},
            exact)]
    for sampler in ("uniform", "power", "bvh"):
        if sampler == "bvh" and best != "bvh":
            continue
        out.append((f"{sampler}, exact", {**light, "string lightsampler": f'"{sampler}"'}, exact))
    with_best = {**light, "string lightsampler": f'"{best}"'}
    for method, steps in (("midpoint", 16), ("midpoint", 64), ("stratified", 4), ("stratified", 16)):
        out.append((f"{best}, {method} {steps}", with_best,
                    {"string integration": f'"{method}"', "integer steps": f"[{steps}]",
                     "bool internalemission": "true"}))
    out.append((f"{best}, exact, no internal emission", with_best,
                {"string integration": '"exact"', "bool internalemission": "false"}))
    return out


def best_light_sampler(build, scene_text, work):
    """bvh when this molten-render has it, else power."""
    probe = os.path.join(work, "probe.pbrt")
    text = moltenlib.set_resolution(scene_text, 4, 4, "the probe scene")
    moltenlib.write_text(probe, moltenlib.set_params(text, INTEGRATOR, {"string lightsampler": '"bvh"'}))
    p = subprocess.run([moltenlib.tool(build, "render"), probe, "--outfile",
                        os.path.join(work, "probe.exr"), "--spp", "1", "--quiet"], capture_output=True)
    if p.returncode == 0:
        return "bvh"
    print("note: this molten-render has no lightsampler bvh; the best sampler is power", file=sys.stderr)
    return "power"


def sphere_setup(args, work):
    chartlib.emission_vdb(os.path.join(work, "sphere_emission.vdb"), 8 if args.quick else 24,
                          lambda x, y, z: 0.25 + 0.75 * np.clip((1 - y) / 2, 0, 1))
    text = (SPHERE_SCENE.replace("@SPHERE@", chartlib.trianglemesh(*chartlib.uv_sphere(400 if args.quick else 4000)))
            .replace("@HEIGHT@", f"{args.sphere_height:g}").replace("@RADIUS@", f"{args.sphere_radius:g}"))
    if args.quick:
        text = moltenlib.set_resolution(text, 48, 36, "the sphere scene")
    return text, [work]


def snail_setup(args, work):
    """The snail scene (default data/scenes/snail.pbrt) with its mesh and emission field:
    out/snail/snail.ply and snail_emission.vdb from scripts/run-default.sh, else generated here
    the same way (in --quick: a small snail at a coarse voxel size)."""
    scene = args.snail_scene or os.path.join(moltenlib.ROOT, "data/scenes/snail.pbrt")
    out = os.path.join(moltenlib.ROOT, "out", "snail")
    have = all(os.path.exists(os.path.join(out, f)) for f in ("snail.ply", "snail_emission.vdb"))
    data = out if have and not args.quick and not args.snail_triangles else work
    if data == work:
        moltenlib.run([moltenlib.tool(args.build, "snail"), "-o", os.path.join(work, "snail.ply"),
                      "--triangles", str(3000 if args.quick else args.snail_triangles or 120000)])
        moltenlib.run([moltenlib.tool(args.build, "voxelize"), os.path.join(work, "snail.ply"),
                      "-o", os.path.join(work, "snail_emission.vdb"), "--resolution",
                      "32" if args.quick else "256", "--rule", "height", "--axis", "y",
                      "--bottom-value", "1", "--top-value", "0.2", "--ramp", "smoothstep", "--quiet"])
    with open(scene) as f:
        text = f.read()
    print(f"snail: {scene} with {data}/snail.ply and snail_emission.vdb", file=sys.stderr)
    if args.quick:
        text = moltenlib.set_resolution(text, 48, 32, scene)
    elif args.snail_resolution:
        text = moltenlib.set_resolution(text, *args.snail_resolution, scene)
    return text, [data, os.path.dirname(os.path.abspath(scene))]


def measure(args, name, setup, work):
    text, search = setup(args, work)
    text = moltenlib.resolve_files(text, search)
    best = args.light_sampler or best_light_sampler(args.build, text, work)
    threads = args.threads

    def variant(label, integrator, volume):
        path = os.path.join(work, f"{name}_{label.replace(', ', '_').replace(' ', '_')}.pbrt")
        moltenlib.write_text(path, moltenlib.set_params(moltenlib.set_params(text, INTEGRATOR, integrator),
                                                      VOLUME, volume))
        return path

    ref_spp = args.reference_spp or (16 if args.quick else {"sphere": 1024, "snail": 256}[name])
    ref_scene = variant("reference_image", {"string volumemode": '"light"',
                                            "string lightsampler": f'"{best}"'},
                        {"string integration": '"exact"', "bool internalemission": "true"})
    halves = []
    for seed in (1001, 1002):
        exr = os.path.join(work, f"{name}_reference_{seed}.exr")
        stats = chartlib.render(args.build, ref_scene, exr, ref_spp // 2, seed, threads, aovs=True)
        print(f"{name}: reference half, {ref_spp // 2} spp, {stats['cpu_seconds']:.1f} CPU s",
              file=sys.stderr)
        halves.append(chartlib.read_exr(args.build, exr))
    names = halves[0][1]
    a, b = chartlib.rgb(*halves[0]), chartlib.rgb(*halves[1])
    reference = (a + b) / 2
    regions = {"image": np.ones(reference.shape[:2], bool)}
    if name == "sphere":
        masks = chartlib.regions_from_albedo(halves[0][0], names, floor_albedo=0.5)
        floor_lum = (reference @ [0.2126, 0.7152, 0.0722])[masks["floor"]]
        lit = (reference @ [0.2126, 0.7152, 0.0722]) >= 0.1 * np.percentile(floor_lum, 99)
        regions.update({"lit floor": masks["floor"] & lit, "glass": masks["glass"]})
    else:
        regions.update(chartlib.regions_from_albedo(halves[0][0], names))
    ref_noise = {r: chartlib.mse(a, b, m) / 4 for r, m in regions.items()}
    print(f"{name}: regions " + ", ".join(f"{r} {int(m.sum())} px" for r, m in regions.items()),
          file=sys.stderr)

    levels = [1, 4] if args.quick else args.spp or {"sphere": [4, 16, 64], "snail": [2, 8, 32]}[name]
    rows = []
    seed = 1
    for label, integrator, volume in configs(best):
        if args.methods and label not in args.methods:
            continue
        scene = variant(label, integrator, volume)
        for spp in levels:
            exr = os.path.join(work, f"{name}_variant.exr")
            stats = chartlib.render(args.build, scene, exr, spp, seed, threads)
            seed += 1
            image = chartlib.rgb(*chartlib.read_exr(args.build, exr))
            row = {"scene": name, "method": label, "spp": spp,
                   "width": image.shape[1], "height": image.shape[0],
                   "cpu_seconds": round(stats["cpu_seconds"], 6),
                   "wall_seconds": round(stats["phases_seconds"]["render"], 4),
                   "nonfinite_samples": stats["nonfinite_samples"]}
            for r, m in regions.items():
                row[f"rmse_{r}"] = f"{np.sqrt(chartlib.mse(image, reference, m)):.6e}"
                row[f"reference_noise_rmse_{r}"] = f"{np.sqrt(ref_noise[r]):.6e}"
            rows.append(row)
            print(f"{name}: {label}, {spp} spp: {stats['cpu_seconds']:.2f} CPU s, "
                  f"RMSE {row['rmse_image']}", file=sys.stderr)
    return rows, list(regions), best, ref_spp


def efficiency(rows, method, region):
    """The fitted (bias floor b, c) of MSE ≈ b + c/t for one method, reference noise removed."""
    pts = []
    for r in rows:
        if r["method"] == method:
            m = float(r[f"rmse_{region}"]) ** 2 - float(r[f"reference_noise_rmse_{region}"]) ** 2
            pts.append((r["cpu_seconds"], max(m, 1e-30)))
    return chartlib.fit_mse(pts)


def equal_time_ratio(rows, a, b, region):
    """MSE of method a over MSE of method b at the same render CPU time (both unbiased: c_a/c_b);
    NaN when b's fit has no 1/t term (too few or too fast points, as in --quick)."""
    c_b = efficiency(rows, b, region)[1]
    return efficiency(rows, a, region)[1] / c_b if c_b > 0 else float("nan")


def plot(rows, regions, path, title):
    methods = list(dict.fromkeys(r["method"] for r in rows))
    fig, axes = plt.subplots(1, len(regions), figsize=(6.2 * len(regions), 5.2), squeeze=False)
    styles = ["o-", "s-", "^-", "D-", "v--", "<--", ">:", "p:", "x-."]
    for ax, region in zip(axes[0], regions):
        for i, method in enumerate(methods):
            sel = [r for r in rows if r["method"] == method]
            ax.plot([r["cpu_seconds"] for r in sel], [float(r[f"rmse_{region}"]) for r in sel],
                    styles[i % len(styles)], label=method)
        ax.axhline(float(rows[0][f"reference_noise_rmse_{region}"]), color="grey", ls="--", lw=0.8,
                   label="the reference's own noise")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render CPU time [s] (all threads, setup excluded)")
        ax.set_ylabel("RMSE against the reference")
        ax.set_title(f"{region}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    moltenlib.save_figure(fig, path)
    plt.close(fig)


def integration_winner(rows, best, region):
    """Each integration's fitted MSE at the CPU time of the longest exact run: the lowest wins."""
    exact = f"{best}, exact"
    budget = max(r["cpu_seconds"] for r in rows if r["method"] == exact)
    out = []
    for method in (exact, f"{best}, midpoint 16", f"{best}, midpoint 64", f"{best}, stratified 4",
                   f"{best}, stratified 16"):
        b, c = efficiency(rows, method, region)
        out.append((method, b + c / budget, b))
    return budget, out


def summary(name, rows, regions, best, ref_spp):
    lines = [f"### {name} (reference: {best}, exact, {ref_spp} spp)", ""]
    lines.append("| method | MSE·t at the largest spp, image | fitted bias floor (RMSE), image |")
    lines.append("|---|---|---|")
    for method in dict.fromkeys(r["method"] for r in rows):
        b, c = efficiency(rows, method, "image")
        lines.append(f"| {method} | {c:.3e} | {np.sqrt(b):.2e} |")
    lines.append("")
    methods = {r["method"] for r in rows}
    exact = f"{best}, exact"
    others = [m for m in ("reference mode", "power, exact", "uniform, exact") if m in methods and m != exact]
    for region in [r for r in ("lit floor", "glass", "image") if r in regions]:
        lines.append(f"- equal-time MSE ratios against {best} ({region}): " + ", ".join(
            f"{m} / {best} **{equal_time_ratio(rows, m, exact, region):.2f}×**" for m in others))
    lines.append("  (targets: reference mode / bvh ≥ 10× on the sphere's lit floor, power / bvh ≥ 2× on the snail)")
    region = "lit floor" if name == "sphere" else "image"
    if all(f"{best}, {m}" in methods for m in ("exact", "midpoint 16", "midpoint 64", "stratified 4",
                                                "stratified 16")):
        budget, table = integration_winner(rows, best, region)
        lines.append(f"- integration at equal time ({budget:.2f} CPU s, {region}): " + "; ".join(
            f"{m.split(', ', 1)[1]} MSE {v:.3e}" for m, v, _ in table) +
            f" — lowest: **{min(table, key=lambda e: e[1])[0].split(', ', 1)[1]}**")
    return "\n".join(lines)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="toy settings (tiny images, few spp): CI")
    p.add_argument("--scenes", nargs="+", default=["sphere", "snail"], choices=["sphere", "snail"])
    moltenlib.add_build_option(p)
    p.add_argument("--out-dir", default=os.path.join(moltenlib.ROOT, "docs/charts"))
    p.add_argument("--work-dir", help="keep the scene variants and reference images here "
                                      "(default: a temporary directory, removed)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--spp", type=int, nargs="+",
                   help="spp of each method's renders (default 4 16 64 for the sphere, 2 8 32 for the snail)")
    p.add_argument("--reference-spp", type=int, help="default 1024 (sphere), 256 (snail), 16 (--quick)")
    p.add_argument("--light-sampler", choices=["bvh", "power", "uniform"],
                   help="the best sampler, for the reference and the integration rows (default: bvh if "
                        "molten-render has it, else power)")
    p.add_argument("--sphere-radius", type=float, default=0.6, help="of the glass sphere (default 0.6)")
    p.add_argument("--sphere-height", type=float, default=0.62,
                   help="of the sphere's centre above the floor (default 0.62: 0.02 above it)")
    p.add_argument("--methods", nargs="+", help="only these methods (names as in the CSV)")
    p.add_argument("--suffix", default="", help="appended to the output file names")
    p.add_argument("--snail-scene", help="default data/scenes/snail.pbrt")
    p.add_argument("--snail-resolution", type=int, nargs=2, metavar=("W", "H"),
                   help="override the snail scene's film resolution")
    p.add_argument("--snail-triangles", type=int,
                   help="generate a snail of this many triangles instead of using out/snail/snail.ply")
    args = p.parse_args()
    args.build = moltenlib.find_build(args.build, ["render", "exr2npy", "snail", "voxelize"])
    suffix = ("_quick" if args.quick else "") + args.suffix
    work = args.work_dir or tempfile.mkdtemp(prefix="molten-speed-accuracy-")
    os.makedirs(work, exist_ok=True)
    try:
        for name in args.scenes:
            setup = sphere_setup if name == "sphere" else snail_setup
            rows, regions, best, ref_spp = measure(args, name, setup, work)
            columns = list(rows[0].keys())
            csv_path = os.path.join(args.out_dir, f"speed_accuracy_{name}{suffix}.csv")
            png_path = os.path.join(args.out_dir, f"speed_accuracy_{name}{suffix}.png")
            moltenlib.write_rows(csv_path, rows, columns)
            spps = ", ".join(str(s) for s in dict.fromkeys(r["spp"] for r in rows))
            size = f"{rows[0]['width']}x{rows[0]['height']}"
            plot(rows, regions, png_path, f"{name} ({size}): RMSE against a {ref_spp}-spp reference versus "
                 f"render CPU time ({args.threads} threads; points at {spps} spp)")
            print(summary(name, rows, regions, best, ref_spp))
            print(f"wrote {csv_path} and {png_path}", file=sys.stderr)
    finally:
        if not args.work_dir:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
