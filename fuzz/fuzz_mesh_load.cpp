// libFuzzer target: mesh loading. The first byte picks the reader: molten-render's own PLY reader
// (plymesh) or libs/mesh's OpenMesh-based readMesh (molten-voxelize) for .ply, .obj, .off or .stl.
// Any input may be rejected with an InputError; nothing may crash, hang, leak or trip a sanitizer.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "molten/core/error.h"
#include "molten/mesh/mesh_io.h"
#include "shapes.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* const kExtensions[] = {"ply", "ply", "obj", "off", "stl"};
  const unsigned reader = data[0] % 5;  // 0: render's readPly; 1-4: readMesh by extension
  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("molten-fuzz-" + std::to_string(::getpid()) + "." +
                                      kExtensions[reader]);
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
  }
  try {
    if (reader == 0)
      molten::render::readPly(file, molten::FileLocation{"fuzz.pbrt", 1, 1});
    else
      molten::readMesh(file);
  } catch (const molten::InputError&) {
  }
  std::filesystem::remove(file);
  return 0;
}
