"""Writes a binary PLY UV sphere (radius 1, vertex normals) with about N triangles.

Usage: /usr/bin/python3 bench/render/make_sphere_ply.py OUT.ply [TRIANGLES]
"""
import argparse
import os
import struct
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import moltenlib  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out", metavar="OUT.ply")
    p.add_argument("triangles", type=int, nargs="?", default=120000,
                   help="about this many triangles (default %(default)s)")
    args = p.parse_args()
    out, triangles = args.out, args.triangles
    rings = int(np.sqrt(triangles / 4))  # stacks; slices = 2 * stacks
    slices = 2 * rings
    theta = np.linspace(0, np.pi, rings + 1)
    phi = np.linspace(0, 2 * np.pi, slices, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    v = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], axis=-1).reshape(-1, 3)
    faces = []
    for i in range(rings):
        for j in range(slices):
            a, b = i * slices + j, i * slices + (j + 1) % slices
            c, d = a + slices, b + slices
            faces.append((a, c, b))  # outward in pbrt's orientation, checked by the renderer test
            faces.append((b, c, d))
    def write(tmp):
        with open(tmp, "wb") as f:
            f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
                     "property float x\nproperty float y\nproperty float z\n"
                     "property float nx\nproperty float ny\nproperty float nz\n"
                     "element face %d\nproperty list uchar int vertex_indices\nend_header\n"
                     % (len(v), len(faces))).encode())
            data = np.concatenate([v, v], axis=1).astype("<f4")
            f.write(data.tobytes())
            for face in faces:
                f.write(struct.pack("<Biii", 3, *face))
    moltenlib.write_atomically(out, write)


if __name__ == "__main__":
    main()
