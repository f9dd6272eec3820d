#pragma once
// Scene text for the light tests: closed triangle meshes with outward faces.

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace molten::render::test {

// A UV sphere of 2·segments·(rings − 1) triangles, every face oriented outward (pbrt-v4's
// normal cross(p0 − p2, p1 − p2) points away from the centre), as a "trianglemesh" Shape line;
// with `normalSign` ±1 also per-vertex shading normals "N", radial times normalSign.
inline std::string sphereMesh(double cx, double cy, double cz, double radius, int rings,
                              int segments, int normalSign = 0) {
  struct P {
    double x, y, z;
  };
  std::vector<P> p{{cx, cy + radius, cz}};
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double theta = M_PI * i / rings, phi = 2 * M_PI * j / segments;
      p.push_back({cx + radius * std::sin(theta) * std::cos(phi), cy + radius * std::cos(theta),
                   cz + radius * std::sin(theta) * std::sin(phi)});
    }
  p.push_back({cx, cy - radius, cz});
  const int south = int(p.size()) - 1;
  auto ring = [&](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  std::vector<int> tris;
  auto add = [&](int a, int b, int c) {
    // Outward if cross(a − c, b − c) points along the centroid's offset from the centre.
    const P &A = p[a], &B = p[b], &C = p[c];
    const double ux = A.x - C.x, uy = A.y - C.y, uz = A.z - C.z;
    const double vx = B.x - C.x, vy = B.y - C.y, vz = B.z - C.z;
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const double ox = (A.x + B.x + C.x) / 3 - cx, oy = (A.y + B.y + C.y) / 3 - cy,
                 oz = (A.z + B.z + C.z) / 3 - cz;
    if (nx * ox + ny * oy + nz * oz < 0) std::swap(a, b);
    tris.insert(tris.end(), {a, b, c});
  };
  for (int j = 0; j < segments; ++j) {
    add(0, ring(1, j), ring(1, j + 1));
    add(south, ring(rings - 1, j + 1), ring(rings - 1, j));
    for (int i = 1; i + 1 < rings; ++i) {
      add(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
      add(ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
    }
  }
  std::ostringstream s;
  s.precision(9);
  s << "Shape \"trianglemesh\" \"point3 P\" [";
  for (const P& q : p) s << q.x << " " << q.y << " " << q.z << " ";
  s << "] \"integer indices\" [";
  for (int i : tris) s << i << " ";
  s << "]";
  if (normalSign != 0) {
    s << " \"normal N\" [";
    for (const P& q : p)
      s << normalSign * (q.x - cx) / radius << " " << normalSign * (q.y - cy) / radius << " "
        << normalSign * (q.z - cz) / radius << " ";
    s << "]";
  }
  s << "\n";
  return s.str();
}

}  // namespace molten::render::test
