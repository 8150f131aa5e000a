// `tandem dmp fit` and `tandem dmp rollout`: DMPs fitted to CSV demonstrations and rolled out.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"
#include "tandem/engine/atomic_file.hpp"
#include "tandem/engine/trace_recorder.hpp"
#include "tandem/primitives/dmp_fit.hpp"
#include "tandem/primitives/frequency.hpp"
#include "tandem/core/input_error.hpp"
#include "tandem/tasks/csv.hpp"
#include "tandem/tasks/dmp_file.hpp"

namespace tandem::cli {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// Positions of a rollout, `steps` rows x D, the first row being the initial state.
Eigen::MatrixXd rollout(const DiscreteDmp& dmp, double dt_s, Eigen::Index steps) {
  DiscreteDmpState state = dmp.initial_state();
  DiscreteDmpWorkspace ws = dmp.make_workspace();
  Eigen::MatrixXd out(steps, dmp.dofs());
  for (Eigen::Index t = 0; t < steps; ++t) {
    out.row(t) = state.y.transpose();
    dmp.step(state, dt_s, ws);
  }
  return out;
}

Eigen::MatrixXd rollout(const PeriodicDmp& dmp, PeriodicDmpState state, double dt_s,
                        Eigen::Index steps) {
  PeriodicDmpWorkspace ws = dmp.make_workspace();
  Eigen::MatrixXd out(steps, dmp.dofs());
  for (Eigen::Index t = 0; t < steps; ++t) {
    out.row(t) = state.y.transpose();
    dmp.step(state, dt_s, ws);
  }
  return out;
}

Eigen::VectorXd rms_per_column(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return ((a - b).array().square().colwise().mean().sqrt()).transpose();
}

FrequencyMethod parse_method(const std::string& name) {
  if (name == "afo-pool") return FrequencyMethod::kAfoPool;
  if (name == "afo-fourier") return FrequencyMethod::kAfoFourier;
  throw InputError("--method: expected afo-pool or afo-fourier, got '" + name + "'");
}

struct FitOptions {
  std::string demo;
  std::string type = "discrete";
  int kernels = 25;
  std::string columns;
  std::string out = "dmp.json";
  std::string integrator = "euler";
  double frequency_hz = 0.0;  // 0: extract from the demonstration
  std::string method = "afo-fourier";
  int smoothing = 2;
  bool quiet = false;
};

void run_fit(const FitOptions& o) {
  CsvReadOptions csv_options;
  if (!o.columns.empty()) csv_options.columns = split_names(o.columns, "--columns");
  csv_options.min_rows = 8;
  const SampledCsv demo = read_sampled_csv(o.demo, csv_options);
  const DmpIntegrator integrator =
      o.integrator == "rk4" ? DmpIntegrator::kRungeKutta4 : DmpIntegrator::kSemiImplicitEuler;
  DmpFitOptions fit_options;
  fit_options.smoothing_half_width = o.smoothing;

  DmpFile file{demo.columns,
               DiscreteDmp(DiscreteDmpParams{}, Eigen::MatrixXd::Zero(25, 1),
                           Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), 1.0),
               std::nullopt,
               {}};
  DmpProvenance& fit = file.provenance;
  fit.demo = std::filesystem::path(o.demo).filename().string();
  fit.dt_s = demo.dt_s;
  Eigen::MatrixXd samples = demo.values;
  Eigen::MatrixXd reproduced;
  if (o.type == "discrete") {
    DiscreteDmpParams params;
    params.kernels = o.kernels;
    params.integrator = integrator;
    params.validate();
    DiscreteDmpFit result = fit_discrete_dmp(params, samples, demo.dt_s, fit_options);
    reproduced = rollout(result.dmp, demo.dt_s, samples.rows());
    file.dmp = std::move(result.dmp);
  } else {
    PeriodicDmpParams params;
    params.kernels = o.kernels;
    params.integrator = integrator;
    params.validate();
    // One period is cut out of the demonstration: from the frequency estimate of the first
    // column, or, with --frequency-hz, the last whole period of the demonstration.
    Eigen::Index begin = 0;
    Eigen::Index end = samples.rows();
    if (o.frequency_hz > 0.0) {
      const auto period =
          static_cast<Eigen::Index>(std::lround(1.0 / (o.frequency_hz * demo.dt_s)));
      if (period < 8 || period > samples.rows()) {
        throw InputError(o.demo + ": --frequency-hz " + format_double(o.frequency_hz) +
                         " gives a period of " + std::to_string(period) +
                         " samples; the demonstration has " + std::to_string(samples.rows()));
      }
      begin = samples.rows() - period;
      fit.frequency_hz = o.frequency_hz;
      fit.frequency_method = "given";
    } else {
      const FrequencyEstimate estimate =
          extract_frequency(samples.col(0), demo.dt_s, parse_method(o.method));
      begin = estimate.period_begin;
      end = estimate.period_end;
      fit.frequency_hz = estimate.frequency_hz;
      fit.frequency_method = o.method;
    }
    samples = demo.values.middleRows(begin, end - begin).eval();
    // The fit differentiates circularly: its frequency is the one of the cut period.
    const double omega = kTwoPi / (static_cast<double>(samples.rows()) * demo.dt_s);
    PeriodicDmpFit result = fit_periodic_dmp(params, samples, demo.dt_s, omega, fit_options);
    reproduced = rollout(result.dmp, result.initial_state, demo.dt_s, samples.rows());
    file.periodic_initial = result.initial_state;
    file.dmp = std::move(result.dmp);
  }
  fit.samples = samples.rows();
  fit.duration_s = static_cast<double>(samples.rows() - 1) * demo.dt_s;
  fit.rms_error = rms_per_column(reproduced, samples);
  fit.range = (samples.colwise().maxCoeff() - samples.colwise().minCoeff()).transpose();
  write_file_atomically(o.out, dmp_file_to_json(file));
  if (!o.quiet) {
    std::printf("%s DMP, %d kernels, %ld samples (dt %s s)", o.type.c_str(), o.kernels,
                static_cast<long>(fit.samples), format_double(demo.dt_s).c_str());
    if (!fit.frequency_method.empty()) {
      std::printf(", base frequency %.6g Hz (%s)", fit.frequency_hz, fit.frequency_method.c_str());
    }
    std::printf("\n%-24s %14s %14s %10s\n", "column", "range", "rms_error", "rms_%");
    for (std::size_t d = 0; d < demo.columns.size(); ++d) {
      const auto i = static_cast<Eigen::Index>(d);
      const double percent = fit.range[i] > 0.0 ? 100.0 * fit.rms_error[i] / fit.range[i] : 0.0;
      std::printf("%-24s %14.6g %14.6g %10.4f\n", demo.columns[d].c_str(), fit.range[i],
                  fit.rms_error[i], percent);
    }
    std::printf("wrote %s\n", o.out.c_str());
  }
}

struct RolloutOptions {
  std::string dmp;
  double duration_s = 0.0;  // 0: the fitted demonstration's duration
  double dt_s = 0.0;        // 0: the fitted demonstration's dt
  std::string goal;
  double tau_s = 0.0;
  double frequency_hz = 0.0;
  double amplitude = -1.0;
  std::string out = "traj.csv";
  bool quiet = false;
};

Eigen::VectorXd parse_vector(const std::string& text, Eigen::Index size, const std::string& what) {
  const std::vector<std::string> items = split_names(text, what);
  if (static_cast<Eigen::Index>(items.size()) != size) {
    throw InputError(what + ": expected " + std::to_string(size) +
                     " comma-separated numbers (one "
                     "per column), got " +
                     std::to_string(items.size()));
  }
  Eigen::VectorXd out(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    const std::string& item = items[static_cast<std::size_t>(i)];
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !std::isfinite(value)) {
      throw InputError(what + ": item " + std::to_string(i + 1) + ": expected a number, got '" +
                       item + "'");
    }
    out[i] = value;
  }
  return out;
}

void run_rollout(const RolloutOptions& o) {
  DmpFile file = read_dmp_file(o.dmp);
  const auto dofs = static_cast<Eigen::Index>(file.columns.size());
  const double dt_s =
      o.dt_s > 0.0 ? o.dt_s : (file.provenance.dt_s > 0.0 ? file.provenance.dt_s : 0.001);
  double duration_s = o.duration_s;
  Eigen::MatrixXd positions;
  if (auto* dmp = std::get_if<DiscreteDmp>(&file.dmp)) {
    if (!o.goal.empty()) dmp->set_goal(parse_vector(o.goal, dofs, "--goal"));
    if (o.tau_s > 0.0) dmp->set_tau(o.tau_s);
    if (duration_s <= 0.0) duration_s = dmp->tau_s();
    const auto steps = static_cast<Eigen::Index>(std::floor(duration_s / dt_s + 1e-9)) + 1;
    positions = rollout(*dmp, dt_s, steps);
  } else {
    auto& periodic = std::get<PeriodicDmp>(file.dmp);
    if (!o.goal.empty()) periodic.set_goal(parse_vector(o.goal, dofs, "--goal"));
    if (o.frequency_hz > 0.0) periodic.set_omega(kTwoPi * o.frequency_hz);
    if (o.amplitude >= 0.0) periodic.set_amplitude(o.amplitude);
    if (duration_s <= 0.0) {
      duration_s = file.provenance.duration_s > 0.0 ? file.provenance.duration_s
                                                    : kTwoPi / periodic.omega_rad_per_s();
    }
    const PeriodicDmpState initial =
        file.periodic_initial ? *file.periodic_initial : periodic.initial_state(periodic.goal());
    const auto steps = static_cast<Eigen::Index>(std::floor(duration_s / dt_s + 1e-9)) + 1;
    positions = rollout(periodic, initial, dt_s, steps);
  }
  TraceRecorder trace;
  std::vector<int> columns;
  for (const std::string& name : file.columns) columns.push_back(trace.add_column(name));
  trace.reserve(static_cast<std::size_t>(positions.rows()));
  for (Eigen::Index t = 0; t < positions.rows(); ++t) {
    trace.begin_row(static_cast<double>(t) * dt_s);
    for (Eigen::Index d = 0; d < dofs; ++d)
      trace.set(columns[static_cast<std::size_t>(d)], positions(t, d));
  }
  for (Eigen::Index t = 0; t < positions.rows(); ++t) {
    for (Eigen::Index d = 0; d < dofs; ++d) {
      if (!std::isfinite(positions(t, d))) {
        throw InputError(
            o.dmp + ": rollout diverged at t = " + format_double(static_cast<double>(t) * dt_s) +
            " s in column '" + file.columns[static_cast<std::size_t>(d)] + "' (dt too large?)");
      }
    }
  }
  trace.write_csv(o.out);
  if (!o.quiet) {
    std::printf("%ld samples over %s s (dt %s s) -> %s\n", static_cast<long>(positions.rows()),
                format_double(static_cast<double>(positions.rows() - 1) * dt_s).c_str(),
                format_double(dt_s).c_str(), o.out.c_str());
  }
}

}  // namespace

void add_dmp_commands(CLI::App& app, int& /*exit_code*/) {
  CLI::App* dmp = app.add_subcommand("dmp", "Fit DMPs to CSV demonstrations and roll them out");
  dmp->require_subcommand(1);

  auto fit = std::make_shared<FitOptions>();
  CLI::App* fit_cmd =
      dmp->add_subcommand("fit", "Fit a discrete or periodic DMP to a demonstration");
  fit_cmd->add_option("--demo", fit->demo, "Demonstration CSV: header row, time_s first, uniform")
      ->required()
      ->check(CLI::ExistingFile);
  fit_cmd->add_option("--type", fit->type, "DMP type")
      ->check(CLI::IsMember({"discrete", "periodic"}))
      ->capture_default_str();
  fit_cmd->add_option("--kernels", fit->kernels, "Kernels per DOF")
      ->check(CLI::Range(2, 1000))
      ->capture_default_str();
  fit_cmd->add_option("--columns", fit->columns, "Columns to fit, comma-separated (default: all)");
  fit_cmd->add_option("--out", fit->out, "Output DMP file (JSON)")->capture_default_str();
  fit_cmd->add_option("--integrator", fit->integrator, "Integration scheme of the DMP")
      ->check(CLI::IsMember({"euler", "rk4"}))
      ->capture_default_str();
  fit_cmd
      ->add_option("--frequency-hz", fit->frequency_hz,
                   "Periodic: base frequency; default: extracted from the first column")
      ->check(CLI::PositiveNumber);
  fit_cmd->add_option("--method", fit->method, "Periodic: frequency extraction method")
      ->check(CLI::IsMember({"afo-pool", "afo-fourier"}))
      ->capture_default_str();
  fit_cmd
      ->add_option("--smoothing", fit->smoothing,
                   "Half width of the moving average before differentiation [samples]")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  fit_cmd->add_flag("--quiet", fit->quiet, "Print nothing on success");
  fit_cmd->callback([fit] { run_fit(*fit); });

  auto roll = std::make_shared<RolloutOptions>();
  CLI::App* roll_cmd =
      dmp->add_subcommand("rollout", "Integrate a fitted DMP into a trajectory CSV");
  roll_cmd->add_option("dmp", roll->dmp, "DMP file written by 'tandem dmp fit'")
      ->required()
      ->check(CLI::ExistingFile);
  roll_cmd
      ->add_option("--duration", roll->duration_s,
                   "Duration [s]; default: tau (discrete) or the fitted period")
      ->check(CLI::PositiveNumber);
  roll_cmd->add_option("--dt", roll->dt_s, "Step [s]; default: the demonstration's")
      ->check(CLI::Range(1e-6, 1.0));
  roll_cmd->add_option("--goal", roll->goal, "New goal, one number per column, comma-separated");
  roll_cmd->add_option("--tau", roll->tau_s, "Discrete: new duration tau [s]")
      ->check(CLI::PositiveNumber);
  roll_cmd->add_option("--frequency-hz", roll->frequency_hz, "Periodic: new frequency [Hz]")
      ->check(CLI::PositiveNumber);
  roll_cmd->add_option("--amplitude", roll->amplitude, "Periodic: amplitude factor r")
      ->check(CLI::NonNegativeNumber);
  roll_cmd->add_option("--out", roll->out, "Output trajectory CSV")->capture_default_str();
  roll_cmd->add_flag("--quiet", roll->quiet, "Print nothing on success");
  roll_cmd->callback([roll] { run_rollout(*roll); });
}

}  // namespace tandem::cli
