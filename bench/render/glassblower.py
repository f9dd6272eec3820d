#!/usr/bin/python3
"""The glassblower's bench (issue 17): how much of the light on the bench and the tools comes
from the glowing snail, and the original's method against molten's defaults on this picture.

Usage (from the repository root, after the pipeline has made the scene's files):
    /usr/bin/python3 scripts/pipeline.py mesh --scene data/scenes/glassblower.pbrt --resolution 240 160 --spp 4
    /usr/bin/python3 bench/render/glassblower.py                  # ~10 CPU minutes
    /usr/bin/python3 bench/render/glassblower.py --quick          # toy settings, about a minute

Regions come from the first-hit albedo AOV of the scene's own materials: the glass (albedo 1),
the tools (the jacks' and tweezers' steel, the blowpipe, the wooden handles and the paddle), the
marver (its steel) and the bench (its planks and front edge); the workshop's floor and wall
are in none.

Key light: the scene rendered with every light, and with the VolumeLight alone (the window and
the room's environment at 0); the share of each region's mean radiance that the VolumeLight
gives. (Light adds linearly, so that share is the snail's share of the light reaching the
region, as the camera sees it.)

The original's method against molten's defaults: "original" is the original's settings,
lightsampler "power", integration "midpoint" with 64 equal steps, "internalemission" false (Le_s
ends at the first interior segment) and 50 power samples per face; "molten" is the scene as it
is (bvh, stratified 4 steps, the whole interior chain, 16 power samples). Each is rendered at
several spp with seeds independent of the reference's; the reference is molten's defaults at
--reference-spp, as two independent halves whose own noise, mean((A - B)^2)/4, is subtracted.
Per method and region MSE(t) ~ b + c/t is fitted to (render CPU seconds, MSE) (b: the bias
floor; the chart's lines); the equal-time ratio is the original's fitted MSE at T, molten's
longest run's render CPU time, over that run's MSE.
The bias the original's single segment leaves is its region mean against the reference's.

Writes docs/charts/glassblower.csv and docs/charts/glassblower.png (MSE against render CPU time
per region), docs/images/glassblower-crops.png (the original at equal time, molten, the
reference: a crop around the snail's foot) and prints Markdown. --quick writes *_quick files.
"""

import argparse
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import chartlib  # noqa: E402
import moltenlib  # noqa: E402

INTEGRATOR = 'Integrator "path"'
VOLUME = 'AreaLightSource "volume"'
ORIGINAL = ({"string lightsampler": '"power"'},
            {"string integration": '"midpoint"', "integer steps": "64", "bool internalemission": "false",
             "integer powersamples": "50"})
# First-hit albedo of the scene's materials (data/scenes/glassblower.pbrt) by region.
TOOL_ALBEDOS = [(0.9, 0.9, 0.9), (0.62, 0.62, 0.63), (0.55, 0.36, 0.2), (0.5, 0.33, 0.18)]
MARVER_ALBEDO = (0.45, 0.45, 0.46)
ROOM_ALBEDO = (0.12, 0.11, 0.10)


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    moltenlib.add_build_option(p)
    p.add_argument("--scene", default=os.path.join(moltenlib.ROOT, "out", "glassblower", "glassblower.pbrt"),
                   help="the pipeline's copy of the scene, its snail.ply and grid beside it "
                        "(default out/glassblower/glassblower.pbrt)")
    p.add_argument("--resolution", type=int, nargs=2, default=[240, 160], metavar=("W", "H"))
    p.add_argument("--spp", type=int, nargs="+", default=[4, 16, 64], help="spp of each method's runs (4 16 64)")
    p.add_argument("--reference-spp", type=int, default=1024, help="spp of the reference, in two halves (1024)")
    p.add_argument("--share-spp", type=int, default=64, help="spp of the key-light renders (64)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--quick", action="store_true", help="toy settings (96x64, 2 and 8 spp, 64-spp reference)")
    return p.parse_args()


def regions(image, names):
    albedo = np.stack([chartlib.channel(image, names, f"albedo.{c}") for c in "RGB"], axis=-1)

    def near(value):
        return np.all(np.abs(albedo - np.array(value)) < 0.02, axis=-1)
    glass = near((1, 1, 1))
    tools = np.any([near(a) for a in TOOL_ALBEDOS], axis=0)
    marver = near(MARVER_ALBEDO)
    bench = np.all(albedo > 0.01, axis=-1) & ~glass & ~tools & ~marver & ~near(ROOM_ALBEDO)
    return {"glass": glass, "tools": tools, "marver": marver, "bench": bench}


def main():
    args = parse_args()
    if args.quick:
        args.resolution, args.spp, args.reference_spp, args.share_spp = [96, 64], [2, 8], 64, 16
    suffix = "_quick" if args.quick else ""
    build = moltenlib.find_build(args.build, needs=("render", "exr2npy"))
    if not os.path.exists(args.scene):
        moltenlib.fail(f"{args.scene}: not found; make it with scripts/pipeline.py mesh --scene "
                       "data/scenes/glassblower.pbrt --resolution 240 160 --spp 4")
    with open(args.scene) as f:
        text = f.read()
    text = moltenlib.resolve_files(moltenlib.set_resolution(text, *args.resolution, args.scene),
                                   [os.path.dirname(os.path.abspath(args.scene))])
    with tempfile.TemporaryDirectory() as work:
        def variant(label, scene_text):
            path = os.path.join(work, label + ".pbrt")
            moltenlib.write_text(path, scene_text)
            return path, os.path.join(work, label + ".cache")

        def render(files, spp, seed, aovs=False):
            scene, cache = files
            exr = os.path.join(work, f"{os.path.basename(scene)}_{spp}_{seed}.exr")
            stats = chartlib.render(build, scene, exr, spp, seed, args.threads, aovs=aovs, light_cache=cache)
            image, names = chartlib.read_exr(build, exr)
            return chartlib.rgb(image, names), stats["cpu_seconds"], (image, names)

        molten = variant("molten", text)
        original = variant("original", moltenlib.set_params(moltenlib.set_params(text, INTEGRATOR, ORIGINAL[0]),
                                                            VOLUME, ORIGINAL[1]))
        dark = text.replace('"rgb L" [0.5 0.55 0.7]', '"rgb L" [0 0 0]').replace(
            'LightSource "infinite" "rgb L" [0.002 0.002 0.0025]', 'LightSource "infinite" "rgb L" [0 0 0]')
        if dark.count('"rgb L" [0 0 0]') != 2:
            moltenlib.fail(f"{args.scene}: the window's and the room's lights were not found to switch off")
        glow_only = variant("glow_only", dark)

        halves = [render(molten, args.reference_spp // 2, seed, aovs=(seed == 1001)) for seed in (1001, 1002)]
        ref_a, ref_b = halves[0][0], halves[1][0]
        reference = (ref_a + ref_b) / 2
        masks = regions(*halves[0][2])
        print("regions: " + ", ".join(f"{r} {int(m.sum())} px" for r, m in masks.items()), file=sys.stderr)
        ref_noise = {r: chartlib.mse(ref_a, ref_b, m) / 4 for r, m in masks.items()}

        rows = []
        all_lights, _, _ = render(molten, args.share_spp, 7)
        glow, _, _ = render(glow_only, args.share_spp, 7)
        shares = {r: float(glow[m].mean() / all_lights[m].mean()) for r, m in masks.items() if r != "glass"}

        runs = {}
        for name, files in (("original", original), ("molten", molten)):
            for spp in args.spp:
                image, cpu, _ = render(files, spp, 11 + spp)
                runs.setdefault(name, []).append((spp, cpu, image))
                for r, m in masks.items():
                    rows.append({"method": name, "spp": spp, "cpu_seconds": round(cpu, 3), "region": r,
                                 "mse": max(chartlib.mse(image, reference, m) - ref_noise[r], 0.0),
                                 "mean": float(image[m].mean()), "reference_mean": float(reference[m].mean())})
        budget = max(cpu for _, cpu, _ in runs["molten"])
        fits, ratios, bias = {}, {}, {}
        for r in masks:
            for name in runs:
                points = [(row["cpu_seconds"], row["mse"]) for row in rows if row["method"] == name and row["region"] == r]
                fits[name, r] = chartlib.fit_mse(points)
            # molten's own longest run against the original's fit at that time: the original's
            # runs converge to its bias floor, molten's MSE is measured where it is compared.
            molten_at = [row["mse"] for row in rows if row["method"] == "molten" and row["region"] == r][-1]
            original_at = fits["original", r][0] + fits["original", r][1] / budget
            ratios[r] = original_at / molten_at if molten_at > 0 else float("inf")
            longest = [row for row in rows if row["method"] == "original" and row["region"] == r][-1]
            bias[r] = longest["mean"] / longest["reference_mean"] - 1

        csv = os.path.join(moltenlib.ROOT, "docs", "charts", f"glassblower{suffix}.csv")
        moltenlib.write_rows(csv, rows, ["method", "spp", "cpu_seconds", "region", "mse", "mean", "reference_mean"])
        chart(rows, masks, fits, os.path.join(moltenlib.ROOT, "docs", "charts", f"glassblower{suffix}.png"))
        crops(runs, reference, budget, os.path.join(moltenlib.ROOT, "docs", "images", f"glassblower-crops{suffix}.png"))

        print(f"### glassblower's bench ({args.resolution[0]}x{args.resolution[1]}, reference {args.reference_spp} spp)\n")
        print("| region | VolumeLight share of the light | original / molten MSE at equal time "
              f"({budget:.1f} CPU s) | original's mean vs reference |")
        print("|---|---|---|---|")
        for r in masks:
            share = f"{100 * shares[r]:.1f} %" if r in shares else "—"
            print(f"| {r} | {share} | **{ratios[r]:.1f}×** | {100 * bias[r]:+.1f} % |")
        print(f"\nwrote {csv} and the chart and crops beside it", file=sys.stderr)


def chart(rows, masks, fits, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(masks), figsize=(4 * len(masks), 3.4))
    for ax, r in zip(axes, masks):
        for name, colour in (("original", "tab:red"), ("molten", "tab:blue")):
            pts = [(row["cpu_seconds"], row["mse"]) for row in rows if row["method"] == name and row["region"] == r]
            t = np.array([p[0] for p in pts])
            ax.loglog(t, [max(p[1], 1e-12) for p in pts], "o", color=colour, label=name)
            tt = np.geomspace(t.min(), t.max(), 50)
            b, c = fits[name, r]
            ax.loglog(tt, b + c / tt, "-", color=colour, alpha=0.6)
        ax.set_title(r)
        ax.set_xlabel("render CPU s")
    axes[0].set_ylabel("MSE against the reference")
    axes[0].legend()
    fig.suptitle("the original's settings against molten's defaults (lines: MSE ≈ b + c/t)")
    fig.tight_layout()
    moltenlib.save_figure(fig, path)


def crops(runs, reference, budget, path):
    """Side by side: the original's run nearest the budget, molten's longest run, the reference,
    cropped around the snail's foot, tone-mapped alike."""
    from PIL import Image
    original = min(runs["original"], key=lambda run: abs(run[1] - budget))[2]
    molten = runs["molten"][-1][2]
    h, w = reference.shape[:2]
    box = (slice(h // 3, h * 5 // 6), slice(w // 6, w * 5 // 6))
    scale = 1 / max(np.percentile(reference[box], 99), 1e-6)
    tiles = [np.clip(img[box] * scale, 0, 1) ** (1 / 2.2) for img in (original, molten, reference)]
    strip = np.concatenate([np.pad(t, ((0, 0), (0, 4), (0, 0)), constant_values=1) for t in tiles], axis=1)
    moltenlib.write_atomically(path, lambda tmp: Image.fromarray((strip * 255).astype(np.uint8))
                               .resize((strip.shape[1] * 2, strip.shape[0] * 2), Image.NEAREST).save(tmp, "PNG"))


if __name__ == "__main__":
    main()
