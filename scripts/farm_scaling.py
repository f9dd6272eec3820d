#!/usr/bin/python3
"""Measures what a farm render of the hero frame costs on this machine and models it for 1-256
nodes (docs/SCALING.md).

  farm_scaling.py measure [--out DIR] [--spp-sample K] [--merge-parts 2,8,32]
      renders the snail at the hero resolution: the per-task set-up with and without the light
      cache, K samples per pixel of the whole frame (the per-sample cost), and merges of N
      partial frames; writes DIR/measurements.json (default out/scaling)
  farm_scaling.py tilecost FARM_DIR
      adds the per-tile cost (rays) of a molten-farm --tiles run of DIR/tilecost.pbrt (written
      by measure: the same scene at 720x480) to the measurements
  farm_scaling.py model [--measurements FILE] [--spp 1024] [--cores 2] [--csv F] [--png F]
      predicts wall time and efficiency for 1-256 nodes from the measurements; writes the CSV
      and the chart (default docs/charts/scaling.csv and .png)

CPU time (user + system, from getrusage of the child processes) is what the model uses: this
machine is shared with other jobs, so wall time here overstates a dedicated node's.
"""

import argparse
import json
import os
import shutil
from pathlib import Path

import moltenlib

ROOT = Path(moltenlib.ROOT)


def run(cmd):
    """Runs cmd; returns (wall seconds, CPU seconds of the child)."""
    _, wall, cpu = moltenlib.run_timed(cmd, check=True)
    return wall, cpu


def hero_scene(out, given):
    """`given`, else data/scenes/snail.pbrt, copied into `out` with its textures and the snail of
    scripts/run-default.sh (out/snail/)."""
    out.mkdir(parents=True, exist_ok=True)
    source = Path(given) if given else ROOT / "data" / "scenes" / "snail.pbrt"
    if not source.is_file():
        moltenlib.fail(f"{source}: no such scene")
    text = source.read_text()
    if (source.parent / "textures").is_dir():
        shutil.copytree(source.parent / "textures", out / "textures", dirs_exist_ok=True)
    scene = out / "hero.pbrt"
    moltenlib.write_text(scene, text)
    # A quarter-resolution copy for the tile cost map (molten-farm --tiles 8x8, then tilecost).
    moltenlib.write_text(out / "tilecost.pbrt", moltenlib.set_resolution(text, 720, 480, source))
    for f in ("snail.ply", "snail_emission.vdb"):
        if not (out / f).exists():
            src = ROOT / "out" / "snail" / f
            if not src.exists():
                moltenlib.fail(f"{src} is missing: run scripts/run-default.sh first")
            shutil.copy(src, out / f)
    return scene, source


def measure(args):
    out = Path(args.out).resolve()
    build = moltenlib.find_build(needs=["render", "imgtool"])
    render, imgtool = moltenlib.tool_path(build, "render"), moltenlib.tool_path(build, "imgtool")
    scene, source = hero_scene(out, args.scene)
    cache = out / "light.cache"
    m = {"scene": str(source), "machine_cores": os.cpu_count(),
         "load_average_at_start": os.getloadavg()[0]}

    def stats(path):
        return json.loads(Path(path).read_text())

    # Set-up without the cache: what the set-up job (or every task, without a cache) pays.
    w, c = run([render, str(scene), "--setup-only", "--light-cache", str(cache), "--quiet",
                "--stats", str(out / "setup.json")])
    m["setup_uncached"] = {"wall": w, "cpu": c, "phases": stats(out / "setup.json")}
    # A task's set-up with the cache: the smallest render (one pixel, one sample) reading it.
    w, c = run([render, str(scene), "--light-cache", str(cache), "--quiet", "--spp", "1",
                "--cropwindow", "0.5", "0.5004", "0.5", "0.5006", "--outfile",
                str(out / "pixel.exr"), "--stats", str(out / "pixel.json")])
    m["setup_cached"] = {"wall": w, "cpu": c, "phases": stats(out / "pixel.json")}
    # The per-sample cost: K samples per pixel of the whole frame.
    k = args.spp_sample
    w, c = run([render, str(scene), "--light-cache", str(cache), "--quiet", "--spp", "1024",
                "--spp-range", f"0:{k}", "--outfile", str(out / "part.exr"), "--stats",
                str(out / "part.json")])
    part = stats(out / "part.json")
    m["frame_samples"] = {"spp": k, "wall": w, "cpu": c, "phases": part,
                          "render_cpu": c - m["setup_cached"]["cpu"],
                          "exr_bytes": (out / "part.exr").stat().st_size}
    # Merges of N partial frames (copies of the one above: the same decoding work per part).
    merges = []
    for n in [int(v) for v in args.merge_parts.split(",")]:
        parts = []
        for i in range(n):
            p = out / f"copy-{i:03d}.exr"
            if not p.exists():
                shutil.copy(out / "part.exr", p)
            parts.append(str(p))
        w, c = run([imgtool, "merge", "-o", str(out / "merged.exr")] + parts)
        merges.append({"parts": n, "wall": w, "cpu": c})
        print(f"merge of {n} parts: {w:.2f} s wall, {c:.2f} s CPU", flush=True)
    m["merges"] = merges
    for p in out.glob("copy-*.exr"):
        p.unlink()
    moltenlib.write_json(out / "measurements.json", m)
    print(json.dumps({key: (v if key == "merges" else {"wall": v.get("wall"), "cpu": v.get("cpu")})
                      for key, v in m.items() if isinstance(v, (dict, list))}, indent=1))


def tilecost(args):
    """Adds the per-tile cost (rays traced) of a `molten-farm --tiles AxB` run to the measurements."""
    farm = Path(args.farm_dir)
    plan = json.loads((farm / "plan.json").read_text())
    tx, ty = plan["tiles"]
    rays = [[0] * tx for _ in range(ty)]
    for k, part in enumerate(plan["parts"]):
        stats = json.loads((farm / part["stats"]).read_text())
        rays[(k // plan["tasks"]) // tx][(k // plan["tasks"]) % tx] += stats["rays"]["total"]
    m = json.loads(Path(args.measurements).read_text())
    m["tile_rays"] = {"scene": plan["scene"], "spp": plan["spp"], "tiles": [tx, ty],
                      "rays": rays}
    moltenlib.write_json(args.measurements, m)
    print(f"tile cost map {tx}x{ty} added to {args.measurements}")


def imbalance(rays, ax, ay):
    """Worst over mean tile cost when the measured grid of tile costs is merged into ax x ay."""
    ty, tx = len(rays), len(rays[0])
    fx, fy = tx // ax, ty // ay
    costs = [sum(rays[y][x] for y in range(j * fy, (j + 1) * fy) for x in range(i * fx, (i + 1) * fx))
             for j in range(ay) for i in range(ax)]
    return max(costs) / (sum(costs) / len(costs))


def fit_line(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx else 0.0
    return my - b * mx, b


def model(args):
    m = json.loads(Path(args.measurements).read_text())
    cores = args.cores
    # One part per node, on all its cores. CPU seconds / cores is a dedicated node's wall time
    # for work that runs in parallel (rendering, the power estimate of the set-up job); a
    # task's set-up with the cache is mostly serial (PLY and grid reading), so it counts whole.
    setup_job = m["setup_uncached"]["cpu"] / cores
    task_fixed = m["setup_cached"]["cpu"]
    sample_cpu = m["frame_samples"]["render_cpu"] / m["frame_samples"]["spp"]
    merge0, merge_per_part = fit_line([r["parts"] for r in m["merges"]],
                                      [r["cpu"] for r in m["merges"]])
    dispatch = args.dispatch

    def predict(nodes):
        """Wall-time parts for one frame on `nodes` nodes, one part per node (NaN when there are
        more nodes than samples per pixel: molten-farm refuses empty sample ranges)."""
        if nodes > args.spp:
            nan = float("nan")
            return {"nodes": nodes, "spp_per_node": 0, "setup_job_s": nan, "dispatch_s": nan,
                    "task_fixed_s": nan, "render_s": nan, "merge_s": nan}
        spp_per_node = -(-args.spp // nodes)  # the largest range
        render = spp_per_node * sample_cpu / cores
        if nodes == 1:  # a plain molten-render run: its own set-up, no farm
            return {"nodes": 1, "spp_per_node": spp_per_node, "setup_job_s": setup_job,
                    "dispatch_s": 0.0, "task_fixed_s": 0.0, "render_s": render, "merge_s": 0.0}
        return {"nodes": nodes, "spp_per_node": spp_per_node, "setup_job_s": setup_job,
                "dispatch_s": 2 * dispatch, "task_fixed_s": task_fixed, "render_s": render,
                "merge_s": merge0 + merge_per_part * nodes}

    def wall(r):
        return sum(r[k] for k in ("setup_job_s", "dispatch_s", "task_fixed_s", "render_s",
                                  "merge_s"))

    tile_rays = m.get("tile_rays", {}).get("rays")

    def layouts(limit):
        """Tilings 1x1, 2x1, 2x2, 4x2 ... up to the measured grid and `limit` tiles."""
        tx, ty = len(tile_rays[0]), len(tile_rays)
        ax, ay = 1, 1
        yield ax, ay
        while ax * ay * 2 <= min(limit, tx * ty):
            if ax <= ay and ax * 2 <= tx:
                ax *= 2
            else:
                ay *= 2
            yield ax, ay

    def predict_tiled(nodes):
        """The best split of `nodes` parts into T tiles x nodes/T sample ranges: the merge reads
        nodes/T frames' worth of pixels, and the slowest tile sets the pace."""
        best = None
        for ax, ay in layouts(nodes):
            tiles = ax * ay
            ranges = nodes // tiles
            if ranges > args.spp:
                continue
            spp_per_part = -(-args.spp // ranges)
            farm = nodes > 1
            r = {"nodes": nodes, "spp_per_node": spp_per_part, "setup_job_s": setup_job,
                 "dispatch_s": 2 * dispatch if farm else 0.0,
                 "task_fixed_s": task_fixed if farm else 0.0, "tiles": f"{ax}x{ay}",
                 "ranges": ranges,
                 "render_s": spp_per_part * sample_cpu * imbalance(tile_rays, ax, ay) /
                 (tiles * cores),
                 "merge_s": merge0 + merge_per_part * ranges if farm else 0.0}
            if best is None or wall(r) < wall(best):
                best = r
        return best

    rows = [predict(n) for n in [1, 2, 4, 8, 16, 32, 64, 128, 256]]
    for r in rows:
        r["wall_s"] = wall(r)
    tiled = [predict_tiled(r["nodes"]) for r in rows] if tile_rays else []
    for r, t in zip(rows, tiled):
        t["wall_s"] = wall(t)
        r["tiled_layout"] = f'{t["tiles"]} tiles x {t["ranges"]} ranges'
        r["tiled_render_s"], r["tiled_merge_s"], r["tiled_wall_s"] = (
            t["render_s"], t["merge_s"], t["wall_s"])
    t1 = rows[0]["wall_s"]
    for r in rows:
        r["speedup"] = t1 / r["wall_s"]
        r["efficiency"] = r["speedup"] / r["nodes"]
        if tiled:
            r["tiled_efficiency"] = t1 / r["tiled_wall_s"] / r["nodes"]
    csv = Path(args.csv)
    keys = list(rows[0].keys())
    moltenlib.write_text(csv, ",".join(keys) + "\n" + "".join(
        ",".join(f"{r[k]:.4g}" if isinstance(r[k], float) else str(r[k]) for k in keys) + "\n"
        for r in rows))
    under = next((r["nodes"] for r in rows if r["wall_s"] < 60), None)
    fewest = next((n for n in range(1, args.spp + 1) if wall(predict(n)) < 60), None)
    summary = {"setup_job_s": setup_job, "task_fixed_s": task_fixed,
               "cpu_s_per_frame_sample": sample_cpu, "merge_s": [merge0, merge_per_part],
               "dispatch_s": dispatch, "first_power_of_two_under_60s": under,
               "fewest_nodes_under_60s": fewest,
               "wall_at_fewest": wall(predict(fewest)) if fewest else None,
               "best": min((wall(predict(n)), n) for n in range(1, args.spp + 1))}
    if tiled:
        summary["tiled_first_under_60s"] = next(
            (r["nodes"] for r in rows if r["tiled_wall_s"] < 60), None)
        summary["tiled_256"] = rows[-1]["tiled_wall_s"]
        summary["imbalance_by_tiles"] = {
            f"{ax}x{ay}": imbalance(tile_rays, ax, ay)
            for ax, ay in [(1, 1), (2, 1), (2, 2), (4, 2), (4, 4), (8, 4), (8, 8)]
            if ax <= len(tile_rays[0]) and ay <= len(tile_rays)}
    print(json.dumps(summary, indent=1))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = [r["nodes"] for r in rows]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    bottom = [0.0] * len(rows)
    for key, label in [("setup_job_s", "set-up job (light power, once)"),
                       ("dispatch_s", "Slurm dispatch"),
                       ("task_fixed_s", "task set-up (cache read)"),
                       ("render_s", "rendering"), ("merge_s", "merge")]:
        vals = [r[key] for r in rows]
        a.bar([str(x) for x in n], vals, bottom=bottom, label=label)
        bottom = [p + v for p, v in zip(bottom, vals)]
    a.axhline(60, color="k", ls="--", lw=1)
    a.text(len(n) - 1, 62, "1 minute", ha="right", va="bottom")
    a.set_yscale("log")
    a.set_ylim(1, None)
    a.set_xlabel(f"nodes ({cores} cores each)")
    a.set_ylabel("predicted wall time (s)")
    a.set_title(f"hero frame 2880×1920 at {args.spp} spp (bars: sample ranges only)")
    a.legend(fontsize=8)
    b.plot(n, [r["efficiency"] for r in rows], "o-", label="sample ranges only")
    if tiled:
        a.plot([str(x) for x in n], [r["tiled_wall_s"] for r in rows], "k^:",
               label="total, best tiles x ranges")
        a.legend(fontsize=8)
        b.plot(n, [r["tiled_efficiency"] for r in rows], "^:", color="k",
               label="best of tiles (up to 8x8) x sample ranges")
        b.legend(fontsize=8)
    b.set_xscale("log", base=2)
    b.set_ylim(0, 1.05)
    b.set_xlabel("nodes")
    b.set_ylabel("parallel efficiency T(1) / (n·T(n))")
    b.set_title("efficiency")
    b.grid(alpha=0.3)
    fig.tight_layout()
    moltenlib.save_figure(fig, args.png)
    print(f"wrote {csv} and {args.png}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog=__doc__.split("\n\n", 1)[1])
    sub = p.add_subparsers(dest="command", required=True)
    m = sub.add_parser("measure", help="measure on this machine")
    m.add_argument("--out", default=str(ROOT / "out" / "scaling"))
    m.add_argument("--scene", help="the hero scene (default: data/scenes/snail.pbrt)")
    m.add_argument("--spp-sample", type=int, default=2, help="samples per pixel to time")
    m.add_argument("--merge-parts", default="2,8,32", help="part counts to merge")
    m.set_defaults(run=measure)
    t = sub.add_parser("tilecost", help="add the tile cost map of a molten-farm --tiles run")
    t.add_argument("farm_dir")
    t.add_argument("--measurements", default=str(ROOT / "out" / "scaling" / "measurements.json"))
    t.set_defaults(run=tilecost)
    mo = sub.add_parser("model", help="model 1-256 nodes and chart it")
    mo.add_argument("--measurements", default=str(ROOT / "out" / "scaling" / "measurements.json"))
    mo.add_argument("--spp", type=int, default=1024)
    mo.add_argument("--cores", type=int, default=2)
    mo.add_argument("--dispatch", type=float, default=3.0,
                    help="seconds from a job's dependency being met to its start (default 3, "
                    "as on the one-node test cluster)")
    mo.add_argument("--csv", default=str(ROOT / "docs" / "charts" / "scaling.csv"))
    mo.add_argument("--png", default=str(ROOT / "docs" / "charts" / "scaling.png"))
    mo.set_defaults(run=model)
    args = p.parse_args()
    args.run(args)


if __name__ == "__main__":
    main()
