#!/usr/bin/python3
"""Equal-time efficiency of molten against pbrt-v4 on a glowing glass sphere over a floor
(issue 13, section D): both renderers' whole processes, both measured against a long pbrt-v4
render.

Usage (from the repository root, after building molten-render and molten-exr2npy, with pbrt-v4
built beside the checkout as ../shared/PBRT-V4.md describes):
    /usr/bin/python3 bench/render/pbrt_v4_sphere.py            # the benchmark, ~25 min wall on 2 cores
    /usr/bin/python3 bench/render/pbrt_v4_sphere.py --quick    # toy settings, a minute

The scene, written by the script in both renderers' terms: a sphere of radius 1 (centre 1.2 above
the floor), a smooth dielectric of eta 1.5 holding a uniform emission of (1, 0.5, 0.2) per unit
length with absorption sigma_a 0.5 per unit length and no scattering, the only light; a grey
diffuse floor (reflectance 0.5); 256x256, default sampler (zsobol), filter and maxdepth (5).
  molten   the sphere is a VolumeLight: AreaLightSource "volume" on a float grid that is 1 over
           the sphere, "rgb L" [1 0.5 0.2], "float sigma_a" 0.5; Integrator "path" with molten's
           defaults (light mode, bvh light sampler, stratified integration)
  pbrt-v4  the sphere is a dielectric with MediumInterface "glow" "" around a homogeneous medium
           with sigma_a 0.5, sigma_s 0 and "rgb Le" [1 0.5 0.2], "float Lescale" 2: pbrt-v4's
           medium emits sigma_a * Le per unit length, so both emit (1, 0.5, 0.2); Integrator
           "volpath" (pbrt-v4's path integrator ignores media)

The reference is pbrt-v4 at --reference-spp, rendered as two independent halves A and B; its own
noise mean((A - B)^2)/4 is subtracted from every MSE. A long molten render (two halves too)
checks that the two renderers converge to the same image: the relative difference of each
region's mean, with its 1-sigma from the halves. Then each renderer at --spp with --seeds seeds:
per region (glass and floor from molten's first-hit albedo AOV, and the whole image) the MSE
against the reference averaged over the seeds (and, needing no reference, the variance from the
seeds alone: the mean over pairs of seeds of mse(I, J)/2), and the mean whole-process wall time
and CPU time (user + system, from /usr/bin/time) give the efficiencies 1/(MSE * wall) and
1/(MSE * CPU), and their ratio molten / pbrt-v4. Both renderers get --threads threads. The load average (1 minute)
before each timed run is printed and written to the CSV: the machine may be shared.

Prints a Markdown table and writes it as CSV (docs/charts/pbrt_v4_sphere.csv; with --quick
docs/charts/pbrt_v4_sphere_quick.csv).
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import chartlib  # noqa: E402
import moltenlib  # noqa: E402

SCENE = """# bench/render/pbrt_v4_sphere.py ({renderer}): a glowing glass sphere over a grey floor
LookAt 0 2.0 -5.0  0 0.9 0  0 1 0
Camera "perspective" "float fov" 40
Film "rgb" "integer xresolution" {width} "integer yresolution" {height} "string filename" "sphere.exr"
{integrator}
WorldBegin
{medium}
Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-8 0 -8  8 0 -8  8 0 8  -8 0 8] "integer indices" [0 2 1  0 3 2]
AttributeBegin
  Translate 0 1.2 0
  Material "dielectric" "float eta" 1.5
  {glow}
  Shape "sphere" "float radius" 1
AttributeEnd
"""

MOLTEN = {
    "integrator": 'Integrator "path"',
    "medium": "",
    "glow": 'AreaLightSource "volume" "string filename" "{vdb}" "rgb L" [1 0.5 0.2] "float sigma_a" 0.5',
}
PBRT_V4 = {
    "integrator": 'Integrator "volpath"',
    "medium": ('MakeNamedMedium "glow" "string type" "homogeneous" "rgb sigma_a" [0.5 0.5 0.5]\n'
               '    "rgb sigma_s" [0 0 0] "rgb Le" [1 0.5 0.2] "float Lescale" 2'),
    "glow": 'MediumInterface "glow" ""',
}

DEFAULT_PBRT = os.path.join(moltenlib.ROOT, "..", "pbrt-v4", "build", "pbrt")


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    moltenlib.add_build_option(p)
    p.add_argument("--pbrt", default=os.environ.get("PBRT_V4", DEFAULT_PBRT),
                   help="the pbrt-v4 executable (default: $PBRT_V4, else ../pbrt-v4/build/pbrt beside "
                        "the checkout)")
    chartlib.add_equal_time_options(p, "64x64, 4 spp, 2 seeds, 64-spp reference", spp=64, seeds=3,
                                    reference_spp=4096, reference="pbrt-v4", check_spp=1024, check="molten")
    p.add_argument("--resolution", type=int, nargs=2, metavar=("W", "H"), default=[256, 256],
                   help="film resolution (256 256)")
    p.add_argument("--threads", type=int, default=2, help="threads of both renderers (2)")
    p.add_argument("--csv", default=None, help="output CSV (default docs/charts/pbrt_v4_sphere[_quick].csv)")
    p.add_argument("--keep", metavar="DIR", default=None,
                   help="render in DIR and keep the scenes and images there (default: a temporary directory)")
    args = p.parse_args()
    if args.quick:
        args.spp, args.seeds, args.reference_spp, args.check_spp = 4, 2, 64, 64
        args.resolution = [64, 64]
    args.build = moltenlib.find_build(args.build, ["render", "exr2npy"])
    if not os.access(args.pbrt, os.X_OK):
        moltenlib.fail(f"{args.pbrt}: no pbrt-v4 executable; build it as ../shared/PBRT-V4.md says, "
                       "or give --pbrt")
    suffix = "_quick" if args.quick else ""
    args.csv = args.csv or os.path.join(moltenlib.ROOT, "docs", "charts", f"pbrt_v4_sphere{suffix}.csv")
    return args


def write_scenes(args, work):
    """The two scene files: {renderer: path}."""
    vdb = os.path.join(work, "sphere_emission.vdb")
    chartlib.emission_vdb(vdb, 4, lambda x, y, z: np.ones_like(x))
    width, height = args.resolution
    scenes = {}
    for renderer, parts in (("molten", MOLTEN), ("pbrt-v4", PBRT_V4)):
        text = SCENE.format(renderer=renderer, width=width, height=height, integrator=parts["integrator"],
                            medium=parts["medium"], glow=parts["glow"].format(vdb=vdb))
        scenes[renderer] = os.path.join(work, f"sphere_{renderer}.pbrt")
        moltenlib.write_text(scenes[renderer], text)
    return scenes


def command(args, renderer, scene, exr, spp, seed):
    if renderer == "molten":
        return [moltenlib.tool(args.build, "render"), scene, "--outfile", exr, "--spp", str(spp),
                "--seed", str(seed), "--nthreads", str(args.threads), "--quiet"]
    return [args.pbrt, "--spp", str(spp), "--seed", str(seed), "--nthreads", str(args.threads),
            "--quiet", "--outfile", exr, scene]


def timed_render(args, renderer, scene, exr, spp, seed):
    """Renders one image as a whole process under /usr/bin/time: (image, wall s, CPU s, load)."""
    times = exr + ".time"
    load = os.getloadavg()[0]
    cmd = ["/usr/bin/time", "-f", "%e %U %S", "-o", times] + command(args, renderer, scene, exr, spp, seed)
    moltenlib.run(cmd)
    with open(times) as f:
        wall, user, system = (float(x) for x in f.read().split()[-3:])
    image = chartlib.rgb(*chartlib.read_exr(args.build, exr))
    print(f"{renderer}: {spp} spp, seed {seed}: {wall:.2f} s wall, {user + system:.2f} s CPU, load {load:.2f}",
          file=sys.stderr)
    return image, wall, user + system, load


def halves(args, renderer, scene, spp, work):
    """Two independent renders of spp/2 each: (A, B)."""
    images = [timed_render(args, renderer, scene, os.path.join(work, f"{renderer}_long_{seed}.exr"),
                           spp // 2, seed)[0] for seed in (1001, 1002)]
    return images[0], images[1]


def regions(args, scene, work):
    """Pixel masks from a short molten render's first-hit albedo AOV: whole image, glass, floor."""
    exr = os.path.join(work, "regions.exr")
    moltenlib.run([moltenlib.tool(args.build, "render"), scene, "--outfile", exr, "--spp", "16",
                   "--nthreads", str(args.threads), "--quiet", "--aovs"])
    image, names = chartlib.read_exr(args.build, exr)
    masks = chartlib.regions_from_albedo(image, names, floor_albedo=0.5)
    return {"image": np.ones(image.shape[:2], bool), **masks}


def main():
    args = parse_args()
    with chartlib.work_folder(args.keep) as work:
        scenes = write_scenes(args, work)
        masks = regions(args, scenes["molten"], work)
        print("regions: " + ", ".join(f"{r} {int(m.sum())} px" for r, m in masks.items()), file=sys.stderr)

        ref_a, ref_b = halves(args, "pbrt-v4", scenes["pbrt-v4"], args.reference_spp, work)
        reference = (ref_a + ref_b) / 2
        ref_noise = {r: chartlib.mse(ref_a, ref_b, m) / 4 for r, m in masks.items()}
        chk_a, chk_b = halves(args, "molten", scenes["molten"], args.check_spp, work)
        check = (chk_a + chk_b) / 2

        rows = []
        for renderer in ("molten", "pbrt-v4"):
            runs = [timed_render(args, renderer, scenes[renderer],
                                 os.path.join(work, f"{renderer}_{seed}.exr"), args.spp, seed)
                    for seed in range(1, args.seeds + 1)]
            wall = float(np.mean([r[1] for r in runs]))
            cpu = float(np.mean([r[2] for r in runs]))
            loads = [r[3] for r in runs]
            for region, mask in masks.items():
                errors = [chartlib.mse(r[0], reference, mask) for r in runs]
                measured = float(np.mean(errors))
                mse = measured - ref_noise[region]
                if mse < ref_noise[region]:
                    print(f"warning: {renderer}, {region}: MSE {measured:.3g} is within 2x of the reference's "
                          f"own noise {ref_noise[region]:.3g}; raise --reference-spp", file=sys.stderr)
                    mse = mse if mse > 0 else float("nan")
                mean = np.mean([chartlib.region_mean(r[0], mask) for r in runs])
                # Variance from the seeds alone (no reference): mean over pairs of mse(I, J)/2.
                pairs = [chartlib.mse(a[0], b[0], mask) / 2 for i, a in enumerate(runs) for b in runs[i + 1:]]
                rows.append({"renderer": renderer, "region": region, "pixels": int(mask.sum()),
                             "spp": args.spp, "seeds": args.seeds, "mse_measured": f"{measured:.4g}",
                             "reference_noise": f"{ref_noise[region]:.3g}", "mse": f"{mse:.4g}",
                             "mse_seed_spread": f"{np.std(errors):.2g}",
                             "variance_between_seeds": f"{np.mean(pairs):.4g}" if pairs else "",
                             "wall_seconds": f"{wall:.3f}",
                             "cpu_seconds": f"{cpu:.3f}", "load_min": f"{min(loads):.2f}",
                             "load_max": f"{max(loads):.2f}",
                             "efficiency_wall": f"{1 / (mse * wall):.4g}",
                             "efficiency_cpu": f"{1 / (mse * cpu):.4g}",
                             "mean_relative_to_reference":
                                 f"{mean / chartlib.region_mean(reference, mask) - 1:+.4f}"})
    for row in rows:
        pbrt = next(x for x in rows if x["renderer"] == "pbrt-v4" and x["region"] == row["region"])
        for kind in ("wall", "cpu"):
            row[f"vs_pbrt_v4_{kind}"] = f"{float(row[f'efficiency_{kind}']) / float(pbrt[f'efficiency_{kind}']):.3g}"

    columns = ["renderer", "region", "pixels", "spp", "seeds", "mse_measured", "reference_noise", "mse",
               "mse_seed_spread", "variance_between_seeds", "wall_seconds", "cpu_seconds", "load_min",
               "load_max", "efficiency_wall", "efficiency_cpu", "vs_pbrt_v4_wall", "vs_pbrt_v4_cpu",
               "mean_relative_to_reference"]
    chartlib.write_table(args.csv, rows, columns)
    for region, mask in masks.items():
        mean = chartlib.region_mean(reference, mask)
        sigma = np.hypot(chartlib.mean_sigma(ref_a, ref_b, mask), chartlib.mean_sigma(chk_a, chk_b, mask))
        channels = " ".join(f"{c} {check[mask][:, i].mean() / reference[mask][:, i].mean() - 1:+.4f}"
                            for i, c in enumerate("RGB"))
        print(f"molten at {args.check_spp} spp vs pbrt-v4 at {args.reference_spp} spp, {region} mean: "
              f"{(chartlib.region_mean(check, mask) - mean) / mean:+.4f} relative (1 sigma {sigma / mean:.4f}; {channels})")
    print(f"wrote {os.path.relpath(args.csv, os.getcwd())}", file=sys.stderr)


if __name__ == "__main__":
    main()
