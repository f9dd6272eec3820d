#include "light_cache.h"

#include <cinttypes>
#include <cstdio>
#include <fstream>

#include "molten/core/atomic_file.h"
#include "params.h"
#include "shapes.h"

namespace molten::render {
namespace {

// The file: this line, the entry count, then per entry its key, the face count, the total and
// its relative standard error (doubles) and the face powers (floats), in native byte order (the
// nodes of one farm share one build).
constexpr std::string_view kMagic = "molten light cache 2\n";

template <class T>
bool readValue(std::istream& in, T& v) {
  return bool(in.read(reinterpret_cast<char*>(&v), sizeof v));
}
template <class T>
void writeValue(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}

std::string hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

}  // namespace

ContentHash& ContentHash::bytes(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) h_ = (h_ ^ p[i]) * 0x100000001b3ull;
  return *this;
}

ContentHash& ContentHash::text(std::string_view s) {
  return value(s.size()).bytes(s.data(), s.size());
}

ContentHash& ContentHash::file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(FileLocation{path.string()}, "cannot read the file to hash it");
  std::vector<char> buffer(1 << 16);
  while (in.read(buffer.data(), std::streamsize(buffer.size())) || in.gcount() > 0)
    bytes(buffer.data(), std::size_t(in.gcount()));
  return *this;
}

std::uint64_t volumeLightKey(const ParamList& params, float eta, const Transform& worldFromObject) {
  ContentHash h;
  h.value(eta).value(worldFromObject.matrix());
  for (const Param& p : params.all()) {
    h.text(p.type).text(p.name).value(p.numbers.size());
    for (double v : p.numbers) h.value(v);
    h.value(p.strings.size());
    for (const std::string& s : p.strings) h.text(s);
    h.value(p.bools.size());
    for (bool b : p.bools) h.value(b);
  }
  return h.digest();
}

namespace {
void hashShapes(ContentHash& h, const std::deque<Shape>& shapes) {
  h.value(shapes.size());
  for (const Shape& shape : shapes) {
    if (const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry)) {
      h.value(mesh->p.size()).bytes(mesh->p.data(), mesh->p.size() * sizeof(Vec3f));
      h.value(mesh->n.size()).bytes(mesh->n.data(), mesh->n.size() * sizeof(Vec3f));
      h.value(mesh->indices.size())
          .bytes(mesh->indices.data(), mesh->indices.size() * sizeof(std::uint32_t));
      h.value(mesh->flipNormals);
    } else {
      const Sphere& sphere = std::get<Sphere>(shape.geometry);
      h.value(sphere.center).value(sphere.radius).value(sphere.reverseOrientation);
    }
  }
}
}  // namespace

std::uint64_t geometryKey(const std::deque<Shape>& shapes,
                          const std::vector<ObjectDefinition>& objects,
                          const std::vector<ObjectInstance>& instances) {
  ContentHash h;
  hashShapes(h, shapes);
  h.value(objects.size());
  for (const ObjectDefinition& object : objects) hashShapes(h, object.shapes);
  h.value(instances.size());
  for (const ObjectInstance& instance : instances)
    h.value(instance.object).value(instance.worldFromObject.matrix());
  return h.digest();
}

LightCache::LightCache(std::filesystem::path file, bool rewrite) : file_(std::move(file)) {
  if (rewrite || !std::filesystem::exists(file_)) return;
  std::ifstream in(file_, std::ios::binary);
  std::string magic(kMagic.size(), '\0');
  std::uint64_t count = 0;
  if (!in || !in.read(magic.data(), std::streamsize(magic.size())) || magic != kMagic ||
      !readValue(in, count))
    throw InputError(FileLocation{file_.string()},
                     "not a molten light cache (delete it, or give another --light-cache file)");
  for (std::uint64_t i = 0; i < count; ++i) {
    Entry e;
    std::uint64_t n = 0;
    if (!readValue(in, e.key) || !readValue(in, n) || n > (std::uint64_t(1) << 32) ||
        !readValue(in, e.powers.total) || !readValue(in, e.powers.relativeStandardError))
      throw InputError(FileLocation{file_.string()}, "truncated light cache (delete it)");
    e.powers.power.resize(n);
    if (!in.read(reinterpret_cast<char*>(e.powers.power.data()),
                 std::streamsize(n * sizeof(float))))
      throw InputError(FileLocation{file_.string()}, "truncated light cache (delete it)");
    entries_.push_back(std::move(e));
  }
  read_ = true;
}

void LightCache::stale(const std::string& why) const {
  throw InputError(FileLocation{file_.string()},
                   "stale light cache, not used: " + why +
                       "; delete it or recompute it (molten-render SCENE --light-cache " +
                       file_.string() + " --setup-only)");
}

FacePowers LightCache::facePowers(std::size_t index, std::uint64_t key, std::size_t faces,
                                  const FileLocation& where,
                                  const std::function<FacePowers()>& estimate) {
  if (!read_) {
    entries_.push_back({key, estimate()});
    return entries_.back().powers;
  }
  if (index >= entries_.size())
    stale("it holds " + std::to_string(entries_.size()) +
          " VolumeLights, the scene has more (the one at " + where.str() + ")");
  const Entry& e = entries_[index];
  if (e.key != key || e.powers.power.size() != faces)
    stale("it was computed for another mesh, grid, light parameters or powersamples than the "
          "VolumeLight at " + where.str() + " (content hash " + hex(e.key) + ", " +
          std::to_string(e.powers.power.size()) + " faces; the scene's: " + hex(key) + ", " +
          std::to_string(faces) + " faces)");
  return e.powers;
}

void LightCache::finish(std::size_t emitters) {
  if (read_) {
    if (entries_.size() != emitters)
      stale("it holds " + std::to_string(entries_.size()) + " VolumeLights, the scene has " +
            std::to_string(emitters));
    return;
  }
  AtomicFile out(file_);
  {
    std::ofstream f(out.tempPath(), std::ios::binary);
    f.write(kMagic.data(), std::streamsize(kMagic.size()));
    writeValue(f, std::uint64_t(entries_.size()));
    for (const Entry& e : entries_) {
      writeValue(f, e.key);
      writeValue(f, std::uint64_t(e.powers.power.size()));
      writeValue(f, e.powers.total);
      writeValue(f, e.powers.relativeStandardError);
      f.write(reinterpret_cast<const char*>(e.powers.power.data()),
              std::streamsize(e.powers.power.size() * sizeof(float)));
    }
    if (!f.flush()) throw InputError(FileLocation{file_.string()}, "cannot write the light cache");
  }
  out.commit();
}

}  // namespace molten::render
