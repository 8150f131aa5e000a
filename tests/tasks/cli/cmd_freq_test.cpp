// `tandem freq` on the two real gait recordings of the shared data folder (periodic/README.md
// there: real, noisy and non-stationary, each with a reference frequency and band computed
// independently), and its refusal of a record too short for the oscillators to settle.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_test_support.hpp"

namespace tandem {
namespace {

namespace fs = std::filesystem;
using cli_test::Result;
using cli_test::slurp;

const fs::path kPeriodic = fs::path(TANDEM_TEST_DATA_DIR) / "periodic";

struct Recording {
  const char* file;
  double reference_hz;
  double band_hz;
};

// The references and bands of periodic/README.md: GaCo01 0.81 +- 0.01 Hz (FFT 0.8099, unbiased
// autocorrelation 0.8129, median stride 0.8131 Hz); GaCo02 0.91 +- 0.015 Hz (autocorrelation
// 0.9069, median stride 0.9092 Hz; its FFT maximum picks one of the two lobes the turns split
// the line into). The band is the test's tolerance: the recordings are non-stationary (30 s
// windows move between 0.79 and 0.83 Hz), so a tighter bound would be a claim about the walk.
// Measured: GaCo01 0.8158 Hz (pool) and 0.8167 Hz (Fourier); GaCo02 0.9057 and 0.9078 Hz.
constexpr Recording kRecordings[] = {
    {"gaitpdb_GaCo01_01_left_vgrf.csv", 0.81, 0.01},
    {"gaitpdb_GaCo02_01_left_vgrf.csv", 0.91, 0.015},
};

class CmdFreqTest : public cli_test::CliTest {};

TEST_F(CmdFreqTest, GaitRecordingsWithinTheirBandWithBothMethods) {
  for (const Recording& recording : kRecordings) {
    const fs::path csv = kPeriodic / recording.file;
    ASSERT_TRUE(fs::exists(csv)) << csv;
    for (const char* method : {"afo-pool", "afo-fourier"}) {
      const Result r = run("freq '" + csv.string() + "' --method " + method + " --out freq.json");
      ASSERT_EQ(r.status, 0) << r.err;
      EXPECT_NEAR(std::stod(r.out), recording.reference_hz, recording.band_hz)
          << recording.file << ' ' << method;
      const auto json = nlohmann::json::parse(slurp(dir_ / "freq.json"));
      EXPECT_EQ(json["file"], recording.file);
      EXPECT_NEAR(json["frequency_hz"].get<double>(), recording.reference_hz, recording.band_hz)
          << recording.file << ' ' << method;
    }
  }
}

// The first 8 s of GaCo01 hold about 6.5 strides: refused with exit status 2, naming the file and
// column, the periods the record holds and the 10 periods it needs, and no JSON is written.
TEST_F(CmdFreqTest, RecordTooShortToSettleIsRefused) {
  std::ifstream in(kPeriodic / "gaitpdb_GaCo01_01_left_vgrf.csv");
  ASSERT_TRUE(in) << kPeriodic;
  std::ostringstream head;
  std::string line;
  for (int i = 0; i <= 800 && std::getline(in, line); ++i) head << line << '\n';
  write("short_walk.csv", head.str());
  for (const char* method : {"afo-pool", "afo-fourier"}) {
    const Result r = run(std::string("freq short_walk.csv --method ") + method + " --out f.json");
    EXPECT_EQ(r.status, 2) << method;
    EXPECT_NE(r.err.find("short_walk.csv: column 'left_foot_force_N': extract_frequency (" +
                         std::string(method) + "): the record holds "),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("expected at least 10 periods ("), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("for the oscillators to settle"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "f.json"));
  }
}

}  // namespace
}  // namespace tandem
