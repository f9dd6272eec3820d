#pragma once
// The "type name" [values] parameters of one scene directive. Every lookup records the name it
// asked for, so that a parameter nobody asked for is reported as unsupported, with the list of
// the ones that are.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "geometry.h"
#include "molten/core/error.h"
#include "molten/core/rgb.h"
#include "spectrum.h"

namespace molten::render {

struct Param {
  std::string type, name;
  FileLocation where;
  std::vector<double> numbers;
  std::vector<std::string> strings;
  std::vector<bool> bools;
  std::filesystem::path dir{};  // of the scene file it is written in: files it names resolve here
  mutable bool used = false;
};

// How a spectrum parameter is reduced to RGB (spectrum.h): as an emission (pbrt-v4 scales a
// spectral light to luminance 1), or as a reflectance under D65, which is also how every other
// quantity that is not emitted (η, k, σa) is reduced.
enum class SpectrumType { Unbounded, Illuminant };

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
  // "rgb" values, a "spectrum" (a name resolved by `namedSpectrum`, which returns nullopt for
  // names it does not know and whose names `knownNames` lists for the error message; pbrt-v4's
  // stdillum-* names; a file; an inline [λ v …] list) or a "blackbody" temperature, the last
  // three reduced to RGB as `type` says.
  using NamedSpectrum = std::function<std::optional<Rgb>(const std::string&)>;
  std::optional<Rgb> getRgb(const std::string& name, SpectrumType type,
                            const NamedSpectrum& namedSpectrum = {},
                            const char* knownNames = "") const;
  // The sampled spectrum of a "spectrum" (stdillum-* name, file, inline list) or "blackbody"
  // parameter; nullopt when it is absent or given otherwise (rgb, a texture, a name that
  // `namedSpectrum` resolves).
  std::optional<Spectrum> getSpectrum(const std::string& name,
                                      const NamedSpectrum& namedSpectrum = {},
                                      const char* knownNames = "") const;
  // The name of a texture given as "texture name" "texname", if that form was used.
  std::optional<std::string> getTextureName(const std::string& name) const;
  const Param* find(const std::string& name) const;
  const std::vector<Param>& all() const { return params_; }
  // The spectrum files read by the lookups so far (inputs of the image, like its meshes).
  const std::vector<std::filesystem::path>& filesRead() const { return filesRead_; }

  // Throws (or, when lenient, warns) for each parameter no lookup asked for.
  void reportUnused(const std::string& what, bool lenient, const WarningSink& warn) const;

 private:
  const Param* lookup(const std::string& name, std::initializer_list<const char*> types) const;
  // A "spectrum" or "blackbody" parameter: the RGB of a name `namedSpectrum` knows, else the
  // sampled spectrum.
  std::variant<Rgb, Spectrum> spectrumValue(const Param& p, const NamedSpectrum& namedSpectrum,
                                            const char* knownNames) const;
  std::vector<Param> params_;
  mutable std::vector<std::string> asked_;
  mutable std::vector<std::filesystem::path> filesRead_;
};

}  // namespace molten::render
