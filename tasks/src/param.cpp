#include "tandem/tasks/param.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "tandem/engine/trace_recorder.hpp"

namespace tandem {

std::string_view param_type_phrase(ParamType type) {
  switch (type) {
    case ParamType::kBool:
      return "a boolean (true or false)";
    case ParamType::kInt:
      return "an integer";
    case ParamType::kDouble:
      return "a number";
    case ParamType::kChoice:
      return "a string";
    case ParamType::kFile:
      return "a file name (a string)";
  }
  return "a value";
}

bool ParamRange::contains(double value) const {
  if (std::isnan(value)) return false;
  const bool above_min = min_open ? value > min : value >= min;
  const bool below_max = max_open ? value < max : value <= max;
  return above_min && below_max;
}

std::string ParamRange::to_string() const {
  std::string text = (min_open || std::isinf(min)) ? "(" : "[";
  text += format_double(min);
  text += ", ";
  text += format_double(max);
  text += (max_open || std::isinf(max)) ? ")" : "]";
  return text;
}

ParamSpec ParamSpec::real(std::string name, double default_value, ParamRange range,
                          std::string unit, std::string description) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = ParamType::kDouble;
  spec.default_value = default_value;
  spec.range = range;
  spec.unit = std::move(unit);
  spec.description = std::move(description);
  return spec;
}

ParamSpec ParamSpec::integer(std::string name, std::int64_t default_value, ParamRange range,
                             std::string description) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = ParamType::kInt;
  spec.default_value = default_value;
  spec.range = range;
  spec.description = std::move(description);
  return spec;
}

ParamSpec ParamSpec::flag(std::string name, bool default_value, std::string description) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = ParamType::kBool;
  spec.default_value = default_value;
  spec.description = std::move(description);
  return spec;
}

ParamSpec ParamSpec::file(std::string name, std::string default_value, std::string description) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = ParamType::kFile;
  spec.default_value = std::move(default_value);
  spec.description = std::move(description);
  return spec;
}

ParamSpec ParamSpec::optional_file(std::string name, std::string description) {
  ParamSpec spec = file(std::move(name), "", std::move(description));
  spec.optional = true;
  return spec;
}

ParamSpec ParamSpec::choice(std::string name, std::string default_value,
                            std::vector<std::string> choices, std::string description) {
  ParamSpec spec;
  spec.name = std::move(name);
  spec.type = ParamType::kChoice;
  spec.default_value = std::move(default_value);
  spec.choices = std::move(choices);
  spec.description = std::move(description);
  return spec;
}

namespace {

std::string join_choices(const std::vector<std::string>& choices) {
  std::string text;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (i > 0) text += i + 1 == choices.size() ? " or " : ", ";
    text += "'" + choices[i] + "'";
  }
  return text;
}

}  // namespace

std::string ParamSpec::check(const ParamValue& value) const {
  const std::string quoted = "'" + name + "'";
  switch (type) {
    case ParamType::kBool:
      if (!std::holds_alternative<bool>(value)) {
        return quoted + " expects " + std::string(param_type_phrase(type)) + ", got " +
               param_value_text(value);
      }
      return {};
    case ParamType::kInt: {
      if (!std::holds_alternative<std::int64_t>(value)) {
        return quoted + " expects " + std::string(param_type_phrase(type)) + ", got " +
               param_value_text(value);
      }
      const auto v = static_cast<double>(std::get<std::int64_t>(value));
      if (!range.contains(v)) {
        return quoted + " must be in " + range.to_string() + ", got " + param_value_text(value);
      }
      return {};
    }
    case ParamType::kDouble: {
      if (!std::holds_alternative<double>(value)) {
        return quoted + " expects " + std::string(param_type_phrase(type)) + ", got " +
               param_value_text(value);
      }
      const double v = std::get<double>(value);
      if (!std::isfinite(v)) {
        return quoted + " must be a finite number in " + range.to_string() + ", got " +
               param_value_text(value);
      }
      if (!range.contains(v)) {
        return quoted + " must be in " + range.to_string() + ", got " + param_value_text(value);
      }
      return {};
    }
    case ParamType::kChoice: {
      const auto* text = std::get_if<std::string>(&value);
      if (text == nullptr) {
        return quoted + " expects one of " + join_choices(choices) + ", got " +
               param_value_text(value);
      }
      for (const auto& c : choices) {
        if (c == *text) return {};
      }
      return quoted + " must be one of " + join_choices(choices) + ", got '" + *text + "'";
    }
    case ParamType::kFile: {
      const auto* text = std::get_if<std::string>(&value);
      if (text == nullptr) {
        return quoted + " expects " + std::string(param_type_phrase(type)) + ", got " +
               param_value_text(value);
      }
      if (text->empty() && optional) return {};
      if (text->empty() || text->find('\0') != std::string::npos) {
        return quoted + " expects a file name, got \"" + *text + "\"";
      }
      return {};
    }
  }
  return {};
}

std::string param_value_text(const ParamValue& value) {
  if (const auto* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  if (const auto* i = std::get_if<std::int64_t>(&value)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&value)) return format_double(*d);
  return "\"" + std::get<std::string>(value) + "\"";
}

ParamSet::ParamSet(const std::vector<ParamSpec>& schema) {
  entries_.reserve(schema.size());
  for (const auto& spec : schema) entries_.emplace_back(spec.name, spec.default_value);
}

const ParamValue* ParamSet::find(std::string_view name) const {
  for (const auto& [key, value] : entries_) {
    if (key == name) return &value;
  }
  return nullptr;
}

void ParamSet::set(std::string_view name, ParamValue value) {
  for (auto& [key, old] : entries_) {
    if (key == name) {
      old = std::move(value);
      return;
    }
  }
  std::fprintf(stderr, "tandem: internal error: set of undeclared parameter '%.*s'\n",
               static_cast<int>(name.size()), name.data());
  std::abort();
}

namespace {

// A task reading a parameter that its own schema does not declare (or with another type) is a
// programming error; fail loudly in every build type rather than read garbage.
template <typename T>
const T& typed(const ParamValue* value, std::string_view name) {
  if (value == nullptr || !std::holds_alternative<T>(*value)) {
    std::fprintf(stderr, "tandem: internal error: parameter '%.*s' missing or of another type\n",
                 static_cast<int>(name.size()), name.data());
    std::abort();
  }
  return std::get<T>(*value);
}

}  // namespace

double ParamSet::real(std::string_view name) const { return typed<double>(find(name), name); }

std::int64_t ParamSet::integer(std::string_view name) const {
  return typed<std::int64_t>(find(name), name);
}

bool ParamSet::flag(std::string_view name) const { return typed<bool>(find(name), name); }

const std::string& ParamSet::choice(std::string_view name) const {
  return typed<std::string>(find(name), name);
}

const std::string& ParamSet::file(std::string_view name) const {
  return typed<std::string>(find(name), name);
}

}  // namespace tandem
