#include "tandem/tasks/dmp_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tandem/core/input_error.hpp"

namespace tandem {
namespace {

using nlohmann::json;

constexpr int kFormatVersion = 1;

json vector_json(const Eigen::Ref<const Eigen::VectorXd>& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

// Weights are stored one array of N per DOF.
json weights_json(const Eigen::MatrixXd& weights) {
  json out = json::array();
  for (Eigen::Index d = 0; d < weights.cols(); ++d) out.push_back(vector_json(weights.col(d)));
  return out;
}

class Reader {
 public:
  explicit Reader(std::string path) : path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw InputError(path_ + ": field '" + field + "': " + what);
  }

  const json& member(const json& object, const std::string& field) const {
    const auto it = object.find(field);
    if (it == object.end()) fail(field, "missing");
    return *it;
  }

  double number(const json& object, const std::string& field) const {
    const json& value = member(object, field);
    if (!value.is_number()) fail(field, "expected a number, got " + std::string(value.type_name()));
    return value.get<double>();
  }

  int integer(const json& object, const std::string& field) const {
    const json& value = member(object, field);
    if (!value.is_number_integer()) {
      fail(field, "expected an integer, got " + std::string(value.type_name()));
    }
    return value.get<int>();
  }

  bool boolean(const json& object, const std::string& field) const {
    const json& value = member(object, field);
    if (!value.is_boolean()) fail(field, "expected true or false");
    return value.get<bool>();
  }

  std::string text(const json& object, const std::string& field) const {
    const json& value = member(object, field);
    if (!value.is_string()) fail(field, "expected a string, got " + std::string(value.type_name()));
    return value.get<std::string>();
  }

  Eigen::VectorXd vector(const json& object, const std::string& field, Eigen::Index size) const {
    const json& value = member(object, field);
    return vector_of(value, field, size);
  }

  Eigen::VectorXd vector_of(const json& value, const std::string& field, Eigen::Index size) const {
    if (!value.is_array() || static_cast<Eigen::Index>(value.size()) != size) {
      fail(field, "expected an array of " + std::to_string(size) + " numbers");
    }
    Eigen::VectorXd out(size);
    for (Eigen::Index i = 0; i < size; ++i) {
      const json& item = value[static_cast<std::size_t>(i)];
      if (!item.is_number()) {
        fail(field + "[" + std::to_string(i) + "]",
             "expected a number, got " + std::string(item.type_name()));
      }
      out[i] = item.get<double>();
    }
    return out;
  }

  Eigen::MatrixXd weights(const json& object, Eigen::Index kernels, Eigen::Index dofs) const {
    const json& value = member(object, "weights");
    if (!value.is_array() || static_cast<Eigen::Index>(value.size()) != dofs) {
      fail("weights", "expected an array of " + std::to_string(dofs) + " arrays (one per column)");
    }
    Eigen::MatrixXd out(kernels, dofs);
    for (Eigen::Index d = 0; d < dofs; ++d) {
      out.col(d) = vector_of(value[static_cast<std::size_t>(d)],
                             "weights[" + std::to_string(d) + "]", kernels);
    }
    return out;
  }

 private:
  std::string path_;
};

// 1-based line and column of byte offset `byte` (1-based, as nlohmann reports it) in `text`.
std::pair<int, int> line_col(const std::string& text, std::size_t byte) {
  int line = 1;
  int col = 1;
  for (std::size_t i = 0; i + 1 < byte && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

}  // namespace

std::string dmp_file_to_json(const DmpFile& file) {
  json out;
  out["format"] = "tandem.dmp";
  out["version"] = kFormatVersion;
  out["columns"] = file.columns;
  json params;
  if (const auto* dmp = std::get_if<DiscreteDmp>(&file.dmp)) {
    const DiscreteDmpParams& p = dmp->params();
    out["type"] = "discrete";
    params = {{"kernels", p.kernels},
              {"kernel_overlap", p.kernel_overlap},
              {"alpha_z", p.alpha_z},
              {"beta_z", p.beta_z},
              {"alpha_x", p.alpha_x},
              {"amplitude_scaling", p.amplitude_scaling},
              {"integrator", integrator_name(p.integrator)}};
    out["params"] = params;
    out["start"] = vector_json(dmp->start());
    out["goal"] = vector_json(dmp->goal());
    out["tau_s"] = dmp->tau_s();
    out["weights"] = weights_json(dmp->weights());
  } else {
    const auto& periodic = std::get<PeriodicDmp>(file.dmp);
    const PeriodicDmpParams& p = periodic.params();
    out["type"] = "periodic";
    params = {{"kernels", p.kernels},
              {"kernel_overlap", p.kernel_overlap},
              {"alpha_z", p.alpha_z},
              {"beta_z", p.beta_z},
              {"integrator", integrator_name(p.integrator)}};
    out["params"] = params;
    out["goal"] = vector_json(periodic.goal());
    out["omega_rad_per_s"] = periodic.omega_rad_per_s();
    out["amplitude"] = periodic.amplitude();
    out["weights"] = weights_json(periodic.weights());
    if (file.periodic_initial) {
      out["initial_state"] = {{"y", vector_json(file.periodic_initial->y)},
                              {"z", vector_json(file.periodic_initial->z)},
                              {"phase_rad", file.periodic_initial->phase_rad}};
    }
  }
  const DmpProvenance& fit = file.provenance;
  json provenance = {{"demo", fit.demo},
                     {"samples", fit.samples},
                     {"dt_s", fit.dt_s},
                     {"duration_s", fit.duration_s},
                     {"rms_error", vector_json(fit.rms_error)},
                     {"range", vector_json(fit.range)}};
  if (!fit.frequency_method.empty()) {
    provenance["frequency_hz"] = fit.frequency_hz;
    provenance["frequency_method"] = fit.frequency_method;
  }
  out["fit"] = provenance;
  return out.dump(2) + "\n";
}

DmpFile read_dmp_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(name + ": cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    const auto [line, col] = line_col(text, e.byte);
    std::string what = e.what();
    const auto cut = what.find("syntax error");
    throw InputError(name + ":" + std::to_string(line) + ":" + std::to_string(col) +
                     ": invalid JSON: " + (cut == std::string::npos ? what : what.substr(cut)));
  }
  const Reader r(name);
  if (!root.is_object()) throw InputError(name + ": expected a JSON object");
  if (r.text(root, "format") != "tandem.dmp") r.fail("format", "expected \"tandem.dmp\"");
  if (const int version = r.integer(root, "version"); version != kFormatVersion) {
    r.fail("version",
           "expected " + std::to_string(kFormatVersion) + ", got " + std::to_string(version));
  }
  DmpFile file{{},
               DiscreteDmp(DiscreteDmpParams{}, Eigen::MatrixXd::Zero(25, 1),
                           Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), 1.0),
               std::nullopt,
               {}};
  const json& columns = r.member(root, "columns");
  if (!columns.is_array() || columns.empty()) r.fail("columns", "expected a non-empty array");
  for (const json& column : columns) {
    if (!column.is_string()) r.fail("columns", "expected strings");
    file.columns.push_back(column.get<std::string>());
  }
  const auto dofs = static_cast<Eigen::Index>(file.columns.size());
  const json& params = r.member(root, "params");
  if (!params.is_object()) r.fail("params", "expected an object");
  const std::string type = r.text(root, "type");
  const std::string integrator_field = name + ": field 'params.integrator'";
  try {
    if (type == "discrete") {
      DiscreteDmpParams p;
      p.kernels = r.integer(params, "kernels");
      p.kernel_overlap = r.number(params, "kernel_overlap");
      p.alpha_z = r.number(params, "alpha_z");
      p.beta_z = r.number(params, "beta_z");
      p.alpha_x = r.number(params, "alpha_x");
      p.amplitude_scaling = r.boolean(params, "amplitude_scaling");
      p.integrator =
          parse_integrator(r.text(params, "integrator").c_str(), integrator_field.c_str());
      p.validate();
      file.dmp = DiscreteDmp(p, r.weights(root, p.kernels, dofs), r.vector(root, "start", dofs),
                             r.vector(root, "goal", dofs), r.number(root, "tau_s"));
    } else if (type == "periodic") {
      PeriodicDmpParams p;
      p.kernels = r.integer(params, "kernels");
      p.kernel_overlap = r.number(params, "kernel_overlap");
      p.alpha_z = r.number(params, "alpha_z");
      p.beta_z = r.number(params, "beta_z");
      p.integrator =
          parse_integrator(r.text(params, "integrator").c_str(), integrator_field.c_str());
      p.validate();
      PeriodicDmp dmp(p, r.weights(root, p.kernels, dofs), r.vector(root, "goal", dofs),
                      r.number(root, "omega_rad_per_s"), r.number(root, "amplitude"));
      if (root.contains("initial_state")) {
        const json& state = root["initial_state"];
        PeriodicDmpState initial =
            dmp.initial_state(r.vector(state, "y", dofs), r.number(state, "phase_rad"));
        initial.z = r.vector(state, "z", dofs);
        file.periodic_initial = initial;
      }
      file.dmp = std::move(dmp);
    } else {
      r.fail("type", "expected \"discrete\" or \"periodic\", got \"" + type + "\"");
    }
  } catch (const InputError& e) {
    const std::string message = e.what();
    if (message.rfind(name, 0) == 0) throw;
    throw InputError(name + ": " + message);
  }
  if (root.contains("fit") && root["fit"].is_object()) {
    const json& fit = root["fit"];
    if (fit.contains("demo") && fit["demo"].is_string()) file.provenance.demo = fit["demo"];
    if (fit.contains("dt_s") && fit["dt_s"].is_number()) file.provenance.dt_s = fit["dt_s"];
    if (fit.contains("duration_s") && fit["duration_s"].is_number()) {
      file.provenance.duration_s = fit["duration_s"];
    }
  }
  return file;
}

}  // namespace tandem
