// The procman CLI's view of deputy statuses: one aligned row per command.
#pragma once

#include "mpcde/procman_status_t.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace mpcde::procman {

// DEPUTY COMMAND GROUP STATE PID EXIT RESTARTS CPU% RSS, a header and one row per command.
std::string format_status_table(const std::vector<procman_status_t>& statuses);
// An exit code as the table shows it: "0", "1", or "SIGKILL" for -9.
std::string exit_text(int32_t exit_code);

}  // namespace mpcde::procman
