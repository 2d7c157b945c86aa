// The plotting scripts (matplotlib) that live beside this library's sources.
#pragma once

#include <string>
#include <vector>

namespace mpcde::analysis {

// Runs /usr/bin/python3 logs/analysis/SCRIPT ARGS... and returns its exit code (the scripts exit
// 2 on bad input, 1 on another failure, and say why on stderr). Throws AnalysisError when the
// interpreter cannot be started or the script dies of a signal.
int run_plot_script(const std::string& script, const std::vector<std::string>& args);

}  // namespace mpcde::analysis
