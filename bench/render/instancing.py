#!/usr/bin/python3
"""Memory and time of object instances (docs/BENCHMARKS.md, "Object instances"): a scene of N
ObjectInstances of one ~100K-triangle PLY sphere (bench/render/make_sphere_ply.py), each rotated
and scaled, on a grid under a distant light, rendered small by one or more molten-render
binaries. For each binary and N: peak RSS (/usr/bin/time -v, "Maximum resident set size"), the
--stats figures (peak_memory_mib, the geometry memory estimate, stored and instanced triangles,
parse, BVH and render seconds) and wall and CPU time of the whole run.

Usage (from the repository root):
    /usr/bin/python3 bench/render/instancing.py --render NAME=PATH [--render NAME=PATH ...] \\
        [--instances 1 10 100 1000] [--triangles 100000] [--resolution 160 120] [--spp 4]

e.g. --render main=../main/build/ci/apps/render/molten-render (which flattens the instances into
world-space copies) --render instanced=build/ci/apps/render/molten-render. --spell-out writes
the copies into the scene instead of ObjectInstance lines (the flattened scene for any binary).
--max-triangles skips the runs of a binary named in --flatten-names whose flattened triangles
would pass it (a flattening binary needs about 150 bytes a triangle; keep a shared machine's
memory safe). Prints a Markdown table.
"""

import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import moltenlib  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))

HEADER = """# bench/render/instancing.py: {n} instances of a {triangles}-triangle sphere
LookAt {eye} {eye_height} {eye_back}  {centre} 0 {centre}  0 1 0
Camera "perspective" "float fov" 50
Film "rgb" "integer xresolution" {width} "integer yresolution" {height}
Sampler "zsobol" "integer pixelsamples" {spp}
Integrator "path" "integer maxdepth" 3
WorldBegin
LightSource "distant" "point3 from" [1 3 -2] "point3 to" [0 0 0] "rgb L" [2 2 2]
LightSource "infinite" "rgb L" [0.2 0.2 0.25]
Material "diffuse" "rgb reflectance" [0.5 0.5 0.5]
Shape "trianglemesh" "point3 P" [-1000 -1 -1000  1000 -1 -1000  1000 -1 1000  -1000 -1 1000]
  "integer indices" [0 1 2 0 2 3]
"""

OBJECT = """ObjectBegin "ball"
  Material "coateddiffuse" "rgb reflectance" [0.6 0.3 0.2] "float roughness" 0.1
  Shape "plymesh" "string filename" "sphere.ply"
ObjectEnd
"""


def placements(n):
    """n transformations on a square grid 2.5 apart, each with its own rotation and scale."""
    side = math.ceil(math.sqrt(n))
    for i in range(n):
        x, z = 2.5 * (i % side), 2.5 * (i // side)
        angle, scale = (37 * i) % 360, 0.8 + 0.4 * ((i * 0.618034) % 1)
        yield (f"Translate {x} 0 {z}\nRotate {angle} 0.3 1 0.2\n"
               f"Scale {scale:.4f} {scale:.4f} {scale:.4f}\n")


def scene_text(n, triangles, width, height, spp, spell_out):
    side = math.ceil(math.sqrt(n))
    centre = 2.5 * (side - 1) / 2
    text = HEADER.format(n=n, triangles=triangles, width=width, height=height, spp=spp,
                         centre=centre, eye=centre, eye_height=1.5 + 1.6 * centre,
                         eye_back=-3 - 0.9 * centre)
    if not spell_out:
        text += OBJECT
    for placement in placements(n):
        text += "AttributeBegin\n" + placement
        if spell_out:
            text += ('Material "coateddiffuse" "rgb reflectance" [0.6 0.3 0.2] '
                     '"float roughness" 0.1\nShape "plymesh" "string filename" "sphere.ply"\n')
        else:
            text += 'ObjectInstance "ball"\n'
        text += "AttributeEnd\n"
    return text


def measure(binary, scene, out):
    """One molten-render run under /usr/bin/time -v: its figures, or None if it failed."""
    stats = os.path.join(out, "stats.json")
    cmd = ["/usr/bin/time", "-v", binary, scene, "--outfile", os.path.join(out, "image.exr"),
           "--stats", stats, "--quiet"]
    proc, wall, cpu = moltenlib.run_timed(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        print(f"failed ({proc.returncode}): {' '.join(cmd)}\n{proc.stderr[-2000:]}",
              file=sys.stderr)
        return None
    rss_kib = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr).group(1))
    with open(stats) as f:
        s = json.load(f)
    phases = s["phases_seconds"]
    return {"rss_mib": rss_kib / 1024, "peak_memory_mib": s["peak_memory_mib"],
            "geometry_estimate_mib": s["memory_estimate_mib"]["geometry"],
            "triangles": s["triangles"], "instanced_triangles": s.get("instanced_triangles"),
            "parse": phases["parse"], "bvh": phases["bvh_build"], "render": phases["render"],
            "render_cpu": s["render_cpu_seconds"], "wall": wall, "cpu": cpu}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--render", action="append", required=True, metavar="NAME=PATH",
                   help="a molten-render binary to measure, with the name the table shows")
    p.add_argument("--instances", type=int, nargs="+", default=[1, 10, 100, 1000])
    p.add_argument("--triangles", type=int, default=100000)
    p.add_argument("--resolution", type=int, nargs=2, default=[160, 120])
    p.add_argument("--spp", type=int, default=4)
    p.add_argument("--spell-out", action="store_true",
                   help="write a copy of the shape per instance instead of ObjectInstance lines")
    p.add_argument("--flatten-names", nargs="*", default=[],
                   help="binaries (by NAME) that flatten instances into copies")
    p.add_argument("--max-triangles", type=float, default=float("inf"),
                   help="skip the runs of flattening binaries above this many triangles")
    args = p.parse_args()
    binaries = [r.split("=", 1) for r in args.render]
    with tempfile.TemporaryDirectory() as out:
        moltenlib.run(["/usr/bin/python3", os.path.join(HERE, "make_sphere_ply.py"),
                       os.path.join(out, "sphere.ply"), str(args.triangles)])
        print("| binary | instances | triangles stored | instanced triangles | peak RSS MiB | "
              "--stats peak MiB | geometry estimate MiB | parse s | BVH s | render s (CPU s) |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for n in args.instances:
            scene = os.path.join(out, f"instances{n}.pbrt")
            moltenlib.write_text(scene, scene_text(n, args.triangles, *args.resolution, args.spp,
                                                   args.spell_out))
            for name, binary in binaries:
                flattens = args.spell_out or name in args.flatten_names
                if flattens and n * args.triangles > args.max_triangles:
                    print(f"| {name} | {n} | skipped: over --max-triangles | | | | | | | |")
                    continue
                r = measure(binary, scene, out)
                if r is None:
                    print(f"| {name} | {n} | failed | | | | | | | |")
                    continue
                traced = r["instanced_triangles"]
                print(f"| {name} | {n} | {r['triangles']:,} | "
                      f"{'-' if traced is None else f'{traced:,}'} | {r['rss_mib']:.0f} | "
                      f"{r['peak_memory_mib']:.0f} | {r['geometry_estimate_mib']:.0f} | "
                      f"{r['parse']:.2f} | {r['bvh']:.2f} | {r['render']:.2f} "
                      f"({r['render_cpu']:.2f}) |", flush=True)


if __name__ == "__main__":
    main()
