#!/usr/bin/python3
"""Writes the small textures of the maps-*.pbrt scenes beside this script.

leaf-alpha.png   64x64 grey: a five-lobed leaf, 1 inside and 0 outside (a cut-out for "alpha")
bumps-height.png 64x64 grey: a 4x4 grid of smooth round bumps (for "displacement")
bumps-normal.png 64x64 RGB: the tangent-space normal map of the same bumps, (n + 1) / 2 with
                 x along +u, y along +v and v = 0 at the image's bottom row, as pbrt-v4 reads it

Run: /usr/bin/python3 tests/render/data/make_map_textures.py
"""
from pathlib import Path

import numpy as np
from PIL import Image

SIZE = 64
HERE = Path(__file__).resolve().parent


def pixel_uv():
    """u to the right, v upward (row 0 is v near 1), at the pixel centres."""
    c = (np.arange(SIZE) + 0.5) / SIZE
    u, v = np.meshgrid(c, c[::-1])
    return u, v


def leaf_alpha():
    u, v = pixel_uv()
    x, y = u - 0.5, v - 0.5
    r, theta = np.hypot(x, y), np.arctan2(y, x)
    inside = r < 0.28 + 0.14 * np.cos(5 * theta)
    return np.where(inside, 1.0, 0.0)


def bump_height(u, v):
    """Bumps of height 1 and radius 0.4 cells, cos² profile, in a 4x4 grid over the unit square."""
    cu, cv = (u * 4) % 1 - 0.5, (v * 4) % 1 - 0.5
    r = np.hypot(cu, cv) / 0.4
    return np.where(r < 1, np.cos(0.5 * np.pi * np.minimum(r, 1)) ** 2, 0.0)


def bump_normals(strength):
    """Unit normals of the height field strength * h(u, v), (u, v) as lengths."""
    u, v = pixel_uv()
    e = 1e-4
    dhdu = (bump_height(u + e, v) - bump_height(u - e, v)) / (2 * e) * strength
    dhdv = (bump_height(u, v + e) - bump_height(u, v - e)) / (2 * e) * strength
    n = np.stack([-dhdu, -dhdv, np.ones_like(u)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def save_grey(values, name):
    Image.fromarray(np.round(values * 255).astype(np.uint8), "L").save(HERE / name)


def main():
    save_grey(leaf_alpha(), "leaf-alpha.png")
    u, v = pixel_uv()
    save_grey(bump_height(u, v), "bumps-height.png")
    # The relief of maps-bump.pbrt's displacement, 0.1 h on a floor with 2 units of length per
    # unit of u and v: slopes of 0.05 dh/du (at most 0.79, 38 degrees).
    rgb = (bump_normals(strength=0.05) + 1) / 2
    Image.fromarray(np.round(rgb * 255).astype(np.uint8), "RGB").save(HERE / "bumps-normal.png")


if __name__ == "__main__":
    main()
