// The mpcde command's children (a batch's runs, a live run's deputies and loggers), started by
// procman's one spawner: in the command's process group (a Ctrl-C reaches them too), with its
// environment, SIGTERM when it dies.
#pragma once

#include "mpcde/procman/child_process.hpp"

#include <string>
#include <utility>
#include <vector>

namespace mpcde::sim {

using procman::stop;
using procman::wait_for;

// Starts ARGV; with OUTPUT_PATH its stdout and stderr go there, else where the command's go.
// Throws procman::SpawnError (a std::runtime_error) if it cannot be started.
inline pid_t spawn(std::vector<std::string> argv, const std::string& output_path = "") {
  procman::ChildSpec spec;
  spec.argv = std::move(argv);
  spec.environment = procman::environment_with();
  spec.output = output_path.empty() ? procman::ChildSpec::Output::kInherit
                                    : procman::ChildSpec::Output::kFile;
  spec.output_path = output_path;
  spec.death_signal = SIGTERM;
  spec.own_process_group = false;
  return procman::spawn_child(spec).pid;
}

}  // namespace mpcde::sim
