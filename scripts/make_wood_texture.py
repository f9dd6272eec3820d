#!/usr/bin/python3
"""Write the workbench's wood texture (data/scenes/textures/wood.png) from a fixed procedure.

Planks run along the image's x axis (the texture's u). Each plank has its own tone and a grain of
growth rings: the distance to a tilted log axis, perturbed by smooth value noise, gives ring
phase; rings are darker late wood. Deterministic (fixed seed), so the committed PNG can be
regenerated exactly:  /usr/bin/python3 scripts/make_wood_texture.py [-o FILE] [--size W H]
"""
import argparse
import os

import numpy as np
from PIL import Image

import moltenlib


def value_noise(rng, shape, cells):
    """Smooth noise in [0, 1]: a random lattice of cells[0] x cells[1], bicubically smoothed."""
    lattice = rng.random((cells[1] + 3, cells[0] + 3))
    h, w = shape
    y = np.linspace(0, cells[1], h, endpoint=False)[:, None]
    x = np.linspace(0, cells[0], w, endpoint=False)[None, :]
    iy, ix = y.astype(int), x.astype(int)
    fy, fx = y - iy, x - ix
    sy, sx = fy * fy * (3 - 2 * fy), fx * fx * (3 - 2 * fx)
    a = lattice[iy, ix]
    b = lattice[iy, ix + 1]
    c = lattice[iy + 1, ix]
    d = lattice[iy + 1, ix + 1]
    return (a * (1 - sx) + b * sx) * (1 - sy) + (c * (1 - sx) + d * sx) * sy


def wood(width, height, planks, seed):
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:height, 0:width].astype(float)
    plank = (y * planks / height).astype(int)
    v = y * planks / height - plank  # position across the plank, 0..1
    # Per plank: a log centre offset, ring spacing, tone and a shift along the grain.
    centre = rng.uniform(-1.5, 1.5, planks)[plank]
    spacing = rng.uniform(0.05, 0.09, planks)[plank]
    tone = rng.uniform(0.85, 1.15, planks)[plank]
    shift = rng.uniform(0, width, planks)[plank]
    warp = value_noise(rng, (height, width), (6, 4 * planks)) - 0.5
    fine = value_noise(rng, (height, width), (80, 24 * planks)) - 0.5
    xs = (x + shift) / width
    radius = np.hypot(v - 0.5 + centre, 0.35 * np.sin(2 * np.pi * xs) + 0.6 * warp)
    ring = np.mod(radius / spacing, 1.0)
    late = np.exp(-((ring - 0.85) / 0.08) ** 2)  # dark late-wood band in each ring
    light = np.array([0.62, 0.42, 0.24])
    dark = np.array([0.36, 0.21, 0.10])
    t = np.clip(0.55 * late + 0.25 * (fine + 0.5), 0, 1)[..., None]
    rgb = (light * (1 - t) + dark * t) * tone[..., None]
    # A thin dark seam between planks.
    seam = np.minimum(v, 1 - v) < 0.012
    rgb[seam] *= 0.45
    return np.clip(rgb, 0, 1)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output",
                        default=os.path.join(moltenlib.ROOT, "data/scenes/textures/wood.png"))
    parser.add_argument("--size", type=int, nargs=2, default=[1024, 512], metavar=("W", "H"))
    parser.add_argument("--planks", type=int, default=5)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    rgb = wood(args.size[0], args.size[1], args.planks, args.seed)
    image = Image.fromarray((rgb * 255 + 0.5).astype(np.uint8))
    moltenlib.write_atomically(args.output,
                               lambda tmp: image.save(tmp, format="PNG", optimize=True))
    print(f"{args.output}: {args.size[0]}x{args.size[1]}, {args.planks} planks, seed {args.seed}")


if __name__ == "__main__":
    main()
