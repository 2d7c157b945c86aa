#include "mpcde/runtime/params.hpp"

#include <cmath>
#include <sstream>

namespace mpcde {
namespace {

std::string number_text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// The shortest decimal text that reads back as V.
std::string exact_number_text(double v) {
  for (int digits = 6; digits < 17; ++digits) {
    std::ostringstream out;
    out.precision(digits);
    out << v;
    if (std::stod(out.str()) == v) return out.str();
  }
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

std::string quoted(const std::string& text) {
  std::string q = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

}  // namespace

ParamSet& ParamSet::declare(Param param) {
  for (const Param& p : params_) {
    if (p.key == param.key) throw std::logic_error(owner_ + ": parameter declared twice: " + p.key);
  }
  params_.push_back(std::move(param));
  return *this;
}

ParamSet& ParamSet::add(const std::string& key, double& value, const std::string& unit,
                        double min, double max, const std::string& meaning) {
  return declare({key, &value, unit, min, max, {}, meaning, number_text(value)});
}

ParamSet& ParamSet::add(const std::string& key, int& value, const std::string& unit, int min,
                        int max, const std::string& meaning) {
  return declare({key, &value, unit, double(min), double(max), {}, meaning, std::to_string(value)});
}

ParamSet& ParamSet::add(const std::string& key, bool& value, const std::string& meaning) {
  return declare({key, &value, "", 0, 0, {}, meaning, value ? "true" : "false"});
}

ParamSet& ParamSet::add(const std::string& key, std::string& value,
                        std::vector<std::string> choices, const std::string& meaning) {
  return declare({key, &value, "", 0, 0, std::move(choices), meaning, value});
}

void ParamSet::assign(const Param& param, const ConfigNode& parent, const std::string& key) const {
  auto check_range = [&](double v) {
    if (!std::isfinite(v) || v < param.min || v > param.max) {
      parent.fail_key(key, "value " + number_text(v) + " out of range [" + number_text(param.min) +
                               ", " + number_text(param.max) + "]" +
                               (param.unit.empty() ? "" : " " + param.unit));
    }
  };
  std::visit(
      [&](auto* target) {
        using T = std::remove_pointer_t<decltype(target)>;
        const T v = parent.get<T>(key);
        if constexpr (std::is_same_v<T, double> || std::is_same_v<T, int>) check_range(double(v));
        if constexpr (std::is_same_v<T, std::string>) {
          bool ok = param.choices.empty();
          std::string allowed;
          for (const auto& c : param.choices) {
            ok = ok || c == v;
            allowed += (allowed.empty() ? "" : ", ") + c;
          }
          if (!ok) parent.fail_key(key, "'" + v + "' is not one of: " + allowed);
        }
        *target = v;
      },
      param.target);
}

void ParamSet::load(const ConfigNode& node) {
  // Validate everything first, so that a bad file changes nothing.
  std::vector<std::pair<const Param*, std::string>> found;
  for (const std::string& key : node.keys()) {
    const Param* match = nullptr;
    for (const Param& p : params_) {
      if (p.key == key) match = &p;
    }
    if (!match) node.fail_key(key, "unknown parameter of " + owner_);
    found.emplace_back(match, key);
  }
  double d;
  int i;
  bool b;
  std::string s;
  for (auto& [param, key] : found) {
    Param probe = *param;
    std::visit(
        [&](auto* target) {
          using T = std::remove_pointer_t<decltype(target)>;
          if constexpr (std::is_same_v<T, double>) probe.target = &d;
          if constexpr (std::is_same_v<T, int>) probe.target = &i;
          if constexpr (std::is_same_v<T, bool>) probe.target = &b;
          if constexpr (std::is_same_v<T, std::string>) probe.target = &s;
        },
        param->target);
    assign(probe, node, key);
  }
  for (auto& [param, key] : found) assign(*param, node, key);
  node.finish();
}

void ParamSet::load_file(const std::string& path) { load(ConfigNode::load_file(path)); }

void ParamSet::apply_override(const std::string& assignment, const std::string& source) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(source + ": '" + assignment + "': expected KEY=VALUE");
  }
  const std::string key = assignment.substr(0, eq);
  load(ConfigNode::load_string(key + ": " + assignment.substr(eq + 1), source));
}

std::string ParamSet::yaml(int indent) const {
  std::ostringstream out;
  for (const Param& p : params_) {
    const std::string value = std::visit(
        [](auto* target) -> std::string {
          using T = std::remove_pointer_t<decltype(target)>;
          if constexpr (std::is_same_v<T, double>) return exact_number_text(*target);
          if constexpr (std::is_same_v<T, int>) return std::to_string(*target);
          if constexpr (std::is_same_v<T, bool>) return *target ? "true" : "false";
          if constexpr (std::is_same_v<T, std::string>) return quoted(*target);
        },
        p.target);
    out << std::string(std::size_t(indent), ' ') << p.key << ": " << value;
    if (!p.unit.empty()) out << "  # " << p.unit;
    out << "\n";
  }
  return out.str();
}

std::string ParamSet::markdown() const {
  std::ostringstream out;
  out << "| key | default | unit | range | meaning |\n|---|---|---|---|---|\n";
  for (const Param& p : params_) {
    std::string range;
    if (std::holds_alternative<double*>(p.target) || std::holds_alternative<int*>(p.target)) {
      range = "[" + number_text(p.min) + ", " + number_text(p.max) + "]";
    } else if (!p.choices.empty()) {
      for (const auto& c : p.choices) range += (range.empty() ? "" : " \\| ") + c;
    } else if (std::holds_alternative<bool*>(p.target)) {
      range = "true \\| false";
    }
    out << "| `" << p.key << "` | " << p.default_text << " | " << p.unit << " | " << range
        << " | " << p.meaning << " |\n";
  }
  return out.str();
}

}  // namespace mpcde
