#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace tandem {

/// Type of a task parameter. Strings exist only at the edges: a `kChoice` parameter is one of a
/// fixed list of names that the task maps to its own enum once, before the run; a `kFile`
/// parameter names an asset file (a URDF, a mesh), relative to the data folder or absolute,
/// loaded through the AssetCache when the run builds its scene. An optional `kFile` parameter
/// (ParamSpec::optional) also takes "", meaning no file.
enum class ParamType { kBool, kInt, kDouble, kChoice, kFile };

/// A typed parameter value: bool, integer, real number or choice name.
using ParamValue = std::variant<bool, std::int64_t, double, std::string>;

/// Name of a parameter type as used in error messages ("a number", "an integer", ...).
std::string_view param_type_phrase(ParamType type);

/// Closed or open interval of allowed numeric values (both ends infinite by default).
struct ParamRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  ///< true: min itself is excluded.
  bool max_open = false;  ///< true: max itself is excluded.

  bool contains(double value) const;
  /// Interval notation, e.g. "(0, 1]" or "[0, inf)".
  std::string to_string() const;

  static ParamRange closed(double lo, double hi) { return {lo, hi, false, false}; }
  static ParamRange positive() {
    return {0.0, std::numeric_limits<double>::infinity(), true, false};
  }
  static ParamRange non_negative() { return {0.0, std::numeric_limits<double>::infinity()}; }
};

/// One entry of a task's parameter schema: dotted name, type, default, allowed values, unit and
/// one line of description.
struct ParamSpec {
  std::string name;  ///< Dotted name, e.g. "rc.epsilon".
  ParamType type = ParamType::kDouble;
  ParamValue default_value = 0.0;
  ParamRange range;                  ///< For kInt and kDouble.
  std::vector<std::string> choices;  ///< For kChoice.
  bool optional = false;             ///< For kFile: "" (no file) is allowed.
  std::string unit;                  ///< SI unit ("m", "N/m", "Hz"), empty if dimensionless.
  std::string description;

  static ParamSpec real(std::string name, double default_value, ParamRange range, std::string unit,
                        std::string description);
  static ParamSpec integer(std::string name, std::int64_t default_value, ParamRange range,
                           std::string description);
  static ParamSpec flag(std::string name, bool default_value, std::string description);
  static ParamSpec file(std::string name, std::string default_value, std::string description);
  /// A kFile parameter that may be "" (no file), its default.
  static ParamSpec optional_file(std::string name, std::string description);
  static ParamSpec choice(std::string name, std::string default_value,
                          std::vector<std::string> choices, std::string description);

  /// Checks `value` against type, range and choices. Returns an empty string when it is allowed,
  /// otherwise the reason without location, e.g. "'rc.epsilon' must be in (0, 1], got 1.7".
  std::string check(const ParamValue& value) const;
};

/// Text of a value as it would be written in a scenario file ("0.95", "true", "sine").
std::string param_value_text(const ParamValue& value);

/// A fully resolved parameter set: one value for every parameter of a schema, in schema order.
/// Looked up by name once before a run, never inside a step.
class ParamSet {
 public:
  ParamSet() = default;
  /// All defaults of `schema`.
  explicit ParamSet(const std::vector<ParamSpec>& schema);

  /// Replaces the value of an existing parameter; the caller has checked it. Asserts the name.
  void set(std::string_view name, ParamValue value);

  /// Typed reads; assert that the name exists and has the type.
  double real(std::string_view name) const;
  std::int64_t integer(std::string_view name) const;
  bool flag(std::string_view name) const;
  const std::string& choice(std::string_view name) const;
  const std::string& file(std::string_view name) const;

  const ParamValue* find(std::string_view name) const;
  const std::vector<std::pair<std::string, ParamValue>>& entries() const { return entries_; }

 private:
  std::vector<std::pair<std::string, ParamValue>> entries_;
};

}  // namespace tandem
