#include "accel.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <deque>

#include "materials.h"
#include "molten/core/interrupt.h"
#include "sampler.h"

namespace molten::render {
namespace {

// pbrt-v4's alpha test of a hit at `uv` on primitive `prim` of a shape with an alpha texture,
// decided by a hash of the ray (so that a ray always decides the same). pbrt-v4 hashes the ray
// that it spawns again past each rejected hit; Embree tests the candidate hits of one ray, so
// the primitive goes into the hash to keep the decisions of different surfaces apart.
bool alphaKeepsHit(const Shape& shape, Vec2f uv, float t, const Vec3f& o, const Vec3f& d,
                   unsigned prim) {
  return alphaKeeps(
      shape.alpha->evaluate({uv, o + d * t, -d, {0, 0, 1}}),
      hashValues(floatPairBits(o.x, o.y), floatPairBits(o.z, d.x), floatPairBits(d.y, d.z), prim));
}

Vec3f rayOrigin(RTCRayN* ray, unsigned N, unsigned i) {
  return {RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)};
}
Vec3f rayDirection(RTCRayN* ray, unsigned N, unsigned i) {
  return {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)};
}

// Embree's filter for the candidate hits on a triangle mesh with alpha (camera, bounce and
// shadow rays alike).
void alphaFilter(const RTCFilterFunctionNArguments* args) {
  const auto& shape = *static_cast<const Shape*>(args->geometryUserPtr);
  const auto& mesh = std::get<TriangleMesh>(shape.geometry);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
    const Vec2f uv =
        mesh.uvAt(prim, RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i));
    if (!alphaKeepsHit(shape, uv, RTCRayN_tfar(args->ray, args->N, i),
                       rayOrigin(args->ray, args->N, i), rayDirection(args->ray, args->N, i), prim))
      args->valid[i] = 0;
  }
}

// Exact ray-sphere intersection in double precision (a user geometry in Embree).
struct SphereUserData {
  const Shape* shape;
  const Sphere& sphere() const { return std::get<Sphere>(shape->geometry); }
  bool occludes() const { return shape->material != nullptr; }  // "interface": shadows pass
};

void sphereBounds(const RTCBoundsFunctionArguments* args) {
  const auto* data = static_cast<const SphereUserData*>(args->geometryUserPtr);
  const Sphere& s = data->sphere();
  RTCBounds* b = args->bounds_o;
  const float r = s.radius * (1 + 1e-6f);
  b->lower_x = s.center.x - r;
  b->lower_y = s.center.y - r;
  b->lower_z = s.center.z - r;
  b->upper_x = s.center.x + r;
  b->upper_y = s.center.y + r;
  b->upper_z = s.center.z + r;
}

// Returns the nearest root in (tnear, tfar), or a negative value.
double sphereHit(const Sphere& s, double ox, double oy, double oz, double dx, double dy, double dz,
                 double tnear, double tfar) {
  ox -= s.center.x;
  oy -= s.center.y;
  oz -= s.center.z;
  const double a = dx * dx + dy * dy + dz * dz;
  const double b = ox * dx + oy * dy + oz * dz;
  // Discriminant via the closest point to the centre (stable for distant origins).
  const double t0 = -b / a;
  const double cx = ox + t0 * dx, cy = oy + t0 * dy, cz = oz + t0 * dz;
  const double h2 = double(s.radius) * s.radius - (cx * cx + cy * cy + cz * cz);
  if (h2 < 0) return -1;
  const double h = std::sqrt(h2 / a);
  const double tA = t0 - h, tB = t0 + h;
  if (tA > tnear && tA < tfar) return tA;
  if (tB > tnear && tB < tfar) return tB;
  return -1;
}

// The nearest hit of ray i of an Embree ray packet with the sphere that its alpha keeps, or a
// negative value.
double sphereHitN(const SphereUserData& data, RTCRayN* ray, unsigned N, unsigned i) {
  const Vec3f o = rayOrigin(ray, N, i), d = rayDirection(ray, N, i);
  const Sphere& s = data.sphere();
  double tNear = RTCRayN_tnear(ray, N, i);
  for (int root = 0; root < 2; ++root) {
    const double t = sphereHit(s, o.x, o.y, o.z, d.x, d.y, d.z, tNear, RTCRayN_tfar(ray, N, i));
    if (t < 0 || !data.shape->alpha) return t;
    const Vec3f p = o + d * float(t);
    // Each root decides apart, as the far side of a sphere does for pbrt-v4's spawned ray.
    if (alphaKeepsHit(*data.shape, Sphere::uvAt(normalize(p - s.center)), float(t), o, d, unsigned(root)))
      return t;
    tNear = t;
  }
  return -1;
}

void sphereIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* data = static_cast<const SphereUserData*>(args->geometryUserPtr);
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (!args->valid[i]) continue;
    const double t = sphereHitN(*data, ray, args->N, i);
    if (t < 0) continue;
    RTCRayN_tfar(ray, args->N, i) = float(t);
    RTCHitN_u(hit, args->N, i) = 0;
    RTCHitN_v(hit, args->N, i) = 0;
    RTCHitN_primID(hit, args->N, i) = args->primID;
    RTCHitN_geomID(hit, args->N, i) = args->geomID;
    RTCHitN_instID(hit, args->N, i, 0) = args->context->instID[0];
  }
}

void sphereOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* data = static_cast<const SphereUserData*>(args->geometryUserPtr);
  if (!data->occludes()) return;
  for (unsigned i = 0; i < args->N; ++i)
    if (args->valid[i] && sphereHitN(*data, args->ray, args->N, i) >= 0)
      RTCRayN_tfar(args->ray, args->N, i) = -std::numeric_limits<float>::infinity();
}

// Shadow rays pass through "interface" triangle meshes.
void ignoreForShadows(const RTCFilterFunctionNArguments* args) {
  for (unsigned i = 0; i < args->N; ++i) args->valid[i] = 0;
}

}  // namespace

struct Accel::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<RTCScene> objectScenes;  // by object; null for one that no instance shows
  std::deque<SphereUserData> sphereData;  // a deque: the geometries point into it
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    for (RTCScene object : objectScenes)
      if (object) rtcReleaseScene(object);
    if (device) rtcReleaseDevice(device);
  }

  RTCScene newScene() const {
    RTCScene s = rtcNewScene(device);
    rtcSetSceneFlags(s, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    return s;
  }
  // Attaches shape i of `shapes` to `target` as geometry i.
  void attachShapes(RTCScene target, const std::deque<Shape>& shapes);
  // Places `object` in the top-level scene as geometry `id`.
  void attachInstance(RTCScene object, const Transform& worldFromObject, unsigned id) const;
  void commit(RTCScene target, const std::function<bool()>& stopRequested) const;
};

void Accel::Impl::attachShapes(RTCScene target, const std::deque<Shape>& shapes) {
  for (std::size_t id = 0; id < shapes.size(); ++id) {
    const Shape& shape = shapes[id];
    RTCGeometry geom;
    if (const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry)) {
      geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh->p.size()));
      for (std::size_t i = 0; i < mesh->p.size(); ++i) {
        v[3 * i] = mesh->p[i].x;
        v[3 * i + 1] = mesh->p[i].y;
        v[3 * i + 2] = mesh->p[i].z;
      }
      auto* idx = static_cast<std::uint32_t*>(
          rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                  3 * sizeof(std::uint32_t), mesh->triangleCount()));
      std::copy(mesh->indices.begin(), mesh->indices.end(), idx);
      if (shape.alpha) {
        rtcSetGeometryUserData(geom, const_cast<Shape*>(&shape));
        rtcSetGeometryIntersectFilterFunction(geom, alphaFilter);
      }
      if (!shape.material)
        rtcSetGeometryOccludedFilterFunction(geom, ignoreForShadows);
      else if (shape.alpha)
        rtcSetGeometryOccludedFilterFunction(geom, alphaFilter);
    } else {
      sphereData.push_back({&shape});
      geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
      rtcSetGeometryUserPrimitiveCount(geom, 1);
      rtcSetGeometryUserData(geom, &sphereData.back());
      rtcSetGeometryBoundsFunction(geom, sphereBounds, nullptr);
      rtcSetGeometryIntersectFunction(geom, sphereIntersect);
      rtcSetGeometryOccludedFunction(geom, sphereOccluded);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(target, geom, unsigned(id));
    rtcReleaseGeometry(geom);
  }
}

void Accel::Impl::attachInstance(RTCScene object, const Transform& worldFromObject,
                                 unsigned id) const {
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
  rtcSetGeometryInstancedScene(geom, object);
  float xfm[12];  // the affine part, column by column
  const Transform::Matrix& m = worldFromObject.matrix();
  for (int col = 0; col < 4; ++col)
    for (int row = 0; row < 3; ++row) xfm[3 * col + row] = float(m[row][col]);
  rtcSetGeometryTransform(geom, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
  rtcCommitGeometry(geom);
  rtcAttachGeometryByID(scene, geom, id);
  rtcReleaseGeometry(geom);
}

// Embree calls this during the build; returning false cancels it.
bool buildMayContinue(void* stopRequested, double) {
  const auto& stop = *static_cast<const std::function<bool()>*>(stopRequested);
  return !stop();
}

void Accel::Impl::commit(RTCScene target, const std::function<bool()>& stopRequested) const {
  if (stopRequested)
    rtcSetSceneProgressMonitorFunction(target, buildMayContinue,
                                       const_cast<std::function<bool()>*>(&stopRequested));
  rtcCommitScene(target);
  stopIfRequested(stopRequested, "building the BVH");
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE)
    throw std::runtime_error("Embree failed to build the scene");
}

Accel::Accel(const std::deque<Shape>& shapes, const std::vector<ObjectDefinition>& objects,
             const std::vector<ObjectInstance>& instances,
             const std::function<bool()>& stopRequested)
    : impl_(std::make_unique<Impl>()), shapes_(&shapes), objects_(&objects),
      instances_(&instances) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device) throw std::runtime_error("cannot create the Embree device");
  impl_->scene = impl_->newScene();
  impl_->attachShapes(impl_->scene, shapes);
  for (const Shape& shape : shapes) bounds_.extend(shape.bounds());
  // One BVH per object that an instance shows, built before the instances refer to it.
  impl_->objectScenes.assign(objects.size(), nullptr);
  std::vector<Bounds3f> objectBounds(objects.size());
  for (const ObjectInstance& instance : instances) {
    const ObjectDefinition& object = objects[instance.object];
    RTCScene& objectScene = impl_->objectScenes[instance.object];
    if (objectScene || object.shapes.empty()) continue;
    objectScene = impl_->newScene();
    impl_->attachShapes(objectScene, object.shapes);
    impl_->commit(objectScene, stopRequested);
    for (const Shape& shape : object.shapes) objectBounds[instance.object].extend(shape.bounds());
  }
  // Instance i is geometry shapes.size() + i of the top-level scene.
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const ObjectInstance& instance = instances[i];
    RTCScene objectScene = impl_->objectScenes[instance.object];
    if (!objectScene) continue;  // an empty object, as pbrt-v4 skips it
    impl_->attachInstance(objectScene, instance.worldFromObject, unsigned(shapes.size() + i));
    bounds_.extend(instance.worldFromObject.bounds(objectBounds[instance.object]));
  }
  impl_->commit(impl_->scene, stopRequested);
}

const Shape& Accel::shape(const RayHit& hit) const {
  if (hit.instance == kNoInstance) return (*shapes_)[hit.shape];
  return (*objects_)[(*instances_)[hit.instance].object].shapes[hit.shape];
}

SurfaceInteraction Accel::interaction(const RayHit& hit, const Vec3f& o, const Vec3f& d,
                                      bool withUv) const {
  const Shape& s = shape(hit);
  if (hit.instance == kNoInstance)
    return s.interaction(hit.prim, hit.u, hit.v, o, d, hit.t, withUv);
  // Embree intersected the object-space ray, whose parameter t is the world ray's.
  const Transform& worldFromObject = (*instances_)[hit.instance].worldFromObject;
  const Transform objectFromWorld = worldFromObject.inverse();
  const SurfaceInteraction local = s.interaction(
      hit.prim, hit.u, hit.v, objectFromWorld.point(o), objectFromWorld.vector(d), hit.t, withUv);
  SurfaceInteraction si = local;
  si.p = worldFromObject.point(local.p);
  si.pError = worldFromObject.pointError(local.p, local.pError);
  si.ns = normalize(worldFromObject.normal(local.ns));
  // The oriented geometric normal goes through the inverse transpose like any normal (a
  // flattened copy's winding normal and its handedness flip give the same); facing it toward
  // the shading normal again in world space is what a flattened copy's interaction does.
  si.n = faceForward(normalize(worldFromObject.normal(local.n)), si.ns);
  return si;
}

SurfacePartials Accel::partials(const RayHit& hit, const SurfaceInteraction& si) const {
  const Shape& s = shape(hit);
  if (hit.instance == kNoInstance) return s.partials(hit.prim, si);
  const Transform& worldFromObject = (*instances_)[hit.instance].worldFromObject;
  const Transform objectFromWorld = worldFromObject.inverse();
  SurfaceInteraction local = si;
  local.p = objectFromWorld.point(si.p);
  local.n = normalize(objectFromWorld.normal(si.n));
  local.ns = normalize(objectFromWorld.normal(si.ns));
  SurfacePartials d = s.partials(hit.prim, local);
  // Tangents as vectors; the normal's derivatives through the inverse transpose, as pbrt-v4.
  for (Vec3f* v : {&d.dpdu, &d.dpdv, &d.dpdus, &d.dpdvs}) *v = worldFromObject.vector(*v);
  for (Vec3f* n : {&d.dndus, &d.dndvs}) *n = worldFromObject.normal(*n);
  return d;
}

Accel::~Accel() = default;

void* Accel::embreeScene() const { return impl_->scene; }

bool Accel::intersect(const Vec3f& o, const Vec3f& d, float tMax, RayHit* hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = o.x;
  rh.ray.org_y = o.y;
  rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x;
  rh.ray.dir_y = d.y;
  rh.ray.dir_z = d.z;
  rh.ray.tnear = 0;
  rh.ray.tfar = tMax;
  rh.ray.time = 0;
  rh.ray.mask = 0xffffffff;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit->t = rh.ray.tfar;
  const bool instanced = rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID;
  hit->instance = instanced ? std::uint32_t(rh.hit.instID[0] - shapes_->size()) : kNoInstance;
  hit->shape = rh.hit.geomID;
  hit->prim = rh.hit.primID;
  hit->u = rh.hit.u;
  hit->v = rh.hit.v;
  return true;
}

bool Accel::occluded(const Vec3f& o, const Vec3f& d, float tMax) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = o.x;
  ray.org_y = o.y;
  ray.org_z = o.z;
  ray.dir_x = d.x;
  ray.dir_y = d.y;
  ray.dir_z = d.z;
  ray.tnear = 0;
  ray.tfar = tMax;
  ray.time = 0;
  ray.mask = 0xffffffff;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0;
}

}  // namespace molten::render
