// A run log (run.lcmlog, every bus, or one bus's lcm-logger log) as an MCAP file for Foxglove
// and the other MCAP tools: each channel of each bus its own topic (D2/TRACKS -> /drone2/TRACKS,
// WORLD/WORLD_TRUTH -> /world/WORLD_TRUTH), its messages as JSON with a JSON Schema per LCM type
// (schema "mpcde.track_list_t"), stamped with the log's time in nanoseconds; and the run's 3-D
// view in Foxglove's well-known schemas beside them (foxglove_scene.hpp).
#pragma once

#include "mpcde/logs/mcap_writer.hpp"

#include <cstdint>
#include <string>

namespace mpcde::logs {

struct McapExportSummary {
  uint64_t messages = 0;   // written
  uint64_t undecoded = 0;  // of no mpcde type, or not decoding as theirs: left out, counted
  std::size_t topics = 0;
  std::string log_problem;  // where a damaged log stopped being read ("" at a clean end)
};

// The MCAP topic of a log channel.
std::string mcap_topic(const std::string& channel);

// Throws std::runtime_error if the log cannot be opened or the MCAP file written.
McapExportSummary export_mcap(const std::string& log_path, const std::string& mcap_path,
                              const mcap::WriterOptions& options = {});

}  // namespace mpcde::logs
