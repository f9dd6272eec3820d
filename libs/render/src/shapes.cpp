#include "shapes.h"

#include <optional>

#include "loop_subdivision.h"

namespace molten::render {

float TriangleMesh::area(std::uint32_t tri) const {
  const Vec3f& p0 = p[indices[3 * tri]];
  const Vec3f& p1 = p[indices[3 * tri + 1]];
  const Vec3f& p2 = p[indices[3 * tri + 2]];
  return 0.5f * length(cross(p1 - p0, p2 - p0));
}

Vec3f TriangleMesh::normal(std::uint32_t tri) const {
  const Vec3f& p0 = p[indices[3 * tri]];
  const Vec3f& p1 = p[indices[3 * tri + 1]];
  const Vec3f& p2 = p[indices[3 * tri + 2]];
  const Vec3f n = normalize(cross(p0 - p2, p1 - p2));
  return flipNormals ? -n : n;
}

Vec2f TriangleMesh::uvAt(std::uint32_t tri, float b1, float b2) const {
  if (uv.empty()) return {b1 + b2, b2};
  const float b0 = 1 - b1 - b2;
  const Vec2f &a = uv[indices[3 * tri]], &b = uv[indices[3 * tri + 1]],
              &c = uv[indices[3 * tri + 2]];
  return {a.x * b0 + b.x * b1 + c.x * b2, a.y * b0 + b.y * b1 + c.y * b2};
}

Vec2f Sphere::uvAt(const Vec3f& d) {
  float phi = std::atan2(d.y, d.x);
  if (phi < 0) phi += 2 * kPi;
  return {phi / (2 * kPi), 1 - std::acos(std::clamp(d.z, -1.f, 1.f)) / kPi};
}

std::size_t Shape::primitiveCount() const {
  if (const auto* mesh = std::get_if<TriangleMesh>(&geometry)) return mesh->triangleCount();
  return 1;
}

float Shape::area(std::uint32_t prim) const {
  if (const auto* mesh = std::get_if<TriangleMesh>(&geometry)) return mesh->area(prim);
  return std::get<Sphere>(geometry).area();
}

Bounds3f Shape::bounds() const {
  Bounds3f b;
  if (const auto* mesh = std::get_if<TriangleMesh>(&geometry)) {
    for (const Vec3f& p : mesh->p) b.extend(p);
  } else {
    const auto& s = std::get<Sphere>(geometry);
    b.extend(s.center - Vec3f(s.radius, s.radius, s.radius));
    b.extend(s.center + Vec3f(s.radius, s.radius, s.radius));
  }
  return b;
}

SurfaceInteraction Shape::interaction(std::uint32_t prim, float u, float v, const Vec3f& rayOrigin,
                                      const Vec3f& rayDir, float t, bool withUv) const {
  SurfaceInteraction si;
  if (const auto* mesh = std::get_if<TriangleMesh>(&geometry)) {
    const std::uint32_t i0 = mesh->indices[3 * prim], i1 = mesh->indices[3 * prim + 1],
                        i2 = mesh->indices[3 * prim + 2];
    const float b0 = 1 - u - v, b1 = u, b2 = v;
    const Vec3f &p0 = mesh->p[i0], &p1 = mesh->p[i1], &p2 = mesh->p[i2];
    si.p = p0 * b0 + p1 * b1 + p2 * b2;
    // pbrt's bound is per axis; Embree's intersection rounds with the largest coordinate, so
    // the bound is taken over all axes (a plane at y = 0 still gets an offset).
    const float e = gamma(7) * maxComponent(abs(p0 * b0) + abs(p1 * b1) + abs(p2 * b2));
    si.pError = Vec3f(e, e, e);
    Vec3f n = normalize(cross(p0 - p2, p1 - p2));
    if (!mesh->n.empty()) {
      Vec3f ns = mesh->n[i0] * b0 + mesh->n[i1] * b1 + mesh->n[i2] * b2;
      ns = lengthSquared(ns) > 0 ? normalize(ns) : n;
      si.n = faceForward(n, ns);
      si.ns = ns;
    } else {
      si.n = si.ns = mesh->flipNormals ? -n : n;
    }
    si.uv = mesh->uvAt(prim, b1, b2);
  } else {
    const auto& s = std::get<Sphere>(geometry);
    // Re-project the hit onto the sphere: the error is then a few ulps of the coordinates.
    const Vec3f d = normalize((rayOrigin + rayDir * t) - s.center);
    si.p = s.center + d * s.radius;
    si.pError = (abs(d * s.radius) + abs(s.center)) * gamma(6);
    si.n = si.ns = s.reverseOrientation ? -d : d;
    if (withUv) si.uv = Sphere::uvAt(d);
  }
  return si;
}

namespace {

// The derivatives along u and v of a quantity that changes linearly over a triangle, by e02
// from vertex 2 to vertex 0 and by e12 from vertex 2 to vertex 1; false where the triangle's uv
// do not span it.
bool uvDerivatives(const TriangleMesh& mesh, std::uint32_t tri, const Vec3f& e02, const Vec3f& e12,
                   Vec3f* ddu, Vec3f* ddv) {
  const Vec2f uv0 = mesh.uvAt(tri, 0, 0), uv1 = mesh.uvAt(tri, 1, 0), uv2 = mesh.uvAt(tri, 0, 1);
  const float du02 = uv0.x - uv2.x, dv02 = uv0.y - uv2.y;
  const float du12 = uv1.x - uv2.x, dv12 = uv1.y - uv2.y;
  const float det = du02 * dv12 - dv02 * du12;
  if (!(std::fabs(det) >= 1e-9f)) return false;
  *ddu = (e02 * dv12 - e12 * dv02) / det;
  *ddv = (e12 * du02 - e02 * du12) / det;
  return true;
}

// A triangle's dp/du and dp/dv, or, where its uv do not span it, a frame of its plane (as
// pbrt-v4 does); and the derivatives of its interpolated vertex normal, if it has them.
void trianglePartials(const TriangleMesh& mesh, std::uint32_t tri, SurfacePartials& d) {
  const std::uint32_t* idx = &mesh.indices[3 * tri];
  const Vec3f dp02 = mesh.p[idx[0]] - mesh.p[idx[2]], dp12 = mesh.p[idx[1]] - mesh.p[idx[2]];
  if (!uvDerivatives(mesh, tri, dp02, dp12, &d.dpdu, &d.dpdv) ||
      lengthSquared(cross(d.dpdu, d.dpdv)) == 0) {
    const Frame frame = Frame::fromZ(normalize(cross(-dp02, dp12 - dp02)));
    d.dpdu = frame.x;
    d.dpdv = frame.y;
  }
  if (mesh.n.empty()) return;
  const Vec3f dn02 = mesh.n[idx[0]] - mesh.n[idx[2]], dn12 = mesh.n[idx[1]] - mesh.n[idx[2]];
  if (uvDerivatives(mesh, tri, dn02, dn12, &d.dndus, &d.dndvs)) return;
  // Without a uv parametrisation, along an arbitrary frame, as dp/du and dp/dv are.
  const Vec3f dn = cross(-dn02, dn12 - dn02);
  if (lengthSquared(dn) == 0) return;
  const Frame frame = Frame::fromZ(normalize(dn));
  d.dndus = frame.x;
  d.dndvs = frame.y;
}

}  // namespace

SurfacePartials Shape::partials(std::uint32_t prim, const SurfaceInteraction& si) const {
  SurfacePartials d;
  if (const auto* mesh = std::get_if<TriangleMesh>(&geometry)) {
    trianglePartials(*mesh, prim, d);
    d.dpdus = d.dpdu;
    d.dpdvs = d.dpdv;
    if (mesh->n.empty()) return d;
    // The shading frame: dp/du projected into the shading normal's tangent plane.
    const Vec3f ts = cross(si.ns, d.dpdu);
    if (lengthSquared(ts) > 0) {
      d.dpdus = cross(ts, si.ns);
      d.dpdvs = ts;
    } else {
      const Frame frame = Frame::fromZ(si.ns);
      d.dpdus = frame.x;
      d.dpdvs = frame.y;
    }
    return d;
  }
  // pbrt-v4's full sphere: u = phi / 2pi, v = 1 - theta / pi; its outward normal changes as
  // dp/du / r and dp/dv / r (the Weingarten equations of a sphere), whatever its orientation.
  const auto& s = std::get<Sphere>(geometry);
  Vec3f p = si.p - s.center;
  if (p.x == 0 && p.y == 0) p.x = 1e-5f * s.radius;  // at a pole, as pbrt-v4 moves it
  const float zRadius = std::sqrt(p.x * p.x + p.y * p.y);
  const float cosPhi = p.x / zRadius, sinPhi = p.y / zRadius;
  const float sinTheta = safeSqrt(1 - sqr(std::clamp(p.z / s.radius, -1.f, 1.f)));
  d.dpdu = Vec3f(-p.y, p.x, 0) * (2 * kPi);
  d.dpdv = Vec3f(p.z * cosPhi, p.z * sinPhi, -s.radius * sinTheta) * -kPi;
  d.dpdus = d.dpdu;
  d.dpdvs = d.dpdv;
  d.dndus = d.dpdu / s.radius;
  d.dndvs = d.dpdv / s.radius;
  return d;
}

namespace {

void checkIndexRange(const std::vector<std::uint32_t>& indices, std::size_t vertexCount,
                     const ParamList& params, const FileLocation& where, const std::string& what) {
  for (std::uint32_t i : indices)
    if (i >= vertexCount) {
      const Param* p = params.find("indices");
      throw InputError(p ? p->where : where, what + ": vertex index " + std::to_string(i) +
                                                 " is out of range (" +
                                                 std::to_string(vertexCount) + " vertices)");
    }
}

void validateMesh(const TriangleMesh& mesh, const ParamList& params, const FileLocation& where,
                  const std::string& what) {
  if (mesh.p.empty()) throw InputError(where, what + " needs vertex positions \"point3 P\"");
  checkIndexRange(mesh.indices, mesh.p.size(), params, where, what);
  if (!mesh.n.empty() && mesh.n.size() != mesh.p.size())
    throw InputError(where, what + ": \"normal N\" needs one normal per vertex");
  if (!mesh.uv.empty() && mesh.uv.size() != mesh.p.size())
    throw InputError(where, what + ": \"point2 uv\" needs one uv per vertex");
}

std::vector<std::uint32_t> readIndices(const ParamList& params, const FileLocation& where,
                                       std::size_t perPrimitive, std::size_t vertexCount,
                                       const std::string& what) {
  std::vector<std::uint32_t> indices;
  for (int i : params.getInts("indices")) {
    if (i < 0) throw InputError(params.find("indices")->where, what + ": negative vertex index");
    indices.push_back(std::uint32_t(i));
  }
  if (indices.empty()) {
    if (vertexCount != perPrimitive)
      throw InputError(where, what + " needs \"integer indices\" unless it has exactly " +
                                  std::to_string(perPrimitive) + " vertices");
    for (std::uint32_t i = 0; i < perPrimitive; ++i) indices.push_back(i);
  }
  if (indices.size() % perPrimitive != 0)
    throw InputError(
        params.find("indices")->where,
        what + ": the number of indices must be a multiple of " + std::to_string(perPrimitive));
  return indices;
}

// Vertex normals as pbrt-v4 keeps them: transformed, not normalized (interpolation weighs them
// by their lengths), and reversed by ReverseOrientation.
void toWorld(TriangleMesh& mesh, const Transform& transform, bool reverseOrientation) {
  for (Vec3f& p : mesh.p) p = transform.point(p);
  for (Vec3f& n : mesh.n) n = reverseOrientation ? -transform.normal(n) : transform.normal(n);
  mesh.flipNormals = reverseOrientation != transform.swapsHandedness();
}

// Disks and cylinders become triangle meshes with their vertices on the exact surface and
// kSegmentsPerTurn segments per full turn: the chords then deviate from the circle by at most
// 1 - cos(pi / 512) = 1.9e-5 of its radius (under 0.04 pixel for a circle as wide as a 4K image)
// and the area falls short by 2.5e-5 of it.
constexpr int kSegmentsPerTurn = 512;

int segmentsFor(float phiMax) {
  return std::max(1, int(std::ceil(kSegmentsPerTurn * phiMax / (2 * kPi))));
}

// pbrt-v4's "phimax" in degrees, clamped as it clamps it, in radians; > 0.
float readPhiMax(const ParamList& params, const std::string& what) {
  const float degrees = std::clamp(params.getFloat("phimax", 360), 0.f, 360.f);
  if (!(degrees > 0)) throw InputError(params.find("phimax")->where, what + ": phimax must be > 0");
  return degrees * kPi / 180;
}

// pbrt-v4's disk: at z = height, between innerradius and radius, phi in [0, phimax]; normal +z,
// u = phi / phimax, v = (radius - r) / (radius - innerradius).
TriangleMesh diskMesh(const ParamList& params, const FileLocation& where, const std::string& what) {
  const float radius = params.getFloat("radius", 1), inner = params.getFloat("innerradius", 0);
  const float height = params.getFloat("height", 0), phiMax = readPhiMax(params, what);
  if (!(inner >= 0 && radius > inner)) {
    const Param* bad = params.find(inner < 0 ? "innerradius" : "radius");
    throw InputError(bad ? bad->where : where, what + ": needs 0 <= innerradius < radius");
  }
  const int n = segmentsFor(phiMax);
  TriangleMesh mesh;
  auto ring = [&](float r, float v) {
    for (int i = 0; i <= n; ++i) {
      const float phi = phiMax * float(i) / float(n);
      mesh.p.push_back({r * std::cos(phi), r * std::sin(phi), height});
      mesh.uv.push_back({float(i) / float(n), v});
    }
  };
  ring(radius, 0);
  if (inner > 0) {
    ring(inner, 1);
  } else {
    // One centre vertex per segment, with that segment's middle u.
    for (int i = 0; i < n; ++i) {
      mesh.p.push_back({0, 0, height});
      mesh.uv.push_back({(float(i) + 0.5f) / float(n), 1});
    }
  }
  // Counter-clockwise seen from +z, so that pbrt-v4's winding normal is +z.
  const std::uint32_t in = std::uint32_t(n + 1);  // the inner ring's (or centres') first vertex
  for (std::uint32_t i = 0; i < std::uint32_t(n); ++i) {
    mesh.indices.insert(mesh.indices.end(), {in + i, i, i + 1});
    if (inner > 0) mesh.indices.insert(mesh.indices.end(), {in + i, i + 1, in + i + 1});
  }
  return mesh;
}

// pbrt-v4's cylinder: radius around the z axis from zmin to zmax, phi in [0, phimax]; normal
// outward, u = phi / phimax, v = (z - zmin) / (zmax - zmin). Radial vertex normals shade it as
// smoothly as the exact surface.
TriangleMesh cylinderMesh(const ParamList& params, const FileLocation& where,
                          const std::string& what) {
  const float radius = params.getFloat("radius", 1), phiMax = readPhiMax(params, what);
  const float z0 = params.getFloat("zmin", -1), z1 = params.getFloat("zmax", 1);
  const float zMin = std::min(z0, z1), zMax = std::max(z0, z1);  // as pbrt-v4 orders them
  if (!(radius > 0)) {
    const Param* bad = params.find("radius");
    throw InputError(bad ? bad->where : where, what + ": radius must be > 0");
  }
  if (!(zMax > zMin)) throw InputError(where, what + ": needs zmin != zmax");
  const int n = segmentsFor(phiMax);
  TriangleMesh mesh;
  for (int i = 0; i <= n; ++i) {
    const float phi = phiMax * float(i) / float(n), c = std::cos(phi), s = std::sin(phi);
    const float u = float(i) / float(n);
    mesh.p.insert(mesh.p.end(), {{radius * c, radius * s, zMin}, {radius * c, radius * s, zMax}});
    mesh.n.insert(mesh.n.end(), {{c, s, 0}, {c, s, 0}});
    mesh.uv.insert(mesh.uv.end(), {{u, 0}, {u, 1}});
  }
  // Bottom, bottom, top counter-clockwise seen from outside: the winding normal points out.
  for (std::uint32_t i = 0; i < std::uint32_t(n); ++i) {
    const std::uint32_t b0 = 2 * i, t0 = b0 + 1, b1 = b0 + 2, t1 = b0 + 3;
    mesh.indices.insert(mesh.indices.end(), {b0, b1, t1, b0, t1, t0});
  }
  return mesh;
}

Sphere makeSphere(float radius, const Transform& transform, bool reverseOrientation,
                  const FileLocation& where) {
  const double s = transform.uniformScale();
  if (s == 0)
    throw InputError(where,
                     "sphere: only rotations, translations and uniform scales are supported in "
                     "its transformation");
  return {transform.point({0, 0, 0}), float(radius * s), reverseOrientation};
}

// "trianglemesh" and "bilinearmesh" from their parameters, in object space.
TriangleMesh parameterMesh(const std::string& type, const ParamList& params,
                           const FileLocation& where, const std::string& what,
                           MemoryBudget* memory) {
  TriangleMesh mesh;
  mesh.p = params.getPoint3s("P");
  mesh.n = params.getPoint3s("N");
  mesh.uv = params.getPoint2s("uv");
  if (type == "trianglemesh") {
    mesh.indices = readIndices(params, where, 3, mesh.p.size(), what);
  } else {
    // Each bilinear patch (p00, p10, p01, p11) becomes two triangles with the patch's
    // orientation (its normal is dp/du x dp/dv, as in pbrt-v4).
    const std::vector<std::uint32_t> idx = readIndices(params, where, 4, mesh.p.size(), what);
    for (std::size_t k = 0; k < idx.size(); k += 4) {
      const std::uint32_t v00 = idx[k], v10 = idx[k + 1], v01 = idx[k + 2], v11 = idx[k + 3];
      mesh.indices.insert(mesh.indices.end(), {v00, v10, v11, v00, v11, v01});
    }
  }
  validateMesh(mesh, params, where, what);
  if (memory)
    memory->addGeometry(triangleMeshBytes(mesh.p.size(), mesh.indices.size() / 3), where, what);
  return mesh;
}

TriangleMesh plyMesh(const ParamList& params, const FileLocation& where, const std::string& what,
                     const std::filesystem::path& dir, MemoryBudget* memory) {
  const std::string name = params.getString("filename", "");
  if (name.empty()) throw InputError(where, what + " needs \"string filename\"");
  const std::filesystem::path file = sceneFilePath(name, dir);
  const FileLocation& fileWhere = params.find("filename")->where;
  if (memory)
    memory->addGeometry(plyMemoryEstimate(file, fileWhere), fileWhere,
                        "the PLY mesh " + file.string());
  return readPly(file, fileWhere);
}

// "loopsubdiv": the control mesh subdivided "integer levels" times.
TriangleMesh loopSubdivisionMesh(const ParamList& params, const FileLocation& where,
                                 const std::string& what, MemoryBudget* memory) {
  const std::vector<Vec3f> p = params.getPoint3s("P");
  if (p.empty()) throw InputError(where, what + " needs vertex positions \"point3 P\"");
  const std::vector<std::uint32_t> indices = readIndices(params, where, 3, p.size(), what);
  checkIndexRange(indices, p.size(), params, where, what);
  const int levels = params.getInt("levels", 3);  // pbrt-v4's default
  if (levels < 0) throw InputError(params.find("levels")->where, what + ": levels must be >= 0");
  // Each level splits every triangle in four; a closed mesh has half as many vertices.
  // Vertex indices and Embree's primitive ids are 32-bit.
  const double triangles = double(indices.size() / 3) * std::pow(4.0, levels);
  if (!(triangles <= double(std::numeric_limits<std::int32_t>::max())))
    throw InputError(params.find("levels")->where,
                     what + ": levels " + std::to_string(levels) + " would make more than " +
                         std::to_string(std::numeric_limits<std::int32_t>::max()) +
                         " triangles (32-bit indices)");
  if (memory)
    memory->addGeometry(
        triangleMeshBytes(std::size_t(triangles / 2) + p.size(), std::size_t(triangles)), where,
        what);
  return loopSubdivide(p, indices, levels, where);
}

}  // namespace

Shape createShape(const std::string& type, const ParamList& params, const FileLocation& where,
                  const Transform& transform, bool reverseOrientation,
                  const std::filesystem::path& dir, MemoryBudget* memory) {
  Shape shape;
  shape.where = where;
  const std::string what = "Shape \"" + type + "\"";
  std::optional<TriangleMesh> mesh;
  if (type == "trianglemesh" || type == "bilinearmesh") {
    mesh = parameterMesh(type, params, where, what, memory);
  } else if (type == "plymesh") {
    mesh = plyMesh(params, where, what, dir, memory);
  } else if (type == "disk") {
    mesh = diskMesh(params, where, what);
  } else if (type == "cylinder") {
    mesh = cylinderMesh(params, where, what);
  } else if (type == "loopsubdiv") {
    mesh = loopSubdivisionMesh(params, where, what, memory);
  } else if (type == "sphere") {
    const float radius = params.getFloat("radius", 1);
    if (!(radius > 0)) throw InputError(params.find("radius")->where, "sphere radius must be > 0");
    shape.geometry = makeSphere(radius, transform, reverseOrientation, where);
  } else {
    throw InputError(
        where,
        "unsupported shape type; supported: trianglemesh, plymesh, bilinearmesh, loopsubdiv, "
        "sphere, disk, cylinder",
        type);
  }
  if (mesh) {
    toWorld(*mesh, transform, reverseOrientation);
    shape.geometry = std::move(*mesh);
  }
  return shape;
}

}  // namespace molten::render
