#pragma once
// A GoogleTest fixture for running a tool end to end: a fresh directory per test, files written
// into it, and a command run there with its exit code and output (stdout and stderr) captured.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace molten::test {

struct ToolRun {
  int exitCode = -1;   // -1: killed by a signal (a crash) or by the 60 s timeout's signal
  std::string output;  // stdout and stderr together
};

class ToolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           (std::string("molten-test-") + info->test_suite_name()) / info->name();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }

  std::filesystem::path write(const std::string& name, const std::string& bytes) {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }

  // Runs `command` in the test's directory.
  ToolRun runCommand(const std::string& command) {
    const std::filesystem::path log = dir_ / "run.log";
    const std::string cmd = "cd " + dir_.string() + " && timeout 60 " + command + " > " +
                            log.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    ToolRun r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream in(log);
    std::stringstream ss;
    ss << in.rdbuf();
    r.output = ss.str();
    return r;
  }

  std::filesystem::path dir_;
};

}  // namespace molten::test
