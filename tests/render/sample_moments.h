#pragma once
// Means with their standard errors, for tests that compare Monte Carlo estimates with closed
// forms or with each other.

#include <algorithm>
#include <cmath>

#include "molten/image/image.h"

namespace molten::render::test {

struct SampleMoments {
  double mean = 0, standardError = 0;
};

// The mean of value(i) over i in [0, n) and its standard error.
template <class F>
SampleMoments momentsOf(int n, F&& value) {
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double v = value(i);
    sum += v;
    sum2 += v * v;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / (n - 1))};
}

// Over the pixels of one channel of an image.
inline SampleMoments channelMoments(const Image& image, int channel) {
  return momentsOf(image.width * image.height, [&](int i) {
    return double(image.at(i % image.width, i / image.width, channel));
  });
}

}  // namespace molten::render::test
