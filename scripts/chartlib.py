"""What the render chart scripts share on top of moltenlib: running molten-render with --stats,
reading its EXR as numpy, image regions, error metrics and test geometry (a UV sphere and its
emission grid).

Used by scripts/speed_accuracy_chart.py, scripts/stability_charts.py, scripts/sampler_chart.py,
bench/render/small_ball.py, bench/render/pbrt_v4_sphere.py and bench/render/glassblower.py (system
/usr/bin/python3).
"""

import contextlib
import json
import os
import tempfile

import numpy as np

import moltenlib


def add_equal_time_options(parser, quick, spp, seeds, reference_spp, reference, check_spp, check):
    """--quick, --spp, --seeds, --reference-spp and --check-spp of the equal-time comparisons
    (bench/render/small_ball.py, bench/render/pbrt_v4_sphere.py): `quick` describes the toy
    settings, `reference` and `check` name the long renders."""
    parser.add_argument("--quick", action="store_true", help=f"toy settings ({quick}): checks the script")
    parser.add_argument("--spp", type=int, default=spp, help=f"samples per pixel of the measured renders ({spp})")
    parser.add_argument("--seeds", type=int, default=seeds,
                        help=f"seeds per variant measured, MSE and time averaged ({seeds})")
    parser.add_argument("--reference-spp", type=int, default=reference_spp,
                        help=f"spp of the long {reference} render, split in two halves ({reference_spp})")
    parser.add_argument("--check-spp", type=int, default=check_spp,
                        help=f"spp of the long {check} render that checks agreement with the reference ({check_spp})")


@contextlib.contextmanager
def work_folder(keep=None):
    """The folder to render in: `keep` (a script's --keep, created if need be and left in place),
    else a temporary folder removed afterwards."""
    if keep:
        os.makedirs(keep, exist_ok=True)
        yield keep
    else:
        with tempfile.TemporaryDirectory() as tmp:
            yield tmp


def write_table(path, rows, columns):
    """The rows as a CSV file at `path` and as a Markdown table on stdout, then an empty line."""
    moltenlib.write_rows(path, rows, columns)
    print("| " + " | ".join(columns) + " |")
    print("|" + "---|" * len(columns))
    for row in rows:
        print("| " + " | ".join(str(row[c]) for c in columns) + " |")
    print()


def render(build_dir, scene, exr, spp, seed, threads, aovs=False, light_cache=None):
    """Renders `scene` into `exr`; returns the --stats dictionary, with 'cpu_seconds' set to the
    CPU time of the render phase (all threads; less sensitive to other jobs than wall time).
    `light_cache`: molten-render's --light-cache file (the per-face power, estimated once)."""
    stats_file = exr + ".stats.json"
    cmd = [moltenlib.tool(build_dir, "render"), scene, "--outfile", exr, "--spp", str(spp), "--seed", str(seed),
           "--nthreads", str(threads), "--quiet", "--stats", stats_file]
    if aovs:
        cmd.append("--aovs")
    if light_cache:
        cmd += ["--light-cache", light_cache]
    moltenlib.run(cmd)
    with open(stats_file) as f:
        stats = json.load(f)
    if "render_cpu_seconds" not in stats:
        moltenlib.fail(f"{stats_file}: no render_cpu_seconds; this molten-render is older than the charts")
    stats["cpu_seconds"] = stats["render_cpu_seconds"]
    return stats


def read_exr(build_dir, exr):
    """The image as float32 (height, width, channels) and its channel names."""
    npy = exr + ".npy"
    names = moltenlib.run([moltenlib.tool(build_dir, "exr2npy"), exr, npy]).split()
    image = np.load(npy)
    os.unlink(npy)
    return image, names


def rgb(image, names):
    return image[..., [names.index(c) for c in ("R", "G", "B")]].astype(np.float64)


def channel(image, names, name):
    return image[..., names.index(name)].astype(np.float64)


def regions_from_albedo(image, names, floor_albedo=None):
    """Pixel masks from the reference's first-hit albedo AOV: glass (albedo 1), and either the
    floor (albedo `floor_albedo`) or every other surface hit."""
    albedo = np.stack([channel(image, names, f"albedo.{c}") for c in "RGB"], axis=-1)
    glass = np.all(np.abs(albedo - 1) < 0.02, axis=-1)
    if floor_albedo is None:
        return {"glass": glass, "surfaces": np.all(albedo > 0.01, axis=-1) & ~glass}
    floor = np.all(np.abs(albedo - floor_albedo) < 0.02, axis=-1)
    return {"glass": glass, "floor": floor}


def region_mean(image, mask):
    return float(image[mask].mean())


def mean_sigma(a, b, mask):
    """Standard error of the region mean of (a + b)/2, from the per-pixel differences of the two
    independent halves (pixels taken as independent; heavy-tailed noise makes it an underestimate)."""
    deviation = ((a - b) / 2).mean(axis=-1)[mask]
    return float(np.sqrt(np.sum(deviation ** 2)) / deviation.size)


def mse(a, b, mask=None):
    """Mean over pixels (inside `mask`) and R, G, B of the squared difference."""
    d = (a - b) ** 2
    return float(d[mask].mean() if mask is not None else d.mean())


def fit_mse(points):
    """MSE(t) ≈ b + c/t by least squares over (t, mse) points, b and c >= 0: b is the bias floor."""
    t = np.array([max(p[0], 1e-6) for p in points])
    m = np.array([p[1] for p in points])
    if len(points) == 1:
        return 0.0, float(m[0] * t[0])
    a = np.stack([np.ones_like(t), 1 / t], axis=1)
    b, c = np.linalg.lstsq(a / m[:, None], np.ones_like(m), rcond=None)[0]  # relative residuals
    if b < 0:
        b, c = 0.0, float(np.sum(m / t) / np.sum(1 / t ** 2))
    if c < 0:
        b, c = float(np.min(m)), 0.0
    return float(b), float(c)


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
