// Converts an OpenEXR image (as molten-render writes it) into a numpy .npy file, float32 of
// shape (height, width, channels), and prints the channel names on stdout, one line, so that
// chart scripts on the system Python (which has numpy but no OpenEXR module) can read pixels.
//   molten-exr2npy image.exr image.npy

#include <cstdio>
#include <fstream>
#include <string>

#include "molten/cli/run_tool.h"
#include "molten/core/atomic_file.h"
#include "molten/core/error.h"
#include "molten/image/image.h"

namespace {

// The .npy format, version 1.0: magic, header length, a Python dict literal padded with spaces
// to a multiple of 64 bytes and ending in a newline, then the raw little-endian data.
void writeNpy(const molten::Image& image, const std::string& file) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(image.height) + ", " + std::to_string(image.width) + ", " +
                       std::to_string(image.channels.size()) + "), }";
  const std::size_t preamble = 10;  // magic (6) + version (2) + header length (2)
  header.append(64 - (preamble + header.size() + 1) % 64, ' ');
  header += '\n';
  molten::AtomicFile out(file);
  {
    std::ofstream npy(out.tempPath(), std::ios::binary);
    npy.write("\x93NUMPY\x01\x00", 8);
    const unsigned short length = static_cast<unsigned short>(header.size());
    const char lengthBytes[2] = {char(length & 0xff), char(length >> 8)};
    npy.write(lengthBytes, 2);
    npy << header;
    npy.write(reinterpret_cast<const char*>(image.pixels.data()),
              std::streamsize(image.pixels.size() * sizeof(float)));
    if (!npy) throw molten::InputError(file + ": cannot write");
  }
  out.commit();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Converts an OpenEXR image to a float32 .npy array (height, width, channels) and "
               "prints its channel names.",
               "molten-exr2npy"};
  std::string input, output;
  app.add_option("image", input, "OpenEXR image")->required()->check(CLI::ExistingFile);
  app.add_option("npy", output, "the .npy file to write")->required();
  return molten::runTool(app, argc, argv, [&] {
    const molten::Image image = molten::readExr(input);
    writeNpy(image, output);
    for (std::size_t c = 0; c < image.channels.size(); ++c)
      std::printf("%s%s", c ? " " : "", image.channels[c].c_str());
    std::printf("\n");
  });
}
