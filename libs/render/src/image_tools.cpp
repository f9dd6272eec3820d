#include <algorithm>
#include <cmath>
#include <limits>

#include "molten/core/error.h"
#include "molten/render/image.h"

namespace molten::render {

std::vector<ChannelStats> imageStats(const Image& image) {
  std::vector<ChannelStats> stats;
  const std::size_t nc = image.channels.size();
  for (std::size_t c = 0; c < nc; ++c) {
    ChannelStats s;
    s.name = image.channels[c];
    double sum = 0;
    std::uint64_t finite = 0;
    s.min = std::numeric_limits<double>::infinity();
    s.max = -std::numeric_limits<double>::infinity();
    for (std::size_t i = c; i < image.pixels.size(); i += nc) {
      const double v = image.pixels[i];
      if (std::isnan(v))
        ++s.nanCount;
      else if (std::isinf(v))
        ++s.infCount;
      else {
        sum += v;
        ++finite;
        s.min = std::min(s.min, v);
        s.max = std::max(s.max, v);
      }
    }
    s.mean = finite ? sum / double(finite) : 0;
    if (!finite) s.min = s.max = 0;
    stats.push_back(s);
  }
  return stats;
}

Image readLinearRgb(const std::filesystem::path& file, const FileLocation& where,
                    std::optional<bool> srgb) {
  const std::string ext = file.extension().string();
  Image image;
  try {
    if (ext == ".exr")
      image = readExr(file);
    else if (ext == ".png")
      image = readPng(file);
    else
      throw InputError(where, "supported image formats: .exr, .png", file.string());
  } catch (const InputError& e) {
    if (!e.where().file.empty()) throw;
    throw InputError(where, e.what());
  }
  const int r = image.channelIndex("R"), g = image.channelIndex("G"), b = image.channelIndex("B");
  const int y = image.channelIndex("Y");
  if ((r < 0 || g < 0 || b < 0) && y < 0)
    throw InputError(where, "the image has no R, G, B or Y channels", file.string());
  const bool decode = srgb.value_or(ext == ".png");
  Image rgb(image.width, image.height, {"R", "G", "B"});
  for (int j = 0; j < image.height; ++j)
    for (int i = 0; i < image.width; ++i)
      for (int c = 0; c < 3; ++c) {
        const float v = image.at(i, j, r >= 0 ? (c == 0 ? r : c == 1 ? g : b) : y);
        rgb.at(i, j, c) =
            decode ? (v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f)) : v;
      }
  return rgb;
}

ImageDifference diffImages(const Image& a, const Image& b, const std::array<int, 4>* crop) {
  if (a.width != b.width || a.height != b.height)
    throw InputError("the images differ in size: " + std::to_string(a.width) + "x" +
                     std::to_string(a.height) + " and " + std::to_string(b.width) + "x" +
                     std::to_string(b.height));
  std::vector<std::pair<int, int>> pairs;
  for (const char* c : {"R", "G", "B"})
    if (a.channelIndex(c) >= 0 && b.channelIndex(c) >= 0)
      pairs.push_back({a.channelIndex(c), b.channelIndex(c)});
  if (pairs.empty())
    for (std::size_t c = 0; c < a.channels.size(); ++c)
      if (b.channelIndex(a.channels[c]) >= 0)
        pairs.push_back({int(c), b.channelIndex(a.channels[c])});
  if (pairs.empty()) throw InputError("the images share no channel");
  int x0 = 0, x1 = a.width, y0 = 0, y1 = a.height;
  if (crop) {
    x0 = std::max(0, (*crop)[0]), x1 = std::min(a.width, (*crop)[1]);
    y0 = std::max(0, (*crop)[2]), y1 = std::min(a.height, (*crop)[3]);
    if (x1 <= x0 || y1 <= y0) throw UsageError("the crop window contains no pixels");
  }
  ImageDifference d;
  double se = 0, rel = 0, ae = 0;
  std::uint64_t n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      for (auto [ca, cb] : pairs) {
        const double va = a.at(x, y, ca), vb = b.at(x, y, cb);
        const double e = va - vb;
        se += e * e;
        rel += e * e / (vb * vb + 1e-2);  // relMSE against the second (reference) image
        ae += std::fabs(e);
        d.maxAbs = std::max(d.maxAbs, std::fabs(e));
        ++n;
      }
      ++d.pixels;
    }
  d.mse = se / double(n);
  d.rmse = std::sqrt(d.mse);
  d.relMse = rel / double(n);
  d.mae = ae / double(n);
  return d;
}

Image mergeImages(const std::vector<Image>& parts) {
  if (parts.empty()) throw UsageError("merge needs at least one image");
  auto withoutCounts = [](std::vector<std::string> channels) {
    std::erase(channels, std::string(kSampleCountChannel));
    return channels;
  };
  const Image& first = parts.front();
  const std::vector<std::string> channels = withoutCounts(first.channels);
  bool perPixel = false;
  for (const Image& p : parts) perPixel = perPixel || p.channelIndex(kSampleCountChannel) >= 0;
  std::vector<std::string> outChannels = channels;
  if (perPixel) outChannels.push_back(kSampleCountChannel);
  Image out(first.width, first.height, outChannels);
  out.fullWidth = first.fullWidth, out.fullHeight = first.fullHeight;
  out.x0 = first.x0, out.y0 = first.y0;
  out.metadata = first.metadata;
  const std::size_t pixels = std::size_t(first.width) * first.height, nc = channels.size();
  std::vector<double> sum(pixels * nc, 0.0), weight(pixels, 0.0);
  long long total = 0;
  for (const Image& p : parts) {
    if (p.width != first.width || p.height != first.height || p.x0 != first.x0 ||
        p.y0 != first.y0 || withoutCounts(p.channels) != channels)
      throw InputError("merge: the images differ in size, window or channels");
    const int countChannel = p.channelIndex(kSampleCountChannel);
    auto it = p.metadata.find(kSamplesKey);
    long long n = 0;
    if (it == p.metadata.end() || (n = std::atoll(it->second.c_str())) < 0 ||
        (n == 0 && countChannel < 0))
      throw InputError(std::string("merge: an image has no positive '") + kSamplesKey +
                       "' metadata (was it written by molten-render?)");
    total += n;
    std::vector<std::size_t> index;
    for (const std::string& c : channels) index.push_back(std::size_t(p.channelIndex(c)));
    const std::size_t stride = p.channels.size();
    for (std::size_t i = 0; i < pixels; ++i) {
      const double w = countChannel >= 0 ? p.pixels[i * stride + countChannel] : double(n);
      weight[i] += w;
      for (std::size_t c = 0; c < nc; ++c) sum[i * nc + c] += w * p.pixels[i * stride + index[c]];
    }
  }
  const long long fewest =
      perPixel ? (long long)*std::min_element(weight.begin(), weight.end()) : total;
  const std::size_t stride = outChannels.size();
  for (std::size_t i = 0; i < pixels; ++i) {
    for (std::size_t c = 0; c < nc; ++c)
      out.pixels[i * stride + c] = weight[i] > 0 ? float(sum[i * nc + c] / weight[i]) : 0.f;
    if (perPixel) out.pixels[i * stride + nc] = float(weight[i]);
  }
  out.metadata[kSamplesKey] = std::to_string(fewest);
  out.metadata["molten:mergedFrom"] = std::to_string(parts.size()) + " images";
  return out;
}

}  // namespace molten::render
