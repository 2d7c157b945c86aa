// Starting and waiting for child processes (the live launcher's deputies and loggers, the batch
// runner's runs).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace mpcde::sim {

// Starts ARGV[0] (looked up in PATH) with ARGV; with OUTPUT_PATH, its stdout and stderr go there.
// The child dies with the thread that called this (SIGTERM on its death, PR_SET_PDEATHSIG): a
// batch or a live run killed outright leaves no run, deputy or logger behind to write into
// folders and onto buses that the next one uses. Throws std::runtime_error if it cannot be
// started.
pid_t spawn(const std::vector<std::string>& argv, const std::string& output_path = "");

// Waits up to TIMEOUT for PID to exit; true if it did (its status in *EXIT_STATUS, if given).
bool wait_for(pid_t pid, std::chrono::milliseconds timeout, int* exit_status = nullptr);

// Sends SIGNAL, waits 5 s, then SIGKILL.
void stop(pid_t pid, int signal);

}  // namespace mpcde::sim
