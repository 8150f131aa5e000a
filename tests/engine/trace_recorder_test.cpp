#include "tandem/engine/trace_recorder.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "tandem/engine/atomic_file.hpp"
#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

TEST(FormatDouble, RoundTripsExactly) {
  std::mt19937_64 rng(20261212);
  std::uniform_real_distribution<double> exponent(-300.0, 300.0);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  for (int i = 0; i < 10000; ++i) {
    const double value = mantissa(rng) * std::pow(10.0, exponent(rng));
    const std::string text = format_double(value);
    double back = 0.0;
    std::from_chars(text.data(), text.data() + text.size(), back);
    ASSERT_EQ(back, value) << text;
  }
  EXPECT_EQ(format_double(0.1), "0.1");
  EXPECT_EQ(format_double(-2.0), "-2");
  EXPECT_EQ(format_double(std::nan("")), "nan");
}

TEST(TraceRecorder, WritesHeaderAndRows) {
  TraceRecorder trace;
  const int z = trace.add_column("arm_left.tcp_z_m");
  const int f = trace.add_column("arm_left.force_z_n");
  trace.reserve(2);
  trace.begin_row(0.0);
  trace.set(z, 0.5);
  trace.set(f, -1.25);
  trace.begin_row(0.001);
  trace.set(z, 0.25);  // force left unset: NaN
  EXPECT_EQ(trace.rows(), 2u);
  EXPECT_EQ(trace.find_column("arm_left.force_z_n"), f);
  EXPECT_EQ(trace.find_column("absent"), -1);
  EXPECT_EQ(trace.to_csv(),
            "time_s,arm_left.tcp_z_m,arm_left.force_z_n\n0,0.5,-1.25\n0.001,0.25,nan\n");
}

TEST(TraceRecorder, RejectsBadColumns) {
  TraceRecorder trace;
  trace.add_column("a");
  EXPECT_THROW(trace.add_column("a"), InputError);
  EXPECT_THROW(trace.add_column(""), InputError);
  EXPECT_THROW(trace.add_column("x,y"), InputError);
  trace.begin_row(0.0);
  try {
    trace.add_column("late");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'late' added after the first row"), std::string::npos);
  }
}

TEST(AtomicFile, WritesAndReplacesLeavingNoTemporary) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "tandem_atomic_file_test";
  fs::remove_all(dir);
  const fs::path path = dir / "sub" / "out.txt";
  write_file_atomically(path, "first");
  write_file_atomically(path, "second");
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "second");
  int entries = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir / "sub")) ++entries;
  EXPECT_EQ(entries, 1);
  // A folder where the file should go cannot be replaced: the error names the path.
  fs::create_directories(dir / "taken");
  try {
    write_file_atomically(dir / "taken", "x");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("taken"), std::string::npos);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tandem
