#pragma once
// Float images with named channels and string metadata, as molten-render writes them and
// molten-imgtool reads them; OpenEXR and PNG I/O (atomic writes) and the imgtool operations.

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "molten/core/error.h"

namespace molten {

struct Image {
  int fullWidth = 0, fullHeight = 0;  // display window
  int x0 = 0, y0 = 0;                 // data window origin inside the display window
  int width = 0, height = 0;          // data window size
  std::vector<std::string> channels;  // e.g. R G B A, albedo.R ..., normal.X ..., Z
  std::vector<float> pixels;          // interleaved: (y * width + x) * channels.size() + c
  std::map<std::string, std::string> metadata;

  Image() = default;
  Image(int w, int h, std::vector<std::string> channelNames);
  int channelIndex(const std::string& name) const;  // -1 when absent
  float& at(int x, int y, int c) {
    return pixels[(std::size_t(y) * width + x) * channels.size() + c];
  }
  float at(int x, int y, int c) const {
    return pixels[(std::size_t(y) * width + x) * channels.size() + c];
  }
};

// Metadata keys written by molten-render and read by merge.
inline constexpr const char* kSamplesKey = "molten:samples";  // samples per pixel in this image
// A partial render (interrupted, or a checkpoint) has its per-pixel sample counts in this channel;
// kSamplesKey is then the smallest of them.
inline constexpr const char* kSampleCountChannel = "samples";

// A file that is no OpenEXR image is an InputError that says so (e.g. a PNG given by mistake).
Image readExr(const std::filesystem::path& file);
// The size, channels and metadata of an EXR, without its pixels.
Image readExrHeader(const std::filesystem::path& file);
// An 8- or 16-bit PNG as R, G, B, A floats in [0, 1], still in its sRGB encoding.
Image readPng(const std::filesystem::path& file);
void writeExr(const Image& image, const std::filesystem::path& file);
// sRGB 8-bit preview of the R, G, B channels scaled by 2^exposure.
void writePng(const Image& image, const std::filesystem::path& file, float exposure = 0);

// Reads an EXR or PNG (by extension) as linear R, G, B (a Y-only image is replicated). `srgb`:
// decode the sRGB transfer curve (default: for PNG only). Errors carry `where`.
Image readLinearRgb(const std::filesystem::path& file, const FileLocation& where,
                    std::optional<bool> srgb = std::nullopt);

struct ChannelStats {
  std::string name;
  double min = 0, max = 0, mean = 0;
  std::uint64_t nanCount = 0, infCount = 0;
};
std::vector<ChannelStats> imageStats(const Image& image);

struct ImageDifference {
  double mse = 0, rmse = 0, relMse = 0, mae = 0, maxAbs = 0;
  std::uint64_t pixels = 0;
};
// Compares the channels both images share among R, G, B (or all shared channels if none of those),
// over the data window or the crop [x0, x1) x [y0, y1) of it.
ImageDifference diffImages(const Image& a, const Image& b,
                           const std::array<int, 4>* crop = nullptr);

// Sample-count-weighted average of partial renders of one frame (from --spp-range), reading the
// counts per pixel from kSampleCountChannel where a part has it (partial renders: interrupted or
// time-limited), else from kSamplesKey. Parts may also be tiles (--cropwindow) of one display
// window: the result covers their union, and without per-pixel counts every pixel of it must
// receive the same total sample count. The result's metadata is the first image's, with the
// total count (the fewest per pixel, and the channel, when counts are per pixel).
Image mergeImages(const std::vector<Image>& parts);
// The same one part at a time, so that a merge of many large parts holds only one of them.
class ImageMerge {
 public:
  void add(const Image& part);
  Image result() const;

 private:
  Image header_;  // the first part's size, channels (without kSampleCountChannel) and metadata
  std::vector<double> sum_;                // sample-weighted sums over the display window
  std::vector<double> samples_;            // per display-window pixel
  bool perPixel_ = false;                  // some part had kSampleCountChannel
  int x0_ = 0, y0_ = 0, x1_ = 0, y1_ = 0;  // the union of the parts' data windows
  std::size_t parts_ = 0;
};

}  // namespace molten
