// The `tandem` command line: one binary, one subcommand per job (DESIGN.md, "What users and CI
// rely on"). Exit status: 0 for a result, 2 for bad input, 3 for a diverged run.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "tandem/core/input_error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"tandem: simulator and benchmark for robots that cooperate", "tandem"};
  app.require_subcommand(1);
  app.set_version_flag("--version", TANDEM_VERSION);
  int exit_code = 0;
  tandem::cli::add_run_commands(app, exit_code);
  tandem::cli::add_bench_commands(app, exit_code);
  tandem::cli::add_report_commands(app, exit_code);
  tandem::cli::add_dmp_commands(app, exit_code);
  tandem::cli::add_freq_commands(app, exit_code);
  tandem::cli::add_mesh_commands(app, exit_code);
  tandem::cli::add_model_commands(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const tandem::InputError& e) {
    std::fprintf(stderr, "tandem: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tandem: internal error: %s\n", e.what());
    return 1;
  }
  return exit_code;
}
