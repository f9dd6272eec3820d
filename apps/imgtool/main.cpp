// molten-imgtool: OpenEXR utilities for renders: stats, diff, merge (of --spp-range pieces), topng.

#include <array>
#include <cstdio>
#include <filesystem>

#include "molten/cli/run_tool.h"
#include "molten/core/error.h"
#include "molten/core/peak_memory.h"
#include "molten/image/image.h"

namespace {

using namespace molten;

void printStats(const std::string& file) {
  const bool png = std::filesystem::path(file).extension() == ".png";
  const Image image = png ? readPng(file) : readExr(file);
  std::printf("%s: %dx%d (data window at %d,%d of %dx%d)%s\n", file.c_str(), image.width,
              image.height, image.x0, image.y0, image.fullWidth, image.fullHeight,
              png ? ", PNG: the stored sRGB-encoded values in [0, 1]" : "");
  std::printf("%-10s %14s %14s %14s %8s %8s\n", "channel", "min", "max", "mean", "NaN", "Inf");
  for (const ChannelStats& s : imageStats(image))
    std::printf("%-10s %14.6g %14.6g %14.6g %8llu %8llu\n", s.name.c_str(), s.min, s.max, s.mean,
                (unsigned long long)s.nanCount, (unsigned long long)s.infCount);
  for (const auto& [key, value] : image.metadata)
    std::printf("%s: %s\n", key.c_str(), value.c_str());
  std::printf("peak memory: %.1f MiB\n", molten::peakMemoryMiB());
}

// Prints every metric; returns the exit code: 3 when `metric` exceeds failAbove (>= 0), else 0.
int compareImages(const std::string& image, const std::string& reference,
                  const std::vector<int>& crop, const std::string& metric, double failAbove) {
  const Image a = readExr(image), b = readExr(reference);
  std::array<int, 4> window{};
  if (!crop.empty()) window = {crop[0], crop[1], crop[2], crop[3]};
  const ImageDifference d = diffImages(a, b, crop.empty() ? nullptr : &window);
  std::printf(
      "pixels %llu\nMSE %.9g\nRMSE %.9g\nrelMSE %.9g\nMAE %.9g\nmax_abs %.9g\n"
      "peak_memory_mib %.1f\n",
      (unsigned long long)d.pixels, d.mse, d.rmse, d.relMse, d.mae, d.maxAbs,
      molten::peakMemoryMiB());
  const double value = metric == "mse"      ? d.mse
                       : metric == "rmse"   ? d.rmse
                       : metric == "relmse" ? d.relMse
                       : metric == "mae"    ? d.mae
                                            : d.maxAbs;
  if (failAbove >= 0 && value > failAbove) {
    std::fprintf(stderr, "molten-imgtool diff: %s %.9g exceeds %g\n", metric.c_str(), value,
                 failAbove);
    return 3;
  }
  return 0;
}

void mergeRenders(const std::vector<std::string>& inputs, const std::string& out) {
  ImageMerge merge;
  for (const std::string& f : inputs) merge.add(readExr(f));
  const Image merged = merge.result();
  writeExr(merged, out);
  std::printf("%s: %zu images, %s samples per pixel; peak memory %.1f MiB\n", out.c_str(),
              inputs.size(), merged.metadata.at(kSamplesKey).c_str(), molten::peakMemoryMiB());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"molten-imgtool: OpenEXR utilities for molten-render images.", "molten-imgtool"};
  app.require_subcommand(1);

  std::string statsFile;
  auto* stats =
      app.add_subcommand("stats", "per-channel min/max/mean, NaN/Inf counts and metadata (EXR; PNG too)");
  stats->add_option("image", statsFile, "EXR image, or PNG (its stored sRGB values in [0, 1])")
      ->required()
      ->check(CLI::ExistingFile);

  std::string diffA, diffB, metric = "rmse";
  std::vector<int> crop;
  double failAbove = -1;
  auto* diff = app.add_subcommand(
      "diff",
      "compare two images: MSE, RMSE, relMSE (relative to the second image), MAE, max abs "
      "error over R, G, B. Exits 0 even when they differ, unless --fail-above is given");
  diff->add_option("image", diffA, "EXR image")->required()->check(CLI::ExistingFile);
  diff->add_option("reference", diffB, "EXR reference image")->required()->check(CLI::ExistingFile);
  diff->add_option("--crop", crop,
                   "compare only pixels x0 x1 y0 y1 (data-window pixels, half-open)")
      ->expected(4);
  diff->add_option("--fail-above", failAbove, "exit 3 if the --metric exceeds this value");
  diff->add_option("--metric", metric, "metric for --fail-above: mse, rmse, relmse, mae, max")
      ->check(CLI::IsMember({"mse", "rmse", "relmse", "mae", "max"}));

  std::vector<std::string> mergeInputs;
  std::string mergeOut;
  auto* merge = app.add_subcommand(
      "merge", "sample-count-weighted average of partial renders (molten-render --spp-range)");
  merge->add_option("--outfile,-o", mergeOut, "merged EXR")->required();
  merge->add_option("images", mergeInputs, "partial EXR renders of one frame")
      ->required()
      ->check(CLI::ExistingFile);

  std::string pngIn, pngOut;
  float exposure = 0;
  auto* topng = app.add_subcommand("topng", "convert an EXR to an 8-bit sRGB PNG");
  topng->add_option("image", pngIn, "EXR image")->required()->check(CLI::ExistingFile);
  topng->add_option("png", pngOut, "PNG output")->required();
  topng->add_option("--exposure", exposure, "exposure in stops (default 0)");

  int exitCode = 0;
  const int rc = molten::runTool(app, argc, argv, [&] {
    if (stats->parsed())
      printStats(statsFile);
    else if (diff->parsed())
      exitCode = compareImages(diffA, diffB, crop, metric, failAbove);
    else if (merge->parsed())
      mergeRenders(mergeInputs, mergeOut);
    else if (topng->parsed())
      writePng(readExr(pngIn), pngOut, exposure);
  });
  return rc != 0 ? rc : exitCode;
}
