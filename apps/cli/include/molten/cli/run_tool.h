#pragma once
// The frame every molten tool runs in: CLI11 parsing and one mapping from failures to exit codes.
//   0  success          1  usage error (the message points to --help)
//   2  bad input or failed I/O, reported as one line: "file:line:column: what is wrong (got 'x')"
//   130/143  stopped by SIGINT/SIGTERM before anything was written (molten::Interrupted)

#include <CLI/CLI.hpp>
#include <functional>

namespace molten {

// Parses argv into `app`, then calls `run`; returns the process exit code.
int runTool(CLI::App& app, int argc, char** argv, const std::function<void()>& run);

}  // namespace molten
