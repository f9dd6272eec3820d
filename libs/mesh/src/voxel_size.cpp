#include "molten/mesh/voxel_size.h"

#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>

#include "molten/core/error.h"
#include "molten/core/matrix4.h"

namespace molten {

namespace {

// Affine 4x4 transform, row-major, last row (0 0 0 1).
using Matrix = Matrix4;

Matrix identity() { return identityMatrix(); }

Matrix operator*(const Matrix& a, const Matrix& b) {
  Matrix m{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) m[i][j] += a[i][k] * b[k][j];
  return m;
}

// Where an affine camera-from-world transform puts the camera: A·p + t = 0, so p = -A⁻¹·t.
Vec3d cameraOrigin(const Matrix& m, const FileLocation& where) {
  const auto& a = m;
  const double det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
                     a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
                     a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  if (std::abs(det) < 1e-300) throw InputError(where, "the camera transform is singular");
  const Vec3d t(-a[0][3], -a[1][3], -a[2][3]);
  // Cramer's rule for A·p = -t.
  const auto solve = [&](int column) {
    Matrix b = a;
    for (int r = 0; r < 3; ++r) b[r][column] = t[r];
    return (b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) -
            b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0]) +
            b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0])) / det;
  };
  return {solve(0), solve(1), solve(2)};
}

struct Token {
  std::string text;
  bool quoted = false;
  FileLocation where;
};

class Tokenizer {
 public:
  Tokenizer(std::string text, std::string file) : text_(std::move(text)), file_(std::move(file)) {}

  bool next(Token& token) {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') advance();
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        advance();
      } else {
        break;
      }
    }
    if (pos_ >= text_.size()) return false;
    token = Token{{}, false, {file_, line_, column_}};
    if (text_[pos_] == '"') {
      advance();
      while (pos_ < text_.size() && text_[pos_] != '"') {
        if (text_[pos_] == '\n') throw InputError(token.where, "unterminated string");
        token.text += text_[pos_];
        advance();
      }
      if (pos_ >= text_.size()) throw InputError(token.where, "unterminated string");
      advance();
      token.quoted = true;
    } else if (text_[pos_] == '[' || text_[pos_] == ']') {
      token.text = text_[pos_];
      advance();
    } else {
      while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_])) &&
             text_[pos_] != '"' && text_[pos_] != '[' && text_[pos_] != ']' && text_[pos_] != '#') {
        token.text += text_[pos_];
        advance();
      }
    }
    return true;
  }

 private:
  void advance() {
    if (text_[pos_++] == '\n') {
      ++line_;
      column_ = 1;
    } else {
      ++column_;
    }
  }
  std::string text_, file_;
  std::size_t pos_ = 0;
  std::int64_t line_ = 1, column_ = 1;
};

bool isDirective(const Token& t) {
  return !t.quoted && !t.text.empty() && std::isupper(static_cast<unsigned char>(t.text[0]));
}

double toNumber(const Token& t) {
  double v = 0;
  std::istringstream in(t.text);
  if (t.quoted || !(in >> v) || !in.eof()) throw InputError(t.where, "expected a number", t.text);
  return v;
}

struct Parameter {
  std::string type, name;
  std::vector<Token> values;
  FileLocation where;
};

// Reads a directive's arguments up to the next directive: loose values (LookAt's nine numbers)
// and "type name" value-list parameters.
class SceneReader {
 public:
  explicit SceneReader(Tokenizer& tokens) : tokens_(tokens) { haveNext_ = tokens_.next(next_); }

  bool nextDirective(Token& directive) {
    if (!haveNext_) return false;
    directive = next_;
    if (!isDirective(directive)) throw InputError(directive.where, "expected a directive", directive.text);
    haveNext_ = tokens_.next(next_);
    return true;
  }

  // Unquoted values and bracketed lists up to the next quoted string or directive.
  std::vector<Token> looseValues() {
    std::vector<Token> values;
    while (haveNext_ && !next_.quoted && !isDirective(next_)) {
      if (next_.text != "[" && next_.text != "]") values.push_back(next_);
      haveNext_ = tokens_.next(next_);
    }
    return values;
  }

  void skipArguments() {
    while (haveNext_ && !isDirective(next_)) haveNext_ = tokens_.next(next_);
  }

  std::string quoted(const Token& directive) {
    if (!haveNext_ || !next_.quoted) throw InputError(directive.where, "expected a quoted type after " + directive.text);
    std::string s = next_.text;
    haveNext_ = tokens_.next(next_);
    return s;
  }

  std::vector<Parameter> parameters() {
    std::vector<Parameter> params;
    while (haveNext_ && next_.quoted) {
      Parameter p;
      p.where = next_.where;
      std::istringstream decl(next_.text);
      if (!(decl >> p.type >> p.name)) throw InputError(p.where, "expected \"type name\"", next_.text);
      haveNext_ = tokens_.next(next_);
      if (haveNext_ && next_.text == "[") {
        haveNext_ = tokens_.next(next_);
        while (haveNext_ && next_.text != "]") {
          p.values.push_back(next_);
          haveNext_ = tokens_.next(next_);
        }
        if (!haveNext_) throw InputError(p.where, "unterminated [ in parameter " + p.name);
        haveNext_ = tokens_.next(next_);
      } else if (haveNext_) {
        p.values.push_back(next_);
        haveNext_ = tokens_.next(next_);
      }
      params.push_back(std::move(p));
    }
    return params;
  }

 private:
  Tokenizer& tokens_;
  Token next_;
  bool haveNext_ = false;
};

std::vector<double> numbers(const std::vector<Token>& tokens, std::size_t count, const Token& directive) {
  if (tokens.size() != count) {
    throw InputError(directive.where, directive.text + " expects " + std::to_string(count) +
                                          " numbers, got " + std::to_string(tokens.size()));
  }
  std::vector<double> v;
  for (const Token& t : tokens) v.push_back(toNumber(t));
  return v;
}

double singleNumber(const Parameter& p) {
  if (p.values.size() != 1) throw InputError(p.where, "parameter " + p.name + " expects one value");
  return toNumber(p.values[0]);
}

// pbrt-v4's LookAt: the camera-from-world transform of a camera at eye looking at look.
Matrix lookAt(const std::vector<double>& v, const FileLocation& where) {
  const Vec3d eye(v[0], v[1], v[2]), look(v[3], v[4], v[5]), up(v[6], v[7], v[8]);
  const Vec3d dir = look - eye;
  if (length(dir) == 0) throw InputError(where, "LookAt: the eye and the look-at point coincide");
  const Vec3d d = normalize(dir);
  const Vec3d right = cross(normalize(up), d);
  if (length(right) == 0) throw InputError(where, "LookAt: the up vector is parallel to the view direction");
  const Vec3d r = normalize(right), u = cross(d, r);
  // Rows are the camera axes: camera-from-world = [R | -R·eye].
  Matrix m = identity();
  const Vec3d axes[3] = {r, u, d};
  for (int i = 0; i < 3; ++i) {
    m[i][0] = axes[i].x;
    m[i][1] = axes[i].y;
    m[i][2] = axes[i].z;
    m[i][3] = -dot(axes[i], eye);
  }
  return m;
}

// pbrt writes matrices column by column.
Matrix fromPbrt(const std::vector<double>& v) {
  Matrix m{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m[i][j] = v[std::size_t(j * 4 + i)];
  return m;
}

Matrix rotation(double degrees, Vec3d axis, const FileLocation& where) {
  if (length(axis) == 0) throw InputError(where, "Rotate: zero axis");
  return rotationMatrix(degrees, normalize(axis));
}

}  // namespace

double voxelSizeForResolution(const TriangleMesh& mesh, int voxelsAcross) {
  if (voxelsAcross < 1) throw UsageError("--resolution must be at least 1");
  return mesh.bounds().maxExtent() / voxelsAcross;
}

// The file a scene's "string filename" names, comparable with another path to the same file.
std::filesystem::path sameFile(const std::filesystem::path& file) {
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(file, ec);
  return ec ? file.lexically_normal() : canonical;
}

namespace {

// The current transform through the directives that change it, as pbrt-v4 keeps it.
struct TransformState {
  Matrix ctm = identity();
  std::vector<Matrix> saved;  // AttributeBegin/TransformBegin
  std::map<std::string, Matrix> coordinateSystems;

  // Applies `d` when it is a transform directive; false when it is none.
  bool apply(const Token& d, SceneReader& reader) {
    const std::string& name = d.text;
    if (name == "LookAt") {
      ctm = ctm * lookAt(numbers(reader.looseValues(), 9, d), d.where);
    } else if (name == "Transform") {
      ctm = fromPbrt(numbers(reader.looseValues(), 16, d));
    } else if (name == "ConcatTransform") {
      ctm = ctm * fromPbrt(numbers(reader.looseValues(), 16, d));
    } else if (name == "Translate" || name == "Scale") {
      const std::vector<double> v = numbers(reader.looseValues(), 3, d);
      Matrix m = identity();
      for (int i = 0; i < 3; ++i) {
        if (name == "Translate") m[i][3] = v[i];
        else m[i][i] = v[i];
      }
      ctm = ctm * m;
    } else if (name == "Rotate") {
      const std::vector<double> v = numbers(reader.looseValues(), 4, d);
      ctm = ctm * rotation(v[0], {v[1], v[2], v[3]}, d.where);
    } else if (name == "Identity") {
      ctm = identity();
    } else if (name == "AttributeBegin" || name == "TransformBegin") {
      saved.push_back(ctm);
    } else if (name == "AttributeEnd" || name == "TransformEnd") {
      if (saved.empty()) throw InputError(d.where, name + " without a matching begin");
      ctm = saved.back();
      saved.pop_back();
    } else if (name == "CoordinateSystem") {
      coordinateSystems[reader.quoted(d)] = ctm;
    } else if (name == "CoordSysTransform") {
      const std::string system = reader.quoted(d);
      const auto it = coordinateSystems.find(system);
      if (it == coordinateSystems.end())
        throw InputError(d.where, "the --camera reader knows no coordinate system '" + system +
                                      "' here (it defines 'world' and those of CoordinateSystem)");
      ctm = it->second;
    } else {
      return false;
    }
    return true;
  }
};

void checkCamera(const PbrtCamera& camera, bool haveCamera, const std::filesystem::path& scene,
                 const std::filesystem::path& mesh) {
  if (!haveCamera) throw InputError(scene.string() + ": no Camera directive before WorldBegin");
  if (!(camera.fovDegrees > 0 && camera.fovDegrees < 180) || camera.xResolution < 1 ||
      camera.yResolution < 1) {
    throw InputError(scene.string() + ": camera fov must lie in (0, 180) and resolutions be positive");
  }
  if (camera.meshPlacements.empty())
    throw InputError(scene.string() + ": no Shape \"plymesh\" names " + mesh.string() +
                     ", so --camera cannot tell where the mesh is; give --voxel-size or "
                     "--resolution instead");
}

}  // namespace

PbrtCamera readPbrtCamera(const std::filesystem::path& scene, const std::filesystem::path& mesh) {
  std::ifstream in(scene, std::ios::binary);
  if (!in) throw InputError(scene.string() + ": cannot open the scene file");
  std::stringstream text;
  text << in.rdbuf();
  Tokenizer tokens(text.str(), scene.string());
  SceneReader reader(tokens);

  PbrtCamera camera;
  bool haveCamera = false, inWorld = false;
  const std::filesystem::path meshFile = mesh.empty() ? mesh : sameFile(mesh);
  const std::filesystem::path sceneDir = scene.parent_path();
  if (!mesh.empty()) camera.meshPlacements.clear();
  TransformState transform;
  int objectDepth = 0;  // inside ObjectBegin/End
  Token d;
  while (reader.nextDirective(d)) {
    if (transform.apply(d, reader)) continue;
    const std::string& name = d.text;
    if (name == "WorldBegin") {
      if (mesh.empty()) break;
      inWorld = true;
      transform.ctm = identity();
      transform.coordinateSystems["world"] = transform.ctm;
    } else if (name == "ObjectBegin") {
      reader.quoted(d);
      ++objectDepth;
    } else if (name == "ObjectEnd") {
      --objectDepth;
    } else if (name == "Camera") {
      const std::string type = reader.quoted(d);
      if (type != "perspective") {
        throw InputError(d.where, "--camera reads only a \"perspective\" camera", type);
      }
      for (const Parameter& p : reader.parameters()) {
        if (p.name == "fov") camera.fovDegrees = singleNumber(p);
      }
      camera.position = cameraOrigin(transform.ctm, d.where);
      haveCamera = true;
    } else if (name == "Film") {
      reader.quoted(d);
      for (const Parameter& p : reader.parameters()) {
        if (p.name == "xresolution") camera.xResolution = int(singleNumber(p));
        if (p.name == "yresolution") camera.yResolution = int(singleNumber(p));
      }
    } else if (name == "Shape" && inWorld) {
      const std::string type = reader.quoted(d);
      for (const Parameter& p : reader.parameters()) {
        if (type != "plymesh" || p.name != "filename" || p.values.size() != 1) continue;
        if (sameFile(sceneDir / p.values[0].text) != meshFile) continue;
        if (objectDepth > 0)
          throw InputError(d.where, "the --camera reader does not place shapes inside "
                                    "ObjectBegin/ObjectEnd; give --voxel-size or --resolution");
        camera.meshPlacements.push_back(transform.ctm);
      }
    } else if (name == "Include" || name == "Import" || name == "ActiveTransform") {
      throw InputError(d.where, "the --camera reader does not follow " + name +
                                    "; give --voxel-size or --resolution instead");
    } else {
      reader.skipArguments();  // e.g. Sampler, Integrator, Material, LightSource, other shapes
    }
  }
  checkCamera(camera, haveCamera, scene, mesh);
  return camera;
}

double pixelFootprint(const PbrtCamera& camera, double distance) {
  const double halfAngle = 0.5 * camera.fovDegrees * std::numbers::pi / 180;
  return 2 * distance * std::tan(halfAngle) / std::min(camera.xResolution, camera.yResolution);
}

double voxelSizeForCamera(const PbrtCamera& camera, const TriangleMesh& mesh, double pixelsPerVoxel) {
  if (!(pixelsPerVoxel > 0)) throw UsageError("--pixels-per-voxel must be positive");
  double voxel = std::numeric_limits<double>::infinity();
  for (const Matrix& m : camera.meshPlacements) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vec3f& p : mesh.points) {
      Vec3d world;
      for (int i = 0; i < 3; ++i) world[i] = m[i][0] * p.x + m[i][1] * p.y + m[i][2] * p.z + m[i][3];
      nearest = std::min(nearest, length(world - camera.position));
    }
    if (!(nearest > 0) || !std::isfinite(nearest)) {
      throw InputError("the camera sits on the mesh: no pixel footprint to derive a voxel size from");
    }
    // A mesh unit along axis j is this long in the world; the longest bounds a voxel's width.
    double stretch = 0;
    for (int j = 0; j < 3; ++j)
      stretch = std::max(stretch, length(Vec3d(m[0][j], m[1][j], m[2][j])));
    voxel = std::min(voxel, pixelsPerVoxel * pixelFootprint(camera, nearest) / stretch);
  }
  return voxel;
}

}  // namespace molten
