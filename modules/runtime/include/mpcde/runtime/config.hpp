// Reading YAML configuration (parameter files, scenarios, procman configs) with errors that name
// the file, the line and the key, and that refuse unknown keys.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace mpcde {

// Bad configuration: the message reads "FILE:LINE: key 'a.b': reason".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A view of one YAML mapping (or value) that remembers which keys were read, so that
// finish() can reject the ones nobody asked for. Every accessor throws ConfigError.
class ConfigNode {
 public:
  // Parses FILE; a missing or unparsable file is a ConfigError.
  static ConfigNode load_file(const std::string& path);
  // Parses TEXT as if it were the content of a file called SOURCE_NAME.
  static ConfigNode load_string(const std::string& text, const std::string& source_name);
  // Parses TEXT and applies each "dotted.key=VALUE" override (VALUE in YAML syntax) to the tree
  // before it is read; OVERRIDE_SOURCE names them in errors (e.g. "--set").
  static ConfigNode load_string_with_overrides(const std::string& text,
                                               const std::string& source_name,
                                               const std::vector<std::string>& overrides,
                                               const std::string& override_source);
  static std::string read_file(const std::string& path);

  bool has(const std::string& key) const;
  // A required or optional child value, converted to T (double, int, bool, std::string,
  // std::vector<double>, ...). A conversion failure names the expected type.
  template <class T> T get(const std::string& key) const;
  template <class T> T get_or(const std::string& key, const T& fallback) const;
  ConfigNode child(const std::string& key) const;            // required mapping
  std::optional<ConfigNode> optional_child(const std::string& key) const;
  std::vector<ConfigNode> list(const std::string& key) const;  // required sequence
  std::vector<std::string> keys() const;                       // of a mapping, in file order
  // Marks KEY as read without converting it (for keys whose value is read by hand).
  void touch(const std::string& key) const;

  // Throws on the first key of this mapping that no accessor has read.
  void finish() const;

  // "FILE:LINE: key 'PATH': REASON" for this node or its child KEY.
  [[noreturn]] void fail(const std::string& reason) const;
  [[noreturn]] void fail_key(const std::string& key, const std::string& reason) const;

  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }
  const YAML::Node& yaml() const { return node_; }
  // Interprets this node itself as a T.
  template <class T> T as() const;

 private:
  ConfigNode(YAML::Node node, std::string source, std::string path,
             std::shared_ptr<const std::map<std::string, std::string>> overridden = nullptr);
  ConfigNode at(const std::string& key) const;
  std::string location(const YAML::Node& node, const std::string& key_path) const;
  std::string key_path(const std::string& key) const;

  YAML::Node node_;
  std::string source_;
  std::string path_;
  std::shared_ptr<std::set<std::string>> read_keys_;
  // Key paths set by overrides -> the override as given, which errors name instead of a line.
  std::shared_ptr<const std::map<std::string, std::string>> overridden_;
};

// Human name of T for error messages ("a number", "a list of 3 numbers", ...).
template <class T> std::string config_type_name();

template <class T> T ConfigNode::as() const {
  try {
    return node_.as<T>();
  } catch (const YAML::Exception&) {
    fail("expected " + config_type_name<T>());
  }
}

template <class T> T ConfigNode::get(const std::string& key) const {
  return at(key).as<T>();
}

template <class T> T ConfigNode::get_or(const std::string& key, const T& fallback) const {
  return has(key) ? get<T>(key) : (touch(key), fallback);
}

}  // namespace mpcde
