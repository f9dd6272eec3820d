#pragma once
// Reading and writing .vdb files: grid selection by name with helpful errors, atomic writes,
// compression and half-float storage, and user metadata.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "molten/grid/vdb_fwd.h"

namespace molten {

void initializeVdb();  // registers OpenVDB's types; cheap after the first call, thread-safe

struct GridEntry {
  std::string name;
  std::string type;  // OpenVDB's type name, e.g. "Tree_float_5_4_3"
  std::string valueType;  // e.g. "float", "vec3s"
  std::uint64_t memoryBytes = 0;  // in memory once read (OpenVDB's file_mem_bytes); 0: unknown
};

// The grids stored in a file, in file order. Throws InputError naming the file.
std::vector<GridEntry> listGrids(const std::filesystem::path& file);

// Reads the grid called `name`. A missing or ambiguous name is an InputError that lists the
// grids present with their types.
GridPtr readGrid(const std::filesystem::path& file, const std::string& name);

enum class Compression { Blosc, Zip, None };
Compression parseCompression(const std::string& name);  // "blosc" | "zip" | "none", else UsageError

struct WriteOptions {
  Compression compression = Compression::Blosc;
  bool half = false;  // store float data as 16-bit halves
};

// Writes the grids to `file` atomically (temporary file + rename). Throws InputError.
void writeGrids(const std::filesystem::path& file, const std::vector<GridPtr>& grids,
                const WriteOptions& options = {});

// Applies "key=value" pairs as string metadata; a pair without '=' or with an empty key is a
// UsageError.
void setMetadataPairs(openvdb::GridBase& grid, const std::vector<std::string>& keyValues);

}  // namespace molten
