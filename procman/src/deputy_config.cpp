#include "mpcde/procman/deputy_config.hpp"

#include "mpcde/runtime/config.hpp"

#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstring>
#include <utility>

namespace mpcde::procman {
namespace {

const std::pair<const char*, int> kStopSignals[] = {
    {"SIGINT", SIGINT}, {"SIGTERM", SIGTERM}, {"SIGKILL", SIGKILL}, {"SIGHUP", SIGHUP}};

// "all" is what the CLI sends for every command, so no command or group may be called that.
constexpr const char* kReservedName = "all";

// Command and deputy names become file and directory names: keep them to a safe alphabet.
bool is_safe_name(const std::string& name) {
  return !name.empty() && name != "." && name != ".." &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
         });
}

std::string require_name(const ConfigNode& node, const std::string& key) {
  const auto name = node.get<std::string>(key);
  if (!is_safe_name(name)) {
    node.fail_key(key, "'" + name + "' must be non-empty and use only letters, digits, '_', '-', '.'");
  }
  return name;
}

void refuse_reserved(const ConfigNode& node, const std::string& key, const std::string& value) {
  if (value == kReservedName) node.fail_key(key, "'all' is reserved: it means every command");
}

BackoffSpec parse_backoff(const ConfigNode& node) {
  BackoffSpec spec;
  spec.initial_s = node.get_or<double>("initial_s", spec.initial_s);
  spec.max_s = node.get_or<double>("max_s", spec.max_s);
  spec.factor = node.get_or<double>("factor", spec.factor);
  if (!(spec.initial_s > 0)) node.fail_key("initial_s", "must be greater than 0");
  if (!(spec.max_s >= spec.initial_s)) node.fail_key("max_s", "must be at least initial_s");
  if (!(spec.factor >= 1)) node.fail_key("factor", "must be at least 1");
  node.finish();
  return spec;
}

std::map<std::string, std::string> parse_env(const ConfigNode& node) {
  std::map<std::string, std::string> env;
  for (const auto& key : node.keys()) {
    if (key.empty() || key.find('=') != std::string::npos) {
      node.fail_key(key, "an environment variable name must be non-empty and without '='");
    }
    env[key] = node.get<std::string>(key);
  }
  return env;
}

CommandSpec parse_command(const ConfigNode& node) {
  CommandSpec c;
  c.name = require_name(node, "name");
  refuse_reserved(node, "name", c.name);
  c.exec = node.get<std::string>("exec");
  if (c.exec.empty()) node.fail_key("exec", "must not be empty");
  c.args = node.get_or<std::vector<std::string>>("args", {});
  if (auto env = node.optional_child("env")) c.env = parse_env(*env);
  c.group = node.get_or<std::string>("group", "");
  refuse_reserved(node, "group", c.group);
  c.start_order = node.get_or<int>("start_order", c.start_order);
  c.auto_start = node.get_or<bool>("auto_start", c.auto_start);
  c.auto_respawn = node.get_or<bool>("auto_respawn", c.auto_respawn);
  c.may_finish = node.get_or<bool>("may_finish", c.may_finish);
  if (auto backoff = node.optional_child("respawn_backoff")) c.respawn_backoff = parse_backoff(*backoff);
  const auto signal = node.get_or<std::string>("stop_signal", signal_name(c.stop_signal));
  const auto number = stop_signal_from_name(signal);
  if (!number) node.fail_key("stop_signal", "expected one of SIGINT, SIGTERM, SIGKILL, SIGHUP");
  c.stop_signal = *number;
  c.stop_grace_s = node.get_or<double>("stop_grace_s", c.stop_grace_s);
  if (!(c.stop_grace_s >= 0)) node.fail_key("stop_grace_s", "must not be negative");
  if (auto liveness = node.optional_child("liveness")) {
    c.liveness_channel = liveness->get<std::string>("channel");
    if (c.liveness_channel.empty()) liveness->fail_key("channel", "must not be empty");
    c.liveness_timeout_s = liveness->get<double>("timeout_s");
    if (!(c.liveness_timeout_s > 0)) liveness->fail_key("timeout_s", "must be greater than 0");
    liveness->finish();
  }
  node.finish();
  return c;
}

DeputyConfig parse(const ConfigNode& root) {
  DeputyConfig config;
  config.deputy = require_name(root, "deputy");
  if (root.has("log_dir")) {
    config.log_dir = root.get<std::string>("log_dir");
    if (config.log_dir->empty()) root.fail_key("log_dir", "must not be empty");
  } else {
    root.touch("log_dir");
  }
  std::map<std::string, int> first_line_of;  // command name -> line where it was first given
  for (const auto& item : root.list("commands")) {
    CommandSpec command = parse_command(item);
    const int line = item.yaml()["name"].Mark().line + 1;
    const auto [first, inserted] = first_line_of.emplace(command.name, line);
    if (!inserted) {
      item.fail_key("name", "duplicate command name '" + command.name + "' (first given at line " +
                                std::to_string(first->second) + ")");
    }
    config.commands.push_back(std::move(command));
  }
  root.finish();
  return config;
}

}  // namespace

DeputyConfig load_deputy_config(const std::string& path) { return parse(ConfigNode::load_file(path)); }

DeputyConfig parse_deputy_config(const std::string& text, const std::string& source_name) {
  return parse(ConfigNode::load_string(text, source_name));
}

std::optional<int> stop_signal_from_name(const std::string& name) {
  for (const auto& [text, number] : kStopSignals) {
    if (name == text) return number;
  }
  return std::nullopt;
}

std::string signal_name(int signal) {
  if (const char* abbrev = sigabbrev_np(signal)) return std::string("SIG") + abbrev;
  return "SIG" + std::to_string(signal);
}

}  // namespace mpcde::procman
