#pragma once

#include <cstdint>
#include <string>

namespace CLI {
class App;
}

namespace tandem::cli {

// Each command file adds its subcommands to `app`. A subcommand's callback does the work, throws
// InputError for bad input (main prints it and exits 2) and sets `exit_code` for results that
// are not plain success (3 for a diverged run).

/// dmp fit, dmp rollout (cmd_dmp.cpp).
void add_dmp_commands(CLI::App& app, int& exit_code);

/// freq (cmd_freq.cpp).
void add_freq_commands(CLI::App& app, int& exit_code);

/// mesh inspect (cmd_mesh.cpp).
void add_mesh_commands(CLI::App& app, int& exit_code);

/// model inspect (cmd_model.cpp).
void add_model_commands(CLI::App& app, int& exit_code);

/// bench (cmd_bench.cpp).
void add_bench_commands(CLI::App& app, int& exit_code);

/// list, run, compare (cmd_run.cpp).
void add_run_commands(CLI::App& app, int& exit_code);
/// report (cmd_report.cpp).
void add_report_commands(CLI::App& app, int& exit_code);

/// A flag's value as an unsigned decimal integer in [min, max]: digits only (no sign, no
/// exponent, no spaces), no overflow. Throws InputError naming the flag otherwise.
std::uint64_t parse_count(const std::string& flag, const std::string& text, std::uint64_t min,
                          std::uint64_t max);

}  // namespace tandem::cli
