#include "tandem/tasks/claims.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "tandem/core/input_error.hpp"

namespace tandem {

namespace {

std::string location(const std::string& source, const toml::node& node) {
  const auto& begin = node.source().begin;
  return source + ":" + std::to_string(begin.line) + ":" + std::to_string(begin.column);
}

std::string number_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

std::string_view op_text(ClaimOp op) {
  switch (op) {
    case ClaimOp::kLess:
      return "<";
    case ClaimOp::kLessEqual:
      return "<=";
    case ClaimOp::kGreater:
      return ">";
    case ClaimOp::kGreaterEqual:
      return ">=";
  }
  return "?";
}

bool compare(double lhs, ClaimOp op, double rhs) {
  switch (op) {
    case ClaimOp::kLess:
      return lhs < rhs;
    case ClaimOp::kLessEqual:
      return lhs <= rhs;
    case ClaimOp::kGreater:
      return lhs > rhs;
    case ClaimOp::kGreaterEqual:
      return lhs >= rhs;
  }
  return false;
}

MetricRef parse_ref(const std::string& text, const std::string& where,
                    const TaskDescription& task) {
  const auto dot = text.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size()) {
    throw InputError(where + ": expected controller.metric, got '" + text + "'");
  }
  MetricRef ref{text.substr(0, dot), text.substr(dot + 1)};
  if (!task.has_controller(ref.controller)) {
    std::string known;
    for (const auto& c : task.controllers) known += (known.empty() ? "" : ", ") + c;
    throw InputError(where + ": unknown controller '" + ref.controller + "' for task '" +
                     task.name + "' (known: " + known + ")");
  }
  return ref;
}

void flatten_overrides(const toml::table& table, const std::string& prefix,
                       const std::string& source, std::vector<ParamOverride>& out) {
  for (auto&& [key, node] : table) {
    const std::string name =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const auto* sub = node.as_table()) {
      flatten_overrides(*sub, name, source, out);
      continue;
    }
    ParamOverride entry;
    entry.name = name;
    entry.origin = location(source, node);
    entry.value_origin = entry.origin;
    if (const auto* b = node.as_boolean()) {
      entry.value = b->get();
    } else if (const auto* i = node.as_integer()) {
      entry.value = i->get();
    } else if (const auto* d = node.as_floating_point()) {
      entry.value = d->get();
    } else if (const auto* s = node.as_string()) {
      entry.value = s->get();
    } else {
      throw InputError(entry.origin + ": '" + name +
                       "' expects a number, integer, boolean or string");
    }
    out.push_back(std::move(entry));
  }
}

Claim parse_claim(const toml::table& entry, const std::string& where, const TaskDescription& task) {
  for (auto&& [key, node] : entry) {
    const std::string_view k = key.str();
    if (k != "lhs" && k != "op" && k != "rhs" && k != "factor" && k != "why") {
      throw InputError(where + ": unknown key '" + std::string(k) +
                       "' (known: lhs, op, rhs, factor, why)");
    }
  }
  Claim claim;
  claim.origin = where;
  const auto lhs = entry["lhs"].value<std::string>();
  if (!lhs) throw InputError(where + ": 'lhs' expects a string controller.metric");
  claim.lhs = parse_ref(*lhs, where, task);
  const auto op = entry["op"].value<std::string>();
  if (!op) throw InputError(where + ": 'op' expects one of <, <=, >, >=");
  if (*op == "<") {
    claim.op = ClaimOp::kLess;
  } else if (*op == "<=") {
    claim.op = ClaimOp::kLessEqual;
  } else if (*op == ">") {
    claim.op = ClaimOp::kGreater;
  } else if (*op == ">=") {
    claim.op = ClaimOp::kGreaterEqual;
  } else {
    throw InputError(where + ": 'op' expects one of <, <=, >, >=, got '" + *op + "'");
  }
  const toml::node* rhs = entry.get("rhs");
  if (rhs == nullptr)
    throw InputError(where + ": 'rhs' is missing (a number or controller.metric)");
  if (const auto* s = rhs->as_string()) {
    claim.rhs_metric = parse_ref(s->get(), where, task);
  } else if (const auto v = rhs->value<double>()) {
    claim.rhs_value = *v;
  } else {
    throw InputError(where + ": 'rhs' expects a number or a string controller.metric");
  }
  if (const toml::node* factor = entry.get("factor")) {
    const auto v = factor->value<double>();
    if (!v || !std::isfinite(*v)) throw InputError(where + ": 'factor' expects a number");
    claim.factor = *v;
  }
  if (const auto why = entry["why"].value<std::string>()) claim.why = *why;
  return claim;
}

}  // namespace

std::string Claim::text() const {
  std::string t = lhs.text() + " " + std::string(op_text(op)) + " ";
  if (rhs_metric) {
    if (factor != 1.0) t += number_text(factor) + " * ";
    t += rhs_metric->text();
  } else {
    t += number_text(factor * rhs_value);
  }
  return t;
}

ClaimsFile parse_claims(std::string_view text, const std::string& source,
                        const TaskDescription& task) {
  ClaimsFile file;
  file.source = source;
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& error) {
    const auto& begin = error.source().begin;
    throw InputError(source + ":" + std::to_string(begin.line) + ":" +
                     std::to_string(begin.column) +
                     ": TOML syntax error: " + std::string(error.description()));
  }
  for (auto&& [key, node] : root) {
    const std::string_view k = key.str();
    if (k != "claims" && k != "quick") {
      throw InputError(location(source, node) + ": unknown key '" + std::string(k) +
                       "' (known: claims, quick)");
    }
  }
  if (const toml::node* claims = root.get("claims")) {
    const auto* array = claims->as_array();
    if (array == nullptr) {
      throw InputError(location(source, *claims) + ": 'claims' expects an array of tables");
    }
    for (const auto& element : *array) {
      const auto* entry = element.as_table();
      if (entry == nullptr) {
        throw InputError(location(source, element) + ": a claim expects a table");
      }
      file.claims.push_back(parse_claim(*entry, location(source, element), task));
    }
  }
  if (const toml::node* quick = root.get("quick")) {
    const auto* table = quick->as_table();
    if (table == nullptr) throw InputError(location(source, *quick) + ": 'quick' expects a table");
    for (auto&& [key, node] : *table) {
      const std::string_view k = key.str();
      if (k == "seeds") {
        const auto seeds = node.value<std::int64_t>();
        if (!seeds || *seeds < 1 || *seeds > 1000) {
          throw InputError(location(source, node) +
                           ": 'quick.seeds' expects an integer in [1, 1000]");
        }
        file.quick_seeds = static_cast<int>(*seeds);
      } else if (k == "set") {
        const auto* set = node.as_table();
        if (set == nullptr) {
          throw InputError(location(source, node) + ": 'quick.set' expects a table of parameters");
        }
        flatten_overrides(*set, "", source, file.quick_overrides);
      } else {
        throw InputError(location(source, node) + ": unknown key 'quick." + std::string(k) +
                         "' (known: seeds, set)");
      }
    }
    resolve_params(task, file.quick_overrides);  // names and values checked here, once
  }
  return file;
}

ClaimsFile load_claims(const std::filesystem::path& path, const TaskDescription& task) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    ClaimsFile none;
    none.source = path.string();
    return none;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open claims file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_claims(buffer.str(), path.string(), task);
}

ClaimVerdict check_claim(const Claim& claim, const MetricSamples& samples) {
  auto find = [&](const MetricRef& ref) -> const std::vector<double>* {
    for (const auto& [r, values] : samples) {
      if (r.controller == ref.controller && r.metric == ref.metric) return &values;
    }
    return nullptr;
  };
  ClaimVerdict verdict;
  const auto* lhs = find(claim.lhs);
  if (lhs == nullptr || lhs->empty()) {
    verdict.reason = claim.lhs.text() + " not reported";
    return verdict;
  }
  verdict.lhs = sample_stats(*lhs);
  double rhs_mean = claim.rhs_value;
  if (claim.rhs_metric) {
    const auto* rhs = find(*claim.rhs_metric);
    if (rhs == nullptr || rhs->empty()) {
      verdict.reason = claim.rhs_metric->text() + " not reported";
      return verdict;
    }
    verdict.rhs = sample_stats(*rhs);
    rhs_mean = verdict.rhs->mean;
  }
  verdict.bound = claim.factor * rhs_mean;
  verdict.holds = compare(verdict.lhs.mean, claim.op, verdict.bound);
  if (!verdict.holds) {
    verdict.reason =
        "mean " + number_text(verdict.lhs.mean) + ", bound " + number_text(verdict.bound);
  }
  return verdict;
}

}  // namespace tandem
