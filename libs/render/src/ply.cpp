// PLY reader for plymesh: ASCII and binary (either endianness), vertex positions, normals and
// texture coordinates, faces with 3 or 4 vertices (quads are split along their 0-2 diagonal,
// which keeps their orientation).

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "shapes.h"

namespace molten::render {
namespace {

enum class Format { Ascii, BinaryLittle, BinaryBig };

struct Property {
  std::string name;
  std::string type;       // scalar type, or the item type of a list
  std::string countType;  // non-empty for lists
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> properties;
};

std::size_t typeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

class PlyReader {
 public:
  PlyReader(const std::filesystem::path& file, const FileLocation& where)
      : file_(file.string()), where_(where) {
    std::error_code ec;
    // Not a device or a pipe: "/dev/zero" would never end.
    if (std::filesystem::is_regular_file(file, ec)) in_.open(file, std::ios::binary);
    if (!in_.is_open() || !in_) throw InputError(where, "cannot open PLY file", file.string());
  }

  TriangleMesh read() {
    readHeader();
    TriangleMesh mesh;
    for (const Element& e : elements_) {
      if (e.name == "vertex")
        readVertices(e, mesh);
      else if (e.name == "face")
        readFaces(e, mesh);
      else
        skipElement(e);
    }
    if (mesh.p.empty()) fail("has no vertices");
    if (mesh.indices.empty()) fail("has no faces");
    for (std::uint32_t i : mesh.indices)
      if (i >= mesh.p.size())
        fail("has a face with vertex index " + std::to_string(i) + " out of range");
    return mesh;
  }

  double memoryEstimate() {
    readHeader();
    std::size_t vertices = 0, faces = 0;
    for (const Element& e : elements_) {
      if (e.name == "vertex") vertices += e.count;
      if (e.name == "face") faces += e.count;
    }
    return triangleMeshBytes(vertices, 2 * faces);  // a quad becomes two triangles
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(where_, "PLY file " + file_ + " " + what);
  }

  void readHeader() {
    std::string line;
    std::getline(in_, line);
    if (line.rfind("ply", 0) != 0) fail("does not start with 'ply'");
    while (std::getline(in_, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      std::istringstream words(line);
      std::string keyword;
      words >> keyword;
      if (keyword == "format") {
        std::string f;
        words >> f;
        if (f == "ascii")
          format_ = Format::Ascii;
        else if (f == "binary_little_endian")
          format_ = Format::BinaryLittle;
        else if (f == "binary_big_endian")
          format_ = Format::BinaryBig;
        else
          fail("has an unknown format '" + f + "'");
      } else if (keyword == "element") {
        Element e;
        std::string count;
        words >> e.name >> count;
        const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), e.count);
        if (e.name.empty() || ec != std::errc() || end != count.data() + count.size())
          fail("has a malformed element line '" + line + "'");
        elements_.push_back(e);
      } else if (keyword == "property") {
        if (elements_.empty()) fail("has a property before any element");
        Property p;
        std::string t;
        words >> t;
        if (t == "list")
          words >> p.countType >> p.type >> p.name;
        else {
          p.type = t;
          words >> p.name;
        }
        if (!typeSize(p.type) || (!p.countType.empty() && !typeSize(p.countType)))
          fail("has a property of unknown type: '" + line + "'");
        elements_.back().properties.push_back(p);
      } else if (keyword == "end_header") {
        for (const Element& e : elements_)
          if (e.count > 0 && e.properties.empty())  // nothing to read: its count bounds no work
            fail("has an element '" + e.name + "' without properties");
        return;
      } else if (keyword != "comment" && keyword != "obj_info" && !keyword.empty()) {
        fail("has an unknown header line '" + line + "'");
      }
    }
    fail("ends before 'end_header'");
  }

  double value(const std::string& type) {
    if (format_ == Format::Ascii) {
      double v;
      if (!(in_ >> v)) fail("ends early or has a malformed number");
      return v;
    }
    unsigned char bytes[8];
    const std::size_t n = typeSize(type);
    if (!in_.read(reinterpret_cast<char*>(bytes), std::streamsize(n))) fail("ends early");
    const bool little = std::endian::native == std::endian::little;
    if ((format_ == Format::BinaryLittle) != little) std::reverse(bytes, bytes + n);
    auto as = [&](auto v) {
      std::memcpy(&v, bytes, sizeof v);
      return double(v);
    };
    if (type == "char" || type == "int8") return as(std::int8_t());
    if (type == "uchar" || type == "uint8") return as(std::uint8_t());
    if (type == "short" || type == "int16") return as(std::int16_t());
    if (type == "ushort" || type == "uint16") return as(std::uint16_t());
    if (type == "int" || type == "int32") return as(std::int32_t());
    if (type == "uint" || type == "uint32") return as(std::uint32_t());
    if (type == "float" || type == "float32") return as(float());
    return as(double());
  }

  // A list length or a vertex index: a whole number in [0, limit].
  std::size_t whole(const std::string& type, double limit, const char* what) {
    const double v = value(type);
    if (!(v >= 0 && v <= limit) || v != std::floor(v))
      fail("has a " + std::string(what) + " that is not a whole number in [0, " +
           std::to_string(std::uint64_t(limit)) + "]: " + std::to_string(v));
    return std::size_t(v);
  }
  std::size_t listLength(const std::string& type) { return whole(type, 1 << 20, "list length"); }

  void readVertices(const Element& e, TriangleMesh& mesh) {
    auto index = [&](std::initializer_list<const char*> names) -> int {
      for (std::size_t i = 0; i < e.properties.size(); ++i)
        for (const char* n : names)
          if (e.properties[i].name == n) return int(i);
      return -1;
    };
    const int x = index({"x"}), y = index({"y"}), z = index({"z"});
    const int nx = index({"nx"}), ny = index({"ny"}), nz = index({"nz"});
    const int u = index({"u", "s", "texture_u", "texture_s"});
    const int v = index({"v", "t", "texture_v", "texture_t"});
    if (x < 0 || y < 0 || z < 0) fail("has vertices without x, y, z");
    const bool normals = nx >= 0 && ny >= 0 && nz >= 0, uvs = u >= 0 && v >= 0;
    std::vector<double> values(e.properties.size());
    for (std::size_t i = 0; i < e.count; ++i) {
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        if (!p.countType.empty()) {
          const std::size_t n = listLength(p.countType);
          for (std::size_t j = 0; j < n; ++j) value(p.type);
          values[k] = 0;
        } else {
          values[k] = value(p.type);
        }
      }
      const Vec3f position{float(values[x]), float(values[y]), float(values[z])};
      if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(position.z))
        fail("has vertex " + std::to_string(i) + " with a non-finite coordinate");
      mesh.p.push_back(position);
      if (normals) mesh.n.push_back({float(values[nx]), float(values[ny]), float(values[nz])});
      if (uvs) mesh.uv.push_back({float(values[u]), float(values[v])});
    }
  }

  void readFaces(const Element& e, TriangleMesh& mesh) {
    for (std::size_t i = 0; i < e.count; ++i) {
      bool haveIndices = false;
      for (const Property& p : e.properties) {
        if (p.countType.empty()) {
          value(p.type);
          continue;
        }
        const std::size_t n = listLength(p.countType);
        if (p.name != "vertex_indices" && p.name != "vertex_index") {
          for (std::size_t j = 0; j < n; ++j) value(p.type);
          continue;
        }
        if (n != 3 && n != 4)
          fail("has a face with " + std::to_string(n) + " vertices (supported: 3 or 4)");
        std::uint32_t face[4];
        for (std::size_t j = 0; j < n; ++j)
          face[j] = std::uint32_t(whole(p.type, 4294967295.0, "vertex index"));
        haveIndices = true;
        if (n == 3)
          mesh.indices.insert(mesh.indices.end(), face, face + 3);
        else
          mesh.indices.insert(mesh.indices.end(),
                              {face[0], face[1], face[2], face[0], face[2], face[3]});
      }
      if (!haveIndices) fail("has faces without 'vertex_indices'");
    }
  }

  void skipElement(const Element& e) {
    for (std::size_t i = 0; i < e.count; ++i)
      for (const Property& p : e.properties) {
        const std::size_t n = p.countType.empty() ? 1 : listLength(p.countType);
        for (std::size_t j = 0; j < n; ++j) value(p.type);
      }
  }

  std::ifstream in_;
  std::string file_;
  FileLocation where_;
  Format format_ = Format::Ascii;
  std::vector<Element> elements_;
};

}  // namespace

TriangleMesh readPly(const std::filesystem::path& file, const FileLocation& where) {
  return PlyReader(file, where).read();
}

double plyMemoryEstimate(const std::filesystem::path& file, const FileLocation& where) {
  return PlyReader(file, where).memoryEstimate();
}

}  // namespace molten::render
