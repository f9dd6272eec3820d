#pragma once
// Scene data parsed from pbrt-v4 text, for the tests of the renderer's internals.

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "molten/core/error.h"
#include "molten/core/rgb.h"
#include "scene_data.h"

namespace molten::render::test {

// `text` read as the strict scene file test.pbrt in the working directory, warnings dropped.
inline std::unique_ptr<SceneData> sceneFrom(const std::string& text) {
  return loadScene(text, "test.pbrt", ".");
}

// The message of the error that reading `text` as the strict scene file t.pbrt (the files it
// names relative to `dir`) gives, or "(no error)".
inline std::string loadError(const std::string& text, const std::filesystem::path& dir = ".") {
  try {
    loadScene(text, "t.pbrt", dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

inline void expectRgbNear(const Rgb& a, const Rgb& b, float tolerance) {
  const float got[] = {a.r, a.g, a.b}, want[] = {b.r, b.g, b.b};
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], tolerance) << "channel " << c;
}

}  // namespace molten::render::test
