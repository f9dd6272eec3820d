// libFuzzer target: the pbrt-v4 scene parser and tokenizer behind molten-render, fed from memory.
// Relative file names resolve against an empty directory, so Include, Import, plymesh, imagemap
// and volume files do not exist: they, like every other bad input, must be InputErrors. Nothing
// may crash, hang, leak or trip a sanitizer.

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "molten/core/error.h"
#include "molten/render/scene.h"

namespace {
const std::filesystem::path& emptyDirectory() {
  static const std::filesystem::path dir = [] {
    std::string name = (std::filesystem::temp_directory_path() / "molten-fuzz-XXXXXX").string();
    if (!::mkdtemp(name.data())) std::abort();
    return std::filesystem::path(name);
  }();
  return dir;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  molten::render::SceneLoadOptions options;
  options.lenient = size % 2;  // both policies for unsupported parameters
  options.warn = [](const std::string&) {};
  // A few bytes can ask for a huge mesh ("loopsubdiv" quadruples its triangles per level): the
  // memory check refuses it, as molten-render's default limit does, before it is built, and
  // keeps each run well inside the fuzzer's RSS and time limits.
  options.maxMemoryBytes = 128ull << 20;
  try {
    molten::render::Scene::fromString(text, "fuzz.pbrt", emptyDirectory(), options);
  } catch (const molten::InputError&) {
  }
  return 0;
}
