#pragma once
// The "type name" [values] parameters of one scene directive. Every lookup records the name it
// asked for, so that a parameter nobody asked for is reported as unsupported, with the list of
// the ones that are.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "geometry.h"
#include "molten/core/error.h"
#include "molten/core/rgb.h"

namespace molten::render {

struct Param {
  std::string type, name;
  FileLocation where;
  std::vector<double> numbers;
  std::vector<std::string> strings;
  std::vector<bool> bools;
  mutable bool used = false;
};

using WarningSink = std::function<void(const std::string&)>;

// A file named in a scene: absolute, or relative to the directory of the scene file naming it.
inline std::filesystem::path sceneFilePath(const std::string& name,
                                           const std::filesystem::path& dir) {
  return std::filesystem::path(name).is_absolute() ? std::filesystem::path(name) : dir / name;
}

class ParamList {
 public:
  ParamList() = default;
  explicit ParamList(std::vector<Param> params) : params_(std::move(params)) {}

  // Adds defaults (from an Attribute directive) for names not given explicitly.
  void addDefaults(const ParamList& defaults);
  void add(Param p) { params_.push_back(std::move(p)); }

  float getFloat(const std::string& name, float fallback) const;
  int getInt(const std::string& name, int fallback) const;
  bool getBool(const std::string& name, bool fallback) const;
  std::string getString(const std::string& name, const std::string& fallback) const;
  std::vector<float> getFloats(const std::string& name) const;
  std::vector<std::string> getStrings(const std::string& name) const;
  std::vector<int> getInts(const std::string& name) const;
  std::vector<Vec3f> getPoint3s(const std::string& name) const;  // point3 / vector3 / normal
  std::vector<Vec2f> getPoint2s(const std::string& name) const;
  std::optional<Vec3f> getPoint3(const std::string& name) const;
  // "rgb" values, or a named "spectrum" resolved by `namedSpectrum` (returns nullopt if unknown;
  // `knownNames` lists the names for the error message).
  std::optional<Rgb> getRgb(
      const std::string& name,
      const std::function<std::optional<Rgb>(const std::string&)>& namedSpectrum = {},
      const char* knownNames = "") const;
  // The name of a texture given as "texture name" "texname", if that form was used.
  std::optional<std::string> getTextureName(const std::string& name) const;
  const Param* find(const std::string& name) const;
  const std::vector<Param>& all() const { return params_; }

  // Throws (or, when lenient, warns) for each parameter no lookup asked for.
  void reportUnused(const std::string& what, bool lenient, const WarningSink& warn) const;

 private:
  const Param* lookup(const std::string& name, std::initializer_list<const char*> types) const;
  std::vector<Param> params_;
  mutable std::vector<std::string> asked_;
};

}  // namespace molten::render
