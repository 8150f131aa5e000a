#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tandem/core/check.hpp"
#include "tandem/tasks/param.hpp"

namespace tandem {

/// The names of an enum's values as a scenario writes them, in declaration order, every value
/// once: `ChoiceTable<Waveform> kWaveforms{{"sine", Waveform::kSine}, {"complex", ...}}`.
/// ParamBinding::choice() takes its schema choices from the table, so the names exist once.
template <class Enum>
using ChoiceTable = std::vector<std::pair<std::string, Enum>>;

/// The name of `value` in `table` (asserted present).
template <class Enum>
const std::string& choice_name(const ChoiceTable<Enum>& table, Enum value) {
  for (const auto& [name, v] : table) {
    if (v == value) return name;
  }
  TANDEM_CHECK(false, "every enum value is in its choice table");
  return table.front().first;
}

/// The names of `table` in order (a task's controllers from its choice table).
template <class Enum>
std::vector<std::string> choice_names(const ChoiceTable<Enum>& table) {
  std::vector<std::string> names;
  names.reserve(table.size());
  for (const auto& entry : table) names.push_back(entry.first);
  return names;
}

/// The value of `name` in `table`; asserted present (names are checked against the table first).
template <class Enum>
Enum choice_value(const ChoiceTable<Enum>& table, std::string_view name) {
  for (const auto& [text, value] : table) {
    if (text == name) return value;
  }
  TANDEM_CHECK(false, "a checked name is one of its choice table's");
  return table.front().second;
}

/// A task's parameters bound to the fields of its config struct, once: each entry is both the
/// schema line (name, default, range, unit, description) and the read into the field, so there is
/// no second list of names to keep in sync.
///
///   struct Config { double duration_s; Waveform waveform; };
///   ParamBinding<Config> b;
///   b.real("duration_s", &Config::duration_s, 30.0, ParamRange::positive(), "s", "simulated
///   time"); b.choice("object.waveform", &Config::waveform, kWaveforms, Waveform::kSine, "object
///   motion"); description.params = b.specs();  ...  const Config c = b.read(params);
///
/// Shared pieces (the world, an arm's impedance, F/T noise, the channel) are bindings of their
/// own structs, included with a member pointer: `b.include(&Config::world, world_binding())`.
template <class Config>
class ParamBinding {
 public:
  using Reader = std::function<void(const ParamSet&, Config&)>;

  ParamBinding& real(std::string name, double Config::*field, double default_value,
                     ParamRange range, std::string unit, std::string description) {
    add(ParamSpec::real(name, default_value, range, std::move(unit), std::move(description)),
        [name, field](const ParamSet& p, Config& c) { c.*field = p.real(name); });
    return *this;
  }

  template <class Int>
  ParamBinding& integer(std::string name, Int Config::*field, std::int64_t default_value,
                        ParamRange range, std::string description) {
    add(ParamSpec::integer(name, default_value, range, std::move(description)),
        [name, field](const ParamSet& p, Config& c) {
          c.*field = static_cast<Int>(p.integer(name));
        });
    return *this;
  }

  ParamBinding& flag(std::string name, bool Config::*field, bool default_value,
                     std::string description) {
    add(ParamSpec::flag(name, default_value, std::move(description)),
        [name, field](const ParamSet& p, Config& c) { c.*field = p.flag(name); });
    return *this;
  }

  /// An asset file name (ParamType::kFile), read into a path.
  ParamBinding& file(std::string name, std::filesystem::path Config::*field,
                     std::string default_value, std::string description) {
    add(ParamSpec::file(name, std::move(default_value), std::move(description)),
        [name, field](const ParamSet& p, Config& c) { c.*field = p.file(name); });
    return *this;
  }

  /// An optional file name (ParamSpec::optional_file), read into a path; "" gives an empty path.
  ParamBinding& optional_file(std::string name, std::filesystem::path Config::*field,
                              std::string description) {
    add(ParamSpec::optional_file(name, std::move(description)),
        [name, field](const ParamSet& p, Config& c) { c.*field = p.file(name); });
    return *this;
  }

  template <class Enum>
  ParamBinding& choice(std::string name, Enum Config::*field, const ChoiceTable<Enum>& table,
                       Enum default_value, std::string description) {
    std::vector<std::string> names;
    names.reserve(table.size());
    for (const auto& entry : table) names.push_back(entry.first);
    add(ParamSpec::choice(name, choice_name(table, default_value), std::move(names),
                          std::move(description)),
        [name, field, table](const ParamSet& p, Config& c) {
          const std::string& chosen = p.choice(name);
          for (const auto& [text, value] : table) {
            if (text == chosen) {
              c.*field = value;
              return;
            }
          }
          TANDEM_CHECK(false, "a resolved choice is one of the table's names");
        });
    return *this;
  }

  /// Adds every entry of `piece`, reading into the member `field` of Config.
  template <class Piece>
  ParamBinding& include(Piece Config::*field, const ParamBinding<Piece>& piece) {
    for (std::size_t i = 0; i < piece.specs().size(); ++i) {
      auto read = piece.reader(i);
      add(piece.specs()[i], [field, read](const ParamSet& p, Config& c) { read(p, c.*field); });
    }
    return *this;
  }

  /// Replaces the default of an entry already bound (a task's own default of a shared piece).
  ParamBinding& set_default(std::string_view name, ParamValue value) {
    for (auto& spec : specs_) {
      if (spec.name == name) {
        spec.default_value = std::move(value);
        TANDEM_CHECK(spec.check(spec.default_value).empty(), "a default inside its own range");
        return *this;
      }
    }
    TANDEM_CHECK(false, "set_default of a bound parameter");
    return *this;
  }

  const std::vector<ParamSpec>& specs() const { return specs_; }
  const Reader& reader(std::size_t i) const { return readers_[i]; }

  /// The config with every bound field read from a resolved parameter set.
  Config read(const ParamSet& params, Config config = {}) const {
    for (const auto& r : readers_) r(params, config);
    return config;
  }

 private:
  void add(ParamSpec spec, Reader reader) {
    for (const auto& s : specs_) TANDEM_CHECK(s.name != spec.name, "parameter names bound once");
    TANDEM_CHECK(spec.check(spec.default_value).empty(), "a default inside its own range");
    specs_.push_back(std::move(spec));
    readers_.push_back(std::move(reader));
  }

  std::vector<ParamSpec> specs_;
  std::vector<Reader> readers_;
};

}  // namespace tandem
