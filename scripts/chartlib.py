"""What the render chart scripts share: finding the molten executables, writing scene variants by
text substitution, running molten-render with --stats, reading its EXR as numpy, error metrics.

Used by scripts/speed_accuracy_chart.py, scripts/stability_charts.py and bench/render/small_ball.py
(system /usr/bin/python3).
"""

import csv
import json
import os
import re
import subprocess
import sys

import numpy as np

from line_integrals_chart import write_atomically

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# Where each executable sits inside a build directory.
EXECUTABLES = {
    "render": "apps/render/molten-render",
    "snail": "apps/snail/molten-snail",
    "voxelize": "apps/voxelize/molten-voxelize",
    "exr2npy": "bench/charts/molten-exr2npy",
    "midpoint_stability": "bench/grid/bench_midpoint_stability",
}


def default_build_dir():
    """build/release if it has molten-render, else build/ci."""
    for preset in ("release", "ci"):
        d = os.path.join(ROOT, "build", preset)
        if os.path.exists(os.path.join(d, EXECUTABLES["render"])):
            return d
    return os.path.join(ROOT, "build", "release")


def tool(build_dir, name):
    path = os.path.join(build_dir, EXECUTABLES[name])
    if not os.path.exists(path):
        sys.exit(f"{path}: no such file; build it first: cmake --preset release && "
                 f"cmake --build --preset release --target {os.path.basename(path)}")
    return path


def run(cmd, **kwargs):
    """Runs a command, failing loudly with its stderr."""
    p = subprocess.run(cmd, capture_output=True, text=True, **kwargs)
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr}")
    return p.stdout


# A parameter value in pbrt syntax: [ ... ], "string" or a bare number/bool.
_VALUE = r'(?:\[[^\]]*\]|"[^"]*"|[^\s\]"\[]+)'


def set_params(text, directive, params):
    """Every `directive` (e.g. 'AreaLightSource "volume"', 'Integrator "path"') gets `params`
    ({'string integration': '"midpoint"', ...}); earlier values of those parameters anywhere in
    the text are removed (their names are specific to these directives)."""
    for name in params:
        text = re.sub(r'"' + re.escape(name) + r'"\s*' + _VALUE, "", text)
    added = " ".join(f'"{name}" {value}' for name, value in params.items())
    text, count = re.subn(re.escape(directive), lambda m: m.group(0) + " " + added, text)
    if count == 0:
        sys.exit(f"the scene has no {directive} line to set {added} on")
    return text


def set_resolution(text, width, height):
    return set_params(text, 'Film "rgb"', {"integer xresolution": f"[{width}]",
                                           "integer yresolution": f"[{height}]"})


def resolve_files(text, search_dirs):
    """Relative "string filename" values that exist in one of `search_dirs` become absolute, so
    a variant written elsewhere finds the scene's meshes, grids and textures."""
    def absolute(m):
        name = m.group(2)
        if not os.path.isabs(name):
            for d in search_dirs:
                if os.path.exists(os.path.join(d, name)):
                    return m.group(1) + '"' + os.path.abspath(os.path.join(d, name)) + '"'
        return m.group(0)
    return re.sub(r'("string filename"\s*\[?\s*)"([^"]*)"', absolute, text)


def write_text(path, text):
    def write(tmp):
        with open(tmp, "w") as f:
            f.write(text)
    write_atomically(path, write)


def render(build_dir, scene, exr, spp, seed, threads, aovs=False, light_cache=None):
    """Renders `scene` into `exr`; returns the --stats dictionary, with 'cpu_seconds' set to the
    CPU time of the render phase (all threads; less sensitive to other jobs than wall time).
    `light_cache`: molten-render's --light-cache file (the per-face power, estimated once)."""
    stats_file = exr + ".stats.json"
    cmd = [tool(build_dir, "render"), scene, "--outfile", exr, "--spp", str(spp), "--seed", str(seed),
           "--nthreads", str(threads), "--quiet", "--stats", stats_file]
    if aovs:
        cmd.append("--aovs")
    if light_cache:
        cmd += ["--light-cache", light_cache]
    run(cmd)
    with open(stats_file) as f:
        stats = json.load(f)
    if "render_cpu_seconds" not in stats:
        sys.exit(f"{stats_file}: no render_cpu_seconds; this molten-render is older than the charts")
    stats["cpu_seconds"] = stats["render_cpu_seconds"]
    return stats


def read_exr(build_dir, exr):
    """The image as float32 (height, width, channels) and its channel names."""
    npy = exr + ".npy"
    names = run([tool(build_dir, "exr2npy"), exr, npy]).split()
    image = np.load(npy)
    os.unlink(npy)
    return image, names


def rgb(image, names):
    return image[..., [names.index(c) for c in ("R", "G", "B")]].astype(np.float64)


def channel(image, names, name):
    return image[..., names.index(name)].astype(np.float64)


def mse(a, b, mask=None):
    """Mean over pixels (inside `mask`) and R, G, B of the squared difference."""
    d = (a - b) ** 2
    return float(d[mask].mean() if mask is not None else d.mean())


def write_rows(path, rows, columns):
    def write(tmp):
        with open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
            w.writeheader()
            w.writerows(rows)
    write_atomically(path, write)


def save_figure(fig, path):
    write_atomically(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))


def uv_sphere(triangles):
    """A closed UV sphere of radius 1 with about `triangles` faces, oriented outward as pbrt-v4
    orients triangles (normal (p1 − p0) × (p2 − p0)): vertices (n, 3), faces (m, 3)."""
    rings = max(2, int(np.sqrt(triangles / 4)))
    slices = 2 * rings
    theta = np.linspace(0, np.pi, rings + 1)
    phi = np.linspace(0, 2 * np.pi, slices, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    v = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(rings), np.arange(slices), indexing="ij")
    a = (i * slices + j).ravel()
    b = (i * slices + (j + 1) % slices).ravel()
    c, d = a + slices, b + slices
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([b, d, c], 1)])
    # The pole rows are points: drop their zero-area triangles.
    area = np.linalg.norm(np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]]), axis=1)
    keep = area > 1e-9
    return v, faces[keep]


def trianglemesh(vertices, faces):
    """A pbrt Shape "trianglemesh" line with smooth normals of a unit sphere (N = P)."""
    def numbers(a, fmt):
        return " ".join(fmt % x for x in np.asarray(a).ravel())
    return ('Shape "trianglemesh" "point3 P" [' + numbers(vertices, "%.6f") + '] "normal N" [' +
            numbers(vertices, "%.6f") + '] "integer indices" [' + numbers(faces, "%d") + "]\n")


def emission_vdb(path, voxels_per_unit, value):
    """A float "emission" grid over [-1.1, 1.1]^3 (object space of a unit sphere) with
    e = value(x, y, z) at the voxel centres (numpy arrays in, array out)."""
    import pyopenvdb as vdb
    n = int(np.ceil(1.1 * voxels_per_unit))
    ijk = np.arange(-n, n + 1)
    x, y, z = np.meshgrid(ijk / voxels_per_unit, ijk / voxels_per_unit, ijk / voxels_per_unit,
                          indexing="ij")
    grid = vdb.FloatGrid(0.0)
    grid.name = "emission"
    grid.transform = vdb.createLinearTransform(1.0 / voxels_per_unit)
    grid.copyFromArray(np.ascontiguousarray(value(x, y, z), dtype=np.float32), ijk=(-n, -n, -n))
    vdb.write(path, [grid])
