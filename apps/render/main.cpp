// molten-render: renders a pbrt-v4 scene (the subset in README) to OpenEXR, with an optional PNG
// preview and a JSON file of statistics.

#include <tbb/info.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include "molten/cli/run_tool.h"
#include "molten/core/atomic_file.h"
#include "molten/core/error.h"
#include "molten/core/interrupt.h"
#include "molten/core/json_writer.h"
#include "molten/core/peak_memory.h"
#include "molten/render/renderer.h"

namespace {

namespace fs = std::filesystem;
using molten::render::RenderOptions;
using molten::render::Scene;

using Warn = std::function<void(const std::string&)>;

constexpr double kMiB = 1024.0 * 1024.0;

void writeStats(const std::string& file, const molten::render::Scene& scene,
                const molten::render::RenderStats& s, int threads,
                const std::vector<std::string>& warnings) {
  using molten::JsonWriter;
  constexpr auto kOneLine = JsonWriter::Layout::OneLine;
  constexpr auto kFixed = JsonWriter::Notation::Fixed;
  constexpr auto kGeneral = JsonWriter::Notation::General;
  const auto summary = scene.summary();
  const auto perSecond = [&](std::uint64_t n) {
    return s.renderSeconds > 0 ? double(n) / s.renderSeconds / 1e6 : 0.0;
  };
  molten::AtomicFile out(file);
  {
    std::ofstream stream(out.tempPath());
    JsonWriter json(stream);
    json.beginObject();
    json.key("scene").value(scene.sourceName());
    json.key("threads").value(threads);
    json.key("phases_seconds").beginObject(kOneLine);
    json.key("parse").value(summary.parseSeconds, kFixed, 6);
    json.key("bvh_build").value(summary.buildSeconds, kFixed, 6);
    json.key("light_power").value(summary.powerSeconds, kFixed, 6);
    json.key("render").value(s.renderSeconds, kFixed, 6);
    json.key("grid_load").value(summary.gridLoadSeconds, kFixed, 6);
    json.key("input_hash").value(summary.hashSeconds, kFixed, 6);
    json.key("light_sampler").value(summary.lightSamplerSeconds, kFixed, 6);
    json.endObject();
    json.key("light_cache").value(summary.lightCache);
    json.key("render_cpu_seconds").value(s.renderCpuSeconds, kFixed, 6);
    json.key("volume_light_power").value(summary.volumePower, kGeneral, 6);
    // null when unknown (with 1 power sample)
    json.key("volume_light_power_relative_stderr")
        .value(summary.volumePowerRelativeStandardError, kGeneral, 6);
    json.key("shapes").value(std::uint64_t(summary.shapes));
    json.key("triangles").value(std::uint64_t(summary.triangles));
    json.key("instances").value(std::uint64_t(summary.instances));
    json.key("instanced_triangles").value(std::uint64_t(summary.instancedTriangles));
    json.key("lights").value(std::uint64_t(summary.lights));
    json.key("samples_per_pixel").value(s.samplesPerPixel);
    json.key("sample_range").beginArray(kOneLine);
    json.value(s.sampleRange[0]).value(s.sampleRange[1]).endArray();
    json.key("paths").value(s.paths);
    json.key("rays").beginObject(kOneLine);
    json.key("camera").value(s.cameraRays).key("bounce").value(s.bounceRays);
    json.key("shadow").value(s.shadowRays).key("total").value(s.rays());
    json.endObject();
    json.key("mrays_per_second").value(perSecond(s.rays()), kFixed, 4);
    json.key("mpaths_per_second").value(perSecond(s.paths), kFixed, 4);
    json.key("peak_memory_mib").value(molten::peakMemoryMiB(), kFixed, 1);
    json.key("memory_estimate_mib").beginObject(kOneLine);
    json.key("grids").value(summary.gridBytes / kMiB, kFixed, 1);
    json.key("geometry").value(summary.geometryBytes / kMiB, kFixed, 1);
    json.key("film").value(s.filmMemoryBytes / kMiB, kFixed, 1);
    json.endObject();
    json.key("nonfinite_samples").value(s.nonFiniteSamples);
    json.key("interior_escapes").value(s.interiorEscapes);
    json.key("stopped_by_time_limit").value(s.stoppedByTimeLimit);
    json.key("interrupted").value(s.interrupted);
    json.key("resumed_samples").value(s.resumedSamples);
    json.key("checkpoints").value(s.checkpoints);
    json.key("warnings").beginArray();
    for (const std::string& warning : warnings) json.value(warning);
    json.endArray();
    json.endObject();
    if (!stream) throw molten::InputError(file + ": cannot write the statistics");
  }
  out.commit();
}

// Where a partial image of this render goes (interrupted, time-limited or a checkpoint): over
// `out` only when that holds nothing or a partial image of this same render, else beside it as
// STEM.partial.exr under the same rule, else nowhere, so that a finished image or another
// render's is never replaced. A PNG cannot say what it holds: its partial image always goes to
// the .partial.exr. `kept` receives why `out` (and the other file) were not used.
std::optional<fs::path> partialImageFile(const fs::path& out, const Scene& scene,
                                         const RenderOptions& options, std::string& kept) {
  std::string why;
  if (out.extension() != ".png" && partialMayReplace(out, scene, options, &why)) return out;
  kept = out.string() + " (" +
         (why.empty() ? "a PNG cannot hold a resumable partial image" : why) + ")";
  fs::path beside = out;
  beside.replace_extension(".partial.exr");
  if (partialMayReplace(beside, scene, options, &why)) return beside;
  kept += " and " + beside.string() + " (" + why + ")";
  return std::nullopt;
}

const char* const kHelp =
    "molten-render: path-traces a pbrt-v4 scene (a subset: see README) with Embree and writes\n"
    "an OpenEXR image (float RGBA + metadata), optionally a PNG preview and statistics.\n"
    "Samples are seeded by (pixel, sample index, dimension): the same scene, seed and spp give\n"
    "the same image for any --nthreads, and --spp-range pieces merged with\n"
    "'molten-imgtool merge' equal the whole render.\n"
    "Interruption: on SIGINT (Ctrl-C) or SIGTERM the tiles in flight finish and the image so\n"
    "far is written (atomically) with a per-pixel 'samples' channel: to the output when that\n"
    "is absent or a partial image of this same render, else to OUT.partial.exr beside it (a\n"
    "finished image or another render's is never replaced); the exit code is then 130\n"
    "(SIGINT) or 143 (SIGTERM). During set-up (parsing, grids, BVH, light power) a signal\n"
    "stops the run within a second without writing anything. A second signal ends the run at\n"
    "once without writing (and without leaving a partial file). '--resume OUT.exr' continues\n"
    "such an image to the requested spp, equal to the uninterrupted render to float\n"
    "round-off.\n"
    "Exit codes: 0 done, 1 usage error, 2 bad input (or too big for --max-memory),\n"
    "130/143 interrupted.";

// The command line, as CLI11 fills it.
struct Flags {
  std::string sceneFile, outfile, pngFile, statsFile, sppRange, resumeFile, maxMemory, lightCache;
  int spp = 0, threads = 0;
  long long seed = -1;
  std::vector<float> crop;
  double timeLimit = 0, checkpointInterval = 0;
  float exposure = 0;
  bool quiet = false, lenient = false, aovs = false, setupOnly = false;
};

void addFlags(CLI::App& app, Flags& f) {
  app.add_option("scene", f.sceneFile, "pbrt-v4 scene file")->required()->check(CLI::ExistingFile);
  app.add_option("--outfile", f.outfile,
                 "output image (.exr, or .png for an 8-bit sRGB image only); "
                 "default: the Film's filename");
  app.add_option("--spp", f.spp, "samples per pixel (overrides the Sampler's pixelsamples)")
      ->check(CLI::Range(1, std::numeric_limits<int>::max()));
  app.add_option("--seed", f.seed, "random seed (overrides the scene's)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--nthreads", f.threads, "worker threads (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--cropwindow", f.crop, "render only the NDC window x0 x1 y0 y1")->expected(4);
  app.add_option("--spp-range", f.sppRange,
                 "render only samples A..B-1 of the spp, as A:B, for splitting a render");
  app.add_option("--time-limit", f.timeLimit,
                 "stop after the sample pass that exceeds this many seconds");
  app.add_option("--checkpoint-interval", f.checkpointInterval,
                 "every this many seconds, write the image so far to the output (.exr) "
                 "atomically, resumable like an interrupted one")
      ->check(CLI::PositiveNumber);
  app.add_option("--resume", f.resumeFile,
                 "continue the partial render in this EXR (interrupted, checkpointed or "
                 "time-limited) to the requested spp; refused if its scene, resolution, window, "
                 "seed, spp or settings differ")
      ->check(CLI::ExistingFile);
  app.add_option("--max-memory", f.maxMemory,
                 "refuse, with an estimate, a scene whose grids, geometry and film would need "
                 "more, e.g. 8G or 512M (default: the available memory, MemAvailable)");
  app.add_option("--png", f.pngFile, "also write an sRGB PNG preview to this file");
  app.add_option("--exposure", f.exposure, "exposure in stops for PNG output (default 0)");
  app.add_option("--stats", f.statsFile,
                 "write statistics (phases, rays, Mrays/s, memory, warnings) as JSON");
  app.add_flag("--aovs", f.aovs, "add albedo, normal and depth (Z) channels to the EXR");
  app.add_flag("--lenient", f.lenient,
               "warn about unsupported scene parameters and features (participating media, "
               "motion blur, hair, subsurface, measured BSDFs, bdpt/mlt/sppm) instead of "
               "failing, and render without them");
  app.add_flag("--quiet", f.quiet,
               "no progress bar or warnings (--stats still lists the warnings)");
  app.add_option("--light-cache", f.lightCache,
                 "read the VolumeLights' per-face power from FILE, or estimate and write it there "
                 "when FILE is absent; a FILE made for another mesh, grid or light is an error");
  app.add_flag("--setup-only", f.setupOnly,
               "only set up the scene (parse, grids, BVH, light power: --light-cache FILE is "
               "rewritten), write --stats and exit without rendering");
}

RenderOptions renderOptions(const Flags& f) {
  RenderOptions options;
  if (f.spp > 0) options.samplesPerPixel = f.spp;
  if (f.seed >= 0) options.seed = std::uint64_t(f.seed);
  options.threads = f.threads;
  if (!f.crop.empty()) {
    const std::vector<float>& c = f.crop;
    if (!(c[0] >= 0 && c[0] < c[1] && c[1] <= 1 && c[2] >= 0 && c[2] < c[3] && c[3] <= 1))
      throw molten::UsageError("--cropwindow needs 0 <= x0 < x1 <= 1 and 0 <= y0 < y1 <= 1");
    options.cropWindow = std::array<float, 4>{c[0], c[1], c[2], c[3]};
  }
  if (!f.sppRange.empty()) {
    int a = 0, b = 0;
    char colon = 0, extra = 0;
    if (std::sscanf(f.sppRange.c_str(), "%d%c%d%c", &a, &colon, &b, &extra) != 3 || colon != ':')
      throw molten::UsageError("--spp-range must be A:B, e.g. 0:16 (got '" + f.sppRange + "')");
    options.sampleRange = std::array<int, 2>{a, b};
  }
  options.timeLimitSeconds = f.timeLimit;
  options.checkpointSeconds = f.checkpointInterval;
  options.aovs = f.aovs;
  options.quiet = f.quiet;
  options.maxMemoryBytes = molten::memoryLimit(f.maxMemory, "--max-memory");
  options.stopRequested = [] { return molten::interruptSignal() != 0; };
  return options;
}

molten::render::SceneLoadOptions loadOptions(const Flags& f, const RenderOptions& render,
                                             const Warn& warn) {
  molten::render::SceneLoadOptions load;
  load.lenient = f.lenient;
  load.maxMemoryBytes = render.maxMemoryBytes;
  load.warn = warn;
  load.quiet = f.quiet;
  load.stopRequested = render.stopRequested;
  load.lightCache = f.lightCache;
  load.rewriteLightCache = f.setupOnly;
  return load;
}

void reportVolumePower(const molten::render::SceneSummary& summary) {
  char error[48] = "unknown with powersamples 1";
  if (std::isfinite(summary.volumePowerRelativeStandardError))
    std::snprintf(error, sizeof error, "%.2g%%", 100 * summary.volumePowerRelativeStandardError);
  std::fprintf(stderr,
               "molten-render: VolumeLight power %.4g (relative standard error %s), %s in %.2f s\n",
               summary.volumePower, error,
               summary.lightCache == "read" ? "read from the light cache" : "estimated",
               summary.powerSeconds);
}

// What an interrupted or time-limited render wrote, and where, or that it wrote nothing.
void reportPartial(const molten::render::RenderStats& stats, int interruptedBy,
                   const std::optional<fs::path>& target, const std::string& kept,
                   const std::string& ext) {
  const std::string cause = stats.interrupted
                                ? std::string("interrupted by ") + molten::signalName(interruptedBy)
                                : std::string("stopped by --time-limit");
  const std::string keptNote = kept.empty() ? "" : " kept " + kept + ";";
  if (target)
    std::fprintf(stderr,
                 "molten-render: %s:%s wrote the partial image %s (every pixel has at least "
                 "%d samples); continue it with --resume %s%s\n",
                 cause.c_str(), keptNote.c_str(), target->c_str(), stats.samplesPerPixel,
                 target->c_str(), ext == ".png" ? (" --outfile " + target->string()).c_str() : "");
  else
    std::fprintf(stderr,
                 "molten-render: %s:%s the partial image (%d samples in every pixel) was not "
                 "written\n",
                 cause.c_str(), keptNote.c_str(), stats.samplesPerPixel);
}

void reportDone(const std::string& out, const molten::render::RenderStats& stats) {
  std::fprintf(
      stderr, "molten-render: %s: %d spp, %.2f s, %.2f Mrays/s%s\n", out.c_str(),
      stats.samplesPerPixel, stats.renderSeconds,
      stats.renderSeconds > 0 ? double(stats.rays()) / stats.renderSeconds / 1e6 : 0.0,
      stats.nonFiniteSamples
          ? (", " + std::to_string(stats.nonFiniteSamples) + " non-finite samples zeroed").c_str()
          : "");
}

// Renders `scene` to the output (or, when partial, where partialImageFile says), with the PNG
// preview and the statistics; returns the signal that interrupted it, or 0.
int renderToFiles(const Flags& f, const Scene& scene, RenderOptions& options, int usedThreads,
                  const Warn& warn, const std::vector<std::string>& warnings) {
  using namespace molten::render;
  const std::string out = f.outfile.empty() ? scene.summary().filmFilename : f.outfile;
  const std::string ext = std::filesystem::path(out).extension().string();
  if (ext != ".exr" && ext != ".png")
    throw molten::UsageError("the output file must end in .exr or .png (got '" + out + "')");
  if (ext != ".exr" && (f.checkpointInterval > 0 || !f.resumeFile.empty()))
    throw molten::UsageError("--checkpoint-interval and --resume need an .exr output");
  molten::Image resumed;
  if (!f.resumeFile.empty()) {
    resumed = molten::readExr(f.resumeFile);
    checkResumable(resumed, f.resumeFile, scene, options);
    options.resumeFrom = &resumed;
  }
  bool checkpointNoted = false;
  options.onCheckpoint = [&](const molten::Image& partial) {
    std::string kept;
    const std::optional<fs::path> target = partialImageFile(out, scene, options, kept);
    if (target) molten::writeExr(partial, *target);
    if (!kept.empty() && !checkpointNoted)
      warn("molten-render: warning: checkpoints " +
           (target ? "go to " + target->string() : std::string("are not written")) + ": kept " +
           kept);
    checkpointNoted = true;
  };

  RenderStats stats;
  molten::Image image = render(scene, options, &stats);
  if (stats.interrupted && stats.paths == 0)
    throw molten::Interrupted("before the first sample was rendered");
  const bool partial = image.metadata[kStatusKey] == "partial";
  std::string kept;
  const std::optional<fs::path> target =
      partial ? partialImageFile(out, scene, options, kept) : std::optional<fs::path>(out);
  if (target && target->extension() == ".exr")
    molten::writeExr(image, *target);
  else if (target)
    molten::writePng(image, *target, f.exposure);
  // The preview of a partial image only goes where the partial image itself went.
  if (!f.pngFile.empty() && target == fs::path(out)) molten::writePng(image, f.pngFile, f.exposure);
  if (stats.interiorEscapes)
    warn("molten-render: warning: " + std::to_string(stats.interiorEscapes) +
         " VolumeLight interior rays escaped (an open mesh?); their segments end at the "
         "emission field's bounds");
  if (!f.statsFile.empty()) writeStats(f.statsFile, scene, stats, usedThreads, warnings);
  const int interruptedBy = stats.interrupted ? molten::interruptSignal() : 0;
  if (partial && (stats.interrupted || !kept.empty()))
    reportPartial(stats, interruptedBy, target, kept, ext);
  if (!f.quiet) reportDone(out, stats);
  return interruptedBy;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kHelp, "molten-render"};
  Flags flags;
  addFlags(app, flags);
  int interruptedBy = 0;
  std::vector<std::string> warnings;
  auto warn = [&](const std::string& message) {
    warnings.push_back(message);
    if (!flags.quiet) std::fprintf(stderr, "%s\n", message.c_str());
  };
  const int exitCode = molten::runTool(app, argc, argv, [&] {
    molten::installInterruptHandlers();
    RenderOptions options = renderOptions(flags);
    const Scene scene = Scene::load(flags.sceneFile, loadOptions(flags, options, warn));
    if (!flags.quiet && scene.summary().volumeLights > 0) reportVolumePower(scene.summary());
    const int usedThreads = flags.threads > 0 ? flags.threads : tbb::info::default_concurrency();
    if (flags.setupOnly) {
      if (!flags.statsFile.empty())
        writeStats(flags.statsFile, scene, molten::render::RenderStats{}, usedThreads, warnings);
      return;
    }
    interruptedBy = renderToFiles(flags, scene, options, usedThreads, warn, warnings);
  });
  return exitCode == 0 && interruptedBy ? molten::exitCodeForSignal(interruptedBy) : exitCode;
}
