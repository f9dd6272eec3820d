#include "molten/cli/run_tool.h"

#include <csignal>
#include <cstdio>
#include <exception>
#include <new>

#include "molten/core/error.h"
#include "molten/core/interrupt.h"

namespace molten {

int runTool(CLI::App& app, int argc, char** argv, const std::function<void()>& run) {
  const std::string tool = app.get_name();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s\nRun '%s --help' for usage.\n", tool.c_str(), e.what(),
                 tool.c_str());
    return 1;
  }
  try {
    run();
    return 0;
  } catch (const Interrupted& e) {
    // A stop request that did not come from a signal (none arrived) counts as Ctrl-C.
    const int signal = interruptSignal() != 0 ? interruptSignal() : SIGINT;
    std::fprintf(stderr, "%s: interrupted by %s %s; nothing was written\n", tool.c_str(),
                 signalName(signal), e.what());
    return exitCodeForSignal(signal);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "%s: %s\nRun '%s --help' for usage.\n", tool.c_str(), e.what(),
                 tool.c_str());
    return 1;
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory (the input needs more than this machine can give)\n",
                 tool.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool.c_str(), e.what());
    return 2;
  }
}

}  // namespace molten
