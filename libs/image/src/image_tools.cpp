#include <algorithm>
#include <cmath>
#include <limits>

#include "molten/core/error.h"
#include "molten/image/image.h"

namespace molten {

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

namespace {
std::vector<std::string> withoutSampleCounts(std::vector<std::string> channels) {
  std::erase(channels, std::string(kSampleCountChannel));
  return channels;
}
}  // namespace

void ImageMerge::add(const Image& part) {
  if (parts_ == 0) {
    header_ = part;
    header_.pixels = {};  // keeps only the description
    header_.channels = withoutSampleCounts(part.channels);
    sum_.assign(std::size_t(part.fullWidth) * part.fullHeight * header_.channels.size(), 0.0);
    samples_.assign(std::size_t(part.fullWidth) * part.fullHeight, 0);
    x0_ = part.x0, y0_ = part.y0, x1_ = part.x0 + part.width, y1_ = part.y0 + part.height;
  } else if (part.fullWidth != header_.fullWidth || part.fullHeight != header_.fullHeight ||
             withoutSampleCounts(part.channels) != header_.channels) {
    throw InputError("merge: the images differ in display window or channels");
  }
  const int countChannel = part.channelIndex(kSampleCountChannel);
  auto it = part.metadata.find(kSamplesKey);
  long long n = 0;
  if (it == part.metadata.end() || (n = std::atoll(it->second.c_str())) < 0 ||
      (n == 0 && countChannel < 0))
    throw InputError(std::string("merge: an image has no positive '") + kSamplesKey +
                     "' metadata (was it written by molten-render?)");
  if (part.x0 < 0 || part.y0 < 0 || part.x0 + part.width > part.fullWidth ||
      part.y0 + part.height > part.fullHeight)
    throw InputError("merge: an image's data window lies outside its display window");
  perPixel_ = perPixel_ || countChannel >= 0;
  x0_ = std::min(x0_, part.x0), y0_ = std::min(y0_, part.y0);
  x1_ = std::max(x1_, part.x0 + part.width), y1_ = std::max(y1_, part.y0 + part.height);
  const std::size_t nc = header_.channels.size();
  std::vector<int> index;
  for (const std::string& c : header_.channels) index.push_back(part.channelIndex(c));
  for (int y = 0; y < part.height; ++y)
    for (int x = 0; x < part.width; ++x) {
      const std::size_t pixel = std::size_t(part.y0 + y) * part.fullWidth + (part.x0 + x);
      const double w = countChannel >= 0 ? part.at(x, y, countChannel) : double(n);
      samples_[pixel] += w;
      for (std::size_t c = 0; c < nc; ++c) sum_[pixel * nc + c] += w * part.at(x, y, index[c]);
    }
  ++parts_;
}

Image ImageMerge::result() const {
  if (parts_ == 0) throw UsageError("merge needs at least one image");
  std::vector<std::string> channels = header_.channels;
  if (perPixel_) channels.push_back(kSampleCountChannel);
  Image out(x1_ - x0_, y1_ - y0_, channels);
  out.fullWidth = header_.fullWidth, out.fullHeight = header_.fullHeight;
  out.x0 = x0_, out.y0 = y0_;
  out.metadata = header_.metadata;
  const std::size_t nc = header_.channels.size();
  // Without per-pixel counts, tiles (parts with different data windows, from --cropwindow) must
  // cover the merged window evenly: a pixel with fewer samples means a missing or doubled part.
  // Partial renders legitimately differ per pixel; their count channel says by how much.
  const double first = samples_[std::size_t(y0_) * out.fullWidth + x0_];
  double fewest = first;
  for (int y = y0_; y < y1_; ++y)
    for (int x = x0_; x < x1_; ++x) {
      const std::size_t pixel = std::size_t(y) * out.fullWidth + x;
      const double n = samples_[pixel];
      if (!perPixel_ && n != first)
        throw InputError("merge: pixel (" + std::to_string(x) + ", " + std::to_string(y) +
                         ") has " + std::to_string((long long)n) + " samples but pixel (" +
                         std::to_string(x0_) + ", " + std::to_string(y0_) + ") has " +
                         std::to_string((long long)first) +
                         ": the parts do not cover the window evenly");
      fewest = std::min(fewest, n);
      for (std::size_t c = 0; c < nc; ++c)
        out.at(x - x0_, y - y0_, int(c)) = n > 0 ? float(sum_[pixel * nc + c] / n) : 0.f;
      if (perPixel_) out.at(x - x0_, y - y0_, int(nc)) = float(n);
    }
  out.metadata[kSamplesKey] = std::to_string((long long)fewest);
  out.metadata["molten:mergedFrom"] = std::to_string(parts_) + " images";
  if (x0_ != header_.x0 || y0_ != header_.y0 || out.width != header_.width ||
      out.height != header_.height)
    out.metadata["molten:cropWindow"] = "merged from tiles";
  return out;
}

Image mergeImages(const std::vector<Image>& parts) {
  ImageMerge merge;
  for (const Image& part : parts) merge.add(part);
  return merge.result();
}

}  // namespace molten
