#pragma once
// Scene data parsed from pbrt-v4 text, for the tests of the renderer's internals.

#include <memory>
#include <string>

#include "scene_data.h"

namespace molten::render::test {

// `text` read as the strict scene file test.pbrt in the working directory, warnings dropped.
inline std::unique_ptr<SceneData> sceneFrom(const std::string& text) {
  return loadScene(text, "test.pbrt", ".");
}

}  // namespace molten::render::test
