#pragma once

// Runs the built `tandem` binary as a user runs it, for the command-line tests: one scratch
// folder per test, the command's exit status, stdout and stderr.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tandem::cli_test {

namespace fs = std::filesystem;

struct Result {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Runs `tandem <args>` in folder `dir` (args are passed through the shell as written), with
/// `environment` (`NAME=value ...`, may be empty) set for the command.
inline Result run_tandem(const fs::path& dir, const std::string& args,
                         const std::string& environment = "") {
  const std::string command = std::string("cd '") + dir.string() + "' && " + environment + " '" +
                              TANDEM_BINARY "' " + args + " >stdout.txt 2>stderr.txt";
  const int raw = std::system(command.c_str());
  Result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(dir / "stdout.txt");
  r.err = slurp(dir / "stderr.txt");
  return r;
}

/// A fixture with a fresh scratch folder per test, named after the test and the process.
class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("tandem_" + std::string(info->test_suite_name()) + "_" +
                                        std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result run(const std::string& args, const std::string& environment = "") const {
    return run_tandem(dir_, args, environment);
  }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }

  fs::path dir_;
};

}  // namespace tandem::cli_test
