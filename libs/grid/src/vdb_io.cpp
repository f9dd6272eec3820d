#include "molten/grid/vdb_io.h"

#include <openvdb/openvdb.h>

#include <mutex>

#include "molten/core/atomic_file.h"
#include "molten/core/error.h"

namespace molten {

void initializeVdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

namespace {

std::string describeGrids(const std::vector<GridEntry>& grids) {
  if (grids.empty()) return "the file holds no grids";
  std::string s = "grids present:";
  for (const GridEntry& g : grids) s += " '" + g.name + "' (" + g.valueType + ")";
  return s;
}

// Opens `file` for reading, turning OpenVDB's exceptions into InputErrors that name the file.
struct OpenedFile {
  explicit OpenedFile(const std::filesystem::path& path) : file(path.string()) {
    initializeVdb();
    if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such file");
    try {
      file.open(/*delayLoad=*/false);
    } catch (const openvdb::Exception& e) {
      throw InputError(path.string() + ": not a readable VDB file (" + e.what() + ")");
    }
  }
  ~OpenedFile() {
    if (file.isOpen()) file.close();
  }
  openvdb::io::File file;
};

}  // namespace

std::vector<GridEntry> listGrids(const std::filesystem::path& path) {
  OpenedFile opened(path);
  std::vector<GridEntry> entries;
  try {
    openvdb::GridPtrVecPtr metas = opened.file.readAllGridMetadata();
    for (const openvdb::GridBase::Ptr& g : *metas) {
      const auto bytes = g->getMetadata<openvdb::Int64Metadata>(openvdb::GridBase::META_FILE_MEM_BYTES);
      entries.push_back({g->getName(), g->type(), g->valueType(),
                         bytes && bytes->value() > 0 ? std::uint64_t(bytes->value()) : 0});
    }
  } catch (const openvdb::Exception& e) {
    throw InputError(path.string() + ": corrupt VDB file (" + e.what() + ")");
  }
  return entries;
}

GridPtr readGrid(const std::filesystem::path& path, const std::string& name) {
  const std::vector<GridEntry> entries = listGrids(path);
  const auto matches = std::count_if(entries.begin(), entries.end(),
                                     [&](const GridEntry& e) { return e.name == name; });
  if (matches == 0) {
    throw InputError(path.string() + ": no grid named '" + name + "'; " + describeGrids(entries));
  }
  if (matches > 1) {
    throw InputError(path.string() + ": " + std::to_string(matches) + " grids are named '" +
                     name + "', so the name does not say which one to read; " +
                     describeGrids(entries));
  }
  OpenedFile opened(path);
  try {
    return opened.file.readGrid(name);
  } catch (const openvdb::Exception& e) {
    throw InputError(path.string() + ": cannot read grid '" + name + "' (" + e.what() + ")");
  }
}

Compression parseCompression(const std::string& name) {
  if (name == "blosc") return Compression::Blosc;
  if (name == "zip") return Compression::Zip;
  if (name == "none") return Compression::None;
  throw UsageError("unknown compression '" + name + "' (choose blosc, zip or none)");
}

void writeGrids(const std::filesystem::path& path, const std::vector<GridPtr>& grids,
                const WriteOptions& options) {
  initializeVdb();
  AtomicFile out(path);
  openvdb::GridPtrVec vec(grids.begin(), grids.end());
  for (const GridPtr& g : grids) g->setSaveFloatAsHalf(options.half);
  try {
    openvdb::io::File file(out.tempPath().string());
    uint32_t codec = openvdb::io::COMPRESS_ACTIVE_MASK;
    if (options.compression == Compression::Blosc) {
      codec |= openvdb::io::Archive::hasBloscCompression() ? openvdb::io::COMPRESS_BLOSC
                                                            : openvdb::io::COMPRESS_ZIP;
    } else if (options.compression == Compression::Zip) {
      codec |= openvdb::io::COMPRESS_ZIP;
    }
    file.setCompression(codec);
    file.write(vec);
    file.close();
  } catch (const openvdb::Exception& e) {
    throw InputError(path.string() + ": cannot write VDB file (" + e.what() + ")");
  }
  out.commit();
}

void setMetadataPairs(openvdb::GridBase& grid, const std::vector<std::string>& keyValues) {
  for (const std::string& kv : keyValues) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw UsageError("--metadata expects key=value (got '" + kv + "')");
    }
    grid.insertMeta(kv.substr(0, eq), openvdb::StringMetadata(kv.substr(eq + 1)));
  }
}

}  // namespace molten
