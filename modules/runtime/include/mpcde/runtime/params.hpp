// A module's parameters, declared once with unit, range and meaning: the one place that documents
// them. Values come from the defaults in code, then a YAML file, then KEY=VALUE overrides.
#pragma once

#include "mpcde/runtime/config.hpp"

#include <string>
#include <variant>
#include <vector>

namespace mpcde {

class ParamSet {
 public:
  explicit ParamSet(std::string owner) : owner_(std::move(owner)) {}

  // Each binds KEY to a variable that already holds its default.
  ParamSet& add(const std::string& key, double& value, const std::string& unit, double min,
                double max, const std::string& meaning);
  ParamSet& add(const std::string& key, int& value, const std::string& unit, int min, int max,
                const std::string& meaning);
  ParamSet& add(const std::string& key, bool& value, const std::string& meaning);
  ParamSet& add(const std::string& key, std::string& value, std::vector<std::string> choices,
                const std::string& meaning);

  // Reads every key of NODE; an unknown key, a wrong type or a value out of range is a
  // ConfigError naming the file, line and key. Nothing is changed when it throws.
  void load(const ConfigNode& node);
  void load_file(const std::string& path);
  // "KEY=VALUE" with VALUE in YAML syntax; SOURCE names where it came from (e.g. "--set").
  void apply_override(const std::string& assignment, const std::string& source);

  // Markdown table: key, default, unit, range, meaning.
  std::string markdown() const;
  // The values now held, as a YAML mapping that load() reads back to the same values (numbers
  // in full precision), each line indented by INDENT spaces and commented with its unit.
  std::string yaml(int indent = 0) const;
  const std::string& owner() const { return owner_; }

 private:
  using Target = std::variant<double*, int*, bool*, std::string*>;
  struct Param {
    std::string key;
    Target target;
    std::string unit;
    double min = 0;
    double max = 0;
    std::vector<std::string> choices;
    std::string meaning;
    std::string default_text;
  };
  ParamSet& declare(Param param);
  void assign(const Param& param, const ConfigNode& parent, const std::string& key) const;

  std::string owner_;
  std::vector<Param> params_;
};

}  // namespace mpcde
