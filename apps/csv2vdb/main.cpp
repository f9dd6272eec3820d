// molten-csv2vdb: CSV voxel grids -> sparse OpenVDB grids.

#include <tbb/global_control.h>

#include <cstdio>
#include <optional>

#include "molten/cli/run_tool.h"
#include "molten/core/error.h"
#include "molten/core/peak_memory.h"
#include "molten/grid/csv_import.h"
#include "molten/grid/grid_summary.h"
#include "molten/grid/vdb_io.h"

namespace {

molten::Vec3d parseTriple(const std::vector<double>& v, const char* option) {
  if (v.size() == 1) return {v[0], v[0], v[0]};
  if (v.size() == 3) return {v[0], v[1], v[2]};
  throw molten::UsageError(std::string(option) + " takes one value or three (x y z)");
}

char parseDelimiter(const std::string& name) {
  if (name == "comma" || name == ",") return ',';
  if (name == "tab" || name == "\\t" || name == "\t") return '\t';
  if (name == "semicolon" || name == ";") return ';';
  if (name == "space" || name == "whitespace" || name == " ") return ' ';
  throw molten::UsageError("--delimiter takes comma, tab, semicolon or whitespace (got '" + name + "')");
}

const char* const kHelp =
    "Converts a CSV voxel grid into a sparse OpenVDB grid (float, or Vec3f for three value "
    "columns).\n\n"
    "The first non-comment line is a header naming the columns; a unit in brackets may "
    "follow a name (x [m]). Coordinates are index columns i,j,k (voxel indices) or world "
    "columns x,y,z (snapped to a lattice given by --voxel-size/--origin or inferred from the "
    "data: the most common gap between coordinates is the spacing, a row off that lattice is "
    "an error, and spacings that differ by over 10 % between axes or a box the rows fill "
    "less than half are warned about). Without coordinate columns the rows are a dense NX x NY x NZ box "
    "(--dims) in the order given by --order. An unnamed first column (a pandas index) is "
    "ignored. Delimiters: comma, tab, semicolon or whitespace, detected from the header; "
    "fields may be quoted (\"a, b\", with \"\" for a quote). '#' starts a comment.\n\n"
    "The grid is named after the value column when that is a grid name the renderer knows "
    "(temperature, heat, density, emission, Le), else 'emission'; --grid-name overrides.\n\n"
    "Values are emitted radiance per unit length (DESIGN: grid values are emission "
    "coefficients). Cells whose |value| <= --tolerance stay inactive background (0).\n\n"
    "Exit codes: 0 success, 1 usage error, 2 bad input (reported as file:line:column).";

// The command line, as CLI11 fills it.
struct Flags {
  std::string input, output, gridName;
  molten::CsvImportOptions opt;
  std::string delimiter, layout = "auto", duplicates = "error", compression = "blosc";
  std::vector<double> voxelSize, origin;
  std::vector<std::int64_t> dims;
  std::vector<std::string> metadata;
  bool half = false, summary = false;
  int threads = 0;
};

void addFlags(CLI::App& app, Flags& f) {
  app.add_option("input", f.input, "CSV file to read")->required();
  app.add_option("output", f.output, "VDB file to write (written atomically)");
  app.add_option("--grid-name", f.gridName,
                 "name of the output grid (default: the value column's name when it is "
                 "temperature, heat, density, emission or Le, else emission)");
  app.add_option("--columns", f.opt.columns,
                 "the columns to use (coordinates and values), when the file has more; whole "
                 "header names, e.g. \"x [m],y [m],z [m],T [K]\"")
      ->delimiter(',');
  app.add_option("--value-columns", f.opt.valueColumns,
                 "one value column (float grid) or three (Vec3f grid), e.g. r,g,b")
      ->delimiter(',');
  app.add_option("--delimiter", f.delimiter,
                 "comma, tab, semicolon or whitespace (default: detect)");
  app.add_flag("--decimal-comma", f.opt.decimalComma,
               "numbers use a decimal comma (1,5); the delimiter must not be a comma");
  app.add_option("--layout", f.layout,
                 "sparse (rows name their cells), dense (a complete box in order), or auto "
                 "(dense when there are no coordinate columns)")
      ->check(CLI::IsMember({"auto", "sparse", "dense"}))
      ->capture_default_str();
  app.add_option("--dims", f.dims, "dense box size NX NY NZ (needed without coordinate columns)")
      ->expected(3);
  app.add_option("--order", f.opt.order,
                 "dense row order, fastest axis first: xyz = x fastest, zyx = z fastest "
                 "(default: inferred from coordinates, else xyz)");
  app.add_option("--voxel-size", f.voxelSize,
                 "voxel size h or hx hy hz (default: 1 for index "
                 "coordinates, inferred for world coordinates)")
      ->expected(1, 3);
  app.add_option("--origin", f.origin,
                 "world position of cell (0,0,0) (default: 0 for index "
                 "coordinates, inferred for world coordinates)")
      ->expected(3);
  app.add_flag("--cell-centered", f.opt.cellCentered,
               "--origin names the lower corner of cell (0,0,0) rather than its centre, so "
               "voxel centres sit at origin + (i + 1/2) * h (OpenVDB stores values at voxel "
               "centres either way)");
  app.add_option("--tolerance", f.opt.tolerance, "|value| <= tolerance stays inactive background")
      ->capture_default_str();
  app.add_option("--lattice-tolerance", f.opt.latticeTolerance,
                 "how far a world coordinate may sit off the lattice, in voxels")
      ->capture_default_str();
  app.add_option("--duplicates", f.duplicates, "a cell named twice: error, last, sum or max")
      ->capture_default_str();
  app.add_flag("--allow-negative", f.opt.allowNegative,
               "keep negative values instead of refusing them");
  app.add_option("--compression", f.compression, "blosc, zip or none")->capture_default_str();
  app.add_flag("--half", f.half, "store values as 16-bit halves");
  app.add_option("--metadata", f.metadata, "key=value string metadata for the grid (repeatable)");
  app.add_flag("--summary", f.summary, "print what the grid holds");
  app.add_option("--threads", f.threads,
                 "worker threads (default: all cores); the output is the same for any number")
      ->check(CLI::PositiveNumber);
  app.add_flag("--quiet", f.opt.quiet, "no progress bar");
}

void convert(Flags& f) {
  std::optional<tbb::global_control> threadLimit;
  if (f.threads > 0) threadLimit.emplace(tbb::global_control::max_allowed_parallelism, f.threads);
  if (f.output.empty() && !f.summary) {
    throw molten::UsageError("give an output file, or --summary to only inspect the grid");
  }
  if (!f.delimiter.empty()) f.opt.delimiter = parseDelimiter(f.delimiter);
  if (!f.gridName.empty()) f.opt.gridName = f.gridName;
  f.opt.layout = f.layout == "dense"    ? molten::CsvLayout::Dense
                 : f.layout == "sparse" ? molten::CsvLayout::Sparse
                                        : molten::CsvLayout::Auto;
  f.opt.duplicates = molten::parseDuplicatePolicy(f.duplicates);
  const molten::WriteOptions write{molten::parseCompression(f.compression), f.half};
  if (!f.voxelSize.empty()) f.opt.voxelSize = parseTriple(f.voxelSize, "--voxel-size");
  if (!f.origin.empty()) f.opt.origin = parseTriple(f.origin, "--origin");
  if (!f.dims.empty()) f.opt.dims = std::array<std::int64_t, 3>{f.dims[0], f.dims[1], f.dims[2]};
  if (!(f.opt.tolerance >= 0)) throw molten::UsageError("--tolerance must be >= 0");

  const molten::CsvImportResult result = molten::importCsv(f.input, f.opt);
  for (const std::string& warning : result.warnings) std::fprintf(stderr, "%s\n", warning.c_str());
  auto& grid = *result.grid;
  molten::setMetadataPairs(grid, f.metadata);
  molten::setMetadataPairs(
      grid, {"source_file=" + f.input, "source_rows=" + std::to_string(result.rows),
             "source_columns=" + result.columnMapping, "source_layout=" + result.layout});
  if (!f.output.empty()) molten::writeGrids(f.output, {result.grid}, write);
  if (f.summary) {
    std::printf("%s: %llu rows, %s, columns %s\ngrid name %s\n%speak memory %.1f MiB\n",
                f.input.c_str(), (unsigned long long)result.rows, result.layout.c_str(),
                result.columnMapping.c_str(), result.gridNaming.c_str(),
                molten::formatSummary(molten::summarizeGrid(grid)).c_str(),
                molten::peakMemoryMiB());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{kHelp, "molten-csv2vdb"};
  Flags flags;
  addFlags(app, flags);
  return molten::runTool(app, argc, argv, [&] { convert(flags); });
}
