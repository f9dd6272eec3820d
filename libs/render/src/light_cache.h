#pragma once
// The per-face light power of a scene's VolumeLights, estimated once and shared through a file by
// the pieces of a split render (molten-render --light-cache, scripts/molten-farm). Every entry
// carries a content hash of all the estimate depends on, so a stale file is rejected, never used.

#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "accel.h"
#include "molten/core/error.h"
#include "volume_light.h"

namespace molten::render {

class ParamList;

// 64-bit FNV-1a: the same value for the same bytes in every run and build.
class ContentHash {
 public:
  ContentHash& bytes(const void* data, std::size_t size);
  ContentHash& text(std::string_view s);
  template <class T>
  requires std::is_trivially_copyable_v<T> ContentHash& value(const T& v) {
    return bytes(&v, sizeof v);
  }
  // The file's contents; InputError naming it when it cannot be read.
  ContentHash& file(const std::filesystem::path& path);
  std::uint64_t digest() const { return h_; }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ull;
};

// What a VolumeLight's per-face power depends on besides the scene's geometry and its grid file's
// bytes: all its parameters (powersamples, L, scale, integration...), the IOR of its surface and
// where its grid is placed.
std::uint64_t volumeLightKey(const ParamList& params, float eta, const Transform& worldFromObject);
// Every shape's geometry, the objects' and where their instances place them: interior rays may
// hit any of them.
std::uint64_t geometryKey(const std::deque<Shape>& shapes,
                          const std::vector<ObjectDefinition>& objects,
                          const std::vector<ObjectInstance>& instances);

class LightCache {
 public:
  // Reads `file` when it exists and `rewrite` is false (InputError when it is no light cache);
  // otherwise starts empty, for save() to write.
  LightCache(std::filesystem::path file, bool rewrite);

  // The face powers of the scene's emitter number `index` (`faces` of them), keyed by `key`: the
  // file's when it was read (InputError naming the file and `where` when its entry was made for
  // other content), else `estimate()`, kept for finish().
  FacePowers facePowers(std::size_t index, std::uint64_t key, std::size_t faces,
                        const FileLocation& where, const std::function<FacePowers()>& estimate);
  // After the last emitter: writes the file atomically when it was not read; when it was,
  // rejects it if it holds entries for more emitters than the scene has.
  void finish(std::size_t emitters);
  bool wasRead() const { return read_; }

 private:
  struct Entry {
    std::uint64_t key = 0;
    FacePowers powers;
  };
  [[noreturn]] void stale(const std::string& why) const;

  std::filesystem::path file_;
  bool read_ = false;
  std::vector<Entry> entries_;
};

}  // namespace molten::render
