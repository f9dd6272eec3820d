// The VolumeLight per-face power estimates of a scene (DESIGN §5), summed per shape: what
// scripts/stability_charts.py compares across powersamples to show where the estimate degrades.
// Prints one JSON object: total power (luminance), faces, faces estimated 0, setup seconds.
//   molten-volume-power scene.pbrt

#include <cstdio>
#include <fstream>
#include <sstream>

#include "molten/core/cli.h"
#include "molten/core/error.h"
#include "scene_data.h"

int main(int argc, char** argv) {
  CLI::App app{"Prints the summed VolumeLight per-face power estimates of a pbrt-v4 scene as JSON.",
               "molten-volume-power"};
  std::string sceneFile;
  app.add_option("scene", sceneFile, "pbrt-v4 scene file")->required()->check(CLI::ExistingFile);
  return molten::runTool(app, argc, argv, [&] {
    std::ifstream in(sceneFile);
    std::stringstream text;
    text << in.rdbuf();
    const std::filesystem::path path(sceneFile);
    const auto scene = molten::render::parseScene(text.str(), sceneFile, path.parent_path(), false,
                                                  [](const std::string&) {});
    double total = 0;
    std::size_t faces = 0, zeroFaces = 0;
    for (const auto& shape : scene->shapes) {
      if (!shape.volume) continue;
      for (std::uint32_t prim = 0; prim < shape.primitiveCount(); ++prim) {
        const double phi = shape.volume->powerEstimate(prim);
        total += phi;
        zeroFaces += phi == 0;
        ++faces;
      }
    }
    if (faces == 0) throw molten::InputError(sceneFile + ": the scene has no VolumeLight");
    std::printf("{\"total_power\": %.9g, \"faces\": %zu, \"zero_faces\": %zu, "
                "\"setup_seconds\": %.6f}\n",
                total, faces, zeroFaces, scene->buildSeconds);
  });
}
