#include "tandem/tasks/csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

namespace fs = std::filesystem;

class CsvTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("tandem_csv_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }

  // Message of the InputError that reading `path` throws; fails the test when nothing is thrown.
  std::string error_of(const fs::path& path, const CsvReadOptions& options = {}) {
    try {
      read_sampled_csv(path, options);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "no InputError for " << path;
    return {};
  }

  fs::path dir_;
};

TEST_F(CsvTest, ReadsUniformTable) {
  const auto path = write("ok.csv", "time_s,x,y\n0,1,2\n0.01,1.5,2.5\r\n0.02, 2 ,3\n\n");
  const SampledCsv table = read_sampled_csv(path);
  ASSERT_EQ(table.values.rows(), 3);
  ASSERT_EQ(table.values.cols(), 2);
  EXPECT_EQ(table.columns, (std::vector<std::string>{"x", "y"}));
  EXPECT_DOUBLE_EQ(table.values(2, 0), 2.0);
  EXPECT_DOUBLE_EQ(table.values(1, 1), 2.5);
  EXPECT_NEAR(table.dt_s, 0.01, 1e-15);
}

TEST_F(CsvTest, SelectsColumnsInRequestedOrder) {
  const auto path = write("sel.csv", "time_s,a,b,c\n0,1,2,3\n1,4,5,6\n");
  CsvReadOptions options;
  options.columns = {"c", "a"};
  const SampledCsv table = read_sampled_csv(path, options);
  EXPECT_EQ(table.columns, (std::vector<std::string>{"c", "a"}));
  EXPECT_DOUBLE_EQ(table.values(1, 0), 6.0);
  EXPECT_DOUBLE_EQ(table.values(1, 1), 4.0);
}

TEST_F(CsvTest, MissingColumnNamesFileAndHeader) {
  const auto path = write("miss.csv", "time_s,a\n0,1\n1,2\n");
  CsvReadOptions options;
  options.columns = {"z"};
  const std::string message = error_of(path, options);
  EXPECT_NE(message.find("miss.csv:1: missing column 'z' (the header has: a)"), std::string::npos)
      << message;
}

TEST_F(CsvTest, NonNumericCellNamesLineColumnAndValue) {
  const auto path = write("bad.csv", "time_s,a,b\n0,1,2\n0.1,1,abc\n");
  const std::string message = error_of(path);
  EXPECT_NE(message.find("bad.csv:3:7: column 'b': expected a finite number, got 'abc'"),
            std::string::npos)
      << message;
}

TEST_F(CsvTest, NonFiniteCellIsRejected) {
  const auto path = write("nan.csv", "time_s,a\n0,1\n0.1,nan\n");
  EXPECT_NE(error_of(path).find("nan.csv:3:5: column 'a'"), std::string::npos);
}

TEST_F(CsvTest, NonUniformTimeNamesTheLine) {
  // Third sample missing: the step from line 3 to line 4 is twice the others.
  const auto path = write("gap.csv", "time_s,a\n0,0\n0.1,0\n0.3,0\n0.4,0\n0.5,0\n");
  const std::string message = error_of(path);
  EXPECT_NE(message.find("gap.csv:4:1: column 'time_s': expected uniform sampling"),
            std::string::npos)
      << message;
}

TEST_F(CsvTest, DecreasingTimeIsRejected) {
  const auto path = write("back.csv", "time_s,a\n1,0\n0,0\n");
  EXPECT_NE(error_of(path).find("back.csv:3:1: column 'time_s': time must increase"),
            std::string::npos);
}

TEST_F(CsvTest, TooShortNamesTheCounts) {
  const auto path = write("short.csv", "time_s,a\n0,1\n");
  CsvReadOptions options;
  options.min_rows = 10;
  EXPECT_NE(
      error_of(path, options).find("short.csv: too short: expected at least 10 data rows, got 1"),
      std::string::npos);
}

TEST_F(CsvTest, WrongCellCountAndBadHeader) {
  EXPECT_NE(
      error_of(write("cells.csv", "time_s,a\n0,1\n1\n")).find("cells.csv:3: expected 2 cells"),
      std::string::npos);
  EXPECT_NE(error_of(write("head.csv", "t,a\n0,1\n1,2\n"))
                .find("head.csv:1:1: expected the first header cell to be 'time_s', got 't'"),
            std::string::npos);
  EXPECT_NE(error_of(write("empty.csv", "")).find("empty.csv: empty file"), std::string::npos);
  EXPECT_NE(error_of(dir_ / "absent.csv").find("absent.csv"), std::string::npos);
}

TEST(SplitNames, TrimsAndRejectsEmpty) {
  EXPECT_EQ(split_names(" a, b ,c", "--columns"), (std::vector<std::string>{"a", "b", "c"}));
  try {
    split_names("a,,b", "--columns");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--columns: empty name"), std::string::npos);
  }
}

}  // namespace
}  // namespace tandem
