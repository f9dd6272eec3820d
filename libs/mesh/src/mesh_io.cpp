#include "molten/mesh/mesh_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "molten/core/atomic_file.h"
#include "molten/core/error.h"

namespace molten {

namespace {

namespace OM = OpenMesh;

// Receives OpenMesh's readers' output as raw indexed polygons. OpenMesh's own mesh kernel would
// refuse or split non-manifold faces while loading, hiding exactly the defects checkMesh() reports.
class RawImporter final : public OM::IO::BaseImporter {
 public:
  explicit RawImporter(TriangleMesh& mesh) : mesh_(mesh) {}

  std::size_t invalidFaces = 0;  // faces naming a vertex that does not exist

  OM::VertexHandle add_vertex(const OM::Vec3f& p) override {
    mesh_.points.push_back({p[0], p[1], p[2]});
    return OM::VertexHandle(int(mesh_.points.size()) - 1);
  }
  OM::VertexHandle add_vertex() override { return add_vertex(OM::Vec3f(0, 0, 0)); }
  OM::FaceHandle add_face(const VHandles& corners) override {
    for (const OM::VertexHandle& v : corners) {
      if (!v.is_valid() || std::size_t(v.idx()) >= mesh_.points.size()) {
        ++invalidFaces;
        return OM::FaceHandle();
      }
    }
    // Fan triangulation of the polygon as stored; triangles keep the polygon's winding.
    for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
      mesh_.triangles.push_back({std::uint32_t(corners[0].idx()), std::uint32_t(corners[i].idx()),
                                 std::uint32_t(corners[i + 1].idx())});
    }
    ++faces_;
    return OM::FaceHandle(int(faces_) - 1);
  }
  void set_point(OM::VertexHandle v, const OM::Vec3f& p) override {
    if (v.is_valid() && std::size_t(v.idx()) < mesh_.points.size()) {
      mesh_.points[std::size_t(v.idx())] = {p[0], p[1], p[2]};
    }
  }
  std::size_t n_vertices() const override { return mesh_.points.size(); }
  std::size_t n_faces() const override { return faces_; }
  std::size_t n_edges() const override { return 0; }

  // Attributes the voxelizer does not use (normals, colours, texture coordinates, status).
  OM::HalfedgeHandle add_edge(OM::VertexHandle, OM::VertexHandle) override { return OM::HalfedgeHandle(); }
  OM::FaceHandle add_face(OM::HalfedgeHandle) override { return OM::FaceHandle(); }
  void add_face_texcoords(OM::FaceHandle, OM::VertexHandle, const std::vector<OM::Vec2f>&) override {}
  void add_face_texcoords(OM::FaceHandle, OM::VertexHandle, const std::vector<OM::Vec3f>&) override {}
  void set_face_texindex(OM::FaceHandle, int) override {}
  void set_halfedge(OM::VertexHandle, OM::HalfedgeHandle) override {}
  void set_normal(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_normal(OM::VertexHandle, const OM::Vec3d&) override {}
  void set_color(OM::VertexHandle, const OM::Vec3uc&) override {}
  void set_color(OM::VertexHandle, const OM::Vec4uc&) override {}
  void set_color(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_color(OM::VertexHandle, const OM::Vec4f&) override {}
  void set_texcoord(OM::VertexHandle, const OM::Vec2f&) override {}
  void set_status(OM::VertexHandle, const OM::Attributes::StatusInfo&) override {}
  void set_next(OM::HalfedgeHandle, OM::HalfedgeHandle) override {}
  void set_face(OM::HalfedgeHandle, OM::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec2f&) override {}
  void set_texcoord(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec3f&) override {}
  void set_status(OM::HalfedgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3f&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4f&) override {}
  void set_status(OM::EdgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3d&) override {}
  void set_color(OM::FaceHandle, const OM::Vec3uc&) override {}
  void set_color(OM::FaceHandle, const OM::Vec4uc&) override {}
  void set_color(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_color(OM::FaceHandle, const OM::Vec4f&) override {}
  void set_status(OM::FaceHandle, const OM::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

 private:
  TriangleMesh& mesh_;
  std::size_t faces_ = 0;
};

// "ply" for "Snail.PLY": the form OpenMesh's IOManager looks formats up by.
std::string lowerExtension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// A decimal number as std::istream reads one: OpenMesh's OFF reader uses operator>>, which stops
// silently at "nan", "inf" or hexadecimal and leaves the stream failed.
bool isDecimal(const std::string& t) {
  std::size_t i = t.size() > 0 && (t[0] == '+' || t[0] == '-') ? 1 : 0;
  auto digits = [&] {
    const std::size_t first = i;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) ++i;
    return i - first;
  };
  std::size_t mantissa = digits();
  if (i < t.size() && t[i] == '.') {
    ++i;
    mantissa += digits();
  }
  if (mantissa == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == t.size();
}

bool isCount(const std::string& t) {
  return !t.empty() && t.size() <= 9 && t.find_first_not_of("0123456789") == std::string::npos;
}

// OpenMesh's ASCII OFF reader trusts the file: it loops over the header's counts on a failed
// stream (a count of "-8" reads as 2^32 - 8 vertices and runs for minutes), reads counts placed on
// the header line as the first vertex, and cannot skip comments. So the whole file must be plain
// OFF before OpenMesh sees it: "OFF" alone, "V F E", V lines of three finite decimal numbers and
// F lines "K i1 .. iK" with K >= 3 indices below V (blank lines anywhere).
void checkOffFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  int lineNumber = 0;
  std::string line;
  std::vector<std::string> w;
  auto nextLine = [&] {  // the next non-blank line, split into words
    while (std::getline(in, line)) {
      ++lineNumber;
      std::istringstream words(line);
      w.clear();
      for (std::string word; words >> word;) w.push_back(word);
      if (!w.empty()) return true;
    }
    return false;
  };
  auto refuse = [&](std::string_view why) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    throw InputError(FileLocation{file.string(), lineNumber}, why, quoteForMessage(line));
  };
  if (!nextLine() || lineNumber != 1 || w.size() != 1 || w[0] != "OFF") {
    if (line.find("BINARY") != std::string::npos)
      throw InputError(file.string() + ": binary OFF is not supported (use ASCII OFF, PLY or OBJ)");
    refuse("expected 'OFF' alone on the first line (plain ASCII OFF, no ST/C/N/4/n variants)");
  }
  if (!nextLine()) refuse("the file ends before the 'VERTICES FACES EDGES' counts");
  if (w[0][0] == '#') refuse("comments are not supported in OFF files");
  if (w.size() != 3 || !isCount(w[0]) || !isCount(w[1]) || !isCount(w[2]))
    refuse("expected the counts 'VERTICES FACES EDGES' (three integers below 10^9)");
  const std::uint64_t vertices = std::stoull(w[0]), faces = std::stoull(w[1]);
  for (std::uint64_t v = 0; v < vertices; ++v) {
    if (!nextLine())
      throw InputError(file.string() + ": the file ends after " + std::to_string(v) + " of " +
                       std::to_string(vertices) + " vertices");
    if (w.size() != 3 || !isDecimal(w[0]) || !isDecimal(w[1]) || !isDecimal(w[2]))
      refuse("expected a vertex 'X Y Z' of three decimal numbers");
    for (const std::string& c : w)
      if (!std::isfinite(std::strtof(c.c_str(), nullptr)))
        refuse("a vertex coordinate beyond float range");
  }
  for (std::uint64_t f = 0; f < faces; ++f) {
    if (!nextLine())
      throw InputError(file.string() + ": the file ends after " + std::to_string(f) + " of " +
                       std::to_string(faces) + " faces");
    if (!isCount(w[0]) || std::stoull(w[0]) < 3 || std::stoull(w[0]) + 1 != w.size())
      refuse("expected a face 'K i1 .. iK' with K >= 3 vertex indices");
    for (std::size_t i = 1; i < w.size(); ++i)
      if (!isCount(w[i]) || std::stoull(w[i]) >= vertices)
        refuse("a face vertex index that is not one of the " + std::to_string(vertices) +
               " vertices");
  }
  if (nextLine()) refuse("more lines after the last face than the header counts");
}

bool isPlyType(const std::string& t) {
  static const char* const types[] = {"char",  "uchar",  "short", "ushort",  "int",
                                      "uint",  "float",  "double", "int8",   "uint8",
                                      "int16", "uint16", "int32", "uint32",  "float32",
                                      "float64"};
  return std::find(std::begin(types), std::end(types), t) != std::end(types);
}

// OpenMesh's PLY header reader loops for ever on many malformed headers (no end_header, a
// count or version that is not a number, a property without type or name, an unknown
// keyword after its stream failed, an element count of 2^64), and a property before any
// element makes it index an empty list. So the header must be exactly the PLY grammar before
// OpenMesh sees the file: "ply", one "format", then comment/obj_info, "element NAME COUNT"
// (a count the file's bytes can hold: each element takes at least one) and "property TYPE
// NAME" / "property list COUNT_TYPE TYPE NAME" lines, then "end_header".
void checkPlyHeader(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  const std::uintmax_t bytes = std::filesystem::file_size(file);
  const std::string bad = file.string() + ": not a readable .ply mesh ";
  auto refuse = [&](int lineNumber, const std::string& why, const std::string& line) {
    throw InputError(bad + "(header line " + std::to_string(lineNumber) + ": " + why + ": '" +
                     line + "')");
  };
  bool format = false, element = false;
  int lineNumber = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineNumber;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::vector<std::string> w;
    for (std::string word; words >> word;) w.push_back(word);
    const std::string keyword = w.empty() ? "" : w[0];
    if (lineNumber == 1) {
      if (line != "ply") refuse(lineNumber, "the first line must be 'ply'", line);
    } else if (keyword == "end_header" && w.size() == 1) {
      if (!format) refuse(lineNumber, "no format line before it", line);
      return;
    } else if (keyword == "comment" || keyword == "obj_info") {
    } else if (keyword == "format") {
      const bool known = w.size() == 3 && (w[1] == "ascii" || w[1] == "binary_little_endian" ||
                                           w[1] == "binary_big_endian");
      if (format || !known || w[2] != "1.0")
        refuse(lineNumber, "expected one 'format ascii|binary_little_endian|binary_big_endian 1.0'",
               line);
      format = true;
    } else if (keyword == "element") {
      if (w.size() != 3 || w[2].size() > 19 ||
          w[2].find_first_not_of("0123456789") != std::string::npos)
        refuse(lineNumber, "expected 'element NAME COUNT'", line);
      if (std::stoull(w[2]) > bytes)
        refuse(lineNumber, "a count the file of " + std::to_string(bytes) + " bytes cannot hold",
               line);
      element = true;
    } else if (keyword == "property") {
      if (!element) refuse(lineNumber, "a property before any element", line);
      const bool scalar = w.size() == 3 && isPlyType(w[1]);
      const bool list = w.size() == 5 && w[1] == "list" && isPlyType(w[2]) && isPlyType(w[3]);
      if (!scalar && !list)
        refuse(lineNumber, "expected 'property TYPE NAME' or 'property list COUNT_TYPE TYPE NAME'",
               line);
    } else {
      refuse(lineNumber, "not a PLY header line", line);
    }
  }
  throw InputError(bad + "(its header has no 'end_header')");
}

// OpenMesh's OBJ reader asserts (aborts) on a face corner without a vertex index ("f /2/3 ..."):
// every corner of an "f" line must start with a vertex index.
void checkObjFaces(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  int lineNumber = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineNumber;
    std::istringstream words(line);
    std::string keyword, corner;
    if (!(words >> keyword) || keyword != "f") continue;
    while (words >> corner) {
      const std::size_t digit = corner[0] == '-' ? 1 : 0;
      if (digit >= corner.size() || !std::isdigit(static_cast<unsigned char>(corner[digit])))
        throw InputError(FileLocation{file.string(), lineNumber},
                         "a face corner without a vertex index", corner);
    }
  }
}

}  // namespace

TriangleMesh readMesh(const std::filesystem::path& file) {
  const std::string name = file.string();
  if (!std::filesystem::exists(file)) throw InputError(name + ": no such file");
  if (std::filesystem::is_directory(file)) throw InputError(name + ": is a directory, not a mesh");
  // Not IOManager::can_read: OpenMesh's PLY reader answers by opening a file named "dummy.ply".
  const std::string ext = lowerExtension(file);
  if (ext != "ply" && ext != "obj" && ext != "off" && ext != "stl") {
    throw InputError(name + ": unknown mesh format '" + file.extension().string() +
                     "' (readable: .ply, .obj, .off, .stl)");
  }
  if (std::filesystem::file_size(file) == 0) throw InputError(name + ": the file is empty");
  if (ext == "off") checkOffFile(file);
  if (ext == "ply") checkPlyHeader(file);
  if (ext == "obj") checkObjFaces(file);
  TriangleMesh mesh;
  RawImporter importer(mesh);
  OM::IO::Options options;
  if (!OM::IO::IOManager().read(name, importer, options)) {
    throw InputError(name + ": not a readable " + file.extension().string() + " mesh");
  }
  if (importer.invalidFaces > 0) {
    throw InputError(name + ": " + std::to_string(importer.invalidFaces) + " faces refer to " +
                     "vertices that do not exist (the reader kept " +
                     std::to_string(mesh.points.size()) + "; it drops vertex lines that do not " +
                     "parse as numbers, such as 'nan')");
  }
  if (mesh.triangles.empty()) {
    throw InputError(name + ": the mesh has no faces (" + std::to_string(mesh.points.size()) +
                     " vertices)");
  }
  return mesh;
}

void writeMesh(const std::filesystem::path& file, const TriangleMesh& mesh) {
  const std::string ext = lowerExtension(file);
  if (!OM::IO::IOManager().can_write(ext)) {
    throw UsageError(file.string() + ": unknown mesh format '" + file.extension().string() +
                     "' (writable: .ply, .obj, .off, .stl)");
  }
  OM::TriMesh_ArrayKernelT<> om;
  om.reserve(mesh.points.size(), 3 * mesh.triangles.size() / 2, mesh.triangles.size());
  for (const Vec3f& p : mesh.points) om.add_vertex({p.x, p.y, p.z});
  for (const auto& t : mesh.triangles) {
    const OM::FaceHandle f = om.add_face(OM::VertexHandle(int(t[0])), OM::VertexHandle(int(t[1])),
                                         OM::VertexHandle(int(t[2])));
    if (!f.is_valid()) {
      throw InputError(file.string() + ": cannot write a non-manifold mesh through OpenMesh");
    }
  }
  OM::IO::Options options;
  // OpenMesh would write OFF with normals as "NOFF", which plain-OFF readers (readMesh too)
  // refuse, and STL has face normals only.
  if (!mesh.normals.empty() && (ext == "ply" || ext == "obj")) {
    om.request_vertex_normals();
    for (std::size_t v = 0; v < mesh.normals.size(); ++v) {
      const Vec3f& n = mesh.normals[v];
      om.set_normal(OM::VertexHandle(int(v)), {n.x, n.y, n.z});
    }
    options += OM::IO::Options::VertexNormal;
  }
  AtomicFile out(file);
  ::omlog().disable();  // OpenMesh's writers announce themselves on stdout otherwise
  ::omout().disable();
  if (ext == "ply") options += OM::IO::Options::Binary;
  if (!OM::IO::write_mesh(om, out.tempPath().string(), options)) {
    throw InputError(file.string() + ": cannot write the mesh");
  }
  out.commit();
}

}  // namespace molten
