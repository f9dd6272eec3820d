#include "loop_subdivision.h"

#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace molten::render {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

inline int nextCorner(int k) { return k == 2 ? 0 : k + 1; }
inline int prevCorner(int k) { return k == 0 ? 2 : k - 1; }

struct Level {
  std::vector<Vec3d> p;
  std::vector<std::array<std::uint32_t, 3>> faces;
};

// Adjacency of one level: the triangle across each edge, an id per undirected edge, and each
// vertex's one ring in pbrt-v4's order (inside: against the faces' winding; on the boundary:
// from one boundary neighbour along the winding to the other).
class Topology {
 public:
  Topology(const Level& level, const FileLocation& where) : level_(level) {
    const std::size_t nf = level.faces.size();
    across_.assign(nf, {kNone, kNone, kNone});
    edgeOf_.resize(nf);
    std::vector<std::uint32_t> startFace(level.p.size(), kNone), faceCount(level.p.size(), 0);
    struct EdgeEntry {
      std::uint32_t face, corner, id;
      bool shared = false;
    };
    std::unordered_map<std::uint64_t, EdgeEntry> edges;
    edges.reserve(nf * 2);
    for (std::uint32_t f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = level.faces[f][k], b = level.faces[f][nextCorner(k)];
        startFace[a] = f;
        ++faceCount[a];
        const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
        auto [it, inserted] = edges.try_emplace(key, EdgeEntry{f, std::uint32_t(k), edgeCount_});
        EdgeEntry& e = it->second;
        if (inserted) {
          edgeOf_[f][k] = edgeCount_++;
          edgeFaces_.push_back({f, kNone});
          continue;
        }
        auto edge = [&] { return std::to_string(a) + "-" + std::to_string(b); };
        if (e.shared)
          throw InputError(where, "loopsubdiv: edge " + edge() + " is shared by three or more " +
                                      "triangles (the mesh must be a manifold)");
        if (level.faces[e.face][e.corner] == a)
          throw InputError(where, "loopsubdiv: triangles " + std::to_string(e.face) + " and " +
                                      std::to_string(f) + " run edge " + edge() +
                                      " the same way (their orientations disagree)");
        e.shared = true;
        across_[f][k] = e.face;
        across_[e.face][e.corner] = f;
        edgeOf_[f][k] = e.id;
        edgeFaces_[e.id][1] = f;
      }
    ringStart_.assign(level.p.size() + 1, 0);
    boundary_.assign(level.p.size(), false);
    for (std::uint32_t v = 0; v < level.p.size(); ++v) {
      collectRing(v, startFace[v]);
      ringStart_[v + 1] = std::uint32_t(rings_.size());
      const std::uint32_t expected = faceCount[v] + (boundary_[v] ? 1 : 0);
      if (faceCount[v] > 0 && valence(v) != expected)
        throw InputError(where, "loopsubdiv: vertex " + std::to_string(v) +
                                    " joins separate fans of triangles (the mesh must be a "
                                    "manifold)");
    }
  }

  std::uint32_t edgeCount() const { return edgeCount_; }
  std::uint32_t edgeOf(std::uint32_t f, int k) const { return edgeOf_[f][k]; }
  // The two triangles of an edge (the second kNone on the boundary).
  const std::array<std::uint32_t, 2>& edgeFaces(std::uint32_t e) const { return edgeFaces_[e]; }
  bool boundary(std::uint32_t v) const { return boundary_[v]; }
  std::uint32_t valence(std::uint32_t v) const { return ringStart_[v + 1] - ringStart_[v]; }
  const std::uint32_t* ring(std::uint32_t v) const { return rings_.data() + ringStart_[v]; }

 private:
  int cornerOf(std::uint32_t f, std::uint32_t v) const {
    const auto& t = level_.faces[f];
    return t[0] == v ? 0 : (t[1] == v ? 1 : 2);
  }
  std::uint32_t nextVertex(std::uint32_t f, std::uint32_t v) const {
    return level_.faces[f][nextCorner(cornerOf(f, v))];
  }
  std::uint32_t prevVertex(std::uint32_t f, std::uint32_t v) const {
    return level_.faces[f][prevCorner(cornerOf(f, v))];
  }
  // The triangle across the edge from v to its next vertex in f, and across the edge into v.
  std::uint32_t nextFace(std::uint32_t f, std::uint32_t v) const {
    return across_[f][cornerOf(f, v)];
  }
  std::uint32_t prevFace(std::uint32_t f, std::uint32_t v) const {
    return across_[f][prevCorner(cornerOf(f, v))];
  }

  void collectRing(std::uint32_t v, std::uint32_t start) {
    if (start == kNone) return;  // a vertex no triangle uses
    // Consistent orientation makes "next face around v" one-to-one, so this walk either
    // returns to the start (inside) or ends at a boundary edge.
    std::uint32_t f = start;
    while (true) {
      const std::uint32_t g = nextFace(f, v);
      if (g == start) {
        f = start;
        do {
          rings_.push_back(nextVertex(f, v));
          f = nextFace(f, v);
        } while (f != start);
        return;
      }
      if (g == kNone) break;
      f = g;
    }
    boundary_[v] = true;
    rings_.push_back(nextVertex(f, v));
    for (; f != kNone; f = prevFace(f, v)) rings_.push_back(prevVertex(f, v));
  }

  const Level& level_;
  std::vector<std::array<std::uint32_t, 3>> across_, edgeOf_;
  std::vector<std::array<std::uint32_t, 2>> edgeFaces_;
  std::uint32_t edgeCount_ = 0;
  std::vector<std::uint32_t> ringStart_, rings_;
  std::vector<bool> boundary_;
};

double beta(std::uint32_t valence) { return valence == 3 ? 3.0 / 16 : 3.0 / (8.0 * valence); }

// (1 - n·w) v + w · (its ring), or on the boundary (1 - 2w) v + w · (its two boundary neighbours).
Vec3d weighRing(const Level& level, const Topology& topo, std::uint32_t v, double w) {
  const std::uint32_t* ring = topo.ring(v);
  const std::uint32_t n = topo.valence(v);
  if (topo.boundary(v))
    return level.p[v] * (1 - 2 * w) + (level.p[ring[0]] + level.p[ring[n - 1]]) * w;
  Vec3d sum;
  for (std::uint32_t i = 0; i < n; ++i) sum += level.p[ring[i]];
  return level.p[v] * (1 - n * w) + sum * w;
}

Level subdivideOnce(const Level& level, const Topology& topo) {
  Level out;
  const std::uint32_t nv = std::uint32_t(level.p.size());
  out.p.resize(nv + topo.edgeCount());
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (topo.valence(v) == 0) {
      out.p[v] = level.p[v];
      continue;
    }
    out.p[v] = weighRing(level, topo, v, topo.boundary(v) ? 1.0 / 8 : beta(topo.valence(v)));
  }
  for (std::uint32_t f = 0; f < level.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t e = topo.edgeOf(f, k);
      if (topo.edgeFaces(e)[0] != f) continue;  // each edge once, from its first triangle
      const auto& t = level.faces[f];
      const Vec3d &a = level.p[t[k]], &b = level.p[t[nextCorner(k)]];
      const std::uint32_t g = topo.edgeFaces(e)[1];
      if (g == kNone) {
        out.p[nv + e] = (a + b) * 0.5;
        continue;
      }
      const auto& u = level.faces[g];
      std::uint32_t opposite = u[0];
      for (std::uint32_t w : u)
        if (w != t[k] && w != t[nextCorner(k)]) opposite = w;
      out.p[nv + e] =
          (a + b) * (3.0 / 8) + (level.p[t[prevCorner(k)]] + level.p[opposite]) * (1.0 / 8);
    }
  out.faces.reserve(4 * level.faces.size());
  for (std::uint32_t f = 0; f < level.faces.size(); ++f) {
    const auto& t = level.faces[f];
    const std::uint32_t e01 = nv + topo.edgeOf(f, 0), e12 = nv + topo.edgeOf(f, 1),
                        e20 = nv + topo.edgeOf(f, 2);
    out.faces.push_back({t[0], e01, e20});
    out.faces.push_back({e01, t[1], e12});
    out.faces.push_back({e20, e12, t[2]});
    out.faces.push_back({e01, e12, e20});
  }
  return out;
}

// The limit surface's normal at v from its tangents (v and its ring at their limit positions).
Vec3d limitNormal(const Level& limit, const Topology& topo, std::uint32_t v) {
  const std::uint32_t n = topo.valence(v);
  const std::uint32_t* ring = topo.ring(v);
  auto q = [&](std::uint32_t i) { return limit.p[ring[i]]; };
  Vec3d s, t;
  if (!topo.boundary(v)) {
    for (std::uint32_t j = 0; j < n; ++j) {
      const double angle = 2 * M_PI * j / n;
      s += q(j) * std::cos(angle);
      t += q(j) * std::sin(angle);
    }
    return cross(s, t);
  }
  const Vec3d& p = limit.p[v];
  s = q(n - 1) - q(0);
  if (n == 2) {
    t = q(0) + q(1) - p * 2;
  } else if (n == 3) {
    t = q(1) - p;
  } else if (n == 4) {
    t = (q(1) + q(2)) * 2 - q(0) - q(3) - p * 2;
  } else {
    const double theta = M_PI / (n - 1);
    t = (q(0) + q(n - 1)) * std::sin(theta);
    for (std::uint32_t k = 1; k + 1 < n; ++k)
      t += q(k) * ((2 * std::cos(theta) - 2) * std::sin(k * theta));
    t = -t;
  }
  return cross(s, t);
}

}  // namespace

TriangleMesh loopSubdivide(const std::vector<Vec3f>& p, const std::vector<std::uint32_t>& indices,
                           int levels, const FileLocation& where) {
  Level level;
  level.p.reserve(p.size());
  for (const Vec3f& q : p) level.p.push_back(Vec3d(q));
  for (std::size_t i = 0; i + 2 < indices.size(); i += 3) {
    const std::array<std::uint32_t, 3> face{indices[i], indices[i + 1], indices[i + 2]};
    if (face[0] == face[1] || face[1] == face[2] || face[2] == face[0])
      throw InputError(where,
                       "loopsubdiv: triangle " + std::to_string(i / 3) + " uses a vertex twice");
    level.faces.push_back(face);
  }
  for (int i = 0; i < levels; ++i) level = subdivideOnce(level, Topology(level, where));

  const Topology topo(level, where);
  Level limit{std::vector<Vec3d>(level.p.size()), {}};
  for (std::uint32_t v = 0; v < level.p.size(); ++v) {
    const std::uint32_t n = topo.valence(v);
    if (n == 0) {
      limit.p[v] = level.p[v];  // a vertex no triangle uses
      continue;
    }
    limit.p[v] = topo.boundary(v) ? weighRing(level, topo, v, 1.0 / 5)
                                  : weighRing(level, topo, v, 1 / (n + 3 / (8 * beta(n))));
  }
  TriangleMesh mesh;
  mesh.p.reserve(limit.p.size());
  mesh.n.reserve(limit.p.size());
  for (std::uint32_t v = 0; v < limit.p.size(); ++v) {
    mesh.p.push_back(Vec3f(limit.p[v]));
    mesh.n.push_back(Vec3f(limitNormal(limit, topo, v)));
  }
  mesh.indices.reserve(3 * level.faces.size());
  for (const auto& t : level.faces) mesh.indices.insert(mesh.indices.end(), t.begin(), t.end());
  return mesh;
}

}  // namespace molten::render
