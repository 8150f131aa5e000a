#include "tandem/tasks/claims.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <limits>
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

std::vector<Claim> parse_claim_array(const toml::node& node, const std::string& key,
                                     const std::string& source, const TaskDescription& task) {
  const auto* array = node.as_array();
  if (array == nullptr) {
    throw InputError(location(source, node) + ": '" + key + "' expects an array of tables");
  }
  std::vector<Claim> claims;
  for (const auto& element : *array) {
    const auto* entry = element.as_table();
    if (entry == nullptr) {
      throw InputError(location(source, element) + ": a claim expects a table");
    }
    claims.push_back(parse_claim(*entry, location(source, element), task));
  }
  return claims;
}

bool valid_variant_name(std::string_view name) {
  if (name.empty() || name.size() > 64) return false;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool alnum = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
    if (!alnum && (i == 0 || (c != '.' && c != '_' && c != '-'))) return false;
  }
  return true;
}

ClaimVariant parse_variant(const toml::table& table, const std::string& source,
                           const TaskDescription& task) {
  ClaimVariant variant;
  variant.origin = location(source, table);
  for (auto&& [key, node] : table) {
    const std::string_view k = key.str();
    if (k != "name" && k != "why" && k != "set" && k != "claims") {
      throw InputError(location(source, node) + ": unknown key 'variant." + std::string(k) +
                       "' (known: name, why, set, claims)");
    }
  }
  const toml::node* name = table.get("name");
  if (name == nullptr) {
    throw InputError(variant.origin + ": a variant needs a 'name' (for example \"fig2.7\")");
  }
  const auto name_text = name->value<std::string>();
  if (!name_text || !valid_variant_name(*name_text)) {
    throw InputError(location(source, *name) +
                     ": 'variant.name' expects lower-case letters, digits and '.', '_', '-' "
                     "(a letter or digit first, at most 64), got " +
                     (name_text ? "'" + *name_text + "'" : std::string("no string")));
  }
  variant.name = *name_text;
  if (const toml::node* why = table.get("why")) {
    const auto text = why->value<std::string>();
    if (!text) throw InputError(location(source, *why) + ": 'variant.why' expects a string");
    variant.why = *text;
  }
  const toml::node* set = table.get("set");
  if (set == nullptr) {
    throw InputError(variant.origin + ": variant '" + variant.name +
                     "' has no 'set': without overrides it is the default scenario (put its "
                     "claims in 'claims')");
  }
  const auto* set_table = set->as_table();
  if (set_table == nullptr) {
    throw InputError(location(source, *set) + ": 'variant.set' expects a table of parameters");
  }
  flatten_overrides(*set_table, "", source, variant.overrides);
  if (variant.overrides.empty()) {
    throw InputError(location(source, *set) + ": variant '" + variant.name +
                     "' sets no parameter: without overrides it is the default scenario");
  }
  resolve_params(task, variant.overrides);  // names and values checked here, once
  const toml::node* claims = table.get("claims");
  if (claims == nullptr) {
    throw InputError(variant.origin + ": variant '" + variant.name + "' has no 'claims'");
  }
  variant.claims = parse_claim_array(*claims, "variant.claims", source, task);
  if (variant.claims.empty()) {
    throw InputError(location(source, *claims) + ": variant '" + variant.name +
                     "' has no claims (it would run for nothing)");
  }
  return variant;
}

bool interval_holds(const Interval& interval, ClaimOp op, double bound) {
  switch (op) {
    case ClaimOp::kLess:
    case ClaimOp::kLessEqual:
      return compare(interval.high, op, bound);
    case ClaimOp::kGreater:
    case ClaimOp::kGreaterEqual:
      return compare(interval.low, op, bound);
  }
  return false;
}

}  // namespace

std::string_view claim_level_name(ClaimLevel level) {
  switch (level) {
    case ClaimLevel::kHolds:
      return "holds";
    case ClaimLevel::kHoldsOnMean:
      return "holds on the mean";
    case ClaimLevel::kFails:
      return "fails";
  }
  return "?";
}

std::string_view claim_interval_kind_name(ClaimIntervalKind kind) {
  switch (kind) {
    case ClaimIntervalKind::kStudent:
      return "t";
    case ClaimIntervalKind::kWelch:
      return "welch";
    case ClaimIntervalKind::kPoint:
      return "point";
    case ClaimIntervalKind::kNone:
      return "none";
  }
  return "?";
}

std::vector<std::string> ClaimVariant::controllers(const TaskDescription& task) const {
  std::vector<std::string> named;
  for (const auto& controller : task.controllers) {
    for (const auto& claim : claims) {
      if (claim.lhs.controller == controller ||
          (claim.rhs_metric && claim.rhs_metric->controller == controller)) {
        named.push_back(controller);
        break;
      }
    }
  }
  return named;
}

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
    if (k != "claims" && k != "quick" && k != "variant") {
      throw InputError(location(source, node) + ": unknown key '" + std::string(k) +
                       "' (known: claims, quick, variant)");
    }
  }
  if (const toml::node* claims = root.get("claims")) {
    file.claims = parse_claim_array(*claims, "claims", source, task);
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
  if (const toml::node* variants = root.get("variant")) {
    const auto* array = variants->as_array();
    if (array == nullptr) {
      throw InputError(location(source, *variants) +
                       ": 'variant' expects tables ([[variant]] with name, set and claims)");
    }
    for (const auto& element : *array) {
      const auto* table = element.as_table();
      if (table == nullptr) {
        throw InputError(location(source, element) +
                         ": a variant expects a table ([[variant]] with name, set and claims)");
      }
      ClaimVariant variant = parse_variant(*table, source, task);
      for (const auto& other : file.variants) {
        if (other.name == variant.name) {
          throw InputError(variant.origin + ": variant '" + variant.name +
                           "' is declared twice (first at " + other.origin + ")");
        }
      }
      file.variants.push_back(std::move(variant));
    }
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
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  ClaimVerdict verdict;
  verdict.interval = {kNaN, kNaN};
  verdict.estimate = verdict.dof = kNaN;
  const auto* lhs = find(claim.lhs);
  if (lhs == nullptr || lhs->empty()) {
    verdict.reason = claim.lhs.text() + " not reported";
    return verdict;
  }
  verdict.lhs = sample_stats(*lhs);
  double rhs_mean = claim.rhs_value;
  const std::vector<double>* rhs = nullptr;
  if (claim.rhs_metric) {
    rhs = find(*claim.rhs_metric);
    if (rhs == nullptr || rhs->empty()) {
      verdict.reason = claim.rhs_metric->text() + " not reported";
      return verdict;
    }
    verdict.rhs = sample_stats(*rhs);
    rhs_mean = verdict.rhs->mean;
  }
  verdict.bound = claim.factor * rhs_mean;

  // The interval: of lhs's mean against the value, or of lhs - factor * rhs against 0.
  if (rhs == nullptr) {
    verdict.estimate = verdict.lhs.mean;
    verdict.interval_bound = verdict.bound;
    if (verdict.lhs.count >= 2) {
      verdict.interval = verdict.lhs.ci;
      verdict.dof = verdict.lhs.count - 1.0;
      verdict.interval_kind =
          verdict.lhs.stddev == 0.0 ? ClaimIntervalKind::kPoint : ClaimIntervalKind::kStudent;
    }
  } else {
    std::vector<double> scaled(*rhs);
    for (double& v : scaled) v *= claim.factor;
    const WelchDifference d = welch_difference(scaled, *lhs);
    // Centred on the means' difference as the mean rule computes it (d.difference may differ
    // from it in the last bits), so that the point of zero variance agrees with the mean rule.
    verdict.estimate = verdict.lhs.mean - verdict.bound;
    verdict.interval_bound = 0.0;
    if (verdict.lhs.count >= 2 && verdict.rhs->count >= 2) {
      const double half = 0.5 * (d.ci.high - d.ci.low);
      verdict.interval = {verdict.estimate - half, verdict.estimate + half};
      verdict.dof = d.dof;
      verdict.interval_kind =
          d.standard_error == 0.0 ? ClaimIntervalKind::kPoint : ClaimIntervalKind::kWelch;
    }
  }

  verdict.holds = compare(verdict.lhs.mean, claim.op, verdict.bound);
  if (!verdict.holds) {
    verdict.level = ClaimLevel::kFails;
    verdict.reason =
        "mean " + number_text(verdict.lhs.mean) + ", bound " + number_text(verdict.bound);
    return verdict;
  }
  if (verdict.interval_kind == ClaimIntervalKind::kNone) {
    verdict.level = ClaimLevel::kHoldsOnMean;
    verdict.reason = "1 seed: no interval";
    return verdict;
  }
  if (interval_holds(verdict.interval, claim.op, verdict.interval_bound)) {
    verdict.level = ClaimLevel::kHolds;
    return verdict;
  }
  verdict.level = ClaimLevel::kHoldsOnMean;
  verdict.reason = std::string(rhs == nullptr ? "" : "lhs - bound: ") + "95 % interval [" +
                   number_text(verdict.interval.low) + ", " + number_text(verdict.interval.high) +
                   "] reaches over " + number_text(verdict.interval_bound);
  return verdict;
}

}  // namespace tandem
