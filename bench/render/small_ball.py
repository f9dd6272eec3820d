#!/usr/bin/python3
"""Equal-time efficiency of the VolumeLight on a small glowing glass ball (issue 13, section D):
light mode against reference mode on the floor under the ball and on the glass.

Usage (from the repository root, after building molten-render and molten-exr2npy):
    /usr/bin/python3 bench/render/small_ball.py                 # the benchmark, ~5 CPU minutes
    /usr/bin/python3 bench/render/small_ball.py --quick         # toy settings, a few seconds

The scene: a UV-sphere mesh of 19,880 faces (radius 0.2, centre 1.2 above the floor), a
smooth dielectric of eta 1.5 holding a uniform emission 1 per world unit with "rgb L" [1 0.5 0.2],
the only light; a grey diffuse floor (reflectance 0.5), nothing else; 160x120, 32 spp, the
default integration (stratified) and light sampler (bvh). Modes:
  light          "string volumemode" "light" (the default: the glass is an area light)
  reference      "string volumemode" "reference" (the glass is an emissive medium, nothing is
                 light-sampled: the brute-force path both modes converge to)
  single segment light mode with "bool internalemission" false (Le_s ends at the first interior
                 segment, the original's approximation; biased, so its MSE has a floor)

Each mode is rendered with several seeds; per region (floor, glass: from the albedo AOV of the
long reference) the MSE against a long reference-mode render (two independent halves A, B; its
own noise mean((A - B)^2)/4 is subtracted from every MSE), averaged over the seeds, and the mean
render CPU time ("render_cpu_seconds" of molten-render --stats: all threads, the render phase
only, less sensitive to other jobs on the machine than wall time) give the efficiency
1/(MSE * CPU seconds). A long light-mode render checks that the two modes converge to the same
image: the relative difference of the region means, with its 1-sigma from the halves.

--scene FILE runs the same comparison on another scene with VolumeLights (regions: the whole
image, the glass and the other surfaces), e.g. README command (1)'s snail preview:
    /usr/bin/python3 bench/render/small_ball.py --scene out/snail/snail.pbrt --resolution 240 160 --spp 16 \
        --seeds 2 --modes light reference --reference-spp 512 --check-spp 128 --maxdepth 64 \
        --csv docs/charts/small_ball_snail.csv

Prints a Markdown table and writes it as CSV (docs/charts/small_ball.csv; with --quick
docs/charts/small_ball_quick.csv).
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import chartlib  # noqa: E402
import moltenlib  # noqa: E402

INTEGRATOR = 'Integrator "path"'
VOLUME = 'AreaLightSource "volume"'

SCENE = """# bench/render/small_ball.py: a small glowing glass ball over a grey floor, the only light
LookAt 0 1.3 -3.2  0 0.55 0  0 1 0
Camera "perspective" "float fov" 40
Film "rgb" "integer xresolution" 160 "integer yresolution" 120 "string filename" "small_ball.exr"
Sampler "paddedsobol" "integer pixelsamples" 32
Integrator "path"
WorldBegin
Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-8 0 -8  8 0 -8  8 0 8  -8 0 8] "integer indices" [0 2 1  0 3 2]
AttributeBegin
  Material "dielectric" "float eta" 1.5
  AreaLightSource "volume" "string filename" "ball_emission.vdb" "rgb L" [1 0.5 0.2]
  Translate 0 1.2 0
  Scale 0.2 0.2 0.2
  @SPHERE@AttributeEnd
"""

# (name, Integrator parameters, AreaLightSource "volume" parameters)
MODES = [
    ("light", {"string volumemode": '"light"'}, {}),
    ("reference", {"string volumemode": '"reference"'}, {}),
    ("single segment", {"string volumemode": '"light"'}, {"bool internalemission": "false"}),
]


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    moltenlib.add_build_option(p)
    chartlib.add_equal_time_options(p, "48x36, 4 spp, 2 seeds, 512-spp reference, 400 faces", spp=32, seeds=4,
                                    reference_spp=8192, reference="reference-mode", check_spp=1024,
                                    check="light-mode")
    p.add_argument("--faces", type=int, default=20164,
                   help="triangles asked of the UV sphere before its degenerate pole faces are dropped "
                        "(20164: 19,880 faces)")
    p.add_argument("--scene", default=None,
                   help="measure this scene (with VolumeLights) instead of the ball, e.g. the snail.pbrt of "
                        "README command (1); regions: whole image, glass, other surfaces")
    p.add_argument("--resolution", type=int, nargs=2, metavar=("W", "H"), default=None,
                   help="override the Film resolution (the ball's is 160 120)")
    p.add_argument("--modes", nargs="+", choices=[m[0] for m in MODES], default=[m[0] for m in MODES],
                   help="modes to measure (light and reference are always needed; default: all three)")
    p.add_argument("--maxdepth", type=int, default=None,
                   help="override the Integrator's maxdepth (the ball's is the default, 5): reference mode "
                        "follows the interior chain only that deep, light mode's Le_s to its end")
    p.add_argument("--threads", type=int, default=2, help="render threads (2)")
    p.add_argument("--csv", default=None, help="output CSV (default docs/charts/small_ball[_quick].csv)")
    p.add_argument("--keep", metavar="DIR", default=None,
                   help="render in DIR and keep the scenes and images there (default: a temporary directory)")
    args = p.parse_args()
    if not {"light", "reference"} <= set(args.modes):
        p.error("--modes needs light and reference (the check and the efficiency ratio use them)")
    if args.quick:
        args.spp, args.seeds, args.reference_spp, args.check_spp, args.faces = 4, 2, 512, 64, 400
        args.resolution = args.resolution or [48, 36]
    args.build = moltenlib.find_build(args.build, ["render", "exr2npy"])
    suffix = "_quick" if args.quick else ""
    args.csv = args.csv or os.path.join(moltenlib.ROOT, "docs", "charts", f"small_ball{suffix}.csv")
    return args


def ball_scene(args, work):
    chartlib.emission_vdb(os.path.join(work, "ball_emission.vdb"), 4, lambda x, y, z: np.ones_like(x))
    vertices, faces = chartlib.uv_sphere(args.faces)
    print(f"small ball: {len(faces)} faces", file=sys.stderr)
    return moltenlib.resolve_files(SCENE.replace("@SPHERE@", chartlib.trianglemesh(vertices, faces)), [work])


def write_scenes(args, work):
    """One scene file and one light-cache file per mode: {mode name: (scene, light cache)}. Modes
    with the same VolumeLight parameters share the cache, so that each per-face power estimate
    (setup, not render time, but minutes of wall time on a 120K-face mesh) is made once."""
    if args.scene:
        with open(args.scene) as f:
            text = moltenlib.resolve_files(f.read(), [os.path.dirname(os.path.abspath(args.scene))])
    else:
        text = ball_scene(args, work)
    if args.resolution:
        text = moltenlib.set_resolution(text, *args.resolution, args.scene or "the ball scene")
    if args.maxdepth:
        text = moltenlib.set_params(text, INTEGRATOR, {"integer maxdepth": f"[{args.maxdepth}]"})
    scenes = {}
    for name, integrator, volume in MODES:
        if name not in args.modes:
            continue
        variant = moltenlib.set_params(text, INTEGRATOR, integrator)
        if volume:
            variant = moltenlib.set_params(variant, VOLUME, volume)
        scene = os.path.join(work, f"scene_{name.replace(' ', '_')}.pbrt")
        moltenlib.write_text(scene, variant)
        cache = "_".join(f"{k.split()[-1]}_{v}" for k, v in volume.items()) or "default"
        scenes[name] = (scene, os.path.join(work, f"light_{cache}.cache"))
    return scenes


def render(args, mode_files, exr, spp, seed, aovs=False):
    scene, light_cache = mode_files
    return chartlib.render(args.build, scene, exr, spp, seed, args.threads, aovs=aovs, light_cache=light_cache)


def render_halves(args, mode_files, spp, label, work, aovs=False):
    """Two independent renders of spp/2 each: (A, B, image A with its channel names)."""
    halves = []
    for seed in (1001, 1002):
        exr = os.path.join(work, f"{label.replace(' ', '_')}_{seed}.exr")
        stats = render(args, mode_files, exr, spp // 2, seed, aovs=aovs)
        print(f"{label}: half of {spp} spp, {stats['cpu_seconds']:.1f} CPU s", file=sys.stderr)
        halves.append(chartlib.read_exr(args.build, exr))
    return chartlib.rgb(*halves[0]), chartlib.rgb(*halves[1]), halves[0]


def main():
    args = parse_args()
    with chartlib.work_folder(args.keep) as work:
        scenes = write_scenes(args, work)

        ref_a, ref_b, (ref_image, names) = render_halves(args, scenes["reference"], args.reference_spp,
                                                         "reference", work, aovs=True)
        reference = (ref_a + ref_b) / 2
        if args.scene:
            regions = {"image": np.ones(reference.shape[:2], bool), **chartlib.regions_from_albedo(ref_image, names)}
        else:
            regions = chartlib.regions_from_albedo(ref_image, names, floor_albedo=0.5)
        ref_noise = {r: chartlib.mse(ref_a, ref_b, m) / 4 for r, m in regions.items()}
        print("regions: " + ", ".join(f"{r} {int(m.sum())} px" for r, m in regions.items()), file=sys.stderr)

        chk_a, chk_b, _ = render_halves(args, scenes["light"], args.check_spp, "light check", work)
        check = (chk_a + chk_b) / 2
        agreement = {}
        for r, m in regions.items():
            mean = chartlib.region_mean(reference, m)
            sigma = np.hypot(chartlib.mean_sigma(ref_a, ref_b, m), chartlib.mean_sigma(chk_a, chk_b, m))
            agreement[r] = ((chartlib.region_mean(check, m) - mean) / mean, sigma / mean)

        rows = []
        for name in scenes:
            errors = {r: [] for r in regions}
            cpu, means = [], {r: [] for r in regions}
            for seed in range(1, args.seeds + 1):
                exr = os.path.join(work, f"{name.replace(' ', '_')}_{seed}.exr")
                cpu.append(render(args, scenes[name], exr, args.spp, seed)["cpu_seconds"])
                image = chartlib.rgb(*chartlib.read_exr(args.build, exr))
                for r, m in regions.items():
                    errors[r].append(chartlib.mse(image, reference, m))
                    means[r].append(chartlib.region_mean(image, m))
            seconds = float(np.mean(cpu))
            print(f"{name}: {args.seeds} x {args.spp} spp, {seconds:.2f} CPU s each", file=sys.stderr)
            for r in regions:
                measured = float(np.mean(errors[r]))
                mse = measured - ref_noise[r]
                if mse < ref_noise[r]:
                    print(f"warning: {name}, {r}: MSE {measured:.3g} is within 2x of the reference's own "
                          f"noise {ref_noise[r]:.3g}; its efficiency is uncertain: raise --reference-spp",
                          file=sys.stderr)
                    mse = mse if mse > 0 else float("nan")
                rows.append({"mode": name, "region": r, "spp": args.spp, "seeds": args.seeds,
                             "mse_measured": f"{measured:.4g}", "reference_noise": f"{ref_noise[r]:.3g}",
                             "mse": f"{mse:.4g}", "mse_seed_spread": f"{np.std(errors[r]):.2g}",
                             "render_cpu_seconds": f"{seconds:.3f}",
                             "efficiency": f"{1 / (mse * seconds):.4g}",
                             "mean_relative_to_reference":
                                 f"{np.mean(means[r]) / chartlib.region_mean(reference, regions[r]) - 1:+.4f}"})
    for row in rows:
        ref_row = next(x for x in rows if x["mode"] == "reference" and x["region"] == row["region"])
        row["efficiency_vs_reference"] = f"{float(row['efficiency']) / float(ref_row['efficiency']):.3g}"

    columns = ["mode", "region", "spp", "seeds", "mse_measured", "reference_noise", "mse", "mse_seed_spread",
               "render_cpu_seconds", "efficiency", "efficiency_vs_reference", "mean_relative_to_reference"]
    chartlib.write_table(args.csv, rows, columns)
    for r, (diff, sigma) in agreement.items():
        print(f"light mode at {args.check_spp} spp vs reference at {args.reference_spp} spp, {r} mean: "
              f"{diff:+.4f} relative (1 sigma {sigma:.4f})")
    print(f"wrote {os.path.relpath(args.csv, os.getcwd())}", file=sys.stderr)


if __name__ == "__main__":
    main()
