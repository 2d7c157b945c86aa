#include "mpcde/runtime/config.hpp"

#include <fstream>
#include <sstream>

namespace mpcde {

template <> std::string config_type_name<double>() { return "a number"; }
template <> std::string config_type_name<float>() { return "a number"; }
template <> std::string config_type_name<int>() { return "an integer"; }
template <> std::string config_type_name<int64_t>() { return "an integer"; }
template <> std::string config_type_name<bool>() { return "true or false"; }
template <> std::string config_type_name<std::string>() { return "a string"; }
template <> std::string config_type_name<std::vector<double>>() { return "a list of numbers"; }
template <> std::string config_type_name<std::vector<int>>() { return "a list of integers"; }
template <> std::string config_type_name<std::vector<std::string>>() { return "a list of strings"; }

ConfigNode::ConfigNode(YAML::Node node, std::string source, std::string path,
                       std::shared_ptr<const std::map<std::string, std::string>> overridden)
    : node_(std::move(node)),
      source_(std::move(source)),
      path_(std::move(path)),
      read_keys_(std::make_shared<std::set<std::string>>()),
      overridden_(std::move(overridden)) {}

namespace {

YAML::Node parse_yaml(const std::string& text, const std::string& source_name) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " +
                      e.msg);
  }
}

YAML::Node top_level_map(YAML::Node root, const std::string& source_name) {
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) {
    throw ConfigError(source_name + ":" + std::to_string(root.Mark().line + 1) +
                      ": expected a mapping of keys at the top level");
  }
  return root;
}

// Sets ROOT[a][b]...[z] = VALUE for "a.b.z=VALUE", creating mappings on the way; returns a.b.z.
std::string apply_override(YAML::Node root, const std::string& assignment, const std::string& source) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError(source + ": '" + assignment + "': expected KEY=VALUE");
  }
  const std::string path = assignment.substr(0, eq);
  const YAML::Node value = parse_yaml(assignment.substr(eq + 1), source + " " + path);
  std::vector<std::string> keys;
  std::stringstream parts(path);
  for (std::string key; std::getline(parts, key, '.');) keys.push_back(key);
  // yaml-cpp nodes are handles: walking with operator[] on copies edits the tree in place.
  std::vector<YAML::Node> chain{root};
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    YAML::Node next = chain.back()[keys[i]];
    if (next.IsDefined() && !next.IsNull() && !next.IsMap()) {
      throw ConfigError(source + ": key '" + path + "': '" + keys[i] + "' is not a mapping");
    }
    chain.push_back(next);
  }
  chain.back()[keys.back()] = value;
  return path;
}

}  // namespace

std::string ConfigNode::read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

ConfigNode ConfigNode::load_file(const std::string& path) {
  return load_string(read_file(path), path);
}

ConfigNode ConfigNode::load_string(const std::string& text, const std::string& source_name) {
  return ConfigNode(top_level_map(parse_yaml(text, source_name), source_name), source_name, "");
}

ConfigNode ConfigNode::load_string_with_overrides(const std::string& text,
                                                  const std::string& source_name,
                                                  const std::vector<std::string>& overrides,
                                                  const std::string& override_source) {
  YAML::Node root = top_level_map(parse_yaml(text, source_name), source_name);
  auto overridden = std::make_shared<std::map<std::string, std::string>>();
  for (const auto& o : overrides) (*overridden)[apply_override(root, o, override_source)] = override_source + " " + o;
  return ConfigNode(root, source_name, "", overridden);
}

std::string ConfigNode::location(const YAML::Node& node, const std::string& key_path) const {
  if (overridden_) {
    // The override itself, or an override below this node (an error about a whole mapping).
    for (const auto& [path, given] : *overridden_) {
      if (path == key_path || path.rfind(key_path + ".", 0) == 0) return given;
    }
  }
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return source_;
  return source_ + ":" + std::to_string(mark.line + 1);
}

std::string ConfigNode::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void ConfigNode::fail(const std::string& reason) const {
  throw ConfigError(location(node_, path_) + ": key '" +
                    (path_.empty() ? "<top>" : path_) + "': " + reason);
}

void ConfigNode::fail_key(const std::string& key, const std::string& reason) const {
  const YAML::Node child = node_.IsMap() ? node_[key] : YAML::Node();
  const std::string where = child.IsDefined() ? location(child, key_path(key))
                                               : location(node_, path_);
  throw ConfigError(where + ": key '" + key_path(key) + "': " + reason);
}

bool ConfigNode::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined() && !node_[key].IsNull();
}

void ConfigNode::touch(const std::string& key) const { read_keys_->insert(key); }

ConfigNode ConfigNode::at(const std::string& key) const {
  if (!node_.IsMap()) fail("expected a mapping");
  touch(key);
  if (!has(key)) fail_key(key, "missing (required)");
  return ConfigNode(node_[key], source_, key_path(key), overridden_);
}

ConfigNode ConfigNode::child(const std::string& key) const {
  ConfigNode c = at(key);
  if (!c.node_.IsMap()) c.fail("expected a mapping of keys");
  return c;
}

std::optional<ConfigNode> ConfigNode::optional_child(const std::string& key) const {
  touch(key);
  if (!has(key)) return std::nullopt;
  return child(key);
}

std::vector<ConfigNode> ConfigNode::list(const std::string& key) const {
  ConfigNode c = at(key);
  if (!c.node_.IsSequence()) c.fail("expected a list");
  std::vector<ConfigNode> items;
  for (std::size_t i = 0; i < c.node_.size(); ++i) {
    items.push_back(
        ConfigNode(c.node_[i], source_, c.path_ + "[" + std::to_string(i) + "]", overridden_));
  }
  return items;
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (const auto& kv : node_) out.push_back(kv.first.as<std::string>());
  return out;
}

void ConfigNode::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (!read_keys_->count(key)) {
      throw ConfigError(location(kv.first, key_path(key)) + ": key '" + key_path(key) +
                        "': unknown key");
    }
  }
}

}  // namespace mpcde
