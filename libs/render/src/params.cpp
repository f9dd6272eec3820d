#include "params.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace molten::render {

void ParamList::addDefaults(const ParamList& defaults) {
  for (const Param& d : defaults.params_)
    if (!std::any_of(params_.begin(), params_.end(),
                     [&](const Param& p) { return p.name == d.name; }))
      params_.push_back(d);
}

const Param* ParamList::find(const std::string& name) const {
  for (const Param& p : params_)
    if (p.name == name) return &p;
  return nullptr;
}

const Param* ParamList::lookup(const std::string& name,
                               std::initializer_list<const char*> types) const {
  if (std::find(asked_.begin(), asked_.end(), name) == asked_.end()) asked_.push_back(name);
  const Param* p = find(name);
  if (!p) return nullptr;
  p->used = true;
  if (std::find(types.begin(), types.end(), p->type) == types.end()) {
    std::string expected;
    for (const char* t : types)
      expected += std::string(expected.empty() ? "" : " or ") + "'" + t + "'";
    throw InputError(p->where, "parameter '" + name + "' must have type " + expected,
                     p->type + " " + name);
  }
  return p;
}

namespace {
void requireCount(const Param& p, std::size_t count, std::size_t multiple = 1) {
  const std::size_t n = p.numbers.size() + p.strings.size() + p.bools.size();
  if ((count && n != count) || n == 0 || n % multiple != 0) {
    const std::string want = count ? std::to_string(count) + " value(s)"
                                   : "a multiple of " + std::to_string(multiple) + " values";
    throw InputError(p.where,
                     "parameter '" + p.name + "' needs " + want + ", got " + std::to_string(n),
                     p.type + " " + p.name);
  }
}
// An "integer" value: whole and within int's range (a cast of 1e20 to int is undefined).
int toInt(const Param& p, double d) {
  if (d != std::floor(d) || !(d >= double(std::numeric_limits<int>::min()) &&
                              d <= double(std::numeric_limits<int>::max())))
    throw InputError(p.where, "parameter '" + p.name + "' must be an integer in int's range",
                     std::to_string(d));
  return int(d);
}
void requireNumbers(const Param& p) {
  if (!p.strings.empty() || !p.bools.empty())
    throw InputError(p.where, "parameter '" + p.name + "' needs numeric values",
                     p.type + " " + p.name);
}
}  // namespace

float ParamList::getFloat(const std::string& name, float fallback) const {
  const Param* p = lookup(name, {"float"});
  if (!p) return fallback;
  requireNumbers(*p);
  requireCount(*p, 1);
  return float(p->numbers[0]);
}

int ParamList::getInt(const std::string& name, int fallback) const {
  const Param* p = lookup(name, {"integer"});
  if (!p) return fallback;
  requireNumbers(*p);
  requireCount(*p, 1);
  return toInt(*p, p->numbers[0]);
}

bool ParamList::getBool(const std::string& name, bool fallback) const {
  const Param* p = lookup(name, {"bool"});
  if (!p) return fallback;
  requireCount(*p, 1);
  if (p->bools.empty())
    throw InputError(p->where, "parameter '" + name + "' must be true or false",
                     p->type + " " + name);
  return p->bools[0];
}

std::string ParamList::getString(const std::string& name, const std::string& fallback) const {
  const Param* p = lookup(name, {"string"});
  if (!p) return fallback;
  requireCount(*p, 1);
  if (p->strings.empty())
    throw InputError(p->where, "parameter '" + name + "' must be a quoted string",
                     p->type + " " + name);
  return p->strings[0];
}

std::vector<float> ParamList::getFloats(const std::string& name) const {
  const Param* p = lookup(name, {"float"});
  if (!p) return {};
  requireNumbers(*p);
  return {p->numbers.begin(), p->numbers.end()};
}

std::vector<std::string> ParamList::getStrings(const std::string& name) const {
  const Param* p = lookup(name, {"string"});
  if (!p) return {};
  if (!p->numbers.empty() || !p->bools.empty())
    throw InputError(p->where, "parameter '" + name + "' needs quoted strings",
                     p->type + " " + name);
  return p->strings;
}

std::vector<int> ParamList::getInts(const std::string& name) const {
  const Param* p = lookup(name, {"integer"});
  if (!p) return {};
  requireNumbers(*p);
  std::vector<int> v;
  for (double d : p->numbers) v.push_back(toInt(*p, d));
  return v;
}

std::vector<Vec3f> ParamList::getPoint3s(const std::string& name) const {
  const Param* p = lookup(name, {"point3", "point", "vector3", "vector", "normal3", "normal"});
  if (!p) return {};
  requireNumbers(*p);
  requireCount(*p, 0, 3);
  std::vector<Vec3f> v;
  for (std::size_t i = 0; i + 2 < p->numbers.size(); i += 3)
    v.push_back({float(p->numbers[i]), float(p->numbers[i + 1]), float(p->numbers[i + 2])});
  return v;
}

std::optional<Vec3f> ParamList::getPoint3(const std::string& name) const {
  const Param* p = find(name);
  std::vector<Vec3f> v = getPoint3s(name);
  if (v.empty()) return std::nullopt;
  if (v.size() != 1) throw InputError(p->where, "parameter '" + name + "' needs 3 values");
  return v[0];
}

std::vector<Vec2f> ParamList::getPoint2s(const std::string& name) const {
  const Param* p = lookup(name, {"point2", "vector2", "float"});
  if (!p) return {};
  requireNumbers(*p);
  requireCount(*p, 0, 2);
  std::vector<Vec2f> v;
  for (std::size_t i = 0; i + 1 < p->numbers.size(); i += 2)
    v.push_back({float(p->numbers[i]), float(p->numbers[i + 1])});
  return v;
}

std::variant<Rgb, Spectrum> ParamList::spectrumValue(const Param& p,
                                                      const NamedSpectrum& namedSpectrum,
                                                      const char* knownNames) const {
  if (p.type == "blackbody") {
    requireNumbers(p);
    requireCount(p, 1);
    if (!(p.numbers[0] > 0))
      throw InputError(p.where, "parameter '" + p.name + "': the temperature must be > 0 K",
                       std::to_string(p.numbers[0]));
    return Spectrum::blackbody(p.numbers[0]);
  }
  if (p.strings.empty()) {  // an inline [λ v …] list
    requireNumbers(p);
    requireCount(p, 0, 2);
    std::vector<double> lambda, value;
    for (std::size_t i = 0; i + 1 < p.numbers.size(); i += 2) {
      if (!lambda.empty() && p.numbers[i] <= lambda.back())
        throw InputError(p.where,
                         "parameter '" + p.name + "': wavelengths must increase (previous " +
                             std::to_string(lambda.back()) + " nm)",
                         std::to_string(p.numbers[i]));
      lambda.push_back(p.numbers[i]);
      value.push_back(p.numbers[i + 1]);
    }
    return Spectrum::piecewiseLinear(lambda, value);
  }
  if (p.strings.size() != 1 || !p.numbers.empty())
    throw InputError(p.where,
                     "parameter '" + p.name +
                         "' needs one spectrum name or file, or [wavelength value ...] numbers",
                     "spectrum " + p.name);
  const std::string& name = p.strings[0];
  if (namedSpectrum)
    if (auto c = namedSpectrum(name)) return *c;
  if (auto s = Spectrum::namedIlluminant(name)) return *s;
  const std::filesystem::path file = sceneFilePath(name, p.dir);
  std::error_code ec;
  if (!std::filesystem::exists(file, ec))
    throw InputError(p.where,
                     "parameter '" + p.name + "': neither a spectrum file nor a named spectrum (" +
                         std::string(*knownNames ? knownNames : "") + (*knownNames ? ", " : "") +
                         Spectrum::kIlluminantNames + ")",
                     name);
  filesRead_.push_back(file);
  return readSpectrumFile(file, p.where);
}

std::optional<Rgb> ParamList::getRgb(const std::string& name, SpectrumType type,
                                     const NamedSpectrum& namedSpectrum,
                                     const char* knownNames) const {
  const Param* p = lookup(name, {"rgb", "spectrum", "blackbody", "texture"});
  if (!p) return std::nullopt;
  if (p->type == "texture") {
    p->used = false;  // the caller reads it with getTextureName
    return std::nullopt;
  }
  if (p->type == "rgb") {
    requireNumbers(*p);
    requireCount(*p, 3);
    const Rgb c(float(p->numbers[0]), float(p->numbers[1]), float(p->numbers[2]));
    if (c.r < 0 || c.g < 0 || c.b < 0)
      throw InputError(p->where, "parameter '" + name + "' must not be negative", "rgb " + name);
    return c;
  }
  const auto value = spectrumValue(*p, namedSpectrum, knownNames);
  if (const Rgb* c = std::get_if<Rgb>(&value)) return *c;
  const Spectrum& s = std::get<Spectrum>(value);
  return type == SpectrumType::Illuminant ? emissionRgb(s) : reflectanceRgb(s);
}

std::optional<Spectrum> ParamList::getSpectrum(const std::string& name,
                                               const NamedSpectrum& namedSpectrum,
                                               const char* knownNames) const {
  const Param* p = lookup(name, {"rgb", "spectrum", "blackbody", "texture"});
  if (!p || p->type == "rgb" || p->type == "texture") {
    if (p) p->used = false;  // the caller reads it with getRgb or getTextureName
    return std::nullopt;
  }
  auto value = spectrumValue(*p, namedSpectrum, knownNames);
  if (Spectrum* s = std::get_if<Spectrum>(&value)) return std::move(*s);
  return std::nullopt;
}

std::optional<std::string> ParamList::getTextureName(const std::string& name) const {
  const Param* p = find(name);
  if (!p || p->type != "texture") return std::nullopt;
  p->used = true;
  requireCount(*p, 1);
  if (p->strings.empty())
    throw InputError(p->where, "texture parameter '" + name + "' needs a name");
  return p->strings[0];
}

void ParamList::reportUnused(const std::string& what, bool lenient, const WarningSink& warn) const {
  for (const Param& p : params_) {
    if (p.used) continue;
    std::string supported;
    for (const std::string& a : asked_) supported += (supported.empty() ? "" : ", ") + a;
    if (supported.empty()) supported = "none";
    const std::string message = "unsupported parameter \"" + p.type + " " + p.name + "\" for " +
                                what + "; supported: " + supported;
    if (!lenient) throw InputError(p.where, message);
    if (warn) warn(p.where.str() + ": warning: " + message + " (ignored: --lenient)");
  }
}

}  // namespace molten::render
