// OpenEXR and PNG I/O. The only translation unit that includes OpenEXR and libpng headers.

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfTestFile.h>
#include <png.h>

#include <algorithm>
#include <cmath>

#include "molten/core/atomic_file.h"
#include "molten/core/error.h"
#include "molten/image/image.h"

namespace molten {

Image::Image(int w, int h, std::vector<std::string> channelNames)
    : fullWidth(w),
      fullHeight(h),
      width(w),
      height(h),
      channels(std::move(channelNames)),
      pixels(std::size_t(w) * std::size_t(h) * channels.size(), 0.f) {}

int Image::channelIndex(const std::string& name) const {
  for (std::size_t i = 0; i < channels.size(); ++i)
    if (channels[i] == name) return int(i);
  return -1;
}

namespace {

Image readExrImage(const std::filesystem::path& file, bool pixels) {
  if (!Imf::isOpenExrFile(file.c_str()))
    throw InputError(file.string() + ": not an OpenEXR image (molten-render and molten-imgtool "
                                     "read .exr files; 'molten-imgtool stats' also reads PNG)");
  try {
    Imf::InputFile in(file.c_str());
    const Imf::Header& header = in.header();
    const Imath::Box2i data = header.dataWindow(), display = header.displayWindow();
    std::vector<std::string> names;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it)
      names.push_back(it.name());
    // R, G, B, A first, in that order; then the others alphabetically (EXR stores them sorted).
    std::vector<std::string> ordered;
    for (const char* c : {"R", "G", "B", "A"})
      if (std::find(names.begin(), names.end(), c) != names.end()) ordered.push_back(c);
    for (const std::string& n : names)
      if (std::find(ordered.begin(), ordered.end(), n) == ordered.end()) ordered.push_back(n);
    Image image(pixels ? data.max.x - data.min.x + 1 : 0, pixels ? data.max.y - data.min.y + 1 : 0,
                ordered);
    image.width = data.max.x - data.min.x + 1;
    image.height = data.max.y - data.min.y + 1;
    image.fullWidth = display.max.x - display.min.x + 1;
    image.fullHeight = display.max.y - display.min.y + 1;
    image.x0 = data.min.x - display.min.x;
    image.y0 = data.min.y - display.min.y;
    if (pixels) {
      const std::size_t nc = ordered.size();
      Imf::FrameBuffer fb;
      char* base = reinterpret_cast<char*>(image.pixels.data()) -
                   (std::ptrdiff_t(data.min.x) + std::ptrdiff_t(data.min.y) * image.width) *
                       std::ptrdiff_t(nc * sizeof(float));
      for (std::size_t c = 0; c < nc; ++c)
        fb.insert(ordered[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), nc * sizeof(float),
                                         nc * sizeof(float) * std::size_t(image.width)));
      in.setFrameBuffer(fb);
      in.readPixels(data.min.y, data.max.y);
    }
    for (auto it = header.begin(); it != header.end(); ++it)
      if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
        image.metadata[it.name()] = s->value();
    return image;
  } catch (const std::exception& e) {
    throw InputError(file.string() + ": cannot read the OpenEXR image: " + e.what());
  }
}

}  // namespace

Image readExr(const std::filesystem::path& file) { return readExrImage(file, true); }

Image readExrHeader(const std::filesystem::path& file) { return readExrImage(file, false); }

Image readPng(const std::filesystem::path& file) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, file.c_str()))
    throw InputError(file.string() + ": cannot read the PNG image: " + png.message);
  png.format = PNG_FORMAT_RGBA;
  std::vector<png_byte> bytes(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, bytes.data(), 0, nullptr))
    throw InputError(file.string() + ": cannot read the PNG image: " + png.message);
  Image image(int(png.width), int(png.height), {"R", "G", "B", "A"});
  for (std::size_t i = 0; i < bytes.size(); ++i) image.pixels[i] = float(bytes[i]) / 255.f;
  return image;
}

void writeExr(const Image& image, const std::filesystem::path& file) {
  AtomicFile out(file);
  try {
    const Imath::Box2i display({0, 0}, {image.fullWidth - 1, image.fullHeight - 1});
    const Imath::Box2i data({image.x0, image.y0},
                            {image.x0 + image.width - 1, image.y0 + image.height - 1});
    Imf::Header header(display, data);
    for (const auto& [key, value] : image.metadata) header.insert(key, Imf::StringAttribute(value));
    const std::size_t nc = image.channels.size();
    Imf::FrameBuffer fb;
    const char* base = reinterpret_cast<const char*>(image.pixels.data()) -
                       (std::ptrdiff_t(image.x0) + std::ptrdiff_t(image.y0) * image.width) *
                           std::ptrdiff_t(nc * sizeof(float));
    for (std::size_t c = 0; c < nc; ++c) {
      header.channels().insert(image.channels[c], Imf::Channel(Imf::FLOAT));
      fb.insert(image.channels[c],
                Imf::Slice(Imf::FLOAT, const_cast<char*>(base) + c * sizeof(float),
                           nc * sizeof(float), nc * sizeof(float) * std::size_t(image.width)));
    }
    Imf::OutputFile exr(out.tempPath().c_str(), header);
    exr.setFrameBuffer(fb);
    exr.writePixels(image.height);
  } catch (const std::exception& e) {
    throw InputError(file.string() + ": cannot write the OpenEXR image: " + e.what());
  }
  out.commit();
}

void writePng(const Image& image, const std::filesystem::path& file, float exposure) {
  const int r = image.channelIndex("R"), g = image.channelIndex("G"), b = image.channelIndex("B");
  if (r < 0 || g < 0 || b < 0)
    throw InputError(file.string() + ": the image has no R, G, B channels");
  const float scale = std::exp2(exposure);
  auto encode = [&](float v) {
    v = std::isfinite(v) ? std::clamp(v * scale, 0.f, 1.f) : 0.f;
    const float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
    return png_byte(std::lround(s * 255));
  };
  std::vector<png_byte> rgb(std::size_t(image.width) * image.height * 3);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::size_t i = (std::size_t(y) * image.width + x) * 3;
      rgb[i] = encode(image.at(x, y, r));
      rgb[i + 1] = encode(image.at(x, y, g));
      rgb[i + 2] = encode(image.at(x, y, b));
    }
  AtomicFile out(file);
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = png_uint_32(image.width);
  png.height = png_uint_32(image.height);
  png.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&png, out.tempPath().c_str(), 0, rgb.data(), 0, nullptr))
    throw InputError(file.string() + ": cannot write the PNG image: " + png.message);
  out.commit();
}

}  // namespace molten
