#!/usr/bin/python3
"""Stability charts: where the methods fail (issue 7). One subcommand per chart, or `all`:

  midpoint  line-integral error of the midpoint rule against steps, on fields of rising spatial
            frequency (waves of 64 down to 2 voxels, white noise)         -> stability_midpoint
  power     relative error of the total VolumeLight power and image RMSE against powersamples,
            on white-noise emission of rising contrast                   -> stability_power
  grazing   a glowing glass slab seen at view angles down to grazing: NaN/Inf samples and the
            RMSE between VolumeLight and reference mode                    -> stability_grazing
  openmesh  a glass sphere with a hole of rising size on its far side: interior escapes (--stats) and the
            RMSE between VolumeLight and reference mode                    -> stability_openmesh

Usage (after `cmake --preset release && cmake --build --preset release`):
    /usr/bin/python3 scripts/stability_charts.py all            # a few minutes
    /usr/bin/python3 scripts/stability_charts.py all --quick    # toy settings (CI)
Writes docs/charts/stability_<name>.{csv,png} (or --out-dir; "_quick" names with --quick).
"""

import argparse
import csv
import io
import itertools
import os
import shutil
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import chartlib  # noqa: E402
import moltenlib  # noqa: E402

# A VolumeLight shape seen against a dim sky, alone (grazing, openmesh) or over a floor (power).
HEADER = """LookAt @EYE@  @TARGET@  0 1 0
Camera "perspective" "float fov" @FOV@
Film "rgb" "integer xresolution" @W@ "integer yresolution" @H@ "string filename" "x.exr"
Sampler "paddedsobol" "integer pixelsamples" 16
Integrator "path" "integer maxdepth" 8
WorldBegin
LightSource "infinite" "rgb L" [0.02 0.02 0.025]
"""
FLOOR = """Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-6 -1.02 -6  6 -1.02 -6  6 -1.02 6  -6 -1.02 6] "integer indices" [0 2 1  0 3 2]
"""
GLASS = """AttributeBegin
  Material "dielectric" "float eta" 1.5
  AreaLightSource "volume" "string filename" "@VDB@" "rgb L" [1 0.45 0.12]
  @SHAPE@AttributeEnd
"""
# A closed box [-1, 1]^3 with outward faces (pbrt orientation), scaled into a slab.
SLAB = ('Scale 1 0.25 1\nShape "trianglemesh" "point3 P" [-1 -1 -1  1 -1 -1  1 1 -1  -1 1 -1  '
        '-1 -1 1  1 -1 1  1 1 1  -1 1 1] "integer indices" [0 2 1 0 3 2 4 5 6 4 6 7 0 1 5 0 5 4 '
        '3 6 2 3 7 6 0 7 3 0 4 7 1 2 6 1 6 5]\n')


def scene_text(eye, fov, size, vdb, shape, floor=False, target=(0, 0, 0)):
    text = (HEADER.replace("@EYE@", " ".join(f"{c:.6f}" for c in eye))
            .replace("@TARGET@", " ".join(f"{c:g}" for c in target)).replace("@FOV@", str(fov))
            .replace("@W@", str(size[0])).replace("@H@", str(size[1])))
    return text + (FLOOR if floor else "") + GLASS.replace("@VDB@", vdb).replace("@SHAPE@", shape)


def relative_rmse(a, b, mask):
    return float(np.sqrt(chartlib.mse(a, b, mask)) / max(np.mean(b[mask]), 1e-30))


def mode_scene(text, mode):
    return moltenlib.set_params(text, 'Integrator "path"', {"string volumemode": f'"{mode}"'})


def finish_twin_axes(fig, ax, ax2, xlabel, title):
    """Log–log left axis, one legend for both axes."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.grid(True, which="both", alpha=0.3)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()


def render_both_modes(args, work, text, spp, ref_spp, aovs=False):
    """VolumeLight mode at `spp` and reference mode at `ref_spp`: {mode: (image, names, stats)}."""
    out = {}
    for mode, n, seed in (("light", spp, 1), ("reference", ref_spp, 2)):
        path = os.path.join(work, f"{mode}.pbrt")
        moltenlib.write_text(path, mode_scene(text, mode))
        exr = os.path.join(work, f"{mode}.exr")
        stats = chartlib.render(args.build, path, exr, n, seed, args.threads, aovs=aovs)
        out[mode] = chartlib.read_exr(args.build, exr) + (stats,)
    return out


# --- midpoint ---------------------------------------------------------------------------------

def midpoint(args, work):
    cmd = [moltenlib.tool(args.build, "midpoint_stability")] + (["--quick"] if args.quick else [])
    text = moltenlib.run(cmd)
    rows = list(csv.DictReader(io.StringIO(text)))
    fig, ax = plt.subplots(figsize=(7.5, 5.2))
    for key in dict.fromkeys((r["field"], r["period_voxels"]) for r in rows):
        sel = [r for r in rows if (r["field"], r["period_voxels"]) == key]
        label = f"wave, {key[1]} voxels long" if key[0] == "wave" else "white noise"
        ax.plot([float(r["steps_per_cell"]) for r in sel], [max(float(r["rel_error"]), 1e-9) for r in sel],
                "o-" if key[0] == "wave" else "k*-", label=label, markersize=4)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("midpoint steps per dual cell crossed")
    ax.set_ylabel("mean relative error against exact")
    ax.axvline(1, color="grey", lw=0.8, ls="--")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"Midpoint line integrals on fields of rising frequency "
                 f"({float(rows[0]['cells_per_segment']):.0f} dual cells per chord)", fontsize=10)
    fig.tight_layout()
    columns = list(rows[0].keys())
    return rows, columns, fig, midpoint_summary(rows)


def midpoint_summary(rows):
    lines = []
    for key in dict.fromkeys((r["field"], r["period_voxels"]) for r in rows):
        sel = [r for r in rows if (r["field"], r["period_voxels"]) == key]
        first = next((r for r in sel if float(r["rel_error"]) < 1e-3), None)
        name = f"wave {key[1]} voxels" if key[0] == "wave" else "white noise"
        lines.append(f"- {name}: error < 0.1% from {first['steps']} steps "
                     f"({float(first['steps_per_cell']):.2g} per cell)" if first else
                     f"- {name}: error ≥ 0.1% up to {sel[-1]['steps']} steps")
    return "\n".join(lines)


# --- power ------------------------------------------------------------------------------------

def power(args, work):
    contrasts = [0, 1, 2, 3] if args.quick else [0, 1, 2, 3, 4]
    samples = [1, 4, 16] if args.quick else [1, 4, 16, 64, 256]
    truth_samples = 64 if args.quick else 1024
    size = (32, 24) if args.quick else (80, 60)
    spp, ref_spp = (2, 8) if args.quick else (16, 128)
    v, f = chartlib.uv_sphere(200 if args.quick else 1000)
    shape = chartlib.trianglemesh(v, f)
    rng = np.random.default_rng(5)
    rows = []
    for sigma in contrasts:
        # Log-normal white noise, mean 1: exp(σ·g − σ²/2), one independent g per voxel.
        vdb = os.path.join(work, f"noise_{sigma}.vdb")
        chartlib.emission_vdb(vdb, 8 if args.quick else 24,
                              lambda x, y, z: np.exp(sigma * rng.standard_normal(x.shape) - sigma ** 2 / 2))
        base = scene_text((0, 1.6, -3.6), 40, size, vdb, shape, floor=True)
        base = moltenlib.set_params(base, 'Integrator "path"', {"string lightsampler": f'"{args.light_sampler}"'})

        # The power estimate integrates exactly whatever the light's integration; the renders
        # use exact integrals, and the default (stratified 4) beside them for the image panel.
        def with_samples(n, integration="exact"):
            path = os.path.join(work, f"power_{sigma}_{n}_{integration}.pbrt")
            moltenlib.write_text(path, moltenlib.set_params(
                base, 'AreaLightSource "volume"',
                {"integer powersamples": f"[{n}]", "string integration": f'"{integration}"'}))
            return path

        truth_scene = with_samples(truth_samples)
        ref_exr = os.path.join(work, "power_ref.exr")
        truth = chartlib.render(args.build, truth_scene, ref_exr, ref_spp, 999, args.threads)
        truth = truth["volume_light_power"]
        reference = chartlib.rgb(*chartlib.read_exr(args.build, ref_exr))
        for n, integration in itertools.product(samples, ["exact", "stratified"]):
            exr = os.path.join(work, "power.exr")
            stats = chartlib.render(args.build, with_samples(n, integration), exr, spp, 1 + n,
                                    args.threads)
            image = chartlib.rgb(*chartlib.read_exr(args.build, exr))
            everything = np.ones(image.shape[:2], bool)
            rows.append({"contrast_sigma": sigma, "powersamples": n, "integration": integration,
                         "total_power": stats["volume_light_power"], "reference_total_power": truth,
                         "power_rel_error": abs(stats["volume_light_power"] - truth) / truth,
                         "reported_rel_stderr": stats["volume_light_power_relative_stderr"],
                         "faces": len(f), "spp": spp,
                         "image_rel_rmse": relative_rmse(image, reference, everything),
                         "nonfinite_samples": stats["nonfinite_samples"]})
            print(f"power: σ {sigma}, {n} samples, {integration}: power error "
                  f"{rows[-1]['power_rel_error']:.2e}, image relRMSE {rows[-1]['image_rel_rmse']:.3f}",
                  file=sys.stderr)
    fig, axes = plt.subplots(1, 2, figsize=(12.5, 5))
    for sigma in contrasts:
        sel = [r for r in rows if r["contrast_sigma"] == sigma and r["integration"] == "exact"]
        strat = [r for r in rows if r["contrast_sigma"] == sigma and r["integration"] == "stratified"]
        x = [r["powersamples"] for r in sel]
        line, = axes[0].plot(x, [max(r["power_rel_error"], 1e-7) for r in sel], "o-", label=f"σ = {sigma}")
        axes[0].plot(x, [r["reported_rel_stderr"] or np.nan for r in sel], ":", color=line.get_color())
        axes[1].plot(x, [r["image_rel_rmse"] for r in sel], "o-", color=line.get_color(),
                     label=f"σ = {sigma}")
        axes[1].plot(x, [r["image_rel_rmse"] for r in strat], "x--", color=line.get_color())
    axes[0].set_ylabel(f"relative error of the total power (vs {truth_samples} samples);\n"
                       "dotted: the standard error molten-render reports")
    axes[1].set_ylabel(f"image RMSE / mean, {spp} spp, vs {ref_spp} spp at {truth_samples} samples;\n"
                       "solid: exact integration, dashed: the default stratified 4")
    for ax in axes:
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("powersamples per face")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8, title="noise contrast (log-normal σ)")
    fig.suptitle(f"Per-face power estimation on white-noise emission of rising contrast "
                 f"({len(f)} faces, lightsampler {args.light_sampler})", fontsize=10)
    fig.tight_layout()
    worst = max(rows, key=lambda r: r["power_rel_error"])
    summary = (f"- largest total-power error: {worst['power_rel_error']:.1e} at σ {worst['contrast_sigma']}, "
               f"{worst['powersamples']} samples; image relRMSE at σ {contrasts[-1]}: " +
               ", ".join(f"{r['powersamples']} {r['integration']}: {r['image_rel_rmse']:.3f}"
                         for r in rows if r["contrast_sigma"] == contrasts[-1]))
    return rows, list(rows[0].keys()), fig, summary


# --- grazing ----------------------------------------------------------------------------------

def grazing(args, work):
    angles = [45, 10, 2, 0.5] if args.quick else [60, 20, 8, 3, 1, 0.3, 0.1]
    size = (32, 24) if args.quick else (96, 72)
    spp, ref_spp = (4, 16) if args.quick else (16, 128)
    vdb = os.path.join(work, "uniform.vdb")
    chartlib.emission_vdb(vdb, 4 if args.quick else 16, lambda x, y, z: np.ones_like(x))
    rows = []
    for angle in angles:
        a = np.radians(angle)
        # Looking at the slab's centre from 4 units away, `angle` above its top face's plane
        # (through the top face at y = 0.25 so that low angles graze it, not its rim).
        eye = (0, 0.25 + 4 * np.sin(a), -4 * np.cos(a))
        text = scene_text(eye, 30, size, vdb, SLAB, target=(0, 0.25, 0))
        images = render_both_modes(args, work, text, spp, ref_spp, aovs=True)
        counts = images["light"][2]["nonfinite_samples"] + images["reference"][2]["nonfinite_samples"]
        glass = np.all(np.abs(np.stack([chartlib.channel(*images["reference"][:2], f"albedo.{c}")
                                        for c in "RGB"], -1) - 1) < 0.02, -1)
        light, ref = chartlib.rgb(*images["light"][:2]), chartlib.rgb(*images["reference"][:2])
        rows.append({"view_angle_degrees": angle, "glass_pixels": int(glass.sum()),
                     "nonfinite_samples": counts, "spp_light": spp, "spp_reference": ref_spp,
                     "rel_rmse_light_vs_reference": relative_rmse(light, ref, glass) if glass.any() else 0,
                     "mean_glass_light": float(light[glass].mean()) if glass.any() else 0,
                     "mean_glass_reference": float(ref[glass].mean()) if glass.any() else 0})
        print(f"grazing: {angle}°: {rows[-1]['glass_pixels']} glass px, {counts} NaN/Inf, "
              f"relRMSE {rows[-1]['rel_rmse_light_vs_reference']:.3f}", file=sys.stderr)
    fig, ax = plt.subplots(figsize=(7.5, 5))
    x = [r["view_angle_degrees"] for r in rows]
    ax.plot(x, [r["rel_rmse_light_vs_reference"] for r in rows], "o-",
            label=f"RMSE / mean, VolumeLight {spp} spp vs reference mode {ref_spp} spp (glass)")
    ax.plot(x, [abs(r["mean_glass_light"] / r["mean_glass_reference"] - 1) if r["mean_glass_reference"] else 0
                for r in rows], "s--", label="|mean ratio − 1| on the glass")
    ax2 = ax.twinx()
    ax2.bar(x, [r["nonfinite_samples"] for r in rows], width=[0.2 * v for v in x], color="red", alpha=0.4,
            label="NaN/Inf samples (right axis)")
    ax2.set_ylim(0, max(1, max(r["nonfinite_samples"] for r in rows)) * 1.2)
    ax2.set_ylabel("NaN/Inf samples (both renders)")
    finish_twin_axes(fig, ax, ax2, "view angle above the slab's top face [degrees]",
                     "Grazing views of a glowing glass slab")
    summary = (f"- NaN/Inf samples over all angles: {sum(r['nonfinite_samples'] for r in rows)}; "
               "relRMSE by angle: " + ", ".join(f"{r['view_angle_degrees']}°: {r['rel_rmse_light_vs_reference']:.3f}"
                                               for r in rows))
    return rows, list(rows[0].keys()), fig, summary


# --- openmesh ---------------------------------------------------------------------------------

def openmesh(args, work):
    holes = [0, 20, 60] if args.quick else [0, 10, 20, 40, 60, 90]
    size = (32, 24) if args.quick else (96, 72)
    spp, ref_spp = (4, 16) if args.quick else (16, 128)
    vdb = os.path.join(work, "uniform.vdb")
    chartlib.emission_vdb(vdb, 4 if args.quick else 16, lambda x, y, z: np.ones_like(x))
    v, f = chartlib.uv_sphere(200 if args.quick else 1000)
    rows = []
    for hole in holes:
        # Remove the faces within `hole` degrees of the +z pole, the far side from the camera:
        # interior rays refracted in through the front leave through the hole.
        centre_z = v[f].mean(axis=1)[:, 2]
        keep = centre_z < np.cos(np.radians(hole)) if hole > 0 else np.ones(len(f), bool)
        text = scene_text((0, 0.8, -3.6), 40, size, vdb, chartlib.trianglemesh(v, f[keep]))
        result = render_both_modes(args, work, text, spp, ref_spp)
        light, ref = chartlib.rgb(*result["light"][:2]), chartlib.rgb(*result["reference"][:2])
        everything = np.ones(light.shape[:2], bool)
        stats = result["light"][2]
        rows.append({"hole_degrees": hole, "faces_removed": int((~keep).sum()), "faces": len(f),
                     "interior_escapes_light": stats["interior_escapes"],
                     "interior_escapes_reference": result["reference"][2]["interior_escapes"],
                     "rays_light": stats["rays"]["total"],
                     "nonfinite_samples": stats["nonfinite_samples"] + result["reference"][2]["nonfinite_samples"],
                     "rel_rmse_light_vs_reference": relative_rmse(light, ref, everything),
                     "mean_ratio_light_over_reference": float(light.mean() / max(ref.mean(), 1e-30))})
        print(f"openmesh: hole {hole}°: {rows[-1]['interior_escapes_light']} escapes, "
              f"relRMSE {rows[-1]['rel_rmse_light_vs_reference']:.3f}", file=sys.stderr)
    fig, ax = plt.subplots(figsize=(7.5, 5))
    x = [max(r["hole_degrees"], 1) for r in rows]
    ax.plot(x, [r["rel_rmse_light_vs_reference"] for r in rows], "o-",
            label=f"RMSE / mean, VolumeLight {spp} spp vs reference mode {ref_spp} spp")
    ax.plot(x, [abs(r["mean_ratio_light_over_reference"] - 1) for r in rows], "s--",
            label="|mean ratio − 1|")
    ax2 = ax.twinx()
    ax2.plot(x, [r["interior_escapes_light"] / r["rays_light"] for r in rows], "r^:",
             label="interior escapes per ray, VolumeLight mode (right axis)")
    ax2.set_ylabel("interior escapes per ray")
    finish_twin_axes(fig, ax, ax2, "hole around the far pole [degrees] (1 = closed)",
                     "An open glass mesh: escaping interior rays and the error they cause")
    summary = "- " + "; ".join(f"hole {r['hole_degrees']}°: {r['interior_escapes_light']} escapes, relRMSE "
                               f"{r['rel_rmse_light_vs_reference']:.3f}, mean ratio "
                               f"{r['mean_ratio_light_over_reference']:.3f}" for r in rows)
    return rows, list(rows[0].keys()), fig, summary


CHARTS = {"midpoint": midpoint, "power": power, "grazing": grazing, "openmesh": openmesh}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("chart", choices=list(CHARTS) + ["all"])
    p.add_argument("--quick", action="store_true", help="toy settings (tiny images, few samples): CI")
    moltenlib.add_build_option(p)
    p.add_argument("--out-dir", default=os.path.join(moltenlib.ROOT, "docs/charts"))
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--light-sampler", default="power", choices=["power", "bvh", "uniform"],
                   help="for the power chart (default power: it uses the estimates directly)")
    args = p.parse_args()
    args.build = moltenlib.find_build(args.build, ["render", "exr2npy", "midpoint_stability"])
    suffix = "_quick" if args.quick else ""
    for name in CHARTS if args.chart == "all" else [args.chart]:
        work = tempfile.mkdtemp(prefix=f"molten-stability-{name}-")
        try:
            rows, columns, fig, summary = CHARTS[name](args, work)
        finally:
            shutil.rmtree(work, ignore_errors=True)
        csv_path = os.path.join(args.out_dir, f"stability_{name}{suffix}.csv")
        png_path = os.path.join(args.out_dir, f"stability_{name}{suffix}.png")
        moltenlib.write_rows(csv_path, rows, columns)
        moltenlib.save_figure(fig, png_path)
        plt.close(fig)
        print(f"### stability: {name}\n{summary}\n")
        print(f"wrote {csv_path} and {png_path}", file=sys.stderr)


if __name__ == "__main__":
    main()
