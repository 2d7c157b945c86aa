#include "mpcde/procman/status_table.hpp"

#include "mpcde/procman/deputy_config.hpp"
#include "mpcde/procman/process_table.hpp"

#include <algorithm>
#include <cstdio>

namespace mpcde::procman {
namespace {

using Row = std::vector<std::string>;

std::string format(const char* pattern, double value) {
  char text[32];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

Row row_of(const std::string& deputy, const process_status_t& c) {
  return {deputy,
          c.name,
          c.group.empty() ? "-" : c.group,
          state_name(c.state),
          c.pid > 0 ? std::to_string(c.pid) : "-",
          exit_text(c.exit_code),
          std::to_string(c.restarts),
          format("%.1f", c.cpu_percent),
          c.rss_bytes > 0 ? format("%.1fM", double(c.rss_bytes) / (1024.0 * 1024.0)) : "-"};
}

}  // namespace

std::string exit_text(int32_t exit_code) {
  // Negative: killed by that signal; below any signal's number it is only a number (from a
  // status that is not a deputy's).
  constexpr int32_t kMaxSignal = 64;
  return exit_code < 0 && exit_code >= -kMaxSignal ? signal_name(-exit_code)
                                                   : std::to_string(exit_code);
}

std::string format_status_table(const std::vector<procman_status_t>& statuses) {
  std::vector<Row> rows = {{"DEPUTY", "COMMAND", "GROUP", "STATE", "PID", "EXIT", "RESTARTS", "CPU%", "RSS"}};
  for (const auto& status : statuses) {
    if (status.commands.empty()) rows.push_back({status.deputy, "(no commands)"});
    for (const auto& command : status.commands) rows.push_back(row_of(status.deputy, command));
  }
  std::vector<std::size_t> widths(rows.front().size(), 0);
  for (const Row& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], row[i].size());
  }
  std::string out;
  for (const Row& row : rows) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) {
      line += row[i] + std::string(widths[i] - row[i].size() + 2, ' ');
    }
    line.erase(line.find_last_not_of(' ') + 1);
    out += line + "\n";
  }
  for (const auto& status : statuses) {
    if (status.orders_rejected > 0) {
      out += "deputy '" + status.deputy + "': " + std::to_string(status.orders_rejected) +
             " message(s) on PROCMAN_ORDER were no order\n";
    }
  }
  return out;
}

}  // namespace mpcde::procman
