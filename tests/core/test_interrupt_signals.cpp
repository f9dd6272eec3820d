// The signal handlers: the first SIGINT/SIGTERM only sets the flag; a second one removes the
// temporaries of live AtomicFiles and ends the process by that signal (exit status 128 + signal).

#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "molten/core/atomic_file.h"
#include "molten/core/interrupt.h"

namespace fs = std::filesystem;

TEST(InterruptDeathTest, SecondSignalEndsTheProcessAndRemovesTemporaries) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const fs::path dir = fs::temp_directory_path() / "molten-test-interrupt-signals";
  fs::remove_all(dir);
  fs::create_directories(dir);
  EXPECT_EXIT(
      {
        molten::installInterruptHandlers();
        molten::AtomicFile out(dir / "frame.exr");
        std::ofstream(out.tempPath()) << "half written";
        std::raise(SIGINT);
        if (molten::interruptSignal() != SIGINT) std::_Exit(3);  // the first one only flags
        std::raise(SIGINT);
        std::_Exit(4);  // not reached
      },
      testing::KilledBySignal(SIGINT), "");
  EXPECT_TRUE(fs::is_empty(dir)) << "a temporary file was left";
  fs::remove_all(dir);
}

TEST(Interrupt, ExitCodesAndNames) {
  EXPECT_EQ(molten::exitCodeForSignal(SIGINT), 130);
  EXPECT_EQ(molten::exitCodeForSignal(SIGTERM), 143);
  EXPECT_STREQ(molten::signalName(SIGTERM), "SIGTERM");
}
