// The pbrt-v4 scene parser: directives, graphics state, named materials/textures/coordinate
// systems, objects and their instances, Include/Import. Unsupported things are errors.

#include <charconv>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>

#include "molten/core/interrupt.h"
#include "scene_data.h"
#include "tokenizer.h"

namespace molten::render {
namespace {

struct GraphicsState {
  Transform ctm;
  bool reverseOrientation = false;
  const Material* material = nullptr;
  std::optional<AreaLightSpec> areaLight;
  std::map<std::string, ParamList> attributes;  // "shape", "light", "material", "texture"
  bool endTimeOnly = false;  // --lenient after ActiveTransform EndTime: transforms are ignored
};

struct Source {
  Tokenizer tokenizer;
  std::filesystem::path dir;
  std::filesystem::path canonical;  // of the file being read, to refuse a recursive Include
};

class Parser {
 public:
  Parser(SceneData& scene, bool lenient, const WarningSink& warn,
         const std::function<bool()>& stopRequested)
      : scene_(scene), lenient_(lenient), warn_(warn), stopRequested_(stopRequested) {
    scene_.materials.push_back(createMaterial("diffuse", {}, {}, textures_));
    state_.material = scene_.materials.back().get();
  }

  void parse(const std::string& text, const std::string& name, const std::filesystem::path& dir) {
    std::error_code ec;
    const std::filesystem::path self =
        std::filesystem::is_regular_file(name, ec) ? std::filesystem::canonical(name, ec) : "";
    sources_.push_back({Tokenizer(text, name), dir, ec ? "" : self});
    while (auto token = next()) {
      stopIfRequested(stopRequested_, "loading the scene");  // also after each mesh and grid
      directive(*token);
    }
    if (!stack_.empty())
      throw InputError(stack_.back().where, std::string(stack_.back().opener) +
                                                " without a matching " +
                                                std::string(closerOf(stack_.back().opener)));
    if (!inWorld_) throw InputError(FileLocation{name}, "the scene has no WorldBegin");
    resolveInstances();
  }

 private:
  // What AttributeBegin, TransformBegin and ObjectBegin save, and which of them saved it.
  struct SavedState {
    GraphicsState state;
    FileLocation where;
    std::string_view opener;
  };
  static std::string_view closerOf(std::string_view opener) {
    return opener == "AttributeBegin"   ? "AttributeEnd"
           : opener == "TransformBegin" ? "TransformEnd"
                                        : "ObjectEnd";
  }
  // The error for `closer` (AttributeEnd, TransformEnd or ObjectEnd) when the innermost open
  // block is not its own, as pbrt-v4 refuses mismatched nesting.
  void requireInnermost(const Token& closer, std::string_view opener) const {
    if (stack_.empty() || stack_.back().opener == opener) return;
    throw InputError(closer.where, "'" + closer.text + "' while the " +
                                       std::string(stack_.back().opener) + " at " +
                                       stack_.back().where.str() +
                                       " is open (mismatched nesting)");
  }

  // --- tokens ---
  std::optional<Token> next() {
    if (peeked_) {
      auto t = std::move(peeked_);
      peeked_.reset();
      return t;
    }
    while (!sources_.empty()) {
      if (auto t = sources_.back().tokenizer.next()) return t;
      sources_.pop_back();
    }
    return std::nullopt;
  }
  const Token* peek() {
    if (!peeked_) peeked_ = next();
    return peeked_ ? &*peeked_ : nullptr;
  }
  Token expect(const Token& after, const char* what) {
    auto t = next();
    if (!t)
      throw InputError(after.where,
                       std::string("expected ") + what + " after '" + after.text + "'");
    return *t;
  }
  std::string expectString(const Token& after, const char* what) {
    Token t = expect(after, what);
    if (!t.quoted)
      throw InputError(t.where, std::string("expected ") + what + " in quotes", t.text);
    return t.text;
  }
  static double toNumber(const Token& t) {
    double v = 0;
    const char* b = t.text.data();
    const char* e = b + t.text.size();
    if (!t.text.empty() && *b == '+') ++b;
    auto [ptr, ec] = std::from_chars(b, e, v);
    if (t.quoted || ec != std::errc() || ptr != e)
      throw InputError(t.where, "expected a number", t.text);
    if (!std::isfinite(v)) throw InputError(t.where, "expected a finite number", t.text);
    return v;
  }
  double expectNumber(const Token& after) { return toNumber(expect(after, "a number")); }
  // n numbers, optionally inside brackets.
  std::vector<double> expectNumbers(const Token& after, std::size_t n) {
    std::vector<double> v;
    const Token* p = peek();
    const bool bracket = p && p->is("[");
    if (bracket) next();
    for (std::size_t i = 0; i < n; ++i) v.push_back(expectNumber(after));
    if (bracket) {
      Token close = expect(after, "']'");
      if (!close.is("]"))
        throw InputError(close.where, "expected ']' after " + std::to_string(n) + " numbers",
                         close.text);
    }
    return v;
  }

  ParamList parameters() {
    ParamList list;
    while (const Token* p = peek()) {
      if (!p->quoted) break;
      Token decl = *next();
      std::istringstream words(decl.text);
      Param param;
      std::string extra;
      words >> param.type >> param.name >> extra;
      if (param.name.empty() || !extra.empty())
        throw InputError(decl.where, "expected a parameter declaration \"type name\"", decl.text);
      static const char* const types[] = {
          "integer", "float",  "point2", "vector2", "point3",  "vector3", "normal3",  "normal",
          "point",   "vector", "bool",   "string",  "texture", "rgb",     "spectrum", "blackbody"};
      if (std::find_if(std::begin(types), std::end(types),
                       [&](const char* t) { return param.type == t; }) == std::end(types))
        throw InputError(decl.where,
                         "unknown parameter type '" + param.type +
                             "'; supported: integer, float, point2, vector2, point3, vector3, "
                             "normal3, bool, string, texture, rgb, spectrum",
                         decl.text);
      param.where = decl.where;
      param.dir = sources_.back().dir;
      auto addValue = [&](const Token& v) {
        if (v.quoted) {
          if (param.type == "bool" && (v.text == "true" || v.text == "false"))
            param.bools.push_back(v.text == "true");
          else
            param.strings.push_back(v.text);
        } else if (v.text == "true" || v.text == "false") {
          param.bools.push_back(v.text == "true");
        } else {
          param.numbers.push_back(toNumber(v));
        }
      };
      Token value = expect(decl, "a parameter value");
      if (value.is("[")) {
        while (true) {
          Token v = expect(decl, "']'");
          if (v.is("]")) break;
          addValue(v);
        }
      } else {
        addValue(value);
      }
      const bool stringType = param.type == "string" || param.type == "texture";
      if (stringType && (!param.numbers.empty() || !param.bools.empty()))
        throw InputError(decl.where, "parameter '" + param.name + "' needs quoted strings",
                         decl.text);
      if (!stringType && param.type != "spectrum" && param.type != "bool" && !param.strings.empty())
        throw InputError(decl.where, "parameter '" + param.name + "' needs numbers", decl.text);
      list.add(std::move(param));
    }
    return list;
  }

  void check(const ParamList& params, const std::string& what) {
    params.reportUnused(what, lenient_, warn_);
    for (const std::filesystem::path& file : params.filesRead()) scene_.inputFiles.push_back(file);
  }
  void requireWorld(const Token& t) const {
    if (!inWorld_) throw InputError(t.where, "'" + t.text + "' is only allowed after WorldBegin");
  }
  void requireOptions(const Token& t) const {
    if (inWorld_) throw InputError(t.where, "'" + t.text + "' is only allowed before WorldBegin");
  }
  void concat(const Transform& t) { setTransform(state_.ctm * t); }
  // With --lenient, transforms that pbrt-v4 applies to the end of the shutter interval only
  // (ActiveTransform EndTime) are ignored: the scene is rendered at its start time.
  void setTransform(const Transform& t) {
    if (!state_.endTimeOnly) state_.ctm = t;
  }
  ParamList withAttributes(ParamList params, const std::string& target) const {
    auto it = state_.attributes.find(target);
    if (it != state_.attributes.end()) params.addDefaults(it->second);
    return params;
  }

  // --- directives ---
  // Where a directive may appear: anywhere, only before WorldBegin (the rendering options) or
  // only after it (the world).
  enum class Block { Any, Options, World };
  struct Directive {
    void (Parser::*handle)(const Token&);
    Block block;
  };

  // From each directive's name to the method that reads it, as pbrt-v4's parser hands each one
  // to a ParserTarget method. Sorted, so the "supported" list of the error below is too.
  static const std::map<std::string, Directive, std::less<>>& directives() {
    static const std::map<std::string, Directive, std::less<>> table = {
        {"ActiveTransform", {&Parser::activeTransform, Block::Any}},
        {"AreaLightSource", {&Parser::areaLightSource, Block::World}},
        {"Attribute", {&Parser::attribute, Block::World}},
        {"AttributeBegin", {&Parser::attributeBegin, Block::Any}},
        {"AttributeEnd", {&Parser::attributeEnd, Block::Any}},
        {"Camera", {&Parser::camera, Block::Options}},
        {"ConcatTransform", {&Parser::transformMatrix, Block::Any}},
        {"CoordSysTransform", {&Parser::coordSysTransform, Block::Any}},
        {"CoordinateSystem", {&Parser::coordinateSystem, Block::Any}},
        {"Film", {&Parser::film, Block::Options}},
        {"Identity", {&Parser::identity, Block::Any}},
        {"Import", {&Parser::include, Block::Any}},
        {"Include", {&Parser::include, Block::Any}},
        {"Integrator", {&Parser::integrator, Block::Options}},
        {"LightSource", {&Parser::lightSource, Block::World}},
        {"LookAt", {&Parser::lookAt, Block::Any}},
        {"MakeNamedMaterial", {&Parser::makeNamedMaterial, Block::World}},
        {"MakeNamedMedium", {&Parser::medium, Block::Any}},
        {"Material", {&Parser::setMaterial, Block::World}},
        {"MediumInterface", {&Parser::medium, Block::Any}},
        {"NamedMaterial", {&Parser::namedMaterial, Block::World}},
        {"ObjectBegin", {&Parser::objectBegin, Block::World}},
        {"ObjectEnd", {&Parser::objectEnd, Block::World}},
        {"ObjectInstance", {&Parser::objectInstance, Block::World}},
        {"Option", {&Parser::option, Block::Any}},
        {"PixelFilter", {&Parser::pixelFilter, Block::Options}},
        {"ReverseOrientation", {&Parser::reverseOrientation, Block::Any}},
        {"Rotate", {&Parser::rotate, Block::Any}},
        {"Sampler", {&Parser::sampler, Block::Options}},
        {"Scale", {&Parser::scale, Block::Any}},
        {"Shape", {&Parser::shape, Block::World}},
        {"Texture", {&Parser::texture, Block::World}},
        {"Transform", {&Parser::transformMatrix, Block::Any}},
        {"TransformBegin", {&Parser::attributeBegin, Block::Any}},
        {"TransformEnd", {&Parser::attributeEnd, Block::Any}},
        {"TransformTimes", {&Parser::transformTimes, Block::Any}},
        {"Translate", {&Parser::translate, Block::Any}},
        {"WorldBegin", {&Parser::worldBegin, Block::Options}},
    };
    return table;
  }

  void directive(const Token& t) {
    if (t.quoted) throw InputError(t.where, "expected a directive", t.text);
    const auto found = directives().find(t.text);
    if (found == directives().end()) {
      std::string supported;
      for (const auto& [name, handler] : directives())
        supported += (supported.empty() ? "" : ", ") + name;
      throw InputError(t.where, "unsupported directive; supported: " + supported, t.text);
    }
    const Directive& d = found->second;
    if (d.block == Block::Options) requireOptions(t);
    if (d.block == Block::World) requireWorld(t);
    (this->*d.handle)(t);
  }

  // The directory that relative file names of the directive being read resolve against: read
  // before its parameters, which may end an included file.
  std::filesystem::path currentDir() const { return sources_.empty() ? "." : sources_.back().dir; }

  // Include and Import (pbrt-v4's Import may be read in parallel; here it is an Include).
  void include(const Token& t) {
    const std::filesystem::path dir = currentDir();
    const std::string name = expectString(t, "a file name");
    const std::filesystem::path file = sceneFilePath(name, dir);
    std::error_code ec;
    // Not a device or a pipe: "/dev/zero" or "/dev/stdin" would never end.
    if (!std::filesystem::is_regular_file(file, ec))
      throw InputError(t.where, "cannot open the included file", file.string());
    const std::filesystem::path canonical = std::filesystem::canonical(file, ec);
    for (const Source& s : sources_)
      if (!ec && s.canonical == canonical)
        throw InputError(t.where, "recursive " + t.text + ": the file is already being read",
                         file.string());
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(t.where, "cannot open the included file", file.string());
    std::stringstream ss;
    ss << in.rdbuf();
    sources_.push_back({Tokenizer(ss.str(), file.string()), file.parent_path(), canonical});
    scene_.inputFiles.push_back(file);
  }

  // --- transforms ---
  void translate(const Token& t) {
    auto v = expectNumbers(t, 3);
    concat(Transform::translate({v[0], v[1], v[2]}));
  }

  void scale(const Token& t) {
    auto v = expectNumbers(t, 3);
    if (v[0] == 0 || v[1] == 0 || v[2] == 0) throw InputError(t.where, "Scale by zero");
    concat(Transform::scale({v[0], v[1], v[2]}));
  }

  void rotate(const Token& t) {
    auto v = expectNumbers(t, 4);
    if (v[1] == 0 && v[2] == 0 && v[3] == 0) throw InputError(t.where, "Rotate about a zero axis");
    concat(Transform::rotate(v[0], {v[1], v[2], v[3]}));
  }

  void lookAt(const Token& t) {
    auto v = expectNumbers(t, 9);
    Transform look;
    if (!Transform::lookAt({v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]}, &look))
      throw InputError(
          t.where, "LookAt: the eye equals the target, or 'up' is parallel to the view direction");
    concat(look);
  }

  // Transform (replaces the CTM) and ConcatTransform (multiplies it).
  void transformMatrix(const Token& t) {
    auto v = expectNumbers(t, 16);
    Transform::Matrix m;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) m[i][j] = v[std::size_t(j * 4 + i)];  // pbrt's transposed order
    Transform tr;
    if (!Transform::fromMatrix(m, &tr))
      throw InputError(t.where, t.text + ": the matrix is singular");
    if (t.text == "Transform")
      setTransform(tr);
    else
      concat(tr);
  }

  void identity(const Token&) { setTransform(Transform()); }

  void coordinateSystem(const Token& t) {
    coordinateSystems_[expectString(t, "a name")] = state_.ctm;
  }

  void coordSysTransform(const Token& t) {
    Token name = expect(t, "a name");
    auto it = coordinateSystems_.find(name.text);
    if (it == coordinateSystems_.end())
      throw InputError(name.where, "unknown coordinate system", name.text);
    setTransform(it->second);
  }

  void activeTransform(const Token& t) {
    Token which = expect(t, "StartTime, EndTime or All");
    if (which.text != "StartTime" && which.text != "EndTime" && which.text != "All")
      throw InputError(which.where, "expected StartTime, EndTime or All after ActiveTransform",
                       which.text);
    if (which.text != "All")
      unsupported(t.where, "ActiveTransform " + which.text, "motion blur",
                  "rendered at the start time, without motion blur");
    state_.endTimeOnly = which.text == "EndTime";
  }

  void transformTimes(const Token& t) {
    expectNumbers(t, 2);  // the shutter interval: without ActiveTransform it changes nothing
  }

  // --- graphics state ---
  void reverseOrientation(const Token&) { state_.reverseOrientation = !state_.reverseOrientation; }

  // AttributeBegin saves the whole graphics state, TransformBegin only the transform.
  void attributeBegin(const Token& t) {
    stack_.push_back(
        {state_, t.where, t.text == "TransformBegin" ? "TransformBegin" : "AttributeBegin"});
  }

  void attributeEnd(const Token& t) {
    const bool transformEnd = t.text == "TransformEnd";
    const std::string_view opener = transformEnd ? "TransformBegin" : "AttributeBegin";
    if (stack_.empty() || stack_.back().opener != opener) {
      if (!stack_.empty() && stack_.back().opener == "ObjectBegin") requireInnermost(t, opener);
      throw InputError(t.where, "'" + t.text + "' without a matching '" + std::string(opener) + "'");
    }
    if (transformEnd)
      state_.ctm = stack_.back().state.ctm;
    else
      state_ = stack_.back().state;
    stack_.pop_back();
  }

  void option(const Token&) {
    ParamList params = parameters();
    if (params.find("seed")) scene_.sampler.seed = std::uint64_t(params.getInt("seed", 0));
    for (const char* ignored :
         {"disablepixeljitter", "disabletexturefiltering", "disablewavelengthjitter",
          "forcediffuse", "pixelstats", "wavefront", "rendercoordsys", "displacementedgescale"})
      if (const Param* p = params.find(ignored)) {
        p->used = true;
        if (warn_)
          warn_(p->where.str() + ": warning: Option \"" + ignored + "\" has no effect here");
      }
    check(params, "Option");
  }

  void worldBegin(const Token&) {
    inWorld_ = true;
    state_.ctm = Transform();
    coordinateSystems_["world"] = state_.ctm;
  }

  void attribute(const Token& t) {
    Token target = expect(t, "an attribute target");
    if (!target.quoted || (target.text != "shape" && target.text != "light" &&
                           target.text != "material" && target.text != "texture"))
      throw InputError(target.where,
                       "unsupported Attribute target; supported: shape, light, material, texture",
                       target.text);
    ParamList params = parameters();
    ParamList& attributes = state_.attributes[target.text];
    params.addDefaults(attributes);
    attributes = params;
  }

  // --- materials and textures ---
  void setMaterial(const Token& t) {
    const std::string type = expectString(t, "a material type");
    state_.material = material(type, withAttributes(parameters(), "material"), t.where);
  }

  void makeNamedMaterial(const Token& t) {
    const std::string name = expectString(t, "a material name");
    ParamList params = withAttributes(parameters(), "material");
    const std::string type = params.getString("type", "");
    if (type.empty()) throw InputError(t.where, "MakeNamedMaterial needs \"string type\"", name);
    namedMaterials_[name] = material(type, params, t.where);
  }

  void namedMaterial(const Token& t) {
    Token name = expect(t, "a material name");
    auto it = namedMaterials_.find(name.text);
    if (it == namedMaterials_.end())
      throw InputError(name.where, "undefined named material", name.text);
    state_.material = it->second;
  }

  void texture(const Token& t) {
    const std::filesystem::path dir = currentDir();
    const std::string name = expectString(t, "a texture name");
    Token kind = expect(t, "a texture type");
    const std::string className = expectString(t, "a texture class");
    ParamList params = withAttributes(parameters(), "texture");
    addTexture(textures_, name, kind.text, kind.where, className, params, t.where, state_.ctm,
               dir);
    check(params, "Texture \"" + className + "\"");
    noteInputFile(params, dir);
  }

  // --- lights ---
  void areaLightSource(const Token& t) {
    const std::filesystem::path dir = currentDir();
    const std::string type = expectString(t, "an area light type");
    if (type != "diffuse" && type != "volume")
      throw InputError(t.where, "unsupported area light type; supported: diffuse, volume", type);
    state_.areaLight = AreaLightSpec{type, withAttributes(parameters(), "light"), t.where, dir};
  }

  void lightSource(const Token& t) {
    const std::filesystem::path dir = currentDir();
    const std::string type = expectString(t, "a light type");
    ParamList params = withAttributes(parameters(), "light");
    if (currentObject_ && warn_)
      warn_(t.where.str() +
            ": warning: a LightSource inside ObjectBegin/ObjectEnd is one light, placed where it "
            "is defined, not one per ObjectInstance (as in pbrt-v4)");
    addLight(createLight(type, params, t.where, state_.ctm, dir));
    check(params, "LightSource \"" + type + "\"");
    noteInputFile(params, dir);
  }

  // --- objects and their instances (accel.h) ---
  void objectBegin(const Token& t) {
    const std::string name = expectString(t, "an object name");
    refuseNesting(t, name);
    if (auto it = objectIndex_.find(name); it != objectIndex_.end())
      throw InputError(t.where,
                       "object defined twice (first at " + scene_.objects[it->second].where.str() +
                           ")",
                       name);
    stack_.push_back({state_, t.where, "ObjectBegin"});
    currentObject_ = std::uint32_t(scene_.objects.size());
    objectIndex_.emplace(name, *currentObject_);
    scene_.objects.push_back({name, t.where, {}});
  }

  void objectEnd(const Token& t) {
    if (!currentObject_) throw InputError(t.where, "ObjectEnd without ObjectBegin");
    requireInnermost(t, "ObjectBegin");
    currentObject_.reset();
    state_ = stack_.back().state;
    stack_.pop_back();
  }

  ObjectDefinition& object() { return scene_.objects[*currentObject_]; }

  // ObjectBegin and ObjectInstance inside an object's definition, which pbrt-v4 refuses too.
  void refuseNesting(const Token& t, const std::string& name) {
    if (!currentObject_) return;
    throw InputError(t.where,
                     t.text + " inside the definition of object \"" + object().name +
                         "\" (ObjectBegin at " + object().where.str() +
                         "): objects cannot be nested",
                     name);
  }

  // As in pbrt-v4, an instance may come before the object's definition: names are resolved
  // after the last line (resolveInstances).
  void objectInstance(const Token& t) {
    const std::string name = expectString(t, "an object name");
    refuseNesting(t, name);
    if (!state_.ctm.isAffine())
      throw InputError(t.where, "ObjectInstance: an instance needs an affine transformation",
                       name);
    instanceUses_.push_back({name, state_.ctm, t.where});
  }

  void resolveInstances() {
    for (InstanceUse& use : instanceUses_) {
      const auto it = objectIndex_.find(use.name);
      if (it == objectIndex_.end())
        throw InputError(use.where, "ObjectInstance of an undefined object", use.name);
      scene_.memory.addGeometry(objectInstanceBytes(), use.where, "ObjectInstance");
      scene_.instances.push_back({it->second, use.worldFromObject});
    }
  }

  // Participating media are not rendered: MediumInterface "" "" (no medium) is all there is.
  void medium(const Token& t) {
    bool namesAMedium = false;
    if (t.text == "MakeNamedMedium") {
      expectString(t, "a medium name");
      parameters();
      namesAMedium = true;
    } else {
      for (int i = 0; i < 2 && peek() && peek()->quoted; ++i)
        namesAMedium = !next()->text.empty() || namesAMedium;
    }
    if (namesAMedium)
      unsupported(t.where, t.text, "participating media", "rendered without participating media");
  }

  const Material* material(const std::string& type, const ParamList& params,
                           const FileLocation& where) {
    static const std::map<std::string, const char*> unsupportedMaterials = {
        {"hair", "hair"}, {"subsurface", "subsurface scattering"}, {"measured", "measured BSDFs"}};
    if (auto it = unsupportedMaterials.find(type); it != unsupportedMaterials.end()) {
      unsupported(where, "Material \"" + type + "\"", it->second,
                  "rendered with the default diffuse material");
      return scene_.materials.front().get();
    }
    std::unique_ptr<Material> m = createMaterial(type, params, where, textures_, namedMaterials_);
    check(params, "Material \"" + type + "\"");
    if (const Param* normalMap = params.find("normalmap"))
      noteInputFile(params, normalMap->dir, "normalmap");
    if (!m) return nullptr;  // interface
    m->where = where;
    scene_.materials.push_back(std::move(m));
    return scene_.materials.back().get();
  }

  // A directive's "string filename" (a PLY mesh, an image, an emission grid) is an input of
  // the image: its content goes into the scene hash that --resume checks.
  void noteInputFile(const ParamList& params, const std::filesystem::path& dir,
                     const std::string& name = "filename") {
    const Param* file = params.find(name);
    if (file && file->type == "string" && file->strings.size() == 1)
      scene_.inputFiles.push_back(sceneFilePath(file->strings[0], dir));
  }

  void addLight(std::unique_ptr<Light> light) {
    light->index = std::uint32_t(scene_.lights.size());
    if (light->type() == LightType::Infinite) scene_.infiniteLights.push_back(light.get());
    scene_.lights.push_back(std::move(light));
  }

  void shape(const Token& t) {
    const std::filesystem::path dir = currentDir();
    const std::string type = expectString(t, "a shape type");
    ParamList params = withAttributes(parameters(), "shape");
    if (type == "curve") {
      unsupported(t.where, "Shape \"curve\"", "hair", "rendered without the curves");
      return;
    }
    Shape s = createShape(type, params, t.where, state_.ctm, state_.reverseOrientation, dir,
                          &scene_.memory);
    s.alpha = alphaTexture(params);
    check(params, "Shape \"" + type + "\"");
    noteInputFile(params, dir);
    s.material = state_.material;
    if (currentObject_) {
      // pbrt-v4 warns and renders such shapes without emission; so does molten.
      if (state_.areaLight && areaLightWarned_.insert(*currentObject_).second && warn_)
        warn_(t.where.str() + ": warning: the AreaLightSource at " + state_.areaLight->where.str() +
              " is ignored inside ObjectBegin/ObjectEnd (object \"" + object().name +
              "\"): shapes inside objects are not lights, as in pbrt-v4");
      object().shapes.push_back(std::move(s));
      return;
    }
    scene_.shapes.push_back(std::move(s));
    Shape& stored = scene_.shapes.back();
    if (!state_.areaLight) return;
    std::vector<std::unique_ptr<Light>> lights;
    if (state_.areaLight->type == "volume") {
      if (stored.alpha)
        throw InputError(params.find("alpha")->where,
                         "AreaLightSource \"volume\" does not support \"alpha\" on its shape");
      const auto gridStart = std::chrono::steady_clock::now();
      scene_.volumes.push_back(volumeEmitter(*state_.areaLight, stored));
      scene_.gridLoadSeconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - gridStart).count();
      stored.volume = scene_.volumes.back().get();
      if (!scene_.integrator.volumeReference) lights = createVolumeLights(stored, *stored.volume);
    } else {
      lights = createAreaLights(*state_.areaLight, stored);
    }
    check(state_.areaLight->params, "AreaLightSource \"" + state_.areaLight->type + "\"");
    noteInputFile(state_.areaLight->params, state_.areaLight->dir);
    if (lights.empty()) return;
    stored.firstLight = std::int64_t(scene_.lights.size());
    for (auto& light : lights) addLight(std::move(light));
  }

  // pbrt-v4's "alpha" of a shape: a float texture, or a constant below 1 (nullptr: opaque).
  std::shared_ptr<const FloatTexture> alphaTexture(const ParamList& params) const {
    auto alpha = floatTextureParameter(params, "alpha", 1, textures_);
    if (alpha->isConstant() && alpha->evaluate({}) >= 1) return nullptr;
    return alpha;
  }

  // The grid readers' errors name the .vdb file but not the scene line that asked for it.
  std::unique_ptr<VolumeEmitter> volumeEmitter(const AreaLightSpec& spec, const Shape& shape) {
    try {
      return createVolumeEmitter(spec, shape, state_.ctm, &scene_.memory, warn_);
    } catch (const InputError& e) {
      if (!e.where().file.empty()) throw;
      const Param* file = spec.params.find("filename");
      throw InputError(file ? file->where : spec.where, e.what());
    }
  }

  void camera(const Token& t) {
    const std::string type = expectString(t, "a camera type");
    ParamList params = parameters();
    if (type != "perspective")
      throw InputError(t.where, "unsupported camera type; supported: perspective", type);
    CameraSettings& c = scene_.camera;
    c.worldFromCamera = state_.ctm.inverse();
    coordinateSystems_["camera"] = c.worldFromCamera;
    c.fov = params.getFloat("fov", 90);
    if (!(c.fov > 0 && c.fov < 180))
      throw InputError(params.find("fov")->where, "fov must be in (0, 180) degrees");
    c.lensRadius = params.getFloat("lensradius", 0);
    c.focalDistance = params.getFloat("focaldistance", 1e6f);
    c.frameAspectRatio = params.getFloat("frameaspectratio", 0);
    const std::vector<float> sw = params.getFloats("screenwindow");
    if (!sw.empty()) {
      if (sw.size() != 4)
        throw InputError(params.find("screenwindow")->where, "screenwindow needs 4 values");
      c.screenWindow = std::array<float, 4>{sw[0], sw[1], sw[2], sw[3]};
    }
    check(params, "Camera \"perspective\"");
  }

  void film(const Token& t) {
    const std::string type = expectString(t, "a film type");
    ParamList params = parameters();
    if (type != "rgb") throw InputError(t.where, "unsupported film type; supported: rgb", type);
    FilmSettings& f = scene_.film;
    f.xResolution = params.getInt("xresolution", 1280);
    f.yResolution = params.getInt("yresolution", 720);
    if (f.xResolution <= 0 || f.yResolution <= 0)
      throw InputError(t.where, "film resolution must be positive");
    f.filename = params.getString("filename", "pbrt.exr");
    const std::vector<float> crop = params.getFloats("cropwindow");
    if (!crop.empty()) {
      const Param* p = params.find("cropwindow");
      if (crop.size() != 4 || !(crop[0] < crop[1] && crop[2] < crop[3]))
        throw InputError(p->where,
                         "cropwindow needs 4 values x0 x1 y0 y1 with x0 < x1 and y0 < y1");
      f.cropWindow = {std::clamp(crop[0], 0.f, 1.f), std::clamp(crop[1], 0.f, 1.f),
                      std::clamp(crop[2], 0.f, 1.f), std::clamp(crop[3], 0.f, 1.f)};
    }
    check(params, "Film \"rgb\"");
  }

  void sampler(const Token& t) {
    const std::string type = expectString(t, "a sampler type");
    ParamList params = parameters();
    static const std::map<std::string, SamplerKind> kinds = {
        {"halton", SamplerKind::Halton},         {"independent", SamplerKind::Independent},
        {"paddedsobol", SamplerKind::PaddedSobol}, {"pmj02bn", SamplerKind::PMJ02BN},
        {"sobol", SamplerKind::Sobol},           {"stratified", SamplerKind::Stratified},
        {"zsobol", SamplerKind::ZSobol}};
    const auto kind = kinds.find(type);
    if (kind == kinds.end())
      throw InputError(t.where,
                       "unsupported sampler; supported: halton, independent, paddedsobol, pmj02bn, "
                       "sobol, stratified, zsobol",
                       type);
    SamplerSettings& s = scene_.sampler;
    s.kind = kind->second;
    s.name = type;
    if (s.kind == SamplerKind::Stratified) {
      s.xSamples = params.getInt("xsamples", 4);
      s.ySamples = params.getInt("ysamples", 4);
      if (s.xSamples <= 0 || s.ySamples <= 0)
        throw InputError(params.find(s.xSamples <= 0 ? "xsamples" : "ysamples")->where,
                         "stratified: xsamples and ysamples must be positive");
      s.jitter = params.getBool("jitter", true);
      s.samplesPerPixel = s.xSamples * s.ySamples;
    } else {
      s.samplesPerPixel = params.getInt("pixelsamples", 16);
      if (s.samplesPerPixel <= 0)
        throw InputError(params.find("pixelsamples")->where, "pixelsamples must be positive");
    }
    if (s.kind == SamplerKind::Halton || s.kind == SamplerKind::PaddedSobol ||
        s.kind == SamplerKind::Sobol || s.kind == SamplerKind::ZSobol)
      s.randomization = randomization(params, type);
    if (params.find("seed")) s.seed = std::uint64_t(params.getInt("seed", 0));
    check(params, "Sampler \"" + type + "\"");
  }

  // pbrt-v4's "string randomization" (halton: no "fastowen", as in pbrt-v4).
  static Randomization randomization(const ParamList& params, const std::string& sampler) {
    const bool halton = sampler == "halton";
    const std::string r = params.getString("randomization", halton ? "permutedigits" : "fastowen");
    if (r == "none") return Randomization::None;
    if (r == "permutedigits") return Randomization::PermuteDigits;
    if (r == "owen") return Randomization::Owen;
    if (r == "fastowen" && !halton) return Randomization::FastOwen;
    throw InputError(params.find("randomization")->where,
                     sampler + ": unsupported randomization; supported: none, permutedigits, " +
                         (halton ? "owen" : "fastowen, owen"),
                     r);
  }

  void pixelFilter(const Token& t) {
    const std::string type = expectString(t, "a filter type");
    ParamList params = parameters();
    FilterSettings& f = scene_.filter;
    if (type == "box") {
      f.kind = FilterKind::Box;
      f.xRadius = params.getFloat("xradius", 0.5f);
      f.yRadius = params.getFloat("yradius", 0.5f);
    } else if (type == "gaussian") {
      f.kind = FilterKind::Gaussian;
      f.xRadius = params.getFloat("xradius", 1.5f);
      f.yRadius = params.getFloat("yradius", 1.5f);
      f.sigma = params.getFloat("sigma", 0.5f);
      if (!(f.sigma > 0)) throw InputError(t.where, "gaussian filter sigma must be > 0");
    } else {
      throw InputError(t.where, "unsupported pixel filter; supported: box, gaussian", type);
    }
    if (!(f.xRadius > 0 && f.yRadius > 0)) throw InputError(t.where, "filter radii must be > 0");
    check(params, "PixelFilter \"" + type + "\"");
  }

  void integrator(const Token& t) {
    const std::string type = expectString(t, "an integrator type");
    ParamList params = parameters();
    static const std::map<std::string, const char*> unsupportedIntegrators = {
        {"bdpt", "bidirectional path tracing"},
        {"mlt", "Metropolis light transport"},
        {"sppm", "stochastic progressive photon mapping"}};
    if (auto it = unsupportedIntegrators.find(type); it != unsupportedIntegrators.end()) {
      unsupported(t.where, "Integrator \"" + type + "\"", it->second,
                  "rendered with the path integrator");
      return;
    }
    if (type != "path" && type != "volpath")
      throw InputError(t.where, "unsupported integrator; supported: path, volpath", type);
    // pbrt-v4's default; without media (molten renders none) it computes what "path" does.
    if (type == "volpath" && warn_)
      warn_(t.where.str() +
            ": note: Integrator \"volpath\" is rendered by the path integrator (no participating "
            "media)");
    IntegratorSettings& s = scene_.integrator;
    s.maxDepth = params.getInt("maxdepth", 5);
    if (s.maxDepth < 0) throw InputError(params.find("maxdepth")->where, "maxdepth must be >= 0");
    s.lightSampler = params.getString("lightsampler", "bvh");
    if (s.lightSampler != "bvh" && s.lightSampler != "uniform" && s.lightSampler != "power")
      throw InputError(params.find("lightsampler")->where,
                       "unsupported light sampler; supported: bvh, uniform, power", s.lightSampler);
    const std::string volumeMode = params.getString("volumemode", "light");
    if (volumeMode != "light" && volumeMode != "reference")
      throw InputError(params.find("volumemode")->where,
                       "unsupported volumemode; supported: light, reference", volumeMode);
    s.volumeReference = volumeMode == "reference";
    if (params.getBool("regularize", false))
      throw InputError(params.find("regularize")->where,
                       type + ": \"regularize\" is not supported");
    check(params, "Integrator \"" + type + "\"");
  }

  // A pbrt-v4 feature that molten does not render: an error naming `what` at `where`, or with
  // --lenient the scene is rendered without it (`instead` says how) and each kind of feature
  // is warned about once, at its first use.
  void unsupported(const FileLocation& where, const std::string& what, const std::string& feature,
                   const std::string& instead) {
    if (!lenient_)
      throw InputError(where, what + " is not supported by molten (" + feature +
                                  "); --lenient renders the scene without it");
    if (warnedFeatures_.insert(feature).second && warn_)
      warn_(where.str() + ": warning: " + what + " is not supported by molten (" + feature +
            "): " + instead);
  }

  SceneData& scene_;
  bool lenient_;
  WarningSink warn_;
  const std::function<bool()>& stopRequested_;
  std::vector<Source> sources_;
  std::optional<Token> peeked_;
  GraphicsState state_;
  std::vector<SavedState> stack_;
  bool inWorld_ = false;
  std::map<std::string, Transform> coordinateSystems_;
  std::map<std::string, const Material*> namedMaterials_;
  TextureMap textures_;
  std::map<std::string, std::uint32_t> objectIndex_;  // by name, into scene_.objects
  std::optional<std::uint32_t> currentObject_;        // between ObjectBegin and ObjectEnd
  std::set<std::uint32_t> areaLightWarned_;           // objects warned about area lights
  struct InstanceUse {
    std::string name;
    Transform worldFromObject;
    FileLocation where;
  };
  std::vector<InstanceUse> instanceUses_;  // ObjectInstance lines, resolved after the last one
  std::set<std::string> warnedFeatures_;  // --lenient: unsupported features warned about
};

}  // namespace

std::unique_ptr<SceneData> parseScene(const std::string& text, const std::string& name,
                                      const std::filesystem::path& dir,
                                      const SceneLoadOptions& options) {
  auto scene = std::make_unique<SceneData>();
  scene->sourceName = name;
  scene->memory = MemoryBudget(options.maxMemoryBytes);
  Parser(*scene, options.lenient, options.warn, options.stopRequested).parse(text, name, dir);
  return scene;
}

}  // namespace molten::render
