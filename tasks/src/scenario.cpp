#include "tandem/tasks/scenario.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <fstream>
#include <sstream>

#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {

std::string location(const std::string& source, const toml::source_position& position) {
  return source + ":" + std::to_string(position.line) + ":" + std::to_string(position.column);
}

std::string type_phrase(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "a value";
}

void flatten(const toml::table& table, const std::string& prefix, const std::string& source,
             Scenario& scenario) {
  for (auto&& [key, node] : table) {
    const std::string name =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    const std::string key_origin = location(source, key.source().begin);
    const std::string value_origin = location(source, node.source().begin);
    if (const auto* sub = node.as_table()) {
      flatten(*sub, name, source, scenario);
      continue;
    }
    if (prefix.empty() && (name == "task" || name == "controller")) {
      const auto* text = node.as_string();
      if (text == nullptr) {
        throw InputError(value_origin + ": '" + name + "' expects a string, got " +
                         type_phrase(node));
      }
      if (name == "task") {
        scenario.task = text->get();
        scenario.task_origin = key_origin;
      } else {
        scenario.controller = text->get();
        scenario.controller_origin = key_origin;
      }
      continue;
    }
    ParamOverride entry;
    entry.name = name;
    entry.origin = key_origin;
    entry.value_origin = value_origin;
    if (const auto* b = node.as_boolean()) {
      entry.value = b->get();
    } else if (const auto* i = node.as_integer()) {
      entry.value = i->get();
    } else if (const auto* d = node.as_floating_point()) {
      entry.value = d->get();
    } else if (const auto* s = node.as_string()) {
      entry.value = s->get();
    } else {
      throw InputError(value_origin + ": '" + name +
                       "' expects a number, integer, boolean or string, got " + type_phrase(node));
    }
    scenario.overrides.push_back(std::move(entry));
  }
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// Parses the text of a --set value by the parameter's type; nullopt when it does not parse.
std::optional<ParamValue> parse_text(const ParamSpec& spec, const std::string& text) {
  switch (spec.type) {
    case ParamType::kBool:
      if (text == "true") return ParamValue{true};
      if (text == "false") return ParamValue{false};
      return std::nullopt;
    case ParamType::kInt: {
      std::int64_t value = 0;
      const auto* end = text.data() + text.size();
      const auto [ptr, ec] = std::from_chars(text.data(), end, value);
      if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
      return ParamValue{value};
    }
    case ParamType::kDouble: {
      double value = 0.0;
      const auto* end = text.data() + text.size();
      const auto [ptr, ec] = std::from_chars(text.data(), end, value);
      if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
      return ParamValue{value};
    }
    case ParamType::kChoice:
    case ParamType::kFile:
      return ParamValue{text};
  }
  return std::nullopt;
}

}  // namespace

Scenario parse_scenario(std::string_view text, const std::string& source) {
  Scenario scenario;
  scenario.source = source;
  toml::table table;
  try {
    table = toml::parse(text, source);
  } catch (const toml::parse_error& error) {
    throw InputError(location(source, error.source().begin) +
                     ": TOML syntax error: " + std::string(error.description()));
  }
  flatten(table, "", source, scenario);
  return scenario;
}

Scenario load_scenario(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open scenario file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_scenario(buffer.str(), path.string());
}

ParamOverride parse_set_argument(std::string_view argument) {
  const auto equals = argument.find('=');
  const std::string origin = "--set " + std::string(argument);
  if (equals == std::string_view::npos) {
    throw InputError(origin + ": expected dotted.name=value, got no '='");
  }
  ParamOverride entry;
  entry.name = std::string(argument.substr(0, equals));
  entry.value = std::string(argument.substr(equals + 1));
  entry.from_text = true;
  entry.origin = origin;
  entry.value_origin = origin;
  if (entry.name.empty()) throw InputError(origin + ": expected dotted.name=value, got no name");
  return entry;
}

ParamSet resolve_params(const TaskDescription& task, const std::vector<ParamOverride>& overrides) {
  ParamSet params(task.params);
  for (const auto& entry : overrides) {
    const ParamSpec* spec = task.find_param(entry.name);
    if (spec == nullptr) {
      std::string message =
          entry.origin + ": unknown parameter '" + entry.name + "' for task '" + task.name + "'";
      const ParamSpec* best = nullptr;
      std::size_t best_distance = 0;
      for (const auto& candidate : task.params) {
        const std::size_t d = edit_distance(entry.name, candidate.name);
        if (best == nullptr || d < best_distance) {
          best = &candidate;
          best_distance = d;
        }
      }
      if (best != nullptr && best_distance <= std::max<std::size_t>(2, entry.name.size() / 3)) {
        message += " (did you mean '" + best->name + "'?)";
      }
      throw InputError(message);
    }
    ParamValue value = entry.value;
    if (entry.from_text) {
      const auto& text = std::get<std::string>(entry.value);
      auto parsed = parse_text(*spec, text);
      if (!parsed) {
        throw InputError(entry.value_origin + ": '" + spec->name + "' expects " +
                         std::string(param_type_phrase(spec->type)) + ", got '" + text + "'");
      }
      value = std::move(*parsed);
    } else if (spec->type == ParamType::kDouble && std::holds_alternative<std::int64_t>(value)) {
      value = static_cast<double>(std::get<std::int64_t>(value));
    }
    const std::string problem = spec->check(value);
    if (!problem.empty()) throw InputError(entry.value_origin + ": " + problem);
    params.set(spec->name, std::move(value));
  }
  return params;
}

}  // namespace tandem
