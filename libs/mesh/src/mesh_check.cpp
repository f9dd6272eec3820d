#include "molten/mesh/mesh_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <unordered_map>

#include "molten/core/error.h"

namespace molten {

namespace {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
    return i;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::size_t> parent_;
};

bool isFinite(const Vec3f& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

bool hasRepeatedVertex(const std::array<std::uint32_t, 3>& t) {
  return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

// One use of an undirected edge by a triangle: `forward` when the triangle runs from a to b.
struct HalfEdge {
  std::uint32_t a, b;
  bool forward;
  bool operator<(const HalfEdge& o) const { return a != o.a ? a < o.a : b < o.b; }
};

void countEdges(const TriangleMesh& mesh, const std::vector<bool>& usable, MeshReport& r) {
  std::vector<HalfEdge> halfEdges;
  halfEdges.reserve(3 * mesh.triangles.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    if (!usable[f]) continue;
    const auto& t = mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t u = t[k], v = t[(k + 1) % 3];
      halfEdges.push_back({std::min(u, v), std::max(u, v), u < v});
    }
  }
  std::sort(halfEdges.begin(), halfEdges.end());
  for (std::size_t i = 0; i < halfEdges.size();) {
    std::size_t j = i;
    int forward = 0;
    while (j < halfEdges.size() && halfEdges[j].a == halfEdges[i].a &&
           halfEdges[j].b == halfEdges[i].b) {
      forward += halfEdges[j].forward ? 1 : 0;
      ++j;
    }
    const MeshEdge edge{halfEdges[i].a, halfEdges[i].b, std::uint32_t(j - i)};
    if (edge.faces == 1) {
      if (r.boundaryEdges++ == 0) r.firstBoundaryEdge = edge;
    } else if (edge.faces > 2) {
      if (r.nonManifoldEdges++ == 0) r.firstNonManifoldEdge = edge;
    } else if (forward != 1) {
      ++r.misorientedEdges;
    }
    i = j;
  }
}

// A vertex is manifold when its triangles, linked through the edges they share at the vertex,
// form a single fan.
std::size_t countNonManifoldVertices(const TriangleMesh& mesh, const std::vector<bool>& usable) {
  const std::size_t n = mesh.points.size();
  std::vector<std::uint32_t> start(n + 1, 0);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    if (usable[f]) for (std::uint32_t v : mesh.triangles[f]) ++start[v + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<std::uint32_t> incident(start[n]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    if (usable[f]) for (std::uint32_t v : mesh.triangles[f]) incident[fill[v]++] = std::uint32_t(f);
  }
  std::size_t count = 0;
  std::unordered_map<std::uint32_t, std::size_t> firstFaceAtNeighbour;
  for (std::size_t v = 0; v < n; ++v) {
    const std::size_t degree = start[v + 1] - start[v];
    if (degree < 2) continue;
    UnionFind fans(degree);
    firstFaceAtNeighbour.clear();
    for (std::size_t i = 0; i < degree; ++i) {
      for (std::uint32_t w : mesh.triangles[incident[start[v] + i]]) {
        if (w == v) continue;
        const auto [it, inserted] = firstFaceAtNeighbour.try_emplace(w, i);
        if (!inserted) fans.unite(i, it->second);
      }
    }
    const std::size_t root = fans.find(0);
    for (std::size_t i = 1; i < degree; ++i) {
      if (fans.find(i) != root) {
        ++count;
        break;
      }
    }
  }
  return count;
}

std::string describeVertex(const TriangleMesh& mesh, std::uint32_t v) {
  const Vec3f& p = mesh.points[v];
  char buf[128];
  std::snprintf(buf, sizeof buf, "%u (%g, %g, %g)", v, double(p.x), double(p.y), double(p.z));
  return buf;
}

std::string describeEdge(const TriangleMesh& mesh, const MeshEdge& e) {
  return "vertices " + describeVertex(mesh, e.a) + " - " + describeVertex(mesh, e.b) + ", used by " +
         std::to_string(e.faces) + (e.faces == 1 ? " triangle" : " triangles");
}

}  // namespace

bool MeshReport::closedManifold() const {
  return triangles > 0 && boundaryEdges == 0 && nonManifoldEdges == 0 &&
         nonManifoldVertices == 0 && misorientedEdges == 0 && nonFiniteVertices == 0;
}

MeshReport checkMesh(const TriangleMesh& mesh) {
  MeshReport r;
  r.vertices = mesh.points.size();
  r.triangles = mesh.triangles.size();

  bool anyFinite = false;
  for (const Vec3f& p : mesh.points) {
    if (!isFinite(p)) {
      ++r.nonFiniteVertices;
    } else if (!anyFinite) {
      r.bounds = {Vec3d(p), Vec3d(p)};
      anyFinite = true;
    } else {
      r.bounds.min = min(r.bounds.min, Vec3d(p));
      r.bounds.max = max(r.bounds.max, Vec3d(p));
    }
  }
  const double extent = r.bounds.maxExtent();
  const Vec3d centre = (r.bounds.min + r.bounds.max) * 0.5;

  // Triangles with a repeated vertex have no edges of their own; zero-area ones with three
  // distinct vertices still close the surface topologically, so they stay in the edge analysis.
  std::vector<bool> usable(mesh.triangles.size(), true);
  std::vector<std::array<std::uint32_t, 3>> sorted;
  sorted.reserve(mesh.triangles.size());
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) {
    const auto& t = mesh.triangles[f];
    if (hasRepeatedVertex(t)) {
      usable[f] = false;
      ++r.degenerateTriangles;
      continue;
    }
    const Vec3d p0(mesh.points[t[0]]), p1(mesh.points[t[1]]), p2(mesh.points[t[2]]);
    if (length(cross(p1 - p0, p2 - p0)) <= 1e-12 * extent * extent) ++r.degenerateTriangles;
    auto s = t;
    std::sort(s.begin(), s.end());
    sorted.push_back(s);
  }
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 1; i < sorted.size(); ++i) r.duplicateTriangles += sorted[i] == sorted[i - 1];

  countEdges(mesh, usable, r);
  r.nonManifoldVertices = countNonManifoldVertices(mesh, usable);

  UnionFind components(mesh.points.size());
  std::vector<bool> referenced(mesh.points.size(), false);
  for (const auto& t : mesh.triangles) {
    for (std::uint32_t v : t) referenced[v] = true;
    components.unite(t[0], t[1]);
    components.unite(t[1], t[2]);
  }
  std::unordered_map<std::size_t, std::size_t> componentOfRoot;
  for (std::size_t v = 0; v < mesh.points.size(); ++v) {
    if (!referenced[v]) {
      ++r.unreferencedVertices;
    } else if (componentOfRoot.try_emplace(components.find(v), componentOfRoot.size()).second) {
      r.componentVolumes.push_back(0.0);
    }
  }
  r.components = componentOfRoot.size();

  // Signed volume by the divergence theorem, about the box centre to limit round-off.
  for (const auto& t : mesh.triangles) {
    const Vec3f &a = mesh.points[t[0]], &b = mesh.points[t[1]], &c = mesh.points[t[2]];
    if (!isFinite(a) || !isFinite(b) || !isFinite(c)) continue;
    const double v = dot(Vec3d(a) - centre, cross(Vec3d(b) - centre, Vec3d(c) - centre)) / 6.0;
    r.componentVolumes[componentOfRoot.at(components.find(t[0]))] += v;
    r.volume += v;
  }
  return r;
}

std::string formatReport(const MeshReport& r, const TriangleMesh& mesh) {
  char buf[512];
  std::string s;
  std::snprintf(buf, sizeof buf,
                "triangles              %zu\nvertices               %zu\n"
                "bounding box           [%g, %g, %g] .. [%g, %g, %g]\n"
                "connected components   %zu\n",
                r.triangles, r.vertices, r.bounds.min.x, r.bounds.min.y, r.bounds.min.z,
                r.bounds.max.x, r.bounds.max.y, r.bounds.max.z, r.components);
  s += buf;
  std::snprintf(buf, sizeof buf,
                "boundary edges         %zu\nnon-manifold edges     %zu\n"
                "non-manifold vertices  %zu\nmisoriented edges      %zu\n"
                "degenerate triangles   %zu\nduplicate triangles    %zu\n"
                "unreferenced vertices  %zu\nNaN/Inf vertices       %zu\n"
                "signed volume          %g%s\n",
                r.boundaryEdges, r.nonManifoldEdges, r.nonManifoldVertices, r.misorientedEdges,
                r.degenerateTriangles, r.duplicateTriangles, r.unreferencedVertices,
                r.nonFiniteVertices, r.volume, r.insideOut() ? " (inside-out)" : "");
  s += buf;
  if (r.components > 1) {
    s += "component volumes     ";
    for (std::size_t i = 0; i < r.componentVolumes.size() && i < 8; ++i) {
      std::snprintf(buf, sizeof buf, " %g", r.componentVolumes[i]);
      s += buf;
    }
    s += r.componentVolumes.size() > 8 ? " ...\n" : "\n";
  }
  if (r.firstBoundaryEdge) s += "first boundary edge    " + describeEdge(mesh, *r.firstBoundaryEdge) + "\n";
  if (r.firstNonManifoldEdge) {
    s += "first non-manifold edge " + describeEdge(mesh, *r.firstNonManifoldEdge) + "\n";
  }
  s += r.closedManifold() ? "result                 closed manifold\n"
                          : "result                 NOT a closed manifold mesh\n";
  return s;
}

void requireVoxelizable(const MeshReport& r, const TriangleMesh& mesh, const std::string& source,
                        bool allowOpen) {
  if (r.triangles == 0) throw InputError(source + ": the mesh has no triangles");
  if (r.nonFiniteVertices > 0) {
    std::size_t first = 0;
    while (isFinite(mesh.points[first])) ++first;
    throw InputError(source + ": " + std::to_string(r.nonFiniteVertices) +
                     " vertices have NaN or Inf coordinates (first: vertex " +
                     describeVertex(mesh, std::uint32_t(first)) + ")");
  }
  const double extent = r.bounds.maxExtent();
  const bool flat = r.bounds.extent().x <= 0 || r.bounds.extent().y <= 0 || r.bounds.extent().z <= 0;
  if (flat || (!allowOpen && std::abs(r.volume) <= 1e-9 * extent * extent * extent)) {
    throw InputError(source + ": the mesh encloses no volume (signed volume " +
                     std::to_string(r.volume) + ")");
  }
  if (allowOpen) return;
  std::string problems;
  const auto add = [&](std::size_t n, const char* what) {
    if (n == 0) return;
    problems += (problems.empty() ? "" : ", ") + std::to_string(n) + " " + what;
  };
  add(r.boundaryEdges, "boundary edges");
  add(r.nonManifoldEdges, "non-manifold edges");
  add(r.nonManifoldVertices, "non-manifold vertices");
  add(r.misorientedEdges, "misoriented edges");
  if (problems.empty()) return;
  std::string first;
  if (r.firstBoundaryEdge) first = "; first boundary edge: " + describeEdge(mesh, *r.firstBoundaryEdge);
  if (r.firstNonManifoldEdge) {
    first += "; first non-manifold edge: " + describeEdge(mesh, *r.firstNonManifoldEdge);
  }
  throw InputError(source + ": not a closed manifold mesh: " + problems + first +
                   " (--allow-open voxelizes it with a winding-number inside test)");
}

}  // namespace molten
