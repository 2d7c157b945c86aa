#include "mpcde/procman/status_table.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "mpcde/runtime/messages.hpp"

using namespace mpcde;

TEST(procman_status_table, OneAlignedRowPerCommand) {
  process_status_t mapper{};
  mapper.name = "depth_mapper";
  mapper.group = "perception";
  mapper.state = process_status_t::STATE_RUNNING;
  mapper.pid = 4321;
  mapper.restarts = 2;
  mapper.exit_code = -9;
  mapper.cpu_percent = 12.34f;
  mapper.rss_bytes = 3 * 1024 * 1024;
  process_status_t tracker{};
  tracker.name = "tracker";
  tracker.state = process_status_t::STATE_FAILED;
  tracker.exit_code = 1;
  procman_status_t drone1{};
  drone1.deputy = "drone1";
  set_array(drone1.commands, drone1.num_commands, {mapper, tracker});
  procman_status_t idle{};
  idle.deputy = "drone2";

  EXPECT_EQ(procman::format_status_table({drone1, idle}),
            "DEPUTY  COMMAND        GROUP       STATE    PID   EXIT     RESTARTS  CPU%  RSS\n"
            "drone1  depth_mapper   perception  RUNNING  4321  SIGKILL  2         12.3  3.0M\n"
            "drone1  tracker        -           FAILED   -     1        0         0.0   -\n"
            "drone2  (no commands)\n");
  idle.orders_rejected = 3;
  EXPECT_NE(procman::format_status_table({idle}).find(
                "deputy 'drone2': 3 message(s) on PROCMAN_ORDER were no order\n"),
            std::string::npos);
}

TEST(procman_status_table, ExitCodesAndSignals) {
  EXPECT_EQ(procman::exit_text(0), "0");
  EXPECT_EQ(procman::exit_text(3), "3");
  EXPECT_EQ(procman::exit_text(-2), "SIGINT");
  EXPECT_EQ(procman::exit_text(-15), "SIGTERM");
  // Not a signal's number (a status from something else than a deputy): shown as it is; negating
  // INT32_MIN overflowed (found by fuzz_procman).
  EXPECT_EQ(procman::exit_text(-1000), "-1000");
  EXPECT_EQ(procman::exit_text(std::numeric_limits<int32_t>::min()), "-2147483648");
}
