// molten-voxelize: a closed mesh -> a sparse emission field (height or temperature rule).

#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <optional>

#include "molten/cli/run_tool.h"
#include "molten/core/error.h"
#include "molten/core/peak_memory.h"
#include "molten/grid/grid_summary.h"
#include "molten/grid/vdb_io.h"
#include "molten/mesh/emission_rules.h"
#include "molten/mesh/mesh_check.h"
#include "molten/mesh/mesh_io.h"
#include "molten/mesh/voxel_size.h"
#include "molten/mesh/voxelize.h"

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

molten::BlackbodyMode parseBlackbodyMode(const std::string& name) {
  if (name == "normalized") return molten::BlackbodyMode::Normalized;
  if (name == "physical") return molten::BlackbodyMode::Physical;
  throw molten::UsageError("unknown blackbody mode '" + name + "' (choose normalized or physical)");
}

// The voxel size options: exactly one of them chooses the size (the CLI allows at most one).
struct VoxelSizeOptions {
  double voxelSize = 0;       // --voxel-size
  int resolution = 0;         // --resolution
  std::string cameraScene;    // --camera
  double pixelsPerVoxel = 1;  // with --camera
};

// The voxel size and how it was chosen, as the grid's metadata records it.
struct VoxelSizeChoice {
  double size = 0;
  std::string from;
};

VoxelSizeChoice chooseVoxelSize(const VoxelSizeOptions& o, const molten::TriangleMesh& mesh,
                                const std::string& meshPath) {
  if (o.resolution > 0)
    return {molten::voxelSizeForResolution(mesh, o.resolution),
            "resolution " + std::to_string(o.resolution)};
  if (!o.cameraScene.empty()) {
    const molten::PbrtCamera camera = molten::readPbrtCamera(o.cameraScene, meshPath);
    return {molten::voxelSizeForCamera(camera, mesh, o.pixelsPerVoxel),
            "camera " + o.cameraScene + ", " + formatNumber(o.pixelsPerVoxel) +
                " pixels per voxel"};
  }
  if (o.voxelSize > 0) return {o.voxelSize, "given"};
  throw molten::UsageError("choose the voxel size: --voxel-size, --resolution or --camera");
}

int parseAxis(const std::string& name) {
  if (name == "x") return 0;
  if (name == "y") return 1;
  if (name == "z") return 2;
  throw molten::UsageError("unknown axis '" + name + "' (choose x, y or z)");
}

const char* const kHelp =
    "Voxelizes the interior of a closed triangle mesh (PLY, OBJ, OFF, STL) into a sparse "
    "OpenVDB emission field: only voxels whose centres lie inside are active, deep interior "
    "regions are built from tiles, and the voxel size is the coarsest the scene needs. The "
    "height rule ramps emission along an axis (float 'emission', or Vec3f 'Le' with --color); "
    "the temperature rule writes a float 'temperature' grid in kelvin, hotter at the bottom "
    "and cooler in a skin below the surface (or, with --bake-rgb, its blackbody colour as "
    "Vec3f 'Le'). Open or non-manifold meshes are refused unless "
    "--allow-open; inside-out meshes are flipped with a warning.";

// The command line, as CLI11 fills it.
struct Flags {
  std::string checkPath, meshPath, outPath, rule = "height";
  std::string axisName = "y", rampName = "linear", compression = "blosc";
  VoxelSizeOptions sizeOptions;
  int threads = 0;
  std::vector<double> range, colour;
  double bottomValue = 1, topValue = 0.2;
  double bottomKelvin = 1400, topKelvin = 1000, skinDepth = -1, skinDrop = 200;
  bool allowOpen = false, half = false, quiet = false, bakeRgb = false;
  std::string blackbodyMode = "normalized", maxMemory;
  double bakeScale = 1;
  std::vector<std::string> metadata;
};

void addFlags(CLI::App& app, Flags& f) {
  app.add_option("--check", f.checkPath,
                 "Only print the mesh report; exit 0 for a closed manifold mesh, 2 otherwise");
  app.add_option("mesh", f.meshPath, "Input mesh");
  app.add_option("-o,--output", f.outPath, "Output .vdb (written atomically)");
  app.add_option("--rule", f.rule, "height | temperature")->capture_default_str();
  auto* sizeGroup = app.add_option_group("voxel size", "Exactly one of these");
  sizeGroup->add_option("--voxel-size", f.sizeOptions.voxelSize, "Voxel edge length, mesh units");
  sizeGroup->add_option("--resolution", f.sizeOptions.resolution,
                        "Voxels across the mesh's largest extent");
  sizeGroup->add_option("--camera", f.sizeOptions.cameraScene,
                        "pbrt-v4 scene: voxel = --pixels-per-voxel pixels at the mesh vertex "
                        "nearest the camera, with the mesh placed by the transform in force at "
                        "the Shape \"plymesh\" that names it (a minimal reader: LookAt, "
                        "Transform, perspective fov, Film resolution, attribute blocks; no "
                        "Include)");
  sizeGroup->require_option(0, 1);
  app.add_option("--pixels-per-voxel", f.sizeOptions.pixelsPerVoxel, "With --camera")
      ->capture_default_str();
  app.add_option("--axis", f.axisName, "Height axis: x, y or z")->capture_default_str();
  app.add_option("--range", f.range, "Height range START END along the axis (default: mesh bounds)")
      ->expected(2);
  app.add_option("--ramp", f.rampName, "linear | smoothstep")->capture_default_str();
  app.add_option("--bottom-value", f.bottomValue, "height: emission at the range start")
      ->capture_default_str();
  app.add_option("--top-value", f.topValue, "height: emission at the range end")
      ->capture_default_str();
  app.add_option("--color", f.colour, "height: linear RGB colour; writes a Vec3f 'Le' grid")
      ->expected(3);
  app.add_option("--bottom-kelvin", f.bottomKelvin, "temperature: at the range start")
      ->capture_default_str();
  app.add_option("--top-kelvin", f.topKelvin, "temperature: at the range end")
      ->capture_default_str();
  app.add_option("--skin-depth", f.skinDepth,
                 "temperature: skin thickness, mesh units (default 2% of the largest extent)");
  app.add_option(
         "--skin-drop", f.skinDrop,
         "temperature: kelvin cooler at the surface, fading linearly to 0 at the skin depth")
      ->capture_default_str();
  app.add_flag(
      "--bake-rgb", f.bakeRgb,
      "temperature: write a Vec3f 'Le' grid = --scale x blackbody colour instead of kelvin");
  app.add_option("--blackbody", f.blackbodyMode,
                 "With --bake-rgb: normalized (luminance 1) | physical (sigma T^4 / pi)")
      ->capture_default_str();
  app.add_option("--scale", f.bakeScale, "With --bake-rgb: factor on the colour")
      ->capture_default_str();
  app.add_flag("--allow-open", f.allowOpen,
               "Voxelize open or non-manifold meshes with a winding-number inside test");
  app.add_option("--metadata", f.metadata, "Extra key=value grid metadata, repeatable");
  app.add_option("--compression", f.compression, "blosc | zip | none")->capture_default_str();
  app.add_flag("--half", f.half, "Store values as 16-bit floats");
  app.add_option("--threads", f.threads, "Worker threads (default: all cores)");
  app.add_option("--max-memory", f.maxMemory,
                 "Refuse, with an estimate and before voxelizing, a voxel size that would need "
                 "more, e.g. 8G or 512M (default: the available memory, MemAvailable)");
  app.add_flag("-q,--quiet", f.quiet, "No progress bar");
}

// --check: the mesh report only.
void checkOnly(const std::string& path) {
  const molten::TriangleMesh mesh = molten::readMesh(path);
  const molten::MeshReport report = molten::checkMesh(mesh);
  std::printf("%s\n%s", path.c_str(), molten::formatReport(report, mesh).c_str());
  if (!report.closedManifold()) throw molten::InputError(path + ": not a closed manifold mesh");
}

// The emission rule over the interior's distance field.
molten::GridPtr applyRule(const Flags& f, const molten::Interior& interior,
                          const molten::HeightRamp& height, double skinDepth) {
  if (f.rule == "height") {
    molten::HeightRule heightRule{height, f.bottomValue, f.topValue, std::nullopt};
    if (!f.colour.empty())
      heightRule.colour = molten::Rgb(float(f.colour[0]), float(f.colour[1]), float(f.colour[2]));
    return molten::applyHeightRule(*interior.distance, heightRule);
  }
  const molten::TemperatureRule temperatureRule{height, f.bottomKelvin, f.topKelvin, skinDepth,
                                                f.skinDrop};
  molten::GridPtr grid = molten::applyTemperatureRule(*interior.distance, temperatureRule);
  if (f.bakeRgb)
    grid = molten::bakeBlackbody(*grid, parseBlackbodyMode(f.blackbodyMode), f.bakeScale);
  return grid;
}

// The wall time of each step, for the report.
struct StepSeconds {
  double load = 0, voxelize = 0, rule = 0, write = 0;
};

void printReport(const Flags& f, const molten::TriangleMesh& mesh, const VoxelSizeChoice& voxel,
                 const molten::Interior& interior, bool windingNumber,
                 const openvdb::GridBase& grid, const StepSeconds& seconds, double totalSeconds) {
  std::printf("%s: %zu triangles -> %s, voxel %g (%s)\n", f.meshPath.c_str(), mesh.triangles.size(),
              f.outPath.c_str(), voxel.size, voxel.from.c_str());
  if (windingNumber) {
    std::printf("inside test: winding number, %llu ambiguous voxels (1/4 < w < 3/4)\n",
                (unsigned long long)interior.ambiguousVoxels);
  }
  const molten::GridSummary interiorSummary = molten::summarizeGrid(*interior.distance);
  std::printf("interior: %llu voxels in %llu leaves + %llu tiles, %.2f MiB\n",
              (unsigned long long)interiorSummary.activeVoxels,
              (unsigned long long)interiorSummary.leafNodes,
              (unsigned long long)interiorSummary.activeTiles,
              double(interiorSummary.memoryBytes) / (1 << 20));
  std::printf("%s", molten::formatSummary(molten::summarizeGrid(grid)).c_str());
  std::printf(
      "time: load+check %.2f s, voxelize %.2f s, rule %.2f s, write %.2f s, total %.2f s; "
      "peak memory %.0f MiB\n",
      seconds.load, seconds.voxelize, seconds.rule, seconds.write, totalSeconds,
      molten::peakMemoryMiB());
}

void voxelize(Flags& f) {
  std::optional<tbb::global_control> threadLimit;
  if (f.threads > 0) threadLimit.emplace(tbb::global_control::max_allowed_parallelism, f.threads);
  if (!f.checkPath.empty()) return checkOnly(f.checkPath);
  if (f.meshPath.empty() || f.outPath.empty()) {
    throw molten::UsageError("give a mesh and -o OUTPUT.vdb (or --check MESH)");
  }
  if (f.bakeRgb && f.rule != "temperature")
    throw molten::UsageError("--bake-rgb needs --rule temperature");
  if (f.rule != "height" && f.rule != "temperature") {
    throw molten::UsageError("unknown rule '" + f.rule + "' (choose height or temperature)");
  }
  StepSeconds seconds;
  const auto start = std::chrono::steady_clock::now();
  molten::TriangleMesh mesh = molten::readMesh(f.meshPath);
  const molten::MeshReport report = molten::checkMesh(mesh);
  molten::requireVoxelizable(report, mesh, f.meshPath, f.allowOpen);
  if (report.insideOut()) {
    std::fprintf(stderr, "warning: %s is inside-out (signed volume %g); flipped its triangles\n",
                 f.meshPath.c_str(), report.volume);
    molten::flipOrientation(mesh);
  }
  seconds.load = secondsSince(start);

  const VoxelSizeChoice voxel = chooseVoxelSize(f.sizeOptions, mesh, f.meshPath);

  const molten::Bounds3d bounds = mesh.bounds();
  molten::HeightRamp height;
  height.axis = parseAxis(f.axisName);
  height.ramp = molten::parseRamp(f.rampName);
  height.start = f.range.empty() ? bounds.min[height.axis] : f.range[0];
  height.end = f.range.empty() ? bounds.max[height.axis] : f.range[1];
  const double skinDepth = f.skinDepth < 0 ? 0.02 * bounds.maxExtent() : f.skinDepth;

  molten::VoxelizeOptions options;
  options.voxelSize = voxel.size;
  options.exactDepth = f.rule == "temperature" ? skinDepth : 0.0;
  options.windingNumber = f.allowOpen && !report.closedManifold();
  options.quiet = f.quiet;
  options.maxMemoryBytes = molten::memoryLimit(f.maxMemory, "--max-memory");
  options.emissionFloats = !f.colour.empty() || f.bakeRgb ? 3 : 1;
  const auto voxelizeStart = std::chrono::steady_clock::now();
  const molten::Interior interior = molten::voxelizeInterior(mesh, options);
  seconds.voxelize = secondsSince(voxelizeStart);

  const auto ruleStart = std::chrono::steady_clock::now();
  const molten::GridPtr grid = applyRule(f, interior, height, skinDepth);
  seconds.rule = secondsSince(ruleStart);

  std::vector<std::string> metadata = f.metadata;
  metadata.push_back("molten_source_mesh=" + f.meshPath);
  metadata.push_back("molten_voxel_size=" + formatNumber(voxel.size));
  metadata.push_back("molten_voxel_size_from=" + voxel.from);
  metadata.push_back(std::string("molten_inside_test=") +
                     (options.windingNumber ? "winding number" : "OpenVDB sign flood fill"));
  if (report.insideOut()) metadata.push_back("molten_flipped_inside_out=1");
  molten::setMetadataPairs(*grid, metadata);

  const auto writeStart = std::chrono::steady_clock::now();
  molten::WriteOptions writeOptions;
  writeOptions.compression = molten::parseCompression(f.compression);
  writeOptions.half = f.half;
  molten::writeGrids(f.outPath, {grid}, writeOptions);
  seconds.write = secondsSince(writeStart);
  printReport(f, mesh, voxel, interior, options.windingNumber, *grid, seconds, secondsSince(start));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kHelp, "molten-voxelize"};
  Flags flags;
  addFlags(app, flags);
  return molten::runTool(app, argc, argv, [&] {
    try {
      voxelize(flags);
    } catch (const molten::InputError& e) {
      // Every error names the mesh; those about voxel sizes and the scene's camera do not.
      const std::string mesh = flags.checkPath.empty() ? flags.meshPath : flags.checkPath;
      const std::string what = e.what();
      if (mesh.empty() || what.find(mesh) != std::string::npos) throw;
      if (!e.where().file.empty()) throw molten::InputError(what + " (voxelizing " + mesh + ")");
      throw molten::InputError(mesh + ": " + what);
    }
  });
}
