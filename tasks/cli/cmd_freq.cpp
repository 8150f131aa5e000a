// `tandem freq`: base frequency of a periodic demonstration.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.hpp"
#include "tandem/engine/atomic_file.hpp"
#include "tandem/primitives/frequency.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/tasks/csv.hpp"

namespace tandem::cli {
namespace {

struct FreqOptions {
  std::string csv;
  std::string column;
  std::string method = "afo-pool";
  std::string out;
};

void run_freq(const FreqOptions& o) {
  CsvReadOptions csv_options;
  if (!o.column.empty()) csv_options.columns = {o.column};
  csv_options.min_rows = 8;
  const SampledCsv table = read_sampled_csv(o.csv, csv_options);
  const FrequencyMethod method =
      o.method == "afo-fourier" ? FrequencyMethod::kAfoFourier : FrequencyMethod::kAfoPool;
  FrequencyEstimate estimate;
  try {
    estimate = extract_frequency(table.values.col(0), table.dt_s, method);
  } catch (const InputError& e) {
    throw InputError(o.csv + ": column '" + table.columns.front() + "': " + e.what());
  }
  if (!o.out.empty()) {
    const nlohmann::json out = {
        {"file", std::filesystem::path(o.csv).filename().string()},
        {"column", table.columns.front()},
        {"method", o.method},
        {"frequency_hz", estimate.frequency_hz},
        {"frequency_rad_per_s", estimate.frequency_rad_per_s},
        {"period_s", 1.0 / estimate.frequency_hz},
        {"phase_rad", estimate.phase_rad},
        {"period_begin_s", table.time_s[estimate.period_begin]},
        {"period_end_s", table.time_s[estimate.period_end - 1] + table.dt_s},
        {"frequency_spread", estimate.frequency_spread}};
    write_file_atomically(o.out, out.dump(2) + "\n");
  }
  std::printf("%.9g\n", estimate.frequency_hz);
}

}  // namespace

void add_freq_commands(CLI::App& app, int& /*exit_code*/) {
  auto o = std::make_shared<FreqOptions>();
  CLI::App* cmd = app.add_subcommand(
      "freq", "Base frequency [Hz] of a periodic demonstration by adaptive oscillators");
  cmd->add_option("csv", o->csv, "Demonstration CSV: header row, time_s first, uniform")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--column", o->column, "Column to analyse (default: the first after time_s)");
  cmd->add_option("--method", o->method, "Extraction method")
      ->check(CLI::IsMember({"afo-pool", "afo-fourier"}))
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Also write the estimate as JSON (frequency_hz, ...)");
  cmd->callback([o] { run_freq(*o); });
}

}  // namespace tandem::cli
