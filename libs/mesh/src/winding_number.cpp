#include "molten/mesh/winding_number.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace molten {

namespace {

// The signed solid angle of triangle (a, b, c) seen from p (Van Oosterom & Strackee).
double solidAngle(const Vec3d& pa, const Vec3d& pb, const Vec3d& pc, const Vec3d& p) {
  const Vec3d a = pa - p, b = pb - p, c = pc - p;
  const double la = length(a), lb = length(b), lc = length(c);
  const double numerator = dot(a, cross(b, c));
  const double denominator = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
  return 2.0 * std::atan2(numerator, denominator);
}

}  // namespace

double windingNumber(const TriangleMesh& mesh, const Vec3d& p) {
  double total = 0;
  for (const auto& t : mesh.triangles) {
    total += solidAngle(Vec3d(mesh.points[t[0]]), Vec3d(mesh.points[t[1]]),
                        Vec3d(mesh.points[t[2]]), p);
  }
  return total / (4.0 * std::numbers::pi);
}

struct FastWindingNumber::Tree {
  struct Node {
    Vec3d centre;      // area-weighted centroid of the cluster
    Vec3d areaVector;  // sum of the triangles' area-weighted normals
    double radius = 0; // of the ball about centre holding every vertex
    std::uint32_t first = 0, count = 0;
    std::int32_t left = -1, right = -1;
  };
  static constexpr std::uint32_t leafSize = 8;

  const TriangleMesh& mesh;
  double accuracy;
  std::vector<std::uint32_t> order;  // triangle indices, clustered
  std::vector<Vec3d> centroids;
  std::vector<Node> nodes;

  Tree(const TriangleMesh& m, double beta) : mesh(m), accuracy(beta) {
    order.resize(m.triangles.size());
    centroids.resize(m.triangles.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) {
      order[i] = i;
      centroids[i] = (point(i, 0) + point(i, 1) + point(i, 2)) / 3.0;
    }
    nodes.reserve(2 * order.size() / leafSize + 1);
    if (!order.empty()) build(0, std::uint32_t(order.size()));
  }

  Vec3d point(std::uint32_t triangle, int corner) const {
    return Vec3d(mesh.points[mesh.triangles[triangle][std::size_t(corner)]]);
  }

  std::int32_t build(std::uint32_t first, std::uint32_t count) {
    const std::int32_t index = std::int32_t(nodes.size());
    nodes.push_back({});
    Node node;
    node.first = first;
    node.count = count;
    double area = 0;
    Vec3d weighted, lo = centroids[order[first]], hi = lo;
    for (std::uint32_t i = first; i < first + count; ++i) {
      const std::uint32_t t = order[i];
      const Vec3d n = cross(point(t, 1) - point(t, 0), point(t, 2) - point(t, 0)) * 0.5;
      node.areaVector += n;
      area += length(n);
      weighted += centroids[t] * length(n);
      lo = min(lo, centroids[t]);
      hi = max(hi, centroids[t]);
    }
    node.centre = area > 0 ? weighted / area : (lo + hi) * 0.5;
    for (std::uint32_t i = first; i < first + count; ++i) {
      for (int k = 0; k < 3; ++k) node.radius = std::max(node.radius, length(point(order[i], k) - node.centre));
    }
    if (count > leafSize) {
      const Vec3d extent = hi - lo;
      const int axis = extent.x > extent.y ? (extent.x > extent.z ? 0 : 2) : (extent.y > extent.z ? 1 : 2);
      const std::uint32_t half = count / 2;
      std::nth_element(order.begin() + first, order.begin() + first + half, order.begin() + first + count,
                       [&](std::uint32_t a, std::uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
      node.left = build(first, half);
      node.right = build(first + half, count - half);
    }
    nodes[std::size_t(index)] = node;
    return index;
  }

  double query(const Vec3d& p) const {
    double total = 0;
    std::int32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = nodes[std::size_t(stack[--top])];
      const Vec3d d = node.centre - p;
      const double distance = length(d);
      if (distance > accuracy * node.radius) {
        total += dot(d, node.areaVector) / (distance * distance * distance);  // a dipole
      } else if (node.left < 0) {
        for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
          const std::uint32_t t = order[i];
          total += solidAngle(point(t, 0), point(t, 1), point(t, 2), p);
        }
      } else {
        stack[top++] = node.left;
        stack[top++] = node.right;
      }
    }
    return total / (4.0 * std::numbers::pi);
  }
};

FastWindingNumber::FastWindingNumber(const TriangleMesh& mesh, double accuracy)
    : tree_(std::make_unique<Tree>(mesh, accuracy)) {}

FastWindingNumber::~FastWindingNumber() = default;

double FastWindingNumber::operator()(const Vec3d& p) const {
  return tree_->nodes.empty() ? 0.0 : tree_->query(p);
}

}  // namespace molten
